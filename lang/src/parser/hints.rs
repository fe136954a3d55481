//! Hints for a line that did not parse: habits from RAPID, KRL and INFORM answered with the armc
//! way, misspelled keywords ("did you mean"), `:=`, and reserved words used as names
//! (docs/language.md, 'Hints'). A whole motion line of those languages is translated first, by
//! `foreign.rs`; the habits here answer the lines it does not understand.

use crate::check::suggest::suggest;
use crate::diag::{Code, Diagnostic};
use crate::lexer::{Kw, Tok, KEYWORDS};
use crate::span::Span;

/// A habit from another robot language: the word (any case) and the armc way, in one line.
pub const HABITS: &[(&str, &str)] = &[
    ("MOVEJ", "armc's joint move is `MOVJ target VJ=50%`"),
    ("MOVEL", "armc's straight-line move is `MOVL target V=100mm/s`"),
    ("MOVEC", "armc's arc is `MOVC via, target V=100mm/s`"),
    ("MOVEABSJ", "armc's joint move is `MOVJ JOINTS(0deg, 90deg, -90deg) VJ=50%`"),
    ("PTP", "armc's point-to-point move is `MOVJ target VJ=50%`"),
    ("LIN", "armc's straight-line move is `MOVL target V=100mm/s`"),
    ("CIRC", "armc's arc is `MOVC via, target V=100mm/s`"),
    ("WAITTIME", "armc waits with `WAIT 1s`"),
    ("TIMER", "armc waits with `WAIT 1s`"),
    ("SETDO", "armc's one output is the magnet: `MAGNET ON` or `MAGNET OFF`"),
    ("RESET", "armc's one output is the magnet: `MAGNET OFF`"),
    ("DOUT", "armc's one output is the magnet: `MAGNET ON` or `MAGNET OFF`"),
    ("TPWRITE", "armc prints with `PRINT \"text\", value`"),
    ("ENDIF", "armc closes every block with `END`"),
    ("ENDFOR", "armc closes every block with `END`"),
    ("ENDWHILE", "armc closes every block with `END`"),
    ("ENDLOOP", "armc closes every block with `END`"),
    ("ENDPROC", "armc closes every block with `END`"),
    ("ENDFUNC", "armc closes every block with `END`"),
    ("ENDFCT", "armc closes every block with `END`"),
    ("ENDTEST", "armc closes every block with `END`"),
    ("ENDSWITCH", "armc closes every block with `END`"),
    ("ENDMODULE", "armc closes every block with `END`"),
];

/// The habit a word is, if any.
pub fn habit(word: &str) -> Option<&'static str> {
    HABITS.iter().find(|(w, _)| w.eq_ignore_ascii_case(word)).map(|(_, h)| *h)
}

/// Whether a line's first word is another language's block end (`ENDIF`, `ENDPROC`, …): the line
/// then closes a block like `END`, so that nothing after it cascades.
pub(super) fn is_foreign_end(src: &str, line: &[(Tok, Span)]) -> bool {
    match line.first() {
        Some((Tok::Ident, sp)) => {
            let w = &src[sp.start..sp.end];
            w.len() > 3 && w[..3].eq_ignore_ascii_case("END") && habit(w).is_some()
        }
        _ => false,
    }
}

/// Keywords that start a statement or a block: the candidates for a misspelled first word.
fn statement_keywords() -> impl Iterator<Item = &'static str> {
    KEYWORDS.iter().filter(|(_, k)| Tok::Kw(*k).starts_statement() && !k.in_header()).map(|(t, _)| *t)
}

/// A better diagnostic than "unexpected …" for a line that did not parse, when its shape says
/// what was meant. `found` is where the parser stopped, with what it expected there.
pub(super) fn line_hint(src: &str, line: &[(Tok, Span)], found: Option<(Span, bool)>) -> Option<Diagnostic> {
    let text = |sp: &Span| &src[sp.start..sp.end];
    let (first, fsp) = line.first()?;
    // 1. The first word: a habit of another language, or a keyword misspelled.
    if *first == Tok::Ident {
        let word = text(fsp);
        let next = line.get(1).map(|t| t.0);
        if let Some(h) = habit(word) {
            return Some(
                Diagnostic::new(Code::E100, *fsp, format!("`{word}` is not an armc statement"))
                    .with_primary("written as in another robot language")
                    .with_help(h),
            );
        }
        // A name followed by `=` or `(` is an assignment or a call, never a keyword.
        if !matches!(next, Some(Tok::Eq | Tok::LParen | Tok::LBracket | Tok::Colon)) {
            if let Some(kw) = suggest(word, statement_keywords()) {
                return Some(
                    Diagnostic::new(Code::E100, *fsp, format!("unknown statement `{word}`"))
                        .with_primary("not a keyword")
                        .with_help(format!("did you mean `{kw}`?")),
                );
            }
        }
    }
    // 2. `:=`, the assignment of RAPID, KRL and Pascal.
    for w in line.windows(2) {
        if let [(Tok::Colon, a), (Tok::Eq, b)] = w {
            if a.end == b.start {
                let at = Span::new(a.start, b.end);
                return Some(
                    Diagnostic::new(Code::E100, at, "`:=` is not armc's assignment")
                        .with_primary("written as in RAPID or KRL")
                        .with_help("armc assigns with `=`: write `x = 3` (and declares with `VAR x = 3`)"),
                );
            }
        }
    }
    // 3. A reserved word where a name was expected.
    if let Some((at, wanted_name)) = found {
        if wanted_name {
            if let Some((Tok::Kw(kw), sp)) = line.iter().find(|(_, sp)| *sp == at) {
                return Some(
                    Diagnostic::new(Code::E100, at, format!("`{}` is a reserved word, not a name", text(sp)))
                        .with_primary(format!("{} is a keyword", kw.as_str()))
                        .with_help(format!("choose another name, such as `{}_1`", text(sp).to_ascii_lowercase())),
                );
            }
        }
    }
    // 4. `VAR slots[3]`: an array declared by its size, as in RAPID, KRL or C.
    if let [(Tok::Kw(Kw::Var | Kw::Const), _), (Tok::Ident, name), (Tok::LBracket, at), ..] = line {
        let name = text(name);
        return Some(
            Diagnostic::new(Code::E100, *at, "a list is declared by its value, not its size")
                .with_primary("no size here")
                .with_help(format!(
                    "write `VAR {name} = REPEAT(value, 3)`, or `VAR {name}: LIST OF POSE = []` and APPEND to it"
                )),
        );
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_habit_is_upper_case_and_not_an_armc_keyword() {
        for (w, _) in HABITS {
            assert_eq!(*w, w.to_ascii_uppercase());
            assert!(!KEYWORDS.iter().any(|(k, _)| k == w), "{w}");
        }
    }
}
