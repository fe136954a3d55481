//! The dissertation's motor experiments (its Chapter 3–4) as runs: an open-loop voltage step on
//! one motor (steady speed, time constant, gain, current) and a step of the velocity PI with
//! feed-forward (rise time, 2 % settling time, overshoot). On the twin they run through the whole
//! twin — rapier, the motor models, the firmware's controllers holding the other joints — and on
//! the robot through the firmware's open-loop test mode (the serial host's experiment runner,
//! which the edge calls); both give a [`Response`], analysed the same way by [`analyse`]. This
//! module holds the experiment's data, its analysis and the twin's run; what the identified
//! motor predicts is the motor module's.
//!
//! Speeds are at the motor's output shaft (the servo's shaft, where Table 3.2 and Fig. 4.2
//! measure them): the actuated coordinate's speed times its gear.

use crate::servo_loop::{pi_design, steps_per_period};
use crate::twin::arm::Arm;
use armc_fw_core::controller::{JointController, Setpoint, VelocityPi};
/// The longest motor test the firmware runs (ms): the bound of an experiment with `--port`.
pub use armc_fw_core::protocol::TEST_MAX_MS;
use armc_robot::{Actuated, Robot};

/// What drives the tested motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// An open-loop voltage step (V).
    Volts(f64),
    /// A step of the velocity PI's reference (rad/s at the motor's shaft).
    Speed(f64),
}

/// One experiment: motor `joint` (0, 1, 2: the motors of j1, j2, φ), its drive, how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Test {
    pub joint: usize,
    pub drive: Drive,
    pub duration_s: f64,
}

/// One sample of the tested motor: time since the step (s), its shaft speed (rad/s), the
/// coordinate's position (rad), the voltage applied and the current where measured.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    pub t: f64,
    pub speed: f64,
    pub position: f64,
    pub volts: f64,
    pub amps: Option<f64>,
}

/// What an experiment measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    pub test: Test,
    pub samples: Vec<Sample>,
    /// The step ended before its duration: why (the joint's travel ran out).
    pub cut_short: Option<String>,
    /// The step's voltage or speed was lowered to keep the joint under its speed limit.
    pub capped: Option<String>,
    /// Where it ran: "twin" or the port's name.
    pub backend: String,
}

/// The figures of a response (None where a figure does not apply or was not reached).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Metrics {
    /// Mean shaft speed over the last tenth of a second of the step.
    pub steady_speed_rad_s: f64,
    /// Open loop: time to 63.2 % of the steady speed.
    pub time_constant_s: Option<f64>,
    /// Open loop: steady speed per volt.
    pub gain_rad_s_per_v: Option<f64>,
    /// 10 % to 90 % of the target (the reference, or the open loop's steady speed).
    pub rise_s: Option<f64>,
    /// The last time the speed was outside 2 % of the target.
    pub settling_s: Option<f64>,
    /// The peak over the target, in percent of the target (0 if it never passes it).
    pub overshoot_pct: f64,
    /// Mean current over the last tenth of a second, where measured.
    pub steady_current_a: Option<f64>,
}

/// The seconds at the end of a step over which steady values are averaged.
pub const STEADY_WINDOW_S: f64 = 0.1;

/// The figures of a response.
pub fn analyse(r: &Response) -> Metrics {
    let s = &r.samples;
    let Some(last) = s.last() else { return Metrics::default() };
    let window: Vec<&Sample> = s.iter().filter(|p| p.t >= last.t - STEADY_WINDOW_S).collect();
    let mean = |f: &dyn Fn(&Sample) -> f64| window.iter().map(|p| f(p)).sum::<f64>() / window.len().max(1) as f64;
    let steady = mean(&|p| p.speed);
    let amps = window.iter().all(|p| p.amps.is_some()).then(|| mean(&|p| p.amps.unwrap_or(0.0)));
    let (target, open_loop) = match r.test.drive {
        Drive::Volts(_) => (steady, true),
        Drive::Speed(w) => (w, false),
    };
    // The first time the speed passes a fraction of the target, interpolated between samples.
    let crossing = |f: f64| {
        let level = f * target;
        let mut prev = (0.0, 0.0);
        for p in s {
            if (p.speed - level) * target.signum() >= 0.0 {
                let (t0, v0) = prev;
                let frac = if p.speed != v0 { (level - v0) / (p.speed - v0) } else { 1.0 };
                return Some(t0 + (p.t - t0) * frac.clamp(0.0, 1.0));
            }
            prev = (p.t, p.speed);
        }
        None
    };
    let rise = match (crossing(0.1), crossing(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let band = 0.02 * target.abs();
    let settling = if target == 0.0 {
        None
    } else {
        match s.iter().rposition(|p| (p.speed - target).abs() > band) {
            Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
            Some(_) => None,
            None => Some(0.0),
        }
    };
    let peak = s.iter().map(|p| p.speed * target.signum()).fold(f64::NEG_INFINITY, f64::max);
    let overshoot = if target == 0.0 { 0.0 } else { ((peak - target.abs()) / target.abs() * 100.0).max(0.0) };
    let volts = match r.test.drive {
        Drive::Volts(v) => v,
        Drive::Speed(_) => 0.0,
    };
    Metrics {
        steady_speed_rad_s: steady,
        time_constant_s: if open_loop { crossing(1.0 - (-1.0f64).exp()) } else { None },
        gain_rad_s_per_v: (open_loop && volts != 0.0).then(|| steady / volts),
        rise_s: rise,
        settling_s: settling,
        overshoot_pct: overshoot,
        steady_current_a: amps,
    }
}

/// The range of actuated coordinate `k` (degrees) with the others at HOME, inside every limit
/// (j3 = φ − j2 included).
pub fn travel(robot: &Robot, k: usize) -> Option<[f64; 2]> {
    let home = robot.home.joints_deg.actuated();
    let own = robot.limits.limit(if k == 2 { 3 } else { k });
    let ok = |q: f64| {
        let mut a = home;
        a[k] = q;
        robot.check_limits(a.joints()).is_ok()
    };
    let n = 2000;
    let step = (own[1] - own[0]) / n as f64;
    let inside: Vec<f64> = (0..=n).map(|i| own[0] + step * i as f64).filter(|q| ok(*q)).collect();
    Some([*inside.first()?, *inside.last()?])
}

/// The largest reference speed (at the motor's shaft) keeping coordinate `k` under `fraction` of
/// its speed limit.
pub fn speed_cap(robot: &Robot, k: usize, fraction: f64) -> f64 {
    robot.motion.max_speed_deg_s[k].to_radians() * robot.motor.gear_ratio[k] * fraction
}

/// Where a step in direction `sign` starts (degrees of coordinate `k`) and the most it may travel
/// before the joint must stop: it starts near the end of its travel opposite to the step, and
/// stops while it can still brake at its acceleration limit from `speed_limit` (°/s) short of the
/// other end.
pub fn start_and_stop(robot: &Robot, k: usize, sign: f64, speed_limit: f64) -> Result<(f64, f64), String> {
    let [lo, hi] = travel(robot, k).ok_or("no travel for the joint with the others at HOME")?;
    let margin = 0.02 * (hi - lo);
    let braking = speed_limit * speed_limit / (2.0 * robot.motion.max_accel_deg_s2[k]);
    let (start, stop) =
        if sign >= 0.0 { (lo + margin, hi - margin - braking) } else { (hi - margin, lo + margin + braking) };
    if (stop - start) * sign <= 0.0 {
        return Err("the joint's travel is too short for this step: lower the voltage or speed".into());
    }
    Ok((start, stop))
}

/// A trapezoid from `a` to `b` (degrees) at `v` °/s and `acc` °/s²: position and speed at `t`.
fn ramp(a: f64, b: f64, v: f64, acc: f64, t: f64) -> (f64, f64) {
    let d = (b - a).abs();
    let s = (b - a).signum();
    let ta = (v / acc).min((d / acc).sqrt());
    let vp = acc * ta;
    let tc = if vp > 0.0 { (d - vp * ta) / vp } else { 0.0 };
    let (p, w) = if t < ta {
        (0.5 * acc * t * t, acc * t)
    } else if t < ta + tc {
        (0.5 * acc * ta * ta + vp * (t - ta), vp)
    } else if t < 2.0 * ta + tc {
        let r = 2.0 * ta + tc - t;
        (d - 0.5 * acc * r * r, acc * r)
    } else {
        (d, 0.0)
    };
    (a + s * p, s * w)
}

/// Runs an experiment on the twin: the arm at HOME, the tested joint brought to the start of its
/// travel by its controller, settled, then stepped while the others are held by theirs.
pub fn on_twin(robot: &Robot, test: &Test) -> Result<Response, String> {
    let k = test.joint;
    if k > 2 {
        return Err(format!("there is no motor {}: joints are 1, 2 and 3 (the motors of j1, j2 and φ)", k + 1));
    }
    let mut arm = Arm::build(robot)?;
    let design = pi_design(robot);
    let gear = robot.motor.gear_ratio;
    let kp = robot.controller.position_gain_per_s;
    let mut ctl = [0, 1, 2].map(|j| JointController::new(design, kp, gear[j]));
    let per = steps_per_period(robot);
    let dt = 1.0 / robot.twin.physics_hz;
    let sign = match test.drive {
        Drive::Volts(v) => v.signum(),
        Drive::Speed(w) => w.signum(),
    };
    let limit = robot.motion.max_speed_deg_s[k];
    let (start, stop) = start_and_stop(robot, k, sign, limit)?;
    let home = robot.home.joints_deg.actuated();
    let (v, acc) = (limit / 2.0, robot.motion.max_accel_deg_s2[k] / 2.0);
    let approach = {
        let d = (start - home[k]).abs();
        2.0 * (v / acc) + d / v + 0.5
    };
    let mut volts = [0.0; 3];
    let mut step = 0usize;
    // Bring the joint to the start and let it settle, everything under position control.
    while (step as f64) * dt < approach {
        if step.is_multiple_of(per) {
            let c = arm.coordinates();
            let (p, w) = ramp(home[k], start, v, acc, step as f64 * dt);
            for j in 0..3 {
                let sp = if j == k {
                    Setpoint { position: p.to_radians(), speed: w.to_radians() }
                } else {
                    Setpoint { position: home[j].to_radians(), speed: 0.0 }
                };
                volts[j] = ctl[j].step(sp, c.position[j], c.speed[j]);
            }
        }
        arm.drive(volts);
        arm.step();
        step += 1;
    }
    let mut pi = VelocityPi::new(design);
    let mut samples = Vec::new();
    let mut cut_short = None;
    let mut n = 0usize;
    while (n as f64) * dt <= test.duration_s {
        let c = arm.coordinates();
        if (c.position[k].to_degrees() - stop) * sign >= 0.0 {
            cut_short = Some(format!(
                "the step ended after {:.2} s: the joint reached the end of its travel ({:.1}°)",
                n as f64 * dt,
                stop
            ));
            break;
        }
        if n.is_multiple_of(per) {
            for j in 0..3 {
                if j != k {
                    let sp = Setpoint { position: home[j].to_radians(), speed: 0.0 };
                    volts[j] = ctl[j].step(sp, c.position[j], c.speed[j]);
                }
            }
            volts[k] = match test.drive {
                Drive::Volts(u) => u,
                Drive::Speed(w) => pi.step(w, gear[k] * c.speed[k]),
            };
        }
        let out = arm.drive(volts);
        samples.push(Sample {
            t: n as f64 * dt,
            speed: gear[k] * c.speed[k],
            position: c.position[k],
            volts: out[k].u,
            amps: Some(out[k].i),
        });
        arm.step();
        n += 1;
    }
    Ok(Response { test: *test, samples, cut_short, capped: None, backend: "twin".into() })
}

/// The actuated coordinates of HOME, in degrees.
pub fn home_actuated(robot: &Robot) -> Actuated {
    robot.home.joints_deg.actuated()
}
