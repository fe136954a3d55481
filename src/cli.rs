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
        /// Robot description: a built-in name or a .toml file (overrides ROBOT in the program).
        #[arg(long, value_name = "NAME-OR-FILE")]
        robot: Option<String>,
        /// Evaluation step budget: more steps than this is E401.
        #[arg(long, value_name = "N", default_value_t = eval::DEFAULT_MAX_STEPS)]
        max_steps: u64,
    },
    /// Compile a program to its motion plan and write it: CSV samples, JSON segments, an SVG plot.
    #[command(after_help = "PRINT output goes to stderr as the program is evaluated; stdout carries only the plan.\nExit status: 0 planned, 1 the program has errors, 2 usage or I/O error.")]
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
        /// Robot description: a built-in name or a .toml file (overrides ROBOT in the program).
        #[arg(long, value_name = "NAME-OR-FILE")]
        robot: Option<String>,
        /// Evaluation step budget: more steps than this is E401.
        #[arg(long, value_name = "N", default_value_t = eval::DEFAULT_MAX_STEPS)]
        max_steps: u64,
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
    #[command(after_help = "Exit status: 0 reachable, 1 unreachable (E300) or outside a limit (E301), 2 usage or I/O error.")]
    Ik {
        /// The TCP position x, y, z in millimetres.
        #[arg(value_name = "COORD", num_args = 3, required = true)]
        point: Vec<f64>,
        #[command(flatten)]
        opts: RobotArg,
    },
}

#[derive(clap::Args)]
struct RobotArg {
    /// Robot description: a built-in name or a .toml file.
    #[arg(long, value_name = "NAME-OR-FILE", default_value = armc_lang::robot::DEFAULT)]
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
        Command::Check { files, format, robot, max_steps } => check(files, format, robot, max_steps),
        Command::Plan { file, format, dt, output, plot, robot, max_steps } => {
            plan_command(&file, format, dt, output.as_deref(), plot.as_deref(), robot, max_steps)
        }
        Command::Fk { joints, opts } => fk(&joints, &opts),
        Command::Ik { point, opts } => ik(&point, &opts),
    }
}

/// Loads the robot of `--robot`, or prints why not: the exit status on failure.
fn robot_or_exit(spec: &str) -> Result<armc_lang::robot::Robot, i32> {
    armc_lang::robot::Robot::load(spec, None).map_err(|e| {
        let (code, status) = match e {
            armc_lang::robot::LoadError::Io { .. } => (armc_lang::Code::E001, 2),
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
        print_plain(&Diagnostic::whole_file(armc_lang::Code::W301, format!("the angles are outside the limits: {}", b.describe())));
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

fn check_one(path: &std::path::Path, robot: &Option<String>, max_steps: u64) -> FileResult {
    let name = path.display().to_string();
    match std::fs::read(path) {
        Err(e) => FileResult {
            source: SourceFile::new(name.clone(), ""),
            diagnostics: vec![Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot read {name}: {e}"))],
            io_error: true,
        },
        Ok(bytes) => {
            let (source, bad) = SourceFile::from_bytes(name, &bytes);
            let choice = RobotChoice {
                command_line: robot.clone(),
                program_dir: path.parent().map(|p| p.to_path_buf()),
            };
            let (diagnostics, io_error, _) = compile_and_plan(&source, bad, &choice, max_steps);
            FileResult { diagnostics, io_error, source }
        }
    }
}

/// Everything `check` proves: the front end, evaluation and the planner's own checks.
/// Returns the diagnostics, whether a file could not be read, and the plan when there are no errors.
fn compile_and_plan(
    source: &SourceFile,
    bad_utf8: Option<usize>,
    choice: &RobotChoice,
    max_steps: u64,
) -> (Vec<Diagnostic>, bool, Option<armc_planner::plan::Plan>) {
    let c = compile(&source.text, bad_utf8, source, choice, &eval::Options { max_steps });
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
    robot: Option<String>,
    max_steps: u64,
) -> i32 {
    let name = path.display().to_string();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot read {name}: {e}")));
            return 2;
        }
    };
    let (source, bad) = SourceFile::from_bytes(name, &bytes);
    let choice = RobotChoice { command_line: robot, program_dir: path.parent().map(|p| p.to_path_buf()) };
    let (diagnostics, io_error, plan) = compile_and_plan(&source, bad, &choice, max_steps);
    let color = use_color();
    for d in &diagnostics {
        eprint!("{}", d.render(&source, color));
    }
    let Some(plan) = plan else {
        return if io_error { 2 } else { 1 };
    };
    for (_, text) in plan.prints() {
        eprintln!("{text}");
    }
    let mut sink: Box<dyn Write> = match output {
        Some(p) => match std::fs::File::create(p) {
            Ok(f) => Box::new(std::io::BufWriter::new(f)),
            Err(e) => {
                print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot write {}: {e}", p.display())));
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

fn check(files: Vec<std::path::PathBuf>, format: Format, robot: Option<String>, max_steps: u64) -> i32 {
    let results: Vec<FileResult> = files.iter().map(|p| check_one(p, &robot, max_steps)).collect();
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
        status = status.max(if r.io_error { 2 } else if has_errors { 1 } else { 0 });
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
