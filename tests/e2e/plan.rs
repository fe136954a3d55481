//! `armc plan` end to end: CSV, JSON and SVG on every example, and errors.

use crate::common;
use common::*;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("plan", name)
}

#[test]
fn every_example_plans_to_csv_json_and_svg() {
    for f in arm_files("examples") {
        let o = armc(&["plan", &f]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}", stderr(&o));
        let csv = stdout(&o);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("t_s,j1_deg,j2_deg,j3_deg,x_mm,y_mm,z_mm,magnet"));
        let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        assert_eq!(rows[0][0], 0.0);
        let json = armc(&["plan", "--format", "json", &f]);
        let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
        let duration = v["duration_s"].as_f64().unwrap();
        assert!(duration > 0.0);
        assert!((rows.last().unwrap()[0] - duration).abs() < 1e-6, "{f}: the last row is at the plan's end");
        for w in rows.windows(2) {
            assert!(w[1][0] > w[0][0] && w[1][0] - w[0][0] <= 0.01 + 1e-9);
        }
        // The plan starts and ends at HOME in these examples.
        assert!((rows[0][4] - 234.0).abs() < 1e-6 && (rows[0][6] - 227.0).abs() < 1e-6);
        let segs = v["segments"].as_array().unwrap();
        assert_eq!(v["robot"], "eezybot-mk2");
        for s in segs {
            let kind = s["kind"].as_str().unwrap();
            assert!(["movj", "movl", "movc", "wait", "magnet"].contains(&kind));
            assert!(s["t_end_s"].as_f64().unwrap() >= s["t_start_s"].as_f64().unwrap());
            assert!(s["line"].as_u64().unwrap() > 0);
            assert_eq!(s["end_joints_deg"].as_array().unwrap().len(), 3);
        }
        let svg = tmp(&format!("{}.svg", f.replace('/', "_")));
        let o = armc(&["plan", &f, "--plot", svg.to_str().unwrap(), "-o", tmp("out.csv").to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0));
        assert!(stdout(&o).is_empty(), "-o writes the plan to the file");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.contains("Joint speeds") && text.contains("TCP speed"));
    }
}

#[test]
fn plan_samples_at_the_given_interval_and_prints_on_stderr() {
    let o = armc(&["plan", "--dt", "0.25s", "examples/palletize.arm"]);
    assert_eq!(o.status.code(), Some(0));
    let rows: Vec<f64> = stdout(&o).lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(rows[1], 0.25);
    assert!(stderr(&o).contains("placed 6 parts"), "{}", stderr(&o));
    assert!(!stdout(&o).contains("placed"));
    assert_eq!(armc(&["plan", "--dt", "10", "examples/palletize.arm"]).status.code(), Some(2));
    assert_eq!(armc(&["plan", "--dt", "-1ms", "examples/palletize.arm"]).status.code(), Some(2));
}

#[test]
fn a_program_with_errors_is_not_planned() {
    let o = armc(&["plan", "examples/errors/reach.arm"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).is_empty());
    assert!(stderr(&o).contains("E300"));
    assert_eq!(armc(&["plan", "no/such.arm"]).status.code(), Some(2));
}

#[test]
fn zones_blend_and_warnings_match_check() {
    let f = tmp("zones.arm");
    std::fs::write(
        &f,
        "PROC main()\n  MOVL POSE(240mm, -40mm, 150mm) V=100mm/s\n  MOVL POSE(240mm, 40mm, 150mm) V=100mm/s ZONE=10mm\n  MOVL POSE(200mm, 40mm, 150mm) V=100mm/s ZONE=5mm\n  WAIT 1s\nEND\n",
    )
    .unwrap();
    let path = f.to_str().unwrap();
    let json = armc(&["plan", "--format", "json", path]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    let segs = v["segments"].as_array().unwrap();
    // The second line flies by its target into the third: the third begins (with the corner
    // path) where the second leaves its line, 10 mm before the target, and the whole is faster
    // than stopping there.
    assert_eq!(segs[1]["zone_mm"], 10.0);
    assert_eq!(segs[2]["t_start_s"], segs[1]["t_end_s"]);
    let fine = tmp("zones_fine.arm");
    std::fs::write(&fine, std::fs::read_to_string(&f).unwrap().replace(" ZONE=10mm", "")).unwrap();
    let stopping: serde_json::Value =
        serde_json::from_str(&stdout(&armc(&["plan", "--format", "json", fine.to_str().unwrap()]))).unwrap();
    assert!(v["duration_s"].as_f64().unwrap() < stopping["duration_s"].as_f64().unwrap());
    // The zone before WAIT is ignored, in plan and check alike.
    assert!(segs[2]["zone_mm"].is_null());
    assert!(stderr(&json).contains("W305"));
    let check = armc(&["check", path]);
    assert_eq!(check.status.code(), Some(0));
    assert!(stderr(&check).contains("W305"));
}
