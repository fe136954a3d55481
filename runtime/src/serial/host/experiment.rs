//! `armc experiment … --port`: a motor test on the robot (protocol 4). One session brings the
//! tested joint to the start of its travel (a MOVJ streamed as any run's), lets it settle, and
//! asks the firmware for the test; its samples become a [`Response`], the same as the twin's.
//! A second session brings the arm back to HOME. A build that cannot run the test (hobby servos:
//! its HelloAck lacks `CAP_MOTOR_TEST`) is refused before anything moves.

use super::handshake::{self, Outcome};
use super::stream::Stream;
use super::{joint_move_plan, new_session, play, Event, RunOptions, HEARTBEAT_MS, SILENCE_MS};
use crate::experiment::{speed_cap, start_and_stop, Drive, Response, Sample, Test};
use crate::motor::test_max_volts;
use crate::report::SerialRun;
use crate::serial::link::Link;
use armc_fw_core::machine::test_mode::TEST_SPEED_FRACTION;
use armc_fw_core::protocol::{
    Command, Reply, State, TestDrive, TestEnd, CAP_MOTOR_TEST, MAX_NAME, NOT_MEASURED_MA, TEST_MAX_MS,
};
use armc_robot::Robot;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// How long the joint rests at the start of its travel before the step (ms).
pub const SETTLE_BEFORE_MS: u64 = 500;
/// How long after its time bound a test may still report its end (ms).
const END_GRACE_MS: u64 = 2000;

const NAMES: [&str; 3] = ["j1", "j2", "φ"];

/// Runs `test` on the robot at `path`; `events` sees notes and telemetry as a run's would. Once
/// `stop` is set the robot is told to stop and the experiment ends with an error that says so.
pub fn run(
    path: &str,
    baud: u32,
    robot: &Robot,
    test: &Test,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<Response, String> {
    let k = test.joint;
    if k > 2 {
        return Err(format!("there is no motor {}: joints are 1, 2 and 3 (the motors of j1, j2 and φ)", k + 1));
    }
    if robot.name.len() > MAX_NAME {
        return Err(format!(
            "the robot description's name '{}' is longer than the {MAX_NAME} bytes the protocol carries",
            robot.name
        ));
    }
    let duration_ms = (test.duration_s * 1000.0).round();
    if !(duration_ms >= 1.0 && duration_ms <= f64::from(TEST_MAX_MS)) {
        return Err(format!(
            "the firmware's motor test lasts at most {} s: ask for a --duration up to that",
            f64::from(TEST_MAX_MS) / 1000.0
        ));
    }
    let (drive, sign, capped) = wire_drive(robot, test)?;
    // The figures are of the step the firmware makes: the capped one.
    let mut test = *test;
    test.drive = capped.as_ref().map_or(test.drive, |(d, _)| *d);
    let (test, capped) = (&test, capped.map(|(_, note)| note));
    let mut port = serialport::new(path, baud)
        .timeout(Duration::from_millis(2))
        .open()
        .map_err(|e| format!("cannot open {path}: {e}"))?;
    let mut link = Link::new(path, &mut *port);
    let opts = RunOptions::default();
    let session = new_session();
    let ready = match handshake::connect(&mut link, session, robot, &opts, events)? {
        Outcome::Ready(r) => r,
        Outcome::Refused(_, message) => return Err(message),
    };
    if ready.capabilities & CAP_MOTOR_TEST == 0 {
        return Err(format!(
            "the robot at {path} cannot run motor experiments: its firmware says it does not drive DC motors \
             and measure their speed (a hobby-servo build has no open-loop test mode); run the experiment on \
             the twin with --sim"
        ));
    }
    // To the start of the travel, the others at HOME, as a run would move it.
    let limit = robot.motion.max_speed_deg_s[k];
    let (start, _) = start_and_stop(robot, k, sign, limit)?;
    let mut target = robot.home.joints_deg.actuated();
    target[k] = start;
    let approach = joint_move_plan(robot, ready.commanded_deg, target.joints().to_array(), ready.magnet_on)
        .map_err(|e| format!("cannot bring {} to the start of its travel: {e}", NAMES[k]))?;
    events(Event::Note(&format!("moving {} to {start:.1}°, the start of its travel", NAMES[k])));
    let stream = Stream::new(None, &approach);
    let mut serial = SerialRun::default();
    let played = play(&mut link, session, &stream, &approach, stop, events, &mut serial, Instant::now());
    if let Some((_, message)) = played.fault {
        return Err(format!("the move to the start of the travel failed: {message}"));
    }
    let samples = step(&mut link, session, k, drive, duration_ms as u16, test.duration_s, stop)?;
    let mut response = response(path, test, &samples)?;
    response.capped = capped;
    // Back to HOME in a session of its own (the test's stream index is spent).
    home(&mut link, robot, &opts, events)?;
    Ok(response)
}

/// The drive as the protocol carries it, its direction, and what the firmware's cap will make of
/// it (the same cap, computed the same way from the description).
#[allow(clippy::type_complexity)]
fn wire_drive(robot: &Robot, test: &Test) -> Result<(TestDrive, f64, Option<(Drive, String)>), String> {
    let k = test.joint;
    let limit = robot.motion.max_speed_deg_s[k];
    let milli = |v: f64, unit: &str| {
        let m = (v * 1000.0).round();
        if m.abs() >= 1.0 && m.abs() <= f64::from(i16::MAX) {
            Ok(m as i16)
        } else {
            Err(format!("the step of {v} {unit} does not fit the protocol (0.001 to 32.767)"))
        }
    };
    Ok(match test.drive {
        Drive::Volts(v) => {
            let cap = test_max_volts(robot)[k];
            let capped = (v.abs() > cap + 5e-4).then(|| {
                let note = format!(
                    "the firmware caps the step at {:.2} V (asked {v} V): the motor's steady speed stays under \
                     {:.0} % of {}'s speed limit ({limit}°/s)",
                    cap * v.signum(),
                    TEST_SPEED_FRACTION * 100.0,
                    NAMES[k]
                );
                (Drive::Volts(cap * v.signum()), note)
            });
            (TestDrive::Millivolts(milli(v, "V")?), v.signum(), capped)
        }
        Drive::Speed(w) => {
            let cap = speed_cap(robot, k, TEST_SPEED_FRACTION);
            let capped = (w.abs() > cap + 5e-4).then(|| {
                let note = format!(
                    "the firmware caps the reference at {:.3} rad/s (asked {w} rad/s): {:.0} % of {}'s speed limit \
                     ({limit}°/s)",
                    cap * w.signum(),
                    TEST_SPEED_FRACTION * 100.0,
                    NAMES[k]
                );
                (Drive::Speed(cap * w.signum()), note)
            });
            (TestDrive::SpeedMradS(milli(w, "rad/s")?), w.signum(), capped)
        }
    })
}

/// Rests, asks for the test and gathers its samples until it ends.
fn step(
    link: &mut Link,
    session: u16,
    motor: usize,
    drive: TestDrive,
    duration_ms: u16,
    duration_s: f64,
    stop: &AtomicBool,
) -> Result<Vec<armc_fw_core::protocol::TestSample>, String> {
    let path = link.path.to_string();
    let mut beat = Instant::now();
    let mut heard = Instant::now();
    let keep_alive = |link: &mut Link, beat: &mut Instant| -> Result<(), String> {
        if beat.elapsed() > Duration::from_millis(HEARTBEAT_MS) {
            link.send(&Command::Heartbeat)?;
            *beat = Instant::now();
        }
        Ok(())
    };
    let rest = Instant::now();
    while rest.elapsed() < Duration::from_millis(SETTLE_BEFORE_MS) {
        keep_alive(link, &mut beat)?;
        if !link.poll()?.is_empty() {
            heard = Instant::now();
        }
    }
    let seq = link.send(&Command::Test { session, motor: motor as u8, drive, duration_ms })?;
    beat = Instant::now();
    let asked = Instant::now();
    let bound = Duration::from_secs_f64(duration_s) + Duration::from_millis(END_GRACE_MS);
    let mut samples = Vec::new();
    loop {
        if stop.load(std::sync::atomic::Ordering::SeqCst) {
            let _ = link.send(&Command::Stop);
            return Err(format!("stopped: the robot at {path} was told to stop during the motor test"));
        }
        if asked.elapsed() > bound {
            let _ = link.send(&Command::Stop);
            return Err(format!("the robot at {path} did not end its motor test in time"));
        }
        if heard.elapsed() > Duration::from_millis(SILENCE_MS) {
            let _ = link.send(&Command::Stop);
            return Err(format!("the robot at {path} went silent during the motor test"));
        }
        keep_alive(link, &mut beat)?;
        for p in link.poll()? {
            heard = Instant::now();
            match Reply::decode(&p) {
                Some(Reply::Nak { seq: s, reason, .. }) if s == seq => {
                    return Err(format!("the robot at {path} refused the motor test: {}", reason.describe()));
                }
                Some(Reply::TestSample(s)) if s.session == session && usize::from(s.motor) == motor => {
                    samples.push(s);
                    if s.end != TestEnd::Running as u8 {
                        return Ok(samples);
                    }
                }
                Some(Reply::Telemetry(t)) if t.session == session && t.state == State::Fault as u8 => {
                    return Err(format!(
                        "the robot faulted during the motor test: {}",
                        armc_fw_core::protocol::Reason::from_u8(t.fault).describe()
                    ));
                }
                _ => {}
            }
        }
    }
}

/// The samples as a [`Response`]; a test ended by anything but its time or its travel is an error.
fn response(path: &str, test: &Test, samples: &[armc_fw_core::protocol::TestSample]) -> Result<Response, String> {
    let last = samples.last().ok_or("the motor test sent no samples")?;
    let t_end = f64::from(last.t_ms) / 1000.0;
    let name = NAMES[test.joint];
    let cut_short = match TestEnd::from_u8(last.end) {
        Some(TestEnd::Time) | Some(TestEnd::Running) => None,
        Some(TestEnd::Travel) => Some(format!(
            "the step ended after {t_end:.2} s: {name} came to the end of its travel (the firmware stops it where it \
             can still brake inside its limits)"
        )),
        Some(TestEnd::Speed) => Some(format!(
            "the step ended after {t_end:.2} s: {name} went faster than its speed limit, and the firmware braked it"
        )),
        Some(end @ (TestEnd::Command | TestEnd::Watchdog | TestEnd::Fault)) => {
            return Err(format!("the motor test on the robot at {path} was ended early ({end:?}) after {t_end:.2} s"))
        }
        None => return Err(format!("the robot at {path} ended its motor test for an unknown reason {}", last.end)),
    };
    let samples = samples
        .iter()
        .map(|s| Sample {
            t: f64::from(s.t_ms) / 1000.0,
            speed: f64::from(s.speed_mrad_s) / 1000.0,
            position: (f64::from(s.position_mdeg) / 1000.0).to_radians(),
            volts: f64::from(s.millivolts) / 1000.0,
            amps: (s.milliamps != NOT_MEASURED_MA).then(|| f64::from(s.milliamps) / 1000.0),
        })
        .collect();
    Ok(Response { test: *test, samples, cut_short, capped: None, backend: path.to_string() })
}

/// A new session that brings the arm to HOME from where the test left it.
fn home(link: &mut Link, robot: &Robot, opts: &RunOptions, events: &mut dyn FnMut(Event)) -> Result<(), String> {
    let session = new_session();
    let ready = match handshake::connect(link, session, robot, opts, &mut |_| {})? {
        Outcome::Ready(r) => r,
        Outcome::Refused(_, message) => return Err(format!("after the test: {message}")),
    };
    let to = robot.home.joints_deg.to_array();
    if ready.commanded_deg.map(armc_fw_core::machine::to_mdeg) == to.map(armc_fw_core::machine::to_mdeg) {
        return Ok(());
    }
    // The magnet as it is: the host never switches it behind the user's back.
    let plan =
        joint_move_plan(robot, ready.commanded_deg, to, ready.magnet_on).map_err(|e| format!("after the test: {e}"))?;
    events(Event::Note("back to HOME"));
    let stream = Stream::new(None, &plan);
    let stop = AtomicBool::new(false);
    let mut serial = SerialRun::default();
    let played = play(link, session, &stream, &plan, &stop, events, &mut serial, Instant::now());
    match played.fault {
        Some((_, message)) => Err(format!("the move back to HOME failed: {message}")),
        None => Ok(()),
    }
}
