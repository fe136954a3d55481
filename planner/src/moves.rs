//! One move as the builder sees it before any zone touches it: its curve and length, the limits
//! the program and the robot put on it ([`Caps`]), and those limits turned into constant ones
//! along the curve ([`Body`]). Also the curve without a prefix (where a corner path took its
//! start) and the W303 of a move played slower than its V.

use crate::bounds::Caps;
use crate::curve::{self, Curve};
use crate::plan::SegmentKind;
use crate::profile::Limits;
use armc_lang::ast::MoveKind;
use armc_lang::diag::{Code, Diagnostic};
use armc_lang::motion::{JointSpeed, MoveCmd};
use armc_lang::span::Span;
use armc_robot::fmt::number;
use armc_robot::geometry::Arc;
use armc_robot::Robot;

/// A move's own path and what it may demand along it.
#[derive(Clone)]
pub(crate) struct Body {
    pub curve: Curve,
    pub len: f64,
    pub lim: Limits,
    pub caps: Caps,
}

/// What a move may demand of each joint (its VJ or joint speed cap, its ACC) and, for MOVL and
/// MOVC, of the TCP (its V and ACC).
pub(crate) fn caps_for(robot: &Robot, cmd: &MoveCmd) -> Caps {
    let m = &robot.motion;
    let joint = [0, 1, 2].map(|k| {
        let v = match (cmd.kind, cmd.joint_speed) {
            (MoveKind::Joint, JointSpeed::Fraction(f)) => f * m.max_speed_deg_s[k],
            (MoveKind::Joint, JointSpeed::Cap(w)) => w.min(m.max_speed_deg_s[k]),
            (MoveKind::Linear | MoveKind::Circular, JointSpeed::Fraction(_) | JointSpeed::Cap(_)) => {
                m.max_speed_deg_s[k]
            }
        };
        Limits { v, a: cmd.acc * m.max_accel_deg_s2[k], j: cmd.acc * m.max_jerk_deg_s3[k] }
    });
    let tcp = (cmd.kind != MoveKind::Joint).then_some(Limits {
        v: cmd.tcp_speed,
        a: cmd.acc * m.max_tcp_accel_mm_s2,
        j: cmd.acc * m.max_tcp_jerk_mm_s3,
    });
    Caps { joint, tcp }
}

/// The caps of a corner between two moves: the lower of each.
pub(crate) fn corner_caps(a: &Caps, b: &Caps) -> Caps {
    let min = |x: Limits, y: Limits| Limits { v: x.v.min(y.v), a: x.a.min(y.a), j: x.j.min(y.j) };
    let joint = [0, 1, 2].map(|k| min(a.joint[k], b.joint[k]));
    let tcp = match (a.tcp, b.tcp) {
        (Some(x), Some(y)) => Some(min(x, y)),
        (x, y) => x.or(y),
    };
    Caps { joint, tcp }
}

/// A move's curve, its length in the curve's parameter, and its segment's kind. A MOVC whose
/// points make no arc (the evaluator has refused those) falls back to the line to its target.
pub(crate) fn move_curve(cmd: &MoveCmd) -> (Curve, f64, SegmentKind) {
    match cmd.kind {
        MoveKind::Joint => {
            let (c0, c1) = (cmd.start_joints.actuated(), cmd.target_joints.actuated());
            let d = armc_robot::Actuated::new(c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]);
            let len = if (0..3).any(|k| d[k].abs() > 1e-12) { 1.0 } else { 0.0 };
            (Curve::Joint { c0, d, u0: 0.0 }, len, SegmentKind::Movj)
        }
        MoveKind::Circular => match cmd.via.map(|via| Arc::through(cmd.start, via, cmd.target)) {
            Some(Ok(arc)) => (Curve::Arc { arc, s0: 0.0 }, arc.length(), SegmentKind::Movc),
            Some(Err(_)) | None => {
                let (c, len) = curve::line(cmd.start, cmd.target);
                (c, len, SegmentKind::Movc)
            }
        },
        MoveKind::Linear => {
            let (c, len) = curve::line(cmd.start, cmd.target);
            (c, len, SegmentKind::Movl)
        }
    }
}

/// The same curve without its first `by` units of parameter. Only a move's own curves (a joint
/// line, a TCP line, an arc) are cut; a corner's quintic or a rest is returned as it is.
pub(crate) fn cut_start(c: &Curve, by: f64) -> Curve {
    match c.clone() {
        Curve::Joint { c0, d, u0 } => Curve::Joint { c0, d, u0: u0 + by },
        Curve::Line { p0, dir, s0 } => Curve::Line { p0, dir, s0: s0 + by },
        Curve::Arc { arc, s0 } => Curve::Arc { arc, s0: s0 + by },
        other @ (Curve::TcpQuintic(_) | Curve::JointQuintic { .. } | Curve::Rest(_)) => other,
    }
}

/// W303 for a MOVL or MOVC played at `v` instead of its V: its own arc's centripetal demand when
/// the TCP's limits alone set that speed, else the joints.
pub(crate) fn slowed(cmd: &MoveCmd, span: Span, v: f64, curve: &Curve, v_tcp: f64) -> Diagnostic {
    let what = format!(
        "{} slowed from V={}mm/s to {}mm/s ({:.0}%)",
        cmd.kind.keyword(),
        number(cmd.tcp_speed),
        number((v * 10.0).floor() / 10.0),
        100.0 * v / cmd.tcp_speed
    );
    match curve {
        Curve::Arc { arc, .. } if v >= v_tcp * (1.0 - 1e-6) => Diagnostic::new(
            Code::W303,
            span,
            format!("{what}: on an arc of radius {}mm the centripetal acceleration (v²/r) must stay within the TCP's limit", number((arc.radius * 10.0).round() / 10.0)),
        )
        .with_help("a larger arc or a lower V; part of the acceleration is kept for speeding up and slowing down along the arc"),
        Curve::Arc { .. }
        | Curve::Joint { .. }
        | Curve::Line { .. }
        | Curve::TcpQuintic(_)
        | Curve::JointQuintic { .. }
        | Curve::Rest(_) => Diagnostic::new(Code::W303, span, format!("{what} to respect the joint limits"))
            .with_help("near the edge of the workspace the joints turn fast for a small TCP motion; lower V or move the path inward"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_robot::Joints;

    fn cmd(kind: MoveKind, joint_speed: JointSpeed) -> MoveCmd {
        let robot = Robot::default_robot();
        let (q0, q1) = (Joints::new(0.0, 90.0, -90.0), Joints::new(20.0, 80.0, -80.0));
        MoveCmd {
            kind,
            start: robot.fk(q0),
            start_joints: q0,
            via: None,
            target: robot.fk(q1),
            target_joints: q1,
            tcp_speed: 80.0,
            joint_speed,
            acc: 0.5,
            zone: None,
        }
    }

    #[test]
    fn a_movj_is_capped_by_its_joint_speed_and_has_no_tcp_limit() {
        let robot = Robot::default_robot();
        let m = &robot.motion;
        let frac = caps_for(&robot, &cmd(MoveKind::Joint, JointSpeed::Fraction(0.25)));
        let cap = caps_for(&robot, &cmd(MoveKind::Joint, JointSpeed::Cap(1e9)));
        assert!(frac.tcp.is_none() && cap.tcp.is_none());
        for k in 0..3 {
            assert_eq!(frac.joint[k].v, 0.25 * m.max_speed_deg_s[k]);
            // A cap above the joint's own limit is the joint's limit.
            assert_eq!(cap.joint[k].v, m.max_speed_deg_s[k]);
            // ACC scales acceleration and jerk alike.
            assert_eq!(frac.joint[k].a, 0.5 * m.max_accel_deg_s2[k]);
            assert_eq!(frac.joint[k].j, 0.5 * m.max_jerk_deg_s3[k]);
        }
    }

    #[test]
    fn a_movl_keeps_the_joints_own_speeds_and_gets_the_tcp_limits() {
        let robot = Robot::default_robot();
        let c = caps_for(&robot, &cmd(MoveKind::Linear, JointSpeed::Fraction(0.1)));
        let tcp = c.tcp.expect("a MOVL has TCP limits");
        assert_eq!(tcp.v, 80.0);
        assert_eq!(tcp.a, 0.5 * robot.motion.max_tcp_accel_mm_s2);
        for k in 0..3 {
            assert_eq!(c.joint[k].v, robot.motion.max_speed_deg_s[k], "VJ does not slow a MOVL's joints");
        }
    }

    #[test]
    fn a_corner_gets_the_lower_of_each_limit() {
        let robot = Robot::default_robot();
        let j = caps_for(&robot, &cmd(MoveKind::Joint, JointSpeed::Fraction(0.25)));
        let l = caps_for(&robot, &cmd(MoveKind::Linear, JointSpeed::Fraction(1.0)));
        let c = corner_caps(&j, &l);
        assert_eq!(c.tcp, l.tcp, "the one TCP limit of the two is kept");
        for k in 0..3 {
            assert_eq!(c.joint[k].v, j.joint[k].v.min(l.joint[k].v));
            assert_eq!(c.joint[k].a, j.joint[k].a.min(l.joint[k].a));
        }
        assert_eq!(corner_caps(&j, &j).tcp, None);
    }

    #[test]
    fn each_kind_of_move_has_its_curve_and_length() {
        let robot = Robot::default_robot();
        let (c, len, kind) = move_curve(&cmd(MoveKind::Joint, JointSpeed::Fraction(1.0)));
        assert_eq!((kind, len), (SegmentKind::Movj, 1.0));
        assert!(matches!(c, Curve::Joint { .. }));
        let still =
            MoveCmd { target_joints: Joints::new(0.0, 90.0, -90.0), ..cmd(MoveKind::Joint, JointSpeed::Cap(9.0)) };
        assert_eq!(move_curve(&still).1, 0.0, "a MOVJ to where it stands has no length");
        let l = cmd(MoveKind::Linear, JointSpeed::Fraction(1.0));
        let (c, len, kind) = move_curve(&l);
        assert_eq!(kind, SegmentKind::Movl);
        assert!((len - armc_robot::geometry::dist(l.start, l.target)).abs() < 1e-12);
        let end = c.tcp_at(&robot, len);
        assert!(armc_robot::geometry::dist(end, l.target) < 1e-9);
        // A MOVC without a via point (none the evaluator would pass) is the line to its target.
        let (c, len2, kind) = move_curve(&MoveCmd { kind: MoveKind::Circular, ..l.clone() });
        assert_eq!(kind, SegmentKind::Movc);
        assert!(matches!(c, Curve::Line { .. }) && len2 == len);
    }

    #[test]
    fn an_arc_through_its_via_point_is_longer_than_the_chord() {
        let robot = Robot::default_robot();
        let l = cmd(MoveKind::Linear, JointSpeed::Fraction(1.0));
        let mid = [0, 1, 2].map(|k| 0.5 * (l.start[k] + l.target[k]) + if k == 2 { 20.0 } else { 0.0 });
        let c = MoveCmd { kind: MoveKind::Circular, via: Some(mid), ..l.clone() };
        let (curve, len, kind) = move_curve(&c);
        assert_eq!(kind, SegmentKind::Movc);
        assert!(matches!(curve, Curve::Arc { .. }));
        assert!(len > armc_robot::geometry::dist(l.start, l.target));
        assert!(armc_robot::geometry::dist(curve.tcp_at(&robot, len), l.target) < 1e-6);
    }

    #[test]
    fn a_cut_curve_starts_where_the_cut_was() {
        let robot = Robot::default_robot();
        for kind in [MoveKind::Joint, MoveKind::Linear] {
            let (c, len, _) = move_curve(&cmd(kind, JointSpeed::Fraction(1.0)));
            let by = 0.3 * len;
            let cut = cut_start(&c, by);
            for s in [0.0, 0.1 * len, 0.5 * len] {
                let (a, b) = (cut.actuated_at(&robot, s), c.actuated_at(&robot, s + by));
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 1e-9, "{kind:?} at {s}: {a:?} vs {b:?}");
                }
            }
        }
        let rest = Curve::Rest(armc_robot::Actuated::default());
        assert_eq!(cut_start(&rest, 1.0), rest);
    }

    #[test]
    fn a_slowed_line_blames_the_joints() {
        let l = cmd(MoveKind::Linear, JointSpeed::Fraction(1.0));
        let (c, _, _) = move_curve(&l);
        let d = slowed(&l, Span::default(), 40.0, &c, 80.0);
        assert_eq!(d.code, Code::W303);
        assert!(d.message.contains("from V=80mm/s to 40mm/s (50%)"), "{}", d.message);
        assert!(d.message.ends_with("to respect the joint limits"), "{}", d.message);
    }
}
