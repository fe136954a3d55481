//! The collision sweep of a planned motion: the arm's shapes (and the part it carries) against
//! the scene's table, fixtures and standing parts ([`crate::probe`]), sampled densely along the
//! plan — at most [`STEP_MM`] of TCP travel and [`STEP_DEG`] of any joint between samples, as
//! `armc check` samples straight lines for E302.
//!
//! Picking and placing are contacts, not collisions: during the move that approaches a
//! `MAGNET ON` (and the rest up to it) the magnet may touch the part it is about to pick, and
//! during the move that leaves it the picked part may leave its support; during the move that
//! approaches a `MAGNET OFF` the carried part may meet the surface it is set on, and during the
//! move that leaves it the magnet may leave the part. Such a contact is a touch from above, no
//! deeper than the magnet's reach. The scene's clearance applies everywhere else.
//!
//! Which part is carried follows the magnet: switched on, it picks the part whose top face is
//! within the reach of its face and under it (the twin's rule); switched off, it leaves the
//! part where it is.

use crate::arm::ArmShapes;
use crate::probe::{Probe, Rules};
use crate::scene::Scene;
use armc_robot::Joints;
use parry3d::math::Pose;

/// At most this much TCP travel between two samples (mm).
pub const STEP_MM: f64 = 0.5;
/// At most this much of any joint between two samples (degrees).
pub const STEP_DEG: f64 = 0.5;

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
    /// The statement running when the contact began: an index into the steps.
    pub step: usize,
    /// Program time (s) of the deepest point of the contact.
    pub t: f64,
    /// The contact's first and last sampled times (s): one contact, however many statements
    /// (a descent into a part, the WAIT there, the lift out) it lasts through.
    pub from_s: f64,
    pub to_s: f64,
    /// Everything the contact touched, in the order it was first touched (`object` among them).
    pub touched: Vec<String>,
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
    /// within 0.8 mm of part 'cube 2' (the scene's clearance is 2 mm)".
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

/// The cell as the plan leaves it: where the parts are and which one the magnet holds.
pub(crate) struct Cell<'a> {
    pub(crate) arm: &'a ArmShapes,
    pub(crate) probe: Probe,
    /// The carried part and its pose in the tool's frame.
    pub(crate) carried: Option<(usize, Pose)>,
    reach: f32,
    /// Where a part with nothing under it would land: the scene's floor (mm).
    floor_mm: f64,
}

impl Cell<'_> {
    pub(crate) fn new<'a>(arm: &'a ArmShapes, scene: &Scene, reach_mm: f64) -> Cell<'a> {
        let reach = (reach_mm / 1000.0) as f32;
        Cell { arm, probe: Probe::new(scene), carried: None, reach, floor_mm: scene.floor_mm() }
    }

    /// Switches the magnet at joints `q`: the part it picks or releases.
    pub(crate) fn magnet(&mut self, on: bool, q: Joints) -> Option<usize> {
        let links = self.arm.link_poses(q);
        if !on {
            // Let go, it lands on what is under it (W307 tells a fall higher than a touch).
            let (part, local) = self.carried.take()?;
            let mut pose = links[3] * local;
            let (top_mm, _) = self.under(part, pose);
            let bottom = self.probe.part(part)?.shape.compute_aabb(&pose).mins.z;
            pose.translation.z -= (bottom - (top_mm / 1000.0) as f32).max(0.0);
            self.probe.set_part_pose(part, pose);
            return Some(part);
        }
        if self.carried.is_some() {
            return None;
        }
        let face = self.arm.tcp(&links);
        let (_, part) = self
            .probe
            .objects
            .iter()
            .filter_map(|o| {
                let part = o.part?;
                let aabb = o.shape.compute_aabb(&o.pose);
                let c = o.pose.translation;
                let gap = (face.z - aabb.maxs.z).abs();
                let off = (c.x - face.x).hypot(c.y - face.y);
                let half = (aabb.maxs.x - aabb.mins.x).max(aabb.maxs.y - aabb.mins.y) / 2.0;
                (gap <= self.reach && off <= half).then_some((gap + off, part))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let pose = self.probe.part(part)?.pose;
        self.carried = Some((part, links[3].inverse() * pose));
        Some(part)
    }
}

impl Cell<'_> {
    /// The highest top (mm) under part `part` posed at `pose` — the table, a fixture or another
    /// part, as `check` names it — or the scene's floor and `None` with nothing under it.
    pub(crate) fn under(&self, part: usize, pose: Pose) -> (f64, Option<String>) {
        let Some(o) = self.probe.part(part) else { return (self.floor_mm, None) };
        let aabb = o.shape.compute_aabb(&pose);
        let top = self
            .probe
            .objects
            .iter()
            .filter(|x| x.part != Some(part))
            .map(|x| (x.shape.compute_aabb(&x.pose), &x.describe))
            .filter(|(b, _)| {
                b.mins.x < aabb.maxs.x
                    && b.maxs.x > aabb.mins.x
                    && b.mins.y < aabb.maxs.y
                    && b.maxs.y > aabb.mins.y
                    && b.maxs.z <= aabb.mins.z + 1e-4
            })
            .max_by(|a, b| a.0.maxs.z.total_cmp(&b.0.maxs.z));
        match top {
            Some((b, name)) => (b.maxs.z as f64 * 1000.0, Some(name.clone())),
            None => (self.floor_mm, None),
        }
    }
}

/// Which contacts the magnet statements allow at each step: the magnet with a part it picks or
/// leaves, the carried part with its support.
fn allowed(steps: &[Step], events: &[(usize, bool, Option<usize>)]) -> Vec<(Option<usize>, bool)> {
    let mut out = vec![(None, false); steps.len()];
    for &(k, on, part) in events {
        let Some(p) = part else { continue };
        let before = steps[..k].iter().rposition(|s| s.moves).unwrap_or(0);
        let after = steps[k + 1..].iter().position(|s| s.moves).map_or(steps.len() - 1, |n| k + 1 + n);
        let (magnet, support) = if on { (before..=k, k..=after) } else { (k..=after, before..=k) };
        magnet.for_each(|i| out[i].0 = Some(p));
        support.for_each(|i| out[i].1 = true);
    }
    out
}

/// Sweeps the plan through the scene: the deepest hit of each statement that hits anything, in
/// time order.
pub fn sweep(arm: &ArmShapes, scene: &Scene, reach_mm: f64, timeline: &Timeline) -> Vec<Hit> {
    let steps = timeline.steps;
    if steps.is_empty() {
        return Vec::new();
    }
    // Pass 1: what each magnet statement picks or releases, from the planned poses.
    let mut cell = Cell::new(arm, scene, reach_mm);
    let mut events = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        if let Some(on) = s.magnet {
            events.push((k, on, cell.magnet(on, (timeline.joints_at)(s.t_start))));
        }
    }
    let allowed = allowed(steps, &events);
    // Pass 2: the sweep, replaying those events.
    let mut cell = Cell::new(arm, scene, reach_mm);
    let clearance_mm = scene.clearance();
    let mut hits: Vec<Hit> = Vec::new();
    let (mut next, mut current) = (0, 0);
    let mut t = 0.0;
    let mut q = (timeline.joints_at)(0.0);
    let mut dt = 1e-3;
    // Whether the previous sample was in contact: a contact that goes on into the next statement,
    // with the same object or by the same body (the magnet in a part, then down on its stand), is
    // the same contact.
    let mut touching = false;
    loop {
        while next < steps.len() && steps[next].t_start <= t + 1e-12 {
            current = next;
            if let Some(on) = steps[next].magnet {
                cell.magnet(on, q);
            }
            next += 1;
        }
        let rules = Rules {
            clearance: (clearance_mm / 1000.0) as f32,
            reach: cell.reach,
            magnet_may_touch: allowed[current].0.map(Some),
            support: allowed[current].1,
        };
        let links = arm.link_poses(q);
        let carried = cell.carried.map(|(p, local)| (p, links[3] * local));
        let contact = cell.probe.check(arm, &links, carried, rules);
        if let Some(c) = &contact {
            let distance_mm = c.distance as f64 * 1000.0;
            match hits.last_mut() {
                Some(h) if h.step == current || (touching && (h.object == c.object || h.subject == c.subject)) => {
                    h.to_s = t;
                    if !h.touched.contains(&c.object) {
                        h.touched.push(c.object.clone());
                    }
                    if distance_mm < h.distance_mm {
                        (h.t, h.subject, h.object, h.distance_mm) =
                            (t, c.subject.clone(), c.object.clone(), distance_mm);
                    }
                }
                _ => hits.push(Hit {
                    step: current,
                    t,
                    from_s: t,
                    to_s: t,
                    touched: vec![c.object.clone()],
                    subject: c.subject.clone(),
                    object: c.object.clone(),
                    distance_mm,
                    clearance_mm,
                }),
            }
        }
        touching = contact.is_some();
        if t >= timeline.duration {
            break;
        }
        let bound = steps.get(next).map_or(timeline.duration, |s| s.t_start.min(timeline.duration)).max(t);
        let (t2, q2) = next_sample(timeline, arm, (t, q), &mut dt, bound);
        if t2 <= t {
            break;
        }
        (t, q) = (t2, q2);
    }
    hits
}

/// The next sample after `t`: no farther than the step bounds, nor past `bound`.
fn next_sample(timeline: &Timeline, arm: &ArmShapes, (t, q): (f64, Joints), dt: &mut f64, bound: f64) -> (f64, Joints) {
    if bound <= t {
        // At the end (or a statement at this very time): one more sample just after, or stop.
        let t2 = (t + 1e-9).min(timeline.duration);
        return (t2, (timeline.joints_at)(t2));
    }
    let tcp = arm.tcp(&arm.link_poses(q));
    loop {
        let t2 = (t + *dt).min(bound);
        let q2 = (timeline.joints_at)(t2);
        let joint = (0..3).map(|k| (q2[k] - q[k]).abs()).fold(0.0, f64::max);
        let travel = (arm.tcp(&arm.link_poses(q2)) - tcp).length() as f64 * 1000.0;
        let used = (joint / STEP_DEG).max(travel / STEP_MM);
        // Not finite: move on rather than loop (the planner never gives such joints).
        let close = used <= 1.0 || !used.is_finite();
        if close || *dt < 1e-7 {
            if close && t2 < bound {
                // The next step as long as this one's motion allows, with a margin.
                *dt *= (0.9 / used).clamp(0.5, 2.0);
            }
            return (t2, q2);
        }
        *dt *= (0.9 / used).clamp(0.1, 0.5);
    }
}
