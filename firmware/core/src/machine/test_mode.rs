//! The motor test (protocol 4): one motor stepped open loop (a voltage) or by its velocity loop
//! (a speed reference) for a bounded time, the other joints held, so that the dissertation's
//! motor experiments can be run on the arm. Only builds that drive DC motors and measure their
//! speed can run one ([`TestLimits`], given by the board's loop).
//!
//! What it keeps of the safety contract: the step is capped so that the joint stays under its
//! speed limit (the voltage by the identified motor's steady speed, the reference by the limit
//! itself, both at [`TEST_SPEED_FRACTION`]); while it runs, the tested coordinate is commanded
//! where it is measured (its speed and acceleration are the motor's own, not the firmware's), and
//! the test ends — the arm then brakes to rest at the acceleration limits from that state — when
//! its time is up, when the joint is a braking distance (and a margin) from the end of its travel,
//! when it goes faster than its speed limit, on any command but a Heartbeat, on the watchdog, or
//! on a fault. The other coordinates stay at rest where they are commanded.

use super::motion::{Motion, DT};
use super::{Config, Machine};
use crate::protocol::{Reason, State, TestDrive, TestEnd, CAP_MOTOR_TEST, TEST_MAX_MS};
use armc_robot::{Actuated, Limits};

/// The share of a joint's speed limit a capped step reaches at most.
pub const TEST_SPEED_FRACTION: f64 = 0.9;
/// The share of a joint's travel kept free at each end (besides the braking distance).
pub const TRAVEL_MARGIN: f64 = 0.02;

/// What a build that can run motor tests allows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestLimits {
    /// The largest step voltage per motor (V): the identified motor's steady speed at it is
    /// [`TEST_SPEED_FRACTION`] of the joint's speed limit (or the supply, if less).
    pub max_volts: [f64; 3],
    /// Motor turns per coordinate turn.
    pub gear: [f64; 3],
}

/// What drives the tested motor, after capping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// Volts.
    Volts(f64),
    /// The velocity PI's reference, rad/s at the motor's shaft.
    Speed(f64),
}

/// A motor test under way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestRun {
    /// 0, 1, 2: the motors of j1, j2, φ.
    pub motor: usize,
    pub drive: Drive,
    /// When it started (ms, the board's clock) and how long it may last.
    pub started_ms: u32,
    pub duration_ms: u32,
    /// Where the joint must stop moving (degrees of its coordinate), in the step's direction.
    stop_deg: f64,
    sign: f64,
}

/// The range coordinate `k` (0 j1, 1 j2, 2 φ) may take with the others where `at` has them: its
/// own limit and, for j2 and φ, what j3 = φ − j2 allows.
pub fn travel(limits: &Limits, at: Actuated, k: usize) -> [f64; 2] {
    let j3 = limits.limit(2);
    match k {
        0 => limits.limit(0),
        1 => {
            let own = limits.limit(1);
            [own[0].max(at.phi - j3[1]), own[1].min(at.phi - j3[0])]
        }
        _ => {
            let own = limits.limit(3);
            [own[0].max(at.j2 + j3[0]), own[1].min(at.j2 + j3[1])]
        }
    }
}

/// Whether coordinate `k` at `position` moving at `speed` (°/s) in direction `sign` must stop
/// now: braking from the next tick at its acceleration limit would bring it within the margin of
/// the end of its travel. The motor is not bound by that limit while the test drives it: `gain`
/// is how much faster it got over the last tick, and the next tick is taken to add twice as much
/// (a DC motor's acceleration only falls as its speed rises, so this is on the safe side).
fn must_stop(cfg: &Config, at: Actuated, k: usize, speed: f64, gain: f64, sign: f64, stop_deg: f64) -> bool {
    let v = speed.abs() + 2.0 * gain.max(0.0);
    let braking = v * DT + v * v / (2.0 * cfg.max_accel_deg_s2[k]);
    let ahead = at[k] + sign * braking;
    // NaN from a broken encoder stops it too.
    let room = (stop_deg - ahead) * sign;
    room.is_nan() || room <= 0.0
}

/// A test of `motor` by `drive` for `duration_ms` from `commanded` (at rest), or why not: the
/// drive capped by `limits` and the speed limit.
pub fn start(
    cfg: &Config,
    limits: &TestLimits,
    commanded: Motion,
    motor: u8,
    drive: TestDrive,
    duration_ms: u16,
    now_ms: u32,
) -> Option<TestRun> {
    let k = usize::from(motor);
    if k > 2 || duration_ms == 0 || duration_ms > TEST_MAX_MS {
        return None;
    }
    let speed_cap = cfg.max_speed_deg_s[k].to_radians() * limits.gear[k] * TEST_SPEED_FRACTION;
    let (drive, sign) = match drive {
        TestDrive::Millivolts(mv) => {
            let v = f64::from(mv) / 1000.0;
            let cap = limits.max_volts[k].abs();
            (Drive::Volts(v.clamp(-cap, cap)), v)
        }
        TestDrive::SpeedMradS(w) => {
            let w = f64::from(w) / 1000.0;
            (Drive::Speed(w.clamp(-speed_cap, speed_cap)), w)
        }
    };
    let sign = if sign > 0.0 {
        1.0
    } else if sign < 0.0 {
        -1.0
    } else {
        return None;
    };
    let [lo, hi] = travel(&cfg.limits, commanded.position, k);
    let margin = TRAVEL_MARGIN * (hi - lo).abs();
    let stop_deg = if sign > 0.0 { hi - margin } else { lo + margin };
    // At least another margin of room to move: a step that would end at once is no test.
    if must_stop(cfg, commanded.position, k, 0.0, 0.0, sign, stop_deg - sign * margin) {
        return None;
    }
    Some(TestRun { motor: k, drive, started_ms: now_ms, duration_ms: u32::from(duration_ms), stop_deg, sign })
}

impl TestRun {
    /// The tested coordinate measured at `position` (°) and `speed` (°/s) at `now_ms`: the
    /// commanded state with it where it is measured, and whether (and why) the test ends.
    pub fn observe(
        &self,
        cfg: &Config,
        commanded: Motion,
        position: f64,
        speed: f64,
        now_ms: u32,
    ) -> (Motion, TestEnd) {
        let k = self.motor;
        // The speed measured at the tick before is the commanded one now.
        let gain = speed.abs() - commanded.speed[k].abs();
        let mut m = commanded;
        // A broken encoder (NaN) leaves the commanded position as it was, and ends the test.
        if position.is_finite() {
            m.position[k] = position;
        }
        m.speed[k] = speed;
        let elapsed = now_ms.wrapping_sub(self.started_ms);
        let end = if speed.is_nan() || speed.abs() > cfg.max_speed_deg_s[k] * (1.0 + super::admission::RATE_TOLERANCE) {
            TestEnd::Speed
        } else if must_stop(cfg, m.position, k, speed, gain, self.sign, self.stop_deg) {
            TestEnd::Travel
        } else if elapsed >= self.duration_ms {
            TestEnd::Time
        } else {
            TestEnd::Running
        };
        (m, end)
    }
}

/// The commanded state a test hands to braking: the measured one, its speed no faster than the
/// limits (a joint pulled by gravity past its speed limit is braked from the limit).
pub fn handed_over(cfg: &Config, m: Motion) -> Motion {
    let mut out = m;
    for k in 0..3 {
        let s = cfg.max_speed_deg_s[k];
        out.speed[k] = if out.speed[k].is_nan() { 0.0 } else { out.speed[k].clamp(-s, s) };
    }
    out
}

/// The machine's side of a motor test: allowed by the board, started from Idle at rest in the
/// current session, fed with what is measured each tick, and ended (then braking to rest).
impl Machine {
    /// Builds that drive DC motors and measure their speed: motor tests are allowed, within
    /// `limits` (the HelloAck says so).
    pub fn enable_motor_test(&mut self, limits: TestLimits) {
        self.motor_test = Some(limits);
    }

    /// What the build can do (HelloAck): [`CAP_MOTOR_TEST`].
    pub fn capabilities(&self) -> u8 {
        if self.motor_test.is_some() {
            CAP_MOTOR_TEST
        } else {
            0
        }
    }

    /// The motor test under way (state Test), if any.
    pub fn test(&self) -> Option<&TestRun> {
        self.test.as_ref()
    }

    /// How the last motor test ended (Running while one runs, or before any).
    pub fn test_end(&self) -> TestEnd {
        self.test_end
    }

    /// Ends the motor test: the arm brakes to rest from where the tested joint is measured.
    pub(super) fn end_test(&mut self, end: TestEnd) {
        if self.test.take().is_some() {
            self.test_end = end;
            self.motion = handed_over(&self.cfg, self.motion);
            self.before = self.motion.position;
            self.cursor.reset(self.motion.position);
            self.state = State::Idle;
            self.come_to_rest();
        }
    }

    pub(super) fn start_test(
        &mut self,
        session: u16,
        motor: u8,
        drive: TestDrive,
        duration_ms: u16,
        now_ms: u32,
    ) -> Result<(), Reason> {
        let Some(limits) = self.motor_test else { return Err(Reason::Unsupported) };
        if !self.started() || session != self.session {
            return Err(Reason::Session);
        }
        match self.state {
            State::Fault => return Err(self.fault),
            State::Idle if self.motion.at_rest() && self.cursor.len == 0 => {}
            State::Idle | State::Running | State::Hold | State::Braking | State::Dwell | State::Test => {
                return Err(Reason::Busy)
            }
        }
        let run =
            start(&self.cfg, &limits, self.motion, motor, drive, duration_ms, now_ms).ok_or(Reason::TestRefused)?;
        self.test = Some(run);
        self.test_end = TestEnd::Running;
        self.state = State::Test;
        Ok(())
    }

    /// Boards that measure, while a motor test runs (each tick): the tested coordinate is
    /// commanded where it is measured (`position` °, `speed` °/s of the actuated coordinates),
    /// and the test ends at its time, at the end of its travel or over its speed limit.
    pub fn observe_test(&mut self, position: Actuated, speed: Actuated, now_ms: u32) {
        let Some(run) = self.test else { return };
        let k = run.motor;
        let (m, end) = run.observe(&self.cfg, self.motion, position[k], speed[k], now_ms);
        self.motion = m;
        if end != TestEnd::Running {
            self.end_test(end);
        }
    }
}
