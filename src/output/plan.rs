//! What `armc plan` writes: CSV samples and JSON segments (its SVG is in [`super::plot`]).

use armc_planner::plan::Plan;
use std::io::{self, Write};

/// The plan sampled every `dt`: `t_s,j1_deg,j2_deg,j3_deg,x_mm,y_mm,z_mm,magnet`, streamed.
pub fn write_csv(plan: &Plan, dt: f64, out: &mut dyn Write) -> io::Result<()> {
    writeln!(out, "t_s,j1_deg,j2_deg,j3_deg,x_mm,y_mm,z_mm,magnet")?;
    for s in plan.samples(dt) {
        writeln!(
            out,
            "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{}",
            s.t,
            s.joints[0],
            s.joints[1],
            s.joints[2],
            s.tcp[0],
            s.tcp[1],
            s.tcp[2],
            u8::from(s.magnet)
        )?;
    }
    Ok(())
}

/// The segments as JSON (cli.md): one per executed motion, WAIT or MAGNET statement.
pub fn to_json(plan: &Plan) -> serde_json::Value {
    let segments: Vec<serde_json::Value> = plan
        .segments
        .iter()
        .filter(|s| s.kind.is_shown())
        .map(|s| {
            serde_json::json!({
                "kind": s.kind.name(),
                "line": s.line,
                "t_start_s": s.t_start,
                "t_end_s": s.t_end,
                "v_mm_s": s.v_mm_s,
                "zone_mm": s.zone_mm,
                "end_joints_deg": s.q_end,
                "magnet": s.magnet,
            })
        })
        .collect();
    serde_json::json!({ "robot": plan.robot.name, "duration_s": plan.duration, "segments": segments })
}
