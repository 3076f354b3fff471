//! The wire protocol (`docs/protocol.md`) against its document and hostile input: every message
//! survives encoding and decoding bit for bit; random bytes, truncations, bit flips, a wrong key,
//! a forged checksum and non-finite numbers are refused with their reason, never a panic.

use pardyn::protocol::{
    Command, CommandMode, DropCounts, Key, LoopState, MAX_PACKET, Message, MessageType, PacketError,
    RobotState, SequenceGuard, Setpoint, Status, decode, encode, packet_len,
};
use proptest::prelude::*;

fn six() -> impl Strategy<Value = [f64; 6]> {
    // Any finite f64, signed zeros and subnormals included (they must come back bit for bit).
    prop::array::uniform6(prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO)
}

fn message() -> impl Strategy<Value = Message> {
    prop_oneof![
        (six(), six(), six(), any::<bool>()).prop_map(|(q, q_dot, tau, tau_valid)| Message::RobotState(
            RobotState { q, q_dot, tau, tau_valid }
        )),
        (0u8..4, six(), six(), six(), prop::option::of(any::<u32>())).prop_map(
            |(m, tau, q, q_dot, state_sequence)| {
                let mode =
                    [CommandMode::Force, CommandMode::Position, CommandMode::SafeHold, CommandMode::Zero]
                        [m as usize];
                Message::Command(Command { mode, tau, q, q_dot, state_sequence })
            }
        ),
        (six(), six(), six(), any::<bool>(), any::<bool>()).prop_map(|(x, x_dot, x_ddot, r, a)| {
            Message::Setpoint(Setpoint { x, x_dot, x_ddot, rates_valid: r, accelerations_valid: a })
        }),
        (0u8..4, any::<u8>(), prop::array::uniform11(any::<u64>())).prop_map(|(s, reason, v)| {
            let state =
                [LoopState::Starting, LoopState::Running, LoopState::Safe, LoopState::Stopped][s as usize];
            Message::Status(Status {
                state,
                reason,
                cycles: v[0],
                deadline_misses: v[1],
                states: v[2],
                dropped: DropCounts {
                    length: v[3],
                    magic: v[4],
                    version: v[5],
                    checksum: v[6],
                    mac: v[7],
                    sequence: v[8],
                    peer: v[9],
                    non_finite: v[10],
                },
            })
        }),
    ]
}

fn key() -> Key {
    Key::new(b"a shared key of 32 bytes, random").unwrap()
}

/// The bits of a message's numbers, so that -0.0 and 0.0 differ (PartialEq says they are equal).
fn bits(m: &Message) -> Vec<u64> {
    let of = |a: &[f64; 6]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    match m {
        Message::RobotState(s) => [of(&s.q), of(&s.q_dot), of(&s.tau)].concat(),
        Message::Command(c) => [of(&c.tau), of(&c.q), of(&c.q_dot)].concat(),
        Message::Setpoint(s) => [of(&s.x), of(&s.x_dot), of(&s.x_ddot)].concat(),
        Message::Status(_) => vec![],
    }
}

/// Rewrites the CRC of a datagram after it was altered (what anyone without the key can do).
fn forge_crc(d: &mut [u8]) {
    let n = d.len();
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(&d[..n - 4]);
    d[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn every_message_comes_back_bit_for_bit(m in message(), seq in any::<u32>(), t in any::<u64>(), keyed in any::<bool>()) {
        let k = key();
        let key = keyed.then_some(&k);
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&m, seq, t, key, &mut buf);
        prop_assert_eq!(n, packet_len(m.kind(), keyed));
        let (h, back) = decode(&buf[..n], key).unwrap();
        prop_assert_eq!(h.sequence, seq);
        prop_assert_eq!(h.timestamp_ns, t);
        prop_assert_eq!(h.kind, m.kind());
        prop_assert_eq!(back, m);
        prop_assert_eq!(bits(&back), bits(&m));
    }

    #[test]
    fn random_bytes_are_refused_without_a_panic(d in prop::collection::vec(any::<u8>(), 0..260), keyed in any::<bool>()) {
        let k = key();
        prop_assert!(decode(&d, keyed.then_some(&k)).is_err());
    }

    #[test]
    fn a_flipped_bit_is_caught_by_the_checksum(m in message(), bit in 0usize..(MAX_PACKET * 8), keyed in any::<bool>()) {
        let k = key();
        let key = keyed.then_some(&k);
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&m, 7, 8, key, &mut buf);
        let bit = bit % (8 * n);
        buf[bit / 8] ^= 1 << (bit % 8);
        // CRC-32 detects every single-bit error; the header's checks may see it first.
        prop_assert!(decode(&buf[..n], key).is_err());
    }

    #[test]
    fn an_altered_datagram_with_a_forged_checksum_fails_the_mac(m in message(), byte in 0usize..MAX_PACKET, flip in 1u8..=255) {
        let k = key();
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&m, 7, 8, Some(&k), &mut buf);
        // Any byte of the signed part other than the flags' MAC bit (bit 15: dropping it is a
        // missing MAC, refused too).
        let byte = byte % (n - 4 - 16);
        buf[byte] ^= flip;
        forge_crc(&mut buf[..n]);
        let got = decode(&buf[..n], Some(&k));
        prop_assert!(got.is_err(), "{:?}", got);
        if byte >= 24 {
            prop_assert_eq!(got.unwrap_err(), PacketError::Mac);
        }
    }

    #[test]
    fn every_truncation_and_extension_is_a_length_error(m in message(), cut in 0usize..MAX_PACKET) {
        let mut buf = [0u8; MAX_PACKET + 8];
        let mut full = [0u8; MAX_PACKET];
        let n = encode(&m, 1, 2, None, &mut full);
        buf[..n].copy_from_slice(&full[..n]);
        let cut = cut % n;
        let short = matches!(decode(&buf[..cut], None), Err(PacketError::Length { .. }));
        let long = matches!(decode(&buf[..n + 8], None), Err(PacketError::Length { .. }));
        prop_assert!(short && long, "cut at {} of {}", cut, n);
    }
}

#[test]
fn each_fault_is_named() {
    let k = key();
    let other = Key::new(b"another key of 32 bytes, random!").unwrap();
    let s = Message::RobotState(RobotState { q: [0.5; 6], q_dot: [0.0; 6], tau: [0.0; 6], tau_valid: false });
    let mut buf = [0u8; MAX_PACKET];
    let n = encode(&s, 1, 2, Some(&k), &mut buf);
    assert_eq!(decode(&buf[..n], Some(&other)).unwrap_err(), PacketError::Mac);
    assert!(decode(&buf[..n], None).is_ok(), "without a key the MAC is carried, not checked");
    let plain = encode(&s, 1, 2, None, &mut buf);
    assert_eq!(decode(&buf[..plain], Some(&k)).unwrap_err(), PacketError::MissingMac);

    let mut d = buf;
    d[0] = b'X';
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::Magic);
    let mut d = buf;
    d[4] = 2;
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::Version(2));
    let mut d = buf;
    d[5] = 9;
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::Type(9));
    let mut d = buf;
    d[30] ^= 0x10;
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::Checksum);
    // A NaN with a valid checksum (a sender's bug, not line noise).
    let mut d = buf;
    d[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
    forge_crc(&mut d[..plain]);
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::NonFinite);
    let mut d = buf;
    d[24..32].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes());
    forge_crc(&mut d[..plain]);
    assert_eq!(decode(&d[..plain], None).unwrap_err(), PacketError::NonFinite);
    // A command of an unknown mode.
    let c = Message::Command(Command {
        mode: CommandMode::Force,
        tau: [0.0; 6],
        q: [0.0; 6],
        q_dot: [0.0; 6],
        state_sequence: None,
    });
    let n = encode(&c, 1, 2, None, &mut buf);
    buf[24] = 7;
    forge_crc(&mut buf[..n]);
    assert_eq!(decode(&buf[..n], None).unwrap_err(), PacketError::Mode(7));
    assert_eq!(packet_len(MessageType::Command, true), MAX_PACKET);
}

/// Bits a type does not define, the reserved field and the command's padding are ignored on
/// receipt (docs/protocol.md): the message is the one sent (found by the fuzz target, whose
/// round trip assumed the flags came back whole).
#[test]
fn undefined_bits_reserved_and_padding_are_ignored() {
    let setpoint = Message::Setpoint(Setpoint {
        x: [0.0, 0.0, 0.5, 0.0, 0.0, 0.1],
        x_dot: [0.1; 6],
        x_ddot: [0.0; 6],
        rates_valid: true,
        accelerations_valid: false,
    });
    let command = Message::Command(Command {
        mode: CommandMode::Position,
        tau: [1.0; 6],
        q: [0.2; 6],
        q_dot: [0.0; 6],
        state_sequence: None,
    });
    for message in [setpoint, command] {
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&message, 7, 8, None, &mut buf);
        // The flag bits the type leaves undefined (a setpoint defines bits 0 and 1, a command
        // bit 0), the reserved field, and (a command without a state sequence) its padding and
        // the sequence's four bytes, which its clear flag bit 0 says to ignore.
        buf[6] |= if matches!(message, Message::Command(_)) { 0xfe } else { 0xfc };
        buf[7] |= 0x7f;
        buf[22..24].copy_from_slice(&[0xab, 0xcd]);
        if matches!(message, Message::Command(_)) {
            buf[25..32].copy_from_slice(&[0xff; 7]);
        }
        forge_crc(&mut buf[..n]);
        let (header, decoded) = decode(&buf[..n], None).unwrap();
        assert_eq!(decoded, message);
        assert_eq!((header.sequence, header.timestamp_ns), (7, 8));
    }
}

/// A command names the robot state it answers at offset 28 with flag bit 0 (docs/protocol.md),
/// and without the flag the same four bytes mean nothing.
#[test]
fn a_command_names_the_state_it_answers_where_the_document_says() {
    let command = Message::Command(Command {
        mode: CommandMode::Force,
        tau: [1.0; 6],
        q: [0.2; 6],
        q_dot: [0.0; 6],
        state_sequence: Some(0x0a0b_0c0d),
    });
    let mut buf = [0u8; MAX_PACKET];
    let n = encode(&command, 1, 2, None, &mut buf);
    assert_eq!(n, 24 + 152 + 4);
    assert_eq!(&buf[6..8], &[1, 0]);
    assert_eq!(&buf[24..32], &[0, 0, 0, 0, 0x0d, 0x0c, 0x0b, 0x0a]);
    assert_eq!(&buf[32..40], &1.0f64.to_le_bytes());
    buf[6] = 0;
    forge_crc(&mut buf[..n]);
    let Ok((_, Message::Command(c))) = decode(&buf[..n], None) else { panic!("a command") };
    assert_eq!(c.state_sequence, None);
}

#[test]
fn a_replayed_datagram_is_refused_by_the_sequence_guard() {
    let k = key();
    let mut buf = [0u8; MAX_PACKET];
    let s = Message::Setpoint(Setpoint {
        x: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        x_dot: [0.0; 6],
        x_ddot: [0.0; 6],
        rates_valid: false,
        accelerations_valid: false,
    });
    let mut guard = SequenceGuard::default();
    let mut counts = DropCounts::default();
    for seq in [10u32, 11, 11, 9, 12] {
        let n = encode(&s, seq, 0, Some(&k), &mut buf);
        let (h, _) = decode(&buf[..n], Some(&k)).unwrap();
        if let Err(e) = guard.accept(h.sequence) {
            counts.count(e);
        }
    }
    assert_eq!(counts.sequence, 2);
    assert_eq!(counts.total(), 2);
}
