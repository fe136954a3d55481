//! The nesting pre-pass: between the lexer and the parser, one pass over the tokens counts how
//! deep blocks (`PROC`, `FUNC`, `IF`, `WHILE`, `FOR`, `LOOP` … `END`) nest, and refuses a program
//! that nests them deeper than [`MAX_BLOCK_DEPTH`] (E104 at the keyword that goes too deep)
//! before any syntax tree is built. Every later pass (parser, checker, evaluator, and dropping
//! the tree) may then recurse over blocks. Parentheses and prefix operators are bounded by the
//! lexer itself ([`crate::lexer::MAX_NESTING`], also E104), as it drops what is nested deeper.

use crate::diag::{Code, Diagnostic};
use crate::lexer::{Kw, Lexed, Tok};

/// Blocks nest at most this deep (docs/language.md, 'Limits').
pub const MAX_BLOCK_DEPTH: usize = crate::parser::MAX_BLOCK_DEPTH;

/// E104 at the first block keyword that opens a block deeper than [`MAX_BLOCK_DEPTH`], if any.
pub fn too_deep(lexed: &Lexed) -> Option<Diagnostic> {
    let mut depth = 0usize;
    let mut line_start = true;
    for (tok, span) in &lexed.tokens {
        if *tok == Tok::Newline {
            line_start = true;
            continue;
        }
        if !std::mem::take(&mut line_start) {
            continue;
        }
        if matches!(tok, Tok::Kw(k) if k.opens_block()) {
            depth += 1;
            if depth > MAX_BLOCK_DEPTH {
                return Some(
                    Diagnostic::new(Code::E104, *span, format!("blocks nested deeper than {MAX_BLOCK_DEPTH} levels"))
                        .with_primary(format!("block {depth} opens here"))
                        .with_help("move the inner blocks into a PROC or FUNC of their own"),
                );
            }
        } else if *tok == Tok::Kw(Kw::End) {
            depth = depth.saturating_sub(1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ifs(n: usize) -> String {
        format!("PROC main()\n{}{}END\n", "IF TRUE THEN\n".repeat(n), "END\n".repeat(n))
    }

    #[test]
    fn blocks_up_to_the_limit_pass_and_one_more_is_e104_at_its_keyword() {
        // PROC main() is block 1.
        assert!(too_deep(&crate::lexer::lex(&ifs(MAX_BLOCK_DEPTH - 1))).is_none());
        let src = ifs(MAX_BLOCK_DEPTH);
        let d = too_deep(&crate::lexer::lex(&src)).expect("one block too deep");
        assert_eq!(d.code, Code::E104);
        let span = d.span.expect("a place");
        let line = src[..span.start].matches('\n').count() + 1;
        assert_eq!(line, MAX_BLOCK_DEPTH + 1);
        assert_eq!(&src[span.start..span.end], "IF");
    }

    #[test]
    fn seventy_thousand_nested_ifs_are_one_diagnostic() {
        let fe = crate::front_end(&crate::SourceFile::new("deep.arm", ifs(70_000)));
        assert_eq!(fe.diagnostics.iter().filter(|d| d.code == Code::E104).count(), 1);
        assert!(fe.program.items.is_empty());
    }
}
