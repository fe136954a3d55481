//! Lists at evaluation: literals, 1-based indexing (E404 out of range), element assignment,
//! LEN, REPEAT and APPEND, with a cap on a list's length (E401) so that memory stays bounded.
//! Making or copying n elements costs n steps of the budget, so that time stays bounded too.

/// Makes a list of its own for a holder that changes it (copy on write), charging the copy.
fn own(items: &mut Rc<Vec<Value>>) -> (&mut Vec<Value>, usize) {
    let copied = if Rc::strong_count(items) > 1 { items.len() } else { 0 };
    (Rc::make_mut(items), copied)
}

use super::{stop, Evaluator, Value, R};
use crate::ast::{Expr, ExprKind, Ident};
use crate::builtins::Builtin;
use crate::diag::Code;
use crate::units::Dim;
use armc_robot::fmt::number;
use std::sync::Arc as Rc;

/// A list holds at most this many elements: REPEAT or APPEND beyond is E401.
pub const MAX_LIST_LEN: usize = 1_000_000;

/// How a message names the list an expression gives: "`slots`", or "the list".
fn list_name(e: &Expr) -> String {
    if let ExprKind::Name(n) = &crate::check::strip_parens(e).kind {
        format!("`{}`", n.name)
    } else {
        "the list".into()
    }
}

fn elements(n: usize) -> String {
    format!("{n} element{}", if n == 1 { "" } else { "s" })
}

impl<'p> Evaluator<'p> {
    pub(super) fn list_literal(&mut self, items: &'p [Expr]) -> R<Value> {
        let mut out = Vec::with_capacity(items.len());
        for x in items {
            out.push(self.expr(x)?);
        }
        Ok(Value::List(Rc::new(out)))
    }

    /// The 0-based position of index `index` (its value `i`) in a list of `len` elements, or E404.
    fn position(&self, list: &str, index: &Expr, i: f64, len: usize) -> R<usize> {
        if i.fract() != 0.0 || !i.is_finite() {
            return Err(
                stop(Code::E404, index.span, format!("index {} is not a whole number", number(i))).into_context(self)
            );
        }
        if i < 1.0 || i > len as f64 {
            let has = if len == 0 { "is empty".to_string() } else { format!("has {}", elements(len)) };
            let d = stop(Code::E404, index.span, format!("index {} is out of range: {list} {has}", number(i)));
            let mut d = d.into_context(self);
            d.0.help = Some(if len == 0 {
                "an empty list has no elements; APPEND adds one".into()
            } else {
                format!("lists count from 1: valid indices are 1 to {len}")
            });
            return Err(d);
        }
        Ok(i as usize - 1)
    }

    fn index_number(&mut self, index: &'p Expr) -> R<f64> {
        if let Value::Q(i, d) = self.expr(index)? {
            if d == Dim::NUMBER {
                return Ok(i);
            }
        }
        Err(self.internal(index.span, "an index that is not a NUMBER"))
    }

    pub(super) fn index_value(&mut self, base: &'p Expr, index: &'p Expr) -> R<Value> {
        let Value::List(items) = self.expr(base)? else {
            return Err(self.internal(base.span, "indexing a value that is not a list"));
        };
        let i = self.index_number(index)?;
        let at = self.position(&list_name(base), index, i, items.len())?;
        Ok(items[at].clone())
    }

    /// The VAR a statement changes, by the slot the checker gave it.
    fn local_mut(&mut self, target: &Ident) -> R<&mut Value> {
        let slot = self.slot(target)?;
        if slot >= self.locals.len() {
            return Err(self.internal(target.span, "assignment to a local not yet declared"));
        }
        Ok(&mut self.locals[slot])
    }

    pub(super) fn assign_index(&mut self, target: &'p Ident, index: &'p Expr, value: &'p Expr) -> R<()> {
        let v = self.expr(value)?;
        let i = self.index_number(index)?;
        let Value::List(items) = self.local_mut(target)? else {
            return Err(self.internal(target.span, "an element assignment to a value that is not a list"));
        };
        let len = items.len();
        let at = self.position(&format!("`{}`", target.name), index, i, len)?;
        let mut copied = 0;
        if let Value::List(items) = self.local_mut(target)? {
            let (items, n) = own(items);
            items[at] = v;
            copied = n;
        }
        self.charge(copied, index.span)
    }

    /// Counts `n` elements made or copied against the step budget (E401 beyond it).
    fn charge(&mut self, n: usize, span: crate::span::Span) -> R<()> {
        if n == 0 {
            return Ok(());
        }
        self.steps = self.steps.saturating_add(n as u64 - 1);
        self.step(span)
    }

    /// Refuses a list longer than [`MAX_LIST_LEN`] (E401).
    fn check_length(&self, n: f64, span: crate::span::Span, what: &str) -> R<()> {
        if n > MAX_LIST_LEN as f64 {
            let d = stop(Code::E401, span, format!("{what} would make a list of {} elements", number(n)));
            let mut d = d.into_context(self);
            d.0.help = Some(format!("a list holds at most {MAX_LIST_LEN} elements"));
            return Err(d);
        }
        Ok(())
    }

    /// `APPEND(a, v)`: adds `v` at the end of the VAR list `a`.
    pub(super) fn append(&mut self, args: &'p [Expr], span: crate::span::Span) -> R<()> {
        let [list, value] = args else { return Err(self.internal(span, "APPEND needs 2 arguments")) };
        let ExprKind::Name(name) = &crate::check::strip_parens(list).kind else {
            return Err(self.internal(list.span, "APPEND to something that is not a VAR"));
        };
        let v = self.expr(value)?;
        let Value::List(items) = self.local_mut(name)? else {
            return Err(self.internal(list.span, "APPEND to a value that is not a list"));
        };
        let len = items.len();
        self.check_length((len + 1) as f64, span, "APPEND")?;
        let mut copied = 0;
        if let Value::List(items) = self.local_mut(name)? {
            let (items, n) = own(items);
            items.push(v);
            copied = n;
        }
        self.charge(copied, span)
    }

    /// LEN and REPEAT, their arguments evaluated (APPEND is a statement: see [`Self::append`]).
    pub(super) fn list_builtin(&mut self, b: Builtin, e: &'p Expr, args: &'p [Expr], vals: Vec<Value>) -> R<Value> {
        match (b, vals.as_slice()) {
            (Builtin::Len, [Value::List(items)]) => Ok(Value::Q(items.len() as f64, Dim::NUMBER)),
            (Builtin::Repeat, [v, Value::Q(n, _)]) => {
                let n = *n;
                if n.fract() != 0.0 || n < 0.0 || !n.is_finite() {
                    let d = stop(
                        Code::E402,
                        args[1].span,
                        format!("REPEAT needs a whole number of copies from 0, not {}", number(n)),
                    );
                    return Err(d.into_context(self));
                }
                self.check_length(n, args[1].span, "REPEAT")?;
                self.charge(n as usize, e.span)?;
                Ok(Value::List(Rc::new(vec![v.clone(); n as usize])))
            }
            _ => Err(self.internal(e.span, &format!("{} with these arguments", b.name().to_uppercase()))),
        }
    }
}
