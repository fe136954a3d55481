//! Path geometry: straight lines and circular arcs between TCP points (`[f64; 3]`), with
//! nalgebra's vectors doing the algebra.

use crate::kinematics::Point;
use crate::math::{atan2, cos, sin};
use nalgebra::Vector3;

#[inline]
fn v(p: Point) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

#[inline]
fn p(v: Vector3<f64>) -> Point {
    [v.x, v.y, v.z]
}

/// The distance between two points.
#[inline]
pub fn dist(a: Point, b: Point) -> f64 {
    (v(a) - v(b)).norm()
}

/// The point a fraction `t` of the way from `a` to `b`.
#[inline]
pub fn lerp(a: Point, b: Point, t: f64) -> Point {
    p(v(a) + (v(b) - v(a)) * t)
}

/// The circle through three points, from `start` through `via` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub center: Point,
    pub radius: f64,
    /// Unit vector from the center to `start`.
    pub u: [f64; 3],
    /// Unit vector in the arc's plane, 90° ahead of `u` in the direction of travel.
    pub v: [f64; 3],
    /// The angle swept from `start` to `end`, in radians (0, 2π).
    pub sweep: f64,
}

/// Points closer than this, or this close to one line, make no arc (docs/language.md, 'Arcs (E304)').
pub const DEGENERATE_MM: f64 = 0.01;

/// Why three points make no arc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Degenerate {
    /// Two of the points (0: start, 1: via, 2: end) coincide.
    Coincide(usize, usize),
    /// The via point lies on the line through the others, `by_mm` from it.
    Collinear { by_mm: f64 },
}

impl Arc {
    #[inline]
    pub fn through(start: Point, via: Point, end: Point) -> Result<Arc, Degenerate> {
        let pts = [start, via, end];
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            if dist(pts[i], pts[j]) < DEGENERATE_MM {
                return Err(Degenerate::Coincide(i, j));
            }
        }
        let s = v(start);
        let ab = v(via) - s;
        let ac = v(end) - s;
        let n = ab.cross(&ac);
        let off_line = n.norm() / ac.norm();
        if off_line < DEGENERATE_MM {
            return Err(Degenerate::Collinear { by_mm: off_line });
        }
        // The circumcenter: start + (|ac|² (n × ab) + |ab|² (ac × n)) / (2 |n|²).
        let n2 = n.dot(&n);
        let term1 = n.cross(&ab) * ac.dot(&ac);
        let term2 = ac.cross(&n) * ab.dot(&ab);
        let center = s + (term1 + term2) * (1.0 / (2.0 * n2));
        let radius = (center - s).norm();
        let u = (s - center) * (1.0 / radius);
        let nn = n * (1.0 / crate::math::sqrt(n2));
        let w = nn.cross(&u);
        let angle = |q: Point| {
            let d = v(q) - center;
            let a = atan2(d.dot(&w), d.dot(&u));
            if a <= 0.0 {
                a + core::f64::consts::TAU
            } else {
                a
            }
        };
        Ok(Arc { center: p(center), radius, u: p(u), v: p(w), sweep: angle(end) })
    }

    #[inline]
    pub fn length(&self) -> f64 {
        self.radius * self.sweep
    }

    /// The point a fraction `t` (0–1) of the way along the arc.
    #[inline]
    pub fn at(&self, t: f64) -> Point {
        let a = self.sweep * t;
        p(v(self.center) + (v(self.u) * (self.radius * cos(a)) + v(self.v) * (self.radius * sin(a))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arc_through_three_points_passes_through_them() {
        let (a, b, c) = ([30.0, 0.0, 5.0], [0.0, 30.0, 5.0], [-30.0, 0.0, 5.0]);
        let arc = Arc::through(a, b, c).unwrap();
        assert!(dist(arc.center, [0.0, 0.0, 5.0]) < 1e-9);
        assert!((arc.radius - 30.0).abs() < 1e-9);
        assert!((arc.sweep - core::f64::consts::PI).abs() < 1e-9);
        assert!(dist(arc.at(0.5), b) < 1e-9);
        assert!(dist(arc.at(1.0), c) < 1e-9);
        // Three-quarter circle: the via point decides the way round.
        let arc = Arc::through(a, [0.0, -30.0, 5.0], [0.0, 30.0, 5.0]).unwrap();
        assert!((arc.sweep - 1.5 * core::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn degenerate_arcs_are_refused() {
        assert!(matches!(Arc::through([0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]), Err(Degenerate::Coincide(0, 1))));
        assert!(matches!(
            Arc::through([0.0; 3], [1.0, 0.005, 0.0], [2.0, 0.0, 0.0]),
            Err(Degenerate::Collinear { .. })
        ));
    }
}
