//! Reading, compiling and planning a program, and loading a robot description: what check,
//! plan, run, emulate, fk and ik share.

use super::args::ProgramOpts;
use super::collide;
use super::exit::ExitCode;
use super::render::{print_diagnostics, print_plain};
use armc::files::{self, FileError};
use armc_cell::scene::Scene;
use armc_lang::{compile, eval, Diagnostic, RobotChoice, SourceFile};
use armc_planner::plan::Plan;
use std::path::{Path, PathBuf};

/// A program's file, decoded (bytes that are not UTF-8 are kept as E100 for the front end).
pub fn read_program(path: &Path) -> Result<SourceFile, FileError> {
    let bytes = files::read_bytes(path, "", files::MAX_BYTES)?;
    Ok(SourceFile::from_bytes(path.display().to_string(), &bytes))
}

/// What `check` proves about a program.
pub struct Outcome {
    /// Every diagnostic, in source order.
    pub diagnostics: Vec<Diagnostic>,
    /// A file could not be read (E001): exit status 2.
    pub io_error: bool,
    /// The plan, when the program has no errors or only collisions with its scene (E305).
    pub plan: Option<Plan>,
    /// The scene it runs in (`SCENE` or `--scene`), if any.
    pub scene: Option<Scene>,
    /// Every file the program reads, with what it is: the program, its robot description (the
    /// command line's or its `ROBOT`'s), that description's twin model, its scene — known from
    /// the program's header even when the rest has errors.
    pub inputs: Vec<(&'static str, PathBuf)>,
}

impl Outcome {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }

    /// Has errors, and all of them are collisions (E305).
    pub fn only_collisions(&self) -> bool {
        let mut errors = self.diagnostics.iter().filter(|d| d.is_error()).peekable();
        errors.peek().is_some() && errors.all(|d| d.code == armc_lang::Code::E305)
    }
}

/// Everything `check` proves: the front end, evaluation, the planner's own checks, and with a
/// scene the sweep of the plan through the cell (E305).
pub fn compile_and_plan(source: &SourceFile, path: &Path, program: &ProgramOpts) -> Outcome {
    let choice = RobotChoice {
        command_line: program.robot.clone(),
        program_dir: path.parent().map(|p| p.to_path_buf()),
        read: files::description_reader(),
    };
    let c = compile(source, &choice, &eval::Options { max_steps: program.max_steps });
    let mut diagnostics = c.diagnostics.clone();
    let plan = c.motion_program().map(armc_planner::build::plan);
    if let Some(p) = &plan {
        diagnostics.extend(p.diagnostics.iter().cloned());
        armc_lang::diag::sort(&mut diagnostics);
    }
    let mut io_error = c.io_error;
    let has_errors = diagnostics.iter().any(|d| d.is_error());
    let mut inputs = vec![("the program", path.to_path_buf())];
    let spec = program.robot.as_deref().or(c.front.program.robot.as_ref().map(|(s, _)| s.as_str()));
    let base = program.robot.is_none().then(|| path.parent()).flatten();
    if let Some(Ok(armc_robot::description::Source::File(f))) = spec.map(|s| armc_robot::description::resolve(s, base))
    {
        inputs.push(("the robot description", f));
    }
    if let Some(model) = c.robot.as_ref().and_then(|r| r.file_path(&r.twin.model)) {
        inputs.push(("the robot's twin model", model));
    }
    let mut scene = None;
    if let Some((scene_file, span)) = collide::scene_path(&c.front.program, path, program) {
        inputs.push(("the scene", scene_file.clone()));
        match collide::load(&scene_file, span) {
            Ok(s) => scene = Some(s),
            Err(e) => {
                let (d, io) = *e;
                io_error |= io;
                diagnostics.push(d);
            }
        }
    }
    let plan = if has_errors { None } else { plan };
    if let (Some(p), Some(s), Some(m)) = (&plan, &scene, c.motion_program()) {
        diagnostics.extend(collide::collisions(p, m, s));
    }
    armc_lang::diag::sort(&mut diagnostics);
    let mut outcome = Outcome { diagnostics, io_error, plan, scene, inputs };
    if outcome.has_errors() && !outcome.only_collisions() {
        outcome.plan = None;
    }
    outcome
}

/// What a command will write, checked against what it reads before anything is written
/// ([`files::check_outputs`]): its outputs, the inputs it has besides the program's own (a
/// trace to show), and the serial port it drives.
pub struct Guard<'a> {
    /// The command, for the message: "run", "plan".
    pub command: &'a str,
    pub outputs: Vec<files::Named<'a>>,
    pub inputs: Vec<files::Named<'a>>,
    pub port: Option<&'a Path>,
}

impl Guard<'_> {
    /// Refuses outputs onto `inputs` (besides the guard's own), each other, devices or the port.
    pub fn check(&self, inputs: &[(&str, PathBuf)]) -> Result<(), ExitCode> {
        let mut all: Vec<files::Named> = inputs.iter().map(|(n, p)| (*n, p.as_path())).collect();
        all.extend(self.inputs.iter().copied());
        files::check_outputs(&all, &self.outputs, self.port).map_err(|e| {
            eprintln!("armc {}: {e}", self.command);
            ExitCode::UsageOrIo
        })
    }
}

impl Guard<'_> {
    /// [`Guard::check`] against the files the command line names: the program, `--scene`,
    /// `--robot` (what the program names is known once it is read).
    pub fn check_command_line(&self, path: &Path, program: &ProgramOpts) -> Result<(), ExitCode> {
        let mut named = vec![("the program", path.to_path_buf())];
        named.extend(program.scene.clone().map(|p| ("the scene", p)));
        named.extend(robot_file(program.robot.as_deref()).map(|p| ("the robot description", p.to_path_buf())));
        self.check(&named)
    }
}

/// Reads and plans a program for `plan` and `run`, printing its diagnostics: the plan, or
/// the exit status. Outputs that would destroy what it reads are refused (`guard`).
pub fn load_plan(path: &Path, program: &ProgramOpts, guard: &Guard) -> Result<Plan, ExitCode> {
    load_plan_in_cell(path, program, false, guard).map(|(plan, _)| plan)
}

/// As [`load_plan`], with the program's scene; `run_collisions`: a program whose only errors are
/// collisions with its scene (E305) is planned all the same (`run --sim` shows the crash).
pub fn load_plan_in_cell(
    path: &Path,
    program: &ProgramOpts,
    run_collisions: bool,
    guard: &Guard,
) -> Result<(Plan, Option<Scene>), ExitCode> {
    let source = read_program(path).map_err(|e| {
        print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, e.to_string()));
        ExitCode::UsageOrIo
    })?;
    let outcome = compile_and_plan(&source, path, program);
    print_diagnostics(&outcome.diagnostics, &source, program.all_warnings);
    // Every file the program reads, once it is known (the command line's were checked by the
    // caller before anything else: `Guard::check_command_line`; these include them).
    guard.check(&outcome.inputs)?;
    let status = if outcome.io_error { ExitCode::UsageOrIo } else { ExitCode::ProgramErrors };
    if outcome.has_errors() && !(run_collisions && outcome.only_collisions()) {
        if outcome.only_collisions() {
            eprintln!(
                "armc: the program collides with its scene (E305); `armc run --sim` runs it to show the collision"
            );
        }
        return Err(status);
    }
    match outcome.plan {
        Some(plan) => Ok((plan, outcome.scene)),
        None => Err(status),
    }
}

/// The robot description given on the command line as a file, if it is one: an input.
pub fn robot_file(spec: Option<&str>) -> Option<&Path> {
    spec.filter(|s| s.ends_with(".toml")).map(Path::new)
}

/// Loads the robot of `--robot`, or prints why not: the exit status on failure.
pub fn robot_or_exit(spec: &str) -> Result<armc_robot::Robot, ExitCode> {
    armc_robot::Robot::load(spec, None, &files::description_reader()).map_err(|e| {
        let status = match e {
            armc_robot::LoadError::Io { .. } => ExitCode::UsageOrIo,
            armc_robot::LoadError::Invalid { .. } | armc_robot::LoadError::Unknown { .. } => ExitCode::ProgramErrors,
        };
        print_plain(&armc_lang::robot_diagnostic(&e, None));
        status
    })
}

/// Refuses outputs that would overwrite an input, printing why: `command` names the command
/// (for commands that read no program).
pub fn check_outputs(command: &str, inputs: &[files::Named], outputs: &[files::Named]) -> Result<(), ExitCode> {
    Guard { command, outputs: outputs.to_vec(), inputs: inputs.to_vec(), port: None }.check(&[])
}
