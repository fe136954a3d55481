//! The limits of a piece of path in its own parameter: the highest constant speed, acceleration
//! and jerk along σ that keep every actuated coordinate (and, on TCP-space curves, the TCP) within
//! its limits anywhere on the piece.
//!
//! With d1, d2, d3 the largest first, second and third derivatives of a coordinate along σ, its
//! speed is at most d1·v, its acceleration d2·v² + d1·a and its jerk d3·v³ + 3·d2·v·a + d1·j.
//! On a curve the TCP's second derivative is its curvature, so the centripetal demand is in d2.
//! Acceleration and jerk are lowered first; the speed only when that is not enough.

use crate::curve::Curve;
use crate::jet::{self, Jet};
use crate::profile::Limits;
use armc_robot::Robot;

/// Derivatives along a path are sampled at least this densely (σ units of TCP curves: mm).
const STEP_MM: f64 = 2.0;
/// The sampled maxima carry this margin (derivatives vary smoothly between samples).
const MARGIN: f64 = 1.05;
/// A move keeps at least this share of its acceleration and jerk before its speed is lowered: it
/// must speed up and slow down along its own length.
pub const KEEP_MOVE: f64 = 0.25;
/// A corner path is crossed at an almost constant speed (the speed changes on the paths either
/// side), so its speed comes first: the curvature may take all but this share.
pub const KEEP_CORNER: f64 = 0.02;
/// Corners that follow each other with no line between (a drawing's short lines) must change
/// speed along themselves: this share (the fastest of 0.1–0.8 on examples/drawing.arm, tried by hand).
pub const KEEP_RUN: f64 = 0.15;

/// What a piece may demand: per actuated coordinate (j1, j2, φ) speed, acceleration and jerk in
/// degrees, and on TCP-space curves the TCP's in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Caps {
    pub joint: [Limits; 3],
    pub tcp: Option<Limits>,
}

/// Largest |d1|, |d2|, |d3| of one coordinate (or of the TCP vector's norm).
type Reach = [f64; 3];

/// The derivative maxima of a curve over [0, len]: the three actuated coordinates and the TCP;
/// `None` where some point is unreachable (the inverse kinematics has no solution).
fn derivative_maxima(robot: &Robot, curve: &Curve, len: f64) -> Option<([Reach; 3], Reach)> {
    let n = match curve {
        Curve::Joint { .. } | Curve::Rest(_) => 1,
        Curve::JointQuintic { .. } => 16,
        Curve::TcpQuintic(_) => ((len / STEP_MM).ceil() as usize).max(12),
        Curve::Line { .. } | Curve::Arc { .. } => ((len / STEP_MM).ceil() as usize).max(8),
    };
    // Exact where the derivatives are constant (a joint-space line; the TCP on a line or an arc).
    let joint_margin = if matches!(curve, Curve::Joint { .. }) { 1.0 } else { MARGIN };
    let tcp_margin = if matches!(curve, Curve::TcpQuintic(_)) { MARGIN } else { 1.0 };
    let mut joint = [[0.0f64; 3]; 3];
    // Arc length is the parameter of every TCP curve: its first derivative is a unit vector.
    let mut tcp = [1.0f64, 0.0, 0.0];
    for i in 0..=n {
        let s = Jet([len * i as f64 / n as f64, 1.0, 0.0, 0.0]);
        // The TCP's jets once, for its own bounds and for the joints'.
        let p = curve.tcp(s);
        let jets = match p {
            Some(p) => jet::actuated(robot, p),
            None => curve.actuated(robot, s),
        };
        for k in 0..3 {
            for o in 0..3 {
                let d = jets[k].0[o + 1];
                if !d.is_finite() || !jets[k].0[0].is_finite() {
                    return None;
                }
                joint[k][o] = joint[k][o].max(d.abs() * joint_margin);
            }
        }
        if let Some(p) = p {
            for o in 1..3 {
                let norm = (0..3).map(|k| p[k].0[o + 1].powi(2)).sum::<f64>().sqrt();
                tcp[o] = tcp[o].max(norm * tcp_margin);
            }
        }
    }
    Some((joint, tcp))
}

/// What a piece may do along σ, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub lim: Limits,
    /// The speed the TCP's speed cap alone allows (the programmed V, on a TCP curve).
    pub v_programmed: f64,
    /// The speed the TCP's limits alone allow, its curvature included, on a TCP curve slowed below
    /// `v_programmed` (infinite otherwise): a move slowed to this is slowed by its own curve (an
    /// arc's centripetal acceleration), not by the joints.
    pub v_tcp: f64,
}

/// The limits along σ for a curve under `caps`; `None` where the curve leaves the workspace.
/// `keep`: the share of acceleration and jerk kept for changes of speed; `v_max`: a cap on the
/// speed along σ.
pub fn limits(robot: &Robot, curve: &Curve, len: f64, caps: &Caps, keep: f64, v_max: f64) -> Option<Bound> {
    let unit = Limits { v: 1.0, a: 1.0, j: 1.0 };
    if len <= 1e-12 {
        let v = caps.tcp.map_or(1.0, |t| t.v);
        return Some(Bound { lim: Limits { v, ..unit }, v_programmed: v, v_tcp: f64::INFINITY });
    }
    let (joint, tcp) = derivative_maxima(robot, curve, len)?;
    let mut coords: Vec<(Reach, Limits)> = (0..3).map(|k| (joint[k], caps.joint[k])).collect();
    let tcp_caps = caps.tcp.filter(|_| curve.is_tcp());
    if let Some(t) = tcp_caps {
        coords.push((tcp, t));
    }
    let coords: Vec<_> = coords.into_iter().filter(|(d, _)| d[0] > 1e-12).collect();
    if coords.is_empty() {
        return Some(Bound { lim: unit, v_programmed: 1.0, v_tcp: f64::INFINITY });
    }
    let lim = solve(&coords, keep, v_max);
    let v_programmed = tcp_caps.map_or(lim.v, |t| t.v / tcp[0].max(1e-12));
    // What the TCP alone allows tells why a move is slowed; only a slowed move needs it.
    let slowed = lim.v < v_programmed * (1.0 - 1e-9);
    let v_tcp = match tcp_caps {
        Some(t) if slowed => solve(&[(tcp, t)], keep, v_max).v,
        _ => f64::INFINITY,
    };
    Some(Bound { lim, v_programmed, v_tcp })
}

/// The highest speed along σ, and the acceleration and jerk left at it, for coordinates with
/// these derivative maxima and limits.
fn solve(coords: &[(Reach, Limits)], keep: f64, v_max: f64) -> Limits {
    // Without the curvature terms: the speed, acceleration and jerk each coordinate allows alone.
    let min = |f: &dyn Fn(&(Reach, Limits)) -> f64| coords.iter().map(f).fold(f64::INFINITY, f64::min);
    let v_free = min(&|(d, l)| l.v / d[0]).min(v_max);
    let a_free = min(&|(d, l)| l.a / d[0]);
    let j_free = min(&|(d, l)| l.j / d[0]);
    // At a speed v: the most acceleration the coordinates allow, lowered where the jerk the
    // curvature leaves would fall under the kept share; then the jerk that is left. Lower
    // speeds only make this easier, so the highest speed that fits is found by bisection.
    let (a_keep, j_keep) = (keep * a_free, keep * j_free);
    let at = |v: f64| -> Option<Limits> {
        let mut a = min(&|(d, l)| (l.a - d[1] * v * v) / d[0]);
        for (d, l) in coords {
            if d[1] > 1e-12 && v > 0.0 {
                a = a.min((l.j - d[2] * v * v * v - d[0] * j_keep) / (3.0 * d[1] * v));
            }
        }
        let j = min(&|(d, l)| (l.j - d[2] * v * v * v - 3.0 * d[1] * v * a) / d[0]);
        (a >= a_keep && j >= j_keep * (1.0 - 1e-9)).then_some(Limits { v, a: a.min(a_free), j: j.min(j_free) })
    };
    if let Some(lim) = at(v_free) {
        return lim;
    }
    let (mut lo, mut hi) = (0.0, v_free);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if at(mid).is_some() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(lo).unwrap_or(Limits { v: lo, a: a_keep, j: j_keep })
}
