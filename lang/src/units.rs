//! Units and dimensions (docs/language.md, 'Types, units and expressions').
//!
//! A quantity's dimension is a product of length L, angle A and time T with integer exponents.
//! Internally lengths are millimetres, angles degrees and times seconds.

use std::fmt;

/// A dimension L^l · A^a · T^t.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub l: i8,
    pub a: i8,
    pub t: i8,
}

impl Dim {
    pub const NUMBER: Dim = Dim { l: 0, a: 0, t: 0 };
    pub const LENGTH: Dim = Dim { l: 1, a: 0, t: 0 };
    pub const ANGLE: Dim = Dim { l: 0, a: 1, t: 0 };
    pub const TIME: Dim = Dim { l: 0, a: 0, t: 1 };
    pub const SPEED: Dim = Dim { l: 1, a: 0, t: -1 };
    pub const ANGSPEED: Dim = Dim { l: 0, a: 1, t: -1 };
    pub const ACCEL: Dim = Dim { l: 1, a: 0, t: -2 };
    pub const ANGACCEL: Dim = Dim { l: 0, a: 1, t: -2 };

    /// The named dimensions, with their type names.
    pub const NAMED: [(&'static str, Dim); 8] = [
        ("NUMBER", Dim::NUMBER),
        ("LENGTH", Dim::LENGTH),
        ("ANGLE", Dim::ANGLE),
        ("TIME", Dim::TIME),
        ("SPEED", Dim::SPEED),
        ("ANGSPEED", Dim::ANGSPEED),
        ("ACCEL", Dim::ACCEL),
        ("ANGACCEL", Dim::ANGACCEL),
    ];

    /// `None` when an exponent would leave the i8 range (a program multiplying a length into
    /// itself over a hundred times); the checker reports that as a type error.
    #[allow(clippy::should_implement_trait)] // fallible, unlike ops::Mul
    pub fn mul(self, o: Dim) -> Option<Dim> {
        Some(Dim { l: self.l.checked_add(o.l)?, a: self.a.checked_add(o.a)?, t: self.t.checked_add(o.t)? })
    }

    #[allow(clippy::should_implement_trait)] // fallible, unlike ops::Div
    pub fn div(self, o: Dim) -> Option<Dim> {
        Some(Dim { l: self.l.checked_sub(o.l)?, a: self.a.checked_sub(o.a)?, t: self.t.checked_sub(o.t)? })
    }

    /// The square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        (self.l % 2 == 0 && self.a % 2 == 0 && self.t % 2 == 0).then_some(Dim {
            l: self.l / 2,
            a: self.a / 2,
            t: self.t / 2,
        })
    }

    pub fn name(self) -> Option<&'static str> {
        Dim::NAMED.iter().find(|(_, d)| *d == self).map(|(n, _)| *n)
    }

    /// The internal unit of this dimension, for printing values: `mm`, `deg/s`, `mm^2`.
    pub fn unit_text(self) -> String {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (sym, e) in [("mm", self.l), ("deg", self.a), ("s", self.t)] {
            let part = |e: i8| if e == 1 { sym.to_string() } else { format!("{sym}^{e}") };
            match e.cmp(&0) {
                std::cmp::Ordering::Greater => num.push(part(e)),
                std::cmp::Ordering::Less => den.push(part(-e)),
                std::cmp::Ordering::Equal => {}
            }
        }
        let num = if num.is_empty() && !den.is_empty() { "1".to_string() } else { num.join("*") };
        if den.is_empty() {
            num
        } else {
            format!("{num}/{}", den.join("/"))
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.name() {
            Some(n) => f.write_str(n),
            None => write!(f, "a quantity in {}", self.unit_text()),
        }
    }
}

/// A unit suffix as written after a number literal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unit {
    None,
    Mm,
    Cm,
    M,
    Deg,
    Rad,
    Ms,
    S,
    Percent,
    MmPerS,
    CmPerS,
    MPerS,
    DegPerS,
    RadPerS,
    MmPerS2,
    MPerS2,
    DegPerS2,
    RadPerS2,
}

/// Every unit suffix with its unit.
pub const SUFFIXES: [(&str, Unit); 17] = [
    ("mm", Unit::Mm),
    ("cm", Unit::Cm),
    ("m", Unit::M),
    ("deg", Unit::Deg),
    ("rad", Unit::Rad),
    ("ms", Unit::Ms),
    ("s", Unit::S),
    ("%", Unit::Percent),
    ("mm/s", Unit::MmPerS),
    ("cm/s", Unit::CmPerS),
    ("m/s", Unit::MPerS),
    ("deg/s", Unit::DegPerS),
    ("rad/s", Unit::RadPerS),
    ("mm/s2", Unit::MmPerS2),
    ("m/s2", Unit::MPerS2),
    ("deg/s2", Unit::DegPerS2),
    ("rad/s2", Unit::RadPerS2),
];

impl Unit {
    /// The unit for a suffix; exact and case-sensitive.
    pub fn from_suffix(s: &str) -> Option<Unit> {
        SUFFIXES.iter().find(|(t, _)| *t == s).map(|(_, u)| *u)
    }

    pub fn suffix(self) -> &'static str {
        SUFFIXES.iter().find(|(_, u)| *u == self).map(|(t, _)| *t).unwrap_or("")
    }

    /// How a value in this unit becomes internal: (power of ten, then a factor). Powers of ten
    /// are applied to the decimal literal before rounding, so `0.1m` is exactly `100` mm.
    pub fn scale(self) -> (i32, f64) {
        let rad = 180.0 / std::f64::consts::PI;
        match self {
            Unit::None | Unit::Mm | Unit::Deg | Unit::S | Unit::MmPerS | Unit::DegPerS => (0, 1.0),
            Unit::MmPerS2 | Unit::DegPerS2 => (0, 1.0),
            Unit::Cm | Unit::CmPerS => (1, 1.0),
            Unit::M | Unit::MPerS | Unit::MPerS2 => (3, 1.0),
            Unit::Ms => (-3, 1.0),
            Unit::Percent => (-2, 1.0),
            Unit::Rad | Unit::RadPerS | Unit::RadPerS2 => (0, rad),
        }
    }

    /// The dimension; `None` for a percentage, which is a type of its own.
    pub fn dim(self) -> Option<Dim> {
        Some(match self {
            Unit::None => Dim::NUMBER,
            Unit::Mm | Unit::Cm | Unit::M => Dim::LENGTH,
            Unit::Deg | Unit::Rad => Dim::ANGLE,
            Unit::Ms | Unit::S => Dim::TIME,
            Unit::Percent => return None,
            Unit::MmPerS | Unit::CmPerS | Unit::MPerS => Dim::SPEED,
            Unit::DegPerS | Unit::RadPerS => Dim::ANGSPEED,
            Unit::MmPerS2 | Unit::MPerS2 => Dim::ACCEL,
            Unit::DegPerS2 | Unit::RadPerS2 => Dim::ANGACCEL,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimensions_multiply_and_name_themselves() {
        assert_eq!(Dim::LENGTH.div(Dim::TIME), Some(Dim::SPEED));
        assert_eq!(Dim::SPEED.div(Dim::TIME).map(|d| d.to_string()), Some("ACCEL".into()));
        assert_eq!(Dim::LENGTH.mul(Dim::LENGTH).unwrap().to_string(), "a quantity in mm^2");
        assert_eq!(Dim::NUMBER.div(Dim::TIME).unwrap().unit_text(), "1/s");
        assert_eq!(Dim::LENGTH.mul(Dim::LENGTH).unwrap().sqrt(), Some(Dim::LENGTH));
        assert_eq!(Dim::LENGTH.sqrt(), None);
        assert_eq!(Dim { l: 127, a: 0, t: 0 }.mul(Dim::LENGTH), None);
    }
}
