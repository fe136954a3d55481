//! The tokens the parser sees, how messages name them, and the classes of tokens the lexer,
//! the parser and the hints ask about.

use super::Kw;
use crate::units::Unit;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tok {
    /// End of a statement: a line break outside parentheses, or the end of the file.
    Newline,
    Number(f64, Unit),
    /// A string literal; the index of its decoded text in [`super::Lexed::strings`].
    Str(u32),
    /// A name; its text is the token's span (compare case-insensitively).
    Ident,
    Kw(Kw),
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Colon,
    Dot,
    Plus,
    Minus,
    Star,
    Slash,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    /// A `%` that does not follow a number.
    Percent,
    /// A token that was already reported as a lexical error.
    Error,
}

impl Tok {
    /// How the token is named in "expected …, found …" messages.
    pub fn describe(&self) -> String {
        match self {
            Tok::Newline => "end of line".into(),
            Tok::Number(..) => "a number".into(),
            Tok::Str(_) => "a string".into(),
            Tok::Ident => "a name".into(),
            Tok::Kw(k) => format!("`{}`", k.as_str()),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::LBracket => "`[`".into(),
            Tok::RBracket => "`]`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Colon => "`:`".into(),
            Tok::Dot => "`.`".into(),
            Tok::Plus => "`+`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Star => "`*`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Eq => "`=`".into(),
            Tok::Ne => "`<>`".into(),
            Tok::Lt => "`<`".into(),
            Tok::Le => "`<=`".into(),
            Tok::Gt => "`>`".into(),
            Tok::Ge => "`>=`".into(),
            Tok::Percent => "`%`".into(),
            Tok::Error => "an invalid token".into(),
        }
    }

    /// `(` or `[`: opens a group, which the lexer counts towards the nesting limit.
    pub fn opens_group(self) -> bool {
        matches!(self, Tok::LParen | Tok::LBracket)
    }

    /// `)` or `]`.
    pub fn closes_group(self) -> bool {
        matches!(self, Tok::RParen | Tok::RBracket)
    }

    /// A prefix operator, `-` or NOT (a run of them counts towards the nesting limit).
    pub fn is_prefix(self) -> bool {
        matches!(self, Tok::Minus | Tok::Kw(Kw::Not))
    }

    /// A binary operator: arithmetic, a comparison, AND or OR.
    pub fn is_infix(self) -> bool {
        matches!(
            self,
            Tok::Star
                | Tok::Slash
                | Tok::Plus
                | Tok::Minus
                | Tok::Eq
                | Tok::Ne
                | Tok::Lt
                | Tok::Le
                | Tok::Gt
                | Tok::Ge
                | Tok::Kw(Kw::Mod | Kw::Div | Kw::And | Kw::Or)
        )
    }

    /// What may follow a complete operand: a binary operator, or a field's `.` or an index's `[`
    /// (messages call them all "an operator").
    pub fn follows_operand(self) -> bool {
        self.is_infix() || matches!(self, Tok::Dot | Tok::LBracket)
    }

    /// Whether an expression may start with this token.
    pub fn starts_expr(self) -> bool {
        matches!(
            self,
            Tok::Number(..)
                | Tok::Str(_)
                | Tok::Ident
                | Tok::LParen
                | Tok::LBracket
                | Tok::Minus
                | Tok::Error
                | Tok::Kw(Kw::Not | Kw::True | Kw::False)
        )
    }

    /// A keyword that starts a statement or a block line (any keyword that cannot stand inside
    /// an expression).
    pub fn starts_statement(self) -> bool {
        matches!(self, Tok::Kw(k) if !k.in_expression())
    }
}
