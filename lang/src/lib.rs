//! The `.arm` language: sources and spans, the lexer, the syntax tree and its parser, types and
//! units, the built-ins (one table), the checker, diagnostics as data, the evaluator and the
//! motion program it produces. The robot it runs against is an `armc_robot::Robot`, loaded
//! through the caller's file reader: this crate reads no file and prints nothing.
//!
//! Each pass is a function from plain data to plain data, and every pass returns its
//! problems as [`diag::Diagnostic`] values with spans:
//! `SourceFile → lexer::lex → parser::parse → check::check → eval::evaluate → MotionProgram`.
//! [`front_end`] runs the first three passes, [`compile`] all four against the chosen robot.

pub mod ast;
pub mod builtins;
pub mod check;
pub mod diag;
pub mod eval;
pub mod lexer;
pub mod motion;
pub mod nesting;
pub mod parser;
pub mod source;
pub mod span;
pub mod types;
pub mod units;

use armc_robot::{LoadError, ReadText, Robot};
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

/// Lexes, parses and checks a source file. A file that was not UTF-8 (see
/// [`SourceFile::bad_utf8`]) or holds a NUL byte gets one E100 and nothing else.
pub fn front_end(source: &SourceFile) -> FrontEnd {
    on_big_stack(|| front_end_here(source))
}

fn front_end_here(source: &SourceFile) -> FrontEnd {
    let text = source.text.as_str();
    if let Some(at) = source.bad_utf8() {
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
    if let Some(deep) = nesting::too_deep(&lexed) {
        // No syntax tree as deep as the input: the later passes may recurse over blocks.
        let mut diagnostics = lexed.diagnostics;
        diagnostics.push(deep);
        diag::sort(&mut diagnostics);
        return FrontEnd { program: ast::Program::default(), checked: check::Checked::default(), diagnostics };
    }
    let parsed = parser::parse(text, &lexed);
    let (checked, check_diags) = check::check(&parsed.program);
    let mut diagnostics = parsed.diagnostics;
    diagnostics.extend(check_diags);
    diagnostics.extend(bidi_controls(text));
    diag::sort(&mut diagnostics);
    FrontEnd { program: parsed.program, checked, diagnostics }
}

/// W101 at every bidirectional control character (in a string or a comment, the only places
/// the lexer lets one be): they can make a line show otherwise than it reads ("Trojan source").
fn bidi_controls(text: &str) -> Vec<Diagnostic> {
    let name = |c: char| match c {
        '\u{202A}' => Some("LEFT-TO-RIGHT EMBEDDING"),
        '\u{202B}' => Some("RIGHT-TO-LEFT EMBEDDING"),
        '\u{202C}' => Some("POP DIRECTIONAL FORMATTING"),
        '\u{202D}' => Some("LEFT-TO-RIGHT OVERRIDE"),
        '\u{202E}' => Some("RIGHT-TO-LEFT OVERRIDE"),
        '\u{2066}' => Some("LEFT-TO-RIGHT ISOLATE"),
        '\u{2067}' => Some("RIGHT-TO-LEFT ISOLATE"),
        '\u{2068}' => Some("FIRST STRONG ISOLATE"),
        '\u{2069}' => Some("POP DIRECTIONAL ISOLATE"),
        '\u{200E}' => Some("LEFT-TO-RIGHT MARK"),
        '\u{200F}' => Some("RIGHT-TO-LEFT MARK"),
        '\u{061C}' => Some("ARABIC LETTER MARK"),
        _ => None,
    };
    text.char_indices()
        .filter_map(|(i, c)| {
            let n = name(c)?;
            let d = Diagnostic::new(
                Code::W101,
                Span::new(i, i + c.len_utf8()),
                format!(
                    "a bidirectional control character, U+{:04X} {n}: the line may show otherwise than it reads",
                    c as u32
                ),
            )
            .with_help("remove it (editors and terminals reorder the text around it: the \"Trojan source\" trick)");
            Some(d)
        })
        .take(100)
        .collect()
}

/// Where the robot description comes from, in order of precedence, and how its files are read.
#[derive(Clone)]
pub struct RobotChoice {
    /// `--robot` on the command line: a built-in name or a `.toml` path.
    pub command_line: Option<String>,
    /// The folder of the program's file: `ROBOT "x.toml"` is relative to it.
    pub program_dir: Option<std::path::PathBuf>,
    /// Reads a description's file and the files it names: the caller's access to files (lang
    /// reads none itself). The default reads none: built-in descriptions only.
    pub read: ReadText,
}

impl Default for RobotChoice {
    fn default() -> RobotChoice {
        RobotChoice { command_line: None, program_dir: None, read: armc_robot::description::no_files() }
    }
}

impl std::fmt::Debug for RobotChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotChoice")
            .field("command_line", &self.command_line)
            .field("program_dir", &self.program_dir)
            .finish_non_exhaustive()
    }
}

/// A program taken as far through the pipeline as its errors allow.
pub struct Compiled {
    pub front: FrontEnd,
    pub robot: Option<Robot>,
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

/// Loads the robot description a program asks for: `--robot`, else its `ROBOT` statement, else
/// the default.
pub fn load_robot(program: &ast::Program, choice: &RobotChoice) -> Result<Robot, LoadError> {
    let (spec, base) = match (&choice.command_line, &program.robot) {
        (Some(s), _) => (s.as_str(), None),
        (None, Some((s, _))) => (s.as_str(), choice.program_dir.as_deref()),
        (None, None) => (armc_robot::description::DEFAULT, None),
    };
    Robot::load(spec, base, &choice.read)
}

/// A description that did not load as a diagnostic: E001 when its file cannot be read, E500
/// when it is unknown or invalid; at `span` (the `ROBOT` statement) if it came from there.
pub fn robot_diagnostic(e: &LoadError, span: Option<Span>) -> Diagnostic {
    let code = match e {
        LoadError::Io { .. } => Code::E001,
        LoadError::Invalid { .. } | LoadError::Unknown { .. } => Code::E500,
    };
    match span {
        Some(span) => Diagnostic::new(code, span, e.to_string()),
        None => Diagnostic::whole_file(code, e.to_string()),
    }
}

/// Lexes, parses, checks and evaluates a program against its robot.
pub fn compile(source: &SourceFile, choice: &RobotChoice, options: &eval::Options) -> Compiled {
    on_big_stack(|| {
        let front = front_end_here(source);
        let mut diagnostics = front.diagnostics.clone();
        let mut io_error = false;
        let robot = match load_robot(&front.program, choice) {
            Ok(r) => Some(r),
            Err(e) => {
                io_error = matches!(e, LoadError::Io { .. });
                // A ROBOT statement that chose the description is where its error belongs.
                let span = front.program.robot.as_ref().filter(|_| choice.command_line.is_none()).map(|(_, s)| *s);
                diagnostics.push(robot_diagnostic(&e, span));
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
