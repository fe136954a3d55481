//! Planner speed: samples per second (inverse kinematics included), planning a program of
//! 100,000 moves, and planning a drawn path of N short zoned MOVLs (N = 1,000 and 10,000: the
//! time per move stays flat if planning is linear). Run with `cargo bench --bench plan`.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::Plan;

// The same allocator as the armc binary, counted (divan reports each benchmark's allocations and
// the most bytes alive at once, so memory that grows with the moves shows).
#[global_allocator]
static GLOBAL: divan::AllocProfiler<mimalloc::MiMalloc> = divan::AllocProfiler::new(mimalloc::MiMalloc);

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

/// A drawn path: `moves` short MOVLs (2 to 2.8 mm) that fly by every point, zig-zagging up and
/// down a 2 mm by 78 mm strip at a pen's height, between a MOVJ and a pen-up at rest.
fn drawn(moves: usize) -> String {
    format!(
        "CONST start = POSE(230mm, -40mm, 100mm)
FUNC point(k: NUMBER): POSE
  CONST row = (k DIV 2) MOD 80
  RETURN OFFS(start, (k MOD 2) * 2mm, MIN(row, 79 - row) * 2mm, 0mm)
END
PROC main()
  MOVJ start
  FOR k = 1 TO {moves} DO
    MOVL point(k) V=100mm/s ZONE=0.5mm
  END
  MOVL OFFS(CURPOS(), 0mm, 0mm, 30mm) V=60mm/s
END
"
    )
}

/// Planning N short zoned MOVLs; the program is compiled once, outside the timed part.
#[divan::bench(args = [1_000, 10_000], sample_count = 10)]
fn plan_drawn_path(b: divan::Bencher, moves: usize) {
    let src = drawn(moves);
    let file = SourceFile::new("drawn.arm", src.as_str());
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let mp = c.motion_program().expect("the drawn path checks").clone();
    assert_eq!(mp.motions.len(), moves + 2);
    b.counter(divan::counter::ItemsCount::new(moves)).bench(|| plan(&mp).segments.len());
}
