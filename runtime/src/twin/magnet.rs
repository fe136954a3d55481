//! The electromagnet: a force, not a weld.
//!
//! The face is a square (`[magnet] face_mm`) at the TCP, facing down the tool's −z. While the
//! magnet is on and holds nothing, a box the size of the face is cast from inside the tool along
//! that direction, `reach_mm` beyond the face: the first thing it meets is the only candidate, so
//! the magnet never pulls through another part, a fixture or the table. If that first thing is a
//! steel part at a gap `g`, the part is pulled toward the face (at its centre of mass, the tool
//! feeling the reaction) with
//!
//! ```text
//! F = holding_force_n · overlap / (1 + g / falloff_mm)²
//! ```
//!
//! where `overlap` is the share of the face over the part's top, so a part 9 mm off a 20 mm face
//! feels 55 % of the pull. The part rises if `F` beats its weight and whatever holds it down, and
//! comes to the face: a part switched on under from a few millimetres away jumps up to it.
//!
//! On the face (gap within a tenth of `falloff_mm`; a part that rose that last bit is set on the
//! face) the part is held where it touched it — a magnet does not centre a part — by a joint that
//! is as strong as the magnet and no stronger:
//! - along the face's normal a one-sided stop (the face) and a stiff spring toward it whose force
//!   is capped at the contact pull `F(0)`: a motion (or a weight) that asks for more pulls the
//!   part off the face; once it is more than half `falloff_mm` away the joint is gone and the
//!   force law above takes over again — the part falls, unless the pull catches it;
//! - along the face, friction: a stiff spring holds the part's place on the face with a force
//!   capped at `friction · (F(0) − weight)` (the weight taken as if the face were level); a swing
//!   or a stop that asks for more stretches it past that cap, and the place moves: the part slid
//!   (slipped), and sticks again where it is once the motion asks for less;
//! - its orientation is locked (the face is flat and wide enough not to let it tip).

use super::arm::Arm;
use armc_robot::description::Magnet as MagnetNumbers;
use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;
use std::collections::HashMap;

/// A part of the scene as the twin built it.
#[derive(Clone, Debug)]
pub struct PartBody {
    pub name: String,
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub half_mm: [f64; 3],
    pub start_mm: [f64; 3],
    /// Steel: the magnet pulls it.
    pub magnetic: bool,
    pub mass_kg: f64,
}

/// What the magnet did, for the incident watch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    /// Switched on or off.
    Switched { on: bool },
    /// A part came onto the face.
    Picked { part: usize },
    /// A part left the face while the magnet was on (pulled off by the motion or its weight).
    Fell { part: usize },
    /// The magnet let go of a part it held (switched off).
    Released { part: usize },
}

struct Hold {
    part: usize,
    joint: ImpulseJointHandle,
    /// The part's pose in the tool's frame when it came onto the face.
    at_pick: Pose,
    /// Where friction holds it on the face now, from there (m, along the tool's x and y).
    anchor: [f32; 2],
    /// How far the friction spring stretches at the grip (m), its stiffness and damping.
    stretch_m: f32,
    stiffness: f32,
    damping: f32,
}

pub struct Magnet {
    numbers: MagnetNumbers,
    on: bool,
    hold: Option<Hold>,
    /// The part pulled during the last step (not yet on the face), if any.
    pulled: Option<usize>,
    /// The bodies the magnet pushed a force on last step: their forces are reset before the next.
    forced: Vec<RigidBodyHandle>,
    arm_bodies: [RigidBodyHandle; 5],
    part_of: HashMap<ColliderHandle, usize>,
    events: Vec<(f64, Event)>,
}

fn metres(mm: f64) -> f32 {
    (mm / 1000.0) as f32
}

/// The part of `[−a, a]` covered by `[x − b, x + b]`, as a length.
fn overlap_1d(x: f64, a: f64, b: f64) -> f64 {
    ((x + b).min(a) - (x - b).max(-a)).max(0.0)
}

impl Magnet {
    pub fn new(numbers: MagnetNumbers, arm: &Arm, parts: &[PartBody]) -> Magnet {
        Magnet {
            numbers,
            on: false,
            hold: None,
            pulled: None,
            forced: Vec::new(),
            arm_bodies: [arm.base, arm.turntable, arm.upper_arm, arm.forearm, arm.tool],
            part_of: parts.iter().enumerate().map(|(i, p)| (p.collider, i)).collect(),
            events: Vec::new(),
        }
    }

    /// The pull on a part at a gap (mm) covering a share `overlap` of the face (N).
    pub fn pull_n(&self, gap_mm: f64, overlap: f64) -> f64 {
        if gap_mm > self.numbers.reach_mm {
            return 0.0;
        }
        self.numbers.holding_force_n * overlap / (1.0 + gap_mm.max(0.0) / self.numbers.falloff_mm).powi(2)
    }

    /// The largest gap (mm) from which the magnet lifts a part of `mass_kg` covering its whole
    /// face, by the pull law above (the description's `Magnet::lift_gap_mm`, which `check` uses
    /// too); None if it cannot lift it even in contact.
    pub fn lift_gap_mm(&self, mass_kg: f64) -> Option<f64> {
        self.numbers.lift_gap_mm(mass_kg)
    }

    pub fn is_on(&self) -> bool {
        self.on
    }

    /// The part on the face, if any.
    pub fn held(&self) -> Option<usize> {
        self.hold.as_ref().map(|h| h.part)
    }

    /// The part being pulled toward the face (not on it yet), if any.
    pub fn pulled(&self) -> Option<usize> {
        self.pulled
    }

    /// How far (mm) the held part has slid along the face since it came onto it.
    pub fn slid_mm(&self, arm: &Arm, parts: &[PartBody]) -> Option<f64> {
        let h = self.hold.as_ref()?;
        let now = arm.world.bodies[arm.tool].position().inverse() * *arm.world.bodies[parts[h.part].body].position();
        let d = now.translation - h.at_pick.translation;
        Some((d.x as f64).hypot(d.y as f64) * 1000.0)
    }

    /// What happened since the last call.
    pub fn take_events(&mut self) -> Vec<(f64, Event)> {
        std::mem::take(&mut self.events)
    }

    /// Switches the magnet at time `t`; off lets go of the part it holds.
    pub fn switch(&mut self, on: bool, arm: &mut Arm, t: f64) {
        if on == self.on {
            return;
        }
        self.on = on;
        self.events.push((t, Event::Switched { on }));
        if !on {
            if let Some(h) = self.hold.take() {
                arm.world.remove_impulse_joint(h.joint);
                self.events.push((t, Event::Released { part: h.part }));
            }
        }
    }

    /// Before a physics step at time `t`: the magnet's force on the part in front of it, or the
    /// watch over the part it holds.
    pub fn step(&mut self, arm: &mut Arm, parts: &[PartBody], t: f64) {
        for h in self.forced.drain(..) {
            if let Some(b) = arm.world.bodies.get_mut(h) {
                b.reset_forces(false);
            }
        }
        self.pulled = None;
        if !self.on {
            return;
        }
        let tool_pose = *arm.world.bodies[arm.tool].position();
        let tcp = arm.tcp_mm().map(metres);
        let face = Vector::new(tcp[0], tcp[1], tcp[2]);
        let down = tool_pose.rotation * Vector::new(0.0, 0.0, -1.0);
        if let Some(h) = &self.hold {
            let part = &parts[h.part];
            let now = tool_pose.inverse() * *arm.world.bodies[part.body].position();
            let off_face_mm = (h.at_pick.translation.z - now.translation.z) as f64 * 1000.0;
            if off_face_mm > self.numbers.falloff_mm / 2.0 {
                let (part, joint) = (h.part, h.joint);
                arm.world.remove_impulse_joint(joint);
                self.hold = None;
                self.events.push((t, Event::Fell { part }));
            } else {
                // Friction: the spring holding the part's place on the face stretches at most as
                // far as its force is capped (the grip); beyond, the place itself moves — it slid.
                let d = now.translation - h.at_pick.translation;
                let (dx, dy) = (d.x - h.anchor[0], d.y - h.anchor[1]);
                let stretch = dx.hypot(dy);
                if stretch > h.stretch_m {
                    let k = 1.0 - h.stretch_m / stretch;
                    let h = self.hold.as_mut().expect("held");
                    h.anchor = [h.anchor[0] + dx * k, h.anchor[1] + dy * k];
                    if let Some(j) = arm.world.impulse_joints.get_mut(h.joint, true) {
                        for (axis, target) in [(JointAxis::LinX, h.anchor[0]), (JointAxis::LinY, h.anchor[1])] {
                            j.data.set_motor_position(axis, target, h.stiffness, h.damping);
                        }
                    }
                }
                return;
            }
        }
        // The first thing in front of the face.
        let back_mm = 5.0;
        let half = metres(self.numbers.face_mm / 2.0);
        let shape = Cuboid::new(Vector::new(half, half, metres(0.05)));
        let start = Pose::from_parts(face - down * metres(back_mm), tool_pose.rotation);
        let arm_bodies = self.arm_bodies;
        let not_the_arm = move |_: ColliderHandle, c: &Collider| c.parent().is_none_or(|b| !arm_bodies.contains(&b));
        let filter = QueryFilter::default().exclude_sensors().predicate(&not_the_arm);
        let options = ShapeCastOptions::with_max_time_of_impact(metres(back_mm + self.numbers.reach_mm));
        let Some((hit, cast)) = arm.world.cast_shape(&start, down, &shape, options, filter) else { return };
        let Some(&i) = self.part_of.get(&hit) else { return };
        if !parts[i].magnetic {
            return;
        }
        let gap_mm = cast.time_of_impact as f64 * 1000.0 - back_mm;
        let part = &parts[i];
        let part_pose = *arm.world.bodies[part.body].position();
        // The face's centre in the part's frame: how much of the face is over the part's top.
        let c = part_pose.inverse().transform_point(face);
        let a = self.numbers.face_mm / 2.0;
        let overlap = overlap_1d(c.x as f64 * 1000.0, a, part.half_mm[0])
            * overlap_1d(c.y as f64 * 1000.0, a, part.half_mm[1])
            / (4.0 * a * a);
        if overlap <= 0.0 {
            return;
        }
        if gap_mm <= self.numbers.falloff_mm / 10.0 {
            self.attach(arm, parts, i, gap_mm, down, overlap, t);
            return;
        }
        let f = down * -(self.pull_n(gap_mm, overlap) as f32);
        let b = &mut arm.world.bodies[part.body];
        b.add_force(f, true);
        arm.world.bodies[arm.tool].add_force_at_point(-f, face, true);
        self.forced.extend([part.body, arm.tool]);
        self.pulled = Some(i);
    }

    #[allow(clippy::too_many_arguments)]
    fn attach(&mut self, arm: &mut Arm, parts: &[PartBody], i: usize, gap_mm: f64, down: Vector, overlap: f64, t: f64) {
        let part = &parts[i];
        let tool_pose = *arm.world.bodies[arm.tool].position();
        let tcp = arm.tcp_mm().map(metres);
        let face = Vector::new(tcp[0], tcp[1], tcp[2]);
        {
            // The last fraction of a millimetre: set it on the face, moving with the tool.
            let b = &mut arm.world.bodies[part.body];
            if gap_mm > 0.0 {
                let p = *b.position();
                b.set_position(Pose::from_parts(p.translation - down * metres(gap_mm), p.rotation), true);
            }
        }
        let v = arm.world.bodies[arm.tool].velocity_at_point(face);
        arm.world.bodies[part.body].set_linvel(v, true);
        let part_pose = *arm.world.bodies[part.body].position();
        let face_local = tool_pose.inverse() * Pose::from_translation(face);
        let frame2 = part_pose.inverse() * tool_pose * face_local;
        let contact = self.pull_n(0.0, overlap);
        let weight = part.mass_kg * 9.81;
        let grip = (self.numbers.friction * (contact - weight)).max(0.0);
        // The spring toward the face: about 0.1 mm of sag under the full pull.
        let stiffness = contact / 1.0e-4;
        let damping = 2.0 * (stiffness * part.mass_kg).sqrt();
        let joint = GenericJointBuilder::new(JointAxesMask::ANG_AXES)
            .local_frame1(face_local)
            .local_frame2(frame2)
            .limits(JointAxis::LinZ, [-1.0, 0.0])
            .motor_model(JointAxis::LinZ, MotorModel::ForceBased)
            .motor_position(JointAxis::LinZ, 0.0, stiffness as f32, damping as f32)
            .motor_max_force(JointAxis::LinZ, contact as f32)
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_position(JointAxis::LinX, 0.0, stiffness as f32, damping as f32)
            .motor_max_force(JointAxis::LinX, grip as f32)
            .motor_model(JointAxis::LinY, MotorModel::ForceBased)
            .motor_position(JointAxis::LinY, 0.0, stiffness as f32, damping as f32)
            .motor_max_force(JointAxis::LinY, grip as f32)
            .build();
        let handle = arm.world.insert_impulse_joint(arm.tool, part.body, joint);
        self.hold = Some(Hold {
            part: i,
            joint: handle,
            at_pick: tool_pose.inverse() * part_pose,
            anchor: [0.0; 2],
            stretch_m: (grip / stiffness) as f32,
            stiffness: stiffness as f32,
            damping: damping as f32,
        });
        self.events.push((t, Event::Picked { part: i }));
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_face_covers_what_it_overlaps() {
        use super::overlap_1d;
        assert_eq!(overlap_1d(0.0, 10.0, 10.0), 20.0);
        assert_eq!(overlap_1d(9.0, 10.0, 10.0), 11.0);
        assert_eq!(overlap_1d(25.0, 10.0, 10.0), 0.0);
        assert_eq!(overlap_1d(0.0, 10.0, 5.0), 10.0);
    }
}
