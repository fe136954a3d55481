//! Reading, compiling and planning a program, and loading a robot description: what check,
//! plan, run, emulate, fk and ik share.

use super::args::ProgramOpts;
use super::exit::ExitCode;
use super::render::{print_diagnostics, print_plain};
use armc::files::{self, FileError};
use armc_lang::{compile, eval, Diagnostic, RobotChoice, SourceFile};
use armc_planner::plan::Plan;
use std::path::Path;

/// A program's file, decoded (bytes that are not UTF-8 are kept as E100 for the front end).
pub fn read_program(path: &Path) -> Result<SourceFile, FileError> {
    let bytes = files::read_bytes(path, "", files::MAX_BYTES)?;
    Ok(SourceFile::from_bytes(path.display().to_string(), &bytes))
}

/// Everything `check` proves: the front end, evaluation and the planner's own checks.
/// Returns the diagnostics, whether a file could not be read, and the plan when there are no errors.
pub fn compile_and_plan(
    source: &SourceFile,
    path: &Path,
    program: &ProgramOpts,
) -> (Vec<Diagnostic>, bool, Option<Plan>) {
    let choice = RobotChoice {
        command_line: program.robot.clone(),
        program_dir: path.parent().map(|p| p.to_path_buf()),
        read: files::description_reader(),
    };
    let c = compile(source, &choice, &eval::Options { max_steps: program.max_steps });
    let mut diagnostics = c.diagnostics.clone();
    let plan = c.motion_program().map(armc_planner::plan::plan);
    if let Some(p) = &plan {
        diagnostics.extend(p.diagnostics.iter().cloned());
        armc_lang::diag::sort(&mut diagnostics);
    }
    let has_errors = diagnostics.iter().any(|d| d.is_error());
    (diagnostics, c.io_error, if has_errors { None } else { plan })
}

/// Reads and plans a program for `plan` and `run`, printing its diagnostics: the plan, or
/// the exit status.
pub fn load_plan(path: &Path, program: &ProgramOpts) -> Result<Plan, ExitCode> {
    let source = read_program(path).map_err(|e| {
        print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, e.to_string()));
        ExitCode::UsageOrIo
    })?;
    let (diagnostics, io_error, plan) = compile_and_plan(&source, path, program);
    print_diagnostics(&diagnostics, &source);
    plan.ok_or(if io_error { ExitCode::UsageOrIo } else { ExitCode::ProgramErrors })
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
            _ => ExitCode::ProgramErrors,
        };
        print_plain(&armc_lang::robot_diagnostic(&e, None));
        status
    })
}

/// Refuses outputs that would overwrite an input, printing why: `command` names the command.
pub fn check_outputs(command: &str, inputs: &[files::Named], outputs: &[files::Named]) -> Result<(), ExitCode> {
    files::check_outputs(inputs, outputs).map_err(|e| {
        eprintln!("armc {command}: {e}");
        ExitCode::UsageOrIo
    })
}
