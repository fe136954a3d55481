//! Traces as MCAP (`--trace FILE.mcap`, `plan -o FILE.mcap`): JSON messages on the topics of
//! `docs/traces.md`, each channel with its JSON schema, log time = the run's own time (ns from
//! t = 0). Written as the run goes; [`McapTrace::finish`] writes the summary section.

use super::mcap_schema::{self as schema, Topic};
use armc_planner::plan::{Plan, Sample};
use armc_robot::Joints;
use armc_runtime::report::{IncidentKind, RunReport, TraceRow};
use mcap::records::MessageHeader;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

pub use super::mcap_schema::Kind;
pub use mcap::McapError;

/// Whether a path names an MCAP file: its extension is `mcap` (any case).
pub fn is_mcap(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

/// An MCAP error in words, with the I/O error under it (the crate's own text does not say it).
// The mcap crate's error has 35 variants and gains more with the crate; only its I/O error needs
// words of ours, every other one has the crate's own.
#[allow(clippy::wildcard_enum_match_arm)]
pub fn error_text(e: &McapError) -> String {
    match e {
        McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}

/// An MCAP trace being written.
pub struct McapTrace<W: Write + Seek> {
    writer: mcap::Writer<W>,
    /// The channel of each topic written, by [`Topic`].
    channels: BTreeMap<Topic, (u16, u32)>,
    /// Rows that flagged an incident (time, kind, TCP), and the last row: where incidents happened.
    flagged: Vec<(f64, IncidentKind, [f64; 3])>,
    last: Option<(f64, [f64; 3])>,
}

/// The run's time in ns (negative times, which no backend makes, count as 0) and as the
/// `{sec, nsec}` of Foxglove's schemas.
fn stamp(t: f64) -> (u64, Value) {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    (ns, json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000}))
}

const NAMES: [&str; 3] = ["j1", "j2", "j3"];

impl<W: Write + Seek> McapTrace<W> {
    /// Starts the file: header, the metadata (`armc`: what wrote it, the robot), a schema and
    /// a channel per topic of `kind`.
    pub fn new(out: W, kind: Kind, robot: &str) -> Result<Self, McapError> {
        let options = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("armc ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(out)?;
        let mut channels = BTreeMap::new();
        for topic in schema::topics(kind) {
            let (name, body) = schema::schema(topic);
            let schema_id = writer.add_schema(name, "jsonschema", body.to_string().as_bytes())?;
            let id = writer.add_channel(schema_id, topic.name(), "json", &BTreeMap::new())?;
            channels.insert(topic, (id, 0));
        }
        let what = match kind {
            Kind::Run { mirror: false } => "run",
            Kind::Run { mirror: true } => "mirrored run",
            Kind::Plan => "plan",
        };
        let metadata = [("trace", what), ("robot", robot), ("units", "deg, s; /tcp in m")];
        writer.write_metadata(&mcap::records::Metadata {
            name: "armc".into(),
            metadata: metadata.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        })?;
        Ok(McapTrace { writer, channels, flagged: Vec::new(), last: None })
    }

    fn put(&mut self, topic: Topic, ns: u64, message: &Value) -> Result<(), McapError> {
        let Some((channel_id, sequence)) = self.channels.get_mut(&topic) else {
            return Ok(());
        };
        *sequence += 1;
        let header = MessageHeader { channel_id: *channel_id, sequence: *sequence, log_time: ns, publish_time: ns };
        let data = serde_json::to_vec(message).map_err(|e| McapError::Io(e.into()))?;
        self.writer.write_to_known_channel(&header, &data)
    }

    fn tcp(&mut self, ns: u64, timestamp: &Value, mm: [f64; 3]) -> Result<(), McapError> {
        let pose = json!({
            "timestamp": timestamp,
            "frame_id": "base",
            "pose": {
                "position": {"x": mm[0] / 1000.0, "y": mm[1] / 1000.0, "z": mm[2] / 1000.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            },
        });
        self.put(Topic::Tcp, ns, &pose)
    }

    /// One row of a run: joints, TCP, magnet and motors; with `twin` (a mirrored run) also the
    /// twin's joints and the gap, null while nothing is compared.
    pub fn row(&mut self, r: &TraceRow, twin: Option<Option<Joints>>) -> Result<(), McapError> {
        let (ns, timestamp) = stamp(r.t);
        let joints = json!({
            "timestamp": timestamp,
            "name": NAMES,
            "commanded_deg": r.cmd_deg,
            "position_deg": r.meas_deg,
        });
        self.put(Topic::JointStates, ns, &joints)?;
        self.tcp(ns, &timestamp, r.tcp_mm)?;
        self.put(Topic::Magnet, ns, &json!({"timestamp": timestamp, "on": r.magnet}))?;
        let motors = json!({"timestamp": timestamp, "voltage_V": r.volts, "current_A": r.amps});
        self.put(Topic::Motors, ns, &motors)?;
        if let Some(twin) = twin {
            let gap = twin.map(|q| [q[0] - r.meas_deg[0], q[1] - r.meas_deg[1], q[2] - r.meas_deg[2]]);
            self.put(Topic::Mirror, ns, &json!({"timestamp": timestamp, "twin_deg": twin, "gap_deg": gap}))?;
        }
        if let Some(kind) = r.incident {
            self.flagged.push((r.t, kind, r.tcp_mm));
        }
        self.last = Some((r.t, r.tcp_mm));
        Ok(())
    }

    /// One sample of a plan: the planned joints with their speeds, the TCP and the magnet.
    pub fn sample(&mut self, s: &Sample) -> Result<(), McapError> {
        let (ns, timestamp) = stamp(s.t);
        let joints = json!({
            "timestamp": timestamp,
            "name": NAMES,
            "position_deg": s.joints,
            "velocity_deg_s": s.joint_speeds,
        });
        self.put(Topic::JointStates, ns, &joints)?;
        self.tcp(ns, &timestamp, s.tcp)?;
        self.put(Topic::Magnet, ns, &json!({"timestamp": timestamp, "on": s.magnet}))
    }

    /// The run's incidents and its fault on `/incidents`, at the times they happened, with the
    /// TCP where they happened (the row that flagged the incident; for a fault, the last row
    /// if the fault came after it).
    pub fn report(&mut self, report: &RunReport) -> Result<(), McapError> {
        let mut messages = Vec::new();
        for i in &report.incidents {
            let place = self
                .flagged
                .iter()
                .filter(|f| f.1 == i.kind)
                .min_by(|a, b| (a.0 - i.t_s).abs().total_cmp(&(b.0 - i.t_s).abs()))
                .map(|f| f.2);
            messages.push((i.t_s, i.kind.as_str(), false, &i.message, i.line, place));
        }
        if let Some(f) = &report.fault {
            let place = self.last.filter(|l| l.0 <= f.at_s + 1e-9).map(|l| l.1);
            messages.push((f.at_s, f.kind.as_str(), true, &f.message, None, place));
        }
        messages.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (t, kind, fault, message, line, place) in messages {
            let (ns, timestamp) = stamp(t);
            let m = json!({
                "timestamp": timestamp, "t_s": t, "kind": kind, "fault": fault, "message": message,
                "line": line, "place_mm": place,
            });
            self.put(Topic::Incidents, ns, &m)?;
        }
        Ok(())
    }

    /// Ends the chunk being written and flushes it: a reader (with the end-magic check off)
    /// reads every message up to here even if the file is never finished.
    pub fn flush(&mut self) -> Result<(), McapError> {
        self.writer.flush()
    }

    /// Writes the summary section and the footer: the file is complete.
    pub fn finish(mut self) -> Result<W, McapError> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}

/// The plan sampled every `dt` as MCAP (the samples of the plan CSV, one message per topic each).
pub fn write_plan<W: Write + Seek>(plan: &Plan, dt: f64, out: W) -> Result<W, McapError> {
    let mut trace = McapTrace::new(out, Kind::Plan, &plan.robot.name)?;
    for s in plan.samples(dt) {
        trace.sample(&s)?;
    }
    trace.finish()
}
