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
            Some(f) => Box::new(std::io::BufWriter::new(Stoppable(f.file()))),
            None => Box::new(std::io::BufWriter::new(Stoppable(std::io::stdout().lock()))),
        };
        match format {
            PlanFormat::Csv => out::write_csv(plan, dt, &mut sink),
            PlanFormat::Json => writeln!(sink, "{}", out::to_json(plan)),
        }
        .and_then(|_| sink.flush())
    }
    .and_then(|_| file.map_or(Ok(()), armc::files::Replacement::commit));
    if let Err(e) = written {
        if super::stop::requested() {
            return Err(stopped(output));
        }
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
    let written = mcap::write_plan(plan, dt, std::io::BufWriter::new(Stoppable(Seekable(whole.file()))))
        .map_err(|e| mcap::error_text(&e))
        .and_then(|mut file| file.flush().map_err(|e| e.to_string()));
    match written {
        Ok(()) => whole.commit().map_err(|e| fail(e.to_string())),
        Err(_) if super::stop::requested() => Err(stopped(Some(path))),
        Err(e) => Err(fail(e)),
    }
}

/// A writer that fails once a stop is requested: a plan being written ends there.
struct Stoppable<W>(W);

impl<W: Write> Write for Stoppable<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if super::stop::requested() {
            // (Not `Interrupted`: `write_all` retries that.)
            return Err(std::io::Error::other("stopped"));
        }
        self.0.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl<W: std::io::Seek> std::io::Seek for Stoppable<W> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// A file borrowed as a writer that seeks (the MCAP writer's `W`).
struct Seekable<'a>(&'a mut std::fs::File);

impl Write for Seekable<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl std::io::Seek for Seekable<'_> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// A plan stopped while it was written: the file is not put in place (an earlier one stays).
fn stopped(output: Option<&Path>) -> ExitCode {
    match output {
        Some(p) => eprintln!("armc plan: stopped by {}: {} not written", super::stop::cause(), p.display()),
        None => eprintln!("armc plan: stopped by {}", super::stop::cause()),
    }
    ExitCode::ExecutionFault
}
