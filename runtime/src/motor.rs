//! The servo's DC motor, as identified in the dissertation (§3.3, eq. 3.11), at the servo's
//! output shaft: no inductance, `K_e = K_M = K`,
//! `J·dω/dt = K·i − B·ω − T_Q·sign(ω) − τ_load` with `i = (u − K·ω) / R`,
//! the supply saturating `u` at ±u_max and a current limit. Coulomb friction `T_Q` opposes the
//! motion, and holds the shaft still while the driving torque is smaller (as SimTwo does).

use armc_robot::description::Motor;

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
