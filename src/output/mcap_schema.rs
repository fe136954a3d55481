//! The topics of an MCAP trace and the JSON schema of each (docs/traces.md): Foxglove's
//! well-known `foxglove.PoseInFrame` for the TCP, armc's own schemas for the rest.

use serde_json::{json, Value};

/// What the trace records: a run (with the twin beside it when mirrored) or a plan's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Run { mirror: bool },
    Plan,
}

/// A topic of the trace, in the order its channel is added.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Topic {
    JointStates,
    Tcp,
    Magnet,
    Motors,
    Incidents,
    Mirror,
}

impl Topic {
    pub fn name(self) -> &'static str {
        match self {
            Topic::JointStates => "/joint_states",
            Topic::Tcp => "/tcp",
            Topic::Magnet => "/magnet",
            Topic::Motors => "/motors",
            Topic::Incidents => "/incidents",
            Topic::Mirror => "/mirror",
        }
    }
}

/// The topics a trace of `kind` has: a plan has no motors, incidents or twin.
pub fn topics(kind: Kind) -> Vec<Topic> {
    match kind {
        Kind::Plan => vec![Topic::JointStates, Topic::Tcp, Topic::Magnet],
        Kind::Run { mirror } => {
            let mut t = vec![Topic::JointStates, Topic::Tcp, Topic::Magnet, Topic::Motors, Topic::Incidents];
            if mirror {
                t.push(Topic::Mirror);
            }
            t
        }
    }
}

fn time() -> Value {
    json!({
        "type": "object", "title": "time", "description": "The run's time since t = 0",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
    })
}

fn three(description: &str) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3, "description": description})
}

fn nullable_three(description: &str) -> Value {
    json!({
        "type": ["array", "null"], "items": {"type": "number"}, "minItems": 3, "maxItems": 3,
        "description": description,
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    json!({"title": title, "description": description, "type": "object", "properties": properties})
}

fn vector(title: &str, keys: &[&str]) -> Value {
    let properties: serde_json::Map<String, Value> =
        keys.iter().map(|k| (k.to_string(), json!({"type": "number"}))).collect();
    json!({"title": title, "type": "object", "properties": properties})
}

/// The schema's name and its JSON schema.
pub fn schema(topic: Topic) -> (&'static str, Value) {
    match topic {
        Topic::JointStates => (
            "armc.JointStates",
            object(
                "armc.JointStates",
                "The arm's joints j1, j2, j3 (the language's joint angles)",
                json!({
                    "timestamp": time(),
                    "name": {"type": "array", "items": {"type": "string"}, "description": "j1, j2, j3"},
                    "commanded_deg": three("The setpoint sent (a run; deg)"),
                    "position_deg": three("Measured (a run) or planned (a plan) joints (deg)"),
                    "velocity_deg_s": three("Planned joint speeds (a plan; deg/s)"),
                }),
            ),
        ),
        Topic::Tcp => (
            "foxglove.PoseInFrame",
            object(
                "foxglove.PoseInFrame",
                "A timestamped pose for an object or reference frame in 3D space",
                json!({
                    "timestamp": time(),
                    "frame_id": {"type": "string", "description": "Frame of reference for pose position and orientation"},
                    "pose": {
                        "title": "foxglove.Pose", "type": "object",
                        "description": "Pose in 3D space",
                        "properties": {
                            "position": vector("foxglove.Vector3", &["x", "y", "z"]),
                            "orientation": vector("foxglove.Quaternion", &["x", "y", "z", "w"]),
                        },
                    },
                }),
            ),
        ),
        Topic::Magnet => (
            "armc.Magnet",
            object("armc.Magnet", "The electromagnet's state", json!({"timestamp": time(), "on": {"type": "boolean"}})),
        ),
        Topic::Motors => (
            "armc.Motors",
            object(
                "armc.Motors",
                "Motors 1-3 (driving j1 through its 2:1 gear, j2 and phi)",
                json!({
                    "timestamp": time(),
                    "voltage_V": three("Voltage applied to each motor (V)"),
                    "current_A": nullable_three("Current of each motor (A); null where the backend measures none"),
                }),
            ),
        ),
        Topic::Incidents => (
            "armc.Incident",
            object(
                "armc.Incident",
                "An incident on the twin (collision, dropped part, ...) or the run's fault",
                json!({
                    "timestamp": time(),
                    "t_s": {"type": "number", "description": "When (s since the run started)"},
                    "kind": {"type": "string", "description": "The summary JSON's incident or fault kind"},
                    "fault": {"type": "boolean", "description": "true: the run's fault (it stopped the run)"},
                    "message": {"type": "string"},
                    "line": {"type": ["integer", "null"], "description": "The program line running then"},
                    "place_mm": nullable_three("The TCP when it happened (mm, the robot's base frame)"),
                }),
            ),
        ),
        Topic::Mirror => (
            "armc.Mirror",
            object(
                "armc.Mirror",
                "The twin run beside the real arm (run --port --mirror)",
                json!({
                    "timestamp": time(),
                    "twin_deg": nullable_three("The twin's j1, j2, j3 (deg); null while nothing is compared"),
                    "gap_deg": nullable_three("twin - measured, per joint (deg)"),
                }),
            ),
        ),
    }
}
