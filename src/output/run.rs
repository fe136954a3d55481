//! What `armc run` writes: the summary JSON and the trace CSV (cli.md), for either backend.

use armc_runtime::report::{Backend, RunReport, TraceRow};
use serde_json::{json, Value};

/// The summary JSON of cli.md. The serial backend adds `brought_home`.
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
        Backend::Serial(s) => v["brought_home"] = json!(s.brought_home),
        Backend::Sim(_) => {}
    }
    v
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
