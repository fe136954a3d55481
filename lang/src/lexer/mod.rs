//! The lexer: text to tokens with byte spans (docs/language.md, 'Lexical rules').
//!
//! logos finds the raw tokens (`raw.rs`); the lexer here turns names into keywords
//! (case-insensitively), drops line breaks inside parentheses, enforces the nesting and
//! statement-length limits, keeps the comments in a side table and reports the lexical errors
//! E100, E102, E103 and E104. A bad token becomes [`Tok::Error`], which the parser accepts as an
//! expression, so one lexical mistake yields one diagnostic and the statement around it is still
//! checked.

use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::units::Unit;
use logos::Logos;

mod keywords;
mod literals;
mod raw;
mod tok;

pub use keywords::{Kw, KEYWORDS};
pub use tok::Tok;

use literals::{lex_string, number_value, read_unit};
use raw::Raw;

/// Parentheses (and prefix operators) nest at most this deep.
pub const MAX_NESTING: usize = 256;
/// A statement (a logical line) holds at most this many tokens; longer ones are E100.
pub const MAX_STATEMENT_TOKENS: usize = 10_000;

/// The lexer's result: tokens (always ending in [`Tok::Newline`]), string texts, comments and
/// diagnostics.
#[derive(Debug, Default)]
pub struct Lexed {
    pub tokens: Vec<(Tok, Span)>,
    pub strings: Vec<String>,
    /// Every `//` comment, from its `//` to the end of its line (a line's `\r` not included), in
    /// source order. The parser does not see them; the formatter and the editor do.
    pub comments: Vec<Span>,
    /// Every `;` that ends a line (only blanks or a comment after it), in source order: a habit
    /// of RAPID and KRL. It makes no token, so its line is parsed as if it were not there, and the
    /// parser reports it (E100) together with the line's own problems, or inside a foreign line's
    /// translation (docs/language.md, 'Hints').
    pub semicolons: Vec<Span>,
    pub diagnostics: Vec<Diagnostic>,
}

pub fn lex(src: &str) -> Lexed {
    Lexer::new(src).run()
}

/// The lexer's state between tokens.
struct Lexer<'s> {
    src: &'s str,
    raw: logos::Lexer<'s, Raw>,
    out: Lexed,
    /// Parentheses and brackets open.
    depth: usize,
    /// Consecutive prefix operators (`-`, NOT).
    prefix_run: usize,
    /// Dropping tokens nested deeper than [`MAX_NESTING`] (one E104 was reported).
    skipping_deep: bool,
    /// The index in `out.tokens` where the current statement began.
    line_start: usize,
    /// The current statement reached [`MAX_STATEMENT_TOKENS`] (one E100 was reported).
    line_too_long: bool,
    /// A line break inside parentheses, dropped unless a statement keyword follows it.
    pending_break: Option<Span>,
}

impl<'s> Lexer<'s> {
    fn new(src: &'s str) -> Self {
        let mut raw = Raw::lexer(src);
        // A UTF-8 byte order mark (as some editors on Windows write) is not part of the program.
        if src.starts_with('\u{FEFF}') {
            raw.bump('\u{FEFF}'.len_utf8());
        }
        Lexer {
            src,
            raw,
            // Programs run about three bytes a token (names, units and spaces): one allocation.
            out: Lexed { tokens: Vec::with_capacity(src.len() / 3 + 1), ..Lexed::default() },
            depth: 0,
            prefix_run: 0,
            skipping_deep: false,
            line_start: 0,
            line_too_long: false,
            pending_break: None,
        }
    }

    fn run(mut self) -> Lexed {
        while let Some(raw) = self.raw.next() {
            let span: Span = self.raw.span().into();
            if let Some(tok) = self.token(raw, span) {
                self.push(tok);
            }
        }
        if self.out.tokens.last().is_none_or(|(t, _)| *t != Tok::Newline) {
            self.out.tokens.push((Tok::Newline, Span::new(self.src.len(), self.src.len())));
        }
        self.out
    }

    /// The token a raw token makes, if any (a comment or a line break makes none; an error may
    /// extend the token before it).
    fn token(&mut self, raw: Result<Raw, ()>, span: Span) -> Option<(Tok, Span)> {
        match raw {
            Err(()) => self.unexpected_char(span),
            Ok(Raw::Comment) => {
                let text = &self.src[span.start..span.end];
                self.out.comments.push(Span::new(span.start, span.start + text.trim_end_matches('\r').len()));
                None
            }
            Ok(Raw::Newline) => {
                self.newline(span);
                None
            }
            Ok(Raw::Number) => Some(self.number(span)),
            Ok(Raw::Ident) => self.word(span),
            Ok(Raw::Quote) => Some(self.string(span)),
            Ok(Raw::Punct(tok)) => Some((tok, span)),
        }
    }

    /// A character no token starts with; a run of them is one diagnostic.
    fn unexpected_char(&mut self, span: Span) -> Option<(Tok, Span)> {
        let c = self.src[span.start..].chars().next().unwrap_or('?');
        let end = span.start + c.len_utf8();
        self.raw.bump(end - span.end);
        if c == ';' && self.depth == 0 && self.ends_line(end) && !self.after_error(span) {
            self.out.semicolons.push(Span::new(span.start, end));
            return None;
        }
        if let Some((Tok::Error, last)) = self.out.tokens.last_mut() {
            if last.end == span.start {
                last.end = end;
                return None;
            }
        }
        let shown = if c.is_control() { format!("{c:?}") } else { format!("`{c}`") };
        let mut d = Diagnostic::new(Code::E100, Span::new(span.start, end), format!("unexpected character {shown}"));
        d.help = match c {
            ';' => Some("armc ends a statement at the end of its line: remove the `;`".into()),
            '!' => Some("armc's comments start with `//`".into()),
            _ => None,
        };
        self.out.diagnostics.push(d);
        Some((Tok::Error, Span::new(span.start, end)))
    }

    /// Whether only blanks or a `//` comment follow `at` on its line.
    fn ends_line(&self, at: usize) -> bool {
        let rest = self.src[at..].split('\n').next().unwrap_or("");
        let rest = rest.trim_start_matches([' ', '\t', '\r']);
        rest.is_empty() || rest.starts_with("//")
    }

    /// Whether an error token ends right where `span` starts (a run of bad characters is one).
    fn after_error(&self, span: Span) -> bool {
        matches!(self.out.tokens.last(), Some((Tok::Error, last)) if last.end == span.start)
    }

    /// A line break ends the statement, unless it is inside parentheses.
    fn newline(&mut self, span: Span) {
        if self.depth > 0 {
            self.pending_break = Some(span);
            return;
        }
        if self.out.tokens.last().is_some_and(|(t, _)| *t != Tok::Newline) {
            self.out.tokens.push((Tok::Newline, span));
        }
        self.new_statement();
    }

    fn new_statement(&mut self) {
        self.line_start = self.out.tokens.len();
        self.line_too_long = false;
        self.prefix_run = 0;
    }

    /// A number and the unit written right after it (E102 for a bad unit or a value too large).
    fn number(&mut self, span: Span) -> (Tok, Span) {
        let digits = &self.src[span.start..span.end];
        let (unit, n) = match read_unit(self.raw.remainder()) {
            Ok(found) => found,
            Err((n, msg, help)) => {
                self.raw.bump(n);
                let full = Span::new(span.start, span.end + n);
                self.out.diagnostics.push(
                    Diagnostic::new(Code::E102, full, msg)
                        .with_label(Span::new(span.end, span.end + n), "not a unit")
                        .with_help(help),
                );
                return (Tok::Error, full);
            }
        };
        self.raw.bump(n);
        let full = Span::new(span.start, span.end + n);
        let v = number_value(digits, unit);
        if v.is_finite() {
            return (Tok::Number(v, unit.unwrap_or(Unit::None)), full);
        }
        self.out.diagnostics.push(
            Diagnostic::new(Code::E102, full, "number is too large")
                .with_help("the largest value is about 1.8e308 in the unit's base (mm, deg, s)"),
        );
        (Tok::Error, full)
    }

    /// A keyword or a name; `90 deg` (a unit written apart from its number) is E102 and turns the
    /// number before it into an error.
    fn word(&mut self, span: Span) -> Option<(Tok, Span)> {
        let word = &self.src[span.start..span.end];
        if let Some(kw) = Kw::lookup(word) {
            return Some((Tok::Kw(kw), span));
        }
        if let Some(&(Tok::Number(_, Unit::None), nspan)) = self.out.tokens.last() {
            let blank = |gap: &[u8]| !gap.is_empty() && gap.iter().all(|c| *c == b' ' || *c == b'\t');
            if self.src.as_bytes().get(nspan.end..span.start).is_some_and(blank) && Unit::from_suffix(word).is_some() {
                let num = &self.src[nspan.start..nspan.end];
                let whole = Span::new(nspan.start, span.end);
                self.out.diagnostics.push(
                    Diagnostic::new(Code::E102, whole, format!("unit `{word}` is separated from its number"))
                        .with_primary("no space between a number and its unit")
                        .with_help(format!("write {num}{word}")),
                );
                self.out.tokens.pop();
                self.out.tokens.push((Tok::Error, whole));
                return None;
            }
        }
        Some((Tok::Ident, span))
    }

    /// A string literal from its opening quote (E103 for one not closed or a bad escape).
    fn string(&mut self, span: Span) -> (Tok, Span) {
        let (n, res) = lex_string(self.raw.remainder());
        self.raw.bump(n);
        let full = Span::new(span.start, span.end + n);
        match res {
            Ok(s) => {
                self.out.strings.push(s);
                (Tok::Str(self.out.strings.len() as u32 - 1), full)
            }
            Err((rel, msg)) => {
                let d = if rel.start == 0 {
                    Diagnostic::new(Code::E103, full, msg).with_help("close the string with `\"` on the same line")
                } else {
                    let at = Span::new(span.end + rel.start, span.end + rel.end);
                    Diagnostic::new(Code::E103, at, msg).with_help("the escapes are \\\" \\\\ and \\n")
                };
                self.out.diagnostics.push(d);
                (Tok::Error, full)
            }
        }
    }

    /// Adds a token to the statement, within the limits of nesting and statement length.
    fn push(&mut self, tok: (Tok, Span)) {
        if let Some(brk) = self.pending_break.take() {
            if tok.0.starts_statement() {
                // The statement before the break is missing a `)`: end it there, so one unclosed
                // parenthesis does not swallow the rest of the file.
                self.depth = 0;
                self.skipping_deep = false;
                self.out.tokens.push((Tok::Newline, brk));
                self.new_statement();
            }
        }
        if !self.within_nesting(tok) || !self.within_length(tok) {
            return;
        }
        self.out.tokens.push(tok);
    }

    /// Counts parentheses, brackets and runs of prefix operators; beyond [`MAX_NESTING`], one
    /// E104 and the tokens nested deeper are dropped (merged into one error token).
    fn within_nesting(&mut self, tok: (Tok, Span)) -> bool {
        if tok.0.opens_group() {
            self.depth += 1;
        } else if tok.0.closes_group() {
            self.depth = self.depth.saturating_sub(1);
        }
        self.prefix_run = if tok.0.is_prefix() { self.prefix_run + 1 } else { 0 };
        let nesting = self.depth + self.prefix_run;
        if self.skipping_deep {
            if nesting <= MAX_NESTING && !tok.0.opens_group() && !tok.0.is_prefix() {
                self.skipping_deep = false;
                return true;
            }
            if let Some(last) = self.out.tokens.last_mut() {
                last.1.end = tok.1.end;
            }
            return false;
        }
        if nesting > MAX_NESTING {
            self.out.diagnostics.push(
                Diagnostic::new(Code::E104, tok.1, format!("expression nested deeper than {MAX_NESTING} levels"))
                    .with_help("split the expression with CONST or VAR declarations"),
            );
            self.out.tokens.push((Tok::Error, tok.1));
            self.skipping_deep = true;
            return false;
        }
        true
    }

    /// A statement holds at most [`MAX_STATEMENT_TOKENS`]: one E100, and the rest of it merged
    /// into one error token.
    fn within_length(&mut self, tok: (Tok, Span)) -> bool {
        if self.out.tokens.len() - self.line_start < MAX_STATEMENT_TOKENS {
            return true;
        }
        if !self.line_too_long {
            self.line_too_long = true;
            self.out.diagnostics.push(
                Diagnostic::new(Code::E100, tok.1, format!("statement longer than {MAX_STATEMENT_TOKENS} tokens"))
                    .with_help("split it into several statements"),
            );
            self.out.tokens.push((Tok::Error, tok.1));
        } else if let Some(last) = self.out.tokens.last_mut() {
            last.1.end = tok.1.end;
        }
        false
    }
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
    fn a_semicolon_that_ends_a_line_makes_no_token() {
        for src in ["WAIT 1s;", "WAIT 1s;  // done", "WAIT 1s; \r\nEND"] {
            let l = lex(src);
            assert_eq!(l.semicolons, vec![Span::new(7, 8)], "{src:?}");
            assert!(l.diagnostics.is_empty() && !l.tokens.iter().any(|(t, _)| *t == Tok::Error), "{src:?}");
        }
        // Anywhere else, and right after a bad character, it is a bad character.
        for src in ["WAIT 1s; WAIT 2s", "MOVJ (HOME;\n)", "x = 1 @;"] {
            let l = lex(src);
            assert!(l.semicolons.is_empty() && l.diagnostics.len() == 1, "{src:?}");
        }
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
    fn comments_are_not_tokens_but_are_kept() {
        let src = "// hello\r\nMOVJ HOME // there";
        assert_eq!(kinds(src), vec![Tok::Kw(Kw::Movj), Tok::Ident, Tok::Newline]);
        let l = lex(src);
        let texts: Vec<&str> = l.comments.iter().map(|c| &src[c.start..c.end]).collect();
        assert_eq!(texts, ["// hello", "// there"]);
    }

    #[test]
    fn token_classes() {
        assert!(Tok::Kw(Kw::Mod).is_infix() && Tok::Minus.is_infix() && !Tok::Dot.is_infix());
        assert!(Tok::Dot.follows_operand() && Tok::LBracket.follows_operand());
        assert!(Tok::Minus.starts_expr() && Tok::Kw(Kw::Not).starts_expr() && !Tok::Kw(Kw::And).starts_expr());
        assert!(Tok::Kw(Kw::Movj).starts_statement() && !Tok::Kw(Kw::True).starts_statement());
        for (_, k) in KEYWORDS {
            // A keyword either stands inside expressions or starts lines; header words do neither.
            let starts = Tok::Kw(*k).starts_statement();
            assert!(starts != k.in_expression(), "{k:?}");
            assert!(!(k.opens_block() && k.in_header()), "{k:?}");
        }
    }
}
