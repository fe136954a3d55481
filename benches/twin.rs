//! The twin's speed: simulated seconds per wall second for the pick-and-place example on its
//! scene, at the description's 1 kHz physics. Run with `cargo bench --bench twin`; the
//! real-time factor is the plan's duration (printed once) over the median time.

use armc_cell::scene::Scene;
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_runtime::twin::sim::{run, Options};

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5)]
fn pick_and_place_on_its_scene(b: divan::Bencher) {
    let root = env!("CARGO_MANIFEST_DIR");
    let src = std::fs::read_to_string(format!("{root}/examples/pick_and_place.arm")).unwrap();
    let scene_text = std::fs::read_to_string(format!("{root}/examples/pick_and_place.scene.toml")).unwrap();
    let scene = Scene::from_toml(&scene_text, "scene").unwrap();
    let file = SourceFile::new("pick_and_place.arm", src.as_str());
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let p = plan(c.motion_program().unwrap());
    let simulated = p.duration + armc_runtime::twin::sim::SETTLE_S;
    eprintln!("simulated time per run: {simulated:.3} s at {} Hz physics", p.robot.twin.physics_hz);
    b.bench(|| {
        run(&p, &scene, Options::default(), &mut |_| {}, &mut |_, _| {}).unwrap().sim().map(|s| s.physics_steps)
    });
}
