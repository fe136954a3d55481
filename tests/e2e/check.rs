//! `armc check` end to end: examples, deliberate errors, JSON form, exit status, snapshots.

use crate::common;
use common::*;
use std::collections::BTreeSet;

#[test]
fn every_example_checks_clean() {
    let files = arm_files("examples");
    assert!(files.len() >= 5);
    let mut args = vec!["check"];
    args.extend(files.iter().map(|s| s.as_str()));
    let o = armc(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert_eq!(err.trim(), format!("{n} files: {n} ok, 0 with errors", n = files.len()));
}

/// The codes a file in examples/errors/ announces in its `// expect:` comment.
fn announced(path: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join(path)).unwrap();
    let line =
        text.lines().find_map(|l| l.split("expect:").nth(1)).unwrap_or_else(|| panic!("{path} announces no codes"));
    line.split_whitespace().map(str::to_string).collect()
}

#[test]
fn every_error_example_fails_with_the_codes_it_announces() {
    let files = arm_files("examples/errors");
    assert!(files.len() >= 5);
    for f in &files {
        let o = armc(&["check", "--format", "json", f]);
        assert_eq!(o.status.code(), Some(1), "{f}");
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let diags = v["files"][0]["diagnostics"].as_array().unwrap();
        let errors: BTreeSet<String> = diags
            .iter()
            .filter(|d| d["severity"] == "error")
            .map(|d| d["code"].as_str().unwrap().to_string())
            .collect();
        let expected: BTreeSet<String> = announced(f).into_iter().filter(|c| c.starts_with('E')).collect();
        assert_eq!(errors, expected, "{f}");
    }
}

#[test]
fn json_form_matches_the_reference() {
    let o = armc(&["check", "--format", "json", "examples/errors/types_units.arm", "examples/pick_and_place.arm"]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 2);
    assert_eq!(files[0]["file"], "examples/errors/types_units.arm");
    assert_eq!(files[0]["ok"], false);
    assert_eq!(files[1]["ok"], true);
    assert_eq!(files[1]["diagnostics"].as_array().unwrap().len(), 0);
    let d = &files[0]["diagnostics"][0];
    assert_eq!(d["severity"], "error");
    assert_eq!(d["code"], "E201");
    assert_eq!(d["message"], "expected SPEED, found ANGLE");
    // `MOVL POSE(reach, 0mm, 150mm) V=90deg` on line 11: the value 90deg is columns 34..39.
    assert_eq!((d["line"].as_u64(), d["column"].as_u64()), (Some(11), Some(34)));
    assert_eq!((d["end_line"].as_u64(), d["end_column"].as_u64()), (Some(11), Some(39)));
    assert!(d.get("labels").is_none(), "empty labels are left out");
    // A diagnostic with a second label and a help line.
    let with_label = files[0]["diagnostics"].as_array().unwrap().iter().find(|d| d["labels"].is_array()).unwrap();
    assert!(with_label["labels"][0]["line"].is_u64());
    assert!(with_label["labels"][0]["message"].is_string());
    assert_eq!(stderr(&o).trim(), "2 files: 1 ok, 1 with errors");
}

#[test]
fn columns_count_characters_not_bytes() {
    let dir = std::env::temp_dir().join(format!("armc-cols-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("u.arm");
    std::fs::write(&f, "// é\nPROC main()\n  PRINT \"éé\", 1furlong\nEND\n").unwrap();
    let o = armc(&["check", "--format", "json", f.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let d = &v["files"][0]["diagnostics"][0];
    assert_eq!(d["code"], "E102");
    assert_eq!((d["line"].as_u64(), d["column"].as_u64(), d["end_column"].as_u64()), (Some(3), Some(15), Some(23)));
}

#[test]
fn a_missing_file_is_e001_and_exit_2() {
    let o = armc(&["check", "examples/pick_and_place.arm", "no/such/file.arm"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("E001") && err.contains("no/such/file.arm"), "{err}");
    assert!(err.contains("2 files: 1 ok, 1 with errors"), "{err}");
    let o = armc(&["check", "--format", "json", "no/such/file.arm"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["files"][0]["diagnostics"][0]["code"], "E001");
}

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    assert_eq!(armc(&["check"]).status.code(), Some(2));
    assert_eq!(armc(&["check", "--format", "xml", "x.arm"]).status.code(), Some(2));
    assert_eq!(armc(&["frobnicate"]).status.code(), Some(2));
    let h = armc(&["check", "--help"]);
    assert_eq!(h.status.code(), Some(0));
    assert!(stdout(&h).contains("--format"));
    assert_eq!(armc(&["--version"]).status.code(), Some(0));
}

#[test]
fn warnings_alone_exit_0() {
    let dir = std::env::temp_dir().join(format!("armc-warn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("w.arm");
    std::fs::write(&f, "PROC main()\n  VAR unused = 1\nEND\n").unwrap();
    let o = armc(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("W100"));
}

#[test]
fn snapshots_of_every_error_example() {
    for f in arm_files("examples/errors") {
        let stem = f.trim_start_matches("examples/errors/").trim_end_matches(".arm").to_string();
        let human = stderr(&armc(&["check", &f]));
        insta::assert_snapshot!(format!("{stem}.human"), human);
        let json: serde_json::Value = serde_json::from_str(&stdout(&armc(&["check", "--format", "json", &f]))).unwrap();
        insta::assert_snapshot!(format!("{stem}.json"), serde_json::to_string_pretty(&json).unwrap());
    }
}

#[test]
fn fk_and_ik_print_positions_and_angles() {
    let o = armc(&["fk", "0", "90", "-90"]);
    assert_eq!((o.status.code(), stdout(&o).trim()), (Some(0), "234.000 0.000 227.000"));
    let o = armc(&["fk", "20", "80", "-90", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((v["x"].as_f64().unwrap() - 239.818).abs() < 5e-4);
    let o = armc(&["ik", "240", "-85", "200"]);
    assert_eq!((o.status.code(), stdout(&o).trim()), (Some(0), "-19.502 80.294 -90.112"));
    let o = armc(&["ik", "240", "85", "200", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((v["j3"].as_f64().unwrap() + 90.11).abs() < 0.005);
}

#[test]
fn fk_warns_outside_limits_and_ik_says_why_it_refuses() {
    let o = armc(&["fk", "60", "90", "-90"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("W301") && stderr(&o).contains("j1"), "{}", stderr(&o));
    let o = armc(&["ik", "500", "0", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E300") && stderr(&o).contains("too far"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    let o = armc(&["ik", "200", "0", "20"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E301") && stderr(&o).contains("j2"), "{}", stderr(&o));
    assert_eq!(armc(&["ik", "1", "2"]).status.code(), Some(2));
    assert_eq!(armc(&["ik", "1", "2", "x"]).status.code(), Some(2));
    let o = armc(&["ik", "240", "0", "150", "--robot", "no/such.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such.toml"));
}

#[test]
fn check_takes_another_robot() {
    let dir = std::env::temp_dir().join(format!("armc-robot-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("robots/eezybot-mk2.toml")).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, text.replace("j2_deg = [42.5, 125.0]", "j2_deg = [130.0, 125.0]")).unwrap();
    let o = armc(&["check", "--robot", bad.to_str().unwrap(), "examples/pick_and_place.arm"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E500") && stderr(&o).contains("limits.j2_deg"), "{}", stderr(&o));
    let o = armc(&["check", "--robot", "eezybot-mk2", "examples/pick_and_place.arm"]);
    assert_eq!(o.status.code(), Some(0));
}

/// A path of thousands of short lines (a CAD export) with zones larger than half of them: one
/// W304 for the program, in the terminal and in JSON alike, at the first such move.
#[test]
fn thousands_of_shrunk_zones_are_one_w304() {
    let f = common::tmp("check", "cad_path.arm");
    let mut src = String::from("PROC main()\n  MOVL POSE(255mm, 0mm, 100mm)\n");
    for k in 1..=3000 {
        let a = k as f64 * 0.006;
        src += &format!(
            "  MOVL POSE({:.3}mm, {:.3}mm, 100mm) V=50mm/s ZONE=2mm\n",
            230.0 + 25.0 * a.cos(),
            25.0 * a.sin()
        );
    }
    src += "  MOVL POSE(240mm, 0mm, 100mm)\nEND\n";
    std::fs::write(&f, src).unwrap();
    let path = f.to_str().unwrap();
    let json = armc(&["check", "--format", "json", path]);
    assert_eq!(json.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    let w304: Vec<_> =
        v["files"][0]["diagnostics"].as_array().unwrap().iter().filter(|d| d["code"] == "W304").collect();
    assert_eq!(w304.len(), 1, "{w304:?}");
    assert_eq!(w304[0]["line"].as_u64(), Some(3), "the first move with a zone");
    assert!(w304[0]["message"].as_str().unwrap().contains("3000 moves"), "{}", w304[0]["message"]);
    let text = armc(&["check", path]);
    assert_eq!(stderr(&text).matches("W304").count(), 1, "{}", stderr(&text));
}

/// The diagnostics of one program, as (code, message, help) from the JSON form.
fn diagnostics_of(tag: &str, program: &str) -> Vec<(String, String, String)> {
    let dir = std::env::temp_dir().join(format!("armc-hint-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("h.arm");
    std::fs::write(&f, program).unwrap();
    let o = armc(&["check", "--format", "json", f.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let s = |d: &serde_json::Value, k: &str| d[k].as_str().unwrap_or_default().to_string();
    v["files"][0]["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| (s(d, "code"), s(d, "message"), s(d, "help")))
        .collect()
}

/// Per hint: the line a student types inside `PROC main()`, and the exact help line it gets.
#[test]
fn every_hint_answers_with_its_help_line() {
    let cases: &[(&str, &str, &str)] = &[
        // A motion line understood whole is translated whole; one that is not gets its habit.
        ("MOVEJ HOME", "E100", "write `MOVJ HOME`"),
        ("MoveJ HOME", "E100", "write `MOVJ HOME`"),
        ("MoveL HOME", "E100", "write `MOVL HOME`"),
        (
            "MoveL HOME, v100, z10, tool0;",
            "E100",
            "write `MOVL HOME V=100mm/s ZONE=10mm`: RAPID's v100 is `V=100mm/s`, z10 is `ZONE=10mm`; \
             armc has no tool data, so `tool0` is dropped; no `;` at the end of a line",
        ),
        ("MoveC HOME", "E100", "armc's arc is `MOVC via, target V=100mm/s`"),
        ("PTP HOME", "E100", "write `MOVJ HOME`"),
        ("LIN HOME", "E100", "write `MOVL HOME`"),
        ("CIRC HOME", "E100", "armc's arc is `MOVC via, target V=100mm/s`"),
        ("MAGENT ON", "E100", "did you mean `MAGNET`?"),
        ("WIAT 1s", "E100", "did you mean `WAIT`?"),
        ("MOVL HOME V=10mm/s ZONE=5mm\n  MOVJJ HOME", "E100", "did you mean `MOVJ`?"),
        (
            "VAR x = 1\n  x := 3\n  PRINT x",
            "E100",
            "armc assigns with `=`: write `x = 3` (and declares with `VAR x = 3`)",
        ),
        ("WAIT 1s;", "E100", "armc ends a statement at the end of its line: remove the `;`"),
        ("! comment", "E100", "armc's comments start with `//`"),
        ("WaitTime 1", "E100", "armc waits with `WAIT 1s`"),
        ("SetDO do1, 1", "E100", "armc's one output is the magnet: `MAGNET ON` or `MAGNET OFF`"),
        ("MOVJ HOME VJ=50", "E201", "write 50%"),
        ("ACCEL 80", "E201", "write 80%"),
        ("WAIT 1500", "E201", "write 1500ms or 1500s"),
        ("MOVL HOME V=40mm/sec", "E102", "write `mm/s`"),
        ("MOVJ HOME VJ=40deg/sec", "E102", "write `deg/s`"),
        ("WAIT 2sec", "E102", "write `s`"),
        ("WAIT 2secs", "E102", "write `s`"),
        ("WAIT 20msec", "E102", "write `ms`"),
    ];
    for (i, (line, code, help)) in cases.iter().enumerate() {
        let diags = diagnostics_of(&i.to_string(), &format!("PROC main()\n  {line}\nEND\n"));
        assert_eq!(diags.len(), 1, "{line}: {diags:?}");
        assert_eq!((diags[0].0.as_str(), diags[0].2.as_str()), (*code, *help), "{line}: {diags:?}");
    }
}

#[test]
fn foreign_block_ends_close_the_block_without_a_cascade() {
    for (head, end) in [
        ("IF TRUE THEN", "ENDIF"),
        ("IF TRUE THEN", "EndIf"),
        ("FOR i = 1 TO 2 DO", "ENDFOR"),
        ("WHILE FALSE DO", "ENDWHILE"),
    ] {
        let diags = diagnostics_of(end, &format!("PROC main()\n  {head}\n    MOVJ HOME\n  {end}\nEND\n"));
        assert_eq!(diags.len(), 1, "{end}: {diags:?}");
        assert_eq!(diags[0].2, "armc closes every block with `END`");
    }
    let diags = diagnostics_of("endproc", "PROC main()\n  MOVJ HOME\nENDPROC\n");
    assert_eq!(diags.len(), 1, "{diags:?}");
}

#[test]
fn a_reserved_word_as_a_name_says_so() {
    for (tag, program) in [
        ("param", "PROC main()\n  p(1mm)\nEND\nPROC p(to: LENGTH)\nEND\n"),
        ("var", "PROC main()\n  VAR to = 1\nEND\n"),
    ] {
        let diags = diagnostics_of(tag, program);
        let d = diags.iter().find(|d| d.0 == "E100").unwrap_or_else(|| panic!("{diags:?}"));
        assert_eq!(d.1, "`to` is a reserved word, not a name");
        assert_eq!(d.2, "choose another name, such as `to_1`");
    }
}

#[test]
fn every_wrong_argument_is_reported() {
    let diags = diagnostics_of("pose", "PROC main()\n  MOVJ POSE(240, -60, 90)\nEND\n");
    let helps: Vec<&str> = diags.iter().map(|d| d.2.as_str()).collect();
    assert_eq!(helps, ["write 240mm", "write -60mm", "write 90mm"]);
}

#[test]
fn an_unclosed_if_is_reported_at_the_if_when_the_end_lines_up_with_the_proc() {
    let diags = diagnostics_of(
        "indent",
        "PROC main()\n  IF TRUE THEN\n    MOVJ HOME\nEND\n\nPROC b()\n  MOVJ HOME\nEND\nPROC c()\n  b()\nEND\n",
    );
    let e101: Vec<_> = diags.iter().filter(|d| d.0 == "E101").collect();
    assert_eq!(e101.len(), 1, "{diags:?}");
    assert_eq!(e101[0].1, "IF is not closed: END is missing");
    assert_eq!(e101[0].2, "add END for this IF before line 4");
    // Without indentation to go by, the enclosing PROC is reported, before the next PROC's line.
    let diags = diagnostics_of("flat", "PROC main()\nIF TRUE THEN\nMOVJ HOME\nEND\nPROC b()\nEND\n");
    let e101: Vec<_> = diags.iter().filter(|d| d.0 == "E101").collect();
    assert_eq!(e101.len(), 1, "{diags:?}");
    assert_eq!(
        (e101[0].1.as_str(), e101[0].2.as_str()),
        ("PROC is not closed: END is missing", "add END before this PROC (line 5)")
    );
}
