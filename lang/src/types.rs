//! The types of the language (docs/language.md, 'Types, units and expressions').

use crate::units::Dim;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    /// A number with a dimension: NUMBER, LENGTH, SPEED, …
    Quantity(Dim),
    /// A percentage, such as `40%` (stored as the fraction 0.4).
    Percent,
    Bool,
    Str,
    Pose,
    Joints,
    /// A work-object frame: a translation and a rotation about z (`FRAME(x, y, z, yaw)`).
    Frame,
    /// `LIST OF T`: a list of values of one non-list type (docs/language.md, 'Lists').
    List(Elem),
    /// The type of an expression that already has an error; it matches everything, so one
    /// mistake is reported once.
    Error,
}

impl Type {
    pub const NUMBER: Type = Type::Quantity(Dim::NUMBER);
    pub const LENGTH: Type = Type::Quantity(Dim::LENGTH);
    pub const ANGLE: Type = Type::Quantity(Dim::ANGLE);
    pub const TIME: Type = Type::Quantity(Dim::TIME);
    pub const SPEED: Type = Type::Quantity(Dim::SPEED);
    pub const ANGSPEED: Type = Type::Quantity(Dim::ANGSPEED);

    /// The type for a name written in a declaration (upper-case), if there is one.
    /// `LIST OF T` is written with single spaces (the parser writes it so); a list of lists is none.
    pub fn from_name(name: &str) -> Option<Type> {
        if let Some(elem) = name.strip_prefix("LIST OF ") {
            return Elem::of(Type::from_name(elem)?).map(Type::List);
        }
        if let Some((_, d)) = Dim::NAMED.iter().find(|(n, _)| *n == name) {
            return Some(Type::Quantity(*d));
        }
        Some(match name {
            "PERCENT" => Type::Percent,
            "BOOL" => Type::Bool,
            "STRING" => Type::Str,
            "POSE" => Type::Pose,
            "JOINTS" => Type::Joints,
            "FRAME" => Type::Frame,
            _ => return None,
        })
    }

    pub const NAMES: &'static str =
        "NUMBER, LENGTH, ANGLE, TIME, SPEED, ANGSPEED, ACCEL, ANGACCEL, PERCENT, BOOL, STRING, POSE, JOINTS, FRAME";

    pub fn is_error(self) -> bool {
        self == Type::Error
    }

    /// True when a value of type `self` may stand where `expected` is wanted.
    pub fn fits(self, expected: Type) -> bool {
        self == expected || self.is_error() || expected.is_error()
    }

    /// The unit a bare number would need to have this type (`mm` for a LENGTH), for help texts.
    pub fn unit_hint(self) -> Option<&'static str> {
        Some(match self {
            Type::Quantity(d) if d == Dim::LENGTH => "mm",
            Type::Quantity(d) if d == Dim::ANGLE => "deg",
            Type::Quantity(d) if d == Dim::TIME => "s",
            Type::Quantity(d) if d == Dim::SPEED => "mm/s",
            Type::Quantity(d) if d == Dim::ANGSPEED => "deg/s",
            Type::Quantity(d) if d == Dim::ACCEL => "mm/s2",
            Type::Quantity(d) if d == Dim::ANGACCEL => "deg/s2",
            Type::Percent => "%",
            Type::Quantity(_)
            | Type::Bool
            | Type::Str
            | Type::Pose
            | Type::Joints
            | Type::Frame
            | Type::List(_)
            | Type::Error => return None,
        })
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Type::Quantity(d) => write!(f, "{d}"),
            Type::Percent => f.write_str("PERCENT"),
            Type::Bool => f.write_str("BOOL"),
            Type::Str => f.write_str("STRING"),
            Type::Pose => f.write_str("POSE"),
            Type::Joints => f.write_str("JOINTS"),
            Type::Frame => f.write_str("FRAME"),
            Type::List(e) => write!(f, "LIST OF {}", e.ty()),
            Type::Error => f.write_str("an invalid value"),
        }
    }
}

/// The type of a list's elements: any type but a list (and kept `Copy`, like [`Type`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Elem {
    Quantity(Dim),
    Percent,
    Bool,
    Str,
    Pose,
    Joints,
    Frame,
}

impl Elem {
    /// The element type for values of type `t`; none for a list or an invalid value.
    pub fn of(t: Type) -> Option<Elem> {
        Some(match t {
            Type::Quantity(d) => Elem::Quantity(d),
            Type::Percent => Elem::Percent,
            Type::Bool => Elem::Bool,
            Type::Str => Elem::Str,
            Type::Pose => Elem::Pose,
            Type::Joints => Elem::Joints,
            Type::Frame => Elem::Frame,
            Type::List(_) | Type::Error => return None,
        })
    }

    pub fn ty(self) -> Type {
        match self {
            Elem::Quantity(d) => Type::Quantity(d),
            Elem::Percent => Type::Percent,
            Elem::Bool => Type::Bool,
            Elem::Str => Type::Str,
            Elem::Pose => Type::Pose,
            Elem::Joints => Type::Joints,
            Elem::Frame => Type::Frame,
        }
    }
}
