//! The arm in rapier3d: the links on a multibody chain, shaped and weighed by the SimTwo
//! model's solids, driven by three motor models through their gears.
//!
//! The links and their joints (positions from the description's geometry, at HOME):
//! base (fixed) —j1 about z— turntable —j2 about −y— upper arm —about −y— elbow —φ about −y—
//! forearm —about −y— tool. The real arm's parallelograms are rigid constraints, as they are on
//! the arm: the elbow frame is coupled to −j2 (it stays parallel to the turntable, like the
//! parallelogram's rear link), so the forearm's own joint is the absolute angle φ = j2 + j3 that
//! servo 3 turns; the tool is coupled to −φ, so it stays level.
//!
//! Each joint's damping is zero: the motors' viscous friction (the description's `B`, in the motor
//! model) is the only damping. The motors' own inertia, reflected through their gears (`J·n²`),
//! is each driven joint's armature: about the joint's own axis only.

use crate::motor::{MotorModel, MotorOutput};
use armc_cell::simtwo::Shape;
use armc_robot::{Actuated, Joints, Robot};
use rapier3d::prelude::*;

/// Collision groups: the arm's own colliders give it mass and shape but touch nothing (the
/// program was checked; self-contacts of a linkage would only fight the joints) — but the
/// magnet's, which touch the parts (`super::magnet::GROUP`).
pub const ARM: Group = Group::GROUP_1;
pub const PARTS: Group = Group::GROUP_2;
pub const FIXTURES: Group = Group::GROUP_3;

/// Solver iterations per physics step: at 900 Hz one keeps the joints (reduced coordinates)
/// exact and the parts' contacts steady, and the twin runs over 100 times faster than real time.
pub const SOLVER_ITERATIONS: usize = 1;

/// The natural frequency of the contacts' softness (Hz; rapier's default is 30).
pub const CONTACT_HZ: f32 = 300.0;

pub struct Arm {
    pub world: PhysicsWorld,
    pub base: RigidBodyHandle,
    pub turntable: RigidBodyHandle,
    pub upper_arm: RigidBodyHandle,
    pub forearm: RigidBodyHandle,
    pub tool: RigidBodyHandle,
    motors: MotorModel,
    gear: [f64; 3],
    /// TCP in the tool's frame, metres.
    tcp_local: Vector,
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

/// An empty world as the twin steps it: gravity, the description's physics rate, the solver's
/// settings for centimetre-sized parts.
pub fn physics_world(robot: &Robot) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = (1.0 / robot.twin.physics_hz) as f32;
    // Centimetre-sized parts: contact tolerances scale with this (0.005 of it).
    world.integration_parameters.length_unit = 0.01;
    world.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
    // Stiff contacts: a part hanging from the magnet's face by its pull, or resting on a stand,
    // sinks into it by hundredths of a millimetre, not the millimetre of rapier's default.
    world.integration_parameters.contact_softness.natural_frequency = CONTACT_HZ;
    world.integration_parameters.static_contact_softness.natural_frequency = 2.0 * CONTACT_HZ;
    world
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
        let mut world = physics_world(robot);
        let turn = Rotation::from_rotation_z(robot.twin.model_turn_deg.to_radians() as f32);

        // Each link's frame: at its pivot at HOME, axes parallel to the world's.
        let pivots = [v(0.0, 0.0, 0.0), v(0.0, 0.0, d1), v(0.0, 0.0, d1 + d2), v(d3, 0.0, d1 + d2)];
        let mut body = |pivot: Vector, fixed: bool| {
            let builder = if fixed { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            world.insert_body(builder.translation(pivot).can_sleep(false))
        };
        let base = body(Vector::ZERO, true);
        let turntable = body(pivots[0], false);
        let upper_arm = body(pivots[1], false);
        let elbow = body(pivots[2], false);
        let forearm = body(pivots[2], false);
        let tool = body(pivots[3], false);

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
        let tcp_local = v(g.tool_dx_mm / 1000.0, 0.0, g.tool_dz_mm / 1000.0);
        // The electromagnet: its mass at the magnet's face, its body and bracket colliders that
        // the parts touch.
        let magnet = MassProperties::new(tcp_local, (robot.magnet.mass_g / 1000.0) as f32, Vector::ZERO);
        world.bodies[tool].set_additional_mass_properties(magnet, true);
        let shapes = armc_cell::arm::ArmShapes::new(robot, &model)?;
        for c in super::magnet::colliders(&shapes, &robot.magnet, PARTS) {
            world.insert_collider(c, Some(tool));
        }

        // The chain: revolute joints with the description's limits, around HOME.
        let minus_y = Vector::new(0.0, -1.0, 0.0);
        let rad = |deg: f64| deg.to_radians() as f32;
        let l = &robot.limits;
        let revolute =
            |anchor: Vector| RevoluteJointBuilder::new(minus_y).local_anchor1(anchor).local_anchor2(Vector::ZERO);
        let j1 = RevoluteJointBuilder::new(Vector::Z)
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::ZERO)
            .limits([rad(l.j1_deg[0] - 2.0), rad(l.j1_deg[1] + 2.0)]);
        let j2 = revolute(v(0.0, 0.0, d1)).limits([rad(l.j2_deg[0] - home[1] - 2.0), rad(l.j2_deg[1] - home[1] + 2.0)]);
        let parallel = revolute(v(0.0, 0.0, d2));
        let phi_home = home[1] + home[2];
        let phi =
            revolute(Vector::ZERO).limits([rad(l.phi_deg[0] - phi_home - 2.0), rad(l.phi_deg[1] - phi_home + 2.0)]);
        let level = revolute(v(d3, 0.0, 0.0));
        let err = || "cannot join the arm's links".to_string();
        let h1 = world.insert_multibody_joint(base, turntable, j1).ok_or_else(err)?;
        let h2 = world.insert_multibody_joint(turntable, upper_arm, j2).ok_or_else(err)?;
        let he = world.insert_multibody_joint(upper_arm, elbow, parallel).ok_or_else(err)?;
        let h3 = world.insert_multibody_joint(elbow, forearm, phi).ok_or_else(err)?;
        let ht = world.insert_multibody_joint(forearm, tool, level).ok_or_else(err)?;
        let reflected = [0, 1, 2].map(|k| robot.motor.inertia_kg_m2 * robot.motor.gear_ratio[k].powi(2));
        constrain(&mut world, [h1, h2, he, h3, ht], reflected).ok_or_else(err)?;
        Ok(Arm {
            world,
            base,
            turntable,
            upper_arm,
            forearm,
            tool,
            motors: MotorModel::from_description(&robot.motor),
            gear: robot.motor.gear_ratio,
            tcp_local,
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

    /// How far the tool is from level: its angle to the turntable about the joints' axis (degrees;
    /// the parallelogram makes it 0).
    pub fn tool_tilt_deg(&self) -> f64 {
        let x = self.rot(self.turntable).inverse() * (self.rot(self.tool) * Vector::X);
        (x.z as f64).atan2(x.x as f64).to_degrees()
    }

    /// Where the magnet is: the tool, the TCP in its frame, and the arm's bodies.
    pub fn magnet_mount(&self) -> super::magnet::Mount {
        super::magnet::Mount {
            tool: self.tool,
            tcp_local: self.tcp_local,
            own_bodies: vec![self.base, self.turntable, self.upper_arm, self.forearm, self.tool],
        }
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
        out
    }

    pub fn step(&mut self) {
        self.world.step();
    }
}

/// The multibody's joints (j1, j2, the elbow, φ, the tool): no damping but the motors' own, the
/// motors' reflected inertia as the armature of j1, j2 and φ, and the parallelograms as couplings
/// (elbow = −j2, tool = −φ: every joint is 0 at HOME).
fn constrain(world: &mut PhysicsWorld, joints: [MultibodyJointHandle; 5], reflected: [f64; 3]) -> Option<()> {
    let mut link = [0usize; 5];
    for (k, h) in joints.iter().enumerate() {
        link[k] = world.multibody_joints.get(*h)?.1;
    }
    let (mb, _) = world.multibody_joints.get_mut(joints[0])?;
    // The fixed base's root resolves to no degree of freedom here, so the indices are final.
    mb.forward_kinematics(&world.bodies, false);
    mb.damping_mut().fill(0.0);
    for (k, driven) in [(0, Some(0)), (1, Some(1)), (2, None), (3, Some(2)), (4, None)] {
        let dof = mb.link(link[k])?.assembly_id();
        *mb.armature_mut().get_mut(dof)? = driven.map_or(0.0, |m| reflected[m]) as f32;
    }
    // A revolute joint's free axis is its local x (spatial coordinate 3).
    let couple = |a: usize, b: usize| MultibodyDofCoupling {
        link1: link[a],
        dof1: 0,
        axis1: 3,
        link2: link[b],
        dof2: 0,
        axis2: 3,
        coeff: -1.0,
        offset: 0.0,
    };
    mb.add_dof_coupling(couple(1, 2));
    mb.add_dof_coupling(couple(3, 4));
    Some(())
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
