//! SVG plots: a plan over time (`plan --plot`) and a run's trace (`run --plot`).

use armc_planner::plan::{Plan, SegmentKind};
use armc_runtime::report::TraceRow;
use plotters::prelude::*;

/// A named, coloured curve of (time, value) points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

/// Joint angles, joint speeds and TCP speed against time, with the program's lines marked.
pub fn write_plan_svg(plan: &Plan, path: &std::path::Path) -> Result<(), String> {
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

/// A run's trace: commanded against measured joint angles, and the motor voltages.
pub fn write_run_svg(rows: &[TraceRow], path: &std::path::Path) -> Result<(), String> {
    let t_end = rows.last().map(|r| r.t).unwrap_or(1.0).max(1e-3);
    let root = SVGBackend::new(path, (1200, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((4, 1));
    let colors = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];
    let e = |e: &dyn std::fmt::Display| e.to_string();
    for k in 0..3 {
        let name = ["j1", "j2", "j3"][k];
        let vals = rows.iter().flat_map(|r| [r.cmd_deg[k], r.meas_deg[k]]);
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let pad = ((hi - lo) * 0.1).max(1.0);
        let mut chart = ChartBuilder::on(&panels[k])
            .caption(format!("{name}: commanded and measured"), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(28)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("degrees")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|x| e(&x))?;
        let c = colors[k];
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (r.t, r.cmd_deg[k])),
                RGBColor(150, 150, 150).stroke_width(3),
            ))
            .map_err(|x| e(&x))?
            .label("commanded")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(150, 150, 150).stroke_width(3)));
        chart
            .draw_series(LineSeries::new(rows.iter().map(|r| (r.t, r.meas_deg[k])), c.stroke_width(1)))
            .map_err(|x| e(&x))?
            .label("measured")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(1)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(&x))?;
    }
    let mut chart = ChartBuilder::on(&panels[3])
        .caption("Motor voltages", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_end, -5.5..5.5)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("volts")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, c) in colors.into_iter().enumerate() {
        chart
            .draw_series(LineSeries::new(rows.iter().map(|r| (r.t, r.volts[k])), c.stroke_width(1)))
            .map_err(|x| e(&x))?
            .label(format!("motor {}", k + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(1)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
