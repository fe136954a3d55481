//! `armc run`: what both backends share — the inputs and outputs of a run, the trace as it is
//! made, and the summary at the end.

use super::exit::ExitCode;
use super::program::Guard;
use super::render::print_io;
use armc::output::mcap::{self, McapTrace};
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

/// The trace file as rows arrive: CSV, or MCAP for a name ending `.mcap` (docs/traces.md). The
/// first write error is kept for the end.
pub struct Trace {
    path: PathBuf,
    sink: Sink,
    error: Option<String>,
    /// The twin in a cell: rows end with the incident that happened since the row before.
    incidents: bool,
}

enum Sink {
    Csv(Output),
    Mcap(Box<McapTrace<Output>>),
}

impl Trace {
    pub fn row(&mut self, r: &TraceRow) {
        match &mut self.sink {
            Sink::Csv(_) => {
                let mut line = trace_line(r);
                if self.incidents {
                    line.push(',');
                    line.push_str(r.incident.map_or("", |k| k.as_str()));
                }
                self.line(&line);
            }
            Sink::Mcap(m) => {
                let written = m.row(r, None);
                self.keep(written);
            }
        }
    }

    /// A row of a mirrored run: the twin's joints beside it (`None` while nothing is compared).
    pub fn row_mirrored(&mut self, r: &TraceRow, twin: Option<Joints>) {
        match &mut self.sink {
            Sink::Csv(_) => self.line(&trace_line_mirrored(r, twin)),
            Sink::Mcap(m) => {
                let written = m.row(r, Some(twin));
                self.keep(written);
            }
        }
    }

    fn line(&mut self, text: &str) {
        if let Sink::Csv(file) = &mut self.sink {
            if let Err(e) = writeln!(file, "{text}") {
                self.error.get_or_insert(e.to_string());
            }
        }
    }

    fn keep(&mut self, written: Result<(), mcap::McapError>) {
        if let Err(e) = written {
            self.error.get_or_insert(mcap::error_text(&e));
        }
    }

    /// Completes the trace — an MCAP file gets the run's incidents and fault (`report`, where
    /// the run got as far as one) and its summary section — or prints why it could not be written.
    pub fn finish(mut self, report: Option<&RunReport>) -> Result<(), ExitCode> {
        let flushed = match self.sink {
            Sink::Csv(mut file) => file.flush().map_err(|e| e.to_string()),
            Sink::Mcap(mut m) => {
                let reported = report.map_or(Ok(()), |r| m.report(r));
                reported
                    .and_then(|_| m.finish())
                    .map_err(|e| mcap::error_text(&e))
                    .and_then(|mut file| file.flush().map_err(|e| e.to_string()))
            }
        };
        if let Err(e) = flushed {
            self.error.get_or_insert(e);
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
    /// The guard of these outputs (see [`Guard`]): none may be an input, another output, a
    /// device or the robot's `port`.
    pub fn guard<'a>(&'a self, port: Option<&'a Path>) -> Guard<'a> {
        let outputs: Vec<_> = [("--trace", &self.trace), ("--summary", &self.summary), ("--plot", &self.plot)]
            .into_iter()
            .filter_map(|(f, p)| Some((f, p.as_deref()?)))
            .collect();
        Guard { command: "run", outputs, inputs: Vec::new(), port }
    }

    /// Opens the trace (its start written: see [`open_trace`]) and the summary before a run, so
    /// that a bad path fails now rather than after it.
    pub fn open(
        &self,
        mirror: bool,
        incidents: bool,
        robot: &str,
    ) -> Result<(Option<Trace>, Option<Summary>), ExitCode> {
        let trace = match &self.trace {
            Some(p) => Some(open_trace(p, mirror, incidents, robot)?),
            None => None,
        };
        let summary = match &self.summary {
            Some(p) => Some(Summary { path: p.clone(), file: create(p)? }),
            None => None,
        };
        Ok((trace, summary))
    }
}

/// The trace with its start written: the CSV header (the mirror's columns for a mirrored run,
/// the incident column for the twin in a cell), or the MCAP header, schemas and channels.
fn open_trace(path: &Path, mirror: bool, incidents: bool, robot: &str) -> Result<Trace, ExitCode> {
    let file = create(path)?;
    let sink = if mcap::is_mcap(path) {
        match McapTrace::new(file, mcap::Kind::Run { mirror }, robot) {
            Ok(m) => Sink::Mcap(Box::new(m)),
            Err(e) => {
                print_io(format!("cannot write {}: {}", path.display(), mcap::error_text(&e)));
                return Err(ExitCode::UsageOrIo);
            }
        }
    } else {
        Sink::Csv(file)
    };
    let mut trace = Trace { path: path.to_path_buf(), sink, error: None, incidents };
    trace.line(&(trace_header(mirror) + if incidents { ",incident" } else { "" }));
    Ok(trace)
}

fn create(path: &Path) -> Result<Output, ExitCode> {
    std::fs::File::create(path).map(std::io::BufWriter::new).map_err(|e| {
        print_io(format!("cannot write {}: {e}", path.display()));
        ExitCode::UsageOrIo
    })
}
