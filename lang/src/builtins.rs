//! The built-in names of the language (docs/language.md, 'Built-in functions'): one table of
//! names, and their signatures.

use crate::span::Span;
use crate::types::Type;
use crate::units::Dim;

/// Declares [`Builtin`], its names and [`Builtin::ALL`] from one table. Each built-in's
/// signature is [`signature`] and its evaluation `eval::builtins`: both match on every variant.
macro_rules! builtins {
    ($($b:ident = $name:literal,)*) => {
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Builtin {
            $($b,)*
        }

        impl Builtin {
            /// Every built-in, in the table's order.
            pub const ALL: &'static [Builtin] = &[$(Builtin::$b,)*];

            /// The name, lower-cased as the AST stores names.
            pub fn name(self) -> &'static str {
                match self {
                    $(Builtin::$b => $name,)*
                }
            }
        }

        /// Every built-in name (lower-cased), in the table's order.
        pub const NAMES: &[&str] = &[$($name,)*];
    };
}

builtins! {
    Home = "home",
    Pose = "pose",
    Joints = "joints",
    Offs = "offs",
    Fk = "fk",
    Ik = "ik",
    Dist = "dist",
    CurPos = "curpos",
    Abs = "abs",
    Min = "min",
    Max = "max",
    Sqrt = "sqrt",
    Sin = "sin",
    Cos = "cos",
    Tan = "tan",
    Atan2 = "atan2",
    Round = "round",
    Floor = "floor",
    // Work-object frames (docs/language.md, 'Frames').
    Frame = "frame",
    ToBase = "tobase",
    InFrame = "inframe",
    // Lists (docs/language.md, 'Lists').
    Len = "len",
    Repeat = "repeat",
    Append = "append",
}

/// The built-in of this (lower-cased) name.
pub fn lookup(name: &str) -> Option<Builtin> {
    Builtin::ALL.iter().copied().find(|b| b.name() == name)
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
        Builtin::Frame => exact(args, &[l, l, l, a], T::Frame),
        Builtin::ToBase | Builtin::InFrame => exact(args, &[T::Frame, T::Pose], T::Pose),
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
                T::Percent | T::Bool | T::Str | T::Pose | T::Joints | T::Frame | T::List(_) => {
                    Err(CallError::Type { arg: 0, expected: "a number or a quantity".into(), help: None })
                }
            }
        }
        Builtin::Len | Builtin::Repeat | Builtin::Append => list_signature(b, args),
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

/// LEN(list), REPEAT(value, n) and APPEND(list, value) (a statement: the checker sees to that).
fn list_signature(b: Builtin, args: &[(Type, Span)]) -> Result<Type, CallError> {
    use crate::types::Elem;
    let want = if b == Builtin::Len { 1 } else { 2 };
    if args.len() != want {
        return Err(CallError::Arity(format!("{want} argument{}", if want == 1 { "" } else { "s" })));
    }
    let list_of = |t: Type| {
        if let Type::List(e) = t {
            Ok(Some(e))
        } else if t.is_error() {
            Ok(None)
        } else {
            Err(CallError::Type { arg: 0, expected: "a list".into(), help: None })
        }
    };
    if b == Builtin::Len {
        list_of(args[0].0).map(|_| Type::NUMBER)
    } else if b == Builtin::Repeat {
        let elem = Elem::of(args[0].0);
        if elem.is_none() && !args[0].0.is_error() {
            return Err(CallError::Type {
                arg: 0,
                expected: "a value that is not a list".into(),
                help: Some("lists of lists are not supported".into()),
            });
        }
        if !args[1].0.fits(Type::NUMBER) {
            return Err(CallError::Type { arg: 1, expected: Type::NUMBER.to_string(), help: None });
        }
        Ok(elem.map(Type::List).unwrap_or(Type::Error))
    } else {
        let Some(e) = list_of(args[0].0)? else { return Ok(Type::Error) };
        if !args[1].0.fits(e.ty()) {
            return Err(CallError::Type {
                arg: 1,
                expected: e.ty().to_string(),
                help: Some(format!("the list is {}", Type::List(e))),
            });
        }
        Ok(Type::List(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_consistent() {
        assert_eq!(NAMES.len(), Builtin::ALL.len());
        for (b, name) in Builtin::ALL.iter().zip(NAMES) {
            assert_eq!(b.name(), *name);
            assert_eq!(lookup(name), Some(*b));
        }
        assert_eq!(lookup("nothing"), None);
    }
}
