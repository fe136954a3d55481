//! The mirror's cost: ticks per second `Mirror::observe` sustains over the pick-and-place
//! example's plan, observed as telemetry arrives (every 5 ticks, 50 ms). Real time needs 100
//! ticks per second; divan prints the rate as items (ticks) per second. Run with
//! `cargo bench --bench mirror`.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_runtime::mirror::Mirror;

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5)]
fn pick_and_place_observed_every_50_ms(b: divan::Bencher) {
    let root = env!("CARGO_MANIFEST_DIR");
    let src = std::fs::read_to_string(format!("{root}/examples/pick_and_place.arm")).unwrap();
    let file = SourceFile::new("pick_and_place.arm", src.as_str());
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let p = plan(c.motion_program().unwrap());
    let ticks = (p.duration / 0.01).ceil() as usize + 1;
    eprintln!("{ticks} ticks per run ({:.2} s of plan) at {} Hz physics", p.duration, p.robot.twin.physics_hz);
    b.counter(divan::counter::ItemsCount::new(ticks)).bench(|| {
        let mut m = Mirror::new(&p.robot, &p).unwrap();
        let home = p.robot.home.joints_deg;
        for tick in (0..=ticks).step_by(5) {
            divan::black_box(m.observe(tick, home));
        }
        m.gap()
    });
}
