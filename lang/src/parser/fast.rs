//! A hand-written parser for the lines that parse: the same grammar as the chumsky parser in
//! `mod.rs`, by recursive descent with precedence climbing, and about three times cheaper.
//!
//! It only ever says "this line is that tree" or "not sure": on any doubt (a syntax error, or a
//! corner where chumsky would backtrack) it gives up and the chumsky parsers decide, so every
//! diagnostic still comes from chumsky. The differential tests below hold it to chumsky's tree.

use super::line::{ident_of, Line};
use crate::ast::*;
use crate::lexer::{Kw, Tok};
use crate::span::Span;

/// Parses one logical line (its tokens end with its [`Tok::Newline`]); `None` when unsure.
pub(super) fn line(src: &str, strings: &[String], toks: &[(Tok, Span)]) -> Option<Line> {
    let mut p = P { src, strings, toks, pos: 0 };
    let line = p.line()?;
    (p.pos + 1 == toks.len() && p.peek() == Tok::Newline).then_some(line)
}

struct P<'a> {
    src: &'a str,
    strings: &'a [String],
    toks: &'a [(Tok, Span)],
    pos: usize,
}

/// Binding powers as chumsky's `pratt` computes them: `left(p)` binds at 2p on the left and
/// 2p + 1 on the right, `none(p)` at 2p on both sides, a prefix operator's operand at 2p.
const NEG_POWER: i32 = 14;
const NOT_POWER: i32 = 6;

fn infix_op(t: Tok) -> Option<(BinOp, i32, bool)> {
    Some(match t {
        Tok::Star => (BinOp::Mul, 12, false),
        Tok::Slash => (BinOp::Div, 12, false),
        Tok::Kw(Kw::Mod) => (BinOp::Mod, 12, false),
        Tok::Kw(Kw::Div) => (BinOp::IntDiv, 12, false),
        Tok::Plus => (BinOp::Add, 10, false),
        Tok::Minus => (BinOp::Sub, 10, false),
        Tok::Eq => (BinOp::Eq, 8, true),
        Tok::Ne => (BinOp::Ne, 8, true),
        Tok::Lt => (BinOp::Lt, 8, true),
        Tok::Le => (BinOp::Le, 8, true),
        Tok::Gt => (BinOp::Gt, 8, true),
        Tok::Ge => (BinOp::Ge, 8, true),
        Tok::Kw(Kw::And) => (BinOp::And, 4, false),
        Tok::Kw(Kw::Or) => (BinOp::Or, 2, false),
        Tok::Newline
        | Tok::Number(..)
        | Tok::Str(_)
        | Tok::Ident
        | Tok::Kw(_)
        | Tok::LParen
        | Tok::RParen
        | Tok::LBracket
        | Tok::RBracket
        | Tok::Comma
        | Tok::Colon
        | Tok::Dot
        | Tok::Percent
        | Tok::Error => return None,
    })
}

impl P<'_> {
    fn peek(&self) -> Tok {
        self.toks.get(self.pos).map_or(Tok::Newline, |t| t.0)
    }

    fn peek_at(&self, ahead: usize) -> Tok {
        self.toks.get(self.pos + ahead).map_or(Tok::Newline, |t| t.0)
    }

    /// Takes the next token (never the closing newline) and gives its span.
    fn bump(&mut self) -> Span {
        let s = self.toks[self.pos].1;
        self.pos += 1;
        s
    }

    fn eat(&mut self, t: Tok) -> Option<Span> {
        (self.peek() == t && t != Tok::Newline).then(|| self.bump())
    }

    /// The span from the token at `start` to the last token taken (chumsky's `e.span()`).
    fn since(&self, start: usize) -> Span {
        Span::new(self.toks[start].1.start, self.toks[self.pos - 1].1.end)
    }

    fn ident(&mut self) -> Option<Ident> {
        (self.peek() == Tok::Ident).then(|| {
            let s = self.toks[self.pos].1;
            self.pos += 1;
            ident_of(self.src, s.into())
        })
    }

    fn is_word(&self, ahead: usize, w: &str) -> bool {
        self.peek_at(ahead) == Tok::Ident && {
            let s = self.toks[self.pos + ahead].1;
            self.src[s.start..s.end].eq_ignore_ascii_case(w)
        }
    }

    fn string(&self, i: u32) -> String {
        self.strings.get(i as usize).cloned().unwrap_or_default()
    }

    fn expr(&mut self) -> Option<Expr> {
        self.pratt(0)
    }

    /// chumsky's `pratt_go`: a prefix operator's operand binds at the operator's own power,
    /// then infix operators of at least `min` follow, left to right.
    fn pratt(&mut self, min: i32) -> Option<Expr> {
        let mut lhs = match self.peek() {
            Tok::Minus => {
                let op = self.bump();
                let rhs = self.pratt(NEG_POWER)?;
                let span = op.to(rhs.span);
                Expr::new(ExprKind::Neg(Box::new(rhs)), span)
            }
            Tok::Kw(Kw::Not) => {
                let op = self.bump();
                let rhs = self.pratt(NOT_POWER)?;
                let span = op.to(rhs.span);
                Expr::new(ExprKind::Not(Box::new(rhs)), span)
            }
            Tok::Newline
            | Tok::Number(..)
            | Tok::Str(_)
            | Tok::Ident
            | Tok::Kw(_)
            | Tok::LParen
            | Tok::RParen
            | Tok::LBracket
            | Tok::RBracket
            | Tok::Comma
            | Tok::Colon
            | Tok::Dot
            | Tok::Plus
            | Tok::Star
            | Tok::Slash
            | Tok::Eq
            | Tok::Ne
            | Tok::Lt
            | Tok::Le
            | Tok::Gt
            | Tok::Ge
            | Tok::Percent
            | Tok::Error => self.postfix()?,
        };
        while let Some((op, power, non_assoc)) = infix_op(self.peek()) {
            let binds = if non_assoc { power > min } else { power >= min };
            if !binds {
                if non_assoc && power == min {
                    return None; // `a = b = c`: chumsky fails the operand here
                }
                break;
            }
            self.pos += 1;
            let rhs = self.pratt(if non_assoc { power } else { power + 1 })?;
            let span = lhs.span.to(rhs.span);
            lhs = Expr::new(ExprKind::Binary { op, lhs: Box::new(lhs), rhs: Box::new(rhs) }, span);
        }
        Some(lhs)
    }

    /// An atom followed by `.field` and `[index]` parts.
    fn postfix(&mut self) -> Option<Expr> {
        let mut base = self.atom()?;
        loop {
            match self.peek() {
                Tok::Dot => {
                    self.pos += 1;
                    let field = self.ident()?;
                    let span = base.span.to(field.span);
                    base = Expr::new(ExprKind::Field { base: Box::new(base), field }, span);
                }
                Tok::LBracket => {
                    let start = self.pos;
                    self.pos += 1;
                    let index = self.expr()?;
                    self.eat(Tok::RBracket)?;
                    let span = base.span.to(self.since(start));
                    base = Expr::new(ExprKind::Index { base: Box::new(base), index: Box::new(index) }, span);
                }
                Tok::Newline
                | Tok::Number(..)
                | Tok::Str(_)
                | Tok::Ident
                | Tok::Kw(_)
                | Tok::LParen
                | Tok::RParen
                | Tok::RBracket
                | Tok::Comma
                | Tok::Colon
                | Tok::Plus
                | Tok::Minus
                | Tok::Star
                | Tok::Slash
                | Tok::Eq
                | Tok::Ne
                | Tok::Lt
                | Tok::Le
                | Tok::Gt
                | Tok::Ge
                | Tok::Percent
                | Tok::Error => return Some(base),
            }
        }
    }

    fn atom(&mut self) -> Option<Expr> {
        let start = self.pos;
        let kind = match self.peek() {
            Tok::Number(v, u) => ExprKind::Number(v, u),
            Tok::Kw(Kw::True) => ExprKind::Bool(true),
            Tok::Kw(Kw::False) => ExprKind::Bool(false),
            Tok::Str(i) => ExprKind::Str(self.string(i)),
            Tok::Error => ExprKind::Error,
            Tok::Ident => {
                let name = self.ident()?;
                if self.peek() == Tok::LParen {
                    let args = self.args()?;
                    ExprKind::Call { name, args: args.into_boxed_slice() }
                } else {
                    ExprKind::Name(name)
                }
            }
            Tok::LParen => {
                self.pos += 1;
                let inner = self.expr()?;
                self.eat(Tok::RParen)?;
                ExprKind::Paren(Box::new(inner))
            }
            Tok::LBracket => {
                self.pos += 1;
                let mut items = Vec::new();
                while self.eat(Tok::RBracket).is_none() {
                    items.push(self.expr()?);
                    if self.eat(Tok::Comma).is_none() {
                        self.eat(Tok::RBracket)?;
                        break;
                    }
                }
                ExprKind::List(items.into_boxed_slice())
            }
            Tok::Newline
            | Tok::Kw(_)
            | Tok::RParen
            | Tok::RBracket
            | Tok::Comma
            | Tok::Colon
            | Tok::Dot
            | Tok::Plus
            | Tok::Minus
            | Tok::Star
            | Tok::Slash
            | Tok::Eq
            | Tok::Ne
            | Tok::Lt
            | Tok::Le
            | Tok::Gt
            | Tok::Ge
            | Tok::Percent => return None,
        };
        if self.pos == start {
            self.pos += 1; // a one-token literal
        }
        Some(Expr::new(kind, self.since(start)))
    }

    /// `(a, b, …)`, maybe empty, no trailing comma.
    fn args(&mut self) -> Option<Vec<Expr>> {
        self.eat(Tok::LParen)?;
        let mut args = Vec::new();
        if self.eat(Tok::RParen).is_some() {
            return Some(args);
        }
        loop {
            args.push(self.expr()?);
            if self.eat(Tok::Comma).is_none() {
                self.eat(Tok::RParen)?;
                return Some(args);
            }
        }
    }

    /// A type: `LIST OF` any number of times, then a name, SPEED or ACCEL.
    fn type_name(&mut self) -> Option<TypeName> {
        let start = self.pos;
        let mut lists = 0;
        while self.is_word(0, "list") && self.is_word(1, "of") {
            self.pos += 2;
            lists += 1;
        }
        let t = match self.peek() {
            Tok::Ident => self.ident().map(|i| TypeName { name: i.name.to_ascii_uppercase(), span: i.span })?,
            Tok::Kw(Kw::Speed) => TypeName { name: "SPEED".into(), span: self.bump() },
            Tok::Kw(Kw::Accel) => TypeName { name: "ACCEL".into(), span: self.bump() },
            Tok::Newline
            | Tok::Number(..)
            | Tok::Str(_)
            | Tok::Kw(_)
            | Tok::LParen
            | Tok::RParen
            | Tok::LBracket
            | Tok::RBracket
            | Tok::Comma
            | Tok::Colon
            | Tok::Dot
            | Tok::Plus
            | Tok::Minus
            | Tok::Star
            | Tok::Slash
            | Tok::Eq
            | Tok::Ne
            | Tok::Lt
            | Tok::Le
            | Tok::Gt
            | Tok::Ge
            | Tok::Percent
            | Tok::Error => return None,
        };
        Some(match lists {
            0 => t,
            n => TypeName { name: format!("{}{}", "LIST OF ".repeat(n), t.name), span: self.since(start) },
        })
    }

    /// `: type` or nothing.
    fn annotation(&mut self) -> Option<Option<TypeName>> {
        match self.eat(Tok::Colon) {
            Some(_) => self.type_name().map(Some),
            None => Some(None),
        }
    }

    fn params(&mut self) -> Option<Vec<Param>> {
        self.eat(Tok::LParen)?;
        let mut params = Vec::new();
        if self.eat(Tok::RParen).is_some() {
            return Some(params);
        }
        loop {
            let name = self.ident()?;
            self.eat(Tok::Colon)?;
            params.push(Param { name, ty: self.type_name()? });
            if self.eat(Tok::Comma).is_none() {
                self.eat(Tok::RParen)?;
                return Some(params);
            }
        }
    }

    fn line(&mut self) -> Option<Line> {
        let start = self.pos;
        let Tok::Kw(kw) = self.peek() else {
            return self.assign_or_call().map(Line::Stmt);
        };
        self.pos += 1;
        let stmt = |kind: StmtKind| Some(Line::Stmt(kind));
        match kw {
            Kw::Movj => self.motion(MoveKind::Joint),
            Kw::Movl => self.motion(MoveKind::Linear),
            Kw::Movc => self.motion(MoveKind::Circular),
            Kw::Var => {
                let name = self.ident()?;
                let ty = self.annotation()?;
                self.eat(Tok::Eq)?;
                stmt(StmtKind::Var { name, ty, value: Box::new(self.expr()?) })
            }
            Kw::Const => {
                let name = self.ident()?;
                let ty = self.annotation()?;
                self.eat(Tok::Eq)?;
                let value = self.expr()?;
                stmt(StmtKind::Const(Box::new(ConstDecl { name, ty, value, span: self.since(start) })))
            }
            Kw::Wait => stmt(StmtKind::Wait(Box::new(self.expr()?))),
            Kw::Speed => stmt(StmtKind::Speed(Box::new(self.expr()?))),
            Kw::Accel => stmt(StmtKind::Accel(Box::new(self.expr()?))),
            Kw::Magnet if self.is_word(0, "on") || self.is_word(0, "off") => {
                let on = self.is_word(0, "on");
                self.pos += 1;
                stmt(StmtKind::Magnet(on))
            }
            Kw::Print => {
                let mut values = vec![self.expr()?];
                while self.eat(Tok::Comma).is_some() {
                    values.push(self.expr()?);
                }
                stmt(StmtKind::Print(values))
            }
            Kw::Assert => {
                let cond = Box::new(self.expr()?);
                let message = match self.eat(Tok::Comma) {
                    Some(_) => Some(Box::new(self.expr()?)),
                    None => None,
                };
                stmt(StmtKind::Assert { cond, message })
            }
            Kw::Return if self.peek() == Tok::Newline => stmt(StmtKind::Return(None)),
            Kw::Return => stmt(StmtKind::Return(Some(Box::new(self.expr()?)))),
            Kw::Break => stmt(StmtKind::Break),
            Kw::Continue => stmt(StmtKind::Continue),
            Kw::End => Some(Line::End),
            Kw::If => self.cond_then().map(Line::If),
            Kw::Elseif => self.cond_then().map(Line::ElseIf),
            Kw::Else => Some(Line::Else),
            Kw::Loop => Some(Line::Loop),
            Kw::While => {
                let cond = self.expr()?;
                self.eat(Tok::Kw(Kw::Do))?;
                Some(Line::While(cond))
            }
            Kw::For => {
                let var = self.ident()?;
                self.eat(Tok::Eq)?;
                let from = self.expr()?;
                self.eat(Tok::Kw(Kw::To))?;
                let to = self.expr()?;
                let step = match self.eat(Tok::Kw(Kw::Step)) {
                    Some(_) => Some(self.expr()?),
                    None => None,
                };
                self.eat(Tok::Kw(Kw::Do))?;
                Some(Line::For(Box::new((var, from, to, step))))
            }
            Kw::Proc | Kw::Func => {
                let name = self.ident()?;
                let params = self.params()?;
                let (kind, ret) = if kw == Kw::Proc {
                    (RoutineKind::Proc, None)
                } else {
                    self.eat(Tok::Colon)?;
                    (RoutineKind::Func, Some(self.type_name()?))
                };
                Some(Line::Routine { kind, name, params, ret, ok: true })
            }
            Kw::Program => self.ident().map(Line::Program),
            Kw::Robot | Kw::Scene => {
                let Tok::Str(i) = self.peek() else { return None };
                let (text, span) = (self.string(i), self.bump());
                Some(if kw == Kw::Robot { Line::Robot(text, span) } else { Line::Scene(text, span) })
            }
            Kw::Then
            | Kw::Do
            | Kw::To
            | Kw::Step
            | Kw::And
            | Kw::Or
            | Kw::Not
            | Kw::Mod
            | Kw::Div
            | Kw::True
            | Kw::False
            | Kw::Magnet => None,
        }
    }

    fn cond_then(&mut self) -> Option<Expr> {
        let cond = self.expr()?;
        self.eat(Tok::Kw(Kw::Then))?;
        Some(cond)
    }

    /// `name = value`, `name(args)` or `name[index] = value`.
    fn assign_or_call(&mut self) -> Option<StmtKind> {
        let name = self.ident()?;
        Some(match self.peek() {
            Tok::Eq => {
                self.pos += 1;
                StmtKind::Assign { target: name, value: Box::new(self.expr()?) }
            }
            Tok::LParen => StmtKind::Call { name, args: self.args()? },
            Tok::LBracket => {
                self.pos += 1;
                let index = Box::new(self.expr()?);
                self.eat(Tok::RBracket)?;
                self.eat(Tok::Eq)?;
                StmtKind::AssignIndex { target: name, index, value: Box::new(self.expr()?) }
            }
            Tok::Newline
            | Tok::Number(..)
            | Tok::Str(_)
            | Tok::Ident
            | Tok::Kw(_)
            | Tok::RParen
            | Tok::RBracket
            | Tok::Comma
            | Tok::Colon
            | Tok::Dot
            | Tok::Plus
            | Tok::Minus
            | Tok::Star
            | Tok::Slash
            | Tok::Ne
            | Tok::Lt
            | Tok::Le
            | Tok::Gt
            | Tok::Ge
            | Tok::Percent
            | Tok::Error => return None,
        })
    }

    /// A move's target (a MOVC's via point first) and its options `NAME=value` or `NAME`.
    fn motion(&mut self, kind: MoveKind) -> Option<Line> {
        let first = self.expr()?;
        let (via, target) = match kind {
            MoveKind::Circular => {
                self.eat(Tok::Comma)?;
                (Some(first), self.expr()?)
            }
            MoveKind::Joint | MoveKind::Linear => (None, first),
        };
        let mut opts = Vec::new();
        while let Some(name) = self.ident() {
            let value = match self.eat(Tok::Eq) {
                Some(_) => Some(self.expr()?),
                None => None,
            };
            opts.push((name, value));
        }
        Some(Line::Motion(Box::new((kind, via, target, opts))))
    }
}

#[cfg(test)]
#[path = "fast_tests.rs"]
mod tests;
