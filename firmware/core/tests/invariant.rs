//! The firmware's motion invariant, whatever the host sends: a property test over random host
//! message sequences interleaved with ticks — sessions (new and repeated ids, other versions),
//! setpoints that continue the motion and hostile ones (jumps, out of the limits, too fast,
//! accelerating into a limit, i32 extremes, another session, a wrong index), dwells (up to
//! u32::MAX ticks), Stop, Hold, Resume, ClearFault, heartbeats, silences past the watchdog,
//! queues left to run dry, garbage payloads. After EVERY tick the commanded state must be within
//! the limits, and its speed and acceleration (first and second differences of the commanded
//! positions over the 10 ms tick) within the description's limits with the stated tolerance:
//! 5% of the limit plus the rounding of millidegrees (0.002° over one tick for a speed, over two
//! for an acceleration).
//!
//! It uses only what every version of the state machine had (`Machine::new`, `on_payload`,
//! `tick`, `joints_deg`, `state`, `telemetry`), so it can be run against an older one. A second
//! property runs a build that measures its motors and runs motor tests (protocol 4), with a
//! crude motor three times quicker than the acceleration limit: the tested joint's speed is the
//! motor's own while the test runs (the contract's one exception), and everything else holds —
//! before this test, a test ending at 144°/s 17° short of j2's limit was stopped by the
//! last-resort clamp.

use armc_fw_core::machine::test_mode::TestLimits;
use armc_fw_core::machine::{to_mdeg, Config, Machine, LIMIT_TOLERANCE_DEG};
use armc_fw_core::protocol::{
    Command, Reply, Setpoint, State, TestDrive, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION, TEST_MAX_MS,
};
use armc_robot::{Actuated, Joints};
use proptest::prelude::*;

const DT: f64 = 0.01;
/// The invariant's tolerances (see the module's doc).
const RATE_TOLERANCE: f64 = 0.05;
const QUANTUM_DEG: f64 = 0.002;

#[derive(Clone, Debug)]
enum Op {
    /// A Hello with session 1, 2 or 3 (so that ids repeat).
    Hello(u16),
    /// A Hello in another protocol version.
    OtherVersion(u8),
    /// `frames` frames of `n` setpoints continuing the motion, accelerating by `accel` (a
    /// fraction of each limit) but braking in time for a box inside the limits (`edge`: the
    /// limits themselves, braking at the last tick that allows it).
    Ramp {
        frames: u8,
        n: u8,
        accel: [f64; 3],
        edge: bool,
        magnet: bool,
    },
    /// A ramp that ignores braking: it accelerates into the limits (`factor` > 1: past the speed
    /// limits too).
    Reckless {
        n: u8,
        accel: [f64; 3],
        factor: f64,
    },
    /// A setpoint away from where the motion is.
    Jump([f64; 3]),
    /// Setpoints at the ends of i32.
    Extreme(u8),
    /// A valid-looking frame of another session, or at a wrong index.
    WrongSession,
    WrongIndex(i32),
    Dwell {
        ticks: u32,
        wrong_session: bool,
    },
    Stop,
    Hold,
    Resume,
    ClearFault,
    Heartbeat,
    /// Ticks with no frame (past 20 the watchdog may trip).
    Ticks(u16),
    /// Ticks with a heartbeat every 50 ms: the host alive, the queue left to run dry.
    Play(u16),
    /// A long silence.
    Silence(u16),
    /// Bytes that decode to nothing, or a command with bytes flipped.
    Garbage(Vec<u8>),
    Mangled {
        flip: usize,
        xor: u8,
    },
    /// A motor test (builds that measure): motor, a step as a fraction of the full voltage or of
    /// a speed, its length (any, even past what the firmware allows).
    Test {
        motor: u8,
        fraction: f64,
        speed: bool,
        ms: u16,
    },
}

/// A motor test, for the builds that can run one.
fn test_op() -> impl Strategy<Value = Op> {
    (0u8..4, fraction(), any::<bool>(), prop_oneof![Just(TEST_MAX_MS), 1u16..=TEST_MAX_MS, any::<u16>()])
        .prop_map(|(motor, fraction, speed, ms)| Op::Test { motor, fraction, speed, ms })
}

/// The bench's motor limits for a build that can run the test.
const TEST_LIMITS: TestLimits = TestLimits { max_volts: [3.9, 4.0, 4.0], gear: [2.0, 1.0, 1.0] };

fn fraction() -> impl Strategy<Value = f64> {
    prop_oneof![Just(-1.0), Just(1.0), Just(0.0), -1.0..1.0f64]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (1u16..=3).prop_map(Op::Hello),
        1 => prop_oneof![Just(2u8), Just(4u8), any::<u8>()].prop_map(Op::OtherVersion),
        20 => (1u8..=8, 1u8..=16, [fraction(), fraction(), fraction()], any::<bool>(), any::<bool>())
            .prop_map(|(frames, n, accel, edge, magnet)| Op::Ramp { frames, n, accel, edge, magnet }),
        3 => (1u8..=16, [fraction(), fraction(), fraction()], prop_oneof![Just(1.0), 1.0..4.0f64])
            .prop_map(|(n, accel, factor)| Op::Reckless { n, accel, factor }),
        2 => [-40.0..40.0f64, -40.0..40.0f64, -40.0..40.0f64].prop_map(Op::Jump),
        1 => any::<u8>().prop_map(Op::Extreme),
        1 => Just(Op::WrongSession),
        1 => prop_oneof![Just(1), Just(-1), any::<i32>()].prop_map(Op::WrongIndex),
        2 => (prop_oneof![Just(0u32), Just(1), 1u32..400, Just(u32::MAX), any::<u32>()], any::<bool>())
            .prop_map(|(ticks, wrong_session)| Op::Dwell { ticks, wrong_session }),
        2 => Just(Op::Stop),
        3 => Just(Op::Hold),
        3 => Just(Op::Resume),
        6 => Just(Op::ClearFault),
        1 => Just(Op::Heartbeat),
        6 => (0u16..40).prop_map(Op::Ticks),
        5 => (0u16..300).prop_map(Op::Play),
        1 => (20u16..500).prop_map(Op::Silence),
        1 => proptest::collection::vec(any::<u8>(), 0..40).prop_map(Op::Garbage),
        1 => (0usize..60, 1u8..=255).prop_map(|(flip, xor)| Op::Mangled { flip, xor }),
    ]
}

/// The host's side of the test, and the invariant's watch over the commanded state.
struct Harness {
    m: Machine,
    cfg: Config,
    now: u32,
    seq: u8,
    /// The session the harness last started, the next index it believes the firmware expects,
    /// and the state its last accepted setpoint left (position, speed of j1, j2, φ).
    session: u16,
    next: u32,
    tail: Option<(Actuated, Actuated)>,
    /// The commanded positions at the last two ticks.
    history: [Actuated; 2],
    ticks: u64,
    /// A build that measures and runs motor tests: the tested motor's speed (°/s), and for how
    /// many more ticks its speed and acceleration are the motor's own (the contract's exception).
    motor_speed: f64,
    motor_target: f64,
    exempt: Option<(usize, u8)>,
}

impl Harness {
    fn new(start: Joints) -> Harness {
        let cfg = Config { start_deg: start, ..Config::eezybot_mk2() };
        let a = start.actuated();
        Harness {
            m: Machine::new(cfg),
            cfg,
            now: 0,
            seq: 0,
            session: 0,
            next: 0,
            tail: None,
            history: [a, a],
            ticks: 0,
            motor_speed: 0.0,
            motor_target: 0.0,
            exempt: None,
        }
    }

    /// The same, on a build that measures its motors and runs motor tests.
    fn measuring(start: Joints) -> Harness {
        let mut h = Harness::new(start);
        h.m.enable_motor_test(TEST_LIMITS);
        h
    }

    fn send(&mut self, c: Command) -> Option<Reply> {
        let mut buf = [0u8; 256];
        self.seq = self.seq.wrapping_add(1);
        let n = c.encode(self.seq, &mut buf).unwrap();
        self.m.on_payload(&buf[..n], self.now)
    }

    fn commanded(&self) -> Actuated {
        self.m.joints_deg().actuated()
    }

    fn queued(&self) -> u16 {
        self.m.telemetry(Joints::default(), [0; 3]).queued
    }

    fn tick(&mut self) -> Result<(), TestCaseError> {
        self.now = self.now.wrapping_add(10);
        self.m.tick(self.now);
        self.ticks += 1;
        // During a motor test the tested joint is where the motor took it: a crude motor that
        // accelerates three times harder than the firmware's limit toward the step's speed.
        if let Some(run) = self.m.test().copied() {
            let k = run.motor;
            let target = self.motor_target;
            let a = 3.0 * self.cfg.max_accel_deg_s2[k] * DT;
            self.motor_speed += (target - self.motor_speed).clamp(-a, a);
            let mut p = self.m.commanded().position;
            let mut v = Actuated::default();
            p[k] += self.motor_speed * DT;
            v[k] = self.motor_speed;
            self.m.observe_test(p, v, self.now);
            self.exempt = Some((k, 3));
        } else {
            self.motor_speed = 0.0;
        }
        let q = self.m.joints_deg();
        let a = q.actuated();
        let [p1, p0] = self.history;
        prop_assert!(
            self.cfg.limits.check(q, LIMIT_TOLERANCE_DEG + 1e-9).is_ok(),
            "tick {}: commanded {:?} outside the limits (state {:?})",
            self.ticks,
            q,
            self.m.state()
        );
        let exempt = self.exempt.map(|(k, _)| k);
        self.exempt = match self.exempt {
            Some((k, n)) if n > 1 => Some((k, n - 1)),
            _ => None,
        };
        for k in 0..3 {
            if exempt == Some(k) {
                continue; // the contract's exception: its speed is the motor's own
            }
            let v = (a[k] - p1[k]) / DT;
            let v_before = (p1[k] - p0[k]) / DT;
            let accel = (v - v_before) / DT;
            let vmax = self.cfg.max_speed_deg_s[k] * (1.0 + RATE_TOLERANCE) + QUANTUM_DEG / DT + 1e-6;
            let amax = self.cfg.max_accel_deg_s2[k] * (1.0 + RATE_TOLERANCE) + QUANTUM_DEG / (DT * DT) + 1e-6;
            prop_assert!(
                v.abs() <= vmax,
                "tick {}: coordinate {k} at {v} °/s, over {vmax} (state {:?})",
                self.ticks,
                self.m.state()
            );
            prop_assert!(
                accel.abs() <= amax,
                "tick {}: coordinate {k} accelerating at {accel} °/s², over {amax} (state {:?}, {:?} → {:?} → {:?})",
                self.ticks,
                self.m.state(),
                p0,
                p1,
                a
            );
        }
        self.history = [a, p1];
        Ok(())
    }

    /// The state a continuing setpoint follows: the harness's last accepted one, or the
    /// commanded state when the queue is empty.
    fn follows(&self) -> Option<(Actuated, Actuated)> {
        if self.queued() == 0 && !matches!(self.m.state(), State::Hold) {
            let [p1, p0] = self.history;
            let v = Actuated::from([0, 1, 2].map(|k| (p1[k] - p0[k]) / DT));
            return Some((self.commanded(), v));
        }
        self.tail
    }

    fn setpoints(&mut self, session: u16, first: u32, pts: &[(Actuated, bool)]) -> Option<Reply> {
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        for (p, (a, magnet)) in points.iter_mut().zip(pts) {
            *p = Setpoint { joints_mdeg: a.joints().to_array().map(to_mdeg), magnet: *magnet };
        }
        self.send(Command::Setpoints { session, first, count: pts.len() as u8, points })
    }

    /// Sends `pts` as the continuation at the harness's index; the tail follows what is taken.
    fn continue_with(&mut self, pts: &[(Actuated, bool)], speed: Actuated) {
        let reply = self.setpoints(self.session, self.next, pts);
        match reply {
            Some(Reply::Ack { .. }) => {
                self.next = self.next.wrapping_add(pts.len() as u32);
                let last = pts[pts.len() - 1].0;
                // What the firmware holds: the rounded position.
                let q = last.joints().to_array().map(|v| to_mdeg(v) as f64 / 1000.0);
                self.tail = Some((Joints::from(q).actuated(), speed));
            }
            _ => self.tail = None,
        }
    }

    /// `n` setpoints from (p, v), each coordinate accelerating by `accel` × its limit, within
    /// `speed_factor` × its speed limit, and (unless `reckless`) braking in time for `bounds`.
    #[allow(clippy::too_many_arguments)]
    fn ramp(
        &self,
        from: (Actuated, Actuated),
        n: u8,
        accel: [f64; 3],
        speed_factor: f64,
        bounds: [[f64; 2]; 3],
        reckless: bool,
        magnet: bool,
    ) -> (Vec<(Actuated, bool)>, Actuated) {
        let (mut p, mut v) = from;
        let mut out = Vec::new();
        for _ in 0..n {
            for k in 0..3 {
                let amax = self.cfg.max_accel_deg_s2[k];
                let vmax = self.cfg.max_speed_deg_s[k] * speed_factor;
                let mut nv = (v[k] + accel[k] * amax * DT).clamp(-vmax, vmax);
                if !reckless {
                    // Stopping distance after this step, braking at the limit tick by tick.
                    let stop = |v: f64| {
                        let mut d = 0.0;
                        let mut s = v.abs();
                        while s > 0.0 {
                            s = (s - amax * DT).max(0.0);
                            d += s * DT;
                        }
                        d * v.signum()
                    };
                    let land = p[k] + nv * DT + stop(nv);
                    if land < bounds[k][0] || land > bounds[k][1] {
                        let dv = amax * DT;
                        nv = if v[k].abs() <= dv { 0.0 } else { v[k] - dv * v[k].signum() };
                    }
                }
                p[k] += nv * DT;
                v[k] = nv;
            }
            out.push((p, magnet));
        }
        (out, v)
    }

    fn run(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let l = self.cfg.limits;
        match op {
            Op::Hello(s) => {
                if let Some(Reply::HelloAck { .. }) =
                    self.send(Command::Hello { protocol: PROTOCOL_VERSION, session: *s })
                {
                    if *s != self.session {
                        self.session = *s;
                        self.next = 0;
                        self.tail = None;
                    }
                }
            }
            Op::OtherVersion(v) => {
                if *v != PROTOCOL_VERSION {
                    let _ = self.m.on_payload(&[0x01, 0, *v, 1, 0], self.now);
                    let _ = self.m.on_payload(&[0x01, 0, *v], self.now);
                }
            }
            Op::Ramp { frames, n, accel, edge, magnet } => {
                // A box where j3 = φ − j2 cannot leave its limits, or the limits themselves.
                let bounds =
                    if *edge { [l.j1_deg, l.j2_deg, l.phi_deg] } else { [[-40.0, 40.0], [70.0, 110.0], [-30.0, 10.0]] };
                for _ in 0..*frames {
                    let Some(from) = self.follows() else { break };
                    let (pts, v) = self.ramp(from, *n, *accel, 0.95, bounds, false, *magnet);
                    self.continue_with(&pts, v);
                }
            }
            Op::Reckless { n, accel, factor } => {
                if let Some(from) = self.follows() {
                    let bounds = [l.j1_deg, l.j2_deg, l.phi_deg];
                    let (pts, v) = self.ramp(from, *n, *accel, *factor, bounds, true, false);
                    self.continue_with(&pts, v);
                }
            }
            Op::Jump(d) => {
                let c = self.commanded();
                let p = Actuated::from([0, 1, 2].map(|k| c[k] + d[k]));
                self.continue_with(&[(p, true)], Actuated::default());
            }
            Op::Extreme(which) => {
                let v = |b: u8| match b % 3 {
                    0 => i32::MIN,
                    1 => i32::MAX,
                    _ => 0,
                };
                let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
                points[0].joints_mdeg = [v(*which), v(which / 3), v(which / 9)];
                let _ = self.send(Command::Setpoints { session: self.session, first: self.next, count: 1, points });
                self.tail = None;
            }
            Op::WrongSession => {
                let c = self.commanded();
                let _ = self.setpoints(self.session.wrapping_add(7), self.next, &[(c, false)]);
            }
            Op::WrongIndex(d) => {
                let c = self.commanded();
                let _ = self.setpoints(self.session, self.next.wrapping_add(*d as u32), &[(c, false)]);
            }
            Op::Dwell { ticks, wrong_session } => {
                let session = if *wrong_session { self.session.wrapping_add(1) } else { self.session };
                if let Some(Reply::Ack { .. }) = self.send(Command::Dwell { session, first: self.next, ticks: *ticks })
                {
                    if !*wrong_session {
                        self.next = self.next.wrapping_add(*ticks);
                        self.tail = self.tail.map(|(p, _)| (p, Actuated::default()));
                    }
                }
            }
            Op::Stop => {
                let _ = self.send(Command::Stop);
                self.tail = None;
            }
            Op::Hold => {
                let _ = self.send(Command::Hold);
            }
            Op::Resume => {
                let _ = self.send(Command::Resume);
            }
            Op::ClearFault => {
                if self.m.state() == State::Fault {
                    self.next = 0;
                }
                let _ = self.send(Command::ClearFault);
                self.tail = None;
            }
            Op::Heartbeat => {
                let _ = self.send(Command::Heartbeat);
            }
            Op::Ticks(n) | Op::Silence(n) => {
                for _ in 0..*n {
                    self.tick()?;
                }
            }
            Op::Play(n) => {
                for i in 0..*n {
                    if i % 5 == 0 {
                        let _ = self.send(Command::Heartbeat);
                    }
                    self.tick()?;
                }
            }
            Op::Garbage(bytes) => {
                let _ = self.m.on_payload(bytes, self.now);
            }
            Op::Test { motor, fraction, speed, ms } => {
                let drive = if *speed {
                    TestDrive::SpeedMradS((fraction * i16::MAX as f64) as i16)
                } else {
                    TestDrive::Millivolts((fraction * 5000.0) as i16)
                };
                let k = (*motor as usize).min(2);
                // The motor heads for a speed past the joint's limit: the firmware must cut it.
                self.motor_target = fraction * 1.5 * self.cfg.max_speed_deg_s[k];
                let _ = self.send(Command::Test { session: self.session, motor: *motor, drive, duration_ms: *ms });
            }
            Op::Mangled { flip, xor } => {
                let mut buf = [0u8; 256];
                let c = self.commanded();
                let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
                points[0].joints_mdeg = c.joints().to_array().map(to_mdeg);
                let n = Command::Setpoints { session: self.session, first: self.next, count: 1, points }
                    .encode(0, &mut buf)
                    .unwrap();
                buf[flip % n] ^= xor;
                let _ = self.m.on_payload(&buf[..n], self.now);
                self.tail = None;
            }
        }
        Ok(())
    }
}

/// Where the arm starts: HOME, or anywhere inside a box within the limits.
fn start() -> impl Strategy<Value = Joints> {
    prop_oneof![
        Just(Joints::new(0.0, 90.0, -90.0)),
        (-40.0..40.0f64, 70.0..110.0f64, -30.0..10.0f64).prop_map(|(j1, j2, phi)| Actuated::new(j1, j2, phi).joints()),
    ]
}

/// Plays `ops` with a tick after each, the invariant checked at every tick.
fn play(mut h: Harness, ops: &[Op]) -> Result<(), TestCaseError> {
    // Most sequences begin with a session, as every host does.
    h.run(&Op::Hello(1))?;
    for op in ops {
        h.run(op)?;
        h.tick()?;
    }
    // And whatever it was, the arm comes to rest within the limits.
    for _ in 0..400 {
        h.tick()?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_shrink_iters: 4000, ..ProptestConfig::default() })]

    #[test]
    fn the_commanded_state_keeps_the_limits_whatever_the_host_sends(
        start in start(),
        ops in proptest::collection::vec(op(), 1..120),
    ) {
        play(Harness::new(start), &ops)?;
    }

    #[test]
    fn a_build_that_runs_motor_tests_keeps_every_position_limit_whatever_the_host_sends(
        start in start(),
        ops in proptest::collection::vec(prop_oneof![6 => op(), 1 => test_op()], 1..120),
    ) {
        play(Harness::measuring(start), &ops)?;
    }
}
