//! The collision sweep of a planned motion: the arm's shapes (and the part it carries) against
//! the scene's table, fixtures and standing parts, sampled densely along the plan — at most
//! [`STEP_MM`] of TCP travel and [`STEP_DEG`] of any joint between samples, as `armc check`
//! samples straight lines for E302.
//!
//! Picking and placing are contacts, not collisions: during the move that approaches a
//! `MAGNET ON` (and the rest up to it) the magnet may meet the part it is about to pick, and
//! during the move that leaves it the picked part may leave its support; during the move that
//! approaches a `MAGNET OFF` the carried part may meet the surface it is set on, and during the
//! move that leaves it the magnet may leave the part. Such a contact is a touch from above —
//! no deeper than the magnet's reach. The scene's clearance applies everywhere else.
//!
//! Which part is carried follows the magnet: switched on, it picks the part whose top face is
//! within the reach of its face and under it (the twin's rule); switched off, it leaves the
//! part where it is.

use crate::arm::{ArmShapes, Link, Piece};
use crate::scene::Scene;
use armc_robot::Joints;
use parry3d::bounding_volume::BoundingVolume;
use parry3d::math::{Pose, Vector};
use parry3d::query;
use parry3d::shape::SharedShape;

/// At most this much TCP travel between two samples (mm).
pub const STEP_MM: f64 = 0.5;
/// At most this much of any joint between two samples (degrees).
pub const STEP_DEG: f64 = 0.5;
/// A support contact pushes the carried part up: its normal is at most ~35° from vertical.
const SUPPORT_NORMAL_Z: f32 = 0.8;

/// One statement of the plan, in time order, as the sweep needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub t_start: f64,
    /// Whether the arm moves during it (MOVJ, MOVL, MOVC).
    pub moves: bool,
    /// `Some(on)` for a MAGNET statement.
    pub magnet: Option<bool>,
}

/// What hit what, and when.
#[derive(Clone, Debug, PartialEq)]
pub struct Hit {
    /// The statement running: an index into the steps.
    pub step: usize,
    /// Program time (s).
    pub t: f64,
    /// "the forearm (solid 'elbow')", "the magnet", "the carried part 'cube 1'".
    pub subject: String,
    /// "fixture 'feeder'", "the table", "part 'cube 2'".
    pub object: String,
    /// How far apart they are (mm): negative when one is inside the other.
    pub distance_mm: f64,
    /// The clearance they had to keep (mm).
    pub clearance_mm: f64,
}

impl Hit {
    /// "the tool (solid 'trialink_front') goes 8.0 mm into fixture 'feeder'", or "… comes
    /// within 0.8 mm of part 'cube 2' (the clearance is 2 mm)".
    pub fn describe(&self) -> String {
        if self.distance_mm < 0.0 {
            format!("{} goes {:.1} mm into {}", self.subject, -self.distance_mm, self.object)
        } else {
            format!(
                "{} comes within {:.1} mm of {} (the scene's clearance is {} mm)",
                self.subject,
                self.distance_mm,
                self.object,
                armc_robot::fmt::number(self.clearance_mm)
            )
        }
    }
}

/// The plan as the sweep samples it: its statements, its length and its joints at any time.
pub struct Timeline<'a> {
    pub steps: &'a [Step],
    pub duration: f64,
    pub joints_at: &'a dyn Fn(f64) -> Joints,
}

struct Object {
    describe: String,
    shape: SharedShape,
    pose: Pose,
    /// A part (index into the scene's parts), or a fixture.
    part: Option<usize>,
    half_z: f32,
    half_xy: f32,
}

/// A magnet statement's effect: which part it picked or released.
#[derive(Clone, Copy, Debug)]
struct Event {
    step: usize,
    on: bool,
    part: Option<usize>,
}

struct World<'a> {
    arm: &'a ArmShapes,
    objects: Vec<Object>,
    /// The carried part and its pose in the tool's frame.
    carried: Option<(usize, Pose)>,
    reach: f32,
}

fn mm(v: f32) -> f64 {
    v as f64 * 1000.0
}

impl World<'_> {
    fn new<'a>(arm: &'a ArmShapes, scene: &Scene, reach_mm: f64) -> World<'a> {
        let cuboid =
            |s: [f64; 3]| SharedShape::cuboid((s[0] / 2000.0) as f32, (s[1] / 2000.0) as f32, (s[2] / 2000.0) as f32);
        let at = |c: [f64; 3]| {
            Pose::from_translation(Vector::new((c[0] / 1000.0) as f32, (c[1] / 1000.0) as f32, (c[2] / 1000.0) as f32))
        };
        let mut objects = Vec::new();
        for f in scene.fixed() {
            let describe = if scene.table.is_some() && objects.is_empty() {
                "the table".into()
            } else {
                format!("fixture '{}'", f.name)
            };
            objects.push(Object {
                describe,
                shape: cuboid(f.size_mm),
                pose: at(f.center_mm),
                part: None,
                half_z: 0.0,
                half_xy: 0.0,
            });
        }
        for (i, p) in scene.parts.iter().enumerate() {
            objects.push(Object {
                describe: format!("part '{}'", p.name),
                shape: cuboid(p.size_mm),
                pose: at(p.center_mm),
                part: Some(i),
                half_z: (p.size_mm[2] / 2000.0) as f32,
                half_xy: (p.size_mm[0].max(p.size_mm[1]) / 2000.0) as f32,
            });
        }
        World { arm, objects, carried: None, reach: (reach_mm / 1000.0) as f32 }
    }

    fn object_of_part(&self, part: usize) -> Option<usize> {
        self.objects.iter().position(|o| o.part == Some(part))
    }

    /// Switches the magnet at joints `q`: the part it picks or releases.
    fn magnet(&mut self, on: bool, q: Joints) -> Option<usize> {
        let links = self.arm.link_poses(q);
        if !on {
            let (part, local) = self.carried.take()?;
            let o = self.object_of_part(part)?;
            self.objects[o].pose = links[3] * local;
            return Some(part);
        }
        if self.carried.is_some() {
            return None;
        }
        let face = self.arm.tcp(&links);
        let carried = self.carried.map(|c| c.0);
        let (_, o) = self
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.part.is_some() && o.part != carried)
            .filter_map(|(i, o)| {
                let c = o.pose.translation;
                let gap = (face.z - (c.z + o.half_z)).abs();
                let off = (c.x - face.x).hypot(c.y - face.y);
                (gap <= self.reach && off <= o.half_xy).then_some((gap + off, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let part = self.objects[o].part?;
        self.carried = Some((part, links[3].inverse() * self.objects[o].pose));
        Some(part)
    }
}

/// Which contacts are allowed at a step: the magnet with a part, the carried part with what is
/// under it.
#[derive(Clone, Copy, Debug, Default)]
struct Allowed {
    magnet_on: Option<usize>,
    support: bool,
}

/// For each step, the contacts the magnet statements allow there.
fn allowed(steps: &[Step], events: &[Event]) -> Vec<Allowed> {
    let mut out = vec![Allowed::default(); steps.len()];
    for e in events {
        let before = steps[..e.step].iter().rposition(|s| s.moves).unwrap_or(0);
        let after = steps[e.step + 1..].iter().position(|s| s.moves).map_or(steps.len() - 1, |k| e.step + 1 + k);
        let (approach, leave) = (before..=e.step, e.step..=after);
        match (e.on, e.part) {
            (true, Some(p)) => {
                approach.for_each(|k| out[k].magnet_on = Some(p));
                leave.for_each(|k| out[k].support = true);
            }
            (false, Some(p)) => {
                approach.for_each(|k| out[k].support = true);
                leave.for_each(|k| out[k].magnet_on = Some(p));
            }
            (_, None) => {}
        }
    }
    out
}

/// Sweeps the plan through the scene: the first hit of each statement (the deepest of that
/// pair while the statement runs), in time order.
pub fn sweep(arm: &ArmShapes, scene: &Scene, reach_mm: f64, timeline: &Timeline) -> Vec<Hit> {
    let steps = timeline.steps;
    if steps.is_empty() {
        return Vec::new();
    }
    // Pass 1: what each magnet statement picks or releases, from the planned poses.
    let mut world = World::new(arm, scene, reach_mm);
    let mut events = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        if let Some(on) = s.magnet {
            let part = world.magnet(on, (timeline.joints_at)(s.t_start));
            events.push(Event { step: k, on, part });
        }
    }
    let allowed = allowed(steps, &events);
    // Pass 2: the sweep, replaying those events.
    let mut world = World::new(arm, scene, reach_mm);
    let clearance = scene.clearance();
    let mut hits: Vec<Hit> = Vec::new();
    let mut next_step = 0;
    let mut current = 0;
    let mut t = 0.0;
    let mut q = (timeline.joints_at)(0.0);
    let mut dt = 1e-3;
    loop {
        while next_step < steps.len() && steps[next_step].t_start <= t + 1e-12 {
            current = next_step;
            if let Some(on) = steps[next_step].magnet {
                world.magnet(on, q);
            }
            next_step += 1;
        }
        if let Some(mut hit) = check(&world, q, clearance, allowed[current]) {
            hit.step = current;
            hit.t = t;
            match hits.last_mut() {
                Some(h) if h.step == current => {
                    if h.subject == hit.subject && h.object == hit.object && hit.distance_mm < h.distance_mm {
                        h.distance_mm = hit.distance_mm;
                    }
                }
                _ => hits.push(hit),
            }
        }
        if t >= timeline.duration {
            break;
        }
        let bound = steps.get(next_step).map_or(timeline.duration, |s| s.t_start.min(timeline.duration));
        let (t2, q2) = next_sample(timeline, arm, t, q, &mut dt, bound.max(t));
        if t2 <= t {
            break;
        }
        (t, q) = (t2, q2);
    }
    hits
}

/// The next sample after `t`: no farther than the step bounds, nor past `bound`.
fn next_sample(timeline: &Timeline, arm: &ArmShapes, t: f64, q: Joints, dt: &mut f64, bound: f64) -> (f64, Joints) {
    let tcp = arm.tcp(&arm.link_poses(q));
    loop {
        let t2 = (t + *dt).min(bound);
        if t2 <= t {
            return (timeline.duration.min(t + 1e-9).max(bound), (timeline.joints_at)(bound));
        }
        let q2 = (timeline.joints_at)(t2);
        let joint = (0..3).map(|k| (q2[k] - q[k]).abs()).fold(0.0, f64::max);
        let travel = mm((arm.tcp(&arm.link_poses(q2)) - tcp).length());
        // Not finite: move on rather than loop (the planner never gives such joints).
        let close = joint <= STEP_DEG && travel <= STEP_MM || !(joint.is_finite() && travel.is_finite());
        if close || *dt < 1e-9 {
            if close && t2 < bound {
                *dt *= 2.0;
            }
            return (t2, q2);
        }
        *dt /= 2.0;
    }
}

/// The first pair closer than the clearance at joints `q`, apart from allowed contacts.
fn check(world: &World, q: Joints, clearance_mm: f64, allowed: Allowed) -> Option<Hit> {
    let arm = world.arm;
    let links = arm.link_poses(q);
    let margin = (clearance_mm / 1000.0) as f32;
    let carried_object = world.carried.and_then(|(p, _)| world.object_of_part(p));
    let pieces = arm.pieces.iter().map(|p| (Subject::Piece(p), arm.pose_of(p, &links)));
    let carried = world.carried.and_then(|(_, local)| Some((Subject::Carried(carried_object?), links[3] * local)));
    for (subject, pose) in pieces.chain(carried) {
        let shape: &SharedShape = match subject {
            Subject::Piece(p) => &p.shape,
            Subject::Carried(o) => &world.objects[o].shape,
        };
        let aabb = shape.compute_aabb(&pose).loosened(margin);
        for (i, o) in world.objects.iter().enumerate() {
            if Some(i) == carried_object || !aabb.intersects(&o.shape.compute_aabb(&o.pose)) {
                continue;
            }
            let Ok(Some(c)) = query::contact(&pose, shape.as_ref(), &o.pose, o.shape.as_ref(), margin) else {
                continue;
            };
            if c.dist >= margin {
                continue;
            }
            let touch = c.dist >= -world.reach;
            let exempt = match subject {
                Subject::Piece(p) => p.link == Link::Magnet && touch && o.part.is_some() && o.part == allowed.magnet_on,
                Subject::Carried(_) => allowed.support && touch && c.normal1.z <= -SUPPORT_NORMAL_Z,
            };
            if exempt {
                continue;
            }
            let subject = match subject {
                Subject::Piece(p) => p.describe(),
                Subject::Carried(o) => format!("the carried {}", world.objects[o].describe),
            };
            return Some(Hit {
                step: 0,
                t: 0.0,
                subject,
                object: o.describe.clone(),
                distance_mm: mm(c.dist),
                clearance_mm,
            });
        }
    }
    None
}

#[derive(Clone, Copy)]
enum Subject<'a> {
    Piece(&'a Piece),
    /// The carried part: an index into the objects.
    Carried(usize),
}
