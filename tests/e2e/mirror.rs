//! A physically different emulated arm and the mirror beside it, over real pseudo-terminals:
//! `armc emulate --twin --robot tests/fixtures/robots/weak-motor.toml` serves a firmware the
//! default description's host accepts (same name and limits digest), while its twin's weaker
//! motors lag; a [`Mirror`] of the default description, fed the same setpoints, measures the gap
//! to what the emulated arm reports. The host here is a minimal one of the test's own (protocol
//! v3 frames), so the test does not depend on `armc run --port`.
#![cfg(unix)]

use crate::common;
use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
use armc_fw_core::machine::Config;
use armc_fw_core::protocol::{Command, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION};
use armc_planner::plan::Plan;
use armc_robot::{Joints, Robot};
use armc_runtime::mirror::Mirror;
use armc_runtime::report::MirrorGap;
use common::{root, Cores, Emulator};
use serialport::TTYPort;
use std::io::{Read, Write};
use std::process::Command as Process;
use std::time::{Duration, Instant};

const WEAK: &str = "tests/fixtures/robots/weak-motor.toml";

fn load(spec: &str) -> Robot {
    Robot::load(spec, Some(&root()), &armc::files::description_reader()).unwrap()
}

fn planned(src: &str) -> Plan {
    let file = armc_lang::SourceFile::new("swing.arm", src);
    let c = armc_lang::compile(&file, &armc_lang::RobotChoice::default(), &armc_lang::eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    armc_planner::build::plan(c.motion_program().unwrap())
}

/// Fast base swings: the weak motors fall behind on j1.
const SWING: &str =
    "PROC main()\n  MOVJ JOINTS(40deg, 100deg, -80deg)\n  MOVJ JOINTS(-40deg, 80deg, -100deg)\n  MOVJ HOME\nEND\n";

/// A host of the test's own making on a pseudo-terminal.
struct Host {
    port: TTYPort,
    rx: Receiver,
    seq: u8,
}

impl Host {
    fn open(path: &str) -> Host {
        let port = serialport::new(path, 115_200).timeout(Duration::from_millis(20)).open_native().unwrap();
        Host { port, rx: Receiver::default(), seq: 0 }
    }

    fn send(&mut self, c: &Command) {
        let mut payload = [0u8; 300];
        let n = c.encode(self.seq, &mut payload).unwrap();
        let mut wire = [0u8; MAX_FRAME];
        let m = encode(&payload[..n], &mut wire).unwrap();
        self.port.write_all(&wire[..m]).unwrap();
        self.seq = self.seq.wrapping_add(1);
    }

    fn replies(&mut self) -> Vec<Reply> {
        let mut buf = [0u8; 512];
        let mut out = [0u8; MAX_FRAME];
        let n = self.port.read(&mut buf).unwrap_or(0);
        let mut replies = Vec::new();
        for &b in &buf[..n] {
            if let Some(len) = self.rx.push(b, &mut out) {
                replies.extend(Reply::decode(&out[..len]));
            }
        }
        replies
    }

    /// Hello, then the HelloAck's name and limits digest (within 2 s).
    fn handshake(&mut self, session: u16) -> (String, u32) {
        self.send(&Command::Hello { protocol: PROTOCOL_VERSION, session });
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(2) {
            for r in self.replies() {
                if let Reply::HelloAck { name, name_len, limits_digest, .. } = r {
                    return (String::from_utf8_lossy(&name[..name_len as usize]).into_owned(), limits_digest);
                }
            }
        }
        panic!("no HelloAck within 2 s");
    }
}

#[test]
fn the_weak_motor_fixture_differs_from_the_default_only_physically() {
    let _cores = Cores::RealTime.take();
    let (weak, default) = (load(WEAK), Robot::default_robot());
    assert_ne!(weak.motor, default.motor, "the fixture's motors are weaker");
    // Everything the firmware enforces or the planner uses is the default's.
    assert_eq!(
        (&weak.name, &weak.geometry, &weak.limits, &weak.home, &weak.motion, &weak.servos),
        (&default.name, &default.geometry, &default.limits, &default.home, &default.motion, &default.servos)
    );
    // And its twin is the default's but for the model's path (the fixture sits elsewhere).
    assert_eq!(weak.controller, default.controller);
    assert_eq!((weak.magnet, weak.sensor), (default.magnet, default.sensor), "left out: the default's");
    assert_eq!(armc_robot::description::Twin { model: default.twin.model.clone(), ..weak.twin.clone() }, default.twin);
    let home = default.home.joints_deg;
    assert_eq!(
        armc_runtime::serial::firmware_config(&weak, home).limits_digest(),
        Config::eezybot_mk2().limits_digest()
    );
}

#[test]
fn the_weak_motor_emulator_answers_with_the_default_descriptions_name_and_digest() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin", "--robot", WEAK]);
    let mut host = Host::open(&emu.port);
    let (name, digest) = host.handshake(0x3A7);
    let default = Robot::default_robot();
    assert_eq!(name, default.name);
    let expected = armc_runtime::serial::firmware_config(&default, default.home.joints_deg).limits_digest();
    assert_eq!(digest, expected, "the host's check passes");
    assert_eq!(digest, Config::eezybot_mk2().limits_digest());
}

/// What mirroring one emulator gives: the mirror's gap, and the emulated arm's own largest lag
/// behind what its firmware commands.
struct Mirrored {
    gap: MirrorGap,
    lag_deg: f64,
    played: usize,
    /// The fault the emulated arm's firmware latched, if it did.
    fault: u8,
}

/// Streams `plan` to the emulator started with `args` (credit-free: at most 100 setpoints ahead
/// of what the firmware reports played, well inside its queue) and mirrors every telemetry
/// report with the default description's twin. Ends when the arm has played everything and
/// settled, on a fault, or after 20 s.
fn mirror_against(args: &[&str], plan: &Plan) -> Mirrored {
    let emu = Emulator::start(args);
    let mut host = Host::open(&emu.port);
    let session = 0x51;
    host.handshake(session);
    let points: Vec<Setpoint> = plan.samples(0.01).map(|s| armc_runtime::serial::setpoint(&s)).collect();
    let robot = Robot::default_robot();
    let mut mirror = Mirror::new(&robot, plan).unwrap();
    let (mut sent, mut played, mut lag_deg, mut settled, mut fault) = (0, 0, 0.0f64, 0, 0);
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(20) && settled < 8 {
        let mut framed = false;
        while sent < points.len() && sent < played + 100 {
            let count = (points.len() - sent).min(MAX_SETPOINTS_PER_FRAME);
            let mut frame = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
            frame[..count].copy_from_slice(&points[sent..sent + count]);
            host.send(&Command::Setpoints { session, first: sent as u32, count: count as u8, points: frame });
            sent += count;
            framed = true;
        }
        for r in host.replies() {
            let Reply::Telemetry(t) = r else { continue };
            let mdeg = |q: [i32; 3]| Joints::from(q.map(|v| v as f64 / 1000.0));
            let (commanded, measured) = (mdeg(t.commanded_mdeg), mdeg(t.measured_mdeg));
            played = t.index as usize;
            mirror.observe(played, measured);
            lag_deg = (0..3).map(|k| (commanded[k] - measured[k]).abs()).fold(lag_deg, f64::max);
            if t.fault != 0 {
                fault = t.fault;
                settled = usize::MAX; // the firmware stopped the arm: what was measured stands
            } else if played >= points.len() {
                settled += 1;
            }
            if !framed {
                host.send(&Command::Heartbeat);
                framed = true;
            }
        }
    }
    assert!(settled >= 8, "the run ended in 20 s: {played} of {} played", points.len());
    Mirrored { gap: mirror.gap(), lag_deg, played, fault }
}

#[test]
fn the_mirror_shows_a_weak_arm_far_from_the_twin_and_the_nominal_one_close() {
    let _cores = Cores::RealTime.take();
    let plan = planned(SWING);
    let nominal = mirror_against(&["--twin"], &plan);
    let weak = mirror_against(&["--twin", "--robot", WEAK], &plan);
    eprintln!(
        "nominal: gap {:?}, lag {:.1}°; weak: gap {:?}, lag {:.1}° ({} ticks played)",
        nominal.gap, nominal.lag_deg, weak.gap, weak.lag_deg, weak.played
    );
    let worst = |g: &MirrorGap| g.max_deg.iter().copied().fold(0.0, f64::max);
    assert!(nominal.gap.samples > 40 && weak.gap.samples > 10, "{:?} {:?}", nominal.gap, weak.gap);
    // The nominal emulator is the mirror's own twin, paced by the wall clock: close.
    assert!(worst(&nominal.gap) < 4.0, "{:?}", nominal.gap);
    // The weak arm lags its commands past the description's following-error tolerance, and the
    // mirror sees it as a gap on j1 several times the nominal one.
    let tolerance = Robot::default_robot().motion.following_error_deg;
    // (The emulated board measures, so its firmware latches its own following error once the lag
    // passes the tolerance: the lag seen in telemetry may stop just short of it.)
    let latched = armc_fw_core::protocol::Reason::from_u8(weak.fault) == armc_fw_core::protocol::Reason::Following;
    assert!(weak.lag_deg > tolerance || latched, "the weak arm lags by {:.1}°, fault {}", weak.lag_deg, weak.fault);
    assert!(weak.gap.max_deg[0] > 10.0, "{:?}", weak.gap);
    assert!(weak.gap.max_deg[0] > 3.0 * nominal.gap.max_deg[0], "{:?} vs {:?}", weak.gap, nominal.gap);
    assert!(weak.gap.rms_deg[0] > 2.0 * nominal.gap.rms_deg[0], "{:?} vs {:?}", weak.gap, nominal.gap);
}

/// The swing program as a file for `armc run --port`.
fn swing_file() -> std::path::PathBuf {
    let path = common::tmp("mirror", "swing.arm");
    std::fs::write(&path, SWING).unwrap();
    path
}

/// `armc run --port` on an emulator started with `emulator_args`, with `extra` arguments;
/// the exit status, stdout+stderr and the summary JSON.
fn run_on(emulator_args: &[&str], extra: &[&str], name: &str) -> (Option<i32>, String, serde_json::Value) {
    run_file_on(&swing_file(), emulator_args, extra, name)
}

/// [`run_on`] with another program.
fn run_file_on(
    file: &std::path::Path,
    emulator_args: &[&str],
    extra: &[&str],
    name: &str,
) -> (Option<i32>, String, serde_json::Value) {
    let emu = Emulator::start(emulator_args);
    let summary = common::tmp("mirror", &format!("{name}.json"));
    let _ = std::fs::remove_file(&summary);
    let mut args = vec!["run", "--port", &emu.port, file.to_str().unwrap(), "--summary", summary.to_str().unwrap()];
    args.extend_from_slice(extra);
    let started = Instant::now();
    let out = Process::new(env!("CARGO_BIN_EXE_armc")).args(&args).current_dir(root()).output().unwrap();
    // A run of a few seconds that fails ends within a bounded time: never a hang.
    assert!(started.elapsed() < Duration::from_secs(30), "{:?}", started.elapsed());
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let json = std::fs::read_to_string(&summary).map(|s| serde_json::from_str(&s).unwrap()).unwrap_or_default();
    (out.status.code(), text, json)
}

#[test]
fn a_weak_motor_arm_trips_the_following_error_check_with_exit_3() {
    let _cores = Cores::RealTime.take();
    let (code, text, summary) = run_on(&["--twin", "--robot", WEAK], &[], "weak");
    assert_eq!(code, Some(3), "{text}");
    // Either the host sees the measured joints lag the plan, or the firmware (which measures on
    // this build) latches its own following error: both name it.
    assert!(text.contains("following") || text.contains("off the plan") || text.contains("lag"), "{text}");
    assert!(!text.contains("  ok"), "{text}");
    assert!(summary["fault"].is_object(), "{summary}");
}

#[test]
fn run_port_mirror_reports_a_larger_gap_against_a_weak_arm_than_against_the_nominal_twin() {
    let _cores = Cores::RealTime.take();
    let (code, text, nominal) = run_on(&["--twin"], &["--mirror"], "nominal-mirror");
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("mirror") && text.contains("twin gap j1"), "{text}");
    let (code, text, weak) = run_on(&["--twin", "--robot", WEAK], &["--mirror"], "weak-mirror");
    assert_eq!(code, Some(3), "{text}");
    let max_j1 = |s: &serde_json::Value| s["mirror"]["max_gap_deg"][0].as_f64().unwrap();
    assert!(nominal["mirror"]["samples"].as_u64().unwrap() > 20, "{nominal}");
    assert!(weak["mirror"]["samples"].as_u64().unwrap() > 5, "{weak}");
    eprintln!("mirror gap j1: nominal {:.2}°, weak {:.2}°", max_j1(&nominal), max_j1(&weak));
    assert!(max_j1(&weak) > 2.0 * max_j1(&nominal), "nominal {nominal}\nweak {weak}");
}

#[test]
fn a_mirrored_trace_has_the_twin_and_gap_columns() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let trace = common::tmp("mirror", "mirrored.csv");
    let file = swing_file();
    let out = Process::new(env!("CARGO_BIN_EXE_armc"))
        .args(["run", "--port", &emu.port, file.to_str().unwrap(), "--mirror", "--trace", trace.to_str().unwrap()])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(header.ends_with(&["j1_gap_deg", "j2_gap_deg", "j3_gap_deg"]), "{header:?}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()), "ragged rows");
    let filled = rows.iter().filter(|r| !r[header.len() - 1].is_empty()).count();
    assert!(filled > rows.len() / 2, "{filled} of {} rows compared", rows.len());
}

/// The README's example of the mirror ("The twin beside the arm"), as written there: units_demo
/// mirrored against the nominal emulated arm is ok with a small gap; against the weak arm the
/// gap grows until a following-error check stops it, exit 3.
#[test]
fn the_readmes_mirror_example_does_what_the_readme_says() {
    let _cores = Cores::RealTime.take();
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for line in
        ["armc run --port /dev/pts/3 examples/units_demo.arm --mirror", "--robot tests/fixtures/robots/weak-motor.toml"]
    {
        assert!(readme.contains(line), "the README no longer shows {line:?}: update this test with it");
    }
    let file = root().join("examples/units_demo.arm");
    let (code, text, nominal) = run_file_on(&file, &["--twin"], &["--mirror"], "readme-nominal");
    assert_eq!(code, Some(0), "{text}");
    let worst =
        |s: &serde_json::Value| (0..3).map(|k| s["mirror"]["max_gap_deg"][k].as_f64().unwrap()).fold(0.0, f64::max);
    assert!(worst(&nominal) < 3.0, "the README says the gap stays within a degree or so: {nominal}");
    let (code, text, weak) = run_file_on(&file, &["--twin", "--robot", WEAK], &["--mirror"], "readme-weak");
    assert_eq!(code, Some(3), "{text}");
    assert!(text.contains("lagged") || text.contains("following") || text.contains("lags"), "{text}");
    assert!(worst(&weak) > 8.0, "the README says the gap grows to ~13°: {weak}");
}
