//! An experiment's curves (`armc experiment … --plot`): the motor's speed against its reference
//! or its steady speed, and the voltage and current.

use armc_runtime::experiment::{analyse, Drive, Response};
use plotters::prelude::*;

/// The experiment's two panels as an SVG document.
pub fn experiment_svg(r: &Response) -> Result<String, String> {
    let mut svg = String::new();
    draw(r, &mut svg)?;
    Ok(svg)
}

fn draw(r: &Response, svg: &mut String) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let m = analyse(r);
    let t_end = r.samples.last().map(|s| s.t).unwrap_or(1.0).max(1e-3);
    let target = match r.test.drive {
        Drive::Volts(_) => m.steady_speed_rad_s,
        Drive::Speed(w) => w,
    };
    let root = SVGBackend::with_string(svg, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let panels = root.split_evenly((2, 1));
    let blue = RGBColor(31, 119, 180);
    let grey = RGBColor(150, 150, 150);
    let span = |vals: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = vals.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let pad = ((hi - lo) * 0.08).max(0.05);
        (lo - pad)..(hi + pad)
    };
    let yr = span(&mut r.samples.iter().map(|s| s.speed).chain([target]));
    let mut chart = ChartBuilder::on(&panels[0])
        .caption(format!("motor {}: speed at its shaft ({})", r.test.joint + 1, r.backend), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_end, yr)
        .map_err(|x| e(&x))?;
    chart.configure_mesh().x_desc("time (s)").y_desc("rad / s").draw().map_err(|x| e(&x))?;
    chart
        .draw_series(LineSeries::new([(0.0, target), (t_end, target)], grey.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label(if matches!(r.test.drive, Drive::Speed(_)) { "reference" } else { "steady speed" })
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(r.samples.iter().map(|s| (s.t, s.speed)), blue.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("measured")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(|x| e(&x))?;
    let yr = span(&mut r.samples.iter().flat_map(|s| [s.volts, s.amps.unwrap_or(0.0)]));
    let mut chart = ChartBuilder::on(&panels[1])
        .caption("voltage and current", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_end, yr)
        .map_err(|x| e(&x))?;
    chart.configure_mesh().x_desc("time (s)").y_desc("V, A").draw().map_err(|x| e(&x))?;
    let red = RGBColor(214, 39, 40);
    let green = RGBColor(44, 160, 44);
    chart
        .draw_series(LineSeries::new(r.samples.iter().map(|s| (s.t, s.volts)), red.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("volts")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(2)));
    if r.samples.iter().all(|s| s.amps.is_some()) {
        chart
            .draw_series(LineSeries::new(r.samples.iter().map(|s| (s.t, s.amps.unwrap_or(0.0))), green.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label("amps")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], green.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
