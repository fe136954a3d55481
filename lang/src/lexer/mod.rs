//! The lexer: text to tokens with byte spans (docs/language.md, 'Lexical rules').
//!
//! logos finds the raw tokens; a second pass here turns names into keywords (case-insensitively),
//! drops line breaks inside parentheses, enforces the nesting limit and reports the lexical
//! errors E100, E102 and E103. A bad token becomes [`Tok::Error`], which the parser accepts as
//! an expression, so one lexical mistake yields one diagnostic and the statement around it is
//! still checked.

use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::units::Unit;
use logos::Logos;

mod keywords;
mod literals;

pub use keywords::{Kw, KEYWORDS};

use literals::{lex_string, number_value, read_unit};

/// Parentheses (and prefix operators) nest at most this deep.
pub const MAX_NESTING: usize = 256;
/// A statement (a logical line) holds at most this many tokens; longer ones are E100.
pub const MAX_STATEMENT_TOKENS: usize = 10_000;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tok {
    /// End of a statement: a line break outside parentheses, or the end of the file.
    Newline,
    Number(f64, Unit),
    /// A string literal; the index of its decoded text in [`Lexed::strings`].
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
}

/// What logos finds; the second pass turns it into [`Tok`].
#[derive(Logos, Clone, Copy, Debug, PartialEq)]
#[logos(skip r"[ \t\r\f]+")]
enum Raw {
    #[regex(r"//[^\n]*", logos::skip, allow_greedy = true)]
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
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token(",")]
    Comma,
    #[token(":")]
    Colon,
    #[token(".")]
    Dot,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("=")]
    Eq,
    #[token("<>")]
    Ne,
    #[token("<")]
    Lt,
    #[token("<=")]
    Le,
    #[token(">")]
    Gt,
    #[token(">=")]
    Ge,
    #[token("%")]
    Percent,
}

/// The lexer's result: tokens (always ending in [`Tok::Newline`]), string texts and diagnostics.
#[derive(Debug, Default)]
pub struct Lexed {
    pub tokens: Vec<(Tok, Span)>,
    pub strings: Vec<String>,
    pub diagnostics: Vec<Diagnostic>,
}

pub fn lex(src: &str) -> Lexed {
    let mut out = Lexed { tokens: Vec::with_capacity(src.len() / 4 + 1), ..Lexed::default() };
    let mut lx = Raw::lexer(src);
    // A UTF-8 byte order mark (as some editors on Windows write) is not part of the program.
    if src.starts_with('\u{FEFF}') {
        lx.bump('\u{FEFF}'.len_utf8());
    }
    let mut depth = 0usize; // parentheses open
    let mut prefix_run = 0usize; // consecutive `-` / NOT
    let mut skipping_deep = false; // dropping tokens nested too deep
    let mut line_start = 0usize; // index in out.tokens where the current statement began
    let mut line_too_long = false;
    // A statement keyword after a break inside parentheses means a `)` is missing: the break ends
    // the statement after all, so one unclosed parenthesis does not swallow the rest of the file.
    let mut pending_break: Option<Span> = None;

    let bytes = src.as_bytes();
    while let Some(raw) = lx.next() {
        let span: Span = lx.span().into();
        let tok = match raw {
            Err(()) => {
                let bad = &src[span.start..];
                let c = bad.chars().next().unwrap_or('?');
                let end = span.start + c.len_utf8();
                lx.bump(end - span.end);
                // Merge a run of unexpected characters into one diagnostic.
                if out.tokens.last().is_some_and(|(t, s)| *t == Tok::Error && s.end == span.start) {
                    if let Some(last) = out.tokens.last_mut() {
                        last.1.end = end;
                    }
                    continue;
                }
                let shown = if c.is_control() { format!("{:?}", c) } else { format!("`{c}`") };
                let mut d =
                    Diagnostic::new(Code::E100, Span::new(span.start, end), format!("unexpected character {shown}"));
                d.help = match c {
                    ';' => Some("armc ends a statement at the end of its line: remove the `;`".into()),
                    '!' => Some("armc's comments start with `//`".into()),
                    _ => None,
                };
                out.diagnostics.push(d);
                (Tok::Error, Span::new(span.start, end))
            }
            Ok(Raw::Comment) => continue,
            Ok(Raw::Newline) => {
                if depth > 0 {
                    pending_break = Some(span);
                    continue;
                }
                if out.tokens.last().is_some_and(|(t, _)| *t != Tok::Newline) {
                    out.tokens.push((Tok::Newline, span));
                }
                line_start = out.tokens.len();
                line_too_long = false;
                prefix_run = 0;
                continue;
            }
            Ok(Raw::Number) => {
                let digits = &src[span.start..span.end];
                match read_unit(lx.remainder()) {
                    Ok((unit, n)) => {
                        lx.bump(n);
                        let full = Span::new(span.start, span.end + n);
                        let v = number_value(digits, unit);
                        if v.is_finite() {
                            (Tok::Number(v, unit.unwrap_or(Unit::None)), full)
                        } else {
                            out.diagnostics.push(
                                Diagnostic::new(Code::E102, full, "number is too large")
                                    .with_help("the largest value is about 1.8e308 in the unit's base (mm, deg, s)"),
                            );
                            (Tok::Error, full)
                        }
                    }
                    Err((n, msg, help)) => {
                        lx.bump(n);
                        let full = Span::new(span.start, span.end + n);
                        out.diagnostics.push(
                            Diagnostic::new(Code::E102, full, msg)
                                .with_label(Span::new(span.end, span.end + n), "not a unit")
                                .with_help(help),
                        );
                        (Tok::Error, full)
                    }
                }
            }
            Ok(Raw::Ident) => {
                let word = &src[span.start..span.end];
                if let Some(kw) = Kw::lookup(word) {
                    (Tok::Kw(kw), span)
                } else {
                    // `90 deg`: a unit name written apart from its number.
                    if let Some(&(Tok::Number(_, Unit::None), nspan)) = out.tokens.last() {
                        if nspan.end < span.start
                            && bytes[nspan.end..span.start].iter().all(|c| *c == b' ' || *c == b'\t')
                            && Unit::from_suffix(word).is_some()
                        {
                            let num = &src[nspan.start..nspan.end];
                            let whole = Span::new(nspan.start, span.end);
                            out.diagnostics.push(
                                Diagnostic::new(
                                    Code::E102,
                                    whole,
                                    format!("unit `{word}` is separated from its number"),
                                )
                                .with_primary("no space between a number and its unit")
                                .with_help(format!("write {num}{word}")),
                            );
                            out.tokens.pop();
                            out.tokens.push((Tok::Error, whole));
                            continue;
                        }
                    }
                    (Tok::Ident, span)
                }
            }
            Ok(Raw::Quote) => {
                let (n, res) = lex_string(lx.remainder());
                lx.bump(n);
                let full = Span::new(span.start, span.end + n);
                match res {
                    Ok(s) => {
                        out.strings.push(s);
                        (Tok::Str(out.strings.len() as u32 - 1), full)
                    }
                    Err((rel, msg)) => {
                        let at = Span::new(span.end + rel.start, span.end + rel.end);
                        let at = if rel.start == 0 { full } else { at };
                        let mut d = Diagnostic::new(Code::E103, at, msg);
                        if rel.start == 0 {
                            d = d.with_help("close the string with `\"` on the same line");
                        } else {
                            d = d.with_help("the escapes are \\\" \\\\ and \\n");
                        }
                        out.diagnostics.push(d);
                        (Tok::Error, full)
                    }
                }
            }
            Ok(Raw::LParen) => (Tok::LParen, span),
            Ok(Raw::RParen) => (Tok::RParen, span),
            Ok(Raw::LBracket) => (Tok::LBracket, span),
            Ok(Raw::RBracket) => (Tok::RBracket, span),
            Ok(Raw::Comma) => (Tok::Comma, span),
            Ok(Raw::Colon) => (Tok::Colon, span),
            Ok(Raw::Dot) => (Tok::Dot, span),
            Ok(Raw::Plus) => (Tok::Plus, span),
            Ok(Raw::Minus) => (Tok::Minus, span),
            Ok(Raw::Star) => (Tok::Star, span),
            Ok(Raw::Slash) => (Tok::Slash, span),
            Ok(Raw::Eq) => (Tok::Eq, span),
            Ok(Raw::Ne) => (Tok::Ne, span),
            Ok(Raw::Lt) => (Tok::Lt, span),
            Ok(Raw::Le) => (Tok::Le, span),
            Ok(Raw::Gt) => (Tok::Gt, span),
            Ok(Raw::Ge) => (Tok::Ge, span),
            Ok(Raw::Percent) => (Tok::Percent, span),
        };

        if let Some(brk) = pending_break.take() {
            if matches!(tok.0, Tok::Kw(k) if !k.in_expression()) {
                // The statement before the break is missing a `)`: end it there.
                depth = 0;
                skipping_deep = false;
                out.tokens.push((Tok::Newline, brk));
                line_start = out.tokens.len();
                line_too_long = false;
                prefix_run = 0;
            }
        }

        // Nesting: parentheses and brackets plus runs of prefix operators.
        match tok.0 {
            Tok::LParen | Tok::LBracket => depth += 1,
            Tok::RParen | Tok::RBracket => depth = depth.saturating_sub(1),
            Tok::Newline
            | Tok::Number(..)
            | Tok::Str(_)
            | Tok::Ident
            | Tok::Kw(_)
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
            | Tok::Error => {}
        }
        if matches!(tok.0, Tok::Minus | Tok::Kw(Kw::Not)) {
            prefix_run += 1;
        } else {
            prefix_run = 0;
        }
        let nesting = depth + prefix_run;
        if skipping_deep {
            if nesting <= MAX_NESTING && !matches!(tok.0, Tok::LParen | Tok::LBracket | Tok::Minus | Tok::Kw(Kw::Not)) {
                skipping_deep = false;
            } else {
                if let Some(last) = out.tokens.last_mut() {
                    last.1.end = tok.1.end;
                }
                continue;
            }
        } else if nesting > MAX_NESTING {
            out.diagnostics.push(
                Diagnostic::new(Code::E104, tok.1, format!("expression nested deeper than {MAX_NESTING} levels"))
                    .with_help("split the expression with CONST or VAR declarations"),
            );
            out.tokens.push((Tok::Error, tok.1));
            skipping_deep = true;
            continue;
        }

        if out.tokens.len() - line_start >= MAX_STATEMENT_TOKENS {
            if !line_too_long {
                line_too_long = true;
                out.diagnostics.push(
                    Diagnostic::new(Code::E100, tok.1, format!("statement longer than {MAX_STATEMENT_TOKENS} tokens"))
                        .with_help("split it into several statements"),
                );
                out.tokens.push((Tok::Error, tok.1));
            } else if let Some(last) = out.tokens.last_mut() {
                last.1.end = tok.1.end;
            }
            continue;
        }
        out.tokens.push(tok);
    }
    if out.tokens.last().is_none_or(|(t, _)| *t != Tok::Newline) {
        out.tokens.push((Tok::Newline, Span::new(src.len(), src.len())));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<Tok> {
        lex(src).tokens.into_iter().map(|(t, _)| t).collect()
    }

    #[test]
    fn keywords_are_case_insensitive() {
        assert_eq!(
            kinds("movj MovJ MOVJ"),
            vec![Tok::Kw(Kw::Movj); 3].into_iter().chain([Tok::Newline]).collect::<Vec<_>>()
        );
    }

    #[test]
    fn every_keyword_is_recognised_in_any_case() {
        for &(text, kw) in KEYWORDS {
            assert_eq!(kw.as_str(), text);
            for word in [
                text.to_string(),
                text.to_ascii_lowercase(),
                format!("{}{}", &text[..1], text[1..].to_ascii_lowercase()),
            ] {
                assert_eq!(kinds(&word), vec![Tok::Kw(kw), Tok::Newline], "{word}");
            }
        }
        assert_eq!(kinds("movjx returned _end"), vec![Tok::Ident, Tok::Ident, Tok::Ident, Tok::Newline]);
    }

    #[test]
    fn numbers_with_units_convert_exactly() {
        let l = lex("12.5cm 0.1m 90deg 1rad 200ms 40% 1e3mm .5s 3m/s 2m/s2");
        let vals: Vec<(f64, Unit)> = l
            .tokens
            .iter()
            .filter_map(|(t, _)| if let Tok::Number(v, u) = t { Some((*v, *u)) } else { None })
            .collect();
        assert_eq!(vals[0], (125.0, Unit::Cm));
        assert_eq!(vals[1], (100.0, Unit::M));
        assert_eq!(vals[2], (90.0, Unit::Deg));
        assert_eq!(vals[3], (180.0 / std::f64::consts::PI, Unit::Rad));
        assert_eq!(vals[4], (0.2, Unit::Ms));
        assert_eq!(vals[5], (0.4, Unit::Percent));
        assert_eq!(vals[6], (1000.0, Unit::Mm));
        assert_eq!(vals[7], (0.5, Unit::S));
        assert_eq!(vals[8], (3000.0, Unit::MPerS));
        assert_eq!(vals[9], (2000.0, Unit::MPerS2));
        assert!(l.diagnostics.is_empty());
    }

    #[test]
    fn division_after_a_unit_is_not_part_of_it() {
        assert_eq!(
            kinds("200mm/2s"),
            vec![Tok::Number(200.0, Unit::Mm), Tok::Slash, Tok::Number(2.0, Unit::S), Tok::Newline]
        );
        assert_eq!(kinds("10mm/v").len(), 4);
    }

    #[test]
    fn bad_units_are_e102() {
        for src in ["10furlongs", "90 deg", "10MM", "1e999", "5 mm"] {
            let l = lex(src);
            assert_eq!(l.diagnostics.len(), 1, "{src}");
            assert_eq!(l.diagnostics[0].code, Code::E102, "{src}");
        }
        assert_eq!(lex("90 deg").diagnostics[0].help.as_deref(), Some("write 90deg"));
    }

    #[test]
    fn strings_and_their_errors() {
        let l = lex(r#"PRINT "a\"b\\c\n""#);
        assert_eq!(l.strings, vec!["a\"b\\c\n".to_string()]);
        assert!(l.diagnostics.is_empty());
        assert_eq!(lex("PRINT \"open\nMOVJ HOME").diagnostics[0].code, Code::E103);
        assert_eq!(lex(r#"PRINT "bad \q escape""#).diagnostics[0].code, Code::E103);
    }

    #[test]
    fn breaks_inside_parentheses_are_dropped() {
        assert_eq!(kinds("f(1,\n2)\n").iter().filter(|t| **t == Tok::Newline).count(), 1);
        // ...but a statement keyword after the break ends the unclosed statement.
        assert_eq!(kinds("f(1,\nMOVJ HOME").iter().filter(|t| **t == Tok::Newline).count(), 2);
    }

    #[test]
    fn deep_nesting_is_one_e104() {
        let src = format!("CONST a = {}1{}", "(".repeat(400), ")".repeat(400));
        let l = lex(&src);
        assert_eq!(l.diagnostics.len(), 1);
        assert_eq!(l.diagnostics[0].code, Code::E104);
        let neg = format!("CONST a = {}1", "-".repeat(1000));
        assert_eq!(lex(&neg).diagnostics.len(), 1);
    }

    #[test]
    fn a_byte_order_mark_is_skipped_and_spans_keep_its_bytes() {
        let l = lex("\u{FEFF}PROC main()");
        assert!(l.diagnostics.is_empty());
        assert_eq!(l.tokens[0], (Tok::Kw(Kw::Proc), Span::new(3, 7)));
        // Only at the start: elsewhere it is an unexpected character.
        assert_eq!(lex("PROC \u{FEFF}main()").diagnostics.len(), 1);
    }

    #[test]
    fn comments_are_skipped() {
        assert_eq!(kinds("// hello\nMOVJ HOME // there"), vec![Tok::Kw(Kw::Movj), Tok::Ident, Tok::Newline]);
    }
}
