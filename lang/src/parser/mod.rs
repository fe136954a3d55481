//! The parser: tokens to the syntax tree (docs/language.md, 'Declarations and scope' and
//! 'Statements').
//!
//! The language has one statement per line, so parsing goes in two small steps:
//! 1. chumsky parses the file as a sequence of logical lines, each into a `Line` (a statement, a
//!    declaration or a block header such as `IF c THEN` or `END`), in one call over the lexer's
//!    tokens as they are, with errors that cost nothing. A line that does not parse is skipped to
//!    its end and parsed again on its own with rich errors: it reports one E100 at its first
//!    error, and the rest of the file is unaffected. This grammar is the only description of a
//!    line's syntax.
//! 2. `blocks::build` assembles the lines into blocks with an explicit stack — no recursion however
//!    deep the nesting — and reports every block still open (E101) at its opening keyword.

use crate::ast::*;
use crate::diag::{Code, Diagnostic};
use crate::lexer::{Kw, Lexed, Tok};
use crate::span::Span;
use chumsky::error::{Rich, RichPattern, RichReason};
use chumsky::input::{Input, MappedInput};
use chumsky::pratt::{infix, left, none, prefix};
use chumsky::prelude::*;

mod blocks;
mod hints;
mod line;
mod motion;
mod recover;

pub use blocks::MAX_BLOCK_DEPTH;
pub use hints::{habit, HABITS};

use blocks::build;
use line::{ident_of, Line};
use motion::motion;
use recover::recover_line;

pub(super) type In<'s> = MappedInput<'s, Tok, Span, &'s [(Tok, Span)]>;

/// The parser of one line, generic over its error type: parsing runs first with errors that
/// cost nothing, and again with [`Rich`] errors only for a line that fails.
fn line_parser<'s, Err>(src: &'s str, strings: &'s [String]) -> impl Parser<'s, In<'s>, Line, extra::Err<Err>> + Clone
where
    Err: chumsky::error::Error<'s, In<'s>> + chumsky::label::LabelError<'s, In<'s>, &'static str> + 's,
{
    let ident = select! { Tok::Ident = e => ident_of(src, e.span()) }.labelled("a name");
    let word = move |w: &'static str| {
        select! { Tok::Ident = e => { let sp: Span = e.span(); sp } }
            .filter(move |sp: &Span| src[sp.start..sp.end].eq_ignore_ascii_case(w))
            .labelled(w)
    };
    let kw = |k: Kw| just(Tok::Kw(k));

    let expr = recursive(|expr| {
        let args = expr
            .clone()
            .separated_by(just(Tok::Comma))
            .collect::<Vec<Expr>>()
            .delimited_by(just(Tok::LParen), just(Tok::RParen));
        let literal = select! {
            Tok::Number(v, u) => ExprKind::Number(v, u),
            Tok::Kw(Kw::True) => ExprKind::Bool(true),
            Tok::Kw(Kw::False) => ExprKind::Bool(false),
            Tok::Str(i) => ExprKind::Str(strings.get(i as usize).cloned().unwrap_or_default()),
            Tok::Error => ExprKind::Error,
        };
        let name_or_call = ident.then(args.or_not()).map(|(name, args)| match args {
            Some(args) => ExprKind::Call { name, args: args.into_boxed_slice() },
            None => ExprKind::Name(name),
        });
        let paren =
            expr.clone().delimited_by(just(Tok::LParen), just(Tok::RParen)).map(|e: Expr| ExprKind::Paren(Box::new(e)));
        let list = expr
            .clone()
            .separated_by(just(Tok::Comma))
            .allow_trailing()
            .collect::<Vec<Expr>>()
            .delimited_by(just(Tok::LBracket), just(Tok::RBracket))
            .map(|items| ExprKind::List(items.into_boxed_slice()));
        let atom = choice((literal, name_or_call, paren, list))
            .map_with(|kind, e| Expr::new(kind, e.span()))
            .labelled("an expression");
        // Postfix parts: `.field` and `[index]`, left to right.
        let postfix = choice((
            just(Tok::Dot).ignore_then(ident).map(Postfix::Field),
            expr.clone()
                .delimited_by(just(Tok::LBracket), just(Tok::RBracket))
                .map_with(|i: Expr, e| Postfix::Index(i, e.span())),
        ));
        let field = atom.foldl(postfix.repeated(), |base, part| match part {
            Postfix::Field(field) => {
                let span = base.span.to(field.span);
                Expr::new(ExprKind::Field { base: Box::new(base), field }, span)
            }
            Postfix::Index(index, at) => {
                let span = base.span.to(at);
                Expr::new(ExprKind::Index { base: Box::new(base), index: Box::new(index) }, span)
            }
        });
        macro_rules! bin {
            () => {
                |l: Expr, op: BinOp, r: Expr, _| {
                    let span = l.span.to(r.span);
                    Expr::new(ExprKind::Binary { op, lhs: Box::new(l), rhs: Box::new(r) }, span)
                }
            };
        }
        // One operator parser per precedence level: a single token match instead of one try
        // per operator keeps the Pratt loop short.
        let mul_op = select! {
            Tok::Star => BinOp::Mul, Tok::Slash => BinOp::Div,
            Tok::Kw(Kw::Mod) => BinOp::Mod, Tok::Kw(Kw::Div) => BinOp::IntDiv,
        }
        .labelled("an operator");
        let add_op = select! { Tok::Plus => BinOp::Add, Tok::Minus => BinOp::Sub }.labelled("an operator");
        let cmp_op = select! {
            Tok::Eq => BinOp::Eq, Tok::Ne => BinOp::Ne, Tok::Lt => BinOp::Lt,
            Tok::Le => BinOp::Le, Tok::Gt => BinOp::Gt, Tok::Ge => BinOp::Ge,
        }
        .labelled("an operator");
        field.pratt((
            prefix(7, just(Tok::Minus).map_with(|_, e| e.span()), |op: Span, rhs: Expr, _| {
                let span = op.to(rhs.span);
                Expr::new(ExprKind::Neg(Box::new(rhs)), span)
            }),
            infix(left(6), mul_op, bin!()),
            infix(left(5), add_op, bin!()),
            infix(none(4), cmp_op, bin!()),
            prefix(3, kw(Kw::Not).map_with(|_, e| e.span()), |op: Span, rhs: Expr, _| {
                let span = op.to(rhs.span);
                Expr::new(ExprKind::Not(Box::new(rhs)), span)
            }),
            infix(left(2), kw(Kw::And).to(BinOp::And), bin!()),
            infix(left(1), kw(Kw::Or).to(BinOp::Or), bin!()),
        ))
    });

    let base_type = choice((
        ident.map(|i| TypeName { name: i.name.to_ascii_uppercase(), span: i.span }),
        select! { Tok::Kw(Kw::Speed) = e => TypeName { name: "SPEED".into(), span: e.span() } },
        select! { Tok::Kw(Kw::Accel) = e => TypeName { name: "ACCEL".into(), span: e.span() } },
    ))
    .labelled("a type");
    // `LIST OF T` (LIST and OF are not reserved); a list of lists parses, and the checker refuses it.
    let type_name = word("list")
        .then_ignore(word("of"))
        .repeated()
        .count()
        .then(base_type)
        .map_with(|(lists, t), e| match lists {
            0 => t,
            n => TypeName { name: format!("{}{}", "LIST OF ".repeat(n), t.name), span: e.span() },
        })
        .labelled("a type");
    let annotation = just(Tok::Colon).ignore_then(type_name).or_not();
    let string = select! { Tok::Str(i) = e => (strings.get(i as usize).cloned().unwrap_or_default(), e.span()) };

    let const_decl =
        kw(Kw::Const).ignore_then(ident).then(annotation).then_ignore(just(Tok::Eq)).then(expr.clone()).map_with(
            |((name, ty), value), e| StmtKind::Const(Box::new(ConstDecl { name, ty, value, span: e.span() })),
        );
    let var_decl = kw(Kw::Var)
        .ignore_then(ident)
        .then(annotation)
        .then_ignore(just(Tok::Eq))
        .then(expr.clone())
        .map(|((name, ty), value)| StmtKind::Var { name, ty, value: Box::new(value) });

    let param = ident.then_ignore(just(Tok::Colon)).then(type_name).map(|(name, ty)| Param { name, ty });
    let params =
        param.separated_by(just(Tok::Comma)).collect::<Vec<_>>().delimited_by(just(Tok::LParen), just(Tok::RParen));
    let proc_header = kw(Kw::Proc).ignore_then(ident).then(params).map(|(name, params)| Line::Routine {
        kind: RoutineKind::Proc,
        name,
        params,
        ret: None,
        ok: true,
    });
    let func_header =
        kw(Kw::Func).ignore_then(ident).then(params).then_ignore(just(Tok::Colon)).then(type_name).map(
            |((name, params), ret)| Line::Routine { kind: RoutineKind::Func, name, params, ret: Some(ret), ok: true },
        );

    // Motion options: `NAME=value` or `FINE`, checked against the move kind afterwards.
    // A value is required after `=`; a name without `=` (FINE, or a mistake) has none.
    let option = ident.then(
        just(Tok::Eq).ignore_then(expr.clone()).map(Some).or(any().filter(|t: &Tok| *t != Tok::Eq).rewind().to(None)),
    );
    let options = option.repeated().collect::<Vec<(Ident, Option<Expr>)>>();
    let movj = kw(Kw::Movj).to(MoveKind::Joint).then(expr.clone().map(|t| (None, t)));
    let movl = kw(Kw::Movl).to(MoveKind::Linear).then(expr.clone().map(|t| (None, t)));
    let movc = kw(Kw::Movc)
        .to(MoveKind::Circular)
        .then(expr.clone().then_ignore(just(Tok::Comma)).then(expr.clone()).map(|(v, t)| (Some(v), t)));
    let motion = choice((movj, movl, movc))
        .then(options)
        .map(|((kind, (via, target)), opts)| Line::Motion(Box::new((kind, via, target, opts))));

    let magnet = kw(Kw::Magnet).ignore_then(choice((word("on").to(true), word("off").to(false)))).map(StmtKind::Magnet);
    let print = kw(Kw::Print)
        .ignore_then(expr.clone().separated_by(just(Tok::Comma)).at_least(1).collect::<Vec<_>>())
        .map(StmtKind::Print);
    let assert = kw(Kw::Assert)
        .ignore_then(expr.clone())
        .then(just(Tok::Comma).ignore_then(expr.clone()).or_not())
        .map(|(cond, message)| StmtKind::Assert { cond: Box::new(cond), message: message.map(Box::new) });
    let call_args = expr
        .clone()
        .separated_by(just(Tok::Comma))
        .collect::<Vec<Expr>>()
        .delimited_by(just(Tok::LParen), just(Tok::RParen));
    let index = expr.clone().delimited_by(just(Tok::LBracket), just(Tok::RBracket));
    let assign_or_call = ident
        .then(choice((
            just(Tok::Eq).ignore_then(expr.clone()).map(Target::Assign),
            call_args.map(Target::Call),
            index.then_ignore(just(Tok::Eq)).then(expr.clone()).map(|(i, v)| Target::Index(i, v)),
        )))
        .map(|(name, rest)| match rest {
            Target::Assign(value) => StmtKind::Assign { target: name, value: Box::new(value) },
            Target::Call(args) => StmtKind::Call { name, args },
            Target::Index(index, value) => {
                StmtKind::AssignIndex { target: name, index: Box::new(index), value: Box::new(value) }
            }
        });

    // Alternatives in order of how often lines start with them: each miss costs a token match.
    let stmt = choice((
        assign_or_call,
        var_decl,
        const_decl,
        kw(Kw::Wait).ignore_then(expr.clone()).map(|e| StmtKind::Wait(Box::new(e))),
        kw(Kw::Speed).ignore_then(expr.clone()).map(|e| StmtKind::Speed(Box::new(e))),
        kw(Kw::Accel).ignore_then(expr.clone()).map(|e| StmtKind::Accel(Box::new(e))),
        magnet,
        print,
        assert,
        kw(Kw::Return).ignore_then(expr.clone().or_not()).map(|e| StmtKind::Return(e.map(Box::new))),
        kw(Kw::Break).to(StmtKind::Break),
        kw(Kw::Continue).to(StmtKind::Continue),
    ))
    .map(Line::Stmt);

    let for_header = kw(Kw::For)
        .ignore_then(ident)
        .then_ignore(just(Tok::Eq))
        .then(expr.clone())
        .then_ignore(kw(Kw::To))
        .then(expr.clone())
        .then(kw(Kw::Step).ignore_then(expr.clone()).or_not())
        .then_ignore(kw(Kw::Do))
        .map(|(((var, from), to), step)| Line::For(Box::new((var, from, to, step))));

    choice((
        motion,
        stmt,
        kw(Kw::End).to(Line::End),
        kw(Kw::If).ignore_then(expr.clone()).then_ignore(kw(Kw::Then)).map(Line::If),
        for_header,
        kw(Kw::While).ignore_then(expr.clone()).then_ignore(kw(Kw::Do)).map(Line::While),
        kw(Kw::Loop).to(Line::Loop),
        kw(Kw::Elseif).ignore_then(expr.clone()).then_ignore(kw(Kw::Then)).map(Line::ElseIf),
        kw(Kw::Else).to(Line::Else),
        proc_header,
        func_header,
        kw(Kw::Program).ignore_then(ident).map(Line::Program),
        kw(Kw::Robot).ignore_then(string).map(|(s, sp)| Line::Robot(s, sp)),
        kw(Kw::Scene).ignore_then(string).map(|(s, sp)| Line::Scene(s, sp)),
    ))
}

/// A postfix part of an expression.
#[derive(Clone)]
enum Postfix {
    Field(Ident),
    Index(Expr, Span),
}

/// What follows the name at the start of a statement.
#[derive(Clone)]
enum Target {
    Assign(Expr),
    Call(Vec<Expr>),
    Index(Expr, Expr),
}

fn describe_pattern(p: &RichPattern<'_, Tok>) -> String {
    match p {
        RichPattern::Token(t) => t.describe(),
        RichPattern::Label(l) => l.to_string(),
        RichPattern::Identifier(i) => format!("`{i}`"),
        RichPattern::Any => "something".into(),
        RichPattern::SomethingElse => "something else".into(),
        RichPattern::EndOfInput => "end of line".into(),
        _ => "something else".into(),
    }
}

fn syntax_error(src: &str, err: &Rich<'_, Tok, Span>) -> Diagnostic {
    let span: Span = *err.span();
    match err.reason() {
        RichReason::Custom(msg) => Diagnostic::new(Code::E100, span, msg.clone()),
        RichReason::ExpectedFound { expected, found } => {
            let found_text = match found.as_deref() {
                Some(Tok::Newline) | None => "end of line".to_string(),
                Some(Tok::Str(_)) => "a string".to_string(),
                Some(_) => format!("`{}`", src.get(span.start..span.end).unwrap_or("?")),
            };
            // An expression may start with `-` or NOT: where one is expected, saying so adds
            // nothing. What may follow an operand is named together as "an operator".
            let wants_expr = expected.iter().any(|p| matches!(p, RichPattern::Label(l) if *l == "an expression"));
            let mut names: Vec<String> = expected
                .iter()
                .filter_map(|p| {
                    if let RichPattern::Token(t) = p {
                        if wants_expr && t.is_prefix() {
                            return None;
                        }
                        if t.follows_operand() {
                            return Some("an operator".to_string());
                        }
                    }
                    Some(describe_pattern(p))
                })
                .collect();
            names.sort();
            names.dedup();
            let expected_text = match names.len() {
                0 => String::new(),
                1 => format!(", expected {}", names[0]),
                _ => {
                    let last = names.pop().unwrap_or_default();
                    format!(", expected {} or {last}", names.join(", "))
                }
            };
            Diagnostic::new(Code::E100, span, format!("unexpected {found_text}{expected_text}"))
        }
    }
}

/// Where a syntax error is, and whether a name was one of the things expected there.
fn expects_name(err: &Rich<'_, Tok, Span>) -> (Span, bool) {
    let name = err.expected().any(|p| matches!(p, RichPattern::Label(l) if *l == "a name"));
    (*err.span(), name)
}

/// What the file parser makes of one logical line: the line and its span (from its first token to
/// its line break), or the span of a line it could not parse.
enum Parsed1 {
    Line(Line, Span),
    Failed(Span),
}

/// The whole file as logical lines, in one pass with errors that cost nothing: a line that does
/// not parse is skipped to its line break and left for [`parse`] to parse again on its own.
fn file_parser<'s>(src: &'s str, strings: &'s [String]) -> impl Parser<'s, In<'s>, Vec<Parsed1>, extra::Err<EmptyErr>> {
    let newline = just(Tok::Newline).map_with(|_, e| -> Span { e.span() });
    let line_span = |e: Span, nl: Span| Span::new(e.start, nl.start.max(e.start));
    let line = line_parser::<EmptyErr>(src, strings)
        .then(newline)
        .map_with(move |(line, nl), e| Parsed1::Line(line, line_span(e.span(), nl)));
    let skipped = any()
        .filter(|t: &Tok| *t != Tok::Newline)
        .repeated()
        .then(newline)
        .map_with(move |((), nl), e| Parsed1::Failed(line_span(e.span(), nl)));
    choice((line, skipped)).repeated().collect()
}

/// The parser's result: the tree, and the diagnostics of lexing and parsing in source order.
pub struct Parsed {
    pub program: Program,
    pub diagnostics: Vec<Diagnostic>,
}

/// Parses a whole file. Never fails: a broken line becomes [`StmtKind::Broken`] and a diagnostic.
pub fn parse(src: &str, lexed: &Lexed) -> Parsed {
    let toks = lexed.tokens.as_slice();
    let mut diags = lexed.diagnostics.clone();
    let eoi = toks.last().map_or(Span::new(src.len(), src.len()), |(_, s)| Span::new(s.end, s.end));
    let parsed = file_parser(src, &lexed.strings).parse(toks.split_token_span(eoi)).into_output().unwrap_or_default();
    let mut rich = None;
    let mut lexical = lexed.diagnostics.iter().filter_map(|d| d.span).peekable();
    let mut lines = Vec::with_capacity(parsed.len());
    for p in parsed {
        let (line, span) = match p {
            Parsed1::Line(line, span) => (line, span),
            Parsed1::Failed(span) => {
                // The line's tokens, its line break included.
                let first = toks.partition_point(|(_, s)| s.start < span.start);
                let Some(len) = toks[first..].iter().position(|(t, _)| *t == Tok::Newline) else { continue };
                let line_toks = &toks[first..=first + len];
                if len == 0 {
                    continue; // an empty line (only at the start of a file)
                }
                let rich = rich.get_or_insert_with(|| {
                    line_parser::<Rich<'_, Tok, Span>>(src, &lexed.strings)
                        .then_ignore(just(Tok::Newline))
                        .then_ignore(end())
                });
                let last = line_toks[len].1;
                let errs = rich.parse(line_toks.split_token_span(Span::new(last.end, last.end))).into_errors();
                // A lexical error on this line was already reported: do not pile a syntax error on it.
                while lexical.peek().is_some_and(|s| s.end <= span.start) {
                    lexical.next();
                }
                let had_lexical = lexical.peek().is_some_and(|s| s.start <= span.end);
                if !had_lexical {
                    if let Some(e) = errs.first() {
                        let hint = hints::line_hint(src, line_toks, Some(expects_name(e)));
                        diags.push(hint.unwrap_or_else(|| syntax_error(src, e)));
                    }
                }
                let recovered =
                    if hints::is_foreign_end(src, line_toks) { Line::End } else { recover_line(src, line_toks) };
                (recovered, span)
            }
        };
        let line = match line {
            Line::Motion(m) => {
                let (kind, via, target, opts) = *m;
                Line::Stmt(motion(src, kind, via, target, opts, &mut diags))
            }
            other @ (Line::Program(_)
            | Line::Robot(..)
            | Line::Scene(..)
            | Line::Routine { .. }
            | Line::If(_)
            | Line::ElseIf(_)
            | Line::Else
            | Line::While(_)
            | Line::For(_)
            | Line::Loop
            | Line::End
            | Line::Stmt(_)) => other,
        };
        lines.push((line, span));
    }
    let mut program = build(src, lines, &mut diags);
    program.number();
    crate::diag::sort(&mut diags);
    Parsed { program, diagnostics: diags }
}
