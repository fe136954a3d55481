//! What a run reports, whichever backend ran it: the twin or the robot over serial. Plain data:
//! the command line writes it as the summary JSON and the trace CSV.

use armc_robot::Joints;

/// Why a run stopped early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// The twin: a coordinate lagged its setpoint by more than the description's tolerance.
    FollowingError,
    /// The link went silent, could not be written, or the robot sends no telemetry.
    LinkLost,
    /// The robot refused the run or a command (another description, a Nak).
    Refused,
    /// The robot's firmware reports a latched fault.
    FirmwareFault,
    /// Ctrl-C: the robot was told to stop.
    StopRequested,
    /// The robot: measured joints outside the limits.
    OutsideLimits,
    /// The robot: no progress (an index standing still, no credit, no acknowledgement, a Hold,
    /// a resend storm) though the link answers.
    NoProgress,
    /// The twin: the arm, or the part it carries, hit something.
    Collision,
    /// The run could not start: the twin could not be built, the port could not be opened, the
    /// robot did not answer.
    NotStarted,
}

impl FaultKind {
    /// The `kind` of the summary JSON: `following_error`, `link_lost`, ….
    pub fn as_str(self) -> &'static str {
        match self {
            FaultKind::FollowingError => "following_error",
            FaultKind::LinkLost => "link_lost",
            FaultKind::Refused => "refused",
            FaultKind::FirmwareFault => "firmware_fault",
            FaultKind::StopRequested => "stop_requested",
            FaultKind::OutsideLimits => "outside_limits",
            FaultKind::NoProgress => "no_progress",
            FaultKind::Collision => "collision",
            FaultKind::NotStarted => "not_started",
        }
    }

    /// The kind in words: `following error`, `link lost`, ….
    pub fn describe(self) -> String {
        self.as_str().replace('_', " ")
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    pub kind: FaultKind,
    pub message: String,
    /// Time since the run started (s).
    pub at_s: f64,
}

/// One row of the trace: per controller period on the twin, per telemetry report on the robot.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TraceRow {
    pub t: f64,
    /// Commanded and measured j1, j2, j3 in degrees.
    pub cmd_deg: Joints,
    pub meas_deg: Joints,
    /// Voltage of motors 1–3 (the ones turning j1, j2 and φ).
    pub volts: [f64; 3],
    /// Their currents, where the backend measures them (the robot does not).
    pub amps: Option<[f64; 3]>,
    pub tcp_mm: [f64; 3],
    pub magnet: bool,
    /// An incident that happened since the row before (the twin in a cell; the latest if several).
    pub incident: Option<IncidentKind>,
}

/// Something that happened to the arm or a part that a real cell would not forgive: a collision
/// stops the run at once (it is also the run's fault); the others let the run finish, which then
/// ends with exit status 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IncidentKind {
    /// The arm, or the part it carries, touched something other than a pick or a place.
    Collision,
    /// The magnet was switched on and picked nothing within its reach time.
    NothingPicked,
    /// A part was released more than a few millimetres above its support.
    Dropped,
    /// A part fell away from the magnet while it moved, or left the cell.
    Lost,
    /// A part moved by another part.
    Pushed,
    /// A part that ended on a side other than the one it stood on.
    KnockedOver,
    /// A part slid on the magnet's face: the motion asked for more than the holding force.
    Slipped,
}

impl IncidentKind {
    /// The `kind` of the summary JSON: `collision`, `nothing_picked`, ….
    pub fn as_str(self) -> &'static str {
        match self {
            IncidentKind::Collision => "collision",
            IncidentKind::NothingPicked => "nothing_picked",
            IncidentKind::Dropped => "dropped",
            IncidentKind::Lost => "lost",
            IncidentKind::Pushed => "pushed",
            IncidentKind::KnockedOver => "knocked_over",
            IncidentKind::Slipped => "slipped",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Incident {
    pub kind: IncidentKind,
    /// Time since the run started (s).
    pub t_s: f64,
    /// The program line running then, where known.
    pub line: Option<usize>,
    pub message: String,
    /// For a consequence (a part pushed or knocked over by what went wrong just before), the
    /// index of its root incident in the report's list; None for a root.
    pub cause: Option<usize>,
}

impl IncidentKind {
    /// Whether an incident of this kind follows from another (pushed, knocked over) rather than
    /// being a mistake of its own.
    pub fn is_consequence(self) -> bool {
        match self {
            IncidentKind::Pushed | IncidentKind::KnockedOver => true,
            IncidentKind::Collision
            | IncidentKind::NothingPicked
            | IncidentKind::Dropped
            | IncidentKind::Lost
            | IncidentKind::Slipped => false,
        }
    }
}

/// How long after a root incident a consequence is still its (s).
pub const CAUSE_S: f64 = 3.0;

/// Links each consequence to its root: the latest root incident before it, within [`CAUSE_S`]
/// (the list is in time order).
pub fn link_causes(incidents: &mut [Incident]) {
    for i in 0..incidents.len() {
        if !incidents[i].kind.is_consequence() {
            continue;
        }
        let t = incidents[i].t_s;
        incidents[i].cause =
            (0..i).rev().find(|&j| !incidents[j].kind.is_consequence() && t - incidents[j].t_s <= CAUSE_S);
    }
}

/// How many of a scene's goals the run met.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Goals {
    pub met: usize,
    pub total: usize,
}

/// Where a part of the scene started and ended.
#[derive(Clone, Debug, PartialEq)]
pub struct PartReport {
    pub name: String,
    pub start_mm: [f64; 3],
    pub end_mm: [f64; 3],
    /// Still held by the magnet at the end.
    pub held: bool,
}

/// What only the twin reports.
#[derive(Clone, Debug, PartialEq)]
pub struct SimRun {
    pub physics_steps: u64,
}

/// What only the serial link reports.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SerialRun {
    /// Setpoints streamed, the move to HOME included.
    pub setpoints: usize,
    /// Ticks the robot reported having played (of `setpoints`), as it said last.
    pub played: usize,
    /// The robot stood elsewhere and was moved to HOME first.
    pub brought_home: bool,
    /// The magnet as the robot reported it before anything moved (protocol 5): on, a part the
    /// last run held may still hang on it.
    pub magnet_at_start: Option<bool>,
    /// Frames the host dropped as corrupted, and frames it sent again.
    pub dropped: u32,
    pub retransmitted: u32,
}

/// The backend that ran, with what only it reports.
#[derive(Clone, Debug, PartialEq)]
pub enum Backend {
    Sim(SimRun),
    Serial(SerialRun),
}

impl Backend {
    /// The `backend` of the summary JSON: `sim` or `serial`.
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Sim(_) => "sim",
            Backend::Serial(_) => "serial",
        }
    }
}

/// How far the twin beside the real arm (`run --port --mirror`) was from it: per joint j1, j2,
/// j3, the gap twin − measured at each telemetry report, its largest magnitude and its RMS.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MirrorGap {
    pub max_deg: [f64; 3],
    pub rms_deg: [f64; 3],
    /// Reports compared.
    pub samples: usize,
}

/// One run, on either backend.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    pub backend: Backend,
    /// How long it ran (s): simulated time on the twin, wall time on the robot.
    pub duration_s: f64,
    /// The program's motions: its plan's segments other than PRINTs.
    pub motions: usize,
    pub max_tracking_error_deg: [f64; 3],
    /// The twin's TCP against the plan's; the robot reports no TCP.
    pub max_tcp_error_mm: Option<f64>,
    pub final_joints_deg: Joints,
    pub fault: Option<Fault>,
    /// The scene's parts (the twin only).
    pub parts: Vec<PartReport>,
    /// The twin beside the real arm, when the run mirrored it.
    pub mirror: Option<MirrorGap>,
    /// What happened to the arm and the parts, in time order (the twin).
    pub incidents: Vec<Incident>,
    /// The scene's goals, if it states any (the twin).
    pub goals: Option<Goals>,
}

impl RunReport {
    /// The report of a run of `plan` on `backend` before anything has happened: the arm at
    /// HOME, nothing measured, no fault.
    /// A run that could not start, and why: its summary says so (`ok: false`).
    pub fn not_started(backend: Backend, plan: &armc_planner::plan::Plan, why: String) -> RunReport {
        let mut r = RunReport::start(backend, plan);
        r.fault = Some(Fault { kind: FaultKind::NotStarted, message: why, at_s: 0.0 });
        r
    }

    pub fn start(backend: Backend, plan: &armc_planner::plan::Plan) -> RunReport {
        RunReport {
            backend,
            duration_s: 0.0,
            motions: motion_count(plan),
            max_tracking_error_deg: [0.0; 3],
            max_tcp_error_mm: None,
            final_joints_deg: plan.robot.home.joints_deg,
            fault: None,
            parts: Vec::new(),
            mirror: None,
            incidents: Vec::new(),
            goals: None,
        }
    }

    /// No fault, no incident, every goal met: what `ok` (exit status 0) means.
    pub fn ok(&self) -> bool {
        self.fault.is_none() && self.incidents.is_empty() && self.goals.is_none_or(|g| g.met == g.total)
    }

    /// Parts that ended at least 5 mm from where they started.
    pub fn parts_moved(&self) -> usize {
        self.parts.iter().filter(|p| armc_robot::geometry::dist(p.start_mm, p.end_mm) > 5.0).count()
    }

    /// The twin's extras, if the twin ran.
    pub fn sim(&self) -> Option<&SimRun> {
        match &self.backend {
            Backend::Sim(s) => Some(s),
            Backend::Serial(_) => None,
        }
    }

    /// The serial link's extras, if the robot ran.
    pub fn serial(&self) -> Option<&SerialRun> {
        match &self.backend {
            Backend::Serial(s) => Some(s),
            Backend::Sim(_) => None,
        }
    }
}

/// The motions a plan runs: its segments other than PRINTs.
pub fn motion_count(plan: &armc_planner::plan::Plan) -> usize {
    plan.segments.iter().filter(|s| s.kind.is_shown()).count()
}
