//! Compile-time evaluation (docs/language.md, 'How a program runs at compile time'): programs
//! are deterministic, so the compiler runs them, turning the checked tree into a
//! [`MotionProgram`], and checks every motion statement against the robot on the way
//! (E300–E304). E400–E403, and a failing `IK()`, stop evaluation; motion errors do not, so that
//! every bad statement is reported — once, for its first failing evaluation, with the loop
//! values and call chain there.
//!
//! Names are not looked up again: the evaluator follows what the checker resolved
//! ([`Checked`]): locals by slot, constants and routines by item, built-ins by [`Builtin`].
//! The files: `value` (values and their display), `interp` (statements and expressions),
//! `builtins` (the built-in functions), `lists` (indexing, element changes, LEN, REPEAT,
//! APPEND), `motion_check` (motion statements against the robot), `failures` (motion errors,
//! counted per place), `frame` (work-object frames).
//!
//! [`Builtin`]: crate::builtins::Builtin

mod builtins;
mod failures;
mod frame;
mod interp;
mod lists;
mod motion_check;
mod value;

pub use frame::{FrameUse, WorkFrame};
pub use lists::MAX_LIST_LEN;
pub use value::Value;

/// The crate's number formatter under its earlier name, for the planner and the command line.
use crate::ast::{Item, Program};
use crate::check::Checked;
use crate::diag::{Code, Diagnostic};
use crate::motion::{ContextNode, Frame, JointSpeed, Motion, MotionKind, MotionProgram};
use crate::source::SourceFile;
use crate::span::Span;
use armc_robot::kinematics::Point;
use armc_robot::Joints;
use armc_robot::Robot;
use failures::Failures;
use std::sync::Arc as Rc;

/// The default step budget (`--max-steps`).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;
/// A program makes at most this many motions (moves, waits, magnet switches, prints): beyond,
/// E401, so that an endless loop with a move ends with bounded memory: about 400 bytes a
/// motion with its context, so under 100 MB resident (at 1,000,000 it peaked at 326 MB, at
/// 200,000 at 92 MB); half again the largest programs benchmarked (100,000 moves).
pub const MAX_MOTIONS: usize = 150_000;
/// `main` runs at depth 1; a call that would reach this depth is E403.
pub const MAX_DEPTH: usize = 257;
/// Straight lines and arcs are checked at points no farther apart than this (mm).
pub const PATH_CHECK_STEP_MM: f64 = 0.5;

/// What evaluation produced: the motion program (complete only without errors) and every
/// diagnostic found on the way.
pub struct Evaluation {
    pub program: MotionProgram,
    pub diagnostics: Vec<Diagnostic>,
}

pub struct Options {
    pub max_steps: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options { max_steps: DEFAULT_MAX_STEPS }
    }
}

/// Evaluates a program that checked without errors, following what the checker resolved.
pub fn evaluate(
    program: &Program,
    checked: &Checked,
    robot: &Robot,
    source: &SourceFile,
    options: &Options,
) -> Evaluation {
    let home = robot.home.joints_deg;
    let routine_names = program
        .items
        .iter()
        .map(|item| match item {
            Item::Routine(r) => Some(Rc::from(r.name.name.as_str())),
            Item::Const(_) => None,
        })
        .collect();
    let mut ev = Evaluator {
        program,
        checked,
        source,
        robot,
        max_steps: options.max_steps,
        steps: 0,
        depth: 0,
        globals: vec![None; program.items.len()],
        routine_names,
        locals: Vec::new(),
        frame_base: 0,
        routine_name: Rc::from("main"),
        out: MotionProgram {
            robot: robot.clone(),
            motions: Vec::new(),
            contexts: vec![ContextNode { parent: 0, frame: Frame::Root }],
        },
        context: 0,
        kept: 0,
        state: MotionState {
            pos: robot.fk(home),
            joints: home,
            pos_ok: true,
            // The default TCP speed, never over the robot's own limit.
            v: DEFAULT_TCP_SPEED_MM_S.min(robot.motion.max_tcp_speed_mm_s),
            vj: JointSpeed::Fraction(0.5),
            acc: 1.0,
        },
        failures: Failures::default(),
    };
    let fatal = ev.run().err();
    let mut diagnostics = std::mem::take(&mut ev.failures).into_diagnostics();
    diagnostics.extend(fatal.map(|Stop(d)| *d));
    crate::diag::sort(&mut diagnostics);
    Evaluation { program: ev.out, diagnostics }
}

/// An error that stops evaluation.
struct Stop(Box<Diagnostic>);

type R<T> = Result<T, Stop>;

/// How a statement ended.
enum Flow {
    Normal,
    Break,
    Continue,
    Return(Option<Value>),
}

/// The TCP speed of a MOVL or MOVC without V= before any SPEED (clamped to the robot's limit).
pub const DEFAULT_TCP_SPEED_MM_S: f64 = 100.0;

struct MotionState {
    /// The programmed target of the last move (CURPOS), and its joints.
    pos: Point,
    joints: Joints,
    /// False when the last target could not be reached: paths from it are not checked.
    pos_ok: bool,
    v: f64,
    vj: JointSpeed,
    acc: f64,
}

struct Evaluator<'p> {
    program: &'p Program,
    checked: &'p Checked,
    source: &'p SourceFile,
    robot: &'p Robot,
    max_steps: u64,
    steps: u64,
    depth: usize,
    /// By item: the value of each top-level constant, once computed.
    globals: Vec<Option<Value>>,
    /// By item: each routine's name, shared by every frame that mentions it.
    routine_names: Vec<Option<Rc<str>>>,
    /// Locals of every active routine by slot; the current routine's start at `frame_base`.
    locals: Vec<Value>,
    frame_base: usize,
    routine_name: Rc<str>,
    out: MotionProgram,
    context: u32,
    /// The highest context a motion refers to: nodes above it that were left again are dropped,
    /// so a loop that emits nothing runs in constant memory.
    kept: u32,
    state: MotionState,
    failures: Failures,
}

fn stop(code: Code, span: Span, msg: impl Into<String>) -> Stop {
    Stop(Box::new(Diagnostic::new(code, span, msg)))
}

impl Evaluator<'_> {
    fn line(&self, span: Span) -> usize {
        self.source.line_of(span.start)
    }

    fn step(&mut self, span: Span) -> R<()> {
        self.steps += 1;

        if self.steps > self.max_steps {
            let d = Diagnostic::new(
                Code::E401,
                span,
                format!("the program ran more than {} steps without finishing", self.max_steps),
            )
            .with_help("is a loop missing its exit? A longer program can raise the budget with --max-steps");
            return Err(Stop(Box::new(self.with_context(d))));
        }
        Ok(())
    }

    fn with_context(&self, mut d: Diagnostic) -> Diagnostic {
        let ctx = self.out.context_text(self.context);
        if !ctx.is_empty() {
            d.message = format!("{} ({ctx})", d.message);
        }
        d
    }

    fn push_context(&mut self, frame: Frame) -> u32 {
        let saved = self.context;
        self.out.contexts.push(ContextNode { parent: saved, frame });
        self.context = (self.out.contexts.len() - 1) as u32;
        saved
    }

    /// Leaves the current context for `saved`, its parent; drops the nodes no motion refers to.
    fn pop_context(&mut self, saved: u32) {
        let left = self.context as usize;
        self.context = saved;
        self.out.contexts.truncate(left.max(self.kept as usize + 1));
    }

    /// Records a motion error of a statement: the first one in full, later ones as a count.
    fn fail(&mut self, d: Diagnostic) {
        if !self.failures.count_again(&d) {
            let d = self.with_context(d);
            self.failures.first(d);
        }
    }

    fn emit(&mut self, kind: MotionKind, span: Span) -> R<()> {
        if self.out.motions.len() >= MAX_MOTIONS {
            let d = Diagnostic::new(Code::E401, span, format!("the program made more than {MAX_MOTIONS} motions"))
                .with_help("is a loop with a move missing its exit? Split a longer job into several programs");
            return Err(Stop(Box::new(self.with_context(d))));
        }
        self.kept = self.kept.max(self.context);
        self.out.motions.push(Motion { kind, span, line: self.source.line_of(span.start), context: self.context });
        Ok(())
    }

    /// Stops evaluation at something the checker rules out: a bug in armc, not in the program.
    fn internal(&self, span: Span, what: &str) -> Stop {
        let d = Diagnostic::new(Code::E402, span, format!("internal error: {what}"))
            .with_help("the checker should have refused this; please report it with the program");
        Stop(Box::new(self.with_context(d)))
    }
}

impl Stop {
    fn into_context(self, ev: &Evaluator<'_>) -> Stop {
        Stop(Box::new(ev.with_context(*self.0)))
    }
}
