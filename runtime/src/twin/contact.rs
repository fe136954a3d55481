//! The twin's collisions: every moving link of the arm, its magnet and the part it carries,
//! as the same parry shapes `armc check` sweeps (`armc_cell::arm`, `armc_cell::probe`), posed
//! from the links' bodies after a physics step and tested against the scene's table, fixtures
//! and parts as rapier moves them. Only pairs of the arm and the world are tested, never the
//! links among themselves.
//!
//! A contact of the arm, or of the carried part, with anything is a collision — except the
//! magnet touching a part from above (picking it) and the carried part resting on something
//! from above (leaving its support, or set on one), no deeper than the magnet's reach. A part
//! that moves while no one holds it has been moved by another part: `Pushed`, once per part.

use super::arm::Arm;
use crate::report::{Fault, FaultKind, Incident, IncidentKind, RunReport};
use armc_cell::arm::ArmShapes;
use armc_cell::probe::{Probe, Rules};
use armc_cell::scene::Scene;
use armc_planner::plan::Plan;
use armc_robot::Robot;
use rapier3d::prelude::*;

/// The arm is tested again once its tool has moved this far (m: check's sampling step), or
/// after this many steps (parts still move while the arm rests).
const MOVED_M: f32 = (armc_cell::sweep::STEP_MM / 1000.0) as f32;
const MAX_STEPS_BETWEEN: u32 = 20;
/// A part is at rest below this speed (m/s).
const AT_REST_M_S: f32 = 0.005;

pub struct Contacts {
    shapes: ArmShapes,
    probe: Probe,
    parts: Vec<RigidBodyHandle>,
    names: Vec<String>,
    /// Where each part last came to rest while free; `None` while held or moving.
    rest: Vec<Option<Vector>>,
    pushed: Vec<bool>,
    /// How far a free part may move before it was pushed (m): the scene's clearance.
    push_m: f32,
    reach: f32,
    last_tool: Vector,
    since: u32,
}

impl Contacts {
    /// The arm's shapes for the description, and the scene's objects; `parts` are the bodies of
    /// the scene's parts, in its order.
    pub fn new(robot: &Robot, scene: &Scene, parts: Vec<RigidBodyHandle>) -> Result<Contacts, String> {
        let shapes = ArmShapes::from_robot(robot)?;
        let n = parts.len();
        Ok(Contacts {
            shapes,
            probe: Probe::new(scene),
            parts,
            names: scene.parts.iter().map(|p| p.name.clone()).collect(),
            rest: scene.parts.iter().map(|p| Some(metres(p.center_mm))).collect(),
            pushed: vec![false; n],
            push_m: (scene.clearance().max(1.0) / 1000.0) as f32,
            reach: (robot.twin.magnet_reach_mm / 1000.0) as f32,
            last_tool: Vector::new(f32::NAN, 0.0, 0.0),
            since: 0,
        })
    }

    /// After a physics step at time `t`: a collision (the run must stop), and parts pushed.
    /// `held` is the part the magnet holds.
    pub fn after_step(&mut self, arm: &Arm, held: Option<usize>, t: f64, plan: &Plan) -> Vec<Incident> {
        let b = &arm.world.bodies;
        let tool = b[arm.tool].translation();
        self.since += 1;
        if (tool - self.last_tool).length() < MOVED_M && self.since < MAX_STEPS_BETWEEN {
            return Vec::new();
        }
        self.last_tool = tool;
        self.since = 0;
        let mut out = Vec::new();
        let line = line_at(plan, t);
        for (i, h) in self.parts.iter().enumerate() {
            let body = &b[*h];
            self.probe.set_part_pose(i, *body.position());
            if held == Some(i) {
                self.rest[i] = None;
                continue;
            }
            let at = body.translation();
            match self.rest[i] {
                None if body.linvel().length() < AT_REST_M_S => self.rest[i] = Some(at),
                Some(r) if !self.pushed[i] && flat(at - r) > self.push_m => {
                    self.pushed[i] = true;
                    out.push(Incident {
                        kind: IncidentKind::Pushed,
                        t_s: t,
                        line,
                        message: format!(
                            "part '{}' was pushed {:.0} mm by another part",
                            self.names[i],
                            flat(at - r) * 1000.0
                        ),
                    });
                }
                None | Some(_) => {}
            }
        }
        let links = [arm.turntable, arm.upper_arm, arm.forearm, arm.tool].map(|h| *b[h].position());
        let carried = held.and_then(|i| Some((i, *b[*self.parts.get(i)?].position())));
        let rules = Rules { clearance: 0.0, reach: self.reach, magnet_may_touch: Some(None), support: true };
        if let Some(c) = self.probe.check(&self.shapes, &links, carried, rules) {
            out.push(Incident {
                kind: IncidentKind::Collision,
                t_s: t,
                line,
                message: format!("{} hit {} ({:.1} mm deep)", c.subject, c.object, -c.distance * 1000.0),
            });
        }
        out
    }
}

/// The program line running at `t`.
pub fn line_at(plan: &Plan, t: f64) -> Option<usize> {
    let i = plan.segments.partition_point(|s| s.t_start <= t).checked_sub(1)?;
    plan.segments.get(i).map(|s| s.line)
}

/// A displacement's horizontal length.
fn flat(d: Vector) -> f32 {
    d.x.hypot(d.y)
}

/// Records what [`Contacts::after_step`] found; a collision is also the run's fault: true when
/// the run must stop.
pub fn record(report: &mut RunReport, incidents: Vec<Incident>) -> bool {
    let mut stop = false;
    for i in incidents {
        if i.kind == IncidentKind::Collision && report.fault.is_none() {
            let line = i.line.map(|l| format!(" at line {l}")).unwrap_or_default();
            report.fault = Some(Fault {
                kind: FaultKind::Collision,
                message: format!("{}{line}, t = {:.2} s", i.message, i.t_s),
                at_s: i.t_s,
            });
            stop = true;
        }
        report.incidents.push(i);
    }
    stop
}

fn metres(p: [f64; 3]) -> Vector {
    Vector::new((p[0] / 1000.0) as f32, (p[1] / 1000.0) as f32, (p[2] / 1000.0) as f32)
}
