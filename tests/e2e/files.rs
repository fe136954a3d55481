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

/// A cell with its own robot description and model beside the program, which names them with
/// `ROBOT` and `SCENE`: (folder, the program, every file and its text).
fn cell_folder(tag: &str) -> (std::path::PathBuf, std::path::PathBuf, Vec<(std::path::PathBuf, String)>) {
    let dir = tmp(tag);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (from, to) in [
        ("examples/pick_and_place.scene.toml", "cell.toml"),
        ("robots/eezybot-mk2.toml", "arm.toml"),
        ("robots/eezybot-mk2.simtwo.xml", "eezybot-mk2.simtwo.xml"),
    ] {
        let text = std::fs::read_to_string(root().join(from)).unwrap();
        std::fs::write(dir.join(to), &text).unwrap();
        files.push((dir.join(to), text));
    }
    let program = dir.join("p.arm");
    let text = "PROGRAM p\nROBOT \"arm.toml\"\nSCENE \"cell.toml\"\nPROC main()\n  MOVJ HOME\nEND\n";
    std::fs::write(&program, text).unwrap();
    files.push((program.clone(), text.to_string()));
    (dir, program, files)
}

/// Every file the program reads is an input, named by the command line or not: its `SCENE`, its
/// `ROBOT`, that description's twin model — for `run`, `plan` and `view`.
#[test]
fn outputs_are_refused_over_the_files_the_program_names() {
    let (dir, program, files) = cell_folder("named");
    let p = program.to_str().unwrap();
    let at = |name: &str| dir.join(name).to_str().unwrap().to_string();
    for (args, said) in [
        (vec!["run", "--sim", p, "--trace", &at("cell.toml")], "--trace"),
        (vec!["run", "--sim", p, "--summary", &at("arm.toml")], "--summary"),
        (vec!["run", "--sim", p, "--summary", &at("eezybot-mk2.simtwo.xml")], "--summary"),
        (vec!["plan", p, "-o", &at("cell.toml")], "-o"),
        (vec!["view", p, "-o", &at("cell.toml")], "the page"),
    ] {
        let o = armc(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let what = ["the scene", "the robot description", "the robot's twin model"];
        assert!(
            stderr(&o).contains(said) && what.iter().any(|w| stderr(&o).contains(&format!(" is {w} "))),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    for (f, text) in &files {
        assert_eq!(&std::fs::read_to_string(f).unwrap(), text, "{} unchanged", f.display());
    }
}

#[test]
fn a_hard_link_to_the_program_and_two_outputs_on_one_file_are_refused() {
    let (dir, program, files) = cell_folder("links");
    let p = program.to_str().unwrap();
    let hard = dir.join("hard.arm");
    std::fs::hard_link(&program, &hard).unwrap();
    let o = armc(&["run", "--sim", p, "--trace", hard.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is the program"), "{}", stderr(&o));
    let out = dir.join("out.json");
    let again = dir.join(".").join("out.json");
    let o = armc(&["run", "--sim", p, "--trace", out.to_str().unwrap(), "--summary", again.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("name one file"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing written");
    for (f, text) in &files {
        assert_eq!(&std::fs::read_to_string(f).unwrap(), text);
    }
}

/// The robot's line is no file: a trace or summary naming the port (or any device) is refused
/// before anything is sent.
#[test]
fn the_serial_port_is_no_output() {
    let emu = Emulator::start(&[]);
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--trace", &emu.port]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("--trace {} is the robot's serial port", emu.port)), "{}", stderr(&o));
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--summary", "/dev/null"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a device"), "{}", stderr(&o));
}

/// A run that fails says so in its own summary, and leaves the earlier run's trace as it was:
/// an ok run, then the same program whose robot's twin model has gone.
#[test]
fn a_failing_run_after_an_ok_one_leaves_its_own_summary_and_the_old_trace() {
    let (dir, program, _) = cell_folder("failing");
    // No scene: `check` does not need the model, the twin does.
    std::fs::write(&program, "PROGRAM p\nROBOT \"arm.toml\"\nPROC main()\n  MOVJ HOME\nEND\n").unwrap();
    let (p, trace, summary) = (program.to_str().unwrap(), dir.join("t.csv"), dir.join("s.json"));
    let args = ["run", "--sim", p, "--trace", trace.to_str().unwrap(), "--summary", summary.to_str().unwrap()];
    let o = armc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json = |f: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap()
    };
    assert_eq!(json(&summary)["ok"], true);
    let first_trace = std::fs::read_to_string(&trace).unwrap();
    std::fs::remove_file(dir.join("eezybot-mk2.simtwo.xml")).unwrap();
    let o = armc(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let s = json(&summary);
    assert_eq!(s["ok"], false, "{s}");
    assert_eq!(s["fault"]["kind"], "not_started", "{s}");
    assert!(s["fault"]["message"].as_str().unwrap().starts_with("cannot build the twin"), "{s}");
    assert_eq!(std::fs::read_to_string(&trace).unwrap(), first_trace, "the earlier trace stays");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".armc-part"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_summary_is_never_written_over_a_file_that_is_not_one() {
    let notes = tmp("notes.txt");
    std::fs::write(&notes, "my notes\n").unwrap();
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--summary", notes.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds something other than a run's summary"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes\n");
}
