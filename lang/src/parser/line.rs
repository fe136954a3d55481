//! One logical line as chumsky parses it, before lines are assembled into blocks.

use crate::ast::*;
use crate::span::Span;

/// One logical line.
#[derive(Clone, Debug)]
pub(super) enum Line {
    Program(Ident),
    Robot(String, Span),
    Scene(String, Span),
    Routine {
        kind: RoutineKind,
        name: Ident,
        params: Vec<Param>,
        ret: Option<TypeName>,
        ok: bool,
    },
    If(Expr),
    ElseIf(Expr),
    Else,
    While(Expr),
    For(Box<(Ident, Expr, Expr, Option<Expr>)>),
    Loop,
    End,
    /// A move with its options as written; `motion::motion` checks them.
    Motion(Box<MotionLine>),
    Stmt(StmtKind),
}

/// A move as written: kind, via point, target and options (`NAME=value` or a bare name).
pub(super) type MotionLine = (MoveKind, Option<Expr>, Expr, Vec<(Ident, Option<Expr>)>);

/// A name as written at a token: lower-cased, with the span of what was written.
pub(super) fn ident_of(src: &str, span: Span) -> Ident {
    Ident::new(src[span.start..span.end].to_ascii_lowercase(), span)
}
