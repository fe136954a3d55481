//! `armc view` end to end: the page written beside the program or to -o, exit statuses as
//! `run --sim`'s (3 with the page written after a collision, 1 with no page), the data inside the
//! page against the plan, the twin's trace and the arm's own shapes, its size, a recorded real
//! arm (`--trace`) and a bad one, and `--serve`.

use crate::common;
use common::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The JSON inside a page's `<script type="application/json" id="armc-data">`.
fn data_of(page: &Path) -> (String, Value) {
    let html = std::fs::read_to_string(page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
    let open = r#"<script type="application/json" id="armc-data">"#;
    let start = html.find(open).expect("the data's script") + open.len();
    let len = html[start..].find("</script>").expect("its end");
    let data = serde_json::from_str(&html[start..start + len]).expect("the data parses");
    (html, data)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// The example and its scene, copied to a folder of their own.
fn copied_example(dir: &str) -> PathBuf {
    let program = tmp(dir, "pick_and_place.arm");
    for f in ["pick_and_place.arm", "pick_and_place.scene.toml"] {
        std::fs::copy(root().join("examples").join(f), program.with_file_name(f)).unwrap();
    }
    program
}

/// The example's plan, made in this process as the binary makes it.
fn plan_of(program: &str) -> armc_planner::plan::Plan {
    let path = root().join(program);
    let source = armc_lang::SourceFile::new(program, std::fs::read_to_string(&path).unwrap());
    let choice = armc_lang::RobotChoice {
        command_line: None,
        program_dir: path.parent().map(Path::to_path_buf),
        read: armc::files::description_reader(),
    };
    let c = armc_lang::compile(&source, &choice, &armc_lang::eval::Options::default());
    armc_planner::build::plan(c.motion_program().expect("the example compiles"))
}

#[test]
fn the_page_is_written_beside_the_program_and_with_o() {
    let program = copied_example("view-beside");
    let o = armc(&["view", program.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = program.with_file_name("pick_and_place.view.html");
    assert!(stdout(&o).contains(&page.display().to_string()), "prints the path: {}", stdout(&o));
    let (html, data) = data_of(&page);
    assert_eq!(data["format"], "armc-view 1");
    assert_eq!(data["title"], "pick_and_place.arm");
    assert_eq!(data["exit_status"], 0);
    assert!(html.contains("<title>pick_and_place.arm"));
    for k in ["{{TITLE}}", "{{STYLE}}", "{{DATA}}", "{{THREE}}", "{{VIEWER}}"] {
        assert!(!html.contains(k), "{k} left unfilled");
    }
    let out = tmp("view-beside", "elsewhere.html");
    let o = armc(&["view", program.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(data_of(&out).1["plan"], data["plan"], "the same run, the same data");
    // Never over an input.
    let o = armc(&["view", program.to_str().unwrap(), "-o", program.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("refusing to write over an input"), "{}", stderr(&o));
}

#[test]
fn a_colliding_program_exits_3_with_its_page_showing_the_collision() {
    let out = tmp("view-collide", "crash.html");
    let o = armc(&["view", "tests/fixtures/sweep_through_cubes.arm", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let (_, data) = data_of(&out);
    assert_eq!(data["exit_status"], 3);
    let incidents = data["incidents"].as_array().unwrap();
    let crash = incidents.iter().find(|i| i["kind"] == "collision").expect("the collision");
    let (t, p) = (crash["t"].as_f64().unwrap(), floats(&crash["p"]));
    assert!(t > 0.0 && t < data["plan"]["n"].as_f64().unwrap() * data["plan"]["dt_s"].as_f64().unwrap());
    // Where the tool drove into the cubes: on the feeder's line, at the cubes' height.
    assert!((p[0] - 230.0).abs() < 15.0 && p[1] < -10.0 && p[2] < 100.0, "{p:?}");
    // The twin stopped there: its series end at the crash.
    let twin_end = data["twin"]["n"].as_f64().unwrap() * data["twin"]["dt_s"].as_f64().unwrap();
    assert!(twin_end < t + 0.1, "{twin_end} vs {t}");
}

#[test]
fn a_program_with_errors_exits_1_and_writes_no_page() {
    let program = tmp("view-errors", "bad.arm");
    std::fs::copy(root().join("examples/errors/names_scopes.arm"), &program).unwrap();
    let o = armc(&["view", program.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!program.with_file_name("bad.view.html").exists());
}

#[test]
fn the_data_holds_every_piece_part_and_line_and_the_plan_and_twin_as_they_are() {
    let out = tmp("view-data", "pick.html");
    let trace = tmp("view-data", "sim.csv");
    let o = armc(&["view", "examples/pick_and_place.arm", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let size = std::fs::metadata(&out).unwrap().len();
    assert!(size < 3 << 20, "the pick-and-place page is {size} bytes, not under 3 MB");
    let (_, d) = data_of(&out);

    // The arm: the twin's own pieces, in mm.
    let robot = armc_robot::Robot::default_robot();
    let shapes = armc_cell::arm::ArmShapes::from_robot(&robot).unwrap();
    let pieces = d["arm"]["pieces"].as_array().unwrap();
    assert_eq!(pieces.len(), shapes.pieces.len());
    for (p, s) in pieces.iter().zip(&shapes.pieces) {
        assert_eq!(p["name"], s.solid.as_str());
        assert_eq!(p["link"], s.link.frame());
        let half = s.shape.as_cuboid().unwrap().half_extents;
        let h = floats(&p["half_mm"]);
        assert!((h[0] - half.x as f64 * 1000.0).abs() < 1e-2, "{h:?} vs {half:?}");
        let at = floats(&p["local"]["p"]);
        assert!((at[2] - s.local.translation.z as f64 * 1000.0).abs() < 1e-2);
    }
    assert_eq!(floats(&d["arm"]["d_mm"]), [robot.geometry.d1_mm, robot.geometry.d2_mm, robot.geometry.d3_mm]);
    assert!(
        pieces.iter().any(|p| p["motion"].get("parallel").is_some()) && pieces.iter().any(|p| p["motion"] == "level")
    );

    // The cell: every part and goal of the scene.
    let scene_text = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    let scene = armc_cell::scene::Scene::from_toml(&scene_text, "scene").unwrap();
    let parts = d["cell"]["parts"].as_array().unwrap();
    assert_eq!(parts.len(), scene.parts.len());
    for (p, s) in parts.iter().zip(&scene.parts) {
        assert_eq!(p["name"], s.name.as_str());
        assert_eq!(floats(&p["p"]), s.center_mm);
    }
    assert_eq!(d["cell"]["goals"].as_array().unwrap().len(), scene.goals.len());
    assert_eq!(d["cell"]["solids"][0]["kind"], "table");

    // Every line with a motion, at its first motion's start.
    let plan = plan_of("examples/pick_and_place.arm");
    let lines = d["lines"].as_array().unwrap();
    for s in plan.segments.iter().filter(|s| s.kind != armc_planner::plan::SegmentKind::Print) {
        let l = lines.iter().find(|l| l["line"] == s.line).unwrap_or_else(|| panic!("line {} missing", s.line));
        assert!(l["t"].as_f64().unwrap() <= s.t_start + 1e-4);
    }
    let kinds: Vec<&str> = d["plan"]["moves"].as_array().unwrap().iter().map(|m| m["kind"].as_str().unwrap()).collect();
    assert!(kinds.contains(&"WAIT") && kinds.contains(&"MAGNET") && kinds.contains(&"MOVL"), "{kinds:?}");
    let first_pick = plan.segments.iter().find(|s| s.line == 15).unwrap().t_start;
    assert!((lines.iter().find(|l| l["line"] == 15).unwrap()["t"].as_f64().unwrap() - first_pick).abs() < 1e-4);

    // The plan's samples are Plan::sample's.
    let (dt, n) = (d["plan"]["dt_s"].as_f64().unwrap(), d["plan"]["n"].as_u64().unwrap() as usize);
    assert!(dt > 0.0 && dt <= 0.04 + 1e-12 && (n as f64 - 1.0) * dt <= plan.duration + 1e-9);
    let (q, tcp, magnet) = (floats(&d["plan"]["joints_deg"]), floats(&d["plan"]["tcp_mm"]), &d["plan"]["magnet"]);
    assert_eq!((q.len(), tcp.len(), floats(&d["plan"]["speed_mm_s"]).len()), (3 * n, 3 * n, n));
    for k in (0..n).step_by(7) {
        let s = plan.sample(k as f64 * dt);
        for j in 0..3 {
            assert!((q[3 * k + j] - s.joints[j]).abs() <= 0.0005 + 1e-9, "t = {}: {:?}", s.t, s.joints);
            assert!((tcp[3 * k + j] - s.tcp[j]).abs() <= 0.005 + 1e-9);
        }
        assert_eq!(magnet[k], u8::from(s.magnet));
    }
    assert!(magnet.as_array().unwrap().iter().any(|m| m == 1), "the magnet is switched on");

    // The twin's samples are the rows of `run --sim --trace` at those times.
    let o = armc(&["run", "--sim", "examples/pick_and_place.arm", "--trace", trace.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').take(17).map(|c| c.parse().unwrap_or(f64::NAN)).collect()).collect();
    let tw = &d["twin"];
    let (tdt, tn) = (tw["dt_s"].as_f64().unwrap(), tw["n"].as_u64().unwrap() as usize);
    let (tq, ttcp) = (floats(&tw["joints_deg"]), floats(&tw["tcp_mm"]));
    assert!(tn as f64 * tdt >= plan.duration, "the twin runs the whole plan");
    let mut compared = 0;
    for k in 0..tn {
        let t = k as f64 * tdt;
        let Some(r) = rows.iter().find(|r| (r[0] - t).abs() < 5e-5) else { continue };
        for j in 0..3 {
            // Measured j1, j2, j3 are columns 2, 6, 10; x, y, z 13..16.
            assert!(
                (tq[3 * k + j] - r[2 + 4 * j]).abs() <= 0.0006,
                "t = {t}: j{} {} vs {}",
                j + 1,
                tq[3 * k + j],
                r[2 + 4 * j]
            );
            assert!((ttcp[3 * k + j] - r[13 + j]).abs() <= 0.006, "t = {t}: tcp");
        }
        assert_eq!(tw["magnet"][k].as_f64().unwrap(), r[16]);
        compared += 1;
    }
    assert!(compared > tn * 9 / 10, "{compared} of {tn} twin samples found in the trace");
    // Every part has a pose per sample, and the cubes ended where the goals are.
    for (p, goal) in tw["parts"].as_array().unwrap().iter().zip(&scene.goals) {
        let (pp, pq) = (floats(&p["p"]), floats(&p["q"]));
        assert_eq!((pp.len(), pq.len()), (3 * tn, 4 * tn));
        for q in pq.chunks(4) {
            let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-4, "{} turned by {q:?}", goal.part);
        }
        let end = &pp[3 * tn - 3..];
        assert!(
            (0..3).all(|j| (end[j] - goal.center_mm[j]).abs() < goal.tolerance_mm),
            "{} ends at {end:?}",
            goal.part
        );
    }
    assert_eq!(d["real"], Value::Null);
}

/// A recorded run of the real arm (here `armc emulate`'s, brought HOME first so that its clock
/// starts before the program's) is the `real` arm, on the plan's clock.
#[cfg(unix)]
#[test]
fn a_real_trace_is_the_real_arm_aligned_to_the_plan_and_a_bad_one_is_named() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--start-joints", "20", "70", "-100"]);
    let trace = tmp("view-real", "real.csv");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("moving it to HOME first"), "{}", stderr(&o));
    drop(emu);
    let out = tmp("view-real", "real.html");
    let o = armc(&["view", "examples/units_demo.arm", "--trace", trace.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, d) = data_of(&out);
    let real = &d["real"];
    let (dt, n) = (real["dt_s"].as_f64().unwrap(), real["n"].as_u64().unwrap() as usize);
    let offset = real["offset_s"].as_f64().unwrap();
    assert!(offset > 0.2, "the move to HOME came first: the program starts {offset} s into the trace");
    let (q, gap) = (floats(&real["joints_deg"]), floats(&real["gap_deg"]));
    assert_eq!((q.len(), gap.len(), floats(&real["tcp_mm"]).len()), (3 * n, 3 * n, 3 * n));
    let plan = plan_of("examples/units_demo.arm");
    assert!(n as f64 * dt > plan.duration * 0.9, "{n} samples");
    // Aligned, the real arm follows the plan (the emulator's ideal servos lag by a report or two).
    let worst = (0..n)
        .map(|k| {
            let s = plan.sample(k as f64 * dt);
            (0..3).map(|j| (q[3 * k + j] - s.joints[j]).abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(worst < 6.0, "the real arm is {worst}° from the plan");
    // Misaligned by half a second it would not be.
    let shifted = (0..n)
        .map(|k| {
            let s = plan.sample(k as f64 * dt + 0.5);
            (0..3).map(|j| (q[3 * k + j] - s.joints[j]).abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(shifted > worst * 2.0, "{shifted} vs {worst}");

    // A bad line: exit 2, the file and the line named, no page.
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[4] = lines[4].replacen(',', ",oops,", 1);
    let bad = tmp("view-real", "bad.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let out = tmp("view-real", "bad.html");
    let o = armc(&["view", "examples/units_demo.arm", "--trace", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&bad.display().to_string()) && stderr(&o).contains("line 5"), "{}", stderr(&o));
    assert!(!out.exists());
    let o = armc(&["view", "examples/units_demo.arm", "--trace", "/no/such.csv", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/no/such.csv"), "{}", stderr(&o));
}

#[test]
fn serve_answers_get_of_the_page_and_404_otherwise() {
    use std::io::{BufRead, Read, Write};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(["view", "examples/units_demo.arm", "--serve", "--addr", "127.0.0.1:0"])
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut addr = None;
    let mut line = String::new();
    while out.read_line(&mut line).unwrap() > 0 {
        if let Some(a) = line.trim().strip_prefix("serving http://") {
            addr = Some(a.trim_end_matches('/').to_string());
            break;
        }
        line.clear();
    }
    let addr = addr.unwrap_or_else(|| {
        let _ = child.kill();
        panic!("no `serving` line")
    });
    let get = |path: &str| {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        write!(s, "GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n").unwrap();
        let mut answer = String::new();
        s.read_to_string(&mut answer).unwrap();
        answer
    };
    let page = get("/");
    let index = get("/index.html");
    let missing = get("/secret");
    let _ = child.kill();
    let _ = child.wait();
    assert!(page.starts_with("HTTP/1.1 200 OK"), "{}", &page[..page.len().min(200)]);
    assert!(page.contains(r#"id="armc-data""#) && page.contains("units_demo.arm"));
    assert!(index.starts_with("HTTP/1.1 200 OK"));
    assert!(missing.starts_with("HTTP/1.1 404"), "{missing}");
    assert!(!root().join("examples/units_demo.view.html").exists(), "served, not written without -o");
    // An address it cannot listen on is a usage error, before anything runs; --addr needs --serve.
    let o = armc(&["view", "examples/units_demo.arm", "--serve", "--addr", "nonsense"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot listen on nonsense"), "{}", stderr(&o));
    let o = armc(&["view", "examples/units_demo.arm", "--addr", "127.0.0.1:0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn zones_are_the_plans_fly_by_targets_with_their_radii() {
    let out = tmp("view-zones", "shapes.html");
    let o = armc(&["view", "examples/draw_shapes.arm", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, d) = data_of(&out);
    let plan = plan_of("examples/draw_shapes.arm");
    let expected: Vec<_> = plan.segments.iter().filter(|s| s.is_move() && s.zone_mm.is_some_and(|z| z > 0.0)).collect();
    let zones = d["plan"]["zones"].as_array().unwrap();
    assert!(!expected.is_empty());
    assert_eq!(zones.len(), expected.len());
    for (z, s) in zones.iter().zip(expected) {
        let (p, fk) = (floats(&z["p"]), plan.robot.fk(s.q_end));
        assert!((0..3).all(|k| (p[k] - fk[k]).abs() < 0.006), "{p:?} vs {fk:?}");
        assert_eq!(z["r_mm"].as_f64().unwrap(), s.zone_mm.unwrap());
    }
    let moves = d["plan"]["moves"].as_array().unwrap();
    let motions: Vec<_> = plan.segments.iter().filter(|s| s.kind != armc_planner::plan::SegmentKind::Print).collect();
    assert_eq!(moves.len(), motions.len());
    for (m, s) in moves.iter().zip(motions) {
        assert_eq!(m["line"], s.line);
        assert_eq!(m["kind"], s.kind.name().to_uppercase());
        assert!((m["t"].as_f64().unwrap() - s.t_start).abs() < 1e-4);
    }
    assert!(moves.iter().any(|m| m["kind"] == "MOVC"));
}

/// The twin's own trace read as the "real" arm: on the same clock (offset 0) and no gap.
#[test]
fn the_twins_own_trace_as_the_real_arm_has_no_offset_and_no_gap() {
    let trace = tmp("view-self", "sim.csv");
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = tmp("view-self", "self.html");
    let o = armc(&["view", "examples/units_demo.arm", "--trace", trace.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, d) = data_of(&out);
    let offset = d["real"]["offset_s"].as_f64().unwrap();
    assert!(offset.abs() < 0.002, "offset {offset} s");
    let gap = floats(&d["real"]["gap_deg"]);
    let worst = gap.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    assert!(!gap.is_empty() && worst < 0.05, "the twin is {worst}° from itself");
    let (rn, tn) = (d["real"]["n"].as_i64().unwrap(), d["twin"]["n"].as_i64().unwrap());
    assert!((rn - tn).abs() <= 1, "{rn} real samples, {tn} of the twin");
}

/// A fault that is not a collision (an arm too weak for its load) is on the page as an incident,
/// where the TCP was; --robot and --scene are taken as by run --sim.
#[test]
fn a_following_error_is_an_incident_on_the_page() {
    let scene = std::fs::read_to_string(root().join("examples/pick_and_place.scene.toml")).unwrap();
    let heavy = tmp("view-heavy", "heavy.toml");
    std::fs::write(&heavy, scene.replacen("mass_g = 63", "mass_g = 3000", 1)).unwrap();
    let out = tmp("view-heavy", "heavy.html");
    let o = armc(&[
        "view",
        "--robot",
        "tests/fixtures/robots/strong-magnet.toml",
        "examples/pick_and_place.arm",
        "--scene",
        heavy.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let (_, d) = data_of(&out);
    assert_eq!(d["exit_status"], 3);
    let fault = d["incidents"].as_array().unwrap().iter().find(|i| i["kind"] == "following_error").expect("the fault");
    assert!(fault["message"].as_str().unwrap().contains("lags its setpoint"));
    let (t, p) = (fault["t"].as_f64().unwrap(), floats(&fault["p"]));
    let tw = &d["twin"];
    let k = ((t / tw["dt_s"].as_f64().unwrap()).round() as usize).min(tw["n"].as_u64().unwrap() as usize - 1);
    let at = &floats(&tw["tcp_mm"])[3 * k..3 * k + 3];
    assert!((0..3).all(|j| (p[j] - at[j]).abs() < 5.0), "{p:?} vs the twin's {at:?}");
    assert_eq!(d["cell"]["parts"][0]["mass_g"], 3000.0);
}

/// A mirrored run's trace: the page's gap is the mirror's own (twin − measured) at each sample.
#[cfg(unix)]
#[test]
fn a_mirrored_trace_gives_the_mirrors_gap() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let trace = tmp("view-mirror", "mirror.csv");
    let o =
        armc(&["run", "--port", &emu.port, "--mirror", "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    drop(emu);
    let out = tmp("view-mirror", "mirror.html");
    let o = armc(&["view", "examples/units_demo.arm", "--trace", trace.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, d) = data_of(&out);
    let real = &d["real"];
    let (dt, n, offset) =
        (real["dt_s"].as_f64().unwrap(), real["n"].as_u64().unwrap() as usize, real["offset_s"].as_f64().unwrap());
    let gap = floats(&real["gap_deg"]);
    let text = std::fs::read_to_string(&trace).unwrap();
    let rows: Vec<Vec<Option<f64>>> =
        text.lines().skip(1).map(|l| l.split(',').map(|c| c.parse().ok()).collect()).collect();
    let mut compared = 0;
    for k in 0..n {
        let tt = k as f64 * dt + offset;
        let Some(i) = rows.windows(2).position(|w| w[0][0].unwrap() <= tt && tt <= w[1][0].unwrap()) else { continue };
        let (a, b) = (&rows[i], &rows[i + 1]);
        // The gap columns are the last three.
        let (ga, gb) = (&a[a.len() - 3..], &b[b.len() - 3..]);
        if ga.iter().chain(gb).any(Option::is_none) {
            continue;
        }
        let (ta, tb) = (a[0].unwrap(), b[0].unwrap());
        let f = if tb > ta { (tt - ta) / (tb - ta) } else { 0.0 };
        for j in 0..3 {
            let want = ga[j].unwrap() + (gb[j].unwrap() - ga[j].unwrap()) * f;
            assert!(
                (gap[3 * k + j] - want).abs() < 0.002,
                "t = {}: j{} gap {} vs {want}",
                k as f64 * dt,
                j + 1,
                gap[3 * k + j]
            );
        }
        compared += 1;
    }
    assert!(compared > n / 2, "{compared} of {n} samples compared");
}
