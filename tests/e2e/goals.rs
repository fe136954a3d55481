//! Scenes as graders: `[[goals]]` say where parts must end; `armc run --sim` reports
//! `goals met N of M` (JSON `goals: {met, total}`) and exits 3 when one is unmet. Every example
//! scene, run with its program, ends `ok` with every goal met.

use crate::common;
use common::*;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("goals", name)
}

fn run_with(program: &str, scene: &str, summary: &std::path::Path) -> (Option<i32>, String, serde_json::Value) {
    let o = armc(&["run", "--sim", program, "--scene", scene, "--summary", summary.to_str().unwrap()]);
    let s = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
    (o.status.code(), stdout(&o), s)
}

#[test]
fn every_example_scene_ends_ok_with_its_goals_met() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("examples")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".scene.toml") else { continue };
        let (program, scene) = (format!("examples/{stem}.arm"), format!("examples/{name}"));
        let summary = tmp(&format!("{stem}.json"));
        let (code, out, s) = run_with(&program, &scene, &summary);
        assert_eq!(code, Some(0), "{program} on {scene}:\n{out}");
        assert_eq!(s["ok"], true);
        assert_eq!(s["incidents"], serde_json::json!([]), "{out}");
        let total = s["goals"]["total"].as_u64().unwrap();
        assert!(total >= 3, "{scene} states its goals");
        assert_eq!(s["goals"]["met"], total, "{out}");
        assert!(out.contains(&format!("goals met          {total} of {total}")), "{out}");
        n += 1;
    }
    assert!(n >= 3, "pick and place, palletizing, a stack: {n} example scenes");
}

#[test]
fn a_goal_unmet_fails_the_run_with_exit_3() {
    let scene = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    // cube 1's goal moved 20 mm from where the program puts it.
    let moved = scene.replacen(
        "center_mm = [240, 140, 80]\ntolerance_mm = 5",
        "center_mm = [260, 140, 80]\ntolerance_mm = 5",
        1,
    );
    assert_ne!(moved, scene);
    let path = tmp("unmet.toml");
    std::fs::write(&path, moved).unwrap();
    let (code, out, s) = run_with("examples/pick_and_place.arm", path.to_str().unwrap(), &tmp("unmet.json"));
    assert_eq!(code, Some(3), "{out}");
    assert_eq!(s["ok"], false);
    assert_eq!(s["fault"], serde_json::Value::Null, "no fault: the run finished");
    assert_eq!(s["goals"], serde_json::json!({"met": 3, "total": 4}));
    assert!(out.contains("goals met          3 of 4") && out.contains("NOT OK: goals met 3 of 4"), "{out}");
}

#[test]
fn a_scene_without_goals_reports_null_and_a_goal_naming_no_part_is_refused() {
    let scene = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    let no_goals = scene.split("[[goals]]").next().unwrap().to_string();
    let path = tmp("no_goals.toml");
    std::fs::write(&path, &no_goals).unwrap();
    let (code, out, s) = run_with("examples/pick_and_place.arm", path.to_str().unwrap(), &tmp("no_goals.json"));
    assert_eq!(code, Some(0), "{out}");
    assert_eq!(s["goals"], serde_json::Value::Null);
    assert!(!out.contains("goals met"), "{out}");
    let bad = tmp("bad_goal.toml");
    std::fs::write(&bad, format!("{no_goals}[[goals]]\npart = \"cube 9\"\ncenter_mm = [0, 0, 0]\ntolerance_mm = 5\n"))
        .unwrap();
    let o = armc(&["run", "--sim", "examples/pick_and_place.arm", "--scene", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cube 9") && stderr(&o).contains("bad_goal.toml"), "{}", stderr(&o));
}

#[test]
fn incidents_are_printed_and_in_the_summary_json() {
    let scene = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    // Without cube 1, the first MAGNET ON picks nothing.
    let program = std::fs::read_to_string(root().join("examples/pick_and_place.arm")).unwrap();
    let magnet_on = program.lines().position(|l| l.contains("MAGNET ON")).unwrap() + 1;
    let i = scene.find("[[parts]]").unwrap();
    let j = i + scene[i + 1..].find("[[parts]]").unwrap() + 1;
    let without = format!("{}{}", &scene[..i], &scene[j..]).split("[[goals]]").next().unwrap().to_string();
    let path = tmp("no_cube_1.toml");
    std::fs::write(&path, without).unwrap();
    let (code, out, s) = run_with("examples/pick_and_place.arm", path.to_str().unwrap(), &tmp("no_cube_1.json"));
    assert_eq!(code, Some(3), "{out}");
    let first = &s["incidents"][0];
    assert_eq!(first["kind"], "nothing_picked", "{s}");
    assert_eq!(first["line"], magnet_on);
    assert!(first["t_s"].as_f64().unwrap() > 0.0);
    assert!(out.contains("nothing picked") && out.contains(&format!("line {magnet_on}")), "{out}");
    // And the trace marks the row where it happened.
    let trace = tmp("no_cube_1.csv");
    let o = armc(
        &["run", "--sim", "examples/pick_and_place.arm", "--scene", path.to_str().unwrap(), "--trace"]
            .into_iter()
            .chain([trace.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(3));
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",incident"));
    assert!(text.lines().any(|r| r.ends_with(",nothing_picked")), "no row marks it");
}
