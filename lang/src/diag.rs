//! Diagnostics as plain values: a code, a message, a span, extra labels and a help line.
//! Passes return them; the command line renders them with miette or as JSON.

use crate::source::SourceFile;
use crate::span::Span;
use serde_json::{json, Map, Value};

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

/// The diagnostic codes of the language reference (§10). They are part of the interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Code {
    E001,
    E100,
    E101,
    E102,
    E103,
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
    E400,
    E401,
    E402,
    E403,
    E500,
    W100,
    W301,
    W303,
    W304,
    W305,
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
            E400 => "E400",
            E401 => "E401",
            E402 => "E402",
            E403 => "E403",
            E500 => "E500",
            W100 => "W100",
            W301 => "W301",
            W303 => "W303",
            W304 => "W304",
            W305 => "W305",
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

    /// The JSON object of language reference §10.
    pub fn to_json(&self, src: &SourceFile) -> Value {
        let mut o = Map::new();
        o.insert("severity".into(), json!(self.severity.as_str()));
        o.insert("code".into(), json!(self.code.as_str()));
        o.insert("message".into(), json!(self.message));
        if let Some(span) = self.span {
            let a = src.line_col(span.start);
            let b = src.line_col(span.end);
            o.insert("line".into(), json!(a.line));
            o.insert("column".into(), json!(a.column));
            o.insert("end_line".into(), json!(b.line));
            o.insert("end_column".into(), json!(b.column));
        }
        if !self.labels.is_empty() {
            let labels: Vec<Value> = self
                .labels
                .iter()
                .map(|l| {
                    let p = src.line_col(l.span.start);
                    json!({"line": p.line, "column": p.column, "message": l.message})
                })
                .collect();
            o.insert("labels".into(), Value::Array(labels));
        }
        if let Some(h) = &self.help {
            o.insert("help".into(), json!(h));
        }
        Value::Object(o)
    }

    /// Renders with miette's graphical handler: source snippet, labels, help.
    pub fn render(&self, src: &SourceFile, color: bool) -> String {
        use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteDiagnostic};
        let mut d = MietteDiagnostic::new(self.message.clone()).with_code(self.code.as_str()).with_severity(match self
            .severity
        {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
            Severity::Note => miette::Severity::Advice,
        });
        let mut labels = Vec::new();
        // A bare underline of the whole span would hide labels inside it: leave it out then.
        let covers_labels =
            |span: Span| self.labels.iter().any(|l| l.span.start >= span.start && l.span.end <= span.end);
        if let Some(span) = self.span.filter(|s| self.primary_label.is_some() || !covers_labels(*s)) {
            labels.push(LabeledSpan::new_primary_with_span(self.primary_label.clone(), (span.start, span.len())));
        }
        for l in &self.labels {
            labels.push(LabeledSpan::new_with_span(Some(l.message.clone()), (l.span.start, l.span.len())));
        }
        d = d.with_labels(labels);
        if let Some(h) = &self.help {
            d = d.with_help(h.clone());
        }
        let theme = if color { GraphicalTheme::unicode() } else { GraphicalTheme::unicode_nocolor() };
        let handler = GraphicalReportHandler::new_themed(theme).with_width(100);
        let named = miette::NamedSource::new(src.name.clone(), src.text.clone());
        let report = miette::Report::new(d).with_source_code(named);
        let mut out = String::new();
        match handler.render_report(&mut out, report.as_ref()) {
            Ok(()) => out,
            Err(_) => format!("{}[{}]: {}\n", self.severity.as_str(), self.code, self.message),
        }
    }
}

/// Sorts diagnostics by position (file-level ones first), keeping the order of equal positions.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by_key(|d| d.span.map(|s| (s.start, s.end)));
}
