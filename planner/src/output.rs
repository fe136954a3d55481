//! What `armc plan` writes: CSV samples, JSON segments and an SVG plot.

use crate::plan::{Plan, SegmentKind};
use plotters::prelude::*;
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
        .filter(|s| s.kind != SegmentKind::Print)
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

/// A named, coloured curve of (time, value) points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

/// Joint angles, joint speeds and TCP speed against time, with the program's lines marked.
pub fn write_svg(plan: &Plan, path: &std::path::Path) -> Result<(), String> {
    let n = 1500usize;
    let dt = (plan.duration / n as f64).max(1e-3);
    let samples: Vec<_> = plan.samples(dt).collect();
    let tcp_speed: Vec<(f64, f64)> = samples
        .windows(2)
        .map(|w| (w[1].t, armc_robot::geometry::dist(w[1].tcp, w[0].tcp) / (w[1].t - w[0].t).max(1e-12)))
        .collect();
    let t_end = plan.duration.max(1e-3);
    let root = SVGBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((3, 1));
    let colors = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];
    let names = ["j1", "j2", "j3"];
    let range = |vals: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let pad = ((hi - lo) * 0.08).max(1.0);
        (lo - pad)..(hi + pad)
    };
    let draw = |area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
                title: &str,
                unit: &str,
                series: Vec<Series>|
     -> Result<(), String> {
        let yr = range(&mut series.iter().flat_map(|(_, _, pts)| pts.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, yr.clone())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(unit)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        // Program lines: a faint vertical line where each statement's motion starts, labelled
        // with its line number where there is room for the label.
        let mut last_line = 0;
        let mut last_label = f64::NEG_INFINITY;
        for seg in &plan.segments {
            if seg.line != last_line && seg.kind != SegmentKind::Print {
                last_line = seg.line;
                let x = seg.t_start;
                chart
                    .draw_series(LineSeries::new([(x, yr.start), (x, yr.end)], RGBColor(215, 215, 215)))
                    .map_err(|e| e.to_string())?;
                if x - last_label > t_end / 40.0 {
                    last_label = x;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("L{}", seg.line),
                            (x, yr.end),
                            ("sans-serif", 11).into_font().color(&RGBColor(110, 110, 110)),
                        )))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        for (name, color, pts) in series {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    };
    let joints = (0..3)
        .map(|k| (names[k].to_string(), colors[k], samples.iter().map(|s| (s.t, s.joints[k])).collect()))
        .collect();
    draw(&panels[0], "Joint angles", "degrees", joints)?;
    let speeds = (0..3)
        .map(|k| (format!("{} speed", names[k]), colors[k], samples.iter().map(|s| (s.t, s.joint_speeds[k])).collect()))
        .collect();
    draw(&panels[1], "Joint speeds", "degrees / s", speeds)?;
    draw(&panels[2], "TCP speed", "mm / s", vec![("TCP".into(), RGBColor(148, 103, 189), tcp_speed)])?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
