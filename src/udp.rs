//! The control protocol ([`crate::protocol`]) over a non-blocking UDP socket, as `pardyn control`
//! and `pardyn plant` both use it: one peer heard, every datagram checked (peer, layout, checksum,
//! MAC, type, sequence) and each one dropped counted by its reason; outgoing messages numbered.

use std::io::{self, ErrorKind};
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use crate::protocol::{
    self, DropCounts, Header, Key, MAX_PACKET, Message, MessageType, PacketError, SequenceGuard,
};

/// A socket that talks to one peer.
#[derive(Debug)]
pub struct Link {
    socket: UdpSocket,
    peer: SocketAddr,
    key: Option<Key>,
    guard: SequenceGuard,
    sequence: u32,
    buf: [u8; MAX_PACKET],
    /// Datagrams dropped, by reason.
    pub dropped: DropCounts,
}

impl Link {
    /// Binds `listen` (non-blocking) to hear `peer` only, signing and checking with `key`.
    pub fn bind(listen: SocketAddr, peer: SocketAddr, key: Option<Key>) -> io::Result<Self> {
        let socket = UdpSocket::bind(listen)?;
        socket.set_nonblocking(true)?;
        Ok(Link {
            socket,
            peer,
            key,
            guard: SequenceGuard::default(),
            sequence: 0,
            buf: [0; MAX_PACKET],
            dropped: DropCounts::default(),
        })
    }

    /// Reads every datagram waiting. One from the peer that `lose()` does not drop (a simulated
    /// loss; `|| false` for none), that decodes, is of type `expect` and is newer than the last
    /// accepted goes to `take` with its header; every other is counted in [`Link::dropped`].
    /// Returns at the first would-block; an ICMP "port unreachable" from an earlier send (the
    /// peer not up yet) is not an error.
    pub fn drain(
        &mut self,
        expect: MessageType,
        mut lose: impl FnMut() -> bool,
        mut take: impl FnMut(&Header, Message),
    ) -> io::Result<()> {
        loop {
            let (n, from) = match self.socket.recv_from(&mut self.buf) {
                Ok(r) => r,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(e),
            };
            if from != self.peer {
                self.dropped.count(PacketError::Peer);
                continue;
            }
            if lose() {
                continue;
            }
            match protocol::decode(&self.buf[..n], self.key.as_ref()) {
                Ok((h, _)) if h.kind != expect => self.dropped.count(PacketError::Type(h.kind as u8)),
                Ok((h, m)) => match self.guard.accept(h.sequence) {
                    Ok(()) => take(&h, m),
                    Err(e) => self.dropped.count(e),
                },
                Err(e) => self.dropped.count(e),
            }
        }
    }

    /// The sequence number the next message sent gets.
    pub fn sequence(&self) -> u32 {
        self.sequence
    }

    /// Waits up to `timeout` for a datagram to read; returns whether one is there (or an error
    /// from an earlier send is pending, which [`Link::drain`] clears). A robot that waits here
    /// between its steps, instead of sleeping, sees each command when it comes.
    pub fn wait(&self, timeout: Duration) -> io::Result<bool> {
        use std::os::fd::AsRawFd;
        // ppoll's timeout is a high-resolution timer (a socket's SO_RCVTIMEO counts in the
        // kernel's ticks, up to 4 ms late).
        let mut fd = libc::pollfd { fd: self.socket.as_raw_fd(), events: libc::POLLIN, revents: 0 };
        let ts = libc::timespec {
            tv_sec: timeout.as_secs().min(i32::MAX as u64) as libc::time_t,
            tv_nsec: libc::c_long::from(timeout.subsec_nanos() as i32),
        };
        // SAFETY: one valid pollfd for a socket this Link owns, a valid timespec, no signal mask.
        let r = unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
        match r {
            0 => Ok(false),
            r if r > 0 => Ok(true),
            _ => {
                let e = io::Error::last_os_error();
                if e.kind() == ErrorKind::Interrupted { Ok(false) } else { Err(e) }
            }
        }
    }

    /// Encodes `message` with the next sequence number and `timestamp_ns` into `out`, signed
    /// with the key; returns the datagram's length.
    pub fn encode(&mut self, message: &Message, timestamp_ns: u64, out: &mut [u8; MAX_PACKET]) -> usize {
        let n = protocol::encode(message, self.sequence, timestamp_ns, self.key.as_ref(), out);
        self.sequence = self.sequence.wrapping_add(1);
        n
    }

    /// Sends an encoded datagram to the peer. A peer not up yet (refused) or a full socket buffer
    /// loses it, as UDP does; other errors are returned.
    pub fn send_datagram(&self, datagram: &[u8]) -> io::Result<()> {
        match self.socket.send_to(datagram, self.peer) {
            Ok(_) => Ok(()),
            Err(e) if matches!(e.kind(), ErrorKind::ConnectionRefused | ErrorKind::WouldBlock) => Ok(()),
            Err(e) => Err(e),
        }
    }

    /// Encodes and sends `message` ([`Link::encode`], [`Link::send_datagram`]).
    pub fn send(&mut self, message: &Message, timestamp_ns: u64) -> io::Result<()> {
        let mut out = [0u8; MAX_PACKET];
        let n = self.encode(message, timestamp_ns, &mut out);
        self.send_datagram(&out[..n])
    }
}

/// The round trips a robot sees: from each robot state it sends (its measurement) to the first
/// command that names it ([`crate::protocol::Command::state_sequence`]) coming back. Kept for
/// the last `window` states sent, so that a late answer to an older state still counts; at most
/// `max_samples` round trips are kept (a run for ever keeps its beginning).
#[derive(Debug)]
pub struct RoundTrips {
    /// (sequence, when it was measured, s), by sequence modulo the window; `None` once answered.
    sent: Vec<Option<(u32, f64)>>,
    samples: Vec<f64>,
    max_samples: usize,
}

impl RoundTrips {
    /// Room for the last `window` states and `max_samples` round trips, allocated now.
    pub fn new(window: usize, max_samples: usize) -> Self {
        RoundTrips { sent: vec![None; window.max(1)], samples: Vec::with_capacity(max_samples), max_samples }
    }

    /// A state numbered `sequence` measured at `t` (s).
    pub fn sent(&mut self, sequence: u32, t: f64) {
        let n = self.sent.len();
        self.sent[sequence as usize % n] = Some((sequence, t));
    }

    /// A command naming state `sequence` came at `t` (s): its round trip, the first time that
    /// state is answered within the window (`None` for a repeat, an unknown or a too-old state).
    pub fn answered(&mut self, sequence: u32, t: f64) -> Option<f64> {
        let n = self.sent.len();
        let slot = &mut self.sent[sequence as usize % n];
        let (s, at) = (*slot)?;
        if s != sequence {
            return None;
        }
        *slot = None;
        let trip = t - at;
        if self.samples.len() < self.max_samples {
            self.samples.push(trip);
        }
        Some(trip)
    }

    /// The round trips kept, s, in the order they came.
    pub fn samples(&mut self) -> &mut [f64] {
        &mut self.samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Command, CommandMode, RobotState};

    /// A datagram of another type than the one expected, from the right peer and well formed,
    /// is dropped and counted (with the unknown types), and the expected one after it is taken:
    /// a command arriving where robot states are heard is never read as one.
    #[test]
    fn a_message_of_another_type_is_dropped_and_counted() {
        let any = SocketAddr::from(([127, 0, 0, 1], 0));
        let mut a = Link::bind(any, any, None).unwrap();
        let mut b = Link::bind(any, a.socket.local_addr().unwrap(), None).unwrap();
        a.peer = b.socket.local_addr().unwrap();
        let command = Command {
            mode: CommandMode::Force,
            tau: [1.0; 6],
            q: [0.0; 6],
            q_dot: [0.0; 6],
            state_sequence: None,
        };
        a.send(&Message::Command(command), 1).unwrap();
        let state = RobotState { q: [0.5; 6], q_dot: [0.0; 6], tau: [0.0; 6], tau_valid: false };
        a.send(&Message::RobotState(state), 2).unwrap();
        assert!(b.wait(Duration::from_secs(2)).unwrap());
        let mut taken = vec![];
        for _ in 0..200 {
            b.drain(MessageType::RobotState, || false, |_, m| taken.push(m)).unwrap();
            if !taken.is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(taken, vec![Message::RobotState(state)]);
        assert_eq!(b.dropped.version, 1, "{:?}", b.dropped);
    }

    #[test]
    fn each_state_is_timed_once_from_its_measurement_to_its_first_answer() {
        let mut r = RoundTrips::new(4, 10);
        r.sent(7, 1.0);
        r.sent(8, 2.0);
        assert_eq!(r.answered(7, 1.25), Some(0.25));
        assert_eq!(r.answered(7, 1.5), None); // the second command naming it
        assert_eq!(r.answered(9, 3.0), None); // never sent
        for s in 9..13 {
            r.sent(s, 3.0); // 12 takes 8's slot
        }
        assert_eq!(r.answered(8, 3.5), None); // out of the window
        assert_eq!(r.answered(12, 3.5), Some(0.5));
        assert_eq!(r.samples(), &[0.25, 0.5]);
    }
}
