//! E302 along MOVL paths: the checker skips points it proves reachable, yet reports the same
//! first unreachable point as checking every point 0.5 mm apart, the reference written here.

use armc_lang::{compile, eval, Code, RobotChoice, SourceFile};
use armc_robot::geometry::{dist, lerp};
use armc_robot::Robot;
use proptest::prelude::*;

/// The E302 message's point and fraction for the first unreachable point, checking them all.
fn reference(r: &Robot, a: [f64; 3], b: [f64; 3]) -> Option<String> {
    let n = (dist(a, b) / 0.5).ceil().max(1.0) as usize;
    (1..n).find_map(|k| {
        let t = k as f64 / n as f64;
        let p = lerp(a, b, t);
        r.ik(p).err().map(|_| format!("at ({:.1}, {:.1}, {:.1}) mm, {t:.3} of the way", p[0], p[1], p[2]))
    })
}

fn pose(p: [f64; 3]) -> String {
    format!("POSE({:?}mm, {:?}mm, {:?}mm)", p[0], p[1], p[2])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]
    #[test]
    fn the_first_unreachable_point_is_the_one_a_full_check_finds(
        q1 in prop::array::uniform3(0.0..1.0f64), q2 in prop::array::uniform3(0.0..1.0f64),
    ) {
        let r = Robot::default_robot();
        let l = r.limits;
        let joints = |u: [f64; 3]| {
            let at = |range: [f64; 2], f: f64| range[0] + (range[1] - range[0]) * f;
            [at(l.j1_deg, u[0]), at(l.j2_deg, u[1]), at(l.j3_deg, u[2])]
        };
        let (a, b) = (r.fk(joints(q1)), r.fk(joints(q2)));
        prop_assume!(r.ik(a).is_ok() && r.ik(b).is_ok());
        let src = format!("PROC main()\n  MOVJ {}\n  MOVL {} V=50mm/s\nEND\n", pose(a), pose(b));
        let file = SourceFile::new("t.arm", &src);
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        let e302: Vec<&str> =
            c.diagnostics.iter().filter(|d| d.code == Code::E302).map(|d| d.message.as_str()).collect();
        prop_assert!(c.diagnostics.iter().all(|d| d.code == Code::E302), "{:?}", c.diagnostics);
        match reference(&r, a, b) {
            Some(expected) => {
                prop_assert_eq!(e302.len(), 1);
                prop_assert!(e302[0].contains(&expected), "{} does not say {}", e302[0], expected);
            }
            None => prop_assert!(e302.is_empty(), "{:?}", e302),
        }
    }
}
