//! Kinematics against the reference values and as properties: IK inverts FK across the limits,
//! no point the arm can reach is ever refused (a dense scan of joint space), and the closed-form
//! FK is the product of the DH transforms.

use armc_robot::kinematics::{IkError, ReachCheck};
use armc_robot::{Joints, Robot};
use proptest::prelude::*;

fn robot() -> Robot {
    Robot::default_robot()
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn reference_values() {
    let r = robot();
    for (q, p) in [
        ([0.0, 90.0, -90.0], [234.000, 0.0, 227.000]),
        ([0.0, 70.0, -100.0], [260.478, 0.0, 145.359]),
        ([20.0, 80.0, -90.0], [239.818, 87.287, 199.423]),
    ] {
        assert!(close(r.fk(q), p, 5e-4), "FK{q:?} = {:?}", r.fk(q));
    }
    let q = r.ik([240.0, 85.0, 200.0]).unwrap().to_array();
    assert!(close(q, [19.50, 80.29, -90.11], 0.005), "{q:?}");
}

/// Joint angles inside every limit, φ included.
fn legal_joints() -> impl Strategy<Value = [f64; 3]> {
    let r = robot();
    let (l1, l2, l3, lp) = (r.limits.j1_deg, r.limits.j2_deg, r.limits.j3_deg, r.limits.phi_deg);
    (l1[0]..=l1[1], l2[0]..=l2[1], 0.0..=1.0f64).prop_filter_map("φ within its limits", move |(j1, j2, t)| {
        let lo = l3[0].max(lp[0] - j2);
        let hi = l3[1].min(lp[1] - j2);
        (lo <= hi).then_some([j1, j2, lo + t * (hi - lo)])
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn ik_inverts_fk_across_the_limits(q in legal_joints()) {
        let r = robot();
        let back = r.ik(r.fk(q)).unwrap().to_array();
        prop_assert!(close(back, q, 1e-9), "{q:?} -> {back:?}");
    }

    #[test]
    fn fk_inverts_ik_for_reachable_points(x in 100.0..350.0f64, y in -250.0..250.0f64, z in 0.0..300.0f64) {
        let r = robot();
        if let Ok(q) = r.ik([x, y, z]) {
            prop_assert!(close(r.fk(q), [x, y, z], 1e-9));
            prop_assert!(r.check_limits(q).is_ok());
        }
    }

    #[test]
    fn too_far_and_too_close_are_geometric_facts(x in -500.0..500.0f64, y in -500.0..500.0f64, z in -300.0..500.0f64) {
        let r = robot();
        let g = &r.geometry;
        let rw = x.hypot(y) - g.tool_dx_mm;
        let zw = z - g.d1_mm - g.tool_dz_mm;
        let d = rw.hypot(zw);
        match r.ik([x, y, z]) {
            Err(IkError::TooFar { by_mm }) => prop_assert!(d > g.d2_mm + g.d3_mm && (by_mm - (d - g.d2_mm - g.d3_mm)).abs() < 1e-9),
            Err(IkError::TooClose { .. }) => prop_assert!(d < (g.d2_mm - g.d3_mm).abs()),
            Err(IkError::Limit(b)) => prop_assert!(b.by > 0.0),
            Err(IkError::NotFinite) => prop_assert!(false),
            Ok(_) => prop_assert!(d <= g.d2_mm + g.d3_mm + 1e-9),
        }
    }
}

/// Every point the arm reaches with legal joint angles is accepted by IK: so a refused point
/// is really unreachable (on a 0.5-degree grid over the whole joint space, φ limits included).
#[test]
fn no_reachable_point_is_refused() {
    let r = robot();
    let (l1, l2, l3) = (r.limits.j1_deg, r.limits.j2_deg, r.limits.j3_deg);
    let mut checked = 0;
    let steps = |l: [f64; 2], d: f64| ((l[1] - l[0]) / d).round() as usize;
    for a in 0..=steps(l1, 5.0) {
        let j1 = l1[0] + a as f64 * 5.0;
        for b in 0..=steps(l2, 0.5) {
            let j2 = (l2[0] + b as f64 * 0.5).min(l2[1]);
            for c in 0..=steps(l3, 0.5) {
                let j3 = (l3[0] + c as f64 * 0.5).min(l3[1]);
                let q = [j1, j2, j3];
                if r.check_limits(q).is_err() {
                    continue;
                }
                let p = r.fk(q);
                let back = r.ik(p);
                assert!(back.is_ok(), "{q:?} reaches {p:?} but IK refuses it: {back:?}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50_000, "{checked}");
}

#[test]
fn the_workspace_matches_robot_md() {
    // robot.md: at z = 90 mm the reachable radius is about 181…300 mm; at 150 mm about 150…324.
    let r = robot();
    let reach = |z: f64| {
        let rs: Vec<f64> = (0..4000).map(|k| k as f64 * 0.1).filter(|&x| r.ik([x, 0.0, z]).is_ok()).collect();
        (rs[0], rs[rs.len() - 1])
    };
    let (lo, hi) = reach(90.0);
    assert!((lo - 181.0).abs() < 2.0 && (hi - 300.0).abs() < 2.0, "{lo} {hi}");
    let (lo, hi) = reach(150.0);
    assert!((lo - 150.0).abs() < 2.0 && (hi - 324.0).abs() < 2.0, "{lo} {hi}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20000, ..ProptestConfig::default() })]

    /// The fast path check agrees with IK everywhere, boundaries included.
    #[test]
    fn the_fast_reach_check_agrees_with_ik(x in 0.0..400.0f64, y in -300.0..300.0f64, z in -50.0..350.0f64) {
        let r = robot();
        let fast = ReachCheck::new(&r.geometry, &r.limits);
        prop_assert_eq!(fast.reachable([x, y, z]), r.ik([x, y, z]).is_ok());
    }

    #[test]
    fn the_fast_reach_check_agrees_next_to_the_boundary(q in legal_joints(), dx in -0.01..0.01f64, dz in -0.01..0.01f64) {
        let r = robot();
        let fast = ReachCheck::new(&r.geometry, &r.limits);
        // Points of the limit surfaces: push a coordinate onto its limit, then nudge.
        let mut q = q;
        q[0] = r.limits.j1_deg[1];
        let p = r.fk(q);
        let p = [p[0] + dx, p[1], p[2] + dz];
        prop_assert_eq!(fast.reachable(p), r.ik(p).is_ok());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, ..ProptestConfig::default() })]

    /// The closed form (the fast path) is the DH chain's product plus the tool offset, for any
    /// angles, and the TCP's pose turns with j1.
    #[test]
    fn the_closed_form_fk_is_the_dh_product(j1 in -180.0..180.0f64, j2 in -180.0..180.0f64, j3 in -180.0..180.0f64) {
        let g = robot().geometry;
        let q = Joints::new(j1, j2, j3);
        let closed = g.fk(q);
        let dh = g.dh_tool(q);
        for k in 0..3 {
            prop_assert!((dh.translation.vector[k] - closed[k]).abs() < 1e-9, "{q:?}: {closed:?} vs {dh:?}");
        }
        let m = g.dh_matrix(q);
        prop_assert!((m[(1, 3)] - closed[1]).abs() < 1e-9);
        let pose = g.tool_pose(q);
        prop_assert!((pose.rotation.angle_to(&dh.rotation)).abs() < 1e-9);
        // The DH frames' z axes: the base's for joint 1, horizontal for joints 2 and 3.
        let [l1, l2, _] = g.dh_table();
        let frame1 = l1.transform(j1);
        let frame2 = frame1 * l2.transform(j2);
        prop_assert!(frame1.rotation.transform_vector(&armc_robot::nalgebra::Vector3::z()).z.abs() < 1e-12);
        prop_assert!(frame2.rotation.transform_vector(&armc_robot::nalgebra::Vector3::z()).z.abs() < 1e-12);
    }
}
