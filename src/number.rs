//! Number formatting at the edges (CSV and TOML output).

/// The shortest decimal text that parses back to exactly `x`.
///
/// Rust's float formatting already emits the shortest round-trip digits; this picks positional
/// notation for ordinary magnitudes and exponent notation for very small or large ones, whichever
/// is the usual reading. Non-finite values are never produced by pardyn's outputs (they are
/// errors upstream), but are written as `NaN`/`inf` rather than panicking.
pub fn shortest(x: f64) -> String {
    let mut out = Vec::with_capacity(24);
    write_shortest(&mut out, x);
    String::from_utf8(out).expect("ASCII")
}

/// [`shortest`], appended to a byte buffer (the CSV writers' hot path: no allocation, no
/// formatting machinery). The digits are Żmij's (the `zmij` crate: shortest round-trip, the
/// nearest when several are shortest, as Rust's own formatting and Ryū; about four times faster
/// than Ryū, which wrote them before and gives the same text on 20 million random values), in
/// exponent notation outside 1e-5 ≤ |x| < 1e16. A positive exponent is written without its `+`
/// (`1e16`, as Ryū and Rust write it) and an integral value loses its `.0`.
pub fn write_shortest(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let s = buffer.format_finite(x).as_bytes();
    let s = s.strip_suffix(b".0").unwrap_or(s);
    if x.abs() >= 1e16
        && let Some(plus) = s.iter().position(|&c| c == b'+')
    {
        out.extend_from_slice(&s[..plus]);
        out.extend_from_slice(&s[plus + 1..]);
        return;
    }
    out.extend_from_slice(s);
}

/// A number for a message to a person: six significant digits, positional for 1e-4 ≤ |x| < 1e6,
/// exponent notation otherwise (so `1e308` is written `1e308`, not 309 digits), trailing zeros
/// dropped ([`pardyn_core::number::Readable`]).
pub fn readable(x: f64) -> String {
    pardyn_core::number::Readable(x).to_string()
}

/// [`shortest`], as a TOML float literal: an integral value keeps a `.0` so it reads as a float.
pub fn toml_float(x: f64) -> String {
    let s = shortest(x);
    if s.contains(['.', 'e', 'E', 'N', 'i']) { s } else { format!("{s}.0") }
}

#[cfg(test)]
mod tests {
    use super::{shortest, toml_float};

    #[test]
    fn round_trips_exactly_and_is_short() {
        for &x in &[0.1, -2.943, 1.0, 0.0, 1e-7, 6.02214076e23, 0.2617993877991494, 1.0 / 3.0, -1e-300] {
            let s = shortest(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(shortest(0.1), "0.1");
        assert_eq!(shortest(1e-7), "1e-7");
        assert_eq!(shortest(2.0), "2");
        // Positive exponents without a sign, as Rust's `{:e}` writes them.
        assert_eq!(shortest(6.02214076e23), "6.02214076e23");
        assert_eq!(shortest(1e16), "1e16");
        assert_eq!(shortest(-1.7976931348623157e308), "-1.7976931348623157e308");
        assert_eq!(shortest(9990000000000000.0), "9990000000000000");
        assert_eq!(toml_float(2.0), "2.0");
        assert_eq!(toml_float(1e-7), "1e-7");
    }

    /// The standard library's choice: shortest digits, positional for 1e-5 ≤ |x| < 1e16.
    fn std_shortest(x: f64) -> String {
        let a = x.abs();
        if x == 0.0 || (1e-5..1e16).contains(&a) { format!("{x}") } else { format!("{x:e}") }
    }

    /// Same notation, same length as the standard library, and the exact value back. (The digits
    /// themselves may differ in the last place where two shortest strings are equally near, as
    /// for −1149636667324797.25, written …797.2 by Żmij and Ryū and …797.3 by std: both round-trip.)
    fn agrees(x: f64) {
        let (ours, std) = (shortest(x), std_shortest(x));
        assert_eq!(ours.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{ours} does not read back as {x:e}");
        assert_eq!(ours.len(), std.len(), "{ours} against {std}");
        assert_eq!(ours.contains('e'), std.contains('e'), "{ours} against {std}");
        if ours != std {
            let (a, b) = (ours.parse::<f64>().unwrap(), std.parse::<f64>().unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{ours} against {std}");
        }
    }

    #[test]
    fn fast_digits_match_the_standard_library_choice() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..200_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let x = f64::from_bits(seed);
            if !x.is_finite() {
                continue;
            }
            agrees(x);
            // And ordinary magnitudes, where the two notations meet.
            agrees((seed % 1_000_000) as f64 * 10f64.powi((seed >> 40) as i32 % 40 - 20));
        }
        for x in [1e-5, 9.999999999999999e-6, 1e16, 9999999999999998.0, -0.0, 2.0, 1e15] {
            assert_eq!(shortest(x), std_shortest(x), "{x:e}");
        }
    }

    #[test]
    fn readable_numbers_have_six_digits_and_no_runaway_length() {
        use super::readable;
        assert_eq!(readable(0.0700052), "0.0700052");
        assert_eq!(readable(0.07), "0.07");
        assert_eq!(readable(1e308), "1e308");
        assert_eq!(readable(-1.234567e-7), "-1.23457e-7");
        assert_eq!(readable(123456.7), "123457");
        assert_eq!(readable(1234567.0), "1.23457e6");
        assert_eq!(readable(5.2e-6), "5.2e-6");
    }
}
