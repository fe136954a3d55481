//! The reach test's clearance: every point closer to a clearly reachable point than its
//! clearance is reachable by the full IK, so a path checker may skip the points in between.

use armc_robot::kinematics::ReachCheck;
use armc_robot::Robot;
use proptest::prelude::*;

/// 26 directions: the cube's faces, edges and corners, normalised.
fn directions() -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                if (dx, dy, dz) != (0, 0, 0) {
                    let n = ((dx * dx + dy * dy + dz * dz) as f64).sqrt();
                    out.push([dx as f64 / n, dy as f64 / n, dz as f64 / n]);
                }
            }
        }
    }
    out
}

#[test]
fn every_point_within_the_clearance_is_reachable() {
    let r = Robot::default_robot();
    let check = ReachCheck::new(&r.geometry, &r.limits);
    let dirs = directions();
    let (mut clear, mut near_boundary) = (0usize, 0usize);
    // A 4 mm grid over a box holding the whole workspace.
    for i in 0..100 {
        for j in -75..75 {
            for k in -10..90 {
                let p = [i as f64 * 4.0, j as f64 * 4.0, k as f64 * 4.0];
                let m = check.clearance(p);
                if m <= 0.0 {
                    continue;
                }
                clear += 1;
                assert!(r.ik(p).is_ok(), "{p:?} has clearance {m} but is not reachable");
                let mut all_in_at_twice = true;
                for d in &dirs {
                    for f in [0.5, 0.999_999] {
                        let q = [p[0] + d[0] * m * f, p[1] + d[1] * m * f, p[2] + d[2] * m * f];
                        assert!(r.ik(q).is_ok(), "{q:?} is {} mm from {p:?} (clearance {m}) but not reachable", m * f);
                    }
                    let q = [p[0] + d[0] * m * 2.0 + 2.0, p[1] + d[1] * m * 2.0, p[2] + d[2] * m * 2.0 + 2.0];
                    all_in_at_twice &= r.ik(q).is_ok();
                }
                near_boundary += usize::from(!all_in_at_twice);
            }
        }
    }
    // Not vacuous: many points have a clearance, and it is not wildly smaller than the truth
    // for many of them (a point at twice the clearance is often outside).
    assert!(clear > 20_000, "only {clear} points with a clearance");
    assert!(near_boundary > clear / 10, "{near_boundary} of {clear}");
}

proptest! {
    /// Points drawn in joint space (so that most are reachable), moved by less than their clearance.
    #[test]
    fn random_points_within_the_clearance_are_reachable(
        j1 in -45.0..45.0f64, j2 in 42.5..125.0f64, j3 in -145.0..-60.0f64,
        u in -1.0..1.0f64, v in -1.0..1.0f64, w in -1.0..1.0f64, f in 0.0..1.0f64,
    ) {
        let r = Robot::default_robot();
        let check = ReachCheck::new(&r.geometry, &r.limits);
        let p = r.fk([j1, j2, j3]);
        let m = check.clearance(p);
        let n = (u * u + v * v + w * w).sqrt();
        prop_assume!(m > 0.0 && n > 1e-3);
        let s = m * f / n;
        let q = [p[0] + u * s, p[1] + v * s, p[2] + w * s];
        prop_assert!(r.ik(q).is_ok(), "{:?} within the clearance {} of {:?}", q, m, p);
    }
}
