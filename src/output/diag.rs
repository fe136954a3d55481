//! Diagnostics for people (miette's graphical rendering) and for tools (the JSON of
//! docs/language.md, 'JSON output').

use armc_lang::{Diagnostic, Severity, SourceFile, Span};
use serde_json::{json, Map, Value};

mod excerpt;
mod repeated;

use excerpt::Excerpt;
pub use repeated::{summarised, Shown, SHOWN_PER_CODE};

/// One diagnostic's JSON object (docs/language.md, 'JSON output').
pub fn to_json(d: &Diagnostic, src: &SourceFile) -> Value {
    let d = &d.plain();
    let mut o = Map::new();
    o.insert("severity".into(), json!(d.severity.as_str()));
    o.insert("code".into(), json!(d.code.as_str()));
    o.insert("message".into(), json!(d.message));
    if let Some(span) = d.span {
        let a = src.line_col(span.start);
        let b = src.line_col(span.end);
        o.insert("line".into(), json!(a.line));
        o.insert("column".into(), json!(a.column));
        o.insert("end_line".into(), json!(b.line));
        o.insert("end_column".into(), json!(b.column));
    }
    if !d.labels.is_empty() {
        let labels: Vec<Value> = d
            .labels
            .iter()
            .map(|l| {
                let p = src.line_col(l.span.start);
                json!({"line": p.line, "column": p.column, "message": l.message})
            })
            .collect();
        o.insert("labels".into(), Value::Array(labels));
    }
    if let Some(h) = &d.help {
        o.insert("help".into(), json!(h));
    }
    Value::Object(o)
}

/// Renders with miette's graphical handler: source snippet, labels, help. The source is read
/// only around the diagnostic's spans (see [`Excerpt`]): rendering many diagnostics of one file
/// costs time in proportion to their number, not to the number times the file's length.
pub fn render(d: &Diagnostic, src: &SourceFile, color: bool) -> String {
    Renderer::new(color).render(d, src)
}

/// Renders diagnostics for a terminal with one miette handler.
pub struct Renderer {
    handler: miette::GraphicalReportHandler,
}

impl Renderer {
    pub fn new(color: bool) -> Renderer {
        use miette::{GraphicalReportHandler, GraphicalTheme};
        let theme = if color { GraphicalTheme::unicode() } else { GraphicalTheme::unicode_nocolor() };
        Renderer { handler: GraphicalReportHandler::new_themed(theme).with_width(100) }
    }

    /// One diagnostic with its source snippet (control characters of the source shown as `?`;
    /// escape the messages first with [`for_terminal`]).
    pub fn render(&self, d: &Diagnostic, src: &SourceFile) -> String {
        use miette::{LabeledSpan, MietteDiagnostic};
        let severity = match d.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
            Severity::Note => miette::Severity::Advice,
        };
        let mut m = MietteDiagnostic::new(d.message.clone()).with_code(d.code.as_str()).with_severity(severity);
        let mut labels = Vec::new();
        // A bare underline of the whole span would hide labels inside it: leave it out then.
        let covers_labels = |span: Span| d.labels.iter().any(|l| l.span.start >= span.start && l.span.end <= span.end);
        if let Some(span) = d.span.filter(|s| d.primary_label.is_some() || !covers_labels(*s)) {
            labels.push(LabeledSpan::new_primary_with_span(d.primary_label.clone(), (span.start, span.len())));
        }
        for l in &d.labels {
            labels.push(LabeledSpan::new_with_span(Some(l.message.clone()), (l.span.start, l.span.len())));
        }
        let excerpt = Excerpt::new(src, labels.iter().map(|l| (l.offset(), l.offset() + l.len())));
        m = m.with_labels(labels);
        if let Some(h) = &d.help {
            m = m.with_help(h.clone());
        }
        let report = miette::Report::new(m).with_source_code(excerpt);
        let mut out = String::new();
        match self.handler.render_report(&mut out, report.as_ref()) {
            Ok(()) => out,
            Err(_) => format!("{}[{}]: {}\n", d.severity.as_str(), d.code, d.message),
        }
    }
}

/// A bidirectional control character (W101): a terminal would reorder the text around it.
pub fn is_bidi(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}')
}

/// Text for a terminal: control characters (C0 except line feed and tab, and DEL) are shown
/// escaped, `\u{1b}`, so that a string in a program cannot drive the terminal.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    let bad = |c: char| (c.is_ascii_control() && c != '\n' && c != '\t') || c == '\u{7f}' || is_bidi(c);
    if !text.contains(bad) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if bad(c) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// A diagnostic made safe for a terminal: its numbers plain (`Diagnostic::plain`), its messages
/// escaped (see [`escape_controls`]). The
/// source's control characters are replaced where it is shown (see [`Renderer::render`]).
pub fn for_terminal(d: &Diagnostic) -> Diagnostic {
    d.map_texts(|t| std::borrow::Cow::Owned(escape_controls(&armc_lang::diag::plain_numbers(t)).into_owned()))
}
