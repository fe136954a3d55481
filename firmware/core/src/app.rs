//! The firmware's main loop, for any board: bytes in, frames decoded, the state machine fed,
//! a tick every 10 ms, servo pulses and the magnet set, telemetry every 50 ms. Boards with DC
//! motors and encoders also run the joint controllers on their period (an exact average: 1/30 s
//! is 33, 33 and 34 ms) and can run a motor test, streaming its samples every 5 ms. The ESP32
//! crate implements [`Board`] with its UART, LEDC and GPIO; `armc emulate` with a pseudo-terminal.

use crate::controller::{JointController, PiDesign, Setpoint as ControlSetpoint, VelocityPi};
use crate::frame::{encode, Receiver, MAX_FRAME};
use crate::machine::test_mode::{Drive, TestLimits};
use crate::machine::{to_mdeg, Config, Machine};
use crate::protocol::{Reply, TestEnd, TestSample, NOT_MEASURED_MA, SETPOINT_PERIOD_MS, TEST_SAMPLE_MS};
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
    /// The motors' currents (A), on boards that measure them.
    fn motor_currents(&mut self) -> Option<[f64; 3]> {
        None
    }
}

pub const TELEMETRY_MS: u32 = 50;

/// The velocity controller for boards with DC motors and encoders.
pub struct MotorControl {
    pub design: PiDesign,
    /// Position gain (1/s) and each motor's gear.
    pub kp: f64,
    pub gear: [f64; 3],
    /// The largest voltage a motor test may step each motor by (see `machine::test_mode`).
    pub test_max_volts: [f64; 3],
}

/// A periodic event on the board's millisecond clock with an exact average period: each due
/// time is the last one plus the period, its fraction of a millisecond carried to the next, so
/// 1/30 s is 33, 33, 34 ms… and never drifts. A poll later than a whole period starts again from
/// its own time (it never runs several periods at once to catch up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    period_ms: f64,
    due_ms: u32,
    carry: f64,
}

impl Schedule {
    /// Every `period_ms`, the first at `start_ms`.
    pub fn new(period_ms: f64, start_ms: u32) -> Schedule {
        Schedule { period_ms: period_ms.max(1.0), due_ms: start_ms, carry: 0.0 }
    }

    /// Whether the event is due at `now_ms`; if so, the next one is scheduled.
    pub fn due(&mut self, now_ms: u32) -> bool {
        let late = now_ms.wrapping_sub(self.due_ms) as i32;
        if late < 0 {
            return false;
        }
        if f64::from(late) >= self.period_ms {
            self.due_ms = now_ms;
            self.carry = 0.0;
        }
        let step = self.period_ms + self.carry;
        let whole = step as u32;
        self.carry = step - f64::from(whole);
        self.due_ms = self.due_ms.wrapping_add(whole);
        true
    }
}

/// A motor test as the loop drives it: its velocity PI (a speed step) on its own schedule from
/// the test's start, its samples' schedule.
struct Tester {
    pi: VelocityPi,
    control: Schedule,
    samples: Schedule,
    started_ms: u32,
    motor: usize,
}

pub struct App {
    pub machine: Machine,
    motors: Option<([JointController; 3], MotorControl)>,
    control: Schedule,
    tester: Option<Tester>,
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
            control: Schedule::new(1.0, now_ms),
            tester: None,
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

    /// Runs the joint controllers (for DC motors with encoders) at the design's rate, on an exact
    /// average period; such a build can run motor tests.
    pub fn with_motor_control(mut self, m: MotorControl) -> App {
        self.control = Schedule::new(1000.0 / m.design.rate_hz, self.control.due_ms);
        self.machine.enable_motor_test(TestLimits { max_volts: m.test_max_volts, gear: m.gear });
        self.motors = Some(([0, 1, 2].map(|k| JointController::new(m.design, m.kp, m.gear[k])), m));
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
            if let Some((pos, speed)) = board.encoders() {
                if self.machine.test().is_some() {
                    let deg = |v: [f64; 3]| Actuated::from(v.map(f64::to_degrees));
                    self.machine.observe_test(deg(pos), deg(speed), self.next_tick.wrapping_sub(SETPOINT_PERIOD_MS));
                }
                self.machine.check_following(deg_of(pos));
            }
        }
        self.control_motors(board, now);
        if self.host_seen && (now.wrapping_sub(self.next_telemetry) as i32) >= 0 {
            self.next_telemetry = now.wrapping_add(TELEMETRY_MS);
            let measured = measured(board).map(Actuated::joints).unwrap_or_else(|| self.machine.joints_deg());
            let mv = self.volts.map(|v| (v * 1000.0) as i16);
            send(board, &Reply::Telemetry(self.machine.telemetry(measured, mv)));
        }
    }
}

impl App {
    /// Boards with DC motors: the joint controllers on their schedule, the tested motor driven by
    /// the test (its voltage at once, its velocity PI on its own schedule), and the test's samples.
    fn control_motors(&mut self, board: &mut impl Board, now: u32) {
        let Some((ctl, m)) = self.motors.as_mut() else { return };
        let Some((pos, speed)) = board.encoders() else { return };
        let test = self.machine.test().copied();
        // A test that started since the last poll gets its tester; one that ended, a last sample.
        match (test, self.tester.as_ref()) {
            (Some(run), None) => {
                self.tester = Some(Tester {
                    pi: VelocityPi::new(m.design),
                    control: Schedule::new(1000.0 / m.design.rate_hz, run.started_ms),
                    samples: Schedule::new(TEST_SAMPLE_MS as f64, run.started_ms),
                    started_ms: run.started_ms,
                    motor: run.motor,
                });
            }
            (None, Some(t)) => {
                let (k, started) = (t.motor, t.started_ms);
                self.tester = None;
                let end = self.machine.test_end();
                let at = Instant { session: self.machine.session(), started_ms: started, now_ms: now, end };
                let sample = sample(board, at, k, m.gear[k], self.volts[k], pos, speed);
                send(board, &Reply::TestSample(sample));
            }
            _ => {}
        }
        if self.control.due(now) {
            let (target, target_speed) = self.machine.actuated_at(now);
            for k in 0..3 {
                if test.is_some_and(|r| r.motor == k) {
                    continue;
                }
                let sp = ControlSetpoint { position: target[k].to_radians(), speed: target_speed[k].to_radians() };
                self.volts[k] = ctl[k].step(sp, pos[k], speed[k]);
                board.set_motor_voltage(k, self.volts[k]);
            }
        }
        let (Some(run), Some(tester)) = (test, self.tester.as_mut()) else { return };
        let k = run.motor;
        let gear = m.gear[k];
        match run.drive {
            Drive::Volts(u) => self.volts[k] = u,
            Drive::Speed(w) => {
                if tester.control.due(now) {
                    self.volts[k] = tester.pi.step(w, gear * speed[k]);
                }
            }
        }
        board.set_motor_voltage(k, self.volts[k]);
        if tester.samples.due(now) {
            let at = Instant {
                session: self.machine.session(),
                started_ms: tester.started_ms,
                now_ms: now,
                end: TestEnd::Running,
            };
            let sample = sample(board, at, k, gear, self.volts[k], pos, speed);
            send(board, &Reply::TestSample(sample));
        }
    }
}

/// When a test sample is taken, of which session, and how the test stands.
struct Instant {
    session: u16,
    started_ms: u32,
    now_ms: u32,
    end: TestEnd,
}

/// A sample of motor `k` (its shaft's speed through its `gear`) at `at`.
fn sample(
    board: &mut impl Board,
    at: Instant,
    k: usize,
    gear: f64,
    volts: f64,
    pos: [f64; 3],
    speed: [f64; 3],
) -> TestSample {
    let amps = board.motor_currents().map(|a| a[k]);
    TestSample {
        session: at.session,
        t_ms: at.now_ms.wrapping_sub(at.started_ms),
        motor: k as u8,
        speed_mrad_s: to_milli(gear * speed[k]),
        position_mdeg: to_mdeg(pos[k].to_degrees()),
        millivolts: to_milli(volts).clamp(i16::MIN.into(), i16::MAX.into()) as i16,
        milliamps: amps
            .map(|a| to_milli(a).clamp(i32::from(i16::MIN) + 1, i16::MAX.into()) as i16)
            .unwrap_or(NOT_MEASURED_MA),
        end: at.end as u8,
    }
}

/// Units to thousandths, rounded (`to_mdeg` does the same for any unit).
fn to_milli(v: f64) -> i32 {
    to_mdeg(v)
}

/// Radians to an actuated position in degrees.
fn deg_of(pos: [f64; 3]) -> Actuated {
    Actuated::from(pos.map(f64::to_degrees))
}

/// The actuated coordinates a board measures, in degrees (None: hobby servos).
fn measured(board: &mut impl Board) -> Option<Actuated> {
    board.encoders().map(|(pos, _)| deg_of(pos))
}

#[cfg(test)]
mod tests;
