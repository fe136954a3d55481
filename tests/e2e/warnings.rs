//! Repeated warnings end to end: the terminal shows the first three of a code and counts the
//! rest in one line, unless --all-warnings; JSON keeps every one; errors are never counted away.

use crate::common;
use common::*;

/// A program with `unused` unused variables (W100) and `unknown` unknown names (E200).
fn program(unused: usize, unknown: usize) -> String {
    let mut s = String::from("PROC main()\n");
    for i in 0..unused {
        s.push_str(&format!("  VAR unused{i} = {i}mm\n"));
    }
    for i in 0..unknown {
        s.push_str(&format!("  MOVJ nowhere{i}\n"));
    }
    s.push_str("END\n");
    s
}

fn file(tag: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("armc-warnings-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("w.arm");
    std::fs::write(&f, text).unwrap();
    f
}

fn count(text: &str, what: &str) -> usize {
    text.matches(what).count()
}

#[test]
fn the_terminal_counts_repeated_warnings_and_shows_every_error() {
    let f = file("check", &program(7, 5));
    let path = f.to_str().unwrap();
    let o = armc(&["check", path]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(count(&err, "is never used"), 3, "{err}");
    assert_eq!(count(&err, "… and 4 more W100 (--all-warnings shows every one)\n"), 1, "{err}");
    assert_eq!(count(&err, "unknown name `nowhere"), 5, "errors are never summarised: {err}");
    // The count comes right after the third warning, before what follows it.
    let third = err.find("unused2").unwrap();
    let more = err.find("… and 4 more W100").unwrap();
    assert!(third < more && !err[more..].contains("is never used"), "{err}");

    let all = stderr(&armc(&["check", "--all-warnings", path]));
    assert_eq!(count(&all, "is never used"), 7, "{all}");
    assert!(!all.contains("more W100"), "{all}");

    let json = armc(&["check", "--format", "json", path]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    let codes: Vec<&str> =
        v["files"][0]["diagnostics"].as_array().unwrap().iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes.iter().filter(|c| **c == "W100").count(), 7, "JSON keeps every warning");
    assert_eq!(codes.iter().filter(|c| **c == "E200").count(), 5);
    let _ = std::fs::remove_dir_all(f.parent().unwrap());
}

#[test]
fn three_warnings_of_a_code_are_shown_without_a_count() {
    let f = file("three", &program(3, 0));
    let err = stderr(&armc(&["check", f.to_str().unwrap()]));
    assert_eq!(count(&err, "is never used"), 3, "{err}");
    assert!(!err.contains("more W100"), "{err}");
    let _ = std::fs::remove_dir_all(f.parent().unwrap());
}

#[test]
fn plan_counts_repeated_warnings_too_unless_all_are_asked_for() {
    let f = file("plan", &program(5, 0));
    let path = f.to_str().unwrap();
    let o = armc(&["plan", path]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(count(&err, "is never used"), 3, "{err}");
    assert_eq!(count(&err, "… and 2 more W100"), 1, "{err}");
    let all = stderr(&armc(&["plan", "--all-warnings", path]));
    assert_eq!(count(&all, "is never used"), 5, "{all}");
    let _ = std::fs::remove_dir_all(f.parent().unwrap());
}
