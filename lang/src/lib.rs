//! The `.arm` language: lexer, parser, checker and diagnostics.
//!
//! Each pass is a function from plain data to plain data, and every pass returns its
//! problems as [`diag::Diagnostic`] values with spans:
//! `text → lexer::lex → parser::parse → check::check`.

pub mod ast;
pub mod builtins;
pub mod check;
pub mod diag;
pub mod lexer;
pub mod parser;
pub mod source;
pub mod span;
pub mod types;
pub mod units;

pub use diag::{Code, Diagnostic, Severity};
pub use source::SourceFile;
pub use span::Span;

/// Everything the front end learns about one file.
#[derive(Debug)]
pub struct FrontEnd {
    pub program: ast::Program,
    pub checked: check::Checked,
    /// Lexing, parsing and checking diagnostics, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl FrontEnd {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }
}

/// Lexes, parses and checks a source text. `bad_utf8` is the offset of the first byte that was
/// not UTF-8, if any (see [`SourceFile::from_bytes`]): such a file gets one E100 there.
pub fn front_end(text: &str, bad_utf8: Option<usize>) -> FrontEnd {
    on_big_stack(|| front_end_here(text, bad_utf8))
}

fn front_end_here(text: &str, bad_utf8: Option<usize>) -> FrontEnd {
    if let Some(at) = bad_utf8 {
        // The bad byte shows as U+FFFD in the decoded text: cover that character.
        let d = Diagnostic::new(Code::E100, Span::new(at, at + '\u{FFFD}'.len_utf8()), "the file is not UTF-8 text")
            .with_help("save the program as UTF-8 text; binary files are not programs");
        return FrontEnd {
            program: ast::Program { name: None, robot: None, items: Vec::new() },
            checked: check::Checked::default(),
            diagnostics: vec![d],
        };
    }
    if let Some(at) = text.find('\0') {
        let d = Diagnostic::new(Code::E100, Span::new(at, at + 1), "the file contains a NUL byte: it is not a text file")
            .with_help("a program is plain UTF-8 text");
        return FrontEnd {
            program: ast::Program { name: None, robot: None, items: Vec::new() },
            checked: check::Checked::default(),
            diagnostics: vec![d],
        };
    }
    let lexed = lexer::lex(text);
    let parsed = parser::parse(text, &lexed);
    let (checked, check_diags) = check::check(&parsed.program);
    let mut diagnostics = parsed.diagnostics;
    diagnostics.extend(check_diags);
    diag::sort(&mut diagnostics);
    FrontEnd { program: parsed.program, checked, diagnostics }
}

/// Runs `f` on a thread with a large stack and waits for it. The passes recurse over
/// expressions, whose depth the lexer bounds (see [`lexer::MAX_NESTING`]); this keeps every
/// input within those bounds far from a stack overflow, in debug builds too.
pub fn on_big_stack<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .name("armc-front-end".into())
            .stack_size(256 << 20)
            .spawn_scoped(scope, f);
        match handle {
            Ok(h) => match h.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            },
            Err(e) => panic!("cannot start the front end's thread: {e}"),
        }
    })
}
