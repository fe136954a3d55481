//! One actuated coordinate closed through the firmware's controller and the motor model, with
//! nothing but the motor's own inertia as load: the dissertation's Fig. 4.2 experiment, and the
//! building block of the twin; and what the controllers read of the joints ([`Sensors`]: ideal
//! encoders, or the description's potentiometer model).

use crate::motor::{FreeShaft, MotorModel, MotorOutput};
use armc_fw_core::controller::{PiDesign, VelocityPi};
use armc_fw_core::sensor::PotFilter;
use armc_robot::Robot;

/// What the twin's controllers read of the actuated coordinates, once a controller period: the
/// true positions and speeds (ideal encoders, the default), or with the description's
/// `sensor.potentiometer` each position plus Gaussian noise of `sensor.noise_deg` from a
/// generator seeded by `sensor.seed`, through the firmware's filter ([`PotFilter`]).
pub struct Sensors {
    noise_rad: f64,
    state: u64,
    filters: Option<[PotFilter; 3]>,
}

impl Sensors {
    pub fn new(robot: &Robot) -> Sensors {
        let s = &robot.sensor;
        let period = 1.0 / robot.controller.rate_hz;
        Sensors {
            noise_rad: s.noise_deg.to_radians(),
            // xorshift must not start at 0.
            state: s.seed ^ 0x9E37_79B9_7F4A_7C15,
            filters: s.potentiometer.then(|| [PotFilter::new(s.filter_alpha, period); 3]),
        }
    }

    /// A uniform number in (0, 1].
    fn uniform(&mut self) -> f64 {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        ((self.state >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal number (Box–Muller).
    fn gaussian(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// The raw reading of a true position (rad): itself, plus the noise when the model is on.
    pub fn reading(&mut self, position: f64) -> f64 {
        if self.filters.is_some() {
            position + self.noise_rad * self.gaussian()
        } else {
            position
        }
    }

    /// What the controllers read this period of the true positions (rad) and speeds (rad/s).
    pub fn read(&mut self, position: [f64; 3], speed: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        if self.filters.is_none() {
            return (position, speed);
        }
        let raw = position.map(|p| self.reading(p));
        let Some(filters) = self.filters.as_mut() else { return (position, speed) };
        let mut out = ([0.0; 3], [0.0; 3]);
        for k in 0..3 {
            (out.0[k], out.1[k]) = filters[k].step(raw[k]);
        }
        out
    }
}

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

    fn with_potentiometers(seed: u64) -> Robot {
        let mut r = Robot::default_robot();
        r.sensor.potentiometer = true;
        r.sensor.seed = seed;
        r
    }

    fn stats(v: &[f64]) -> (f64, f64) {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (mean, var.sqrt())
    }

    #[test]
    fn the_encoders_are_ideal_by_default() {
        let mut s = Sensors::new(&Robot::default_robot());
        assert_eq!(s.read([0.1, 1.5, -0.2], [1.0, 0.0, -1.0]), ([0.1, 1.5, -0.2], [1.0, 0.0, -1.0]));
    }

    #[test]
    fn the_potentiometers_noise_and_the_filters_smoothing_are_the_models() {
        let r = with_potentiometers(7);
        let (sigma, alpha) = (r.sensor.noise_deg.to_radians(), r.sensor.filter_alpha);
        let n = 40_000;
        let mut raw = Sensors::new(&r);
        let readings: Vec<f64> = (0..n).map(|_| raw.reading(1.0)).collect();
        let (mean, sd) = stats(&readings);
        assert!((mean - 1.0).abs() < 4.0 * sigma / (n as f64).sqrt(), "mean {mean}");
        assert!((sd - sigma).abs() / sigma < 0.03, "sd {sd} vs {sigma}");
        // Filtered, at rest: white noise through y = αx + (1 − α)y′ has variance σ²·α/(2 − α).
        let mut filtered = Sensors::new(&r);
        let out: Vec<[f64; 2]> = (0..n)
            .map(|_| {
                let (p, v) = filtered.read([1.0; 3], [0.0; 3]);
                [p[1], v[1]]
            })
            .skip(100)
            .collect();
        let (mean, sd) = stats(&out.iter().map(|o| o[0]).collect::<Vec<_>>());
        let expected = sigma * (alpha / (2.0 - alpha)).sqrt();
        assert!((mean - 1.0).abs() < 0.01 * sigma, "mean {mean}");
        assert!((sd - expected).abs() / expected < 0.05, "filtered sd {sd} vs {expected}");
        // The speed is the filtered angle's change over the period: zero on average.
        let (mean_speed, _) = stats(&out.iter().map(|o| o[1]).collect::<Vec<_>>());
        assert!(mean_speed.abs() < 0.01, "{mean_speed}");
    }

    #[test]
    fn with_potentiometers_the_twin_still_runs_ok_and_the_same_seed_gives_the_same_run() {
        use crate::report::TraceRow;
        use armc_lang::{compile, eval, RobotChoice, SourceFile};
        let src = "PROC main()\n  MOVJ JOINTS(30deg, 70deg, -100deg)\n  MOVJ HOME\nEND\n";
        let c = compile(&SourceFile::new("t.arm", src), &RobotChoice::default(), &eval::Options::default());
        let run = |seed: u64| {
            let mut plan = armc_planner::build::plan(c.motion_program().unwrap());
            plan.robot = with_potentiometers(seed);
            let mut rows: Vec<TraceRow> = Vec::new();
            let scene = armc_cell::scene::Scene::default();
            let opts = crate::twin::sim::Options::default();
            let r = crate::twin::sim::run(&plan, &scene, opts, &mut |row| rows.push(*row), &mut |_, _| {}).unwrap();
            (r, rows)
        };
        let (a, rows_a) = run(3);
        assert!(a.ok(), "{:?}", a.fault);
        let (b, rows_b) = run(3);
        assert_eq!(rows_a, rows_b);
        assert_eq!(a.final_joints_deg, b.final_joints_deg);
        // Another seed, another run: the noise reaches the controllers.
        let (_, rows_c) = run(4);
        assert_ne!(rows_a, rows_c);
    }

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
