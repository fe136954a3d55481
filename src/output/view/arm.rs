//! The arm as the page draws it: the twin's own collision pieces (boxes), each in its link's
//! frame with the rule it moves by, in millimetres — the page poses them from joint angles as
//! `ArmShapes::link_poses` and `pose_of` do.

use super::{round, rounded};
use armc_cell::arm::{ArmShapes, Motion};
use armc_robot::Robot;
use serde_json::{json, Value};

fn mm(v: f32) -> f64 {
    round(f64::from(v) * 1000.0, 3)
}

pub fn arm_json(arm: &ArmShapes, robot: &Robot) -> Result<Value, String> {
    let d = arm.link_lengths();
    let tcp = arm.tcp_local();
    let mut pieces = Vec::new();
    for p in &arm.pieces {
        let Some(c) = p.shape.as_cuboid() else {
            return Err(format!("the arm's piece '{}' is not a box: the page draws only boxes", p.solid));
        };
        let h = c.half_extents;
        let (t, q) = (p.local.translation, p.local.rotation);
        let motion = match p.motion {
            Motion::Rigid => json!("rigid"),
            Motion::Level => json!("level"),
            Motion::Parallel { hinge } => json!({"parallel": [mm(hinge.x), mm(hinge.y), mm(hinge.z)]}),
        };
        pieces.push(json!({
            "link": p.link.frame(),
            "link_name": p.link.name(),
            "name": p.solid,
            "half_mm": [mm(h.x), mm(h.y), mm(h.z)],
            "local": {"p": [mm(t.x), mm(t.y), mm(t.z)],
                      "q": rounded([q.x, q.y, q.z, q.w].map(f64::from), 6)},
            "motion": motion,
        }));
    }
    Ok(json!({
        "robot": robot.name,
        "d_mm": [mm(d[0]), mm(d[1]), mm(d[2])],
        "tcp_local_mm": [mm(tcp.x), mm(tcp.y), mm(tcp.z)],
        "magnet_radius_mm": mm(arm.magnet_radius),
        "home_deg": robot.home.joints_deg,
        "pieces": pieces,
    }))
}
