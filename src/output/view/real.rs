//! The real arm of a recorded run: a trace CSV of `armc run --port --trace` (with or without
//! the mirror's columns; a `run --sim` trace reads as well), read into measured joints and TCP
//! on the plan's clock.
//!
//! The trace's clock starts when the host starts (a move to HOME may come first); the plan's at
//! the program's start. The two are aligned where the commanded joints first leave the plan's
//! starting joints after standing on them: the plan's first movement ([`offset`]).

use super::{round, rounded};
use armc_planner::plan::Plan;
use serde_json::{json, Value};

/// One report of the real arm, on the trace's clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub t: f64,
    pub cmd: [f64; 3],
    pub meas: [f64; 3],
    pub tcp: [f64; 3],
    /// The mirror's gap twin − measured, where the trace has it.
    pub gap: Option<[f64; 3]>,
}

/// Why a trace could not be read: the 1-based line and what is wrong there.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceError {
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// The columns read, by name.
const NEEDED: [&str; 10] =
    ["t_s", "j1_cmd_deg", "j2_cmd_deg", "j3_cmd_deg", "j1_deg", "j2_deg", "j3_deg", "x_mm", "y_mm", "z_mm"];
const GAP: [&str; 3] = ["j1_gap_deg", "j2_gap_deg", "j3_gap_deg"];

/// Reads a trace CSV: its rows in time order.
pub fn parse(text: &str) -> Result<Vec<Row>, TraceError> {
    let err = |line: usize, message: String| TraceError { line, message };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let Some((_, header)) = lines.next() else {
        return Err(err(1, "the file is empty: a trace starts with its header (t_s,j1_cmd_deg,…)".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| names.iter().position(|n| *n == name);
    let mut idx = [0usize; 10];
    for (k, name) in NEEDED.iter().enumerate() {
        idx[k] = col(name).ok_or_else(|| {
            err(
                1,
                format!("no column `{name}`: not a trace of `armc run --trace` (its header starts t_s,j1_cmd_deg,…)"),
            )
        })?;
    }
    let gap_idx: Option<Vec<usize>> = GAP.iter().map(|n| col(n)).collect();
    let mut rows: Vec<Row> = Vec::new();
    for (no, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() {
            return Err(err(no, format!("{} fields, the header has {}", cells.len(), names.len())));
        }
        let num = |i: usize, name: &str| -> Result<f64, TraceError> {
            let c = cells[i].trim();
            match c.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(no, format!("`{name}` is `{c}`, not a finite number"))),
            }
        };
        let mut v = [0.0; 10];
        for k in 0..10 {
            v[k] = num(idx[k], NEEDED[k])?;
        }
        let gap = match &gap_idx {
            // The mirror's columns stay empty where it compared nothing.
            Some(g) if g.iter().all(|&i| !cells[i].trim().is_empty()) => {
                Some([num(g[0], GAP[0])?, num(g[1], GAP[1])?, num(g[2], GAP[2])?])
            }
            _ => None,
        };
        if let Some(last) = rows.last() {
            if v[0] < last.t {
                return Err(err(no, format!("t_s = {} comes before the row above's {}", v[0], last.t)));
            }
        }
        rows.push(Row { t: v[0], cmd: [v[1], v[2], v[3]], meas: [v[4], v[5], v[6]], tcp: [v[7], v[8], v[9]], gap });
    }
    if rows.is_empty() {
        return Err(err(1, "the trace has a header and no rows".into()));
    }
    Ok(rows)
}

/// How far (°) commanded joints may be from the plan's and still count as on them.
const ON_DEG: f64 = 0.05;

/// How far joints are from `start`: the largest of the three (°).
fn away(a: [f64; 3], start: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - start[k]).abs()).fold(0.0, f64::max)
}

fn near(a: [f64; 3], start: [f64; 3]) -> bool {
    away(a, start) <= ON_DEG
}

/// The trace's time of the plan's t = 0. The commanded joints first stand on the plan's start
/// (after a move to HOME, if one came first), then leave it: the row where they have left is
/// matched to the plan time where the plan is as far from its start (to 1 ms), on its way out.
/// A plan that never moves, or a trace that never leaves: where the commands first reach the
/// start; a trace that never stands on it: its first row.
pub fn offset(plan: &Plan, rows: &[Row]) -> f64 {
    let start = plan.sample(0.0).joints;
    let start = [start[0], start[1], start[2]];
    let Some(on) = rows.iter().position(|r| near(r.cmd, start)) else {
        return rows[0].t;
    };
    let Some(left) = rows[on..].iter().find(|r| !near(r.cmd, start)) else {
        return rows[on].t;
    };
    let far = away(left.cmd, start);
    let step = 0.001;
    let n = (plan.duration / step).ceil() as usize;
    let as_far = (0..=n).map(|k| k as f64 * step).find(|t| {
        let q = plan.sample(*t).joints;
        away([q[0], q[1], q[2]], start) >= far - 1e-9
    });
    match as_far {
        Some(t) => left.t - t,
        None => rows[on].t,
    }
}

/// The real arm on the plan's clock, sampled every `dt` from t = 0 to the trace's last row (as the
/// trace's first row before it begins: a trace recorded from the program's start has none such).
pub struct Real {
    pub dt: f64,
    /// The trace's time of the plan's t = 0.
    pub offset: f64,
    joints: Vec<f64>,
    tcp: Vec<f64>,
    gap: Vec<f64>,
}

impl Real {
    /// `twin_joints`: the twin's joints at a plan time, for the gap where the trace has no
    /// mirror's columns.
    pub fn new(plan: &Plan, rows: &[Row], dt: f64, twin_joints: &dyn Fn(f64) -> Option<[f64; 3]>) -> Real {
        let offset = offset(plan, rows);
        let (mut joints, mut tcp, mut gap) = (Vec::new(), Vec::new(), Vec::new());
        let last_t = rows[rows.len() - 1].t - offset;
        let mut k = 0;
        let mut i = 0;
        while k as f64 * dt <= last_t + 1e-9 {
            let t = k as f64 * dt;
            let tt = t + offset;
            while i + 1 < rows.len() && rows[i + 1].t <= tt {
                i += 1;
            }
            let (a, b) = (rows[i], rows[(i + 1).min(rows.len() - 1)]);
            let f = if b.t > a.t { ((tt - a.t) / (b.t - a.t)).clamp(0.0, 1.0) } else { 0.0 };
            let lerp = |x: [f64; 3], y: [f64; 3]| [0, 1, 2].map(|k| x[k] + (y[k] - x[k]) * f);
            let q = lerp(a.meas, b.meas);
            joints.extend(rounded(q, 3));
            tcp.extend(rounded(lerp(a.tcp, b.tcp), 2));
            let g = match (a.gap, b.gap) {
                (Some(x), Some(y)) => Some(lerp(x, y)),
                _ => twin_joints(t).map(|w| [0, 1, 2].map(|k| w[k] - q[k])),
            };
            gap.extend(rounded(g.unwrap_or([0.0; 3]), 3));
            k += 1;
        }
        Real { dt, offset, joints, tcp, gap }
    }

    pub fn len(&self) -> usize {
        self.joints.len() / 3
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    pub fn json(&self) -> Value {
        json!({"dt_s": self.dt, "n": self.len(), "offset_s": round(self.offset, 4),
               "joints_deg": self.joints, "tcp_mm": self.tcp, "gap_deg": self.gap})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "t_s,j1_cmd_deg,j1_deg,j1_u_V,j1_i_A,j2_cmd_deg,j2_deg,j2_u_V,j2_i_A,j3_cmd_deg,j3_deg,j3_u_V,j3_i_A,x_mm,y_mm,z_mm,magnet";

    #[test]
    fn a_trace_reads_and_bad_lines_are_named() {
        let good =
            format!("{HEADER}\n0.1,0,0,0,,90,90,0,,-90,-90,0,,1,2,3,0\n0.2,1,1,0,,90,90,0,,-90,-90,0,,1,2,3,1\n");
        let rows = parse(&good).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].cmd, [1.0, 90.0, -90.0]);
        assert_eq!(rows[0].gap, None);
        let bad = format!("{HEADER}\n0.1,0,0,0,,90,90,0,,-90,-90,0,,1,2,3,0\n0.2,x,1,0,,90,90,0,,-90,-90,0,,1,2,3,1\n");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("j1_cmd_deg"), "{e}");
        assert_eq!(parse("").unwrap_err().line, 1);
        assert!(parse("a,b\n1,2\n").unwrap_err().message.contains("t_s"));
        assert_eq!(parse(&format!("{HEADER}\n1,2\n")).unwrap_err().line, 2);
        let back =
            format!("{HEADER}\n0.2,0,0,0,,90,90,0,,-90,-90,0,,1,2,3,0\n0.1,1,1,0,,90,90,0,,-90,-90,0,,1,2,3,1\n");
        assert_eq!(parse(&back).unwrap_err().line, 3);
        assert_eq!(parse(&format!("{HEADER}\n")).unwrap_err().line, 1);
        let nan = format!("{HEADER}\nNaN,0,0,0,,90,90,0,,-90,-90,0,,1,2,3,0\n");
        assert_eq!(parse(&nan).unwrap_err().line, 2);
    }

    #[test]
    fn the_mirrors_gap_is_read_where_it_was_compared() {
        let mirror = "j1_twin_deg,j2_twin_deg,j3_twin_deg,j1_gap_deg,j2_gap_deg,j3_gap_deg";
        let text = format!(
            "{HEADER},{mirror}\n0.1,0,0,0,,90,90,0,,-90,-90,0,,1,2,3,0,,,,,,\n0.2,1,1,0,,90,90,0,,-90,-90,0,,1,2,3,1,1.5,90,-90,0.5,0,0.25\n"
        );
        let rows = parse(&text).unwrap();
        assert_eq!(rows[0].gap, None, "not compared while brought HOME");
        assert_eq!(rows[1].gap, Some([0.5, 0.0, 0.25]));
        let bad = text.replace("0.5,0,0.25", "0.5,x,0.25");
        let e = parse(&bad).unwrap_err();
        assert!(e.line == 3 && e.message.contains("j2_gap_deg"), "{e}");
    }
}
