//! Draws one zone's corner, top view, as SVG on stdout: the programmed lines, the zone's sphere,
//! the corner path the planner makes (coloured by speed) and where it begins and ends. The picture
//! in docs/language.md is made with
//! `cargo run -p armc-planner --example zone_picture > docs/zone_corner.svg`.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_robot::geometry::dist;

const SRC: &str = "PROC main()
  MOVL POSE(180mm, -40mm, 100mm) V=100mm/s
  MOVL POSE(260mm, -40mm, 100mm) V=150mm/s ZONE=20mm
  MOVL POSE(260mm, 40mm, 100mm) V=150mm/s
END
";

fn main() {
    let file = SourceFile::new("corner.arm", SRC);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let plan = armc_planner::build::plan(c.motion_program().expect("the corner program checks"));
    let (corner, zone) = ([260.0, -40.0, 100.0], 20.0);
    // Picture coordinates: x to the right, y up, 6 px per mm, the target low on the right.
    let k = 6.0;
    let px = |p: [f64; 3]| (360.0 + (p[0] - corner[0]) * k, 400.0 - (p[1] - corner[1]) * k);
    let mut svg = String::new();
    svg += "<svg xmlns='http://www.w3.org/2000/svg' width='560' height='560' viewBox='0 0 560 560' font-family='sans-serif' font-size='13'>\n";
    svg += "<title>A zone's corner path (top view)</title>\n<rect width='560' height='560' fill='white'/>\n";
    let (cx, cy) = px(corner);
    svg += &format!(
        "<circle cx='{cx:.1}' cy='{cy:.1}' r='{:.1}' fill='#eef4fb' stroke='#7aa6d6' stroke-dasharray='5 4'/>\n",
        zone * k
    );
    let (a, b, e) = (px([180.0, -40.0, 100.0]), px([260.0, 40.0, 100.0]), px(corner));
    svg += &format!("<polyline points='{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}' fill='none' stroke='#999' stroke-width='1.5' stroke-dasharray='7 5'/>\n", a.0, a.1, e.0, e.1, b.0, b.1);
    // The path, sampled every 2 ms, coloured from slow (blue) to fast (red).
    let samples: Vec<_> = plan.samples(0.002).collect();
    let vmax = 150.0;
    for w in samples.windows(2) {
        let v = dist(w[0].tcp, w[1].tcp) / (w[1].t - w[0].t);
        let (p, q) = (px(w[0].tcp), px(w[1].tcp));
        if !(0.0..=560.0).contains(&p.0) || !(70.0..=510.0).contains(&p.1) {
            continue;
        }
        let f = (v / vmax).clamp(0.0, 1.0);
        let color = format!("rgb({},{},{})", (40.0 + 200.0 * f) as u8, 70, (220.0 - 180.0 * f) as u8);
        svg += &format!("<line x1='{:.1}' y1='{:.1}' x2='{:.1}' y2='{:.1}' stroke='{color}' stroke-width='4' stroke-linecap='round'/>\n", p.0, p.1, q.0, q.1);
    }
    // Where the corner path begins and ends.
    let seg = plan.segments.iter().find(|s| s.pieces.first().is_some_and(|p| p.corner)).expect("a corner");
    let piece = &seg.pieces[0];
    for (s, label, dx) in [(0.0, "enters the zone", -10.0), (piece.len, "leaves it", 12.0)] {
        let p = piece.curve.tcp_at(&plan.robot, s);
        let (x, y) = px(p);
        svg += &format!("<circle cx='{x:.1}' cy='{y:.1}' r='5' fill='black'/>\n");
        let anchor = if dx < 0.0 { "end" } else { "start" };
        svg += &format!(
            "<text x='{:.1}' y='{:.1}' text-anchor='{anchor}'>{label} ({:.1} mm from the target)</text>\n",
            x + dx,
            y - 10.0,
            dist(p, corner)
        );
    }
    let v_corner = piece.lim.v;
    svg += &format!("<text x='{:.1}' y='{:.1}'>target (260, −40)</text>\n", cx + 8.0, cy + 20.0);
    svg += &format!(
        "<text x='{:.1}' y='{:.1}' fill='#4a78b0'>ZONE=20mm: the sphere around the target</text>\n",
        cx - 130.0,
        cy + 108.0
    );
    svg += "<text x='20' y='30' font-size='15'>MOVL … V=150mm/s ZONE=20mm, then MOVL … V=150mm/s (top view)</text>\n";
    svg += &format!("<text x='20' y='52'>colour: TCP speed, blue slow to red 150 mm/s; through the corner {v_corner:.0} mm/s</text>\n");
    svg += &format!(
        "<text x='20' y='552'>the corner path: {:.1} mm long, curvature continuous, inside the sphere</text>\n",
        piece.len
    );
    svg += "</svg>\n";
    print!("{svg}");
}
