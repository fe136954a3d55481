//! The twin's collisions: every moving link of the arm, its magnet and the part it carries,
//! as the same parry shapes `armc check` sweeps (`armc_cell::arm`, `armc_cell::probe`), posed
//! from the links' bodies after a physics step and tested against the scene's table, fixtures
//! and parts as rapier moves them. Only pairs of the arm and the world are tested, never the
//! links among themselves.
//!
//! A contact of the arm, or of the carried part, with anything is a collision — except the
//! magnet touching a part from above (picking it) and the carried part resting on something
//! from above (leaving its support, or set on one), no deeper than the magnet's `touch_mm`.
//! (Parts moved by other parts are the incidents watch's: `twin/incidents.rs`.)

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

pub struct Contacts {
    shapes: ArmShapes,
    probe: Probe,
    parts: Vec<RigidBodyHandle>,
    reach: f32,
    last_tool: Vector,
    since: u32,
}

impl Contacts {
    /// The arm's shapes for the description, and the scene's objects; `parts` are the bodies of
    /// the scene's parts, in its order.
    pub fn new(robot: &Robot, scene: &Scene, parts: Vec<RigidBodyHandle>) -> Result<Contacts, String> {
        let shapes = ArmShapes::from_robot(robot)?;
        Ok(Contacts {
            shapes,
            probe: Probe::new(scene),
            parts,
            reach: (robot.magnet.touch_mm / 1000.0) as f32,
            last_tool: Vector::new(f32::NAN, 0.0, 0.0),
            since: 0,
        })
    }

    /// After a physics step at time `t`: a collision (the run must stop). `held` is the part
    /// the magnet holds.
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
        let line = super::incidents::line_at(plan, t, false);
        for (i, h) in self.parts.iter().enumerate() {
            self.probe.set_part_pose(i, *b[*h].position());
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
                cause: None,
            });
        }
        out
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn metres(p: [f64; 3]) -> Vector {
        Vector::new((p[0] / 1000.0) as f32, (p[1] / 1000.0) as f32, (p[2] / 1000.0) as f32)
    }

    fn plan_of(src: &str) -> Plan {
        let file = armc_lang::SourceFile::new("t.arm", src);
        let c = armc_lang::compile(&file, &armc_lang::RobotChoice::default(), &armc_lang::eval::Options::default());
        armc_planner::build::plan(c.motion_program().unwrap())
    }

    /// The arm at HOME and two free cubes far from it, as `sim::run` builds them (bodies only).
    fn cell() -> (Arm, Scene, Vec<RigidBodyHandle>) {
        let robot = Robot::default_robot();
        let mut arm = Arm::build(&robot).unwrap();
        let cube = |name: &str, y: f64| {
            format!("[[parts]]\nname = \"{name}\"\nsize_mm = [20, 20, 20]\nmass_g = 63\ncenter_mm = [150, {y}, 10]\n")
        };
        let scene = Scene::from_toml(&format!("{}{}", cube("a", -100.0), cube("b", 100.0)), "t").unwrap();
        let parts = scene
            .parts
            .iter()
            .map(|p| arm.world.insert_body(RigidBodyBuilder::dynamic().translation(metres(p.center_mm))))
            .collect();
        (arm, scene, parts)
    }

    #[test]
    fn a_part_in_the_arms_way_is_a_collision_naming_link_and_part() {
        let (mut arm, scene, parts) = cell();
        let plan = plan_of("PROC main()\n  WAIT 1s\nEND\n");
        let mut contacts = Contacts::new(&plan.robot, &scene, parts.clone()).unwrap();
        // Part a put through the forearm at HOME (the elbow's solid, 100 mm out at 227 mm up).
        arm.world.bodies[parts[0]].set_translation(metres([100.0, 0.0, 237.0]), false);
        let incidents: Vec<Incident> =
            (0..MAX_STEPS_BETWEEN).flat_map(|_| contacts.after_step(&arm, None, 0.25, &plan)).collect();
        let hit = incidents.iter().find(|i| i.kind == IncidentKind::Collision).expect("a collision");
        assert!(hit.message.starts_with("the forearm") && hit.message.contains("hit part 'a'"), "{}", hit.message);
        let backend = crate::report::Backend::Sim(crate::report::SimRun { physics_steps: 0 });
        let mut report = RunReport::start(backend, &plan);
        assert!(record(&mut report, incidents));
        assert_eq!(report.fault.as_ref().map(|f| f.kind), Some(FaultKind::Collision));
        assert!(!report.ok());
    }
}
