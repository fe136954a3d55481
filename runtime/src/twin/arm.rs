//! The arm in rapier3d: five links on a multibody chain, shaped and weighed by the SimTwo
//! model's solids, driven by three motor models through their gears.
//!
//! The links and their joints (positions from the description's geometry, at HOME):
//! base (fixed) —j1 about z— turntable —j2 about −y— upper arm —j3 about −y— forearm
//! —about −y— tool. The real arm's parallelograms are represented by what they do:
//! - servo 3 turns the forearm's absolute angle φ = j2 + j3, so its torque acts between the
//!   forearm and the turntable (the upper arm feels none of it);
//! - the tool stays level, so a stiff joint motor holds the tool at −φ relative to the forearm.
//!
//! The motors' own inertia (reflected through their gears) is added to the links they turn.

use crate::motor::{MotorModel, MotorOutput};
use armc_cell::simtwo::Shape;
use armc_robot::{Actuated, Joints, Robot};
use rapier3d::prelude::*;

/// Collision groups: the arm's own colliders give it mass and shape but touch nothing (the
/// program was checked; self-contacts of a linkage would only fight the joints).
pub const ARM: Group = Group::GROUP_1;
pub const PARTS: Group = Group::GROUP_2;
pub const FIXTURES: Group = Group::GROUP_3;

/// Solver iterations per physics step: at 1 kHz one keeps the joints (reduced coordinates)
/// exact and the parts' contacts steady, and the twin runs over 100 times faster than real time.
pub const SOLVER_ITERATIONS: usize = 1;

pub struct Arm {
    pub world: PhysicsWorld,
    pub base: RigidBodyHandle,
    pub turntable: RigidBodyHandle,
    pub upper_arm: RigidBodyHandle,
    pub forearm: RigidBodyHandle,
    pub tool: RigidBodyHandle,
    tool_joint: MultibodyJointHandle,
    motors: MotorModel,
    gear: [f64; 3],
    /// TCP in the tool's frame, metres.
    tcp_local: Vector,
    stiffness: f64,
    damping: f64,
}

/// The arm's actuated coordinates (j1, j2, φ): radians and radians per second.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Coordinates {
    pub position: [f64; 3],
    pub speed: [f64; 3],
}

impl Coordinates {
    /// Joint angles j1, j2, j3 in degrees.
    pub fn joints_deg(&self) -> Joints {
        Actuated::from(self.position.map(f64::to_degrees)).joints()
    }
}

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

impl Arm {
    /// Builds the arm at HOME from the description and its twin model.
    pub fn build(robot: &Robot) -> Result<Arm, String> {
        let text = robot.read_file(&robot.twin.model).map_err(|e| e.to_string())?;
        let model = armc_cell::simtwo::parse(&text).map_err(|e| format!("twin model {}: {e}", robot.twin.model))?;
        let g = &robot.geometry;
        let (d1, d2, d3) = (g.d1_mm / 1000.0, g.d2_mm / 1000.0, g.d3_mm / 1000.0);
        let home = robot.home.joints_deg;
        if home != [0.0, 90.0, -90.0] {
            return Err("the twin builds the arm at HOME = JOINTS(0°, 90°, −90°) (upper arm upright, forearm level), as its model is drawn".into());
        }
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = (1.0 / robot.twin.physics_hz) as f32;
        // Centimetre-sized parts: contact tolerances scale with this (0.005 of it).
        world.integration_parameters.length_unit = 0.01;
        world.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
        let turn = Rotation::from_rotation_z(robot.twin.model_turn_deg.to_radians() as f32);
        let reflected = |k: usize| robot.motor.inertia_kg_m2 * robot.motor.gear_ratio[k].powi(2);

        // Each link's frame: at its pivot at HOME, axes parallel to the world's.
        let pivots = [v(0.0, 0.0, 0.0), v(0.0, 0.0, d1), v(0.0, 0.0, d1 + d2), v(d3, 0.0, d1 + d2)];
        let mut body = |pivot: Vector, extra_inertia: f64, fixed: bool| {
            let builder = if fixed { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            let mut b = builder.translation(pivot).can_sleep(false);
            if extra_inertia > 0.0 {
                b = b.additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    0.0,
                    Vector::splat(extra_inertia as f32),
                ));
            }
            world.insert_body(b)
        };
        let base = body(Vector::ZERO, 0.0, true);
        let turntable = body(pivots[0], reflected(0), false);
        let upper_arm = body(pivots[1], reflected(1), false);
        let forearm = body(pivots[2], reflected(2), false);
        let tool = body(pivots[3], 0.0, false);

        let t = &robot.twin;
        for (names, handle, pivot, field) in [
            (&t.fixed, base, Vector::ZERO, "twin.fixed"),
            (&t.turntable, turntable, pivots[0], "twin.turntable"),
            (&t.upper_arm, upper_arm, pivots[1], "twin.upper_arm"),
            (&t.forearm, forearm, pivots[2], "twin.forearm"),
            (&t.tool, tool, pivots[3], "twin.tool"),
        ] {
            for name in names {
                let s =
                    model.solid(name).ok_or_else(|| format!("{field}: the model {} has no solid '{name}'", t.model))?;
                let collider = collider_of(s, turn, pivot);
                world.insert_collider(collider, Some(handle));
            }
        }

        // The chain: revolute joints with the description's limits, around HOME.
        let minus_y = Vector::new(0.0, -1.0, 0.0);
        let rad = |deg: f64| deg.to_radians() as f32;
        let l = &robot.limits;
        let j1 = RevoluteJointBuilder::new(Vector::Z)
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::ZERO)
            .limits([rad(l.j1_deg[0] - 2.0), rad(l.j1_deg[1] + 2.0)]);
        let j2 = RevoluteJointBuilder::new(minus_y)
            .local_anchor1(v(0.0, 0.0, d1))
            .local_anchor2(Vector::ZERO)
            .limits([rad(l.j2_deg[0] - home[1] - 2.0), rad(l.j2_deg[1] - home[1] + 2.0)]);
        let j3 = RevoluteJointBuilder::new(minus_y)
            .local_anchor1(v(0.0, 0.0, d2))
            .local_anchor2(Vector::ZERO)
            .limits([rad(l.j3_deg[0] - home[2] - 2.0), rad(l.j3_deg[1] - home[2] + 2.0)]);
        let level = RevoluteJointBuilder::new(minus_y)
            .local_anchor1(v(d3, 0.0, 0.0))
            .local_anchor2(Vector::ZERO)
            .motor_model(rapier3d::dynamics::MotorModel::ForceBased)
            .motor_position(0.0, t.tool_level_stiffness as f32, t.tool_level_damping as f32);
        let err = || "cannot join the arm's links".to_string();
        world.insert_multibody_joint(base, turntable, j1).ok_or_else(err)?;
        world.insert_multibody_joint(turntable, upper_arm, j2).ok_or_else(err)?;
        world.insert_multibody_joint(upper_arm, forearm, j3).ok_or_else(err)?;
        let tool_joint = world.insert_multibody_joint(forearm, tool, level).ok_or_else(err)?;
        Ok(Arm {
            world,
            base,
            turntable,
            upper_arm,
            forearm,
            tool,
            tool_joint,
            motors: MotorModel::from_description(&robot.motor),
            gear: robot.motor.gear_ratio,
            tcp_local: v(g.tool_dx_mm / 1000.0, 0.0, g.tool_dz_mm / 1000.0),
            stiffness: t.tool_level_stiffness,
            damping: t.tool_level_damping,
        })
    }

    fn rot(&self, h: RigidBodyHandle) -> Rotation {
        *self.world.bodies[h].rotation()
    }

    /// Where the arm is: its actuated coordinates, measured from the links' poses and speeds.
    pub fn coordinates(&self) -> Coordinates {
        let b = &self.world.bodies;
        let x = self.rot(self.turntable) * Vector::X;
        let j1 = (x.y as f64).atan2(x.x as f64);
        let (c1, s1) = (j1.cos(), j1.sin());
        let angle = |dir: Vector| (dir.z as f64).atan2(dir.x as f64 * c1 + dir.y as f64 * s1);
        let j2 = angle(self.rot(self.upper_arm) * Vector::Z);
        let phi = angle(self.rot(self.forearm) * Vector::X);
        let axis = v(s1, -c1, 0.0);
        let w1 = b[self.turntable].angvel().z as f64;
        let w2 = b[self.upper_arm].angvel().dot(axis) as f64;
        let w3 = b[self.forearm].angvel().dot(axis) as f64;
        Coordinates { position: [j1, j2, phi], speed: [w1, w2, w3] }
    }

    /// The TCP (the magnet's face) in millimetres.
    pub fn tcp_mm(&self) -> [f64; 3] {
        let p = self.world.bodies[self.tool].position().transform_point(self.tcp_local);
        [p.x as f64 * 1000.0, p.y as f64 * 1000.0, p.z as f64 * 1000.0]
    }

    /// Applies the three motor voltages for the next step: each motor's torque (after its
    /// friction) goes through its gear to the links it turns. Returns what the motors did.
    pub fn drive(&mut self, volts: [f64; 3]) -> [MotorOutput; 3] {
        let c = self.coordinates();
        let mut out = [MotorOutput::default(); 3];
        for k in 0..3 {
            out[k] = self.motors.torque(volts[k], self.gear[k] * c.speed[k], 0.0);
        }
        let tau = [0, 1, 2].map(|k| (self.gear[k] * out[k].torque) as f32);
        let (c1, s1) = (c.position[0].cos(), c.position[0].sin());
        let axis = v(s1, -c1, 0.0);
        let bodies = &mut self.world.bodies;
        for h in [self.turntable, self.upper_arm, self.forearm, self.tool] {
            bodies[h].reset_torques(false);
        }
        bodies[self.turntable].add_torque(Vector::Z * tau[0] - axis * (tau[1] + tau[2]), true);
        bodies[self.upper_arm].add_torque(axis * tau[1], true);
        bodies[self.forearm].add_torque(axis * tau[2], true);
        // Keep the tool level: its angle to the forearm is −(φ − φ_home), φ_home = 0.
        if let Some((mb, link)) = self.world.multibody_joints.get_mut(self.tool_joint) {
            if let Some(l) = mb.link_mut(link) {
                l.joint.data.set_motor_position(
                    JointAxis::AngX,
                    -(c.position[2] as f32),
                    self.stiffness as f32,
                    self.damping as f32,
                );
            }
        }
        out
    }

    pub fn step(&mut self) {
        self.world.step();
    }
}

/// A collider for a solid of the model, in the frame of the link whose pivot is `pivot`.
fn collider_of(s: &armc_cell::simtwo::Solid, turn: Rotation, pivot: Vector) -> Collider {
    let r = |d: f64| (d.to_radians()) as f32;
    let solid_rot = Rotation::from_rotation_z(r(s.rot_deg[2]))
        * Rotation::from_rotation_y(r(s.rot_deg[1]))
        * Rotation::from_rotation_x(r(s.rot_deg[0]));
    let world_pos = turn * v(s.pos[0], s.pos[1], s.pos[2]);
    let (builder, extra) = match s.shape {
        Shape::Cuboid { size } => (
            ColliderBuilder::cuboid((size[0] / 2.0) as f32, (size[1] / 2.0) as f32, (size[2] / 2.0) as f32),
            Rotation::IDENTITY,
        ),
        // rapier's cylinders stand along y, SimTwo's along z.
        Shape::Cylinder { radius, height } => (
            ColliderBuilder::cylinder((height / 2.0) as f32, radius as f32),
            Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
        ),
    };
    builder
        .position(Pose::from_parts(world_pos - pivot, turn * solid_rot * extra))
        .mass(s.mass as f32)
        .collision_groups(InteractionGroups::new(ARM, Group::NONE, InteractionTestMode::And))
        .build()
}
