//! The arm and the part it carries against a cell, at one instant: the one test that
//! `armc check`'s sweep ([`crate::sweep`]) and the twin's collision detection share.
//!
//! The cell's objects are the table, the fixtures and the parts (their poses can move: a part
//! placed, or pushed on the twin). The arm is given as the poses of its four moving links
//! ([`ArmShapes::link_poses`] for planned joints, or the twin's bodies); the carried part as its
//! pose. A pair closer than the clearance is a hit, unless the rules allow it: the magnet
//! touching a part from above, or the carried part resting on something from above — no deeper
//! than the magnet's reach.

use crate::arm::{ArmShapes, Link, Piece};
use crate::scene::Scene;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Vector};
use parry3d::query;
use parry3d::shape::SharedShape;

/// What a pair may do without being a hit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rules {
    /// The distance to keep (m): 0 on the twin (contact), the scene's clearance in check.
    pub clearance: f32,
    /// How deep an allowed touch may go (m): the magnet's reach.
    pub reach: f32,
    /// The magnet may touch this part from above (`Some(None)`: any part).
    pub magnet_may_touch: Option<Option<usize>>,
    /// The carried part may rest on what is under it.
    pub support: bool,
}

/// What hit what.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// "the forearm (solid 'elbow')", "the magnet", "the carried part 'cube 1'".
    pub subject: String,
    /// The link that hit, or `None` for the carried part.
    pub link: Option<Link>,
    /// "fixture 'feeder'", "the table", "part 'cube 2'".
    pub object: String,
    /// The part hit, if it is one (an index into the scene's parts).
    pub part: Option<usize>,
    /// How far apart they are (m): negative when one is inside the other.
    pub distance: f32,
}

pub struct Object {
    pub describe: String,
    pub shape: SharedShape,
    pub pose: Pose,
    /// A part (index into the scene's parts), or a fixture.
    pub part: Option<usize>,
    aabb: Aabb,
}

/// The cell's objects: the table and fixtures first, then the parts in the scene's order.
pub struct Probe {
    pub objects: Vec<Object>,
    first_part: usize,
}

impl Probe {
    pub fn new(scene: &Scene) -> Probe {
        let cuboid =
            |s: [f64; 3]| SharedShape::cuboid((s[0] / 2000.0) as f32, (s[1] / 2000.0) as f32, (s[2] / 2000.0) as f32);
        let at = |c: [f64; 3]| {
            Pose::from_translation(Vector::new((c[0] / 1000.0) as f32, (c[1] / 1000.0) as f32, (c[2] / 1000.0) as f32))
        };
        let mut objects = Vec::new();
        let fixed = scene.fixed();
        for (i, f) in fixed.iter().enumerate() {
            objects.push(Object::new(scene.solid_name(i, f), cuboid(f.size_mm), at(f.center_mm), None));
        }
        for (i, p) in scene.parts.iter().enumerate() {
            objects.push(Object::new(Scene::part_name(&p.name), cuboid(p.size_mm), at(p.center_mm), Some(i)));
        }
        Probe { objects, first_part: fixed.len() }
    }

    /// Part `i`'s object.
    pub fn part(&self, i: usize) -> Option<&Object> {
        self.objects.get(self.first_part + i)
    }

    /// Moves part `i`.
    pub fn set_part_pose(&mut self, i: usize, pose: Pose) {
        if let Some(o) = self.objects.get_mut(self.first_part + i) {
            o.pose = pose;
            o.aabb = o.shape.compute_aabb(&pose);
        }
    }

    /// The first pair closer than the clearance, apart from what the rules allow: the arm's
    /// pieces (at `links`) and the carried part (index and pose) against every other object.
    pub fn check(
        &self,
        arm: &ArmShapes,
        links: &[Pose; 4],
        carried: Option<(usize, Pose)>,
        rules: Rules,
    ) -> Option<Contact> {
        let carried_object = carried.map(|(p, _)| self.first_part + p);
        let pieces = arm.pieces.iter().map(|p| (Some(p), arm.pose_of(p, links)));
        let carried_pose = carried.filter(|(p, _)| self.part(*p).is_some()).map(|(_, pose)| (None, pose));
        for (piece, pose) in pieces.chain(carried_pose) {
            let shape: &SharedShape = match (piece, carried_object) {
                (Some(p), _) => &p.shape,
                (None, Some(o)) => &self.objects[o].shape,
                (None, None) => continue,
            };
            let tight = shape.compute_aabb(&pose);
            let aabb = tight.loosened(rules.clearance);
            for (i, o) in self.objects.iter().enumerate() {
                if Some(i) == carried_object || !aabb.intersects(&o.aabb) {
                    continue;
                }
                let carried = carried_object.map(|k| &self.objects[k]);
                if let Some(c) = self.pair(piece, carried, (shape, pose, &tight), o, rules) {
                    return Some(c);
                }
            }
        }
        None
    }

    /// One pair: a piece of the arm, or the carried part (`piece` is `None`, `carried` it).
    fn pair(
        &self,
        piece: Option<&Piece>,
        carried: Option<&Object>,
        (shape, pose, aabb): (&SharedShape, Pose, &Aabb),
        o: &Object,
        rules: Rules,
    ) -> Option<Contact> {
        let c = query::contact(&pose, shape.as_ref(), &o.pose, o.shape.as_ref(), rules.clearance).ok()??;
        if c.dist >= rules.clearance {
            return None;
        }
        // A touch from above: the lower face of the one no deeper than the reach under the top
        // of the other, its centre over it (the contact normal of two flat faces is not to be
        // trusted).
        let centre = aabb.center();
        let over =
            (o.aabb.mins.x..=o.aabb.maxs.x).contains(&centre.x) && (o.aabb.mins.y..=o.aabb.maxs.y).contains(&centre.y);
        let touch = c.dist >= -rules.reach && aabb.mins.z >= o.aabb.maxs.z - rules.reach && over;
        let allowed = match piece {
            Some(p) => {
                p.link == Link::Magnet
                    && !p.is_bracket()
                    && touch
                    && o.part.is_some()
                    && rules.magnet_may_touch.is_some_and(|m| m.is_none() || m == o.part)
            }
            None => rules.support && touch,
        };
        if allowed {
            return None;
        }
        let subject = match piece {
            Some(p) => p.describe(),
            None => match carried {
                Some(c) => format!("the carried {}", c.describe),
                None => "the carried part".into(),
            },
        };
        Some(Contact {
            subject,
            link: piece.map(|p| p.link),
            object: o.describe.clone(),
            part: o.part,
            distance: c.dist,
        })
    }
}

impl Object {
    fn new(describe: String, shape: SharedShape, pose: Pose, part: Option<usize>) -> Object {
        let aabb = shape.compute_aabb(&pose);
        Object { describe, shape, pose, part, aabb }
    }
}
