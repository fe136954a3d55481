//! Routines and statements: assignments, calls as statements, blocks and loops, RETURN, and
//! what motion statements accept (E201–E207).

use super::walk::always_returns;
use super::{Checker, Global, NameKind, Resolved};
use crate::ast::*;
use crate::diag::Code;
use crate::span::Span;
use crate::types::Type;

impl Checker<'_> {
    // ---- routines -------------------------------------------------------------------------

    pub(super) fn check_routine(&mut self, index: usize, r: &Routine) {
        self.routine = Some(index);
        self.loop_depth = 0;
        self.push_scope();
        for (p, (ty, _)) in r.params.iter().zip(self.sigs[index].params.clone()) {
            self.declare(&p.name, NameKind::Parameter, ty);
        }
        self.block(&r.body);
        self.pop_scope();
        if r.kind == RoutineKind::Func && r.header_ok && !always_returns(&r.body) {
            let at = r.body.last().map(|s| s.span);
            let d = self.err(Code::E205, r.span, format!("FUNC `{}` can reach its END without RETURN", r.name.name));
            if let Some(at) = at {
                d.labels.push(crate::diag::Label { span: at, message: "the last statement does not return".into() });
            }
            d.help = Some("end every path with RETURN value (an IF needs an ELSE)".into());
        }
        self.routine = None;
    }

    pub(super) fn in_func(&self) -> bool {
        self.routine.is_some_and(|r| self.sigs[r].kind == RoutineKind::Func)
    }

    // ---- statements -----------------------------------------------------------------------

    pub(super) fn block(&mut self, stmts: &[Stmt]) {
        for s in stmts {
            self.stmt(s);
        }
    }

    pub(super) fn scoped_block(&mut self, stmts: &[Stmt]) {
        self.push_scope();
        self.block(stmts);
        self.pop_scope();
    }

    pub(super) fn no_effects_in_func(&mut self, span: Span, what: &str) {
        if self.in_func() {
            self.err(Code::E207, span, format!("{what} is not allowed inside a FUNC")).help =
                Some("a FUNC computes a value and cannot move the robot; use a PROC".into());
        }
    }

    pub(super) fn expect(&mut self, e: &Expr, want: Type, what: &str) {
        let found = self.expr(e);
        if !found.fits(want) {
            let help = self.number_help(e, want);
            let d = self.mismatch(e.span, &want.to_string(), found);
            d.primary_label = Some(format!("{what} must be {want}"));
            d.help = help;
        }
    }

    pub(super) fn expect_one_of(&mut self, e: &Expr, wants: &[Type], what: &str) -> Type {
        let found = self.expr(e);
        if found.is_error() || wants.contains(&found) {
            return found;
        }
        let names: Vec<String> = wants.iter().map(|t| t.to_string()).collect();
        let expected = names.join(" or ");
        let help = self.number_help(e, wants[0]);
        let d = self.mismatch(e.span, &expected, found);
        d.primary_label = Some(format!("{what} must be {expected}"));
        d.help = help;
        Type::Error
    }

    pub(super) fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::Const(c) => {
                let ty = self.check_const_value(c);
                self.declare(&c.name, NameKind::Constant, ty);
            }
            StmtKind::Var { name, ty, value } => {
                let ty = match ty {
                    Some(t) => {
                        let want = self.resolve_type(t);
                        let found = self.expr_for(value, want);
                        if !found.fits(want) {
                            let help = self.number_help(value, want);
                            let d = self.mismatch(value.span, &want.to_string(), found);
                            d.labels
                                .push(crate::diag::Label { span: t.span, message: format!("declared as {want} here") });
                            d.help = help;
                        }
                        want
                    }
                    None => self.expr(value),
                };
                self.declare(name, NameKind::Variable, ty);
            }
            StmtKind::Assign { target, value } => {
                let found = self.expr_for(value, self.peek_type(target));
                if let Some((want, decl)) = self.var_target(target) {
                    if !found.fits(want) {
                        let help = self.number_help(value, want);
                        let d = self.mismatch(value.span, &want.to_string(), found);
                        d.labels
                            .push(crate::diag::Label { span: decl, message: format!("`{}` is {want}", target.name) });
                        d.help = help;
                    }
                }
            }
            StmtKind::AssignIndex { target, index, value } => self.assign_index(target, index, value),
            StmtKind::Call { name, args } => {
                let append =
                    matches!(self.lookup(&name.name), Some(Resolved::Builtin(crate::builtins::Builtin::Append)));
                if !append {
                    self.no_effects_in_func(s.span, "calling a procedure");
                }
                match self.lookup(&name.name) {
                    Some(r @ Resolved::Global(Global::Routine(i))) if self.sigs[i].kind == RoutineKind::Proc => {
                        self.mark_used(r);
                        self.record_use(name, r);
                        self.check_args(i, name, args, s.span);
                    }
                    None => {
                        self.unknown_name(name);
                        for a in args {
                            self.expr(a);
                        }
                    }
                    Some(Resolved::Builtin(crate::builtins::Builtin::Append)) => self.append_stmt(name, args),
                    Some(_) => {
                        let ty = self.call(name, args, s.span);
                        if !ty.is_error() {
                            self.err(
                                Code::E201,
                                name.span,
                                format!("`{}` is a function: its value ({ty}) is unused", name.name),
                            )
                            .help = Some("a call statement needs a PROC; use the value, e.g. VAR x = ...".into());
                        }
                    }
                }
            }
            StmtKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    if cond.kind != ExprKind::Error {
                        self.expect(cond, Type::Bool, "a condition");
                    }
                    self.scoped_block(body);
                }
                if let Some(body) = otherwise {
                    self.scoped_block(body);
                }
            }
            StmtKind::While { cond, body } => {
                self.expect(cond, Type::Bool, "a condition");
                self.loop_depth += 1;
                self.scoped_block(body);
                self.loop_depth -= 1;
            }
            StmtKind::For { var, from, to, step, body } => {
                let a = self.expr(from);
                let b = self.expr(to);
                let mut ty = a;
                if a.is_error() {
                    ty = b;
                } else if !b.fits(a) {
                    let d = self.mismatch(to.span, &a.to_string(), b);
                    d.primary_label = Some("the end bound must have the start bound's type".into());
                    d.labels.push(crate::diag::Label { span: from.span, message: format!("the start is {a}") });
                }
                if !matches!(ty, Type::Quantity(_) | Type::Percent | Type::Error) {
                    self.mismatch(from.span, "a number or a quantity", ty);
                    ty = Type::Error;
                }
                match step {
                    Some(st) => {
                        let t = self.expr(st);
                        if !t.fits(ty) {
                            let help = self.number_help(st, ty);
                            let d = self.mismatch(st.span, &ty.to_string(), t);
                            d.primary_label = Some("STEP must have the bounds' type".into());
                            d.help = help;
                        }
                    }
                    None if !ty.fits(Type::NUMBER) => {
                        let unit = ty.unit_hint().unwrap_or("mm");
                        self.err(Code::E201, s.span, format!("a FOR over {ty} needs a STEP")).help =
                            Some(format!("add STEP with a unit, e.g. STEP 1{unit}"));
                    }
                    None => {}
                }
                self.push_scope();
                self.declare(var, NameKind::LoopVariable, ty);
                self.loop_depth += 1;
                self.block(body);
                self.loop_depth -= 1;
                self.pop_scope();
            }
            StmtKind::Loop { body } => {
                self.loop_depth += 1;
                self.scoped_block(body);
                self.loop_depth -= 1;
            }
            StmtKind::Break | StmtKind::Continue => {
                if self.loop_depth == 0 {
                    let kw = if s.kind == StmtKind::Break { "BREAK" } else { "CONTINUE" };
                    self.err(Code::E206, s.span, format!("{kw} outside a loop")).help =
                        Some("BREAK and CONTINUE belong inside WHILE, FOR or LOOP".into());
                }
            }
            StmtKind::Return(value) => {
                let Some(r) = self.routine else { return };
                let (kind, ret, ret_span) = (self.sigs[r].kind, self.sigs[r].ret, self.sigs[r].ret_span);
                match (kind, value) {
                    (RoutineKind::Proc, Some(v)) => {
                        self.expr(v);
                        self.err(Code::E205, s.span, "RETURN with a value in a PROC").help =
                            Some("a PROC returns nothing; make it a FUNC to return a value".into());
                    }
                    (RoutineKind::Func, None) => {
                        let d =
                            self.err(Code::E205, s.span, format!("RETURN without a value in a FUNC returning {ret}"));
                        if let Some(span) = ret_span {
                            d.labels.push(crate::diag::Label { span, message: "the FUNC's type".into() });
                        }
                    }
                    (RoutineKind::Func, Some(v)) => {
                        let found = self.expr_for(v, ret);
                        if !found.fits(ret) {
                            let help = self.number_help(v, ret);
                            let d = self.mismatch(v.span, &ret.to_string(), found);
                            if let Some(span) = ret_span {
                                d.labels.push(crate::diag::Label { span, message: format!("the FUNC returns {ret}") });
                            }
                            d.help = help;
                        }
                    }
                    (RoutineKind::Proc, None) => {}
                }
            }
            StmtKind::Move(m) => {
                self.no_effects_in_func(s.span, m.kind.keyword());
                self.move_points(m);
                if let Some(v) = &m.speed {
                    if m.kind == MoveKind::Joint {
                        self.expect_one_of(v, &[Type::Percent, Type::ANGSPEED], "VJ");
                    } else {
                        self.expect(v, Type::SPEED, "V");
                    }
                }
                if let Some(a) = &m.acc {
                    self.expect(a, Type::Percent, "ACC");
                }
                if let Some(Zone::Radius(z)) = &m.zone {
                    self.expect(z, Type::LENGTH, "ZONE");
                }
            }
            StmtKind::Speed(e) => {
                self.no_effects_in_func(s.span, "SPEED");
                self.expect_one_of(e, &[Type::SPEED, Type::Percent, Type::ANGSPEED], "a default speed");
            }
            StmtKind::Accel(e) => {
                self.no_effects_in_func(s.span, "ACCEL");
                self.expect(e, Type::Percent, "a default acceleration");
            }
            StmtKind::Magnet(_) => self.no_effects_in_func(s.span, "MAGNET"),
            StmtKind::Wait(e) => {
                self.no_effects_in_func(s.span, "WAIT");
                self.expect(e, Type::TIME, "a wait");
            }
            StmtKind::Print(values) => {
                for v in values {
                    self.expr(v);
                }
            }
            StmtKind::Assert { cond, message } => {
                self.expect(cond, Type::Bool, "an assertion");
                if let Some(m) = message {
                    self.expect(m, Type::Str, "the message");
                }
            }
            StmtKind::Broken(names) => {
                for n in names.iter() {
                    if let Some(r) = self.lookup(&n.name) {
                        self.mark_used(r);
                        self.record_use(n, r);
                    }
                }
            }
        }
    }
}
