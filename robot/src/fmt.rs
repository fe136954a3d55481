//! The one number formatter of armc, for numbers shown to people — help texts, values a program
//! prints, limit messages: at most six decimals, no trailing zeros, `0` rather than `-0`
//! (`90`, `2.5`, `0.333333`). `no_std`: it formats into a buffer on the stack.

use core::fmt::{self, Write};

/// A number as people write it: `format!("{}", Number(2.50))` is `2.5`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Number(pub f64);

/// Room for any f64 with six decimals: 309 integer digits, a sign, a point and six decimals.
const ROOM: usize = 320;

struct Buf {
    bytes: [u8; ROOM],
    len: usize,
}

impl Write for Buf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut buf = Buf { bytes: [0; ROOM], len: 0 };
        write!(buf, "{:.6}", self.0)?;
        // Only ASCII was written.
        let s = core::str::from_utf8(&buf.bytes[..buf.len]).map_err(|_| fmt::Error)?;
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s };
        f.write_str(if s == "-0" { "0" } else { s })
    }
}

/// [`Number`] as a `String`.
#[cfg(feature = "std")]
pub fn number(v: f64) -> std::string::String {
    use std::string::ToString;
    Number(v).to_string()
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::number;

    #[test]
    fn numbers_read_as_people_write_them() {
        assert_eq!(number(90.0), "90");
        assert_eq!(number(2.5), "2.5");
        assert_eq!(number(-45.0), "-45");
        assert_eq!(number(1.0 / 3.0), "0.333333");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(-1e-9), "0");
        assert_eq!(number(7.000000000000001), "7");
        assert_eq!(number(1e20), "100000000000000000000");
        assert_eq!(number(f64::MAX).len(), 309);
        assert_eq!(number(-f64::MAX).len(), 310);
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(f64::NAN), "NaN");
    }
}
