//! Statements and expressions: blocks and loops, routine calls, names by what the checker
//! resolved, operators. Motion statements are in `motion_check`, built-ins in `builtins`.

use super::{stop, Evaluator, Flow, Stop, Value, MAX_DEPTH, R};
use crate::ast::*;
use crate::check::Place;
use crate::diag::{Code, Diagnostic};
use crate::motion::{Frame, LoopValue, MotionKind};
use crate::span::Span;
use crate::units::Dim;
use armc_robot::fmt::number;
use std::sync::Arc as Rc;

/// Relative tolerance of `=` and `<>` on quantities.
const EQ_TOLERANCE: f64 = 1e-9;

impl<'p> Evaluator<'p> {
    pub(super) fn run(&mut self) -> R<()> {
        let program = self.program;
        // Constants are evaluated like main: at depth 1, named in call chains.
        self.depth = 1;
        for &i in &self.checked.const_order {
            if let Item::Const(c) = &program.items[i] {
                self.routine_name = Rc::from(format!("CONST {}", c.name.name).as_str());
                let v = self.expr(&c.value)?;
                self.globals[i] = Some(v);
            }
        }
        self.routine_name = Rc::from("main");
        let main = program.items.iter().find_map(|item| match item {
            Item::Routine(r) if r.name.name == "main" => Some(r),
            Item::Routine(_) | Item::Const(_) => None,
        });
        let Some(main) = main else { return Ok(()) };
        self.block(&main.body)?;
        Ok(())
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

    /// The slot of a local the checker resolved `name` to.
    pub(super) fn slot(&self, name: &Ident) -> R<usize> {
        match self.checked.place_of(name.id) {
            Some(Place::Local(slot)) => Ok(self.frame_base + slot as usize),
            Some(Place::Item(_) | Place::Builtin(_)) | None => {
                Err(self.internal(name.span, &format!("`{}` is not a local", name.name)))
            }
        }
    }

    /// Gives a newly declared local its value: its slot is the next one.
    fn declare(&mut self, name: &Ident, v: Value) -> R<()> {
        if self.slot(name)? != self.locals.len() {
            return Err(self.internal(name.span, &format!("`{}` is not in the slot the checker gave it", name.name)));
        }
        self.locals.push(v);
        Ok(())
    }

    fn stmt(&mut self, s: &'p Stmt) -> R<Flow> {
        match &s.kind {
            StmtKind::Const(c) => {
                let v = self.expr(&c.value)?;
                self.declare(&c.name, v)?;
            }
            StmtKind::Var { name, value, .. } => {
                let v = self.expr(value)?;
                self.declare(name, v)?;
            }
            StmtKind::Assign { target, value } => {
                let v = self.expr(value)?;
                let slot = self.slot(target)?;
                match self.locals.get_mut(slot) {
                    Some(local) => *local = v,
                    None => return Err(self.internal(target.span, "assignment to a local not yet declared")),
                }
            }
            StmtKind::AssignIndex { target, index, value } => self.assign_index(target, index, value)?,
            StmtKind::Call { name, args } => {
                if let Some(Place::Builtin(crate::builtins::Builtin::Append)) = self.checked.place_of(name.id) {
                    self.append(args, s.span)?;
                } else {
                    self.call_routine(name, args, s.span)?;
                }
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
            StmtKind::Speed(e) => match self.expr(e)? {
                Value::Q(x, d) if d == Dim::SPEED => {
                    if self.check_tcp_speed(x, e.span) {
                        self.state.v = x;
                    }
                }
                other @ (Value::Q(..)
                | Value::Pct(_)
                | Value::Bool(_)
                | Value::Str(_)
                | Value::Pose(_)
                | Value::Joints(_)
                | Value::Frame(_)
                | Value::List(_)) => {
                    if let Some(j) = self.joint_speed(&other, e.span)? {
                        self.state.vj = j;
                    }
                }
            },
            StmtKind::Accel(e) => {
                let p = self.percent(e)?;
                if self.check_fraction(p, e.span, "ACCEL") {
                    self.state.acc = p;
                }
            }
            StmtKind::Magnet(on) => self.emit(MotionKind::Magnet(*on), s.span)?,
            StmtKind::Wait(e) => {
                let t = self.quantity(e)?;
                if t < 0.0 || t.is_nan() {
                    self.fail(
                        Diagnostic::new(Code::E303, e.span, format!("WAIT {}s is negative", number(t)))
                            .with_help("a wait must be 0s or longer"),
                    );
                } else if t > super::motion_check::MAX_WAIT_S {
                    self.fail(
                        Diagnostic::new(Code::E303, e.span, format!("WAIT {}s is longer than one hour", number(t)))
                            .with_help("a wait must be at most 3600s; wait in a loop if you must wait longer"),
                    );
                } else {
                    self.emit(MotionKind::Wait(t), s.span)?;
                }
            }
            StmtKind::Print(values) => {
                let mut parts = Vec::with_capacity(values.len());
                for v in values {
                    parts.push(self.expr(v)?.to_string());
                }
                self.emit(MotionKind::Print(parts.join(" ")), s.span)?;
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
            StmtKind::Broken(_) => return Err(self.internal(s.span, "a line that did not parse")),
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
            self.pop_context(saved);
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
        let b = self.expr(to)?;
        let st = match step {
            Some(e) => self.expr(e)?,
            None => Value::Q(1.0, Dim::NUMBER),
        };
        // The loop variable's dimension (`None`: a percentage) and the bounds as numbers.
        let (dim, a, b, st) = match (&a, &b, &st) {
            (Value::Q(a, d), Value::Q(b, _), Value::Q(s, _)) => (Some(*d), *a, *b, *s),
            (Value::Pct(a), Value::Pct(b), Value::Pct(s)) => (None, *a, *b, *s),
            _ => return Err(self.internal(s.span, "FOR bounds of different types")),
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
            let value = match dim {
                Some(d) => Value::Q(i, d),
                None => Value::Pct(i),
            };
            let shown = LoopValue { value: i, dim };
            let saved = self.push_context(Frame::Iteration {
                keyword: "FOR",
                var: Some((var_name.clone(), shown)),
                pass: k + 1,
                line,
            });
            self.declare(var, value)?;
            let flow = self.block(body);
            self.locals.pop();
            self.pop_context(saved);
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
        let program = self.program;
        let index = match self.checked.place_of(name.id) {
            Some(Place::Item(i)) => i,
            Some(Place::Local(_) | Place::Builtin(_)) | None => {
                return Err(self.internal(name.span, &format!("`{}` is not a routine", name.name)))
            }
        };
        let (Some(Item::Routine(r)), Some(Some(callee))) = (program.items.get(index), self.routine_names.get(index))
        else {
            return Err(self.internal(name.span, &format!("`{}` is not a routine", name.name)));
        };
        let callee = callee.clone();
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
        let caller = std::mem::replace(&mut self.routine_name, callee.clone());
        let saved_ctx = self.push_context(Frame::Call { routine: callee, caller: caller.clone(), line });
        let saved_base = self.frame_base;
        let mark = self.locals.len();
        self.frame_base = mark;
        // Parameters take the first slots, in order.
        self.locals.extend(values);
        self.depth += 1;
        let flow = self.block(&r.body);
        self.depth -= 1;
        self.locals.truncate(mark);
        self.frame_base = saved_base;
        self.pop_context(saved_ctx);
        self.routine_name = caller;
        match flow? {
            Flow::Return(v) => Ok(v),
            Flow::Normal | Flow::Break | Flow::Continue => Ok(None),
        }
    }

    // ---- expressions --------------------------------------------------------------------

    pub(super) fn truth(&mut self, e: &'p Expr) -> R<bool> {
        let Value::Bool(b) = self.expr(e)? else { return Err(self.internal(e.span, "a condition that is not BOOL")) };
        Ok(b)
    }

    /// The number of a quantity-valued expression.
    pub(super) fn quantity(&mut self, e: &'p Expr) -> R<f64> {
        let Value::Q(x, _) = self.expr(e)? else { return Err(self.internal(e.span, "a quantity expected")) };
        Ok(x)
    }

    /// The fraction of a percentage-valued expression.
    pub(super) fn percent(&mut self, e: &'p Expr) -> R<f64> {
        let Value::Pct(p) = self.expr(e)? else { return Err(self.internal(e.span, "a percentage expected")) };
        Ok(p)
    }

    /// The value of a name, from what the checker resolved it to.
    fn name_value(&mut self, e: &'p Expr, n: &'p Ident) -> R<Value> {
        let found = match self.checked.place_of(n.id) {
            Some(Place::Local(slot)) => self.locals.get(self.frame_base + slot as usize).cloned(),
            Some(Place::Item(i)) => self.globals.get(i).cloned().flatten(),
            Some(Place::Builtin(b)) => return self.builtin(b, e, &[]),
            None => None,
        };
        found.ok_or_else(|| self.internal(n.span, &format!("`{}` has no value here", n.name)))
    }

    pub(super) fn finite(&self, v: f64, span: Span) -> R<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(stop(Code::E402, span, "the result is too large to be a number").into_context(self))
        }
    }

    pub(super) fn expr(&mut self, e: &'p Expr) -> R<Value> {
        Ok(match &e.kind {
            ExprKind::Number(v, u) => match u.dim() {
                None => Value::Pct(*v),
                Some(d) => Value::Q(*v, d),
            },
            ExprKind::Bool(b) => Value::Bool(*b),
            ExprKind::Str(s) => Value::Str(Rc::from(s.as_str())),
            ExprKind::Name(n) => self.name_value(e, n)?,
            ExprKind::Paren(x) => self.expr(x)?,
            ExprKind::Error => return Err(self.internal(e.span, "a token that did not lex")),
            ExprKind::Field { base, field } => {
                let v = self.expr(base)?;
                match (v, field.name.as_str()) {
                    (Value::Pose(p), "x") => Value::Q(p[0], Dim::LENGTH),
                    (Value::Pose(p), "y") => Value::Q(p[1], Dim::LENGTH),
                    (Value::Pose(p), "z") => Value::Q(p[2], Dim::LENGTH),
                    (Value::Joints(j), "j1") => Value::Q(j[0], Dim::ANGLE),
                    (Value::Joints(j), "j2") => Value::Q(j[1], Dim::ANGLE),
                    (Value::Joints(j), "j3") => Value::Q(j[2], Dim::ANGLE),
                    (Value::Frame(w), "x") => Value::Q(w.origin[0], Dim::LENGTH),
                    (Value::Frame(w), "y") => Value::Q(w.origin[1], Dim::LENGTH),
                    (Value::Frame(w), "z") => Value::Q(w.origin[2], Dim::LENGTH),
                    (Value::Frame(w), "yaw") => Value::Q(w.yaw_deg, Dim::ANGLE),
                    _ => return Err(self.internal(field.span, &format!("no field `{}` here", field.name))),
                }
            }
            ExprKind::Neg(x) => match self.expr(x)? {
                Value::Q(v, d) => Value::Q(-v, d),
                Value::Pct(v) => Value::Pct(-v),
                Value::Bool(_)
                | Value::Str(_)
                | Value::Pose(_)
                | Value::Joints(_)
                | Value::Frame(_)
                | Value::List(_) => return Err(self.internal(x.span, "negating a value that is not a number")),
            },
            ExprKind::Not(x) => Value::Bool(!self.truth(x)?),
            ExprKind::List(items) => self.list_literal(items)?,
            ExprKind::Index { base, index } => self.index_value(base, index)?,
            ExprKind::Binary { op, lhs, rhs } => self.binary(e, *op, lhs, rhs)?,
            ExprKind::Call { name, args } => match self.checked.place_of(name.id) {
                Some(Place::Builtin(b)) => self.builtin(b, e, args)?,
                Some(Place::Item(_)) => match self.call_routine(name, args, e.span)? {
                    Some(v) => v,
                    None => return Err(self.internal(e.span, "a FUNC ended without a value")),
                },
                Some(Place::Local(_)) | None => {
                    return Err(self.internal(name.span, &format!("`{}` is not a function", name.name)))
                }
            },
        })
    }

    fn binary(&mut self, e: &'p Expr, op: BinOp, lhs: &'p Expr, rhs: &'p Expr) -> R<Value> {
        use BinOp::*;
        match op {
            And => Ok(Value::Bool(self.truth(lhs)? && self.truth(rhs)?)),
            Or => Ok(Value::Bool(self.truth(lhs)? || self.truth(rhs)?)),
            Eq | Ne | Lt | Le | Gt | Ge => {
                let (a, b) = (self.expr(lhs)?, self.expr(rhs)?);
                self.compare(e, op, &a, &b).map(Value::Bool)
            }
            Add | Sub | Mul | Div | IntDiv | Mod => {
                let (a, b) = (self.expr(lhs)?, self.expr(rhs)?);
                let v = self.arithmetic(e, op, &a, &b)?;
                if let Value::Q(r, _) | Value::Pct(r) = v {
                    self.finite(r, e.span)?;
                }
                Ok(v)
            }
        }
    }

    fn compare(&self, e: &Expr, op: BinOp, a: &Value, b: &Value) -> R<bool> {
        use BinOp::*;
        match (a, b) {
            (Value::Q(x, _) | Value::Pct(x), Value::Q(y, _) | Value::Pct(y)) => {
                let (x, y) = (*x, *y);
                let equal = (x - y).abs() <= EQ_TOLERANCE * x.abs().max(y.abs());
                match op {
                    Eq => Ok(equal),
                    Ne => Ok(!equal),
                    Lt => Ok(x < y),
                    Le => Ok(x <= y),
                    Gt => Ok(x > y),
                    Ge => Ok(x >= y),
                    And | Or | Add | Sub | Mul | Div | IntDiv | Mod => Err(self.internal(e.span, "not a comparison")),
                }
            }
            (Value::Bool(_), Value::Bool(_)) | (Value::Str(_), Value::Str(_)) if matches!(op, Eq | Ne) => {
                Ok((a == b) == (op == Eq))
            }
            _ => Err(self.internal(e.span, &format!("comparing {a} and {b} with {}", op.symbol()))),
        }
    }

    fn arithmetic(&self, e: &Expr, op: BinOp, a: &Value, b: &Value) -> R<Value> {
        use BinOp::*;
        use Value::{Pct, Q};
        let zero_div =
            |what: &str| Err(stop(Code::E402, e.span, format!("division by zero ({what})")).into_context(self));
        let dim = |d: Option<Dim>| d.ok_or_else(|| self.internal(e.span, "a unit power out of range"));
        Ok(match (op, a, b) {
            (Add, Pct(x), Pct(y)) => Pct(x + y),
            (Sub, Pct(x), Pct(y)) => Pct(x - y),
            (Add, Q(x, d), Q(y, _)) => Q(x + y, *d),
            (Sub, Q(x, d), Q(y, _)) => Q(x - y, *d),
            (Mul, Q(x, d1), Q(y, d2)) => Q(x * y, dim(d1.mul(*d2))?),
            (Mul, Q(x, d), Pct(y)) | (Mul, Pct(y), Q(x, d)) => {
                if *d == Dim::NUMBER {
                    Pct(x * y)
                } else {
                    Q(x * y, *d)
                }
            }
            (Div, Q(..) | Pct(_), Q(y, _) | Pct(y)) if *y == 0.0 => return zero_div("the divisor is 0"),
            (Div, Q(x, d1), Q(y, d2)) => Q(x / y, dim(d1.div(*d2))?),
            (Div, Pct(x), Pct(y)) => Q(x / y, Dim::NUMBER),
            (IntDiv, Q(..), Q(y, _)) if *y == 0.0 => return zero_div("DIV by 0"),
            (IntDiv, Q(x, _), Q(y, _)) => Q((x / y).trunc(), Dim::NUMBER),
            (Mod, Q(..), Q(y, _)) if *y == 0.0 => return zero_div("MOD by 0"),
            (Mod, Q(x, d), Q(y, _)) => Q(x - y * (x / y).trunc(), *d),
            _ => return Err(self.internal(e.span, &format!("{} on {a} and {b}", op.symbol()))),
        })
    }
}
