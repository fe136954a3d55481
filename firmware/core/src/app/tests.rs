//! The main loop on a bench board: frames in, replies and outputs out, the clock turned by hand.

use super::*;
use crate::protocol::{Command, Setpoint, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION};
use armc_robot::Coordinate;

/// A board on the bench: bytes in a buffer, outputs recorded, a clock we turn.
struct Bench {
    now: u32,
    input: [u8; 1024],
    in_len: usize,
    in_pos: usize,
    output: [u8; 4096],
    out_len: usize,
    pulses: [f64; 3],
    magnet: bool,
    /// Outputs set so far (pulses and magnet), and what encoders measure (rad), if any.
    outputs: u32,
    encoders: Option<[f64; 3]>,
    /// When motor 1's voltage was set (ms), and how often.
    control_ms: [u32; 128],
    controls: usize,
}

impl Bench {
    fn new() -> Bench {
        Bench {
            now: 0,
            input: [0; 1024],
            in_len: 0,
            in_pos: 0,
            output: [0; 4096],
            out_len: 0,
            pulses: [0.0; 3],
            magnet: false,
            outputs: 0,
            encoders: None,
            control_ms: [0; 128],
            controls: 0,
        }
    }

    /// The replies sent so far.
    fn replies(&self, out: &mut [Option<Reply>; 64]) -> usize {
        let mut rx = crate::frame::Receiver::default();
        let mut payload = [0u8; MAX_FRAME];
        let mut n = 0;
        for &b in &self.output[..self.out_len] {
            if let Some(len) = rx.push(b, &mut payload) {
                if n < out.len() {
                    out[n] = Reply::decode(&payload[..len]);
                    n += 1;
                }
            }
        }
        n
    }
}

impl Board for Bench {
    fn now_ms(&mut self) -> u32 {
        self.now
    }
    fn read_byte(&mut self) -> Option<u8> {
        (self.in_pos < self.in_len).then(|| {
            self.in_pos += 1;
            self.input[self.in_pos - 1]
        })
    }
    fn write(&mut self, bytes: &[u8]) {
        let n = bytes.len().min(self.output.len() - self.out_len);
        self.output[self.out_len..self.out_len + n].copy_from_slice(&bytes[..n]);
        self.out_len += n;
    }
    fn set_servo_pulse_us(&mut self, k: usize, us: f64) {
        self.pulses[k] = us;
        self.outputs += 1;
    }
    fn set_magnet(&mut self, on: bool) {
        self.magnet = on;
        self.outputs += 1;
    }
    fn encoders(&mut self) -> Option<([f64; 3], [f64; 3])> {
        self.encoders.map(|p| (p, [0.0; 3]))
    }
    fn set_motor_voltage(&mut self, k: usize, _volts: f64) {
        if k == 0 && self.controls < self.control_ms.len() {
            self.control_ms[self.controls] = self.now;
            self.controls += 1;
        }
    }
}

#[test]
fn the_joint_controllers_run_on_an_exact_average_period() {
    let design = PiDesign { b1: 0.1067, b0: 1.355, a1: 0.07874, feedforward: 0.47418, rate_hz: 30.0, u_max: 5.0 };
    let m = MotorControl { design, kp: 8.0, gear: [2.0, 1.0, 1.0], test_max_volts: [3.0; 3] };
    let mut app = App::new(Config::eezybot_mk2(), 0).with_motor_control(m);
    let mut bench = Bench::new();
    bench.encoders = Some(Actuated::new(0.0, 90.0, 0.0).to_array().map(f64::to_radians));
    for t in 0..=3000 {
        bench.now = t;
        app.poll(&mut bench);
    }
    // 1/30 s on a millisecond clock: 33, 33, 34 ms, …, step n at ⌊n·100/3⌋ ms — 91 steps in
    // 0..=3000 ms, the last at exactly 3 s (whole 33 ms periods would make 91 by 2970 ms).
    assert_eq!(bench.controls, 91);
    for n in 0..bench.controls {
        assert_eq!(bench.control_ms[n], (n as u32 * 100) / 3, "step {n}");
    }
}

#[test]
fn a_late_poll_starts_the_schedule_again_from_its_own_time() {
    let mut s = Schedule::new(1000.0 / 30.0, 0);
    assert!(s.due(0));
    assert!(!s.due(32));
    assert!(s.due(33));
    // Two periods late: one step now, the next a period later (no burst to catch up).
    assert!(s.due(120));
    assert!(!s.due(121));
    assert!(!s.due(152));
    assert!(s.due(153));
}

fn frame_into(b: &mut Bench, c: Command, seq: u8) {
    let mut p = [0u8; 300];
    let n = c.encode(seq, &mut p).unwrap();
    let mut w = [0u8; MAX_FRAME];
    let m = encode(&p[..n], &mut w).unwrap();
    b.input[b.in_len..b.in_len + m].copy_from_slice(&w[..m]);
    b.in_len += m;
}

#[test]
fn setpoints_become_servo_pulses_and_the_magnet() {
    let cal =
        Servo { coordinate: Coordinate::J2, offset_deg: 0.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 };
    let base = Servo { coordinate: Coordinate::J1, offset_deg: 90.0, gain: 2.0, ..cal };
    let phi = Servo { coordinate: Coordinate::Phi, offset_deg: 90.0, ..cal };
    let mut app = App::new(Config { servos: [base, cal, phi], ..Config::eezybot_mk2() }, 0);
    let mut bench = Bench::new();
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0] = Setpoint { joints_mdeg: [10, 90_000, -90_000], magnet: true };
    frame_into(&mut bench, Command::Hello { protocol: PROTOCOL_VERSION, session: 1 }, 0);
    frame_into(&mut bench, Command::Setpoints { session: 1, first: 0, count: 1, points }, 1);
    app.poll(&mut bench);
    assert!(bench.out_len > 0, "a HelloAck and an Ack went back");
    bench.now = 10;
    app.poll(&mut bench);
    // j1 = 0.01° → servo 1 at 90 + 2·0.01 = 90.02° → 500 + 2000·90.02/180 µs.
    assert!((bench.pulses[0] - (500.0 + 2000.0 * 90.02 / 180.0)).abs() < 1e-9);
    assert_eq!(bench.pulses[1], 1500.0);
    assert_eq!(bench.pulses[2], 1500.0);
    assert!(bench.magnet);
    bench.now = 60;
    let before = bench.out_len;
    app.poll(&mut bench);
    assert!(bench.out_len > before, "telemetry once a host has spoken");
}

#[test]
fn no_pulse_and_no_magnet_output_before_the_first_session() {
    let mut app = App::new(Config::eezybot_mk2(), 0);
    let mut bench = Bench::new();
    // Powered, ticking, spoken to (a heartbeat, a Hello of another version): nothing driven.
    frame_into(&mut bench, Command::Heartbeat, 0);
    app.poll(&mut bench);
    bench.input[bench.in_len..bench.in_len + 5].copy_from_slice(&[0x04, 0x01, 0x07, 0x02, 0x00]);
    for t in 1..=100 {
        bench.now = t * 10;
        app.poll(&mut bench);
    }
    assert_eq!(bench.outputs, 0);
    assert!(bench.out_len > 0, "the heartbeat was answered and telemetry flows");
    frame_into(&mut bench, Command::Hello { protocol: PROTOCOL_VERSION, session: 9 }, 1);
    app.poll(&mut bench);
    bench.now += 10;
    app.poll(&mut bench);
    // The first pulse is where the arm is commanded (HOME), reported by the HelloAck.
    assert_eq!(bench.outputs, 4);
    assert_eq!(bench.pulses, [1500.0, 1500.0, 1500.0]);
    assert!(!bench.magnet);
}

#[test]
fn a_board_that_measures_starts_its_first_session_where_the_arm_is() {
    let mut app = App::new(Config::eezybot_mk2(), 0);
    let mut bench = Bench::new();
    // The arm slumped while unpowered: j2 at 40° (below its 42.5° limit), φ at −50°.
    let slumped = Actuated::new(2.0, 40.0, -50.0);
    bench.encoders = Some(slumped.to_array().map(f64::to_radians));
    app.poll(&mut bench);
    bench.encoders = Some(Actuated::new(2.0, 39.0, -50.0).to_array().map(f64::to_radians));
    frame_into(&mut bench, Command::Hello { protocol: PROTOCOL_VERSION, session: 1 }, 0);
    app.poll(&mut bench);
    let mut replies = [None; 64];
    let n = bench.replies(&mut replies);
    match replies[..n].iter().flatten().next() {
        Some(Reply::HelloAck { commanded_mdeg, .. }) => assert_eq!(*commanded_mdeg, [2000, 39_000, -89_000]),
        r => panic!("{r:?}"),
    }
    // Measured far from the commanded position: a following error, latched.
    bench.encoders = Some(Actuated::new(2.0, 60.0, -50.0).to_array().map(f64::to_radians));
    bench.now = 10;
    app.poll(&mut bench);
    assert_eq!(app.machine.fault(), crate::protocol::Reason::Following);
}
