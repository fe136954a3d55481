//! The joint limits and the one check of them: j1, j2, j3 and φ = j2 + j3 each within
//! [min, max], with a tolerance. The checker, the planner, the twin, the serial host and the
//! firmware all call [`Limits::check`].

use crate::coords::Joints;
use crate::fmt::Number;
use core::fmt;

/// The evaluator's and planner's tolerance: limits are inclusive, with this many degrees to spare.
pub const LIMIT_TOLERANCE_DEG: f64 = 1e-9;

/// The names of the four limited coordinates, in checking order.
pub const LIMIT_NAMES: [&str; 4] = ["j1", "j2", "j3", "φ = j2 + j3"];

/// [min, max] in degrees of j1, j2, j3 and φ = j2 + j3 (the linkage's limit).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Limits {
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub j1_deg: [f64; 2],
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub j2_deg: [f64; 2],
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub j3_deg: [f64; 2],
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub phi_deg: [f64; 2],
}

/// A broken limit: which coordinate, its value and how far past the limit it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitBreak {
    /// 0: j1, 1: j2, 2: j3, 3: φ.
    pub coordinate: usize,
    pub value: f64,
    pub limit: [f64; 2],
    /// Degrees beyond the nearest limit (positive).
    pub by: f64,
}

impl Limits {
    /// The limits of coordinate `k` (0: j1, 1: j2, 2: j3, 3 and above: φ).
    #[inline]
    pub fn limit(&self, k: usize) -> [f64; 2] {
        match k {
            0 => self.j1_deg,
            1 => self.j2_deg,
            2 => self.j3_deg,
            _ => self.phi_deg,
        }
    }

    /// The first limit `q` breaks by more than `tolerance_deg`, if any (j1, j2, j3, then φ).
    #[inline]
    pub fn check(&self, q: Joints, tolerance_deg: f64) -> Result<(), LimitBreak> {
        let values = [q.j1, q.j2, q.j3, q.actuated().phi];
        for (k, v) in values.into_iter().enumerate() {
            let [lo, hi] = self.limit(k);
            let by = if v < lo - tolerance_deg {
                lo - v
            } else if v > hi + tolerance_deg {
                v - hi
            } else {
                continue;
            };
            return Err(LimitBreak { coordinate: k, value: v, limit: [lo, hi], by });
        }
        Ok(())
    }
}

/// "j2 = 130.00° is 5.00° above its maximum (limits 42.5° … 125°)".
impl fmt::Display for LimitBreak {
    #[inline]
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [lo, hi] = self.limit;
        let side = if self.value < lo { "below its minimum" } else { "above its maximum" };
        write!(f, "{} = {:.2}° is ", LIMIT_NAMES[self.coordinate], self.value)?;
        if self.by >= 0.01 {
            write!(f, "{:.2}", self.by)?;
        } else {
            write!(f, "{:.2e}", self.by)?;
        }
        write!(f, "° {side} (limits {}° … {}°)", Number(lo), Number(hi))
    }
}

#[cfg(feature = "std")]
impl LimitBreak {
    #[inline]
    pub fn describe(&self) -> std::string::String {
        std::format!("{self}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::EEZYBOT_MK2;

    #[test]
    fn the_linkage_limit_is_checked_on_phi() {
        let l = EEZYBOT_MK2.limits;
        assert_eq!(l.check(Joints::new(0.0, 90.0, -90.0), LIMIT_TOLERANCE_DEG), Ok(()));
        let b = l.check(Joints::new(0.0, 100.0, -70.0), LIMIT_TOLERANCE_DEG).unwrap_err();
        assert_eq!((b.coordinate, b.value, b.by), (3, 30.0, 10.0));
        assert_eq!(l.check(Joints::new(45.0005, 90.0, -90.0), 0.001), Ok(()));
        assert!(l.check(Joints::new(45.0005, 90.0, -90.0), LIMIT_TOLERANCE_DEG).is_err());
    }

    #[cfg(feature = "std")]
    #[test]
    fn a_break_says_which_limit_and_by_how_much() {
        let b = EEZYBOT_MK2.limits.check(Joints::new(0.0, 42.0, -60.0), LIMIT_TOLERANCE_DEG).unwrap_err();
        assert_eq!(b.describe(), "j2 = 42.00° is 0.50° below its minimum (limits 42.5° … 125°)");
        let b = EEZYBOT_MK2.limits.check(Joints::new(45.001, 90.0, -90.0), LIMIT_TOLERANCE_DEG).unwrap_err();
        assert_eq!(b.describe(), "j1 = 45.00° is 1.00e-3° above its maximum (limits -45° … 45°)");
    }
}
