//! From a motion program to a time-parameterised plan that can be sampled at any time
//! ([`plan`]).
//!
//! Each move is a curve with its own path parameter ([`crate::curve`]): MOVJ a straight line in
//! joint space, MOVL a TCP line, MOVC a TCP arc. Each curve has constant limits along its
//! parameter that keep the joints (and, on TCP curves, the TCP) within theirs ([`crate::bounds`]);
//! a MOVL or MOVC the joints would make too fast is played slower (W303). A zone with no move to
//! blend into is ignored (W305).
//!
//! A zone replaces the corner at a fly-by target by a corner path ([`crate::zones`]) from where
//! the path enters the zone's sphere to where the next one leaves it. Moves joined by corners form
//! a chain, and one speed profile runs along the whole chain ([`crate::chain`]): speed stays
//! continuous through every corner, as fast as each piece's limits allow, and the acceleration is
//! zero where pieces join, so it stays continuous too. FINE, WAIT and MAGNET stop the chain.
//! Planning is linear in the number of moves.

use crate::bounds;
use crate::chain;
use crate::moves::{caps_for, move_curve, slowed, Body};
use crate::plan::{Plan, Segment, SegmentKind};
use crate::profile::Limits;
use crate::zones::{self, ZoneReport};
use armc_lang::diag::{Code, Diagnostic};
use armc_lang::motion::{Motion, MotionKind, MotionProgram, MoveCmd};
use armc_robot::fmt::number;
use armc_robot::Joints;

/// Plans a motion program (one that evaluated without errors).
pub fn plan(program: &MotionProgram) -> Plan {
    let (segments, mut diagnostics) = build(program);
    let duration = segments.iter().map(|s| s.t_end).fold(0.0, f64::max);
    armc_lang::diag::sort(&mut diagnostics);
    Plan { robot: program.robot.clone(), segments, duration, diagnostics }
}

/// Builds the timed segments of a program and what planning found: a segment per statement,
/// the zones' corners, the chains' profiles, then one W304 for what became of the zones.
fn build(program: &MotionProgram) -> (Vec<Segment>, Vec<Diagnostic>) {
    let robot = &program.robot;
    let mut diagnostics = Vec::new();
    let (mut segments, originals, blends) = segments_of(program, &mut diagnostics);
    let mut report = ZoneReport::default();
    let bodies = zones::corners(robot, &mut segments, &originals, &blends, &mut report);
    for span in chain::time(&mut segments, bodies, &originals) {
        report.stopped_at(span);
    }
    diagnostics.extend(report.diagnostic());
    (segments, diagnostics)
}

/// One segment per statement, not yet placed in time; for each, the body of its move (if it is
/// one) and the zone it blends into the next move with, if any.
fn segments_of(
    program: &MotionProgram,
    diagnostics: &mut Vec<Diagnostic>,
) -> (Vec<Segment>, Vec<Option<Body>>, Vec<Option<f64>>) {
    let robot = &program.robot;
    let motions = &program.motions;
    let mut segments = Vec::with_capacity(motions.len());
    let mut bodies = Vec::with_capacity(motions.len());
    let mut blends = Vec::with_capacity(motions.len());
    let mut q = robot.home.joints_deg;
    let mut magnet = false;
    let mut warned_w303 = std::collections::HashSet::new();
    for (i, m) in motions.iter().enumerate() {
        let rest = |kind, duration: f64, q: Joints, magnet, print| Segment {
            kind,
            span: m.span,
            line: m.line,
            t_start: 0.0,
            t_end: duration,
            pieces: Vec::new(),
            q_start: q,
            q_end: q,
            v_mm_s: None,
            zone_mm: None,
            magnet,
            print,
        };
        let (seg, body, blend) = match &m.kind {
            MotionKind::Wait(d) => (rest(SegmentKind::Wait, *d, q, magnet, None), None, None),
            MotionKind::Magnet(on) => {
                magnet = *on;
                (rest(SegmentKind::Magnet, 0.0, q, *on, None), None, None)
            }
            MotionKind::Print(text) => (rest(SegmentKind::Print, 0.0, q, magnet, Some(text.clone())), None, None),
            MotionKind::Move(cmd) => {
                // A zone needs a move to blend into; the next statement that is not a PRINT decides.
                let next = motions[i + 1..].iter().find(|n| !matches!(n.kind, MotionKind::Print(_)));
                let zone = cmd.zone.filter(|z| *z > 0.0);
                let blends_out = zone.is_some() && matches!(next.map(|n| &n.kind), Some(MotionKind::Move(_)));
                if let (Some(z), false) = (zone, blends_out) {
                    diagnostics.push(ignored_zone(m, z, next));
                }
                let (curve, len, kind) = move_curve(cmd);
                let caps = caps_for(robot, cmd);
                // The evaluator checked every point of the path, so the bounds exist.
                let bound = bounds::limits(robot, &curve, len, &caps, bounds::KEEP_MOVE, f64::INFINITY)
                    .unwrap_or(bounds::Bound { lim: Limits { v: 1.0, a: 1.0, j: 1.0 }, v_programmed: 1.0, v_tcp: 1.0 });
                let lim = bound.lim;
                let tcp = kind.is_tcp_move();
                if tcp && lim.v < bound.v_programmed * (1.0 - 1e-9) && warned_w303.insert(m.span.start) {
                    diagnostics.push(slowed(cmd, m.span, lim.v, &curve, bound.v_tcp));
                }
                let v_mm_s = tcp.then_some(lim.v);
                let seg = move_segment(m, cmd, kind, v_mm_s, magnet);
                q = cmd.target_joints;
                (seg, Some(Body { curve, len, lim, caps }), zone.filter(|_| blends_out))
            }
        };
        segments.push(seg);
        bodies.push(body);
        blends.push(blend);
    }
    (segments, bodies, blends)
}

/// A move's segment, not yet placed in time and with no pieces yet.
fn move_segment(m: &Motion, cmd: &MoveCmd, kind: SegmentKind, v_mm_s: Option<f64>, magnet: bool) -> Segment {
    Segment {
        kind,
        span: m.span,
        line: m.line,
        t_start: 0.0,
        t_end: 0.0,
        pieces: Vec::new(),
        q_start: cmd.start_joints,
        q_end: cmd.target_joints,
        v_mm_s,
        zone_mm: None,
        magnet,
        print: None,
    }
}

/// W305: the zone of the move `m` is ignored, for `next` (the next statement that is not a
/// PRINT) needs the robot at rest.
fn ignored_zone(m: &Motion, z: f64, next: Option<&Motion>) -> Diagnostic {
    let why = match next.map(|n| &n.kind) {
        Some(MotionKind::Wait(_)) => "the WAIT that follows",
        Some(MotionKind::Magnet(_)) => "the MAGNET that follows",
        Some(MotionKind::Move(_) | MotionKind::Print(_)) | None => "the end of the program",
    };
    Diagnostic::new(Code::W305, m.span, format!("ZONE={}mm is ignored: {} needs the robot at rest", number(z), why))
        .with_help("the move stops exactly at its target (FINE)")
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_lang::{compile, eval, RobotChoice, SourceFile};

    fn motions(src: &str) -> MotionProgram {
        let file = SourceFile::new("b.arm", src);
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        match c.motion_program() {
            Some(mp) => mp.clone(),
            None => panic!("does not check: {:?}", c.diagnostics.iter().map(|d| &d.message).collect::<Vec<_>>()),
        }
    }

    const PICK: &str = "PROC main()
  MOVJ POSE(200mm, -60mm, 120mm) VJ=50%
  MOVL POSE(260mm, -60mm, 120mm) V=80mm/s ZONE=10mm
  PRINT \"over the part\"
  MOVL POSE(260mm, 40mm, 120mm) V=80mm/s ZONE=10mm
  MOVC POSE(230mm, 70mm, 120mm), POSE(200mm, 40mm, 120mm) V=60mm/s ZONE=5mm
  WAIT 0.5s
  MAGNET ON
  MOVL POSE(200mm, 40mm, 100mm) V=50mm/s
  MAGNET OFF
  MOVJ HOME
END
";

    #[test]
    fn segments_are_contiguous_in_time_and_one_per_statement() {
        let mp = motions(PICK);
        let p = plan(&mp);
        assert_eq!(p.segments.len(), mp.motions.len());
        assert_eq!(p.segments[0].t_start, 0.0);
        for w in p.segments.windows(2) {
            assert_eq!(w[0].t_end, w[1].t_start, "line {} then line {}", w[0].line, w[1].line);
        }
        for s in &p.segments {
            assert!(s.t_end >= s.t_start);
            let mut t = s.t_start;
            for piece in &s.pieces {
                assert_eq!(piece.t0, t, "line {}", s.line);
                t = piece.t1;
            }
            if !s.pieces.is_empty() {
                assert_eq!(t, s.t_end);
            }
        }
        assert_eq!(p.duration, p.segments[p.segments.len() - 1].t_end);
        let kinds: Vec<&str> = p.segments.iter().map(|s| s.kind.name()).collect();
        assert_eq!(
            kinds,
            ["movj", "movl", "print", "movl", "movc", "wait", "magnet", "movl", "magnet", "movj"],
            "in program order"
        );
        let wait = &p.segments[5];
        assert!((wait.t_end - wait.t_start - 0.5).abs() < 1e-12);
        assert!(
            p.segments[2].t_start == p.segments[2].t_end && p.segments[2].print.as_deref() == Some("over the part")
        );
    }

    #[test]
    fn each_segment_starts_where_the_last_ended_and_carries_the_magnet() {
        let mp = motions(PICK);
        let p = plan(&mp);
        let mut q = mp.robot.home.joints_deg;
        for s in &p.segments {
            assert_eq!(s.q_start, q, "line {}", s.line);
            q = s.q_end;
        }
        let magnet: Vec<bool> = p.segments.iter().map(|s| s.magnet).collect();
        assert_eq!(magnet, [false, false, false, false, false, false, true, true, false, false]);
        // The plan's samples agree with the segments' ends.
        let end = p.sample(p.duration);
        for k in 0..3 {
            assert!((end.joints[k] - q[k]).abs() < 1e-6);
        }
    }

    #[test]
    fn zones_blend_into_the_next_move_past_a_print_and_stop_for_a_wait() {
        let p = plan(&motions(PICK));
        assert_eq!(p.segments[1].zone_mm, Some(10.0), "blends past the PRINT into the next MOVL");
        assert!(p.segments[3].pieces[0].corner, "the corner is the next move's first piece");
        // The MOVC's zone is ignored: a WAIT follows.
        assert_eq!(p.segments[4].zone_mm, None);
        let w305: Vec<_> = p.diagnostics.iter().filter(|d| d.code == Code::W305).collect();
        assert_eq!(w305.len(), 1);
        assert!(w305[0].message.contains("ZONE=5mm is ignored: the WAIT that follows needs the robot at rest"));
        assert_eq!(w305[0].span, Some(p.segments[4].span));
        // TCP moves carry their speed; joint moves and rests none.
        let v: Vec<Option<f64>> = p.segments.iter().map(|s| s.v_mm_s).collect();
        assert_eq!((v[0], v[1], v[4], v[5]), (None, Some(80.0), Some(60.0), None));
    }

    #[test]
    fn a_zone_at_the_end_of_the_program_is_ignored_with_w305() {
        let p = plan(&motions("PROC main()\n  MOVL POSE(250mm, 0mm, 150mm) V=50mm/s ZONE=5mm\nEND\n"));
        let d: Vec<_> = p.diagnostics.iter().map(|d| (d.code, d.message.as_str())).collect();
        assert_eq!(d, [(Code::W305, "ZONE=5mm is ignored: the end of the program needs the robot at rest")]);
        assert_eq!(p.segments[0].zone_mm, None);
    }

    #[test]
    fn an_empty_program_is_an_empty_plan() {
        let p = plan(&motions("PROC main()\nEND\n"));
        assert!(p.segments.is_empty() && p.diagnostics.is_empty());
        assert_eq!(p.duration, 0.0);
    }

    #[test]
    fn only_movl_and_movc_have_a_tcp_speed() {
        assert!(SegmentKind::Movl.is_tcp_move() && SegmentKind::Movc.is_tcp_move());
        assert!(!SegmentKind::Movj.is_tcp_move() && !SegmentKind::Wait.is_tcp_move());
    }
}
