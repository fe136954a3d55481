//! Repeated warnings in the terminal: the first few of each code in full, then one line that
//! counts the rest (`… and 12 more W100`), unless every warning is asked for. Errors and notes
//! are always shown; JSON output always has every diagnostic.

use armc_lang::{Code, Diagnostic, Severity};
use std::collections::HashMap;

/// Warnings of one code shown in full before the rest are counted.
pub const SHOWN_PER_CODE: usize = 3;

/// One thing the terminal shows.
#[derive(Debug, PartialEq)]
pub enum Shown<'a> {
    Diagnostic(&'a Diagnostic),
    /// After the last warning of `code` shown in full: how many more there are.
    More {
        code: Code,
        count: usize,
    },
}

impl Shown<'_> {
    /// The line standing for warnings left out.
    pub fn more_line(code: Code, count: usize) -> String {
        format!("… and {count} more {code} (--all-warnings shows every one)\n")
    }
}

/// What the terminal shows of `diagnostics` (in their order): with `all_warnings`, every one;
/// else each warning code's first [`SHOWN_PER_CODE`], the count of the rest right after them.
pub fn summarised(diagnostics: &[Diagnostic], all_warnings: bool) -> Vec<Shown<'_>> {
    let is_warning = |d: &Diagnostic| d.severity == Severity::Warning;
    let mut total: HashMap<Code, usize> = HashMap::new();
    if !all_warnings {
        for d in diagnostics.iter().filter(|d| is_warning(d)) {
            *total.entry(d.code).or_default() += 1;
        }
    }
    let mut seen: HashMap<Code, usize> = HashMap::new();
    let mut out = Vec::with_capacity(diagnostics.len().min(1024));
    for d in diagnostics {
        if all_warnings || !is_warning(d) {
            out.push(Shown::Diagnostic(d));
            continue;
        }
        let n = seen.entry(d.code).or_default();
        *n += 1;
        if *n <= SHOWN_PER_CODE {
            out.push(Shown::Diagnostic(d));
        }
        let all = total.get(&d.code).copied().unwrap_or(0);
        if *n == SHOWN_PER_CODE && all > SHOWN_PER_CODE {
            out.push(Shown::More { code: d.code, count: all - SHOWN_PER_CODE });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_lang::Span;

    fn at(code: Code, k: usize) -> Diagnostic {
        Diagnostic::new(code, Span::new(k, k + 1), format!("{code} {k}"))
    }

    #[test]
    fn the_rest_of_a_warning_code_is_counted_after_its_third() {
        let ds: Vec<Diagnostic> = vec![
            at(Code::W100, 0),
            at(Code::E200, 1),
            at(Code::W100, 2),
            at(Code::W100, 3),
            at(Code::E200, 4),
            at(Code::W100, 5),
            at(Code::E200, 6),
            at(Code::E200, 7),
            at(Code::W100, 8),
        ];
        assert!(ds[1].is_error() && !ds[0].is_error());
        let got = summarised(&ds, false);
        let want = vec![
            Shown::Diagnostic(&ds[0]),
            Shown::Diagnostic(&ds[1]),
            Shown::Diagnostic(&ds[2]),
            Shown::Diagnostic(&ds[3]),
            Shown::More { code: Code::W100, count: 2 },
            Shown::Diagnostic(&ds[4]),
            Shown::Diagnostic(&ds[6]),
            Shown::Diagnostic(&ds[7]),
        ];
        assert_eq!(got, want, "errors are never summarised");
        assert_eq!(summarised(&ds, true).len(), ds.len());
    }

    #[test]
    fn three_of_a_code_are_shown_without_a_count() {
        let ds: Vec<Diagnostic> = (0..3).map(|k| at(Code::W100, k)).collect();
        assert_eq!(summarised(&ds, false), ds.iter().map(Shown::Diagnostic).collect::<Vec<_>>());
    }
}
