//! The command line's arguments (cli.md), as clap parses them.

use armc_lang::eval;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "armc", version, about = "Check, plan and run .arm programs for the EEZYbotARM MK2")]
#[command(after_help = inputs_help())]
#[command(propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// What armc reads and refuses, for `armc --help`.
fn inputs_help() -> String {
    format!(
        "Inputs (programs, scenes, robot descriptions) must be regular files of at most {} MiB;\nno output may be written over one of them.",
        armc::files::MAX_BYTES >> 20
    )
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// For people: plain numbers, or diagnostics with source snippets.
    Human,
    /// One JSON object on stdout, for tools.
    Json,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum PlanFormat {
    Csv,
    Json,
}

/// A time with its unit, as the language writes it: `10ms`, `0.05s`.
fn parse_time(text: &str) -> Result<f64, String> {
    let lexed = armc_lang::lexer::lex(text.trim());
    match lexed.tokens.as_slice() {
        [(armc_lang::lexer::Tok::Number(v, u), _), (armc_lang::lexer::Tok::Newline, _)]
            if u.dim() == Some(armc_lang::units::Dim::TIME) && *v > 0.0 =>
        {
            Ok(*v)
        }
        _ => Err(format!("`{text}` is not a positive time with its unit, such as 10ms or 0.05s")),
    }
}

/// The least `plan --dt`: finer sampling only writes without end.
pub const MIN_DT_S: f64 = 1e-4;

/// `plan --dt`: a time with its unit, at least 0.1 ms.
fn parse_dt(text: &str) -> Result<f64, String> {
    let dt = parse_time(text)?;
    if dt.is_finite() && dt >= MIN_DT_S {
        Ok(dt)
    } else {
        Err(format!("`{text}` is too fine a sampling interval: --dt must be at least 0.1ms"))
    }
}

/// A finite number for `fk` / `ik`: plain, or with a unit of `dim` (`-90deg`, `200mm`, `0.2m`),
/// in the language's base unit (degrees, millimetres). NaN and infinities are refused.
fn parse_value(text: &str, dim: armc_lang::units::Dim, example: &str) -> Result<f64, String> {
    use armc_lang::lexer::Tok;
    let lexed = armc_lang::lexer::lex(text.trim());
    let (sign, rest) = match lexed.tokens.as_slice() {
        [(Tok::Minus, _), rest @ ..] => (-1.0, rest),
        [(Tok::Plus, _), rest @ ..] => (1.0, rest),
        rest => (1.0, rest),
    };
    match rest {
        [(Tok::Number(v, u), _), (Tok::Newline, _)]
            if lexed.diagnostics.is_empty()
                && v.is_finite()
                && matches!(u.dim(), Some(d) if d == dim || d == armc_lang::units::Dim::NUMBER) =>
        {
            Ok(sign * v)
        }
        _ => Err(format!("`{text}` is not a finite number, such as {example}")),
    }
}

fn parse_angle(text: &str) -> Result<f64, String> {
    parse_value(text, armc_lang::units::Dim::ANGLE, "-90 or -90deg")
}

fn parse_length(text: &str) -> Result<f64, String> {
    parse_value(text, armc_lang::units::Dim::LENGTH, "200 or 200mm")
}

/// A moment of a plan, a time of zero or more with its unit: `0s`, `12.5s`, `1500ms`.
fn parse_instant(text: &str) -> Result<f64, String> {
    let lexed = armc_lang::lexer::lex(text.trim());
    match lexed.tokens.as_slice() {
        [(armc_lang::lexer::Tok::Number(v, u), _), (armc_lang::lexer::Tok::Newline, _)]
            if u.dim() == Some(armc_lang::units::Dim::TIME) && v.is_finite() && *v >= 0.0 =>
        {
            Ok(*v)
        }
        _ => Err(format!("`{text}` is not a time of zero or more with its unit, such as 0s, 12.5s or 1500ms")),
    }
}

/// The plot's window: `--from` and `--to`, shared by plan and run.
#[derive(clap::Args, Clone, Copy)]
pub struct PlotWindow {
    /// Draw the plot from this time on (0s, 12.5s, 1500ms): the curves, the path views, the
    /// markers and zones. At or past the end of the plan is refused. With --plot.
    #[arg(long, value_name = "TIME", value_parser = parse_instant, requires = "plot")]
    pub from: Option<f64>,
    /// Draw the plot up to this time (after --from; past the end of the plan: up to the end).
    /// With --plot.
    #[arg(long, value_name = "TIME", value_parser = parse_time, requires = "plot")]
    pub to: Option<f64>,
}

impl PlotWindow {
    pub fn window(self) -> armc::output::plot::Window {
        armc::output::plot::Window { from: self.from, to: self.to }
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Check programs: syntax, names, types and units, then evaluate and plan them to prove every
    /// target reachable and every limit kept. Prints every problem found.
    #[command(after_help = "Exit status: 0 no errors (warnings allowed), 1 errors, 2 usage or I/O error.")]
    Check {
        /// The .arm files to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// How to print the diagnostics.
        #[arg(long, value_enum, default_value_t = Format::Human)]
        format: Format,
        #[command(flatten)]
        program: ProgramOpts,
    },
    /// Compile a program to its motion plan and write it: CSV samples, JSON segments, an SVG plot.
    #[command(
        after_help = "PRINT output goes to stderr as the program is evaluated; stdout carries only the plan.\nExit status: 0 planned, 1 the program has errors, 2 usage or I/O error."
    )]
    Plan {
        /// The .arm file to plan.
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// csv: samples every --dt; json: the segments.
        #[arg(long, value_enum, default_value_t = PlanFormat::Csv)]
        format: PlanFormat,
        /// Sampling interval of the CSV, a time with its unit (10ms, 0.05s).
        #[arg(long, default_value = "10ms", value_parser = parse_dt)]
        dt: f64,
        /// Write the plan to this file instead of stdout; a name ending .mcap writes the samples
        /// every --dt as MCAP (topics in docs/traces.md).
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
        /// Also draw the plan: the TCP path from above (x–y) and from the side (r–z) with the
        /// scene's cell, zones and magnet, then joint angles, joint speeds and TCP speed over
        /// time. FILE.svg writes SVG, FILE.png PNG; any other name is refused.
        #[arg(long, value_name = "FILE.svg|FILE.png")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        window: PlotWindow,
        #[command(flatten)]
        program: ProgramOpts,
    },
    /// Run a program: on the digital twin (--sim), or on the robot over serial (--port).
    #[command(
        after_help = "Exit status: 0 the run completed, 1 the program has errors, 2 usage or I/O error,\n3 execution fault: on the twin, a following error (the arm could not follow the plan), a\ncollision, an incident to a part (nothing picked, dropped, lost, slipped, pushed, knocked over)\nor a goal of the scene not met; on the robot, a refusal (another robot or protocol version, a\nlatched fault without --clear-fault, the magnet on before a program that starts with it off\nwithout --release-part or --keep-magnet), a firmware fault, the arm off the plan or outside its\nlimits, no progress for 500 ms, a lost link or Ctrl-C; the robot is told to stop first."
    )]
    Run {
        /// The .arm file to run.
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// Run on the digital twin: rapier3d physics, the identified motors, the firmware's controller.
        #[arg(long)]
        sim: bool,
        /// Run on the robot at this serial port (or on `armc emulate`'s pseudo-terminal).
        #[arg(long, value_name = "PATH", conflicts_with = "sim")]
        port: Option<String>,
        /// The serial port's speed (with --port): 300 to 4,000,000 baud.
        #[arg(long, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(300..=4_000_000))]
        baud: u32,
        /// Clear a fault the robot's firmware has latched (a limit, a following error, a refused
        /// stream), after saying what it was, and run (with --port). Without it such a robot is
        /// refused with exit status 3.
        #[arg(long, requires = "port", conflicts_with = "sim")]
        clear_fault: bool,
        /// If the robot's magnet is on before the run (a part held when the last run stopped):
        /// switch it off where the arm stands, after saying so — the part falls there — then move
        /// to HOME (with --port). Without this or --keep-magnet such a run is refused, exit 3,
        /// unless the program's first magnet statement is MAGNET ON before its first move.
        #[arg(long, requires = "port", conflicts_with_all = ["sim", "keep_magnet"])]
        release_part: bool,
        /// If the robot's magnet is on before the run: keep it on while moving to HOME and until
        /// the program's first magnet statement, which decides (with --port).
        #[arg(long, requires = "port", conflicts_with = "sim")]
        keep_magnet: bool,
        /// Run the digital twin in lockstep beside the robot, fed the same setpoints, and report
        /// the gap between them per joint (largest and RMS: on the progress line, in the summary,
        /// and as twin and gap columns in the trace) — how far to trust the twin (with --port).
        #[arg(long, requires = "port", conflicts_with = "sim")]
        mirror: bool,
        /// Write commanded and measured joints, motor voltages and currents, TCP and magnet: CSV,
        /// or MCAP (topics in docs/traces.md, for Foxglove or Lichtblick) for a name ending .mcap.
        #[arg(long, value_name = "FILE.csv|FILE.mcap")]
        trace: Option<PathBuf>,
        /// Write the run's summary as JSON.
        #[arg(long, value_name = "FILE.json")]
        summary: Option<PathBuf>,
        /// Draw the run (with --sim): the twin's TCP over the planned path from above and from the
        /// side, with the cell, then commanded against measured joint angles and the motor
        /// voltages, the program's lines marked. FILE.svg writes SVG, FILE.png PNG; any other
        /// name is refused.
        #[arg(long, value_name = "FILE.svg|FILE.png")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        window: PlotWindow,
        /// Pace the simulation to the wall clock (default: as fast as it computes; with --sim).
        #[arg(long)]
        realtime: bool,
        #[command(flatten)]
        program: ProgramOpts,
    },
    /// See a program move: check, plan and run it on the digital twin as `run --sim` does, then
    /// write one self-contained HTML page (no network needed to open it) that replays it in 3D —
    /// the arm from the twin's own shapes, the cell, the planned path with its zones, the path the
    /// twin followed, the parts, the incidents, the source with the running line; with --trace,
    /// the real arm of a recorded run beside them.
    #[command(
        after_help = "Without -o the page is written beside the program (pick.arm → pick.view.html) and its path printed.\n\
                      With --serve it is served on localhost (and written only with -o) until Ctrl-C.\n\
                      Exit status: 0 the run completed, 1 the program has errors (no page), 2 usage or I/O error\n\
                      (a trace that cannot be read included), 3 the run ended with a fault, an incident or a goal\n\
                      not met (as run --sim; the page is written and shows it)."
    )]
    View {
        /// The .arm file to view.
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// Write the page here instead of beside the program.
        #[arg(short = 'o', long = "output", value_name = "FILE.html")]
        output: Option<PathBuf>,
        /// A trace of the real arm (`armc run --port --trace`, with or without --mirror): shown as a
        /// second arm on the same timeline, aligned to the program's start, with the gap per joint.
        #[arg(long, value_name = "REAL.csv")]
        trace: Option<PathBuf>,
        /// Serve the page on localhost until Ctrl-C (written too only with -o): prints
        /// `serving http://ADDR/`; GET of / answers the page, anything else 404.
        #[arg(long)]
        serve: bool,
        /// Where --serve listens: 127.0.0.1:8765 by default (port 0: any free port).
        #[arg(long, value_name = "ADDR", requires = "serve")]
        addr: Option<String>,
        #[command(flatten)]
        program: ProgramOpts,
    },
    /// Run the firmware's own logic on this computer behind a pseudo-terminal, as a stand-in for
    /// the ESP32: prints `port: /dev/pts/N` first, then serves until killed.
    #[command(allow_negative_numbers = true)]
    Emulate {
        /// Robot description: a built-in name or a .toml file.
        #[arg(long, value_name = "NAME-OR-FILE", default_value = armc_robot::description::DEFAULT)]
        robot: String,
        /// Record every frame, both ways, to this file.
        #[arg(long, value_name = "FILE")]
        log: Option<PathBuf>,
        /// Start away from HOME, at these joint angles (degrees).
        #[arg(long, value_names = ["J1", "J2", "J3"], num_args = 3)]
        start_joints: Option<Vec<f64>>,
        /// Drive the digital twin instead of ideal servos: hardware-in-the-loop without hardware.
        #[arg(long)]
        twin: bool,
        /// Flip bytes on the link with this probability, to test recovery (0..1).
        #[arg(long, value_name = "P", default_value_t = 0.0)]
        flip_bytes: f64,
        /// Drop bytes on the link with this probability (0..1).
        #[arg(long, value_name = "P", default_value_t = 0.0)]
        drop_bytes: f64,
        /// The seed of the link's noise: the same seed, the same flips and drops.
        #[arg(long, value_name = "N", default_value_t = 0x5EED)]
        seed: u64,
    },
    /// The dissertation's motor experiments on one motor, on the twin (--sim) or the robot (--port):
    /// an open-loop voltage step, or a step of the velocity PI with feed-forward.
    #[command(subcommand)]
    Experiment(ExperimentCommand),
    /// Forward kinematics: the TCP position (mm) of joint angles (degrees).
    #[command(allow_negative_numbers = true)]
    #[command(after_help = "Angles outside the limits still get their position, with a warning on stderr.\n\
                            Exit status: 0 printed, 2 usage or I/O error.")]
    Fk {
        /// Base yaw j1, upper-arm elevation j2 and elbow angle j3: degrees, or with a unit (90deg, 1.5rad).
        #[arg(value_name = "J1", allow_hyphen_values = true, value_parser = parse_angle)]
        j1: f64,
        #[arg(value_name = "J2", allow_hyphen_values = true, value_parser = parse_angle)]
        j2: f64,
        #[arg(value_name = "J3", allow_hyphen_values = true, value_parser = parse_angle)]
        j3: f64,
        #[command(flatten)]
        opts: RobotArg,
    },
    /// Inverse kinematics: the joint angles (degrees) that put the TCP at a point (mm).
    #[command(allow_negative_numbers = true)]
    #[command(
        after_help = "Exit status: 0 reachable, 1 unreachable (E300) or outside a limit (E301), 2 usage or I/O error."
    )]
    Ik {
        /// The TCP position x, y, z: millimetres, or with a unit (200mm, 20cm).
        #[arg(value_name = "X", allow_hyphen_values = true, value_parser = parse_length)]
        x: f64,
        #[arg(value_name = "Y", allow_hyphen_values = true, value_parser = parse_length)]
        y: f64,
        #[arg(value_name = "Z", allow_hyphen_values = true, value_parser = parse_length)]
        z: f64,
        #[command(flatten)]
        opts: RobotArg,
    },
}

/// How a program is compiled: options that check, plan and run share.
#[derive(clap::Args, Clone)]
pub struct ProgramOpts {
    /// Robot description: a built-in name or a .toml file (overrides ROBOT in the program).
    #[arg(long, value_name = "NAME-OR-FILE")]
    pub robot: Option<String>,
    /// The cell: table, fixtures and parts (TOML; overrides SCENE in the program). With a scene,
    /// the planned motion is swept through it (E305), and run --sim runs in it.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Evaluation step budget: more steps than this is E401.
    #[arg(long, value_name = "N", default_value_t = eval::DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// Show every warning on the terminal: without it, the first three of each code are shown
    /// and the rest counted in one line (`… and 12 more W100`). JSON output has every one.
    #[arg(long)]
    pub all_warnings: bool,
}

#[derive(clap::Args)]
pub struct RobotArg {
    /// Robot description: a built-in name or a .toml file.
    #[arg(long, value_name = "NAME-OR-FILE", default_value = armc_robot::description::DEFAULT)]
    pub robot: String,
    /// Print plain numbers, or a JSON object.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
}

#[derive(Subcommand)]
pub enum ExperimentCommand {
    /// Open-loop voltage step on one motor: steady speed, time constant, gain, current where
    /// measured (the dissertation's Table 3.2 and Fig. 3.16).
    #[command(allow_negative_numbers = true)]
    #[command(
        after_help = "Speeds are at the motor's output shaft. On the robot the voltage is capped so that the joint stays\nunder its speed limit (the output says so).\nExit status: 0 measured, 2 usage or I/O error, 3 the run failed or the robot refused the experiment."
    )]
    Step {
        /// The motor: 1, 2 or 3 (the motors of j1, j2 and φ).
        #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
        joint: u8,
        /// The step's voltage (V).
        #[arg(long)]
        volts: f64,
        /// How long the step lasts at most (s; it ends early where the joint's travel runs out).
        #[arg(long, default_value_t = 1.5)]
        duration: f64,
        #[command(flatten)]
        opts: ExperimentOpts,
    },
    /// Step of the velocity PI with feed-forward on one motor: rise time, 2 % settling time,
    /// overshoot (the dissertation's Fig. 4.2).
    #[command(allow_negative_numbers = true)]
    #[command(
        after_help = "Speeds are at the motor's output shaft.\nExit status: 0 measured, 2 usage or I/O error, 3 the run failed or the robot refused the experiment."
    )]
    VelocityStep {
        /// The motor: 1, 2 or 3 (the motors of j1, j2 and φ).
        #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
        joint: u8,
        /// The reference speed (rad/s at the motor's shaft).
        #[arg(long)]
        speed: f64,
        /// How long the step lasts at most (s).
        #[arg(long, default_value_t = 1.5)]
        duration: f64,
        #[command(flatten)]
        opts: ExperimentOpts,
    },
}

/// Where an experiment runs and what it writes.
#[derive(clap::Args)]
pub struct ExperimentOpts {
    /// On the digital twin: rapier3d physics, the motor models, the firmware's controllers.
    #[arg(long)]
    pub sim: bool,
    /// On the robot at this serial port (or `armc emulate --twin`'s pseudo-terminal).
    #[arg(long, value_name = "PATH", conflicts_with = "sim")]
    pub port: Option<String>,
    /// The serial port's speed (with --port): 300 to 4,000,000 baud.
    #[arg(long, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(300..=4_000_000))]
    pub baud: u32,
    /// Robot description: a built-in name or a .toml file.
    #[arg(long, value_name = "NAME-OR-FILE", default_value = armc_robot::description::DEFAULT)]
    pub robot: String,
    /// Print the figures for people, or as one JSON object (with the curve at 100 Hz).
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// Draw the speed against the reference, and the voltage and current: FILE.svg writes SVG,
    /// FILE.png PNG; any other name is refused.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub plot: Option<PathBuf>,
}
