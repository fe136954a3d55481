//! What `armc view` writes: one self-contained HTML page (the viewer's script, style and
//! three.js embedded) around the run's data as JSON — the arm's own collision pieces, the cell,
//! the plan sampled, what the twin did, the real arm of a recorded trace, the incidents.
//!
//! The data (`<script type="application/json" id="armc-data">`, every `<` written `\u003c`) is
//! the page's contract (`viewer/`, read by `main.js`). World frame z up, base at the origin; millimetres,
//! degrees, seconds; quaternions `[x, y, z, w]`. A series holds `n` samples at t = k · `dt_s`
//! from t = 0, flat (`joints_deg`: j1, j2, j3 of sample 0, then of sample 1, …), rounded to
//! 0.01 mm and 0.001°.
//!
//! - `format` (`"armc-view 1"`), `title` (the program's file name), `source` (its text),
//!   `exit_status` (as the command's), `duration_s` (the plan's or the run's, the longer).
//! - `lines`: `[{line, t}]`, each source line (1-based) with a motion (a segment of the plan
//!   other than PRINT's: a move, a WAIT, a MAGNET), at its first motion's start.
//! - `arm`: `d_mm` (d1, d2, d3), `tcp_local_mm` (the TCP in the tool's frame),
//!   `magnet_radius_mm`, `home_deg`, `robot`, and `pieces`: the twin's collision pieces
//!   (`cell::arm::ArmShapes`), each a box `{link (0 turntable, 1 upper arm, 2 forearm, 3 tool
//!   and magnet), link_name, name (the solid), half_mm, local: {p, q} (in its link's frame),
//!   motion: "rigid" | "level" | {"parallel": hinge}}`, posed as `ArmShapes::pose_of` does.
//! - `cell`: `floor_mm`; `solids` `[{name, kind: "table" | "fixture", half_mm, p, q}]`; `parts`
//!   `[{name, half_mm, p (where it starts), magnetic, mass_g}]`; `goals` `[{name, part, p,
//!   tolerance_mm}]`.
//! - `plan`: `dt_s`, `n`, `joints_deg` (3n), `tcp_mm` (3n), `speed_mm_s` (n, the TCP's),
//!   `magnet` (n of 0/1); `zones` `[{p (the fly-by target), r_mm, line}]`; `moves` `[{t, t_end,
//!   line, kind: "MOVJ" | "MOVL" | "MOVC" | "WAIT" | "MAGNET"}]`, every motion in time order.
//! - `twin`: `dt_s`, `n`, the measured `joints_deg`, `tcp_mm`, `magnet`, and `parts` `[{name,
//!   p (3n), q (4n)}]` in the cell's order — the twin's rows (a whole multiple of its controller
//!   period), up to where the run stopped (its settling time after the plan included).
//! - `real`: null, or from `--trace`: `dt_s`, `n`, `offset_s` (the trace's time of the program's
//!   start), `joints_deg`, `tcp_mm`, `gap_deg` (3n each; gap = twin − real: the mirror's where the
//!   trace has its columns, else this run's twin).
//! - `incidents`: `[{t, kind, line, message, p}]` in time order: the report's incidents and a
//!   fault other than a collision (`following_error`, …), `p` the twin's TCP then.
//!
//! The sampling interval is 25–30 Hz, coarser for a long run ([`sample_dt`]).

mod arm;
mod page;
pub mod real;
mod samples;

pub use page::{escape_json_for_script, page};
pub use samples::{sample_dt, Twin};

use armc_cell::arm::ArmShapes;
use armc_cell::scene::Scene;
use armc_planner::plan::Plan;
use armc_runtime::report::{FaultKind, RunReport};
use serde_json::{json, Value};

/// The version of the data's layout, the page checks it.
pub const FORMAT: &str = "armc-view 1";

/// Everything a page shows.
pub struct Inputs<'a> {
    /// The program's file name, shown as the page's title.
    pub title: &'a str,
    pub source: &'a str,
    pub exit_status: u8,
    pub plan: &'a Plan,
    pub scene: &'a Scene,
    pub arm: &'a ArmShapes,
    pub report: &'a RunReport,
    pub twin: &'a Twin,
    /// The real arm, from a recorded trace.
    pub real: Option<&'a real::Real>,
    /// The sampling interval of the plan's series (s).
    pub dt: f64,
}

/// Rounds to `digits` decimals (the page needs no more: 0.01 mm, 0.001°).
pub(crate) fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    let r = (x * f).round() / f;
    if r == 0.0 {
        0.0 // no "-0"
    } else {
        r
    }
}

pub(crate) fn rounded<const N: usize>(v: [f64; N], digits: i32) -> [f64; N] {
    v.map(|x| round(x, digits))
}

/// The page's data.
pub fn data(i: &Inputs) -> Result<Value, String> {
    let mut lines: Vec<(usize, f64)> = Vec::new();
    for s in i.plan.segments.iter().filter(|s| s.kind.is_shown()) {
        if !lines.iter().any(|(l, _)| *l == s.line) {
            lines.push((s.line, s.t_start));
        }
    }
    lines.sort_by_key(|(l, _)| *l);
    Ok(json!({
        "format": FORMAT,
        "title": i.title,
        "source": i.source,
        "exit_status": i.exit_status,
        "duration_s": round(i.plan.duration.max(i.report.duration_s), 3),
        "lines": lines.iter().map(|(l, t)| json!({"line": l, "t": round(*t, 4)})).collect::<Vec<_>>(),
        "arm": arm::arm_json(i.arm, &i.plan.robot)?,
        "cell": cell_json(i.scene),
        "plan": samples::plan_json(i.plan, i.dt),
        "twin": i.twin.json(),
        "real": i.real.map_or(Value::Null, |r| r.json()),
        "incidents": incidents_json(i.report, i.twin),
    }))
}

fn cell_json(scene: &Scene) -> Value {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let solids: Vec<Value> = scene
        .table_fixture()
        .map(|t| (t, "table"))
        .into_iter()
        .chain(scene.fixtures.iter().map(|f| (f.clone(), "fixture")))
        .map(|(f, kind)| {
            json!({"name": f.name, "kind": kind, "half_mm": rounded(f.size_mm.map(|s| s / 2.0), 2),
                   "p": rounded(f.center_mm, 2), "q": identity})
        })
        .collect();
    let parts: Vec<Value> = scene
        .parts
        .iter()
        .map(|p| {
            json!({"name": p.name, "half_mm": rounded(p.size_mm.map(|s| s / 2.0), 2),
                   "p": rounded(p.center_mm, 2), "magnetic": p.magnetic, "mass_g": p.mass_g})
        })
        .collect();
    let goals: Vec<Value> = scene
        .goals
        .iter()
        .map(|g| json!({"name": g.part, "part": g.part, "p": rounded(g.center_mm, 2), "tolerance_mm": g.tolerance_mm}))
        .collect();
    json!({"floor_mm": scene.floor_mm(), "solids": solids, "parts": parts, "goals": goals})
}

/// The report's incidents, and its fault unless it is a collision (a collision is both), each
/// at the twin's TCP at its time.
fn incidents_json(r: &RunReport, twin: &Twin) -> Vec<Value> {
    let mut v: Vec<(f64, Value)> = r
        .incidents
        .iter()
        .map(|i| {
            let p = rounded(twin.tcp_at(i.t_s), 2);
            (
                i.t_s,
                json!({"t": round(i.t_s, 4), "kind": i.kind.as_str(), "line": i.line, "message": i.message, "p": p}),
            )
        })
        .collect();
    if let Some(f) = r.fault.as_ref().filter(|f| f.kind != FaultKind::Collision) {
        let p = rounded(twin.tcp_at(f.at_s), 2);
        v.push((
            f.at_s,
            json!({"t": round(f.at_s, 4), "kind": f.kind.as_str(), "line": null, "message": f.message, "p": p}),
        ));
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.into_iter().map(|(_, j)| j).collect()
}
