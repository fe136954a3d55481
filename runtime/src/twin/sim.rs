//! Running a plan on the twin: the plan's setpoints at the controller's rate, the firmware's
//! joint controllers, the motor models and rapier at the physics rate, the magnet, and a
//! following-error watch like LinuxCNC's: a coordinate lagging its setpoint by more than the
//! description's tolerance ends the run with a fault.

use super::arm::{Arm, FIXTURES, PARTS};
use super::contact;
use super::incidents::{self, Watch};
use super::magnet::{Magnet, PartBody};
use crate::report::{Backend, Fault, FaultKind, Incident, IncidentKind, PartReport, RunReport, SimRun, TraceRow};
use crate::servo_loop::{pi_design, steps_per_period};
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
    /// Set from elsewhere (a stop request): the run ends at the next controller period with a
    /// `stop_requested` fault, its files finished as after any other fault.
    pub stop: Option<&'static std::sync::atomic::AtomicBool>,
}

fn mm(v: Vector) -> [f64; 3] {
    [v.x as f64 * 1000.0, v.y as f64 * 1000.0, v.z as f64 * 1000.0]
}

fn metres(p: [f64; 3]) -> Vector {
    Vector::new((p[0] / 1000.0) as f32, (p[1] / 1000.0) as f32, (p[2] / 1000.0) as f32)
}

/// Where a part of the scene is: its centre (mm) and orientation (a unit quaternion x, y, z, w).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartPose {
    pub center_mm: [f64; 3],
    pub rotation: [f64; 4],
}

/// What sees the parts' poses after each trace row.
pub type OnParts<'a> = &'a mut dyn FnMut(&[PartPose]);

/// Runs a plan on the twin in a scene. `on_row` sees every trace row as it is made, and
/// `progress` the simulated time now and in all.
pub fn run(
    plan: &Plan,
    scene: &Scene,
    options: Options,
    on_row: &mut dyn FnMut(&TraceRow),
    progress: &mut dyn FnMut(f64, f64),
) -> Result<RunReport, String> {
    run_observed(plan, scene, options, on_row, None, progress)
}

/// As [`run`]; `on_parts`, if given, sees the poses of the scene's parts (in the scene's order)
/// after every trace row, at the row's instant (`armc view` draws them).
pub fn run_observed(
    plan: &Plan,
    scene: &Scene,
    options: Options,
    on_row: &mut dyn FnMut(&TraceRow),
    mut on_parts: Option<OnParts>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<RunReport, String> {
    let robot = &plan.robot;
    let mut arm = Arm::build(robot)?;
    let mut solids = Vec::new();
    for (i, f) in scene.solids().enumerate() {
        let name = scene.solid_name(i, &f);
        let c = ColliderBuilder::cuboid(
            (f.size_mm[0] / 2000.0) as f32,
            (f.size_mm[1] / 2000.0) as f32,
            (f.size_mm[2] / 2000.0) as f32,
        )
        .translation(metres(f.center_mm))
        .friction(0.8)
        .collision_groups(InteractionGroups::new(FIXTURES, PARTS, InteractionTestMode::And));
        solids.push((arm.world.insert_collider(c, None), name));
    }
    let mut parts: Vec<PartBody> = Vec::new();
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
        .collision_groups(InteractionGroups::new(
            PARTS,
            PARTS | FIXTURES | super::magnet::GROUP,
            InteractionTestMode::And,
        ));
        let collider = arm.world.insert_collider(c, Some(body));
        parts.push(PartBody {
            name: p.name.clone(),
            body,
            collider,
            half_mm: p.size_mm.map(|s| s / 2.0),
            start_mm: p.center_mm,
            magnetic: p.magnetic,
            mass_kg: p.mass_g / 1000.0,
        });
    }
    let mut contacts = contact::Contacts::new(robot, scene, parts.iter().map(|p| p.body).collect())?;

    let design = pi_design(robot);
    let kp = robot.controller.position_gain_per_s;
    let mut ctl = [0, 1, 2].map(|k| JointController::new(design, kp, robot.motor.gear_ratio[k]));
    let physics_hz = robot.twin.physics_hz;
    let dt = 1.0 / physics_hz;
    let per_tick = steps_per_period(robot) as u64;
    let end = plan.duration + SETTLE_S;
    let steps = (end * physics_hz).ceil() as u64;
    let tolerance = robot.motion.following_error_deg;
    let mut magnet = Magnet::new(robot.magnet, arm.magnet_mount(), &parts);
    let mut watch = Watch::new(scene, &parts, solids);
    let mut sensors = crate::servo_loop::Sensors::new(robot);

    let mut volts = [0.0; 3];
    // The motors' currents at the last physics step.
    let mut amps = [0.0; 3];
    let mut report = RunReport::start(Backend::Sim(SimRun { physics_steps: 0 }), plan);
    let mut max_tcp_error_mm: f64 = 0.0;
    let mut physics_steps = 0;
    let started = std::time::Instant::now();
    let mut last_row = TraceRow::default();
    let mut incidents_seen = 0;
    for n in 0..steps {
        let t = n as f64 * dt;
        if n % per_tick == 0 {
            let s = plan.sample(t);
            let c = arm.coordinates();
            let (pos, speed) = (s.joints.actuated(), s.joint_speeds.actuated());
            // What the controllers read: the joints, or the description's sensor model of them.
            let (read_pos, read_speed) = sensors.read(c.position, c.speed);
            for k in 0..3 {
                let sp = Setpoint { position: pos[k].to_radians(), speed: speed[k].to_radians() };
                volts[k] = ctl[k].step(sp, read_pos[k], read_speed[k]);
            }
            // Following error, per actuated coordinate.
            let meas = c.joints_deg();
            let meas_act = meas.actuated();
            for k in 0..3 {
                let e = (pos[k] - meas_act[k]).abs();
                report.max_tracking_error_deg[k] = report.max_tracking_error_deg[k].max((s.joints[k] - meas[k]).abs());
                if e > tolerance && report.fault.is_none() {
                    let names = ["j1", "j2", "φ"];
                    let motor = (volts[k], amps[k], c.speed[k] * robot.motor.gear_ratio[k]);
                    let why = lag_cause(robot, motor, magnet.held().map(|i| &parts[i]));
                    report.fault = Some(Fault {
                        kind: FaultKind::FollowingError,
                        message: format!(
                            "{} lags its setpoint by {:.1}° (tolerance {}°): {why}; the arm was at JOINTS({:.1}°, {:.1}°, {:.1}°)",
                            names[k], e, tolerance, meas[0], meas[1], meas[2]
                        ),
                        at_s: t,
                    });
                }
            }
            let tcp = arm.tcp_mm();
            max_tcp_error_mm = max_tcp_error_mm.max(armc_robot::geometry::dist(tcp, robot.fk(s.joints)));
            magnet.switch(s.magnet, t);
            watch.observe(&mut arm, &mut magnet, &parts, plan, t);
            // Every column of the row is of this instant: the motors' currents as the new
            // voltages meet the measured speeds.
            let out = arm.drive(volts);
            amps = out.map(|o| o.i);
            last_row = TraceRow {
                t,
                cmd_deg: s.joints,
                meas_deg: meas,
                volts,
                amps: Some(out.map(|o| o.i)),
                tcp_mm: tcp,
                magnet: magnet.is_on(),
                incident: new_incident(&report, &watch, &mut incidents_seen),
            };
            on_row(&last_row);
            if let Some(f) = on_parts.as_mut() {
                f(&part_poses(&arm, &parts));
            }
            progress(t, end);
            if options.stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::SeqCst)) && report.fault.is_none() {
                let line = incidents::line_at(plan, t, false).map(|l| format!(", at line {l}")).unwrap_or_default();
                report.fault = Some(Fault {
                    kind: FaultKind::StopRequested,
                    message: format!("stopped by a stop request at t = {t:.2} s{line}"),
                    at_s: t,
                });
            }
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
        } else {
            amps = arm.drive(volts).map(|o| o.i);
        }
        magnet.step(&mut arm.world, &parts, t);
        arm.step();
        physics_steps += 1;
        report.duration_s = t + dt;
        if contact::record(&mut report, contacts.after_step(&arm, magnet.held(), t + dt, plan)) {
            break;
        }
    }
    // A collision found after the last row's step stops the run: its row closes the trace.
    if let Some(kind) = new_incident(&report, &watch, &mut incidents_seen) {
        on_row(&TraceRow { t: report.duration_s, incident: Some(kind), ..last_row });
        if let Some(f) = on_parts.as_mut() {
            f(&part_poses(&arm, &parts));
        }
    }
    report.backend = Backend::Sim(SimRun { physics_steps });
    report.max_tcp_error_mm = Some(max_tcp_error_mm);
    report.final_joints_deg = arm.coordinates().joints_deg();
    watch.finish(&mut arm, &mut magnet, &parts, plan, report.duration_s);
    let end_mm: Vec<[f64; 3]> = parts.iter().map(|p| mm(arm.world.bodies[p.body].translation())).collect();
    report.goals = incidents::grade(scene, &parts, &end_mm, magnet.held(), &watch);
    // The collisions the contacts found, and what happened to the parts, in time order.
    report.incidents.extend(watch.incidents);
    report.incidents.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    crate::report::link_causes(&mut report.incidents);
    report.parts = parts
        .iter()
        .zip(end_mm)
        .enumerate()
        .map(|(i, (p, end_mm))| PartReport {
            name: p.name.clone(),
            start_mm: p.start_mm,
            end_mm,
            held: magnet.held() == Some(i),
        })
        .collect();
    Ok(report)
}

/// Why a coordinate lags, from its motor's voltage, current and shaft speed (rad/s): stalled —
/// at full voltage or its current limit and hardly turning (under the part the magnet holds, if
/// it holds one) — or the motion asks too much.
fn lag_cause(robot: &armc_robot::Robot, (volts, amps, shaft): (f64, f64, f64), held: Option<&PartBody>) -> String {
    let m = &robot.motor;
    let turning = shaft.abs() > 0.2 * crate::motor::top_speed(robot);
    let limit = if turning {
        return "the arm cannot follow — too heavy a load, or too fast a move".into();
    } else if amps.abs() >= 0.98 * m.current_limit_a {
        format!("at its current limit ({} A)", m.current_limit_a)
    } else if volts.abs() >= 0.98 * m.supply_v {
        format!("at full voltage ({} V)", m.supply_v)
    } else {
        return "the arm cannot follow — too heavy a load, or too fast a move".into();
    };
    let load = match held {
        Some(p) => format!("the load, with {} ({:.0} g) on the magnet", p.name, p.mass_kg * 1000.0),
        None => "the load".into(),
    };
    format!("its motor is stalled — {limit} it cannot carry {load}")
}

fn part_poses(arm: &Arm, parts: &[PartBody]) -> Vec<PartPose> {
    parts
        .iter()
        .map(|p| {
            let b = &arm.world.bodies[p.body];
            let q = b.rotation();
            PartPose { center_mm: mm(b.translation()), rotation: [q.x, q.y, q.z, q.w].map(f64::from) }
        })
        .collect()
}

/// The kind of the latest incident if any happened since `seen` were counted (collisions go to
/// the report at once, the parts' incidents to the watch).
fn new_incident(report: &RunReport, watch: &Watch, seen: &mut usize) -> Option<IncidentKind> {
    let now = report.incidents.len() + watch.incidents.len();
    if now == *seen {
        return None;
    }
    *seen = now;
    let latest = |v: &[Incident]| v.last().map(|i| (i.t_s, i.kind));
    match (latest(&report.incidents), latest(&watch.incidents)) {
        (Some(a), Some(b)) => Some(if a.0 >= b.0 { a.1 } else { b.1 }),
        (a, b) => a.or(b).map(|x| x.1),
    }
}
