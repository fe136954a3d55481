//! Running a plan on the twin: the plan's setpoints at the controller's rate, the firmware's
//! joint controllers, the motor models and rapier at the physics rate, the magnet, and a
//! following-error watch like LinuxCNC's: a coordinate lagging its setpoint by more than the
//! description's tolerance ends the run with a fault.

use super::arm::{Arm, FIXTURES, PARTS};
use super::contact;
use crate::report::{motion_count, Backend, Fault, FaultKind, PartReport, RunReport, SimRun, TraceRow};
use crate::servo_loop::pi_design;
use armc_cell::scene::Scene;
use armc_fw_core::controller::{JointController, Setpoint};
use armc_planner::plan::Plan;
use rapier3d::prelude::*;

/// The twin keeps running this long after the plan ends, for the arm to settle (s).
pub const SETTLE_S: f64 = 0.3;

#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// Pace the simulation to the wall clock.
    pub realtime: bool,
}

struct SimPart {
    name: String,
    body: RigidBodyHandle,
    half_mm: [f64; 3],
    start_mm: [f64; 3],
    hold: Option<ImpulseJointHandle>,
}

fn mm(v: Vector) -> [f64; 3] {
    [v.x as f64 * 1000.0, v.y as f64 * 1000.0, v.z as f64 * 1000.0]
}

fn metres(p: [f64; 3]) -> Vector {
    Vector::new((p[0] / 1000.0) as f32, (p[1] / 1000.0) as f32, (p[2] / 1000.0) as f32)
}

/// Runs a plan on the twin in a scene. `on_row` sees every trace row as it is made, and
/// `progress` the simulated time now and in all.
pub fn run(
    plan: &Plan,
    scene: &Scene,
    options: Options,
    on_row: &mut dyn FnMut(&TraceRow),
    progress: &mut dyn FnMut(f64, f64),
) -> Result<RunReport, String> {
    let robot = &plan.robot;
    let mut arm = Arm::build(robot)?;
    for f in &scene.fixed() {
        let c = ColliderBuilder::cuboid(
            (f.size_mm[0] / 2000.0) as f32,
            (f.size_mm[1] / 2000.0) as f32,
            (f.size_mm[2] / 2000.0) as f32,
        )
        .translation(metres(f.center_mm))
        .friction(0.8)
        .collision_groups(InteractionGroups::new(FIXTURES, PARTS, InteractionTestMode::And));
        arm.world.insert_collider(c, None);
    }
    let mut parts: Vec<SimPart> = Vec::new();
    for p in &scene.parts {
        // A part may sleep while it rests: the magnet's joint wakes it.
        let body = arm.world.insert_body(RigidBodyBuilder::dynamic().translation(metres(p.center_mm)));
        let c = ColliderBuilder::cuboid(
            (p.size_mm[0] / 2000.0) as f32,
            (p.size_mm[1] / 2000.0) as f32,
            (p.size_mm[2] / 2000.0) as f32,
        )
        .mass((p.mass_g / 1000.0) as f32)
        .friction(0.8)
        .collision_groups(InteractionGroups::new(PARTS, PARTS | FIXTURES, InteractionTestMode::And));
        arm.world.insert_collider(c, Some(body));
        parts.push(SimPart {
            name: p.name.clone(),
            body,
            half_mm: p.size_mm.map(|s| s / 2.0),
            start_mm: p.center_mm,
            hold: None,
        });
    }
    let mut contacts = contact::Contacts::new(robot, scene, parts.iter().map(|p| p.body).collect())?;

    let design = pi_design(robot);
    let kp = robot.controller.position_gain_per_s;
    let mut ctl = [0, 1, 2].map(|k| JointController::new(design, kp, robot.motor.gear_ratio[k]));
    let physics_hz = robot.twin.physics_hz;
    let dt = 1.0 / physics_hz;
    let per_tick = (physics_hz / design.rate_hz).round().max(1.0) as u64;
    let end = plan.duration + SETTLE_S;
    let steps = (end * physics_hz).ceil() as u64;
    let tolerance = robot.motion.following_error_deg;
    let reach = robot.twin.magnet_reach_mm;

    let mut volts = [0.0; 3];
    let mut magnet = false;
    let mut report = RunReport {
        backend: Backend::Sim(SimRun { physics_steps: 0 }),
        duration_s: 0.0,
        motions: motion_count(plan),
        max_tracking_error_deg: [0.0; 3],
        max_tcp_error_mm: None,
        final_joints_deg: robot.home.joints_deg,
        fault: None,
        parts: Vec::new(),
        mirror: None,
        incidents: Vec::new(),
        goals: None,
    };
    let mut max_tcp_error_mm: f64 = 0.0;
    let mut physics_steps = 0;
    let started = std::time::Instant::now();
    let mut last_amps = [0.0; 3];
    for n in 0..steps {
        let t = n as f64 * dt;
        if n % per_tick == 0 {
            let s = plan.sample(t);
            let c = arm.coordinates();
            let (pos, speed) = (s.joints.actuated(), s.joint_speeds.actuated());
            for k in 0..3 {
                let sp = Setpoint { position: pos[k].to_radians(), speed: speed[k].to_radians() };
                volts[k] = ctl[k].step(sp, c.position[k], c.speed[k]);
            }
            // Following error, per actuated coordinate.
            let meas = c.joints_deg();
            let meas_act = meas.actuated();
            for k in 0..3 {
                let e = (pos[k] - meas_act[k]).abs();
                report.max_tracking_error_deg[k] = report.max_tracking_error_deg[k].max((s.joints[k] - meas[k]).abs());
                if e > tolerance && report.fault.is_none() {
                    let names = ["j1", "j2", "φ"];
                    report.fault = Some(Fault {
                        kind: FaultKind::FollowingError,
                        message: format!(
                            "{} lags its setpoint by {:.1}° (tolerance {}°) at t = {:.2} s: the arm cannot follow — too heavy a load, or too fast a move; the arm was at JOINTS({:.1}°, {:.1}°, {:.1}°)",
                            names[k], e, tolerance, t, meas[0], meas[1], meas[2]
                        ),
                        at_s: t,
                    });
                }
            }
            let tcp = arm.tcp_mm();
            max_tcp_error_mm = max_tcp_error_mm.max(armc_robot::geometry::dist(tcp, robot.fk(s.joints)));
            if s.magnet != magnet {
                magnet = s.magnet;
                switch_magnet(&mut arm, &mut parts, magnet, tcp, reach);
            }
            on_row(&TraceRow {
                t,
                cmd_deg: s.joints,
                meas_deg: meas,
                volts,
                amps: Some(last_amps),
                tcp_mm: tcp,
                magnet,
            });
            progress(t, end);
            if report.fault.is_some() {
                report.duration_s = t;
                break;
            }
            if options.realtime {
                let ahead = t - started.elapsed().as_secs_f64();
                if ahead > 0.0 {
                    std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
                }
            }
        }
        let out = arm.drive(volts);
        last_amps = out.map(|o| o.i);
        arm.step();
        physics_steps += 1;
        report.duration_s = t + dt;
        let held = parts.iter().position(|p| p.hold.is_some());
        if contact::record(&mut report, contacts.after_step(&arm, held, t + dt, plan)) {
            break;
        }
    }
    report.backend = Backend::Sim(SimRun { physics_steps });
    report.max_tcp_error_mm = Some(max_tcp_error_mm);
    report.final_joints_deg = arm.coordinates().joints_deg();
    report.parts = parts
        .iter()
        .map(|p| PartReport {
            name: p.name.clone(),
            start_mm: p.start_mm,
            end_mm: mm(arm.world.bodies[p.body].translation()),
            held: p.hold.is_some(),
        })
        .collect();
    Ok(report)
}

/// Switches the magnet: on, it holds the part whose top is within `reach` of the magnet face
/// (above or below: the arm's links pass through parts, and a loaded arm sags a little) and
/// under it; off, it lets go.
fn switch_magnet(arm: &mut Arm, parts: &mut [SimPart], on: bool, tcp: [f64; 3], reach: f64) {
    if !on {
        for p in parts.iter_mut() {
            if let Some(j) = p.hold.take() {
                arm.world.remove_impulse_joint(j);
            }
        }
        return;
    }
    let tool_pose = *arm.world.bodies[arm.tool].position();
    let candidate = parts
        .iter_mut()
        .filter(|p| p.hold.is_none())
        .filter_map(|p| {
            let c = mm(arm.world.bodies[p.body].translation());
            let top = c[2] + p.half_mm[2];
            let gap = tcp[2] - top;
            let off = (c[0] - tcp[0]).hypot(c[1] - tcp[1]);
            (gap.abs() <= reach && off <= p.half_mm[0].max(p.half_mm[1])).then_some((gap.abs() + off, p))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((_, part)) = candidate {
        let part_pose = *arm.world.bodies[part.body].position();
        let joint = FixedJointBuilder::new().local_frame1(tool_pose.inverse() * part_pose).local_frame2(Pose::IDENTITY);
        part.hold = Some(arm.world.insert_impulse_joint(arm.tool, part.body, joint));
    }
}
