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
    // One contact, one E305: the MOVL along the feeder (line 8) that began it, through the one
    // into the feeder (line 9), with its time span and everything it touched.
    let lines: Vec<u64> = d.iter().map(|d| d["line"].as_u64().unwrap()).collect();
    assert_eq!(lines, [8], "{messages:?}");
    assert!(messages[0].contains("in contact from t = ") && messages[0].contains("fixture 'feeder'"), "{messages:?}");
}

/// A crash into a part that goes on through a WAIT and the lift out is one collision, told once,
/// at the statement that began it.
#[test]
fn one_crash_is_one_e305_however_many_statements_it_lasts() {
    let p = common::tmp("collide", "crash.arm");
    std::fs::write(
        &p,
        "PROC main()\n  MOVJ POSE(240mm, -90mm, 150mm)\n  MOVL POSE(240mm, -90mm, 70mm) V=20mm/s\n  WAIT 500ms\n  \
         MOVL POSE(240mm, -90mm, 150mm) V=20mm/s\nEND\n",
    )
    .unwrap();
    let o = armc(&["check", "--format", "json", p.to_str().unwrap(), "--scene", "examples/pick_and_place.scene.toml"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let d = v["files"][0]["diagnostics"].as_array().unwrap();
    assert_eq!(d.len(), 1, "{d:?}");
    let m = d[0]["message"].as_str().unwrap();
    assert_eq!((d[0]["code"].as_str(), d[0]["line"].as_u64()), (Some("E305"), Some(3)), "{m}");
    assert!(m.contains("part 'cube 2'") && m.contains("in contact from t = "), "{m}");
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
    assert!(i.get("cause").is_some_and(|c| c.is_null()), "a collision is a root: {i}");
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

/// The diagnostics of `armc check --format json` on `src` in the pick-and-place cell.
fn check_in_cell(name: &str, src: &str) -> Vec<serde_json::Value> {
    let p = common::tmp("collide", name);
    std::fs::write(&p, src).unwrap();
    let o = armc(&["check", "--format", "json", p.to_str().unwrap(), "--scene", "examples/pick_and_place.scene.toml"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    v["files"][0]["diagnostics"].as_array().unwrap().clone()
}

/// A pick 12 mm above the cube's top is W306 (the magnet lifts a 63 g cube from 3 mm at 10 N);
/// a release 40 mm above the pallet is W307; the same program done right has neither.
#[test]
fn check_warns_of_a_pick_too_high_and_a_release_too_high() {
    let program = |pick_z: u32, place_z: u32| {
        format!(
            "PROC main()\n  MOVJ POSE(240mm, -60mm, 140mm)\n  MOVL POSE(240mm, -60mm, {pick_z}mm) V=50mm/s\n  MAGNET ON\n  \
             WAIT 300ms\n  MOVL POSE(240mm, -60mm, 160mm) V=50mm/s\n  MOVJ POSE(220mm, 120mm, 160mm)\n  \
             MOVL POSE(220mm, 120mm, {place_z}mm) V=50mm/s\n  MAGNET OFF\n  WAIT 300ms\n  MOVL POSE(220mm, 120mm, 160mm) V=50mm/s\nEND\n"
        )
    };
    let d = check_in_cell("w306.arm", &program(102, 90));
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!((d[0]["code"].as_str(), d[0]["line"].as_u64()), (Some("W306"), Some(4)), "{d:?}");
    let m = d[0]["message"].as_str().unwrap();
    assert!(m.contains("part 'cube 1' is 12 mm below the face") && m.contains("lifts it from 3 mm"), "{m}");
    // The pick right (the face on the cube's top at z = 90), the release 40 mm high: W307. The
    // carried cube's bottom is 20 mm under the face; the pallet's top is at z = 70.
    let d = check_in_cell("w307.arm", &program(90, 130));
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!((d[0]["code"].as_str(), d[0]["line"].as_u64()), (Some("W307"), Some(9)), "{d:?}");
    let m = d[0]["message"].as_str().unwrap();
    assert!(m.contains("part 'cube 1' fall 40 mm onto fixture 'pallet'"), "{m}");
    let d = check_in_cell("right.arm", &program(90, 90));
    assert!(d.is_empty(), "{d:?}");
}

#[test]
fn no_example_has_a_magnet_warning() {
    for f in arm_files("examples") {
        let o = armc(&["check", "--format", "json", &f]);
        let out = stdout(&o);
        assert!(!out.contains("W306") && !out.contains("W307"), "{f}: {out}");
    }
}

/// A cube let go 40 mm above the pallet lands there for the rest of the check: the magnet
/// leaving sideways does not run into it where it was let go (W307, no E305); the next pick, 12 mm
/// high, is W306.
#[test]
fn a_part_let_go_high_lands_where_it_falls_for_the_rest_of_the_check() {
    let src = "PROC main()\n  MOVJ POSE(240mm, -60mm, 140mm)\n  MOVL POSE(240mm, -60mm, 90mm) V=50mm/s\n  MAGNET ON\n  \
               WAIT 300ms\n  MOVL POSE(240mm, -60mm, 160mm) V=50mm/s\n  MOVJ POSE(220mm, 120mm, 160mm)\n  \
               MOVL POSE(220mm, 120mm, 130mm) V=50mm/s\n  MAGNET OFF\n  WAIT 300ms\n  MOVJ POSE(240mm, -90mm, 140mm)\n  \
               MOVL POSE(240mm, -90mm, 102mm) V=50mm/s\n  MAGNET ON\n  WAIT 300ms\n  MOVL POSE(240mm, -90mm, 140mm) V=50mm/s\n  \
               MAGNET OFF\nEND\n";
    let d = check_in_cell("lands.arm", src);
    let codes: Vec<(&str, u64)> =
        d.iter().map(|d| (d["code"].as_str().unwrap(), d["line"].as_u64().unwrap())).collect();
    assert_eq!(codes, [("W307", 9), ("W306", 13)], "{d:?}");
}
