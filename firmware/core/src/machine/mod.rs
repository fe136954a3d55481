//! The firmware's state machine: it takes commands from frames, admits setpoints only if playing
//! them keeps the motion invariant whatever the host sends, plays them every 10 ms, watches the
//! link, and says what it does. docs/protocol.md, "The firmware's safety contract", is what it
//! promises.
//!
//! States (protocol.rs): Idle (at rest, nothing queued) → Running (playing the queue) ⇄ Dwell
//! (holding in place for a WAIT); Hold decelerates along the queued path and Resume accelerates
//! back onto it; Braking (Stop, a silent host, an underrun, a new session while moving) brakes
//! to rest, then Idle; Fault (a latched refusal or following error) brakes to rest and refuses
//! setpoints until ClearFault. A session (Hello) starts a new stream: nothing of the old one
//! survives it. Test (protocol 4, builds that measure their DC motors): one motor stepped for a
//! bounded time while the others hold (`test_mode.rs`), then Braking.
//!
//! The invariant, at every tick: the commanded positions of j1, j2, j3 and φ = j2 + j3 within
//! the limits (by [`LIMIT_TOLERANCE_DEG`]), or — from a start outside them — no further outside;
//! the commanded speed and acceleration of j1, j2, φ within their limits (by the tolerances of
//! [`admission`]).

pub mod admission;
mod config;
mod motion;
mod play;
mod queue;
pub mod test_mode;

pub use config::{to_mdeg, Config};
pub use motion::Motion;

use crate::protocol::{
    hello_version, Command, Reason, Reply, State, Telemetry, TestEnd, PROTOCOL_VERSION, SETPOINT_PERIOD_MS,
};
use armc_robot::{Actuated, Joints};
use motion::{Cursor, Slot};
use test_mode::{TestLimits, TestRun};

/// The firmware's version, reported in the handshake.
pub const FIRMWARE_VERSION: [u8; 3] = [0, 3, 0];
/// Queue slots: 2.56 s of setpoints at 100 Hz (a dwell takes one slot, however long).
pub const QUEUE: usize = 256;
/// No valid frame for this long while the stream plays or the arm moves: the arm brakes.
pub const WATCHDOG_MS: u32 = 200;

/// Millidegrees round: a commanded position may pass a limit by one of them.
pub const LIMIT_TOLERANCE_DEG: f64 = 0.001;

/// The state machine. Its whole interface: [`Machine::on_payload`] for each frame,
/// [`Machine::tick`] every 10 ms, the commanded state to drive outputs from
/// ([`Machine::commanded`], [`Machine::actuated_at`], [`Machine::magnet`], [`Machine::started`]),
/// [`Machine::telemetry`], and for boards that measure [`Machine::adopt_measured`] and
/// [`Machine::check_following`].
pub struct Machine {
    cfg: Config,
    state: State,
    /// The latched fault (None unless `state` is Fault).
    fault: Reason,
    /// Why this session's stream ended off the plan (Watchdog, Underrun), None if it did not.
    ended: Reason,
    /// The previous session's `ended`, reported by this session's HelloAck.
    previous: Reason,
    /// The current session (0: none yet; no output is driven before the first).
    session: u16,
    queue: [Slot; QUEUE],
    cursor: Cursor,
    /// The tick index the next setpoint or dwell must have.
    next_index: u64,
    /// The state the next queued setpoint follows while the queue is not empty.
    tail: Motion,
    /// The commanded state, and the position one tick before (for interpolation).
    motion: Motion,
    before: Actuated,
    tick_ms: u32,
    last_frame_ms: u32,
    /// Hold requested, and the path's time scale (ticks of path per tick).
    hold: bool,
    scale: f64,
    /// Builds that can run a motor test: what they allow; the test under way, and how the last
    /// one ended.
    motor_test: Option<TestLimits>,
    test: Option<TestRun>,
    test_end: TestEnd,
}

impl Machine {
    /// A machine at rest at `cfg.start_deg`, Idle, no session yet.
    pub fn new(cfg: Config) -> Machine {
        let start = cfg.start_deg.actuated();
        Machine {
            cfg,
            state: State::Idle,
            fault: Reason::None,
            ended: Reason::None,
            previous: Reason::None,
            session: 0,
            queue: [Slot::Dwell { ticks: 1 }; QUEUE],
            cursor: Cursor::new(start, false),
            next_index: 0,
            tail: Motion { position: start, speed: Actuated::default() },
            motion: Motion { position: start, speed: Actuated::default() },
            before: start,
            tick_ms: 0,
            last_frame_ms: 0,
            hold: false,
            scale: 1.0,
            motor_test: None,
            test: None,
            test_end: TestEnd::Running,
        }
    }

    /// What it enforces.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// What it is doing (protocol.rs, [`State`]).
    pub fn state(&self) -> State {
        self.state
    }

    /// The latched fault (Reason::None when none is).
    pub fn fault(&self) -> Reason {
        self.fault
    }

    /// Why this session's stream ended off the plan (Watchdog, Underrun), or None.
    pub fn ended(&self) -> Reason {
        self.ended
    }

    /// The current session, 0 before the first Hello.
    pub fn session(&self) -> u16 {
        self.session
    }

    /// Whether a session has started: before it, a board drives no output.
    pub fn started(&self) -> bool {
        self.session != 0
    }

    /// Ticks of this session's stream played (setpoints and dwell ticks).
    pub fn index(&self) -> u64 {
        self.cursor.played
    }

    /// The commanded state of the actuated coordinates (j1, j2, φ), degrees and degrees/second.
    pub fn commanded(&self) -> Motion {
        self.motion
    }

    /// The commanded joints j1, j2, j3 in degrees.
    pub fn joints_deg(&self) -> Joints {
        self.motion.position.joints()
    }

    /// The magnet as the program last set it (kept through everything else).
    pub fn magnet(&self) -> bool {
        self.cursor.magnet
    }

    /// Queue slots free: the host's credit.
    fn free(&self) -> u16 {
        (QUEUE - self.cursor.len) as u16
    }

    /// The commanded actuated coordinates (j1, j2, φ) at `now_ms`, interpolated between the last
    /// two ticks — for outputs that update faster than setpoints arrive (a DC motor's controller)
    /// — and their speed, in degrees and degrees per second.
    pub fn actuated_at(&self, now_ms: u32) -> (Actuated, Actuated) {
        let dt = SETPOINT_PERIOD_MS as f64;
        let f = (now_ms.wrapping_sub(self.tick_ms) as i32 as f64 / dt).clamp(0.0, 1.0);
        let (b, p) = (self.before, self.motion.position);
        (Actuated::from([0, 1, 2].map(|k| b[k] + (p[k] - b[k]) * f)), self.motion.speed)
    }

    /// Boards that measure: before the first session, the arm is commanded where it is measured
    /// (it may have slumped while unpowered). Returns false, changing nothing, once a session has
    /// started.
    pub fn adopt_measured(&mut self, measured: Joints) -> bool {
        if self.started() {
            return false;
        }
        let p = measured.actuated();
        self.motion = Motion { position: p, speed: Actuated::default() };
        self.before = p;
        self.cursor.reset(p);
        true
    }

    /// Boards that measure: latches `Following` if a measured actuated coordinate is further than
    /// the tolerance from the commanded one (in a session, unless a fault is latched already).
    pub fn check_following(&mut self, measured: Actuated) {
        if !self.started() || self.state == State::Fault {
            return;
        }
        let tolerance = self.cfg.following_error_deg;
        // NaN from a broken encoder is a following error too.
        let error = |k: usize| (measured[k] - self.motion.position[k]).abs();
        if (0..3).any(|k| error(k).is_nan() || error(k) > tolerance) {
            self.latch(Reason::Following);
        }
    }

    /// The state the next queued setpoint follows.
    fn tail(&self) -> Motion {
        if self.cursor.len > 0 {
            self.tail
        } else {
            self.motion
        }
    }

    fn drop_queue(&mut self) {
        self.cursor.reset(self.motion.position);
        self.hold = false;
        self.scale = 1.0;
    }

    fn latch(&mut self, reason: Reason) {
        if self.test.is_some() {
            self.end_test(TestEnd::Fault);
        }
        self.state = State::Fault;
        self.fault = reason;
        self.drop_queue();
    }

    /// Braking if the arm moves, else Idle (a latched fault stays).
    fn come_to_rest(&mut self) {
        if self.state != State::Fault {
            self.state = if self.motion.at_rest() { State::Idle } else { State::Braking };
        }
    }

    fn start_session(&mut self, session: u16) {
        self.previous = if self.started() { self.ended } else { Reason::None };
        self.ended = Reason::None;
        self.session = session;
        self.next_index = 0;
        self.cursor.played = 0;
        self.drop_queue();
        self.come_to_rest();
    }

    fn hello_ack(&self) -> Reply {
        Reply::HelloAck {
            protocol: PROTOCOL_VERSION,
            firmware: FIRMWARE_VERSION,
            name: self.cfg.name,
            name_len: self.cfg.name_len,
            limits_digest: self.cfg.limits_digest(),
            session: self.session,
            state: self.state as u8,
            fault: self.fault as u8,
            previous: self.previous as u8,
            commanded_mdeg: self.joints_deg().to_array().map(to_mdeg),
            capabilities: self.capabilities(),
            magnet: u8::from(self.magnet()),
        }
    }

    /// Handles one frame's payload at time `now_ms`; returns the reply to send.
    pub fn on_payload(&mut self, payload: &[u8], now_ms: u32) -> Option<Reply> {
        let Some((seq, cmd)) = Command::decode(payload) else {
            let seq = payload.get(1).copied().unwrap_or(0);
            // A Hello of another version has another layout: name ours.
            if hello_version(payload).is_some_and(|v| v != PROTOCOL_VERSION) {
                return Some(Reply::Nak { seq, reason: Reason::Version, detail: PROTOCOL_VERSION });
            }
            // Undecodable but with a good CRC: a host speaking another protocol.
            return Some(Reply::Nak { seq, reason: Reason::Unknown, detail: 0 });
        };
        self.last_frame_ms = now_ms;
        let nak = |reason| Some(Reply::Nak { seq, reason, detail: 0 });
        if self.test.is_some() && cmd != Command::Heartbeat {
            self.end_test(TestEnd::Command);
        }
        match cmd {
            Command::Hello { protocol, session } => {
                if protocol != PROTOCOL_VERSION {
                    return Some(Reply::Nak { seq, reason: Reason::Version, detail: PROTOCOL_VERSION });
                }
                if session == 0 {
                    return nak(Reason::Session);
                }
                if session != self.session {
                    self.start_session(session);
                }
                return Some(self.hello_ack());
            }
            Command::Heartbeat => {}
            Command::Stop => {
                self.drop_queue();
                self.come_to_rest();
            }
            Command::Hold => {
                if matches!(self.state, State::Idle | State::Running | State::Dwell) {
                    self.hold = true;
                    self.state = State::Hold;
                }
            }
            Command::Resume => {
                if self.state == State::Hold {
                    self.hold = false;
                    self.state = self.playing_state();
                }
            }
            Command::ClearFault => {
                if self.state == State::Fault {
                    self.fault = Reason::None;
                    self.state = State::Idle;
                    self.come_to_rest();
                    // The host starts its stream again from index 0.
                    self.next_index = 0;
                    self.cursor.played = 0;
                }
            }
            Command::Setpoints { session, first, count, points } => {
                if let Err(reason) = self.take_setpoints(session, first, count, &points) {
                    return nak(reason);
                }
            }
            Command::Dwell { session, first, ticks } => {
                if let Err(reason) = self.take_dwell(session, first, ticks) {
                    return nak(reason);
                }
            }
            Command::Test { session, motor, drive, duration_ms } => {
                if let Err(reason) = self.start_test(session, motor, drive, duration_ms, now_ms) {
                    return nak(reason);
                }
            }
        }
        Some(Reply::Ack { seq, free: self.free() })
    }

    /// The telemetry to send, with what the board measures (the commanded joints again on boards
    /// that measure nothing) and its motor voltages.
    pub fn telemetry(&self, measured_deg: Joints, millivolts: [i16; 3]) -> Telemetry {
        Telemetry {
            state: self.state as u8,
            fault: self.fault as u8,
            ended: self.ended as u8,
            session: self.session,
            queued: self.cursor.len as u16,
            index: u32::try_from(self.cursor.played).unwrap_or(u32::MAX),
            commanded_mdeg: self.joints_deg().to_array().map(to_mdeg),
            measured_mdeg: measured_deg.to_array().map(to_mdeg),
            millivolts,
            magnet: self.magnet(),
        }
    }
}
