//! `armc run --sim` end to end: summary, trace, plot, faults and usage errors.

use crate::common;
use common::*;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("run", name)
}

#[test]
fn pick_and_place_on_the_twin_moves_the_parts() {
    let (summary, trace, plot) = (tmp("s.json"), tmp("t.csv"), tmp("p.svg"));
    let o = armc(&[
        "run",
        "--sim",
        "examples/pick_and_place.arm",
        "--scene",
        "examples/pick_and_place.scene.toml",
        "--summary",
        summary.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("parts moved        4 of 4"), "{out}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["ok"], true);
    assert_eq!(s["backend"], "sim");
    let keys: Vec<&str> = s.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "backend",
            "duration_s",
            "fault",
            "final_joints_deg",
            "goals",
            "incidents",
            "max_tcp_error_mm",
            "max_tracking_error_deg",
            "mirror",
            "motions",
            "ok",
            "parts"
        ],
        "the summary's keys (cli.md)"
    );
    assert!(s["max_tcp_error_mm"].is_f64() && s["motions"].as_u64().unwrap() > 0);
    assert!(s["fault"].is_null());
    assert_eq!(s["parts"].as_array().unwrap().len(), 4);
    assert_eq!(s["max_tracking_error_deg"].as_array().unwrap().len(), 3);
    // The first cube goes to the far pallet slot (the example places the far ones first).
    let first = &s["parts"][0]["end_mm"];
    assert!((first[0].as_f64().unwrap() - 240.0).abs() < 4.0 && (first[1].as_f64().unwrap() - 140.0).abs() < 4.0);
    let csv = std::fs::read_to_string(&trace).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,j1_cmd_deg,j1_deg,j1_u_V,j1_i_A,j2_cmd_deg,j2_deg,j2_u_V,j2_i_A,j3_cmd_deg,j3_deg,j3_u_V,j3_i_A,x_mm,y_mm,z_mm,magnet,incident"),
        "cli.md's columns, then (the twin in a cell) the incident column"
    );
    // No incident in this run: the last column stays empty.
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.strip_suffix(',').expect("an empty incident column"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 800, "one row per controller period");
    assert!(rows.iter().any(|r| r[16] == 1.0), "the magnet is on at some point");
    assert!(std::fs::read_to_string(&plot).unwrap().contains("Motor voltages"));
}

#[test]
fn every_example_runs_without_a_scene() {
    for f in arm_files("examples") {
        let o = armc(&["run", "--sim", &f]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}", stderr(&o));
    }
}

#[test]
fn an_overloaded_arm_faults_with_exit_3() {
    let scene = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    let heavy = tmp("heavy.toml");
    std::fs::write(&heavy, scene.replacen("mass_g = 63", "mass_g = 3000", 1)).unwrap();
    let summary = tmp("heavy.json");
    // A magnet that holds 3 kg (the Grove one lets go of it: a `lost` incident).
    let o = armc(&[
        "run",
        "--sim",
        "--robot",
        "tests/fixtures/robots/strong-magnet.toml",
        "examples/pick_and_place.arm",
        "--scene",
        heavy.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("lags its setpoint"), "{}", stderr(&o));
    // The time, once: in the line's head, not again in the message.
    let fault = stderr(&o).lines().find(|l| l.contains("lags its setpoint")).unwrap_or_default().to_string();
    assert_eq!(fault.matches("t = ").count(), 1, "{fault}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["ok"], false);
    assert_eq!(s["fault"]["kind"], "following_error");
}

#[test]
fn run_refuses_bad_input_clearly() {
    let o = armc(&["run", "examples/pick_and_place.arm"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--sim"));
    assert_eq!(armc(&["run", "--port", "/dev/null", "examples/pick_and_place.arm"]).status.code(), Some(2));
    let o = armc(&["run", "--sim", "examples/pick_and_place.arm", "--scene", "no/such.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such.toml"));
    let o = armc(&["run", "--sim", "examples/errors/reach.arm"]);
    assert_eq!(o.status.code(), Some(1));
    let bad = tmp("bad_scene.toml");
    std::fs::write(&bad, "[[parts]]\nname = 'x'\n").unwrap();
    assert_eq!(
        armc(&["run", "--sim", "examples/pick_and_place.arm", "--scene", bad.to_str().unwrap()]).status.code(),
        Some(2)
    );
    assert_eq!(
        armc(&["run", "--sim", "examples/pick_and_place.arm", "--trace", "/no/such/dir/t.csv"]).status.code(),
        Some(2)
    );
}

#[test]
fn prints_appear_when_the_twin_reaches_them() {
    let o = armc(&["run", "--sim", "examples/palletize.arm"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("placed 6 parts"));
    assert!(!stdout(&o).contains("placed 6 parts"));
}

/// docs/twin.md's sample summary ("What it reports") is what `armc run --sim` prints on the
/// pick-and-place example today: every line, but for the wall time of the first (it varies with
/// the machine's load).
#[test]
fn the_twin_docs_sample_summary_is_what_the_twin_prints() {
    let doc = std::fs::read_to_string(root().join("docs/twin.md")).unwrap();
    let after = doc.split("## What it reports").nth(1).expect("the section");
    let block = after.split("```\n").nth(1).expect("the sample block");
    let o = armc(&["run", "--sim", "examples/pick_and_place.arm"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let printed: Vec<&str> = out.lines().collect();
    let shown: Vec<&str> = block.lines().collect();
    assert_eq!(printed.len(), shown.len(), "docs/twin.md shows:\n{block}\narmc prints:\n{out}");
    for (p, s) in printed.iter().zip(&shown) {
        let head = |l: &str| l.split(" simulated in ").next().unwrap_or(l).to_string();
        assert_eq!(head(p), head(s), "docs/twin.md shows:\n{block}\narmc prints:\n{out}");
    }
}
