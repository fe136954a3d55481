//! Front-end throughput: lexing, parsing and checking a generated 100,000-line program, and a
//! procedure of 50,000 locals. Run with `cargo bench -p armc-lang --bench front_end`; divide
//! 100,000 lines by the median time.

use armc_lang::{check, compile, eval, front_end, lexer, parser, RobotChoice, SourceFile};

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

/// A program of about `lines` lines in the style of the examples: procedures with moves,
/// loops, conditions and arithmetic on units.
fn program(lines: usize) -> String {
    let mut s = String::from("PROGRAM bench\nCONST base = POSE(240mm, 0mm, 120mm)\nCONST lift = 40mm\n");
    let mut n = 3;
    let mut k = 0;
    while n < lines {
        s.push_str(&format!(
            "PROC p{k}(q: POSE, v: SPEED)\n  VAR z = lift + {k}mm * 0\n  FOR i = 0 TO 3 DO\n    MOVJ OFFS(q, i * 10mm, 0mm, z) VJ=50% ZONE=5mm\n    IF i MOD 2 = 0 THEN\n      MOVL OFFS(q, 0mm, i * 5mm, 0mm) V=v ACC=80%\n    ELSE\n      MOVL q V=v / 2 FINE\n    END\n    z = z - 1mm\n  END\n  MAGNET ON\n  WAIT 100ms\n  PRINT \"done\", z\nEND\n"
        ));
        n += 15;
        k += 1;
    }
    s.push_str("PROC main()\n");
    for i in 0..k {
        s.push_str(&format!("  p{i}(base, 50mm/s)\n"));
    }
    s.push_str("END\n");
    s
}

const LINES: usize = 100_000;

#[divan::bench]
fn lex(b: divan::Bencher) {
    let src = program(LINES);
    b.bench(|| lexer::lex(divan::black_box(&src)).tokens.len());
}

#[divan::bench]
fn lex_and_parse(b: divan::Bencher) {
    let src = program(LINES);
    b.bench(|| {
        let lexed = lexer::lex(divan::black_box(&src));
        parser::parse(&src, &lexed).program.items.len()
    });
}

#[divan::bench]
fn lex_parse_and_check(b: divan::Bencher) {
    let src = program(LINES);
    let file = SourceFile::new("bench.arm", src.as_str());
    assert!(front_end(&file).diagnostics.is_empty(), "the generated program is clean");
    b.bench(|| {
        let lexed = lexer::lex(divan::black_box(&src));
        let parsed = parser::parse(&src, &lexed);
        check::check(&parsed.program).1.len()
    });
}

/// One procedure with `n` local variables, each computed from the one before: a name lookup
/// among `n` visible locals per line (issue 13: 19 s for 50,000 with a linear search).
fn many_locals(n: usize) -> String {
    let mut s = String::from("PROC main()\n  VAR v0 = 1mm\n");
    for i in 1..n {
        s.push_str(&format!("  VAR v{i} = v{} + 1mm\n", i - 1));
    }
    s.push_str(&format!("  PRINT v{}\nEND\n", n - 1));
    s
}

const LOCALS: usize = 50_000;

#[divan::bench(sample_count = 20)]
fn check_50000_locals(b: divan::Bencher) {
    let src = many_locals(LOCALS);
    let file = SourceFile::new("locals.arm", src.as_str());
    assert!(front_end(&file).diagnostics.is_empty(), "the generated program is clean");
    b.bench(|| {
        let lexed = lexer::lex(divan::black_box(&src));
        let parsed = parser::parse(&src, &lexed);
        check::check(&parsed.program).1.len()
    });
}

#[divan::bench(sample_count = 20)]
fn compile_50000_locals(b: divan::Bencher) {
    let src = many_locals(LOCALS);
    let file = SourceFile::new("locals.arm", src.as_str());
    b.bench(|| {
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        assert!(!c.has_errors());
        c.motion_program().map(|p| p.motions.len())
    });
}
