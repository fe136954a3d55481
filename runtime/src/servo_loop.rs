//! One actuated coordinate closed through the firmware's controller and the motor model, with
//! nothing but the motor's own inertia as load: the dissertation's Fig. 4.2 experiment, and the
//! building block of the twin.

use crate::motor::{FreeShaft, MotorModel, MotorOutput};
use armc_fw_core::controller::{PiDesign, VelocityPi};
use armc_robot::Robot;

/// The controller design of a robot description.
pub fn pi_design(robot: &Robot) -> PiDesign {
    let c = &robot.controller;
    PiDesign {
        b1: c.pi_b1,
        b0: c.pi_b0,
        a1: c.pi_a1,
        feedforward: c.feedforward,
        rate_hz: c.rate_hz,
        u_max: robot.motor.supply_v,
    }
}

/// Physics steps per controller period: the description makes it a whole number
/// (`twin.physics_hz` a multiple of `controller.rate_hz`), so the controller runs on exactly its
/// period, the one its Tustin coefficients assume.
pub fn steps_per_period(robot: &Robot) -> usize {
    (robot.twin.physics_hz / robot.controller.rate_hz).round().max(1.0) as usize
}

/// Runs a velocity reference through the PI at its rate (zero-order hold) and the motor at
/// `physics_hz`; returns (time, speed, motor output) at every physics step.
pub fn velocity_response(
    robot: &Robot,
    reference: impl Fn(f64) -> f64,
    seconds: f64,
    physics_hz: f64,
) -> Vec<(f64, f64, MotorOutput)> {
    let motor = MotorModel::from_description(&robot.motor);
    let design = pi_design(robot);
    let mut pi = VelocityPi::new(design);
    let mut shaft = FreeShaft::default();
    let dt = 1.0 / physics_hz;
    let per_tick = (physics_hz / design.rate_hz).round().max(1.0) as usize;
    let steps = (seconds * physics_hz) as usize;
    let mut u = 0.0;
    let mut out = Vec::with_capacity(steps);
    for n in 0..steps {
        let t = n as f64 * dt;
        if n % per_tick == 0 {
            u = pi.step(reference(t), shaft.speed);
        }
        let m = shaft.step(&motor, u, dt);
        out.push((t + dt, shaft.speed, m));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_2_rad_s_step_settles_in_about_200_ms_with_little_overshoot() {
        // Dissertation Fig. 4.2: the closed loop reaches 2 rad/s in about 200 ms.
        let r = Robot::default_robot();
        let trace = velocity_response(&r, |_| 2.0, 1.5, 1000.0);
        let peak = trace.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(peak < 2.0 * 1.10, "overshoot: peak {peak}");
        // Settled: within 5% of 2 rad/s from some time on, and that time is about 200 ms.
        let settle = trace.iter().rposition(|p| (p.1 - 2.0).abs() > 0.1).map(|i| trace[i].0).unwrap_or(0.0);
        assert!((0.1..=0.35).contains(&settle), "settles at {settle} s");
        let end = trace.last().unwrap().1;
        assert!((end - 2.0).abs() < 0.02, "final {end}");
    }
}
