//! Building the plan: each statement becomes a segment, each move a curve with its limits; the
//! zones become corner paths; then one speed profile per chain of moves joined by corners.
//!
//! Along a chain, the speed where two pieces join is as high as both pieces' limits and the
//! distances before and after allow (a backward pass, then a forward pass, as a CNC look-ahead
//! does); within a piece the speed rises from its entry speed to the highest peak the length
//! allows and falls to its exit speed. Planning is linear in the number of moves.

use crate::bounds::{self, Caps};
use crate::corner;
use crate::curve::{self, Curve};
use crate::plan::{Piece, Segment, SegmentKind};
use crate::profile::{self, Limits, Profile};
use armc_lang::ast::MoveKind;
use armc_lang::diag::{Code, Diagnostic};
use armc_lang::motion::{JointSpeed, MotionKind, MotionProgram, MoveCmd};
use armc_lang::span::Span;
use armc_robot::fmt::number;
use armc_robot::geometry::{self, Arc};
use armc_robot::{Joints, Robot};

/// A zone that cannot be built at its size (it leaves the workspace or breaks a joint limit) is
/// tried this many times, each smaller by [`SHRINK`], before it is dropped.
const TRIES: usize = 6;
const SHRINK: f64 = 0.7;

/// What happened to the program's zones, reported once for the whole program (W304).
#[derive(Default)]
struct ZoneReport {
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

/// What became of a zone.
enum Outcome {
    Built(Box<corner::Corner>, f64),
    /// No corner path fits (it would leave the workspace or break a joint limit).
    Limited,
    /// Stopping at the target is faster.
    Stopped,
    /// The next move leaves the way this one came.
    TurnsBack,
}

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

/// Pieces in a row whose limits differ by less than this ratio share one profile.
const SIMILAR: f64 = 0.8;

/// A line left shorter than this between two corners is replaced by their meeting in its middle.
const STUB_MM: f64 = 0.2;

/// Where two corners meet on a stub line, and the curvature they share there.
#[derive(Clone, Copy)]
struct Stub {
    middle: f64,
    bend: [f64; 3],
}

/// A move's own path and what it may demand along it.
#[derive(Clone)]
struct Body {
    curve: Curve,
    len: f64,
    lim: Limits,
    caps: Caps,
}

fn caps_for(robot: &Robot, cmd: &MoveCmd) -> Caps {
    let m = &robot.motion;
    let joint = [0, 1, 2].map(|k| {
        let v = match (cmd.kind, cmd.joint_speed) {
            (MoveKind::Joint, JointSpeed::Fraction(f)) => f * m.max_speed_deg_s[k],
            (MoveKind::Joint, JointSpeed::Cap(w)) => w.min(m.max_speed_deg_s[k]),
            _ => m.max_speed_deg_s[k],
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

/// W303 for a MOVL or MOVC played at `v` instead of its V: its own arc's centripetal demand when
/// the TCP's limits alone set that speed, else the joints.
fn slowed(cmd: &MoveCmd, span: Span, v: f64, curve: &Curve, v_tcp: f64) -> Diagnostic {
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
        _ => Diagnostic::new(Code::W303, span, format!("{what} to respect the joint limits"))
            .with_help("near the edge of the workspace the joints turn fast for a small TCP motion; lower V or move the path inward"),
    }
}

/// The caps of a corner between two moves: the lower of each.
fn corner_caps(a: &Caps, b: &Caps) -> Caps {
    let min = |x: Limits, y: Limits| Limits { v: x.v.min(y.v), a: x.a.min(y.a), j: x.j.min(y.j) };
    let joint = [0, 1, 2].map(|k| min(a.joint[k], b.joint[k]));
    let tcp = match (a.tcp, b.tcp) {
        (Some(x), Some(y)) => Some(min(x, y)),
        (x, y) => x.or(y),
    };
    Caps { joint, tcp }
}

fn move_curve(cmd: &MoveCmd) -> (Curve, f64, SegmentKind) {
    match cmd.kind {
        MoveKind::Joint => {
            let (c0, c1) = (cmd.start_joints.actuated(), cmd.target_joints.actuated());
            let d = armc_robot::Actuated::new(c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]);
            let len = if (0..3).any(|k| d[k].abs() > 1e-12) { 1.0 } else { 0.0 };
            (Curve::Joint { c0, d, u0: 0.0 }, len, SegmentKind::Movj)
        }
        MoveKind::Circular => match cmd.via.map(|via| Arc::through(cmd.start, via, cmd.target)) {
            Some(Ok(arc)) => (Curve::Arc { arc, s0: 0.0 }, arc.length(), SegmentKind::Movc),
            _ => {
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

/// The same curve without its first `by` units of parameter.
fn cut_start(c: &Curve, by: f64) -> Curve {
    match c.clone() {
        Curve::Joint { c0, d, u0 } => Curve::Joint { c0, d, u0: u0 + by },
        Curve::Line { p0, dir, s0 } => Curve::Line { p0, dir, s0: s0 + by },
        Curve::Arc { arc, s0 } => Curve::Arc { arc, s0: s0 + by },
        other => other,
    }
}

/// A piece as the speed passes see it: its length, limits and junction factor to the next.
type Item = (f64, Limits, f64);

/// Entry and exit speed of each piece of a chain that starts at most at `v_start` and ends at
/// most at `v_end`: a backward pass (each piece can slow to what follows), then a forward pass
/// (each can speed up from what precedes), as a CNC look-ahead does.
fn junction_speeds(items: &[Item], v_start: f64, v_end: f64) -> Vec<(f64, f64)> {
    let n = items.len();
    let mut v = vec![(0.0, 0.0); n];
    let mut next_in = 0.0;
    for i in (0..n).rev() {
        let (len, lim, rho) = items[i];
        let out = if i + 1 == n { v_end.min(lim.v) } else { lim.v.min(next_in / rho) };
        v[i] = (profile::reachable(out, len, lim.v, lim), out);
        next_in = v[i].0;
    }
    let mut prev_out = 0.0;
    for i in 0..n {
        let (len, lim, _) = items[i];
        let inn = if i == 0 { v[0].0.min(v_start) } else { v[i].0.min(prev_out * items[i - 1].2) };
        let out = v[i].1.min(profile::reachable(inn, len, lim.v, lim));
        v[i] = (inn, out);
        prev_out = out;
    }
    v
}

/// The time a chain takes (see [`junction_speeds`]).
fn chain_time(items: &[Item], v_start: f64, v_end: f64) -> f64 {
    items
        .iter()
        .zip(junction_speeds(items, v_start, v_end))
        .map(|(&(len, lim, _), (a, b))| Profile::new(len, a, b, lim).duration)
        .sum()
}

/// Whether a corner saves time over stopping at the target, judged on the second half of the
/// move before and the first half of the move after, entered and left as fast as stopping allows.
/// Where the curvature would force the corner path slower than a stop costs (a tight zone at a
/// high speed), the robot stops at the target instead — still within the zone.
fn corner_pays(a: &Body, b: &Body, c: &corner::Corner) -> bool {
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

struct Builder<'a> {
    robot: &'a Robot,
    segments: Vec<Segment>,
    /// For each segment that is a move: its body (the part not replaced by corners).
    bodies: Vec<Option<Body>>,
    /// Each move's whole body, kept to plan a chain with stops instead when that is faster.
    originals: Vec<Option<Body>>,
    diagnostics: Vec<Diagnostic>,
    zones: ZoneReport,
}

/// Builds the timed segments of a program and what planning found.
pub fn build(program: &MotionProgram) -> (Vec<Segment>, Vec<Diagnostic>) {
    let mut b = Builder {
        robot: &program.robot,
        segments: Vec::with_capacity(program.motions.len()),
        bodies: Vec::with_capacity(program.motions.len()),
        originals: Vec::new(),
        diagnostics: Vec::new(),
        zones: ZoneReport::default(),
    };
    let blends = b.segments_of(program);
    b.corners(&blends);
    b.time();
    b.report_zones();
    (b.segments, b.diagnostics)
}

impl Builder<'_> {
    /// One segment per statement, each move with its body; returns for each segment the zone it
    /// blends into the next move with, if any.
    fn segments_of(&mut self, program: &MotionProgram) -> Vec<Option<f64>> {
        let motions = &program.motions;
        let mut q = self.robot.home.joints_deg;
        let mut magnet = false;
        let mut blends = Vec::with_capacity(motions.len());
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
                        self.diagnostics.push(
                            Diagnostic::new(
                                Code::W305,
                                m.span,
                                format!(
                                    "ZONE={}mm is ignored: {} needs the robot at rest",
                                    number(z),
                                    match next.map(|n| &n.kind) {
                                        Some(MotionKind::Wait(_)) => "the WAIT that follows",
                                        Some(MotionKind::Magnet(_)) => "the MAGNET that follows",
                                        _ => "the end of the program",
                                    }
                                ),
                            )
                            .with_help("the move stops exactly at its target (FINE)"),
                        );
                    }
                    let (curve, len, kind) = move_curve(cmd);
                    let caps = caps_for(self.robot, cmd);
                    // The evaluator checked every point of the path, so the bounds exist.
                    let bound =
                        bounds::limits(self.robot, &curve, len, &caps, bounds::KEEP_MOVE, f64::INFINITY).unwrap_or(
                            bounds::Bound { lim: Limits { v: 1.0, a: 1.0, j: 1.0 }, v_programmed: 1.0, v_tcp: 1.0 },
                        );
                    let lim = bound.lim;
                    if kind != SegmentKind::Movj
                        && lim.v < bound.v_programmed * (1.0 - 1e-9)
                        && warned_w303.insert(m.span.start)
                    {
                        self.diagnostics.push(slowed(cmd, m.span, lim.v, &curve, bound.v_tcp));
                    }
                    let v_mm_s = (kind != SegmentKind::Movj).then_some(lim.v);
                    let seg = Segment {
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
                    };
                    q = cmd.target_joints;
                    (seg, Some(Body { curve, len, lim, caps }), zone.filter(|_| blends_out))
                }
            };
            self.segments.push(seg);
            self.bodies.push(body);
            blends.push(blend);
        }
        blends
    }

    /// Replaces each zone's corner by a corner path: cuts the two moves' bodies and puts the corner
    /// first in the second move's pieces.
    fn corners(&mut self, blends: &[Option<f64>]) {
        let robot = self.robot;
        self.originals = self.bodies.clone();
        // The junctions (move, next move, zone), the zone fitted to half of either move
        // (measured between the targets).
        let mut junctions = Vec::new();
        for i in 0..self.segments.len() {
            let Some(zone) = blends[i] else { continue };
            let Some(j) = (i + 1..self.segments.len()).find(|&j| self.segments[j].kind != SegmentKind::Print) else {
                continue;
            };
            let chord = |s: &Segment| geometry::dist(robot.fk(s.q_start), robot.fk(s.q_end));
            let half = 0.5 * chord(&self.segments[i]).min(chord(&self.segments[j]));
            let mut z = zone;
            if z > half {
                self.zones.halved.add(self.segments[i].span);
                self.zones.cut_mm = self.zones.cut_mm.max(zone - half);
                z = half;
            }
            if z >= 0.05 {
                junctions.push((i, j, z));
            }
        }
        let bends = vec![None; self.segments.len()];
        let mut done = self.try_corners(&junctions, &bends);
        // Lines left as stubs between two corners (a drawing's short lines with zones of about
        // half their length): the two corners meet in the stub's middle, with the tangent of the
        // line and the curvature the polyline has there, so the curvature does not drop to zero
        // and back at every point. Their ends move by at most half the stub (0.1 mm).
        let mut bends = self.stub_bends(&junctions, &done);
        for _ in 0..3 {
            if bends.iter().all(Option::is_none) {
                break;
            }
            let attempt = self.try_corners(&junctions, &bends);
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
        self.bodies = bodies;
        for (&(i, j, z), outcome) in junctions.iter().zip(outcomes) {
            let span = self.segments[i].span;
            match outcome {
                Outcome::Built(c, zk) => {
                    if zk < z {
                        self.zones.limited.add(span);
                    }
                    self.segments[i].zone_mm = Some(zk);
                    self.segments[j].pieces.push(Piece::new(c.curve, c.len, c.lim, true, c.rho));
                }
                Outcome::Limited => self.zones.limited.add(span),
                Outcome::Stopped => self.zones.stopped.add(span),
                Outcome::TurnsBack => self.zones.turns_back.add(span),
            }
        }
    }

    /// Builds the corners of `junctions` on fresh copies of the moves' bodies; a stub (see
    /// [`Self::stub_bends`]) is met in its middle with its curvature.
    fn try_corners(
        &self,
        junctions: &[(usize, usize, f64)],
        bends: &[Option<Stub>],
    ) -> (Vec<Option<Body>>, Vec<Outcome>) {
        let robot = self.robot;
        let mut bodies = self.originals.clone();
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
            let a = bodies[i].as_mut().expect("checked above");
            a.len = c.entry;
            let b = bodies[j].as_mut().expect("checked above");
            b.curve = cut_start(&b.curve, c.exit);
            b.len -= c.exit;
            met[j] = exit.is_some();
            outcomes.push(Outcome::Built(Box::new(c), zk));
        }
        (bodies, outcomes)
    }

    /// Each TCP line left a stub shorter than [`STUB_MM`] between two corners: its middle (along
    /// the whole line) and the curvature (a vector, mm⁻¹) the corners meet there — the mean of the
    /// polyline's turning at the line's two ends.
    fn stub_bends(
        &self,
        junctions: &[(usize, usize, f64)],
        done: &(Vec<Option<Body>>, Vec<Outcome>),
    ) -> Vec<Option<Stub>> {
        let mut bends = vec![None; self.segments.len()];
        let built: Vec<(usize, usize, f64)> = junctions
            .iter()
            .zip(&done.1)
            .filter_map(|(&(i, j, _), o)| match o {
                Outcome::Built(c, _) => Some((i, j, c.exit)),
                _ => None,
            })
            .collect();
        let dir = |k: usize| match self.originals[k].as_ref().map(|b| &b.curve) {
            Some(Curve::Line { dir, .. }) => Some((*dir, self.originals[k].as_ref().map_or(0.0, |b| b.len))),
            _ => None,
        };
        for w in built.windows(2) {
            let ((i, j, exit), (j2, k, _)) = (w[0], w[1]);
            let Some(stub) = done.0[j].as_ref().map(|b| b.len).filter(|l| j == j2 && *l < STUB_MM) else { continue };
            let (Some((ti, li)), Some((tj, lj)), Some((tk, lk))) = (dir(i), dir(j), dir(k)) else { continue };
            let turn =
                |a: [f64; 3], b: [f64; 3], la: f64, lb: f64| [0, 1, 2].map(|x| (b[x] - a[x]) / (0.5 * (la + lb)));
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

    /// Puts each move's body after its corner, runs one speed profile along each chain of pieces
    /// joined by corners, and places every segment in time.
    fn time(&mut self) {
        for (seg, body) in self.segments.iter_mut().zip(self.bodies.drain(..)) {
            if let Some(b) = body {
                seg.pieces.push(Piece::new(b.curve, b.len, b.lim, false, 1.0));
            }
        }
        // Chains: runs of pieces where each one after the first is a corner or follows one.
        let mut chain: Vec<(usize, usize)> = Vec::new();
        for i in 0..self.segments.len() {
            for k in 0..self.segments[i].pieces.len() {
                let joins = self.segments[i].pieces[k].corner || (k > 0 && self.segments[i].pieces[k - 1].corner);
                if !joins && !chain.is_empty() {
                    self.profile_chain(&chain);
                    chain.clear();
                }
                chain.push((i, k));
            }
            if !self.segments[i].is_move() && self.segments[i].kind != SegmentKind::Print && !chain.is_empty() {
                self.profile_chain(&chain);
                chain.clear();
            }
        }
        if !chain.is_empty() {
            self.profile_chain(&chain);
        }
        // Until now each piece's times are relative to its profile's start.
        let mut t = 0.0;
        let mut profile_t0 = 0.0;
        for seg in &mut self.segments {
            seg.t_start = t;
            if seg.pieces.is_empty() {
                t += seg.t_end;
            }
            for p in &mut seg.pieces {
                if p.s0 == 0.0 {
                    profile_t0 = t;
                }
                p.profile_t0 = profile_t0;
                p.t0 += profile_t0;
                p.t1 += profile_t0;
                t = p.t1;
            }
            seg.t_end = t;
        }
    }

    /// Speeds where the chain's pieces join, then each piece's profile. Should the chain still
    /// take longer than its moves with a stop at every target (the corners were judged one by
    /// one), it stops at every target instead.
    fn profile_chain(&mut self, chain: &[(usize, usize)]) {
        self.profile_pieces(chain);
        let corners = chain.iter().filter(|&&(i, k)| self.segments[i].pieces[k].corner).count();
        if corners == 0 {
            return;
        }
        let time: f64 = chain.iter().map(|&(i, k)| &self.segments[i].pieces[k]).map(|p| p.t1 - p.t0).sum();
        let mut moves: Vec<usize> = chain.iter().map(|&(i, _)| i).collect();
        moves.dedup();
        let stopping: f64 = moves
            .iter()
            .filter_map(|&i| self.originals[i].as_ref())
            .map(|b| Profile::new(b.len, 0.0, 0.0, b.lim).duration)
            .sum();
        if time <= stopping {
            return;
        }
        for &i in &moves {
            let Some(Body { curve, len, lim, .. }) = self.originals[i].clone() else { continue };
            self.segments[i].pieces = vec![Piece::new(curve, len, lim, false, 1.0)];
            if self.segments[i].zone_mm.take().is_some() {
                self.zones.stopped.add(self.segments[i].span);
            }
        }
        // The move before the chain's first corner flew by too.
        if let Some(&first) = moves.first() {
            if self.segments[first].zone_mm.take().is_some() {
                self.zones.stopped.add(self.segments[first].span);
            }
        }
    }

    /// Runs of similar pieces (joined with no change of parameter, limits within [`SIMILAR`] of
    /// each other: a drawing's corners) share one profile, so speed changes smoothly across
    /// them instead of the acceleration returning to zero at every short piece; then the speeds
    /// where runs join, and each run's profile.
    fn profile_pieces(&mut self, chain: &[(usize, usize)]) {
        let mut runs: Vec<(Vec<(usize, usize)>, Item)> = Vec::new();
        for &(i, k) in chain {
            let p = &self.segments[i].pieces[k];
            let similar = |a: f64, b: f64| a.min(b) >= SIMILAR * a.max(b);
            // A piece of no length (a stub both corners met in its middle) joins any run as it is.
            let empty = p.len < 1e-9;
            match runs.last_mut() {
                Some((members, (len, lim, rho)))
                    if (*rho - 1.0).abs() < 1e-12
                        && (empty
                            || (similar(lim.v, p.lim.v) && similar(lim.a, p.lim.a) && similar(lim.j, p.lim.j))) =>
                {
                    members.push((i, k));
                    *len += p.len;
                    if !empty {
                        *lim = Limits { v: lim.v.min(p.lim.v), a: lim.a.min(p.lim.a), j: lim.j.min(p.lim.j) };
                    }
                    *rho = p.rho;
                }
                _ => runs.push((vec![(i, k)], (p.len, p.lim, p.rho))),
            }
        }
        let items: Vec<Item> = runs.iter().map(|r| r.1).collect();
        for ((members, (len, lim, _)), (v_in, v_out)) in runs.iter().zip(junction_speeds(&items, 0.0, 0.0)) {
            let profile = Profile::new(*len, v_in, v_out, *lim);
            let mut s0 = 0.0;
            for &(i, k) in members {
                let p = &mut self.segments[i].pieces[k];
                p.profile = profile;
                p.lim = *lim;
                p.s0 = s0;
                p.t0 = profile.time_at(s0);
                s0 += p.len;
                p.t1 = if s0 >= *len { profile.duration } else { profile.time_at(s0) };
            }
        }
    }

    /// One W304 for the whole program: how many zones changed and why, at the first of them.
    fn report_zones(&mut self) {
        let z = &self.zones;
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
        let first = reasons.iter().filter_map(|(t, _)| t.first).min_by_key(|s| s.start);
        let Some(span) = first else { return };
        self.diagnostics.push(
            Diagnostic::new(Code::W304, span, format!("ZONE {} (the first here)", parts.join("; ")))
                .with_help("a zone may be at most half of the move before it and after it, and its curve's centripetal acceleration and jerk limit its speed: a larger zone or a lower speed lets the robot fly by"),
        );
    }
}
