//! The plan: the program's statements as segments placed in time, each move a chain of pieces
//! (a curve, its limits, the speed profile it runs on), and its sampling — joints, speeds,
//! accelerations, TCP and magnet at any time, from the pieces themselves: a plan is never held
//! as samples. The builder (`build.rs`) makes one from a motion program.

use crate::curve::Curve;
use crate::jet::Jet;
use crate::profile::{Limits, Profile};
use armc_lang::diag::Diagnostic;
use armc_lang::span::Span;
use armc_robot::kinematics::Point;
use armc_robot::{Actuated, Joints, Robot};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    Movj,
    Movl,
    Movc,
    Wait,
    Magnet,
    Print,
}

/// What a kind of segment is, one row per kind in [`SegmentKind::class`]: a new kind is one row.
struct Class {
    name: &'static str,
    moves: bool,
    tcp: bool,
    shown: bool,
    rests: bool,
    dwell: bool,
    magnet: bool,
}

impl SegmentKind {
    const fn class(self) -> Class {
        /// Nothing: each row says what its kind is.
        const NO: Class =
            Class { name: "", moves: false, tcp: false, shown: false, rests: false, dwell: false, magnet: false };
        match self {
            SegmentKind::Movj => Class { name: "movj", moves: true, shown: true, ..NO },
            SegmentKind::Movl => Class { name: "movl", moves: true, tcp: true, shown: true, ..NO },
            SegmentKind::Movc => Class { name: "movc", moves: true, tcp: true, shown: true, ..NO },
            SegmentKind::Wait => Class { name: "wait", shown: true, rests: true, dwell: true, ..NO },
            SegmentKind::Magnet => Class { name: "magnet", shown: true, rests: true, magnet: true, ..NO },
            SegmentKind::Print => Class { name: "print", ..NO },
        }
    }

    pub fn name(self) -> &'static str {
        self.class().name
    }

    /// A MOVJ, MOVL or MOVC: the arm follows a path.
    pub fn is_move(self) -> bool {
        self.class().moves
    }

    /// A move of the TCP along a path with a V (MOVL, MOVC).
    pub fn is_tcp_move(self) -> bool {
        self.class().tcp
    }

    /// One of the program's motions as runs count them and the plan's outputs show them: every
    /// kind but a PRINT (a text said on the way, which moves nothing and takes no time). A WAIT
    /// and a MAGNET are shown: they execute for their time, and their line is the one running.
    pub fn is_shown(self) -> bool {
        self.class().shown
    }

    /// The arm comes to rest for it (a WAIT, a MAGNET), ending the chain of blended moves before it.
    pub fn rests(self) -> bool {
        self.class().rests
    }

    /// A MAGNET: the segment that switches the magnet (on or off, as its `magnet` says).
    pub fn switches_magnet(self) -> bool {
        self.class().magnet
    }

    /// A WAIT: the arm dwells at rest for the segment's time.
    pub fn is_dwell(self) -> bool {
        self.class().dwell
    }
}

/// One stretch of path with its speed profile, placed in time.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    pub curve: Curve,
    /// The length of the curve in its own parameter.
    pub len: f64,
    /// Speed, acceleration and jerk allowed along that parameter.
    pub lim: Limits,
    /// The speed profile the piece runs on: its own, or one shared by a run of similar pieces.
    pub profile: Profile,
    /// Where the piece begins along that profile, and when the profile begins (plan time, s).
    pub s0: f64,
    pub profile_t0: f64,
    /// When the piece begins and ends (plan time, s).
    pub t0: f64,
    pub t1: f64,
    /// Whether this piece is a corner path (the zone of the move before).
    pub corner: bool,
    /// Speed along the next piece per unit of speed along this one, where they join.
    pub rho: f64,
}

/// One motion, WAIT, MAGNET or PRINT of the program, placed in time. A move that follows a
/// fly-by point begins with the corner path of that point's zone.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    pub span: Span,
    /// The statement's source line.
    pub line: usize,
    pub t_start: f64,
    pub t_end: f64,
    /// The path, piece by piece (none at rest).
    pub pieces: Vec<Piece>,
    /// Where the move was programmed to start and end (a fly-by point is passed within its zone).
    pub q_start: Joints,
    pub q_end: Joints,
    /// The TCP speed in effect (after any slowing), for MOVL and MOVC.
    pub v_mm_s: Option<f64>,
    /// The zone in effect at this move's target (after any shrinking); `None` for FINE.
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
    pub fn is_move(&self) -> bool {
        self.kind.is_move()
    }
}

impl Piece {
    /// Actuated coordinates and their first three time derivatives at plan time `t`.
    pub fn actuated_at(&self, robot: &Robot, t: f64) -> [Actuated; 4] {
        let st = self.profile.at(t - self.profile_t0);
        let s = (st.s - self.s0).clamp(0.0, self.len);
        let jets = self.curve.actuated(robot, Jet([s, st.v, st.a, st.j]));
        let mut out = [Actuated::default(); 4];
        for k in 0..3 {
            for o in 0..4 {
                out[o][k] = jets[k].0[o];
            }
        }
        out
    }

    /// A piece not yet placed in time, on a profile of its own.
    pub fn new(curve: crate::curve::Curve, len: f64, lim: Limits, corner: bool, rho: f64) -> Piece {
        let profile = Profile::new(len, 0.0, 0.0, lim);
        Piece { curve, len, lim, profile, s0: 0.0, profile_t0: 0.0, t0: 0.0, t1: profile.duration, corner, rho }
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
        let Some(seg) = self.segments.get(self.index_at(t)) else {
            return Sample {
                t,
                joints: home,
                joint_speeds: Joints::default(),
                joint_accels: Joints::default(),
                tcp: self.robot.fk(home),
                magnet: false,
            };
        };
        let c = match seg.pieces.len() {
            0 => [seg.q_end.actuated(), Actuated::default(), Actuated::default(), Actuated::default()],
            n => {
                let i = seg.pieces.partition_point(|p| p.t0 <= t).saturating_sub(1).min(n - 1);
                seg.pieces[i].actuated_at(&self.robot, t)
            }
        };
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
