//! Prints a plan piece by piece (each corner and body: length, limits, entry/exit speed, time),
//! and with two more arguments the joints' speeds and accelerations every ms between two times:
//! `cargo run -p armc-planner --example dump FILE.arm [FROM TO]`. A tool for planner work.
use armc_lang::{compile, eval, RobotChoice, SourceFile};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let src = std::fs::read_to_string(&path).unwrap();
    let file = SourceFile::new("p.arm", &src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let p = armc_planner::build::plan(c.motion_program().unwrap());
    for s in &p.segments {
        println!("{:?} line {} t {:.3}-{:.3} zone {:?}", s.kind, s.line, s.t_start, s.t_end, s.zone_mm);
        for pc in &s.pieces {
            println!(
                "   corner={} len={:.3} lim=({:.2},{:.1},{:.1}) vin={:.2} vout={:.2} peak={:.2} dur={:.3} rho={:.3}",
                pc.corner,
                pc.len,
                pc.lim.v,
                pc.lim.a,
                pc.lim.j,
                pc.profile.v_in,
                pc.profile.v_out,
                pc.profile.peak,
                pc.t1 - pc.t0,
                pc.rho
            );
        }
    }
    println!("duration {:.3}", p.duration);
    for d in &p.diagnostics {
        println!("{:?} {}", d.code, d.message);
    }
    if let (Some(a), Some(b)) = (std::env::args().nth(2), std::env::args().nth(3)) {
        let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
        let mut t = a;
        while t <= b {
            let s = p.sample(t);
            let c = s.joint_accels.actuated();
            let v = s.joint_speeds.actuated();
            println!("t={:.4} v=({:.3},{:.3},{:.3}) a=({:.3},{:.3},{:.3})", t, v[0], v[1], v[2], c[0], c[1], c[2]);
            t += 0.001;
        }
    }
}
#[allow(dead_code)]
fn unused() {}
