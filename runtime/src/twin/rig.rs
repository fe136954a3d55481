//! The twin as a board's motors, and the twin rig: the firmware's own loop (`armc_fw_core::app`,
//! its state machine and joint controllers) closed through the twin's motors and physics on a
//! simulated clock. `armc emulate --twin` drives [`TwinMotors`] from the wall clock behind a
//! pseudo-terminal; the mirror (`crate::mirror`) drives a [`TwinRig`] with the setpoints the host
//! sends the real arm. Both run the same firmware code; neither has a controller loop of its own.

use super::arm::Arm;
use armc_fw_core::app::{App, Board, MotorControl};
use armc_fw_core::frame::{self, Receiver, MAX_FRAME};
use armc_fw_core::protocol::{Command, Reply};
use armc_robot::{Joints, Robot};
use std::collections::VecDeque;

/// The firmware's joint controllers for the description's motors (DC motors with encoders).
pub fn motor_control(robot: &Robot) -> MotorControl {
    MotorControl {
        design: crate::servo_loop::pi_design(robot),
        kp: robot.controller.position_gain_per_s,
        gear: robot.motor.gear_ratio,
        test_max_volts: crate::motor::test_max_volts(robot),
    }
}

/// The digital twin as the motors of a board: the firmware reads its encoders and sets its
/// motor voltages; physics advances at the description's rate up to the board's clock.
pub struct TwinMotors {
    arm: Arm,
    volts: [f64; 3],
    amps: [f64; 3],
    steps: u64,
    physics_hz: f64,
}

impl TwinMotors {
    /// The arm at HOME, at rest, its motors off.
    pub fn new(robot: &Robot) -> Result<TwinMotors, String> {
        Ok(TwinMotors {
            arm: Arm::build(robot)?,
            volts: [0.0; 3],
            amps: [0.0; 3],
            steps: 0,
            physics_hz: robot.twin.physics_hz,
        })
    }

    /// Runs the physics up to `seconds` since the start (never back: an earlier time does nothing).
    pub fn advance(&mut self, seconds: f64) {
        while (self.steps as f64) / self.physics_hz < seconds {
            self.amps = self.arm.drive(self.volts).map(|o| o.i);
            self.arm.step();
            self.steps += 1;
        }
    }

    /// The encoders: actuated coordinates' positions (rad) and speeds (rad/s).
    pub fn encoders(&self) -> ([f64; 3], [f64; 3]) {
        let c = self.arm.coordinates();
        (c.position, c.speed)
    }

    /// Sets motor `k`'s voltage (0, 1, 2: the motors of j1, j2, φ) for the next steps.
    pub fn set_motor_voltage(&mut self, k: usize, volts: f64) {
        if let Some(v) = self.volts.get_mut(k) {
            *v = volts;
        }
    }

    /// The motors' currents at the last physics step (A).
    pub fn currents(&self) -> [f64; 3] {
        self.amps
    }

    /// The motor voltages now.
    pub fn volts(&self) -> [f64; 3] {
        self.volts
    }

    /// Where the twin is: j1, j2, j3 in degrees.
    pub fn joints_deg(&self) -> Joints {
        self.arm.coordinates().joints_deg()
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// The board of a [`TwinRig`]: bytes in from a buffer, replies decoded, a clock the rig turns.
struct RigBoard {
    motors: TwinMotors,
    now_ms: u32,
    inbox: VecDeque<u8>,
    rx: Receiver,
    replies: Vec<Reply>,
}

impl Board for RigBoard {
    fn now_ms(&mut self) -> u32 {
        self.motors.advance(self.now_ms as f64 / 1000.0);
        self.now_ms
    }
    fn read_byte(&mut self) -> Option<u8> {
        self.inbox.pop_front()
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut out = [0u8; MAX_FRAME];
        for &b in bytes {
            if let Some(len) = self.rx.push(b, &mut out) {
                if let Some(r) = Reply::decode(&out[..len]) {
                    self.replies.push(r);
                }
            }
        }
    }
    fn set_servo_pulse_us(&mut self, _k: usize, _us: f64) {}
    fn set_magnet(&mut self, _on: bool) {}
    fn encoders(&mut self) -> Option<([f64; 3], [f64; 3])> {
        Some(self.motors.encoders())
    }
    fn set_motor_voltage(&mut self, k: usize, volts: f64) {
        self.motors.set_motor_voltage(k, volts);
    }
    fn motor_currents(&mut self) -> Option<[f64; 3]> {
        Some(self.motors.currents())
    }
}

/// The firmware built for a description, with its joint controllers, driving the twin on a
/// simulated millisecond clock that starts at 0: hardware in the loop, all in software and
/// deterministic. Commands go in as frames, exactly as over the serial link.
pub struct TwinRig {
    app: App,
    board: RigBoard,
    seq: u8,
}

impl TwinRig {
    /// The firmware enforcing `robot`'s limits (as `armc emulate` does), the twin at HOME.
    pub fn new(robot: &Robot) -> Result<TwinRig, String> {
        let home = robot.home.joints_deg;
        let app = App::new(crate::serial::firmware_config(robot, home), 0).with_motor_control(motor_control(robot));
        let board = RigBoard {
            motors: TwinMotors::new(robot)?,
            now_ms: 0,
            inbox: VecDeque::new(),
            rx: Receiver::default(),
            replies: Vec::new(),
        };
        Ok(TwinRig { app, board, seq: 0 })
    }

    /// Queues a command as a frame; the firmware reads it at its next poll.
    pub fn send(&mut self, command: &Command) {
        let mut payload = [0u8; 300];
        let mut wire = [0u8; MAX_FRAME];
        if let Some(n) = command.encode(self.seq, &mut payload) {
            if let Ok(m) = frame::encode(&payload[..n], &mut wire) {
                self.board.inbox.extend(&wire[..m]);
            }
        }
        self.seq = self.seq.wrapping_add(1);
    }

    /// Runs the firmware's loop once at the current time (it reads what was sent).
    pub fn poll(&mut self) {
        self.app.poll(&mut self.board);
    }

    /// Runs the firmware's loop once per millisecond up to `ms` (never back).
    pub fn run_to_ms(&mut self, ms: u32) {
        while self.board.now_ms < ms {
            self.board.now_ms += 1;
            self.app.poll(&mut self.board);
        }
    }

    /// The simulated clock (ms).
    pub fn now_ms(&self) -> u32 {
        self.board.now_ms
    }

    /// The firmware's replies since the last call.
    pub fn take_replies(&mut self) -> Vec<Reply> {
        std::mem::take(&mut self.board.replies)
    }

    pub fn motors(&self) -> &TwinMotors {
        &self.board.motors
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_fw_core::protocol::{Setpoint, State, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION};

    #[test]
    fn the_rig_plays_setpoint_k_at_tick_k_plus_1_and_its_twin_follows() {
        // The timing the mirror relies on: setpoints sent at 0 ms are played one per 10 ms tick
        // from 10 ms on, so telemetry at t ms reports t / 10 ticks played.
        let robot = Robot::default_robot();
        let mut rig = TwinRig::new(&robot).unwrap();
        rig.send(&Command::Hello { protocol: PROTOCOL_VERSION, session: 1 });
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        for (i, p) in points.iter_mut().enumerate() {
            // j1 accelerating from rest at 300°/s² (the firmware refuses a jump in speed).
            let t = (i + 1) as f64 * 0.01;
            p.joints_mdeg = [(150_000.0 * t * t).round() as i32, 90_000, -90_000];
        }
        rig.send(&Command::Setpoints { session: 1, first: 0, count: 16, points });
        rig.poll();
        let mut telemetry = Vec::new();
        let mut refused = Vec::new();
        while rig.now_ms() < 150 {
            rig.run_to_ms(rig.now_ms() + 1);
            for r in rig.take_replies() {
                match r {
                    Reply::Telemetry(t) => telemetry.push((rig.now_ms(), t)),
                    Reply::Nak { reason, .. } => refused.push(reason),
                    Reply::HelloAck { .. } | Reply::Ack { .. } | Reply::TestSample(_) => {}
                }
            }
        }
        assert!(refused.is_empty(), "{refused:?}");
        assert!(telemetry.len() >= 2, "{telemetry:?}");
        for (t, tel) in &telemetry {
            assert_eq!(tel.index, t / 10, "at {t} ms");
            assert_eq!(tel.state, State::Running as u8);
        }
        // The twin moves toward the ramp (0.54° commanded at 60 ms, 2.94° at 140 ms), behind it.
        let j1 = rig.motors().joints_deg()[0];
        assert!(j1 > 0.1 && j1 < 2.94, "j1 = {j1}");
    }

    #[test]
    fn the_clock_never_runs_back() {
        let robot = Robot::default_robot();
        let mut rig = TwinRig::new(&robot).unwrap();
        rig.run_to_ms(20);
        let steps = rig.motors().steps();
        rig.run_to_ms(5);
        assert_eq!((rig.now_ms(), rig.motors().steps()), (20, steps));
    }
}
