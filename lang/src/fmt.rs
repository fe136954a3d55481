//! The one number formatter of the crate: help texts, values shown to people, limit messages.

/// Formats a number for people: at most six decimals, no trailing zeros, `0` rather than `-0`
/// (`90`, `2.5`, `0.333333`).
pub fn number(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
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
        assert_eq!(number(f64::INFINITY), "inf");
    }
}
