//! The real-robot path without a robot: `armc run --port` against `armc emulate`, over real
//! pseudo-terminals — every example, runs back to back on one board, homing, Ctrl-C, latched
//! faults and --clear-fault, a killed emulator, noisy links, a hostile host, and fake firmwares
//! of the test's making (another protocol version, an arm that never moves, impossible joints,
//! credits that stop). Unix only: the emulator serves a pseudo-terminal.
#![cfg(unix)]

use crate::common;
use common::*;
use serialport::SerialPort;
use std::io::{Read, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn run_args_in_background(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(args)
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
    let _cores = Cores::RealTime.take();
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
                "goals",
                "incidents",
                "magnet_at_start",
                "max_tcp_error_mm",
                "max_tracking_error_deg",
                "mirror",
                "motions",
                "ok",
                "parts"
            ],
            "{f}: the summary's keys (cli.md)"
        );
        assert_eq!(s["magnet_at_start"], "off", "{f}: a fresh emulator's magnet");
        assert!(s["max_tcp_error_mm"].is_null() && s["parts"].as_array().unwrap().is_empty());
        let end: Vec<f64> = s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        for (a, b) in end.iter().zip(plan_end(&f)) {
            assert!((a - b).abs() <= 0.001, "{f}: ended at {end:?}");
        }
    }
}

#[test]
fn the_serial_trace_holds_what_the_robot_reports() {
    let _cores = Cores::RealTime.take();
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
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--start-joints", "20", "70", "-100"]);
    let summary = tmp("home.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("moving it to HOME first"), "{}", stderr(&o));
    assert_eq!(summary_of(&summary)["brought_home"], true);
}

#[test]
fn a_killed_emulator_ends_the_run_with_exit_3_quickly() {
    let _cores = Cores::RealTime.take();
    let mut emu = Emulator::start(&[]);
    let (program, summary) = (away_and_moving("serial"), tmp("killed.json"));
    let mut run = Background::start(&[
        "run",
        "--port",
        &emu.port,
        program.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert!(run.wait_for(AWAY, Duration::from_secs(30)), "the robot never left HOME: {}", run.err);
    emu.child.kill().unwrap();
    let (status, err) = run.finish(Duration::from_secs(10));
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("link lost") && err.contains("last at JOINTS") && err.contains("its magnet off"), "{err}");
    // The link is declared lost when a write fails or after 500 ms of silence: on armc's own
    // clock, within a second of the robot's last word (the message says when that was; the
    // fault's time is when the link was declared lost).
    let fault = &summary_of(&summary)["fault"];
    let (declared, message) = (fault["at_s"].as_f64().unwrap(), fault["message"].as_str().unwrap());
    let heard: f64 = message
        .split_once("last heard at t = ")
        .and_then(|(_, rest)| rest.split_once(" s")?.0.parse().ok())
        .unwrap_or_else(|| panic!("no time of the last word in {message:?}"));
    let noticed = declared - heard;
    assert!((-0.01..1.0).contains(&noticed), "declared lost at t = {declared} s, last heard at {heard} s: {message}");
}

#[test]
fn a_noisy_link_is_recovered_or_fails_cleanly_and_never_misplaces_the_arm() {
    let _cores = Cores::RealTime.take();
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
    let _cores = Cores::RealTime.take();
    use armc_fw_core::frame::{Receiver, MAX_FRAME};
    use armc_fw_core::protocol::{Command as Cmd, Reason, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME};
    let emu = Emulator::start(&[]);
    let mut port = serialport::new(&emu.port, 115_200).timeout(Duration::from_millis(20)).open_native().unwrap();
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0] = Setpoint { joints_mdeg: [80_000, 90_000, -90_000], magnet: false }; // j1 = 80°: past its 45°
    send_raw(&mut port, Cmd::Hello { protocol: armc_fw_core::protocol::PROTOCOL_VERSION, session: 77 }, 0);
    send_raw(&mut port, Cmd::Setpoints { session: 77, first: 0, count: 1, points }, 1);
    let mut rx = Receiver::default();
    let mut buf = [0u8; 256];
    let mut out = [0u8; MAX_FRAME];
    let started = Instant::now();
    let mut refused = None;
    while started.elapsed() < Duration::from_secs(10) && refused.is_none() {
        let n = port.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut out) {
                if let Some(Reply::Nak { seq: 1, reason, .. }) = Reply::decode(&out[..len]) {
                    refused = Some(reason);
                }
            }
        }
    }
    assert_eq!(refused, Some(Reason::Limit));
}

#[test]
fn the_emulator_closes_the_loop_through_the_twin() {
    let _cores = Cores::RealTime.take();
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
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    let program = away_and_moving("serial");
    let mut run = Background::start(&["run", "--port", &emu.port, program.to_str().unwrap()]);
    assert!(run.wait_for(AWAY, Duration::from_secs(30)), "the robot never left HOME: {}", run.err);
    run.interrupt();
    let (status, err) = run.finish(Duration::from_secs(30));
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("stopped by Ctrl-C at tick") && err.contains("its magnet off"), "{err}");
}

/// Reads replies from `port` for up to `within`, until `done` says so; returns whether it did.
fn read_replies(
    port: &mut serialport::TTYPort,
    within: Duration,
    mut done: impl FnMut(armc_fw_core::protocol::Reply) -> bool,
) -> bool {
    use armc_fw_core::frame::{Receiver, MAX_FRAME};
    let mut rx = Receiver::default();
    let (mut buf, mut out) = ([0u8; 256], [0u8; MAX_FRAME]);
    let started = Instant::now();
    while started.elapsed() < within {
        let n = port.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut out) {
                if armc_fw_core::protocol::Reply::decode(&out[..len]).is_some_and(&mut done) {
                    return true;
                }
            }
        }
    }
    false
}

/// A host that sends setpoints and then stalls while the arm moves: the firmware's watchdog
/// brakes the arm to rest within its 200 ms (not latched), and the next run hears of it and
/// completes.
#[test]
fn a_stalled_host_trips_the_firmware_watchdog_and_the_next_run_hears_of_it() {
    let _cores = Cores::RealTime.take();
    use armc_fw_core::protocol::{Command as Cmd, Reason, Reply, Setpoint, State, MAX_SETPOINTS_PER_FRAME};
    let emu = Emulator::start(&[]);
    let mut port = serialport::new(&emu.port, 115_200).timeout(Duration::from_millis(10)).open_native().unwrap();
    // j1 accelerating at 300°/s² from rest (within its 360°/s²): 32 ticks, 320 ms of stream.
    let ramp = |first: usize| {
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        for (i, p) in points.iter_mut().enumerate() {
            let k = (first + i + 1) as i32;
            p.joints_mdeg = [15 * k * k, 90_000, -90_000];
        }
        points
    };
    send_raw(&mut port, Cmd::Hello { protocol: armc_fw_core::protocol::PROTOCOL_VERSION, session: 9 }, 0);
    send_raw(&mut port, Cmd::Setpoints { session: 9, first: 0, count: 16, points: ramp(0) }, 1);
    send_raw(&mut port, Cmd::Setpoints { session: 9, first: 16, count: 16, points: ramp(16) }, 2);
    let mut braked = None;
    let mut refused = None;
    read_replies(&mut port, Duration::from_secs(10), |r| {
        match r {
            Reply::Nak { reason, .. } => refused = Some(reason),
            Reply::Telemetry(t) if t.ended != 0 => {
                braked = Some((t.index, Reason::from_u8(t.ended), t.state, t.fault));
                return true;
            }
            Reply::HelloAck { .. } | Reply::Ack { .. } | Reply::Telemetry(_) | Reply::TestSample(_) => {}
        }
        false
    });
    assert_eq!(refused, None, "the ramp is admissible");
    let (played, reason, state, fault) = braked.expect("the firmware brakes when the host stalls");
    assert_eq!(reason, Reason::Watchdog);
    assert!(state == State::Braking as u8 || state == State::Idle as u8, "{state}");
    assert_eq!(fault, 0, "a watchdog trip is not latched");
    // On the firmware's own clock: 200 ms of silence is 20 ticks of 10 ms played before the
    // trip (a few more if the second frame came late), short of the 32 the host sent.
    assert!((15..32).contains(&played), "the watchdog tripped after {played} ticks");
    drop(port);
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("the previous run ended: the link went silent while the arm moved"), "{}", stderr(&o));
    assert!(stderr(&o).contains("moving it to HOME first"), "it starts where the arm braked to: {}", stderr(&o));
}

/// Answers the first Hello that `robot_side` receives with `reply` (raw payload bytes).
fn answer_hello_with(robot_side: &mut serialport::TTYPort, reply: &dyn Fn(u8) -> Vec<u8>) -> bool {
    use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
    use armc_fw_core::protocol::Command;
    robot_side.set_timeout(Duration::from_millis(20)).unwrap();
    let (mut rx, mut buf, mut payload) = (Receiver::default(), [0u8; 256], [0u8; MAX_FRAME]);
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(5) {
        let n = robot_side.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            if let Some(len) = rx.push(b, &mut payload) {
                if let Some((seq, Command::Hello { .. })) = Command::decode(&payload[..len]) {
                    let out = reply(seq);
                    let mut wire = [0u8; MAX_FRAME];
                    let w = encode(&out, &mut wire).unwrap();
                    robot_side.write_all(&wire[..w]).unwrap();
                    return true;
                }
            }
        }
    }
    false
}

/// `armc run --port` on the host side of a fresh pseudo-terminal pair, and the robot's side.
fn run_against_fake(file: &str, extra: &[&str]) -> (serialport::TTYPort, Child) {
    let (robot_side, host_side) = serialport::TTYPort::pair().unwrap();
    let path = host_side.name().unwrap();
    let file = root().join(file);
    let mut args = vec!["run", "--port", &path, file.to_str().unwrap()];
    args.extend_from_slice(extra);
    let child = run_args_in_background(&args);
    // The host side stays open in this process too, so that the port survives either end.
    std::mem::forget(host_side);
    (robot_side, child)
}

/// A robot whose firmware answers the handshake in another protocol version — in a layout
/// armc cannot decode — is refused, with both versions named, before anything is sent to it.
#[test]
fn a_robot_speaking_another_protocol_version_is_refused() {
    let _cores = Cores::RealTime.take();
    use armc_fw_core::protocol::PROTOCOL_VERSION;
    let (mut robot_side, child) = run_against_fake("examples/units_demo.arm", &[]);
    // A version-99 HelloAck: the version-stable prefix [0x81, protocol, firmware[3]], then bytes
    // of a layout to come.
    assert!(answer_hello_with(&mut robot_side, &|_| vec![0x81, 99, 9, 9, 9, 0xAA, 0xBB]), "armc sent no Hello");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("protocol version 99") && err.contains(&format!("version {PROTOCOL_VERSION}")), "{err}");
}

/// A HelloAck of this protocol whose payload is cut short (its name runs past it): a malformed
/// answer, said as what came and what was expected, not "no answer".
#[test]
fn a_malformed_hello_ack_is_named_as_such() {
    let _cores = Cores::RealTime.take();
    use armc_fw_core::protocol::PROTOCOL_VERSION;
    let (mut robot_side, child) = run_against_fake("examples/units_demo.arm", &[]);
    assert!(
        answer_hello_with(&mut robot_side, &|_| vec![0x81, PROTOCOL_VERSION, 9, 9, 9, 200, b'e', b'z']),
        "no Hello"
    );
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("a malformed answer from the board") && err.contains("8 bytes, kind byte 0x81"), "{err}");
    assert!(!err.contains("no answer"), "{err}");
}

/// A firmware of another version refuses armc's Hello, naming its own version in the Nak.
#[test]
fn a_firmware_refusing_the_hello_names_its_version() {
    let _cores = Cores::RealTime.take();
    use armc_fw_core::protocol::{Reason, Reply, PROTOCOL_VERSION};
    let (mut robot_side, child) = run_against_fake("examples/units_demo.arm", &[]);
    let nak = |seq| {
        let mut out = [0u8; 16];
        let n = Reply::Nak { seq, reason: Reason::Version, detail: 7 }.encode(&mut out).unwrap();
        out[..n].to_vec()
    };
    assert!(answer_hello_with(&mut robot_side, &nak), "armc sent no Hello");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("protocol version 7") && err.contains(&format!("version {PROTOCOL_VERSION}")), "{err}");
}

/// How a fake firmware misbehaves.
#[derive(Clone, Copy, PartialEq)]
enum Fake {
    /// Plays the stream (its index advances) but the arm never moves: measured stays at HOME.
    NeverMoves,
    /// Plays the stream and reports joints no arm can have.
    ImpossibleJoints,
    /// Gives 32 slots of credit, then never frees any: its queue stays full.
    StopsCrediting,
    /// Reports Hold after 20 ticks and plays no further.
    Holds,
    /// Refuses every frame of setpoints as out of sequence.
    RefusesTheOrder,
    /// Reports Running with its stream ended (an underrun) after 20 ticks.
    RunsAfterAnUnderrun,
    /// Reports commanded joints of ±2,147,483° after 10 ticks (measured ones look fine).
    WildCommanded,
    /// Reports its magnet on while the program has it off.
    MagnetOn,
    /// Reports its tick index going back after 30 ticks.
    IndexBack,
    /// Reports a state byte no firmware has.
    UnknownState,
    /// Sends telemetry cut short (its CRC valid) after 5 ticks.
    ShortTelemetry,
    /// Reports 9999 slots queued after 5 ticks.
    OverfullQueue,
    /// After every Ack, replays its first (an empty queue's: all 256 slots free); and reports
    /// Overflow, as the firmware latches it, if the host ever queues more than 256 ticks (a
    /// program without WAIT: a tick is a slot).
    ReplaysAcks,
}

impl Fake {
    fn describe(self) -> &'static str {
        match self {
            Fake::NeverMoves => "never moves",
            Fake::ImpossibleJoints => "reports impossible joints",
            Fake::StopsCrediting => "stops crediting",
            Fake::Holds => "holds",
            Fake::RefusesTheOrder => "refuses every frame's order",
            Fake::RunsAfterAnUnderrun => "runs after an underrun",
            Fake::WildCommanded => "reports wild commanded joints",
            Fake::MagnetOn => "reports its magnet on",
            Fake::IndexBack => "reports its index going back",
            Fake::UnknownState => "reports an unknown state",
            Fake::ShortTelemetry => "sends telemetry cut short",
            Fake::ReplaysAcks => "replays its first Ack",
            Fake::OverfullQueue => "reports more queued than its queue holds",
        }
    }
}

/// A firmware of the test's making, speaking protocol v3 as the default robot: it answers the
/// handshake, acknowledges frames in order, plays a tick every 10 ms and reports telemetry every
/// 50 ms — misbehaving as `fake` says. Returns when `armc` has gone (or after 30 s).
fn fake_firmware(mut port: serialport::TTYPort, fake: Fake) -> Option<Instant> {
    use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
    use armc_fw_core::protocol::{Command, Reply, State, Telemetry, PROTOCOL_VERSION};
    let robot = armc_robot::Robot::default_robot();
    let cfg = armc_runtime::serial::firmware_config(&robot, robot.home.joints_deg);
    let home = robot.home.joints_deg.to_array().map(|v| (v * 1000.0).round() as i32);
    port.set_timeout(Duration::from_millis(5)).unwrap();
    let (mut rx, mut buf, mut payload) = (Receiver::default(), [0u8; 512], [0u8; MAX_FRAME]);
    let reply = |port: &mut serialport::TTYPort, r: Reply| {
        let mut out = [0u8; 300];
        let n = r.encode(&mut out).unwrap();
        let mut wire = [0u8; MAX_FRAME];
        let w = encode(&out[..n], &mut wire).unwrap();
        let _ = port.write_all(&wire[..w]);
    };
    let (mut session, mut accepted, mut played) = (0u16, 0u32, 0u32);
    let (mut last_tick, mut last_tel, mut last_heard) = (Instant::now(), Instant::now(), Instant::now());
    let mut credit_stopped = None;
    let (mut first_ack, mut overflowed) = (None::<(u8, u16)>, false);
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(30) && last_heard.elapsed() < Duration::from_secs(2) {
        let n = port.read(&mut buf).unwrap_or(0);
        for &b in &buf[..n] {
            let Some(len) = rx.push(b, &mut payload) else { continue };
            let Some((seq, cmd)) = Command::decode(&payload[..len]) else { continue };
            last_heard = Instant::now();
            let free = |accepted: u32, played: u32| match fake {
                Fake::StopsCrediting => 32u32.saturating_sub(accepted) as u16,
                Fake::NeverMoves
                | Fake::ImpossibleJoints
                | Fake::Holds
                | Fake::RefusesTheOrder
                | Fake::RunsAfterAnUnderrun
                | Fake::WildCommanded
                | Fake::MagnetOn
                | Fake::IndexBack
                | Fake::UnknownState
                | Fake::ShortTelemetry
                | Fake::ReplaysAcks
                | Fake::OverfullQueue => (256 - (accepted - played).min(256)) as u16,
            };
            match cmd {
                Command::Hello { session: s, .. } => {
                    session = s;
                    reply(
                        &mut port,
                        Reply::HelloAck {
                            protocol: PROTOCOL_VERSION,
                            firmware: [9, 9, 9],
                            name: cfg.name,
                            name_len: cfg.name_len,
                            limits_digest: cfg.limits_digest(),
                            session,
                            state: State::Idle as u8,
                            fault: 0,
                            previous: 0,
                            commanded_mdeg: home,
                            capabilities: 0,
                            magnet: 0,
                        },
                    );
                    continue;
                }
                Command::Setpoints { .. } if fake == Fake::RefusesTheOrder => {
                    reply(&mut port, Reply::Nak { seq, reason: armc_fw_core::protocol::Reason::Sequence, detail: 0 });
                    continue;
                }
                Command::Setpoints { first, count, .. } if first == accepted => accepted += count as u32,
                Command::Dwell { first, ticks, .. } if first == accepted => accepted += ticks,
                Command::Setpoints { .. }
                | Command::Dwell { .. }
                | Command::Test { .. }
                | Command::Stop
                | Command::Hold
                | Command::Resume
                | Command::ClearFault
                | Command::Heartbeat => {}
            }
            if fake == Fake::StopsCrediting && accepted >= 32 {
                credit_stopped.get_or_insert_with(Instant::now);
            }
            reply(&mut port, Reply::Ack { seq, free: free(accepted, played) });
            if fake == Fake::ReplaysAcks {
                let first = *first_ack.get_or_insert((seq, free(accepted, played)));
                reply(&mut port, Reply::Ack { seq: first.0, free: first.1 });
                overflowed |= accepted - played > 256;
            }
        }
        while last_tick.elapsed() >= Duration::from_millis(10) {
            last_tick += Duration::from_millis(10);
            let cap = if fake == Fake::Holds { 20 } else { accepted };
            played = (played + 1).min(accepted).min(cap);
        }
        if session != 0 && last_tel.elapsed() >= Duration::from_millis(50) {
            last_tel = Instant::now();
            // The arm follows the stream (measured = commanded = the plan), but as the fake says.
            let measured = if fake == Fake::ImpossibleJoints { [170_000, -30_000, 200_000] } else { home };
            let state = if fake == Fake::Holds && played >= 20 {
                State::Hold
            } else if played < accepted {
                State::Running
            } else {
                State::Idle
            };
            let mut t = Telemetry {
                state: state as u8,
                session,
                queued: (accepted - played) as u16,
                index: played,
                commanded_mdeg: home,
                measured_mdeg: measured,
                ..Telemetry::default()
            };
            if fake == Fake::RunsAfterAnUnderrun && played >= 20 {
                (t.state, t.ended) = (State::Running as u8, armc_fw_core::protocol::Reason::Underrun as u8);
            }
            if fake == Fake::WildCommanded && played >= 10 {
                t.commanded_mdeg = [i32::MAX, i32::MIN, i32::MAX];
            }
            if fake == Fake::MagnetOn && played >= 5 {
                t.magnet = true;
            }
            if fake == Fake::IndexBack && played >= 30 {
                t.index = played - 20;
            }
            if fake == Fake::UnknownState && played >= 5 {
                t.state = 77;
            }
            if fake == Fake::OverfullQueue && played >= 5 {
                t.queued = 9999;
            }
            if overflowed {
                (t.state, t.fault) = (State::Fault as u8, armc_fw_core::protocol::Reason::Overflow as u8);
            }
            if fake == Fake::ShortTelemetry && played >= 5 {
                // The payload's first 12 bytes, framed with a valid CRC.
                let mut out = [0u8; 300];
                let n = Reply::Telemetry(t).encode(&mut out).unwrap();
                let mut wire = [0u8; MAX_FRAME];
                let w = encode(&out[..n.min(12)], &mut wire).unwrap();
                let _ = port.write_all(&wire[..w]);
                continue;
            }
            reply(&mut port, Reply::Telemetry(t));
        }
    }
    credit_stopped
}

/// A program that turns the base 40° away from HOME and back.
fn base_turn() -> std::path::PathBuf {
    let p = tmp("base_turn.arm");
    std::fs::write(&p, "PROC main()\n  MOVJ JOINTS(40deg, 90deg, -90deg)\n  MOVJ HOME\nEND\n").unwrap();
    p
}

/// Runs `armc run --port` against a fake firmware; returns its exit status, stderr, how long the
/// run took, and when the fake stopped crediting.
fn against(fake: Fake) -> (Option<i32>, String, Duration, Option<Duration>) {
    let file = base_turn();
    let (robot_side, child) = run_against_fake(file.to_str().unwrap(), &[]);
    let started = Instant::now();
    let firmware = std::thread::spawn(move || fake_firmware(robot_side, fake));
    let out = child.wait_with_output().unwrap();
    let ended = Instant::now();
    let took = ended - started;
    // How long the run went on after the fake stopped crediting.
    let after_credit = firmware.join().unwrap().map(|stopped| ended - stopped);
    eprintln!(
        "against a fake firmware that {}: exit {:?} after {took:?}\n{}",
        fake.describe(),
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), took, after_credit)
}

/// A report the host cannot believe ends the run at once, saying what was received and what was
/// expected — never mapped to a real state, never believed to the end (docs/protocol.md's table).
#[test]
fn a_board_report_that_cannot_be_true_ends_the_run_saying_what_came() {
    let _cores = Cores::RealTime.take();
    for (fake, says) in [
        (Fake::RunsAfterAnUnderrun, "state Running with its stream ended (the setpoint queue ran dry"),
        (Fake::WildCommanded, "commanded joints JOINTS(2147483.6°, -2147483.6°, 2147483.6°), outside the limits"),
        (Fake::MagnetOn, "the magnet on at tick"),
        (Fake::IndexBack, "after tick"),
        (Fake::UnknownState, "state byte 77 (expected one of the firmware's states"),
        (Fake::ShortTelemetry, "a malformed frame from the board, 3 times: its CRC holds but it decodes as no reply"),
        (Fake::OverfullQueue, "9999 slots queued (the firmware's queue holds 256)"),
    ] {
        let (code, err, took, _) = against(fake);
        assert_eq!(code, Some(3), "{}: {err}", fake.describe());
        // A malformed frame is not a report at all; every other case is one armc cannot believe.
        let said = if fake == Fake::ShortTelemetry { "" } else { "a report from the board armc cannot believe: " };
        assert!(err.contains(said) && err.contains(says), "{}: {err}", fake.describe());
        assert!(took < Duration::from_secs(5), "{}: {took:?}", fake.describe());
    }
}

/// A replayed Ack is no credit: a fake that answers every frame with its first Ack again (all
/// slots free) never sees more than its queue holds, and the run completes.
#[test]
fn a_replayed_ack_is_no_fresh_credit() {
    let _cores = Cores::RealTime.take();
    // A slow base turn, 10° out and back (the fake's arm stays at HOME: within the 15° of a
    // following error): over 256 ticks, and no WAIT (the fake counts ticks as slots).
    let file = tmp("slow_turn.arm");
    std::fs::write(&file, "PROC main()\n  MOVJ JOINTS(10deg, 90deg, -90deg) VJ=5%\n  MOVJ HOME VJ=5%\nEND\n").unwrap();
    let (robot_side, child) = run_against_fake(file.to_str().unwrap(), &[]);
    let firmware = std::thread::spawn(move || fake_firmware(robot_side, Fake::ReplaysAcks));
    let out = child.wait_with_output().unwrap();
    let _ = firmware.join();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("Overflow") && !err.contains("more setpoints than the queue"), "{err}");
}

#[test]
fn a_robot_that_never_moves_trips_the_following_error_check() {
    let _cores = Cores::RealTime.take();
    let (code, err, took, _) = against(Fake::NeverMoves);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("following error") && err.contains("j1 is") && err.contains("tolerance 15°"), "{err}");
    assert!(err.contains("at line 2 of the program"), "{err}");
    assert!(took < Duration::from_secs(5), "{took:?}");
}

#[test]
fn a_robot_reporting_impossible_joints_is_stopped() {
    let _cores = Cores::RealTime.take();
    let (code, err, _, _) = against(Fake::ImpossibleJoints);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("armc run: outside limits at t = ")
            && err.contains("outside its limits")
            && err.contains("j1 = 170.00°"),
        "{err}"
    );
}

#[test]
fn a_robot_that_stops_crediting_ends_the_run() {
    let _cores = Cores::RealTime.take();
    let (code, err, _, after) = against(Fake::StopsCrediting);
    let after = after.expect("the fake gave its 32 slots");
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("armc run: no progress at t = ")
            && err.contains("no progress for 500 ms")
            && err.contains("no credit returned"),
        "{err}"
    );
    // The last credit was 320 ms of ticks before the fake's queue ran dry; the run ends 500 ms
    // after that (the message says so): this is a backstop against a run that waits on.
    assert!(after < Duration::from_secs(5), "{after:?}");
}

#[test]
fn a_robot_reporting_hold_ends_the_run() {
    let _cores = Cores::RealTime.take();
    let (code, err, took, _) = against(Fake::Holds);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("no progress for 500 ms") && err.contains("the robot reports Hold"), "{err}");
    assert!(took < Duration::from_secs(10), "{took:?}");
}

#[test]
fn a_resend_storm_ends_the_run() {
    let _cores = Cores::RealTime.take();
    let (code, err, took, _) = against(Fake::RefusesTheOrder);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("resends in a row"), "{err}");
    assert!(took < Duration::from_secs(10), "{took:?}");
}

/// Three programs back to back on one emulator, each complete: the plan's duration (within
/// 1.5 s of handshake and settling, more when the arm was brought home first) and its final
/// joints.
#[test]
fn three_programs_run_back_to_back_on_one_emulator() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    for f in ["examples/units_demo.arm", "examples/draw_shapes.arm", "examples/pick_and_place.arm"] {
        let summary = tmp(&format!("b2b_{}.json", f.replace('/', "_")));
        let o = armc(&["run", "--port", &emu.port, f, "--summary", summary.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}{}", stdout(&o), stderr(&o));
        let s = summary_of(&summary);
        let o = armc(&["plan", "--format", "json", f]);
        let plan: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let (planned, took) = (plan["duration_s"].as_f64().unwrap(), s["duration_s"].as_f64().unwrap());
        let bound = planned + 1.5 + if s["brought_home"] == true { 10.0 } else { 0.0 };
        let end: Vec<f64> = s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        eprintln!("{f}: planned {planned:.2} s, ran {took:.2} s, ended at {end:?}");
        assert!(took >= planned - 0.05 && took <= bound, "{f}: planned {planned} s, ran {took} s");
        for (a, b) in end.iter().zip(plan_end(f)) {
            assert!((a - b).abs() <= 0.001, "{f}: ended at {end:?}");
        }
    }
}

#[test]
fn after_ctrl_c_the_next_run_on_the_same_emulator_completes() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    let program = away_and_moving("serial");
    let mut run = Background::start(&["run", "--port", &emu.port, program.to_str().unwrap()]);
    assert!(run.wait_for(AWAY, Duration::from_secs(30)), "the robot never left HOME: {}", run.err);
    run.interrupt();
    let (status, err) = run.finish(Duration::from_secs(30));
    assert_eq!(status.code(), Some(3), "{err}");
    let summary = tmp("after_ctrl_c.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary_of(&summary);
    assert_eq!(s["brought_home"], true, "the stopped program had left HOME");
    let end: Vec<f64> = s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for (a, b) in end.iter().zip(plan_end("examples/units_demo.arm")) {
        assert!((a - b).abs() <= 0.001, "ended at {end:?}");
    }
}

/// A fault the firmware latched (a hostile host's setpoint past a limit) is refused by the next
/// run, saying how to clear it; `--clear-fault` clears it and the run completes.
#[test]
fn a_latched_fault_is_refused_then_cleared_with_clear_fault() {
    let _cores = Cores::RealTime.take();
    use armc_fw_core::protocol::{Command as Cmd, Reason, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME};
    let emu = Emulator::start(&[]);
    let mut port = serialport::new(&emu.port, 115_200).timeout(Duration::from_millis(10)).open_native().unwrap();
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0] = Setpoint { joints_mdeg: [80_000, 90_000, -90_000], magnet: false };
    send_raw(&mut port, Cmd::Hello { protocol: armc_fw_core::protocol::PROTOCOL_VERSION, session: 5 }, 0);
    send_raw(&mut port, Cmd::Setpoints { session: 5, first: 0, count: 1, points }, 1);
    assert!(read_replies(&mut port, Duration::from_secs(10), |r| matches!(
        r,
        Reply::Nak { reason: Reason::Limit, .. }
    )));
    drop(port);
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("latched fault") && stderr(&o).contains("run again with --clear-fault"),
        "{}",
        stderr(&o)
    );
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--clear-fault"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("clearing it (--clear-fault)") && stderr(&o).contains("joint limits"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn clear_fault_needs_a_port_and_is_documented() {
    let _cores = Cores::RealTime.take();
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--clear-fault"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = armc(&["run", "--help"]);
    assert!(stdout(&o).contains("--clear-fault"), "{}", stdout(&o));
}

/// A 1% noisy link (bytes flipped or dropped, both ways) completes, or fails with exit 3 — in
/// bounded time: three times the plan's duration and 5 s.
#[test]
fn a_one_percent_noisy_link_completes_or_fails_in_bounded_time() {
    let _cores = Cores::RealTime.take();
    let planned = 4.34; // examples/units_demo.arm
    for noise in [["--flip-bytes", "0.01"], ["--drop-bytes", "0.01"]] {
        let emu = Emulator::start(&noise);
        let summary = tmp(&format!("noisy_{}.json", noise[0].trim_start_matches('-')));
        let mut child = run_args_in_background(&[
            "run",
            "--port",
            &emu.port,
            "examples/units_demo.arm",
            "--summary",
            summary.to_str().unwrap(),
        ]);
        let started = Instant::now();
        let bound = Duration::from_secs_f64(3.0 * planned + 5.0);
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break Some(s);
            }
            if started.elapsed() > bound {
                let _ = child.kill();
                break None;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let out = child.wait_with_output().unwrap();
        let status = status.unwrap_or_else(|| panic!("{noise:?}: still running after {bound:?}"));
        let s = summary_of(&summary);
        eprintln!(
            "{noise:?}: exit {:?} after {:?}: {}",
            status.code(),
            started.elapsed(),
            String::from_utf8_lossy(&out.stdout)
        );
        match status.code() {
            Some(0) => {
                let end: Vec<f64> =
                    s["final_joints_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                assert!(end.iter().zip([0.0, 90.0, -90.0]).all(|(a, b)| (a - b).abs() < 0.001), "{end:?}");
            }
            Some(3) => assert!(s["fault"]["message"].is_string()),
            other => panic!("{other:?}: {}", String::from_utf8_lossy(&out.stderr)),
        }
    }
}

/// A description whose name the protocol cannot carry is refused before the handshake, saying why.
#[test]
fn a_robot_name_longer_than_the_protocol_carries_is_refused_up_front() {
    let _cores = Cores::RealTime.take();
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
    // The firmware side: an emulator for that description refuses to start, saying why.
    let out = armc(&["emulate", "--robot", robot.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(long) && err.contains("at most 32"), "{err}");
}

/// `run --port --plot` draws what the robot reported over the plan (the name is checked before
/// anything moves).
#[test]
fn a_run_on_the_robot_is_plotted_from_its_reports() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let plot = tmp("serial_run.svg");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--plot", plot.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.contains(r#"class="path run"#) && svg.contains(r#"class="path planned"#),
        "the robot's TCP over the plan"
    );
    assert!(svg.contains("commanded and measured"));
    let bad = tmp("serial_run.pdf");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--plot", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.exists());
}

/// The payloads `who` ("host" or "firmware") sent after the first `from` lines of the emulator's
/// frame log (`<ms> <who> <hex>` a line); and the log's length in lines.
fn logged(log: &std::path::Path, from: usize, who: &str) -> (Vec<Vec<u8>>, usize) {
    let text = std::fs::read_to_string(log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let payloads = lines[from.min(lines.len())..]
        .iter()
        .filter_map(|line| {
            let mut parts = line.split(' ');
            let (Some(_), Some(w), Some(hex)) = (parts.next(), parts.next(), parts.next()) else { return None };
            (w == who)
                .then(|| (0..hex.len() / 2).map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap()).collect())
        })
        .collect();
    (payloads, lines.len())
}

/// The ticks (joints in millidegrees, magnet) the host sent after the log's first `from` lines
/// (a Dwell as its ticks); and the log's length.
fn logged_setpoints(log: &std::path::Path, from: usize) -> (Vec<([i32; 3], bool)>, usize) {
    use armc_fw_core::protocol::Command as Cmd;
    let (payloads, len) = logged(log, from, "host");
    let mut points = Vec::new();
    for bytes in payloads {
        if let Some((_, Cmd::Setpoints { count, points: p, .. })) = Cmd::decode(&bytes) {
            points.extend(p[..count as usize].iter().map(|s| (s.joints_mdeg, s.magnet)));
        } else if let Some((_, Cmd::Dwell { ticks, .. })) = Cmd::decode(&bytes) {
            // A WAIT: the last setpoint held, tick by tick.
            if let Some(&last) = points.last() {
                points.extend(std::iter::repeat_n(last, ticks as usize));
            }
        }
    }
    (points, len)
}

/// The tick index of the last telemetry the firmware sent, from the emulator's frame log.
fn last_reported_tick(log: &std::path::Path) -> u32 {
    use armc_fw_core::protocol::Reply;
    let (payloads, _) = logged(log, 0, "firmware");
    let index =
        |bytes: &Vec<u8>| if let Some(Reply::Telemetry(t)) = Reply::decode(bytes) { Some(t.index) } else { None };
    payloads.iter().rev().find_map(index).expect("the firmware sent telemetry")
}

/// A part held when a run is stopped stays on the magnet (the firmware keeps it through a Stop and
/// a new session), and the next run never drops it without a word: refused before anything moves
/// unless told what to do; `--keep-magnet` homes with the magnet on; `--release-part` switches it
/// off where the arm stands, and only then moves.
#[test]
fn a_part_held_at_ctrl_c_is_never_dropped_without_a_word() {
    let _cores = Cores::RealTime.take();
    let log = tmp("held.log");
    let emu = Emulator::start(&["--log", log.to_str().unwrap()]);
    let program = away_and_moving_holding("serial");
    let mut run = Background::start(&["run", "--port", &emu.port, program.to_str().unwrap()]);
    assert!(run.wait_for(AWAY, Duration::from_secs(30)), "the robot never left HOME: {}", run.err);
    run.interrupt();
    let (status, err, out) = run.finish_with_out(Duration::from_secs(30));
    assert_eq!(status.code(), Some(3), "{err}");
    // The stop names the tick the firmware says it played (its last telemetry in the frame log),
    // the line there and the magnet; the run line counts the ticks played; a user's stop is no fault.
    let played = last_reported_tick(&log);
    assert!(err.contains(&format!("stopped by Ctrl-C at tick {played} of ")), "firmware at {played}: {err}");
    assert!(err.contains("its magnet on: a part it holds stays on it") && err.contains("line "), "{err}");
    assert!(out.contains(&format!("{played} of ")) && out.contains("  STOPPED") && !out.contains("FAULT"), "{out}");
    // The emulator flushes its log as it polls: a run's setpoints are there before it ends.
    let (_, seen) = logged_setpoints(&log, 0);

    // Refused, before anything moves: the summary says the magnet was on.
    let summary = tmp("held_refused.json");
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--summary", summary.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    for needle in ["magnet is on", "part may be held", "Nothing moved", "--release-part", "--keep-magnet"] {
        assert!(err.contains(needle), "{needle:?} not in: {err}");
    }
    assert_eq!(summary_of(&summary)["magnet_at_start"], "on");
    let (sent, seen) = logged_setpoints(&log, seen);
    assert!(sent.is_empty(), "a refused run sent {} setpoints", sent.len());

    // --keep-magnet: every setpoint of the move to HOME and of a program without a magnet
    // statement keeps it on.
    let summary = tmp("held_kept.json");
    let o = armc(&[
        "run",
        "--port",
        &emu.port,
        "examples/units_demo.arm",
        "--keep-magnet",
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary_of(&summary);
    assert_eq!((s["magnet_at_start"].as_str(), s["brought_home"].as_bool()), (Some("on"), Some(true)));
    let (sent, seen) = logged_setpoints(&log, seen);
    assert!(!sent.is_empty() && sent.iter().all(|(_, m)| *m), "a setpoint switched the magnet off");
    let stood = sent.last().unwrap().0;

    // --release-part: the magnet off where the arm stands, before it moves.
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm", "--release-part"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("switching it off where the arm stands"), "{err}");
    let (sent, _) = logged_setpoints(&log, seen);
    let still = sent.iter().take_while(|(j, _)| *j == stood).count();
    assert!(still >= 10, "the arm moved {still} ticks after the release: {:?}", &sent[..still + 1]);
    assert!(sent.iter().all(|(_, m)| !*m), "the magnet was on in a setpoint after --release-part");

    // The magnet is off now: a plain run goes.
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn release_part_and_keep_magnet_need_a_port_and_exclude_each_other() {
    let o = armc(&["run", "--sim", "examples/units_demo.arm", "--keep-magnet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = armc(&["run", "--port", "/dev/null", "examples/units_demo.arm", "--keep-magnet", "--release-part"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let help = stdout(&armc(&["run", "--help"]));
    assert!(help.contains("--release-part") && help.contains("--keep-magnet"), "{help}");
}

/// A link so noisy that no answer to Hello arrives intact is told as a noisy link, with its
/// figures — the robot answered — not as a robot that is not there. The seed makes it repeat.
#[test]
fn a_link_too_noisy_to_start_is_named_as_such() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--flip-bytes", "0.05", "--drop-bytes", "0.05", "--seed", "1"]);
    let o = armc(&["run", "--port", &emu.port, "examples/units_demo.arm"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("answers, but its answer to Hello never arrived intact in 5 tries"), "{err}");
    assert!(err.contains("frames corrupted") && err.contains("a noisy link"), "{err}");
    assert!(!err.contains("is the robot connected"), "{err}");
}
