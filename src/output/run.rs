//! What `armc run` writes: the summary JSON and the trace CSV (cli.md), for either backend.

use armc_robot::Joints;
use armc_runtime::report::{Backend, FaultKind, Incident, MirrorGap, RunReport, TraceRow};
use serde_json::{json, Value};

/// The summary JSON of cli.md. The serial backend adds `brought_home` and `magnet_at_start`
/// (`"on"`/`"off"`: the magnet as the robot reported it before the run); `mirror` is the gap to
/// the twin beside the real arm (`run --port --mirror`), null for every other run.
pub fn summary_json(r: &RunReport) -> Value {
    let mut v = json!({
        "ok": r.ok(),
        "backend": r.backend.name(),
        "duration_s": r.duration_s,
        "motions": r.motions,
        "max_tracking_error_deg": r.max_tracking_error_deg,
        "max_tcp_error_mm": r.max_tcp_error_mm,
        "final_joints_deg": r.final_joints_deg,
        "fault": r.fault.as_ref().map(|f| json!({"kind": f.kind.as_str(), "message": f.message, "at_s": f.at_s})),
        "parts": r.parts.iter().map(|p| json!({
            "name": p.name, "start_mm": p.start_mm, "end_mm": p.end_mm, "held": p.held,
        })).collect::<Vec<_>>(),
    });
    match &r.backend {
        Backend::Serial(s) => {
            v["brought_home"] = json!(s.brought_home);
            v["magnet_at_start"] = json!(s.magnet_at_start.map(|on| if on { "on" } else { "off" }));
        }
        Backend::Sim(_) => {}
    }
    v["incidents"] = r
        .incidents
        .iter()
        .map(|i| json!({"kind": i.kind.as_str(), "t_s": i.t_s, "line": i.line, "message": i.message, "cause": i.cause}))
        .collect();
    v["goals"] = r.goals.map_or(Value::Null, |g| json!({"met": g.met, "total": g.total}));
    v["mirror"] = r
        .mirror
        .as_ref()
        .map_or(Value::Null, |g| json!({"max_gap_deg": g.max_deg, "rms_gap_deg": g.rms_deg, "samples": g.samples}));
    v
}

/// One incident as the printed summary lists it: `  dropped            t = 5.71 s, line 10: …`;
/// a consequence is indented under its root (`    ↳ pushed         …`).
pub fn incident_text(i: &Incident) -> String {
    let line = i.line.map(|l| format!(", line {l}")).unwrap_or_default();
    let kind = i.kind.as_str().replace('_', " ");
    match i.cause {
        None => format!("  {kind:<18} t = {:.2} s{line}: {}", i.t_s, i.message),
        Some(_) => format!("    ↳ {kind:<14} t = {:.2} s{line}: {}", i.t_s, i.message),
    }
}

/// The printed summary's last line: `ok`, `STOPPED` (the user stopped it), `FAULT` (a fault
/// stopped it), or what else failed it:
/// `NOT OK: 2 incidents, goals met 3 of 4`.
pub fn verdict_text(r: &RunReport) -> String {
    if r.ok() {
        return "ok".into();
    }
    match &r.fault {
        Some(f) if matches!(f.kind, FaultKind::StopRequested) => return "STOPPED".into(),
        Some(_) => return "FAULT".into(),
        None => {}
    }
    let mut why = Vec::new();
    match r.incidents.len() {
        0 => {}
        1 => why.push("1 incident".to_string()),
        n => why.push(format!("{n} incidents")),
    }
    if let Some(g) = r.goals.filter(|g| g.met < g.total) {
        why.push(format!("goals met {} of {}", g.met, g.total));
    }
    format!("NOT OK: {}", why.join(", "))
}

/// The trace CSV's header (cli.md).
pub const TRACE_HEADER: &str = "t_s,j1_cmd_deg,j1_deg,j1_u_V,j1_i_A,j2_cmd_deg,j2_deg,j2_u_V,j2_i_A,j3_cmd_deg,j3_deg,j3_u_V,j3_i_A,x_mm,y_mm,z_mm,magnet";

/// One trace row as CSV; the current columns stay empty where the backend measures none.
pub fn trace_line(r: &TraceRow) -> String {
    let mut s = format!("{:.4}", r.t);
    for k in 0..3 {
        s.push_str(&format!(",{:.4},{:.4},{:.4},", r.cmd_deg[k], r.meas_deg[k], r.volts[k]));
        if let Some(amps) = r.amps {
            s.push_str(&format!("{:.5}", amps[k]));
        }
    }
    s.push_str(&format!(",{:.3},{:.3},{:.3},{}", r.tcp_mm[0], r.tcp_mm[1], r.tcp_mm[2], u8::from(r.magnet)));
    s
}

/// The columns a mirrored run's trace adds after `magnet`: the twin's joints beside the real
/// arm, and the gap per joint (twin − measured).
pub const MIRROR_COLUMNS: &str = "j1_twin_deg,j2_twin_deg,j3_twin_deg,j1_gap_deg,j2_gap_deg,j3_gap_deg";

/// The trace CSV's header, with the mirror's columns when the run mirrors the twin.
pub fn trace_header(mirror: bool) -> String {
    if mirror {
        format!("{TRACE_HEADER},{MIRROR_COLUMNS}")
    } else {
        TRACE_HEADER.to_string()
    }
}

/// One trace row of a mirrored run: the row, then the twin's joints at that report and the gap
/// (twin − measured); the mirror's columns stay empty where the twin was not compared (`None`,
/// e.g. while the robot is brought HOME before the program).
pub fn trace_line_mirrored(r: &TraceRow, twin: Option<Joints>) -> String {
    let mut s = trace_line(r);
    match twin {
        Some(q) => {
            for k in 0..3 {
                s.push_str(&format!(",{:.4}", q[k]));
            }
            for k in 0..3 {
                s.push_str(&format!(",{:.4}", q[k] - r.meas_deg[k]));
            }
        }
        None => s.push_str(",,,,,,"),
    }
    s
}

/// The mirror's gap for the progress line and the summary: `twin gap j1 0.41° (rms 0.20°), …`.
pub fn mirror_text(g: &MirrorGap) -> String {
    let names = ["j1", "j2", "j3"];
    let parts: Vec<String> =
        (0..3).map(|k| format!("{} {:.2}° (rms {:.2}°)", names[k], g.max_deg[k], g.rms_deg[k])).collect();
    format!("twin gap {}", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row() -> TraceRow {
        TraceRow {
            t: 0.5,
            cmd_deg: Joints::new(1.0, 90.0, -90.0),
            meas_deg: Joints::new(1.0, 89.0, -91.0),
            ..TraceRow::default()
        }
    }

    #[test]
    fn a_mirrored_trace_has_the_twin_and_the_gap_after_the_usual_columns() {
        let header = trace_header(true);
        let line = trace_line_mirrored(&row(), Some(Joints::new(1.5, 90.0, -90.0)));
        assert_eq!(header.split(',').count(), line.split(',').count());
        assert!(header.starts_with(TRACE_HEADER) && line.starts_with(&trace_line(&row())));
        assert!(line.ends_with(",1.5000,90.0000,-90.0000,0.5000,1.0000,1.0000"), "{line}");
        let empty = trace_line_mirrored(&row(), None);
        assert_eq!(empty.split(',').count(), header.split(',').count());
        assert_eq!(trace_header(false), TRACE_HEADER);
    }

    #[test]
    fn the_verdict_says_what_failed_the_run() {
        use armc_runtime::report::{Goals, IncidentKind};
        let mut r = RunReport {
            backend: Backend::Sim(armc_runtime::report::SimRun { physics_steps: 1 }),
            duration_s: 1.0,
            motions: 1,
            max_tracking_error_deg: [0.0; 3],
            max_tcp_error_mm: None,
            final_joints_deg: Joints::new(0.0, 90.0, -90.0),
            fault: None,
            parts: Vec::new(),
            mirror: None,
            incidents: Vec::new(),
            goals: Some(Goals { met: 2, total: 2 }),
        };
        assert_eq!(verdict_text(&r), "ok");
        r.goals = Some(Goals { met: 1, total: 2 });
        assert_eq!(verdict_text(&r), "NOT OK: goals met 1 of 2");
        let i =
            Incident { kind: IncidentKind::NothingPicked, t_s: 1.5, line: Some(14), message: "m".into(), cause: None };
        assert_eq!(incident_text(&i), "  nothing picked     t = 1.50 s, line 14: m");
        r.incidents = vec![i.clone(), i];
        assert_eq!(verdict_text(&r), "NOT OK: 2 incidents, goals met 1 of 2");
        let j = summary_json(&r);
        assert_eq!(j["incidents"][0]["kind"], "nothing_picked");
        assert_eq!(j["incidents"][1]["line"], 14);
        assert_eq!(j["goals"], json!({"met": 1, "total": 2}));
    }

    #[test]
    fn the_summary_carries_the_mirrors_gap_when_mirrored() {
        let mut r = RunReport {
            backend: Backend::Serial(Default::default()),
            duration_s: 1.0,
            motions: 1,
            max_tracking_error_deg: [0.0; 3],
            max_tcp_error_mm: None,
            final_joints_deg: Joints::new(0.0, 90.0, -90.0),
            fault: None,
            parts: Vec::new(),
            mirror: None,
            incidents: Vec::new(),
            goals: None,
        };
        assert_eq!(summary_json(&r)["mirror"], Value::Null, "cli.md: null without --mirror");
        r.mirror = Some(MirrorGap { max_deg: [1.0, 2.0, 3.0], rms_deg: [0.5, 1.0, 1.5], samples: 40 });
        let m = &summary_json(&r)["mirror"];
        assert_eq!(m["max_gap_deg"], json!([1.0, 2.0, 3.0]));
        assert_eq!(m["rms_gap_deg"], json!([0.5, 1.0, 1.5]));
        assert_eq!(m["samples"], 40);
        assert_eq!(
            mirror_text(&r.mirror.unwrap()),
            "twin gap j1 1.00° (rms 0.50°), j2 2.00° (rms 1.00°), j3 3.00° (rms 1.50°)"
        );
    }
}
