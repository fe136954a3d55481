//! The TCP path seen from above (x–y) and from the side (r–z): the planned path, a run's path,
//! the cell, the zones' spheres and where moves start, at equal scale on both axes.
//!
//! The side view is r–z, r = √(x² + y²): the plane the arm's two links move in, whatever its
//! base's yaw. Heights and reach read directly there (a point the arm reaches at any yaw has
//! one place), where an x–z view would fold a pick at y = −100 and a place at y = +100 onto each
//! other and shorten every move across the base. A box of the cell shows as the band of radii
//! its footprint covers and its heights; a sphere stays a circle.
//!
//! The views are written by hand, not by plotters, so that every element carries a class
//! (`path planned magnet-on`, `zone`, `fixture`, …) and the data sits in millimetres under one
//! `matrix(s 0 0 -s tx ty)`: what is drawn can be read back from the file.

use super::svg::{esc, num, simplify, text_width, ticks, Placer};
use armc_cell::scene::Scene;

/// A stretch of path with the magnet in one state.
pub struct Stroke {
    pub magnet: bool,
    pub pts: Vec<[f64; 3]>,
}

/// A path as it is sampled: strokes cut where the magnet switches, each starting where the last
/// ended so that the line is unbroken.
#[derive(Default)]
pub struct Strokes(pub Vec<Stroke>);

impl Strokes {
    pub fn push(&mut self, p: [f64; 3], magnet: bool) {
        if !p.iter().all(|v| v.is_finite()) {
            return;
        }
        match self.0.last_mut() {
            Some(s) if s.magnet == magnet => s.pts.push(p),
            last => {
                let start: Vec<[f64; 3]> = last.and_then(|s| s.pts.last().copied()).into_iter().collect();
                self.0.push(Stroke { magnet, pts: start.into_iter().chain([p]).collect() });
            }
        }
    }
}

/// Everything a path view draws.
pub struct PathData<'a> {
    /// The plan's path (faint when a run is drawn over it).
    pub planned: Strokes,
    /// The twin's TCP, for a run.
    pub run: Option<Strokes>,
    /// Where each move starts, with its program line.
    pub starts: Vec<(usize, [f64; 3])>,
    /// Fly-by points: the corner's sphere, centre and radius (mm).
    pub zones: Vec<([f64; 3], f64)>,
    pub scene: Option<&'a Scene>,
    /// The time window shown, in words, when not the whole plan.
    pub window: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// x–y, seen from above.
    Top,
    /// r–z, r = √(x² + y²): the arm's own plane.
    Side,
}

impl View {
    fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            View::Top => (p[0], p[1]),
            View::Side => (p[0].hypot(p[1]), p[2]),
        }
    }

    fn id(self) -> &'static str {
        match self {
            View::Top => "top-view",
            View::Side => "side-view",
        }
    }

    fn title(self) -> &'static str {
        match self {
            View::Top => "TCP path from above (x–y)",
            View::Side => "TCP path from the side (r–z)",
        }
    }

    fn axes(self) -> (&'static str, &'static str) {
        match self {
            View::Top => ("x (mm)", "y (mm)"),
            View::Side => ("r = √(x² + y²) (mm)", "z (mm)"),
        }
    }
}

/// A box of the cell as this view sees it: `[x0, y0, x1, y1]` in the view's mm.
fn box_in(view: View, size: [f64; 3], c: [f64; 3]) -> [f64; 4] {
    let (x0, x1, y0, y1) = (c[0] - size[0] / 2.0, c[0] + size[0] / 2.0, c[1] - size[1] / 2.0, c[1] + size[1] / 2.0);
    match view {
        View::Top => [x0, y0, x1, y1],
        View::Side => {
            let near = |lo: f64, hi: f64| {
                if lo > 0.0 {
                    lo
                } else if hi < 0.0 {
                    -hi
                } else {
                    0.0
                }
            };
            let r_min = near(x0, x1).hypot(near(y0, y1));
            let r_max = x0.abs().max(x1.abs()).hypot(y0.abs().max(y1.abs()));
            [r_min, c[2] - size[2] / 2.0, r_max, c[2] + size[2] / 2.0]
        }
    }
}

/// One shape of the cell in a view, with its class and its name.
struct Solid {
    class: &'static str,
    name: String,
    rect: [f64; 4],
}

fn solids(view: View, scene: Option<&Scene>) -> Vec<Solid> {
    let Some(s) = scene else { return vec![] };
    let mut out = Vec::new();
    for f in s.solids() {
        let class = if f.name == "table" && s.table.is_some() && out.is_empty() { "table" } else { "fixture" };
        out.push(Solid { class, name: f.name.clone(), rect: box_in(view, f.size_mm, f.center_mm) });
    }
    for p in &s.parts {
        let class = if p.magnetic { "part" } else { "part non-magnetic" };
        out.push(Solid { class, name: p.name.clone(), rect: box_in(view, p.size_mm, p.center_mm) });
    }
    out
}

/// Where the plot's area sits in the view, in pixels.
const LEFT: f64 = 62.0;
const RIGHT: f64 = 16.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 44.0;

/// The mapping from a view's mm to its pixels: equal scale on both axes.
struct Frame {
    s: f64,
    x0: f64,
    y0: f64,
    /// The plot area in pixels: left, top, right, bottom.
    px: [f64; 4],
}

impl Frame {
    fn fit(lo: (f64, f64), hi: (f64, f64), w: f64, h: f64) -> Frame {
        let px = [LEFT, TOP, (w - RIGHT).max(LEFT + 10.0), (h - BOTTOM).max(TOP + 10.0)];
        let (pw, ph) = (px[2] - px[0], px[3] - px[1]);
        let pad = |a: f64, b: f64| ((b - a) * 0.06).max(5.0);
        let (mut xa, mut xb) = (lo.0 - pad(lo.0, hi.0), hi.0 + pad(lo.0, hi.0));
        let (mut ya, mut yb) = (lo.1 - pad(lo.1, hi.1), hi.1 + pad(lo.1, hi.1));
        let s = (pw / (xb - xa)).min(ph / (yb - ya));
        // Widen the other axis about its middle so that one mm is as long across as up.
        let (cx, cy) = ((xa + xb) / 2.0, (ya + yb) / 2.0);
        (xa, xb) = (cx - pw / s / 2.0, cx + pw / s / 2.0);
        (ya, yb) = (cy - ph / s / 2.0, cy + ph / s / 2.0);
        let _ = (xb, yb);
        Frame { s, x0: xa, y0: ya, px }
    }

    fn to_px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (self.px[0] + (x - self.x0) * self.s, self.px[3] - (y - self.y0) * self.s)
    }

    fn mm_range(&self) -> ((f64, f64), (f64, f64)) {
        let w = (self.px[2] - self.px[0]) / self.s;
        let h = (self.px[3] - self.px[1]) / self.s;
        ((self.x0, self.x0 + w), (self.y0, self.y0 + h))
    }

    /// The transform that puts mm under the plot area (y up).
    fn matrix(&self) -> String {
        let tx = self.px[0] - self.x0 * self.s;
        let ty = self.px[3] + self.y0 * self.s;
        format!("matrix({} 0 0 {} {} {})", num(self.s, 6), num(-self.s, 6), num(tx, 3), num(ty, 3))
    }
}

/// The extent of everything the view draws, in its mm.
fn extent(view: View, d: &PathData, solids: &[Solid]) -> ((f64, f64), (f64, f64)) {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut add = |(x, y): (f64, f64)| {
        if x.is_finite() && y.is_finite() {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
    };
    let strokes = d.planned.0.iter().chain(d.run.iter().flat_map(|r| r.0.iter()));
    for p in strokes.flat_map(|s| s.pts.iter()) {
        add(view.project(*p));
    }
    for (c, r) in &d.zones {
        let (x, y) = view.project(*c);
        add((x - r, y - r));
        add((x + r, y + r));
    }
    // The table is drawn but does not set the extent: it would shrink the work to a corner.
    for s in solids.iter().filter(|s| s.class != "table") {
        add((s.rect[0], s.rect[1]));
        add((s.rect[2], s.rect[3]));
    }
    for g in d.scene.iter().flat_map(|s| s.goals.iter()) {
        let (x, y) = view.project(g.center_mm);
        add((x - g.tolerance_mm, y - g.tolerance_mm));
        add((x + g.tolerance_mm, y + g.tolerance_mm));
    }
    if !lo.0.is_finite() {
        return ((-50.0, -50.0), (50.0, 50.0));
    }
    (lo, hi)
}

/// A stroke's colour, width (px) and opacity: strong for the plan alone or a run's TCP, faint for
/// the plan under a run; red and wide where the magnet is on.
fn stroke_style(faint: bool, magnet: bool) -> (&'static str, f64, f64) {
    match (faint, magnet) {
        (false, false) => ("#1f77b4", 1.8, 1.0),
        (false, true) => ("#d62728", 3.4, 1.0),
        (true, false) => ("#8c8c8c", 3.0, 0.45),
        (true, true) => ("#f4a582", 5.0, 0.7),
    }
}

/// One view, `w` × `h` pixels, as a nested `<svg>` at (`x`, `y`) of the page.
pub fn view(view: View, d: &PathData, (x, y, w, h): (f64, f64, f64, f64)) -> String {
    let solids = solids(view, d.scene);
    let (lo, hi) = extent(view, d, &solids);
    let f = Frame::fit(lo, hi, w, h);
    let mm = |v: f64| num(v, 2);
    let px = |v: f64| num(v, 1);
    let mut o = format!(
        r#"<svg id="{}" class="path-view" x="{}" y="{}" width="{}" height="{}" viewBox="0 0 {} {}" data-mm-per-px="{}">"#,
        view.id(),
        px(x),
        px(y),
        px(w),
        px(h),
        px(w),
        px(h),
        num(1.0 / f.s, 6)
    );
    o += &format!("<title>{}</title>", esc(view.title()));
    let [l, t, r, b] = f.px;
    // The grid and the ticks, in pixels.
    let ((xa, xb), (ya, yb)) = f.mm_range();
    let want = |pixels: f64| ((pixels / 70.0).round() as usize).clamp(2, 12);
    let (xt, yt) = (ticks(xa, xb, want(r - l)), ticks(ya, yb, want(b - t)));
    o += r##"<g class="grid" stroke="#ebebeb" stroke-width="1">"##;
    for v in &xt {
        let p = f.to_px((*v, 0.0)).0;
        o += &format!(r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#, px(p), px(t), px(p), px(b));
    }
    for v in &yt {
        let p = f.to_px((0.0, *v)).1;
        o += &format!(r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#, px(l), px(p), px(r), px(p));
    }
    o += "</g>";
    // The data, in mm, clipped to the plot area.
    let clip = format!("clip-{}", view.id());
    o += &format!(
        r#"<clipPath id="{clip}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#{clip})"><g class="data" transform="{}">"#,
        px(l),
        px(t),
        px(r - l),
        px(b - t),
        f.matrix()
    );
    let unit = 1.0 / f.s; // one pixel in mm
    let rect = |class: &str, fill: &str, stroke: &str, dash: bool, name: &str, q: [f64; 4]| {
        format!(
            r#"<rect class="{class}" x="{}" y="{}" width="{}" height="{}" fill="{fill}" stroke="{stroke}" stroke-width="{}"{}><title>{}</title></rect>"#,
            mm(q[0]),
            mm(q[1]),
            mm(q[2] - q[0]),
            mm(q[3] - q[1]),
            num(unit, 4),
            if dash {
                format!(r#" stroke-dasharray="{} {}""#, num(6.0 * unit, 3), num(4.0 * unit, 3))
            } else {
                String::new()
            },
            esc(name)
        )
    };
    for s in &solids {
        let (fill, stroke, dash) = match s.class {
            "table" => ("#f6f3ec", "#b9b2a0", true),
            "fixture" => ("#d9d9d9", "#7f7f7f", false),
            "part" => ("#f2c48d", "#a8652a", false),
            _ => ("#e4ddf0", "#7d6b99", false),
        };
        o += &rect(s.class, fill, stroke, dash, &s.name, s.rect);
    }
    for g in d.scene.iter().flat_map(|s| s.goals.iter()) {
        let (cx, cy) = view.project(g.center_mm);
        o += &format!(
            r##"<circle class="goal" cx="{}" cy="{}" r="{}" fill="none" stroke="#2ca02c" stroke-width="{}" stroke-dasharray="{} {}"><title>goal for {}</title></circle>"##,
            mm(cx),
            mm(cy),
            mm(g.tolerance_mm.max(2.0 * unit)),
            num(1.5 * unit, 4),
            num(4.0 * unit, 3),
            num(3.0 * unit, 3),
            esc(&g.part)
        );
    }
    for (c, radius) in &d.zones {
        let (cx, cy) = view.project(*c);
        o += &format!(
            r##"<circle class="zone" cx="{}" cy="{}" r="{}" fill="#9467bd" fill-opacity="0.12" stroke="#9467bd" stroke-width="{}"/>"##,
            mm(cx),
            mm(cy),
            mm(*radius),
            num(unit, 4)
        );
    }
    let polyline = |class: &str, s: &Stroke, style: (&str, f64, f64)| {
        let pts: Vec<(f64, f64)> = s.pts.iter().map(|p| view.project(*p)).collect();
        let pts = simplify(&pts, 0.3 * unit);
        let points: Vec<String> = pts.iter().map(|(a, b)| format!("{},{}", mm(*a), mm(*b))).collect();
        format!(
            r#"<polyline class="{class}" fill="none" stroke="{}" stroke-width="{}" stroke-opacity="{}" stroke-linejoin="round" stroke-linecap="round" points="{}"/>"#,
            style.0,
            num(style.1 * unit, 4),
            style.2,
            points.join(" ")
        )
    };
    let is_run = d.run.is_some();
    for s in &d.planned.0 {
        let class = if s.magnet { "path planned magnet-on" } else { "path planned magnet-off" };
        o += &polyline(class, s, stroke_style(is_run, s.magnet));
    }
    for s in d.run.iter().flat_map(|r| r.0.iter()) {
        let class = if s.magnet { "path run magnet-on" } else { "path run magnet-off" };
        o += &polyline(class, s, stroke_style(false, s.magnet));
    }
    // Move starts: a small dot each, one per few pixels.
    let mut dots: Vec<(usize, (f64, f64))> = Vec::new();
    let mut cells = std::collections::HashSet::new();
    for (line, p) in &d.starts {
        let q = view.project(*p);
        let (a, b) = f.to_px(q);
        if cells.insert(((a / 4.0).floor() as i64, (b / 4.0).floor() as i64)) {
            dots.push((*line, q));
            o += &format!(
                r##"<circle class="start" cx="{}" cy="{}" r="{}" fill="#333333" fill-opacity="0.7"/>"##,
                mm(q.0),
                mm(q.1),
                num(2.0 * unit, 4)
            );
        }
    }
    o += "</g></g>";
    // Labels, in pixels: the cell's names first, then the lines of moves, where they fit.
    let mut placer = Placer::default();
    let mut labels = String::new();
    let mut label = |placer: &mut Placer, text: &str, (lx, ly): (f64, f64), size: f64, class: &str, fill: &str| {
        let bx = [lx, ly - size, lx + text_width(text, size), ly + 2.0];
        if bx[0] >= l && bx[2] <= r && bx[1] >= t && bx[3] <= b && placer.take(bx, 2.0) {
            labels += &format!(
                r#"<text class="{class}" x="{}" y="{}" font-family="sans-serif" font-size="{size}" fill="{fill}">{}</text>"#,
                px(lx),
                px(ly),
                esc(text)
            );
        }
    };
    if view == View::Top {
        for s in solids.iter().filter(|s| s.class != "table") {
            let (a, b) = f.to_px(((s.rect[0] + s.rect[2]) / 2.0, (s.rect[1] + s.rect[3]) / 2.0));
            label(&mut placer, &s.name, (a - text_width(&s.name, 10.0) / 2.0, b + 4.0), 10.0, "name", "#404040");
        }
    }
    // A statement run many times (a loop) is labelled again only this far (px) from its last label.
    const SAME_LINE_PX: f64 = 90.0;
    let mut labelled: std::collections::HashMap<usize, Vec<(f64, f64)>> = Default::default();
    for (line, q) in &dots {
        let (a, b) = f.to_px(*q);
        let near = labelled.get(line).is_some_and(|ps| ps.iter().any(|p| (p.0 - a).hypot(p.1 - b) < SAME_LINE_PX));
        if near {
            continue;
        }
        label(&mut placer, &format!("L{line}"), (a + 3.0, b - 3.0), 10.0, "line-label", "#555555");
        labelled.entry(*line).or_default().push((a, b));
    }
    o += &labels;
    // The frame, the ticks' labels, the axes' names and the title.
    o += &format!(
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-width="1"/>"##,
        px(l),
        px(t),
        px(r - l),
        px(b - t)
    );
    let text = |a: f64, b: f64, anchor: &str, size: f64, s: &str| {
        format!(
            r##"<text x="{}" y="{}" text-anchor="{anchor}" font-family="sans-serif" font-size="{size}" fill="#000000">{}</text>"##,
            px(a),
            px(b),
            esc(s)
        )
    };
    for v in &xt {
        o += &text(f.to_px((*v, 0.0)).0, b + 15.0, "middle", 11.0, &num(*v, 1));
    }
    for v in &yt {
        o += &text(l - 5.0, f.to_px((0.0, *v)).1 + 4.0, "end", 11.0, &num(*v, 1));
    }
    let (xd, yd) = view.axes();
    o += &text((l + r) / 2.0, b + 34.0, "middle", 12.0, xd);
    o += &format!(
        r#"<text x="14" y="{}" text-anchor="middle" font-family="sans-serif" font-size="12" transform="rotate(-90 14 {})">{}</text>"#,
        px((t + b) / 2.0),
        px((t + b) / 2.0),
        esc(yd)
    );
    let note = d
        .window
        .as_ref()
        .map(|n| format!(r##"<tspan class="window" dx="10" font-size="12" fill="#555555">{}</tspan>"##, esc(n)));
    o += &format!(
        r##"<text x="{}" y="22" text-anchor="middle" font-family="sans-serif" font-size="17" fill="#000000">{}{}</text>"##,
        px(w / 2.0),
        esc(view.title()),
        note.unwrap_or_default()
    );
    o += "</svg>";
    o
}

/// The legend of the path views: what they show, in rows `w` pixels wide from (`x`, `y`)
/// (two rows fit in the strip under the views).
pub fn legend(d: &PathData, (x, y, w): (f64, f64, f64)) -> String {
    let mut items: Vec<(&str, String)> = Vec::new();
    let line = |c: &str, width: f64, opacity: f64| {
        format!(
            r#"<line x1="0" y1="0" x2="22" y2="0" stroke="{c}" stroke-width="{width}" stroke-opacity="{opacity}" stroke-linecap="round"/>"#
        )
    };
    let run = d.run.is_some();
    let (c, wd, op) = stroke_style(run, false);
    items.push((if run { "planned path" } else { "TCP path, magnet off" }, line(c, wd, op)));
    let any_on = |s: &Strokes| s.0.iter().any(|s| s.magnet);
    if any_on(&d.planned) {
        let (c, wd, op) = stroke_style(run, true);
        items.push((if run { "planned, magnet on" } else { "magnet on" }, line(c, wd, op)));
    }
    if let Some(r) = &d.run {
        let (c, wd, op) = stroke_style(false, false);
        items.push(("twin's TCP, magnet off", line(c, wd, op)));
        if any_on(r) {
            let (c, wd, op) = stroke_style(false, true);
            items.push(("twin's TCP, magnet on", line(c, wd, op)));
        }
    }
    if !d.starts.is_empty() {
        items.push(("move starts (Ln: its line)", r##"<circle cx="11" cy="0" r="2.5" fill="#333333"/>"##.into()));
    }
    if !d.zones.is_empty() {
        items.push((
            "zone sphere",
            r##"<circle cx="11" cy="0" r="7" fill="#9467bd" fill-opacity="0.12" stroke="#9467bd"/>"##.into(),
        ));
    }
    if let Some(s) = d.scene {
        let swatch = |fill: &str, stroke: &str| {
            format!(r#"<rect x="3" y="-7" width="16" height="14" fill="{fill}" stroke="{stroke}"/>"#)
        };
        if s.table.is_some() {
            items.push(("table", swatch("#f6f3ec", "#b9b2a0")));
        }
        if !s.fixtures.is_empty() {
            items.push(("fixture", swatch("#d9d9d9", "#7f7f7f")));
        }
        if s.parts.iter().any(|p| p.magnetic) {
            items.push(("part (steel)", swatch("#f2c48d", "#a8652a")));
        }
        if s.parts.iter().any(|p| !p.magnetic) {
            items.push(("part (not magnetic)", swatch("#e4ddf0", "#7d6b99")));
        }
        if !s.goals.is_empty() {
            items.push((
                "goal",
                r##"<circle cx="11" cy="0" r="7" fill="none" stroke="#2ca02c" stroke-dasharray="4 3"/>"##.into(),
            ));
        }
    }
    // One row, centred, where it fits; else rows from the left, each item whole.
    let width = |t: &str| 30.0 + text_width(t, 12.0) + 18.0;
    let total: f64 = items.iter().map(|(t, _)| width(t)).sum();
    let mut at = if total <= w - 16.0 { x + (w - total) / 2.0 } else { x + 8.0 };
    let mut row = y;
    let mut o = String::from(r#"<g class="legend">"#);
    for (t, mark) in items {
        if at + width(t) > x + w && at > x + 8.0 {
            at = x + 8.0;
            row += 18.0;
        }
        o += &format!(r#"<g transform="translate({} {})">{mark}</g>"#, num(at, 1), num(row, 1));
        o += &format!(
            r##"<text x="{}" y="{}" font-family="sans-serif" font-size="12" fill="#000000">{}</text>"##,
            num(at + 28.0, 1),
            num(row + 4.0, 1),
            esc(t)
        );
        at += width(t);
    }
    o + "</g>"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_line_simplifies_to_its_ends_and_a_corner_stays() {
        let line: Vec<(f64, f64)> = (0..=2000).map(|i| (i as f64 * 0.1, 0.0)).collect();
        assert_eq!(simplify(&line, 0.01), vec![(0.0, 0.0), (200.0, 0.0)]);
        let mut corner: Vec<(f64, f64)> = (0..=1000).map(|i| (i as f64 * 0.1, 0.0)).collect();
        corner.extend((1..=1000).map(|i| (100.0, i as f64 * 0.1)));
        let s = simplify(&corner, 0.01);
        assert!(s.contains(&(100.0, 0.0)) && s.len() <= 6, "{s:?}");
        // Out and back along one line: the turning point stays.
        let back: Vec<(f64, f64)> = (0..=2000).map(|i| (100.0 - (i as f64 * 0.1 - 100.0).abs(), 5.0)).collect();
        assert_eq!(simplify(&back, 0.01), vec![(0.0, 5.0), (100.0, 5.0), (0.0, 5.0)]);
    }

    #[test]
    fn a_box_beside_the_base_covers_the_radii_of_its_footprint() {
        let b = box_in(View::Side, [60.0, 140.0, 70.0], [240.0, -105.0, 35.0]);
        assert!((b[0] - 210.0f64.hypot(35.0)).abs() < 1e-9 && (b[2] - 270.0f64.hypot(175.0)).abs() < 1e-9);
        assert_eq!((b[1], b[3]), (0.0, 70.0));
        assert_eq!(box_in(View::Side, [10.0, 10.0, 10.0], [0.0, 0.0, 5.0])[0], 0.0);
    }

    #[test]
    fn equal_scale_on_both_axes() {
        let f = Frame::fit((0.0, 0.0), (100.0, 10.0), 600.0, 500.0);
        let ((xa, xb), (ya, yb)) = f.mm_range();
        let (pw, ph) = (f.px[2] - f.px[0], f.px[3] - f.px[1]);
        assert!(((xb - xa) / pw - (yb - ya) / ph).abs() < 1e-9);
        assert!(xa < 0.0 && xb > 100.0 && ya < 0.0 && yb > 10.0);
    }
}
