//! Numbers for messages to a person, written without an allocator: [`Readable`] (six
//! significant digits) and [`WithPrefix`] (an SI prefix chosen for the size).

use core::fmt::{self, Display, Write};

use crate::math;

/// A number for a message to a person: six significant digits, positional for 1e-4 ≤ |x| < 1e6,
/// exponent notation otherwise (so `1e308` is written `1e308`, not 309 digits), trailing zeros
/// dropped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

/// Text of at most `N` bytes on the stack.
struct StackText<const N: usize> {
    bytes: [u8; N],
    len: usize,
}

impl<const N: usize> StackText<N> {
    fn new() -> Self {
        StackText { bytes: [0; N], len: 0 }
    }
    fn as_str(&self) -> &str {
        // Only whole `&str`s are ever appended.
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl<const N: usize> Write for StackText<N> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > N {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Drops the trailing zeros of a decimal fraction, and its point when nothing is left after it.
fn trim(s: &str) -> &str {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s }
}

impl Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let e = math::floor(math::log10(x.abs())) as i32;
        // The longest text: a sign, 6 integral digits, the point and 9 decimals (|x| ≥ 1e-4), or
        // a sign, 7 mantissa characters and an exponent of 4.
        let mut text = StackText::<32>::new();
        if (-4..6).contains(&e) {
            let decimals = (5 - e).max(0) as usize;
            write!(text, "{x:.decimals$}")?;
            f.write_str(trim(text.as_str()))
        } else {
            write!(text, "{x:.5e}")?;
            let (mantissa, exponent) = text.as_str().split_once('e').unwrap_or((text.as_str(), "0"));
            write!(f, "{}e{exponent}", trim(mantissa))
        }
    }
}

/// `value` with an SI prefix chosen for its size (`5.2 µm`, `0.3 mrad`), six digits at most.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithPrefix<'a>(pub f64, pub &'a str);

impl Display for WithPrefix<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (value, unit) = (self.0, self.1);
        let a = value.abs();
        let (scale, prefix) = match a {
            a if a >= 1.0 || a == 0.0 || !a.is_finite() => (1.0, ""),
            a if a >= 1e-3 => (1e3, "m"),
            a if a >= 1e-6 => (1e6, "µ"),
            a if a >= 1e-9 => (1e9, "n"),
            a if a >= 1e-12 => (1e12, "p"),
            _ => (1e15, "f"),
        };
        write!(f, "{} {prefix}{unit}", Readable(value * scale))
    }
}
