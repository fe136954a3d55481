//! `armc run --port`: a plan streamed to the robot's firmware over serial, with the protocol of
//! docs/protocol.md. Each run is a session of its own:
//!
//! - `handshake`: Hello with a fresh session id (three tries), the answer checked (protocol
//!   version, name, limits), the previous run's end reported, a latched fault refused or cleared
//!   (`--clear-fault`), and a wait until the arm is at rest and Idle;
//! - a move to HOME from where the firmware commands the arm, if it stands elsewhere;
//! - `stream`: setpoints made lazily from the plans as credit allows, a WAIT as one Dwell,
//!   retransmission (go-back-N) from a window of the unacknowledged ones only;
//! - `watch`: the robot checked against the plan on every telemetry report (following error,
//!   limits, progress, the end), and a Stop on any fault, refusal, stall, silence or Ctrl-C.
//!
//! `experiment` uses the same steps for `armc experiment --port`: a motor test (protocol 4).

pub mod experiment;
mod handshake;
pub mod stream;
mod watch;

pub use handshake::{new_session, IDLE_WAIT_MS};
pub use watch::{ARRIVAL_FRACTION, RESEND_BOUND, SETTLE_MS, STALL_MS};

use crate::report::{Backend, Fault, FaultKind, RunReport, SerialRun, TraceRow};
use crate::serial::link::Link;
use armc_fw_core::machine::to_mdeg;
use armc_fw_core::protocol::{Command, Reason, Reply, PROTOCOL_VERSION};
use armc_lang::ast::MoveKind;
use armc_lang::motion::{ContextNode, Frame, JointSpeed, Motion, MotionKind, MotionProgram, MoveCmd};
use armc_planner::build::plan as make_plan;
use armc_planner::plan::Plan;
use armc_robot::Robot;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use stream::{Outbox, Stream, TICK_S};
use watch::{Verdict, Watch};

/// A link silent for this long is lost; a handshake try waits this long for its answer.
pub const SILENCE_MS: u64 = 500;
/// An unacknowledged frame is sent again after this long.
const RETRANSMIT_MS: u64 = 100;
/// Frames in flight at once.
const WINDOW: usize = 8;
/// Heartbeats keep the firmware's watchdog fed while there is nothing else to send.
const HEARTBEAT_MS: u64 = 50;

/// How a run starts.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Clear a fault the firmware has latched (after saying what it was) instead of refusing.
    pub clear_fault: bool,
    /// What to do when the magnet is on before the run (a part may be held).
    pub magnet: HeldMagnet,
}

/// The magnet on at the start of a run: the firmware keeps it through a Stop and a new session,
/// so a part the last run held may still hang on it, and nothing may switch it off unannounced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HeldMagnet {
    /// Refuse before anything moves, unless the program's first magnet statement is MAGNET ON
    /// before its first move (then the magnet is kept on).
    #[default]
    Refuse,
    /// `--release-part`: switch it off where the arm stands, wait [`RELEASE_S`], then home.
    Release,
    /// `--keep-magnet`: home with it on; the program's first magnet statement decides.
    Keep,
}

/// How long the arm stands still after `--release-part` switched the magnet off, so that a
/// part falls where it was and is not flung by the move to HOME (s).
pub const RELEASE_S: f64 = 0.5;

/// Events for the person watching.
pub enum Event<'a> {
    Note(&'a str),
    Print(&'a str),
    Progress {
        done: usize,
        total: usize,
        tracking_deg: f64,
    },
    /// A telemetry report: as a trace row (time since the run started, the plan's joints at the
    /// tick the robot last played, what the robot reports, and the TCP of its measured joints);
    /// `index`, the ticks the robot reports having played (the move to HOME included); and
    /// `program_tick`, the tick of the program's own plan it last played (None while moving to
    /// HOME, or before it has played anything).
    Telemetry {
        row: TraceRow,
        index: usize,
        program_tick: Option<usize>,
    },
}

/// A plan that takes the robot from `from` to `to` (joints, degrees) with a MOVJ at VJ=25%, the
/// magnet on all along if `magnet` (else as the planner leaves it: off), after checking that
/// `from` is within the limits.
pub(super) fn joint_move_plan(robot: &Robot, from: [f64; 3], to: [f64; 3], magnet: bool) -> Result<Plan, String> {
    if let Err(b) = robot.check_limits(from) {
        return Err(format!(
            "the robot reports JOINTS({:.1}°, {:.1}°, {:.1}°), outside its limits: {}",
            from[0],
            from[1],
            from[2],
            b.describe()
        ));
    }
    let home = armc_robot::Joints::from(to);
    let cmd = MoveCmd {
        kind: MoveKind::Joint,
        start: robot.fk(from),
        start_joints: from.into(),
        via: None,
        target: robot.fk(home),
        target_joints: home,
        tcp_speed: 100.0,
        joint_speed: JointSpeed::Fraction(0.25),
        acc: 1.0,
        zone: None,
    };
    let kinds = magnet.then_some(MotionKind::Magnet(true)).into_iter().chain([MotionKind::Move(Box::new(cmd))]);
    Ok(plan_at(robot, from, kinds.collect()))
}

/// A plan of `kinds` that starts at `from` (the planner starts a program at HOME: here HOME is
/// where the arm stands).
fn plan_at(robot: &Robot, from: [f64; 3], kinds: Vec<MotionKind>) -> Plan {
    let mut robot = robot.clone();
    robot.home.joints_deg = from.into();
    let motions =
        kinds.into_iter().map(|kind| Motion { kind, span: Default::default(), line: 1, context: 0 }).collect();
    make_plan(&MotionProgram { robot, motions, contexts: vec![ContextNode { parent: 0, frame: Frame::Root }] })
}

/// The plan time of the program's first magnet statement, and whether it switches the magnet
/// on before the program's first move (None: it has none).
fn first_magnet(plan: &Plan) -> Option<(f64, bool)> {
    let first = plan.segments.iter().find(|s| s.kind.switches_magnet() || s.kind.is_move())?;
    let on_first = first.kind.switches_magnet() && first.magnet;
    let t = plan.segments.iter().find(|s| s.kind.switches_magnet()).map(|s| s.t_start)?;
    Some((t, on_first))
}

/// Why a run could not even start.
#[derive(Clone, Debug, PartialEq)]
pub enum StartError {
    /// The port cannot be opened (an I/O error: exit status 2).
    Open(String),
    /// The port opened, but the robot does not answer as it should (exit status 3).
    Link(String),
}

impl std::fmt::Display for StartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartError::Open(m) | StartError::Link(m) => f.write_str(m),
        }
    }
}

/// Streams a plan to the robot at `path`. `stop` is checked continually (Ctrl-C).
pub fn run(
    path: &str,
    baud: u32,
    plan: &Plan,
    opts: &RunOptions,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<RunReport, StartError> {
    let robot = &plan.robot;
    super::check_name(robot).map_err(StartError::Link)?;
    let mut port = serialport::new(path, baud)
        .timeout(Duration::from_millis(2))
        .open()
        .map_err(|e| StartError::Open(format!("cannot open {path}: {e}")))?;
    let mut link = Link::new(path, &mut *port);
    session(&mut link, plan, opts, stop, events).map_err(StartError::Link)
}

fn session(
    link: &mut Link,
    plan: &Plan,
    opts: &RunOptions,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<RunReport, String> {
    let robot = &plan.robot;
    let t0 = Instant::now();
    let session = new_session();
    let mut report = RunReport::start(Backend::Serial(SerialRun::default()), plan);
    let ready = match handshake::connect(link, session, robot, opts, events)? {
        handshake::Outcome::Ready(r) => r,
        handshake::Outcome::Refused(kind, message) => {
            report.fault = Some(Fault { kind, message, at_s: t0.elapsed().as_secs_f64() });
            report.duration_s = t0.elapsed().as_secs_f64();
            return Ok(report);
        }
    };
    let from = ready.commanded_deg;
    report.final_joints_deg = from.into();
    let mut serial = SerialRun { magnet_at_start: Some(ready.magnet_on), ..SerialRun::default() };
    let at = format!("JOINTS({:.1}°, {:.1}°, {:.1}°)", from[0], from[1], from[2]);
    // The magnet on before the run: never switched off unannounced (docs/protocol.md).
    let first = first_magnet(plan);
    let (release, keep) = match (ready.magnet_on, opts.magnet, first) {
        (false, ..) => (false, false),
        (true, HeldMagnet::Release, _) => (true, false),
        (true, HeldMagnet::Keep, _) => {
            events(Event::Note(
                "the magnet is on (a part may be held): keeping it on until the program's first magnet statement (--keep-magnet)",
            ));
            (false, true)
        }
        (true, HeldMagnet::Refuse, Some((_, true))) => {
            events(Event::Note(
                "the magnet is on (a part may be held): it stays on, as the program's first magnet statement is MAGNET ON",
            ));
            (false, true)
        }
        (true, HeldMagnet::Refuse, _) => {
            report.backend = Backend::Serial(serial);
            report.fault = Some(Fault {
                kind: FaultKind::Refused,
                message: format!(
                    "the magnet is on at {at}: a part may be held from the last run, and this program starts with \
                     the magnet off. Nothing moved. Run again with --release-part to switch the magnet off where the \
                     arm stands (the part falls there), then move to HOME; or with --keep-magnet to move to HOME with \
                     the magnet on and let the program's first magnet statement decide"
                ),
                at_s: t0.elapsed().as_secs_f64(),
            });
            report.duration_s = t0.elapsed().as_secs_f64();
            return Ok(report);
        }
    };
    let release_plan = release.then(|| {
        events(Event::Note(&format!(
            "the magnet is on: switching it off where the arm stands, {at}, and waiting {RELEASE_S} s (--release-part)"
        )));
        plan_at(robot, from, vec![MotionKind::Wait(RELEASE_S)])
    });
    let homing = if from.map(to_mdeg) != robot.home.joints_deg.to_array().map(to_mdeg) {
        let h = joint_move_plan(robot, from, robot.home.joints_deg.to_array(), keep)
            .map_err(|e| format!("cannot bring the robot to HOME: {e}"))?;
        events(Event::Note(&format!("the robot stands at {at}: moving it to HOME first (MOVJ, VJ=25%)")));
        serial.brought_home = true;
        Some(h)
    } else {
        None
    };
    let magnet_until = if keep { first.map_or(f64::INFINITY, |(t, _)| t) } else { f64::NEG_INFINITY };
    let before: Vec<&Plan> = release_plan.iter().chain(homing.iter()).collect();
    let stream = Stream::with_legs(before, plan, magnet_until);
    serial.setpoints = stream.total() as usize;
    let result = play(link, session, &stream, plan, stop, events, &mut serial, t0);
    report.max_tracking_error_deg = result.max_tracking_deg;
    report.final_joints_deg = result.final_deg.into();
    report.fault = result.fault.map(|(kind, message)| Fault { kind, message, at_s: result.at_s });
    report.duration_s = t0.elapsed().as_secs_f64();
    serial.dropped = link.dropped();
    report.backend = Backend::Serial(serial);
    Ok(report)
}

struct Played {
    max_tracking_deg: [f64; 3],
    final_deg: [f64; 3],
    fault: Option<(FaultKind, String)>,
    at_s: f64,
}

/// Streams `stream` and watches the robot play it, until it ends where the plan does or fails.
#[allow(clippy::too_many_arguments)]
fn play(
    link: &mut Link,
    session: u16,
    stream: &Stream,
    plan: &Plan,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
    serial: &mut SerialRun,
    t0: Instant,
) -> Played {
    let robot = &plan.robot;
    let mut outbox = Outbox::new(stream, session);
    let mut watch = Watch::new(robot, stream);
    let program_first = stream.program_first() as usize;
    let mut prints = plan.prints().map(|(t, text)| (program_first + (t / TICK_S).round() as usize, text)).peekable();
    let mut credit = 0usize;
    // The sequence number of the heartbeat whose Ack is awaited (set by the first, below).
    let mut heartbeat: Option<u8>;
    let mut malformed = 0u32;
    let mut last_heard = Instant::now();
    // When the robot was last heard, on the run's clock, for the message of a lost link (whose
    // own time, the fault's, is when it was declared lost): how long the host took to notice.
    let heard = |at: Instant| format!("last heard at t = {:.2} s", at.duration_since(t0).as_secs_f64());
    let mut last_sent = Instant::now();
    let mut final_deg = stream.at(0).joints.to_array();
    let total = stream.total() as usize;
    let fault: Option<(FaultKind, String)> = 'run: {
        // Ask for the credit first: a heartbeat's acknowledgement carries it.
        match link.send(&Command::Heartbeat) {
            Ok(seq) => heartbeat = Some(seq),
            Err(e) => break 'run Some((FaultKind::LinkLost, e)),
        }
        loop {
            if stop.load(Ordering::SeqCst) {
                // The message is made once the robot has said where it stopped (below).
                break 'run Some((FaultKind::StopRequested, String::new()));
            }
            // Send what the credit allows.
            let mut short_of_credit = false;
            while outbox.frames_in_flight() < WINDOW {
                let free = credit.saturating_sub(outbox.slots_in_flight());
                let Some(message) = outbox.next(free) else {
                    short_of_credit = !outbox.done();
                    break;
                };
                match link.send(&message.command) {
                    Ok(seq) => outbox.sent(seq, &message),
                    Err(e) => {
                        let m = format!("{e} ({}) {}", heard(last_heard), watch.where_text());
                        break 'run Some((FaultKind::LinkLost, m));
                    }
                }
                last_sent = Instant::now();
            }
            // Go back: resend from the oldest frame not acknowledged in time.
            if outbox.oldest_sent().is_some_and(|t| t.elapsed() > Duration::from_millis(RETRANSMIT_MS)) {
                outbox.go_back();
                serial.retransmitted += 1;
                watch.resent();
                continue;
            }
            if last_sent.elapsed() > Duration::from_millis(HEARTBEAT_MS) {
                match link.send(&Command::Heartbeat) {
                    Ok(seq) => heartbeat = Some(seq),
                    Err(e) => {
                        let m = format!("{e} ({}) {}", heard(last_heard), watch.where_text());
                        break 'run Some((FaultKind::LinkLost, m));
                    }
                }
                last_sent = Instant::now();
            }
            // A read error means the far end closed: the silence check below decides.
            for p in link.poll().unwrap_or_default() {
                last_heard = Instant::now();
                match Reply::decode(&p) {
                    Some(Reply::Ack { seq, free }) => {
                        // Credit only from the Ack of a frame in flight or of the last heartbeat,
                        // each counted once: a replayed or stray Ack says nothing of the queue now.
                        let fresh = outbox.acked(seq);
                        if fresh {
                            watch.acked();
                        }
                        if fresh || heartbeat == Some(seq) {
                            credit = free as usize;
                            if heartbeat == Some(seq) {
                                heartbeat = None;
                            }
                        }
                    }
                    Some(Reply::Nak { seq, reason: Reason::Sequence, .. }) => {
                        // A frame was lost: go back to the oldest one not acknowledged (once for
                        // the frames in flight; refusals of frames already given up are old news).
                        if outbox.in_flight(seq) {
                            outbox.go_back();
                            serial.retransmitted += 1;
                            watch.resent();
                        }
                    }
                    Some(Reply::Nak { reason, .. }) => {
                        break 'run Some((
                            FaultKind::Refused,
                            format!("the robot refused the stream: {} {}", reason.describe(), watch.where_text()),
                        ));
                    }
                    Some(Reply::Telemetry(t)) if t.session == session => {
                        let index = t.index as usize;
                        let at = stream.at(t.index.saturating_sub(1));
                        let meas = t.measured_mdeg.map(|v| v as f64 / 1000.0);
                        final_deg = meas;
                        let verdict = watch.telemetry(&t);
                        let program_tick = if index > program_first { at.program_tick } else { None };
                        events(Event::Telemetry {
                            row: TraceRow {
                                t: t0.elapsed().as_secs_f64(),
                                cmd_deg: at.joints,
                                meas_deg: meas.into(),
                                volts: t.millivolts.map(|v| v as f64 / 1000.0),
                                amps: None,
                                tcp_mm: robot.fk(meas),
                                magnet: t.magnet,
                                incident: None,
                            },
                            index,
                            program_tick,
                        });
                        while let Some((_, text)) = prints.next_if(|(tick, _)| *tick < index.max(1)) {
                            events(Event::Print(text));
                        }
                        let tracking = watch.max_tracking_deg.iter().copied().fold(0.0, f64::max);
                        events(Event::Progress { done: index.min(total), total, tracking_deg: tracking });
                        match verdict {
                            Verdict::Going => {}
                            Verdict::Done => break 'run None,
                            Verdict::Stop(kind, message) => break 'run Some((kind, message)),
                        }
                    }
                    // Another session's telemetry (sent before this Hello), a stray HelloAck:
                    // nothing to act on.
                    Some(Reply::Telemetry(_) | Reply::HelloAck { .. } | Reply::TestSample(_)) => {}
                    // A frame whose CRC holds but that decodes as no reply: once may be a board
                    // starting up; again, the board is not speaking this protocol.
                    None => {
                        malformed += 1;
                        if malformed >= MALFORMED_BOUND {
                            break 'run Some((FaultKind::Refused, malformed_text(&p, malformed, &watch)));
                        }
                    }
                }
            }
            if let Some(f) = watch.check(outbox.frames_in_flight() > 0, short_of_credit) {
                break 'run Some(f);
            }
            if last_heard.elapsed() > Duration::from_millis(SILENCE_MS) {
                break 'run Some((
                    FaultKind::LinkLost,
                    format!(
                        "the robot at {} has been silent for {SILENCE_MS} ms ({}) {}",
                        link.path,
                        heard(last_heard),
                        watch.where_text()
                    ),
                ));
            }
        }
    };
    let at_s = t0.elapsed().as_secs_f64();
    let mut fault = fault;
    if fault.is_some() {
        // Twice: a Stop lost on a noisy link would leave it to the firmware's watchdog.
        for _ in 0..2 {
            let _ = link.send(&Command::Stop);
        }
        if !matches!(fault, Some((FaultKind::LinkLost, _))) {
            // What the robot played is what it says once stopped, not the host's last report:
            // ticks queued before the Stop (a MAGNET ON among them) may have played since.
            if let Some(t) = stopped_report(link, session) {
                final_deg = t.measured_mdeg.map(|v| v as f64 / 1000.0);
                watch.stopped_at(t);
            }
        }
    }
    if let Some((FaultKind::StopRequested, message)) = fault.as_mut() {
        *message = format!("stopped by Ctrl-C {}", watch.where_text());
    }
    serial.played = watch.last().map_or(0, |t| t.index as usize);
    Played { max_tracking_deg: watch.max_tracking_deg, final_deg, fault, at_s }
}

/// How long the host waits, after a Stop, for the robot to say where it stopped.
const STOPPED_REPORT_MS: u64 = 300;

/// CRC-valid frames that decode as no reply, in one run, that end it.
pub const MALFORMED_BOUND: u32 = 3;

/// "a malformed frame from the board": what came (its length and kind byte) and what was
/// expected.
fn malformed_text(p: &[u8], n: u32, watch: &Watch) -> String {
    format!(
        "a malformed frame from the board, {n} times: its CRC holds but it decodes as no reply of protocol \
         {PROTOCOL_VERSION} (the last: {} bytes, kind byte 0x{:02x}; expected an Ack, a Nak or a Telemetry of \
         their sizes) {}",
        p.len(),
        p.first().copied().unwrap_or(0),
        watch.where_text()
    )
}

/// The first telemetry of this session that the robot sends after a Stop, once it no longer
/// plays: where the stream stopped (None if it says nothing in time).
fn stopped_report(link: &mut Link, session: u16) -> Option<armc_fw_core::protocol::Telemetry> {
    use armc_fw_core::protocol::State;
    let asked = Instant::now();
    while asked.elapsed() < Duration::from_millis(STOPPED_REPORT_MS) {
        for p in link.poll().unwrap_or_default() {
            if let Some(Reply::Telemetry(t)) = Reply::decode(&p) {
                let playing = [State::Running, State::Hold, State::Dwell].map(|s| s as u8);
                if t.session == session && !playing.contains(&t.state) {
                    return Some(t);
                }
            }
        }
    }
    None
}
