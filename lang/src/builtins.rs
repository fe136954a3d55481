//! The built-in names of the language (reference §5 and §8) and their signatures.

use crate::span::Span;
use crate::types::Type;
use crate::units::Dim;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    Home,
    Pose,
    Joints,
    Offs,
    Fk,
    Ik,
    Dist,
    CurPos,
    Abs,
    Min,
    Max,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Atan2,
    Round,
    Floor,
}

pub const NAMES: [&str; 18] = [
    "home", "pose", "joints", "offs", "fk", "ik", "dist", "curpos", "abs", "min", "max", "sqrt", "sin", "cos", "tan",
    "atan2", "round", "floor",
];

const ALL: [Builtin; 18] = [
    Builtin::Home,
    Builtin::Pose,
    Builtin::Joints,
    Builtin::Offs,
    Builtin::Fk,
    Builtin::Ik,
    Builtin::Dist,
    Builtin::CurPos,
    Builtin::Abs,
    Builtin::Min,
    Builtin::Max,
    Builtin::Sqrt,
    Builtin::Sin,
    Builtin::Cos,
    Builtin::Tan,
    Builtin::Atan2,
    Builtin::Round,
    Builtin::Floor,
];

/// The built-in of this (lower-cased) name.
pub fn lookup(name: &str) -> Option<Builtin> {
    NAMES.iter().position(|n| *n == name).map(|i| ALL[i])
}

pub enum CallError {
    /// The accepted argument count, in words: "3 arguments".
    Arity(String),
    /// Argument `arg` has the wrong type.
    Type { arg: usize, expected: String, help: Option<String> },
}

fn exact(args: &[(Type, Span)], want: &[Type], ret: Type) -> Result<Type, CallError> {
    if args.len() != want.len() {
        let n = want.len();
        return Err(CallError::Arity(if n == 0 {
            "no arguments".into()
        } else {
            format!("{n} argument{}", if n == 1 { "" } else { "s" })
        }));
    }
    for (i, ((t, _), w)) in args.iter().zip(want).enumerate() {
        if !t.fits(*w) {
            return Err(CallError::Type { arg: i, expected: w.to_string(), help: None });
        }
    }
    Ok(ret)
}

fn is_numeric(t: Type) -> bool {
    matches!(t, Type::Quantity(_) | Type::Percent | Type::Error)
}

/// The result type of a call, or why it is wrong.
pub fn signature(b: Builtin, args: &[(Type, Span)]) -> Result<Type, CallError> {
    use Type as T;
    let l = T::LENGTH;
    let a = T::ANGLE;
    match b {
        Builtin::Home => exact(args, &[], T::Joints),
        Builtin::Pose => exact(args, &[l, l, l], T::Pose),
        Builtin::Joints => exact(args, &[a, a, a], T::Joints),
        Builtin::Offs => exact(args, &[T::Pose, l, l, l], T::Pose),
        Builtin::Fk => exact(args, &[T::Joints], T::Pose),
        Builtin::Ik => exact(args, &[T::Pose], T::Joints),
        Builtin::Dist => exact(args, &[T::Pose, T::Pose], l),
        Builtin::CurPos => exact(args, &[], T::Pose),
        Builtin::Sin | Builtin::Cos | Builtin::Tan => exact(args, &[a], T::NUMBER),
        Builtin::Round | Builtin::Floor => exact(args, &[T::NUMBER], T::NUMBER),
        Builtin::Abs => {
            if args.len() != 1 {
                return Err(CallError::Arity("1 argument".into()));
            }
            if !is_numeric(args[0].0) {
                return Err(CallError::Type { arg: 0, expected: "a number or a quantity".into(), help: None });
            }
            Ok(args[0].0)
        }
        Builtin::Min | Builtin::Max => {
            if args.len() < 2 {
                return Err(CallError::Arity("2 or more arguments".into()));
            }
            let first = args.iter().map(|(t, _)| *t).find(|t| !t.is_error()).unwrap_or(T::Error);
            for (i, (t, _)) in args.iter().enumerate() {
                if !is_numeric(*t) {
                    return Err(CallError::Type { arg: i, expected: "a number or a quantity".into(), help: None });
                }
                if !t.fits(first) {
                    return Err(CallError::Type {
                        arg: i,
                        expected: first.to_string(),
                        help: Some("all arguments must have the same type".into()),
                    });
                }
            }
            Ok(first)
        }
        Builtin::Sqrt => {
            if args.len() != 1 {
                return Err(CallError::Arity("1 argument".into()));
            }
            match args[0].0 {
                T::Error => Ok(T::Error),
                T::Quantity(d) => match d.sqrt() {
                    Some(r) => Ok(T::Quantity(r)),
                    None => Err(CallError::Type {
                        arg: 0,
                        expected: "a quantity whose unit has even powers".into(),
                        help: Some(format!("the square root of {} has no unit", Dim::unit_text(d))),
                    }),
                },
                _ => Err(CallError::Type { arg: 0, expected: "a number or a quantity".into(), help: None }),
            }
        }
        Builtin::Atan2 => {
            if args.len() != 2 {
                return Err(CallError::Arity("2 arguments".into()));
            }
            for (i, (t, _)) in args.iter().enumerate() {
                if !matches!(t, T::Quantity(_) | T::Error) {
                    return Err(CallError::Type { arg: i, expected: "a number or a quantity".into(), help: None });
                }
            }
            if !args[1].0.fits(args[0].0) {
                return Err(CallError::Type {
                    arg: 1,
                    expected: args[0].0.to_string(),
                    help: Some("both arguments of ATAN2 must have the same type".into()),
                });
            }
            Ok(a)
        }
    }
}
