//! The joint controller: the dissertation's velocity PI with feed-forward (its §4.1), discretised
//! by Tustin, under a position loop that follows the plan. The twin and the firmware run this
//! same code.
//!
//! Velocity loop (per motor, at the motor's output shaft):
//! `u = PI(ω_ref − ω) + ff·ω_ref`, saturated to ±u_max, with
//! `PI(s) = (b1·s + b0) / (a1·s)` — Tustin at the controller's rate gives
//! `PI(z) = (c0·z + c1) / (z − 1)`, i.e. `x[n] = x[n−1] + c0·e[n] + c1·e[n−1]`.
//! The integrator does not wind up: while the output is saturated, an error that would push it
//! further into saturation is not integrated.
//!
//! Position loop (ours): `ω_ref = gear·(q̇_plan + kp·(q_plan − q))`, the plan's speed as
//! feed-forward, so the velocity loop only corrects the residual error.

/// The continuous-time design of the velocity controller and its rate, as in the robot
/// description's `[controller]` section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiDesign {
    pub b1: f64,
    pub b0: f64,
    pub a1: f64,
    pub feedforward: f64,
    pub rate_hz: f64,
    /// Output saturation (the supply voltage).
    pub u_max: f64,
}

/// The discrete velocity PI with feed-forward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityPi {
    /// Coefficients of `(c0·z + c1) / (z − 1)`.
    pub c0: f64,
    pub c1: f64,
    pub feedforward: f64,
    pub u_max: f64,
    state: f64,
    last_error: f64,
}

impl VelocityPi {
    /// Tustin's discretisation of `(b1·s + b0) / (a1·s)` at `rate_hz`.
    pub fn new(d: PiDesign) -> VelocityPi {
        let t = 1.0 / d.rate_hz;
        let kp = d.b1 / d.a1;
        let ki_half = d.b0 / d.a1 * t / 2.0;
        VelocityPi {
            c0: kp + ki_half,
            c1: ki_half - kp,
            feedforward: d.feedforward,
            u_max: d.u_max,
            state: 0.0,
            last_error: 0.0,
        }
    }

    /// One controller period: the voltage for a speed reference and a measured speed (rad/s).
    pub fn step(&mut self, w_ref: f64, w: f64) -> f64 {
        let e = w_ref - w;
        let next = self.state + self.c0 * e + self.c1 * self.last_error;
        let ff = self.feedforward * w_ref;
        let u = next + ff;
        // Conditional integration: hold the state when saturated and the error pushes outward.
        let saturated_high = u > self.u_max && next > self.state;
        let saturated_low = u < -self.u_max && next < self.state;
        if !(saturated_high || saturated_low) {
            self.state = next;
        }
        self.last_error = e;
        clamp(self.state + ff, self.u_max)
    }

    pub fn reset(&mut self) {
        self.state = 0.0;
        self.last_error = 0.0;
    }
}

fn clamp(v: f64, m: f64) -> f64 {
    if v > m {
        m
    } else if v < -m {
        -m
    } else {
        v
    }
}

/// One actuated coordinate: a position loop over the velocity PI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointController {
    pub pi: VelocityPi,
    /// Position gain, 1/s.
    pub kp: f64,
    /// Motor turns per coordinate turn.
    pub gear: f64,
}

/// A setpoint of the plan for one coordinate, in radians and radians per second.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Setpoint {
    pub position: f64,
    pub speed: f64,
}

impl JointController {
    pub fn new(design: PiDesign, kp: f64, gear: f64) -> JointController {
        JointController { pi: VelocityPi::new(design), kp, gear }
    }

    /// The motor voltage for a setpoint, given the coordinate's measured position and speed
    /// (radians, radians per second, at the coordinate — the motor turns `gear` times faster).
    pub fn step(&mut self, sp: Setpoint, position: f64, speed: f64) -> f64 {
        let w_ref = self.gear * (sp.speed + self.kp * (sp.position - position));
        self.pi.step(w_ref, self.gear * speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub const DISSERTATION: PiDesign =
        PiDesign { b1: 0.1067, b0: 1.355, a1: 0.07874, feedforward: 0.47418, rate_hz: 30.0, u_max: 5.0 };

    #[test]
    fn tustin_coefficients_match_eq_4_3() {
        let pi = VelocityPi::new(DISSERTATION);
        // The dissertation rounds to 1.639 and −1.071; Tustin gives 1.6419 and −1.0683.
        assert!((pi.c0 - 1.639).abs() / 1.639 < 0.005, "{}", pi.c0);
        assert!((pi.c1 + 1.071).abs() / 1.071 < 0.005, "{}", pi.c1);
        assert!((pi.c0 - 1.6419).abs() < 1e-4 && (pi.c1 + 1.0683).abs() < 1e-4);
    }

    #[test]
    fn the_output_saturates_and_does_not_wind_up() {
        let mut pi = VelocityPi::new(DISSERTATION);
        for _ in 0..300 {
            assert!(pi.step(100.0, 0.0) <= 5.0);
        }
        // After a long saturation, a reversed error brings the output down at once.
        let u = pi.step(-1.0, 0.0);
        assert!(u < 5.0, "{u}");
    }
}
