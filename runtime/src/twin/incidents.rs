//! The incident watch: what happens to the parts that a real cell would not forgive, each
//! reported when it happens (time, the program line running, the part), and the scene's goals
//! graded at the end. What counts (the thresholds below are the grader's, not the arm's):
//! - **nothing picked**: the magnet was switched on and went off again (or the run ended) without
//!   a part ever coming onto its face — reported at the MAGNET ON, with the closest the face came
//!   to a steel part and the gap from which the magnet lifts it;
//! - **dropped**: a part let go of more than [`DROP_MM`] above whatever is under it — told at the
//!   MAGNET OFF once it has landed, with the fall measured from its bottom then to its bottom at
//!   rest and what it landed on;
//! - **lost**: a part fell from the magnet while it was on (the motion or the part's weight asked
//!   for more than the holding force), or left the cell (its centre below the table's top, or
//!   below z = 0 without a table: it is then taken out of the run);
//! - **slipped**: a part slid more than [`SLIP_MM`] along the magnet's face;
//! - **pushed**: a part at rest (still for [`REST_S`]: a part just let go is not), not on the
//!   magnet, moved more than [`PUSH_MM`] (a part dropped onto it, or carried into it) — told at
//!   the time it was moved once it rests again, with where it went; it and a **knocked over**
//!   carry the root incident before them as their `cause`;
//! - **knocked over**: a part came to rest tilted by more than [`TILT_DEG`].
//!
//! A scene without parts and fixtures is the arm alone: no part incidents then.

use super::arm::Arm;
use super::magnet::{Event, Magnet, PartBody};
use crate::report::{Goals, Incident, IncidentKind};
use armc_cell::scene::Scene;
use armc_planner::plan::Plan;
use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;

/// A part released higher than this above its support was dropped (mm).
pub const DROP_MM: f64 = 5.0;
/// A part that slid this far on the magnet's face slipped (mm).
pub const SLIP_MM: f64 = 3.0;
/// A part at rest moved this far by something else was pushed (mm).
pub const PUSH_MM: f64 = 5.0;
/// A part resting tilted this far from how it stood was knocked over (degrees).
pub const TILT_DEG: f64 = 30.0;
/// A part slower than this is at rest (mm/s)...
const REST_MM_S: f64 = 5.0;
/// ...once it has been so for this long (s): a part let go is still for an instant before it falls.
const REST_S: f64 = 0.2;

#[derive(Clone, Debug, Default)]
struct Watched {
    /// Where it rests, while it rests untouched by the magnet.
    rest_mm: Option<[f64; 3]>,
    /// Since when it has been slower than [`REST_MM_S`].
    still_since: Option<f64>,
    /// Let go above its support: told once it lands, with the fall measured.
    drop: Option<Falling>,
    /// Moved from where it rested: told once it rests again, with how far it went.
    push: Option<Pushing>,
    lost: bool,
    knocked: bool,
    slipped: bool,
    /// Fell from the magnet since it was switched on (reported once: it may be caught again).
    fell: bool,
}

pub struct Watch {
    active: bool,
    floor_mm: f64,
    parts: Vec<Watched>,
    /// The MAGNET ON in effect.
    on: Option<On>,
    /// The table's and the fixtures' colliders, with their names for people.
    solids: Vec<(ColliderHandle, String)>,
    pub incidents: Vec<Incident>,
}

/// A part let go above its support, not yet landed.
#[derive(Clone, Debug)]
struct Falling {
    t: f64,
    line: Option<usize>,
    /// Its bottom when let go (mm).
    bottom_mm: f64,
}

/// A part moved from where it rested, not yet at rest again.
#[derive(Clone, Debug)]
struct Pushing {
    t: f64,
    line: Option<usize>,
    from_mm: [f64; 3],
}

/// A MAGNET ON in effect: when and where it was switched on, whether it has picked anything, and
/// the closest the face has come to a steel part since.
struct On {
    line: Option<usize>,
    t: f64,
    face_mm: [f64; 3],
    picked: bool,
    closest: Option<Approach>,
}

/// The face over a steel part: how far it is from the part's top centre, above it and aside.
#[derive(Clone, Copy)]
struct Approach {
    part: usize,
    dist_mm: f64,
    above_mm: f64,
    aside_mm: f64,
}

impl On {
    /// Keeps the closest approach of the face to a steel part.
    fn watch(&mut self, face: [f64; 3], parts: &[PartBody], arm: &Arm) {
        for (i, p) in parts.iter().enumerate().filter(|(_, p)| p.magnetic) {
            let c = mm(arm.world.bodies[p.body].translation());
            let top = [c[0], c[1], c[2] + p.half_mm[2]];
            let dist_mm = armc_robot::geometry::dist(face, top);
            if self.closest.is_none_or(|a| dist_mm < a.dist_mm) {
                let aside_mm = ((face[0] - top[0]).powi(2) + (face[1] - top[1]).powi(2)).sqrt();
                self.closest = Some(Approach { part: i, dist_mm, above_mm: face[2] - top[2], aside_mm });
            }
        }
    }
}

fn mm(v: Vector) -> [f64; 3] {
    [v.x as f64 * 1000.0, v.y as f64 * 1000.0, v.z as f64 * 1000.0]
}

/// The line of the statement running at `t`; for `magnet` the MAGNET statement in effect.
pub fn line_at(plan: &Plan, t: f64, magnet: bool) -> Option<usize> {
    let n = plan.segments.partition_point(|s| s.t_start <= t);
    let mut segments = plan.segments[..n].iter().rev();
    if magnet {
        segments.find(|s| s.kind.switches_magnet()).map(|s| s.line)
    } else {
        segments.find(|s| s.kind.is_shown()).map(|s| s.line)
    }
}

impl Watch {
    /// `solids`: the colliders of the table and the fixtures, named as `Scene::solid_name` names
    /// them.
    pub fn new(scene: &Scene, parts: &[PartBody], solids: Vec<(ColliderHandle, String)>) -> Watch {
        Watch {
            active: !(scene.parts.is_empty() && scene.fixtures.is_empty() && scene.table.is_none()),
            floor_mm: scene.floor_mm(),
            parts: vec![Watched::default(); parts.len()],
            on: None,
            solids,
            incidents: Vec::new(),
        }
    }

    fn report(&mut self, kind: IncidentKind, t_s: f64, line: Option<usize>, message: String) {
        if self.active {
            self.incidents.push(Incident { kind, t_s, line, message, cause: None });
        }
    }

    /// After a controller period at time `t`: the magnet's events since the last call, and the
    /// parts as they are now.
    pub fn observe(&mut self, arm: &mut Arm, magnet: &mut Magnet, parts: &[PartBody], plan: &Plan, t: f64) {
        for (te, e) in magnet.take_events() {
            self.event(arm, magnet, parts, plan, te, e);
        }
        if let Some(on) = self.on.as_mut().filter(|on| !on.picked) {
            on.watch(arm.tcp_mm(), parts, arm);
        }
        if let (Some(i), Some(d)) = (magnet.held(), magnet.slid_mm(&arm.world, parts)) {
            if d > SLIP_MM && !self.parts[i].slipped {
                self.parts[i].slipped = true;
                let message = format!(
                    "{} slid {d:.0} mm along the magnet's face: the motion asked for more than its grip",
                    parts[i].name
                );
                self.report(IncidentKind::Slipped, t, line_at(plan, t, false), message);
            }
        }
        for (i, p) in parts.iter().enumerate() {
            if self.parts[i].lost {
                continue;
            }
            let b = &arm.world.bodies[p.body];
            let at = mm(b.translation());
            let resting = (b.linvel().length() as f64) * 1000.0 < REST_MM_S;
            let up = b.rotation() * Vector::Z;
            let tilt = (up.z as f64).clamp(-1.0, 1.0).acos().to_degrees();
            let on_magnet = magnet.held() == Some(i) || magnet.pulled() == Some(i);
            if at[2] < self.floor_mm {
                self.pushed(i, p, at);
                self.parts[i].lost = true;
                let below = if self.floor_mm == 0.0 { "z = 0" } else { "the table's top" };
                let message =
                    format!("{} fell out of the cell (below {below}; the scene states no table under it)", p.name);
                self.report(IncidentKind::Lost, t, line_at(plan, t, false), message);
                arm.world.bodies[p.body].set_enabled(false);
                continue;
            }
            let w = &mut self.parts[i];
            if on_magnet {
                (w.rest_mm, w.still_since) = (None, None);
                continue;
            }
            w.still_since = if resting { w.still_since.or(Some(t)) } else { None };
            let settled = w.still_since.is_some_and(|s| t - s >= REST_S);
            if settled {
                if let Some(d) = w.drop.take() {
                    self.landed(arm, parts, i, d);
                }
                self.pushed(i, p, at);
            }
            let w = &mut self.parts[i];
            match w.rest_mm {
                None if settled => w.rest_mm = Some(at),
                Some(r) if armc_robot::geometry::dist(r, at) > PUSH_MM => {
                    w.rest_mm = None;
                    w.push = Some(Pushing { t, line: line_at(plan, t, false), from_mm: r });
                }
                _ => {}
            }
            let w = &mut self.parts[i];
            if resting && tilt > TILT_DEG && !w.knocked {
                w.knocked = true;
                let message = format!("{} was knocked over: it rests tilted {tilt:.0}° from how it stood", p.name);
                self.report(IncidentKind::KnockedOver, t, line_at(plan, t, false), message);
            }
        }
    }

    fn event(&mut self, arm: &Arm, magnet: &Magnet, parts: &[PartBody], plan: &Plan, t: f64, e: Event) {
        match e {
            Event::Switched { on: true } => {
                let face_mm = arm.tcp_mm();
                let mut on = On { line: line_at(plan, t, true), t, face_mm, picked: false, closest: None };
                on.watch(face_mm, parts, arm);
                self.on = Some(on);
                self.parts.iter_mut().for_each(|w| w.fell = false);
            }
            Event::Switched { on: false } => self.end_of_on(magnet, parts),
            Event::Picked { part } => {
                if let Some(on) = &mut self.on {
                    on.picked = true;
                }
                self.parts[part].slipped = false;
            }
            Event::Fell { part, pull_n } if !self.parts[part].fell => {
                self.parts[part].fell = true;
                let p = &parts[part];
                let weight = p.mass_kg * 9.81;
                let why = if weight >= pull_n {
                    "its weight is more than the pull"
                } else {
                    "the motion asked for more than the pull less its weight"
                };
                let message = format!(
                    "{} fell from the magnet: it weighs {weight:.1} N ({:.0} g), the magnet held it with {pull_n:.1} N — {why}",
                    p.name,
                    p.mass_kg * 1000.0
                );
                self.report(IncidentKind::Lost, t, line_at(plan, t, false), message);
            }
            Event::Fell { .. } => {}
            Event::Released { part } => {
                let (height, _) = support_below(arm, parts, &self.solids, part);
                let w = &mut self.parts[part];
                (w.rest_mm, w.still_since) = (None, None);
                if height > DROP_MM {
                    let z = mm(arm.world.bodies[parts[part].body].translation())[2];
                    let d = Falling { t, line: line_at(plan, t, true), bottom_mm: z - parts[part].half_mm[2] };
                    self.parts[part].drop = Some(d);
                }
            }
        }
    }

    /// A dropped part has come to rest (or the run ended): the drop, told at its release, with
    /// the fall measured from its bottom then to its bottom now and what it landed on.
    fn landed(&mut self, arm: &Arm, parts: &[PartBody], i: usize, d: Falling) {
        let p = &parts[i];
        let z = mm(arm.world.bodies[p.body].translation())[2];
        let fall = d.bottom_mm - (z - p.half_mm[2]);
        if fall <= DROP_MM {
            return;
        }
        let (below, under) = support_below(arm, parts, &self.solids, i);
        let onto = match under {
            Some(u) if below < DROP_MM => format!("onto {u}"),
            Some(u) => format!("and is still {below:.0} mm above {u}"),
            None => "with nothing under it".to_string(),
        };
        let message = format!("{} was let go and fell {fall:.0} mm {onto}", p.name);
        self.report(IncidentKind::Dropped, d.t, d.line, message);
    }

    /// A pushed part at rest again at `at` (or lost there, or there at the run's end): told at
    /// the time it was moved, with the distance it went.
    fn pushed(&mut self, i: usize, p: &PartBody, at: [f64; 3]) {
        let Some(push) = self.parts[i].push.take() else { return };
        let (r, d) = (push.from_mm, armc_robot::geometry::dist(push.from_mm, at));
        let message = format!(
            "{} was pushed {d:.0} mm from where it rested at ({:.0}, {:.0}, {:.0}) mm, to ({:.0}, {:.0}, {:.0}) mm",
            p.name, r[0], r[1], r[2], at[0], at[1], at[2]
        );
        self.report(IncidentKind::Pushed, push.t, push.line, message);
    }

    /// A MAGNET ON that ends (switched off, or the run's end) having picked nothing: reported at
    /// the MAGNET ON — its time, line and where the face was — with the steel part the face came
    /// closest to, how close, and the gap from which the magnet lifts that part.
    fn end_of_on(&mut self, magnet: &Magnet, parts: &[PartBody]) {
        let Some(on) = self.on.take().filter(|on| !on.picked) else { return };
        let f = on.face_mm;
        let why = match on.closest {
            None => "there is no steel part in the cell".to_string(),
            Some(a) => {
                let p = &parts[a.part];
                let over = a.aside_mm <= p.half_mm[0].min(p.half_mm[1]);
                let how_close = if over && a.above_mm >= 0.0 {
                    format!("{} came no closer than {:.0} mm below the face", p.name, a.above_mm)
                } else {
                    format!(
                        "the nearest steel part, {}, came no closer than {:.0} mm to the face ({:.0} mm below it, {:.0} mm aside)",
                        p.name, a.dist_mm, a.above_mm, a.aside_mm
                    )
                };
                let lift = match magnet.lift_gap_mm(p.mass_kg) {
                    Some(g) => format!("the magnet lifts it from {g:.0} mm, under the face"),
                    None => format!("the magnet cannot lift it at all ({:.0} g)", p.mass_kg * 1000.0),
                };
                format!("{how_close}; {lift}")
            }
        };
        let message = format!("MAGNET ON at ({:.0}, {:.0}, {:.0}) mm picked nothing: {why}", f[0], f[1], f[2]);
        self.report(IncidentKind::NothingPicked, on.t, on.line, message);
    }

    /// The end of the run at `t`: a magnet still on that picked nothing.
    pub fn finish(&mut self, arm: &mut Arm, magnet: &mut Magnet, parts: &[PartBody], plan: &Plan, t: f64) {
        self.observe(arm, magnet, parts, plan, t);
        self.end_of_on(magnet, parts);
        // A part still falling at the end: told with what it fell so far.
        for (i, p) in parts.iter().enumerate() {
            if let Some(d) = self.parts[i].drop.take() {
                self.landed(arm, parts, i, d);
            }
            self.pushed(i, p, mm(arm.world.bodies[p.body].translation()));
        }
        // In the order they happened: a MAGNET ON that picked nothing is told at its own time.
        self.incidents.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    }

    /// Whether the part left the cell.
    pub fn lost(&self, part: usize) -> bool {
        self.parts.get(part).is_some_and(|w| w.lost)
    }
}

/// How far the part's bottom is above what is under it (mm), and what that is ("the table",
/// "cube 2"); infinitely far and `None` with nothing under it.
fn support_below(
    arm: &Arm,
    parts: &[PartBody],
    solids: &[(ColliderHandle, String)],
    part: usize,
) -> (f64, Option<String>) {
    let p = &parts[part];
    let pose = *arm.world.bodies[p.body].position();
    let arm_bodies = [arm.base, arm.turntable, arm.upper_arm, arm.forearm, arm.tool];
    let not_arm = move |_: ColliderHandle, c: &Collider| c.parent().is_none_or(|b| !arm_bodies.contains(&b));
    let filter = QueryFilter::default().exclude_sensors().exclude_rigid_body(p.body).predicate(&not_arm);
    let Some(shape) = arm.world.colliders.get(p.collider).map(|c| c.shared_shape().clone()) else {
        return (f64::INFINITY, None);
    };
    let options = ShapeCastOptions::with_max_time_of_impact(100.0);
    match arm.world.cast_shape(&pose, Vector::new(0.0, 0.0, -1.0), &*shape, options, filter) {
        Some((hit, cast)) => {
            let solid = solids.iter().find(|(c, _)| *c == hit).map(|(_, n)| n.clone());
            let part = parts.iter().find(|q| q.collider == hit).map(|q| Scene::part_name(&q.name));
            let name = part.or(solid).unwrap_or_else(|| "something of the cell".to_string());
            (cast.time_of_impact as f64 * 1000.0, Some(name))
        }
        None => (f64::INFINITY, None),
    }
}

/// How many of the scene's goals the parts met at the end: a part's centre within the goal's
/// tolerance of its place, not on the magnet and not lost. `None` for a scene without goals.
pub fn grade(
    scene: &Scene,
    parts: &[PartBody],
    end_mm: &[[f64; 3]],
    held: Option<usize>,
    watch: &Watch,
) -> Option<Goals> {
    if scene.goals.is_empty() {
        return None;
    }
    let met = scene
        .goals
        .iter()
        .filter(|g| {
            parts.iter().position(|p| p.name == g.part).is_some_and(|i| {
                held != Some(i)
                    && !watch.lost(i)
                    && armc_robot::geometry::dist(end_mm[i], g.center_mm) <= g.tolerance_mm
            })
        })
        .count();
    Some(Goals { met, total: scene.goals.len() })
}
