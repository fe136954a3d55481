//! Expressions: literals, names, fields, operators and dimensional analysis (E200, E201).

use super::walk::strip_parens;
use super::{Checker, Global, Resolved};
use crate::ast::*;
use crate::builtins::Builtin;
use crate::diag::Code;
use crate::types::Type;
use crate::units::{Dim, Unit};

/// The unit a bare number needs in a slot of type `want`: the number as written with that unit, or
/// both scales where either could be meant (a TIME: `1500ms` or `1500s`, never one silently).
pub(crate) fn bare_number_help(sign: &str, text: String, want: Type) -> Option<String> {
    let unit = want.unit_hint()?;
    Some(match unit {
        "s" => format!("write {sign}{text}ms or {sign}{text}s"),
        "deg" => format!("write {sign}{text}deg (or {sign}{text}rad)"),
        _ => format!("write {sign}{text}{unit}"),
    })
}

impl Checker<'_> {
    pub(super) fn number_help(&self, e: &Expr, want: Type) -> Option<String> {
        let inner = strip_parens(e);
        let (neg, lit) = match &inner.kind {
            ExprKind::Neg(x) => (true, strip_parens(x)),
            ExprKind::Number(..)
            | ExprKind::Bool(_)
            | ExprKind::Str(_)
            | ExprKind::Name(_)
            | ExprKind::Call { .. }
            | ExprKind::Field { .. }
            | ExprKind::Not(_)
            | ExprKind::Binary { .. }
            | ExprKind::Paren(_)
            | ExprKind::List(_)
            | ExprKind::Index { .. }
            | ExprKind::Error => (false, inner),
        };
        if let ExprKind::Number(v, Unit::None) = lit.kind {
            return bare_number_help(if neg { "-" } else { "" }, armc_robot::fmt::number(v), want);
        }
        None
    }

    // ---- expressions ----------------------------------------------------------------------

    /// The type of an expression, recorded in [`super::Checked`].
    pub(super) fn expr(&mut self, e: &Expr) -> Type {
        let t = self.expr_kind(e);
        self.out.set_type(e.id, t);
        t
    }

    fn expr_kind(&mut self, e: &Expr) -> Type {
        match &e.kind {
            ExprKind::Number(_, u) => match u.dim() {
                Some(d) => Type::Quantity(d),
                None => Type::Percent,
            },
            ExprKind::Bool(_) => Type::Bool,
            ExprKind::Str(_) => Type::Str,
            ExprKind::Error => Type::Error,
            ExprKind::Paren(x) => self.expr(x),
            ExprKind::Name(n) => match self.lookup(&n.name) {
                None => {
                    self.unknown_name(n);
                    Type::Error
                }
                Some(r) => {
                    self.mark_used(r);
                    self.record_use(n, r);
                    match r {
                        Resolved::Local(i) => self.locals[i].ty,
                        Resolved::Global(Global::Const(i)) => self.const_types[i],
                        Resolved::Global(Global::Routine(_)) => {
                            self.err(Code::E201, n.span, format!("`{}` is a routine, not a value", n.name)).help =
                                Some(format!("call it: {}(...)", n.name));
                            Type::Error
                        }
                        Resolved::Builtin(Builtin::Home) => Type::Joints,
                        Resolved::Builtin(_) => {
                            self.err(Code::E201, n.span, format!("`{}` is a built-in function, not a value", n.name))
                                .help = Some(format!("call it: {}(...)", n.name.to_ascii_uppercase()));
                            Type::Error
                        }
                    }
                }
            },
            ExprKind::Call { name, args } => self.call(name, args, e.span),
            ExprKind::List(items) => self.list_literal(e, items),
            ExprKind::Index { base, index } => self.index(base, index),
            ExprKind::Field { base, field } => {
                let t = self.expr(base);
                let (fields, ty): (&[&str], Type) = match t {
                    Type::Pose => (&["x", "y", "z"], Type::LENGTH),
                    Type::Joints => (&["j1", "j2", "j3"], Type::ANGLE),
                    Type::Frame if field.name == "yaw" => (&["yaw"], Type::ANGLE),
                    Type::Frame => (&["x", "y", "z", "yaw"], Type::LENGTH),
                    Type::Error => return Type::Error,
                    other @ (Type::Quantity(_) | Type::Percent | Type::Bool | Type::Str | Type::List(_)) => {
                        self.err(Code::E201, field.span, format!("{other} has no fields")).help = Some(
                            "fields belong to POSE (x, y, z), JOINTS (j1, j2, j3) and FRAME (x, y, z, yaw)".into(),
                        );
                        return Type::Error;
                    }
                };
                if fields.contains(&field.name.as_str()) {
                    ty
                } else {
                    self.err(Code::E200, field.span, format!("{t} has no field `{}`", field.name)).help =
                        Some(format!("its fields are {}", fields.join(", ")));
                    Type::Error
                }
            }
            ExprKind::Neg(x) => {
                let t = self.expr(x);
                match t {
                    Type::Quantity(_) | Type::Percent | Type::Error => t,
                    other @ (Type::Bool | Type::Str | Type::Pose | Type::Joints | Type::Frame | Type::List(_)) => {
                        self.mismatch(x.span, "a number or a quantity", other).primary_label =
                            Some("cannot be negated".into());
                        Type::Error
                    }
                }
            }
            ExprKind::Not(x) => {
                let t = self.expr(x);
                if !t.fits(Type::Bool) {
                    self.mismatch(x.span, "BOOL", t).primary_label = Some("NOT needs a BOOL".into());
                }
                Type::Bool
            }
            ExprKind::Binary { op, lhs, rhs } => self.binary(e, *op, lhs, rhs),
        }
    }

    pub(super) fn binary(&mut self, e: &Expr, op: BinOp, lhs: &Expr, rhs: &Expr) -> Type {
        let a = self.expr(lhs);
        let b = self.expr(rhs);
        if a.is_error() || b.is_error() {
            return match op {
                BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => Type::Bool,
                BinOp::And | BinOp::Or => Type::Bool,
                BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div | BinOp::IntDiv | BinOp::Mod => Type::Error,
            };
        }
        use Type::{Percent, Quantity};
        let result = match op {
            BinOp::And | BinOp::Or => {
                for (x, t) in [(lhs, a), (rhs, b)] {
                    if t != Type::Bool {
                        self.mismatch(x.span, "BOOL", t).primary_label =
                            Some(format!("{} needs BOOL values", op.symbol()));
                    }
                }
                return Type::Bool;
            }
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
                let ok = a == b
                    && match a {
                        Quantity(_) | Percent => true,
                        Type::Bool | Type::Str => matches!(op, BinOp::Eq | BinOp::Ne),
                        Type::Pose | Type::Joints | Type::Frame | Type::List(_) | Type::Error => false,
                    };
                if ok {
                    return Type::Bool;
                }
                if let (Type::List(_), true) = (a, a == b) {
                    self.err(Code::E201, e.span, format!("lists cannot be compared with {}", op.symbol())).help =
                        Some("compare their elements in a loop: FOR i = 1 TO LEN(a) DO ... a[i] ... END".into());
                    return Type::Bool;
                }
                if a == b {
                    let help =
                        if a == Type::Frame { "compare their fields" } else { "compare their fields, or use DIST" };
                    self.err(Code::E201, e.span, format!("{a} values cannot be compared with {}", op.symbol())).help =
                        Some(help.into());
                    return Type::Bool;
                }
                None
            }
            BinOp::Add | BinOp::Sub => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(a),
                (Percent, Percent) => Some(Percent),
                _ => None,
            },
            BinOp::Mul => match (a, b) {
                (Quantity(x), Quantity(y)) => match x.mul(y) {
                    Some(d) => Some(Quantity(d)),
                    None => return self.dim_overflow(e),
                },
                (Quantity(d), Percent) | (Percent, Quantity(d)) => {
                    Some(if d == Dim::NUMBER { Percent } else { Quantity(d) })
                }
                _ => None,
            },
            BinOp::Div => match (a, b) {
                (Quantity(x), Quantity(y)) => match x.div(y) {
                    Some(d) => Some(Quantity(d)),
                    None => return self.dim_overflow(e),
                },
                (Percent, Percent) => Some(Type::NUMBER),
                _ => None,
            },
            BinOp::IntDiv => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(Type::NUMBER),
                _ => None,
            },
            BinOp::Mod => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(a),
                _ => None,
            },
        };
        if let Some(t) = result {
            return t;
        }
        // A mismatch: name both types, and suggest a unit for a bare number.
        let (bare, other) = if a == Type::NUMBER { (lhs, b) } else { (rhs, a) };
        let same_unit_needed = matches!(op, BinOp::Add | BinOp::Sub | BinOp::Mod | BinOp::IntDiv) || op.is_comparison();
        let help = if same_unit_needed && (a == Type::NUMBER) != (b == Type::NUMBER) {
            self.number_help(bare, other)
        } else if op == BinOp::Div && a == Percent && b == Type::NUMBER {
            Some("scale a percentage by multiplying: write p * 0.5 for half of p".into())
        } else {
            None
        };
        let msg = match op {
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
                format!("cannot compare {a} with {b}")
            }
            BinOp::Add => format!("cannot add {b} to {a}"),
            BinOp::Sub => format!("cannot subtract {b} from {a}"),
            BinOp::Or | BinOp::And | BinOp::Mul | BinOp::Div | BinOp::IntDiv | BinOp::Mod => {
                format!("cannot apply {} to {a} and {b}", op.symbol())
            }
        };
        let d = self.err(Code::E201, e.span, msg);
        d.labels.push(crate::diag::Label { span: lhs.span, message: format!("this is {a}") });
        d.labels.push(crate::diag::Label { span: rhs.span, message: format!("this is {b}") });
        d.help = help.or_else(|| {
            (a == Percent || b == Percent).then(|| {
                "a percentage scales a value by multiplication (50% * 100mm); other mixes are not allowed".into()
            })
        });
        if op.is_comparison() {
            Type::Bool
        } else {
            Type::Error
        }
    }

    pub(super) fn dim_overflow(&mut self, e: &Expr) -> Type {
        self.err(Code::E201, e.span, "the unit of this value has too large a power");
        Type::Error
    }
}
