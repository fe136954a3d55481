//! The twin's magnet is a force, not a weld, and the twin says what happens to the parts: each
//! test runs a small program in a small cell (pedestals 70 mm high, 20 mm steel cubes of 63 g)
//! and checks where the parts end and which incidents the run reports.

use armc_cell::scene::Scene;
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::Plan;
use armc_runtime::report::{IncidentKind, RunReport};
use armc_runtime::twin::sim::{run, run_observed, Options, PartPose};

fn planned(src: &str) -> Plan {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    plan(c.motion_program().unwrap())
}

fn run_plan(p: &Plan, scene: &Scene) -> RunReport {
    let r = run(p, scene, Options::default(), &mut |_| {}, &mut |_, _| {}).unwrap();
    eprintln!("{r:#?}");
    r
}

fn simulate(src: &str, scene: &str) -> RunReport {
    run_plan(&planned(src), &Scene::from_toml(scene, "test scene").unwrap())
}

/// What a run showed at each trace row: the time, the magnet, the TCP (mm) and the parts.
struct Seen {
    t: f64,
    magnet: bool,
    tcp_mm: [f64; 3],
    parts: Vec<PartPose>,
}

/// As [`simulate`], with every row's magnet, TCP and part poses.
fn simulate_seen(p: &Plan, scene: &str) -> (RunReport, Vec<Seen>) {
    let scene = Scene::from_toml(scene, "test scene").unwrap();
    let rows = std::cell::RefCell::new(Vec::new());
    let mut on_row = |r: &armc_runtime::report::TraceRow| {
        rows.borrow_mut().push(Seen { t: r.t, magnet: r.magnet, tcp_mm: r.tcp_mm, parts: Vec::new() })
    };
    let mut on_parts = |poses: &[PartPose]| {
        if let Some(last) = rows.borrow_mut().last_mut() {
            last.parts = poses.to_vec();
        }
    };
    let r = run_observed(p, &scene, Options::default(), &mut on_row, Some(&mut on_parts), &mut |_, _| {}).unwrap();
    (r, rows.into_inner())
}

/// A table, a pedestal at (240, 0) and another at (240, 100), tops at z = 70; then `parts`.
fn cell(parts: &str) -> String {
    format!(
        "[table]\nsize_mm = [600, 600]\ncenter_mm = [150, 0]\n\
         [[fixtures]]\nname = 'pick'\nsize_mm = [40, 40, 70]\ncenter_mm = [240, 0, 35]\n\
         [[fixtures]]\nname = 'place'\nsize_mm = [40, 40, 70]\ncenter_mm = [240, 100, 35]\n{parts}"
    )
}

fn cube(name: &str, at: [f64; 3], mass_g: f64) -> String {
    format!("[[parts]]\nname = '{name}'\nsize_mm = [20, 20, 20]\nmass_g = {mass_g}\ncenter_mm = {at:?}\n")
}

/// Picks at `pick` (the TCP on the part's top), places at `place`, the magnet switched on at
/// `on_above` mm above the pick point and the descent stopping `stop_above` mm above it.
fn transfer(pick: [f64; 3], place: [f64; 3], on_above: f64, stop_above: f64) -> String {
    let p = |v: [f64; 3], dz: f64| format!("POSE({}mm, {}mm, {}mm)", v[0], v[1], v[2] + dz);
    format!(
        "PROC main()\n  MOVJ {above}\n  MOVL {on} V=50mm/s\n  MAGNET ON\n  MOVL {stop} V=20mm/s\n  WAIT 300ms\n  \
         MOVL {above} V=50mm/s\n  MOVJ {over}\n  MOVL {place} V=50mm/s\n  MAGNET OFF\n  WAIT 300ms\n  MOVL {over} V=50mm/s\n  MOVJ HOME\nEND\n",
        above = p(pick, 60.0),
        on = p(pick, on_above),
        stop = p(pick, stop_above),
        over = p(place, 60.0),
        place = p(place, 0.0),
    )
}

fn kinds(r: &RunReport) -> Vec<IncidentKind> {
    r.incidents.iter().map(|i| i.kind).collect()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    armc_robot::geometry::dist(a, b)
}

const PICK: [f64; 3] = [240.0, 0.0, 90.0];
const PLACE: [f64; 3] = [240.0, 100.0, 90.0];

#[test]
fn a_clean_transfer_moves_the_cube_and_reports_nothing() {
    let r = simulate(&transfer(PICK, PLACE, 0.0, 0.0), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    assert!(r.ok(), "{:?}", r.incidents);
    assert!(dist(r.parts[0].end_mm, [240.0, 100.0, 80.0]) < 3.0, "{:?}", r.parts[0]);
}

#[test]
fn a_stack_picked_from_above_gives_the_top_cube() {
    let parts = cube("bottom", [240.0, 0.0, 80.0], 63.0) + &cube("top", [240.0, 0.0, 100.0], 63.0);
    let r = simulate(&transfer([240.0, 0.0, 110.0], PLACE, 0.0, 0.0), &cell(&parts));
    assert!(r.ok(), "{:?}", r.incidents);
    assert!(dist(r.parts[0].end_mm, [240.0, 0.0, 80.0]) < 1.0, "the bottom cube stays: {:?}", r.parts[0]);
    assert!(dist(r.parts[1].end_mm, [240.0, 100.0, 80.0]) < 3.0, "the top cube comes: {:?}", r.parts[1]);
}

#[test]
fn a_cube_9_mm_off_centre_is_picked_where_it_is_and_placed_9_mm_off() {
    // The face (20 mm) covers 11 mm of the cube's 20: 55 % of the pull, 5.5 N against 0.62 N of
    // weight. A magnet does not centre the part: it comes as it lay, 9 mm off the TCP, and that
    // offset turns with the base (j1 from 0 to atan(100/240) = 22.6°).
    let r = simulate(&transfer(PICK, PLACE, 0.0, 0.0), &cell(&cube("a", [240.0, 9.0, 80.0], 63.0)));
    assert!(r.ok(), "{:?}", r.incidents);
    let end = r.parts[0].end_mm;
    let turn = (100.0f64).atan2(240.0);
    let want = [240.0 - 9.0 * turn.sin(), 100.0 + 9.0 * turn.cos(), 80.0];
    assert!(dist(end, want) < 2.0, "placed as held, 9 mm off the place point: {end:?}, want {want:?}");
    assert!(dist(end, [240.0, 100.0, 80.0]) > 7.0, "not centred: {end:?}");
}

#[test]
fn a_magnet_switched_on_above_the_part_pulls_it_up_as_it_comes_close() {
    // Switched on 40 mm above the cube; the arm stops 2 mm short of its top: the pull there,
    // 10 N / (1 + 2)² = 1.1 N, beats the cube's 0.62 N and it jumps to the face.
    let r = simulate(&transfer(PICK, PLACE, 40.0, 2.0), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    assert!(r.ok(), "{:?}", r.incidents);
    assert!(dist(r.parts[0].end_mm, [240.0, 100.0, 80.0]) < 4.0, "{:?}", r.parts[0]);
    // 8 mm short, the pull (0.12 N) cannot lift it: nothing is picked, and the run says so.
    let r = simulate(&transfer(PICK, PLACE, 40.0, 8.0), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    assert_eq!(kinds(&r), [IncidentKind::NothingPicked], "{:?}", r.incidents);
    assert!(dist(r.parts[0].end_mm, [240.0, 0.0, 80.0]) < 1.0);
}

#[test]
fn a_magnet_switched_on_far_from_every_part_picked_nothing() {
    let src = "PROC main()\n  MOVJ HOME\n  MAGNET ON\n  WAIT 500ms\n  MAGNET OFF\n  WAIT 100ms\nEND\n";
    let r = simulate(src, &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    assert!(!r.ok());
    assert_eq!(kinds(&r), [IncidentKind::NothingPicked], "{:?}", r.incidents);
    let i = &r.incidents[0];
    assert_eq!(i.line, Some(3), "the MAGNET ON's line");
    assert!(i.t_s < 0.1, "reported at the MAGNET ON, not when the magnet went off: {}", i.t_s);
    assert!(i.message.contains("a came no closer than 137 mm below the face"), "{}", i.message);
}

#[test]
fn a_cube_let_go_90_mm_above_the_pedestal_is_dropped() {
    let (r, seen) = simulate_seen(
        &planned(&transfer(PICK, [240.0, 100.0, 180.0], 0.0, 0.0)),
        &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)),
    );
    let k = kinds(&r);
    assert_eq!(k.first(), Some(&IncidentKind::Dropped), "{:?}", r.incidents);
    let d = &r.incidents[0];
    // The fall measured (the cube's bottom let go at z = 160, landed on the pedestal's top at 70),
    // onto what it landed on, named as `check` names it; told at the MAGNET OFF.
    assert!(
        d.message.starts_with("a was let go and fell ") && d.message.ends_with("onto fixture 'place'"),
        "{}",
        d.message
    );
    let h: f64 = d.message.split("fell ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    // The fall as the run measured it: the cube's bottom at the first row with the magnet off
    // after it was on, and where it ended.
    let off = seen.windows(2).find(|w| w[0].magnet && !w[1].magnet).map(|w| &w[1]).expect("a MAGNET OFF");
    let fall = off.parts[0].center_mm[2] - r.parts[0].end_mm[2];
    assert!((h - fall).abs() <= 1.0, "told {h} mm, measured {fall:.1} mm: {}", d.message);
    assert!((h - 90.0).abs() <= 3.0, "the plan let it go 90 mm above the pedestal: {}", d.message);
    assert_eq!(d.line, Some(10), "the MAGNET OFF's line");
    assert_eq!(d.cause, None, "a drop is a root");
    // Not "pushed from where it rested" at the release point: it never rested there.
    assert!(!kinds(&r).contains(&IncidentKind::Pushed), "{:?}", r.incidents);
}

#[test]
fn a_cube_let_go_over_the_pedestals_edge_is_told_where_it_really_lands() {
    // Let go 60 mm up with its centre 18 mm beyond the pedestal's edge (the pedestal spans
    // y = 80…120): it tips off and falls to the table, about 150 mm below its bottom then.
    let (r, seen) = simulate_seen(
        &planned(&transfer(PICK, [240.0, 138.0, 150.0], 0.0, 0.0)),
        &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)),
    );
    let d = r.incidents.iter().find(|i| i.kind == IncidentKind::Dropped).expect("dropped");
    // The table named as the table (as `check` names it), not as a fixture.
    assert!(d.message.ends_with("onto the table"), "{}", d.message);
    let h: f64 = d.message.split("fell ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    // The fall measured: its bottom at the release, to its lowest point at rest on the table.
    let off = seen.windows(2).find(|w| w[0].magnet && !w[1].magnet).map(|w| &w[1]).expect("a MAGNET OFF");
    let end = r.parts[0].end_mm;
    assert!(end[2] < 20.0, "it lies on the table: {end:?}");
    let fall = (off.parts[0].center_mm[2] - 10.0) - 0.0;
    assert!((h - fall).abs() <= 1.0, "told {h} mm, measured {fall:.1} mm: {}", d.message);
}

/// The time span of the plan's segment of line `line` (its first, if it has several).
fn line_span(p: &Plan, line: usize) -> (f64, f64) {
    let s = p.segments.iter().find(|s| s.line == line).expect("a segment of that line");
    (s.t_start, s.t_end)
}

#[test]
fn a_part_heavier_than_the_holding_force_is_lost_as_the_lift_begins() {
    // 1.5 kg of steel: 14.7 N of weight against the 10 N the magnet holds.
    let p = planned(&transfer(PICK, PLACE, 0.0, 0.0));
    let r = run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 1500.0)), "s").unwrap());
    assert_eq!(kinds(&r), [IncidentKind::Lost], "{:?}", r.incidents);
    let lost = &r.incidents[0];
    let head = "a fell from the magnet: it weighs 14.7 N (1500 g), the magnet held it with ";
    let held: f64 =
        lost.message.strip_prefix(head).and_then(|r| r.split(' ').next()).expect(&lost.message).parse().unwrap();
    // 10 N times the share of the face over the cube (the arm stops within a millimetre of its
    // centre).
    assert!((9.0..=10.0).contains(&held), "{}", lost.message);
    assert!(lost.message.ends_with("N — its weight is more than the pull"), "{}", lost.message);
    // Told on the lift (line 7), when the face rose half a millimetre and the part stayed (the
    // arm first had to pull the face off it against the magnet's pull).
    let (start, end) = line_span(&p, 7);
    assert_eq!(lost.line, Some(7));
    assert!(lost.t_s >= start && lost.t_s < end, "t = {} (the lift: {start}…{end})", lost.t_s);
    assert_eq!(lost.cause, None);
    assert!(dist(r.parts[0].end_mm, [240.0, 0.0, 80.0]) < 2.0, "it stays where it was: {:?}", r.parts[0]);
    assert!(r.fault.is_none(), "{:?}", r.fault);
}

#[test]
fn a_weak_magnet_lets_the_cube_slip_on_a_fast_swing() {
    let mut p = planned(&transfer(PICK, PLACE, 0.0, 0.0));
    p.robot.magnet.holding_force_n = 0.8; // grip 0.4 · (0.8 − 0.62) N: 1.1 m/s² of sideways pull
    let (r, seen) = simulate_seen(&p, &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    let slip = r.incidents.first().expect("an incident");
    assert_eq!(slip.kind, IncidentKind::Slipped, "{:?}", r.incidents);
    // On the swing from the pick to the place (line 8), as the part slid past 3 mm on the face.
    let (start, end) = line_span(&p, 8);
    assert_eq!(slip.line, Some(8));
    assert!(slip.t_s >= start && slip.t_s <= end, "t = {} (the swing: {start}…{end})", slip.t_s);
    let told: f64 = slip.message.split("slid ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    let at = seen.iter().find(|s| s.t >= slip.t_s).expect("a row at the slip");
    let on_face = |s: &Seen| {
        let c = s.parts[0].center_mm;
        (c[0] - s.tcp_mm[0]).hypot(c[1] - s.tcp_mm[1])
    };
    // The cube was picked with its centre under the face's; told where it then was on it.
    let slid = on_face(at) - on_face(seen.iter().find(|s| s.magnet).unwrap());
    assert!(told >= 3.0 && (told - slid).abs() <= 1.5, "told {told} mm, measured {slid:.1} mm: {}", slip.message);
    assert!(slip.message.starts_with("a slid "), "{}", slip.message);
    let mut p = planned(&transfer(PICK, PLACE, 0.0, 0.0));
    p.robot.magnet.holding_force_n = 10.0;
    assert!(run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 63.0)), "s").unwrap()).ok());
}

#[test]
fn a_magnet_never_pulls_through_a_part_that_is_not_steel() {
    let parts = cube("steel", [240.0, 0.0, 80.0], 63.0)
        + &cube("plastic", [240.0, 0.0, 100.0], 10.0).replace("center_mm", "magnetic = false\ncenter_mm");
    let r = simulate(&transfer([240.0, 0.0, 110.0], PLACE, 0.0, 0.0), &cell(&parts));
    assert_eq!(kinds(&r), [IncidentKind::NothingPicked], "{:?}", r.incidents);
}

#[test]
fn a_part_falling_off_a_scene_without_a_table_is_lost() {
    let scene = format!(
        "[[fixtures]]\nname = 'pick'\nsize_mm = [40, 40, 70]\ncenter_mm = [240, 0, 35]\n{}",
        cube("a", [240.0, 0.0, 80.0], 63.0)
    );
    let r = simulate(&transfer(PICK, PLACE, 0.0, 0.0), &scene);
    let k = kinds(&r);
    assert!(k.contains(&IncidentKind::Dropped) && k.contains(&IncidentKind::Lost), "{:?}", r.incidents);
    assert!(r.parts[0].end_mm[2] > -20.0, "taken out where it left the cell: {:?}", r.parts[0]);
}

#[test]
fn a_dropped_cube_that_lands_on_another_pushes_or_knocks_it() {
    let parts = cube("a", [240.0, 0.0, 80.0], 63.0) + &cube("b", [240.0, 100.0, 80.0], 63.0);
    let (r, seen) = simulate_seen(&planned(&transfer(PICK, [240.0, 112.0, 180.0], 0.0, 0.0)), &cell(&parts));
    let k = kinds(&r);
    assert_eq!(k.first(), Some(&IncidentKind::Dropped), "{:?}", r.incidents);
    // A part knocked over rests as tilted as it is told (a, bounced off b onto the table).
    assert!(k.contains(&IncidentKind::KnockedOver), "{:?}", r.incidents);
    let last = seen.last().unwrap();
    for inc in r.incidents.iter().filter(|i| i.kind == IncidentKind::KnockedOver) {
        let i = if inc.message.starts_with("a ") { 0 } else { 1 };
        let [x, y, _, _] = last.parts[i].rotation;
        // The angle between the part's up and the world's: cos = 1 − 2(x² + y²) for a unit quaternion.
        let tilt = (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0).acos().to_degrees();
        let told: f64 = inc.message.split("tilted ").nth(1).and_then(|r| r.split('°').next()).unwrap().parse().unwrap();
        assert!((told - tilt).abs() <= 2.0, "told {told}°, measured {tilt:.1}°: {}", inc.message);
    }
    assert!(
        k.iter().any(|k| matches!(k, IncidentKind::Pushed | IncidentKind::KnockedOver | IncidentKind::Lost)),
        "{:?}",
        r.incidents
    );
    // One mistake, one root: what the drop did to b points at the drop.
    for (i, inc) in r.incidents.iter().enumerate() {
        if inc.kind.is_consequence() {
            let root = inc.cause.expect("a consequence has its root");
            assert!(root < i && r.incidents[root].kind == IncidentKind::Dropped, "{:?}", r.incidents);
        }
    }
}

#[test]
fn a_magnet_switched_on_too_high_is_told_at_the_magnet_on_with_the_gap_and_the_lifting_distance() {
    // MAGNET ON 12 mm above the cube's top, and the arm goes no lower: the 63 g cube is lifted
    // only from 10 N / (1 + g / 1 mm)² = 0.62 N, g = 3 mm.
    let src = transfer(PICK, PLACE, 12.0, 12.0);
    let p = planned(&src);
    let on = p.segments.iter().find(|s| s.kind.switches_magnet() && s.magnet).unwrap();
    let r = run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 63.0)), "t").unwrap());
    let i = r.incidents.iter().find(|i| i.kind == IncidentKind::NothingPicked).expect("nothing picked");
    assert_eq!(i.line, Some(on.line), "{i:?}");
    assert!((i.t_s - on.t_start).abs() < 0.02, "at the MAGNET ON ({}), not later: {i:?}", on.t_start);
    // The gap as the twin measured it (its face sags a little under the planned 12 mm).
    let gap: f64 =
        i.message.split("no closer than ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    assert!((9.0..=12.0).contains(&gap), "{}", i.message);
    assert!(i.message.contains("a came no closer than") && i.message.contains("below the face"), "{}", i.message);
    assert!(i.message.contains("the magnet lifts it from 3 mm"), "{}", i.message);
    assert!(i.message.starts_with("MAGNET ON at (240, 0, "), "{}", i.message);
}

/// The magnet on a rig: its colliders on a kinematic tool whose motion the test prescribes, and
/// one steel cube on the face, in a world stepped as the twin steps it.
mod rig {
    use armc_cell::arm::ArmShapes;
    use armc_robot::Robot;
    use armc_runtime::twin::arm::{physics_world, FIXTURES, PARTS};
    use armc_runtime::twin::magnet::{self, Event, Magnet, Mount, PartBody};
    use rapier3d::prelude::*;

    pub struct Rig {
        pub world: PhysicsWorld,
        pub magnet: Magnet,
        pub parts: Vec<PartBody>,
        pub tool: RigidBodyHandle,
        tcp_local: Vector,
        /// The tool's position (m) and speed (m/s).
        pos: Vector,
        vel: Vector,
        pub t: f64,
        dt: f64,
    }

    /// The face at 200 mm, a 20 mm cube of `mass_g` on it (its top on the face), the magnet on.
    pub fn with_part(holding_force_n: f64, mass_g: f64) -> Rig {
        off_centre(holding_force_n, mass_g, 0.0)
    }

    /// As [`with_part`], the cube `dx_mm` off the face's centre.
    pub fn off_centre(holding_force_n: f64, mass_g: f64, dx_mm: f64) -> Rig {
        let mut robot = Robot::default_robot();
        robot.magnet.holding_force_n = holding_force_n;
        let shapes = ArmShapes::from_robot(&robot).unwrap();
        let mut world = physics_world(&robot);
        // The rig's tool is driven far faster than the arm ever moves (the twin caps speeds at
        // 4 m/s, far above the arm's 0.25 m/s).
        world.integration_parameters.normalized_max_linear_velocity = 1.0e5;
        let tcp_local = shapes.tcp_local();
        let pos = Vector::new(0.0, 0.0, 0.2) - tcp_local;
        let tool = world.insert_body(RigidBodyBuilder::kinematic_position_based().translation(pos));
        for c in magnet::colliders(&shapes, &robot.magnet, PARTS) {
            world.insert_collider(c, Some(tool));
        }
        let body =
            world.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new((dx_mm / 1000.0) as f32, 0.0, 0.19)));
        let c =
            ColliderBuilder::cuboid(0.01, 0.01, 0.01).mass((mass_g / 1000.0) as f32).friction(0.8).collision_groups(
                InteractionGroups::new(PARTS, PARTS | FIXTURES | magnet::GROUP, InteractionTestMode::And),
            );
        let collider = world.insert_collider(c, Some(body));
        let parts = vec![PartBody {
            name: "cube".into(),
            body,
            collider,
            half_mm: [10.0; 3],
            start_mm: [0.0, 0.0, 190.0],
            magnetic: true,
            mass_kg: mass_g / 1000.0,
        }];
        let mount = Mount { tool, tcp_local, own_bodies: vec![tool] };
        // A step of no time: the scene queries see the bodies (the magnet's first cast finds the
        // cube) before anything moves.
        world.integration_parameters.dt = 0.0;
        world.step();
        world.integration_parameters.dt = (1.0 / robot.twin.physics_hz) as f32;
        let mut magnet = Magnet::new(robot.magnet, mount, &parts);
        magnet.switch(true, 0.0);
        let dt = 1.0 / robot.twin.physics_hz;
        Rig { world, magnet, parts, tool, tcp_local, pos, vel: Vector::ZERO, t: 0.0, dt }
    }

    impl Rig {
        /// One physics step with the tool accelerating at `accel` (m/s²).
        pub fn step(&mut self, accel: Vector) {
            let dt = self.dt as f32;
            self.vel += accel * dt;
            self.pos += self.vel * dt;
            self.world.bodies[self.tool].set_next_kinematic_translation(self.pos);
            self.magnet.step(&mut self.world, &self.parts, self.t);
            self.world.step();
            self.t += self.dt;
        }

        /// The cube's place in the face's frame (mm): x, y along the face, z its top's height
        /// above the face (negative: below it).
        pub fn cube_on_face_mm(&self) -> [f64; 3] {
            let face = self.pos + self.tcp_local;
            let c = self.world.bodies[self.parts[0].body].translation() - face;
            [c.x as f64 * 1000.0, c.y as f64 * 1000.0, c.z as f64 * 1000.0 + 10.0]
        }

        /// Whether the cube left the face since the last call.
        pub fn fell(&mut self) -> bool {
            self.magnet.take_events().iter().any(|(_, e)| matches!(e, Event::Fell { .. }))
        }
    }
}

/// The tool's acceleration along `dir` (m/s²) at which the cube came off the face (or, with
/// `slide`, slid 0.5 mm along it): at rest for 0.2 s, then ramping from 0 to twice `expect` in 2 s.
fn rig_limit(force_n: f64, mass_g: f64, dir: rapier3d::prelude::Vector, expect: f64, slide: bool) -> Option<f64> {
    let mut r = rig::with_part(force_n, mass_g);
    while r.t < 0.2 {
        r.step(dir * 0.0);
    }
    assert!(!r.fell(), "{force_n} N holds {mass_g} g at rest");
    while r.t < 2.2 {
        let a = expect * (r.t - 0.2);
        r.step(dir * a as f32);
        let off = if slide { r.cube_on_face_mm()[0].hypot(r.cube_on_face_mm()[1]) > 0.5 } else { r.fell() };
        if off {
            return Some(a);
        }
        // Whatever the motion, the face never sinks into the part.
        assert!(r.cube_on_face_mm()[2] <= 0.5, "the cube's top {:?} mm above the face", r.cube_on_face_mm());
    }
    None
}

const G: f64 = 9.81;

#[test]
fn on_the_rig_a_part_comes_off_where_its_inertia_beats_the_pull() {
    let up = rapier3d::prelude::Vector::Z;
    for f in [5.0, 10.0, 20.0] {
        let m = 0.1;
        let expect = (f - m * G) / m; // F − m·g = m·a
        let a = rig_limit(f, 100.0, up, expect, false).expect("it comes off");
        println!("{f} N: off at {a:.1} m/s² (the model {expect:.1})");
        assert!((a / expect - 1.0).abs() <= 0.10, "{f} N: off at {a:.1} m/s², the model {expect:.1}");
    }
}

#[test]
fn on_the_rig_a_part_slides_where_its_inertia_beats_the_grip() {
    let side = rapier3d::prelude::Vector::X;
    let friction = armc_robot::Robot::default_robot().magnet.friction;
    for f in [5.0, 10.0, 20.0] {
        let m = 0.1;
        let expect = friction * (f - m * G) / m; // m·a = friction · (F − m·g)
        let a = rig_limit(f, 100.0, side, expect, true).expect("it slides");
        println!("{f} N: slid at {a:.1} m/s² (the model {expect:.1})");
        assert!((a / expect - 1.0).abs() <= 0.15, "{f} N: slid at {a:.1} m/s², the model {expect:.1}");
    }
}

#[test]
fn on_the_rig_the_heaviest_part_held_at_rest_weighs_the_holding_force() {
    for f in [3.0, 5.0, 10.0, 20.0] {
        // Held for a second, or not: halve the interval 10 times.
        let held = |mass_g: f64| {
            let mut r = rig::with_part(f, mass_g);
            let mut fell = false;
            while r.t < 1.0 {
                r.step(rapier3d::prelude::Vector::ZERO);
                fell |= r.fell();
            }
            !fell
        };
        let (mut lo, mut hi) = (10.0, 3000.0);
        assert!(held(lo) && !held(hi));
        for _ in 0..10 {
            let mid = (lo + hi) / 2.0;
            if held(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let model = f / G * 1000.0;
        println!("{f} N holds {lo:.0} g at rest (the model {model:.0} g)");
        assert!((lo / model - 1.0).abs() <= 0.10, "{f} N holds up to {lo:.0} g; the model {model:.0} g");
    }
}

/// A pick and place at 20 mm/s and a fifth of the acceleration, the magnet on at the part.
fn slow_transfer(pick: [f64; 3], place: [f64; 3]) -> String {
    let p = |v: [f64; 3], dz: f64| format!("POSE({}mm, {}mm, {}mm)", v[0], v[1], v[2] + dz);
    let l = "V=20mm/s ACC=20%";
    format!(
        "PROC main()\n  MOVJ {above}\n  MOVL {pick} {l}\n  MAGNET ON\n  WAIT 300ms\n  MOVL {above} {l}\n  \
         MOVL {over} {l}\n  MOVL {place} {l}\n  MAGNET OFF\n  WAIT 300ms\n  MOVL {over} {l}\nEND\n",
        above = p(pick, 30.0),
        pick = p(pick, 0.0),
        over = p(place, 30.0),
        place = p(place, 0.0),
    )
}

#[test]
fn a_weak_magnet_carries_four_fifths_of_its_holding_force_and_loses_a_tenth_more() {
    let mut p = planned(&slow_transfer(PICK, PLACE));
    p.robot.magnet.holding_force_n = 3.0;
    let model_g = 3.0 / G * 1000.0;
    let carried = run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 0.8 * model_g)), "s").unwrap());
    assert!(carried.ok(), "{:?} {:?}", carried.fault, carried.incidents);
    assert!(dist(carried.parts[0].end_mm, [240.0, 100.0, 80.0]) < 3.0, "{:?}", carried.parts[0]);
    let lost = run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 1.1 * model_g)), "s").unwrap());
    assert_eq!(kinds(&lost).first(), Some(&IncidentKind::Lost), "{:?}", lost.incidents);
    assert!(dist(lost.parts[0].end_mm, [240.0, 0.0, 80.0]) < 2.0, "it stays on its stand: {:?}", lost.parts[0]);
    assert!(lost.fault.is_none(), "a lost part is not the arm's fault: {:?}", lost.fault);
}

#[test]
fn the_face_stops_on_a_held_part_never_more_than_half_a_millimetre_in() {
    let (r, seen) =
        simulate_seen(&planned(&transfer(PICK, PLACE, 0.0, 0.0)), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    assert!(r.ok(), "{:?}", r.incidents);
    let mut held_rows = 0;
    for s in seen.iter().filter(|s| s.magnet) {
        let c = s.parts[0].center_mm;
        // The cube under the face (its top within 3 mm of it): its top at most 0.5 mm above it.
        if (c[0] - s.tcp_mm[0]).hypot(c[1] - s.tcp_mm[1]) < 5.0 && (c[2] + 10.0 - s.tcp_mm[2]).abs() < 3.0 {
            held_rows += 1;
            let into = c[2] + 10.0 - s.tcp_mm[2];
            assert!(into <= 0.5, "t = {:.2} s: the face {into:.2} mm inside the cube", s.t);
        }
    }
    assert!(held_rows > 100, "the cube was on the face for {held_rows} rows");
}

#[test]
fn the_magnets_body_and_bracket_move_with_the_arm() {
    use armc_cell::arm::{ArmShapes, Link};
    use armc_runtime::twin::{arm::Arm, magnet};
    let robot = armc_robot::Robot::default_robot();
    let shapes = ArmShapes::from_robot(&robot).unwrap();
    let mut arm = Arm::build(&robot).unwrap();
    // Turn the base and drop the arm a while, motors free: it moves away from HOME.
    for _ in 0..300 {
        arm.drive([2.0, -1.0, 1.0]);
        arm.step();
    }
    let q = arm.coordinates().joints_deg();
    assert!((q[0]).abs() > 5.0, "the arm moved: {q:?}");
    let links = shapes.link_poses(q);
    let want: Vec<_> =
        shapes.pieces.iter().filter(|p| p.link == Link::Magnet).map(|p| shapes.pose_of(p, &links)).collect();
    let got: Vec<_> = arm
        .world
        .colliders
        .iter()
        .filter(|(_, c)| c.collision_groups().memberships == magnet::GROUP)
        .map(|(_, c)| *c.position())
        .collect();
    assert_eq!(got.len(), want.len(), "the magnet's body (four boxes) and its bracket");
    assert!(shapes.pieces.iter().any(|p| p.is_bracket()));
    for (g, w) in got.iter().zip(&want) {
        let d = (g.translation - w.translation).length() * 1000.0;
        assert!(d < 1.0, "a magnet collider {d:.2} mm from where check has it");
    }
    let h = robot.magnet.height_mm as f32 / 1000.0;
    // And the face is the TCP.
    let face = got[0].transform_point(rapier3d::prelude::Vector::new(0.0, 0.0, -h / 2.0));
    let tcp = arm.tcp_mm();
    let d = ((face.x * 1000.0) as f64 - tcp[0])
        .hypot((face.y * 1000.0) as f64 - tcp[1])
        .hypot((face.z * 1000.0) as f64 - tcp[2]);
    assert!(d < 0.5, "the face {d:.2} mm from the TCP");
}

#[test]
fn a_part_the_motors_cannot_lift_is_their_stall_not_a_magnet_failure() {
    // 800 g: the magnet holds 1 kg, the forearm's motor stalls under it.
    let r = simulate(&transfer(PICK, PLACE, 0.0, 0.0), &cell(&cube("a", [240.0, 0.0, 80.0], 800.0)));
    let fault = r.fault.as_ref().expect("a fault");
    assert_eq!(fault.kind, armc_runtime::report::FaultKind::FollowingError);
    assert!(
        fault.message.contains("its motor is stalled") && fault.message.contains("a (800 g) on the magnet"),
        "{}",
        fault.message
    );
    assert!(r.incidents.is_empty(), "no magnet incident: {:?}", r.incidents);
    assert!(r.parts[0].held, "the part is still on the magnet");
}
#[test]
fn a_cube_dropped_beside_another_pushes_it_as_far_as_it_went_and_names_the_drop_its_cause() {
    // Let go over the pedestal's edge, a 200 g cube tips off onto the table beside b (10 g) and
    // shoves it.
    let parts = cube("a", [240.0, 0.0, 80.0], 200.0) + &cube("b", [240.0, 155.0, 10.0], 10.0);
    let r = simulate(&transfer(PICK, [240.0, 138.0, 150.0], 0.0, 0.0), &cell(&parts));
    let drop = r.incidents.iter().position(|i| i.kind == IncidentKind::Dropped).expect("dropped");
    let push = r.incidents.iter().find(|i| i.kind == IncidentKind::Pushed).expect("pushed");
    assert_eq!(push.cause, Some(drop), "{:?}", r.incidents);
    assert_eq!(r.incidents[drop].cause, None);
    assert!(push.t_s >= r.incidents[drop].t_s, "{:?}", r.incidents);
    // How far it went, measured: where it rested to where it ended.
    let b = &r.parts[1];
    let went = dist(b.start_mm, b.end_mm);
    let told: f64 = push.message.split("pushed ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    assert!(went > 5.0 && (told - went).abs() <= 1.0, "told {told} mm, measured {went:.1} mm: {}", push.message);
    let to = format!("to ({:.0}, {:.0}, {:.0}) mm", b.end_mm[0], b.end_mm[1], b.end_mm[2]);
    assert!(
        push.message.starts_with("b was pushed ") && push.message.contains("rested at (240, 155, 10) mm"),
        "{}",
        push.message
    );
    assert!(push.message.ends_with(&to), "{} (ended {:?})", push.message, b.end_mm);
}
