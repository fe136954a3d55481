//! One test per diagnostic code of the front end: it fires where it should (code and line),
//! and never on the correct example programs.

use armc_lang::{front_end, Code, SourceFile};

/// The (code, line) pairs of a program's diagnostics.
fn diags(src: &str) -> Vec<(Code, usize)> {
    let file = SourceFile::new("t.arm", src);
    front_end(&file).diagnostics.iter().map(|d| (d.code, d.span.map(|s| file.line_of(s.start)).unwrap_or(0))).collect()
}

fn codes(src: &str) -> Vec<Code> {
    diags(src).into_iter().map(|(c, _)| c).collect()
}

/// Wraps statements in a main procedure (line 2 is the first statement).
fn in_main(body: &str) -> String {
    format!("PROC main()\n{body}\nEND\n")
}

#[track_caller]
fn assert_has(src: &str, code: Code, line: usize) {
    let d = diags(src);
    assert!(d.contains(&(code, line)), "expected {code} at line {line}, got {d:?}\n{src}");
}

#[test]
fn examples_have_no_diagnostics() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "arm") {
            let src = std::fs::read_to_string(&path).unwrap();
            assert_eq!(diags(&src), vec![], "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 5, "the examples folder holds at least five programs");
}

#[test]
fn e100_syntax() {
    assert_has(&in_main("  MOVL"), Code::E100, 2);
    assert_has(&in_main("  WAIT 1s 2s"), Code::E100, 2);
    assert_has(&in_main("  IF a < b < c THEN\n  END"), Code::E100, 2);
    assert_has(&in_main("  MOVJ HOME V=10mm/s"), Code::E100, 2);
    assert_has(&in_main("  MOVJ HOME VJ=10% VJ=20%"), Code::E100, 2);
    assert_has("MOVJ HOME\nPROC main()\nEND\n", Code::E100, 1);
    assert_has("PROC main()\nEND\nEND\n", Code::E100, 3);
    assert_has(&in_main("  VAR x = 1 @"), Code::E100, 2);
    assert_has("PROC main()\nEND\nPROGRAM late\n", Code::E100, 3);
    // Several errors in one file: each on its own line.
    let d = diags(&in_main("  MOVL\n  MOVJ HOME\n  WAIT\n  MOVJ (HOME"));
    assert_eq!(d, vec![(Code::E100, 2), (Code::E100, 4), (Code::E100, 5)]);
}

#[test]
fn e100_a_semicolon_at_the_end_of_a_line_comes_with_the_lines_other_problems() {
    // Alone on a correct line; the statement is still checked (a bare TIME is E201).
    assert_eq!(diags(&in_main("  WAIT 1s;")), vec![(Code::E100, 2)]);
    assert_eq!(diags(&in_main("  WAIT 1;  // comment")), vec![(Code::E201, 2), (Code::E100, 2)]);
    // With the line's own syntax or option error, in the same round.
    assert_eq!(diags(&in_main("  MOVJ HOME V=10mm/s;")), vec![(Code::E100, 2), (Code::E100, 2)]);
    assert_eq!(diags(&in_main("  WAIT 1s 2s;")), vec![(Code::E100, 2), (Code::E100, 2)]);
    // Elsewhere on a line it is a bad character, as before: one diagnostic.
    assert_eq!(diags(&in_main("  WAIT 1s; WAIT 2s")), vec![(Code::E100, 2)]);
}

#[test]
fn e100_unexpected_line_end_is_on_the_line_it_ends() {
    assert_eq!(diags(&in_main("  MOVJ OFFS(FK(HOME), 1mm,\n  MOVJ HOME")), vec![(Code::E100, 2)]);
    assert_eq!(diags(&in_main("  WAIT 1s +\n  MOVJ HOME")), vec![(Code::E100, 2)]);
}

#[test]
fn e104_nesting_limits() {
    let deep = in_main(&format!("  WAIT {}1s{}", "(".repeat(400), ")".repeat(400)));
    assert_eq!(codes(&deep), vec![Code::E104]);
    let ok = in_main(&format!("  WAIT {}1s{}", "(".repeat(200), ")".repeat(200)));
    assert_eq!(codes(&ok), vec![]);
    let negs = in_main(&format!("  WAIT {}1s", "-".repeat(5000)));
    assert_eq!(codes(&negs), vec![Code::E104]);
    let mut blocks = String::from("PROC main()\n");
    for _ in 0..300 {
        blocks.push_str("IF TRUE THEN\n");
    }
    for _ in 0..300 {
        blocks.push_str("END\n");
    }
    blocks.push_str("END\n");
    assert_eq!(codes(&blocks), vec![Code::E104]);
}

#[test]
fn e100_not_utf8_and_binary() {
    let fe = front_end(&SourceFile::from_bytes("t.arm", b"PROC ma\xffin()\nEND\n"));
    assert_eq!(fe.diagnostics.len(), 1);
    assert_eq!(fe.diagnostics[0].code, Code::E100);
    assert_eq!(codes("PROC main()\0\0\nEND"), vec![Code::E100]);
}

#[test]
fn e101_unclosed_blocks_at_their_keyword() {
    assert_eq!(diags("PROC main()\n  MOVJ HOME\n"), vec![(Code::E101, 1)]);
    // A missing END inside: the END lined up with the PROC closes the PROC, so the IF is reported.
    let src = "PROC main()\n  IF TRUE THEN\n    p()\nEND\nPROC p()\n  WHILE TRUE DO\n    MOVJ HOME\n";
    assert_eq!(diags(src), vec![(Code::E101, 2), (Code::E101, 5), (Code::E101, 6)]);
    // Without indentation to go by, it shows up on the enclosing block when the next PROC starts.
    let flat = "PROC main()\nIF TRUE THEN\np()\nEND\nPROC p()\nEND\n";
    assert_eq!(diags(flat), vec![(Code::E101, 1)]);
}

#[test]
fn e102_numbers_and_units() {
    assert_has(&in_main("  WAIT 10furlongs"), Code::E102, 2);
    assert_has(&in_main("  MOVJ JOINTS(0deg, 90 deg, -90deg)"), Code::E102, 2);
    assert_has(&in_main("  WAIT 1e400s"), Code::E102, 2);
    assert_has(&in_main("  WAIT 5MS"), Code::E102, 2);
    assert_eq!(codes(&in_main("  WAIT 10furlongs")), vec![Code::E102], "no cascade");
    assert_eq!(codes(&in_main("  WAIT 200mm / 2mm/s")), vec![]);
}

#[test]
fn e103_strings() {
    assert_has(&in_main("  PRINT \"open"), Code::E103, 2);
    assert_has(&in_main("  PRINT \"bad \\q\""), Code::E103, 2);
    assert_eq!(codes(&in_main("  PRINT \"ok \\\" \\\\ \\n\"")), vec![]);
}

#[test]
fn e200_names() {
    assert_has(&in_main("  MOVJ nowhere"), Code::E200, 2);
    assert_has(&in_main("  WAIT t\n  CONST t = 1s"), Code::E200, 2);
    assert_has("CONST a = b\nCONST b = a\nPROC main()\n  PRINT a\nEND\n", Code::E200, 1);
    assert_has("CONST a = f()\nFUNC f(): NUMBER\n  RETURN a\nEND\nPROC main()\n  PRINT a\nEND\n", Code::E200, 1);
    assert_has(&in_main("  VAR x: LENGHT = 1mm\n  PRINT x"), Code::E200, 2);
    assert_has(&in_main("  PRINT HOME.j4"), Code::E200, 2);
    // Top-level constants in any order are fine.
    assert_eq!(codes("CONST a = b + 1mm\nCONST b = 2mm\nPROC main()\n  PRINT a\nEND\n"), vec![]);
    // Two loops in a row may both use i.
    assert_eq!(codes(&in_main("  FOR i = 1 TO 2 DO\n  END\n  FOR i = 1 TO 2 DO\n  END")), vec![]);
}

#[test]
fn e201_types_and_units() {
    assert_has(&in_main("  MOVL FK(HOME) V=90deg"), Code::E201, 2);
    assert_has(&in_main("  VAR d = 1mm\n  IF d > 0 THEN\n  END"), Code::E201, 3);
    assert_has(&in_main("  WAIT 1mm + 1deg"), Code::E201, 2);
    assert_has(&in_main("  WAIT 40% * 40%"), Code::E201, 2);
    assert_has(&in_main("  IF 1mm THEN\n  END"), Code::E201, 2);
    assert_has(&in_main("  VAR x = 1mm\n  x = 1s"), Code::E201, 3);
    assert_has(&in_main("  FOR x = 0mm TO 10mm DO\n  END"), Code::E201, 2);
    assert_has(&in_main("  PRINT SQRT(2mm)"), Code::E201, 2);
    assert_has(&in_main("  PRINT SIN(2mm)"), Code::E201, 2);
    assert_has(&in_main("  PRINT HOME = HOME"), Code::E201, 2);
    // The expected and found types are both named, with a label at the declaration.
    let src = "PROC go(v: SPEED)\n  PRINT v\nEND\nPROC main()\n  go(5deg)\nEND\n";
    let fe = front_end(&SourceFile::new("t.arm", src));
    let d = &fe.diagnostics[0];
    assert_eq!(d.code, Code::E201);
    assert_eq!(d.message, "expected SPEED, found ANGLE");
    assert_eq!(d.labels.len(), 1);
    // Units and percentages that are right.
    let fine = in_main(
        "  VAR v: SPEED = 200mm / 2s\n  VAR p = 50% * 100mm\n  VAR q = 100mm * 50%\n  VAR r = 2 * 10%\n  VAR n: NUMBER = 10% / 20%\n  VAR m = 10% + 5%\n  VAR k = 7mm MOD 2mm\n  VAR j: NUMBER = 7mm DIV 2mm\n  PRINT v, p, q, r, n, m, k, j, SQRT(4mm * 1mm), ATAN2(1mm, 2mm) + 1deg",
    );
    assert_eq!(codes(&fine), vec![]);
}

#[test]
fn e201_help_for_bare_zero() {
    let fe = front_end(&SourceFile::new("t.arm", in_main("  VAR d = 1mm\n  IF d > 0 THEN\n  END")));
    assert_eq!(fe.diagnostics[0].help.as_deref(), Some("write 0mm"));
}

#[test]
fn e202_argument_counts() {
    assert_has(&in_main("  PRINT POSE(1mm, 2mm)"), Code::E202, 2);
    assert_has("PROC p(a: LENGTH)\n  PRINT a\nEND\nPROC main()\n  p()\nEND\n", Code::E202, 5);
    assert_has(&in_main("  PRINT MIN(1mm)"), Code::E202, 2);
}

#[test]
fn e203_assignments() {
    assert_has("CONST c = 1\nPROC main()\n  c = 2\nEND\n", Code::E203, 3);
    assert_has("PROC p(a: LENGTH)\n  a = 2mm\nEND\nPROC main()\n  p(1mm)\nEND\n", Code::E203, 2);
    assert_has(&in_main("  FOR i = 1 TO 3 DO\n    i = 2\n  END"), Code::E203, 3);
    assert_has(&in_main("  CONST k = 1\n  k = 2"), Code::E203, 3);
}

#[test]
fn e204_redeclarations() {
    assert_has("PROC main()\nEND\nPROC main()\nEND\n", Code::E204, 3);
    assert_has(&in_main("  VAR x = 1\n  VAR x = 2\n  PRINT x"), Code::E204, 3);
    assert_has("CONST x = 1\nPROC main()\n  VAR x = 2\n  PRINT x\nEND\n", Code::E204, 3);
    assert_has(&in_main("  VAR home = 1\n  PRINT home"), Code::E204, 2);
    assert_has("PROC offs()\nEND\nPROC main()\nEND\n", Code::E204, 1);
    assert_has(&in_main("  VAR x = 1\n  IF TRUE THEN\n    VAR x = 2\n    PRINT x\n  END\n  PRINT x"), Code::E204, 4);
}

#[test]
fn e205_returns() {
    assert_has(&in_main("  RETURN 1"), Code::E205, 2);
    assert_has("FUNC f(): NUMBER\n  RETURN\nEND\nPROC main()\n  PRINT f()\nEND\n", Code::E205, 2);
    assert_has("FUNC f(): NUMBER\n  PRINT 1\nEND\nPROC main()\n  PRINT f()\nEND\n", Code::E205, 1);
    let if_without_else =
        "FUNC f(x: NUMBER): NUMBER\n  IF x > 0 THEN\n    RETURN 1\n  END\nEND\nPROC main()\n  PRINT f(1)\nEND\n";
    assert_has(if_without_else, Code::E205, 1);
    let all_paths = "FUNC f(x: NUMBER): NUMBER\n  IF x > 0 THEN\n    RETURN 1\n  ELSEIF x < 0 THEN\n    RETURN -1\n  ELSE\n    RETURN 0\n  END\nEND\nPROC main()\n  PRINT f(1)\nEND\n";
    assert_eq!(codes(all_paths), vec![]);
    assert_eq!(codes(&in_main("  RETURN")), vec![]);
}

#[test]
fn e206_break_outside_loops() {
    assert_has(&in_main("  BREAK"), Code::E206, 2);
    assert_has(&in_main("  IF TRUE THEN\n    CONTINUE\n  END"), Code::E206, 3);
    assert_eq!(codes(&in_main("  LOOP\n    IF TRUE THEN\n      BREAK\n    END\n  END")), vec![]);
}

#[test]
fn e207_effects_in_functions() {
    for stmt in ["MOVJ HOME", "MOVL FK(HOME)", "MAGNET ON", "WAIT 1s", "SPEED 50%", "ACCEL 50%", "p()"] {
        let src = format!(
            "PROC p()\nEND\nFUNC f(): NUMBER\n  {stmt}\n  RETURN 1\nEND\nPROC main()\n  p()\n  PRINT f()\nEND\n"
        );
        assert_has(&src, Code::E207, 4);
    }
    let ok = "FUNC f(): POSE\n  PRINT 1\n  ASSERT TRUE\n  RETURN CURPOS()\nEND\nPROC main()\n  PRINT f()\nEND\n";
    assert_eq!(codes(ok), vec![]);
}

#[test]
fn e210_main() {
    assert_eq!(codes(""), vec![Code::E210]);
    assert_eq!(codes("// only a comment\n"), vec![Code::E210]);
    assert_has("PROC start()\n  start()\nEND\n", Code::E210, 1);
    assert_has("PROC main(x: NUMBER)\n  PRINT x\nEND\n", Code::E210, 1);
    assert_has("FUNC main(): NUMBER\n  RETURN 1\nEND\n", Code::E210, 1);
}

#[test]
fn w100_unused() {
    assert_eq!(diags(&in_main("  VAR x = 1")), vec![(Code::W100, 2)]);
    assert_eq!(diags("CONST c = 1\nPROC main()\nEND\n"), vec![(Code::W100, 1)]);
    assert_eq!(diags("PROC p()\n  p()\nEND\nPROC main()\nEND\n"), vec![(Code::W100, 1)]);
    // Parameters and loop variables are not reported.
    assert_eq!(codes("PROC p(a: LENGTH)\nEND\nPROC main()\n  p(1mm)\n  FOR i = 1 TO 2 DO\n  END\nEND\n"), vec![]);
    // A name used only on a line that did not parse is used: its one diagnostic is the line's.
    assert_eq!(diags("CONST c = 1\nPROC main()\n  VAR x = 2\n  PRINT c, x +\nEND\n"), vec![(Code::E100, 4)]);
    assert_eq!(diags("PROC p()\nEND\nPROC main()\n  p(1, \nEND\n"), vec![(Code::E100, 4)]);
    // Names there that resolve to nothing are not reported either, and fields are not names.
    assert_eq!(diags("CONST x = 1\nPROC main()\n  PRINT nowhere.x +\nEND\n"), vec![(Code::W100, 1), (Code::E100, 3)]);
}

#[test]
fn keywords_and_names_are_case_insensitive() {
    let src = "proc Main()\n  var Speed_1 = 10mm/s\n  movl fk(home) v=SPEED_1\nEnd\n";
    assert_eq!(codes(src), vec![]);
    // Option names are contextual: usable as variables.
    assert_eq!(codes(&in_main("  VAR v = 2mm/s\n  VAR zone = 1mm\n  MOVL FK(HOME) V=v ZONE=zone")), vec![]);
}

#[test]
fn long_statements_are_bounded() {
    let chain = in_main(&format!("  WAIT 1s{}", " + 1s".repeat(4990)));
    assert_eq!(codes(&chain), vec![]);
    let too_long = in_main(&format!("  WAIT 1s{}", " + 1s".repeat(20_000)));
    assert_eq!(codes(&too_long), vec![Code::E100]);
}

#[test]
fn w101_a_bidirectional_control_in_a_string_or_a_comment() {
    let src = in_main("  PRINT \"ok \u{202E} gnp.exe\"\n  MOVJ HOME // \u{2066} x");
    assert_eq!(diags(&src), [(Code::W101, 2), (Code::W101, 3)]);
    assert_eq!(codes(&in_main("  PRINT \"plain — ok, ünïcode\"")), []);
}

/// Lines may end in CR alone (old Mac editors): each is its own line, for the parser and for
/// the positions of diagnostics.
#[test]
fn a_lone_cr_ends_a_line() {
    let src = "PROC main()\r  MOVJ HOME\r  WAIT 2\rEND\r";
    assert_eq!(diags(src), [(Code::E201, 3)]);
    let crlf = "PROC main()\r\n  MOVJ HOME\r\n  WAIT 2\r\nEND\r\n";
    assert_eq!(diags(crlf), [(Code::E201, 3)]);
}
