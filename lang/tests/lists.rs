//! Lists (docs/language.md, 'Lists'): literals, LIST OF T, indexing, element assignment, LEN,
//! REPEAT, APPEND — one test per diagnostic they add or reuse (code, line and message), the
//! value semantics, and a property test of indexing.

use armc_lang::motion::MotionKind;
use armc_lang::{compile, eval, Code, Compiled, Diagnostic, RobotChoice, SourceFile};
use proptest::prelude::*;

fn run(src: &str) -> (Compiled, SourceFile) {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    (c, file)
}

fn diags(src: &str) -> Vec<(Code, usize)> {
    let (c, file) = run(src);
    c.diagnostics.iter().map(|d| (d.code, d.span.map(|s| file.line_of(s.start)).unwrap_or(0))).collect()
}

/// The only error of a program, which must be `code` at `line` (a W100 for a list only written
/// to may come with it).
#[track_caller]
fn only(src: &str, code: Code, line: usize) -> Diagnostic {
    let (c, file) = run(src);
    let errors: Vec<&Diagnostic> = c.diagnostics.iter().filter(|d| d.code != Code::W100).collect();
    let got: Vec<(Code, usize)> =
        errors.iter().map(|d| (d.code, d.span.map(|s| file.line_of(s.start)).unwrap_or(0))).collect();
    assert_eq!(got, [(code, line)], "\n{src}\n{:?}", c.diagnostics);
    errors[0].clone()
}

fn prints(src: &str) -> Vec<String> {
    let (c, _) = run(src);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    c.motion_program().unwrap().printed().map(str::to_owned).collect()
}

/// Statements in a main procedure (line 2 is the first statement).
fn in_main(body: &str) -> String {
    format!("PROC main()\n{body}\nEND\n")
}

#[test]
fn literals_index_len_and_print() {
    let src =
        in_main("  CONST a = [10mm, 20mm, 30mm]\n  PRINT a, a[1], a[LEN(a)], LEN(a)\n  PRINT [TRUE], [\"x\", \"y\"]");
    assert_eq!(prints(&src), ["[10mm, 20mm, 30mm] 10mm 30mm 3", "[TRUE] [x, y]"]);
}

#[test]
fn lists_are_values_assigning_and_passing_copy() {
    let src = "PROC change(xs: LIST OF NUMBER)\n  VAR mine = xs\n  mine[1] = 99\n  PRINT mine\nEND\n\
               PROC main()\n  VAR a = [1, 2, 3]\n  VAR b = a\n  b[2] = 20\n  change(a)\n  PRINT a, b\nEND\n";
    assert_eq!(prints(src), ["[99, 2, 3]", "[1, 2, 3] [1, 20, 3]"]);
}

#[test]
fn functions_take_and_return_lists_and_append_builds_them() {
    let src = "FUNC row(n: NUMBER): LIST OF POSE\n  VAR ps: LIST OF POSE = []\n  FOR i = 1 TO n DO\n    \
               APPEND(ps, POSE(i * 1mm, 0mm, 0mm))\n  END\n  RETURN ps\nEND\n\
               FUNC total(ls: LIST OF LENGTH): LENGTH\n  VAR s = 0mm\n  FOR i = 1 TO LEN(ls) DO\n    s = s + ls[i]\n  END\n  RETURN s\nEND\n\
               PROC main()\n  PRINT row(2), total([1mm, 2mm]), LEN(row(0))\n  VAR e: LIST OF NUMBER = [1]\n  e = []\n  PRINT e, REPEAT(5%, 2)\nEND\n";
    assert_eq!(prints(src), ["[POSE(1mm, 0mm, 0mm), POSE(2mm, 0mm, 0mm)] 3mm 0", "[] [5%, 5%]"]);
}

#[test]
fn e404_out_of_range_names_the_index_and_the_length() {
    let d = only(&in_main("  VAR slots = [1, 2, 3]\n  PRINT slots[4]"), Code::E404, 3);
    assert_eq!(d.message, "index 4 is out of range: `slots` has 3 elements");
    let d = only(&in_main("  VAR slots = [1]\n  VAR i = 0\n  slots[i] = 5"), Code::E404, 4);
    assert_eq!(d.message, "index 0 is out of range: `slots` has 1 element");
    let d = only(&in_main("  VAR e: LIST OF POSE = []\n  MOVJ e[1]"), Code::E404, 3);
    assert_eq!(d.message, "index 1 is out of range: `e` is empty");
    let d = only(&in_main("  VAR i = 1.5\n  PRINT [1, 2][i]"), Code::E404, 3);
    assert_eq!(d.message, "index 1.5 is not a whole number");
}

#[test]
fn e201_mixed_elements_name_both_types_with_both_spans() {
    let src = in_main("  VAR a = [POSE(1mm, 2mm, 3mm), 5mm]\n  PRINT a");
    let d = only(&src, Code::E201, 2);
    assert_eq!(d.message, "the elements of a list must have one type: the first is POSE, this one is LENGTH");
    let (span, label) = (d.span.unwrap(), &d.labels[0]);
    assert_eq!(&src[span.start..span.end], "5mm");
    assert_eq!(&src[label.span.start..label.span.end], "POSE(1mm, 2mm, 3mm)");
    // A bare number among lengths gets the unit that fits.
    let d = only(&in_main("  PRINT [1mm, 2]"), Code::E201, 2);
    assert_eq!(d.help.as_deref(), Some("write 2mm"));
}

#[test]
fn e201_empty_list_needs_its_type() {
    let d = only(&in_main("  VAR e = []\n  PRINT e"), Code::E201, 2);
    assert_eq!(d.message, "the type of an empty list `[]` is not known here");
    assert!(d.help.unwrap().contains("LIST OF POSE = []"));
    // Where the type is known, `[]` is fine: declarations, assignments, arguments, RETURN.
    let ok = "FUNC none(): LIST OF JOINTS\n  RETURN []\nEND\nPROC take(xs: LIST OF ANGLE)\n  PRINT LEN(xs)\nEND\n\
              PROC main()\n  CONST c: LIST OF BOOL = []\n  VAR v: LIST OF STRING = []\n  v = []\n  take([])\n  PRINT c, v, none()\nEND\n";
    assert_eq!(prints(ok), ["0", "[] [] []"]);
}

#[test]
fn e201_indexing_needs_a_list_and_a_whole_number() {
    let d = only(&in_main("  VAR n = 5\n  PRINT n[1]"), Code::E201, 3);
    assert_eq!(d.message, "NUMBER is not a list and cannot be indexed");
    only(&in_main("  VAR a = [1]\n  PRINT a[1mm]"), Code::E201, 3);
    let d = only(&in_main("  VAR a = [1]\n  PRINT a[0]"), Code::E201, 3);
    assert_eq!(d.message, "index 0 is not a whole number from 1");
    only(&in_main("  VAR a = [1]\n  PRINT a[1.5]"), Code::E201, 3);
    only(&in_main("  VAR a = [1]\n  a[1] = 2mm\n  PRINT a"), Code::E201, 3);
    only(&in_main("  VAR a = [[1]]\n  PRINT a"), Code::E201, 2);
}

#[test]
fn e201_lists_are_not_compared_and_append_has_no_value() {
    let d = only(&in_main("  VAR a = [1]\n  PRINT a = a"), Code::E201, 3);
    assert_eq!(d.message, "lists cannot be compared with =");
    let d = only(&in_main("  VAR a = [1]\n  PRINT APPEND(a, 2)"), Code::E201, 3);
    assert_eq!(d.message, "APPEND changes a list and has no value");
    only(&in_main("  VAR a = [1]\n  APPEND(a, 2mm)\n  PRINT a"), Code::E201, 3);
    only(&in_main("  PRINT LEN(3)"), Code::E201, 2);
    only(&in_main("  PRINT REPEAT([1], 2)"), Code::E201, 2);
    only(&in_main("  PRINT REPEAT(1, 2mm)"), Code::E201, 2);
}

#[test]
fn e202_argument_counts() {
    only(&in_main("  PRINT LEN()"), Code::E202, 2);
    only(&in_main("  PRINT REPEAT(1)"), Code::E202, 2);
    only(&in_main("  VAR a = [1]\n  APPEND(a)\n  PRINT a"), Code::E202, 3);
}

#[test]
fn e203_constant_and_parameter_lists_refuse_changes() {
    let d = only(&in_main("  CONST slots = [1, 2]\n  slots[1] = 3"), Code::E203, 3);
    assert_eq!(d.message, "cannot assign to constant `slots`");
    only(&in_main("  CONST slots = [1, 2]\n  APPEND(slots, 3)"), Code::E203, 3);
    only("PROC p(xs: LIST OF NUMBER)\n  xs[1] = 0\nEND\nPROC main()\n  p([1])\nEND\n", Code::E203, 2);
}

#[test]
fn append_to_an_unknown_name_is_one_e200() {
    only(&in_main("  APPEND(nosuch, 2)"), Code::E200, 2);
    only(&in_main("  APPEND(LEN, 2)"), Code::E201, 2);
}

#[test]
fn e200_list_of_lists_is_no_type() {
    let d = only(&in_main("  VAR a: LIST OF LIST OF NUMBER = []\n  PRINT a"), Code::E200, 2);
    assert_eq!(d.message, "a list cannot hold lists");
    let d = only(&in_main("  VAR a: LIST OF POSES = []\n  PRINT a"), Code::E200, 2);
    assert!(d.help.unwrap().starts_with("did you mean LIST OF POSE?"));
}

#[test]
fn e100_a_size_in_a_declaration_says_how_lists_are_declared() {
    let d = only(&in_main("  VAR slots[3]"), Code::E100, 2);
    assert_eq!(d.message, "a list is declared by its value, not its size");
    assert_eq!(
        d.help.as_deref(),
        Some("write `VAR slots = REPEAT(value, 3)`, or `VAR slots: LIST OF POSE = []` and APPEND to it")
    );
}

#[test]
fn e402_repeat_needs_a_whole_count_and_e401_caps_the_length() {
    let d = only(&in_main("  VAR n = -1\n  PRINT REPEAT(0, n)"), Code::E402, 3);
    assert_eq!(d.message, "REPEAT needs a whole number of copies from 0, not -1");
    only(&in_main("  VAR n = 2.5\n  PRINT REPEAT(0, n)"), Code::E402, 3);
    let d = only(&in_main("  PRINT LEN(REPEAT(POSE(0mm, 0mm, 0mm), 1e12))"), Code::E401, 2);
    assert_eq!(d.message, "REPEAT would make a list of 1000000000000 elements");
    // At the cap itself a list is fine; one APPEND more is E401.
    let at_cap = format!("  VAR a = REPEAT(0, {})\n  PRINT LEN(a)", eval::MAX_LIST_LEN);
    assert_eq!(prints(&in_main(&at_cap)), [eval::MAX_LIST_LEN.to_string()]);
    only(&in_main(&format!("{at_cap}\n  APPEND(a, 1)")), Code::E401, 4);
}

#[test]
fn making_and_copying_elements_costs_steps() {
    // Each pass copies a million elements (b shares a's until it changes): the step budget ends
    // the loop after a few passes, instead of a very long run.
    let src = in_main("  VAR a = REPEAT(0, 1000000)\n  LOOP\n    VAR b = a\n    b[1] = 1\n  END");
    let d = only(&src, Code::E401, 5);
    assert!(d.message.contains("more than 10000000 steps"), "{}", d.message);
    // Changing a list no one else holds copies nothing: a million APPENDs fit the budget.
    let grow =
        "  VAR a: LIST OF NUMBER = []\n  FOR i = 1 TO 1000000 DO\n    APPEND(a, i)\n  END\n  PRINT LEN(a), a[1000000]";
    assert_eq!(prints(&in_main(grow)), ["1000000 1000000"]);
}

#[test]
fn print_shows_at_most_a_hundred_elements() {
    let shown = prints(&in_main("  PRINT REPEAT(1, 250)"));
    assert_eq!(shown[0], format!("[{}, … 150 more]", vec!["1"; 100].join(", ")));
    assert_eq!(eval::Value::List(std::sync::Arc::new(vec![])).to_string(), "[]");
}

#[test]
fn top_level_constants_in_lists_are_ordered_and_statements_with_brackets_are_not_keywords() {
    let src = "CONST slots = [first, OFFS(first, 0mm, 35mm, 0mm)]\nCONST first = POSE(190mm, 40mm, 90mm)\n\
               PROC main()\n  PRINT slots[2].y\nEND\n";
    assert_eq!(prints(src), ["75mm"]);
    // A name followed by `[` starts an element assignment, not a misspelled keyword (WAIT).
    let d = only(&in_main("  waits[1] 2s"), Code::E100, 2);
    assert!(!d.message.contains("unknown statement"), "{}", d.message);
}

#[test]
fn a_list_of_slots_drives_moves() {
    let src = in_main(
        "  CONST slots = [POSE(200mm, 0mm, 100mm), POSE(220mm, 0mm, 100mm)]\n  FOR i = 1 TO LEN(slots) DO\n    MOVL slots[i]\n  END",
    );
    let (c, _) = run(&src);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let moves = c.motion_program().unwrap().motions.iter().filter(|m| matches!(m.kind, MotionKind::Move(_))).count();
    assert_eq!(moves, 2);
}

#[test]
fn brackets_nest_like_parentheses() {
    // Deep brackets are one E104 (no deep recursion), and a break inside brackets continues the line.
    let src = in_main(&format!("  PRINT {}1{}", "[".repeat(400), "]".repeat(400)));
    assert!(diags(&src).contains(&(Code::E104, 2)), "{:?}", diags(&src));
    assert_eq!(prints(&in_main("  PRINT [1,\n    2]")), ["[1, 2]"]);
}

/// Whether PRINT of `xs[i]` gives element `i`, or else E404 (and nothing else).
fn index_or_e404(items: &[i32], index: f64, shown_index: &str) -> Result<(), TestCaseError> {
    let list: Vec<String> = items.iter().map(|v| format!("{v}mm")).collect();
    let src =
        in_main(&format!("  VAR i = {shown_index}\n  VAR xs: LIST OF LENGTH = [{}]\n  PRINT xs[i]", list.join(", ")));
    let (c, _) = run(&src);
    if index.fract() == 0.0 && index >= 1.0 && index <= items.len() as f64 {
        prop_assert!(!c.has_errors(), "{:?}", c.diagnostics);
        prop_assert_eq!(prints(&src), vec![format!("{}mm", items[index as usize - 1])]);
    } else {
        let codes: Vec<Code> = c.diagnostics.iter().map(|d| d.code).collect();
        prop_assert_eq!(codes, vec![Code::E404], "{}", src);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Indexing a literal gives its element; any other whole index is E404, never a panic.
    #[test]
    fn indexing_a_literal_returns_its_element(
        items in proptest::collection::vec(-1000i32..1000, 1..20),
        index in -30i64..40,
    ) {
        let list: Vec<String> = items.iter().map(|v| format!("{v}mm")).collect();
        let src = in_main(&format!("  VAR i = {index}\n  VAR xs = [{}]\n  PRINT xs[i]", list.join(", ")));
        let (c, _) = run(&src);
        if index >= 1 && index as usize <= items.len() {
            prop_assert!(!c.has_errors(), "{:?}", c.diagnostics);
            prop_assert_eq!(prints(&src), vec![format!("{}mm", items[index as usize - 1])]);
        } else {
            let codes: Vec<Code> = c.diagnostics.iter().map(|d| d.code).collect();
            prop_assert_eq!(codes, vec![Code::E404]);
            let msg = &c.diagnostics[0].message;
            prop_assert_eq!(msg, &format!("index {index} is out of range: `xs` has {} element{}",
                items.len(), if items.len() == 1 { "" } else { "s" }));
        }
    }

    /// Any index computed at run time, whole or not, huge or tiny: the element or E404, never a panic.
    #[test]
    fn any_run_time_index_is_the_element_or_e404(
        items in proptest::collection::vec(-1000i32..1000, 0..12),
        index in prop_oneof![-1e6f64..1e6, -20.0f64..20.0, Just(1e300), Just(-1e300), Just(0.5)],
    ) {
        let shown = format!("{index:e}");
        index_or_e404(&items, shown.parse().unwrap(), &shown)?;
    }
}
