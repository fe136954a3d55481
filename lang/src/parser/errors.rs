//! The parser's two kinds of errors: the ones that cost nothing (the pass over the whole file)
//! and chumsky's `Rich` ones (a broken line parsed again), and how a rich error becomes an E100.

use super::In;
use crate::diag::{Code, Diagnostic};
use crate::lexer::Tok;
use crate::span::Span;
use chumsky::error::{Rich, RichPattern, RichReason};
use chumsky::label::LabelError;
use chumsky::prelude::*;

/// The errors a grammar is built for. Rich errors carry labels — what a failure expected — and
/// the errors that cost nothing skip them: a label changes no parse, only what an error says,
/// and wrapping every small parser in one cost a tenth of parsing.
pub(super) trait Errors<'s>:
    chumsky::error::Error<'s, In<'s>> + LabelError<'s, In<'s>, &'static str> + 's
{
    /// A parser with a label, for the parser types that are `Copy` (most small ones are).
    type Labelled<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy>: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy;
    fn label<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy>(p: P, label: &'static str) -> Self::Labelled<O, P>;
    /// A parser with a label, for the ones that are only `Clone` (those holding the recursive
    /// expression parser).
    type LabelledClone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone>: Parser<'s, In<'s>, O, extra::Err<Self>>
        + Clone;
    fn label_clone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone>(
        p: P,
        label: &'static str,
    ) -> Self::LabelledClone<O, P>;
    /// `full`, tried after `shortcut` where errors cost nothing: a shortcut accepts part of what
    /// `full` accepts, with the same result, and fails as soon as it is not the right way (so
    /// rich errors, which name everything `full` expected, are made by `full` alone).
    type Shortcut<O, A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone, B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone>: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone;
    fn shortcut<
        O,
        A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
        B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
    >(
        shortcut: A,
        full: B,
    ) -> Self::Shortcut<O, A, B>;
}

impl<'s> Errors<'s> for EmptyErr {
    type Labelled<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy> = P;
    fn label<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy>(p: P, _: &'static str) -> P {
        p
    }
    type LabelledClone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone> = P;
    fn label_clone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone>(p: P, _: &'static str) -> P {
        p
    }
    type Shortcut<
        O,
        A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
        B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
    > = chumsky::primitive::Choice<(A, B)>;
    fn shortcut<
        O,
        A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
        B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
    >(
        shortcut: A,
        full: B,
    ) -> Self::Shortcut<O, A, B> {
        choice((shortcut, full))
    }
}

impl<'s> Errors<'s> for Rich<'s, Tok, Span> {
    type Labelled<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy> = chumsky::label::Labelled<P, &'static str>;
    fn label<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Copy>(p: P, label: &'static str) -> Self::Labelled<O, P> {
        p.labelled(label)
    }
    type LabelledClone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone> =
        chumsky::label::Labelled<P, &'static str>;
    fn label_clone<O, P: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone>(
        p: P,
        label: &'static str,
    ) -> Self::LabelledClone<O, P> {
        p.labelled(label)
    }
    type Shortcut<
        O,
        A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
        B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
    > = B;
    fn shortcut<
        O,
        A: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
        B: Parser<'s, In<'s>, O, extra::Err<Self>> + Clone,
    >(
        _: A,
        full: B,
    ) -> B {
        full
    }
}

/// `.label::<Err>("a name")`: [`Errors::label`] as a method.
pub(super) trait Label<'s, O>: Sized {
    fn label<Err: Errors<'s>>(self, label: &'static str) -> Err::Labelled<O, Self>
    where
        Self: Parser<'s, In<'s>, O, extra::Err<Err>> + Copy,
    {
        Err::label(self, label)
    }

    fn label_clone<Err: Errors<'s>>(self, label: &'static str) -> Err::LabelledClone<O, Self>
    where
        Self: Parser<'s, In<'s>, O, extra::Err<Err>> + Clone,
    {
        Err::label_clone(self, label)
    }
}

impl<'s, O, P> Label<'s, O> for P {}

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

pub(super) fn syntax_error(src: &str, err: &Rich<'_, Tok, Span>) -> Diagnostic {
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
pub(super) fn expects_name(err: &Rich<'_, Tok, Span>) -> (Span, bool) {
    let name = err.expected().any(|p| matches!(p, RichPattern::Label(l) if *l == "a name"));
    (*err.span(), name)
}
