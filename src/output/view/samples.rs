//! The plan and the twin's run as series the page plays: sampled every `dt_s` from t = 0,
//! rounded to what the page shows (0.01 mm, 0.001°).

use super::{round, rounded};
use armc_planner::plan::Plan;
use armc_robot::Joints;
use armc_runtime::report::TraceRow;
use armc_runtime::twin::sim::PartPose;
use serde_json::{json, Value};

/// The page's sampling interval when a run is short: 25 Hz.
pub const BASE_DT_S: f64 = 0.04;

/// The most numbers the page's series hold in all: a longer run is sampled more coarsely, so
/// that its page stays a few megabytes and loads.
pub const MAX_NUMBERS: f64 = 2.5e6;

/// The sampling interval for a run of `duration` s with `parts` parts, a whole multiple of the
/// twin's row period `row_dt` (so that the twin's samples are its rows): 25 Hz, coarser for long
/// runs.
pub fn sample_dt(duration: f64, parts: usize, row_dt: f64) -> f64 {
    // Per sample: plan 8 numbers, twin 7 and 7 per part, a real arm 9.
    let per_sample = 24.0 + 7.0 * parts as f64;
    let dt = BASE_DT_S.max(duration * per_sample / MAX_NUMBERS);
    let k = (dt / row_dt).round().max(1.0);
    k * row_dt
}

fn push3(v: &mut Vec<f64>, x: [f64; 3], digits: i32) {
    v.extend(rounded(x, digits));
}

fn joints(q: Joints) -> [f64; 3] {
    [q[0], q[1], q[2]]
}

/// The TCP speed of the plan at `t` (mm/s): the TCP's displacement over a short interval.
pub fn tcp_speed(plan: &Plan, t: f64) -> f64 {
    let h = 1e-4;
    let (a, b) = ((t - h).max(0.0), (t + h).min(plan.duration));
    if b <= a {
        return 0.0;
    }
    armc_robot::geometry::dist(plan.sample(a).tcp, plan.sample(b).tcp) / (b - a)
}

/// The plan's series, its zones and its moves.
pub fn plan_json(plan: &Plan, dt: f64) -> Value {
    let n = (plan.duration / dt).floor() as usize + 1;
    let (mut q, mut tcp, mut speed, mut magnet) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let t = k as f64 * dt;
        let s = plan.sample(t);
        push3(&mut q, joints(s.joints), 3);
        push3(&mut tcp, s.tcp, 2);
        speed.push(round(tcp_speed(plan, t), 2));
        magnet.push(u8::from(s.magnet));
    }
    let zones: Vec<Value> = plan
        .segments
        .iter()
        .filter(|s| s.is_move())
        .filter_map(|s| {
            let r = s.zone_mm.filter(|z| *z > 0.0)?;
            Some(json!({"p": rounded(plan.robot.fk(s.q_end), 2), "r_mm": round(r, 2), "line": s.line}))
        })
        .collect();
    // The program's motions, as the run counts them: every segment but PRINT's (a WAIT and a
    // MAGNET execute for their time too, and the page shows their line meanwhile).
    let moves: Vec<Value> = plan
        .segments
        .iter()
        .filter(|s| s.kind.is_shown())
        .map(|s| {
            json!({"t": round(s.t_start, 4), "t_end": round(s.t_end, 4), "line": s.line,
                   "kind": s.kind.name().to_uppercase()})
        })
        .collect();
    json!({"dt_s": dt, "n": n, "joints_deg": q, "tcp_mm": tcp, "speed_mm_s": speed, "magnet": magnet,
           "zones": zones, "moves": moves})
}

/// The twin's run as it comes, kept every `dt`: its rows (measured joints, TCP, magnet) and the
/// parts' poses at them; and every row's TCP, to place the incidents.
pub struct Twin {
    dt: f64,
    next: usize,
    kept_last: bool,
    joints: Vec<f64>,
    tcp: Vec<f64>,
    magnet: Vec<u8>,
    parts: Vec<(String, Vec<f64>, Vec<f64>)>,
    /// Every row's time and TCP (mm).
    path: Vec<(f64, [f32; 3])>,
}

impl Twin {
    pub fn new(dt: f64, parts: impl IntoIterator<Item = String>) -> Twin {
        Twin {
            dt,
            next: 0,
            kept_last: false,
            joints: Vec::new(),
            tcp: Vec::new(),
            magnet: Vec::new(),
            parts: parts.into_iter().map(|n| (n, Vec::new(), Vec::new())).collect(),
            path: Vec::new(),
        }
    }

    /// A trace row: kept if it is the first at or after the next sampling time.
    pub fn row(&mut self, r: &TraceRow) {
        self.path.push((r.t, r.tcp_mm.map(|x| x as f32)));
        // Rows come on the controller's period; `dt` is a whole multiple of it.
        self.kept_last = r.t >= self.next as f64 * self.dt - 1e-6;
        if self.kept_last {
            push3(&mut self.joints, joints(r.meas_deg), 3);
            push3(&mut self.tcp, r.tcp_mm, 2);
            self.magnet.push(u8::from(r.magnet));
            self.next += 1;
        }
    }

    /// The parts' poses after the row: kept with it.
    pub fn parts(&mut self, poses: &[PartPose]) {
        if !self.kept_last {
            return;
        }
        self.kept_last = false;
        for ((_, p, q), pose) in self.parts.iter_mut().zip(poses) {
            p.extend(rounded(pose.center_mm, 2));
            q.extend(rounded(pose.rotation, 5));
        }
    }

    /// Samples kept.
    pub fn len(&self) -> usize {
        self.magnet.len()
    }

    pub fn is_empty(&self) -> bool {
        self.magnet.is_empty()
    }

    /// The twin's TCP at the last row at or before `t` (the first row's before it).
    pub fn tcp_at(&self, t: f64) -> [f64; 3] {
        let i = self.path.partition_point(|(rt, _)| *rt <= t + 1e-9).saturating_sub(1);
        self.path.get(i).map_or([0.0; 3], |(_, p)| p.map(f64::from))
    }

    /// The twin's measured joints at `t`, linearly between samples (clamped to the run).
    pub fn joints_at(&self, t: f64) -> Option<[f64; 3]> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        let x = (t / self.dt).clamp(0.0, (n - 1) as f64);
        let (i, f) = (x.floor() as usize, x.fract());
        let j = (i + 1).min(n - 1);
        Some([0, 1, 2].map(|k| self.joints[3 * i + k] * (1.0 - f) + self.joints[3 * j + k] * f))
    }

    pub fn json(&self) -> Value {
        let parts: Vec<Value> = self.parts.iter().map(|(name, p, q)| json!({"name": name, "p": p, "q": q})).collect();
        json!({"dt_s": self.dt, "n": self.len(), "joints_deg": self.joints, "tcp_mm": self.tcp,
               "magnet": self.magnet, "parts": parts})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_is_25_to_30_hz_and_coarser_only_for_long_runs() {
        let row = 1.0 / 30.0;
        assert_eq!(sample_dt(30.0, 4, row), row);
        assert_eq!(sample_dt(600.0, 4, row), row, "a 10-minute run keeps every row");
        assert_eq!(sample_dt(10.0, 0, 0.01), 0.04);
        let long = sample_dt(4.0 * 3600.0, 20, row);
        assert!(long > 0.5, "{long}");
        assert!(((long / row) - (long / row).round()).abs() < 1e-9, "a whole multiple of the row period");
        // The series stay within their budget.
        assert!(4.0 * 3600.0 / long * (24.0 + 7.0 * 20.0) <= MAX_NUMBERS * 1.05);
    }
}
