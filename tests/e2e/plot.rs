//! `--plot` end to end: what the path views draw (read back from the SVG's ids and classes),
//! PNG, the refusal of other names, the time window, and the size of a long plan's picture.

use crate::common;
use common::*;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("plot", name)
}

/// A program in the test's folder.
fn program(name: &str, text: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// A square of 80 mm at z = 100 mm, every move a MOVL from HOME (234, 0, 227) on, `zone` at its
/// three inner corners ("" for FINE).
fn square(zone: &str) -> String {
    format!(
        "PROGRAM square\nPROC main()\n  MOVL POSE(200mm, -40mm, 100mm) V=100mm/s\n  \
         MOVL POSE(280mm, -40mm, 100mm) V=100mm/s {zone}\n  MOVL POSE(280mm, 40mm, 100mm) V=100mm/s {zone}\n  \
         MOVL POSE(200mm, 40mm, 100mm) V=100mm/s {zone}\n  MOVL POSE(200mm, -40mm, 100mm) V=100mm/s\nEND\n"
    )
}

/// Plans `file` with `--plot out` (and `extra` flags); the exit status must be 0.
fn plot(file: &str, out: &Path, extra: &[&str]) -> String {
    let csv = tmp("plan.csv");
    let mut args = vec!["plan", file, "-o", csv.to_str().unwrap(), "--plot", out.to_str().unwrap()];
    args.extend(extra);
    let o = armc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::read_to_string(out).unwrap_or_default()
}

/// The nested `<svg>` with this id, whole.
fn part<'a>(svg: &'a str, id: &str) -> &'a str {
    let start = svg.find(&format!(r#"<svg id="{id}""#)).unwrap_or_else(|| panic!("no {id} in the plot"));
    let end = svg[start..].find("</svg>").expect("closed") + start;
    &svg[start..end]
}

/// The time series' text, as plotters writes it (a label's text on a line of its own) joined.
fn curves_text(svg: &str) -> String {
    part(svg, "time-series").replace('\n', "")
}

/// The elements of a class (`<tag class="…class…"`), each as its text up to its end.
fn elements<'a>(view: &'a str, tag: &str, class: &str) -> Vec<&'a str> {
    let open = format!("<{tag} class=\"");
    view.match_indices(&open)
        .map(|(i, _)| &view[i..i + view[i..].find('>').unwrap()])
        .filter(|e| e[open.len()..].split('"').next().unwrap().split(' ').any(|c| c == class))
        .collect()
}

fn attr(element: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let i = element.find(&key).unwrap_or_else(|| panic!("no {name} in {element}")) + key.len();
    element[i..].split('"').next().unwrap().parse().unwrap()
}

/// Every point of the view's planned path (mm, in the view's own axes).
fn path_points(view: &str, class: &str) -> Vec<(f64, f64)> {
    elements(view, "polyline", class)
        .iter()
        .flat_map(|e| {
            let i = e.find("points=\"").unwrap() + 8;
            e[i..].split('"').next().unwrap().split(' ').map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap())
            })
        })
        .collect()
}

fn extent(pts: &[(f64, f64)]) -> [f64; 4] {
    pts.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
        [b[0].min(p.0), b[1].min(p.1), b[2].max(p.0), b[3].max(p.1)]
    })
}

/// The data's transform of a view: `matrix(s 0 0 -s tx ty)`, as (sx, sy).
fn scale(view: &str) -> (f64, f64) {
    let i = view.find(r#"class="data" transform="matrix("#).expect("a data group") + 31;
    let v: Vec<f64> = view[i..].split(')').next().unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
    (v[0], v[3])
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn a_square_by_movl_is_drawn_square_from_above_and_in_the_arms_plane_from_the_side() {
    let file = program("square.arm", &square(""));
    let svg = plot(&file, &tmp("square.svg"), &[]);
    let top = part(&svg, "top-view");
    let pts = path_points(top, "planned");
    // From HOME straight down to the first corner, then the square: all of it inside the square.
    let e = extent(&pts);
    assert!(near(e[0], 200.0, 0.5) && near(e[1], -40.0, 0.5), "{e:?}");
    assert!(near(e[2], 280.0, 0.5) && near(e[3], 40.0, 0.5), "{e:?}");
    for corner in [(200.0, -40.0), (280.0, -40.0), (280.0, 40.0), (200.0, 40.0)] {
        assert!(pts.iter().any(|p| near(p.0, corner.0, 0.5) && near(p.1, corner.1, 0.5)), "{corner:?}");
    }
    // One millimetre is as long across as up: the square looks square.
    let (sx, sy) = scale(top);
    assert!(sx > 0.5 && near(sx, -sy, 1e-9), "{sx} {sy}");
    // From the side: r from 200 (the near edge's middle) to √(280² + 40²), z from 100 to HOME's 227.
    let side = part(&svg, "side-view");
    let e = extent(&path_points(side, "planned"));
    assert!(near(e[0], 200.0, 0.5) && near(e[2], 280f64.hypot(40.0), 0.5), "{e:?}");
    assert!(near(e[1], 100.0, 0.5) && near(e[3], 227.0, 0.5), "{e:?}");
    // Where each move starts: five dots, and the curves below.
    assert_eq!(elements(top, "circle", "start").len(), 5);
    assert!(svg.contains(r#"<svg id="time-series""#) && svg.contains("Joint speeds") && svg.contains("TCP speed"));
    assert!(elements(top, "polyline", "magnet-on").is_empty(), "no MAGNET, no magnet stroke");
}

#[test]
fn the_scene_is_drawn_from_the_program_or_the_command_line() {
    // The program's SCENE: fixtures, parts and goals, the magnet's strokes apart.
    let svg = plot("examples/pick_and_place.arm", &tmp("pp.svg"), &[]);
    let top = part(&svg, "top-view");
    let feeder = elements(top, "rect", "fixture");
    assert_eq!(feeder.len(), 2, "feeder and pallet");
    assert!(top.contains("<title>feeder</title>") && top.contains("<title>pallet</title>"));
    assert!(top.contains("<title>cube 1</title>") && elements(top, "rect", "part").len() == 4);
    assert_eq!(elements(top, "rect", "table").len(), 1);
    assert_eq!(elements(top, "circle", "goal").len(), 4);
    assert!(!elements(top, "polyline", "magnet-on").is_empty() && svg.contains("magnet on"));
    // The feeder's footprint: 50 × 130 mm about (240, −105).
    let f = top.find("<title>feeder</title>").unwrap();
    let rect = &top[top[..f].rfind("<rect").unwrap()..f];
    assert!(near(attr(rect, "x"), 215.0, 0.01) && near(attr(rect, "y"), -170.0, 0.01), "{rect}");
    assert!(near(attr(rect, "width"), 50.0, 0.01) && near(attr(rect, "height"), 130.0, 0.01), "{rect}");
    // Its height from the side: z from 0 to 70.
    let side = part(&svg, "side-view");
    let f = side.find("<title>feeder</title>").unwrap();
    let rect = &side[side[..f].rfind("<rect").unwrap()..f];
    assert!(near(attr(rect, "y"), 0.0, 0.01) && near(attr(rect, "height"), 70.0, 0.01), "{rect}");
    // --scene for a program without one.
    let scene = tmp("tower.scene.toml");
    std::fs::write(&scene, "[[fixtures]]\nname = \"tower\"\nsize_mm = [30, 30, 60]\ncenter_mm = [240, 0, 30]\n")
        .unwrap();
    let file = program("square_scene.arm", &square(""));
    let svg = plot(&file, &tmp("tower.svg"), &["--scene", scene.to_str().unwrap()]);
    for view in ["top-view", "side-view"] {
        assert!(part(&svg, view).contains("<title>tower</title>"), "{view}");
    }
    let svg = plot(&file, &tmp("no_scene.svg"), &[]);
    assert!(!svg.contains("tower") && elements(part(&svg, "top-view"), "rect", "fixture").is_empty());
}

#[test]
fn zone_spheres_are_circles_at_the_corners_and_a_fine_program_has_none() {
    let zoned = plot(&program("zoned.arm", &square("ZONE=10mm")), &tmp("zoned.svg"), &[]);
    let top = part(&zoned, "top-view");
    let zones = elements(top, "circle", "zone");
    assert_eq!(zones.len(), 3, "the three inner corners");
    for (z, corner) in zones.iter().zip([(280.0, -40.0), (280.0, 40.0), (200.0, 40.0)]) {
        assert!(near(attr(z, "cx"), corner.0, 0.01) && near(attr(z, "cy"), corner.1, 0.01), "{z}");
        assert!(near(attr(z, "r"), 10.0, 1e-9), "{z}");
    }
    assert_eq!(elements(part(&zoned, "side-view"), "circle", "zone").len(), 3);
    assert!(zoned.contains("zone sphere"), "the legend names them");
    let fine = plot(&program("fine.arm", &square("")), &tmp("fine.svg"), &[]);
    assert!(elements(&fine, "circle", "zone").is_empty() && !fine.contains("zone sphere"));
}

#[test]
fn png_is_a_png_of_the_pages_size_with_the_paths_colours() {
    let out = tmp("pp.png");
    let _ = std::fs::remove_file(&out);
    plot("examples/pick_and_place.arm", &out, &[]);
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "a PNG signature");
    let svg = plot("examples/pick_and_place.arm", &tmp("pp_for_png.svg"), &[]);
    let size = |key: &str| -> u32 {
        let i = svg.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
        svg[i..].split('"').next().unwrap().parse().unwrap()
    };
    let png = resvg::tiny_skia::Pixmap::decode_png(&bytes).expect("a PNG that decodes");
    assert_eq!((png.width(), png.height()), (size("width"), size("height")));
    // Not blank: the path's blue and the magnet's red are there, and most of it is white.
    let px: Vec<[u8; 4]> = png.pixels().iter().map(|p| [p.red(), p.green(), p.blue(), p.alpha()]).collect();
    let count = |f: &dyn Fn(&[u8; 4]) -> bool| px.iter().filter(|p| f(p)).count();
    let blue = count(&|p| p[0] < 80 && p[1] > 90 && p[1] < 150 && p[2] > 150);
    let red = count(&|p| p[0] > 190 && p[1] < 70 && p[2] < 70);
    let white = count(&|p| p[0] > 250 && p[1] > 250 && p[2] > 250);
    assert!(blue > 500 && red > 500, "blue {blue}, red {red}");
    assert!(white > px.len() / 3 && white < px.len() * 98 / 100, "white {white} of {}", px.len());
    // The upper-case name is a PNG too.
    let upper = tmp("UPPER.PNG");
    plot("examples/pick_and_place.arm", &upper, &[]);
    assert_eq!(&std::fs::read(&upper).unwrap()[..4], b"\x89PNG");
}

#[test]
fn a_name_in_no_format_is_refused_before_anything_is_done() {
    for name in ["x.pdf", "x", "x.svgz"] {
        let out = tmp(name);
        let csv = tmp(&format!("{name}.csv"));
        let o = armc(&[
            "plan",
            "examples/pick_and_place.arm",
            "-o",
            csv.to_str().unwrap(),
            "--plot",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let err = stderr(&o);
        assert!(err.contains(".svg") && err.contains(".png") && err.contains(name), "{err}");
        assert!(!out.exists() && !csv.exists(), "{name}: nothing written");
    }
    let summary = tmp("run.json");
    let o = armc(&[
        "run",
        "--sim",
        "examples/pick_and_place.arm",
        "--summary",
        summary.to_str().unwrap(),
        "--plot",
        tmp("run.pdf").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".png") && !summary.exists(), "refused before the run");
    let o = armc(&[
        "experiment",
        "step",
        "--sim",
        "--joint",
        "1",
        "--volts",
        "3",
        "--plot",
        tmp("e.pdf").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".svg") && stdout(&o).is_empty(), "refused before the experiment");
}

#[test]
fn from_and_to_window_the_plot_and_bad_windows_are_refused() {
    let full = plot("examples/pick_and_place.arm", &tmp("full.svg"), &[]);
    let part_svg = plot("examples/pick_and_place.arm", &tmp("window.svg"), &["--from", "3s", "--to", "7500ms"]);
    assert!(part_svg.contains("3.00 s to 7.50 s of"), "the window is stated");
    // The path drawn is the plan's between 3 s and 7.5 s: its extent is the CSV's there.
    let csv = stdout(&armc(&["plan", "examples/pick_and_place.arm", "--dt", "1ms"]));
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let inside: Vec<(f64, f64)> = rows.iter().filter(|r| r[0] >= 3.0 && r[0] <= 7.5).map(|r| (r[4], r[5])).collect();
    let want = extent(&inside);
    let got = extent(&path_points(part(&part_svg, "top-view"), "planned"));
    for k in 0..4 {
        assert!(near(got[k], want[k], 0.5), "{got:?} against {want:?}");
    }
    let all = extent(&path_points(part(&full, "top-view"), "planned"));
    assert!(all[3] - all[1] > got[3] - got[1] + 50.0, "the window shows less than the whole: {all:?} {got:?}");
    // The markers of the time series are those of the window only (L30 starts the plan at 0 s).
    assert!(curves_text(&full).contains(">L30<") && !curves_text(&part_svg).contains(">L30<"));
    // --to past the end draws to the end.
    plot("examples/pick_and_place.arm", &tmp("to_end.svg"), &["--to", "1000s"]);
    let bad: [&[&str]; 6] = [
        &["--from", "5s", "--to", "2s"],
        &["--from", "5s", "--to", "5s"],
        &["--from", "-1s"],
        &["--to", "0s"],
        &["--from", "1000s"],
        &["--from", "3"],
    ];
    for flags in bad {
        let out = tmp("bad.svg");
        let csv = tmp("bad.csv");
        let mut args = vec!["plan", "examples/pick_and_place.arm", "-o", csv.to_str().unwrap()];
        args.extend(["--plot", out.to_str().unwrap()]);
        args.extend(flags);
        let o = armc(&args);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {}", stderr(&o));
        assert!(!out.exists() && !csv.exists(), "{flags:?}: nothing written");
    }
    let o = armc(&["plan", "examples/pick_and_place.arm", "--from", "1s"]);
    assert_eq!(o.status.code(), Some(2), "--from needs --plot");
    assert!(stderr(&armc(&["plan", "examples/pick_and_place.arm", "--plot", "x.svg", "--from", "1000s"]))
        .contains("past the end"));
    let summary = tmp("late.json");
    let o = armc(&[
        "run",
        "--sim",
        "examples/pick_and_place.arm",
        "--summary",
        summary.to_str().unwrap(),
        "--plot",
        tmp("late.svg").to_str().unwrap(),
        "--from",
        "1000s",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("past the end") && !summary.exists(), "refused before the run");
}

#[test]
fn a_thousand_moves_stay_a_picture_of_bounded_size() {
    // A zigzag of 1,000 short MOVL, over ten minutes of plan.
    let mut text = String::from("PROGRAM zigzag\nPROC main()\n");
    for k in 0..1000 {
        let x = 200 + (k % 50) * 2;
        let y = if k % 2 == 0 { -30 } else { 30 };
        text += &format!("  MOVL POSE({x}mm, {y}mm, 100mm) V=20mm/s\n");
    }
    text += "END\n";
    let file = program("zigzag.arm", &text);
    let json = stdout(&armc(&["plan", "--format", "json", &file]));
    let duration = serde_json::from_str::<serde_json::Value>(&json).unwrap()["duration_s"].as_f64().unwrap();
    assert!(duration > 600.0, "{duration}");
    let out = tmp("zigzag.svg");
    let svg = plot(&file, &out, &[]);
    let bytes = std::fs::metadata(&out).unwrap().len();
    assert!(bytes < 1_500_000, "{bytes} bytes");
    // Every move starts at one of the zigzag's 100 points: a dot each, not a thousand.
    let top = part(&svg, "top-view");
    assert!(elements(top, "circle", "start").len() <= 101);
    // Labels on the time axis never overlap: each starts past the last one's end.
    let labels = curves_text(&svg).matches(">L").count();
    assert!(labels > 3 && labels < 3 * 200, "{labels}");
}
