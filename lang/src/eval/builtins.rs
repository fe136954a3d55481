//! The built-in functions' evaluation: one arm per [`Builtin`], no wildcard, so a built-in
//! added to the table cannot be left without one.

use super::failures::reach_error;
use super::{stop, Evaluator, Stop, Value, WorkFrame, R};
use crate::ast::Expr;
use crate::builtins::Builtin;
use crate::diag::Code;
use crate::units::Dim;
use armc_robot::geometry;
use armc_robot::kinematics::Point;
use armc_robot::Joints;

impl<'p> Evaluator<'p> {
    /// Evaluates a built-in called at `e` (HOME, a name, has no arguments).
    pub(super) fn builtin(&mut self, b: Builtin, e: &'p Expr, args: &'p [Expr]) -> R<Value> {
        let mut vals = Vec::with_capacity(args.len());
        for a in args {
            vals.push(self.expr(a)?);
        }
        let bad = |me: &Self, what: &str| me.internal(e.span, &format!("{} needs {what}", b.name().to_uppercase()));
        let num = |me: &Self, i: usize| match vals.get(i) {
            Some(Value::Q(x, _) | Value::Pct(x)) => Ok(*x),
            _ => Err(bad(me, "numbers")),
        };
        let pose = |me: &Self, i: usize| match vals.get(i) {
            Some(Value::Pose(p)) => Ok(*p),
            _ => Err(bad(me, "a POSE")),
        };
        // A result of the first argument's type (ABS, MIN, MAX).
        let same = |me: &Self, v: f64| match vals.first() {
            Some(Value::Pct(_)) => Ok(Value::Pct(v)),
            Some(Value::Q(_, d)) => Ok(Value::Q(v, *d)),
            _ => Err(bad(me, "numbers")),
        };
        let all = |me: &Self| (0..vals.len()).map(|i| num(me, i)).collect::<R<Vec<f64>>>();
        let domain = |me: &Self, msg: String| Err(stop(Code::E402, e.span, msg).into_context(me));
        let finite_pose = |me: &Self, p: Point| -> R<Value> {
            if p.iter().all(|v| v.is_finite()) {
                Ok(Value::Pose(p))
            } else {
                Err(stop(Code::E402, e.span, "the result is too large to be a position").into_context(me))
            }
        };
        Ok(match b {
            Builtin::Home => Value::Joints(self.robot.home.joints_deg),
            Builtin::Pose => finite_pose(self, [num(self, 0)?, num(self, 1)?, num(self, 2)?])?,
            Builtin::Joints => Value::Joints(Joints::new(num(self, 0)?, num(self, 1)?, num(self, 2)?)),
            Builtin::Offs => {
                let p = pose(self, 0)?;
                finite_pose(self, [p[0] + num(self, 1)?, p[1] + num(self, 2)?, p[2] + num(self, 3)?])?
            }
            Builtin::Fk => match vals.first() {
                Some(Value::Joints(j)) => Value::Pose(self.robot.fk(*j)),
                _ => return Err(bad(self, "a JOINTS")),
            },
            Builtin::Ik => {
                let p = pose(self, 0)?;
                match self.robot.ik(p) {
                    Ok(j) => Value::Joints(j),
                    Err(err) => {
                        let d = reach_error(err, e.span, args[0].span, "the point", p)
                            .with_help("IK() needs a value, so evaluation stops here");
                        return Err(Stop(Box::new(self.with_context(d))));
                    }
                }
            }
            Builtin::Dist => {
                Value::Q(self.finite(geometry::dist(pose(self, 0)?, pose(self, 1)?), e.span)?, Dim::LENGTH)
            }
            Builtin::CurPos => Value::Pose(self.state.pos),
            Builtin::Abs => same(self, num(self, 0)?.abs())?,
            Builtin::Min => same(self, all(self)?.into_iter().fold(f64::INFINITY, f64::min))?,
            Builtin::Max => same(self, all(self)?.into_iter().fold(f64::NEG_INFINITY, f64::max))?,
            Builtin::Sqrt => {
                let x = num(self, 0)?;
                if x < 0.0 {
                    return domain(self, format!("SQRT of a negative value ({})", vals[0]));
                }
                match vals.first() {
                    Some(Value::Q(_, d)) => match d.sqrt() {
                        Some(r) => Value::Q(x.sqrt(), r),
                        None => return Err(bad(self, "a quantity whose unit has even powers")),
                    },
                    _ => return Err(bad(self, "a quantity")),
                }
            }
            Builtin::Sin => Value::Q(num(self, 0)?.to_radians().sin(), Dim::NUMBER),
            Builtin::Cos => Value::Q(num(self, 0)?.to_radians().cos(), Dim::NUMBER),
            Builtin::Tan => {
                let a = num(self, 0)?.to_radians();
                if a.cos().abs() < 1e-12 {
                    return domain(self, format!("TAN is undefined at {}", vals[0]));
                }
                Value::Q(a.tan(), Dim::NUMBER)
            }
            Builtin::Atan2 => {
                let (y, x) = (num(self, 0)?, num(self, 1)?);
                if x == 0.0 && y == 0.0 {
                    return domain(self, "ATAN2(0, 0) has no angle".into());
                }
                Value::Q(y.atan2(x).to_degrees(), Dim::ANGLE)
            }
            Builtin::Round => Value::Q(num(self, 0)?.round(), Dim::NUMBER),
            Builtin::Floor => Value::Q(num(self, 0)?.floor(), Dim::NUMBER),
            Builtin::Frame => {
                let yaw = num(self, 3)?;
                let w = WorkFrame::new(num(self, 0)?, num(self, 1)?, num(self, 2)?, yaw);
                if !w.origin.iter().all(|v| v.is_finite()) || !yaw.is_finite() {
                    return domain(self, "the result is too large to be a frame".into());
                }
                Value::Frame(w)
            }
            Builtin::ToBase | Builtin::InFrame => {
                let Some(Value::Frame(w)) = vals.first() else { return Err(bad(self, "a FRAME")) };
                let p = pose(self, 1)?;
                finite_pose(self, if b == Builtin::ToBase { w.to_base(p) } else { w.in_frame(p) })?
            }
            Builtin::Len | Builtin::Repeat | Builtin::Append => self.list_builtin(b, e, args, vals)?,
        })
    }
}
