//! Lists: literals of one element type, `[]` where the type is known, indexing, element
//! assignment and APPEND (E201, E202, E203; docs/language.md, 'Lists').

use super::walk::strip_parens;
use super::{Checker, Global, NameKind, Resolved};
use crate::ast::*;
use crate::builtins::{self, Builtin};
use crate::diag::{Code, Label};
use crate::span::Span;
use crate::types::{Elem, Type};
use crate::units::Unit;

impl Checker<'_> {
    /// The type of `e` where a value of type `want` is expected: an empty `[]` takes a list type
    /// from there; anything else is checked as usual (the caller compares the types).
    pub(super) fn expr_for(&mut self, e: &Expr, want: Type) -> Type {
        if let (ExprKind::List(items), Type::List(_) | Type::Error) = (&strip_parens(e).kind, want) {
            // With the declared type unknown (already reported), `[]` says nothing more.
            if items.is_empty() {
                self.out.set_type(strip_parens(e).id, want);
                self.out.set_type(e.id, want);
                return want;
            }
        }
        self.expr(e)
    }

    /// `[a, b, c]`: every element of the first element's type.
    pub(super) fn list_literal(&mut self, e: &Expr, items: &[Expr]) -> Type {
        let types: Vec<Type> = items.iter().map(|x| self.expr(x)).collect();
        if items.is_empty() {
            self.err(Code::E201, e.span, "the type of an empty list `[]` is not known here").help =
                Some("give the type in a declaration: VAR slots: LIST OF POSE = []".into());
            return Type::Error;
        }
        let Some(first) = types.iter().position(|t| !t.is_error()) else { return Type::Error };
        let Some(elem) = Elem::of(types[first]) else {
            self.err(Code::E201, items[first].span, "a list cannot hold lists").help =
                Some("lists hold numbers, quantities, percentages, BOOLs, STRINGs, POSEs or JOINTS".into());
            return Type::Error;
        };
        let want = elem.ty();
        let mut ok = true;
        for (x, t) in items.iter().zip(&types).skip(first + 1) {
            if !t.fits(want) {
                ok = false;
                let help = self.number_help(x, want);
                let d = self.err(
                    Code::E201,
                    x.span,
                    format!("the elements of a list must have one type: the first is {want}, this one is {t}"),
                );
                d.labels.push(Label { span: items[first].span, message: format!("the first element is {want}") });
                d.help = help;
            }
        }
        if ok {
            Type::List(elem)
        } else {
            Type::Error
        }
    }

    /// `a[i]`: `a` a list, `i` a whole NUMBER (from 1, where the checker can tell).
    pub(super) fn index(&mut self, base: &Expr, index: &Expr) -> Type {
        let tb = self.expr(base);
        self.check_index(index);
        if let Type::List(e) = tb {
            return e.ty();
        }
        if !tb.is_error() {
            self.err(Code::E201, base.span, format!("{tb} is not a list and cannot be indexed")).help =
                Some("only a LIST OF ... value takes an index: slots[i]".into());
        }
        Type::Error
    }

    /// An index: a NUMBER; a literal one a whole number from 1.
    fn check_index(&mut self, index: &Expr) {
        self.expect(index, Type::NUMBER, "an index");
        let lit = strip_parens(index);
        let (sign, lit) = if let ExprKind::Neg(x) = &lit.kind { (-1.0, strip_parens(x)) } else { (1.0, lit) };
        let value = if let ExprKind::Number(v, Unit::None) = lit.kind { Some(sign * v) } else { None };
        if let Some(v) = value {
            if v.fract() != 0.0 || v < 1.0 {
                self.err(
                    Code::E201,
                    index.span,
                    format!("index {} is not a whole number from 1", armc_robot::fmt::number(v)),
                )
                .help = Some("lists count from 1: the first element is a[1], the last a[LEN(a)]".into());
            }
        }
    }

    /// The VAR a statement assigns to (`a = …`, `a[i] = …`, `APPEND(a, …)`): its type and
    /// declaration, or `None` once reported (E200 unknown, E203 not a VAR).
    pub(super) fn var_target(&mut self, target: &Ident) -> Option<(Type, Span)> {
        let resolved = self.lookup(&target.name);
        if let Some(r) = resolved {
            self.record_use(target, r);
        }
        match resolved {
            None => {
                self.unknown_name(target);
                None
            }
            Some(Resolved::Local(i)) if self.locals[i].kind == NameKind::Variable => {
                Some((self.locals[i].ty, self.locals[i].span))
            }
            Some(r) => {
                let what = match r {
                    Resolved::Local(i) => self.locals[i].kind.describe(),
                    Resolved::Global(Global::Const(_)) => "constant",
                    Resolved::Global(Global::Routine(_)) => "routine",
                    Resolved::Builtin(_) => "built-in name",
                };
                let decl = self.decl_span(r);
                let d = self.err(Code::E203, target.span, format!("cannot assign to {what} `{}`", target.name));
                if let Some(span) = decl {
                    d.labels.push(Label { span, message: format!("declared as a {what} here") });
                }
                d.help = Some(match what {
                    "parameter" => "parameters are read-only; copy it into a VAR".into(),
                    "loop variable" => "the loop sets it; use a VAR for your own counter".into(),
                    _ => "only a VAR can be assigned".into(),
                });
                None
            }
        }
    }

    /// The type a name has now, without recording a use (for `[]` on the right of `a = []`).
    pub(super) fn peek_type(&self, name: &Ident) -> Type {
        match self.lookup(&name.name) {
            Some(Resolved::Local(i)) => self.locals[i].ty,
            Some(Resolved::Global(_) | Resolved::Builtin(_)) | None => Type::Error,
        }
    }

    /// `a[i] = v` on a VAR list.
    pub(super) fn assign_index(&mut self, target: &Ident, index: &Expr, value: &Expr) {
        let found = self.expr(value);
        self.check_index(index);
        let Some((ty, decl)) = self.var_target(target) else { return };
        let Type::List(elem) = ty else {
            if !ty.is_error() {
                self.err(Code::E201, target.span, format!("`{}` is {ty}, not a list", target.name))
                    .labels
                    .push(Label { span: decl, message: format!("`{}` is declared here", target.name) });
            }
            return;
        };
        let elem = elem.ty();
        if !found.fits(elem) {
            let help = self.number_help(value, elem);
            let d = self.mismatch(value.span, &elem.to_string(), found);
            d.labels.push(Label { span: decl, message: format!("`{}` is {ty}", target.name) });
            d.help = help;
        }
    }

    /// `APPEND(a, v)` as a statement: `a` a VAR list, `v` of its element type.
    pub(super) fn append_stmt(&mut self, name: &Ident, args: &[Expr]) {
        self.record_use(name, Resolved::Builtin(Builtin::Append));
        let types: Vec<(Type, Span)> = args.iter().map(|a| (self.expr(a), a.span)).collect();
        if args.len() != 2 {
            self.err(Code::E202, name.span, format!("`append` takes 2 arguments, but {} given", args.len())).help =
                Some("APPEND(list, value) adds value at the end of a VAR list".into());
            return;
        }
        let ExprKind::Name(list) = &strip_parens(&args[0]).kind else {
            if !types[0].0.is_error() {
                self.err(Code::E201, args[0].span, "APPEND needs the name of a VAR list to add to").help =
                    Some("APPEND(slots, p) adds p at the end of the VAR slots".into());
            }
            return;
        };
        // A VAR: APPEND changes it (the name's use is recorded again here, to the same declaration).
        // A name already reported (unknown, or not a value) is not reported again.
        if types[0].0.is_error() || self.var_target(list).is_none() {
            return;
        }
        if let Err(builtins::CallError::Type { arg, expected, help }) = builtins::signature(Builtin::Append, &types) {
            let (found, aspan) = types[arg];
            let help = help.or_else(|| Type::from_name(&expected).and_then(|t| self.number_help(&args[arg], t)));
            let d = self.mismatch(aspan, &expected, found);
            d.primary_label = Some(format!("argument {} of APPEND", arg + 1));
            d.help = help;
        }
    }
}
