//! Motion lines written as in RAPID, KRL or INFORM: one diagnostic in one round, whose help is the
//! whole line in armc (docs/language.md, 'Hints'); a `;` at the end of a line reported with the
//! line's other problems; names used only on a broken line not reported unused.

use armc_lang::{front_end, Code, Diagnostic, SourceFile};

/// The diagnostics of a program with `p10` and `p20` declared and `line` as main's only statement
/// (on line 4).
fn check_line(line: &str) -> Vec<Diagnostic> {
    let src = format!(
        "PROGRAM t\nCONST p10 = POSE(240mm, 0mm, 120mm)\nCONST p20 = POSE(200mm, 50mm, 150mm)\nPROC main()\n  {line}\n  MOVJ p20\nEND\n"
    );
    front_end(&SourceFile::new("t.arm", &src)).diagnostics
}

/// The one diagnostic of `line`, an E100 on its line, and its help.
#[track_caller]
fn one_translation(line: &str) -> String {
    let d = check_line(line);
    assert_eq!(d.len(), 1, "{line}: {d:#?}");
    assert_eq!(d[0].code, Code::E100, "{line}");
    d[0].help.clone().unwrap_or_default()
}

#[test]
fn a_rapid_movel_is_translated_whole_in_one_round() {
    // Before: three rounds (`;`, then `MoveL`, then `,`) and a false W100 for p10 in each.
    let help = one_translation("MoveL p10, v100, z10, tool0;");
    assert!(help.starts_with("write `MOVL p10 V=100mm/s ZONE=10mm`"), "{help}");
    assert!(help.contains("RAPID's v100 is `V=100mm/s`, z10 is `ZONE=10mm`"), "{help}");
    assert!(help.contains("`tool0` is dropped"), "{help}");
    assert!(help.contains("no `;` at the end of a line"), "{help}");
}

#[test]
fn the_translation_spans_the_whole_line_and_its_semicolon() {
    let line = "MoveL p10, v100, z10, tool0;";
    let d = check_line(line);
    let span = d[0].span.unwrap();
    let start =
        "PROGRAM t\nCONST p10 = POSE(240mm, 0mm, 120mm)\nCONST p20 = POSE(200mm, 50mm, 150mm)\nPROC main()\n  ".len();
    assert_eq!((span.start, span.end), (start, start + line.len()));
}

#[test]
fn rapid_movej_fine_movec_and_wobj() {
    let help = one_translation("MoveJ p10, v500, fine, tool0;");
    assert!(help.starts_with("write `MOVJ p10 FINE`"), "{help}");
    assert!(help.contains("v500 is a TCP speed"), "{help}");
    let help = one_translation("MoveC p10, p20, v100, z10, tool0;");
    assert!(help.starts_with("write `MOVC p10, p20 V=100mm/s ZONE=10mm`"), "{help}");
    // The `\` of `\WObj` is no armc character: the translation covers it too.
    let help = one_translation("MoveL p10, v100, fine, tool0 \\WObj:=table;");
    assert!(help.starts_with("write `MOVL p10 V=100mm/s FINE WOBJ=table`"), "{help}");
    let help = one_translation("MoveJ p10");
    assert!(help.starts_with("write `MOVJ p10`"), "{help}");
}

#[test]
fn krl_lines_are_translated() {
    let help = one_translation("LIN p10 C_DIS");
    assert!(help.starts_with("write `MOVL p10`: KRL's C_DIS"), "{help}");
    assert!(help.contains("ZONE="), "{help}");
    assert_eq!(one_translation("PTP p10"), "write `MOVJ p10`");
    assert!(one_translation("CIRC p10, p20").starts_with("write `MOVC p10, p20`"));
}

#[test]
fn inform_lines_are_translated() {
    let help = one_translation("MOVL p10 V=100 PL=1");
    assert!(help.starts_with("write `MOVL p10 V=100mm/s`: INFORM's V=100 is `V=100mm/s`"), "{help}");
    assert!(help.contains("PL=1 is a positioning level"), "{help}");
    let help = one_translation("MOVJ p10 VJ=50.00 PL=0");
    assert!(help.starts_with("write `MOVJ p10 VJ=50% FINE`: INFORM's VJ=50.00 is `VJ=50%`, PL=0 is `FINE`"), "{help}");
    // No target written: INFORM's taught position. p10 is then really unused.
    let d = check_line("MOVL V=100 PL=1");
    let codes: Vec<Code> = d.iter().map(|d| d.code).collect();
    assert_eq!(codes, vec![Code::W100, Code::E100], "{d:#?}");
    assert!(d[1].help.as_deref().unwrap_or("").starts_with("write `MOVL target V=100mm/s`"), "{d:#?}");
}

#[test]
fn an_armc_move_with_bare_numbers_is_not_taken_for_inform() {
    let d = check_line("MOVL p10 V=100");
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!((d[0].code, d[0].help.as_deref()), (Code::E201, Some("write 100mm/s")));
}

#[test]
fn a_semicolon_at_the_end_is_reported_with_the_lines_other_problems() {
    let messages = |line: &str| -> Vec<(Code, String)> {
        let src = format!("PROC main()\n  {line}\nEND\n");
        front_end(&SourceFile::new("t.arm", &src)).diagnostics.into_iter().map(|d| (d.code, d.message)).collect()
    };
    let semicolon = (Code::E100, "unexpected character `;`".to_string());
    // An otherwise correct line: the `;` alone, and the statement is still checked.
    assert_eq!(messages("WAIT 1s;"), vec![semicolon.clone()]);
    assert_eq!(
        messages("WAIT 1;   // a comment"),
        vec![(Code::E201, "expected TIME, found NUMBER".into()), semicolon.clone()]
    );
    // A line with a problem of its own: both, in one round.
    assert_eq!(messages("MOVJ HOME V=10mm/s;"), vec![(Code::E100, "MOVJ takes VJ=, not V=".into()), semicolon.clone()]);
    let m = messages("WAIT 1s 2s;");
    assert_eq!(m.len(), 2, "{m:?}");
    assert!(m[0].1.starts_with("unexpected `2s`"), "{m:?}");
    assert_eq!(m[1], semicolon);
    // Not at the end of a line: still an error, and a lexical one.
    assert_eq!(messages("WAIT 1s; WAIT 2s"), vec![semicolon]);
}

#[test]
fn names_on_a_broken_line_count_as_used_and_are_never_unknown() {
    // p10 is used only on the broken line: no W100. `nowhere` is unknown: no E200 either.
    let d = check_line("PRINT p10, nowhere +");
    let codes: Vec<Code> = d.iter().map(|d| d.code).collect();
    assert_eq!(codes, vec![Code::E100], "{d:#?}");
    // A name not mentioned anywhere is still reported.
    let src = "CONST unused = 1\nPROC main()\n  PRINT 1 +\nEND\n";
    let codes: Vec<Code> = front_end(&SourceFile::new("t.arm", src)).diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, vec![Code::W100, Code::E100]);
}
