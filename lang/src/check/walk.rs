//! Plain walks over the tree: the names an expression mentions, nested blocks, declarations.

use crate::ast::*;
use crate::span::Span;

pub fn strip_parens(e: &Expr) -> &Expr {
    match &e.kind {
        ExprKind::Paren(x) => strip_parens(x),
        ExprKind::Number(..)
        | ExprKind::Bool(_)
        | ExprKind::Str(_)
        | ExprKind::Name(_)
        | ExprKind::Call { .. }
        | ExprKind::Field { .. }
        | ExprKind::Neg(_)
        | ExprKind::Not(_)
        | ExprKind::Binary { .. }
        | ExprKind::List(_)
        | ExprKind::Index { .. }
        | ExprKind::Error => e,
    }
}

/// Whether every path through a block ends in RETURN (docs/language.md, 'Declarations and scope').
pub(super) fn always_returns(body: &[Stmt]) -> bool {
    let Some(last) = body.last() else { return false };
    match &last.kind {
        StmtKind::Return(_) => true,
        StmtKind::If { branches, otherwise: Some(other) } => {
            branches.iter().all(|(_, b)| always_returns(b)) && always_returns(other)
        }
        StmtKind::Broken => true,
        StmtKind::If { otherwise: None, .. }
        | StmtKind::Const(_)
        | StmtKind::Var { .. }
        | StmtKind::Assign { .. }
        | StmtKind::AssignIndex { .. }
        | StmtKind::Call { .. }
        | StmtKind::While { .. }
        | StmtKind::For { .. }
        | StmtKind::Loop { .. }
        | StmtKind::Break
        | StmtKind::Continue
        | StmtKind::Move(_)
        | StmtKind::Speed(_)
        | StmtKind::Accel(_)
        | StmtKind::Magnet(_)
        | StmtKind::Wait(_)
        | StmtKind::Print(_)
        | StmtKind::Assert { .. } => false,
    }
}

/// Every name an expression refers to (lower-cased).
pub(super) fn collect_names<'a>(e: &'a Expr, out: &mut Vec<&'a str>) {
    match &e.kind {
        ExprKind::Name(n) => out.push(&n.name),
        ExprKind::Call { name, args } => {
            out.push(&name.name);
            for a in args {
                collect_names(a, out);
            }
        }
        ExprKind::Field { base, .. } => collect_names(base, out),
        ExprKind::Neg(x) | ExprKind::Not(x) | ExprKind::Paren(x) => collect_names(x, out),
        ExprKind::Binary { lhs, rhs, .. } => {
            collect_names(lhs, out);
            collect_names(rhs, out);
        }
        ExprKind::List(items) => items.iter().for_each(|a| collect_names(a, out)),
        ExprKind::Index { base, index } => {
            collect_names(base, out);
            collect_names(index, out);
        }
        ExprKind::Number(..) | ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::Error => {}
    }
}

pub(super) fn collect_names_block<'a>(body: &'a [Stmt], out: &mut Vec<&'a str>) {
    for s in body {
        for_each_expr(s, &mut |e| collect_names(e, out));
        for b in sub_blocks(s) {
            collect_names_block(b, out);
        }
    }
}

/// Calls `f` on each expression written directly in a statement (not in its sub-blocks).
pub(super) fn for_each_expr<'a>(s: &'a Stmt, f: &mut dyn FnMut(&'a Expr)) {
    match &s.kind {
        StmtKind::Const(c) => f(&c.value),
        StmtKind::Var { value, .. } | StmtKind::Assign { value, .. } => f(value),
        StmtKind::AssignIndex { index, value, .. } => {
            f(index);
            f(value);
        }
        StmtKind::Call { args, .. } => args.iter().for_each(f),
        StmtKind::If { branches, .. } => branches.iter().for_each(|(c, _)| f(c)),
        StmtKind::While { cond, .. } => f(cond),
        StmtKind::For { from, to, step, .. } => {
            f(from);
            f(to);
            if let Some(s) = step {
                f(s);
            }
        }
        StmtKind::Return(Some(e)) | StmtKind::Speed(e) | StmtKind::Accel(e) | StmtKind::Wait(e) => f(e),
        StmtKind::Print(v) => v.iter().for_each(f),
        StmtKind::Assert { cond, message } => {
            f(cond);
            if let Some(m) = message {
                f(m);
            }
        }
        StmtKind::Move(m) => {
            if let Some(v) = &m.via {
                f(v);
            }
            f(&m.target);
            for e in [&m.speed, &m.acc, &m.wobj].into_iter().flatten() {
                f(e);
            }
            if let Some(Zone::Radius(z)) = &m.zone {
                f(z);
            }
        }
        StmtKind::Return(None)
        | StmtKind::Loop { .. }
        | StmtKind::Break
        | StmtKind::Continue
        | StmtKind::Magnet(_)
        | StmtKind::Broken => {}
    }
}

/// The blocks nested directly in a statement.
pub fn sub_blocks(s: &Stmt) -> Vec<&[Stmt]> {
    match &s.kind {
        StmtKind::If { branches, otherwise } => {
            let mut v: Vec<&[Stmt]> = branches.iter().map(|(_, b)| b.as_slice()).collect();
            if let Some(o) = otherwise {
                v.push(o);
            }
            v
        }
        StmtKind::While { body, .. } | StmtKind::For { body, .. } | StmtKind::Loop { body } => vec![body],
        StmtKind::Const(_)
        | StmtKind::Var { .. }
        | StmtKind::Assign { .. }
        | StmtKind::AssignIndex { .. }
        | StmtKind::Call { .. }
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
        | StmtKind::Broken => Vec::new(),
    }
}

/// Where a local of this name is declared in a routine body, if anywhere.
pub(super) fn find_decl(body: &[Stmt], name: &str) -> Option<Span> {
    for s in body {
        let found = match &s.kind {
            StmtKind::Const(c) => (c.name.name == name).then_some(c.name.span),
            StmtKind::Var { name: n, .. } => (n.name == name).then_some(n.span),
            StmtKind::For { var, .. } => (var.name == name).then_some(var.span),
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
            | StmtKind::Broken => None,
        };
        if found.is_some() {
            return found;
        }
        for b in sub_blocks(s) {
            if let Some(f) = find_decl(b, name) {
                return Some(f);
            }
        }
    }
    None
}
