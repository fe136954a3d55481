//! The digital twin end to end: rapier physics, the motor models and the firmware's
//! controller following plans, the magnet moving parts, faults and determinism.

use armc_cell::scene::Scene;
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::Plan;
use armc_runtime::report::{RunReport, TraceRow};
use armc_runtime::twin::sim::{run, Options};

fn planned(src: &str) -> Plan {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    plan(c.motion_program().unwrap())
}

fn simulate(src: &str, scene: &Scene) -> (RunReport, Vec<TraceRow>) {
    let p = planned(src);
    let mut rows = Vec::new();
    let r = run(&p, scene, Options::default(), &mut |row| rows.push(*row), &mut |_, _| {}).unwrap();
    (r, rows)
}

#[test]
fn the_arm_follows_a_joint_move_and_holds_home_under_gravity() {
    let (r, rows) = simulate(
        "PROC main()\n  WAIT 0.5s\n  MOVJ JOINTS(30deg, 70deg, -100deg)\n  MOVJ HOME\nEND\n",
        &Scene::default(),
    );
    eprintln!("{r:?}");
    assert!(r.ok(), "{:?}", r.fault);
    assert!(r.max_tracking_error_deg.iter().all(|e| *e < 5.0), "{:?}", r.max_tracking_error_deg);
    for (a, b) in r.final_joints_deg.to_array().into_iter().zip([0.0, 90.0, -90.0]) {
        assert!((a - b).abs() < 1.0, "{:?}", r.final_joints_deg);
    }
    assert!(rows.len() > 30);
}

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn pick_and_place_moves_every_cube_to_its_pallet_slot() {
    let scene = Scene::from_toml(&example("pick_and_place.scene.toml"), "scene").unwrap();
    let (r, _) = simulate(&example("pick_and_place.arm"), &scene);
    eprintln!("{:#?}", r);
    assert!(r.ok(), "{:?}", r.fault);
    // Slots: pallet (240, 140) − ((i MOD 2)·40, (i DIV 2)·40), the far ones first; cube centres
    // 10 mm below the top.
    for (i, p) in r.parts.iter().enumerate() {
        let slot = [240.0 - (i % 2) as f64 * 40.0, 140.0 - (i / 2) as f64 * 40.0, 80.0];
        let d = armc_robot::geometry::dist(p.end_mm, slot);
        assert!(d < 4.0, "{} ended at {:?}, {d:.1} mm from its slot {slot:?}", p.name, p.end_mm);
        assert!(!p.held);
    }
    assert_eq!(r.parts_moved(), 4);
}

#[test]
fn a_part_heavier_than_the_motors_can_lift_ends_in_a_following_error() {
    let mut scene = Scene::from_toml(&example("pick_and_place.scene.toml"), "scene").unwrap();
    scene.parts[0].mass_g = 3000.0; // 3 kg of steel on a hobby servo arm
    let mut p = planned(&example("pick_and_place.arm"));
    p.robot.magnet.holding_force_n = 100.0; // a magnet that holds it: the motors give up first
    let mut rows = Vec::new();
    let r = run(&p, &scene, Options::default(), &mut |row| rows.push(*row), &mut |_, _| {}).unwrap();
    let f = r.fault.as_ref().expect("a following-error fault");
    assert_eq!(f.kind.as_str(), "following_error");
    assert!(f.message.contains("lags its setpoint"), "{}", f.message);
    // It happens while lifting the first cube, not at the end of the program.
    assert!(f.at_s < 8.0, "{}", f.at_s);
    assert!(rows.last().unwrap().t <= f.at_s + 1e-9);
}

#[test]
fn twin_runs_are_deterministic() {
    let scene = Scene::from_toml(&example("pick_and_place.scene.toml"), "scene").unwrap();
    let (a, ra) = simulate(&example("pick_and_place.arm"), &scene);
    let (b, rb) = simulate(&example("pick_and_place.arm"), &scene);
    assert_eq!(a, b);
    assert_eq!(ra, rb);
}

#[test]
fn every_example_runs_on_the_twin() {
    let dir = format!("{}/../examples", env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "arm") {
            let (r, _) = simulate(&std::fs::read_to_string(&path).unwrap(), &Scene::default());
            assert!(r.ok(), "{}: {:?}", path.display(), r.fault);
            n += 1;
        }
    }
    assert!(n >= 5);
}

#[test]
fn scenes_refuse_nonsense() {
    assert!(Scene::from_toml("[[parts]]\nname='a'\nsize_mm=[0,1,1]\nmass_g=1\ncenter_mm=[0,0,0]\n", "s")
        .unwrap_err()
        .contains("size_mm"));
    assert!(Scene::from_toml("[[parts]]\nname='a'\nsize_mm=[1,1,1]\nmass_g=-1\ncenter_mm=[0,0,0]\n", "s")
        .unwrap_err()
        .contains("mass_g"));
    assert!(Scene::from_toml("colour = 'red'\n", "s").is_err());
}
