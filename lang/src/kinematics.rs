//! Forward and inverse kinematics of the arm (robot.md; dissertation §3.2 and eqs. 4.4–4.9).
//! Angles in degrees, lengths in millimetres.

use crate::robot::{Elbow, Robot};

/// Joint angles (j1, j2, j3) in degrees.
pub type Joints = [f64; 3];
/// A TCP position (x, y, z) in millimetres.
pub type Point = [f64; 3];

/// Limits are inclusive, with this tolerance in degrees.
pub const LIMIT_TOLERANCE_DEG: f64 = 1e-9;

/// The names of the four limited coordinates, in checking order.
pub const LIMIT_NAMES: [&str; 4] = ["j1", "j2", "j3", "φ = j2 + j3"];

/// A broken limit: which coordinate, its value and how far past the limit it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitBreak {
    /// 0: j1, 1: j2, 2: j3, 3: φ.
    pub coordinate: usize,
    pub value: f64,
    pub limit: [f64; 2],
    /// Degrees beyond the nearest limit (positive).
    pub by: f64,
}

impl LimitBreak {
    pub fn describe(&self) -> String {
        let [lo, hi] = self.limit;
        let side = if self.value < lo { "below its minimum" } else { "above its maximum" };
        let by = if self.by >= 0.01 { format!("{:.2}", self.by) } else { format!("{:.2e}", self.by) };
        format!(
            "{} = {:.2}° is {by}° {side} (limits {}° … {}°)",
            LIMIT_NAMES[self.coordinate],
            self.value,
            fmt(lo),
            fmt(hi)
        )
    }
}

fn fmt(v: f64) -> String {
    crate::fmt::number(v)
}

/// Why a point has no joint solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkError {
    /// The wrist point is farther from the shoulder than the arm reaches (E300).
    TooFar { by_mm: f64 },
    /// The wrist point is closer to the shoulder than the folded arm allows (E300).
    TooClose { by_mm: f64 },
    /// A solution exists but breaks a limit (E301).
    Limit(LimitBreak),
    /// The coordinates are not finite numbers.
    NotFinite,
}

impl IkError {
    pub fn is_limit(&self) -> bool {
        matches!(self, IkError::Limit(_))
    }

    pub fn describe(&self) -> String {
        match self {
            IkError::TooFar { by_mm } => format!("too far: {by_mm:.2} mm beyond the arm's reach"),
            IkError::TooClose { by_mm } => format!("too close: {by_mm:.2} mm inside the folded arm's reach"),
            IkError::Limit(b) => b.describe(),
            IkError::NotFinite => "the point is not a finite position".into(),
        }
    }
}

impl Robot {
    /// Forward kinematics: the TCP position of joint angles (any angles, limits or not).
    pub fn fk(&self, q: Joints) -> Point {
        let g = &self.geometry;
        let (j1, j2, phi) = (q[0].to_radians(), q[1].to_radians(), (q[1] + q[2]).to_radians());
        let r = g.d2_mm * j2.cos() + g.d3_mm * phi.cos() + g.tool_dx_mm;
        let z = g.d1_mm + g.d2_mm * j2.sin() + g.d3_mm * phi.sin() + g.tool_dz_mm;
        [r * j1.cos(), r * j1.sin(), z]
    }

    /// The first limit the angles break, if any (j1, j2, j3, then φ).
    pub fn check_limits(&self, q: Joints) -> Result<(), LimitBreak> {
        let values = [q[0], q[1], q[2], q[1] + q[2]];
        for (k, v) in values.into_iter().enumerate() {
            let [lo, hi] = self.limit(k);
            let by = if v < lo - LIMIT_TOLERANCE_DEG {
                lo - v
            } else if v > hi + LIMIT_TOLERANCE_DEG {
                v - hi
            } else {
                continue;
            };
            return Err(LimitBreak { coordinate: k, value: v, limit: [lo, hi], by });
        }
        Ok(())
    }

    /// Inverse kinematics on the wrist point with the description's elbow branch, ignoring limits.
    pub fn ik_unlimited(&self, p: Point) -> Result<Joints, IkError> {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(IkError::NotFinite);
        }
        let g = &self.geometry;
        let j1 = p[1].atan2(p[0]);
        let rw = (p[0] * p[0] + p[1] * p[1]).sqrt() - g.tool_dx_mm;
        let zw = p[2] - g.d1_mm - g.tool_dz_mm;
        let d2 = rw * rw + zw * zw;
        let (a, b) = (g.d2_mm, g.d3_mm);
        let c = (d2 - a * a - b * b) / (2.0 * a * b);
        let dist = d2.sqrt();
        if c > 1.0 {
            return Err(IkError::TooFar { by_mm: dist - (a + b) });
        }
        if c < -1.0 {
            return Err(IkError::TooClose { by_mm: (a - b).abs() - dist });
        }
        let elbow = c.acos();
        let j3 = if g.elbow == Elbow::Up { -elbow } else { elbow };
        let j2 = zw.atan2(rw) + (b * (-j3).sin()).atan2(a + b * j3.cos());
        Ok([j1.to_degrees(), j2.to_degrees(), j3.to_degrees()])
    }

    /// Inverse kinematics: the joint angles that put the TCP at `p`, within every limit.
    pub fn ik(&self, p: Point) -> Result<Joints, IkError> {
        let q = self.ik_unlimited(p)?;
        self.check_limits(q).map_err(IkError::Limit)?;
        Ok(q)
    }

    /// FK of HOME.
    pub fn home_point(&self) -> Point {
        self.fk(self.home.joints_deg)
    }
}

/// A fast, exact test of "IK succeeds" for checking many points along a path: the same
/// geometry as [`Robot::ik`] in complex-number form, comparing directions with the limits'
/// directions instead of computing angles (no atan2 or acos). A point within 1e-6° of a
/// limit is decided by the full IK.
pub struct ReachCheck<'r> {
    robot: &'r Robot,
    /// (cos, sin) of each limit: j1, j2, φ, lower then upper.
    dirs: [[(f64, f64); 2]; 3],
    /// The range of the elbow's cosine c = cos(j3) that keeps j3 within its limits.
    c_range: [f64; 2],
    /// Whether the fast form applies to this robot's limits at all (see `usable`).
    usable: bool,
}

/// sin(1e-6°): the margin below which the full IK decides.
const MARGIN: f64 = 1.745_329e-8;

impl<'r> ReachCheck<'r> {
    pub fn new(robot: &'r Robot) -> Self {
        let dir = |deg: f64| (deg.to_radians().cos(), deg.to_radians().sin());
        let l = &robot.limits;
        let dirs = [
            [dir(l.j1_deg[0]), dir(l.j1_deg[1])],
            [dir(l.j2_deg[0]), dir(l.j2_deg[1])],
            [dir(l.phi_deg[0]), dir(l.phi_deg[1])],
        ];
        // j3 = -acos(c) (elbow up) or acos(c): c = cos(j3) either way, and cos is monotonic on
        // the limit range when it does not cross 0° (checked in `usable`).
        let (a, b) = (l.j3_deg[0].to_radians().cos(), l.j3_deg[1].to_radians().cos());
        let mut check = ReachCheck { robot, dirs, c_range: [a.min(b), a.max(b)], usable: false };
        check.usable = check.usable();
        check
    }

    /// The fast form holds when each angular range is narrower than 180° and j3's range lies on
    /// the side of 0° its elbow branch uses; otherwise every point goes to the full IK.
    fn usable(&self) -> bool {
        let l = &self.robot.limits;
        let narrow = |r: [f64; 2]| r[1] - r[0] < 179.0;
        let j3_side = match self.robot.geometry.elbow {
            Elbow::Up => l.j3_deg[1] <= 0.0 && l.j3_deg[0] >= -180.0,
            Elbow::Down => l.j3_deg[0] >= 0.0 && l.j3_deg[1] <= 180.0,
        };
        narrow(l.j1_deg) && narrow(l.j2_deg) && narrow(l.phi_deg) && j3_side
    }

    /// Whether the direction (x, y) lies between limit directions `k`, with a margin:
    /// Some(answer), or None when too close to call.
    fn within(&self, k: usize, x: f64, y: f64) -> Option<bool> {
        let n2 = x * x + y * y;
        if n2 == 0.0 {
            return None;
        }
        let [(lc, ls), (hc, hs)] = self.dirs[k];
        // sin(θ − lo)·n and sin(hi − θ)·n, compared with the margin without a square root.
        let after_lo = lc * y - ls * x;
        let before_hi = x * hs - y * hc;
        let m2 = MARGIN * MARGIN * n2;
        let clearly = |v: f64| v * v > m2;
        if after_lo > 0.0 && before_hi > 0.0 && clearly(after_lo) && clearly(before_hi) {
            Some(true)
        } else if (after_lo < 0.0 && clearly(after_lo)) || (before_hi < 0.0 && clearly(before_hi)) {
            Some(false)
        } else {
            None
        }
    }

    /// Exactly `robot.ik(p).is_ok()`, faster.
    pub fn reachable(&self, p: Point) -> bool {
        match self.fast(p) {
            Some(answer) => answer,
            None => self.robot.ik(p).is_ok(),
        }
    }

    fn fast(&self, p: Point) -> Option<bool> {
        if !self.usable || !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        let g = &self.robot.geometry;
        if !self.within(0, p[0], p[1])? {
            return Some(false);
        }
        let rw = (p[0] * p[0] + p[1] * p[1]).sqrt() - g.tool_dx_mm;
        let zw = p[2] - g.d1_mm - g.tool_dz_mm;
        let (a, b) = (g.d2_mm, g.d3_mm);
        let c = (rw * rw + zw * zw - a * a - b * b) / (2.0 * a * b);
        if !(-1.0 + 1e-12..=1.0 - 1e-12).contains(&c) {
            return None; // out of reach, or at full stretch: let the full IK say
        }
        let [clo, chi] = self.c_range;
        if c < clo - 1e-12 || c > chi + 1e-12 {
            return Some(false);
        }
        if c < clo + 1e-12 || c > chi - 1e-12 {
            return None;
        }
        let s = (1.0 - c * c).sqrt();
        let sb = if g.elbow == Elbow::Up { b * s } else { -b * s };
        // j2 = arg((rw + i zw)(a + b c + i sb)).
        let (er, ei) = (a + b * c, sb);
        let (pr, pi) = (rw * er - zw * ei, rw * ei + zw * er);
        if !self.within(1, pr, pi)? {
            return Some(false);
        }
        // φ = j2 + j3: rotate by j3 = ∓ acos(c).
        let sj3 = if g.elbow == Elbow::Up { -s } else { s };
        let (qr, qi) = (pr * c - pi * sj3, pr * sj3 + pi * c);
        self.within(2, qr, qi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn reference_values_of_robot_md() {
        let r = Robot::default_robot();
        assert!(close(r.fk([0.0, 90.0, -90.0]), [234.0, 0.0, 227.0], 5e-4));
        assert!(close(r.fk([0.0, 70.0, -100.0]), [260.478, 0.0, 145.359], 5e-4));
        assert!(close(r.fk([20.0, 80.0, -90.0]), [239.818, 87.287, 199.423], 5e-4));
        let q = r.ik([240.0, 85.0, 200.0]).unwrap();
        assert!(close(q, [19.50, 80.29, -90.11], 0.005), "{q:?}");
    }

    #[test]
    fn refusals_say_why() {
        let r = Robot::default_robot();
        assert!(matches!(r.ik([500.0, 0.0, 100.0]), Err(IkError::TooFar { .. })));
        assert!(matches!(r.ik([87.0, 0.0, 92.0]), Err(IkError::TooClose { .. })));
        // Below the reachable floor there is a solution, but it breaks a limit.
        match r.ik([200.0, 0.0, 20.0]) {
            Err(IkError::Limit(b)) => assert!(b.by > 0.0),
            other => panic!("{other:?}"),
        }
        // Turned too far: j1 = 60°.
        match r.ik([125.0, 216.5, 150.0]) {
            Err(IkError::Limit(b)) => assert_eq!(b.coordinate, 0),
            other => panic!("{other:?}"),
        }
    }
}
