//! Forward and inverse kinematics of the arm (robot.md; dissertation §3.2 and eqs. 4.4–4.9), in
//! closed form: the fast path. [`crate::dh`] gives the same chain as a product of DH transforms,
//! the reference the closed form is tested against. Angles in degrees, lengths in millimetres.

use crate::coords::Joints;
use crate::limits::{LimitBreak, Limits, LIMIT_TOLERANCE_DEG};
use crate::math::{acos, atan2, cos, sin, sqrt};
use core::fmt;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A TCP position (x, y, z) in millimetres.
pub type Point = [f64; 3];

/// The inverse kinematics' branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "lowercase"))]
pub enum Elbow {
    /// j3 < 0: the elbow above the line from shoulder to wrist.
    Up,
    Down,
}

/// The arm's lengths (mm) and IK branch: the DH parameters d1, d2, d3 and the tool offset from
/// the wrist pin, fixed in the base-parallel frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Geometry {
    /// Shoulder axis above the base plane.
    pub d1_mm: f64,
    /// Upper arm.
    pub d2_mm: f64,
    /// Forearm.
    pub d3_mm: f64,
    /// TCP ahead of the wrist pin, radially.
    pub tool_dx_mm: f64,
    /// TCP above the wrist pin.
    pub tool_dz_mm: f64,
    pub elbow: Elbow,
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
    #[inline]
    pub fn is_limit(&self) -> bool {
        matches!(self, IkError::Limit(_))
    }
}

impl fmt::Display for IkError {
    #[inline]
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IkError::TooFar { by_mm } => write!(f, "too far: {by_mm:.2} mm beyond the arm's reach"),
            IkError::TooClose { by_mm } => write!(f, "too close: {by_mm:.2} mm inside the folded arm's reach"),
            IkError::Limit(b) => write!(f, "{b}"),
            IkError::NotFinite => f.write_str("the point is not a finite position"),
        }
    }
}

#[cfg(feature = "std")]
impl IkError {
    #[inline]
    pub fn describe(&self) -> std::string::String {
        std::format!("{self}")
    }
}

impl Geometry {
    /// Forward kinematics: the TCP position of joint angles (any angles, limits or not).
    #[inline]
    pub fn fk(&self, q: Joints) -> Point {
        let a = q.actuated();
        let (j1, j2, phi) = (a.j1.to_radians(), a.j2.to_radians(), a.phi.to_radians());
        let r = self.d2_mm * cos(j2) + self.d3_mm * cos(phi) + self.tool_dx_mm;
        let z = self.d1_mm + self.d2_mm * sin(j2) + self.d3_mm * sin(phi) + self.tool_dz_mm;
        [r * cos(j1), r * sin(j1), z]
    }

    /// The TCP's pose: at [`Geometry::fk`], its axes the base's turned by j1 about z (the
    /// parallelograms keep the tool level).
    #[inline]
    pub fn tool_pose(&self, q: Joints) -> Isometry3<f64> {
        let p = self.fk(q);
        Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q.j1.to_radians()),
        )
    }

    /// Inverse kinematics on the wrist point with the description's elbow branch, ignoring limits.
    #[inline]
    pub fn ik_unlimited(&self, p: Point) -> Result<Joints, IkError> {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(IkError::NotFinite);
        }
        let j1 = atan2(p[1], p[0]);
        let rw = sqrt(p[0] * p[0] + p[1] * p[1]) - self.tool_dx_mm;
        let zw = p[2] - self.d1_mm - self.tool_dz_mm;
        let d2 = rw * rw + zw * zw;
        let (a, b) = (self.d2_mm, self.d3_mm);
        let c = (d2 - a * a - b * b) / (2.0 * a * b);
        let dist = sqrt(d2);
        if c > 1.0 {
            return Err(IkError::TooFar { by_mm: dist - (a + b) });
        }
        if c < -1.0 {
            return Err(IkError::TooClose { by_mm: (a - b).abs() - dist });
        }
        let elbow = acos(c);
        let j3 = if self.elbow == Elbow::Up { -elbow } else { elbow };
        let j2 = atan2(zw, rw) + atan2(b * sin(-j3), a + b * cos(j3));
        Ok(Joints::new(j1.to_degrees(), j2.to_degrees(), j3.to_degrees()))
    }

    /// Inverse kinematics: the joint angles that put the TCP at `p`, within every limit.
    #[inline]
    pub fn ik(&self, limits: &Limits, p: Point) -> Result<Joints, IkError> {
        let q = self.ik_unlimited(p)?;
        limits.check(q, LIMIT_TOLERANCE_DEG).map_err(IkError::Limit)?;
        Ok(q)
    }
}

/// A fast, exact test of "IK succeeds" for checking many points along a path: the same
/// geometry as [`Geometry::ik`] in complex-number form, comparing directions with the limits'
/// directions instead of computing angles (no atan2 or acos). A point within 1e-6° of a
/// limit is decided by the full IK.
pub struct ReachCheck<'r> {
    geometry: &'r Geometry,
    limits: &'r Limits,
    /// (cos, sin) of each limit: j1, j2, φ, lower then upper.
    dirs: [[(f64, f64); 2]; 3],
    /// The range of the elbow's cosine c = cos(j3) that keeps j3 within its limits.
    c_range: [f64; 2],
    /// Whether the fast form applies to these limits at all (see `usable`).
    usable: bool,
    /// The wrist distances from the shoulder where the arm is stretched, folded, or j3 at a
    /// limit: circles of the wrist plane that [`ReachCheck::clearance`] keeps away from.
    radii: [f64; 4],
    /// Whether [`ReachCheck::clearance`] may answer (the fast form is usable and every angular
    /// range lies within (−180°, 180°), where the IK's angles and their directions agree).
    clearance_usable: bool,
}

/// sin(1e-6°): the margin below which the full IK decides.
const MARGIN: f64 = 1.745_329e-8;

impl<'r> ReachCheck<'r> {
    #[inline]
    pub fn new(geometry: &'r Geometry, limits: &'r Limits) -> Self {
        let dir = |deg: f64| (cos(deg.to_radians()), sin(deg.to_radians()));
        let l = limits;
        let dirs = [
            [dir(l.j1_deg[0]), dir(l.j1_deg[1])],
            [dir(l.j2_deg[0]), dir(l.j2_deg[1])],
            [dir(l.phi_deg[0]), dir(l.phi_deg[1])],
        ];
        // j3 = -acos(c) (elbow up) or acos(c): c = cos(j3) either way, and cos is monotonic on
        // the limit range when it does not cross 0° (checked in `usable`).
        let (a, b) = (cos(l.j3_deg[0].to_radians()), cos(l.j3_deg[1].to_radians()));
        let c_range = [a.min(b), a.max(b)];
        let (d2, d3) = (geometry.d2_mm, geometry.d3_mm);
        let radius = |c: f64| sqrt((d2 * d2 + d3 * d3 + 2.0 * d2 * d3 * c.clamp(-1.0, 1.0)).max(0.0));
        let radii = [d2 + d3, (d2 - d3).abs(), radius(c_range[0]), radius(c_range[1])];
        let mut check = ReachCheck { geometry, limits, dirs, c_range, usable: false, radii, clearance_usable: false };
        check.usable = check.usable();
        let within_half_turn = |r: [f64; 2]| r[0] > -180.0 && r[1] < 180.0;
        check.clearance_usable = check.usable
            && within_half_turn(l.j1_deg)
            && within_half_turn(l.j2_deg)
            && within_half_turn(l.phi_deg)
            && [d2, d3, geometry.tool_dx_mm, geometry.tool_dz_mm, geometry.d1_mm].iter().all(|v| v.is_finite());
        check
    }

    /// The fast form holds when each angular range is narrower than 180° and j3's range lies on
    /// the side of 0° its elbow branch uses; otherwise every point goes to the full IK.
    #[inline]
    fn usable(&self) -> bool {
        let l = self.limits;
        let narrow = |r: [f64; 2]| r[1] - r[0] < 179.0;
        let j3_side = match self.geometry.elbow {
            Elbow::Up => l.j3_deg[1] <= 0.0 && l.j3_deg[0] >= -180.0,
            Elbow::Down => l.j3_deg[0] >= 0.0 && l.j3_deg[1] <= 180.0,
        };
        narrow(l.j1_deg) && narrow(l.j2_deg) && narrow(l.phi_deg) && j3_side
    }

    /// Whether the direction (x, y) lies between limit directions `k`, with a margin:
    /// Some(answer), or None when too close to call.
    #[inline]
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

    /// Exactly `geometry.ik(limits, p).is_ok()`, faster.
    #[inline]
    pub fn reachable(&self, p: Point) -> bool {
        match self.fast(p) {
            Some(answer) => answer,
            None => self.geometry.ik(self.limits, p).is_ok(),
        }
    }

    /// A distance (mm) such that every point closer than it to `p` is reachable (nominal limits,
    /// so the IK's tolerance only adds room); 0 when `p` is not clearly reachable.
    ///
    /// Why it holds: p ↦ (j1's direction, wrist point w = (r − tool_dx, z − d1 − tool_dz)) moves
    /// each part by at most as far as p moves. j1's limits make a wedge narrower than 180°, the
    /// intersection of two half-spaces through the z axis, whose signed distances are exact. In
    /// the wrist plane, w = d2·e(j2) + d3·e(φ) maps the limits' polygon of (j2, φ) (with j3 =
    /// φ − j2 on the elbow's side of 0°) one-to-one onto the reachable region, so that region's
    /// boundary lies on the images of the polygon's edges: circles of radius d3 about d2·e(j2
    /// limit), of radius d2 about d3·e(φ limit), and about the shoulder at the stretched, folded
    /// and j3-limit radii. The distance to the nearest such full circle bounds the distance to
    /// the boundary from below.
    #[inline]
    pub fn clearance(&self, p: Point) -> f64 {
        if !self.clearance_usable || self.fast(p) != Some(true) {
            return 0.0;
        }
        let g = self.geometry;
        let [(lc, ls), (hc, hs)] = self.dirs[0];
        let mut m = (lc * p[1] - ls * p[0]).min(p[0] * hs - p[1] * hc);
        let rw = sqrt(p[0] * p[0] + p[1] * p[1]) - g.tool_dx_mm;
        let zw = p[2] - g.d1_mm - g.tool_dz_mm;
        let (a, b) = (g.d2_mm, g.d3_mm);
        let rho = sqrt(rw * rw + zw * zw);
        for r in self.radii {
            m = m.min((rho - r).abs());
        }
        let circle = |cx: f64, cz: f64, r: f64| (sqrt((rw - cx) * (rw - cx) + (zw - cz) * (zw - cz)) - r).abs();
        for (c, s) in self.dirs[1] {
            m = m.min(circle(a * c, a * s, b));
        }
        for (c, s) in self.dirs[2] {
            m = m.min(circle(b * c, b * s, a));
        }
        // Rounding in the sums above and in the caller's path points is far below a micrometre.
        if m.is_finite() {
            (m - 1e-6).max(0.0)
        } else {
            0.0
        }
    }

    #[inline]
    fn fast(&self, p: Point) -> Option<bool> {
        if !self.usable || !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        let g = self.geometry;
        if !self.within(0, p[0], p[1])? {
            return Some(false);
        }
        let rw = sqrt(p[0] * p[0] + p[1] * p[1]) - g.tool_dx_mm;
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
        let s = sqrt(1.0 - c * c);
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
    use crate::builtin::EEZYBOT_MK2;

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn reference_values_of_robot_md() {
        let (g, l) = (EEZYBOT_MK2.geometry, EEZYBOT_MK2.limits);
        assert!(close(g.fk(Joints::new(0.0, 90.0, -90.0)), [234.0, 0.0, 227.0], 5e-4));
        assert!(close(g.fk(Joints::new(0.0, 70.0, -100.0)), [260.478, 0.0, 145.359], 5e-4));
        assert!(close(g.fk(Joints::new(20.0, 80.0, -90.0)), [239.818, 87.287, 199.423], 5e-4));
        let q = g.ik(&l, [240.0, 85.0, 200.0]).unwrap();
        assert!(close(q.to_array(), [19.50, 80.29, -90.11], 0.005), "{q:?}");
    }

    #[test]
    fn refusals_say_why() {
        let (g, l) = (EEZYBOT_MK2.geometry, EEZYBOT_MK2.limits);
        assert!(matches!(g.ik(&l, [500.0, 0.0, 100.0]), Err(IkError::TooFar { .. })));
        assert!(matches!(g.ik(&l, [87.0, 0.0, 92.0]), Err(IkError::TooClose { .. })));
        // Below the reachable floor there is a solution, but it breaks a limit.
        match g.ik(&l, [200.0, 0.0, 20.0]) {
            Err(IkError::Limit(b)) => assert!(b.by > 0.0),
            other => panic!("{other:?}"),
        }
        // Turned too far: j1 = 60°.
        match g.ik(&l, [125.0, 216.5, 150.0]) {
            Err(IkError::Limit(b)) => assert_eq!(b.coordinate, 0),
            other => panic!("{other:?}"),
        }
    }
}
