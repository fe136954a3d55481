//! `armc plan`: the motion plan as CSV samples or JSON segments, and its plot (SVG or PNG).

use super::args::{PlanFormat, ProgramOpts};
use super::exit::ExitCode;
use super::program::{load_plan_in_cell, Guard};
use super::render::print_io;
use armc::output::{mcap, plan as out, plot};
use armc_planner::plan::Plan;
use std::io::Write;
use std::path::Path;

pub fn plan(
    path: &Path,
    format: PlanFormat,
    dt: f64,
    output: Option<&Path>,
    (plot_path, window): (Option<&Path>, plot::Window),
    program: &ProgramOpts,
) -> ExitCode {
    let outputs: Vec<_> =
        [("-o", output), ("--plot", plot_path)].into_iter().filter_map(|(f, p)| Some((f, p?))).collect();
    let guard = Guard { command: "plan", outputs, inputs: Vec::new(), port: None };
    if let Err(status) = guard.check_command_line(path, program) {
        return status;
    }
    // An MCAP file holds the samples: the JSON segments do not go into one.
    let to_mcap = output.filter(|p| mcap::is_mcap(p));
    if let (Some(p), PlanFormat::Json) = (to_mcap, format) {
        eprintln!("armc plan: -o {} writes the plan's samples as MCAP; --format json cannot go into it", p.display());
        return ExitCode::UsageOrIo;
    }
    // A plot's name and window are checked before anything is planned, so nothing is lost.
    if let Some(p) = plot_path {
        if let Err(e) = plot::format_of(p).and_then(|_| window.check()) {
            eprintln!("armc plan: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    let (plan, scene) = match load_plan_in_cell(path, program, false, &guard) {
        Ok(p) => p,
        Err(status) => return status,
    };
    // A window past the plan's end is refused before anything is written.
    if plot_path.is_some() {
        if let Err(e) = window.over(plan.duration) {
            eprintln!("armc plan: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    for (_, text) in plan.prints() {
        eprintln!("{}", armc::output::diag::escape_controls(text));
    }
    let written = match to_mcap {
        Some(p) => write_mcap(&plan, dt, p),
        None => write_text(&plan, format, dt, output),
    };
    if let Err(status) = written {
        return status;
    }
    if let Some(file) = plot_path {
        if let Err(e) = plot::write_plan(&plan, scene.as_ref(), window, file) {
            print_io(format!("cannot write {}: {e}", file.display()));
            return ExitCode::UsageOrIo;
        }
    }
    ExitCode::Success
}

/// The plan as CSV samples or JSON segments, to the file or stdout (a closed pipe is no error).
fn write_text(plan: &Plan, format: PlanFormat, dt: f64, output: Option<&Path>) -> Result<(), ExitCode> {
    // A file is written beside its place and put there whole.
    let mut file = match output.map(armc::files::Replacement::create).transpose() {
        Ok(f) => f,
        Err(e) => {
            print_io(format!("cannot write {}: {e}", output.map(|p| p.display().to_string()).unwrap_or_default()));
            return Err(ExitCode::UsageOrIo);
        }
    };
    let written = {
        let mut sink: Box<dyn Write> = match file.as_mut() {
            Some(f) => Box::new(std::io::BufWriter::new(f.file())),
            None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
        };
        match format {
            PlanFormat::Csv => out::write_csv(plan, dt, &mut sink),
            PlanFormat::Json => writeln!(sink, "{}", out::to_json(plan)),
        }
        .and_then(|_| sink.flush())
    }
    .and_then(|_| file.map_or(Ok(()), armc::files::Replacement::commit));
    if let Err(e) = written {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let target = output.map(|p| p.display().to_string()).unwrap_or_else(|| "stdout".into());
            print_io(format!("cannot write {target}: {e}"));
            return Err(ExitCode::UsageOrIo);
        }
    }
    Ok(())
}

/// The plan's samples every `dt` as MCAP (docs/traces.md).
fn write_mcap(plan: &Plan, dt: f64, path: &Path) -> Result<(), ExitCode> {
    let fail = |e: String| {
        print_io(format!("cannot write {}: {e}", path.display()));
        ExitCode::UsageOrIo
    };
    let mut whole = armc::files::Replacement::create(path).map_err(|e| fail(e.to_string()))?;
    let mut file =
        mcap::write_plan(plan, dt, std::io::BufWriter::new(whole.file())).map_err(|e| fail(mcap::error_text(&e)))?;
    file.flush().map_err(|e| fail(e.to_string()))?;
    drop(file);
    whole.commit().map_err(|e| fail(e.to_string()))
}
