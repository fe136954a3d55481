//! The `.arm` language: lexer, parser, checker and diagnostics.
//!
//! Each pass is a function from plain data to plain data, and every pass returns its
//! problems as [`diag::Diagnostic`] values with spans:
//! `text → lexer::lex → parser::parse → check::check`.

pub mod ast;
pub mod builtins;
pub mod check;
pub mod diag;
pub mod eval;
pub mod fmt;
pub mod geometry;
pub mod kinematics;
pub mod lexer;
pub mod motion;
pub mod parser;
pub mod robot;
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
        return FrontEnd { program: ast::Program::default(), checked: check::Checked::default(), diagnostics: vec![d] };
    }
    if let Some(at) = text.find('\0') {
        let d =
            Diagnostic::new(Code::E100, Span::new(at, at + 1), "the file contains a NUL byte: it is not a text file")
                .with_help("a program is plain UTF-8 text");
        return FrontEnd { program: ast::Program::default(), checked: check::Checked::default(), diagnostics: vec![d] };
    }
    let lexed = lexer::lex(text);
    let parsed = parser::parse(text, &lexed);
    let (checked, check_diags) = check::check(&parsed.program);
    let mut diagnostics = parsed.diagnostics;
    diagnostics.extend(check_diags);
    diag::sort(&mut diagnostics);
    FrontEnd { program: parsed.program, checked, diagnostics }
}

/// Where the robot description comes from, in order of precedence.
#[derive(Clone, Debug, Default)]
pub struct RobotChoice {
    /// `--robot` on the command line: a built-in name or a `.toml` path.
    pub command_line: Option<String>,
    /// The folder of the program's file: `ROBOT "x.toml"` is relative to it.
    pub program_dir: Option<std::path::PathBuf>,
}

/// A program taken as far through the pipeline as its errors allow.
pub struct Compiled {
    pub front: FrontEnd,
    pub robot: Option<robot::Robot>,
    /// Present when the front end found no errors and the robot description loaded.
    pub evaluation: Option<eval::Evaluation>,
    /// Every diagnostic of every pass, in source order.
    pub diagnostics: Vec<Diagnostic>,
    /// A file could not be read (E001): the exit status is 2.
    pub io_error: bool,
}

impl Compiled {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }

    /// The motion program, if the whole program is free of errors.
    pub fn motion_program(&self) -> Option<&motion::MotionProgram> {
        if self.has_errors() {
            return None;
        }
        self.evaluation.as_ref().map(|e| &e.program)
    }
}

/// Loads the robot description a program asks for (E001 / E500 on failure).
/// On failure: the diagnostic, and whether it is an I/O error (exit status 2).
pub fn load_robot(program: &ast::Program, choice: &RobotChoice) -> Result<robot::Robot, Box<(Diagnostic, bool)>> {
    let (spec, span, base) = match (&choice.command_line, &program.robot) {
        (Some(s), _) => (s.clone(), None, None),
        (None, Some((s, span))) => (s.clone(), Some(*span), choice.program_dir.as_deref()),
        (None, None) => (robot::DEFAULT.to_string(), None, None),
    };
    robot::Robot::load(&spec, base).map_err(|e| {
        let (code, io) = match e {
            robot::LoadError::Io { .. } => (Code::E001, true),
            _ => (Code::E500, false),
        };
        let d = match span {
            Some(span) => Diagnostic::new(code, span, e.to_string()),
            None => Diagnostic::whole_file(code, e.to_string()),
        };
        Box::new((d, io))
    })
}

/// Lexes, parses, checks and evaluates a program against its robot.
pub fn compile(
    text: &str,
    bad_utf8: Option<usize>,
    source: &SourceFile,
    choice: &RobotChoice,
    options: &eval::Options,
) -> Compiled {
    on_big_stack(|| {
        let front = front_end_here(text, bad_utf8);
        let mut diagnostics = front.diagnostics.clone();
        let mut io_error = false;
        let robot = match load_robot(&front.program, choice) {
            Ok(r) => Some(r),
            Err(e) => {
                let (d, io) = *e;
                io_error = io;
                diagnostics.push(d);
                None
            }
        };
        let evaluation = match &robot {
            Some(r) if !front.has_errors() => {
                let ev = eval::evaluate(&front.program, &front.checked, r, source, options);
                diagnostics.extend(ev.diagnostics.iter().cloned());
                Some(ev)
            }
            _ => None,
        };
        diag::sort(&mut diagnostics);
        Compiled { front, robot, evaluation, diagnostics, io_error }
    })
}

/// Runs `f` on a thread with a large stack and waits for it. The passes recurse over
/// expressions, whose depth the lexer bounds (see [`lexer::MAX_NESTING`]); this keeps every
/// input within those bounds far from a stack overflow, in debug builds too.
pub fn on_big_stack<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    std::thread::scope(|scope| {
        let handle =
            std::thread::Builder::new().name("armc-front-end".into()).stack_size(256 << 20).spawn_scoped(scope, f);
        match handle {
            Ok(h) => match h.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            },
            Err(e) => panic!("cannot start the front end's thread: {e}"),
        }
    })
}
