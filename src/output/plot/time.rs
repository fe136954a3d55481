//! Curves against time (plotters): joints and speeds of a plan, commanded against measured
//! joints and the voltages of a run — decimated per pixel column, with the program's lines
//! marked where there is room.

use plotters::coord::Shift;
use plotters::prelude::*;

/// The pixel columns a curve is decimated to (about the plot area's width, never fewer).
pub const COLUMNS: usize = 1200;

/// A time series cut to at most two points per pixel column: the lowest and the highest of
/// the column, in the order they came, so that peaks survive however long the plan.
pub struct Decimator {
    t0: f64,
    per_col: f64,
    col: i64,
    lo: Option<(f64, f64)>,
    hi: Option<(f64, f64)>,
    out: Vec<(f64, f64)>,
}

impl Decimator {
    pub fn new((t0, t1): (f64, f64), columns: usize) -> Decimator {
        let per_col = ((t1 - t0) / columns.max(1) as f64).max(1e-12);
        Decimator { t0, per_col, col: i64::MIN, lo: None, hi: None, out: Vec::new() }
    }

    pub fn push(&mut self, t: f64, v: f64) {
        if !(t.is_finite() && v.is_finite()) {
            return;
        }
        let col = ((t - self.t0) / self.per_col).floor() as i64;
        if col != self.col {
            self.flush();
            self.col = col;
        }
        if self.lo.is_none_or(|(_, lo)| v < lo) {
            self.lo = Some((t, v));
        }
        if self.hi.is_none_or(|(_, hi)| v > hi) {
            self.hi = Some((t, v));
        }
    }

    fn flush(&mut self) {
        match (self.lo.take(), self.hi.take()) {
            (Some(a), Some(b)) if a == b => self.out.push(a),
            (Some(a), Some(b)) if a.0 <= b.0 => self.out.extend([a, b]),
            (Some(a), Some(b)) => self.out.extend([b, a]),
            (a, b) => self.out.extend(a.or(b)),
        }
    }

    pub fn finish(mut self) -> Vec<(f64, f64)> {
        self.flush();
        self.out
    }
}

/// Where a statement's motion starts: a faint line, and `L<line>` where the label has room.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    pub t: f64,
    pub line: usize,
}

/// A named curve.
pub struct Curve {
    pub name: String,
    pub color: RGBColor,
    pub width: u32,
    pub pts: Vec<(f64, f64)>,
}

impl Curve {
    pub fn new(name: impl Into<String>, color: RGBColor, width: u32, pts: Vec<(f64, f64)>) -> Curve {
        Curve { name: name.into(), color, width, pts }
    }
}

pub const JOINT_COLORS: [RGBColor; 3] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];

fn e(x: impl std::fmt::Display) -> String {
    x.to_string()
}

/// The lines of markers thinned so that none overlaps: a line at least `gap` pixels after the
/// last one drawn, a label only where it starts past the end of the last label. Returns, per
/// marker kept, its index and whether it is labelled.
pub fn thin(pixels: &[(f64, usize)], gap: f64, font_px: f64) -> Vec<(usize, bool)> {
    let mut out = Vec::new();
    let mut last_line = f64::NEG_INFINITY;
    let mut label_end = f64::NEG_INFINITY;
    for (i, &(x, line)) in pixels.iter().enumerate() {
        if x - last_line < gap {
            continue;
        }
        last_line = x;
        let width = super::svg::text_width(&format!("L{line}"), font_px);
        let labelled = x + 2.0 >= label_end + 6.0;
        if labelled {
            label_end = x + 2.0 + width;
        }
        out.push((i, labelled));
    }
    out
}

/// One panel: curves against time over `window`, the markers behind them.
pub fn panel(
    area: &DrawingArea<SVGBackend, Shift>,
    title: &str,
    unit: &str,
    window: (f64, f64),
    curves: Vec<Curve>,
    markers: &[Marker],
    y_range: Option<std::ops::Range<f64>>,
) -> Result<(), String> {
    let yr = y_range.unwrap_or_else(|| {
        let (lo, hi) = curves
            .iter()
            .flat_map(|c| c.pts.iter().map(|p| p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if !lo.is_finite() {
            return -1.0..1.0;
        }
        let pad = ((hi - lo) * 0.08).max(1.0);
        (lo - pad)..(hi + pad)
    });
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(window.0..window.1, yr.clone())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(unit)
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(232, 232, 232))
        .draw()
        .map_err(e)?;
    let shown: Vec<Marker> = markers.iter().copied().filter(|m| m.t >= window.0 && m.t <= window.1).collect();
    let pixels: Vec<(f64, usize)> =
        shown.iter().map(|m| (f64::from(chart.backend_coord(&(m.t, yr.end)).0), m.line)).collect();
    for (i, labelled) in thin(&pixels, 4.0, 10.0) {
        let Marker { t, line } = shown[i];
        chart.draw_series(LineSeries::new([(t, yr.start), (t, yr.end)], RGBColor(226, 226, 226))).map_err(e)?;
        if labelled {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("L{line}"),
                    (t, yr.end),
                    ("sans-serif", 10).into_font().color(&RGBColor(120, 120, 120)),
                )))
                .map_err(e)?;
        }
    }
    for c in curves {
        let (color, width) = (c.color, c.width);
        chart
            .draw_series(LineSeries::new(c.pts, color.stroke_width(width)))
            .map_err(e)?
            .label(c.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(width)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Panels stacked in one SVG of `size` pixels: each gets its share of the height.
pub fn stack(
    size: (u32, u32),
    panels: usize,
    draw: impl FnOnce(&[DrawingArea<SVGBackend, Shift>]) -> Result<(), String>,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let areas = root.split_evenly((panels, 1));
        draw(&areas)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_each_columns_extremes_in_order() {
        let mut d = Decimator::new((0.0, 10.0), 10);
        for k in 0..10_000 {
            let t = k as f64 * 1e-3;
            // A spike in the fourth column, a dip in the seventh.
            let v = if k == 3_456 {
                100.0
            } else if k == 6_789 {
                -50.0
            } else {
                (t * 3.0).sin()
            };
            d.push(t, v);
        }
        let out = d.finish();
        assert!(out.len() <= 20, "{}", out.len());
        assert!(out.contains(&(3.456, 100.0)) && out.contains(&(6.789, -50.0)));
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn markers_too_close_are_dropped_and_labels_never_overlap() {
        let pixels: Vec<(f64, usize)> = (0..1000).map(|k| (k as f64 * 1.1, k + 1)).collect();
        let kept = thin(&pixels, 4.0, 10.0);
        assert!(kept.windows(2).all(|w| pixels[w[1].0].0 - pixels[w[0].0].0 >= 4.0));
        let labels: Vec<(f64, usize)> = kept.iter().filter(|k| k.1).map(|k| pixels[k.0]).collect();
        for w in labels.windows(2) {
            let end = w[0].0 + 2.0 + crate::output::plot::svg::text_width(&format!("L{}", w[0].1), 10.0);
            assert!(w[1].0 + 2.0 >= end + 6.0, "{w:?}");
        }
        assert!(labels.len() > 10);
    }
}
