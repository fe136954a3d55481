//! The geometric curves a plan is made of, each with its own path parameter σ ∈ [0, len]:
//! millimetres of TCP arc length for lines and arcs, the fraction of the move for a joint-space
//! line, and for a corner's quintic the parameter its ends were matched in (see [`crate::corner`]).
//! Every curve gives the actuated coordinates as jets of σ (exact derivatives along the path), and
//! the TCP-space curves give the TCP's too.

use crate::jet::{self, Jet};
use armc_robot::geometry::{self, Arc};
use armc_robot::kinematics::Point;
use armc_robot::{Actuated, Robot};

#[derive(Clone, Debug, PartialEq)]
pub enum Curve {
    /// A straight line in actuated space: c0 + (u0 + σ)·d, σ a fraction of the whole move.
    Joint { c0: Actuated, d: Actuated, u0: f64 },
    /// A straight TCP line: p0 + (s0 + σ)·dir, dir a unit vector.
    Line { p0: Point, dir: Point, s0: f64 },
    /// A TCP arc from `s0` mm along it.
    Arc { arc: Arc, s0: f64 },
    /// A quintic polynomial in TCP space, σ its arc length.
    TcpQuintic(Box<ArcQuintic>),
    /// The same in actuated space.
    JointQuintic { coef: [[f64; 6]; 3], scale: f64 },
    /// At rest at one point.
    Rest(Actuated),
}

impl Curve {
    /// Whether the TCP limits apply along this curve (the TCP-space ones).
    pub fn is_tcp(&self) -> bool {
        matches!(self, Curve::Line { .. } | Curve::Arc { .. } | Curve::TcpQuintic(_))
    }

    /// The TCP as jets of σ, for the TCP-space curves.
    pub fn tcp(&self, s: Jet) -> Option<[Jet; 3]> {
        Some(match self {
            Curve::Line { p0, dir, s0 } => {
                let t = s + *s0;
                [0, 1, 2].map(|k| t * dir[k] + p0[k])
            }
            Curve::Arc { arc, s0 } => {
                let ang = (s + *s0) * (1.0 / arc.radius);
                let (c, sn) = (ang.cos(), ang.sin());
                [0, 1, 2].map(|k| c * (arc.radius * arc.u[k]) + sn * (arc.radius * arc.v[k]) + arc.center[k])
            }
            Curve::TcpQuintic(q) => q.at(s),
            Curve::Joint { .. } | Curve::JointQuintic { .. } | Curve::Rest(_) => return None,
        })
    }

    /// The actuated coordinates (degrees) as jets of σ.
    pub fn actuated(&self, robot: &Robot, s: Jet) -> [Jet; 3] {
        match self {
            Curve::Joint { c0, d, u0 } => {
                let u = s + *u0;
                [0, 1, 2].map(|k| u * d[k] + c0[k])
            }
            Curve::JointQuintic { coef, scale } => quintic(coef, s * (1.0 / scale)),
            Curve::Rest(c) => [0, 1, 2].map(|k| Jet::constant(c[k])),
            Curve::Line { .. } | Curve::Arc { .. } | Curve::TcpQuintic(_) => {
                jet::actuated(robot, self.tcp(s).expect("a TCP-space curve"))
            }
        }
    }

    /// The actuated coordinates at σ.
    pub fn actuated_at(&self, robot: &Robot, s: f64) -> Actuated {
        let j = self.actuated(robot, Jet([s, 1.0, 0.0, 0.0]));
        Actuated::new(j[0].value(), j[1].value(), j[2].value())
    }

    /// The TCP at σ (through forward kinematics for the joint-space curves).
    pub fn tcp_at(&self, robot: &Robot, s: f64) -> Point {
        match self.tcp(Jet::constant(s)) {
            Some(p) => p.map(|j| j.value()),
            None => robot.fk(self.actuated_at(robot, s).joints()),
        }
    }
}

/// A quintic with per-axis coefficients at a jet `u` (Horner's rule on jets).
fn quintic(coef: &[[f64; 6]; 3], u: Jet) -> [Jet; 3] {
    [0, 1, 2].map(|k| {
        let c = &coef[k];
        let mut acc = Jet::constant(c[5]);
        for i in (0..5).rev() {
            acc = acc * u + c[i];
        }
        acc
    })
}

/// Gauss–Legendre nodes and weights on [0, 1], five points.
const GL5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_095),
    (0.230_765_344_947_158, 0.239_314_335_249_683),
    (0.5, 0.284_444_444_444_444),
    (0.769_234_655_052_842, 0.239_314_335_249_683),
    (0.953_089_922_969_332, 0.118_463_442_528_095),
];
/// Intervals of the arc-length table.
const TABLE: usize = 16;

/// A quintic of u ∈ [0, 1] in TCP space, parameterised by its arc length (a table of u against
/// length, refined by Newton's method), so the TCP speed along it is the profile's speed.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcQuintic {
    coef: [[f64; 6]; 3],
    /// (arc length, u) at TABLE + 1 points.
    table: Vec<[f64; 2]>,
    pub len: f64,
}

impl ArcQuintic {
    pub fn new(coef: [[f64; 6]; 3]) -> ArcQuintic {
        let mut q = ArcQuintic { coef, table: Vec::with_capacity(TABLE + 1), len: 0.0 };
        let mut s = 0.0;
        q.table.push([0.0, 0.0]);
        for i in 0..TABLE {
            let (u0, u1) = (i as f64 / TABLE as f64, (i + 1) as f64 / TABLE as f64);
            s += q.length_between(u0, u1);
            q.table.push([s, u1]);
        }
        q.len = s;
        q
    }

    /// P and its first three derivatives in u (plain Horner's rule on each axis: this is the
    /// inner loop of the arc-length table and its inversion).
    fn derivatives(&self, u: f64) -> [[f64; 3]; 4] {
        let mut out = [[0.0; 3]; 4];
        for k in 0..3 {
            let c = &self.coef[k];
            let mut d = [c[5], 0.0, 0.0, 0.0];
            for i in (0..5).rev() {
                d[3] = d[3] * u + 3.0 * d[2];
                d[2] = d[2] * u + 2.0 * d[1];
                d[1] = d[1] * u + d[0];
                d[0] = d[0] * u + c[i];
            }
            for o in 0..4 {
                out[o][k] = d[o];
            }
        }
        out
    }

    fn speed(&self, u: f64) -> f64 {
        let mut d = [0.0; 3];
        for k in 0..3 {
            let c = &self.coef[k];
            d[k] = (((5.0 * c[5] * u + 4.0 * c[4]) * u + 3.0 * c[3]) * u + 2.0 * c[2]) * u + c[1];
        }
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    fn length_between(&self, u0: f64, u1: f64) -> f64 {
        GL5.iter().map(|(x, w)| w * self.speed(u0 + x * (u1 - u0))).sum::<f64>() * (u1 - u0)
    }

    /// The u at arc length `s`.
    fn u_of(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.len);
        let i = self.table.partition_point(|e| e[0] <= s).clamp(1, TABLE) - 1;
        let [si, ui] = self.table[i];
        let mut u = ui;
        for _ in 0..4 {
            let f = si + self.length_between(ui, u) - s;
            if f.abs() < 1e-12 {
                break;
            }
            u = (u - f / self.speed(u).max(1e-12)).clamp(0.0, 1.0);
        }
        u
    }

    /// The TCP as jets of a jet of arc length.
    fn at(&self, s: Jet) -> [Jet; 3] {
        let u = self.u_of(s.value());
        let [_, p1, p2, p3] = self.derivatives(u);
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let sg = dot(p1, p1).sqrt().max(1e-12);
        let sg_u = dot(p1, p2) / sg;
        let sg_uu = (dot(p2, p2) + dot(p1, p3)) / sg - sg_u * sg_u / sg;
        // u as a function of arc length: u' = 1/σ, u'' = −σ_u/σ³, u''' = −σ_uu/σ⁴ + 3σ_u²/σ⁵.
        let du = [u, 1.0 / sg, -sg_u / sg.powi(3), -sg_uu / sg.powi(4) + 3.0 * sg_u * sg_u / sg.powi(5)];
        quintic(&self.coef, s.compose(du))
    }
}

/// The quintic of u ∈ [0, 1] with value, first and second derivative (in u) given at both ends:
/// per axis, coefficients u⁰ first.
pub fn hermite(p0: [f64; 3], d0: [f64; 3], a0: [f64; 3], p1: [f64; 3], d1: [f64; 3], a1: [f64; 3]) -> [[f64; 6]; 3] {
    [0, 1, 2].map(|k| {
        let (p0, d0, a0, p1, d1, a1) = (p0[k], d0[k], a0[k], p1[k], d1[k], a1[k]);
        [
            p0,
            d0,
            a0 / 2.0,
            -10.0 * p0 - 6.0 * d0 - 1.5 * a0 + 10.0 * p1 - 4.0 * d1 + 0.5 * a1,
            15.0 * p0 + 8.0 * d0 + 1.5 * a0 - 15.0 * p1 + 7.0 * d1 - a1,
            -6.0 * p0 - 3.0 * d0 - 0.5 * a0 + 6.0 * p1 - 3.0 * d1 + 0.5 * a1,
        ]
    })
}

/// A straight TCP line from `p0` to `p1`, and its length.
pub fn line(p0: Point, p1: Point) -> (Curve, f64) {
    let len = geometry::dist(p0, p1);
    let dir = if len > 1e-12 { [0, 1, 2].map(|k| (p1[k] - p0[k]) / len) } else { [1.0, 0.0, 0.0] };
    (Curve::Line { p0, dir, s0: 0.0 }, len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_matches_its_ends() {
        let (p0, d0, a0) = ([1.0, 2.0, 3.0], [0.5, -1.0, 2.0], [0.1, 0.2, -0.3]);
        let (p1, d1, a1) = ([4.0, -2.0, 0.0], [1.0, 1.0, 0.0], [-0.5, 0.0, 0.7]);
        let c = hermite(p0, d0, a0, p1, d1, a1);
        let q = Curve::JointQuintic { coef: c, scale: 1.0 };
        let r = Robot::default_robot();
        let at0 = q.actuated(&r, Jet([0.0, 1.0, 0.0, 0.0]));
        let at1 = q.actuated(&r, Jet([1.0, 1.0, 0.0, 0.0]));
        for k in 0..3 {
            assert!((at0[k].0[0] - p0[k]).abs() < 1e-12 && (at0[k].0[1] - d0[k]).abs() < 1e-12);
            assert!((at0[k].0[2] - a0[k]).abs() < 1e-12);
            assert!((at1[k].0[0] - p1[k]).abs() < 1e-12 && (at1[k].0[1] - d1[k]).abs() < 1e-12);
            assert!((at1[k].0[2] - a1[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn an_arc_quintic_is_parameterised_by_its_length() {
        let c = hermite(
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [5.0, 5.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, 0.0, 0.0],
        );
        let q = ArcQuintic::new(c);
        for u in [0.0, 0.3, 0.7, 1.0] {
            let jets = quintic(&c, Jet([u, 1.0, 0.0, 0.0]));
            let d = q.derivatives(u);
            for k in 0..3 {
                for o in 0..4 {
                    assert!((jets[k].0[o] - d[o][k]).abs() < 1e-9, "u={u} axis {k} order {o}");
                }
            }
        }
        // Unit speed along the length, and the ends where they belong.
        for s in [0.0, 0.25 * q.len, 0.5 * q.len, q.len] {
            let p = q.at(Jet([s, 1.0, 0.0, 0.0]));
            let speed = (0..3).map(|k| p[k].0[1].powi(2)).sum::<f64>().sqrt();
            assert!((speed - 1.0).abs() < 1e-9, "s={s}: {speed}");
        }
        let end = q.at(Jet::constant(q.len));
        assert!((end[0].value() - 5.0).abs() < 1e-9 && (end[1].value() - 5.0).abs() < 1e-9);
    }
}
