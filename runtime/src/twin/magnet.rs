//! The electromagnet: a force and a face, not a weld.
//!
//! The magnet's body and its bracket are colliders of the tool (the same shapes `armc check`
//! sweeps, `armc_cell::arm`), and they touch the parts: a part pressed against the face pushes
//! back, and a part hangs from the face on its contacts. The face is a square (`[magnet]
//! face_mm`) at the TCP, facing down the tool's −z. While the magnet is on, a box the size of the
//! face is cast from inside the tool along that direction, `reach_mm` beyond the face: the first
//! thing it meets is the only candidate, so the magnet never pulls through another part, a
//! fixture or the table. If that first thing is a steel part at a gap `g`, the part is pulled
//! toward the face (at its centre of mass, the tool feeling the reaction) with
//!
//! ```text
//! F = holding_force_n · overlap / (1 + g / falloff_mm)²
//! ```
//!
//! where `overlap` is the share of the face over the part's top, so a part 9 mm off a 20 mm face
//! feels 55 % of the pull. Nothing else holds a part: on the face it stays while the pull beats
//! its weight and what the motion asks (`F(0) > m·(g + a)`, the face's contact pushing back with
//! the rest), and its contact's friction (`friction`) holds it along the face up to
//! `friction · (F(0) − m·g)`; beyond, it slides, or comes off — and a millimetre below the face
//! the pull is a quarter, so a part pulled off falls unless it is light enough to be caught.
//! A part is on the face while its gap is under a quarter of `falloff_mm`, and has left it when
//! the gap passes half of it.

use armc_cell::arm::{ArmShapes, Link};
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
    /// A part left the face while the magnet was on (pulled off by the motion or its weight);
    /// `pull_n` is what the magnet held it with on the face.
    Fell { part: usize, pull_n: f64 },
    /// The magnet let go of a part it held (switched off).
    Released { part: usize },
}

/// Where the magnet is: the body that carries it, its face's centre in that body's frame, and
/// the bodies its cast looks through (the arm's own).
#[derive(Clone, Debug)]
pub struct Mount {
    pub tool: RigidBodyHandle,
    /// The face's centre (the TCP) in the tool's frame (m).
    pub tcp_local: Vector,
    pub own_bodies: Vec<RigidBodyHandle>,
}

/// The face's casts and rays start this far inside the magnet, so that a part pressed into the
/// face still measures (a negative gap) (mm).
const BACK_MM: f64 = 5.0;

/// The collision group of the magnet's colliders: they touch the parts, nothing else.
pub const GROUP: Group = Group::GROUP_4;

/// The magnet's colliders, in the tool's frame: its body and bracket as [`ArmShapes`] has them
/// (the body a cylinder as wide as the face, four boxes), touching parts only, with the face's
/// friction (the lower of it and a part's), weightless (the tool carries the magnet's mass).
pub fn colliders(shapes: &ArmShapes, numbers: &MagnetNumbers, parts: Group) -> Vec<Collider> {
    shapes
        .pieces
        .iter()
        .filter(|p| p.link == Link::Magnet)
        .map(|p| (p.shape.clone(), p.local))
        .map(|(shape, local)| {
            ColliderBuilder::new(shape)
                .position(local)
                .density(0.0)
                .friction(numbers.friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(InteractionGroups::new(GROUP, parts, InteractionTestMode::And))
                .build()
        })
        .collect()
}

/// The steel part first in front of the face: its index, its gap (mm, negative if pressed into
/// the face), the share of the face over it, and the middle of that patch brought down to the
/// part's centre (world, m).
#[derive(Clone, Copy)]
struct Front {
    part: usize,
    gap_mm: f64,
    overlap: f64,
    centre: Vector,
}

struct Hold {
    part: usize,
    /// The share of the face over it when it came onto the face.
    overlap: f64,
    /// The part's pose in the tool's frame when it came onto the face.
    at_pick: Pose,
}

pub struct Magnet {
    numbers: MagnetNumbers,
    mount: Mount,
    on: bool,
    hold: Option<Hold>,
    /// The part pulled during the last step (not on the face), if any.
    pulled: Option<usize>,
    /// The bodies the magnet pushed a force on last step: their forces are reset before the next.
    forced: Vec<RigidBodyHandle>,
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
    pub fn new(numbers: MagnetNumbers, mount: Mount, parts: &[PartBody]) -> Magnet {
        Magnet {
            numbers,
            mount,
            on: false,
            hold: None,
            pulled: None,
            forced: Vec::new(),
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
    pub fn slid_mm(&self, world: &PhysicsWorld, parts: &[PartBody]) -> Option<f64> {
        let h = self.hold.as_ref()?;
        let now = world.bodies[self.mount.tool].position().inverse() * *world.bodies[parts[h.part].body].position();
        let d = now.translation - h.at_pick.translation;
        Some((d.x as f64).hypot(d.y as f64) * 1000.0)
    }

    /// What happened since the last call.
    pub fn take_events(&mut self) -> Vec<(f64, Event)> {
        std::mem::take(&mut self.events)
    }

    /// Switches the magnet at time `t`; off lets go of the part it holds.
    pub fn switch(&mut self, on: bool, t: f64) {
        if on == self.on {
            return;
        }
        self.on = on;
        self.events.push((t, Event::Switched { on }));
        if !on {
            if let Some(h) = self.hold.take() {
                self.events.push((t, Event::Released { part: h.part }));
            }
        }
    }

    /// Before a physics step at time `t`: the magnet's pull on the part in front of it, and
    /// whether that part is on the face.
    pub fn step(&mut self, world: &mut PhysicsWorld, parts: &[PartBody], t: f64) {
        for h in self.forced.drain(..) {
            if let Some(b) = world.bodies.get_mut(h) {
                // (The motors drive the arm's links other than the tool: nothing else's lost.)
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        self.pulled = None;
        if !self.on {
            return;
        }
        let tool = self.mount.tool;
        let tool_pose = *world.bodies[tool].position();
        let face = tool_pose.transform_point(self.mount.tcp_local);
        let down = tool_pose.rotation * Vector::new(0.0, 0.0, -1.0);
        // The part on the face is measured where it is (parry's cast, box against box, now and
        // then misses a part touching the face); otherwise the first thing in front of it.
        let front = match &self.hold {
            Some(h) => self.measure(world, parts, h.part, face, down, None),
            None => self.in_front(world, parts, tool_pose, face, down),
        };
        // The held part has left the face: pulled off, slid off, or something came between.
        if let Some(h) = &self.hold {
            let gone = match front {
                Some(f) => f.part != h.part || f.gap_mm > self.numbers.falloff_mm / 2.0,
                None => true,
            };
            if gone {
                let (part, pull_n) = (h.part, self.pull_n(0.0, h.overlap));
                self.hold = None;
                self.events.push((t, Event::Fell { part, pull_n }));
            }
        }
        let Some(Front { part: i, gap_mm, overlap, centre }) = front else { return };
        let f = down * -(self.pull_n(gap_mm, overlap) as f32);
        // At the part's centre of mass, turning it as a pull at the middle of the patch would
        // (the patch's offset along the part's top only: a pull at the top itself makes the
        // solver's hanging part jitter).
        let body = &mut world.bodies[parts[i].body];
        let lever = centre - body.center_of_mass();
        body.add_force(f, true);
        body.add_torque(lever.cross(f), true);
        world.bodies[tool].add_force_at_point(-f, face, true);
        self.forced.extend([parts[i].body, tool]);
        if self.hold.is_none() && gap_mm <= self.numbers.falloff_mm / 4.0 {
            let at_pick = tool_pose.inverse() * *world.bodies[parts[i].body].position();
            self.hold = Some(Hold { part: i, overlap, at_pick });
            self.events.push((t, Event::Picked { part: i }));
        }
        if self.hold.is_none() {
            self.pulled = Some(i);
        }
    }

    /// The steel part first in front of the face, if the face is over it.
    fn in_front(
        &self,
        world: &PhysicsWorld,
        parts: &[PartBody],
        tool_pose: Pose,
        face: Vector,
        down: Vector,
    ) -> Option<Front> {
        // A box of the face's size, its bottom `back_mm` inside the magnet: a thick one (parry's
        // cast of a sheet a tenth of a millimetre thin can miss a face by millimetres).
        let (back_mm, half_z_mm) = (BACK_MM, 2.0);
        let half = metres(self.numbers.face_mm / 2.0);
        let shape = Cuboid::new(Vector::new(half, half, metres(half_z_mm)));
        let start = Pose::from_parts(face - down * metres(back_mm + half_z_mm), tool_pose.rotation);
        let own = &self.mount.own_bodies;
        let not_the_arm = |_: ColliderHandle, c: &Collider| c.parent().is_none_or(|b| !own.contains(&b));
        let filter = QueryFilter::default().exclude_sensors().predicate(&not_the_arm);
        let options = ShapeCastOptions::with_max_time_of_impact(metres(back_mm + self.numbers.reach_mm));
        let (hit, cast) = world.cast_shape(&start, down, &shape, options, filter)?;
        let &i = self.part_of.get(&hit)?;
        self.measure(world, parts, i, face, down, Some(cast.time_of_impact as f64 * 1000.0 - back_mm))
    }

    /// Part `i` in front of the face, if the face is over it and it is steel: the share of the
    /// face over it and its gap, measured by rays (`cast_gap_mm` if none meets it).
    fn measure(
        &self,
        world: &PhysicsWorld,
        parts: &[PartBody],
        i: usize,
        face: Vector,
        down: Vector,
        cast_gap_mm: Option<f64>,
    ) -> Option<Front> {
        let back_mm = BACK_MM;
        let part = &parts[i];
        if !part.magnetic {
            return None;
        }
        // The face's centre in the part's frame: how much of the face is over the part's top, and
        // the middle of that patch, where the pull acts.
        let pose = *world.bodies[part.body].position();
        let c = pose.inverse().transform_point(face);
        let a = self.numbers.face_mm / 2.0;
        let [hx, hy, _] = part.half_mm;
        let (cx, cy) = (c.x as f64 * 1000.0, c.y as f64 * 1000.0);
        let overlap = overlap_1d(cx, a, hx) * overlap_1d(cy, a, hy) / (4.0 * a * a);
        if overlap <= 0.0 {
            return None;
        }
        let (x0, x1) = ((cx - a).max(-hx), (cx + a).min(hx));
        let (y0, y1) = ((cy - a).max(-hy), (cy + a).min(hy));
        let centre = pose.transform_point(Vector::new(metres((x0 + x1) / 2.0), metres((y0 + y1) / 2.0), 0.0));
        // The gap, measured by rays (exact on a box, where a cast between two boxes can be off by
        // millimetres near contact) from the face down to the part, at the patch's middle and
        // near its corners.
        let shape = world.colliders[part.collider].shape();
        let dir = pose.rotation.inverse() * down;
        let back = metres(back_mm);
        let inset = |lo: f64, hi: f64| (lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo));
        let ((xa, xb), (ya, yb)) = (inset(x0, x1), inset(y0, y1));
        let mid = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let gap_mm = [mid, (xa, ya), (xa, yb), (xb, ya), (xb, yb)]
            .into_iter()
            .filter_map(|(x, y)| {
                // Where the face is over (x, y) of the part's frame: the face's plane through c.
                let on_face = Vector::new(metres(x), metres(y), c.z);
                let along = (on_face - c).dot(dir);
                let origin = on_face - dir * (along + back);
                shape.cast_local_ray(&Ray::new(origin, dir), metres(back_mm + self.numbers.reach_mm), true)
            })
            .map(|toi| toi as f64 * 1000.0 - back_mm)
            .reduce(f64::min)
            .or(cast_gap_mm)?;
        Some(Front { part: i, gap_mm, overlap, centre })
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
