//! Planner speed: samples per second (inverse kinematics included) and planning a program of
//! 100,000 moves. Run with `cargo bench --bench plan`.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::plan::{plan, Plan};

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

fn program(cells: usize) -> String {
    format!(
        "CONST base = POSE(220mm, -40mm, 120mm)
PROC cell(k: NUMBER)
  MOVJ OFFS(base, (k MOD 4) * 10mm, (k MOD 8) * 10mm, 20mm) VJ=80%
  MOVL OFFS(base, (k MOD 4) * 10mm, (k MOD 8) * 10mm, 0mm) V=50mm/s ZONE=2mm
END
PROC main()
  FOR k = 1 TO {cells} DO
    cell(k)
  END
END
"
    )
}

fn planned(cells: usize) -> Plan {
    let src = program(cells);
    let file = SourceFile::new("bench.arm", src.as_str());
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    plan(c.motion_program().expect("the benchmark program checks"))
}

/// 100,000 samples of a plan that mixes MOVJ, MOVL and blends (a MOVL sample solves IK).
#[divan::bench(counter = divan::counter::ItemsCount::new(100_000usize))]
fn sample_100k(b: divan::Bencher) {
    let p = planned(100);
    let dt = p.duration / 100_000.0;
    b.bench(|| p.samples(dt).take(100_000).map(|s| s.joints[0]).sum::<f64>());
}

#[divan::bench(sample_count = 10)]
fn plan_100k_moves(b: divan::Bencher) {
    let src = program(50_000);
    let file = SourceFile::new("bench.arm", src.as_str());
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let mp = c.motion_program().expect("the benchmark program checks").clone();
    assert_eq!(mp.motions.len(), 100_000);
    b.bench(|| plan(&mp).segments.len());
}
