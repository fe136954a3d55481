//! Literals: a number's unit suffix and value, and string literals with their escapes.

use crate::span::Span;
use crate::units::Unit;

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

fn word_len(s: &[u8]) -> usize {
    if s.first().is_some_and(|c| c.is_ascii_alphabetic() || *c == b'_') {
        s.iter().take_while(|c| is_ident_char(**c)).count()
    } else {
        0
    }
}

const UNIT_HELP: &str = "units are mm cm m, deg rad, ms s, %, mm/s cm/s m/s, deg/s rad/s, mm/s2 m/s2, deg/s2 rad/s2";

/// Units as people often write them, with armc's spelling (docs/language.md, 'Hints').
const UNIT_TYPOS: &[(&str, &str)] = &[
    ("sec", "s"),
    ("secs", "s"),
    ("second", "s"),
    ("seconds", "s"),
    ("msec", "ms"),
    ("msecs", "ms"),
    ("millis", "ms"),
    ("degs", "deg"),
    ("degree", "deg"),
    ("degrees", "deg"),
    ("rads", "rad"),
    ("mm/sec", "mm/s"),
    ("cm/sec", "cm/s"),
    ("m/sec", "m/s"),
    ("deg/sec", "deg/s"),
    ("rad/sec", "rad/s"),
    ("mmps", "mm/s"),
    ("dps", "deg/s"),
];

/// armc's spelling of a unit written another way (`sec` → `s`, `mm/sec` → `mm/s`), in any case.
pub(crate) fn unit_typo(word: &str) -> Option<&'static str> {
    UNIT_TYPOS.iter().find(|(w, _)| w.eq_ignore_ascii_case(word)).map(|(_, r)| *r)
}

/// Reads the unit written right after a number. Returns the unit and its length in bytes, or an
/// error message with the length of the bad suffix.
pub(super) fn read_unit(rest: &str) -> Result<(Option<Unit>, usize), (usize, String, String)> {
    let b = rest.as_bytes();
    if b.first() == Some(&b'%') {
        return Ok((Some(Unit::Percent), 1));
    }
    let w = word_len(b);
    if w == 0 {
        return Ok((None, 0));
    }
    let word = &rest[..w];
    if b.get(w) == Some(&b'/') {
        let w2 = word_len(&b[w + 1..]);
        if w2 > 0 {
            let full = &rest[..w + 1 + w2];
            if let Some(u) = Unit::from_suffix(full) {
                return Ok((Some(u), full.len()));
            }
        }
    }
    if b.get(w) == Some(&b'/') {
        let w2 = word_len(&b[w + 1..]);
        let full = &rest[..w + 1 + w2];
        if let Some(right) = unit_typo(full) {
            return Err((full.len(), format!("unknown unit `{full}`"), format!("write `{right}`")));
        }
    }
    if let Some(u) = Unit::from_suffix(word) {
        return Ok((Some(u), w));
    }
    if let Some(right) = unit_typo(word) {
        return Err((w, format!("unknown unit `{word}`"), format!("write `{right}`")));
    }
    let help = match Unit::from_suffix(&word.to_ascii_lowercase()) {
        Some(u) => format!("unit suffixes are case-sensitive: write `{}`", u.suffix()),
        None => UNIT_HELP.to_string(),
    };
    Err((w, format!("unknown unit `{word}`"), help))
}

/// Converts a literal's digits to a value in the unit's internal scale, rounding once.
pub(super) fn number_value(digits: &str, unit: Option<Unit>) -> f64 {
    let (mantissa, exp) = match digits.find(['e', 'E']) {
        Some(i) => (&digits[..i], digits[i + 1..].parse::<i64>().unwrap_or(0)),
        None => (digits, 0),
    };
    let (pow10, factor) = unit.map(|u| u.scale()).unwrap_or((0, 1.0));
    let exp = exp.saturating_add(pow10 as i64).clamp(-100_000, 100_000);
    let exact = exact_fast(mantissa, exp).unwrap_or_else(|| exact_slow(mantissa, exp));
    exact * factor
}

/// `mantissa × 10^exp` rounded once, when the digits make a whole number below 2^53 and the power
/// of ten is at most 10^22: both are then exact doubles, and one multiplication or division rounds
/// correctly (Clinger's fast path), giving what parsing the decimal text gives.
fn exact_fast(mantissa: &str, exp: i64) -> Option<f64> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19,
        1e20, 1e21, 1e22,
    ];
    let (mut m, mut fraction, mut after_point) = (0u64, 0i64, false);
    for b in mantissa.bytes() {
        match b {
            b'.' => after_point = true,
            b'0'..=b'9' => {
                m = m.checked_mul(10)?.checked_add(u64::from(b - b'0'))?;
                fraction += i64::from(after_point);
            }
            _ => return None,
        }
    }
    if m >= 1 << 53 {
        return None;
    }
    let k = exp - fraction;
    let p = *POW10.get(usize::try_from(k.unsigned_abs()).ok()?)?;
    Some(if k >= 0 { m as f64 * p } else { m as f64 / p })
}

/// `mantissa × 10^exp` rounded once, by parsing it as decimal text.
fn exact_slow(mantissa: &str, exp: i64) -> f64 {
    format!("{mantissa}e{exp}").parse().unwrap_or(f64::INFINITY)
}

pub(super) fn lex_string(rest: &str) -> (usize, Result<String, (Span, String)>) {
    // `rest` starts right after the opening quote; offsets returned are relative to it.
    let mut out = String::new();
    let mut chars = rest.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => return (i + 1, Ok(out)),
            '\n' => return (i, Err((Span::new(0, i), "string is not closed on this line".into()))),
            '\\' => match chars.next() {
                Some((_, '"')) => out.push('"'),
                Some((_, '\\')) => out.push('\\'),
                Some((_, 'n')) => out.push('\n'),
                Some((j, '\n')) => return (j, Err((Span::new(0, j), "string is not closed on this line".into()))),
                Some((j, other)) => {
                    // Skip to the closing quote so the rest of the line lexes normally.
                    let end = rest[j..].find(['"', '\n']).map(|k| j + k).unwrap_or(rest.len());
                    let end = if rest[end..].starts_with('"') { end + 1 } else { end };
                    return (
                        end,
                        Err((Span::new(i, j + other.len_utf8()), format!("unknown escape `\\{other}` in a string"))),
                    );
                }
                None => break,
            },
            _ => out.push(c),
        }
    }
    (rest.len(), Err((Span::new(0, rest.len()), "string is not closed before the end of the file".into())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast path gives exactly what parsing the text gives, on literals of every shape.
    #[test]
    fn the_fast_path_rounds_as_parsing_does() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut fast = 0;
        for _ in 0..200_000 {
            let digits = next() % 10u64.pow((next() % 18) as u32 + 1);
            let text = digits.to_string();
            let point = (next() % (text.len() as u64 + 1)) as usize;
            let mantissa = format!("{}.{}", &text[..point], &text[point..]);
            let exp = (next() % 61) as i64 - 30;
            if let Some(v) = exact_fast(&mantissa, exp) {
                fast += 1;
                assert_eq!(v.to_bits(), exact_slow(&mantissa, exp).to_bits(), "{mantissa}e{exp}");
            }
        }
        assert!(fast > 50_000, "{fast} took the fast path");
        for (m, e) in [("0", 0), ("12.5", 0), (".5", -3), ("12.", 3), ("9007199254740993", 0), ("1", 23)] {
            let slow = exact_slow(m, e);
            assert_eq!(exact_fast(m, e).unwrap_or(slow).to_bits(), slow.to_bits(), "{m}e{e}");
        }
    }
}
