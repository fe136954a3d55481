//! The magnet statements of a planned motion judged in the cell, for `armc check`: what `check`
//! can prove without the twin, from the plan and the scene alone.
//! - **W306**: a `MAGNET ON` with no steel part that the magnet can lift from where its face is
//!   then, by the twin's pull law (`armc_robot::description::Magnet::lift_gap_mm`) and the part's
//!   mass: the nearest steel part and its gap are named;
//! - **W307**: a `MAGNET OFF` with the carried part's bottom more than the magnet's touch depth
//!   above whatever is under it: the fall and onto what are named.
//!
//! Which part is carried follows the sweep's rule ([`crate::sweep`]).

use crate::sweep::{Cell, Timeline};
use crate::{arm::ArmShapes, scene::Scene};
use armc_robot::description::Magnet;

/// What a magnet statement does wrong, at step `step` (an index into the timeline's steps).
#[derive(Clone, Debug, PartialEq)]
pub enum Finding {
    /// W306: nothing to lift; the nearest steel part, if any.
    NothingToLift { step: usize, nearest: Option<Nearest> },
    /// W307: the carried part let go `fall_mm` above `onto` ("the table", "fixture 'place'",
    /// "part 'cube 2'", or "nothing").
    Dropped { step: usize, part: String, fall_mm: f64, onto: String },
}

/// The steel part nearest the face at a MAGNET ON that lifts nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    pub part: String,
    /// Its top below the face (mm; negative: the face is inside it).
    pub gap_mm: f64,
    /// How far its top is from being under the face (mm).
    pub aside_mm: f64,
    /// The gap the magnet lifts it from (None: too heavy to lift at all).
    pub lift_mm: Option<f64>,
}

impl Finding {
    pub fn step(&self) -> usize {
        match self {
            Finding::NothingToLift { step, .. } | Finding::Dropped { step, .. } => *step,
        }
    }

    /// The warning's text.
    pub fn message(&self) -> String {
        match self {
            Finding::NothingToLift { nearest: None, .. } => {
                "MAGNET ON with no steel part in the cell to pick".to_string()
            }
            Finding::NothingToLift { nearest: Some(n), .. } => {
                let lift = match n.lift_mm {
                    Some(g) => format!("the magnet lifts it from {g:.0} mm"),
                    None => "the magnet cannot lift it at all".to_string(),
                };
                let aside = if n.aside_mm > 0.5 { format!(", {:.0} mm aside", n.aside_mm) } else { String::new() };
                format!(
                    "MAGNET ON picks nothing: part '{}' is {:.0} mm below the face{aside}; {lift}",
                    n.part, n.gap_mm
                )
            }
            Finding::Dropped { part, fall_mm, onto, .. } => {
                format!("MAGNET OFF lets part '{part}' fall {fall_mm:.0} mm onto {onto}")
            }
        }
    }
}

/// The magnet statements of `timeline` judged in `scene` (see the module's text).
pub fn check(arm: &ArmShapes, scene: &Scene, magnet: &Magnet, timeline: &Timeline) -> Vec<Finding> {
    let mut cell = Cell::new(arm, scene, magnet.touch_mm);
    let mut out = Vec::new();
    for (k, s) in timeline.steps.iter().enumerate() {
        let Some(on) = s.magnet else { continue };
        let q = (timeline.joints_at)(s.t_start);
        if on && cell.carried.is_none() {
            if let Some(f) = nothing_to_lift(&cell, scene, magnet, q, k) {
                out.push(f);
            }
        }
        if !on {
            out.extend(fall(&cell, scene, magnet, q, k));
        }
        // Let go, the part lands where it falls: the rest of the check sees it there.
        cell.magnet(on, q);
    }
    out
}

fn mm(v: f32) -> f64 {
    v as f64 * 1000.0
}

/// W306 at a MAGNET ON at joints `q`, if no steel part is liftable from the face there.
fn nothing_to_lift(cell: &Cell, scene: &Scene, magnet: &Magnet, q: armc_robot::Joints, step: usize) -> Option<Finding> {
    let links = cell.arm.link_poses(q);
    let face = cell.arm.tcp(&links);
    let mut nearest: Option<(f64, Nearest)> = None;
    for (i, p) in scene.parts.iter().enumerate().filter(|(_, p)| p.magnetic) {
        let o = cell.probe.part(i)?;
        let aabb = o.shape.compute_aabb(&o.pose);
        let gap = mm(face.z - aabb.maxs.z);
        let half = mm((aabb.maxs.x - aabb.mins.x).min(aabb.maxs.y - aabb.mins.y)) / 2.0;
        let off = mm((o.pose.translation.x - face.x).hypot(o.pose.translation.y - face.y));
        let aside = (off - half).max(0.0);
        let lift = magnet.lift_gap_mm(p.mass_g / 1000.0);
        // Under the face, from at most its touch depth inside to the gap it lifts from: picked.
        if aside == 0.0 && gap >= -magnet.touch_mm && lift.is_some_and(|l| gap <= l + 0.5) {
            return None;
        }
        let d = gap.abs().hypot(aside);
        if nearest.as_ref().is_none_or(|(n, _)| d < *n) {
            nearest = Some((d, Nearest { part: p.name.clone(), gap_mm: gap, aside_mm: aside, lift_mm: lift }));
        }
    }
    Some(Finding::NothingToLift { step, nearest: nearest.map(|(_, n)| n) })
}

/// W307 at a MAGNET OFF at joints `q`: the carried part's fall onto what is under it, if more
/// than the touch depth.
fn fall(cell: &Cell, scene: &Scene, magnet: &Magnet, q: armc_robot::Joints, step: usize) -> Option<Finding> {
    let (part, local) = cell.carried?;
    let pose = cell.arm.link_poses(q)[3] * local;
    let bottom = mm(cell.probe.part(part)?.shape.compute_aabb(&pose).mins.z);
    let (top, onto) = cell.under(part, pose);
    let onto = onto.unwrap_or_else(|| "nothing (it leaves the cell)".to_string());
    let fall_mm = bottom - top;
    if fall_mm <= magnet.touch_mm {
        return None;
    }
    let name = scene.parts.get(part).map_or_else(String::new, |p| p.name.clone());
    Some(Finding::Dropped { step, part: name, fall_mm, onto })
}
