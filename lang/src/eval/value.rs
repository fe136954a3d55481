//! The values a program computes, and how PRINT and messages show them.

use crate::units::Dim;
use armc_robot::fmt::number;
use armc_robot::kinematics::Point;
use armc_robot::Joints;
use std::sync::Arc as Rc;

/// PRINT shows at most this many elements of a list (then how many more), so that printing a
/// long list in a loop does not fill memory with text.
pub const SHOWN_ELEMENTS: usize = 100;

#[derive(Debug, PartialEq)]
pub enum Value {
    /// A quantity: its value in internal units (mm, deg, s) and its dimension.
    Q(f64, Dim),
    /// A percentage, as a fraction.
    Pct(f64),
    Bool(bool),
    Str(Rc<str>),
    Pose(Point),
    Joints(Joints),
    /// A work-object frame.
    Frame(super::WorkFrame),
    /// A list (docs/language.md, 'Lists'): shared until one holder changes it (copy on write),
    /// so assigning and passing a list copy its value without copying its elements.
    List(Rc<Vec<Value>>),
}

/// By hand rather than derived so that it inlines: reading a variable clones its value, and the
/// derived clone, a call, wrote the value in pieces that the caller then read back whole (a
/// stalled store forwarding, the largest cost of evaluating expressions).
impl Clone for Value {
    #[inline(always)]
    fn clone(&self) -> Self {
        match self {
            Value::Q(v, d) => Value::Q(*v, *d),
            Value::Pct(v) => Value::Pct(*v),
            Value::Bool(b) => Value::Bool(*b),
            Value::Str(s) => Value::Str(Rc::clone(s)),
            Value::Pose(p) => Value::Pose(*p),
            Value::Joints(j) => Value::Joints(*j),
            Value::Frame(w) => Value::Frame(*w),
            Value::List(items) => Value::List(Rc::clone(items)),
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Q(v, d) if *d == Dim::NUMBER => write!(f, "{}", number(*v)),
            Value::Q(v, d) => write!(f, "{}{}", number(*v), d.unit_text()),
            Value::Pct(v) => write!(f, "{}%", number(v * 100.0)),
            Value::Bool(b) => f.write_str(if *b { "TRUE" } else { "FALSE" }),
            Value::Str(s) => f.write_str(s),
            Value::Pose(p) => write!(f, "POSE({}mm, {}mm, {}mm)", number(p[0]), number(p[1]), number(p[2])),
            Value::Joints(j) => write!(f, "JOINTS({}deg, {}deg, {}deg)", number(j[0]), number(j[1]), number(j[2])),
            Value::Frame(w) => write!(f, "{w}"),
            Value::List(items) => {
                f.write_str("[")?;
                for (i, v) in items.iter().take(SHOWN_ELEMENTS).enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{v}")?;
                }
                if items.len() > SHOWN_ELEMENTS {
                    write!(f, ", … {} more", items.len() - SHOWN_ELEMENTS)?;
                }
                f.write_str("]")
            }
        }
    }
}
