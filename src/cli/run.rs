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

/// Run time between the points where a trace on disk is complete up to its last record: a CSV
/// flushed in whole lines, an MCAP chunk ended (s). A process killed outright leaves every record
/// but the last second's.
const TRACE_FLUSH_S: f64 = 1.0;
/// CSV text kept before it is written (bytes): whole lines, in one write.
const CSV_BUFFER: usize = 64 << 10;

/// The trace file as rows arrive: CSV, or MCAP for a name ending `.mcap` (docs/traces.md). The
/// file is created with its first row (a run that ends before one leaves an earlier trace as it
/// was). The first write error is kept for the end.
pub struct Trace {
    path: PathBuf,
    /// Created at the first row.
    sink: Option<Sink>,
    start: TraceStart,
    error: Option<String>,
    /// The twin in a cell: rows end with the incident that happened since the row before.
    incidents: bool,
}

/// What a trace's start holds: the mirror's columns or channels, the incident column, the robot.
struct TraceStart {
    mirror: bool,
    robot: String,
}

enum Sink {
    /// Lines are written whole: kept in `pending` and written together, at most
    /// [`CSV_BUFFER`] bytes or [`TRACE_FLUSH_S`] of run time apart.
    Csv {
        file: std::fs::File,
        pending: String,
        since: f64,
    },
    Mcap {
        trace: Box<McapTrace<Output>>,
        since: f64,
    },
}

impl Trace {
    /// The sink, created (its start written) at the first call.
    fn sink(&mut self) -> Option<&mut Sink> {
        if self.sink.is_none() && self.error.is_none() {
            match create_sink(&self.path, &self.start, self.incidents) {
                Ok(s) => self.sink = Some(s),
                Err(e) => self.error = Some(e),
            }
        }
        self.sink.as_mut()
    }

    pub fn row(&mut self, r: &TraceRow) {
        let incidents = self.incidents;
        let written = match self.sink() {
            Some(Sink::Csv { pending, .. }) => {
                pending.push_str(&trace_line(r));
                if incidents {
                    pending.push(',');
                    pending.push_str(r.incident.map_or("", |k| k.as_str()));
                }
                pending.push('\n');
                Ok(())
            }
            Some(Sink::Mcap { trace, .. }) => trace.row(r, None).map_err(|e| mcap::error_text(&e)),
            None => Ok(()),
        };
        self.keep(written);
        self.flush_at(r.t);
    }

    /// A row of a mirrored run: the twin's joints beside it (`None` while nothing is compared).
    pub fn row_mirrored(&mut self, r: &TraceRow, twin: Option<Joints>) {
        let written = match self.sink() {
            Some(Sink::Csv { pending, .. }) => {
                pending.push_str(&trace_line_mirrored(r, twin));
                pending.push('\n');
                Ok(())
            }
            Some(Sink::Mcap { trace, .. }) => trace.row(r, Some(twin)).map_err(|e| mcap::error_text(&e)),
            None => Ok(()),
        };
        self.keep(written);
        self.flush_at(r.t);
    }

    /// Puts what was written on disk, complete, when a second of run time has passed (or the
    /// CSV's text has grown).
    fn flush_at(&mut self, t: f64) {
        let written = match self.sink.as_mut() {
            Some(Sink::Csv { file, pending, since }) if t - *since >= TRACE_FLUSH_S || pending.len() >= CSV_BUFFER => {
                *since = t;
                let r = file.write_all(pending.as_bytes()).map_err(|e| e.to_string());
                pending.clear();
                r
            }
            Some(Sink::Mcap { trace, since }) if t - *since >= TRACE_FLUSH_S => {
                *since = t;
                trace.flush().map_err(|e| mcap::error_text(&e))
            }
            _ => Ok(()),
        };
        self.keep(written);
    }

    fn keep(&mut self, written: Result<(), String>) {
        if let Err(e) = written {
            self.error.get_or_insert(e);
        }
    }

    /// Completes the trace — an MCAP file gets the run's incidents and fault (`report`, where
    /// the run got as far as one) and its summary section — or prints why it could not be
    /// written. A run that never started (no `report`, no row) leaves no trace.
    pub fn finish(mut self, report: Option<&RunReport>) -> Result<(), ExitCode> {
        if report.is_some() {
            self.sink();
        }
        let flushed = match self.sink.take() {
            Some(Sink::Csv { mut file, pending, .. }) => {
                file.write_all(pending.as_bytes()).and_then(|_| file.flush()).map_err(|e| e.to_string())
            }
            Some(Sink::Mcap { mut trace, .. }) => {
                let reported = report.map_or(Ok(()), |r| trace.report(r));
                reported
                    .and_then(|_| trace.finish())
                    .map_err(|e| mcap::error_text(&e))
                    .and_then(|mut file| file.flush().map_err(|e| e.to_string()))
            }
            None => Ok(()),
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

/// The summary file, made before the run beside its place (a folder that cannot be written
/// fails then) and put in place whole when the run has ended: an earlier summary stays as it was
/// until then.
pub struct Summary {
    path: PathBuf,
    file: armc::files::Replacement,
}

impl Summary {
    /// Writes the report as the summary JSON, or prints why not.
    pub fn write(mut self, report: &RunReport) -> Result<(), ExitCode> {
        let path = self.path.clone();
        writeln!(self.file.file(), "{}", summary_json(report)).and_then(|_| self.file.commit()).map_err(|e| {
            print_io(format!("cannot write {}: {e}", path.display()));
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
            Some(p) if !replaceable_summary(p) => {
                eprintln!(
                    "armc run: --summary {} holds something other than a run's summary: refusing to replace it",
                    p.display()
                );
                return Err(ExitCode::UsageOrIo);
            }
            Some(p) => match armc::files::Replacement::create(p) {
                Ok(file) => Some(Summary { path: p.clone(), file }),
                Err(e) => {
                    print_io(format!("cannot write {}: {e}", p.display()));
                    return Err(ExitCode::UsageOrIo);
                }
            },
            None => None,
        };
        Ok((trace, summary))
    }
}

/// Whether a summary may be written at `path`: nothing is there, it is empty, or it is an earlier
/// run's summary (a JSON object with `ok` and `backend`).
fn replaceable_summary(path: &Path) -> bool {
    match std::fs::metadata(path) {
        Err(_) => true,
        Ok(m) if !m.is_file() || m.len() == 0 => true,
        Ok(_) => armc::files::read_text(path, "summary", armc::files::MAX_BYTES)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|v| v.get("ok").is_some() && v.get("backend").is_some()),
    }
}

/// A trace to be written at `path` (see [`Trace`]): its folder is tried now, so that a path
/// that cannot be written fails before the run.
fn open_trace(path: &Path, mirror: bool, incidents: bool, robot: &str) -> Result<Trace, ExitCode> {
    if let Err(e) = armc::files::Replacement::create(path) {
        print_io(format!("cannot write {}: {e}", path.display()));
        return Err(ExitCode::UsageOrIo);
    }
    let start = TraceStart { mirror, robot: robot.to_string() };
    Ok(Trace { path: path.to_path_buf(), sink: None, start, error: None, incidents })
}

/// The trace's file with its start written: the CSV header (the mirror's columns for a mirrored
/// run, the incident column for the twin in a cell), or the MCAP header, schemas and channels.
fn create_sink(path: &Path, start: &TraceStart, incidents: bool) -> Result<Sink, String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    if mcap::is_mcap(path) {
        let m = McapTrace::new(std::io::BufWriter::new(file), mcap::Kind::Run { mirror: start.mirror }, &start.robot)
            .map_err(|e| mcap::error_text(&e))?;
        return Ok(Sink::Mcap { trace: Box::new(m), since: 0.0 });
    }
    let header = trace_header(start.mirror) + if incidents { ",incident" } else { "" } + "\n";
    Ok(Sink::Csv { file, pending: header, since: 0.0 })
}
