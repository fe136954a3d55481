//! Jerk-limited (S-curve) rest-to-rest profiles in one dimension: the time-optimal motion over a
//! distance under limits on speed, acceleration and jerk (the classic seven-phase profile).

/// Limits of a one-dimensional motion: speed, acceleration and jerk, all positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

impl Limits {
    /// The limits of the same motion played `k` times faster (k < 1: slower).
    pub fn time_scaled(self, k: f64) -> Limits {
        Limits { v: self.v * k, a: self.a * k * k, j: self.j * k * k * k }
    }
}

/// A rest-to-rest S-curve over `distance`: seven phases of constant jerk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SCurve {
    pub distance: f64,
    /// Phase durations.
    durations: [f64; 7],
    jerk: f64,
    /// Position, speed and acceleration at the start of each phase.
    starts: [[f64; 3]; 7],
    pub duration: f64,
    pub peak_speed: f64,
}

/// Position, speed, acceleration and jerk at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct State {
    pub s: f64,
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

impl SCurve {
    /// The time-optimal profile for a distance (≥ 0) under the limits.
    pub fn new(distance: f64, lim: Limits) -> SCurve {
        let d = distance.max(0.0);
        let (v, a, j) = (lim.v, lim.a, lim.j);
        // Acceleration phase: jerk time tj, constant-acceleration time t2, cruise time tv.
        let (tj, t2, tv);
        let (tj_v, t2_v) = if v * j >= a * a { (a / j, v / a - a / j) } else { ((v / j).sqrt(), 0.0) };
        let peak_v = j * tj_v * (tj_v + t2_v);
        let accel_time = 2.0 * tj_v + t2_v;
        if d >= peak_v * accel_time {
            tj = tj_v;
            t2 = t2_v;
            tv = (d - peak_v * accel_time) / v;
        } else if d >= 2.0 * a * a * a / (j * j) {
            // The acceleration limit is reached, the speed limit is not.
            tj = a / j;
            let ta = (tj + (tj * tj + 4.0 * d / a).sqrt()) / 2.0;
            t2 = (ta - 2.0 * tj).max(0.0);
            tv = 0.0;
        } else {
            tj = (d / (2.0 * j)).cbrt();
            t2 = 0.0;
            tv = 0.0;
        }
        let durations = [tj, t2, tj, tv, tj, t2, tj];
        let jerks = [j, 0.0, -j, 0.0, -j, 0.0, j];
        let mut starts = [[0.0; 3]; 7];
        let mut st = [0.0f64; 3];
        for k in 0..7 {
            starts[k] = st;
            st = advance(st, jerks[k], durations[k]);
        }
        SCurve {
            distance: d,
            durations,
            jerk: j,
            starts,
            duration: durations.iter().sum(),
            peak_speed: j * tj * (tj + t2),
        }
    }

    /// How long the acceleration part lasts; by symmetry, the braking part too.
    pub fn accel_time(&self) -> f64 {
        self.durations[0] + self.durations[1] + self.durations[2]
    }

    /// The state at time t (clamped to the profile); the end is exactly `distance`, at rest.
    pub fn at(&self, t: f64) -> State {
        if t <= 0.0 {
            return State { j: if self.distance > 0.0 { self.jerk } else { 0.0 }, ..State::default() };
        }
        if t >= self.duration {
            return State { s: self.distance, ..State::default() };
        }
        let jerks = [self.jerk, 0.0, -self.jerk, 0.0, -self.jerk, 0.0, self.jerk];
        let mut t0 = 0.0;
        for k in 0..7 {
            let dk = self.durations[k];
            if t < t0 + dk || k == 6 {
                let [s, v, a] = advance(self.starts[k], jerks[k], t - t0);
                return State { s: s.min(self.distance), v, a, j: jerks[k] };
            }
            t0 += dk;
        }
        State { s: self.distance, ..State::default() }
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
    fn the_three_cases_end_at_rest_on_the_distance() {
        for d in [0.0, 0.5, 10.0, 30.0, 200.0] {
            let p = SCurve::new(d, LIM);
            let end = p.at(p.duration);
            assert_eq!(end.s, d);
            let almost = p.at(p.duration - 1e-9);
            assert!((almost.s - d).abs() < 1e-6 && almost.v.abs() < 1e-4, "{d}: {almost:?}");
            assert!(p.peak_speed <= LIM.v + 1e-9);
        }
    }

    #[test]
    fn long_moves_cruise_at_the_speed_limit() {
        // v·j ≥ a²: tj = 0.1 s, t2 = 0.15 s; accelerating covers 150·0.35 = 52.5 over 0.35 s.
        let p = SCurve::new(200.0, LIM);
        assert!((p.peak_speed - 150.0).abs() < 1e-9);
        assert!((p.duration - (2.0 * 0.35 + (200.0 - 52.5) / 150.0)).abs() < 1e-9);
    }
}
