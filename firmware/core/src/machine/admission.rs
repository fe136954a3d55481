//! The admission of setpoints and dwells: each is checked against the state it follows (the last
//! queued setpoint's position and implied speed, or the commanded state when the queue is empty),
//! so that whatever the host sends, playing the queue keeps the motion invariant.
//!
//! A setpoint `p` following the state (T, V) is refused, and the fault latched, if
//! - `p` is outside the limits (or, from outside them, further outside on any bound) → Limit;
//! - its implied speed `(p − T) / dt` is over a speed limit → Speed;
//! - its implied acceleration `((p − T) / dt − V) / dt` is over an acceleration limit → Accel:
//!   it does not continue the current motion;
//! - braking from it (position `p`, its implied speed) at the acceleration limits, with the very
//!   function the tick brakes with, would leave the limits → Limit.
//!
//! The speed and acceleration checks allow [`RATE_TOLERANCE`] of the limit plus the rounding of
//! millidegrees ([`QUANTUM_DEG`] over one or two ticks).

use super::motion::{bounds, brakes_within, within, Motion, DT};
use super::Config;
use crate::protocol::Reason;
use armc_robot::Actuated;

/// Speeds and accelerations may exceed their limits by this fraction (a plan sampled at 100 Hz
/// meets them; this covers its sampling).
pub const RATE_TOLERANCE: f64 = 0.05;

/// The most millidegree rounding can move a difference of setpoints: four roundings of half a
/// millidegree (the second difference `p₂ − 2p₁ + p₀`), in degrees. Over one tick it is a speed
/// (0.2 °/s), over two an acceleration (20 °/s²).
pub const QUANTUM_DEG: f64 = 0.002;

/// The most speed admission and the tick allow for coordinate `k`, in °/s.
pub fn speed_allowed(cfg: &Config, k: usize) -> f64 {
    cfg.max_speed_deg_s[k] * (1.0 + RATE_TOLERANCE) + QUANTUM_DEG / DT
}

/// The most acceleration admission and the tick allow for coordinate `k`, in °/s².
pub fn accel_allowed(cfg: &Config, k: usize) -> f64 {
    cfg.max_accel_deg_s2[k] * (1.0 + RATE_TOLERANCE) + QUANTUM_DEG / (DT * DT)
}

/// The state after a setpoint at `p` following `tail`, or why it is refused.
pub(super) fn admit_point(cfg: &Config, tail: Motion, p: Actuated) -> Result<Motion, Reason> {
    if !within(&bounds(&cfg.limits, tail.position), p) {
        return Err(Reason::Limit);
    }
    let speed = Actuated::from([0, 1, 2].map(|k| (p[k] - tail.position[k]) / DT));
    if (0..3).any(|k| speed[k].abs() > speed_allowed(cfg, k)) {
        return Err(Reason::Speed);
    }
    if (0..3).any(|k| ((speed[k] - tail.speed[k]) / DT).abs() > accel_allowed(cfg, k)) {
        return Err(Reason::Accel);
    }
    let next = Motion { position: p, speed };
    if !brakes_within(next, cfg.max_accel_deg_s2, &bounds(&cfg.limits, p)) {
        return Err(Reason::Limit);
    }
    Ok(next)
}

/// The state after a dwell following `tail` (at rest where the tail is), or why it is refused:
/// stopping dead must be within the acceleration limits.
pub(super) fn admit_dwell(cfg: &Config, tail: Motion) -> Result<Motion, Reason> {
    if (0..3).any(|k| (tail.speed[k] / DT).abs() > accel_allowed(cfg, k)) {
        return Err(Reason::Accel);
    }
    Ok(Motion { position: tail.position, speed: Actuated::default() })
}
