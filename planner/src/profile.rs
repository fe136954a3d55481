//! Speed profiles along one piece of path: from an entry speed up to a peak, a cruise, and down
//! to an exit speed, every change of speed a jerk-limited S (acceleration ramps up, holds and ramps
//! back to zero). The acceleration is zero where a profile begins and ends, so pieces joined end to
//! end keep acceleration continuous — the jerk limit holds across their junctions.
//!
//! A rest-to-rest profile (entry and exit speed zero) is the classic seven-phase S-curve, the
//! time-optimal motion over a distance under the limits.

/// Limits of a one-dimensional motion: speed, acceleration and jerk, all positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

/// Position, speed, acceleration and jerk at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct State {
    pub s: f64,
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

/// How long a jerk-limited change of speed by `dv` (≥ 0) takes, and the time at full jerk:
/// (total time, jerk time, constant-acceleration time).
fn change_times(dv: f64, a: f64, j: f64) -> (f64, f64, f64) {
    if dv <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if dv * j >= a * a {
        let tj = a / j;
        let t2 = dv / a - tj;
        (2.0 * tj + t2, tj, t2)
    } else {
        let tj = (dv / j).sqrt();
        (2.0 * tj, tj, 0.0)
    }
}

/// The distance a jerk-limited change of speed from `v0` to `v1` covers. The acceleration profile
/// is symmetric, so the mean speed is (v0 + v1) / 2.
pub fn change_distance(v0: f64, v1: f64, lim: Limits) -> f64 {
    let (t, _, _) = change_times((v1 - v0).abs(), lim.a, lim.j);
    0.5 * (v0 + v1) * t
}

/// The highest speed (at most `cap`) reachable from `v0` within `len` — by symmetry, also the
/// highest speed from which `v0` can be reached within `len`.
pub fn reachable(v0: f64, len: f64, cap: f64, lim: Limits) -> f64 {
    if cap <= v0 {
        return cap;
    }
    if change_distance(v0, cap, lim) <= len {
        return cap;
    }
    let (mut lo, mut hi) = (v0, cap);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if change_distance(v0, mid, lim) <= len {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A speed profile over `distance`: up to seven phases of constant jerk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    pub distance: f64,
    pub duration: f64,
    pub v_in: f64,
    pub v_out: f64,
    pub peak: f64,
    durations: [f64; 7],
    jerks: [f64; 7],
    /// Position, speed and acceleration at the start of each phase.
    starts: [[f64; 3]; 7],
}

impl Profile {
    /// The fastest profile over `distance` from `v_in` to `v_out` under the limits. The two speeds
    /// must be at most `lim.v` and joinable within the distance ([`reachable`]); small excesses
    /// from rounding are absorbed.
    pub fn new(distance: f64, v_in: f64, v_out: f64, lim: Limits) -> Profile {
        let d = distance.max(0.0);
        let (v_in, v_out) = (v_in.clamp(0.0, lim.v), v_out.clamp(0.0, lim.v));
        let base = v_in.max(v_out);
        let need = |peak: f64| change_distance(v_in, peak, lim) + change_distance(peak, v_out, lim);
        let peak = if need(lim.v) <= d {
            lim.v
        } else if need(base) >= d {
            base
        } else {
            let (mut lo, mut hi) = (base, lim.v);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if need(mid) <= d {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let cruise = if peak > 0.0 { ((d - need(peak)) / peak).max(0.0) } else { 0.0 };
        let (_, tj1, t21) = change_times(peak - v_in, lim.a, lim.j);
        let (_, tj2, t22) = change_times(peak - v_out, lim.a, lim.j);
        let j = lim.j;
        let durations = [tj1, t21, tj1, cruise, tj2, t22, tj2];
        let jerks = [j, 0.0, -j, 0.0, -j, 0.0, j];
        let mut starts = [[0.0; 3]; 7];
        let mut st = [0.0, v_in, 0.0];
        for k in 0..7 {
            starts[k] = st;
            st = advance(st, jerks[k], durations[k]);
        }
        Profile { distance: d, duration: durations.iter().sum(), v_in, v_out, peak, durations, jerks, starts }
    }

    /// When the profile has covered `s` (its speed is never negative, so this is one time).
    pub fn time_at(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        if s >= self.distance {
            return self.duration;
        }
        let (mut lo, mut hi) = (0.0, self.duration);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.at(mid).s < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The state at time `t` (clamped to the profile); the end is exactly `distance`.
    pub fn at(&self, t: f64) -> State {
        if t >= self.duration {
            return State { s: self.distance, v: self.v_out, a: 0.0, j: 0.0 };
        }
        let t = t.max(0.0);
        let mut t0 = 0.0;
        for k in 0..7 {
            let dk = self.durations[k];
            if t < t0 + dk || k == 6 {
                let [s, v, a] = advance(self.starts[k], self.jerks[k], t - t0);
                return State { s: s.min(self.distance), v, a, j: self.jerks[k] };
            }
            t0 += dk;
        }
        State { s: self.distance, v: self.v_out, a: 0.0, j: 0.0 }
    }
}

fn advance([s, v, a]: [f64; 3], j: f64, t: f64) -> [f64; 3] {
    [s + v * t + a * t * t / 2.0 + j * t * t * t / 6.0, v + a * t + j * t * t / 2.0, a + j * t]
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: Limits = Limits { v: 150.0, a: 600.0, j: 6000.0 };

    #[test]
    fn rest_to_rest_ends_at_rest_on_the_distance() {
        for d in [0.0, 0.01, 0.5, 10.0, 30.0, 200.0] {
            let p = Profile::new(d, 0.0, 0.0, LIM);
            assert_eq!(p.at(p.duration).s, d);
            let almost = p.at(p.duration - 1e-9);
            assert!((almost.s - d).abs() < 1e-6 && almost.v.abs() < 1e-4, "{d}: {almost:?}");
            assert!(p.peak <= LIM.v + 1e-9);
        }
    }

    #[test]
    fn long_moves_cruise_at_the_speed_limit() {
        // v·j ≥ a²: tj = 0.1 s, t2 = 0.15 s; accelerating covers 150·0.35/2 = 26.25 over 0.35 s.
        let p = Profile::new(200.0, 0.0, 0.0, LIM);
        assert!((p.peak - 150.0).abs() < 1e-9);
        assert!((p.duration - (2.0 * 0.35 + (200.0 - 52.5) / 150.0)).abs() < 1e-9);
    }

    #[test]
    fn profiles_end_on_their_distance_at_their_exit_speed() {
        for (d, a, b) in [(100.0f64, 50.0, 0.0f64), (100.0, 150.0, 150.0), (30.0, 20.0, 120.0), (5.0, 40.0, 40.0)] {
            let b = b.min(reachable(a, d, LIM.v, LIM));
            let p = Profile::new(d, a, b, LIM);
            let end = p.at(p.duration - 1e-9);
            assert!((end.s - d).abs() < 1e-6, "{d} {a} {b}: {end:?}");
            assert!((end.v - b).abs() < 1e-4, "{d} {a} {b}: {end:?}");
            assert!(end.a.abs() < 1e-3);
            assert!(p.peak <= LIM.v + 1e-9);
        }
    }

    #[test]
    fn reachable_speeds_are_reached_exactly_within_the_length() {
        let v = reachable(0.0, 10.0, LIM.v, LIM);
        assert!(v < LIM.v);
        assert!((change_distance(0.0, v, LIM) - 10.0).abs() < 1e-6);
    }
}
