//! Any bytes into `pardyn::protocol::decode`, with and without a key: it returns a message or a
//! typed refusal and never panics, and what it accepts encodes back to a datagram that decodes
//! to the same header and message (the decoder and the encoder agree on every layout).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pardyn::protocol::{FLAG_MAC, Key, MAX_PACKET, decode, encode};

fuzz_target!(|data: &[u8]| {
    let key = Key::new(b"a shared key of thirty-two bytes").expect("a valid key");
    for k in [None, Some(&key)] {
        let Ok((header, message)) = decode(data, k) else { continue };
        let mut buf = [0u8; MAX_PACKET];
        let n = encode(&message, header.sequence, header.timestamp_ns, k, &mut buf);
        let (again, decoded) = decode(&buf[..n], k).expect("an encoded message decodes");
        assert_eq!(decoded, message);
        assert_eq!(
            (again.kind, again.sequence, again.timestamp_ns, again.flags & !FLAG_MAC),
            (header.kind, header.sequence, header.timestamp_ns, header.flags & !FLAG_MAC)
        );
    }
});
