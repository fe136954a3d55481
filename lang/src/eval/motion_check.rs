//! Motion statements against the robot: speeds, accelerations and zones in range (E303),
//! targets reachable (E300, E301), straight lines and arcs inside the workspace (E302, E304).

use super::failures::reach_error;
use super::frame::{framed_reach_error, FrameUse};
use super::{Evaluator, Value, PATH_CHECK_STEP_MM, R};
use crate::ast::{Move, MoveKind, Zone};
use crate::diag::{Code, Diagnostic};
use crate::motion::{JointSpeed, MotionKind, MoveCmd};
use crate::span::Span;
use crate::units::Dim;
use armc_robot::fmt::number;
use armc_robot::geometry::{self, Arc, Degenerate};
use armc_robot::kinematics::Point;
use armc_robot::Joints;

/// The least TCP speed (mm/s), VJ= / ACC= fraction and joint speed cap (deg/s) a program may ask
/// for, and the longest WAIT (s): physical bounds, so that no value makes a plan without end.
pub const MIN_TCP_SPEED_MM_S: f64 = 0.1;
pub const MIN_FRACTION: f64 = 0.001;
pub const MIN_JOINT_SPEED_DEG_S: f64 = 0.1;
pub const MAX_WAIT_S: f64 = 3600.0;

impl<'p> Evaluator<'p> {
    pub(super) fn check_fraction(&mut self, p: f64, span: Span, what: &str) -> bool {
        if (MIN_FRACTION..=1.0 + 1e-12).contains(&p) {
            return true;
        }
        let msg = if p > 0.0 && p < MIN_FRACTION {
            format!("{what} {}% is below the least of 0.1%", number(p * 100.0))
        } else {
            format!("{what} {}% is out of range", number(p * 100.0))
        };
        self.fail(Diagnostic::new(Code::E303, span, msg).with_help("it must be at least 0.1% and at most 100%"));
        false
    }

    pub(super) fn check_tcp_speed(&mut self, v: f64, span: Span) -> bool {
        let max = self.robot.motion.max_tcp_speed_mm_s;
        if v >= MIN_TCP_SPEED_MM_S && v <= max + 1e-9 {
            return true;
        }
        let msg = if v <= 0.0 || v.is_nan() {
            format!("a speed of {}mm/s does not move the robot", number(v))
        } else if v < MIN_TCP_SPEED_MM_S {
            format!("speed {}mm/s is below the least of {MIN_TCP_SPEED_MM_S}mm/s", number(v))
        } else {
            format!("speed {}mm/s is over the robot's TCP limit of {}mm/s", number(v), number(max))
        };
        self.fail(
            Diagnostic::new(Code::E303, span, msg)
                .with_help(format!("TCP speeds must lie in [{MIN_TCP_SPEED_MM_S}, {}] mm/s", number(max))),
        );
        false
    }

    /// A joint speed (VJ= or SPEED): a percentage or a cap in deg/s; `None` when out of range
    /// (reported).
    pub(super) fn joint_speed(&mut self, v: &Value, span: Span) -> R<Option<JointSpeed>> {
        Ok(match v {
            Value::Pct(p) => self.check_fraction(*p, span, "VJ").then_some(JointSpeed::Fraction(*p)),
            Value::Q(x, d) if *d == Dim::ANGSPEED => {
                let max = self.robot.motion.max_speed_deg_s.iter().copied().fold(0.0, f64::max);
                if *x >= MIN_JOINT_SPEED_DEG_S && *x <= max + 1e-9 {
                    Some(JointSpeed::Cap(*x))
                } else {
                    self.fail(
                        Diagnostic::new(Code::E303, span, format!("joint speed {}deg/s is out of range", number(*x)))
                            .with_help(format!(
                                "it must lie in [{MIN_JOINT_SPEED_DEG_S}, {}] deg/s, the fastest joint's limit",
                                number(max)
                            )),
                    );
                    None
                }
            }
            Value::Q(..)
            | Value::Bool(_)
            | Value::Str(_)
            | Value::Pose(_)
            | Value::Joints(_)
            | Value::Frame(_)
            | Value::List(_) => return Err(self.internal(span, "a joint speed that is neither a percentage nor deg/s")),
        })
    }

    /// The joints and position of a target, or the reason it cannot be reached (reported).
    /// With a frame, a POSE is in that frame and is resolved at its base coordinates.
    fn resolve_target(
        &mut self,
        v: &Value,
        span: Span,
        stmt: Span,
        what: &str,
        frame: Option<&FrameUse>,
    ) -> R<Option<(Point, Joints)>> {
        Ok(match v {
            Value::Pose(p) => {
                let base = frame.map_or(*p, |f| f.frame.to_base(*p));
                match self.robot.ik(base) {
                    Ok(q) => Some((base, q)),
                    Err(e) => {
                        self.fail(match frame {
                            Some(f) => framed_reach_error(e, stmt, span, what, *p, base, f),
                            None => reach_error(e, stmt, span, what, *p),
                        });
                        None
                    }
                }
            }
            Value::Joints(q) => match self.robot.check_limits(*q) {
                Ok(()) => Some((self.robot.fk(*q), *q)),
                Err(b) => {
                    self.fail(
                        Diagnostic::new(Code::E301, stmt, format!("{what} breaks a limit: {}", b.describe()))
                            .with_label(span, format!("{what} {v}")),
                    );
                    None
                }
            },
            Value::Q(..) | Value::Pct(_) | Value::Bool(_) | Value::Str(_) | Value::Frame(_) | Value::List(_) => {
                return Err(self.internal(span, &format!("{what} is neither a POSE nor JOINTS")))
            }
        })
    }

    pub(super) fn motion(&mut self, m: &'p Move, span: Span) -> R<()> {
        let via = match &m.via {
            Some(e) => Some((self.expr(e)?, e.span)),
            None => None,
        };
        let target = self.expr(&m.target)?;
        let frame = self.wobj(m)?;
        let mut ok = true;
        let mut tcp_speed = self.state.v;
        let mut joint_speed = self.state.vj;
        if let Some(e) = &m.speed {
            if m.kind == MoveKind::Joint {
                let v = self.expr(e)?;
                match self.joint_speed(&v, e.span)? {
                    Some(j) => joint_speed = j,
                    None => ok = false,
                }
            } else {
                let x = self.quantity(e)?;
                ok &= self.check_tcp_speed(x, e.span);
                tcp_speed = x;
            }
        }
        let mut acc = self.state.acc;
        if let Some(e) = &m.acc {
            let p = self.percent(e)?;
            ok &= self.check_fraction(p, e.span, "ACC");
            acc = p;
        }
        let zone = match &m.zone {
            Some(Zone::Radius(e)) => {
                let z = self.quantity(e)?;
                if z < 0.0 {
                    self.fail(
                        Diagnostic::new(Code::E303, e.span, format!("ZONE {}mm is negative", number(z)))
                            .with_help("a zone is a radius: 0mm or more (or FINE)"),
                    );
                    ok = false;
                    None
                } else {
                    Some(z)
                }
            }
            Some(Zone::Fine(_)) | None => None,
        };
        let via_resolved = match &via {
            Some((v, vspan)) => {
                let r = self.resolve_target(v, *vspan, span, "the via point", frame.as_ref())?;
                ok &= r.is_some();
                r
            }
            None => None,
        };
        let resolved = self.resolve_target(&target, m.target.span, span, "the target", frame.as_ref())?;
        let start = self.state.pos;
        let start_joints = self.state.joints;
        let start_ok = self.state.pos_ok;
        let Some((point, joints)) = resolved else {
            // CURPOS() is the programmed target even when it cannot be reached.
            match target {
                Value::Pose(p) => self.state.pos = frame.as_ref().map_or(p, |f| f.frame.to_base(p)),
                Value::Joints(q) => self.state.pos = self.robot.fk(q),
                Value::Q(..) | Value::Pct(_) | Value::Bool(_) | Value::Str(_) | Value::Frame(_) | Value::List(_) => {}
            }
            self.state.pos_ok = false;
            return Ok(());
        };
        self.state.pos = point;
        self.state.joints = joints;
        self.state.pos_ok = true;
        if m.kind == MoveKind::Circular {
            if let Some((vp, _)) = via_resolved {
                match Arc::through(start, vp, point) {
                    Ok(arc) => {
                        if start_ok && ok {
                            ok &= self.check_path(span, |t| arc.at(t), arc.length(), frame.as_ref());
                        }
                    }
                    Err(d) => {
                        let names = ["the start", "the via point", "the target"];
                        let why = match d {
                            Degenerate::Coincide(i, j) => format!("{} and {} coincide", names[i], names[j]),
                            Degenerate::Collinear { by_mm } if by_mm < 0.001 => {
                                "the via point lies on the line from the start to the target".to_string()
                            }
                            Degenerate::Collinear { by_mm } => {
                                format!("the via point is only {by_mm:.3} mm off the line from the start to the target")
                            }
                        };
                        self.fail(
                            Diagnostic::new(Code::E304, span, format!("MOVC makes no arc: {why}"))
                                .with_help("three points within 0.01 mm of one line, or two within 0.01 mm of each other, define no circle; use MOVL"),
                        );
                        ok = false;
                    }
                }
            }
        } else if m.kind == MoveKind::Linear && start_ok && ok {
            let len = geometry::dist(start, point);
            ok &= self.check_path(span, |t| geometry::lerp(start, point, t), len, frame.as_ref());
        }
        if !ok {
            return Ok(());
        }
        let cmd = MoveCmd {
            kind: m.kind,
            start,
            start_joints,
            via: via_resolved.map(|(p, _)| p),
            target: point,
            target_joints: joints,
            tcp_speed,
            joint_speed,
            acc,
            zone,
        };
        self.emit(MotionKind::Move(Box::new(cmd)), span)?;
        Ok(())
    }

    /// Checks points along a path no more than [`PATH_CHECK_STEP_MM`] apart (E302).
    /// A framed move's message gives the point in its frame too.
    ///
    /// Points within a checked point's clearance are reachable (see
    /// [`armc_robot::kinematics::ReachCheck::clearance`]) and are skipped: along the path, point
    /// k + j is at most j steps of `length / n` from point k (a chord is no longer than its arc).
    /// The first unreachable point, and so the message, is the one a check of every point finds.
    fn check_path(&mut self, span: Span, at: impl Fn(f64) -> Point, length: f64, frame: Option<&FrameUse>) -> bool {
        let n = (length / PATH_CHECK_STEP_MM).ceil().max(1.0) as usize;
        let step = length / n as f64;
        let reach = self.robot.reach_check();
        let mut k = 1;
        while k < n {
            let t = k as f64 / n as f64;
            let p = at(t);
            let clearance = reach.clearance(p);
            if clearance > 0.0 {
                // Points k+1 ..= k+skip lie closer than the clearance; 1e-9 keeps "closer" strict.
                let skip = if step > 0.0 { (clearance / step * (1.0 - 1e-9)).floor() } else { 0.0 };
                k += 1 + skip.min(n as f64) as usize;
                continue;
            }
            k += 1;
            if reach.reachable(p) {
                continue;
            }
            if let Err(e) = self.robot.ik(p) {
                self.fail(
                    Diagnostic::new(
                        Code::E302,
                        span,
                        format!(
                            "the path leaves the workspace at ({:.1}, {:.1}, {:.1}) mm{}, {:.3} of the way: {}",
                            p[0],
                            p[1],
                            p[2],
                            frame.map_or(String::new(), |f| {
                                let q = f.frame.in_frame(p);
                                format!(" in base, ({:.1}, {:.1}, {:.1}) mm in {}", q[0], q[1], q[2], f.describe())
                            }),
                            t,
                            e.describe()
                        ),
                    )
                    .with_help("add an intermediate point, or use MOVJ, which moves in joint space"),
                );
                return false;
            }
        }
        true
    }
}
