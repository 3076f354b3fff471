//! The control loop's wire protocol (`docs/protocol.md`): UDP datagrams of little-endian fixed
//! layouts between `pardyn control`, the robot (or `pardyn plant`) and a setpoint source.
//!
//! Every datagram is a 24-byte [`Header`], a payload of a fixed size per [`MessageType`], an
//! optional 16-byte keyed MAC (HMAC-SHA-256 of everything before it, truncated) and a CRC-32
//! (ISO-HDLC, the zlib/Ethernet one) of everything before it. Encoding writes into a caller's
//! fixed buffer and decoding reads from a slice: no allocation, no panic on any input (a property
//! test and a fuzz-style test feed it random and corrupted bytes).
//!
//! [`SequenceGuard`] keeps the last sequence number heard from one peer and refuses stale,
//! duplicated or replayed messages; with a key, a replayed datagram cannot be made fresh without
//! the key because the sequence number is under the MAC.

use crc::{CRC_32_ISO_HDLC, Crc};
use hmac::{Hmac, KeyInit, Mac};
use sha2::Sha256;

/// The magic bytes that open every datagram: `PDYN`.
pub const MAGIC: [u8; 4] = *b"PDYN";
/// The protocol version this code speaks.
pub const VERSION: u8 = 1;
/// Bytes of the header.
pub const HEADER_LEN: usize = 24;
/// Bytes of the truncated MAC (the first 16 bytes of HMAC-SHA-256: 128 bits, as RFC 4868's
/// HMAC-SHA-256-128).
pub const MAC_LEN: usize = 16;
/// Bytes of the CRC-32 trailer.
pub const CRC_LEN: usize = 4;
/// Header flag: a MAC follows the payload.
pub const FLAG_MAC: u16 = 1 << 15;
/// The largest datagram of this version (a command with a MAC).
pub const MAX_PACKET: usize = HEADER_LEN + largest_payload() + MAC_LEN + CRC_LEN;
/// The shortest key accepted, bytes (a MAC key shorter than its 128-bit output weakens it).
pub const MIN_KEY_LEN: usize = 16;

const ROBOT_STATE_LEN: usize = 3 * 48;
const COMMAND_LEN: usize = 8 + 3 * 48;
const SETPOINT_LEN: usize = 3 * 48;
const STATUS_LEN: usize = 8 + 8 * 11;

const fn largest_payload() -> usize {
    let mut m = ROBOT_STATE_LEN;
    let others = [COMMAND_LEN, SETPOINT_LEN, STATUS_LEN];
    let mut k = 0;
    while k < others.len() {
        if others[k] > m {
            m = others[k];
        }
        k += 1;
    }
    m
}

const CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// The kind of a message (header byte 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum MessageType {
    /// Robot → controller: the actuators' measured state.
    RobotState = 1,
    /// Controller → robot: what the actuators are to do.
    Command = 2,
    /// Setpoint source → controller: the platform pose wanted.
    Setpoint = 3,
    /// Controller → anyone who asks: the loop's state and counters.
    Status = 4,
}

impl MessageType {
    fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            1 => Self::RobotState,
            2 => Self::Command,
            3 => Self::Setpoint,
            4 => Self::Status,
            _ => return None,
        })
    }

    /// Bytes of this type's payload.
    pub const fn payload_len(self) -> usize {
        match self {
            Self::RobotState => ROBOT_STATE_LEN,
            Self::Command => COMMAND_LEN,
            Self::Setpoint => SETPOINT_LEN,
            Self::Status => STATUS_LEN,
        }
    }
}

/// The header of every datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// The message's kind.
    pub kind: MessageType,
    /// Per-type flags (bits 0..14); bit 15 is [`FLAG_MAC`], set by the encoder.
    pub flags: u16,
    /// The sender's sequence number: +1 per message it sends of any type, wrapping.
    pub sequence: u32,
    /// The sender's monotonic clock when it sent the message, ns.
    pub timestamp_ns: u64,
}

/// Robot → controller: the actuators' positions q (m or rad), rates q̇ and, where the robot
/// measures them (`tau_valid`, flag bit 0), forces τ (N or N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Actuator positions.
    pub q: [f64; 6],
    /// Actuator rates.
    pub q_dot: [f64; 6],
    /// Measured actuator forces (zeros when not measured).
    pub tau: [f64; 6],
    /// Whether `tau` is measured.
    pub tau_valid: bool,
}

/// What a command asks of the actuators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum CommandMode {
    /// Apply the forces `tau`.
    Force = 0,
    /// Track the positions `q` and rates `q_dot` with the drive's own position loop, adding the
    /// feedforward force `tau`.
    Position = 1,
    /// The safe action: hold with damping (`tau` is the damping force already computed).
    SafeHold = 2,
    /// The safe action: no force (`tau` is zero).
    Zero = 3,
}

impl CommandMode {
    fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            0 => Self::Force,
            1 => Self::Position,
            2 => Self::SafeHold,
            3 => Self::Zero,
            _ => return None,
        })
    }
}

/// Controller → robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// What the actuators are to do.
    pub mode: CommandMode,
    /// Actuator forces (N or N·m): the force itself, or the feedforward in position mode.
    pub tau: [f64; 6],
    /// Actuator positions wanted (position mode; the measured ones otherwise).
    pub q: [f64; 6],
    /// Actuator rates wanted (position mode; zeros otherwise).
    pub q_dot: [f64; 6],
    /// The sequence number of the robot state this command was computed from (flag bit 0), so
    /// that the robot can time the round trip from its measurement to the command it caused;
    /// `None` when the command answers no particular state.
    pub state_sequence: Option<u32>,
}

/// Command flag: the command names the robot state it was computed from.
pub const FLAG_STATE_SEQUENCE: u16 = 1;

/// Setpoint source → controller: the pose x = [x, y, z, ψ, θ, φ] (m, rad) and, where the source
/// gives them (flag bits 0 and 1), its rates and accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Pose.
    pub x: [f64; 6],
    /// Pose rates (zeros when not given).
    pub x_dot: [f64; 6],
    /// Pose accelerations (zeros when not given).
    pub x_ddot: [f64; 6],
    /// Whether `x_dot` is given.
    pub rates_valid: bool,
    /// Whether `x_ddot` is given.
    pub accelerations_valid: bool,
}

/// The loop's state, in a status message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum LoopState {
    /// Starting: waiting for the first robot state.
    Starting = 0,
    /// Running the controller.
    Running = 1,
    /// In the safe action (see the reason).
    Safe = 2,
    /// Stopped.
    Stopped = 3,
}

impl LoopState {
    fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            0 => Self::Starting,
            1 => Self::Running,
            2 => Self::Safe,
            3 => Self::Stopped,
            _ => return None,
        })
    }
}

/// Counts of datagrams dropped, by reason (the status message carries them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DropCounts {
    /// Shorter than a header, or of another length than its type's.
    pub length: u64,
    /// Not opening with [`MAGIC`].
    pub magic: u64,
    /// Another version, or an unknown type.
    pub version: u64,
    /// The CRC-32 does not match.
    pub checksum: u64,
    /// The MAC is missing or does not match the key.
    pub mac: u64,
    /// Not newer than the last heard from that peer (stale, duplicated, replayed).
    pub sequence: u64,
    /// From an address that is not the configured peer.
    pub peer: u64,
    /// A NaN or infinite number in it.
    pub non_finite: u64,
}

impl DropCounts {
    /// Counts one drop of `reason`.
    pub fn count(&mut self, reason: PacketError) {
        let c = match reason {
            PacketError::Length { .. } => &mut self.length,
            PacketError::Magic => &mut self.magic,
            PacketError::Version(_) | PacketError::Type(_) | PacketError::Mode(_) => &mut self.version,
            PacketError::Checksum => &mut self.checksum,
            PacketError::Mac | PacketError::MissingMac => &mut self.mac,
            PacketError::Sequence { .. } => &mut self.sequence,
            PacketError::Peer => &mut self.peer,
            PacketError::NonFinite => &mut self.non_finite,
        };
        *c += 1;
    }

    /// The counts in the order of the status message's layout.
    pub fn to_array(&self) -> [u64; 8] {
        [
            self.length,
            self.magic,
            self.version,
            self.checksum,
            self.mac,
            self.sequence,
            self.peer,
            self.non_finite,
        ]
    }

    /// The counts of [`DropCounts::to_array`]'s order.
    pub fn from_array(v: [u64; 8]) -> Self {
        let [length, magic, version, checksum, mac, sequence, peer, non_finite] = v;
        DropCounts { length, magic, version, checksum, mac, sequence, peer, non_finite }
    }

    /// Every drop.
    pub fn total(&self) -> u64 {
        self.to_array().iter().sum()
    }
}

/// Two links' drops together.
impl std::ops::Add for DropCounts {
    type Output = DropCounts;
    fn add(self, other: DropCounts) -> DropCounts {
        let (a, b) = (self.to_array(), other.to_array());
        DropCounts::from_array(std::array::from_fn(|k| a[k] + b[k]))
    }
}

/// "N datagrams dropped (a wrong peer, b checksum, c MAC, d sequence, e other)", as the
/// commands' summaries say it.
impl std::fmt::Display for DropCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let named = self.peer + self.checksum + self.mac + self.sequence;
        write!(
            f,
            "{} datagrams dropped ({} wrong peer, {} checksum, {} MAC, {} sequence, {} other)",
            self.total(),
            self.peer,
            self.checksum,
            self.mac,
            self.sequence,
            self.total() - named
        )
    }
}

/// Controller → anyone: the loop's state, why it is in the safe action, and its counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Status {
    /// The loop's state.
    pub state: LoopState,
    /// Why the loop is in the safe action or stopped (0 none; `docs/protocol.md` lists them).
    pub reason: u8,
    /// Cycles run.
    pub cycles: u64,
    /// Cycles that started more than a period late.
    pub deadline_misses: u64,
    /// Robot states received and used.
    pub states: u64,
    /// Datagrams dropped, by reason.
    pub dropped: DropCounts,
}

/// A decoded message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    /// See [`RobotState`].
    RobotState(RobotState),
    /// See [`Command`].
    Command(Command),
    /// See [`Setpoint`].
    Setpoint(Setpoint),
    /// See [`Status`].
    Status(Status),
}

impl Message {
    /// The message's type.
    pub fn kind(&self) -> MessageType {
        match self {
            Self::RobotState(_) => MessageType::RobotState,
            Self::Command(_) => MessageType::Command,
            Self::Setpoint(_) => MessageType::Setpoint,
            Self::Status(_) => MessageType::Status,
        }
    }
}

/// Why a datagram was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// Too short for a header, or not the length its type and flags give.
    #[error("datagram of {got} bytes where {expected} were expected")]
    Length {
        /// Bytes received.
        got: usize,
        /// Bytes its header calls for (or the header's, when shorter than one).
        expected: usize,
    },
    /// The magic bytes are wrong.
    #[error("not a pardyn datagram (wrong magic)")]
    Magic,
    /// Another protocol version.
    #[error("protocol version {0}, this program speaks {VERSION}")]
    Version(u8),
    /// An unknown message type.
    #[error("unknown message type {0}")]
    Type(u8),
    /// An unknown command mode.
    #[error("unknown command mode {0}")]
    Mode(u8),
    /// The CRC-32 does not match.
    #[error("checksum mismatch")]
    Checksum,
    /// The MAC does not match the key.
    #[error("message authentication failed (wrong key or altered datagram)")]
    Mac,
    /// A key is configured and the datagram has no MAC.
    #[error("datagram without a MAC where a key is configured")]
    MissingMac,
    /// Not newer than the last message from that peer.
    #[error("sequence number {got} is not newer than {last} (stale, duplicated or replayed)")]
    Sequence {
        /// The datagram's.
        got: u32,
        /// The last accepted from that peer.
        last: u32,
    },
    /// From an address other than the configured peer's.
    #[error("datagram from an unknown peer")]
    Peer,
    /// A NaN or infinite number in the payload.
    #[error("a number in the payload is NaN or infinite")]
    NonFinite,
}

/// A MAC key (`--key FILE`: the file's bytes).
#[derive(Clone)]
pub struct Key {
    mac: Hmac<Sha256>,
}

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Key(…)")
    }
}

impl Key {
    /// A key of these bytes; `None` when shorter than [`MIN_KEY_LEN`].
    pub fn new(bytes: &[u8]) -> Option<Self> {
        if bytes.len() < MIN_KEY_LEN {
            return None;
        }
        Hmac::<Sha256>::new_from_slice(bytes).ok().map(|mac| Key { mac })
    }

    fn tag(&self, data: &[u8]) -> [u8; MAC_LEN] {
        let mut m = self.mac.clone();
        m.update(data);
        let full = m.finalize().into_bytes();
        let mut out = [0u8; MAC_LEN];
        out.copy_from_slice(&full[..MAC_LEN]);
        out
    }
}

/// A little-endian writer over a fixed buffer (the encoder sizes the buffer first).
struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        self.buf[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
    fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64; 6]) {
        for x in v {
            self.bytes(&x.to_le_bytes());
        }
    }
}

/// A little-endian reader over a slice whose length the decoder has checked.
struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&self.buf[self.at..self.at + N]);
        self.at += N;
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn f64s(&mut self) -> [f64; 6] {
        std::array::from_fn(|_| f64::from_le_bytes(self.take()))
    }
}

/// The bytes a message of `kind` takes, with or without a MAC.
pub const fn packet_len(kind: MessageType, mac: bool) -> usize {
    HEADER_LEN + kind.payload_len() + if mac { MAC_LEN } else { 0 } + CRC_LEN
}

/// Encodes `message` with sequence number `sequence` and timestamp `timestamp_ns` into `buf`,
/// with a MAC when `key` is given; returns the datagram's length. `buf` of [`MAX_PACKET`] bytes
/// holds any message.
pub fn encode(
    message: &Message,
    sequence: u32,
    timestamp_ns: u64,
    key: Option<&Key>,
    buf: &mut [u8; MAX_PACKET],
) -> usize {
    let kind = message.kind();
    let mut flags = match message {
        Message::RobotState(s) => u16::from(s.tau_valid),
        Message::Setpoint(s) => u16::from(s.rates_valid) | u16::from(s.accelerations_valid) << 1,
        Message::Command(c) => {
            if c.state_sequence.is_some() {
                FLAG_STATE_SEQUENCE
            } else {
                0
            }
        }
        Message::Status(_) => 0,
    };
    if key.is_some() {
        flags |= FLAG_MAC;
    }
    let mut w = Writer { buf: &mut buf[..], at: 0 };
    w.bytes(&MAGIC);
    w.u8(VERSION);
    w.u8(kind as u8);
    w.u16(flags);
    w.u32(sequence);
    w.u64(timestamp_ns);
    w.u16(kind.payload_len() as u16);
    w.u16(0);
    match message {
        Message::RobotState(s) => {
            w.f64s(&s.q);
            w.f64s(&s.q_dot);
            w.f64s(&s.tau);
        }
        Message::Command(c) => {
            w.u8(c.mode as u8);
            w.bytes(&[0; 3]);
            w.u32(c.state_sequence.unwrap_or(0));
            w.f64s(&c.tau);
            w.f64s(&c.q);
            w.f64s(&c.q_dot);
        }
        Message::Setpoint(s) => {
            w.f64s(&s.x);
            w.f64s(&s.x_dot);
            w.f64s(&s.x_ddot);
        }
        Message::Status(s) => {
            w.u8(s.state as u8);
            w.u8(s.reason);
            w.bytes(&[0; 6]);
            for v in [s.cycles, s.deadline_misses, s.states].into_iter().chain(s.dropped.to_array()) {
                w.u64(v);
            }
        }
    }
    let mut at = w.at;
    if let Some(k) = key {
        let tag = k.tag(&buf[..at]);
        buf[at..at + MAC_LEN].copy_from_slice(&tag);
        at += MAC_LEN;
    }
    let crc = CRC32.checksum(&buf[..at]);
    buf[at..at + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
    at + CRC_LEN
}

/// Decodes one datagram. With `key`, a datagram without a MAC or with a wrong one is refused;
/// without, a MAC present is checked by its CRC only. The checks run in the order of
/// `docs/protocol.md`: length, magic, version and type, length for the type, CRC, MAC, finite
/// numbers.
pub fn decode(datagram: &[u8], key: Option<&Key>) -> Result<(Header, Message), PacketError> {
    let n = datagram.len();
    if n < HEADER_LEN + CRC_LEN {
        return Err(PacketError::Length { got: n, expected: HEADER_LEN + CRC_LEN });
    }
    if datagram[..4] != MAGIC {
        return Err(PacketError::Magic);
    }
    let mut r = Reader { buf: datagram, at: 4 };
    let version = r.u8();
    if version != VERSION {
        return Err(PacketError::Version(version));
    }
    let type_byte = r.u8();
    let kind = MessageType::from_byte(type_byte).ok_or(PacketError::Type(type_byte))?;
    let flags = r.u16();
    let sequence = r.u32();
    let timestamp_ns = r.u64();
    let payload_len = r.u16() as usize;
    let _reserved = r.u16();
    let has_mac = flags & FLAG_MAC != 0;
    let expected = packet_len(kind, has_mac);
    if payload_len != kind.payload_len() || n != expected {
        return Err(PacketError::Length { got: n, expected });
    }
    let body = n - CRC_LEN;
    let crc =
        u32::from_le_bytes([datagram[body], datagram[body + 1], datagram[body + 2], datagram[body + 3]]);
    if CRC32.checksum(&datagram[..body]) != crc {
        return Err(PacketError::Checksum);
    }
    match (key, has_mac) {
        (Some(_), false) => return Err(PacketError::MissingMac),
        (Some(k), true) => {
            let signed = body - MAC_LEN;
            // Compared in constant time (the `hmac` crate's verification).
            let mut m = k.mac.clone();
            m.update(&datagram[..signed]);
            m.verify_truncated_left(&datagram[signed..body]).map_err(|_| PacketError::Mac)?;
        }
        (None, _) => {}
    }
    let header = Header { kind, flags: flags & !FLAG_MAC, sequence, timestamp_ns };
    let message = match kind {
        MessageType::RobotState => Message::RobotState(RobotState {
            q: r.f64s(),
            q_dot: r.f64s(),
            tau: r.f64s(),
            tau_valid: flags & 1 != 0,
        }),
        MessageType::Command => {
            let mode_byte = r.u8();
            let mode = CommandMode::from_byte(mode_byte).ok_or(PacketError::Mode(mode_byte))?;
            let _pad: [u8; 3] = r.take();
            let state = r.u32();
            let state_sequence = (flags & FLAG_STATE_SEQUENCE != 0).then_some(state);
            Message::Command(Command { mode, tau: r.f64s(), q: r.f64s(), q_dot: r.f64s(), state_sequence })
        }
        MessageType::Setpoint => Message::Setpoint(Setpoint {
            x: r.f64s(),
            x_dot: r.f64s(),
            x_ddot: r.f64s(),
            rates_valid: flags & 1 != 0,
            accelerations_valid: flags & 2 != 0,
        }),
        MessageType::Status => {
            let state_byte = r.u8();
            let state = LoopState::from_byte(state_byte).ok_or(PacketError::Type(state_byte))?;
            let reason = r.u8();
            let _pad: [u8; 6] = r.take();
            let [cycles, deadline_misses, states] = [r.u64(), r.u64(), r.u64()];
            let dropped = DropCounts::from_array(std::array::from_fn(|_| r.u64()));
            Message::Status(Status { state, reason, cycles, deadline_misses, states, dropped })
        }
    };
    let finite = |a: &[f64; 6]| a.iter().all(|v| v.is_finite());
    let ok = match &message {
        Message::RobotState(s) => finite(&s.q) && finite(&s.q_dot) && finite(&s.tau),
        Message::Command(c) => finite(&c.tau) && finite(&c.q) && finite(&c.q_dot),
        Message::Setpoint(s) => finite(&s.x) && finite(&s.x_dot) && finite(&s.x_ddot),
        Message::Status(_) => true,
    };
    if !ok {
        return Err(PacketError::NonFinite);
    }
    Ok((header, message))
}

/// The last sequence number accepted from one peer: a message is fresh when its number is ahead
/// of it by 1 to 2³¹ − 1 (serial-number arithmetic, RFC 1982), so that the numbers may wrap.
/// Stale, duplicated and replayed messages are refused; gaps (lost datagrams) are not.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SequenceGuard {
    last: Option<u32>,
}

impl SequenceGuard {
    /// Accepts `sequence` if it is newer than the last accepted (the first always is).
    pub fn accept(&mut self, sequence: u32) -> Result<(), PacketError> {
        if let Some(last) = self.last {
            let ahead = sequence.wrapping_sub(last);
            if ahead == 0 || ahead >= 1 << 31 {
                return Err(PacketError::Sequence { got: sequence, last });
            }
        }
        self.last = Some(sequence);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> Message {
        Message::RobotState(RobotState {
            q: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            q_dot: [-1.0, 1e-300, 2.5, 0.0, -0.0, 7.0],
            tau: [1.0; 6],
            tau_valid: true,
        })
    }

    #[test]
    fn the_layout_is_the_documented_one() {
        // docs/protocol.md: a robot state without a MAC is 24 + 144 + 4 = 172 bytes; the
        // checksum is zlib's CRC-32 ("123456789" → 0xCBF43926, its check value).
        assert_eq!(CRC32.checksum(b"123456789"), 0xCBF4_3926);
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&state(), 0x0102_0304, 0x1122_3344_5566_7788, None, &mut buf);
        assert_eq!(n, 172);
        assert_eq!(&buf[..4], b"PDYN");
        assert_eq!(buf[4], 1);
        assert_eq!(buf[5], 1);
        assert_eq!(&buf[6..8], &[1, 0]); // flags: tau valid
        assert_eq!(&buf[8..12], &[4, 3, 2, 1]);
        assert_eq!(&buf[12..20], &[0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11]);
        assert_eq!(&buf[20..22], &[144, 0]);
        assert_eq!(&buf[24..32], &0.1f64.to_le_bytes());
        let key = Key::new(b"0123456789abcdef").unwrap();
        assert_eq!(encode(&state(), 1, 2, Some(&key), &mut buf), 188);
        assert_eq!(buf[7] & 0x80, 0x80);
        assert!(Key::new(b"short").is_none());
    }

    #[test]
    fn sequence_numbers_wrap_and_refuse_the_old() {
        let mut g = SequenceGuard::default();
        assert!(g.accept(u32::MAX - 1).is_ok());
        assert!(g.accept(u32::MAX).is_ok());
        assert!(g.accept(3).is_ok()); // wrapped, two lost
        assert_eq!(g.accept(3), Err(PacketError::Sequence { got: 3, last: 3 }));
        assert!(g.accept(u32::MAX).is_err()); // from before the wrap
        assert!(g.accept(3 + (1 << 31)).is_err()); // exactly half the circle away: ambiguous
        assert!(g.accept(4).is_ok());
    }
}
