//! Any bytes into `pardyn::protocol::decode`, with and without a key: it returns a message or a
//! typed refusal and never panics, and what it accepts encodes back to a datagram that decodes
//! to the same message, kind, sequence number and timestamp (the decoder and the encoder agree on
//! every layout). The flags are compared through the message (its `tau_valid`, `rates_valid`,
//! ...): bits a type does not define are ignored on receipt (docs/protocol.md), and the encoder
//! writes them as zero.
//!
//! Each input is tried twice: as it is, and with its last four bytes made the CRC-32 of the rest,
//! so that the fuzzer reaches the checks behind the checksum (type, lengths, MAC, numbers)
//! instead of stopping at it.
#![no_main]

use crc::{CRC_32_ISO_HDLC, Crc};
use libfuzzer_sys::fuzz_target;
use pardyn::protocol::{Key, MAX_PACKET, decode, encode};

const CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

fn round_trip(datagram: &[u8], key: &Key) {
    for k in [None, Some(key)] {
        let Ok((header, message)) = decode(datagram, k) else { continue };
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&message, header.sequence, header.timestamp_ns, k, &mut buf);
        let (again, decoded) = decode(&buf[..n], k).expect("an encoded message decodes");
        assert_eq!(decoded, message);
        assert_eq!(
            (again.kind, again.sequence, again.timestamp_ns),
            (header.kind, header.sequence, header.timestamp_ns)
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let key = Key::new(b"a shared key of thirty-two bytes").expect("a valid key");
    round_trip(data, &key);
    if data.len() >= 4 {
        let mut fixed = data.to_vec();
        let body = fixed.len() - 4;
        let crc = CRC32.checksum(&fixed[..body]);
        fixed[body..].copy_from_slice(&crc.to_le_bytes());
        round_trip(&fixed, &key);
    }
});
