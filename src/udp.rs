//! The control protocol ([`crate::protocol`]) over a non-blocking UDP socket, as `pardyn control`
//! and `pardyn plant` both use it: one peer heard, every datagram checked (peer, layout, checksum,
//! MAC, type, sequence) and each one dropped counted by its reason; outgoing messages numbered.

use std::io::{self, ErrorKind};
use std::net::{SocketAddr, UdpSocket};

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
