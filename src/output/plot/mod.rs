//! Plots a student reads at a glance: a plan (`plan --plot`), a run on the twin (`run --sim
//! --plot`) and an experiment (`experiment … --plot`), as SVG or PNG by the file's name.
//!
//! A plan's or a run's page: the TCP path from above (x–y) and from the side (r–z) at equal
//! scale, with the cell, the zones' spheres, the magnet and where moves start ([`path`]); under
//! them the curves against time, decimated per pixel column so that a long plan keeps its
//! peaks, with the program's lines marked where there is room ([`time`]). `--from`/`--to`
//! window both ([`Window`]). Each part is a nested `<svg>` with an id (`top-view`, `side-view`,
//! `time-series`), and the path views' elements carry classes, so tests read what was drawn.

mod experiment;
mod file;
mod path;
mod svg;
mod time;

#[cfg(feature = "png")]
pub use file::rasterise;
pub use file::{format_of, Format, SUPPORTED};

use armc_cell::scene::Scene;
use armc_planner::plan::Plan;
use armc_runtime::experiment::Response;
use armc_runtime::report::TraceRow;
use path::{PathData, Strokes, View};
use plotters::style::RGBColor;
use std::path::Path;
use time::{Curve, Decimator, Marker, COLUMNS, JOINT_COLORS};

/// The stretch of time a plot shows: `--from` and `--to` (s), each optional.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Window {
    pub from: Option<f64>,
    pub to: Option<f64>,
}

impl Window {
    /// Refuses a window that cannot be right whatever the plan: negative or not finite, or
    /// `--from` not before `--to`. Checked before anything is planned or run.
    pub fn check(&self) -> Result<(), String> {
        for (flag, v) in [("--from", self.from), ("--to", self.to)] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!("{flag} must be a time of zero or more, not {v} s"));
                }
            }
        }
        if let (Some(a), Some(b)) = (self.from, self.to) {
            if a >= b {
                return Err(format!("--from {a} s must come before --to {b} s"));
            }
        }
        Ok(())
    }

    /// The window over a plot that ends at `end` (s): `--to` past the end is cut at the end;
    /// `--from` at or past the end is refused (nothing would be drawn).
    pub fn over(&self, end: f64) -> Result<(f64, f64), String> {
        self.check()?;
        let end = if end.is_finite() { end.max(0.0) } else { 0.0 };
        let from = self.from.unwrap_or(0.0);
        if self.from.is_some() && from >= end {
            return Err(format!("--from {from} s is at or past the end of the plan ({end:.3} s)"));
        }
        let to = self.to.map_or(end, |t| t.min(end));
        Ok((from, if to > from { to } else { from + 1e-3 }))
    }

    fn is_set(&self) -> bool {
        self.from.is_some() || self.to.is_some()
    }
}

/// The page's width, the path views' height and the legend's strip under them (px).
const WIDTH: f64 = 1200.0;
const VIEW_H: f64 = 500.0;
const LEGEND_H: f64 = 44.0;

/// What a plan and a run share on their page: the path views and where moves start.
fn path_data<'a>(plan: &Plan, scene: Option<&'a Scene>, (t0, t1): (f64, f64)) -> PathData<'a> {
    let inside = |t: f64| t >= t0 - 1e-9 && t <= t1 + 1e-9;
    let starts = plan
        .segments
        .iter()
        .filter(|s| s.is_move() && inside(s.t_start))
        .map(|s| (s.line, plan.robot.fk(s.q_start)))
        .collect();
    let zones = plan
        .segments
        .iter()
        .filter(|s| s.is_move() && inside(s.t_end))
        .filter_map(|s| Some((plan.robot.fk(s.q_end), s.zone_mm.filter(|z| z.is_finite() && *z > 0.0)?)))
        .collect();
    PathData { planned: Strokes::default(), run: None, starts, zones, scene, window: None }
}

/// The program's lines where their motions start (a PRINT moves nothing).
fn markers(plan: &Plan) -> Vec<Marker> {
    let mut out = Vec::new();
    let mut last = 0;
    for s in plan.segments.iter().filter(|s| s.kind.is_shown()) {
        if s.line != last {
            last = s.line;
            out.push(Marker { t: s.t_start, line: s.line });
        }
    }
    out
}

/// The plan's samples over the window: fine enough for the path and the peaks (1 ms, or
/// 100,000 over a long window), never held all at once.
fn sample_times((t0, t1): (f64, f64)) -> impl Iterator<Item = f64> {
    let n = (((t1 - t0) / 1e-3).ceil() as usize).clamp(1, 100_000);
    let dt = (t1 - t0) / n as f64;
    (0..=n).map(move |k| if k == n { t1 } else { t0 + k as f64 * dt })
}

/// The page around its parts: path views, legend, then the curves (an SVG of plotters', placed
/// as a nested `<svg>` with the id `time-series`).
fn page(d: &mut PathData, window: (Window, (f64, f64), f64), curves_svg: &str, curves_h: f64) -> String {
    let (win, (t0, t1), end) = window;
    if win.is_set() {
        d.window = Some(format!("{t0:.2} s to {t1:.2} s of {end:.2} s"));
    }
    let height = VIEW_H + LEGEND_H + curves_h;
    let mut o = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="{w}" height="{h}" fill="#ffffff"/>"##,
        w = WIDTH,
        h = height
    );
    o += &path::view(View::Top, d, (0.0, 0.0, WIDTH / 2.0, VIEW_H));
    o += &path::view(View::Side, d, (WIDTH / 2.0, 0.0, WIDTH / 2.0, VIEW_H));
    o += &path::legend(d, (0.0, VIEW_H + 16.0, WIDTH));
    let start = curves_svg.find("<svg ").map(|i| i + 5).unwrap_or(0);
    o += &format!(r#"<svg id="time-series" x="0" y="{}" "#, VIEW_H + LEGEND_H);
    o += &curves_svg[start..];
    o + "</svg>\n"
}

/// A plan's page as an SVG document: its path from above and from the side (with the scene's
/// cell, if any), then joint angles, joint speeds and TCP speed against time.
pub fn plan_svg(plan: &Plan, scene: Option<&Scene>, window: Window) -> Result<String, String> {
    let w = window.over(plan.duration)?;
    let mut d = path_data(plan, scene, w);
    let mut joints: Vec<Decimator> = (0..3).map(|_| Decimator::new(w, COLUMNS)).collect();
    let mut speeds: Vec<Decimator> = (0..3).map(|_| Decimator::new(w, COLUMNS)).collect();
    let mut tcp = Decimator::new(w, COLUMNS);
    let mut last: Option<(f64, [f64; 3])> = None;
    for t in sample_times(w) {
        let s = plan.sample(t);
        for k in 0..3 {
            joints[k].push(s.t, s.joints[k]);
            speeds[k].push(s.t, s.joint_speeds[k]);
        }
        if let Some((t_was, p)) = last {
            if s.t > t_was {
                tcp.push(s.t, armc_robot::geometry::dist(s.tcp, p) / (s.t - t_was));
            }
        }
        last = Some((s.t, s.tcp));
        d.planned.push(s.tcp, s.magnet);
    }
    let names = ["j1", "j2", "j3"];
    let marks = markers(plan);
    let curves = time::stack((WIDTH as u32, 900), 3, |areas| {
        let angle = joints.into_iter().enumerate().map(|(k, c)| Curve::new(names[k], JOINT_COLORS[k], 2, c.finish()));
        time::panel(&areas[0], "Joint angles", "degrees", w, angle.collect(), &marks, None)?;
        let speed = speeds
            .into_iter()
            .enumerate()
            .map(|(k, c)| Curve::new(format!("{} speed", names[k]), JOINT_COLORS[k], 2, c.finish()));
        time::panel(&areas[1], "Joint speeds", "degrees / s", w, speed.collect(), &marks, None)?;
        let tcp = vec![Curve::new("TCP", RGBColor(148, 103, 189), 2, tcp.finish())];
        time::panel(&areas[2], "TCP speed", "mm / s", w, tcp, &marks, None)
    })?;
    Ok(page(&mut d, (window, w, plan.duration), &curves, 900.0))
}

/// A run's page as an SVG document: the planned path faint under the twin's TCP, then each
/// joint commanded against measured and the motor voltages, with the program's lines marked.
pub fn run_svg(plan: &Plan, rows: &[TraceRow], scene: Option<&Scene>, window: Window) -> Result<String, String> {
    let end = rows.last().map_or(plan.duration, |r| r.t.max(plan.duration));
    let w = window.over(end)?;
    let mut d = path_data(plan, scene, w);
    for t in sample_times((w.0.min(plan.duration), w.1.min(plan.duration))) {
        let s = plan.sample(t);
        d.planned.push(s.tcp, s.magnet);
    }
    let shown: Vec<&TraceRow> = rows.iter().filter(|r| r.t >= w.0 && r.t <= w.1).collect();
    let mut run = Strokes::default();
    for r in &shown {
        run.push(r.tcp_mm, r.magnet);
    }
    d.run = Some(run);
    let marks = markers(plan);
    let series = |f: &dyn Fn(&TraceRow) -> f64| {
        let mut dec = Decimator::new(w, COLUMNS);
        for r in &shown {
            dec.push(r.t, f(r));
        }
        dec.finish()
    };
    let supply = plan.robot.motor.supply_v;
    let curves = time::stack((WIDTH as u32, 1100), 4, |areas| {
        for k in 0..3 {
            let name = ["j1", "j2", "j3"][k];
            let curves = vec![
                Curve::new("commanded", RGBColor(150, 150, 150), 3, series(&|r| r.cmd_deg[k])),
                Curve::new("measured", JOINT_COLORS[k], 1, series(&|r| r.meas_deg[k])),
            ];
            time::panel(&areas[k], &format!("{name}: commanded and measured"), "degrees", w, curves, &marks, None)?;
        }
        let volts = (0..3).map(|k| Curve::new(format!("motor {}", k + 1), JOINT_COLORS[k], 1, series(&|r| r.volts[k])));
        let range = Some(-(supply * 1.1)..(supply * 1.1));
        time::panel(&areas[3], "Motor voltages", "volts", w, volts.collect(), &marks, range)
    })?;
    Ok(page(&mut d, (window, w, end), &curves, 1100.0))
}

/// Draws a plan's page into `path` (SVG or PNG by its name).
pub fn write_plan(plan: &Plan, scene: Option<&Scene>, window: Window, path: &Path) -> Result<(), String> {
    file::write(&plan_svg(plan, scene, window)?, path)
}

/// Draws a run's page into `path` (SVG or PNG by its name).
pub fn write_run(
    plan: &Plan,
    rows: &[TraceRow],
    scene: Option<&Scene>,
    window: Window,
    path: &Path,
) -> Result<(), String> {
    file::write(&run_svg(plan, rows, scene, window)?, path)
}

/// Draws an experiment's curves into `path` (SVG or PNG by its name).
pub fn write_experiment(r: &Response, path: &Path) -> Result<(), String> {
    file::write(&experiment::experiment_svg(r)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_are_checked_and_cut_at_the_end() {
        let w = |from, to| Window { from, to };
        assert_eq!(w(None, None).over(10.0), Ok((0.0, 10.0)));
        assert_eq!(w(Some(2.0), Some(20.0)).over(10.0), Ok((2.0, 10.0)));
        assert!(w(Some(3.0), Some(3.0)).check().is_err());
        assert!(w(Some(-1.0), None).check().is_err());
        assert!(w(None, Some(f64::NAN)).check().is_err());
        assert!(w(Some(10.0), None).over(10.0).unwrap_err().contains("past the end"));
        assert_eq!(w(None, None).over(0.0), Ok((0.0, 1e-3)));
    }
}
