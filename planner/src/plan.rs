//! From a motion program to a time-parameterised plan that can be sampled at any time.
//!
//! Every move is a geometric path with a jerk-limited S-curve along it:
//! - MOVJ: a straight line in joint space, its parameter u ∈ [0, 1] limited by the actuated
//!   coordinates' limits divided by how far each travels — all start and stop together, and
//!   the binding coordinate runs its time-optimal profile.
//! - MOVL / MOVC: the TCP along a line or an arc under the TCP limits. The joints' derivatives
//!   along the path (exact, from inverse kinematics on jets) bound joint speed, acceleration
//!   and jerk; when they would be exceeded the whole move is played slower by a time scale
//!   (W303), which keeps the path and the profile's shape.
//! - A zone blends a move into the next by overlapping them: the next move starts when the
//!   TCP enters the zone's sphere, and the two joint-space displacements add, so speed is
//!   continuous. The overlap is shrunk until the blend keeps every limit (W304).

use crate::jet::{self, Jet};
use crate::scurve::{Limits, SCurve};
use armc_lang::ast::MoveKind;
use armc_lang::diag::{Code, Diagnostic};
use armc_lang::motion::{JointSpeed, MotionKind, MotionProgram, MoveCmd};
use armc_lang::span::Span;
use armc_robot::geometry::{self, Arc};
use armc_robot::kinematics::Point;
use armc_robot::{Actuated, Joints, Robot};

/// Joint-space derivatives along a TCP path are sampled at least this densely (mm); they vary
/// smoothly, and the bounds carry a margin.
const BOUND_STEP_MM: f64 = 2.0;
const BOUND_MARGIN: f64 = 1.05;

#[derive(Clone, Debug, PartialEq)]
pub enum Path {
    /// A straight line in joint space.
    Joint { q0: Joints, q1: Joints },
    /// A straight TCP line.
    Line { p0: Point, p1: Point },
    /// A TCP arc.
    Arc(Arc),
    /// At rest.
    Rest,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    Movj,
    Movl,
    Movc,
    Wait,
    Magnet,
    Print,
}

impl SegmentKind {
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Movj => "movj",
            SegmentKind::Movl => "movl",
            SegmentKind::Movc => "movc",
            SegmentKind::Wait => "wait",
            SegmentKind::Magnet => "magnet",
            SegmentKind::Print => "print",
        }
    }
}

/// One motion, WAIT, MAGNET or PRINT of the program, placed in time.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    pub span: Span,
    /// The statement's source line.
    pub line: usize,
    pub t_start: f64,
    pub t_end: f64,
    pub path: Path,
    /// Along the path: u ∈ [0, 1] for MOVJ, millimetres for MOVL and MOVC.
    pub profile: SCurve,
    pub q_start: Joints,
    pub q_end: Joints,
    /// The TCP speed in effect (after any slowing), for MOVL and MOVC.
    pub v_mm_s: Option<f64>,
    /// The zone in effect (after any shrinking); `None` for FINE.
    pub zone_mm: Option<f64>,
    /// The magnet's state from this segment on.
    pub magnet: bool,
    pub print: Option<String>,
}

/// The plan: segments in time order, and what planning found.
#[derive(Clone, Debug)]
pub struct Plan {
    pub robot: Robot,
    pub segments: Vec<Segment>,
    pub duration: f64,
    pub diagnostics: Vec<Diagnostic>,
}

/// One instant of the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// j1, j2, j3 in degrees.
    pub joints: Joints,
    /// Their speeds in degrees per second.
    pub joint_speeds: Joints,
    /// Their accelerations in degrees per second squared.
    pub joint_accels: Joints,
    pub tcp: Point,
    pub magnet: bool,
}

impl Segment {
    fn is_move(&self) -> bool {
        matches!(self.kind, SegmentKind::Movj | SegmentKind::Movl | SegmentKind::Movc)
    }

    /// Actuated coordinates and their first three time derivatives at local time `t`.
    fn actuated_at(&self, robot: &Robot, t: f64) -> [Actuated; 4] {
        let st = self.profile.at(t);
        match &self.path {
            Path::Joint { q0, q1 } => {
                let (c0, c1) = (q0.actuated(), q1.actuated());
                let mut out = [Actuated::default(); 4];
                for k in 0..3 {
                    let d = c1[k] - c0[k];
                    out[0][k] = if st.s >= 1.0 { c1[k] } else { c0[k] + st.s * d };
                    out[1][k] = st.v * d;
                    out[2][k] = st.a * d;
                    out[3][k] = st.j * d;
                }
                out
            }
            Path::Line { .. } | Path::Arc(_) => {
                if t >= self.profile.duration {
                    return at_rest(self.q_end);
                }
                // The path parameter's own time series makes the jets derivatives in time.
                let jets = jet::actuated(robot, tcp_jets(&self.path, Jet([st.s, st.v, st.a, st.j])));
                let mut out = [Actuated::default(); 4];
                for k in 0..3 {
                    for o in 0..4 {
                        out[o][k] = jets[k].0[o];
                    }
                }
                out
            }
            Path::Rest => at_rest(self.q_end),
        }
    }
}

/// At rest at `q`: its actuated coordinates, no motion.
fn at_rest(q: Joints) -> [Actuated; 4] {
    [q.actuated(), Actuated::default(), Actuated::default(), Actuated::default()]
}

/// The TCP position as jets of a path parameter jet `s` (arc length in mm).
fn tcp_jets(path: &Path, s: Jet) -> [Jet; 3] {
    match path {
        Path::Line { p0, p1 } => {
            let len = geometry::dist(*p0, *p1).max(1e-12);
            [0, 1, 2].map(|k| s * ((p1[k] - p0[k]) / len) + p0[k])
        }
        Path::Arc(arc) => {
            let ang = s * (1.0 / arc.radius);
            let (c, sn) = (ang.cos(), ang.sin());
            [0, 1, 2].map(|k| c * (arc.radius * arc.u[k]) + sn * (arc.radius * arc.v[k]) + arc.center[k])
        }
        _ => [Jet::constant(0.0); 3],
    }
}

struct Planner<'a> {
    robot: &'a Robot,
    program: &'a MotionProgram,
    segments: Vec<Segment>,
    diagnostics: Vec<Diagnostic>,
    warned: std::collections::HashSet<(usize, Code)>,
    magnet: bool,
}

/// Plans a motion program (one that evaluated without errors).
pub fn plan(program: &MotionProgram) -> Plan {
    let robot = &program.robot;
    let mut p = Planner {
        robot,
        program,
        segments: Vec::with_capacity(program.motions.len()),
        diagnostics: Vec::new(),
        warned: Default::default(),
        magnet: false,
    };
    p.run();
    let duration = p.segments.iter().map(|s| s.t_end).fold(0.0, f64::max);
    armc_lang::diag::sort(&mut p.diagnostics);
    Plan { robot: robot.clone(), segments: p.segments, duration, diagnostics: p.diagnostics }
}

impl Planner<'_> {
    fn warn(&mut self, d: Diagnostic) {
        let key = (d.span.map(|s| s.start).unwrap_or(0), d.code);
        if self.warned.insert(key) {
            self.diagnostics.push(d);
        }
    }

    fn run(&mut self) {
        let motions = &self.program.motions;
        let home = self.robot.home.joints_deg;
        let mut q = home;
        let mut t = 0.0;
        let mut blends_in = false;
        for (i, m) in motions.iter().enumerate() {
            let line = m.line;
            let rest = |kind, duration: f64, q: Joints, magnet, print| Segment {
                kind,
                span: m.span,
                line,
                t_start: t,
                t_end: t + duration,
                path: Path::Rest,
                profile: SCurve::new(0.0, Limits { v: 1.0, a: 1.0, j: 1.0 }),
                q_start: q,
                q_end: q,
                v_mm_s: None,
                zone_mm: None,
                magnet,
                print,
            };
            match &m.kind {
                MotionKind::Wait(d) => {
                    blends_in = false;
                    let seg = rest(SegmentKind::Wait, *d, q, self.magnet, None);
                    t = seg.t_end;
                    self.segments.push(seg);
                }
                MotionKind::Magnet(on) => {
                    blends_in = false;
                    self.magnet = *on;
                    self.segments.push(rest(SegmentKind::Magnet, 0.0, q, *on, None));
                }
                MotionKind::Print(text) => {
                    self.segments.push(rest(SegmentKind::Print, 0.0, q, self.magnet, Some(text.clone())))
                }
                MotionKind::Move(cmd) => {
                    // A zone needs a move to blend into; the next statement that is not a PRINT decides.
                    let next = motions[i + 1..].iter().find(|n| !matches!(n.kind, MotionKind::Print(_)));
                    let zone_out = cmd.zone.filter(|z| *z > 0.0);
                    let blends_out = zone_out.is_some() && matches!(next.map(|n| &n.kind), Some(MotionKind::Move(_)));
                    let mut seg = self.plan_move(cmd, m.span, line, t, blends_out || blends_in);
                    seg.magnet = self.magnet;
                    if let Some(z) = zone_out {
                        if blends_out {
                            seg.zone_mm = Some(z);
                        } else {
                            self.warn(
                                Diagnostic::new(
                                    Code::W305,
                                    m.span,
                                    format!(
                                        "ZONE={}mm is ignored: {} needs the robot at rest",
                                        armc_robot::fmt::number(z),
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
                    }
                    blends_in = blends_out;
                    self.blend_into(&mut seg);
                    t = seg.t_end;
                    q = seg.q_end;
                    self.segments.push(seg);
                }
            }
        }
    }

    /// `blended`: the move blends with a neighbour, so it runs on half the acceleration and jerk
    /// (two overlapping moves then add up to at most the limits).
    fn plan_move(&mut self, cmd: &MoveCmd, span: Span, line: usize, t: f64, blended: bool) -> Segment {
        let r = self.robot;
        let m = &r.motion;
        let cmd = &MoveCmd { acc: if blended { cmd.acc * 0.5 } else { cmd.acc }, ..cmd.clone() };
        let (path, profile, v_mm_s, kind) = match cmd.kind {
            MoveKind::Joint => {
                let (c0, c1) = (cmd.start_joints.actuated(), cmd.target_joints.actuated());
                let mut lim = Limits { v: f64::INFINITY, a: f64::INFINITY, j: f64::INFINITY };
                for k in 0..3 {
                    let d = (c1[k] - c0[k]).abs();
                    if d < 1e-12 {
                        continue;
                    }
                    let v = match cmd.joint_speed {
                        JointSpeed::Fraction(f) => f * m.max_speed_deg_s[k],
                        JointSpeed::Cap(w) => w.min(m.max_speed_deg_s[k]),
                    };
                    lim.v = lim.v.min(v / d);
                    lim.a = lim.a.min(cmd.acc * m.max_accel_deg_s2[k] / d);
                    lim.j = lim.j.min(cmd.acc * m.max_jerk_deg_s3[k] / d);
                }
                let dist = if lim.v.is_finite() { 1.0 } else { 0.0 };
                let lim = if lim.v.is_finite() { lim } else { Limits { v: 1.0, a: 1.0, j: 1.0 } };
                (
                    Path::Joint { q0: cmd.start_joints, q1: cmd.target_joints },
                    SCurve::new(dist, lim),
                    None,
                    SegmentKind::Movj,
                )
            }
            MoveKind::Linear | MoveKind::Circular => {
                let (path, len, kind) = match (cmd.kind, cmd.via) {
                    (MoveKind::Circular, Some(via)) => match Arc::through(cmd.start, via, cmd.target) {
                        Ok(arc) => (Path::Arc(arc), arc.length(), SegmentKind::Movc),
                        Err(_) => (
                            Path::Line { p0: cmd.start, p1: cmd.target },
                            geometry::dist(cmd.start, cmd.target),
                            SegmentKind::Movc,
                        ),
                    },
                    _ => (
                        Path::Line { p0: cmd.start, p1: cmd.target },
                        geometry::dist(cmd.start, cmd.target),
                        SegmentKind::Movl,
                    ),
                };
                let tcp =
                    Limits { v: cmd.tcp_speed, a: cmd.acc * m.max_tcp_accel_mm_s2, j: cmd.acc * m.max_tcp_jerk_mm_s3 };
                let lim = self.joint_safe_limits(&path, len, tcp, cmd);
                if lim.v < tcp.v * (1.0 - 1e-9) {
                    self.warn(
                        Diagnostic::new(
                            Code::W303,
                            span,
                            format!(
                                "{} slowed from V={}mm/s to {}mm/s ({:.0}%) to respect the joint limits",
                                cmd.kind.keyword(),
                                armc_robot::fmt::number(tcp.v),
                                armc_robot::fmt::number((lim.v * 10.0).floor() / 10.0),
                                100.0 * lim.v / tcp.v
                            ),
                        )
                        .with_help("near the edge of the workspace the joints turn fast for a small TCP motion; lower V or move the path inward"),
                    );
                }
                (path, SCurve::new(len, lim), Some(lim.v), kind)
            }
        };
        Segment {
            kind,
            span,
            line,
            t_start: t,
            t_end: t + profile.duration,
            path,
            profile,
            q_start: cmd.start_joints,
            q_end: cmd.target_joints,
            v_mm_s,
            zone_mm: None,
            magnet: false,
            print: None,
        }
    }

    /// TCP limits for a path that keep every actuated coordinate within its speed, acceleration
    /// and jerk limits. With d1, d2, d3 the largest first, second and third derivatives of a
    /// coordinate along the path (per mm), its speed is at most d1·V, its acceleration
    /// d2·V² + d1·A and its jerk d3·V³ + 3·d2·V·A + d1·J. The TCP acceleration and jerk are
    /// lowered first; the speed V only when that is not enough (the caller reports W303).
    fn joint_safe_limits(&self, path: &Path, len: f64, tcp: Limits, cmd: &MoveCmd) -> Limits {
        if len < 1e-9 {
            return tcp;
        }
        let m = &self.robot.motion;
        let n = ((len / BOUND_STEP_MM).ceil() as usize).max(8);
        let mut d = [[0.0f64; 3]; 3]; // largest |d1|, |d2|, |d3| per coordinate
        for i in 0..=n {
            let s = len * i as f64 / n as f64;
            let jets = jet::actuated(self.robot, tcp_jets(path, Jet([s, 1.0, 0.0, 0.0])));
            for k in 0..3 {
                for o in 0..3 {
                    d[o][k] = d[o][k].max(jets[k].0[o + 1].abs() * BOUND_MARGIN);
                }
            }
        }
        let limits = |k: usize| (m.max_speed_deg_s[k], cmd.acc * m.max_accel_deg_s2[k], cmd.acc * m.max_jerk_deg_s3[k]);
        // Keep at least this share of the TCP acceleration and jerk before lowering V.
        const KEEP: f64 = 0.25;
        let mut v = tcp.v;
        for _ in 0..200 {
            let mut a = tcp.a;
            let mut j = tcp.j;
            let mut fits = true;
            for k in 0..3 {
                let (vm, am, _) = limits(k);
                if d[0][k] * v > vm {
                    fits = false;
                    break;
                }
                if d[1][k] * v * v + d[0][k] * a > am {
                    a = (am - d[1][k] * v * v) / d[0][k].max(1e-12);
                }
            }
            // The jerk bound uses the final acceleration, which only went down.
            for k in 0..3 {
                let (_, _, jm) = limits(k);
                if d[2][k] * v * v * v + 3.0 * d[1][k] * v * a + d[0][k] * j > jm {
                    j = (jm - d[2][k] * v * v * v - 3.0 * d[1][k] * v * a) / d[0][k].max(1e-12);
                }
            }
            if fits && a >= KEEP * tcp.a && j >= KEEP * tcp.j {
                return Limits { v, a, j };
            }
            v *= 0.97;
        }
        tcp.time_scaled(v / tcp.v)
    }

    /// Starts `seg` early, inside the previous move's zone, when that move has one: the
    /// overlap is as long as the TCP spends inside the zone's sphere, at most the previous
    /// move's braking and this move's acceleration, and shrunk until the blend keeps every limit.
    fn blend_into(&mut self, seg: &mut Segment) {
        // The previous move, if no rest segment (WAIT / MAGNET) stands between.
        let Some(prev_index) = self.segments.iter().rposition(|s| s.kind != SegmentKind::Print) else { return };
        let prev = &self.segments[prev_index];
        let Some(zone) = prev.zone_mm else { return };
        if !prev.is_move() {
            return;
        }
        let robot = self.robot;
        // Half of either neighbouring segment at most (W304).
        let len = |s: &Segment| geometry::dist(robot.fk(s.q_start), robot.fk(s.q_end));
        let half = 0.5 * len(prev).min(len(seg));
        let mut z = zone;
        if z > half {
            z = half;
            let span = prev.span;
            let msg = if half < 0.05 {
                format!("ZONE={}mm is dropped: a neighbouring move has no length", armc_robot::fmt::number(zone))
            } else {
                format!("ZONE={}mm shrunk to {:.1}mm to fit its segments", armc_robot::fmt::number(zone), z)
            };
            self.warn(
                Diagnostic::new(Code::W304, span, msg)
                    .with_help("a zone may be at most half of the move before it and of the move after it"),
            );
        }
        let prev = &self.segments[prev_index];
        let target = robot.fk(prev.q_end);
        // When does the TCP enter the sphere? The last time it is farther than z (bisection).
        let dur = prev.profile.duration;
        let outside = |t: f64| geometry::dist(robot.fk(prev.actuated_at(robot, t)[0].joints()), target) > z;
        let (mut lo, mut hi) = (0.0, dur);
        if !outside(lo) {
            lo = 0.0;
            hi = 0.0;
        }
        for _ in 0..32 {
            let mid = 0.5 * (lo + hi);
            if outside(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let brake = prev.profile.accel_time();
        let accel = seg.profile.accel_time();
        let mut overlap = (dur - hi).min(brake).min(accel).max(0.0);
        let mut shrunk = false;
        while overlap > 1e-6 && !self.blend_ok(prev_index, seg, overlap) {
            overlap *= 0.7;
            shrunk = true;
        }
        if overlap <= 1e-6 {
            overlap = 0.0;
        }
        let prev_end = self.segments[prev_index].t_end;
        let start = prev_end - overlap;
        seg.t_end = start + seg.profile.duration;
        seg.t_start = start;
        // PRINTs between the two moves are reached where the blend begins.
        for p in &mut self.segments[prev_index + 1..] {
            p.t_start = start;
            p.t_end = start;
        }
        if shrunk {
            let span = self.segments[prev_index].span;
            self.warn(
                Diagnostic::new(Code::W304, span, "zone shrunk so that the corner keeps the joint limits")
                    .with_help("a smaller zone or a lower speed avoids this"),
            );
        }
        let z_effective = if overlap > 0.0 { Some(z) } else { None };
        self.segments[prev_index].zone_mm = z_effective;
    }

    /// Whether overlapping `seg` by `overlap` seconds with segment `prev_index` keeps the
    /// actuated coordinates within their limits and the TCP no faster than either move
    /// (sampled every 2 ms of the blend; jerk and acceleration are exact at each sample).
    fn blend_ok(&self, prev_index: usize, seg: &Segment, overlap: f64) -> bool {
        let robot = self.robot;
        let m = &robot.motion;
        let prev = &self.segments[prev_index];
        let t0 = prev.profile.duration - overlap;
        let n = ((overlap / 0.002).ceil() as usize).max(8);
        let dt = overlap / n as f64;
        let c_end = prev.q_end.actuated();
        let v_tcp = match (prev.v_mm_s, seg.v_mm_s) {
            (Some(a), Some(b)) => Some(a.max(b)),
            _ => None,
        };
        let mut last_tcp: Option<Point> = None;
        for i in 0..=n {
            let tau = i as f64 * dt;
            let a = prev.actuated_at(robot, t0 + tau);
            let b = seg.actuated_at(robot, tau);
            let mut pos = Actuated::default();
            for k in 0..3 {
                pos[k] = a[0][k] - c_end[k] + b[0][k];
                let lims = [m.max_speed_deg_s[k], m.max_accel_deg_s2[k], m.max_jerk_deg_s3[k]];
                for o in 1..4 {
                    if (a[o][k] + b[o][k]).abs() > lims[o - 1] * (1.0 + 1e-9) {
                        return false;
                    }
                }
            }
            let q = pos.joints();
            if robot.check_limits(q).is_err() {
                return false;
            }
            let tcp = robot.fk(q);
            if let (Some(v), Some(last)) = (v_tcp, last_tcp) {
                if geometry::dist(tcp, last) / dt > v * 1.001 {
                    return false;
                }
            }
            last_tcp = Some(tcp);
        }
        true
    }
}

impl Plan {
    /// The index of the last segment that has started by time `t`.
    fn index_at(&self, t: f64) -> usize {
        self.segments.partition_point(|s| s.t_start <= t).saturating_sub(1)
    }

    /// The plan at time `t` (clamped to [0, duration]).
    pub fn sample(&self, t: f64) -> Sample {
        let t = t.clamp(0.0, self.duration);
        let home = self.robot.home.joints_deg;
        if self.segments.is_empty() {
            return Sample {
                t,
                joints: home,
                joint_speeds: Joints::default(),
                joint_accels: Joints::default(),
                tcp: self.robot.fk(home),
                magnet: false,
            };
        }
        let i = self.index_at(t);
        let seg = &self.segments[i];
        let mut c = seg.actuated_at(&self.robot, t - seg.t_start);
        // A blend: the previous move is still running; add what remains of its displacement.
        if let Some(prev) = self.segments[..i].iter().rev().find(|s| s.is_move()) {
            if prev.t_end > t + 1e-12 && seg.is_move() {
                let a = prev.actuated_at(&self.robot, t - prev.t_start);
                let end = prev.q_end.actuated();
                for k in 0..3 {
                    c[0][k] += a[0][k] - end[k];
                    c[1][k] += a[1][k];
                    c[2][k] += a[2][k];
                }
            }
        }
        let (joints, speeds, accels) = (c[0].joints(), c[1].joints(), c[2].joints());
        Sample { t, joints, joint_speeds: speeds, joint_accels: accels, tcp: self.robot.fk(joints), magnet: seg.magnet }
    }

    /// Samples every `dt` from 0, and one at exactly the end unless a grid time falls there —
    /// lazily, so a long plan is never held in memory as samples.
    pub fn samples(&self, dt: f64) -> impl Iterator<Item = Sample> + '_ {
        let n = (self.duration / dt).floor() as usize;
        let last_on_grid = (n as f64 * dt - self.duration).abs() < 1e-9;
        let extra = if last_on_grid { None } else { Some(self.duration) };
        (0..=n).map(move |k| k as f64 * dt).chain(extra).map(move |t| self.sample(t))
    }

    /// The PRINT texts in the order the robot reaches them.
    pub fn prints(&self) -> impl Iterator<Item = (f64, &str)> {
        self.segments.iter().filter_map(|s| s.print.as_deref().map(|p| (s.t_start, p)))
    }
}
