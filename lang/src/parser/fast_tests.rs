//! The hand-written parser against chumsky's: wherever it gives a tree, chumsky gives the same
//! one, on every line of the examples, on mutants of them and on corners of the grammar.

use super::super::line_parser;
use crate::lexer::{self, Tok};
use chumsky::error::EmptyErr;
use chumsky::input::Input;
use chumsky::prelude::*;

/// Compares both parsers on one line (its tokens end with the newline): (hand, chumsky) took it.
fn agree(src: &str, strings: &[String], line: &[(Tok, SimpleSpan)]) -> (bool, bool) {
    let spans: Vec<(Tok, crate::span::Span)> = line.iter().map(|(t, s)| (*t, (*s).into())).collect();
    let hand = super::line(src, strings, &spans);
    let last = line[line.len() - 1].1;
    let eoi: SimpleSpan = (last.end..last.end).into();
    let reference = line_parser::<EmptyErr>(src, strings).parse(line.split_token_span(eoi)).into_result().ok();
    if let Some(h) = &hand {
        let text: Vec<&str> = line.iter().map(|(_, s)| &src[s.start..s.end]).collect();
        let c = reference.as_ref().unwrap_or_else(|| panic!("chumsky refuses {text:?}, the hand parser took it"));
        assert_eq!(format!("{h:?}"), format!("{c:?}"), "on {text:?}");
    }
    (hand.is_some(), reference.is_some())
}

/// The logical lines of a source, each with its closing newline.
fn lines(src: &str) -> (Vec<Vec<(Tok, SimpleSpan)>>, Vec<String>) {
    let lexed = lexer::lex(src);
    let toks: Vec<(Tok, SimpleSpan)> = lexed.tokens.iter().map(|(t, s)| (*t, (*s).into())).collect();
    let lines = toks.split_inclusive(|(t, _)| *t == Tok::Newline).filter(|l| l.len() > 1).map(|l| l.to_vec());
    (lines.collect(), lexed.strings)
}

fn corpus() -> Vec<String> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let mut files = Vec::new();
    for dir in ["examples", "examples/errors", "tests/fixtures"] {
        for entry in std::fs::read_dir(format!("{root}/{dir}")).expect("the examples are there").flatten() {
            if entry.path().extension().is_some_and(|e| e == "arm") {
                files.push(std::fs::read_to_string(entry.path()).expect("readable"));
            }
        }
    }
    assert!(files.len() > 20, "the examples are found");
    files
}

#[test]
fn every_line_of_the_examples_parses_alike() {
    let (mut taken, mut total) = (0, 0);
    for src in corpus() {
        let (lines, strings) = lines(&src);
        for line in &lines {
            let (hand, reference) = agree(&src, &strings, line);
            // The fast path must really be the path: it takes every line chumsky takes here.
            let text: Vec<&str> = line.iter().map(|(_, s)| &src[s.start..s.end]).collect();
            assert_eq!(hand, reference, "on {text:?}");
            taken += usize::from(hand);
            total += 1;
        }
    }
    assert!(taken * 10 > total * 8, "{taken} of {total} lines parse");
}

#[test]
fn mutants_of_the_examples_parse_alike() {
    let mut taken = 0;
    for src in corpus() {
        let (lines, strings) = lines(&src);
        for line in &lines {
            let body = line.len() - 1;
            for j in 0..body {
                let mut deleted = line.clone();
                deleted.remove(j);
                let mut doubled = line.clone();
                doubled.insert(j, line[j]);
                let mut swapped = line.clone();
                swapped.swap(j, (j + 1).min(body - 1));
                for m in [deleted, doubled, swapped] {
                    if m.len() > 1 {
                        taken += usize::from(agree(&src, &strings, &m).0);
                    }
                }
            }
        }
    }
    assert!(taken > 100, "some mutants parse ({taken})");
}

#[test]
fn corners_of_the_grammar_parse_alike() {
    let src = "x = a = b = c\nx = a = NOT b = c\nx = - - a * b MOD c DIV d\nx = NOT a AND NOT b OR c <= d\n\
        x = [a,]\nx = [,]\nx = []\nx = [a,,]\nx = f()\nx = f(a,)\nx = a.b.c[1][2].d\nx = (a + b) * -c\n\
        VAR l: LIST OF LIST OF pose = []\nVAR l: LIST = 1\nVAR l: LIST OF = 1\nCONST s: SPEED = 1mm/s\n\
        FUNC f(a: ACCEL, b: LIST OF num): LIST OF SPEED\nPROC p()\nPROC p(,)\nRETURN\nRETURN -\n\
        MOVC a, b V=1 FINE ZONE=2 WOBJ=w\nMOVL a V=\nMOVL a V\nMOVJ a, b\nMAGNET on\nMAGNET up\n\
        ASSERT a, \"m\"\nASSERT a,\nPRINT\nPRINT a, b\nFOR i = 1 TO 2 STEP -1 DO\nFOR i = 1 TO 2 STEP DO\n\
        IF a = b THEN\nELSEIF NOT a THEN\nWHILE a < b DO\nROBOT \"r\"\nSCENE \"s\"\nPROGRAM p\n\
        x[1] = 2\nx[1] + 2\nf(a)[1]\nx = a < b > c\nx = 1 + \nWAIT 1s\nSPEED 10%\nACCEL 1\nBREAK\nCONTINUE\n\
        x = TRUE AND FALSE OR @\nx = a = (b = c)\nEND\nLOOP\nELSE\n";
    let (lines, strings) = lines(src);
    let taken = lines.iter().filter(|l| agree(src, &strings, l).0).count();
    assert!(taken > 30, "{taken} corners parse");
}
