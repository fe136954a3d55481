//! The motion the firmware commands, tick by tick: braking to rest (the one function the tick
//! and the admission of setpoints share), the last-resort clamp into the limits, and playback of
//! the queued path at a time scale (Hold and Resume).
//!
//! The commanded state is a position and a speed of the actuated coordinates (j1, j2, φ); the
//! speed is always the last tick's change of position over the tick (10 ms), so the speed and
//! acceleration that the limits bound are exactly the first and second differences of the
//! commanded positions.

use super::{LIMIT_TOLERANCE_DEG, QUEUE};
use crate::protocol::SETPOINT_PERIOD_MS;
use armc_robot::{Actuated, Limits};

/// One tick, in seconds.
pub(super) const DT: f64 = SETPOINT_PERIOD_MS as f64 / 1000.0;

/// The most ticks braking from an admitted state can take for any sane description (speeds are
/// bounded by the speed check before braking is simulated); a state that would take longer is
/// refused rather than simulated for ever.
pub(super) const MAX_BRAKING_TICKS: u32 = 10_000;

/// A commanded state: position (degrees) and speed (degrees per second) of j1, j2, φ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub position: Actuated,
    pub speed: Actuated,
}

impl Motion {
    /// Whether every speed is zero (braking ends at exactly zero).
    pub fn at_rest(&self) -> bool {
        self.speed.to_array().iter().all(|v| *v == 0.0)
    }
}

/// One tick of braking: each coordinate's speed goes toward zero by at most its acceleration
/// limit times the tick (reaching zero exactly), and the position moves by the new speed over the
/// tick. The tick brakes with this and admission simulates braking with it.
pub(super) fn brake_step(m: Motion, max_accel: Actuated) -> Motion {
    let mut next = m;
    for k in 0..3 {
        let dv = max_accel[k] * DT;
        let v = m.speed[k];
        let nv = if v.abs() <= dv { 0.0 } else { v - dv * v.signum() };
        next.speed[k] = nv;
        next.position[k] = m.position[k] + nv * DT;
    }
    next
}

/// The four limited values of an actuated position: j1, j2, j3 = φ − j2, φ.
pub(super) fn limited(a: Actuated) -> [f64; 4] {
    [a.j1, a.j2, a.phi - a.j2, a.phi]
}

/// The bounds a position following `reference` must keep: each limit with the tolerance, but
/// widened to `reference` where `reference` is already beyond it (an arm that slumped outside its
/// limits may come back, never go further).
pub(super) fn bounds(limits: &Limits, reference: Actuated) -> [[f64; 2]; 4] {
    let r = limited(reference);
    let mut out = [[0.0; 2]; 4];
    for (k, o) in out.iter_mut().enumerate() {
        let [lo, hi] = limits.limit(k);
        *o = [(lo - LIMIT_TOLERANCE_DEG).min(r[k]), (hi + LIMIT_TOLERANCE_DEG).max(r[k])];
    }
    out
}

/// Whether `a` is within `b` (from [`bounds`]).
pub(super) fn within(b: &[[f64; 2]; 4], a: Actuated) -> bool {
    limited(a).iter().zip(b).all(|(v, [lo, hi])| *v >= *lo && *v <= *hi)
}

/// The last resort: `a` moved into `b` (position beats acceleration). j1 and j2 are clamped to
/// their bounds, φ to its own and to those j3 allows beside the clamped j2 (φ's alone if the two
/// do not meet).
pub(super) fn clamp(b: &[[f64; 2]; 4], a: Actuated) -> Actuated {
    let j1 = a.j1.clamp(b[0][0], b[0][1]);
    let j2 = a.j2.clamp(b[1][0], b[1][1]);
    let (lo, hi) = (b[3][0].max(j2 + b[2][0]), b[3][1].min(j2 + b[2][1]));
    let phi = if lo <= hi { a.phi.clamp(lo, hi) } else { a.phi.clamp(b[3][0], b[3][1]) };
    Actuated::new(j1, j2, phi)
}

/// Where braking from speed `v` (°/s) at `max_accel` with [`brake_step`] comes to rest,
/// relative to where it starts, in closed form: the speeds after each step are |v| − k·a·dt for
/// k = 1 … ⌊|v| / (a·dt)⌋, then 0. None if that takes more than [`MAX_BRAKING_TICKS`].
fn stopping_distance(v: f64, max_accel: f64) -> Option<f64> {
    let dv = max_accel * DT;
    let s = v.abs();
    if s == 0.0 {
        return Some(0.0);
    }
    // Written so that NaN fails too.
    if !(dv > 0.0 && s / dv < MAX_BRAKING_TICKS as f64) {
        return None;
    }
    let n = (s / dv) as u32 as f64;
    Some(DT * (n * s - dv * n * (n + 1.0) * 0.5) * v.signum())
}

/// Whether braking from `m` with [`brake_step`] reaches rest within `b` at every tick. Each of
/// j1, j2, φ brakes monotonically to its stopping point, so when the box they sweep (and the range
/// of j3 = φ − j2 over it) is inside `b` by a margin far above rounding, that is the answer without
/// stepping (a board has ~1 ms of soft floating point per frame to spare, not tens); otherwise the
/// braking is simulated tick by tick.
pub(super) fn brakes_within(m: Motion, max_accel: Actuated, b: &[[f64; 2]; 4]) -> bool {
    const MARGIN: f64 = 1e-6;
    let mut sweep = [[0.0; 2]; 3];
    let mut closed = true;
    for (k, range) in sweep.iter_mut().enumerate() {
        match stopping_distance(m.speed[k], max_accel[k]) {
            Some(d) => {
                let (p, q) = (m.position[k], m.position[k] + d);
                *range = [p.min(q), p.max(q)];
            }
            None => closed = false,
        }
    }
    if closed {
        let [j1, j2, phi] = sweep;
        let j3 = [phi[0] - j2[1], phi[1] - j2[0]];
        let inside = |r: [f64; 2], bound: [f64; 2]| r[0] >= bound[0] + MARGIN && r[1] <= bound[1] - MARGIN;
        if inside(j1, b[0]) && inside(j2, b[1]) && inside(j3, b[2]) && inside(phi, b[3]) {
            return true;
        }
    }
    let mut s = m;
    for _ in 0..MAX_BRAKING_TICKS {
        if s.at_rest() {
            return true;
        }
        s = brake_step(s, max_accel);
        if !within(b, s.position) {
            return false;
        }
    }
    false
}

/// One queue slot: a setpoint (its actuated position and the magnet) or a dwell of `ticks` ticks
/// at the position before it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Slot {
    Point { position: Actuated, magnet: bool },
    Dwell { ticks: u32 },
}

impl Slot {
    fn ticks(&self) -> u32 {
        match self {
            Slot::Point { .. } => 1,
            Slot::Dwell { ticks } => *ticks,
        }
    }
}

/// Where playback is on the queued path: the path point last reached (`from`), the ring's
/// occupied part (`head`, `len`), ticks done of the head slot, the fraction `u` of the next tick
/// done, ticks played in the session, and the magnet of the last point reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Cursor {
    pub from: Actuated,
    pub head: usize,
    pub len: usize,
    pub done: u32,
    pub u: f64,
    pub played: u64,
    pub magnet: bool,
}

impl Cursor {
    pub fn new(at: Actuated, magnet: bool) -> Cursor {
        Cursor { from: at, head: 0, len: 0, done: 0, u: 0.0, played: 0, magnet }
    }

    /// The queue dropped; the path starts again at `at`, the magnet as it is.
    pub fn reset(&mut self, at: Actuated) {
        self.from = at;
        self.len = 0;
        self.done = 0;
        self.u = 0.0;
    }

    /// The head slot, if any.
    pub fn head_slot<'q>(&self, queue: &'q [Slot; QUEUE]) -> Option<&'q Slot> {
        (self.len > 0).then(|| &queue[self.head])
    }

    /// The cursor `delta` ticks of path further (0 ≤ delta ≤ 1), and the position there. If the
    /// path ends first, the cursor stops at its end and `ran_out` is true.
    pub fn walk(mut self, queue: &[Slot; QUEUE], delta: f64) -> Walk {
        let mut r = self.u + delta.clamp(0.0, 1.0);
        // r < 2 and every slot is at least one tick long: at most two slots end in one walk.
        loop {
            if self.len == 0 {
                self.u = 0.0;
                return Walk { cursor: self, position: self.from, ran_out: r > 1e-9 };
            }
            let slot = queue[self.head];
            if r < 1.0 {
                self.u = r;
                let position = match slot {
                    Slot::Point { position, .. } => {
                        Actuated::from([0, 1, 2].map(|k| self.from[k] + (position[k] - self.from[k]) * r))
                    }
                    Slot::Dwell { .. } => self.from,
                };
                return Walk { cursor: self, position, ran_out: false };
            }
            r -= 1.0;
            self.played = self.played.saturating_add(1);
            self.done += 1;
            if self.done >= slot.ticks() {
                if let Slot::Point { position, magnet } = slot {
                    self.from = position;
                    self.magnet = magnet;
                }
                self.head = (self.head + 1) % QUEUE;
                self.len -= 1;
                self.done = 0;
            }
        }
    }
}

/// Where a walk along the path got to.
#[derive(Clone, Copy, Debug)]
pub(super) struct Walk {
    pub cursor: Cursor,
    pub position: Actuated,
    pub ran_out: bool,
}

/// Whether moving from `m` to `next` in one tick keeps every acceleration within `max_accel`.
pub(super) fn accel_within(m: Motion, next: Actuated, max_accel: Actuated) -> bool {
    (0..3).all(|k| {
        let v = (next[k] - m.position[k]) / DT;
        ((v - m.speed[k]) / DT).abs() <= max_accel[k] * (1.0 + 1e-9)
    })
}

/// The state after moving from `m` to `next` in one tick.
pub(super) fn moved(m: Motion, next: Actuated) -> Motion {
    Motion { position: next, speed: Actuated::from([0, 1, 2].map(|k| (next[k] - m.position[k]) / DT)) }
}

/// The time scale for the next tick: from `s` toward `target` (0 for Hold, 1 for Resume) as far
/// as the acceleration limits (`strict`) allow along the path, found by bisection. A scale that
/// would run the path out is not taken. Where no scale meets the strict limits (the path itself
/// may use the tolerance of admission), the same search runs with the `tolerant` ones; if even
/// `s` breaks those, `s` stays.
pub(super) fn next_scale(
    cursor: Cursor,
    queue: &[Slot; QUEUE],
    m: Motion,
    [strict, tolerant]: [Actuated; 2],
    s: f64,
    target: f64,
) -> f64 {
    if s == target {
        return target;
    }
    for allowed in [strict, tolerant] {
        let ok = |x: f64| {
            let w = cursor.walk(queue, x);
            !w.ran_out && accel_within(m, w.position, allowed)
        };
        if ok(target) {
            return target;
        }
        if !ok(s) {
            continue;
        }
        // `good` is feasible, `bad` is not; halve the gap between them.
        let (mut good, mut bad) = (s, target);
        for _ in 0..14 {
            let mid = 0.5 * (good + bad);
            if ok(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        return good;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_form_stopping_distance_is_what_braking_steps_travel() {
        let a = Actuated::new(360.0, 600.0, 600.0);
        for v in [0.0, 1.0, 3.6, 3.7, 36.0, 80.0, -89.99, 150.0, -157.5, 7.2000001] {
            let mut m = Motion { position: Actuated::default(), speed: Actuated::new(v, v, -v) };
            let mut ticks = 0;
            while !m.at_rest() {
                m = brake_step(m, a);
                ticks += 1;
                assert!(ticks < 100);
            }
            for (k, sign) in [(0, 1.0), (1, 1.0), (2, -1.0)] {
                let d = stopping_distance(sign * v, a[k]).unwrap();
                assert!((d - m.position[k]).abs() < 1e-9, "v {v}, coordinate {k}: {d} vs {}", m.position[k]);
            }
        }
        assert_eq!(stopping_distance(1.0, 0.0), None);
        assert_eq!(stopping_distance(f64::NAN, 360.0), None);
    }
}
