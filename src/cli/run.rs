//! `armc run`: what both backends share — the inputs and outputs of a run, the trace as it is
//! made, and the summary at the end.

use super::args::ProgramOpts;
use super::exit::ExitCode;
use super::program::{check_outputs, robot_file};
use super::render::print_io;
use armc::output::run::{summary_json, trace_header, trace_line, trace_line_mirrored};
use armc_robot::Joints;
use armc_runtime::report::{RunReport, TraceRow};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The files a run writes.
pub struct RunOutputs {
    pub trace: Option<PathBuf>,
    pub summary: Option<PathBuf>,
    pub plot: Option<PathBuf>,
}

type Output = std::io::BufWriter<std::fs::File>;

/// The trace file as rows arrive: the first write error is kept for the end.
pub struct Trace {
    path: PathBuf,
    file: Output,
    error: Option<String>,
    /// The twin in a cell: rows end with the incident that happened since the row before.
    incidents: bool,
}

impl Trace {
    pub fn row(&mut self, r: &TraceRow) {
        let mut line = trace_line(r);
        if self.incidents {
            line.push(',');
            line.push_str(r.incident.map_or("", |k| k.as_str()));
        }
        self.line(&line);
    }

    /// A row of a mirrored run: the twin's joints beside it (`None` while nothing is compared).
    pub fn row_mirrored(&mut self, r: &TraceRow, twin: Option<Joints>) {
        self.line(&trace_line_mirrored(r, twin));
    }

    fn line(&mut self, text: &str) {
        if let Err(e) = writeln!(self.file, "{text}") {
            self.error.get_or_insert(e.to_string());
        }
    }

    /// Flushes the trace, or prints why it could not be written.
    pub fn finish(mut self) -> Result<(), ExitCode> {
        if let Err(e) = self.file.flush() {
            self.error.get_or_insert(e.to_string());
        }
        match self.error {
            None => Ok(()),
            Some(e) => {
                print_io(format!("cannot write {}: {e}", self.path.display()));
                Err(ExitCode::UsageOrIo)
            }
        }
    }
}

/// The summary file, opened before the run.
pub struct Summary {
    path: PathBuf,
    file: Output,
}

impl Summary {
    /// Writes the report as the summary JSON, or prints why not.
    pub fn write(mut self, report: &RunReport) -> Result<(), ExitCode> {
        writeln!(self.file, "{}", summary_json(report)).and_then(|_| self.file.flush()).map_err(|e| {
            print_io(format!("cannot write {}: {e}", self.path.display()));
            ExitCode::UsageOrIo
        })
    }
}

impl RunOutputs {
    /// Refuses outputs onto the program, the scene or the robot description.
    pub fn check(&self, program: &Path, scene: Option<&Path>, opts: &ProgramOpts) -> Result<(), ExitCode> {
        let mut inputs = vec![("the program", program)];
        inputs.extend(scene.map(|p| ("the scene", p)));
        inputs.extend(robot_file(opts.robot.as_deref()).map(|p| ("the robot description", p)));
        let outputs: Vec<_> = [("--trace", &self.trace), ("--summary", &self.summary), ("--plot", &self.plot)]
            .into_iter()
            .filter_map(|(f, p)| Some((f, p.as_deref()?)))
            .collect();
        check_outputs("run", &inputs, &outputs)
    }

    /// Opens the trace (with its header: the mirror's columns for a mirrored run, the incident
    /// column for the twin in a cell) and the summary before a run, so that a bad path fails now
    /// rather than after it.
    pub fn open(&self, mirror: bool, incidents: bool) -> Result<(Option<Trace>, Option<Summary>), ExitCode> {
        let mut trace = match &self.trace {
            Some(p) => Some(Trace { path: p.clone(), file: create(p)?, error: None, incidents }),
            None => None,
        };
        if let Some(t) = trace.as_mut() {
            let header = trace_header(mirror) + if incidents { ",incident" } else { "" };
            if let Err(e) = writeln!(t.file, "{header}") {
                t.error = Some(e.to_string());
            }
        }
        let summary = match &self.summary {
            Some(p) => Some(Summary { path: p.clone(), file: create(p)? }),
            None => None,
        };
        Ok((trace, summary))
    }
}

fn create(path: &Path) -> Result<Output, ExitCode> {
    std::fs::File::create(path).map(std::io::BufWriter::new).map_err(|e| {
        print_io(format!("cannot write {}: {e}", path.display()));
        ExitCode::UsageOrIo
    })
}
