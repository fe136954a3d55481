//! Checking the robot while it plays the stream: what it reports is compared with the plan, and
//! a robot that lags, leaves its limits, stalls or ends off the plan ends the run.
//!
//! - Following: the plan's joints at the tick the robot reports having played, against its
//!   measured joints: an actuated coordinate (j1, j2, φ) off by more than the description's
//!   `motion.following_error_deg` ends the run, naming the coordinate, the error and the line.
//! - Limits: measured joints outside the description's limits, by more than the arrival
//!   tolerance below (a servo overshooting a target at a limit is not a breach), end the run.
//! - Progress: the robot's index must advance (a Dwell it plays advances it too): standing
//!   still for [`STALL_MS`] before the end — no credit, no acknowledgement, no telemetry, a Hold —
//!   ends the run; so do more than [`RESEND_BOUND`] resends in a row without an acknowledgement.
//! - The end: `ok` only when the robot reports every tick played, an empty queue, Idle, and
//!   measured joints within [`ARRIVAL_FRACTION`] of the following-error tolerance of the plan's
//!   end, within [`SETTLE_MS`] of its last tick.

use super::stream::Stream;
use crate::report::FaultKind;
use armc_fw_core::protocol::{Reason, State, Telemetry};
use armc_robot::{Joints, Robot};
use std::time::{Duration, Instant};

/// No progress for this long ends the run.
pub const STALL_MS: u64 = 500;
/// Resends in a row, none acknowledged in between, that end the run (a link that loses every
/// frame, or a firmware that refuses the stream's order).
pub const RESEND_BOUND: u32 = 12;
/// At the end, the measured joints must be within this fraction of the description's
/// following-error tolerance of the plan's end.
pub const ARRIVAL_FRACTION: f64 = 0.1;
/// How long after its last tick the arm may take to settle there.
pub const SETTLE_MS: u64 = 2000;

const COORDINATES: [&str; 3] = ["j1", "j2", "φ (j2 + j3)"];

/// What the watch decides.
pub enum Verdict {
    Going,
    /// Every tick played, and the arm stands where the plan ends.
    Done,
    Stop(FaultKind, String),
}

pub struct Watch<'s, 'a> {
    robot: &'a Robot,
    stream: &'s Stream<'a>,
    /// The last index the robot reported, and when it changed.
    index: u32,
    moved: Instant,
    /// Resends since the last acknowledgement.
    resends: u32,
    reached_end: Option<Instant>,
    last: Option<Telemetry>,
    pub max_tracking_deg: [f64; 3],
}

fn deg(v: [i32; 3]) -> Joints {
    Joints::from(v.map(|x| x as f64 / 1000.0))
}

impl<'s, 'a> Watch<'s, 'a> {
    pub fn new(robot: &'a Robot, stream: &'s Stream<'a>) -> Watch<'s, 'a> {
        Watch {
            robot,
            stream,
            index: 0,
            moved: Instant::now(),
            resends: 0,
            reached_end: None,
            last: None,
            max_tracking_deg: [0.0; 3],
        }
    }

    /// "at line 12" or "while moving to HOME", for the tick before `index`.
    pub fn where_in_program(&self, index: u32) -> String {
        match self.stream.at(index.saturating_sub(1)).line {
            Some(line) => format!("at line {line} of the program"),
            None => "while moving to HOME".to_string(),
        }
    }

    /// "at tick 120 of 560, at line 12 of the program; the robot was last at JOINTS(…)", and
    /// whether its magnet was on (then a part it held stays on it: the firmware keeps the magnet).
    pub fn where_text(&self) -> String {
        let Some(t) = self.last else {
            return format!("before any telemetry of this run ({} ticks to play)", self.stream.total());
        };
        let j = deg(t.measured_mdeg);
        format!(
            "at tick {} of {}, {}; the robot was last at JOINTS({:.1}°, {:.1}°, {:.1}°), its magnet {}",
            t.index,
            self.stream.total(),
            self.where_in_program(t.index),
            j.j1,
            j.j2,
            j.j3,
            if t.magnet { "on: a part it holds stays on it" } else { "off" }
        )
    }

    /// The robot's report once it stopped: where the run ended, for the messages after it.
    pub fn stopped_at(&mut self, t: Telemetry) {
        self.last = Some(t);
    }

    /// The last telemetry report of this session.
    pub fn last(&self) -> Option<Telemetry> {
        self.last
    }

    pub fn acked(&mut self) {
        self.resends = 0;
    }

    pub fn resent(&mut self) {
        self.resends += 1;
    }

    /// One telemetry report of this session.
    pub fn telemetry(&mut self, t: &Telemetry) -> Verdict {
        self.last = Some(*t);
        let total = self.stream.total();
        let stop = |kind, message: String| Verdict::Stop(kind, message);
        if t.index > total {
            return stop(
                FaultKind::Refused,
                format!(
                    "the robot reports {} ticks played of the {total} streamed: its telemetry is not to be trusted",
                    t.index
                ),
            );
        }
        if let Some(why) = self.unbelievable(t) {
            return stop(FaultKind::Refused, format!("a report from the board armc cannot believe: {why}"));
        }
        if t.index != self.index {
            self.index = t.index;
            self.moved = Instant::now();
        }
        let state = State::from_u8(t.state);
        let fault = Reason::from_u8(t.fault);
        match state {
            Some(State::Fault) => {
                return stop(
                    FaultKind::FirmwareFault,
                    format!("the robot's firmware faulted: {} {}", fault.describe(), self.where_text()),
                )
            }
            Some(State::Braking) | Some(State::Idle) if t.ended != 0 => {
                return stop(
                    FaultKind::FirmwareFault,
                    format!(
                        "the robot ended the stream off the plan: {}; it braked to rest {}",
                        Reason::from_u8(t.ended).describe(),
                        self.where_text()
                    ),
                )
            }
            Some(State::Braking) => {
                return stop(
                    FaultKind::FirmwareFault,
                    format!("the robot is braking off the plan {}", self.where_text()),
                )
            }
            Some(State::Test) => {
                return stop(
                    FaultKind::FirmwareFault,
                    format!("the robot is running a motor test, not the stream {}", self.where_text()),
                )
            }
            None => return stop(FaultKind::Refused, format!("the robot reports an unknown state {}", t.state)),
            Some(State::Idle | State::Running | State::Hold | State::Dwell) => {}
        }
        let measured = deg(t.measured_mdeg);
        let tolerance = self.robot.motion.following_error_deg;
        if let Err(b) = self.robot.limits.check(measured, tolerance * ARRIVAL_FRACTION) {
            return stop(
                FaultKind::OutsideLimits,
                format!("the robot reports measured joints outside its limits ({b}) {}", self.where_text()),
            );
        }
        let plan = self.stream.at(t.index.saturating_sub(1)).joints;
        let (p, m) = (plan.to_array(), measured.to_array());
        for k in 0..3 {
            self.max_tracking_deg[k] = self.max_tracking_deg[k].max((p[k] - m[k]).abs());
        }
        let (pa, ma) = (plan.actuated(), measured.actuated());
        for (k, name) in COORDINATES.iter().enumerate() {
            let off = (ma[k] - pa[k]).abs();
            if off > tolerance {
                return stop(
                    FaultKind::FollowingError,
                    format!(
                        "{name} is {off:.1}° off the plan (measured {:.1}°, planned {:.1}°; tolerance {tolerance}°) {}",
                        ma[k],
                        pa[k],
                        self.where_text()
                    ),
                );
            }
        }
        if t.index < total {
            return Verdict::Going;
        }
        let reached = *self.reached_end.get_or_insert_with(Instant::now);
        let end = self.stream.end().actuated();
        let arrival = tolerance * ARRIVAL_FRACTION;
        let off = (0..3).map(|k| (ma[k] - end[k]).abs()).fold(0.0, f64::max);
        if t.queued == 0 && state == Some(State::Idle) && off <= arrival {
            return Verdict::Done;
        }
        if reached.elapsed() > Duration::from_millis(SETTLE_MS) {
            return stop(
                FaultKind::FollowingError,
                format!(
                    "the robot played every tick but did not come to rest where the plan ends within {SETTLE_MS} ms \
                     ({off:.2}° off, tolerance {arrival:.2}°; state {:?}, {} queued) {}",
                    state,
                    t.queued,
                    self.where_text()
                ),
            );
        }
        Verdict::Going
    }

    /// What in a telemetry report cannot be true of a firmware playing this stream: a field's
    /// byte no firmware sends, a state that contradicts the report's own stream end, a tick index
    /// gone back, commanded joints outside the limits, a magnet other than the stream's. Said as
    /// what was received and what was expected.
    fn unbelievable(&self, t: &Telemetry) -> Option<String> {
        let known_reason = |v: u8| v == 0 || Reason::from_u8(v) as u8 == v;
        let Some(state) = State::from_u8(t.state) else {
            return Some(format!("state byte {} (expected one of the firmware's states, 0 to 6)", t.state));
        };
        if !known_reason(t.fault) {
            return Some(format!("fault byte {} (expected 0 or one of the firmware's reasons)", t.fault));
        }
        if !known_reason(t.ended) {
            return Some(format!("stream-end byte {} (expected 0 or one of the firmware's reasons)", t.ended));
        }
        if t.ended != 0 && matches!(state, State::Running | State::Dwell | State::Hold) {
            return Some(format!(
                "state {state:?} with its stream ended ({}): a firmware brakes and rests after an ended stream",
                Reason::from_u8(t.ended).describe()
            ));
        }
        if usize::from(t.queued) > armc_fw_core::machine::QUEUE {
            return Some(format!(
                "{} slots queued (the firmware's queue holds {})",
                t.queued,
                armc_fw_core::machine::QUEUE
            ));
        }
        if t.index < self.index {
            return Some(format!("tick {} after tick {} (a session's ticks never go back)", t.index, self.index));
        }
        let commanded = deg(t.commanded_mdeg);
        let tolerance = self.robot.motion.following_error_deg * ARRIVAL_FRACTION;
        if let Err(b) = self.robot.limits.check(commanded, tolerance) {
            return Some(format!(
                "commanded joints JOINTS({:.1}°, {:.1}°, {:.1}°), outside the limits ({b}): the firmware keeps them within",
                commanded.j1, commanded.j2, commanded.j3
            ));
        }
        // The magnet is the last played tick's (or, racing it, the next's).
        if t.index > 0 && t.index <= self.stream.total() {
            let (was, next) =
                (self.stream.at(t.index - 1).magnet, self.stream.at(t.index.min(self.stream.total() - 1)).magnet);
            if t.magnet != was && t.magnet != next {
                return Some(format!(
                    "the magnet {} at tick {} (the stream has it {})",
                    if t.magnet { "on" } else { "off" },
                    t.index,
                    if was { "on" } else { "off" }
                ));
            }
        }
        None
    }

    /// The checks of time: a robot that makes no progress, a resend storm, an arm that does not
    /// settle. `waiting_ack`: frames are in flight; `short_of_credit`: the next frame does not
    /// fit in the robot's last credit.
    pub fn check(&self, waiting_ack: bool, short_of_credit: bool) -> Option<(FaultKind, String)> {
        if self.resends > RESEND_BOUND {
            return Some((
                FaultKind::NoProgress,
                format!(
                    "{} resends in a row, none acknowledged: the link or the robot is lost {}",
                    self.resends,
                    self.where_text()
                ),
            ));
        }
        if let Some(reached) = self.reached_end {
            if reached.elapsed() > Duration::from_millis(SETTLE_MS) {
                return Some((
                    FaultKind::NoProgress,
                    format!(
                        "the robot did not report coming to rest within {SETTLE_MS} ms of its last tick {}",
                        self.where_text()
                    ),
                ));
            }
            return None;
        }
        if self.moved.elapsed() <= Duration::from_millis(STALL_MS) {
            return None;
        }
        let why = match self.last {
            Some(t) if t.state == State::Hold as u8 => "the robot reports Hold".to_string(),
            None => "no telemetry from the robot".to_string(),
            Some(_) if waiting_ack => "no acknowledgement of the frames sent".to_string(),
            Some(_) if short_of_credit => "no credit returned (its queue stays full)".to_string(),
            Some(t) => format!("its index stands at {}", t.index),
        };
        Some((FaultKind::NoProgress, format!("no progress for {STALL_MS} ms: {why} {}", self.where_text())))
    }
}
