//! The arm's coordinates: joint angles (j1, j2, j3) and the actuated coordinates the servos turn
//! (j1, j2, φ = j2 + j3), in degrees (or their time derivatives). The conversion between them is
//! written here and nowhere else.

use core::ops::{Index, IndexMut};

/// Joint angles in degrees: base yaw j1, upper-arm elevation j2, elbow j3 relative to the upper arm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "std::vec::Vec<f64>", into = "[f64; 3]")
)]
pub struct Joints {
    pub j1: f64,
    pub j2: f64,
    pub j3: f64,
}

/// Actuated coordinates in degrees: j1, j2 and the forearm's absolute angle φ = j2 + j3 (what the
/// third servo turns through the parallelogram).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "std::vec::Vec<f64>", into = "[f64; 3]")
)]
pub struct Actuated {
    pub j1: f64,
    pub j2: f64,
    pub phi: f64,
}

impl Joints {
    #[inline]
    pub const fn new(j1: f64, j2: f64, j3: f64) -> Joints {
        Joints { j1, j2, j3 }
    }

    /// The actuated coordinates (j1, j2, j2 + j3). Linear, so it converts speeds too.
    #[inline]
    pub fn actuated(self) -> Actuated {
        Actuated { j1: self.j1, j2: self.j2, phi: self.j2 + self.j3 }
    }

    #[inline]
    pub const fn to_array(self) -> [f64; 3] {
        [self.j1, self.j2, self.j3]
    }

    /// Each angle through `f`.
    #[inline]
    pub fn map(self, mut f: impl FnMut(f64) -> f64) -> Joints {
        Joints { j1: f(self.j1), j2: f(self.j2), j3: f(self.j3) }
    }
}

impl Actuated {
    #[inline]
    pub const fn new(j1: f64, j2: f64, phi: f64) -> Actuated {
        Actuated { j1, j2, phi }
    }

    /// The joint angles (j1, j2, φ − j2). Linear, so it converts speeds too.
    #[inline]
    pub fn joints(self) -> Joints {
        Joints { j1: self.j1, j2: self.j2, j3: self.phi - self.j2 }
    }

    #[inline]
    pub const fn to_array(self) -> [f64; 3] {
        [self.j1, self.j2, self.phi]
    }

    /// Each coordinate through `f`.
    #[inline]
    pub fn map(self, mut f: impl FnMut(f64) -> f64) -> Actuated {
        Actuated { j1: f(self.j1), j2: f(self.j2), phi: f(self.phi) }
    }
}

/// Indexing (0, 1, 2 in order), arrays both ways, and comparison with an array.
macro_rules! triple {
    ($t:ident, $a:ident, $b:ident, $c:ident) => {
        impl Index<usize> for $t {
            type Output = f64;
            #[inline]
            fn index(&self, k: usize) -> &f64 {
                match k {
                    0 => &self.$a,
                    1 => &self.$b,
                    2 => &self.$c,
                    _ => panic!("coordinate index {k} is out of range 0..3"),
                }
            }
        }

        impl IndexMut<usize> for $t {
            #[inline]
            fn index_mut(&mut self, k: usize) -> &mut f64 {
                match k {
                    0 => &mut self.$a,
                    1 => &mut self.$b,
                    2 => &mut self.$c,
                    _ => panic!("coordinate index {k} is out of range 0..3"),
                }
            }
        }

        impl From<[f64; 3]> for $t {
            #[inline]
            fn from(v: [f64; 3]) -> $t {
                $t { $a: v[0], $b: v[1], $c: v[2] }
            }
        }

        /// Exactly three numbers (a description's `joints_deg = [0, 90, -90]`), or why not.
        #[cfg(feature = "std")]
        impl TryFrom<std::vec::Vec<f64>> for $t {
            type Error = std::string::String;
            fn try_from(v: std::vec::Vec<f64>) -> Result<$t, Self::Error> {
                <[f64; 3]>::try_from(v.as_slice())
                    .map($t::from)
                    .map_err(|_| std::format!("{} numbers where exactly 3 are needed", v.len()))
            }
        }

        impl From<$t> for [f64; 3] {
            #[inline]
            fn from(v: $t) -> [f64; 3] {
                v.to_array()
            }
        }

        impl PartialEq<[f64; 3]> for $t {
            #[inline]
            fn eq(&self, other: &[f64; 3]) -> bool {
                self.to_array() == *other
            }
        }
    };
}

triple!(Joints, j1, j2, j3);
triple!(Actuated, j1, j2, phi);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_conversions_are_inverse() {
        let q = Joints::new(10.0, 90.0, -90.0);
        assert_eq!(q.actuated(), Actuated::new(10.0, 90.0, 0.0));
        assert_eq!(q.actuated().joints(), q);
        let mut c = Actuated::from([1.0, 2.0, 3.0]);
        c[2] += 1.0;
        assert_eq!(c, [1.0, 2.0, 4.0]);
        assert_eq!(c.joints()[2], 2.0);
    }
}
