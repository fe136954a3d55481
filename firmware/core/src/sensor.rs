//! The firmware's filter for a joint read by a potentiometer (dissertation §3.3, Fig. 3.12): the
//! readings are noisy, so each is smoothed by an exponential filter
//! `y[n] = α·x[n] + (1 − α)·y[n−1]` before the controller sees it — less noise, at the cost of a
//! delay (the dissertation's complaint) — and the speed is the filtered angle's change over the
//! period. The twin's sensor model (`armc_runtime::servo_loop::Sensors`) runs this same code.

/// One joint's filter, stepped once a controller period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PotFilter {
    alpha: f64,
    period_s: f64,
    last: Option<f64>,
}

impl PotFilter {
    /// A filter of weight `alpha` (0 < α ≤ 1; 1 passes readings through) stepped every
    /// `period_s`.
    pub fn new(alpha: f64, period_s: f64) -> PotFilter {
        PotFilter { alpha, period_s, last: None }
    }

    /// One reading (rad): the filtered angle (rad) and speed (rad/s). The first reading is taken
    /// as it is, at rest.
    pub fn step(&mut self, reading: f64) -> (f64, f64) {
        match self.last {
            None => {
                self.last = Some(reading);
                (reading, 0.0)
            }
            Some(previous) => {
                let y = previous + self.alpha * (reading - previous);
                self.last = Some(y);
                (y, (y - previous) / self.period_s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_reaches_one_minus_the_weight_to_the_n() {
        let mut f = PotFilter::new(0.3, 0.1);
        f.step(0.0);
        let mut y = 0.0;
        for n in 1..=5 {
            let (p, v) = f.step(1.0);
            let expected = 1.0 - 0.7f64.powi(n);
            assert!((p - expected).abs() < 1e-12, "{n}: {p}");
            assert!((v - (p - y) / 0.1).abs() < 1e-9);
            y = p;
        }
        let mut through = PotFilter::new(1.0, 0.1);
        through.step(0.5);
        assert_eq!(through.step(2.0), (2.0, 15.0));
    }
}
