//! What logos finds in the text; the lexer turns it into [`Tok`]s.

use super::Tok;
use logos::Logos;

#[derive(Logos, Clone, Copy, Debug, PartialEq)]
#[logos(skip r"[ \t\r\f]+")]
pub(super) enum Raw {
    /// `//` to the end of the line: not a token, but kept in [`super::Lexed::comments`].
    #[regex(r"//[^\n]*", allow_greedy = true)]
    Comment,
    #[token("\n")]
    Newline,
    #[regex(r"[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?")]
    #[regex(r"\.[0-9]+([eE][+-]?[0-9]+)?")]
    Number,
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*")]
    Ident,
    #[token("\"")]
    Quote,
    /// A token of punctuation or an operator, which is its own [`Tok`].
    #[token("(", |_| Tok::LParen)]
    #[token(")", |_| Tok::RParen)]
    #[token("[", |_| Tok::LBracket)]
    #[token("]", |_| Tok::RBracket)]
    #[token(",", |_| Tok::Comma)]
    #[token(":", |_| Tok::Colon)]
    #[token(".", |_| Tok::Dot)]
    #[token("+", |_| Tok::Plus)]
    #[token("-", |_| Tok::Minus)]
    #[token("*", |_| Tok::Star)]
    #[token("/", |_| Tok::Slash)]
    #[token("=", |_| Tok::Eq)]
    #[token("<>", |_| Tok::Ne)]
    #[token("<", |_| Tok::Lt)]
    #[token("<=", |_| Tok::Le)]
    #[token(">", |_| Tok::Gt)]
    #[token(">=", |_| Tok::Ge)]
    #[token("%", |_| Tok::Percent)]
    Punct(Tok),
}
