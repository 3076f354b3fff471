//! Number formatting at the edges (CSV and TOML output).

/// The shortest decimal text that parses back to exactly `x`.
///
/// Rust's float formatting already emits the shortest round-trip digits; this picks positional
/// notation for ordinary magnitudes and exponent notation for very small or large ones, whichever
/// is the usual reading. Non-finite values are never produced by pardyn's outputs (they are
/// errors upstream), but are written as `NaN`/`inf` rather than panicking.
pub fn shortest(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) || !x.is_finite() { format!("{x}") } else { format!("{x:e}") }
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
        assert_eq!(toml_float(2.0), "2.0");
        assert_eq!(toml_float(1e-7), "1e-7");
    }
}
