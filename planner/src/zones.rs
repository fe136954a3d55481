//! Zones: each fly-by target's corner replaced by a corner path ([`crate::corner`]) where one
//! fits and pays, the zone shrunk where it must be, and one W304 for the whole program saying what
//! became of the zones that could not be flown as written.
//!
//! A zone is first fitted to half of either move (measured between the targets). A corner path
//! that would leave the workspace or break a joint limit is tried smaller, [`TRIES`] times by
//! [`SHRINK`], then dropped; one slower than stopping at the target is not used; nor is one where
//! the path turns straight back. Lines left as stubs between two corners (a drawing's short lines)
//! are met in their middle by both corners, with the curvature the polyline has there.

use crate::corner::{self, Corner};
use crate::curve::Curve;
use crate::moves::{corner_caps, cut_start, Body};
use crate::plan::{Piece, Segment};
use crate::profile::{self, Profile};
use crate::speeds::chain_time;
use armc_lang::diag::{Code, Diagnostic};
use armc_lang::span::Span;
use armc_robot::geometry;
use armc_robot::Robot;

/// A zone that cannot be built at its size (it leaves the workspace or breaks a joint limit) is
/// tried this many times, each smaller by [`SHRINK`], before it is dropped.
const TRIES: usize = 6;
const SHRINK: f64 = 0.7;

/// A line left shorter than this between two corners is replaced by their meeting in its middle.
const STUB_MM: f64 = 0.2;

/// What happened to the program's zones, reported once for the whole program (W304).
#[derive(Default)]
pub(crate) struct ZoneReport {
    /// Shrunk to half a neighbouring move; `cut_mm`: the largest cut.
    halved: Tally,
    cut_mm: f64,
    /// Shrunk or dropped because the corner path would leave the workspace or break a limit.
    limited: Tally,
    /// Not used: stopping at the target is faster than the corner path the limits allow.
    stopped: Tally,
    /// Not used: the path turns back on itself there.
    turns_back: Tally,
}

/// How many moves a zone rule touched, and the first of them.
#[derive(Default, Clone, Copy)]
struct Tally {
    first: Option<Span>,
    n: usize,
}

impl Tally {
    fn add(&mut self, span: Span) {
        self.first.get_or_insert(span);
        self.n += 1;
    }
}

impl ZoneReport {
    /// A zone given up after the chain was timed: the chain was slower than stopping.
    pub(crate) fn stopped_at(&mut self, span: Span) {
        self.stopped.add(span);
    }

    /// One W304 for the whole program: how many zones changed and why, at the first of them;
    /// none if every zone was flown as written.
    pub(crate) fn diagnostic(&self) -> Option<Diagnostic> {
        let z = self;
        let plural = |n: usize| if n == 1 { "1 move".to_string() } else { format!("{n} moves") };
        let reasons = [
            (z.halved, format!("shrunk to half of a neighbouring move on {{}} (by up to {:.1}mm)", z.cut_mm)),
            (
                z.stopped,
                "not used on {}: stopping at the target is faster than a corner path so tight at that speed".into(),
            ),
            (z.turns_back, "not used on {}: the path turns back on itself there (the robot stops to turn)".into()),
            (
                z.limited,
                "shrunk or dropped on {}: the corner path would leave the workspace or break a joint limit".into(),
            ),
        ];
        let parts: Vec<String> =
            reasons.iter().filter(|(t, _)| t.n > 0).map(|(t, text)| text.replacen("{}", &plural(t.n), 1)).collect();
        let span = reasons.iter().filter_map(|(t, _)| t.first).min_by_key(|s| s.start)?;
        Some(
            Diagnostic::new(Code::W304, span, format!("ZONE {} (the first here)", parts.join("; ")))
                .with_help("a zone may be at most half of the move before it and after it, and its curve's centripetal acceleration and jerk limit its speed: a larger zone or a lower speed lets the robot fly by"),
        )
    }
}

/// What became of a zone.
enum Outcome {
    Built(Box<Corner>, f64),
    /// No corner path fits (it would leave the workspace or break a joint limit).
    Limited,
    /// Stopping at the target is faster.
    Stopped,
    /// The next move leaves the way this one came.
    TurnsBack,
}

/// A zone to fly: the move, the next move (the next segment that is not a PRINT), the zone
/// fitted to half of either.
type Junction = (usize, usize, f64);

/// Whether the move after `a` sets off the way `a` arrived (their directions at the target are
/// opposite within a tenth of a degree).
fn turns_back(robot: &Robot, a: &Body, b: &Body) -> bool {
    let dir = |c: &Curve, s: f64, sign: f64| {
        let (p, q) = (c.tcp_at(robot, s), c.tcp_at(robot, (s + sign * 1e-3).max(0.0)));
        let d = geometry::dist(p, q).max(1e-12);
        [0, 1, 2].map(|k| (q[k] - p[k]) / d)
    };
    if a.len <= 1e-9 || b.len <= 1e-9 {
        return false;
    }
    let (da, db) = (dir(&a.curve, a.len, -1.0), dir(&b.curve, 0.0, 1.0));
    (0..3).map(|k| da[k] * db[k]).sum::<f64>() > (0.1f64.to_radians()).cos()
}

/// Whether a corner saves time over stopping at the target, judged on the second half of the
/// move before and the first half of the move after, entered and left as fast as stopping allows.
/// Where the curvature would force the corner path slower than a stop costs (a tight zone at a
/// high speed), the robot stops at the target instead — still within the zone.
fn corner_pays(a: &Body, b: &Body, c: &Corner) -> bool {
    let a_tail = (c.entry - 0.5 * a.len).max(0.0);
    let a_fine = a_tail + (a.len - c.entry);
    let b_head = (0.5 * b.len - c.exit).max(0.0);
    let b_fine = b_head + c.exit;
    let ua = profile::reachable(0.0, a_fine, a.lim.v, a.lim);
    let ub = profile::reachable(0.0, b_fine, b.lim.v, b.lim);
    let fine = Profile::new(a_fine, ua, 0.0, a.lim).duration + Profile::new(b_fine, 0.0, ub, b.lim).duration;
    let zone = chain_time(&[(a_tail, a.lim, 1.0), (c.len, c.lim, c.rho), (b_head, b.lim, 1.0)], ua, ub);
    zone < fine
}

/// Where two corners meet on a stub line, and the curvature they share there.
#[derive(Clone, Copy)]
struct Stub {
    middle: f64,
    bend: [f64; 3],
}

/// Replaces each zone's corner by a corner path: puts the corner first in the second move's
/// pieces, sets the zone in effect on the first, and returns the moves' bodies as the corners
/// left them. `originals`: each segment's body as programmed (`None` for what is not a move);
/// `blends`: the zone each segment blends into the next move with.
pub(crate) fn corners(
    robot: &Robot,
    segments: &mut [Segment],
    originals: &[Option<Body>],
    blends: &[Option<f64>],
    report: &mut ZoneReport,
) -> Vec<Option<Body>> {
    let junctions = fit(robot, segments, blends, report);
    let bends = vec![None; segments.len()];
    let mut done = try_corners(robot, originals, &junctions, &bends);
    // Lines left as stubs between two corners (a drawing's short lines with zones of about
    // half their length): the two corners meet in the stub's middle, with the tangent of the
    // line and the curvature the polyline has there, so the curvature does not drop to zero
    // and back at every point. Their ends move by at most half the stub (0.1 mm).
    let mut bends = stub_bends(originals, &junctions, &done);
    for _ in 0..3 {
        if bends.iter().all(Option::is_none) {
            break;
        }
        let attempt = try_corners(robot, originals, &junctions, &bends);
        let mut lost = false;
        for (k, &(i, j, _)) in junctions.iter().enumerate() {
            if matches!(done.1[k], Outcome::Built(..)) && !matches!(attempt.1[k], Outcome::Built(..)) {
                let (a, b) = (bends[i].take(), bends[j].take());
                lost |= a.is_some() || b.is_some();
            }
        }
        if !lost {
            done = attempt;
            break;
        }
    }
    let (bodies, outcomes) = done;
    apply(segments, &junctions, outcomes, report);
    bodies
}

/// The junctions (move, next move, zone), the zone fitted to half of either move (measured
/// between the targets); a zone that leaves less than 0.05 mm is none.
fn fit(robot: &Robot, segments: &[Segment], blends: &[Option<f64>], report: &mut ZoneReport) -> Vec<Junction> {
    let mut junctions = Vec::new();
    for i in 0..segments.len() {
        let Some(zone) = blends[i] else { continue };
        let Some(j) = (i + 1..segments.len()).find(|&j| segments[j].kind.is_shown()) else {
            continue;
        };
        let chord = |s: &Segment| geometry::dist(robot.fk(s.q_start), robot.fk(s.q_end));
        let half = 0.5 * chord(&segments[i]).min(chord(&segments[j]));
        let mut z = zone;
        if z > half {
            report.halved.add(segments[i].span);
            report.cut_mm = report.cut_mm.max(zone - half);
            z = half;
        }
        if z >= 0.05 {
            junctions.push((i, j, z));
        }
    }
    junctions
}

/// Each zone's outcome into the plan and the report: a built corner becomes the first piece of
/// the next move and sets the zone in effect; the others are tallied by why.
fn apply(segments: &mut [Segment], junctions: &[Junction], outcomes: Vec<Outcome>, report: &mut ZoneReport) {
    for (&(i, j, z), outcome) in junctions.iter().zip(outcomes) {
        let span = segments[i].span;
        match outcome {
            Outcome::Built(c, zk) => {
                if zk < z {
                    report.limited.add(span);
                }
                segments[i].zone_mm = Some(zk);
                segments[j].pieces.push(Piece::new(c.curve, c.len, c.lim, true, c.rho));
            }
            Outcome::Limited => report.limited.add(span),
            Outcome::Stopped => report.stopped.add(span),
            Outcome::TurnsBack => report.turns_back.add(span),
        }
    }
}

/// Builds the corners of `junctions` on fresh copies of the moves' bodies; a stub (see
/// [`stub_bends`]) is met in its middle with its curvature.
fn try_corners(
    robot: &Robot,
    originals: &[Option<Body>],
    junctions: &[Junction],
    bends: &[Option<Stub>],
) -> (Vec<Option<Body>>, Vec<Outcome>) {
    let mut bodies = originals.to_vec();
    let mut outcomes = Vec::with_capacity(junctions.len());
    // Stubs whose first corner ends in their middle (their body now begins there).
    let mut met = vec![false; bodies.len()];
    for &(i, j, z) in junctions {
        let (Some(a), Some(b)) = (&bodies[i], &bodies[j]) else {
            outcomes.push(Outcome::Limited);
            continue;
        };
        let caps = corner_caps(&a.caps, &b.caps);
        let entry = bends[i].filter(|_| met[i]);
        let exit = bends[j];
        let ends = corner::Ends { entry: entry.map(|s| (0.0, s.bend)), exit: exit.map(|s| (s.middle, s.bend)) };
        // A path that turns straight back (its next move retraces this one) cannot round the
        // corner inside the sphere: it stops at the target, as it must to turn back.
        if turns_back(robot, a, b) {
            outcomes.push(Outcome::TurnsBack);
            continue;
        }
        let found = (0..TRIES).find_map(|k| {
            let zk = z * SHRINK.powi(k as i32);
            let a = (&a.curve, a.len, a.lim.v);
            corner::build(robot, a, (&b.curve, b.len, b.lim.v), zk, &caps, ends).map(|c| (c, zk))
        });
        let Some((c, zk)) = found else {
            outcomes.push(Outcome::Limited);
            continue;
        };
        if !corner_pays(a, b, &c) {
            outcomes.push(Outcome::Stopped);
            continue;
        }
        if let Some(a) = bodies[i].as_mut() {
            a.len = c.entry;
        }
        if let Some(b) = bodies[j].as_mut() {
            b.curve = cut_start(&b.curve, c.exit);
            b.len -= c.exit;
        }
        met[j] = exit.is_some();
        outcomes.push(Outcome::Built(Box::new(c), zk));
    }
    (bodies, outcomes)
}

/// Each TCP line left a stub shorter than [`STUB_MM`] between two corners: its middle (along
/// the whole line) and the curvature (a vector, mm⁻¹) the corners meet there — the mean of the
/// polyline's turning at the line's two ends.
fn stub_bends(
    originals: &[Option<Body>],
    junctions: &[Junction],
    done: &(Vec<Option<Body>>, Vec<Outcome>),
) -> Vec<Option<Stub>> {
    let mut bends = vec![None; originals.len()];
    let built: Vec<(usize, usize, f64)> = junctions
        .iter()
        .zip(&done.1)
        .filter_map(|(&(i, j, _), o)| match o {
            Outcome::Built(c, _) => Some((i, j, c.exit)),
            Outcome::Limited | Outcome::Stopped | Outcome::TurnsBack => None,
        })
        .collect();
    let dir = |k: usize| match originals[k].as_ref().map(|b| &b.curve) {
        Some(Curve::Line { dir, .. }) => Some((*dir, originals[k].as_ref().map_or(0.0, |b| b.len))),
        Some(
            Curve::Joint { .. }
            | Curve::Arc { .. }
            | Curve::TcpQuintic(_)
            | Curve::JointQuintic { .. }
            | Curve::Rest(_),
        )
        | None => None,
    };
    for w in built.windows(2) {
        let ((i, j, exit), (j2, k, _)) = (w[0], w[1]);
        let Some(stub) = done.0[j].as_ref().map(|b| b.len).filter(|l| j == j2 && *l < STUB_MM) else { continue };
        let (Some((ti, li)), Some((tj, lj)), Some((tk, lk))) = (dir(i), dir(j), dir(k)) else { continue };
        let turn = |a: [f64; 3], b: [f64; 3], la: f64, lb: f64| [0, 1, 2].map(|x| (b[x] - a[x]) / (0.5 * (la + lb)));
        let (ka, kb) = (turn(ti, tj, li, lj), turn(tj, tk, lj, lk));
        let mut kv = [0, 1, 2].map(|x| 0.5 * (ka[x] + kb[x]));
        let along = (0..3).map(|x| kv[x] * tj[x]).sum::<f64>();
        for x in 0..3 {
            kv[x] -= along * tj[x];
        }
        bends[j] = Some(Stub { middle: exit + 0.5 * stub, bend: kv });
    }
    bends
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds;
    use crate::moves::{caps_for, move_curve};
    use crate::profile::Limits;
    use armc_lang::ast::MoveKind;
    use armc_lang::motion::{JointSpeed, MoveCmd};
    use armc_robot::kinematics::Point;

    /// A MOVL through `points` at `v` mm/s: its segments (spans at the point's index) and bodies.
    fn polyline(robot: &Robot, points: &[Point], v: f64) -> (Vec<Segment>, Vec<Option<Body>>) {
        let mut segments = Vec::new();
        let mut bodies = Vec::new();
        for (n, w) in points.windows(2).enumerate() {
            let (q0, q1) = (robot.ik(w[0]).expect("reachable"), robot.ik(w[1]).expect("reachable"));
            let cmd = MoveCmd {
                kind: MoveKind::Linear,
                start: w[0],
                start_joints: q0,
                via: None,
                target: w[1],
                target_joints: q1,
                tcp_speed: v,
                joint_speed: JointSpeed::Fraction(1.0),
                acc: 1.0,
                zone: None,
            };
            let (curve, len, kind) = move_curve(&cmd);
            let caps = caps_for(robot, &cmd);
            let bound = bounds::limits(robot, &curve, len, &caps, bounds::KEEP_MOVE, f64::INFINITY).expect("bounded");
            segments.push(Segment {
                kind,
                span: Span::new(10 * n, 10 * n + 5),
                line: n + 1,
                t_start: 0.0,
                t_end: 0.0,
                pieces: Vec::new(),
                q_start: q0,
                q_end: q1,
                v_mm_s: Some(bound.lim.v),
                zone_mm: None,
                magnet: false,
                print: None,
            });
            bodies.push(Some(Body { curve, len, lim: bound.lim, caps }));
        }
        (segments, bodies)
    }

    /// Every move but the last flies by its target with `zone`.
    fn fly(points: &[Point], v: f64, zone: f64) -> (Vec<Segment>, Vec<Option<Body>>, ZoneReport) {
        let robot = Robot::default_robot();
        let (mut segments, originals) = polyline(&robot, points, v);
        let n = segments.len();
        let blends: Vec<Option<f64>> = (0..n).map(|i| (i + 1 < n).then_some(zone)).collect();
        let mut report = ZoneReport::default();
        let bodies = corners(&robot, &mut segments, &originals, &blends, &mut report);
        (segments, bodies, report)
    }

    const SQUARE: [Point; 4] =
        [[185.0, -50.0, 100.0], [285.0, -50.0, 100.0], [285.0, 50.0, 100.0], [185.0, 50.0, 100.0]];

    #[test]
    fn a_zone_that_fits_becomes_a_corner_path_and_cuts_both_moves() {
        let (segments, bodies, report) = fly(&SQUARE, 100.0, 10.0);
        assert!(report.diagnostic().is_none(), "every zone flown as written");
        for i in 0..2 {
            assert_eq!(segments[i].zone_mm, Some(10.0));
            assert!(segments[i + 1].kind.is_move());
            let corner = &segments[i + 1].pieces[0];
            assert!(corner.corner && corner.len > 0.0);
        }
        // A line is cut exactly where it enters the sphere (10 mm before its 100 mm end) ...
        assert!((bodies[0].as_ref().map_or(0.0, |b| b.len) - 90.0).abs() < 1e-9);
        // ... and where the next one leaves it; the middle line loses both ends.
        assert!((bodies[1].as_ref().map_or(0.0, |b| b.len) - 80.0).abs() < 1e-9);
        assert!((bodies[2].as_ref().map_or(0.0, |b| b.len) - 90.0).abs() < 1e-9);
        assert_eq!(segments[2].zone_mm, None, "the last move stops");
    }

    #[test]
    fn a_zone_over_half_a_move_is_halved_and_reported() {
        let points = [[185.0, -50.0, 100.0], [285.0, -50.0, 100.0], [285.0, -30.0, 100.0]];
        let (segments, _, report) = fly(&points, 100.0, 30.0);
        // Half of the 20 mm move after the target (its ends as the joints reach them).
        assert!(segments[0].zone_mm.is_some_and(|z| (z - 10.0).abs() < 1e-6), "{:?}", segments[0].zone_mm);
        let d = report.diagnostic().expect("a W304");
        assert_eq!(d.code, Code::W304);
        assert_eq!(d.span, Some(segments[0].span));
        assert!(
            d.message.contains("shrunk to half of a neighbouring move on 1 move (by up to 20.0mm)"),
            "{}",
            d.message
        );
    }

    #[test]
    fn a_path_that_turns_back_stops_and_is_reported() {
        let points = [[185.0, 0.0, 100.0], [285.0, 0.0, 100.0], [235.0, 0.0, 100.0]];
        let (segments, bodies, report) = fly(&points, 100.0, 10.0);
        assert_eq!(segments[0].zone_mm, None);
        assert!(segments[1].pieces.is_empty(), "no corner path");
        assert_eq!(bodies[0].as_ref().map(|b| b.len), Some(100.0), "the move keeps its whole length");
        let d = report.diagnostic().expect("a W304");
        assert!(d.message.contains("not used on 1 move: the path turns back"), "{}", d.message);
    }

    #[test]
    fn a_corner_slower_than_a_stop_does_not_pay() {
        let robot = Robot::default_robot();
        let (_, bodies) = polyline(&robot, &SQUARE[..3], 100.0);
        let (Some(a), Some(b)) = (&bodies[0], &bodies[1]) else { panic!("two moves") };
        let caps = corner_caps(&a.caps, &b.caps);
        let ends = corner::Ends::default();
        let c = corner::build(&robot, (&a.curve, a.len, a.lim.v), (&b.curve, b.len, b.lim.v), 10.0, &caps, ends)
            .expect("a 10 mm corner fits");
        assert!(corner_pays(a, b, &c), "a 10 mm zone at 100 mm/s saves time");
        // The same corner crawled at 1 mm/s costs far more than stopping.
        let crawl = Corner { lim: Limits { v: 1.0, ..c.lim }, ..c.clone() };
        assert!(!corner_pays(a, b, &crawl));
    }

    #[test]
    fn every_outcome_is_applied_and_tallied() {
        let robot = Robot::default_robot();
        let points = [[185.0, -50.0, 100.0], [285.0, -50.0, 100.0], [285.0, 50.0, 100.0], [185.0, 50.0, 100.0]];
        let (mut segments, bodies) = polyline(&robot, &points, 100.0);
        let (a, b) = (bodies[0].as_ref().expect("a move"), bodies[1].as_ref().expect("a move"));
        let caps = corner_caps(&a.caps, &b.caps);
        let c = corner::build(
            &robot,
            (&a.curve, a.len, a.lim.v),
            (&b.curve, b.len, b.lim.v),
            7.0,
            &caps,
            Default::default(),
        )
        .expect("a corner");
        let junctions = [(0, 1, 10.0), (1, 2, 10.0)];
        let mut report = ZoneReport::default();
        apply(&mut segments, &junctions, vec![Outcome::Built(Box::new(c), 7.0), Outcome::Stopped], &mut report);
        assert_eq!(segments[0].zone_mm, Some(7.0));
        assert!(segments[1].pieces[0].corner);
        assert_eq!(segments[1].zone_mm, None);
        assert!(segments[2].pieces.is_empty());
        // Built smaller than asked counts as limited; the stop as stopped.
        assert_eq!((report.limited.n, report.stopped.n, report.turns_back.n, report.halved.n), (1, 1, 0, 0));
        let d = report.diagnostic().expect("a W304");
        assert_eq!(d.span, Some(segments[0].span), "at the first move a zone changed on");
        assert!(
            d.message.starts_with("ZONE not used on 1 move: stopping at the target is faster")
                && d.message.contains("; shrunk or dropped on 1 move: the corner path would leave the workspace"),
            "{}",
            d.message
        );
        apply(&mut segments, &junctions[1..], vec![Outcome::TurnsBack], &mut report);
        apply(&mut segments, &junctions[..1], vec![Outcome::Limited], &mut report);
        report.stopped_at(segments[2].span);
        assert_eq!((report.limited.n, report.stopped.n, report.turns_back.n), (2, 2, 1));
        let d = report.diagnostic().expect("a W304");
        assert!(
            d.message.contains("not used on 2 moves: stopping") && d.message.contains("shrunk or dropped on 2 moves")
        );
    }

    #[test]
    fn no_change_no_report() {
        assert!(ZoneReport::default().diagnostic().is_none());
    }
}
