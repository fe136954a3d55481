//! The page of `armc view` in a real browser: Debian's Chromium, headless with software WebGL,
//! driven over the DevTools protocol (`devtools.rs`). Each example's page loads from disk with
//! no console error and no network request; the scene holds every piece of the arm and every
//! part; the page's planned TCP follows the plan (`armc plan` CSV) and its twin's TCP the run's
//! trace (`run --sim --trace`) within 1 mm; its posed pieces are Rust's `ArmShapes::pose_of`;
//! a click on a source line moves the cursor to that line's first motion (`plan --format json`);
//! the screenshot is not blank where the arm stands. A page with `--trace` shows the real arm.
//! A page that logs an error and makes a request shows that both are caught. Without
//! `/usr/bin/chromium` these tests fail (`scripts/test` installs it).

use crate::common;
use crate::devtools::Browser;
use armc_cell::arm::ArmShapes;
use armc_robot::{Joints, Robot};
use common::{armc, root, stderr, stdout, tmp, Cores, Turn};
use serde_json::Value;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// One browser at a time: the machine is small.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The turn of a test that opens a browser: one browser at a time, and the cores' busy turn.
fn one_browser() -> (Turn, MutexGuard<'static, ()>) {
    let turn = Cores::Busy.take();
    (turn, ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner()))
}

/// A page open in its own browser.
struct Page_ {
    browser: RefCell<Browser>,
    url: String,
}

/// Opens a page file in a fresh browser and waits for its hook to be ready.
fn open(html: &Path) -> Page_ {
    open_with(html, "")
}

/// Opens a page file with a URL query (`?aa=1`, …).
// headless_chrome's Event has some 200 variants, of which the page's checks want four.
#[allow(clippy::wildcard_enum_match_arm)]
fn open_with(html: &Path, query: &str) -> Page_ {
    let url = format!("file://{}{query}", html.canonicalize().unwrap().display());
    let page = open_url(&url);
    let start = Instant::now();
    while page.eval("!!(window.armcView && window.armcView.ready)") != Value::Bool(true) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the page's hook is not ready: {:?}",
            page.browser.borrow().seen.errors
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    page
}

/// Opens a URL in a fresh browser, once it has loaded.
fn open_url(url: &str) -> Page_ {
    let mut browser = Browser::start();
    browser.navigate(url).unwrap_or_else(|e| panic!("{e}"));
    Page_ { browser: RefCell::new(browser), url: url.to_string() }
}

impl Page_ {
    /// Evaluates an expression in the page (a promise is awaited); its value as JSON.
    fn eval(&self, js: &str) -> Value {
        self.browser.borrow_mut().eval(js).unwrap_or_else(|e| panic!("{e}"))
    }

    fn state(&self) -> Value {
        self.eval("armcView.state()")
    }

    fn seek(&self, t: f64) -> Value {
        self.eval(&format!("armcView.seek({t})"));
        self.state()
    }

    /// What is wrong with what the page did: its errors, and requests but for the page itself.
    fn problems(&self) -> Vec<String> {
        let b = self.browser.borrow();
        let mut problems: Vec<String> = b.seen.errors.clone();
        problems.extend(b.seen.requests.iter().filter(|u| **u != self.url).map(|u| format!("request: {u}")));
        if b.seen.requests.len() > 1 {
            problems.push(format!("{} requests: {:?}", b.seen.requests.len(), b.seen.requests));
        }
        problems
    }

    /// No console error, and no request but the page itself.
    fn assert_clean(&self) {
        let problems = self.problems();
        assert!(problems.is_empty(), "console errors or requests besides the page: {problems:#?}");
    }
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("not a point: {v}"));
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A CSV's rows of numbers (empty cells as NaN), with its header.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|c| c.parse().unwrap_or(f64::NAN)).collect()).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Columns x_mm, y_mm, z_mm at time t, linear between the rows around it.
fn tcp_at(header: &[String], rows: &[Vec<f64>], t: f64) -> [f64; 3] {
    let (ct, cx) = (col(header, "t_s"), col(header, "x_mm"));
    let k = rows.partition_point(|r| r[ct] <= t).clamp(1, rows.len() - 1);
    let (a, b) = (&rows[k - 1], &rows[k]);
    let f = if b[ct] > a[ct] { ((t - a[ct]) / (b[ct] - a[ct])).clamp(0.0, 1.0) } else { 0.0 };
    [0, 1, 2].map(|i| a[cx + i] * (1.0 - f) + b[cx + i] * f)
}

fn run_ok(args: &[&str]) {
    let o = armc(args);
    assert!(o.status.success(), "armc {args:?}: {}", stderr(&o));
}

/// Writes the example's page (and its plan, plan JSON and sim trace); returns the page's path.
fn make_page(example: &str, extra: &[&str]) -> PathBuf {
    let html = tmp("view", &format!("{example}.view.html"));
    let file = format!("examples/{example}.arm");
    let mut args = vec!["view", file.as_str(), "-o", html.to_str().unwrap()];
    args.extend(extra);
    let o = armc(&args);
    assert!(o.status.success(), "armc {args:?}: {}", stderr(&o));
    assert!(stdout(&o).contains(html.to_str().unwrap()), "armc view names its page: {}", stdout(&o));
    html
}

fn the_arm() -> (Robot, ArmShapes) {
    let robot = Robot::default_robot();
    let shapes = ArmShapes::from_robot(&robot).unwrap();
    (robot, shapes)
}

/// Everything the brief asks of one example's page.
fn check_example(example: &str, scene: Option<&str>) {
    let _one = one_browser();
    let file = format!("examples/{example}.arm");
    let plan_csv = tmp("view", &format!("{example}.plan.csv"));
    let plan_json = tmp("view", &format!("{example}.plan.json"));
    let trace = tmp("view", &format!("{example}.trace.csv"));
    run_ok(&["plan", &file, "--dt", "10ms", "-o", plan_csv.to_str().unwrap()]);
    run_ok(&["plan", &file, "--format", "json", "-o", plan_json.to_str().unwrap()]);
    run_ok(&["run", "--sim", &file, "--trace", trace.to_str().unwrap()]);
    let html = make_page(example, &[]);
    let page = open(&html);
    let (robot, shapes) = the_arm();

    // The scene: every piece of the arm (by its solid's name) and every part of the cell.
    let st = page.seek(0.0);
    let mut links: Vec<String> = st["links"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().into()).collect();
    let mut want: Vec<String> = shapes.pieces.iter().map(|p| p.solid.clone()).collect();
    links.sort();
    want.sort();
    assert_eq!(links, want, "{example}: the arm's pieces in the scene");
    let mut parts: Vec<String> =
        st["parts"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().into()).collect();
    let mut want: Vec<String> = match scene {
        Some(s) => {
            let text = std::fs::read_to_string(root().join("examples").join(s)).unwrap();
            armc_cell::scene::Scene::from_toml(&text, s).unwrap().parts.into_iter().map(|p| p.name).collect()
        }
        None => vec![],
    };
    parts.sort();
    want.sort();
    assert_eq!(parts, want, "{example}: the parts in the scene");
    assert_eq!(st["real_links"].as_u64(), Some(0), "{example}: no real arm without a trace");
    assert!(st["real_tcp_mm"].is_null());

    // Scrubbing: the planned TCP is the plan's, the twin's TCP the trace's, within 1 mm.
    let duration = page.eval("armcView.duration").as_f64().unwrap();
    let (ph, prows) = csv(&plan_csv);
    let (th, trows) = csv(&trace);
    let plan_end = prows.last().unwrap()[0];
    assert!((duration - plan_end).abs() < 0.5, "{example}: page {duration} s, plan {plan_end} s");
    for f in [0.03, 0.17, 0.36, 0.52, 0.71, 0.88, 0.99] {
        let t = (f * plan_end * 100.0).round() / 100.0; // on the plan CSV's 10 ms grid
        let st = page.seek(t);
        assert!((st["t"].as_f64().unwrap() - t).abs() < 1e-9, "{example}: seek({t}) gave {}", st["t"]);
        let row = prows.iter().find(|r| (r[0] - t).abs() < 1e-6).unwrap_or_else(|| panic!("plan row at {t}"));
        let planned = [row[col(&ph, "x_mm")], row[col(&ph, "y_mm")], row[col(&ph, "z_mm")]];
        let got = vec3(&st["planned_tcp_mm"]);
        assert!(dist(got, planned) < 1.0, "{example} t={t}: page's planned TCP {got:?}, plan {planned:?}");
        let twin = tcp_at(&th, &trows, t);
        let got = vec3(&st["twin_tcp_mm"]);
        assert!(dist(got, twin) < 1.0, "{example} t={t}: page's twin TCP {got:?}, trace {twin:?}");
    }

    // The posed pieces are Rust's, for a few joint sets.
    for q in [[0.0, 90.0, -90.0], [30.0, 120.0, -60.0], [-45.0, 70.0, -100.0], [60.0, 100.0, -30.0]] {
        let js = Joints::new(q[0], q[1], q[2]);
        let got = page.eval(&format!("armcView.poseArm([{}, {}, {}])", q[0], q[1], q[2]));
        let pieces = got["pieces"].as_array().unwrap();
        assert_eq!(pieces.len(), shapes.pieces.len());
        let poses = shapes.link_poses(js);
        for (piece, p) in shapes.pieces.iter().zip(pieces) {
            assert_eq!(p["name"].as_str().unwrap(), piece.solid);
            let w = shapes.pose_of(piece, &poses);
            let rust = [w.translation.x, w.translation.y, w.translation.z].map(|x| x as f64 * 1000.0);
            let at = vec3(&p["p_mm"]);
            assert!(dist(at, rust) < 0.1, "{example} q={q:?} {}: page {at:?}, Rust {rust:?}", piece.solid);
            let r = w.rotation;
            let pq: Vec<f64> = p["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let dot = pq[0] * r.x as f64 + pq[1] * r.y as f64 + pq[2] * r.z as f64 + pq[3] * r.w as f64;
            assert!(dot.abs() > 1.0 - 1e-5, "{example} q={q:?} {}: page q {pq:?}, Rust {r:?}", piece.solid);
        }
        let tcp = vec3(&got["tcp_mm"]);
        let fk = robot.fk(js);
        assert!(dist(tcp, fk) < 0.1, "{example} q={q:?}: page TCP {tcp:?}, fk {fk:?}");
    }

    // A click on a source line: the cursor at that line's first motion.
    let segs: Value = serde_json::from_str(&std::fs::read_to_string(&plan_json).unwrap()).unwrap();
    let mut first: Vec<(i64, f64)> = vec![];
    for s in segs["segments"].as_array().unwrap() {
        let kind = s["kind"].as_str().unwrap();
        if !["movj", "movl", "movc"].contains(&kind) {
            continue;
        }
        let (line, t) = (s["line"].as_i64().unwrap(), s["t_start_s"].as_f64().unwrap());
        match first.iter_mut().find(|(l, _)| *l == line) {
            Some(e) => e.1 = e.1.min(t),
            None => first.push((line, t)),
        }
    }
    assert!(!first.is_empty(), "{example}: no motion in the plan");
    let picks = [first[0], first[first.len() / 2], first[first.len() - 1]];
    for (line, t) in picks {
        page.seek(duration * 0.5 + 0.123);
        page.eval(&format!("armcView.clickLine({line})"));
        let st = page.state();
        let at = st["t"].as_f64().unwrap();
        assert!((at - t).abs() < 0.01, "{example}: click on line {line}: cursor {at} s, its first motion {t} s");
        assert_eq!(st["line"].as_i64(), Some(line), "{example}: the executing line after the click");
    }

    // The screenshot is not blank where the arm stands.
    page.seek(duration * 0.4);
    assert_not_blank_at_base(&page, &shapes, example);
    page.assert_clean();
}

/// Pixels around the arm's base on a screenshot: varied, and unlike the page's background.
fn assert_not_blank_at_base(page: &Page_, _shapes: &ArmShapes, example: &str) {
    page.eval("armcView.rendered()");
    let base = page.eval("armcView.project([0, 0, armcView.data.arm.d_mm[0] / 2])");
    let dpr = page.eval("window.devicePixelRatio").as_f64().unwrap();
    let (x, y) = (base[0].as_f64().unwrap() * dpr, base[1].as_f64().unwrap() * dpr);
    let png = page.browser.borrow_mut().screenshot_png().unwrap_or_else(|e| panic!("{e}"));
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let (w, h) = (info.width as i64, info.height as i64);
    let background = [0xee, 0xf0, 0xf3];
    let (mut differ, mut total, mut colours) = (0, 0, std::collections::HashSet::new());
    for dy in -30..=30 {
        for dx in -30..=30 {
            let (px, py) = (x as i64 + dx, y as i64 + dy);
            if px < 0 || py < 0 || px >= w || py >= h {
                continue;
            }
            let i = ((py * w + px) as usize) * ch;
            let c = [buf[i], buf[i + 1], buf[i + 2]];
            total += 1;
            colours.insert(c);
            if (0..3).any(|k| (c[k] as i32 - background[k]).abs() > 24) {
                differ += 1;
            }
        }
    }
    assert!(total > 1000, "{example}: the base at ({x}, {y}) is off the screenshot ({w}x{h})");
    assert!(
        differ * 4 > total,
        "{example}: around the base only {differ} of {total} pixels differ from the background"
    );
    assert!(colours.len() > 3, "{example}: around the base only {} colours", colours.len());
}

#[test]
fn pick_and_place_page() {
    check_example("pick_and_place", Some("pick_and_place.scene.toml"));
}

#[test]
fn palletize_page() {
    check_example("palletize", Some("palletize.scene.toml"));
}

#[test]
fn stack_page() {
    check_example("stack", Some("stack.scene.toml"));
}

#[test]
fn drawing_page() {
    check_example("drawing", None);
}

/// The examples without a cell: the arm alone on the twin.
#[test]
fn pages_of_the_examples_without_a_cell() {
    for example in WITHOUT_A_CELL {
        check_example(example, None);
    }
}

const WITHOUT_A_CELL: [&str; 4] = ["draw_shapes", "procedures", "units_demo", "frames"];

/// Every program in `examples/` has its page tested here: a new example must join a list above.
#[test]
fn every_example_has_its_page_tested() {
    let tested = ["pick_and_place", "palletize", "stack", "drawing"];
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "arm") {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            if !tested.contains(&name.as_str()) && !WITHOUT_A_CELL.contains(&name.as_str()) {
                missing.push(name);
            }
        }
    }
    assert!(missing.is_empty(), "examples whose page no test opens: {missing:?}");
}

/// The checks of the pages above cannot pass for want of looking: a page that logs an error,
/// throws an exception and asks a server (the test's own, on loopback) for a URL has all three
/// caught: `problems`, which `assert_clean` asserts empty, names them.
#[test]
fn a_page_that_logs_an_error_and_makes_a_request_is_caught() {
    let _one = one_browser();
    let server = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let asked = format!("http://127.0.0.1:{}/a-deliberate-request", server.local_addr().unwrap().port());
    let html = tmp("view", "deliberate.html");
    let text = format!(
        "<!doctype html><meta charset=\"utf-8\"><title>deliberate</title>\n<script>\n\
         console.error(\"a deliberate error\");\n\
         fetch(\"{asked}\").catch(() => {{}});\n\
         setTimeout(() => {{ throw new Error(\"a deliberate exception\"); }}, 0);\n</script>\n"
    );
    std::fs::write(&html, text).unwrap();
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    let page = open_url(&url);
    let all = page
        .browser
        .borrow_mut()
        .wait_until(Duration::from_secs(30), |s| {
            s.errors.iter().any(|e| e == "console.error: a deliberate error")
                && s.errors.iter().any(|e| e.starts_with("exception: Error: a deliberate exception"))
                && s.requests.contains(&asked)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let problems = page.problems();
    assert!(all, "the deliberate error, exception and request are not all caught: {problems:#?}");
    assert_eq!(page.browser.borrow().seen.requests.first(), Some(&url), "the page itself first");
    assert!(problems.contains(&format!("request: {asked}")), "{problems:#?}");
    assert!(problems.iter().any(|p| p == "console.error: a deliberate error"), "{problems:#?}");
}

/// A page with a real trace (here the twin's own trace, written by `run --sim --trace`, in the
/// format `run --port --trace` writes): the translucent real arm is there, its TCP where the
/// trace has it.
#[test]
fn real_arm_from_a_trace() {
    let _one = one_browser();
    let trace = tmp("view", "real.trace.csv");
    run_ok(&["run", "--sim", "examples/pick_and_place.arm", "--trace", trace.to_str().unwrap()]);
    let html = make_page("pick_and_place", &["--trace", trace.to_str().unwrap()]);
    let page = open(&html);
    let (_, shapes) = the_arm();
    let duration = page.eval("armcView.duration").as_f64().unwrap();
    // The trace's clock is aligned to the plan's by `armc view`: the data says by how much.
    let offset = page.eval("armcView.data.real.offset_s").as_f64().unwrap();
    let (th, trows) = csv(&trace);
    for f in [0.2, 0.5, 0.8] {
        let st = page.seek(duration * f);
        assert_eq!(st["real_links"].as_u64(), Some(shapes.pieces.len() as u64), "the real arm's pieces");
        let t = st["t"].as_f64().unwrap();
        let (real, recorded) = (vec3(&st["real_tcp_mm"]), tcp_at(&th, &trows, t + offset));
        assert!(dist(real, recorded) < 1.0, "t={t}: the real arm's TCP {real:?}, the trace's {recorded:?}");
    }
    page.assert_clean();
}

/// A ten-minute program (a long loop of moves over the pick-and-place cell), and the
/// pick-and-place example for comparison, played in the page: prints the frames per second the
/// page measured (`armcView.fps()`) and the page's size. A
/// measurement for the README's Performance table, not an assertion on speed: run it with
/// `scripts/view-fps` (`cargo test --test e2e -- --ignored --nocapture view::ten_minute`).
#[test]
#[ignore]
fn ten_minute_program_fps() {
    let _one = one_browser();
    let program = tmp("view", "ten_minutes.arm");
    let scene = root().join("examples/pick_and_place.scene.toml");
    let mut text = format!("PROGRAM ten_minutes\nSCENE \"{}\"\n\nPROC main()\n  MOVJ HOME\n", scene.display());
    text.push_str("  FOR i = 0 TO 99 DO\n");
    text.push_str("    MOVJ POSE(240mm, -60mm, 160mm)\n    MOVL POSE(240mm, 60mm, 160mm) V=40mm/s\n");
    text.push_str("    MOVL POSE(180mm, 60mm, 200mm) V=40mm/s\n  END\n  MOVJ HOME\nEND\n");
    std::fs::write(&program, text).unwrap();
    let html = tmp("view", "ten_minutes.view.html");
    let o = armc(&["view", program.to_str().unwrap(), "-o", html.to_str().unwrap()]);
    assert!(html.exists(), "armc view wrote no page: {}", stderr(&o));
    let size = std::fs::metadata(&html).unwrap().len();
    let small = make_page("pick_and_place", &[]);
    let small_size = std::fs::metadata(&small).unwrap().len();
    let runs =
        [(&small, small_size, "", 1.0), (&html, size, "", 1.0), (&html, size, "", 4.0), (&html, size, "?aa=1", 1.0)];
    for (html, size, query, speed) in runs {
        let page = open_with(html, query);
        let duration = page.eval("armcView.duration").as_f64().unwrap();
        page.eval(&format!("armcView.seek({}), armcView.setSpeed({speed}), armcView.play(), true", duration * 0.3));
        std::thread::sleep(Duration::from_secs(10));
        let fps = page.eval("armcView.fps()").as_f64().unwrap();
        page.eval("armcView.pause(), true");
        let aa = if query.is_empty() { String::new() } else { format!(" with {query}") };
        let name = html.file_name().unwrap().to_string_lossy();
        println!("{name} ({duration:.0} s, page {:.2} MB): {fps:.1} fps playing at {speed}x{aa}", size as f64 / 1e6);
        page.assert_clean();
    }
}

/// A colliding program (`armc view` exits 3, the page written): its incidents are markers on the
/// timeline and spheres in the scene where the run had them, and a click on a marker moves the
/// cursor to its time.
#[test]
fn incidents_on_the_timeline_and_in_the_scene() {
    let _one = one_browser();
    let html = tmp("view", "sweep_through_cubes.view.html");
    let o = armc(&["view", "tests/fixtures/sweep_through_cubes.arm", "-o", html.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let page = open(&html);
    let incidents = page.eval("armcView.data.incidents");
    let incidents = incidents.as_array().unwrap();
    assert!(!incidents.is_empty(), "the collision is in the page's data");
    let markers = page.eval("document.querySelectorAll('#markers .marker').length").as_u64().unwrap();
    assert_eq!(markers, incidents.len() as u64, "a marker per incident");
    let st = page.seek(0.0);
    let spheres = st["incidents"].as_array().unwrap();
    assert_eq!(spheres.len(), incidents.iter().filter(|i| !i["p"].is_null()).count());
    for (s, i) in spheres.iter().zip(incidents) {
        assert!(dist(vec3(&s["p_mm"]), vec3(&i["p"])) < 1e-6, "{s} at {i}");
    }
    let t = page.eval("document.querySelector('#markers .marker').click(), armcView.state().t");
    let first = incidents[0]["t"].as_f64().unwrap();
    assert!((t.as_f64().unwrap() - first).abs() < 1e-6, "a click on the first marker: cursor {t}, incident at {first}");
    page.assert_clean();
}
