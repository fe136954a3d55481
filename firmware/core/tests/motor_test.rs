//! The motor test (protocol 4) through the state machine's interface, with a crude motor on the
//! bench: refused by a build that cannot run it, capped under the speed limit, stopped before the
//! end of the travel with room to brake inside the limits, ended by its time, by any command but a
//! Heartbeat, and by the watchdog. (A reply other than the one expected is a failure, whichever it
//! is: hence the wildcard arms.)
#![allow(clippy::wildcard_enum_match_arm)]

use armc_fw_core::machine::test_mode::{travel, Drive, TestLimits, TEST_SPEED_FRACTION};
use armc_fw_core::machine::{Config, Machine, LIMIT_TOLERANCE_DEG, WATCHDOG_MS};
use armc_fw_core::protocol::{
    Command, Reason, Reply, State, TestDrive, TestEnd, CAP_MOTOR_TEST, PROTOCOL_VERSION, SETPOINT_PERIOD_MS,
    TEST_MAX_MS,
};
use armc_robot::Actuated;

const LIMITS: TestLimits = TestLimits { max_volts: [3.9, 4.0, 4.0], gear: [2.0, 1.0, 1.0] };

struct Bench {
    m: Machine,
    now: u32,
    seq: u8,
}

impl Bench {
    fn new(can: bool) -> Bench {
        let mut m = Machine::new(Config::eezybot_mk2());
        if can {
            m.enable_motor_test(LIMITS);
        }
        let mut b = Bench { m, now: 0, seq: 0 };
        match b.cmd(Command::Hello { protocol: PROTOCOL_VERSION, session: 5 }) {
            Reply::HelloAck { capabilities, .. } => assert_eq!(capabilities, if can { CAP_MOTOR_TEST } else { 0 }),
            r => panic!("{r:?}"),
        }
        b
    }

    fn cmd(&mut self, c: Command) -> Reply {
        let mut buf = [0u8; 256];
        self.seq = self.seq.wrapping_add(1);
        let n = c.encode(self.seq, &mut buf).unwrap();
        self.m.on_payload(&buf[..n], self.now).unwrap()
    }

    fn test(&mut self, motor: u8, drive: TestDrive, duration_ms: u16) -> Reply {
        self.cmd(Command::Test { session: 5, motor, drive, duration_ms })
    }

    /// One tick with the tested motor measured at `position` (°) moving at `speed` (°/s), the
    /// others where commanded, a Heartbeat first if `fed`.
    fn tick(&mut self, position: f64, speed: f64, fed: bool) {
        if fed {
            assert!(matches!(self.cmd(Command::Heartbeat), Reply::Ack { .. }));
        }
        self.now += SETPOINT_PERIOD_MS;
        self.m.tick(self.now);
        if let Some(run) = self.m.test().copied() {
            let mut p = self.m.commanded().position;
            let mut v = Actuated::default();
            p[run.motor] = position;
            v[run.motor] = speed;
            self.m.observe_test(p, v, self.now);
        }
    }
}

#[test]
fn a_hobby_servo_build_refuses_the_test() {
    let mut b = Bench::new(false);
    match b.test(0, TestDrive::Millivolts(3000), 1000) {
        Reply::Nak { reason, .. } => assert_eq!(reason, Reason::Unsupported),
        r => panic!("{r:?}"),
    }
    assert_eq!(b.m.state(), State::Idle);
}

#[test]
fn nonsense_and_a_busy_machine_are_refused() {
    let mut b = Bench::new(true);
    for (motor, drive, ms) in [
        (3, TestDrive::Millivolts(3000), 1000),
        (0, TestDrive::Millivolts(3000), 0),
        (0, TestDrive::Millivolts(3000), TEST_MAX_MS + 1),
        (0, TestDrive::Millivolts(0), 1000),
        (1, TestDrive::SpeedMradS(0), 1000),
    ] {
        match b.test(motor, drive, ms) {
            Reply::Nak { reason, .. } => assert_eq!(reason, Reason::TestRefused, "{motor} {drive:?} {ms}"),
            r => panic!("{r:?}"),
        }
    }
    // Another session's test.
    match b.cmd(Command::Test { session: 6, motor: 0, drive: TestDrive::Millivolts(1000), duration_ms: 100 }) {
        Reply::Nak { reason, .. } => assert_eq!(reason, Reason::Session),
        r => panic!("{r:?}"),
    }
    assert!(matches!(b.test(0, TestDrive::Millivolts(1000), 1000), Reply::Ack { .. }));
    // A second test while one runs ends the first (any command does) and is refused: the arm
    // is moving.
    b.tick(0.5, 50.0, true);
    match b.test(0, TestDrive::Millivolts(1000), 1000) {
        Reply::Nak { reason, .. } => assert_eq!(reason, Reason::Busy),
        r => panic!("{r:?}"),
    }
    assert_eq!(b.m.test_end(), TestEnd::Command);
    assert_eq!(b.m.state(), State::Braking);
}

#[test]
fn the_step_is_capped_under_the_speed_limit() {
    let mut b = Bench::new(true);
    assert!(matches!(b.test(0, TestDrive::Millivolts(5000), 1000), Reply::Ack { .. }));
    assert_eq!(b.m.test().unwrap().drive, Drive::Volts(3.9));
    let _ = b.cmd(Command::Stop);
    let mut b = Bench::new(true);
    assert!(matches!(b.test(2, TestDrive::SpeedMradS(-20_000), 1000), Reply::Ack { .. }));
    let cap = 150f64.to_radians() * TEST_SPEED_FRACTION;
    match b.m.test().unwrap().drive {
        Drive::Speed(w) => assert!((w + cap).abs() < 1e-12, "{w} vs {cap}"),
        d => panic!("{d:?}"),
    }
}

#[test]
fn it_ends_at_its_time_and_the_arm_brakes_to_rest() {
    let mut b = Bench::new(true);
    assert!(matches!(b.test(0, TestDrive::Millivolts(1000), 200), Reply::Ack { .. }));
    assert_eq!(b.m.state(), State::Test);
    let mut p = 0.0;
    for _ in 0..20 {
        p += 20.0 * 0.01;
        b.tick(p, 20.0, true);
    }
    assert_eq!(b.m.test_end(), TestEnd::Time);
    assert_ne!(b.m.state(), State::Test);
    for _ in 0..100 {
        b.tick(0.0, 0.0, true);
    }
    assert_eq!(b.m.state(), State::Idle);
    assert!(b.m.commanded().at_rest());
}

#[test]
fn it_stops_before_the_end_of_the_travel_and_brakes_inside_the_limits() {
    // A motor that accelerates j1 at 1000 °/s² up to 80 °/s: the test must end early enough
    // that braking at the firmware's 360 °/s² stays inside j1's limit.
    let cfg = Config::eezybot_mk2();
    let [_, hi] = travel(&cfg.limits, cfg.start_deg.actuated(), 0);
    let mut b = Bench::new(true);
    assert!(matches!(b.test(0, TestDrive::Millivolts(3000), TEST_MAX_MS), Reply::Ack { .. }));
    let (mut p, mut v) = (0.0f64, 0.0f64);
    let mut ticks = 0;
    while b.m.state() == State::Test {
        v = (v + 10.0).min(80.0);
        p += v * 0.01;
        b.tick(p, v, true);
        ticks += 1;
        assert!(ticks < 1000, "it never ended");
    }
    assert_eq!(b.m.test_end(), TestEnd::Travel);
    assert!(p < hi, "{p}");
    // The arm now follows the commanded braking: never past the limit, to rest.
    for _ in 0..100 {
        b.tick(0.0, 0.0, true);
        let q = b.m.commanded().position.j1;
        assert!(q <= hi + LIMIT_TOLERANCE_DEG, "{q} past {hi}");
    }
    assert_eq!(b.m.state(), State::Idle);
}

#[test]
fn a_step_toward_a_limit_the_joint_stands_at_is_refused() {
    // Take j1 to the end of its travel by a test that runs until the travel ends.
    let mut b = Bench::new(true);
    assert!(matches!(b.test(0, TestDrive::Millivolts(3000), TEST_MAX_MS), Reply::Ack { .. }));
    let mut p = 0.0;
    while b.m.state() == State::Test {
        p += 0.2;
        b.tick(p, 20.0, true);
    }
    for _ in 0..100 {
        b.tick(0.0, 0.0, true);
    }
    assert_eq!(b.m.state(), State::Idle);
    match b.test(0, TestDrive::Millivolts(3000), 1000) {
        Reply::Nak { reason, .. } => assert_eq!(reason, Reason::TestRefused),
        r => panic!("{r:?}"),
    }
    // The other way is free.
    assert!(matches!(b.test(0, TestDrive::Millivolts(-3000), 1000), Reply::Ack { .. }));
}

#[test]
fn the_watchdog_and_a_faster_than_allowed_joint_end_it() {
    let mut b = Bench::new(true);
    assert!(matches!(b.test(0, TestDrive::Millivolts(1000), TEST_MAX_MS), Reply::Ack { .. }));
    let mut p = 0.0;
    for _ in 0..(WATCHDOG_MS / SETPOINT_PERIOD_MS + 2) {
        p += 0.2;
        b.tick(p, 20.0, false);
    }
    assert_eq!(b.m.test_end(), TestEnd::Watchdog);
    assert_eq!(b.m.ended(), Reason::Watchdog);
    assert_eq!(b.m.state(), State::Braking);

    let mut b = Bench::new(true);
    assert!(matches!(b.test(1, TestDrive::Millivolts(-1000), TEST_MAX_MS), Reply::Ack { .. }));
    b.tick(89.0, -160.0, true);
    assert_eq!(b.m.test_end(), TestEnd::Speed);
    // Braked from the speed limit, not from what gravity made of it.
    assert!(b.m.commanded().speed.j2 >= -150.0);
}
