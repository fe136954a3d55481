//! What a line that did not parse still tells about the block structure, read from its first
//! tokens by a small grammar of its own: a block opened, continued or closed, or a declared name,
//! so that one broken line does not make its block's END an error or its name unknown.

use super::line::{ident_of, Line};
use super::In;
use crate::ast::*;
use crate::lexer::{Kw, Tok};
use crate::span::Span;
use chumsky::input::Input;
use chumsky::prelude::*;

/// The line a broken line stands for: its block keyword with unknown parts, a declaration of its
/// name with an unknown value, or a broken statement with the names written on it.
pub(super) fn recover_line(src: &str, line: &[(Tok, Span)]) -> Line {
    let eoi = line.last().map_or(Span::default(), |(_, s)| Span::new(s.end, s.end));
    let line_ = recovery(src).parse(line.split_token_span(eoi)).into_output().flatten();
    line_.unwrap_or_else(|| Line::Stmt(StmtKind::Broken(mentions(src, line))))
}

/// The names written on a line (not fields after a `.`), for [`StmtKind::Broken`].
pub(super) fn mentions(src: &str, line: &[(Tok, Span)]) -> Box<[Ident]> {
    let after_dot = |i: usize| i > 0 && line[i - 1].0 == Tok::Dot;
    line.iter()
        .enumerate()
        .filter(|&(i, (t, _))| *t == Tok::Ident && !after_dot(i))
        .map(|(_, (_, sp))| ident_of(src, *sp))
        .collect()
}

fn recovery<'s>(src: &'s str) -> impl Parser<'s, In<'s>, Option<Line>, extra::Err<EmptyErr>> {
    let unknown = || Expr::new(ExprKind::Error, Span::default());
    let nameless = || Ident::new(String::new(), Span::default());
    let kw = |k: Kw| just(Tok::Kw(k));
    let name = select! { Tok::Ident = e => ident_of(src, e.span()) };
    let routine = |k: Kw, kind: RoutineKind| {
        kw(k).ignore_then(name.or_not()).map(move |name| Line::Routine {
            kind,
            name: name.unwrap_or_else(nameless),
            params: Vec::new(),
            ret: None,
            ok: false,
        })
    };
    // A declaration keeps its name, so that its uses are not reported as unknown too.
    let var = kw(Kw::Var)
        .ignore_then(name)
        .map(move |name| Line::Stmt(StmtKind::Var { name, ty: None, value: Box::new(unknown()) }));
    let constant = kw(Kw::Const).ignore_then(name).map(move |name| {
        let span = name.span;
        Line::Stmt(StmtKind::Const(Box::new(ConstDecl { name, ty: None, value: unknown(), span })))
    });
    let block_line = choice((
        kw(Kw::If).map(move |_| Line::If(unknown())),
        kw(Kw::Elseif).map(move |_| Line::ElseIf(unknown())),
        kw(Kw::Else).to(Line::Else),
        kw(Kw::While).map(move |_| Line::While(unknown())),
        kw(Kw::For).map(move |_| Line::For(Box::new((nameless(), unknown(), unknown(), None)))),
        kw(Kw::Loop).to(Line::Loop),
        kw(Kw::End).to(Line::End),
        routine(Kw::Proc, RoutineKind::Proc),
        routine(Kw::Func, RoutineKind::Func),
        var,
        constant,
    ));
    // Any other line is one statement (broken), and opens or closes no block.
    block_line.or_not().then_ignore(any().repeated())
}
