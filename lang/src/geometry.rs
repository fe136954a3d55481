//! Small 3-D geometry for paths: vectors as `[f64; 3]`, lines and circular arcs.

pub type V3 = [f64; 3];

pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
pub fn dist(a: V3, b: V3) -> f64 {
    norm(sub(a, b))
}
/// The point a fraction `t` of the way from `a` to `b`.
pub fn lerp(a: V3, b: V3, t: f64) -> V3 {
    add(a, scale(sub(b, a), t))
}

/// The circle through three points, from `start` through `via` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub center: V3,
    pub radius: f64,
    /// Unit vector from the center to `start`.
    pub u: V3,
    /// Unit vector in the arc's plane, 90° ahead of `u` in the direction of travel.
    pub v: V3,
    /// The angle swept from `start` to `end`, in radians (0, 2π).
    pub sweep: f64,
}

/// Points closer than this, or this close to one line, make no arc (language reference §5).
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
    pub fn through(start: V3, via: V3, end: V3) -> Result<Arc, Degenerate> {
        let pts = [start, via, end];
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            if dist(pts[i], pts[j]) < DEGENERATE_MM {
                return Err(Degenerate::Coincide(i, j));
            }
        }
        let ab = sub(via, start);
        let ac = sub(end, start);
        let n = cross(ab, ac);
        let off_line = norm(n) / norm(ac);
        if off_line < DEGENERATE_MM {
            return Err(Degenerate::Collinear { by_mm: off_line });
        }
        // Circumcenter: start + (|ac|²(n×ab)... ) standard formula.
        let n2 = dot(n, n);
        let term1 = scale(cross(n, ab), dot(ac, ac));
        let term2 = scale(cross(ac, n), dot(ab, ab));
        let center = add(start, scale(add(term1, term2), 1.0 / (2.0 * n2)));
        let radius = dist(center, start);
        let u = scale(sub(start, center), 1.0 / radius);
        let nn = scale(n, 1.0 / n2.sqrt());
        let v = cross(nn, u);
        let angle = |p: V3| {
            let d = sub(p, center);
            let a = dot(d, v).atan2(dot(d, u));
            if a <= 0.0 {
                a + std::f64::consts::TAU
            } else {
                a
            }
        };
        Ok(Arc { center, radius, u, v, sweep: angle(end) })
    }

    pub fn length(&self) -> f64 {
        self.radius * self.sweep
    }

    /// The point a fraction `t` (0–1) of the way along the arc.
    pub fn at(&self, t: f64) -> V3 {
        let a = self.sweep * t;
        add(self.center, add(scale(self.u, self.radius * a.cos()), scale(self.v, self.radius * a.sin())))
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
        assert!((arc.sweep - std::f64::consts::PI).abs() < 1e-9);
        assert!(dist(arc.at(0.5), b) < 1e-9);
        assert!(dist(arc.at(1.0), c) < 1e-9);
        // Three-quarter circle: the via point decides the way round.
        let arc = Arc::through(a, [0.0, -30.0, 5.0], [0.0, 30.0, 5.0]).unwrap();
        assert!((arc.sweep - 1.5 * std::f64::consts::PI).abs() < 1e-9);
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
