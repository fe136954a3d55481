//! Calls of routines and built-ins: argument counts and types (E201, E202).

use super::{global_name, Checker, Global, Resolved};
use crate::ast::*;
use crate::builtins::{self, Builtin};
use crate::diag::Code;
use crate::span::Span;
use crate::types::Type;

impl Checker<'_> {
    // ---- calls ----------------------------------------------------------------------------

    pub(super) fn check_args(&mut self, index: usize, name: &Ident, args: &[Expr], span: Span) {
        let params = self.sigs[index].params.clone();
        let want = |i: usize| params.get(i).map_or(Type::Error, |p| p.0);
        let types: Vec<Type> = args.iter().enumerate().map(|(i, a)| self.expr_for(a, want(i))).collect();
        if matches!(&self.program.items[index], Item::Routine(r) if !r.header_ok) {
            return; // its parameters are unknown
        }
        if args.len() != params.len() {
            let decl = global_name(&self.program.items[index]).span;
            let d = self.err(
                Code::E202,
                span,
                format!(
                    "`{}` takes {} argument{}, but {} {} given",
                    name.name,
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    args.len(),
                    if args.len() == 1 { "was" } else { "were" }
                ),
            );
            d.labels.push(crate::diag::Label { span: decl, message: "declared here".into() });
            return;
        }
        for ((a, t), (want, pspan)) in args.iter().zip(types).zip(params) {
            if !t.fits(want) {
                let help = self.number_help(a, want);
                let d = self.mismatch(a.span, &want.to_string(), t);
                d.labels.push(crate::diag::Label { span: pspan, message: format!("parameter declared as {want}") });
                d.help = help;
            }
        }
    }

    pub(super) fn call(&mut self, name: &Ident, args: &[Expr], span: Span) -> Type {
        let found = self.lookup(&name.name);
        if let Some(r) = found {
            self.record_use(name, r);
        }
        match found {
            None => {
                self.unknown_name(name);
                for a in args {
                    self.expr(a);
                }
                Type::Error
            }
            Some(r @ Resolved::Global(Global::Routine(i))) => {
                self.mark_used(r);
                if self.sigs[i].kind == RoutineKind::Proc {
                    for a in args {
                        self.expr(a);
                    }
                    self.err(Code::E201, name.span, format!("`{}` is a PROC and has no value", name.name)).help =
                        Some("call a PROC as a statement of its own".into());
                    return Type::Error;
                }
                self.check_args(i, name, args, span);
                self.sigs[i].ret
            }
            Some(Resolved::Builtin(Builtin::Append)) => {
                for a in args {
                    self.expr(a);
                }
                self.err(Code::E201, name.span, "APPEND changes a list and has no value").help =
                    Some("write it as a statement of its own: APPEND(slots, p)".into());
                Type::Error
            }
            Some(Resolved::Builtin(b)) if b != Builtin::Home => {
                let mut types: Vec<(Type, Span)> = args.iter().map(|a| (self.expr(a), a.span)).collect();
                // Every wrong argument is reported: each one found is taken as right, and the
                // signature asked again (at most once per argument).
                let mut reported = false;
                for _ in 0..=args.len() {
                    match builtins::signature(b, &types) {
                        Ok(t) => return if reported { Type::Error } else { t },
                        Err(builtins::CallError::Arity(text)) => {
                            self.err(
                                Code::E202,
                                span,
                                format!("`{}` takes {text}, but {} given", name.name, args.len()),
                            );
                            return Type::Error;
                        }
                        Err(builtins::CallError::Type { arg, expected, help }) => {
                            let (found, aspan) = types[arg];
                            if found.is_error() {
                                return Type::Error; // no progress: already reported
                            }
                            let mut help = help;
                            if help.is_none() {
                                if let Some(t) = Type::from_name(&expected) {
                                    help = self.number_help(&args[arg], t);
                                }
                            }
                            let d = self.mismatch(aspan, &expected, found);
                            d.primary_label =
                                Some(format!("argument {} of {}", arg + 1, name.name.to_ascii_uppercase()));
                            d.help = help;
                            types[arg].0 = Type::Error;
                            reported = true;
                        }
                    }
                }
                Type::Error
            }
            Some(r) => {
                for a in args {
                    self.expr(a);
                }
                let what = match r {
                    Resolved::Local(i) => self.locals[i].kind.describe(),
                    // A constant or HOME: routines and the other built-ins are called above.
                    Resolved::Global(_) | Resolved::Builtin(_) => "constant",
                };
                self.err(Code::E201, name.span, format!("`{}` is a {what}, not a function", name.name));
                Type::Error
            }
        }
    }
}
