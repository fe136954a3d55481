//! The picture of a twin run: commanded against measured joint angles, and motor voltages.

use super::sim::TraceRow;
use plotters::prelude::*;

pub fn write_svg(rows: &[TraceRow], path: &std::path::Path) -> Result<(), String> {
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

/// The trace CSV's header (cli.md).
pub const TRACE_HEADER: &str = "t_s,j1_cmd_deg,j1_deg,j1_u_V,j1_i_A,j2_cmd_deg,j2_deg,j2_u_V,j2_i_A,j3_cmd_deg,j3_deg,j3_u_V,j3_i_A,x_mm,y_mm,z_mm,magnet";

/// One trace row as CSV; `currents: false` leaves the current columns empty (a backend that
/// does not measure them).
pub fn trace_line(r: &TraceRow, currents: bool) -> String {
    let mut s = format!("{:.4}", r.t);
    for k in 0..3 {
        s.push_str(&format!(",{:.4},{:.4},{:.4},", r.cmd_deg[k], r.meas_deg[k], r.volts[k]));
        if currents {
            s.push_str(&format!("{:.5}", r.amps[k]));
        }
    }
    s.push_str(&format!(",{:.3},{:.3},{:.3},{}", r.tcp_mm[0], r.tcp_mm[1], r.tcp_mm[2], u8::from(r.magnet)));
    s
}
