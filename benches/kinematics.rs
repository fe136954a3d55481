//! IK speed, and evaluating + checking a program with 100,000 motion statements.
//! Run with `cargo bench --bench kinematics`.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_robot::Robot;

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

/// 1,000 reachable points spread over the workspace.
fn points(r: &Robot) -> Vec<[f64; 3]> {
    (0..1000)
        .map(|k| {
            let t = k as f64 / 1000.0;
            r.fk([-40.0 + 80.0 * t, 60.0 + 50.0 * (t * 7.0).fract(), -100.0 + 30.0 * (t * 13.0).fract()])
        })
        .filter(|p| r.ik(*p).is_ok())
        .collect()
}

#[divan::bench(counter = divan::counter::ItemsCount::new(1000usize))]
fn ik_1000_points(b: divan::Bencher) {
    let r = Robot::default_robot();
    let pts = points(&r);
    b.bench(|| pts.iter().filter(|p| r.ik(divan::black_box(**p)).is_ok()).count());
}

#[divan::bench(counter = divan::counter::ItemsCount::new(1000usize))]
fn fk_1000_points(b: divan::Bencher) {
    let r = Robot::default_robot();
    let qs: Vec<armc_robot::Joints> = points(&r).iter().map(|p| r.ik(*p).unwrap()).collect();
    b.bench(|| qs.iter().map(|q| r.fk(divan::black_box(*q))[0]).sum::<f64>());
}

/// 100,000 motion statements from loops: MOVJ and short MOVL moves, as a palletizing cell.
const PROGRAM: &str = "
CONST base = POSE(220mm, -40mm, 120mm)
PROC cell(k: NUMBER)
  MOVJ OFFS(base, (k MOD 4) * 10mm, (k MOD 8) * 10mm, 20mm) VJ=80% ZONE=5mm
  MOVL OFFS(base, (k MOD 4) * 10mm, (k MOD 8) * 10mm, 0mm) V=50mm/s
END
PROC main()
  FOR k = 1 TO 50000 DO
    cell(k)
  END
END
";

#[divan::bench(sample_count = 20)]
fn evaluate_and_check_100k_moves(b: divan::Bencher) {
    let file = SourceFile::new("bench.arm", PROGRAM);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    assert_eq!(c.motion_program().unwrap().motions.len(), 100_000);
    b.bench(|| {
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        c.motion_program().map(|p| p.motions.len())
    });
}
