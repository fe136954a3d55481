//! The command line (see docs/cli.md): argument parsing and the output of each command.

use armc_lang::{compile, eval, Diagnostic, RobotChoice, SourceFile};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::{IsTerminal, Write};

#[derive(Parser)]
#[command(name = "armc", version, about = "Check, plan and run .arm programs for the EEZYbotARM MK2")]
#[command(propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Diagnostics with source snippets, for people.
    Human,
    /// One JSON object on stdout, for tools.
    Json,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
enum PlanFormat {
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

#[derive(Subcommand)]
enum Command {
    /// Check programs: syntax, names, types and units, then evaluate and plan them to prove every
    /// target reachable and every limit kept. Prints every problem found.
    #[command(after_help = "Exit status: 0 no errors (warnings allowed), 1 errors, 2 usage or I/O error.")]
    Check {
        /// The .arm files to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<std::path::PathBuf>,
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
        file: std::path::PathBuf,
        /// csv: samples every --dt; json: the segments.
        #[arg(long, value_enum, default_value_t = PlanFormat::Csv)]
        format: PlanFormat,
        /// Sampling interval of the CSV, a time with its unit (10ms, 0.05s).
        #[arg(long, default_value = "10ms", value_parser = parse_time)]
        dt: f64,
        /// Write the plan to this file instead of stdout.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<std::path::PathBuf>,
        /// Also draw joint angles, joint speeds and TCP speed over time into this SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<std::path::PathBuf>,
        #[command(flatten)]
        program: ProgramOpts,
    },
    /// Run a program: on the digital twin (--sim), or on the real arm over serial (--port, to come).
    #[command(
        after_help = "Exit status: 0 the run completed, 1 the program has errors, 2 usage or I/O error,\n3 execution fault (a following error: the arm could not follow the plan)."
    )]
    Run {
        /// The .arm file to run.
        #[arg(value_name = "FILE")]
        file: std::path::PathBuf,
        /// Run on the digital twin: rapier3d physics, the identified motors, the firmware's controller.
        #[arg(long)]
        sim: bool,
        /// Run on the robot at this serial port (or on `armc emulate`'s pseudo-terminal).
        #[arg(long, value_name = "PATH", conflicts_with = "sim")]
        port: Option<String>,
        /// The serial port's speed.
        #[arg(long, default_value_t = 115_200)]
        baud: u32,
        /// The twin's scene: fixtures and parts (TOML).
        #[arg(long, value_name = "FILE")]
        scene: Option<std::path::PathBuf>,
        /// Write commanded and measured joints, motor voltages and currents, TCP and magnet (CSV).
        #[arg(long, value_name = "FILE.csv")]
        trace: Option<std::path::PathBuf>,
        /// Write the run's summary as JSON.
        #[arg(long, value_name = "FILE.json")]
        summary: Option<std::path::PathBuf>,
        /// Draw commanded against measured joint angles and the motor voltages (SVG).
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<std::path::PathBuf>,
        /// Pace the simulation to the wall clock (default: as fast as it computes).
        #[arg(long)]
        realtime: bool,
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
        log: Option<std::path::PathBuf>,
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
    },
    /// Forward kinematics: the TCP position (mm) of joint angles (degrees).
    #[command(allow_negative_numbers = true)]
    Fk {
        /// Base yaw j1, upper-arm elevation j2 and elbow angle j3, in degrees.
        #[arg(value_name = "J", num_args = 3, required = true)]
        joints: Vec<f64>,
        #[command(flatten)]
        opts: RobotArg,
    },
    /// Inverse kinematics: the joint angles (degrees) that put the TCP at a point (mm).
    #[command(allow_negative_numbers = true)]
    #[command(
        after_help = "Exit status: 0 reachable, 1 unreachable (E300) or outside a limit (E301), 2 usage or I/O error."
    )]
    Ik {
        /// The TCP position x, y, z in millimetres.
        #[arg(value_name = "COORD", num_args = 3, required = true)]
        point: Vec<f64>,
        #[command(flatten)]
        opts: RobotArg,
    },
}

/// How a program is compiled: options that check, plan and run share.
#[derive(clap::Args, Clone)]
struct ProgramOpts {
    /// Robot description: a built-in name or a .toml file (overrides ROBOT in the program).
    #[arg(long, value_name = "NAME-OR-FILE")]
    robot: Option<String>,
    /// Evaluation step budget: more steps than this is E401.
    #[arg(long, value_name = "N", default_value_t = eval::DEFAULT_MAX_STEPS)]
    max_steps: u64,
}

#[derive(clap::Args)]
struct RobotArg {
    /// Robot description: a built-in name or a .toml file.
    #[arg(long, value_name = "NAME-OR-FILE", default_value = armc_robot::description::DEFAULT)]
    robot: String,
    /// Print plain numbers, or a JSON object.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    match cli.command {
        Command::Check { files, format, program } => check(files, format, &program),
        Command::Plan { file, format, dt, output, plot, program } => {
            plan_command(&file, format, dt, output.as_deref(), plot.as_deref(), &program)
        }
        Command::Run { file, sim, port, baud, scene, trace, summary, plot, realtime, program } => {
            let outputs = RunOutputs { trace, summary, plot };
            match (sim, port) {
                (true, _) => run_sim(&file, scene.as_deref(), &outputs, realtime, &program),
                (false, Some(port)) => run_port(&file, &port, baud, &outputs, &program),
                (false, None) => {
                    eprintln!(
                        "armc run: choose where to run: --sim for the digital twin, or --port PATH for the robot"
                    );
                    2
                }
            }
        }
        Command::Emulate { robot, log, start_joints, twin, flip_bytes, drop_bytes } => {
            emulate(&robot, log, start_joints, twin, flip_bytes, drop_bytes)
        }
        Command::Fk { joints, opts } => fk(&joints, &opts),
        Command::Ik { point, opts } => ik(&point, &opts),
    }
}

/// Loads the robot of `--robot`, or prints why not: the exit status on failure.
fn robot_or_exit(spec: &str) -> Result<armc_robot::Robot, i32> {
    armc_robot::Robot::load(spec, None, &crate::files::read_text()).map_err(|e| {
        let (code, status) = match e {
            armc_robot::LoadError::Io { .. } => (armc_lang::Code::E001, 2),
            _ => (armc_lang::Code::E500, 1),
        };
        print_plain(&Diagnostic::whole_file(code, e.to_string()));
        status
    })
}

/// Prints a diagnostic that belongs to no source text.
fn print_plain(d: &Diagnostic) {
    eprint!("{}", d.render(&SourceFile::new("", ""), use_color()));
}

fn fk(j: &[f64], opts: &RobotArg) -> i32 {
    let robot = match robot_or_exit(&opts.robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    let q = [j[0], j[1], j[2]];
    if let Err(b) = robot.check_limits(q) {
        print_plain(&Diagnostic::whole_file(
            armc_lang::Code::W301,
            format!("the angles are outside the limits: {}", b.describe()),
        ));
    }
    let p = robot.fk(q);
    match opts.format {
        Format::Human => println!("{:.3} {:.3} {:.3}", p[0], p[1], p[2]),
        Format::Json => println!("{}", serde_json::json!({"x": p[0], "y": p[1], "z": p[2]})),
    }
    0
}

fn ik(p: &[f64], opts: &RobotArg) -> i32 {
    let robot = match robot_or_exit(&opts.robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    match robot.ik([p[0], p[1], p[2]]) {
        Ok(q) => {
            match opts.format {
                Format::Human => println!("{:.3} {:.3} {:.3}", q[0], q[1], q[2]),
                Format::Json => println!("{}", serde_json::json!({"j1": q[0], "j2": q[1], "j3": q[2]})),
            }
            0
        }
        Err(e) => {
            let code = if e.is_limit() { armc_lang::Code::E301 } else { armc_lang::Code::E300 };
            let at = format!("({}, {}, {}) mm", eval::fmt_number(p[0]), eval::fmt_number(p[1]), eval::fmt_number(p[2]));
            let d = Diagnostic::whole_file(
                code,
                if e.is_limit() {
                    format!("{at} breaks a limit: {}", e.describe())
                } else {
                    format!("{at} cannot be reached: {}", e.describe())
                },
            );
            match opts.format {
                Format::Human => print_plain(&d),
                Format::Json => eprintln!("{}", d.to_json(&SourceFile::new("", ""))),
            }
            1
        }
    }
}

fn use_color() -> bool {
    std::env::var_os("NO_COLOR").is_none() && std::io::stderr().is_terminal()
}

/// The result of checking one file.
struct FileResult {
    source: SourceFile,
    diagnostics: Vec<Diagnostic>,
    io_error: bool,
}

fn check_one(path: &std::path::Path, program: &ProgramOpts) -> FileResult {
    let name = path.display().to_string();
    match std::fs::read(path) {
        Err(e) => FileResult {
            source: SourceFile::new(name.clone(), ""),
            diagnostics: vec![Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot read {name}: {e}"))],
            io_error: true,
        },
        Ok(bytes) => {
            let (source, bad) = SourceFile::from_bytes(name, &bytes);
            let (diagnostics, io_error, _) = compile_and_plan(&source, bad, path, program);
            FileResult { diagnostics, io_error, source }
        }
    }
}

/// Everything `check` proves: the front end, evaluation and the planner's own checks.
/// Returns the diagnostics, whether a file could not be read, and the plan when there are no errors.
fn compile_and_plan(
    source: &SourceFile,
    bad_utf8: Option<usize>,
    path: &std::path::Path,
    program: &ProgramOpts,
) -> (Vec<Diagnostic>, bool, Option<armc_planner::plan::Plan>) {
    let choice = RobotChoice {
        command_line: program.robot.clone(),
        program_dir: path.parent().map(|p| p.to_path_buf()),
        read: crate::files::read_text(),
    };
    let c = compile(&source.text, bad_utf8, source, &choice, &eval::Options { max_steps: program.max_steps });
    let mut diagnostics = c.diagnostics.clone();
    let plan = c.motion_program().map(|mp| armc_planner::plan::plan(mp, source));
    if let Some(p) = &plan {
        diagnostics.extend(p.diagnostics.iter().cloned());
        armc_lang::diag::sort(&mut diagnostics);
    }
    let has_errors = diagnostics.iter().any(|d| d.is_error());
    (diagnostics, c.io_error, if has_errors { None } else { plan })
}

fn plan_command(
    path: &std::path::Path,
    format: PlanFormat,
    dt: f64,
    output: Option<&std::path::Path>,
    plot: Option<&std::path::Path>,
    program: &ProgramOpts,
) -> i32 {
    let (_, plan) = match load_plan(path, program) {
        Ok(p) => p,
        Err(status) => return status,
    };
    for (_, text) in plan.prints() {
        eprintln!("{text}");
    }
    let mut sink: Box<dyn Write> = match output {
        Some(p) => match std::fs::File::create(p) {
            Ok(f) => Box::new(std::io::BufWriter::new(f)),
            Err(e) => {
                print_plain(&Diagnostic::whole_file(
                    armc_lang::Code::E001,
                    format!("cannot write {}: {e}", p.display()),
                ));
                return 2;
            }
        },
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let written = match format {
        PlanFormat::Csv => armc_planner::output::write_csv(&plan, dt, &mut sink),
        PlanFormat::Json => writeln!(sink, "{}", armc_planner::output::to_json(&plan)),
    }
    .and_then(|_| sink.flush());
    if let Err(e) = written {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let target = output.map(|p| p.display().to_string()).unwrap_or_else(|| "stdout".into());
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {target}: {e}")));
            return 2;
        }
    }
    if let Some(svg) = plot {
        if let Err(e) = armc_planner::output::write_svg(&plan, svg) {
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {}: {e}", svg.display())));
            return 2;
        }
    }
    0
}

/// Reads and plans a program for `plan` and `run`, printing its diagnostics: the plan, or
/// the exit status.
fn load_plan(path: &std::path::Path, program: &ProgramOpts) -> Result<(SourceFile, armc_planner::plan::Plan), i32> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot read {name}: {e}")));
        2
    })?;
    let (source, bad) = SourceFile::from_bytes(name, &bytes);
    let (diagnostics, io_error, plan) = compile_and_plan(&source, bad, path, program);
    let color = use_color();
    for d in &diagnostics {
        eprint!("{}", d.render(&source, color));
    }
    match plan {
        Some(p) => Ok((source, p)),
        None => Err(if io_error { 2 } else { 1 }),
    }
}

struct RunOutputs {
    trace: Option<std::path::PathBuf>,
    summary: Option<std::path::PathBuf>,
    plot: Option<std::path::PathBuf>,
}

type Output = std::io::BufWriter<std::fs::File>;

impl RunOutputs {
    /// Opens the trace (with its header) and the summary before a run, so that a bad path
    /// fails now rather than after it.
    fn open(&self) -> Result<(Option<Output>, Option<Output>), i32> {
        let mut trace = self.trace.as_deref().map(create).transpose()?;
        if let Some(t) = trace.as_mut() {
            let _ = writeln!(t, "{}", armc_runtime::twin::plot::TRACE_HEADER);
        }
        let summary = self.summary.as_deref().map(create).transpose()?;
        Ok((trace, summary))
    }
}

/// A progress bar on a terminal, nothing elsewhere.
fn progress_bar(what: &str, len: u64) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(len);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!("{{spinner}} {what} {{bar:40}} {{msg}}"))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    })
}

fn create(path: &std::path::Path) -> Result<std::io::BufWriter<std::fs::File>, i32> {
    std::fs::File::create(path).map(std::io::BufWriter::new).map_err(|e| {
        print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {}: {e}", path.display())));
        2
    })
}

fn run_sim(
    path: &std::path::Path,
    scene_path: Option<&std::path::Path>,
    outputs: &RunOutputs,
    realtime: bool,
    program: &ProgramOpts,
) -> i32 {
    use armc_runtime::twin::{plot, scene::Scene, sim};
    let (_, plan) = match load_plan(path, program) {
        Ok(p) => p,
        Err(status) => return status,
    };
    let scene = match scene_path {
        Some(p) => match Scene::load(p) {
            Ok(s) => s,
            Err(e) => {
                let io = e.starts_with("cannot read");
                print_plain(&Diagnostic::whole_file(if io { armc_lang::Code::E001 } else { armc_lang::Code::E500 }, e));
                return 2;
            }
        },
        None => Scene::default(),
    };
    let (mut trace, mut summary_file) = match outputs.open() {
        Ok(o) => o,
        Err(status) => return status,
    };
    let bar = progress_bar("twin", 1000);
    let prints: Vec<(f64, String)> = plan.prints().map(|(t, p)| (t, p.to_string())).collect();
    let mut next_print = 0;
    let mut rows = Vec::new();
    let keep_rows = outputs.plot.is_some();
    let mut write_error: Option<String> = None;
    let started = std::time::Instant::now();
    let result = sim::run(
        &plan,
        &scene,
        sim::Options { realtime },
        &mut |row| {
            while next_print < prints.len() && prints[next_print].0 <= row.t {
                match &bar {
                    Some(b) => b.println(&prints[next_print].1),
                    None => eprintln!("{}", prints[next_print].1),
                }
                next_print += 1;
            }
            if let Some(t) = trace.as_mut() {
                if let Err(e) = writeln!(t, "{}", plot::trace_line(row, true)) {
                    write_error.get_or_insert(e.to_string());
                }
            }
            if keep_rows {
                rows.push(*row);
            }
        },
        &mut |t, end| {
            if let Some(b) = &bar {
                b.set_position((t / end * 1000.0) as u64);
                b.set_message(format!("{t:.1} / {end:.1} s"));
            }
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E500, format!("cannot build the twin: {e}")));
            return 2;
        }
    };
    let wall = started.elapsed().as_secs_f64();
    if let Some(t) = trace.as_mut() {
        if let Err(e) = t.flush() {
            write_error.get_or_insert(e.to_string());
        }
    }
    if let Some(e) = write_error {
        let p = outputs.trace.as_deref().map(|p| p.display().to_string()).unwrap_or_default();
        print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {p}: {e}")));
        return 2;
    }
    if let Some(f) = summary_file.as_mut() {
        if writeln!(f, "{}", report.to_json()).and_then(|_| f.flush()).is_err() {
            let p = outputs.summary.as_deref().map(|p| p.display().to_string()).unwrap_or_default();
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {p}")));
            return 2;
        }
    }
    if let Some(p) = &outputs.plot {
        if let Err(e) = plot::write_svg(&rows, p) {
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {}: {e}", p.display())));
            return 2;
        }
    }
    print_summary(path, &report, wall, plan.robot.motion.following_error_deg);
    match &report.fault {
        None => 0,
        Some(f) => {
            eprintln!("armc run: fault at t = {:.2} s: {}", f.at_s, f.message);
            3
        }
    }
}

fn emulate(
    robot: &str,
    log: Option<std::path::PathBuf>,
    start: Option<Vec<f64>>,
    twin: bool,
    flip: f64,
    drop: f64,
) -> i32 {
    if !(0.0..=1.0).contains(&flip) || !(0.0..=1.0).contains(&drop) {
        eprintln!("armc emulate: --flip-bytes and --drop-bytes are probabilities, from 0 to 1");
        return 2;
    }
    let robot = match robot_or_exit(robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    let start_deg = start.map(|v| [v[0], v[1], v[2]]);
    if let Some(q) = start_deg {
        if let Err(b) = robot.check_limits(q) {
            eprintln!("armc emulate: --start-joints are outside the limits: {}", b.describe());
            return 2;
        }
    }
    let options = armc_runtime::serial::emulator::Options { start_deg, log, flip, drop, seed: 0x5EED, twin };
    let result = armc_runtime::serial::emulator::serve(&robot, &options, &mut |port| {
        println!("port: {port}");
        let _ = std::io::stdout().flush();
    });
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("armc emulate: {e}");
            2
        }
    }
}

fn run_port(path: &std::path::Path, port: &str, baud: u32, outputs: &RunOutputs, program: &ProgramOpts) -> i32 {
    use armc_runtime::serial::host::{self, Event};
    if outputs.plot.is_some() {
        eprintln!("armc run: --plot belongs to --sim for now; --trace and --summary work with --port");
        return 2;
    }
    let (_, plan) = match load_plan(path, program) {
        Ok(p) => p,
        Err(status) => return status,
    };
    let (mut trace, mut summary_file) = match outputs.open() {
        Ok(o) => o,
        Err(status) => return status,
    };
    let robot = plan.robot.clone();
    static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let _ = ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::SeqCst));
    let bar = progress_bar("robot", 1);
    let say = |bar: &Option<indicatif::ProgressBar>, text: &str| match bar {
        Some(b) => b.println(text),
        None => eprintln!("{text}"),
    };
    let result = host::run(port, baud, &plan, &STOP, &mut |e| match e {
        Event::Note(t) => say(&bar, &format!("armc run: {t}")),
        Event::Print(t) => say(&bar, t),
        Event::Progress { done, total, tracking_deg } => {
            if let Some(b) = &bar {
                b.set_length(total as u64);
                b.set_position(done as u64);
                b.set_message(format!("{done}/{total} setpoints, tracking error {tracking_deg:.2}°"));
            }
        }
        Event::Telemetry { t, commanded_deg, measured_deg, millivolts, magnet } => {
            if let Some(f) = trace.as_mut() {
                let row = armc_runtime::twin::sim::TraceRow {
                    t,
                    cmd_deg: commanded_deg,
                    meas_deg: measured_deg,
                    volts: millivolts.map(|v| v as f64 / 1000.0),
                    amps: [0.0; 3],
                    tcp_mm: robot.fk(measured_deg),
                    magnet,
                };
                // The robot reports no currents: those columns stay empty.
                let _ = writeln!(f, "{}", armc_runtime::twin::plot::trace_line(&row, false));
            }
        }
    });
    if let Some(t) = trace.as_mut() {
        if t.flush().is_err() {
            eprintln!("armc run: cannot write the trace");
            return 2;
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armc run: {e}");
            return if matches!(e, host::StartError::Open(_)) { 2 } else { 3 };
        }
    };
    if let Some(f) = summary_file.as_mut() {
        let json = serde_json::json!({
            "ok": report.ok(),
            "backend": "serial",
            "duration_s": report.duration_s,
            "motions": plan.segments.iter().filter(|s| s.kind != armc_planner::plan::SegmentKind::Print).count(),
            "max_tracking_error_deg": report.max_tracking_error_deg,
            "max_tcp_error_mm": serde_json::Value::Null,
            "final_joints_deg": report.final_joints_deg,
            "fault": report.fault.as_ref().map(|f| serde_json::json!({"kind": f.kind, "message": f.message, "at_s": f.at_s})),
            "parts": [],
            "brought_home": report.brought_home,
        });
        if writeln!(f, "{json}").and_then(|_| f.flush()).is_err() {
            eprintln!("armc run: cannot write the summary");
            return 2;
        }
    }
    let j = report.final_joints_deg;
    let e = report.max_tracking_error_deg;
    println!("{} on the robot at {port}: {:.2} s, {} setpoints", path.display(), report.duration_s, report.setpoints);
    println!("  max tracking error j1 {:.2}°, j2 {:.2}°, j3 {:.2}°", e[0], e[1], e[2]);
    println!("  final joints       {:.2}°, {:.2}°, {:.2}°", j[0], j[1], j[2]);
    if report.retransmitted > 0 || report.dropped > 0 {
        println!("  link               {} corrupted frames dropped, {} resends", report.dropped, report.retransmitted);
    }
    match &report.fault {
        None => {
            println!("  ok");
            0
        }
        Some(f) => {
            println!("  FAULT");
            eprintln!("armc run: {} at t = {:.2} s: {}", f.kind.replace('_', " "), f.at_s, f.message);
            3
        }
    }
}

fn print_summary(path: &std::path::Path, r: &armc_runtime::twin::sim::Report, wall: f64, tolerance: f64) {
    let e = r.max_tracking_error_deg;
    let j = r.final_joints_deg;
    println!(
        "{} on the twin: {:.2} s simulated in {:.2} s ({:.0}x real time)",
        path.display(),
        r.duration_s,
        wall,
        r.duration_s / wall.max(1e-9)
    );
    println!("  motions            {}", r.motions);
    println!("  max tracking error j1 {:.2}°, j2 {:.2}°, j3 {:.2}° (fault beyond {tolerance}°)", e[0], e[1], e[2]);
    println!("  max TCP error      {:.1} mm", r.max_tcp_error_mm);
    println!("  final joints       {:.2}°, {:.2}°, {:.2}°", j[0], j[1], j[2]);
    if !r.parts.is_empty() {
        println!("  parts moved        {} of {}", r.parts_moved(), r.parts.len());
        for p in &r.parts {
            let f = |v: [f64; 3]| format!("({:.0}, {:.0}, {:.0})", v[0], v[1], v[2]);
            println!(
                "    {:<12} {} → {} mm{}",
                p.name,
                f(p.start_mm),
                f(p.end_mm),
                if p.held { " (still held)" } else { "" }
            );
        }
    }
    println!("  {}", if r.ok() { "ok" } else { "FAULT" });
}

fn check(files: Vec<std::path::PathBuf>, format: Format, program: &ProgramOpts) -> i32 {
    let results: Vec<FileResult> = files.iter().map(|p| check_one(p, program)).collect();
    let color = use_color();
    let mut status = 0;
    let (mut ok, mut bad) = (0, 0);
    for r in &results {
        let has_errors = r.diagnostics.iter().any(|d| d.is_error());
        if has_errors {
            bad += 1;
        } else {
            ok += 1;
        }
        status = status.max(if r.io_error {
            2
        } else if has_errors {
            1
        } else {
            0
        });
    }
    match format {
        Format::Human => {
            let mut err = std::io::stderr().lock();
            for r in &results {
                for d in &r.diagnostics {
                    let _ = write!(err, "{}", d.render(&r.source, color));
                }
            }
            let _ = writeln!(err, "{}", summary_line(results.len(), ok, bad));
        }
        Format::Json => {
            let files: Vec<serde_json::Value> = results
                .iter()
                .map(|r| {
                    serde_json::json!({
                        "file": r.source.name,
                        "ok": !r.diagnostics.iter().any(|d| d.is_error()),
                        "diagnostics": r.diagnostics.iter().map(|d| d.to_json(&r.source)).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let out = serde_json::json!({ "files": files });
            println!("{out}");
            eprintln!("{}", summary_line(results.len(), ok, bad));
        }
    }
    status
}

fn summary_line(total: usize, ok: usize, bad: usize) -> String {
    format!("{total} file{}: {ok} ok, {bad} with errors", if total == 1 { "" } else { "s" })
}
