//! Truncated Taylor series ("jets") of order 3: a value with its first three derivatives along a
//! path parameter. Running the inverse kinematics on jets gives the joints' exact derivatives
//! along a line or an arc, which bound joint speed, acceleration and jerk for a TCP motion.

use armc_robot::{Elbow, Robot};
use std::ops::{Add, Mul, Neg, Sub};

/// f, f', f'', f''' at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet(pub [f64; 4]);

impl Jet {
    pub fn constant(v: f64) -> Jet {
        Jet([v, 0.0, 0.0, 0.0])
    }
    pub fn value(self) -> f64 {
        self.0[0]
    }
    /// h(f) from h and its first three derivatives at f (Faà di Bruno, order 3).
    pub fn compose(self, h: [f64; 4]) -> Jet {
        let [_, f1, f2, f3] = self.0;
        Jet([h[0], h[1] * f1, h[2] * f1 * f1 + h[1] * f2, h[3] * f1 * f1 * f1 + 3.0 * h[2] * f1 * f2 + h[1] * f3])
    }
    pub fn sqrt(self) -> Jet {
        let x = self.0[0];
        let r = x.sqrt();
        self.compose([r, 0.5 / r, -0.25 / (x * r), 0.375 / (x * x * r)])
    }
    pub fn recip(self) -> Jet {
        let x = self.0[0];
        self.compose([1.0 / x, -1.0 / (x * x), 2.0 / (x * x * x), -6.0 / (x * x * x * x)])
    }
    pub fn sin(self) -> Jet {
        let (s, c) = self.0[0].sin_cos();
        self.compose([s, c, -s, -c])
    }
    pub fn cos(self) -> Jet {
        let (s, c) = self.0[0].sin_cos();
        self.compose([c, -s, -c, s])
    }
    fn atan_of(t: Jet, value: f64) -> Jet {
        let x = t.0[0];
        let q = 1.0 + x * x;
        t.compose([value, 1.0 / q, -2.0 * x / (q * q), (6.0 * x * x - 2.0) / (q * q * q)])
    }
    /// atan2(self, x), the angle of the point (x, self).
    pub fn atan2(self, x: Jet) -> Jet {
        let (yv, xv) = (self.0[0], x.0[0]);
        let angle = yv.atan2(xv);
        // Differentiate through atan of the better-conditioned ratio; the constant offset
        // between branches does not change the derivatives.
        if xv.abs() >= yv.abs() {
            let mut j = Jet::atan_of(self * x.recip(), angle);
            j.0[0] = angle;
            j
        } else {
            let mut j = -Jet::atan_of(x * self.recip(), -angle);
            j.0[0] = angle;
            j
        }
    }
    pub fn acos(self) -> Jet {
        let x = self.0[0];
        let w = 1.0 - x * x;
        let r = w.sqrt();
        self.compose([x.acos(), -1.0 / r, -x / (w * r), -(2.0 * x * x + 1.0) / (w * w * r)])
    }
    pub fn to_degrees(self) -> Jet {
        self * (180.0 / std::f64::consts::PI)
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2], self.0[3] + o.0[3]])
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet(self.0.map(|v| -v))
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        let [f0, f1, f2, f3] = self.0;
        let [g0, g1, g2, g3] = o.0;
        Jet([
            f0 * g0,
            f1 * g0 + f0 * g1,
            f2 * g0 + 2.0 * f1 * g1 + f0 * g2,
            f3 * g0 + 3.0 * f2 * g1 + 3.0 * f1 * g2 + f0 * g3,
        ])
    }
}
impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, k: f64) -> Jet {
        Jet(self.0.map(|v| v * k))
    }
}
impl Add<f64> for Jet {
    type Output = Jet;
    fn add(self, k: f64) -> Jet {
        Jet([self.0[0] + k, self.0[1], self.0[2], self.0[3]])
    }
}

/// The actuated coordinates (j1, j2, φ = j2 + j3) in degrees, with their derivatives, at a TCP
/// point given as jets — the same formulas as `Robot::ik`.
pub fn actuated(robot: &Robot, p: [Jet; 3]) -> [Jet; 3] {
    let g = &robot.geometry;
    let [x, y, z] = p;
    let j1 = y.atan2(x);
    let rw = (x * x + y * y).sqrt() + (-g.tool_dx_mm);
    let zw = z + (-g.d1_mm - g.tool_dz_mm);
    let (a, b) = (g.d2_mm, g.d3_mm);
    let c = (rw * rw + zw * zw + (-a * a - b * b)) * (1.0 / (2.0 * a * b));
    let e = c.acos();
    let s = (Jet::constant(1.0) - c * c).sqrt();
    let (j3, sb) = match g.elbow {
        Elbow::Up => (-e, s * b),
        Elbow::Down => (e, -(s * b)),
    };
    let j2 = zw.atan2(rw) + sb.atan2(c * b + a);
    [j1.to_degrees(), j2.to_degrees(), (j2 + j3).to_degrees()]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Derivatives agree with finite differences of the plain IK along a line.
    #[test]
    fn jets_of_ik_match_finite_differences() {
        let r = Robot::default_robot();
        let (p0, d) = ([200.0, -30.0, 120.0], [0.6, 0.64, -0.48]);
        let at = |s: f64| r.ik([p0[0] + d[0] * s, p0[1] + d[1] * s, p0[2] + d[2] * s]).unwrap().actuated();
        let s0 = 40.0;
        let jets = actuated(&r, [0, 1, 2].map(|k| Jet([p0[k] + d[k] * s0, d[k], 0.0, 0.0])));
        let h = 1e-2;
        for k in 0..3 {
            let f = |s: f64| at(s)[k];
            let d1 = (f(s0 + h) - f(s0 - h)) / (2.0 * h);
            let d2 = (f(s0 + h) - 2.0 * f(s0) + f(s0 - h)) / (h * h);
            let d3 = (f(s0 + 2.0 * h) - 2.0 * f(s0 + h) + 2.0 * f(s0 - h) - f(s0 - 2.0 * h)) / (2.0 * h * h * h);
            let jv = jets[k].0;
            assert!((jv[0] - f(s0)).abs() < 1e-9);
            assert!((jv[1] - d1).abs() < 1e-5 * (1.0 + d1.abs()), "{k}: {} vs {d1}", jv[1]);
            assert!((jv[2] - d2).abs() < 1e-3 * (1.0 + d2.abs()), "{k}: {} vs {d2}", jv[2]);
            assert!((jv[3] - d3).abs() < 1e-2 * (1.0 + d3.abs()), "{k}: {} vs {d3}", jv[3]);
        }
    }
}
