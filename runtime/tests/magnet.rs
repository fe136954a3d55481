//! The twin's magnet is a force, not a weld, and the twin says what happens to the parts: each
//! test runs a small program in a small cell (pedestals 70 mm high, 20 mm steel cubes of 63 g)
//! and checks where the parts end and which incidents the run reports.

use armc_cell::scene::Scene;
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::Plan;
use armc_runtime::report::{IncidentKind, RunReport};
use armc_runtime::twin::sim::{run, Options};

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
    let r = simulate(&transfer(PICK, [240.0, 100.0, 180.0], 0.0, 0.0), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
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
    assert!((h - 90.0).abs() <= 1.5, "{}", d.message);
    assert_eq!(d.line, Some(10), "the MAGNET OFF's line");
    assert_eq!(d.cause, None, "a drop is a root");
    // Not "pushed from where it rested" at the release point: it never rested there.
    assert!(!kinds(&r).contains(&IncidentKind::Pushed), "{:?}", r.incidents);
}

#[test]
fn a_cube_let_go_over_the_pedestals_edge_is_told_where_it_really_lands() {
    // Let go 60 mm up with its centre 18 mm beyond the pedestal's edge (the pedestal spans
    // y = 80…120): it tips off and falls to the table, 150 mm below its bottom then.
    let r = simulate(&transfer(PICK, [240.0, 138.0, 150.0], 0.0, 0.0), &cell(&cube("a", [240.0, 0.0, 80.0], 63.0)));
    let d = r.incidents.iter().find(|i| i.kind == IncidentKind::Dropped).expect("dropped");
    // The table named as the table (as `check` names it), not as a fixture.
    assert!(d.message.ends_with("onto the table"), "{}", d.message);
    let h: f64 = d.message.split("fell ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    let end = r.parts[0].end_mm;
    // The fall is where it came to rest: its bottom then (its centre less 10 mm, if it lies flat).
    assert!((h - (130.0 - (end[2] - 10.0))).abs() <= 12.0, "{} (ended at {end:?})", d.message);
}

#[test]
fn a_part_heavier_than_the_holding_force_is_lost() {
    // 1.5 kg of steel: 14.7 N of weight against the 10 N the magnet holds.
    let r = simulate(&transfer(PICK, PLACE, 0.0, 0.0), &cell(&cube("a", [240.0, 0.0, 80.0], 1500.0)));
    assert!(
        kinds(&r).contains(&IncidentKind::Lost) || kinds(&r).contains(&IncidentKind::NothingPicked),
        "{:?}",
        r.incidents
    );
    assert!(dist(r.parts[0].end_mm, [240.0, 0.0, 80.0]) < 2.0, "it stays where it was: {:?}", r.parts[0]);
}

#[test]
fn a_weak_magnet_lets_the_cube_slip_on_a_fast_swing() {
    let mut p = planned(&transfer(PICK, PLACE, 0.0, 0.0));
    p.robot.magnet.holding_force_n = 0.8; // grip 0.4 · (0.8 − 0.62) N: 1.1 m/s² of sideways pull
    let r = run_plan(&p, &Scene::from_toml(&cell(&cube("a", [240.0, 0.0, 80.0], 63.0)), "s").unwrap());
    let k = kinds(&r);
    assert_eq!(k.first(), Some(&IncidentKind::Slipped), "{:?}", r.incidents);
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
    let r = simulate(&transfer(PICK, [240.0, 112.0, 180.0], 0.0, 0.0), &cell(&parts));
    let k = kinds(&r);
    assert_eq!(k.first(), Some(&IncidentKind::Dropped), "{:?}", r.incidents);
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
