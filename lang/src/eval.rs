//! Compile-time evaluation (language reference §7): programs are deterministic, so the compiler
//! runs them, turning the checked tree into a [`MotionProgram`], and checks every motion
//! statement against the robot on the way (E300–E304). E400–E403, and a failing `IK()`, stop
//! evaluation; motion errors do not, so that every bad statement is reported — once, for its
//! first failing evaluation, with the loop values and call chain there.

use crate::ast::*;
use crate::diag::{Code, Diagnostic};
use crate::geometry::{self, Arc, Degenerate};
use crate::kinematics::{IkError, Joints, Point};
use crate::motion::*;
use crate::robot::Robot;
use crate::source::SourceFile;
use crate::span::Span;
use crate::units::{Dim, Unit};
use std::collections::HashMap;
use std::sync::Arc as Rc;

/// The default step budget (`--max-steps`).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;
/// `main` runs at depth 1; a call that would reach this depth is E403.
pub const MAX_DEPTH: usize = 257;
/// Straight lines and arcs are checked at points no farther apart than this (mm).
pub const PATH_CHECK_STEP_MM: f64 = 0.5;
/// Relative tolerance of `=` and `<>` on quantities.
const EQ_TOLERANCE: f64 = 1e-9;

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Q(f64, Dim),
    Pct(f64),
    Bool(bool),
    Str(Rc<str>),
    Pose(Point),
    Joints(Joints),
}

/// The crate's number formatter under its earlier name, for the planner and the command line.
pub use crate::fmt::number as fmt_number;

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Q(v, d) if *d == Dim::NUMBER => write!(f, "{}", fmt_number(*v)),
            Value::Q(v, d) => write!(f, "{}{}", fmt_number(*v), d.unit_text()),
            Value::Pct(v) => write!(f, "{}%", fmt_number(v * 100.0)),
            Value::Bool(b) => f.write_str(if *b { "TRUE" } else { "FALSE" }),
            Value::Str(s) => f.write_str(s),
            Value::Pose(p) => write!(f, "POSE({}mm, {}mm, {}mm)", fmt_number(p[0]), fmt_number(p[1]), fmt_number(p[2])),
            Value::Joints(j) => {
                write!(f, "JOINTS({}deg, {}deg, {}deg)", fmt_number(j[0]), fmt_number(j[1]), fmt_number(j[2]))
            }
        }
    }
}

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

/// Evaluates a program that checked without errors.
pub fn evaluate(
    program: &Program,
    checked: &crate::check::Checked,
    robot: &Robot,
    source: &SourceFile,
    options: &Options,
) -> Evaluation {
    let home = robot.home.joints_deg;
    let mut ev = Evaluator {
        program,
        source,
        robot,
        max_steps: options.max_steps,
        steps: 0,
        depth: 0,
        globals: HashMap::new(),
        routines: HashMap::new(),
        routine_names: HashMap::new(),
        locals: Vec::new(),
        frame_base: 0,
        routine_name: Rc::from("main"),
        out: MotionProgram {
            robot: robot.clone(),
            motions: Vec::new(),
            contexts: vec![ContextNode { parent: 0, frame: Frame::Root }],
        },
        context: 0,
        state: MotionState {
            pos: robot.fk(home),
            joints: home,
            pos_ok: true,
            v: 100.0,
            vj: JointSpeed::Fraction(0.5),
            acc: 1.0,
        },
        failures: HashMap::new(),
        failure_order: Vec::new(),
        fatal: None,
    };
    for item in &program.items {
        if let Item::Routine(r) = item {
            ev.routines.insert(r.name.name.as_str(), r);
            ev.routine_names.insert(r.name.name.as_str(), Rc::from(r.name.name.as_str()));
        }
    }
    let result = ev.run(checked);
    if let Err(Stop(d)) = result {
        ev.fatal = Some(*d);
    }
    let mut diagnostics = Vec::new();
    for key in &ev.failure_order {
        let (d, others) = &ev.failures[key];
        let mut d = d.clone();
        if *others > 0 {
            let note = format!(
                "{others} other evaluation{} of this statement also failed",
                if *others == 1 { "" } else { "s" }
            );
            d.help = Some(match d.help {
                Some(h) => format!("{h}; {note}"),
                None => note,
            });
        }
        diagnostics.push(d);
    }
    diagnostics.extend(ev.fatal.take());
    crate::diag::sort(&mut diagnostics);
    Evaluation { program: ev.out, diagnostics }
}

/// An error that stops evaluation.
struct Stop(Box<Diagnostic>);

type R<T> = Result<T, Stop>;

enum Flow {
    Normal,
    Break,
    Continue,
    Return(Option<Value>),
}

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
    source: &'p SourceFile,
    robot: &'p Robot,
    max_steps: u64,
    steps: u64,
    depth: usize,
    globals: HashMap<&'p str, Value>,
    routines: HashMap<&'p str, &'p Routine>,
    /// Routine names, shared by every frame that mentions them.
    routine_names: HashMap<&'p str, Rc<str>>,
    /// Locals of every active routine; the current one's start at `frame_base`.
    locals: Vec<(&'p str, Value)>,
    frame_base: usize,
    routine_name: Rc<str>,
    out: MotionProgram,
    context: u32,
    state: MotionState,
    /// Motion errors by where they are (a statement, or the value in it that is wrong): the
    /// first diagnostic and how many later evaluations failed there too.
    failures: HashMap<(usize, usize), (Diagnostic, u64)>,
    failure_order: Vec<(usize, usize)>,
    fatal: Option<Diagnostic>,
}

fn stop(code: Code, span: Span, msg: impl Into<String>) -> Stop {
    Stop(Box::new(Diagnostic::new(code, span, msg)))
}

impl<'p> Evaluator<'p> {
    fn line(&self, span: Span) -> usize {
        self.source.line_of(span.start)
    }

    fn run(&mut self, checked: &crate::check::Checked) -> R<()> {
        let program = self.program;
        // Constants are evaluated like main: at depth 1, named in call chains.
        self.depth = 1;
        for &i in &checked.const_order {
            if let Item::Const(c) = &program.items[i] {
                self.routine_name = Rc::from(format!("CONST {}", c.name.name).as_str());
                let v = self.expr(&c.value)?;
                self.globals.insert(c.name.name.as_str(), v);
            }
        }
        self.routine_name = Rc::from("main");
        let Some(main) = self.routines.get("main").copied() else { return Ok(()) };
        self.block(&main.body)?;
        Ok(())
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

    /// Records a motion error of a statement: the first one in full, later ones as a count.
    fn fail(&mut self, d: Diagnostic) {
        let key = d.span.map(|s| (s.start, s.end)).unwrap_or((0, 0));
        if let Some(entry) = self.failures.get_mut(&key) {
            entry.1 += 1;
            return;
        }
        let d = self.with_context(d);
        self.failure_order.push(key);
        self.failures.insert(key, (d, 0));
    }

    fn emit(&mut self, kind: MotionKind, span: Span) {
        self.out.motions.push(Motion { kind, span, context: self.context });
    }

    // ---- statements ---------------------------------------------------------------------

    fn block(&mut self, stmts: &'p [Stmt]) -> R<Flow> {
        let mark = self.locals.len();
        let mut flow = Flow::Normal;
        for s in stmts {
            self.step(s.span)?;
            flow = self.stmt(s)?;
            if !matches!(flow, Flow::Normal) {
                break;
            }
        }
        self.locals.truncate(mark);
        Ok(flow)
    }

    fn set_local(&mut self, name: &str, v: Value) {
        if let Some(slot) = self.locals[self.frame_base..].iter_mut().rev().find(|(n, _)| *n == name) {
            slot.1 = v;
        }
    }

    fn stmt(&mut self, s: &'p Stmt) -> R<Flow> {
        match &s.kind {
            StmtKind::Const(c) => {
                let v = self.expr(&c.value)?;
                self.locals.push((c.name.name.as_str(), v));
            }
            StmtKind::Var { name, value, .. } => {
                let v = self.expr(value)?;
                self.locals.push((name.name.as_str(), v));
            }
            StmtKind::Assign { target, value } => {
                let v = self.expr(value)?;
                self.set_local(&target.name, v);
            }
            StmtKind::Call { name, args } => {
                self.call_routine(name, args, s.span)?;
            }
            StmtKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    if self.truth(cond)? {
                        return self.block(body);
                    }
                }
                if let Some(body) = otherwise {
                    return self.block(body);
                }
            }
            StmtKind::While { cond, body } => return self.looping(s, "WHILE", Some(cond), body),
            StmtKind::Loop { body } => return self.looping(s, "LOOP", None, body),
            StmtKind::For { var, from, to, step, body } => {
                return self.for_loop(s, var, from, to, step.as_deref(), body)
            }
            StmtKind::Break => return Ok(Flow::Break),
            StmtKind::Continue => return Ok(Flow::Continue),
            StmtKind::Return(v) => {
                let v = match v {
                    Some(e) => Some(self.expr(e)?),
                    None => None,
                };
                return Ok(Flow::Return(v));
            }
            StmtKind::Move(m) => self.motion(m, s.span)?,
            StmtKind::Speed(e) => {
                let v = self.expr(e)?;
                match v {
                    Value::Q(x, d) if d == Dim::SPEED => {
                        if self.check_tcp_speed(x, e.span) {
                            self.state.v = x;
                        }
                    }
                    other => {
                        if let Some(j) = self.joint_speed(&other, e.span) {
                            self.state.vj = j;
                        }
                    }
                }
            }
            StmtKind::Accel(e) => {
                if let Value::Pct(p) = self.expr(e)? {
                    if self.check_fraction(p, e.span, "ACCEL") {
                        self.state.acc = p;
                    }
                }
            }
            StmtKind::Magnet(on) => self.emit(MotionKind::Magnet(*on), s.span),
            StmtKind::Wait(e) => {
                if let Value::Q(t, _) = self.expr(e)? {
                    if t < 0.0 {
                        self.fail(
                            Diagnostic::new(Code::E303, e.span, format!("WAIT {}s is negative", fmt_number(t)))
                                .with_help("a wait must be 0s or longer"),
                        );
                    } else {
                        self.emit(MotionKind::Wait(t), s.span);
                    }
                }
            }
            StmtKind::Print(values) => {
                let mut parts = Vec::with_capacity(values.len());
                for v in values {
                    parts.push(self.expr(v)?.to_string());
                }
                self.emit(MotionKind::Print(parts.join(" ")), s.span);
            }
            StmtKind::Assert { cond, message } => {
                if !self.truth(cond)? {
                    let text = match message {
                        Some(m) => format!("assertion failed: {}", self.expr(m)?),
                        None => "assertion failed".to_string(),
                    };
                    let d = Diagnostic::new(Code::E400, s.span, text).with_label(cond.span, "this is FALSE");
                    return Err(Stop(Box::new(self.with_context(d))));
                }
            }
            StmtKind::Broken => {}
        }
        Ok(Flow::Normal)
    }

    fn looping(&mut self, s: &'p Stmt, keyword: &'static str, cond: Option<&'p Expr>, body: &'p [Stmt]) -> R<Flow> {
        let line = self.line(s.span);
        let mut pass = 0u64;
        loop {
            if let Some(c) = cond {
                self.step(c.span)?;
                if !self.truth(c)? {
                    return Ok(Flow::Normal);
                }
            }
            pass += 1;
            let saved = self.push_context(Frame::Iteration { keyword, var: None, pass, line });
            let flow = self.block(body);
            self.context = saved;
            match flow? {
                Flow::Break => return Ok(Flow::Normal),
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Normal | Flow::Continue => {}
            }
            if cond.is_none() {
                // A LOOP without a condition still costs a step per pass, so an endless one
                // ends in E401 rather than a hang.
                self.step(s.span)?;
            }
        }
    }

    fn for_loop(
        &mut self,
        s: &'p Stmt,
        var: &'p Ident,
        from: &'p Expr,
        to: &'p Expr,
        step: Option<&'p Expr>,
        body: &'p [Stmt],
    ) -> R<Flow> {
        let a = self.expr(from)?;
        let template = a.clone();
        let b = self.expr(to)?;
        let st = match step {
            Some(e) => self.expr(e)?,
            None => Value::Q(1.0, Dim::NUMBER),
        };
        type Make = fn(f64, &Value) -> Value;
        let (make, a, b, st): (Make, f64, f64, f64) = match (&a, &b, &st) {
            (Value::Q(a, _), Value::Q(b, _), Value::Q(s, _)) => (
                |x, t| match t {
                    Value::Q(_, d) => Value::Q(x, *d),
                    _ => Value::Q(x, Dim::NUMBER),
                },
                *a,
                *b,
                *s,
            ),
            (Value::Pct(a), Value::Pct(b), Value::Pct(s)) => (|x, _| Value::Pct(x), *a, *b, *s),
            _ => return Ok(Flow::Normal),
        };
        if st == 0.0 {
            let span = step.map(|e| e.span).unwrap_or(s.span);
            return Err(stop(Code::E402, span, "FOR with STEP 0 would never end"));
        }
        let line = self.line(s.span);
        let var_name: Rc<str> = Rc::from(var.name.as_str());
        let tol = 1e-9 * st.abs();
        let mut k = 0u64;
        loop {
            let i = a + (k as f64) * st;
            self.step(s.span)?;
            let go_on = if st > 0.0 { i <= b + tol } else { i >= b - tol };
            if !go_on {
                return Ok(Flow::Normal);
            }
            let value = make(i, &template);
            let shown = LoopValue {
                value: i,
                dim: match &value {
                    Value::Q(_, d) => Some(*d),
                    _ => None,
                },
            };
            let saved = self.push_context(Frame::Iteration {
                keyword: "FOR",
                var: Some((var_name.clone(), shown)),
                pass: k + 1,
                line,
            });
            self.locals.push((var.name.as_str(), value));
            let flow = self.block(body);
            self.locals.pop();
            self.context = saved;
            match flow? {
                Flow::Break => return Ok(Flow::Normal),
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Normal | Flow::Continue => {}
            }
            k += 1;
        }
    }

    /// Calls a user routine; returns its value for a FUNC.
    fn call_routine(&mut self, name: &Ident, args: &'p [Expr], span: Span) -> R<Option<Value>> {
        let Some(r) = self.routines.get(name.name.as_str()).copied() else { return Ok(None) };
        let mut values = Vec::with_capacity(args.len());
        for a in args {
            values.push(self.expr(a)?);
        }
        if self.depth + 1 >= MAX_DEPTH {
            let d = Diagnostic::new(
                Code::E403,
                span,
                format!("calling `{}` here goes deeper than {} nested calls", name.name, MAX_DEPTH - 1),
            )
            .with_help("a recursion without an end? Routines may nest at most 256 calls deep");
            return Err(Stop(Box::new(self.with_context(d))));
        }
        let line = self.line(span);
        let callee: Rc<str> =
            self.routine_names.get(r.name.name.as_str()).cloned().unwrap_or_else(|| Rc::from(r.name.name.as_str()));
        let caller = std::mem::replace(&mut self.routine_name, callee.clone());
        let saved_ctx = self.push_context(Frame::Call { routine: callee, caller: caller.clone(), line });
        let saved_base = self.frame_base;
        let mark = self.locals.len();
        self.frame_base = mark;
        for (p, v) in r.params.iter().zip(values) {
            self.locals.push((p.name.name.as_str(), v));
        }
        self.depth += 1;
        let flow = self.block(&r.body);
        self.depth -= 1;
        self.locals.truncate(mark);
        self.frame_base = saved_base;
        self.context = saved_ctx;
        self.routine_name = caller;
        match flow? {
            Flow::Return(v) => Ok(v),
            _ => Ok(None),
        }
    }

    // ---- motion -------------------------------------------------------------------------

    fn check_fraction(&mut self, p: f64, span: Span, what: &str) -> bool {
        if p > 0.0 && p <= 1.0 + 1e-12 {
            return true;
        }
        self.fail(
            Diagnostic::new(Code::E303, span, format!("{what} {}% is out of range", fmt_number(p * 100.0)))
                .with_help("it must be above 0% and at most 100%"),
        );
        false
    }

    fn check_tcp_speed(&mut self, v: f64, span: Span) -> bool {
        let max = self.robot.motion.max_tcp_speed_mm_s;
        if v > 0.0 && v <= max + 1e-9 {
            return true;
        }
        let msg = if v <= 0.0 {
            format!("a speed of {}mm/s does not move the robot", fmt_number(v))
        } else {
            format!("speed {}mm/s is over the robot's TCP limit of {}mm/s", fmt_number(v), fmt_number(max))
        };
        self.fail(
            Diagnostic::new(Code::E303, span, msg)
                .with_help(format!("TCP speeds must lie in (0, {}] mm/s", fmt_number(max))),
        );
        false
    }

    fn joint_speed(&mut self, v: &Value, span: Span) -> Option<JointSpeed> {
        match v {
            Value::Pct(p) => self.check_fraction(*p, span, "VJ").then_some(JointSpeed::Fraction(*p)),
            Value::Q(x, _) => {
                let max = self.robot.motion.max_speed_deg_s.iter().copied().fold(0.0, f64::max);
                if *x > 0.0 && *x <= max + 1e-9 {
                    Some(JointSpeed::Cap(*x))
                } else {
                    self.fail(
                        Diagnostic::new(
                            Code::E303,
                            span,
                            format!("joint speed {}deg/s is out of range", fmt_number(*x)),
                        )
                        .with_help(format!("it must lie in (0, {}] deg/s, the fastest joint's limit", fmt_number(max))),
                    );
                    None
                }
            }
            _ => None,
        }
    }

    /// The joints and position of a target, or the reason it cannot be reached (reported).
    fn resolve_target(&mut self, v: &Value, span: Span, stmt: Span, what: &str) -> Option<(Point, Joints)> {
        match v {
            Value::Pose(p) => match self.robot.ik(*p) {
                Ok(q) => Some((*p, q)),
                Err(e) => {
                    self.fail(reach_error(e, stmt, span, what, *p));
                    None
                }
            },
            Value::Joints(q) => match self.robot.check_limits(*q) {
                Ok(()) => Some((self.robot.fk(*q), *q)),
                Err(b) => {
                    self.fail(
                        Diagnostic::new(Code::E301, stmt, format!("{what} breaks a limit: {}", b.describe()))
                            .with_label(span, format!("{what} {v}")),
                    );
                    None
                }
            },
            _ => None,
        }
    }

    fn motion(&mut self, m: &'p Move, span: Span) -> R<()> {
        let via = match &m.via {
            Some(e) => Some((self.expr(e)?, e.span)),
            None => None,
        };
        let target = self.expr(&m.target)?;
        let mut ok = true;
        let mut tcp_speed = self.state.v;
        let mut joint_speed = self.state.vj;
        if let Some(e) = &m.speed {
            let v = self.expr(e)?;
            if m.kind == MoveKind::Joint {
                match self.joint_speed(&v, e.span) {
                    Some(j) => joint_speed = j,
                    None => ok = false,
                }
            } else if let Value::Q(x, _) = v {
                ok &= self.check_tcp_speed(x, e.span);
                tcp_speed = x;
            }
        }
        let mut acc = self.state.acc;
        if let Some(e) = &m.acc {
            if let Value::Pct(p) = self.expr(e)? {
                ok &= self.check_fraction(p, e.span, "ACC");
                acc = p;
            }
        }
        let zone = match &m.zone {
            Some(Zone::Radius(e)) => match self.expr(e)? {
                Value::Q(z, _) if z < 0.0 => {
                    self.fail(
                        Diagnostic::new(Code::E303, e.span, format!("ZONE {}mm is negative", fmt_number(z)))
                            .with_help("a zone is a radius: 0mm or more (or FINE)"),
                    );
                    ok = false;
                    None
                }
                Value::Q(z, _) => Some(z),
                _ => None,
            },
            _ => None,
        };
        let via_resolved = match &via {
            Some((v, vspan)) => {
                let r = self.resolve_target(v, *vspan, span, "the via point");
                ok &= r.is_some();
                r
            }
            None => None,
        };
        let resolved = self.resolve_target(&target, m.target.span, span, "the target");
        let start = self.state.pos;
        let start_joints = self.state.joints;
        let start_ok = self.state.pos_ok;
        let Some((point, joints)) = resolved else {
            // CURPOS() is the programmed target even when it cannot be reached.
            match target {
                Value::Pose(p) => self.state.pos = p,
                Value::Joints(q) => self.state.pos = self.robot.fk(q),
                _ => {}
            }
            self.state.pos_ok = false;
            return Ok(());
        };
        self.state.pos = point;
        self.state.joints = joints;
        self.state.pos_ok = true;
        if m.kind == MoveKind::Circular {
            if let Some((vp, _)) = via_resolved {
                match Arc::through(start, vp, point) {
                    Ok(arc) => {
                        if start_ok && ok {
                            ok &= self.check_path(span, |t| arc.at(t), arc.length());
                        }
                    }
                    Err(d) => {
                        let names = ["the start", "the via point", "the target"];
                        let why = match d {
                            Degenerate::Coincide(i, j) => format!("{} and {} coincide", names[i], names[j]),
                            Degenerate::Collinear { by_mm } if by_mm < 0.001 => {
                                "the via point lies on the line from the start to the target".to_string()
                            }
                            Degenerate::Collinear { by_mm } => {
                                format!("the via point is only {by_mm:.3} mm off the line from the start to the target")
                            }
                        };
                        self.fail(
                            Diagnostic::new(Code::E304, span, format!("MOVC makes no arc: {why}"))
                                .with_help("three points within 0.01 mm of one line, or two within 0.01 mm of each other, define no circle; use MOVL"),
                        );
                        ok = false;
                    }
                }
            }
        } else if m.kind == MoveKind::Linear && start_ok && ok {
            let len = geometry::dist(start, point);
            ok &= self.check_path(span, |t| geometry::lerp(start, point, t), len);
        }
        if !ok {
            return Ok(());
        }
        let cmd = MoveCmd {
            kind: m.kind,
            start,
            start_joints,
            via: via_resolved.map(|(p, _)| p),
            target: point,
            target_joints: joints,
            tcp_speed,
            joint_speed,
            acc,
            zone,
        };
        self.emit(MotionKind::Move(Box::new(cmd)), span);
        Ok(())
    }

    /// Checks points along a path no more than [`PATH_CHECK_STEP_MM`] apart (E302).
    fn check_path(&mut self, span: Span, at: impl Fn(f64) -> Point, length: f64) -> bool {
        let n = (length / PATH_CHECK_STEP_MM).ceil().max(1.0) as usize;
        let reach = crate::kinematics::ReachCheck::new(self.robot);
        for k in 1..n {
            let t = k as f64 / n as f64;
            let p = at(t);
            if reach.reachable(p) {
                continue;
            }
            if let Err(e) = self.robot.ik(p) {
                self.fail(
                    Diagnostic::new(
                        Code::E302,
                        span,
                        format!(
                            "the path leaves the workspace at ({:.1}, {:.1}, {:.1}) mm, {:.3} of the way: {}",
                            p[0],
                            p[1],
                            p[2],
                            t,
                            e.describe()
                        ),
                    )
                    .with_help("add an intermediate point, or use MOVJ, which moves in joint space"),
                );
                return false;
            }
        }
        true
    }

    // ---- expressions --------------------------------------------------------------------

    fn truth(&mut self, e: &'p Expr) -> R<bool> {
        Ok(matches!(self.expr(e)?, Value::Bool(true)))
    }

    fn lookup(&self, name: &str) -> Option<Value> {
        if let Some((_, v)) = self.locals[self.frame_base..].iter().rev().find(|(n, _)| *n == name) {
            return Some(v.clone());
        }
        if let Some(v) = self.globals.get(name) {
            return Some(v.clone());
        }
        (name == "home").then_some(Value::Joints(self.robot.home.joints_deg))
    }

    fn finite(&self, v: f64, span: Span) -> R<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(stop(Code::E402, span, "the result is too large to be a number").into_context(self))
        }
    }

    fn expr(&mut self, e: &'p Expr) -> R<Value> {
        Ok(match &e.kind {
            ExprKind::Number(v, u) => match u {
                Unit::Percent => Value::Pct(*v),
                u => Value::Q(*v, u.dim().unwrap_or(Dim::NUMBER)),
            },
            ExprKind::Bool(b) => Value::Bool(*b),
            ExprKind::Str(s) => Value::Str(Rc::from(s.as_str())),
            ExprKind::Name(n) => self.lookup(&n.name).unwrap_or(Value::Q(0.0, Dim::NUMBER)),
            ExprKind::Paren(x) => self.expr(x)?,
            ExprKind::Error => Value::Q(0.0, Dim::NUMBER),
            ExprKind::Field { base, field } => match (self.expr(base)?, field.name.as_str()) {
                (Value::Pose(p), f) => Value::Q(
                    p[match f {
                        "x" => 0,
                        "y" => 1,
                        _ => 2,
                    }],
                    Dim::LENGTH,
                ),
                (Value::Joints(j), f) => Value::Q(
                    j[match f {
                        "j1" => 0,
                        "j2" => 1,
                        _ => 2,
                    }],
                    Dim::ANGLE,
                ),
                (v, _) => v,
            },
            ExprKind::Neg(x) => match self.expr(x)? {
                Value::Q(v, d) => Value::Q(-v, d),
                Value::Pct(v) => Value::Pct(-v),
                v => v,
            },
            ExprKind::Not(x) => Value::Bool(!self.truth(x)?),
            ExprKind::Binary { op, lhs, rhs } => self.binary(e, *op, lhs, rhs)?,
            ExprKind::Call { name, args } => self.call(e, name, args)?,
        })
    }

    fn binary(&mut self, e: &'p Expr, op: BinOp, lhs: &'p Expr, rhs: &'p Expr) -> R<Value> {
        match op {
            BinOp::And => return Ok(Value::Bool(self.truth(lhs)? && self.truth(rhs)?)),
            BinOp::Or => return Ok(Value::Bool(self.truth(lhs)? || self.truth(rhs)?)),
            _ => {}
        }
        let a = self.expr(lhs)?;
        let b = self.expr(rhs)?;
        let num = |v: &Value| match v {
            Value::Q(x, _) | Value::Pct(x) => *x,
            _ => 0.0,
        };
        if op.is_comparison() {
            let r = match (&a, &b) {
                (Value::Q(..) | Value::Pct(_), Value::Q(..) | Value::Pct(_)) => {
                    let (x, y) = (num(&a), num(&b));
                    let equal = (x - y).abs() <= EQ_TOLERANCE * x.abs().max(y.abs());
                    match op {
                        BinOp::Eq => equal,
                        BinOp::Ne => !equal,
                        BinOp::Lt => x < y,
                        BinOp::Le => x <= y,
                        BinOp::Gt => x > y,
                        _ => x >= y,
                    }
                }
                _ => (a == b) == (op == BinOp::Eq),
            };
            return Ok(Value::Bool(r));
        }
        let (x, y) = (num(&a), num(&b));
        let zero_div = |me: &Self, what: &str| {
            Err(stop(Code::E402, e.span, format!("division by zero ({what})")).into_context(me))
        };
        let v = match (op, &a, &b) {
            (BinOp::Add, Value::Pct(_), _) => Value::Pct(x + y),
            (BinOp::Sub, Value::Pct(_), _) => Value::Pct(x - y),
            (BinOp::Add, Value::Q(_, d), _) => Value::Q(x + y, *d),
            (BinOp::Sub, Value::Q(_, d), _) => Value::Q(x - y, *d),
            (BinOp::Mul, Value::Q(_, d1), Value::Q(_, d2)) => Value::Q(x * y, d1.mul(*d2).unwrap_or(*d1)),
            (BinOp::Mul, Value::Q(_, d), Value::Pct(_)) | (BinOp::Mul, Value::Pct(_), Value::Q(_, d)) => {
                if *d == Dim::NUMBER {
                    Value::Pct(x * y)
                } else {
                    Value::Q(x * y, *d)
                }
            }
            (BinOp::Div, _, _) => {
                if y == 0.0 {
                    return zero_div(self, "the divisor is 0");
                }
                match (&a, &b) {
                    (Value::Q(_, d1), Value::Q(_, d2)) => Value::Q(x / y, d1.div(*d2).unwrap_or(*d1)),
                    _ => Value::Q(x / y, Dim::NUMBER),
                }
            }
            (BinOp::IntDiv, _, _) => {
                if y == 0.0 {
                    return zero_div(self, "DIV by 0");
                }
                Value::Q((x / y).trunc(), Dim::NUMBER)
            }
            (BinOp::Mod, Value::Q(_, d), _) => {
                if y == 0.0 {
                    return zero_div(self, "MOD by 0");
                }
                Value::Q(x - y * (x / y).trunc(), *d)
            }
            _ => Value::Q(0.0, Dim::NUMBER),
        };
        if let Value::Q(r, _) | Value::Pct(r) = v {
            self.finite(r, e.span)?;
        }
        Ok(v)
    }

    fn call(&mut self, e: &'p Expr, name: &'p Ident, args: &'p [Expr]) -> R<Value> {
        if self.routines.contains_key(name.name.as_str()) {
            return Ok(self.call_routine(name, args, e.span)?.unwrap_or(Value::Q(0.0, Dim::NUMBER)));
        }
        let mut vals = Vec::with_capacity(args.len());
        for a in args {
            vals.push(self.expr(a)?);
        }
        let q = |i: usize| match vals.get(i) {
            Some(Value::Q(x, _)) | Some(Value::Pct(x)) => *x,
            _ => 0.0,
        };
        let pose = |i: usize| match vals.get(i) {
            Some(Value::Pose(p)) => *p,
            _ => [0.0; 3],
        };
        let domain = |me: &Self, msg: String| Err(stop(Code::E402, e.span, msg).into_context(me));
        let finite_pose = |me: &Self, p: Point| -> R<Value> {
            if p.iter().all(|v| v.is_finite()) {
                Ok(Value::Pose(p))
            } else {
                Err(stop(Code::E402, e.span, "the result is too large to be a position").into_context(me))
            }
        };
        let same = |v: f64| match vals.first() {
            Some(Value::Pct(_)) => Value::Pct(v),
            Some(Value::Q(_, d)) => Value::Q(v, *d),
            _ => Value::Q(v, Dim::NUMBER),
        };
        Ok(match name.name.as_str() {
            "pose" => finite_pose(self, [q(0), q(1), q(2)])?,
            "joints" => Value::Joints([q(0), q(1), q(2)]),
            "offs" => {
                let p = pose(0);
                finite_pose(self, [p[0] + q(1), p[1] + q(2), p[2] + q(3)])?
            }
            "fk" => match vals.first() {
                Some(Value::Joints(j)) => Value::Pose(self.robot.fk(*j)),
                _ => Value::Pose([0.0; 3]),
            },
            "ik" => {
                let p = pose(0);
                match self.robot.ik(p) {
                    Ok(j) => Value::Joints(j),
                    Err(err) => {
                        let d = reach_error(err, e.span, args[0].span, "the point", p)
                            .with_help("IK() needs a value, so evaluation stops here");
                        return Err(Stop(Box::new(self.with_context(d))));
                    }
                }
            }
            "dist" => Value::Q(self.finite(geometry::dist(pose(0), pose(1)), e.span)?, Dim::LENGTH),
            "curpos" => Value::Pose(self.state.pos),
            "abs" => same(q(0).abs()),
            "min" => same((0..vals.len()).map(q).fold(f64::INFINITY, f64::min)),
            "max" => same((0..vals.len()).map(q).fold(f64::NEG_INFINITY, f64::max)),
            "sqrt" => {
                let x = q(0);
                if x < 0.0 {
                    return domain(self, format!("SQRT of a negative value ({})", vals[0]));
                }
                match vals.first() {
                    Some(Value::Q(_, d)) => Value::Q(x.sqrt(), d.sqrt().unwrap_or(*d)),
                    _ => Value::Q(x.sqrt(), Dim::NUMBER),
                }
            }
            "sin" => Value::Q(q(0).to_radians().sin(), Dim::NUMBER),
            "cos" => Value::Q(q(0).to_radians().cos(), Dim::NUMBER),
            "tan" => {
                let a = q(0).to_radians();
                if a.cos().abs() < 1e-12 {
                    return domain(self, format!("TAN is undefined at {}", vals[0]));
                }
                Value::Q(a.tan(), Dim::NUMBER)
            }
            "atan2" => {
                let (y, x) = (q(0), q(1));
                if x == 0.0 && y == 0.0 {
                    return domain(self, "ATAN2(0, 0) has no angle".into());
                }
                Value::Q(y.atan2(x).to_degrees(), Dim::ANGLE)
            }
            "round" => Value::Q(q(0).round(), Dim::NUMBER),
            "floor" => Value::Q(q(0).floor(), Dim::NUMBER),
            _ => Value::Q(0.0, Dim::NUMBER),
        })
    }
}

impl Stop {
    fn into_context(self, ev: &Evaluator<'_>) -> Stop {
        Stop(Box::new(ev.with_context(*self.0)))
    }
}

/// E300 or E301 for a point that cannot be reached, at the statement, labelled at the value.
fn reach_error(e: IkError, stmt: Span, value: Span, what: &str, p: Point) -> Diagnostic {
    let at = format!("({}, {}, {}) mm", fmt_number(p[0]), fmt_number(p[1]), fmt_number(p[2]));
    let (code, msg, help) = match e {
        IkError::Limit(b) => (
            Code::E301,
            format!("{what} {at} breaks a limit: {}", b.describe()),
            "move the point, or reach it from another height",
        ),
        IkError::TooFar { .. } => (
            Code::E300,
            format!("{what} {at} cannot be reached: {}", e.describe()),
            "bring the point closer to the base",
        ),
        IkError::TooClose { .. } => (
            Code::E300,
            format!("{what} {at} cannot be reached: {}", e.describe()),
            "move the point away from the base",
        ),
        IkError::NotFinite => {
            (Code::E300, format!("{what} cannot be reached: {}", e.describe()), "check the arithmetic")
        }
    };
    Diagnostic::new(code, stmt, msg).with_label(value, format!("{what} is {at}")).with_help(help)
}
