//! `armc run --port`: a plan streamed to the robot's firmware over serial, with the protocol of
//! docs/protocol.md — handshake, a checked move to HOME when the robot stands elsewhere,
//! setpoints every 10 ms under credit-based flow control, retransmission of lost frames, and a
//! clean stop on any fault, refusal, silence or Ctrl-C.

use super::link::{send, FrameReader};
use crate::report::{motion_count, Backend, Fault, FaultKind, RunReport, SerialRun, TraceRow};
use armc_fw_core::machine::to_mdeg;
use armc_fw_core::protocol::{
    Command, Reason, Reply, Setpoint, State, Telemetry, MAX_NAME, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION,
};
use armc_lang::ast::MoveKind;
use armc_lang::motion::{ContextNode, Frame, JointSpeed, Motion, MotionKind, MotionProgram, MoveCmd};
use armc_planner::plan::{plan as make_plan, Plan};
use armc_robot::Robot;
use serialport::SerialPort;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A link silent for this long is lost.
pub const SILENCE_MS: u64 = 500;
/// An unacknowledged frame is sent again after this long.
const RETRANSMIT_MS: u64 = 100;
/// Frames in flight at once.
const WINDOW: usize = 8;
/// Heartbeats keep the firmware's watchdog fed while there is nothing else to send.
const HEARTBEAT_MS: u64 = 50;

/// Events for the person watching.
pub enum Event<'a> {
    Note(&'a str),
    Print(&'a str),
    Progress {
        done: usize,
        total: usize,
        tracking_deg: f64,
    },
    /// A telemetry report as a trace row: time since the run started, the setpoint commanded
    /// at its index, what the robot reports, and the TCP of its measured joints.
    Telemetry(TraceRow),
}

/// A plan that takes the robot from `from` to HOME with a MOVJ at VJ=25%, after checking that
/// `from` is within the limits.
pub fn homing_plan(robot: &Robot, from: [f64; 3]) -> Result<Plan, String> {
    if let Err(b) = robot.check_limits(from) {
        return Err(format!(
            "the robot reports JOINTS({:.1}°, {:.1}°, {:.1}°), outside its limits: {}",
            from[0],
            from[1],
            from[2],
            b.describe()
        ));
    }
    let home = robot.home.joints_deg;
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
    let mp = MotionProgram {
        robot: robot.clone(),
        motions: vec![Motion { kind: MotionKind::Move(Box::new(cmd)), span: Default::default(), line: 1, context: 0 }],
        contexts: vec![ContextNode { parent: 0, frame: Frame::Root }],
    };
    Ok(make_plan(&mp))
}

struct InFlight {
    seq: u8,
    first: u32,
    count: u8,
    sent: Instant,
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
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<RunReport, StartError> {
    let mut port = serialport::new(path, baud)
        .timeout(Duration::from_millis(2))
        .open()
        .map_err(|e| StartError::Open(format!("cannot open {path}: {e}")))?;
    stream(path, &mut *port, plan, stop, events).map_err(StartError::Link)
}

fn stream(
    path: &str,
    port: &mut dyn SerialPort,
    plan: &Plan,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<RunReport, String> {
    let robot = &plan.robot;
    if robot.name.len() > MAX_NAME {
        return Err(format!(
            "the robot description's name '{}' is {} bytes long; the serial protocol carries at most {MAX_NAME}, \
             so no firmware can answer to it: shorten the name in the description (and the board's)",
            robot.name,
            robot.name.len()
        ));
    }
    // Boards like the ESP32 reset when DTR/RTS toggle: hold both released (a pseudo-terminal
    // has no such lines, so errors are ignored).
    let _ = port.write_data_terminal_ready(false);
    let _ = port.write_request_to_send(false);
    let t0 = Instant::now();
    let at = || t0.elapsed().as_secs_f64();
    let mut reader = FrameReader::default();
    let mut buf = [0u8; 300];
    let mut seq: u8 = 0;
    let fault = |kind: FaultKind, message: String| Fault { kind, message, at_s: t0.elapsed().as_secs_f64() };

    // TRANSITIONAL (protocol v3 skeleton): a session id from the clock.
    let session =
        (std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.subsec_nanos()).unwrap_or(1)
            as u16)
            .max(1);
    // Handshake: three tries.
    let mut hello = None;
    let mut telemetry: Option<Telemetry> = None;
    'tries: for _ in 0..3 {
        let n = Command::Hello { protocol: PROTOCOL_VERSION, session }.encode(seq, &mut buf).unwrap_or(0);
        send(port, &buf[..n]).map_err(|e| format!("cannot write to {path}: {e}"))?;
        let asked = Instant::now();
        while asked.elapsed() < Duration::from_millis(SILENCE_MS) {
            for p in reader.poll(port).map_err(|e| format!("{path}: {e}"))? {
                match Reply::decode(&p) {
                    Some(r @ Reply::HelloAck { .. }) => {
                        hello = Some(r);
                        break 'tries;
                    }
                    Some(Reply::Nak { reason: Reason::Unknown, .. }) => {
                        return Err(format!(
                            "the robot at {path} speaks another protocol version (armc speaks {PROTOCOL_VERSION})"
                        ));
                    }
                    Some(Reply::Telemetry(t)) => telemetry = Some(t),
                    _ => {}
                }
            }
        }
    }
    seq = seq.wrapping_add(1);
    let Some(Reply::HelloAck { protocol, name, name_len, limits_digest, firmware, .. }) = hello else {
        return Err(format!("no answer from {path}: is the robot connected and its firmware running?"));
    };
    if protocol != PROTOCOL_VERSION {
        return Err(format!(
            "the robot at {path} answers in protocol version {protocol} (firmware {}.{}.{}), armc speaks version \
             {PROTOCOL_VERSION}: update the firmware or armc so that both match",
            firmware[0], firmware[1], firmware[2]
        ));
    }
    let name = String::from_utf8_lossy(&name[..(name_len as usize).min(MAX_NAME)]).into_owned();
    let expected = super::firmware_config(robot, robot.home.joints_deg).limits_digest();
    let mut report = RunReport {
        backend: Backend::Serial(SerialRun::default()),
        duration_s: 0.0,
        motions: motion_count(plan),
        max_tracking_error_deg: [0.0; 3],
        max_tcp_error_mm: None,
        final_joints_deg: robot.home.joints_deg,
        fault: None,
        parts: Vec::new(),
        mirror: None,
    };
    if name != robot.name || limits_digest != expected {
        report.fault = Some(fault(
            FaultKind::Refused,
            format!(
                "the robot at {path} is '{name}' (firmware {}.{}.{}) and enforces other limits than the description '{}': refusing to run (digest {limits_digest:08x}, expected {expected:08x})",
                firmware[0], firmware[1], firmware[2], robot.name
            ),
        ));
        return Ok(report);
    }
    events(Event::Note(&format!(
        "connected to '{name}' (firmware {}.{}.{}) at {path}",
        firmware[0], firmware[1], firmware[2]
    )));

    // Where is the robot? Telemetry follows the handshake.
    let asked = Instant::now();
    while telemetry.is_none() && asked.elapsed() < Duration::from_millis(SILENCE_MS) {
        for p in reader.poll(port).map_err(|e| format!("{path}: {e}"))? {
            if let Some(Reply::Telemetry(t)) = Reply::decode(&p) {
                telemetry = Some(t);
            }
        }
    }
    let Some(first_tel) = telemetry else {
        report.fault = Some(fault(
            FaultKind::LinkLost,
            format!("the robot at {path} answered the handshake but sends no telemetry"),
        ));
        return Ok(report);
    };
    if first_tel.state == State::Fault as u8 {
        report.fault = Some(fault(
            FaultKind::FirmwareFault,
            format!("the robot reports a latched fault ({:?}); clear it first", Reason::from_u8(first_tel.fault)),
        ));
        return Ok(report);
    }
    let mut link = SerialRun::default();
    let at_start = first_tel.measured_mdeg.map(|v| v as f64 / 1000.0);
    let home = robot.home.joints_deg.to_array();
    let mut streams: Vec<&Plan> = Vec::new();
    let homing;
    if at_start.iter().zip(home).any(|(a, h)| (a - h).abs() > 0.5) {
        homing = homing_plan(robot, at_start).map_err(|e| format!("cannot bring the robot to HOME: {e}"))?;
        events(Event::Note(&format!(
            "the robot stands at JOINTS({:.1}°, {:.1}°, {:.1}°): moving it to HOME first (MOVJ, VJ=25%)",
            at_start[0], at_start[1], at_start[2]
        )));
        link.brought_home = true;
        streams.push(&homing);
    }
    streams.push(plan);

    // Every setpoint of the run, 10 ms apart, with the plan's joints kept for tracking.
    let mut points: Vec<(Setpoint, [f64; 3])> = Vec::new();
    let mut program_start = 0;
    for p in &streams {
        program_start = points.len(); // the program's own plan comes last
        for s in p.samples(0.01) {
            points.push((
                Setpoint { joints_mdeg: s.joints.to_array().map(to_mdeg), magnet: s.magnet },
                s.joints.to_array(),
            ));
        }
    }
    link.setpoints = points.len();
    let prints: Vec<(usize, &str)> =
        plan.prints().map(|(t, text)| (program_start + (t / 0.01).round() as usize, text)).collect();
    let mut next_print = 0;

    let mut next_to_send = 0usize;
    let mut in_flight: Vec<InFlight> = Vec::new();
    let mut credit = 0usize;
    let mut last_heard = Instant::now();
    let mut last_sent = Instant::now();
    let mut last_tel = first_tel;
    let mut acked_upto = 0usize;
    let send_frame =
        |port: &mut dyn SerialPort, buf: &mut [u8], seq: u8, first: usize, count: usize| -> Result<(), String> {
            let mut sp = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
            for (i, p) in points[first..first + count].iter().enumerate() {
                sp[i] = p.0;
            }
            let n = Command::Setpoints { session, first: first as u32, count: count as u8, points: sp }
                .encode(seq, buf)
                .unwrap_or(0);
            send(port, &buf[..n]).map_err(|e| format!("cannot write to {path}: {e}"))
        };
    // Ask for the credit first: a heartbeat's acknowledgement carries it.
    let n = Command::Heartbeat.encode(seq, &mut buf).unwrap_or(0);
    send(port, &buf[..n]).map_err(|e| format!("cannot write to {path}: {e}"))?;
    seq = seq.wrapping_add(1);
    loop {
        if stop.load(Ordering::SeqCst) {
            let n = Command::Stop.encode(seq, &mut buf).unwrap_or(0);
            let _ = send(port, &buf[..n]);
            report.fault = Some(fault(FaultKind::StopRequested, stop_message(&last_tel)));
            break;
        }
        // Send what the credit allows.
        while next_to_send < points.len() && in_flight.len() < WINDOW {
            let count = (points.len() - next_to_send).min(MAX_SETPOINTS_PER_FRAME);
            let in_flight_points: usize = in_flight.iter().map(|f| f.count as usize).sum();
            if credit < in_flight_points + count {
                break;
            }
            if let Err(e) = send_frame(port, &mut buf, seq, next_to_send, count) {
                report.fault = Some(fault(FaultKind::LinkLost, format!("{e} {}", where_text(&last_tel))));
                break;
            }
            in_flight.push(InFlight { seq, first: next_to_send as u32, count: count as u8, sent: Instant::now() });
            seq = seq.wrapping_add(1);
            next_to_send += count;
            last_sent = Instant::now();
        }
        // Go back: resend from the oldest frame not acknowledged in time.
        if let Some(oldest) = in_flight.first() {
            if oldest.sent.elapsed() > Duration::from_millis(RETRANSMIT_MS) {
                next_to_send = oldest.first as usize;
                in_flight.clear();
                link.retransmitted += 1;
                continue;
            }
        }
        if report.fault.is_none() && last_sent.elapsed() > Duration::from_millis(HEARTBEAT_MS) {
            let n = Command::Heartbeat.encode(seq, &mut buf).unwrap_or(0);
            if let Err(e) = send(port, &buf[..n]) {
                report.fault =
                    Some(fault(FaultKind::LinkLost, format!("cannot write to {path}: {e} {}", where_text(&last_tel))));
            }
            seq = seq.wrapping_add(1);
            last_sent = Instant::now();
        }
        if report.fault.is_some() {
            break;
        }
        // A read error means the far end closed: the silence check below decides.
        let payloads: Vec<Vec<u8>> = reader.poll(port).unwrap_or_default();
        for p in payloads {
            last_heard = Instant::now();
            match Reply::decode(&p) {
                Some(Reply::Ack { seq: s, free }) => {
                    credit = free as usize;
                    if let Some(pos) = in_flight.iter().position(|f| f.seq == s) {
                        let f = &in_flight[pos];
                        acked_upto = acked_upto.max(f.first as usize + f.count as usize);
                        in_flight.drain(..=pos);
                        // Credit counts what is queued now; what is still in flight will take room.
                    }
                }
                Some(Reply::Nak { seq: s, reason: Reason::Sequence, .. }) => {
                    // A frame was lost: go back to the oldest one not acknowledged.
                    if let Some(oldest) = in_flight.iter().find(|f| f.seq == s).or(in_flight.first()) {
                        next_to_send = acked_upto.min(oldest.first as usize);
                    }
                    in_flight.clear();
                    link.retransmitted += 1;
                }
                Some(Reply::Nak { reason, .. }) => {
                    report.fault = Some(fault(
                        FaultKind::Refused,
                        format!("the robot refused a command ({reason:?}) {}", where_text(&last_tel)),
                    ));
                }
                Some(Reply::Telemetry(t)) => {
                    last_tel = t;
                    let i = t.index as usize;
                    let meas = t.measured_mdeg.map(|v| v as f64 / 1000.0);
                    if i > 0 && i <= points.len() {
                        let cmd = points[i - 1].1;
                        for k in 0..3 {
                            report.max_tracking_error_deg[k] =
                                report.max_tracking_error_deg[k].max((cmd[k] - meas[k]).abs());
                        }
                    }
                    let commanded_deg = if i == 0 { at_start } else { points[(i - 1).min(points.len() - 1)].1 };
                    events(Event::Telemetry(TraceRow {
                        t: at(),
                        cmd_deg: commanded_deg.into(),
                        meas_deg: meas.into(),
                        volts: t.millivolts.map(|v| v as f64 / 1000.0),
                        amps: None,
                        tcp_mm: robot.fk(meas),
                        magnet: t.magnet,
                    }));
                    while next_print < prints.len() && prints[next_print].0 <= i {
                        events(Event::Print(prints[next_print].1));
                        next_print += 1;
                    }
                    let tracking = report.max_tracking_error_deg.iter().copied().fold(0.0, f64::max);
                    events(Event::Progress { done: i.min(points.len()), total: points.len(), tracking_deg: tracking });
                    if t.state == State::Fault as u8 {
                        report.fault = Some(fault(
                            FaultKind::FirmwareFault,
                            format!("the robot's firmware faulted ({:?}) {}", Reason::from_u8(t.fault), where_text(&t)),
                        ));
                    } else if Reason::from_u8(t.fault) == Reason::Underrun {
                        report.fault = Some(fault(
                            FaultKind::FirmwareFault,
                            format!(
                                "the robot's setpoint queue ran dry while it was moving (the host fell behind), \
                                 so it braked off the plan {}",
                                where_text(&t)
                            ),
                        ));
                    }
                    let finished =
                        next_to_send >= points.len() && in_flight.is_empty() && t.queued == 0 && i >= points.len();
                    if finished && t.state != State::Running as u8 {
                        report.final_joints_deg = t.measured_mdeg.map(|v| v as f64 / 1000.0).into();
                        report.duration_s = at();
                        link.dropped = reader.dropped();
                        report.backend = Backend::Serial(link);
                        return Ok(report);
                    }
                }
                _ => {}
            }
        }
        if report.fault.is_some() {
            let n = Command::Stop.encode(seq, &mut buf).unwrap_or(0);
            let _ = send(port, &buf[..n]);
            break;
        }
        if last_heard.elapsed() > Duration::from_millis(SILENCE_MS) {
            report.fault = Some(fault(
                FaultKind::LinkLost,
                format!("the robot at {path} has been silent for {SILENCE_MS} ms {}", where_text(&last_tel)),
            ));
            break;
        }
    }
    report.final_joints_deg = last_tel.measured_mdeg.map(|v| v as f64 / 1000.0).into();
    report.duration_s = at();
    link.dropped = reader.dropped();
    report.backend = Backend::Serial(link);
    Ok(report)
}

fn where_text(t: &Telemetry) -> String {
    let j = t.measured_mdeg.map(|v| v as f64 / 1000.0);
    format!("at setpoint {}; the robot was last at JOINTS({:.1}°, {:.1}°, {:.1}°)", t.index, j[0], j[1], j[2])
}

fn stop_message(t: &Telemetry) -> String {
    format!("stopped by Ctrl-C: the robot was told to stop {}", where_text(t))
}
