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
        StmtKind::Broken(_) => true,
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

/// Every name an expression refers to (lower-cased): its names and the functions it calls, not
/// its fields.
pub(super) fn collect_names<'a>(e: &'a Expr, out: &mut Vec<&'a str>) {
    e.for_each_expr(&mut |x| {
        if let ExprKind::Name(n) | ExprKind::Call { name: n, .. } = &x.kind {
            out.push(&n.name);
        }
    });
}

/// Every name the expressions of a block refer to, nested blocks included.
pub(super) fn collect_names_block<'a>(body: &'a [Stmt], out: &mut Vec<&'a str>) {
    for_each_stmt(body, &mut |s| s.for_each_expr(|e| collect_names(e, out)));
}

/// Where a local of this name is declared in a routine body, if anywhere: the first declaration
/// in source order.
pub(super) fn find_decl(body: &[Stmt], name: &str) -> Option<Span> {
    let mut found = None;
    for_each_stmt(body, &mut |s| {
        if found.is_none() {
            found = s.declared_name().filter(|n| n.name == name).map(|n| n.span);
        }
    });
    found
}
