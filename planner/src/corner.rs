//! A zone's corner path: where the programmed path enters the zone's sphere to where the next
//! path leaves it, a quintic matching both paths' position, tangent and curvature at its ends
//! (so speed and acceleration stay continuous and the jerk limit can hold through it).
//!
//! Between two TCP-space moves (MOVL, MOVC) the quintic lies in TCP space and is bound by the TCP
//! limits; next to a MOVJ it lies in actuated space (joint-interpolated, like MOVJ). Either way
//! every point of it must stay inside the sphere, reachable and within the joint limits. Of a few
//! candidate shapes (how far the ends' tangents reach), the one traversed fastest is kept.

use crate::bounds::{self, Caps};
use crate::curve::{hermite, ArcQuintic, Curve};
use crate::jet::Jet;
use crate::profile::Limits;
use armc_robot::geometry;
use armc_robot::kinematics::Point;
use armc_robot::Robot;

/// Tangent lengths tried, as multiples of the chord over the entry tangent's length. For a
/// TCP corner between two lines every one up to about 1.77 keeps the control points inside the
/// triangle entry–target–exit, hence inside the sphere.
const SHAPES: [f64; 8] = [0.7, 0.9, 0.95, 1.0, 1.1, 1.3, 1.5, 1.7];
/// Points checked along a candidate for the sphere and the joint limits: one every half
/// millimetre of it (as E302 checks paths), at least 8 and at most 64.
const CHECK_STEP_MM: f64 = 0.5;

/// Where a corner begins and ends when not on the sphere: σ on the curve and the curvature
/// vector to meet there (the middle of a stub line, see `zones`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Ends {
    pub entry: Option<(f64, [f64; 3])>,
    pub exit: Option<(f64, [f64; 3])>,
}

impl Ends {
    /// A corner that meets a stub is one of a run of corners with no line between them to change
    /// speed on, so it keeps a share of acceleration and jerk for that.
    fn keep(&self) -> f64 {
        if self.entry.is_some() || self.exit.is_some() {
            bounds::KEEP_RUN
        } else {
            bounds::KEEP_CORNER
        }
    }
}

/// A corner path found for a zone.
#[derive(Clone, Debug)]
pub struct Corner {
    pub curve: Curve,
    pub len: f64,
    pub lim: Limits,
    /// σ on the incoming curve where the corner begins (it is cut there).
    pub entry: f64,
    /// σ on the outgoing curve where the corner ends (it begins there).
    pub exit: f64,
    /// Speed along the outgoing curve per unit of speed along the corner, where they join.
    pub rho: f64,
}

/// Where `curve` crosses the sphere of radius `z` around `c`: entering it, the last σ in
/// [0, len] outside (the curve starts outside and ends at `c`); leaving it, the first σ outside
/// (it starts at `c`). A line's crossing is exact; a curve's is found by bisection.
fn crossing(robot: &Robot, curve: &Curve, len: f64, c: Point, z: f64, entering: bool) -> f64 {
    if let Curve::Line { .. } = curve {
        return if entering { (len - z).max(0.0) } else { z.min(len) };
    }
    let outside = |s: f64| geometry::dist(curve.tcp_at(robot, s), c) > z;
    // Invariant: `outside(lo) == entering`, `outside(hi) != entering`.
    let (mut lo, mut hi) = (0.0, len);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if outside(mid) == entering {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if entering {
        lo
    } else {
        hi
    }
}

/// Value, first and second derivative of a curve at σ, in TCP space or in actuated space.
fn derivatives(robot: &Robot, curve: &Curve, s: f64, tcp: bool) -> [[f64; 3]; 3] {
    let jets = if tcp {
        curve.tcp(Jet([s, 1.0, 0.0, 0.0])).expect("a TCP curve")
    } else {
        curve.actuated(robot, Jet([s, 1.0, 0.0, 0.0]))
    };
    [0, 1, 2].map(|o| [0, 1, 2].map(|k| jets[k].0[o]))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The corner path for a zone of radius `z` around the end of `a` into `b`, under `caps`; `None`
/// when no candidate stays inside the sphere, reachable and within the joint limits.
/// `a` and `b`: each curve, its length and the speed allowed along it; the corner is never faster
/// than either (so it can be crossed at one speed, the changes of speed happening on the moves).
/// `ends`: where to begin and end instead of the sphere, with what curvature (TCP corners only).
pub fn build(
    robot: &Robot,
    a: (&Curve, f64, f64),
    b: (&Curve, f64, f64),
    z: f64,
    caps: &Caps,
    ends: Ends,
) -> Option<Corner> {
    let (ca, la, va) = a;
    let (cb, lb, vb) = b;
    let target = ca.tcp_at(robot, la);
    let tcp = ca.is_tcp() && cb.is_tcp();
    let (entry_at, exit_at) = if tcp { (ends.entry, ends.exit) } else { (None, None) };
    let entry = entry_at.map_or_else(|| crossing(robot, ca, la, target, z, true), |e| e.0);
    let exit = exit_at.map_or_else(|| crossing(robot, cb, lb, target, z, false), |e| e.0);
    let [pa, da, mut aa] = derivatives(robot, ca, entry, tcp);
    let [pb, db, mut ab] = derivatives(robot, cb, exit, tcp);
    aa = entry_at.map_or(aa, |e| e.1);
    ab = exit_at.map_or(ab, |e| e.1);
    // The sphere, or as far as a moved end lies (at most half a stub beyond it).
    let radius = z.max(geometry::dist(pa, target)).max(geometry::dist(pb, target));
    let (na, nb) = (norm(da), norm(db));
    if na < 1e-12 || nb < 1e-12 {
        return None;
    }
    let rho = na / nb;
    // In the corner's parameter: the incoming curve's speed carries over as it is, the outgoing's over rho.
    let v_max = if tcp { va.min(vb) } else { va.min(vb / rho) };
    let chord = geometry::dist(pa, pb);
    if chord < 1e-9 {
        return None;
    }
    let caps = Caps { tcp: caps.tcp.filter(|_| tcp), ..*caps };
    let mut best: Option<Corner> = None;
    for k in SHAPES {
        let s = k * chord / na;
        let sc = |v: [f64; 3], f: f64| v.map(|x| x * f);
        let coef = hermite(pa, sc(da, s), sc(aa, s * s), pb, sc(db, s * rho), sc(ab, s * s * rho * rho));
        let (curve, len) = if tcp {
            let q = ArcQuintic::new(coef);
            let len = q.len;
            (Curve::TcpQuintic(Box::new(q)), len)
        } else {
            (Curve::JointQuintic { coef, scale: s }, s)
        };
        let tcp_len = if tcp { len } else { chord };
        let checks = ((tcp_len / CHECK_STEP_MM).ceil() as usize).clamp(8, 64);
        let fits = (0..=checks).all(|i| {
            let sigma = len * i as f64 / checks as f64;
            let q = curve.actuated_at(robot, sigma).joints();
            let inside = geometry::dist(curve.tcp_at(robot, sigma), target) <= radius * (1.0 + 1e-9) + 1e-9;
            inside && q.to_array().iter().all(|v| v.is_finite()) && robot.check_limits(q).is_ok()
        });
        if !fits {
            continue;
        }
        let Some(bounds::Bound { lim, .. }) = bounds::limits(robot, &curve, len, &caps, ends.keep(), v_max) else {
            continue;
        };
        let better = best.as_ref().is_none_or(|c| len / lim.v < c.len / c.lim.v);
        if better {
            // A TCP corner is parameterised by arc length, like the lines and arcs around it.
            let rho = if tcp { 1.0 } else { rho };
            best = Some(Corner { curve, len, lim, entry, exit, rho });
        }
    }
    best
}
