//! The one walk over the tree: the parts of a statement or an expression — the expressions,
//! names and nested blocks written in it — in source order. Every pass that visits the tree
//! (numbering, the checker's scans, the evaluator's) asks for parts here instead of matching
//! every kind of statement itself, so a new statement or expression kind is taught to all of
//! them in one place.

use super::*;

/// A part of a statement or of an expression, as written in it.
#[derive(Clone, Copy, Debug)]
pub enum Part<'a> {
    Expr(&'a Expr),
    /// A name written here: declared (`VAR x`, `FOR i`, `PROC p`'s parameters are not statements)
    /// or used (`x = 1`, `p(1)`, `a.x`'s field).
    Name(&'a Ident),
    /// A nested block (an IF's branch, a loop's body). Expressions have none.
    Block(&'a [Stmt]),
}

/// A part that may be changed in place.
#[derive(Debug)]
pub enum PartMut<'a> {
    Expr(&'a mut Expr),
    Name(&'a mut Ident),
    Block(&'a mut [Stmt]),
}

/// Expands to the walk over a statement's parts, shared by the shared and the mutable walks:
/// `$ref` is `&` or `&mut`, `$Part` the part type.
macro_rules! stmt_parts {
    ($kind:expr, $f:ident, $Part:ident, $($ref:tt)+) => {
        match $kind {
            StmtKind::Const(c) => {
                $f($Part::Name($($ref)+ c.name));
                $f($Part::Expr($($ref)+ c.value));
            }
            StmtKind::Var { name, value, .. } | StmtKind::Assign { target: name, value } => {
                $f($Part::Name(name));
                $f($Part::Expr(value));
            }
            StmtKind::AssignIndex { target, index, value } => {
                $f($Part::Name(target));
                $f($Part::Expr(index));
                $f($Part::Expr(value));
            }
            StmtKind::Call { name, args } => {
                $f($Part::Name(name));
                for a in args {
                    $f($Part::Expr(a));
                }
            }
            StmtKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    $f($Part::Expr(cond));
                    $f($Part::Block(body));
                }
                if let Some(body) = otherwise {
                    $f($Part::Block(body));
                }
            }
            StmtKind::While { cond, body } => {
                $f($Part::Expr(cond));
                $f($Part::Block(body));
            }
            StmtKind::For { var, from, to, step, body } => {
                $f($Part::Name(var));
                $f($Part::Expr(from));
                $f($Part::Expr(to));
                if let Some(s) = step {
                    $f($Part::Expr(s));
                }
                $f($Part::Block(body));
            }
            StmtKind::Loop { body } => $f($Part::Block(body)),
            StmtKind::Return(Some(e)) | StmtKind::Speed(e) | StmtKind::Accel(e) | StmtKind::Wait(e) => {
                $f($Part::Expr(e))
            }
            StmtKind::Print(values) => {
                for v in values {
                    $f($Part::Expr(v));
                }
            }
            StmtKind::Assert { cond, message } => {
                $f($Part::Expr(cond));
                if let Some(m) = message {
                    $f($Part::Expr(m));
                }
            }
            StmtKind::Move(m) => {
                if let Some(via) = $($ref)+ m.via {
                    $f($Part::Expr(via));
                }
                $f($Part::Expr($($ref)+ m.target));
                if let Some(v) = $($ref)+ m.speed {
                    $f($Part::Expr(v));
                }
                if let Some(a) = $($ref)+ m.acc {
                    $f($Part::Expr(a));
                }
                if let Some(Zone::Radius(z)) = $($ref)+ m.zone {
                    $f($Part::Expr(z));
                }
                if let Some(w) = $($ref)+ m.wobj {
                    $f($Part::Expr(w));
                }
            }
            StmtKind::Broken(names) => {
                for n in $($ref)+ **names {
                    $f($Part::Name(n));
                }
            }
            StmtKind::Return(None) | StmtKind::Break | StmtKind::Continue | StmtKind::Magnet(_) => {}
        }
    };
}

/// Expands to the walk over an expression's parts (its sub-expressions and names).
macro_rules! expr_parts {
    ($kind:expr, $f:ident, $Part:ident, $($ref:tt)+) => {
        match $kind {
            ExprKind::Name(n) => $f($Part::Name(n)),
            ExprKind::Call { name, args } => {
                $f($Part::Name(name));
                for a in $($ref)+ **args {
                    $f($Part::Expr(a));
                }
            }
            ExprKind::Field { base, field } => {
                $f($Part::Expr(base));
                $f($Part::Name(field));
            }
            ExprKind::Neg(x) | ExprKind::Not(x) | ExprKind::Paren(x) => $f($Part::Expr(x)),
            ExprKind::Binary { lhs, rhs, .. } => {
                $f($Part::Expr(lhs));
                $f($Part::Expr(rhs));
            }
            ExprKind::List(items) => {
                for a in $($ref)+ **items {
                    $f($Part::Expr(a));
                }
            }
            ExprKind::Index { base, index } => {
                $f($Part::Expr(base));
                $f($Part::Expr(index));
            }
            ExprKind::Number(..) | ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::Error => {}
        }
    };
}

impl Stmt {
    /// Calls `f` on each part of the statement in source order: its expressions and names, and
    /// its nested blocks (not what is inside them).
    pub fn for_each_part<'a>(&'a self, mut f: impl FnMut(Part<'a>)) {
        stmt_parts!(&self.kind, f, Part, &);
    }

    /// [`Stmt::for_each_part`], with parts that may be changed.
    pub fn for_each_part_mut(&mut self, mut f: impl FnMut(PartMut<'_>)) {
        stmt_parts!(&mut self.kind, f, PartMut, &mut);
    }

    /// Calls `f` on each expression written directly in the statement (for a block, in its
    /// header lines), not on those of its nested blocks.
    pub fn for_each_expr<'a>(&'a self, mut f: impl FnMut(&'a Expr)) {
        self.for_each_part(|p| {
            if let Part::Expr(e) = p {
                f(e)
            }
        });
    }

    /// Calls `f` on each block nested directly in the statement.
    pub fn for_each_block<'a>(&'a self, mut f: impl FnMut(&'a [Stmt])) {
        self.for_each_part(|p| {
            if let Part::Block(b) = p {
                f(b)
            }
        });
    }

    /// The local name the statement declares, if any: a CONST's, a VAR's or a FOR's variable.
    pub fn declared_name(&self) -> Option<&Ident> {
        match &self.kind {
            StmtKind::Const(c) => Some(&c.name),
            StmtKind::Var { name, .. } | StmtKind::For { var: name, .. } => Some(name),
            StmtKind::Assign { .. }
            | StmtKind::AssignIndex { .. }
            | StmtKind::Call { .. }
            | StmtKind::If { .. }
            | StmtKind::While { .. }
            | StmtKind::Loop { .. }
            | StmtKind::Break
            | StmtKind::Continue
            | StmtKind::Return(_)
            | StmtKind::Move(_)
            | StmtKind::Speed(_)
            | StmtKind::Accel(_)
            | StmtKind::Magnet(_)
            | StmtKind::Wait(_)
            | StmtKind::Print(_)
            | StmtKind::Assert { .. }
            | StmtKind::Broken(_) => None,
        }
    }
}

impl Expr {
    /// Calls `f` on each part of the expression in source order: its direct sub-expressions and
    /// the names written in it (never a [`Part::Block`]).
    pub fn for_each_part<'a>(&'a self, mut f: impl FnMut(Part<'a>)) {
        expr_parts!(&self.kind, f, Part, &);
    }

    /// [`Expr::for_each_part`], with parts that may be changed.
    pub fn for_each_part_mut(&mut self, mut f: impl FnMut(PartMut<'_>)) {
        expr_parts!(&mut self.kind, f, PartMut, &mut);
    }

    /// Calls `f` on each direct sub-expression.
    pub fn for_each_child<'a>(&'a self, mut f: impl FnMut(&'a Expr)) {
        self.for_each_part(|p| {
            if let Part::Expr(e) = p {
                f(e)
            }
        });
    }

    /// Calls `f` on this expression and every expression inside it, outermost first.
    pub fn for_each_expr<'a>(&'a self, f: &mut impl FnMut(&'a Expr)) {
        f(self);
        self.for_each_child(|c| c.for_each_expr(f));
    }
}

/// Calls `f` on every statement of a block and of the blocks nested in it, each before the
/// statements inside it (source order).
pub fn for_each_stmt<'a>(body: &'a [Stmt], f: &mut impl FnMut(&'a Stmt)) {
    for s in body {
        f(s);
        s.for_each_block(|b| for_each_stmt(b, f));
    }
}

/// [`for_each_stmt`], with statements that may be changed (`f` sees a statement before the
/// statements nested in it, and may change those too).
pub fn for_each_stmt_mut(body: &mut [Stmt], f: &mut impl FnMut(&mut Stmt)) {
    for s in body {
        f(s);
        s.for_each_part_mut(|p| {
            if let PartMut::Block(b) = p {
                for_each_stmt_mut(b, f)
            }
        });
    }
}

/// Calls `f` on every expression of a block, nested blocks and sub-expressions included, in
/// source order.
pub fn for_each_expr_in<'a>(body: &'a [Stmt], f: &mut impl FnMut(&'a Expr)) {
    for_each_stmt(body, &mut |s: &'a Stmt| s.for_each_expr(|e| e.for_each_expr(f)));
}
