//! The real-robot path without a robot: `armc run --port` against `armc emulate`, over real
//! pseudo-terminals — every example, homing, a killed emulator, a noisy link, a hostile host.
//! Unix only: the emulator serves a pseudo-terminal.
#![cfg(unix)]

mod common;
use common::*;
use serialport::SerialPort;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An emulator process, killed when dropped.
struct Emulator {
    child: Child,
    port: String,
}

impl Emulator {
    fn start(args: &[&str]) -> Emulator {
        let mut child = Command::new(env!("CARGO_BIN_EXE_armc"))
            .arg("emulate")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("armc emulate starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let port = line.trim().strip_prefix("port: ").unwrap_or_else(|| panic!("first line {line:?}")).to_string();
        assert!(port.starts_with("/dev/pts/"), "{port}");
        Emulator { child, port }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `armc run --port PORT FILE` as a child process, for tests that interrupt it.
fn run_in_background(port: &str, file: &str) -> Child {
    Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(["run", "--port", port, file])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn summary_of(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("serial", name)
}

/// The plan's last joints, from `armc plan --format json`.
fn plan_end(file: &str) -> Vec<f64> {
    let o = armc(&["plan", "--format", "json", file]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let segs = v["segments"].as_array().unwrap();
    segs.iter().rev().find(|s| s["kind"] == "movj" || s["kind"] == "movl" || s["kind"] == "movc").unwrap()
        ["end_joints_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn every_example_runs_through_the_emulator_and_ends_where_the_plan_does() {
    // All at once: the streams run in real time, mostly waiting.
    let handles: Vec<_> = arm_files("examples")
        .into_iter()
        .map(|f| {
            std::thread::spawn(move || {
                let emu = Emulator::start(&[]);
                let summary = tmp(&format!("{}.json", f.replace('/', "_")));
                let o = armc(&["run", "--port", &emu.port, &f, "--summary", summary.to_str().unwrap()]);
                (f, o, summary)
            })
        })
        .collect();
    for h in handles {
        let (f, o, summary) = h.join().unwrap();
        assert_eq!(o.status.code(), Some(0), "{f}: {}{}", stdout(&o), stderr(&o));
        let s = summary_of(&summary);
        assert_eq!(s["backend"], "serial");
        let keys: Vec<&str> = s.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "backend",
                "brought_home",
                "duration_s",
                "fault",
                "final_joints_deg",
                "max_tcp_error_mm",
                "max_tracking_error_deg",
                "motions",
                "ok",
                "parts"
            ],
            "{f}: the summary's keys (cli.md)"
        );
        assert!(s["max_tcp_error_mm"].is_null() && s["parts"].as_array().unwrap().is_empty());
        let end: Vec<f64> = s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        for (a, b) in end.iter().zip(plan_end(&f)) {
            assert!((a - b).abs() <= 0.001, "{f}: ended at {end:?}");
        }
    }
}

#[test]
fn the_serial_trace_holds_what_the_robot_reports() {
    let emu = Emulator::start(&["--twin"]);
    let trace = tmp("serial_trace.csv");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--trace", trace.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("t_s,j1_cmd_deg,j1_deg,j1_u_V,j1_i_A"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 40, "telemetry every 50 ms");
    assert!(rows.iter().all(|r| r.len() == 17 && r[4].is_empty()), "no currents reported: empty columns");
    assert!(rows.iter().any(|r| r[3].parse::<f64>().unwrap() != 0.0), "the twin's motor voltages");
}

#[test]
fn a_robot_away_from_home_is_brought_there_first() {
    let emu = Emulator::start(&["--start-joints", "20", "70", "-100"]);
    let summary = tmp("home.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("moving it to HOME first"), "{}", stderr(&o));
    assert_eq!(summary_of(&summary)["brought_home"], true);
}

#[test]
fn a_killed_emulator_ends_the_run_with_exit_3_quickly() {
    let mut emu = Emulator::start(&[]);
    let mut child = run_in_background(&emu.port, "examples/palletize.arm");
    std::thread::sleep(Duration::from_millis(1500));
    emu.child.kill().unwrap();
    let killed = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(killed.elapsed() < Duration::from_secs(5), "armc run did not notice");
        std::thread::sleep(Duration::from_millis(10));
    };
    let noticed = killed.elapsed();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("link lost") && err.contains("last at JOINTS"), "{err}");
    // The link is declared lost after 500 ms of silence: the run ends within a second.
    assert!(noticed < Duration::from_millis(1000), "{noticed:?}");
}

#[test]
fn a_noisy_link_is_recovered_or_fails_cleanly_and_never_misplaces_the_arm() {
    let emu = Emulator::start(&["--flip-bytes", "0.001", "--drop-bytes", "0.001"]);
    let summary = tmp("noisy.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    let s = summary_of(&summary);
    match o.status.code() {
        Some(0) => {
            let end: Vec<f64> = s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert!(end.iter().zip([0.0, 90.0, -90.0]).all(|(a, b)| (a - b).abs() < 0.001), "{end:?}");
            assert!(stdout(&o).contains("resends") || stdout(&o).contains("ok"));
        }
        Some(3) => assert!(s["fault"]["message"].is_string()),
        other => panic!("{other:?}: {}", stderr(&o)),
    }
}

/// Writes one command as a raw frame, as a host of our own making would.
fn send_raw(port: &mut serialport::TTYPort, c: armc_fw_core::protocol::Command, seq: u8) {
    use armc_fw_core::frame::{encode, MAX_FRAME};
    let mut payload = [0u8; 300];
    let n = c.encode(seq, &mut payload).unwrap();
    let mut wire = [0u8; MAX_FRAME];
    let m = encode(&payload[..n], &mut wire).unwrap();
    port.write_all(&wire[..m]).unwrap();
}

/// Talks to the emulator as a hostile host would: raw frames straight onto the port.
#[test]
fn a_hostile_host_is_refused_by_the_firmware() {
    use armc_fw_core::frame::{Receiver, MAX_FRAME};
    use armc_fw_core::protocol::{Command as Cmd, Reason, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME};
    let emu = Emulator::start(&[]);
    let mut port = serialport::new(&emu.port, 115_200).timeout(Duration::from_millis(20)).open_native().unwrap();
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0] = Setpoint { joints_mdeg: [80_000, 90_000, -90_000], magnet: false }; // j1 = 80°: past its 45°
    send_raw(&mut port, Cmd::Hello { protocol: armc_fw_core::protocol::PROTOCOL_VERSION }, 0);
    send_raw(&mut port, Cmd::Setpoints { first: 0, count: 1, points }, 1);
    let mut rx = Receiver::default();
    let mut buf = [0u8; 256];
    let mut out = [0u8; MAX_FRAME];
    let started = Instant::now();
    let mut refused = None;
    while started.elapsed() < Duration::from_secs(2) && refused.is_none() {
        let n = port.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut out) {
                if let Some(Reply::Nak { seq: 1, reason }) = Reply::decode(&out[..len]) {
                    refused = Some(reason);
                }
            }
        }
    }
    assert_eq!(refused, Some(Reason::Limit));
}

#[test]
fn the_emulator_closes_the_loop_through_the_twin() {
    let emu = Emulator::start(&["--twin"]);
    let summary = tmp("twin.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary_of(&summary);
    // Real dynamics: the measured joints lag the commanded ones a little, never by a fault's 15°.
    let e: Vec<f64> = s["max_tracking_error_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(e.iter().any(|v| *v > 0.1) && e.iter().all(|v| *v < 15.0), "{e:?}");
}

#[test]
fn ctrl_c_stops_the_robot_and_exits_3() {
    let emu = Emulator::start(&[]);
    let child = run_in_background(&emu.port, "examples/palletize.arm");
    std::thread::sleep(Duration::from_millis(1200));
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("Ctrl-C") && err.contains("told to stop"), "{err}");
}

/// A host that sends a few setpoints and then stalls: the firmware holds and latches a
/// watchdog fault within its 200 ms.
#[test]
fn a_stalled_host_trips_the_firmware_watchdog() {
    use armc_fw_core::frame::{Receiver, MAX_FRAME};
    use armc_fw_core::protocol::{Command as Cmd, Reason, Reply, Setpoint, State, MAX_SETPOINTS_PER_FRAME};
    let emu = Emulator::start(&[]);
    let mut port = serialport::new(&emu.port, 115_200).timeout(Duration::from_millis(10)).open_native().unwrap();
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    for (i, p) in points.iter_mut().enumerate() {
        p.joints_mdeg = [800 * (i as i32 + 1), 90_000, -90_000]; // j1 at 80°/s
    }
    send_raw(&mut port, Cmd::Hello { protocol: armc_fw_core::protocol::PROTOCOL_VERSION }, 0);
    send_raw(&mut port, Cmd::Setpoints { first: 0, count: 16, points }, 1);
    let stalled = Instant::now();
    let mut rx = Receiver::default();
    let (mut buf, mut out) = ([0u8; 256], [0u8; MAX_FRAME]);
    let mut faulted = None;
    while stalled.elapsed() < Duration::from_secs(2) && faulted.is_none() {
        let n = port.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut out) {
                if let Some(Reply::Telemetry(t)) = Reply::decode(&out[..len]) {
                    if t.state == State::Fault as u8 {
                        faulted = Some((stalled.elapsed(), Reason::from_u8(t.fault)));
                    }
                }
            }
        }
    }
    let (after, reason) = faulted.expect("the firmware faults when the host stalls");
    assert_eq!(reason, Reason::Watchdog);
    // 160 ms of setpoints, then 200 ms of silence; telemetry comes every 50 ms.
    assert!(after < Duration::from_millis(160 + 200 + 150), "{after:?}");
}

/// A robot whose firmware answers the handshake in another protocol version is refused, with
/// both versions named, before anything is sent to it.
#[test]
fn a_robot_speaking_another_protocol_version_is_refused() {
    use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
    use armc_fw_core::protocol::{Command, Reply, MAX_NAME, PROTOCOL_VERSION};
    let (mut robot_side, host_side) = serialport::TTYPort::pair().unwrap();
    let path = host_side.name().unwrap();
    let file = root().join("examples/units_demo.arm");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(["run", "--port", &path, file.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    robot_side.set_timeout(Duration::from_millis(20)).unwrap();
    let (mut rx, mut buf, mut payload) = (Receiver::default(), [0u8; 256], [0u8; MAX_FRAME]);
    let started = Instant::now();
    let mut answered = false;
    while !answered && started.elapsed() < Duration::from_secs(5) {
        let n = robot_side.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut payload) {
                if let Some((seq, Command::Hello { .. })) = Command::decode(&payload[..len]) {
                    let mut name = [0u8; MAX_NAME];
                    name[..11].copy_from_slice(b"eezybot-mk2");
                    let reply =
                        Reply::HelloAck { protocol: 99, firmware: [9, 9, 9], name, name_len: 11, limits_digest: 0 };
                    let mut out = [0u8; 300];
                    let _ = seq;
                    let m = reply.encode(&mut out).unwrap();
                    let mut wire = [0u8; MAX_FRAME];
                    let w = encode(&out[..m], &mut wire).unwrap();
                    robot_side.write_all(&wire[..w]).unwrap();
                    answered = true;
                }
            }
        }
    }
    assert!(answered, "armc sent no Hello");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("protocol version 99") && err.contains(&format!("version {PROTOCOL_VERSION}")), "{err}");
}

/// A description whose name the protocol cannot carry is refused before the handshake, saying why.
#[test]
fn a_robot_name_longer_than_the_protocol_carries_is_refused_up_front() {
    let text = std::fs::read_to_string(root().join("robots/eezybot-mk2.toml")).unwrap();
    let long = "a-classroom-eezybot-with-a-very-long-name-indeed";
    let robot = tmp("long-name.toml");
    std::fs::write(&robot, text.replace("name = \"eezybot-mk2\"", &format!("name = \"{long}\""))).unwrap();
    let (_robot_side, host_side) = serialport::TTYPort::pair().unwrap();
    let path = host_side.name().unwrap();
    let file = root().join("examples/units_demo.arm");
    let out = armc(&["run", "--port", &path, "--robot", robot.to_str().unwrap(), file.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains(long) && err.contains("at most 32"), "{err}");
}
