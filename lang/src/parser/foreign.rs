//! A motion line of RAPID, KRL or INFORM translated whole into armc: one E100 whose help is the
//! line as armc writes it, with what each foreign part became (docs/language.md, 'Hints', and
//! 'Coming from another robot language'), so that the user needs no second round.
//!
//! A line is translated only when every part of it is understood; otherwise the word's habit
//! (`hints::HABITS`) answers as before.

use super::line::MotionLine;
use crate::ast::*;
use crate::diag::{Code, Diagnostic};
use crate::lexer::Tok;
use crate::span::Span;
use crate::units::Unit;

/// The move a foreign keyword is, its language, and how many points it is written with.
fn foreign_move(word: &str) -> Option<(&'static str, MoveKind, usize)> {
    Some(match word.to_ascii_uppercase().as_str() {
        "MOVEJ" | "MOVEABSJ" => ("RAPID", MoveKind::Joint, 1),
        "MOVEL" => ("RAPID", MoveKind::Linear, 1),
        "MOVEC" => ("RAPID", MoveKind::Circular, 2),
        "PTP" => ("KRL", MoveKind::Joint, 1),
        "LIN" => ("KRL", MoveKind::Linear, 1),
        "CIRC" => ("KRL", MoveKind::Circular, 2),
        _ => return None,
    })
}

/// What a translation is made of: the armc line's parts and what each foreign part became.
struct Translation {
    lang: &'static str,
    kind: MoveKind,
    targets: Vec<String>,
    options: Vec<String>,
    /// "v100 is `V=100mm/s`": foreign parts with an armc equivalent.
    equivalents: Vec<String>,
    /// Parts dropped or changed, and why.
    notes: Vec<String>,
}

impl Translation {
    fn new(lang: &'static str, kind: MoveKind) -> Self {
        Translation { lang, kind, targets: Vec::new(), options: Vec::new(), equivalents: Vec::new(), notes: Vec::new() }
    }

    fn line(&self) -> String {
        let mut line = format!("{} {}", self.kind.keyword(), self.targets.join(", "));
        for o in &self.options {
            line.push(' ');
            line.push_str(o);
        }
        line
    }

    /// The diagnostic: `span` is the whole line, `word` its first word as written.
    fn diagnostic(mut self, span: Span, message: String, semicolon: Option<Span>) -> Diagnostic {
        if semicolon.is_some() {
            self.notes.push("no `;` at the end of a line".into());
        }
        let mut help = format!("write `{}`", self.line());
        if !self.equivalents.is_empty() {
            help.push_str(&format!(": {}'s {}", self.lang, self.equivalents.join(", ")));
        }
        for (i, n) in self.notes.iter().enumerate() {
            help.push_str(if i == 0 && self.equivalents.is_empty() { ": " } else { "; " });
            help.push_str(n);
        }
        let span = semicolon.map_or(span, |s| Span::new(span.start, s.end.max(span.end)));
        Diagnostic::new(Code::E100, span, message).with_primary(format!("written as in {}", self.lang)).with_help(help)
    }
}

/// A RAPID or KRL motion line (`MoveL p10, v100, z10, tool0;`, `LIN p10 C_DIS`) as one E100 with
/// the line in armc. `line` is the line's tokens, its line break last; `semicolon` the `;` that
/// ended it, if any (it made no token).
pub(super) fn translate(src: &str, line: &[(Tok, Span)], semicolon: Option<Span>) -> Option<Diagnostic> {
    let text = |sp: Span| &src[sp.start..sp.end];
    let [(Tok::Ident, first), rest @ .., (Tok::Newline, _)] = line else { return None };
    let word = text(*first);
    let (lang, kind, points) = foreign_move(word)?;
    let args = split_args(rest)?;
    let mut t = Translation::new(lang, kind);
    let written = |arg: &[(Tok, Span)]| text(Span::new(arg[0].1.start, arg[arg.len() - 1].1.end)).to_string();
    if lang == "KRL" {
        // `PTP p`, `LIN p C_DIS`, `CIRC via, p C_DIS`: the approximation word after the last point.
        let mut args = args;
        if args.len() != points {
            return None;
        }
        let last = args.last_mut()?;
        if let [head @ .., (Tok::Ident, c)] = *last {
            let c_word = text(*c);
            if !head.is_empty() && c_word.len() > 2 && c_word[..2].eq_ignore_ascii_case("C_") {
                if !["C_PTP", "C_DIS", "C_VEL", "C_ORI"].iter().any(|w| w.eq_ignore_ascii_case(c_word)) {
                    return None;
                }
                t.notes.push(format!(
                    "KRL's {c_word} takes its distance from $APO, and armc's fly-by is ZONE= with a radius, such as ZONE=10mm"
                ));
                *last = head;
            }
        }
        for a in &args {
            t.targets.push(expression(a).then(|| written(a))?);
        }
    } else {
        // RAPID: the points, then speed, zone and tool, each optional from the end.
        if args.len() < points || args.len() > points + 3 {
            return None;
        }
        for a in &args[..points] {
            t.targets.push(expression(a).then(|| written(a))?);
        }
        let mut extra = args[points..].iter();
        if let Some(speed) = extra.next() {
            let w = single_word(src, speed)?;
            match (number_after(w, 'v'), kind) {
                (Some(n), MoveKind::Linear | MoveKind::Circular) => {
                    t.options.push(format!("V={n}mm/s"));
                    t.equivalents.push(format!("{w} is `V={n}mm/s`"));
                }
                (Some(_), MoveKind::Joint) => t.notes.push(format!(
                    "RAPID's {w} is a TCP speed, and armc's MOVJ takes a joint speed instead (VJ=, such as VJ=50%)"
                )),
                (None, MoveKind::Joint) => {
                    t.notes.push(format!("`{w}` is dropped: armc's MOVJ takes VJ=, such as VJ=50%"))
                }
                (None, MoveKind::Linear | MoveKind::Circular) => {
                    t.notes.push(format!("`{w}` is dropped: armc's speed is V= in mm/s, such as V=100mm/s"))
                }
            }
        }
        if let Some(zone) = extra.next() {
            let w = single_word(src, zone)?;
            if w.eq_ignore_ascii_case("fine") {
                t.options.push("FINE".into());
                t.equivalents.push(format!("{w} is `FINE`"));
            } else if let Some(n) = number_after(w, 'z') {
                t.options.push(format!("ZONE={n}mm"));
                t.equivalents.push(format!("{w} is `ZONE={n}mm`"));
            } else {
                t.notes
                    .push(format!("`{w}` is dropped: armc's zone is ZONE= with a radius, such as ZONE=10mm, or FINE"));
            }
        }
        if let Some(tool) = extra.next() {
            // `tool0`, then perhaps `\WObj:=f` (armc's WOBJ=f, a FRAME).
            let [(Tok::Ident, name), wobj @ ..] = *tool else { return None };
            t.notes.push(format!("armc has no tool data, so `{}` is dropped", text(*name)));
            match wobj {
                [] => {}
                [(Tok::Error, bs), (Tok::Ident, w), (Tok::Colon, _), (Tok::Eq, _), (Tok::Ident, f)]
                    if text(*bs) == "\\" && text(*w).eq_ignore_ascii_case("wobj") =>
                {
                    t.options.push(format!("WOBJ={}", text(*f)));
                    t.notes.push(format!("\\WObj:={0} is `WOBJ={0}`, with {0} a FRAME", text(*f)));
                }
                _ => return None,
            }
        }
    }
    let last = rest.last().map_or(first.end, |(_, s)| s.end);
    Some(t.diagnostic(Span::new(first.start, last), format!("`{word}` is not an armc statement"), semicolon))
}

/// An INFORM move (`MOVL V=100 PL=1`, `MOVJ p VJ=50.00 PL=0`), which parses as an armc move with
/// INFORM's options: one E100 with the line in armc. INFORM is told by its positioning level
/// (`PL=`) or by a speed written where armc writes the target (INFORM's moves go to a taught
/// position).
pub(super) fn inform(src: &str, span: Span, m: &MotionLine, semicolon: Option<Span>) -> Option<Diagnostic> {
    let (kind, via, target, opts) = m;
    let text = |sp: Span| &src[sp.start..sp.end];
    // The speed INFORM writes where armc's target goes: `V=100` parses as a comparison.
    let speed_as_target = speed_as_target(target);
    if speed_as_target.is_none() && !opts.iter().any(|(n, _)| n.name == "pl") {
        return None;
    }
    let mut t = Translation::new("INFORM", *kind);
    if let Some(v) = via {
        t.targets.push(text(v.span).to_string());
    }
    match speed_as_target {
        Some(_) => {
            t.targets.push("target".into());
            t.notes.push(format!(
                "INFORM's {} goes to a taught position, and armc writes the target (a POSE or JOINTS, such as a CONST)",
                kind.keyword()
            ));
        }
        None => t.targets.push(text(target.span).to_string()),
    }
    let written = |n: &Ident, v: Option<&Expr>| match v {
        Some(v) => format!("{}={}", text(n.span), text(v.span)),
        None => text(n.span).to_string(),
    };
    let options =
        speed_as_target.map(|(n, v)| (n, Some(v))).into_iter().chain(opts.iter().map(|(n, v)| (n, v.as_ref())));
    for (name, value) in options {
        let as_written = written(name, value);
        match (name.name.as_str(), value.and_then(bare_number)) {
            ("v", Some(n)) if *kind != MoveKind::Joint => {
                t.options.push(format!("V={n}mm/s"));
                t.equivalents.push(format!("{as_written} is `V={n}mm/s`"));
            }
            ("vj", Some(n)) if *kind == MoveKind::Joint => {
                t.options.push(format!("VJ={n}%"));
                t.equivalents.push(format!("{as_written} is `VJ={n}%`"));
            }
            ("acc", Some(n)) => {
                t.options.push(format!("ACC={n}%"));
                t.equivalents.push(format!("{as_written} is `ACC={n}%`"));
            }
            ("pl", Some(0.0)) => {
                t.options.push("FINE".into());
                t.equivalents.push(format!("{as_written} is `FINE`"));
            }
            ("pl", _) => t.notes.push(format!(
                "{as_written} is a positioning level, not a distance: for a fly-by add ZONE= with a radius, such as ZONE=10mm"
            )),
            _ => t.options.push(as_written),
        }
    }
    // The line from its keyword to its last option (not a comment after it).
    let ends =
        std::iter::once(target.span.end).chain(opts.iter().map(|(n, v)| v.as_ref().map_or(n.span.end, |v| v.span.end)));
    let span = Span::new(span.start, ends.max().unwrap_or(span.end));
    Some(t.diagnostic(span, format!("INFORM's {0} is not armc's {0}", kind.keyword()), semicolon))
}

/// A number written without a unit.
fn bare_number(e: &Expr) -> Option<f64> {
    let ExprKind::Number(n, Unit::None) = e.kind else { return None };
    Some(n)
}

/// INFORM's `V=100` or `VJ=50.00` where armc writes the target (a comparison, to armc).
fn speed_as_target(target: &Expr) -> Option<(&Ident, &Expr)> {
    let ExprKind::Binary { op: BinOp::Eq, lhs, rhs } = &target.kind else { return None };
    let ExprKind::Name(n) = &lhs.kind else { return None };
    (matches!(n.name.as_str(), "v" | "vj") && bare_number(rhs).is_some()).then_some((n, &**rhs))
}

/// The names an INFORM move mentions, for the broken statement it becomes.
pub(super) fn mentions_of(m: &MotionLine) -> Box<[Ident]> {
    let (_, via, target, opts) = m;
    let mut names = Vec::new();
    let exprs = via.iter().chain(std::iter::once(target)).chain(opts.iter().filter_map(|(_, v)| v.as_ref()));
    for e in exprs {
        e.for_each_expr(&mut |x| {
            if let ExprKind::Name(n) | ExprKind::Call { name: n, .. } = &x.kind {
                names.push(n.clone());
            }
        });
    }
    names.into_boxed_slice()
}

/// A line's tokens split at the commas outside parentheses and brackets; `None` if a part is
/// empty.
fn split_args(toks: &[(Tok, Span)]) -> Option<Vec<&[(Tok, Span)]>> {
    let mut args = Vec::new();
    let (mut depth, mut start) = (0usize, 0);
    for (i, (t, _)) in toks.iter().enumerate() {
        if t.opens_group() {
            depth += 1;
        } else if t.closes_group() {
            depth = depth.saturating_sub(1);
        } else if *t == Tok::Comma && depth == 0 {
            args.push(&toks[start..i]);
            start = i + 1;
        }
    }
    args.push(&toks[start..]);
    args.iter().all(|a| !a.is_empty()).then_some(args)
}

/// Whether a part may be copied as an armc expression: it starts like one and holds no bad token.
fn expression(arg: &[(Tok, Span)]) -> bool {
    arg.first().is_some_and(|(t, _)| t.starts_expr()) && arg.iter().all(|(t, _)| *t != Tok::Error)
}

/// The one word a part is (`v100`, `z10`, `fine`), as written.
fn single_word<'s>(src: &'s str, arg: &[(Tok, Span)]) -> Option<&'s str> {
    match arg {
        [(Tok::Ident, sp)] => Some(&src[sp.start..sp.end]),
        _ => None,
    }
}

/// The digits after a letter (`v100` → 100, `z10` → 10).
fn number_after(word: &str, letter: char) -> Option<&str> {
    let digits = word.strip_prefix(letter).or_else(|| word.strip_prefix(letter.to_ascii_uppercase()))?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())).then_some(digits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_with_numbers() {
        assert_eq!(number_after("v100", 'v'), Some("100"));
        assert_eq!(number_after("Z10", 'z'), Some("10"));
        assert_eq!(number_after("vmax", 'v'), None);
        assert_eq!(number_after("v", 'v'), None);
    }

    #[test]
    fn every_foreign_move_is_a_habit_too() {
        // The habit answers the lines the translation does not understand.
        for w in ["MOVEJ", "MOVEABSJ", "MOVEL", "MOVEC", "PTP", "LIN", "CIRC"] {
            assert!(foreign_move(w).is_some() && super::super::habit(w).is_some(), "{w}");
        }
    }
}
