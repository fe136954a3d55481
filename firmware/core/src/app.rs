//! The firmware's main loop, for any board: bytes in, frames decoded, the state machine fed,
//! a tick every 10 ms, servo pulses and the magnet set, telemetry every 50 ms. The ESP32 crate
//! implements [`Board`] with its UART, LEDC and GPIO; `armc emulate` with a pseudo-terminal.

use crate::controller::{JointController, PiDesign, Setpoint as ControlSetpoint};
use crate::frame::{encode, Receiver, MAX_FRAME};
use crate::machine::{Config, Machine};
use crate::protocol::{Reply, SETPOINT_PERIOD_MS};
use armc_robot::{Actuated, Servo};

/// What the firmware needs from a board.
pub trait Board {
    /// Milliseconds since start (wrapping).
    fn now_ms(&mut self) -> u32;
    /// The next received byte, if one is waiting.
    fn read_byte(&mut self) -> Option<u8>;
    /// Sends bytes to the host.
    fn write(&mut self, bytes: &[u8]);
    /// Sets servo `k`'s pulse width (µs, 50 Hz).
    fn set_servo_pulse_us(&mut self, k: usize, us: f64);
    fn set_magnet(&mut self, on: bool);
    /// For DC motors with encoders (the dissertation's servos): the actuated coordinates'
    /// positions (rad) and speeds (rad/s). Hobby servos measure nothing: `None`.
    fn encoders(&mut self) -> Option<([f64; 3], [f64; 3])> {
        None
    }
    /// Drives motor `k` at a voltage (DC motors only).
    fn set_motor_voltage(&mut self, _k: usize, _volts: f64) {}
}

pub const TELEMETRY_MS: u32 = 50;

/// The velocity controller for boards with DC motors and encoders.
pub struct MotorControl {
    pub design: PiDesign,
    /// Position gain (1/s) and each motor's gear.
    pub kp: f64,
    pub gear: [f64; 3],
}

pub struct App {
    pub machine: Machine,
    motors: Option<([JointController; 3], u32)>,
    next_control: u32,
    volts: [f64; 3],
    servos: [Servo; 3],
    receiver: Receiver,
    next_tick: u32,
    next_telemetry: u32,
    host_seen: bool,
    /// The first poll has run (boards that measure adopt the measured position then).
    powered: bool,
    payload: [u8; MAX_FRAME],
}

fn send(board: &mut impl Board, reply: &Reply) {
    let mut payload = [0u8; 300];
    let mut wire = [0u8; MAX_FRAME];
    if let Some(n) = reply.encode(&mut payload) {
        if let Ok(m) = encode(&payload[..n], &mut wire) {
            board.write(&wire[..m]);
        }
    }
}

impl App {
    /// The firmware for `cfg`, its servos driven by `cfg.servos`, starting at `now_ms`.
    pub fn new(cfg: Config, now_ms: u32) -> App {
        App {
            machine: Machine::new(cfg),
            motors: None,
            next_control: now_ms,
            volts: [0.0; 3],
            servos: cfg.servos,
            receiver: Receiver::default(),
            next_tick: now_ms.wrapping_add(SETPOINT_PERIOD_MS),
            next_telemetry: now_ms.wrapping_add(TELEMETRY_MS),
            host_seen: false,
            powered: false,
            payload: [0; MAX_FRAME],
        }
    }

    /// Runs the joint controllers (for DC motors with encoders) at the design's rate.
    pub fn with_motor_control(mut self, m: MotorControl) -> App {
        let period = (1000.0 / m.design.rate_hz) as u32;
        self.motors = Some(([0, 1, 2].map(|k| JointController::new(m.design, m.kp, m.gear[k])), period.max(1)));
        self
    }

    /// Frames dropped as corrupted.
    pub fn dropped(&self) -> u32 {
        self.receiver.dropped
    }

    /// One pass of the main loop; call it as often as the board allows.
    pub fn poll(&mut self, board: &mut impl Board) {
        if !self.powered {
            self.powered = true;
            // Boards that measure command the arm where it is at power-on, so that their motors
            // hold it there rather than pull it anywhere.
            if let Some(measured) = measured(board) {
                self.machine.adopt_measured(measured.joints());
            }
        }
        while let Some(b) = board.read_byte() {
            if let Some(len) = self.receiver.push(b, &mut self.payload) {
                // A reply echoed back by a terminal is not a command.
                if self.payload[0] >= 0x80 {
                    continue;
                }
                self.host_seen = true;
                // Until the first session, boards that measure follow where the arm is: the
                // session starts from the measured position.
                if !self.machine.started() {
                    if let Some(measured) = measured(board) {
                        self.machine.adopt_measured(measured.joints());
                    }
                }
                let now = board.now_ms();
                if let Some(reply) = self.machine.on_payload(&self.payload[..len], now) {
                    send(board, &reply);
                }
            }
        }
        let now = board.now_ms();
        while (now.wrapping_sub(self.next_tick) as i32) >= 0 {
            self.machine.tick(self.next_tick);
            self.next_tick = self.next_tick.wrapping_add(SETPOINT_PERIOD_MS);
            // No pulse and no magnet output before the first session: a hobby servo jumps at full
            // speed to its first pulse's angle, and the first session is where the host learns
            // where the firmware will command it (docs/protocol.md, the safety contract).
            if !self.machine.started() {
                continue;
            }
            let q = self.machine.commanded().position;
            for (k, (servo, angle)) in self.servos.iter().zip(q.to_array()).enumerate() {
                board.set_servo_pulse_us(k, servo.pulse_us(angle));
            }
            board.set_magnet(self.machine.magnet());
            if let Some(measured) = measured(board) {
                self.machine.check_following(measured);
            }
        }
        if let Some((ctl, period)) = self.motors.as_mut() {
            if (now.wrapping_sub(self.next_control) as i32) >= 0 {
                self.next_control = now.wrapping_add(*period);
                if let Some((pos, speed)) = board.encoders() {
                    let (target, target_speed) = self.machine.actuated_at(now);
                    for k in 0..3 {
                        let sp =
                            ControlSetpoint { position: target[k].to_radians(), speed: target_speed[k].to_radians() };
                        self.volts[k] = ctl[k].step(sp, pos[k], speed[k]);
                        board.set_motor_voltage(k, self.volts[k]);
                    }
                }
            }
        }
        if self.host_seen && (now.wrapping_sub(self.next_telemetry) as i32) >= 0 {
            self.next_telemetry = now.wrapping_add(TELEMETRY_MS);
            let measured = measured(board).map(Actuated::joints).unwrap_or_else(|| self.machine.joints_deg());
            let mv = self.volts.map(|v| (v * 1000.0) as i16);
            send(board, &Reply::Telemetry(self.machine.telemetry(measured, mv)));
        }
    }
}

/// The actuated coordinates a board measures, in degrees (None: hobby servos).
fn measured(board: &mut impl Board) -> Option<Actuated> {
    board.encoders().map(|(pos, _)| Actuated::from(pos.map(f64::to_degrees)))
}

#[cfg(test)]
mod tests {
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
}
