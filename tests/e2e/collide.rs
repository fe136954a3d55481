//! The cell as part of the proof, end to end: `armc check` with a scene (E305), `run --sim` in
//! it (a collision is a fault), `run --port` refusing a program that collides.

use crate::common;
use common::*;

/// The examples that name their cell.
fn examples_with_a_scene() -> Vec<String> {
    let v: Vec<String> = arm_files("examples")
        .into_iter()
        .filter(|f| std::fs::read_to_string(root().join(f)).unwrap().lines().any(|l| l.starts_with("SCENE ")))
        .collect();
    assert!(!v.is_empty(), "pick_and_place.arm names its scene");
    v
}

#[test]
fn every_example_in_its_scene_checks_clean_and_runs_ok() {
    for f in examples_with_a_scene() {
        let o = armc(&["check", &f]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}", stderr(&o));
        let summary = tmp("collide", &format!("{}.json", f.replace('/', "_")));
        let o = armc(&["run", "--sim", &f, "--summary", summary.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}{}", stdout(&o), stderr(&o));
        let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        assert_eq!(s["incidents"], serde_json::json!([]), "{f}");
        assert!(!s["parts"].as_array().unwrap().is_empty(), "{f} ran in its scene");
    }
}

#[test]
fn the_sweep_through_the_cubes_is_e305_in_check() {
    let o = armc(&["check", "--format", "json", "tests/fixtures/sweep_through_cubes.arm"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let d = v["files"][0]["diagnostics"].as_array().unwrap();
    assert!(d.iter().all(|d| d["code"] == "E305"), "{d:?}");
    let messages: Vec<&str> = d.iter().map(|d| d["message"].as_str().unwrap()).collect();
    assert!(messages[0].starts_with("at t = ") && messages[0].contains("the magnet goes"), "{messages:?}");
    assert!(messages.iter().any(|m| m.contains("part 'cube 1'")), "{messages:?}");
    // Statement by statement: the MOVL along the feeder (line 8) and the one into it (line 9).
    let lines: Vec<u64> = d.iter().map(|d| d["line"].as_u64().unwrap()).collect();
    assert!(lines.contains(&8) && lines.contains(&9), "{lines:?}");
}

#[test]
fn the_sweep_through_the_cubes_stops_the_twin_with_a_collision() {
    // The program: it used to end "parts moved 0 of 4 … ok".
    let summary = tmp("collide", "sweep.json");
    let trace = tmp("collide", "sweep.csv");
    let o = armc(&[
        "run",
        "--sim",
        "tests/fixtures/sweep_through_cubes.arm",
        "--summary",
        summary.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    let (out, err) = (stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(3), "{out}{err}");
    assert!(err.contains("E305"), "the collisions check found are printed first: {err}");
    assert!(out.contains("FAULT") && !out.contains("  ok"), "{out}");
    assert!(err.contains("the magnet hit part 'cube 1'") && err.contains("line 8"), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["ok"], false);
    assert_eq!(s["fault"]["kind"], "collision");
    let i = &s["incidents"][0];
    assert_eq!(i["kind"], "collision");
    assert_eq!(i["line"], 8);
    assert!(i["message"].as_str().unwrap().contains("the magnet hit part 'cube 1'"), "{i}");
    // It stopped there, at once: well before the plan's end.
    let t = i["t_s"].as_f64().unwrap();
    assert!((s["duration_s"].as_f64().unwrap() - t).abs() < 0.002 && t < 2.5, "{s}");
    // The trace of a run in a cell ends each row with the incident since the row before: here the
    // last row, and only it, is the collision.
    let text = std::fs::read_to_string(&trace).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert!(rows[0].ends_with(",magnet,incident"), "{}", rows[0]);
    assert!(rows.last().unwrap().ends_with(",collision"), "{}", rows.last().unwrap());
    assert_eq!(rows.iter().filter(|r| r.ends_with(",collision")).count(), 1);
    assert!(rows[1..rows.len() - 1].iter().all(|r| r.ends_with(',')), "no other incident");
}

#[test]
fn run_port_refuses_a_program_that_collides() {
    let o = armc(&["run", "--port", "/no/such/port", "tests/fixtures/sweep_through_cubes.arm"]);
    assert_eq!(o.status.code(), Some(1), "refused before the port is opened: {}", stderr(&o));
    assert!(stderr(&o).contains("E305"), "{}", stderr(&o));
    assert!(stderr(&o).contains("`armc run --sim` runs it to show the collision"), "{}", stderr(&o));
}

#[test]
fn scene_on_the_command_line_overrides_scene_in_the_program() {
    let empty = tmp("collide", "empty.toml");
    std::fs::write(&empty, "name = \"nothing here\"\n").unwrap();
    let o = armc(&["check", "tests/fixtures/sweep_through_cubes.arm", "--scene", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // And a scene makes a clean program collide: the pick-and-place program in the crash cell.
    let o = armc(&["check", "examples/pick_and_place.arm", "--scene", "examples/errors/collisions.scene.toml"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("E305"));
}

#[test]
fn a_scene_that_cannot_be_read_or_is_invalid_is_an_error_at_its_statement() {
    let dir = tmp("collide", "cell");
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("p.arm");
    std::fs::write(&program, "SCENE \"cell.toml\"\nPROC main()\n  MOVJ HOME\nEND\n").unwrap();
    let p = program.to_str().unwrap();
    let o = armc(&["check", p]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("E001") && stderr(&o).contains("cell.toml"), "{}", stderr(&o));
    assert!(stderr(&o).contains("1 │ SCENE \"cell.toml\""), "shown at the statement: {}", stderr(&o));
    for (text, says) in [
        ("[[parts]]\nname = \"c\"\nsize_mm = [20, 20, nan]\nmass_g = 8\ncenter_mm = [0, 0, 0]\n", "size_mm"),
        ("[table]\nsize_mm = [1e300, 600]\n", "table"),
        ("clearance_mm = -1\n", "clearance_mm"),
        ("[[fixtures]]\nname = \"f\"\n", "missing field"),
    ] {
        std::fs::write(dir.join("cell.toml"), text).unwrap();
        for args in [vec!["check", p], vec!["run", "--sim", p]] {
            let o = armc(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?} {text}: {}", stderr(&o));
            assert!(stderr(&o).contains("E500") && stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
            assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        }
    }
}

#[test]
fn a_scene_of_a_hundred_thousand_parts_is_refused_quickly() {
    let many = tmp("collide", "many.toml");
    let part =
        |i: usize| format!("[[parts]]\nname = \"c{i}\"\nsize_mm = [20, 20, 20]\nmass_g = 8\ncenter_mm = [0, 0, 10]\n");
    std::fs::write(&many, (0..100_000).map(part).collect::<String>()).unwrap();
    let started = std::time::Instant::now();
    let o = armc(&["check", "examples/pick_and_place.arm", "--scene", many.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("100000 parts"), "{}", stderr(&o));
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
}
