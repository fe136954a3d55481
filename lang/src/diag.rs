//! Diagnostics as plain values: a code, a message, a span, extra labels and a help line.
//! Passes return them; the command line shows them (a terminal rendering, or JSON).

use crate::span::Span;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
    Note,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        }
    }
}

/// The diagnostic codes (docs/language.md, 'Diagnostic codes'). They are part of the interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Code {
    E001,
    E100,
    E101,
    E102,
    E103,
    E104,
    E200,
    E201,
    E202,
    E203,
    E204,
    E205,
    E206,
    E207,
    E210,
    E300,
    E301,
    E302,
    E303,
    E304,
    E305,
    E400,
    E401,
    E402,
    E403,
    E404,
    E500,
    E501,
    W100,
    W101,
    W301,
    W303,
    W304,
    W305,
    W306,
    W307,
}

impl Code {
    pub fn as_str(self) -> &'static str {
        use Code::*;
        match self {
            E001 => "E001",
            E100 => "E100",
            E101 => "E101",
            E102 => "E102",
            E103 => "E103",
            E104 => "E104",
            E200 => "E200",
            E201 => "E201",
            E202 => "E202",
            E203 => "E203",
            E204 => "E204",
            E205 => "E205",
            E206 => "E206",
            E207 => "E207",
            E210 => "E210",
            E300 => "E300",
            E301 => "E301",
            E302 => "E302",
            E303 => "E303",
            E304 => "E304",
            E305 => "E305",
            E400 => "E400",
            E401 => "E401",
            E402 => "E402",
            E403 => "E403",
            E404 => "E404",
            E500 => "E500",
            E501 => "E501",
            W100 => "W100",
            W101 => "W101",
            W301 => "W301",
            W303 => "W303",
            W304 => "W304",
            W305 => "W305",
            W306 => "W306",
            W307 => "W307",
        }
    }

    pub fn severity(self) -> Severity {
        if self.as_str().starts_with('W') {
            Severity::Warning
        } else {
            Severity::Error
        }
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A secondary label: another place in the source that explains the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    /// Where the problem is. `None` only for problems with the file as a whole (E001).
    pub span: Option<Span>,
    /// Text shown at the primary span in the terminal rendering.
    pub primary_label: Option<String>,
    pub labels: Vec<Label>,
    pub help: Option<String>,
}

impl Diagnostic {
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: code.severity(),
            message: message.into(),
            span: Some(span),
            primary_label: None,
            labels: Vec::new(),
            help: None,
        }
    }

    /// A problem with no place in the text, such as a file that cannot be read.
    pub fn whole_file(code: Code, message: impl Into<String>) -> Self {
        Diagnostic { span: None, ..Diagnostic::new(code, Span::default(), message) }
    }

    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label { span, message: message.into() });
        self
    }

    pub fn with_primary(mut self, message: impl Into<String>) -> Self {
        self.primary_label = Some(message.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A message's numbers as a person writes them: a number of more than 12 digits (a value of
/// 1e308 printed in full, or 1e-308 as a fraction) in exponent form with at most 6 significant
/// digits, `1e308`; every other number, and the text around it, as it is.
pub fn plain_numbers(text: &str) -> std::borrow::Cow<'_, str> {
    let b = text.as_bytes();
    let mut out = String::new();
    let (mut i, mut copied) = (0, 0);
    while i < b.len() {
        if !b[i].is_ascii_digit() || (i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
        let digits = b[start..i].iter().filter(|c| c.is_ascii_digit()).count();
        if digits <= 12 {
            continue;
        }
        let Ok(v) = text[start..i].parse::<f64>() else { continue };
        let e = format!("{v:.5e}");
        let (mantissa, exponent) = e.split_once('e').unwrap_or((&e, "0"));
        let mantissa =
            if mantissa.contains('.') { mantissa.trim_end_matches('0').trim_end_matches('.') } else { mantissa };
        out.push_str(&text[copied..start]);
        out.push_str(&format!("{mantissa}e{exponent}"));
        copied = i;
    }
    if copied == 0 {
        return std::borrow::Cow::Borrowed(text);
    }
    out.push_str(&text[copied..]);
    std::borrow::Cow::Owned(out)
}

impl Diagnostic {
    /// The diagnostic with every message's numbers made plain ([`plain_numbers`]): what the
    /// terminal, the JSON and the editor show.
    pub fn plain(&self) -> Diagnostic {
        self.map_texts(plain_numbers)
    }

    /// The diagnostic with `f` applied to every text it shows: message, help and labels.
    pub fn map_texts(&self, f: impl Fn(&str) -> std::borrow::Cow<'_, str>) -> Diagnostic {
        let mut d = self.clone();
        d.message = f(&d.message).into_owned();
        d.help = d.help.map(|h| f(&h).into_owned());
        d.primary_label = d.primary_label.map(|h| f(&h).into_owned());
        for l in &mut d.labels {
            l.message = f(&l.message).into_owned();
        }
        d
    }
}

/// Sorts diagnostics by position (file-level ones first), keeping the order of equal positions.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by_key(|d| d.span.map(|s| (s.start, s.end)));
}

#[cfg(test)]
mod plain_tests {
    use super::plain_numbers;

    #[test]
    fn huge_and_tiny_numbers_are_written_in_exponent_form_and_the_rest_is_kept() {
        let huge = format!("the target ({:.0}, 0, 100) mm", 1e308);
        assert_eq!(plain_numbers(&huge), "the target (1e308, 0, 100) mm");
        let tiny = format!("--duration {} s", 1e-308);
        assert_eq!(plain_numbers(&tiny), "--duration 1e-308 s");
        assert_eq!(plain_numbers("speed 12345678901234.5 mm/s"), "speed 1.23457e13 mm/s");
        for kept in ["line 12 at t = 3.25 s", "j2 = 36.98° (limits 42.5° … 125°)", "E305", "abc1234567890123"] {
            assert_eq!(plain_numbers(kept), kept);
        }
    }
}
