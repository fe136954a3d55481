//! Inputs are read once and guarded: a FIFO, a directory or a device is refused quickly with a
//! message naming it, and no output may be written over an input.

use crate::common;
use common::*;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("files", name)
}

/// `armc` with a deadline: a refused input must not be waited on (a FIFO blocks its reader).
fn armc_quickly(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("armc runs");
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("armc {args:?} still runs after 30 s: it waits on an input it should refuse");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// stderr with miette's line wrapping undone.
fn message(o: &Output) -> String {
    stderr(o).replace('│', " ").split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A FIFO, a directory and `/dev/zero`: none is a program or a scene. `tag` keeps the
/// tests' FIFOs apart.
fn not_files(tag: &str) -> Vec<String> {
    let fifo = tmp(&format!("{tag}.fifo"));
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(made.success());
    let dir = tmp(&format!("{tag}.dir"));
    std::fs::create_dir_all(&dir).unwrap();
    [fifo.to_str().unwrap(), dir.to_str().unwrap(), "/dev/zero"].map(String::from).to_vec()
}

#[test]
fn a_fifo_a_directory_and_a_device_are_refused_as_programs() {
    for bad in not_files("program") {
        for args in [
            vec!["check", bad.as_str()],
            vec!["plan", bad.as_str()],
            vec!["run", "--sim", bad.as_str()],
            vec!["run", "--port", "/dev/null", bad.as_str()],
        ] {
            let o = armc_quickly(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            let err = message(&o);
            assert!(
                err.contains(&format!("cannot read {bad}")) && err.contains("not a regular file"),
                "{args:?}: {err}"
            );
        }
    }
}

#[test]
fn a_fifo_a_directory_and_a_device_are_refused_as_scenes() {
    for bad in not_files("scene") {
        let o = armc_quickly(&["run", "--sim", "examples/units_demo.arm", "--scene", &bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        let err = message(&o);
        assert!(err.contains(&format!("cannot read scene {bad}")) && err.contains("not a regular file"), "{err}");
    }
}

#[test]
fn a_program_that_is_not_utf8_is_still_e100() {
    let f = tmp("latin1.arm");
    std::fs::write(&f, b"PROC main()\n  PRINT \"caf\xe9\"\nEND\n").unwrap();
    let o = armc(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("E100"), "{}", stderr(&o));
}

/// A copy of an example in this test's folder, to be (not) overwritten.
fn copy(example: &str, name: &str) -> (std::path::PathBuf, String) {
    let text = std::fs::read_to_string(root().join(example)).unwrap();
    let p = tmp(name);
    std::fs::write(&p, &text).unwrap();
    (p, text)
}

#[test]
fn plan_refuses_to_write_over_its_program() {
    let (p, text) = copy("examples/units_demo.arm", "x.arm");
    let path = p.to_str().unwrap();
    for flag in ["-o", "--plot"] {
        let o = armc(&["plan", path, flag, path]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{flag} {path} is the program {path}")), "{}", stderr(&o));
        assert!(stdout(&o).is_empty());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), text, "{flag}: the program is unchanged");
    }
    // Another spelling of the same file is the same file.
    let other = p.parent().unwrap().join(".").join("x.arm");
    let o = armc(&["plan", path, "-o", other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
}

#[test]
fn run_refuses_to_write_over_its_program_or_scene() {
    let (p, text) = copy("examples/pick_and_place.arm", "pp.arm");
    let (scene, scene_text) = copy("examples/pick_and_place.scene.toml", "pp.scene.toml");
    let (path, scene_path) = (p.to_str().unwrap(), scene.to_str().unwrap());
    for (flag, target, name) in [
        ("--trace", path, "the program"),
        ("--summary", path, "the program"),
        ("--plot", path, "the program"),
        ("--summary", scene_path, "the scene"),
        ("--trace", scene_path, "the scene"),
    ] {
        let o = armc(&["run", "--sim", path, "--scene", scene_path, flag, target]);
        assert_eq!(o.status.code(), Some(2), "{flag} {target}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{flag} {target} is {name}")), "{}", stderr(&o));
        assert!(stdout(&o).is_empty(), "refused before it runs");
    }
    let o = armc(&["run", "--port", "/dev/null", path, "--summary", path]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is the program"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), scene_text);
}
