//! The servo's DC motor, as identified in the dissertation (§3.3, eq. 3.11), at the servo's
//! output shaft: no inductance, `K_e = K_M = K`,
//! `J·dω/dt = K·i − B·ω − T_Q·sign(ω) − τ_load` with `i = (u − K·ω) / R`,
//! the supply saturating `u` at ±u_max and a current limit. Coulomb friction `T_Q` opposes the
//! motion, and holds the shaft still while the driving torque is smaller (as SimTwo does).
//!
//! Also what the identified motor predicts at steady state and for a step — the bounds of the
//! firmware's motor test, the fastest shaft speed, the model figures an experiment is compared
//! with — shared by the twin's rig (which hands the bounds to the firmware's loop) and the
//! experiments.

use armc_fw_core::machine::test_mode::TEST_SPEED_FRACTION;
use armc_robot::description::Motor;
use armc_robot::Robot;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorModel {
    pub r: f64,
    pub k: f64,
    pub b: f64,
    pub tq: f64,
    pub j: f64,
    pub u_max: f64,
    pub i_max: f64,
}

/// What the motor does in one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MotorOutput {
    /// The voltage applied after saturation.
    pub u: f64,
    /// The winding current.
    pub i: f64,
    /// The torque on the shaft after friction (N·m).
    pub torque: f64,
}

impl MotorModel {
    pub fn from_description(m: &Motor) -> MotorModel {
        MotorModel {
            r: m.resistance_ohm,
            k: m.back_emf_v_s_rad,
            b: m.viscous_friction,
            tq: m.coulomb_friction_nm,
            j: m.inertia_kg_m2,
            u_max: m.supply_v,
            i_max: m.current_limit_a,
        }
    }

    /// The electrical side at shaft speed `w`: saturated voltage, current, and the torque after
    /// viscous and Coulomb friction, given the load torque the shaft sees (for stiction).
    pub fn torque(&self, u: f64, w: f64, load: f64) -> MotorOutput {
        let u = u.clamp(-self.u_max, self.u_max);
        let i = ((u - self.k * w) / self.r).clamp(-self.i_max, self.i_max);
        let drive = self.k * i - self.b * w;
        let torque = if w.abs() > 1e-9 {
            drive - self.tq * w.signum()
        } else if (drive - load).abs() <= self.tq {
            load // stuck: friction balances whatever else acts
        } else {
            drive - self.tq * (drive - load).signum()
        };
        MotorOutput { u, i, torque }
    }
}

/// A motor on its own, with nothing attached: for identification tests and the plain twin loop.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FreeShaft {
    pub angle: f64,
    pub speed: f64,
}

impl FreeShaft {
    /// Advances by `dt` at voltage `u` (semi-implicit Euler); returns what the motor did.
    pub fn step(&mut self, m: &MotorModel, u: f64, dt: f64) -> MotorOutput {
        let out = m.torque(u, self.speed, 0.0);
        let next = self.speed + out.torque / m.j * dt;
        // Friction cannot reverse the motion within a step: it stops it.
        self.speed = if self.speed != 0.0 && next.signum() != self.speed.signum() && out.u.abs() * m.k < m.tq * m.r {
            0.0
        } else {
            next
        };
        self.angle += self.speed * dt;
        out
    }
}

/// The largest open-loop voltage whose steady speed keeps coordinate `k` under `fraction` of its
/// speed limit, by the identified motor (eq. 3.11 at steady state: `u = R·(B·ω + T_Q)/K + K·ω`).
pub fn volts_cap(robot: &Robot, k: usize, fraction: f64) -> f64 {
    let m = &robot.motor;
    let w = robot.motion.max_speed_deg_s[k].to_radians() * m.gear_ratio[k] * fraction;
    let u = m.resistance_ohm * (m.viscous_friction * w + m.coulomb_friction_nm) / m.back_emf_v_s_rad
        + m.back_emf_v_s_rad * w;
    u.min(m.supply_v)
}

/// The fastest the identified motor turns its shaft at the supply voltage (rad/s): eq. 3.11 at
/// steady state solved for ω at `u = supply_v`. No speed step can ask for more.
pub fn top_speed(robot: &Robot) -> f64 {
    let m = &robot.motor;
    let k = m.back_emf_v_s_rad;
    (m.supply_v - m.resistance_ohm * m.coulomb_friction_nm / k) / (m.resistance_ohm * m.viscous_friction / k + k)
}

/// The largest step voltage of each motor a firmware's motor test allows (its
/// `MotorControl::test_max_volts`): the identified motor's steady speed at it is
/// `TEST_SPEED_FRACTION` of the joint's speed limit.
pub fn test_max_volts(robot: &Robot) -> [f64; 3] {
    [0, 1, 2].map(|k| volts_cap(robot, k, TEST_SPEED_FRACTION))
}

/// The shaft speed (rad/s) the identified motor settles at under a constant `u` (clamped to the
/// supply), its load aside: eq. 3.11 at steady state, zero while Coulomb friction holds it.
pub fn steady_speed(m: &Motor, u: f64) -> f64 {
    let damping = m.viscous_friction + m.back_emf_v_s_rad.powi(2) / m.resistance_ohm;
    let u = u.clamp(-m.supply_v, m.supply_v);
    let drive = (m.back_emf_v_s_rad * u.abs() / m.resistance_ohm - m.coulomb_friction_nm).max(0.0);
    drive / damping * u.signum()
}

/// The identified motor's time constant J/(B + K²/R) (s), its load aside.
pub fn time_constant(m: &Motor) -> f64 {
    let damping = m.viscous_friction + m.back_emf_v_s_rad.powi(2) / m.resistance_ohm;
    m.inertia_kg_m2 / damping
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_robot::Robot;

    fn motor() -> MotorModel {
        MotorModel::from_description(&Robot::default_robot().motor)
    }

    /// Table 3.2 of the dissertation: voltage, current (A), speed (rad/s).
    const TABLE: [(f64, f64, f64); 9] = [
        (1.0, 0.03914, 0.55665),
        (1.5, 0.04290, 0.98467),
        (2.0, 0.04970, 1.38156),
        (2.5, 0.05502, 1.77660),
        (3.0, 0.05765, 2.20709),
        (3.5, 0.06337, 2.61674),
        (4.0, 0.06616, 2.98489),
        (4.5, 0.06962, 3.29374),
        (5.0, 0.07476, 3.70856),
    ];

    /// Least squares for two unknowns: minimise |y − a·x1 − b·x2|; returns (a, b, largest residual).
    fn fit(rows: &[(f64, f64, f64)]) -> (f64, f64, f64) {
        let (mut s11, mut s12, mut s22, mut s1y, mut s2y) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(x1, x2, y) in rows {
            s11 += x1 * x1;
            s12 += x1 * x2;
            s22 += x2 * x2;
            s1y += x1 * y;
            s2y += x2 * y;
        }
        let det = s11 * s22 - s12 * s12;
        let a = (s22 * s1y - s12 * s2y) / det;
        let b = (s11 * s2y - s12 * s1y) / det;
        let worst = rows.iter().map(|&(x1, x2, y)| (y - a * x1 - b * x2).abs()).fold(0.0, f64::max);
        (a, b, worst)
    }

    fn steady_state(m: &MotorModel, u: f64) -> (f64, f64) {
        let mut s = FreeShaft::default();
        let mut out = MotorOutput::default();
        for _ in 0..5000 {
            out = s.step(m, u, 0.001);
        }
        (out.i, s.speed)
    }

    #[test]
    fn steady_states_reproduce_table_3_2_within_the_fits_residuals() {
        let m = motor();
        // The dissertation's own fits (eq. 3.13): u = R·i + K·ω, then K·i = B·ω + T_Q.
        let (r, k, rho) = fit(&TABLE.map(|(u, i, w)| (i, w, u)));
        assert!((r - 7.29).abs() < 0.05 && (k - 1.2).abs() < 0.01, "R = {r}, K = {k}");
        let (b, tq, sigma) = fit(&TABLE.map(|(_, i, w)| (w, 1.0, k * i)));
        assert!((b - 0.0133).abs() < 5e-4 && (tq - 0.0396).abs() < 5e-4, "B = {b}, T_Q = {tq}");
        // A steady state off by (δi, δω) leaves residuals A·(δi, δω) in the two equations, with
        // A = [[R, K], [K, −B]]: allow what the fits' own largest residuals allow, plus a third
        // for the rounding of the published parameters.
        let det = m.r * -m.b - m.k * m.k;
        let di = ((-m.b * rho).abs() + (m.k * sigma).abs()) / det.abs() * 1.33;
        let dw = ((m.k * rho).abs() + (m.r * sigma).abs()) / det.abs() * 1.33;
        for (u, i, w) in TABLE {
            let (mi, mw) = steady_state(&m, u);
            assert!((mi - i).abs() <= di, "{u} V: i = {mi} vs {i} (allowed {di})");
            assert!((mw - w).abs() <= dw, "{u} V: ω = {mw} vs {w} (allowed {dw})");
        }
    }

    #[test]
    fn the_5v_step_matches_the_identified_first_order_model() {
        // H(s) = 9.374 / (s + 12.7): gain 0.738 rad/s/V, time constant 78.7 ms.
        let m = motor();
        let mut s = FreeShaft::default();
        let dt = 0.0001;
        let mut t = 0.0;
        let mut t63 = None;
        let (final_speed, _) = {
            let (_, w) = steady_state(&m, 5.0);
            (w, 0)
        };
        while t < 1.0 {
            s.step(&m, 5.0, dt);
            t += dt;
            if t63.is_none() && s.speed >= 0.632 * final_speed {
                t63 = Some(t);
            }
        }
        let gain = final_speed / 5.0;
        let tau = t63.unwrap();
        assert!((gain - 9.374 / 12.7).abs() / (9.374 / 12.7) < 0.10, "gain {gain}");
        assert!((tau - 1.0 / 12.7).abs() / (1.0 / 12.7) < 0.10, "time constant {tau}");
    }

    #[test]
    fn the_test_voltage_cap_holds_each_motor_at_its_share_of_the_speed_limit() {
        let robot = Robot::default_robot();
        let m = motor();
        let caps = test_max_volts(&robot);
        for (k, &cap) in caps.iter().enumerate() {
            let target = robot.motion.max_speed_deg_s[k].to_radians() * robot.motor.gear_ratio[k] * TEST_SPEED_FRACTION;
            // The free shaft at the cap settles at the target speed, unless the supply runs out first.
            let (_, w) = steady_state(&m, cap);
            if cap < robot.motor.supply_v {
                assert!((w - target).abs() < 1e-3 * target, "motor {k}: {w} rad/s vs {target}");
            } else {
                assert!(w <= target);
            }
            assert_eq!(volts_cap(&robot, k, TEST_SPEED_FRACTION), cap);
            assert!(volts_cap(&robot, k, 0.5 * TEST_SPEED_FRACTION) < cap || cap == robot.motor.supply_v);
        }
    }

    #[test]
    fn the_top_speed_is_the_steady_speed_at_the_supply() {
        let robot = Robot::default_robot();
        let top = top_speed(&robot);
        let (_, w) = steady_state(&motor(), robot.motor.supply_v);
        assert!((w - top).abs() < 1e-3 * top, "{w} vs {top}");
        assert!((steady_speed(&robot.motor, robot.motor.supply_v) - top).abs() < 1e-9 * top);
        // Beyond the supply the motor is no faster; backwards it is as fast.
        assert_eq!(
            steady_speed(&robot.motor, 2.0 * robot.motor.supply_v),
            steady_speed(&robot.motor, robot.motor.supply_v)
        );
        assert_eq!(steady_speed(&robot.motor, -3.0), -steady_speed(&robot.motor, 3.0));
    }

    #[test]
    fn the_steady_speed_and_time_constant_match_the_free_shaft() {
        let robot = Robot::default_robot();
        let m = motor();
        for u in [1.0, 2.5, 5.0] {
            let (_, w) = steady_state(&m, u);
            let model = steady_speed(&robot.motor, u);
            assert!((w - model).abs() < 1e-3 * model, "{u} V: {w} vs {model}");
        }
        // Coulomb friction holds a weak drive: no speed at all.
        assert_eq!(steady_speed(&robot.motor, 0.2), 0.0);
        // With no friction to offset it, the step reaches 63.2 % of its final speed at the time constant.
        let tau = time_constant(&robot.motor);
        let free = MotorModel { tq: 0.0, ..m };
        let (_, end) = steady_state(&free, 5.0);
        let mut s = FreeShaft::default();
        let dt = 1e-5;
        let mut t = 0.0;
        while s.speed < (1.0 - (-1.0f64).exp()) * end {
            s.step(&free, 5.0, dt);
            t += dt;
        }
        assert!((t - tau).abs() < 0.01 * tau, "{t} s vs {tau} s");
    }

    #[test]
    fn coulomb_friction_holds_a_weak_drive_still() {
        let m = motor();
        let mut s = FreeShaft::default();
        for _ in 0..1000 {
            s.step(&m, 0.2, 0.001); // K·u/R = 0.033 N·m < T_Q
        }
        assert_eq!(s.speed, 0.0);
        let out = m.torque(100.0, 0.0, 0.0);
        assert_eq!(out.u, 5.0);
        assert!(out.i <= m.i_max);
    }
}
