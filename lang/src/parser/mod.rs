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
use chumsky::error::Rich;
use chumsky::input::{Input, MappedInput};
use chumsky::prelude::*;

mod blocks;
mod errors;
mod foreign;
mod hints;
mod line;
mod motion;
mod recover;

pub use blocks::MAX_BLOCK_DEPTH;
pub use hints::{habit, HABITS};

use blocks::build;
use errors::Errors;
use errors::{expects_name, syntax_error, Label};
use line::{ident_of, Line};
use motion::motion;
use recover::recover_line;

pub(super) type In<'s> = MappedInput<'s, Tok, Span, &'s [(Tok, Span)]>;

/// The parser of one line, generic over its error type: parsing runs first with errors that
/// cost nothing, and again with [`Rich`] errors only for a line that fails.
fn line_parser<'s, Err: Errors<'s>>(
    src: &'s str,
    strings: &'s [String],
) -> impl Parser<'s, In<'s>, Line, extra::Err<Err>> + Clone {
    let ident = select! { Tok::Ident = e => ident_of(src, e.span()) }.label::<Err>("a name");
    let word = move |w: &'static str| {
        select! { Tok::Ident = e => { let sp: Span = e.span(); sp } }
            .filter(move |sp: &Span| src[sp.start..sp.end].eq_ignore_ascii_case(w))
            .label::<Err>(w)
    };
    let kw = |k: Kw| just(Tok::Kw(k));

    // The expression parser gives boxed expressions: an expression is moved through several
    // combinators (and into and out of every operator the Pratt loop tries), and a box moves in
    // one word; most places keep it boxed anyway (operands, statement parts).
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
            expr.clone().delimited_by(just(Tok::LParen), just(Tok::RParen)).map(|e| ExprKind::Paren(Box::new(e)));
        let list = expr
            .clone()
            .separated_by(just(Tok::Comma))
            .allow_trailing()
            .collect::<Vec<Expr>>()
            .delimited_by(just(Tok::LBracket), just(Tok::RBracket))
            .map(|items| ExprKind::List(items.into_boxed_slice()));
        let atom = choice((literal, name_or_call, paren, list))
            .map_with(|kind, e| Expr::new(kind, e.span()))
            .label_clone::<Err>("an expression");
        // Postfix parts: `.field` and `[index]`, left to right.
        let postfix = choice((
            just(Tok::Dot).ignore_then(ident).map(Postfix::Field),
            expr.clone()
                .delimited_by(just(Tok::LBracket), just(Tok::RBracket))
                .map_with(|i: Expr, e| Postfix::Index(Box::new(i), e.span())),
        ));
        let field = atom.foldl(postfix.repeated(), |base, part| match part {
            Postfix::Field(field) => {
                let span = base.span.to(field.span);
                Expr::new(ExprKind::Field { base: Box::new(base), field }, span)
            }
            Postfix::Index(index, at) => {
                let span = base.span.to(at);
                Expr::new(ExprKind::Index { base: Box::new(base), index }, span)
            }
        });
        macro_rules! bin {
            () => {
                |lhs: Expr, (op, rhs): (BinOp, Expr)| {
                    let span = lhs.span.to(rhs.span);
                    Expr::new(ExprKind::Binary { op, lhs: Box::new(lhs), rhs: Box::new(rhs) }, span)
                }
            };
        }
        // One operator parser per precedence level: a single token match instead of one try
        // per operator.
        let mul_op = select! {
            Tok::Star => BinOp::Mul, Tok::Slash => BinOp::Div,
            Tok::Kw(Kw::Mod) => BinOp::Mod, Tok::Kw(Kw::Div) => BinOp::IntDiv,
        }
        .label::<Err>("an operator");
        let add_op = select! { Tok::Plus => BinOp::Add, Tok::Minus => BinOp::Sub }.label::<Err>("an operator");
        let cmp_op = select! {
            Tok::Eq => BinOp::Eq, Tok::Ne => BinOp::Ne, Tok::Lt => BinOp::Lt,
            Tok::Le => BinOp::Le, Tok::Gt => BinOp::Gt, Tok::Ge => BinOp::Ge,
        }
        .label::<Err>("an operator");
        // Most expressions are one literal or name with nothing after it that could continue
        // the expression: the shortcut takes those without trying every level's operator.
        // Only leaves (no sub-expression) take it, so what it leaves to the full parser is
        // parsed again by one token.
        let ends = any().filter(|t: &Tok| !t.follows_operand() && *t != Tok::LParen).rewind();
        let leaf = choice((literal, ident.map(ExprKind::Name))).map_with(|kind, e| Expr::new(kind, e.span()));
        // Look first, then build: a leaf not followed by an end is not built to be dropped.
        let shortcut = any().then(ends).rewind().ignore_then(leaf);
        // The precedence levels, loosest last: unary `-` and NOT, `* / MOD DIV`, `+ -`, one
        // comparison (they do not chain), AND, OR. NOT takes everything down to a comparison,
        // wherever it stands (`a * NOT b + c` is `a * (NOT (b + c))`).
        let full = recursive(|comparison| {
            let unary = recursive(|unary| {
                choice((
                    field.clone(),
                    just(Tok::Minus).map_with(|_, e| -> Span { e.span() }).then(unary).map(
                        |(op, rhs): (Span, Expr)| {
                            let span = op.to(rhs.span);
                            Expr::new(ExprKind::Neg(Box::new(rhs)), span)
                        },
                    ),
                    kw(Kw::Not).map_with(|_, e| -> Span { e.span() }).then(comparison).map(
                        |(op, rhs): (Span, Expr)| {
                            let span = op.to(rhs.span);
                            Expr::new(ExprKind::Not(Box::new(rhs)), span)
                        },
                    ),
                ))
            });
            let product = unary.clone().foldl(mul_op.then(unary).repeated(), bin!());
            let sum = product.clone().foldl(add_op.then(product).repeated(), bin!());
            // One comparison: a second right after it (`a < b < c`) is left unparsed, an error.
            sum.clone().then(cmp_op.then(sum).then_ignore(cmp_op.not()).or_not()).map(|(lhs, rest)| match rest {
                None => lhs,
                Some((op, rhs)) => bin!()(lhs, (op, rhs)),
            })
        });
        let conjunction = full.clone().foldl(kw(Kw::And).to(BinOp::And).then(full).repeated(), bin!());
        let full = conjunction.clone().foldl(kw(Kw::Or).to(BinOp::Or).then(conjunction).repeated(), bin!());
        Err::shortcut(shortcut, full)
    });
    let boxed = expr.clone().map(Box::new);

    let base_type = choice((
        ident.map(|i| TypeName { name: i.name.to_ascii_uppercase(), span: i.span }),
        select! { Tok::Kw(Kw::Speed) = e => TypeName { name: "SPEED".into(), span: e.span() } },
        select! { Tok::Kw(Kw::Accel) = e => TypeName { name: "ACCEL".into(), span: e.span() } },
    ))
    .label::<Err>("a type");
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
        .label::<Err>("a type");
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
        .then(boxed.clone())
        .map(|((name, ty), value)| StmtKind::Var { name, ty, value });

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
    let movj_movl = select! { Tok::Kw(Kw::Movj) => MoveKind::Joint, Tok::Kw(Kw::Movl) => MoveKind::Linear }
        .then(expr.clone().map(|t| (None, t)));
    let movc = kw(Kw::Movc)
        .to(MoveKind::Circular)
        .then(expr.clone().then_ignore(just(Tok::Comma)).then(expr.clone()).map(|(v, t)| (Some(v), t)));
    let motion = choice((movj_movl, movc))
        .then(options)
        .map(|((kind, (via, target)), opts)| Line::Motion(Box::new((kind, via, target, opts))));

    let magnet = kw(Kw::Magnet).ignore_then(choice((word("on").to(true), word("off").to(false)))).map(StmtKind::Magnet);
    let print = kw(Kw::Print)
        .ignore_then(expr.clone().separated_by(just(Tok::Comma)).at_least(1).collect::<Vec<_>>())
        .map(StmtKind::Print);
    let assert = kw(Kw::Assert)
        .ignore_then(boxed.clone())
        .then(just(Tok::Comma).ignore_then(boxed.clone()).or_not())
        .map(|(cond, message)| StmtKind::Assert { cond, message });
    let call_args = expr
        .clone()
        .separated_by(just(Tok::Comma))
        .collect::<Vec<Expr>>()
        .delimited_by(just(Tok::LParen), just(Tok::RParen));
    let index = boxed.clone().delimited_by(just(Tok::LBracket), just(Tok::RBracket));
    let assign_or_call = ident
        .then(choice((
            just(Tok::Eq).ignore_then(boxed.clone()).map(Target::Assign),
            call_args.map(Target::Call),
            index.then_ignore(just(Tok::Eq)).then(boxed.clone()).map(|(i, v)| Target::Index(i, v)),
        )))
        .map(|(name, rest)| match rest {
            Target::Assign(value) => StmtKind::Assign { target: name, value },
            Target::Call(args) => StmtKind::Call { name, args },
            Target::Index(index, value) => StmtKind::AssignIndex { target: name, index, value },
        });

    let for_header = kw(Kw::For)
        .ignore_then(ident)
        .then_ignore(just(Tok::Eq))
        .then(expr.clone())
        .then_ignore(kw(Kw::To))
        .then(expr.clone())
        .then(kw(Kw::Step).ignore_then(expr.clone()).or_not())
        .then_ignore(kw(Kw::Do))
        .map(|(((var, from), to), step)| Line::For(Box::new((var, from, to, step))));

    // Alternatives in order of how often lines start with them: each miss costs a token match.
    // A line starts with a name (an assignment or a call) or with a keyword.
    let one_word = select! {
        Tok::Kw(Kw::End) => Line::End,
        Tok::Kw(Kw::Else) => Line::Else,
        Tok::Kw(Kw::Loop) => Line::Loop,
        Tok::Kw(Kw::Break) => Line::Stmt(StmtKind::Break),
        Tok::Kw(Kw::Continue) => Line::Stmt(StmtKind::Continue),
    };
    let keyword_line = choice((
        motion,
        one_word,
        kw(Kw::If).ignore_then(expr.clone()).then_ignore(kw(Kw::Then)).map(Line::If),
        kw(Kw::Wait).ignore_then(boxed.clone()).map(|e| Line::Stmt(StmtKind::Wait(e))),
        magnet.map(Line::Stmt),
        for_header,
        var_decl.map(Line::Stmt),
        const_decl.map(Line::Stmt),
        print.map(Line::Stmt),
        kw(Kw::Speed).ignore_then(boxed.clone()).map(|e| Line::Stmt(StmtKind::Speed(e))),
        kw(Kw::Accel).ignore_then(boxed.clone()).map(|e| Line::Stmt(StmtKind::Accel(e))),
        kw(Kw::While).ignore_then(expr.clone()).then_ignore(kw(Kw::Do)).map(Line::While),
        kw(Kw::Elseif).ignore_then(expr.clone()).then_ignore(kw(Kw::Then)).map(Line::ElseIf),
        kw(Kw::Return).ignore_then(boxed.clone().or_not()).map(|e| Line::Stmt(StmtKind::Return(e))),
        assert.map(Line::Stmt),
        proc_header,
        func_header,
        kw(Kw::Program).ignore_then(ident).map(Line::Program),
        kw(Kw::Robot).ignore_then(string).map(|(s, sp)| Line::Robot(s, sp)),
        kw(Kw::Scene).ignore_then(string).map(|(s, sp)| Line::Scene(s, sp)),
    ))
    .label_clone::<Err>("a statement");
    choice((assign_or_call.map(Line::Stmt), keyword_line))
}

/// A postfix part of an expression.
#[derive(Clone)]
enum Postfix {
    Field(Ident),
    Index(Box<Expr>, Span),
}

/// What follows the name at the start of a statement.
#[derive(Clone)]
enum Target {
    Assign(Box<Expr>),
    Call(Vec<Expr>),
    Index(Box<Expr>, Box<Expr>),
}

/// What the file parser makes of one logical line: the line and its span (from its first token to
/// its line break), or the span of a line it could not parse.
enum Parsed1 {
    Line(Line, Span),
    Failed(Span),
}

/// The whole file as logical lines, in one pass with errors that cost nothing: a line that does
/// not parse is skipped to its line break and left for [`parse`] to parse again on its own.
fn file_parser<'s>(
    src: &'s str,
    strings: &'s [String],
    lines: usize,
) -> impl Parser<'s, In<'s>, Vec<Parsed1>, extra::Err<EmptyErr>> {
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
    // Into a vector of the right size from the start: lines are large, and growing would move
    // them all several times.
    empty().map(move |()| Vec::with_capacity(lines)).foldl(choice((line, skipped)).repeated(), |mut v, p| {
        v.push(p);
        v
    })
}

/// The parser's result: the tree, and the diagnostics of lexing and parsing in source order.
pub struct Parsed {
    pub program: Program,
    pub diagnostics: Vec<Diagnostic>,
}

/// Lines the file parser skipped, parsed again one by one with rich errors (E100 and the hints)
/// and read for what they still say about blocks.
struct Reparse<'s, L: Iterator<Item = Span>> {
    src: &'s str,
    toks: &'s [(Tok, Span)],
    strings: &'s [String],
    /// The spans of the lexical errors, in order: a line with one gets no syntax error too.
    lexical: std::iter::Peekable<L>,
    /// The `;`s that end lines (`Lexed::semicolons`) not yet reported: a foreign line's
    /// translation takes its own, and [`parse`] reports the others.
    semicolons: Vec<Span>,
}

impl<L: Iterator<Item = Span>> Reparse<'_, L> {
    /// The `;` that ends the line `span`, if there is one.
    fn semicolon(&self, span: Span) -> Option<usize> {
        let i = self.semicolons.partition_point(|s| s.start < span.start);
        self.semicolons.get(i).is_some_and(|s| s.end <= span.end).then_some(i)
    }
}

impl<'s, L: Iterator<Item = Span>> Reparse<'s, L> {
    fn line(&mut self, span: Span, diags: &mut Vec<Diagnostic>) -> Option<Line> {
        let (src, toks) = (self.src, self.toks);
        // The line's tokens, its line break included.
        let first = toks.partition_point(|(_, s)| s.start < span.start);
        let len = toks[first..].iter().position(|(t, _)| *t == Tok::Newline)?;
        if len == 0 {
            return None; // an empty line (only at the start of a file)
        }
        let line_toks = &toks[first..=first + len];
        let last = line_toks[len].1;
        let rich =
            line_parser::<Rich<'_, Tok, Span>>(src, self.strings).then_ignore(just(Tok::Newline)).then_ignore(end());
        let errs = rich.parse(line_toks.split_token_span(Span::new(last.end, last.end))).into_errors();
        while self.lexical.peek().is_some_and(|s| s.end <= span.start) {
            self.lexical.next();
        }
        let had_lexical = self.lexical.peek().is_some_and(|s| s.start <= span.end);
        // A motion line of RAPID or KRL: one diagnostic with the whole line in armc, which covers
        // its `;` and the characters armc has no token for (`\WObj`), understood one by one.
        let semicolon = self.semicolon(span);
        if let Some(d) = foreign::translate(src, line_toks, semicolon.map(|i| self.semicolons[i])) {
            if let Some(i) = semicolon {
                self.semicolons.remove(i);
            }
            if had_lexical {
                let inside = |s: Span| span.start <= s.start && s.end <= span.end;
                diags.retain(|x| !(x.code == Code::E100 && x.span.is_some_and(inside)));
            }
            diags.push(d);
            return Some(Line::Stmt(StmtKind::Broken(recover::mentions(src, line_toks))));
        }
        if !had_lexical {
            if let Some(e) = errs.first() {
                let hint = hints::line_hint(src, line_toks, Some(expects_name(e)));
                diags.push(hint.unwrap_or_else(|| syntax_error(src, e)));
            }
        }
        Some(if hints::is_foreign_end(src, line_toks) { Line::End } else { recover_line(src, line_toks) })
    }
}

/// Parses a whole file. Never fails: a broken line becomes [`StmtKind::Broken`] and a diagnostic.
pub fn parse(src: &str, lexed: &Lexed) -> Parsed {
    let toks = lexed.tokens.as_slice();
    let mut diags = lexed.diagnostics.clone();
    let eoi = toks.last().map_or(Span::new(src.len(), src.len()), |(_, s)| Span::new(s.end, s.end));
    let count = toks.iter().filter(|(t, _)| *t == Tok::Newline).count();
    let parsed =
        file_parser(src, &lexed.strings, count).parse(toks.split_token_span(eoi)).into_output().unwrap_or_default();
    let mut reparse = Reparse {
        src,
        toks,
        strings: &lexed.strings,
        lexical: lexed.diagnostics.iter().filter_map(|d| d.span).peekable(),
        semicolons: lexed.semicolons.clone(),
    };
    let lines: Vec<(Line, Span)> = parsed
        .into_iter()
        .filter_map(|p| {
            let (line, span) = match p {
                Parsed1::Line(line, span) => (line, span),
                Parsed1::Failed(span) => (reparse.line(span, &mut diags)?, span),
            };
            let line = match line {
                Line::Motion(m) => {
                    // INFORM's moves share armc's keywords, so they parse: their options tell them.
                    let semicolon = reparse.semicolon(span);
                    match foreign::inform(src, span, &m, semicolon.map(|i| reparse.semicolons[i])) {
                        Some(d) => {
                            if let Some(i) = semicolon {
                                reparse.semicolons.remove(i);
                            }
                            diags.push(d);
                            Line::Stmt(StmtKind::Broken(foreign::mentions_of(&m)))
                        }
                        None => {
                            let (kind, via, target, opts) = *m;
                            Line::Stmt(motion(src, kind, via, target, opts, &mut diags))
                        }
                    }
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
            Some((line, span))
        })
        .collect();
    for at in reparse.semicolons {
        diags.push(
            Diagnostic::new(Code::E100, at, "unexpected character `;`")
                .with_help("armc ends a statement at the end of its line: remove the `;`"),
        );
    }
    let mut program = build(src, lines, &mut diags);
    program.number();
    crate::diag::sort(&mut diags);
    Parsed { program, diagnostics: diags }
}
