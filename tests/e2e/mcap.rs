//! Traces as MCAP (docs/traces.md): `run --sim --trace F.mcap`, `plan -o F.mcap` and
//! `run --port --trace F.mcap` (also `--mirror`, also stopped by Ctrl-C) write files that the
//! `mcap` crate's reader reads back, with the documented topics, one message per CSV row, and the
//! CSV's values.

use crate::common;
use common::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("mcap", name)
}

/// An MCAP file read back: each topic's messages (log time in ns, the JSON), in the file's
/// order; the summary's message count per topic; the schema name per topic.
struct Read {
    topics: BTreeMap<String, Vec<(u64, Value)>>,
    counted: BTreeMap<String, u64>,
    schemas: BTreeMap<String, String>,
}

impl Read {
    fn of(&self, topic: &str) -> &[(u64, Value)] {
        self.topics.get(topic).map(Vec::as_slice).unwrap_or_else(|| panic!("no topic {topic}"))
    }

    fn names(&self) -> Vec<&str> {
        self.counted.keys().map(String::as_str).collect()
    }
}

fn read_mcap(path: &Path) -> Read {
    let bytes = std::fs::read(path).unwrap();
    let mut topics: BTreeMap<String, Vec<(u64, Value)>> = BTreeMap::new();
    let mut schemas = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("every record reads");
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let body: Value = serde_json::from_slice(&schema.data).expect("the schema is JSON");
        assert_eq!(body["title"].as_str(), Some(schema.name.as_str()), "{body}");
        schemas.insert(m.channel.topic.clone(), schema.name.clone());
        let v: Value = serde_json::from_slice(&m.data).expect("a JSON message");
        let ns = v["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000 + v["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(ns, m.log_time, "the message's timestamp is its log time");
        topics.entry(m.channel.topic.clone()).or_default().push((m.log_time, v));
    }
    // The summary section is there (finish() ran): its counts are the messages read.
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    let stats = summary.stats.expect("statistics");
    let counted: BTreeMap<String, u64> = summary
        .channels
        .values()
        .map(|c| (c.topic.clone(), stats.channel_message_counts.get(&c.id).copied().unwrap_or(0)))
        .collect();
    for (topic, n) in &counted {
        assert_eq!(topics.get(topic).map_or(0, Vec::len) as u64, *n, "{topic}");
    }
    Read { topics, counted, schemas }
}

/// A CSV file: its header and its rows, as strings.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn num(row: &[String], header: &[String], column: &str) -> f64 {
    let k = header.iter().position(|h| h == column).unwrap_or_else(|| panic!("no column {column}"));
    row[k].parse().unwrap_or_else(|_| panic!("{column} = {:?}", row[k]))
}

fn close(a: f64, b: f64, tolerance: f64, what: &str) {
    assert!((a - b).abs() <= tolerance, "{what}: {a} against {b}");
}

fn at(v: &Value, pointer: &str) -> f64 {
    v.pointer(pointer).and_then(Value::as_f64).unwrap_or_else(|| panic!("{pointer} in {v}"))
}

/// A trace row of the run (MCAP messages of one time) against its CSV row: time, joints,
/// motors, TCP and magnet, to the CSV's decimals.
fn same_row(m: &Read, k: usize, header: &[String], row: &[String]) {
    let t = num(row, header, "t_s");
    let (ns, joints) = &m.of("/joint_states")[k];
    close(*ns as f64 * 1e-9, t, 5e-5, "time");
    assert_eq!(joints["name"], serde_json::json!(["j1", "j2", "j3"]));
    let motors = &m.of("/motors")[k].1;
    for j in 0..3 {
        let n = j + 1;
        close(at(joints, &format!("/commanded_deg/{j}")), num(row, header, &format!("j{n}_cmd_deg")), 5e-5, "cmd");
        close(at(joints, &format!("/position_deg/{j}")), num(row, header, &format!("j{n}_deg")), 5e-5, "measured");
        close(at(motors, &format!("/voltage_V/{j}")), num(row, header, &format!("j{n}_u_V")), 5e-5, "volts");
        match row[header.iter().position(|h| *h == format!("j{n}_i_A")).unwrap()].as_str() {
            "" => assert!(motors["current_A"].is_null(), "{motors}"),
            amps => close(at(motors, &format!("/current_A/{j}")), amps.parse().unwrap(), 5e-6, "amps"),
        }
    }
    let tcp = &m.of("/tcp")[k].1;
    assert_eq!(tcp["frame_id"], "base");
    for (axis, column) in ["x", "y", "z"].iter().zip(["x_mm", "y_mm", "z_mm"]) {
        close(at(tcp, &format!("/pose/position/{axis}")) * 1000.0, num(row, header, column), 5e-4, "TCP (m)");
    }
    assert_eq!(at(tcp, "/pose/orientation/w"), 1.0);
    assert_eq!(m.of("/magnet")[k].1["on"], num(row, header, "magnet") == 1.0);
}

fn run_sim(args: &[&str], trace: &Path, summary: &Path) -> Option<i32> {
    let mut all = vec!["run", "--sim"];
    all.extend_from_slice(args);
    all.extend(["--trace", trace.to_str().unwrap(), "--summary", summary.to_str().unwrap()]);
    let o = armc(&all);
    assert!(stdout(&o).contains("on the twin"), "{}{}", stdout(&o), stderr(&o));
    o.status.code()
}

fn json_of(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const RUN_TOPICS: [&str; 5] = ["/incidents", "/joint_states", "/magnet", "/motors", "/tcp"];

#[test]
fn a_twin_run_in_mcap_holds_the_csv_rows_on_their_topics() {
    let args = ["examples/pick_and_place.arm", "--scene", "examples/pick_and_place.scene.toml"];
    let (csv, mcap) = (tmp("pick.csv"), tmp("pick.mcap"));
    assert_eq!(run_sim(&args, &csv, &tmp("pick-csv.json")), Some(0));
    assert_eq!(run_sim(&args, &mcap, &tmp("pick-mcap.json")), Some(0));
    let (header, rows) = read_csv(&csv);
    let m = read_mcap(&mcap);
    assert_eq!(m.names(), RUN_TOPICS);
    assert_eq!(m.schemas["/tcp"], "foxglove.PoseInFrame");
    for topic in ["/joint_states", "/tcp", "/magnet", "/motors"] {
        assert_eq!(m.of(topic).len(), rows.len(), "{topic}: one message per CSV row");
    }
    assert_eq!(m.counted["/incidents"], 0, "no incident in this run");
    same_row(&m, 0, &header, &rows[0]);
    same_row(&m, rows.len() - 1, &header, &rows[rows.len() - 1]);
    let middle = rows.len() / 2;
    same_row(&m, middle, &header, &rows[middle]);
    assert!(m.of("/magnet").iter().any(|(_, v)| v["on"] == true), "the magnet is on at some point");
    // The log time is the run's own time: from 0, in order.
    assert_eq!(m.of("/tcp")[0].0, 0);
    assert!(m.of("/tcp").windows(2).all(|w| w[0].0 < w[1].0));
}

#[test]
fn a_collision_on_the_twin_is_on_the_incidents_topic_where_and_when_it_happened() {
    let args = ["tests/fixtures/sweep_through_cubes.arm"];
    let (csv, mcap, summary) = (tmp("sweep.csv"), tmp("sweep.mcap"), tmp("sweep.json"));
    assert_eq!(run_sim(&args, &csv, &tmp("sweep-csv.json")), Some(3));
    assert_eq!(run_sim(&args, &mcap, &summary), Some(3), "the run stops with its fault; the file is complete");
    let (header, rows) = read_csv(&csv);
    let m = read_mcap(&mcap);
    assert_eq!(m.names(), RUN_TOPICS);
    assert_eq!(m.of("/joint_states").len(), rows.len());
    same_row(&m, rows.len() - 1, &header, &rows[rows.len() - 1]);
    let s = json_of(&summary);
    let incidents = m.of("/incidents");
    assert_eq!(incidents.len(), s["incidents"].as_array().unwrap().len() + 1, "the incidents and the fault");
    let (ns, first) = &incidents[0];
    assert_eq!(first["kind"], "collision");
    assert_eq!(first["fault"], false);
    assert_eq!(first["line"], s["incidents"][0]["line"]);
    assert_eq!(first["message"], s["incidents"][0]["message"]);
    close(*ns as f64 * 1e-9, s["incidents"][0]["t_s"].as_f64().unwrap(), 1e-9, "incident time");
    // Its place: the TCP of the CSV row that flagged it.
    let flagged = rows.iter().find(|r| r.last().map(String::as_str) == Some("collision")).expect("a flagged row");
    for (k, column) in ["x_mm", "y_mm", "z_mm"].iter().enumerate() {
        close(at(first, &format!("/place_mm/{k}")), num(flagged, &header, column), 5e-4, "place");
    }
    let fault = &incidents[1].1;
    assert_eq!((fault["kind"].as_str(), fault["fault"].as_bool()), (Some("collision"), Some(true)));
    assert_eq!(fault["message"], s["fault"]["message"]);
}

#[test]
fn a_plan_in_mcap_holds_the_plan_csv_samples() {
    let (csv, mcap) = (tmp("plan.csv"), tmp("plan.mcap"));
    let file = "examples/draw_shapes.arm";
    assert_eq!(armc(&["plan", file, "--dt", "20ms", "-o", csv.to_str().unwrap()]).status.code(), Some(0));
    let o = armc(&["plan", file, "--dt", "20ms", "-o", mcap.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, rows) = read_csv(&csv);
    let m = read_mcap(&mcap);
    assert_eq!(m.names(), ["/joint_states", "/magnet", "/tcp"]);
    for topic in m.names() {
        assert_eq!(m.of(topic).len(), rows.len(), "{topic}");
    }
    for k in [0, rows.len() / 3, rows.len() - 1] {
        let row = &rows[k];
        let (ns, joints) = &m.of("/joint_states")[k];
        close(*ns as f64 * 1e-9, num(row, &header, "t_s"), 5e-7, "time");
        for j in 0..3 {
            let planned = num(row, &header, &format!("j{}_deg", j + 1));
            close(at(joints, &format!("/position_deg/{j}")), planned, 5e-7, "planned joint");
        }
        assert!(joints["velocity_deg_s"].as_array().is_some_and(|v| v.len() == 3));
        let tcp = &m.of("/tcp")[k].1;
        close(at(tcp, "/pose/position/z") * 1000.0, num(row, &header, "z_mm"), 5e-6, "z");
        assert_eq!(m.of("/magnet")[k].1["on"], num(row, &header, "magnet") == 1.0);
    }
    // The segments are no samples: refused before anything is planned or written.
    let json = tmp("segments.mcap");
    let o = armc(&["plan", file, "--format", "json", "-o", json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--format json cannot go into it"), "{}", stderr(&o));
    assert!(!json.exists());
}

#[test]
fn a_trace_named_other_than_mcap_stays_csv() {
    for name in ["t.txt", "t.MCAP.csv", "t"] {
        let trace = tmp(name);
        let o = armc(&["run", "--sim", "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(std::fs::read_to_string(&trace).unwrap().starts_with("t_s,j1_cmd_deg,"), "{name}");
    }
    let trace = tmp("upper.MCAP");
    assert_eq!(
        armc(&["run", "--sim", "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]).status.code(),
        Some(0)
    );
    assert_eq!(read_mcap(&trace).names(), RUN_TOPICS, "the extension in any case");
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--trace", "/no/such/dir/t.mcap"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/no/such/dir/t.mcap"), "{}", stderr(&o));
}

/// Two serial runs over one emulator (one CSV, one MCAP): serial runs differ by their timing,
/// so the counts match within a tenth and the commanded ends exactly.
#[cfg(unix)]
#[test]
fn a_serial_run_in_mcap_holds_what_the_robot_reports() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    let file = "examples/units_demo.arm";
    let (csv, mcap, summary) = (tmp("serial.csv"), tmp("serial.mcap"), tmp("serial.json"));
    let o = armc(&["run", "--port", &emu.port, file, "--trace", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = armc(&[
        "run",
        "--port",
        &emu.port,
        file,
        "--trace",
        mcap.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, rows) = read_csv(&csv);
    let m = read_mcap(&mcap);
    assert_eq!(m.names(), RUN_TOPICS);
    let n = m.of("/joint_states").len();
    for topic in ["/tcp", "/magnet", "/motors"] {
        assert_eq!(m.of(topic).len(), n, "{topic}: one message per report");
    }
    assert!(n > 40 && (n as f64 - rows.len() as f64).abs() <= 0.1 * rows.len() as f64, "{n} against {}", rows.len());
    assert!(m.of("/motors").iter().all(|(_, v)| v["current_A"].is_null()), "the robot reports no currents");
    assert_eq!(m.counted["/incidents"], 0);
    let last = &m.of("/joint_states")[n - 1].1;
    let s = json_of(&summary);
    for j in 0..3 {
        let column = format!("j{}_cmd_deg", j + 1);
        close(at(last, &format!("/commanded_deg/{j}")), num(&rows[rows.len() - 1], &header, &column), 5e-5, "end");
        close(
            at(&m.of("/joint_states")[0].1, &format!("/commanded_deg/{j}")),
            num(&rows[0], &header, &column),
            5e-5,
            "start",
        );
        close(at(last, &format!("/position_deg/{j}")), s["final_joints_deg"][j].as_f64().unwrap(), 1e-3, "final");
    }
}

#[cfg(unix)]
#[test]
fn a_mirrored_serial_run_has_the_twin_and_the_gap() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let mcap = tmp("mirror.mcap");
    let o =
        armc(&["run", "--port", &emu.port, "--mirror", "examples/units_demo.arm", "--trace", mcap.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = read_mcap(&mcap);
    assert_eq!(m.names(), ["/incidents", "/joint_states", "/magnet", "/mirror", "/motors", "/tcp"]);
    let (mirror, joints) = (m.of("/mirror"), m.of("/joint_states"));
    assert_eq!(mirror.len(), joints.len());
    let compared: Vec<_> = mirror.iter().zip(joints).filter(|((_, v), _)| !v["twin_deg"].is_null()).collect();
    assert!(compared.len() > 20, "the twin is compared through the program");
    for ((_, v), (_, j)) in compared {
        for k in 0..3 {
            let gap = at(v, &format!("/twin_deg/{k}")) - at(j, &format!("/position_deg/{k}"));
            close(at(v, &format!("/gap_deg/{k}")), gap, 1e-9, "gap = twin - measured");
        }
    }
}

#[cfg(unix)]
#[test]
fn a_serial_run_stopped_by_ctrl_c_leaves_a_complete_file_with_its_fault() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    let mcap = tmp("stopped.mcap");
    let program = away_and_moving("mcap");
    let mut run =
        Background::start(&["run", "--port", &emu.port, program.to_str().unwrap(), "--trace", mcap.to_str().unwrap()]);
    assert!(run.wait_for(AWAY, std::time::Duration::from_secs(30)), "the robot never left HOME: {}", run.err);
    run.interrupt();
    let (status, err) = run.finish(std::time::Duration::from_secs(30));
    assert_eq!(status.code(), Some(3), "{err}");
    let m = read_mcap(&mcap);
    assert!(m.of("/joint_states").len() > 5);
    let incidents = m.of("/incidents");
    assert_eq!(incidents.len(), 1);
    assert_eq!(
        (incidents[0].1["kind"].as_str(), incidents[0].1["fault"].as_bool()),
        (Some("stop_requested"), Some(true))
    );
}
