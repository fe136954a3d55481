//! Zones do what the program says: the corner path begins where the programmed path enters the
//! zone's sphere and ends where the next path leaves it, stays inside the sphere, keeps every
//! limit, and a zone never makes a program slower than FINE.

use armc_lang::diag::Code;
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::Plan;
use armc_robot::geometry::dist;
use armc_robot::kinematics::Point;
use proptest::prelude::*;

fn plan_src(src: &str) -> Plan {
    let file = SourceFile::new("z.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let Some(mp) = c.motion_program() else {
        let first: Vec<_> = c.diagnostics.iter().filter(|d| d.is_error()).take(3).map(|d| d.message.clone()).collect();
        panic!("does not check: {first:?}\n{}", &src[..src.len().min(400)]);
    };
    plan(mp)
}

/// A 100 mm square at 100 mm above the base, drawn with one zone (or FINE) at every corner.
fn square(v: f64, zone: &str) -> String {
    let mut s = String::from("PROC main()\n  MOVL POSE(185mm, -50mm, 100mm) V=100mm/s\n");
    for (x, y) in [(285, -50), (285, 50), (185, 50), (185, -50)] {
        s += &format!("  MOVL POSE({x}mm, {y}mm, 100mm) V={v}mm/s {zone}\n");
    }
    s += &format!("  MOVL POSE(285mm, -50mm, 100mm) V={v}mm/s\nEND\n");
    s
}

const CORNERS: [Point; 4] = [[285.0, -50.0, 100.0], [285.0, 50.0, 100.0], [185.0, 50.0, 100.0], [185.0, -50.0, 100.0]];

fn distance_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let l2 = ab.iter().map(|x| x * x).sum::<f64>();
    let t = (ap.iter().zip(ab).map(|(x, y)| x * y).sum::<f64>() / l2).clamp(0.0, 1.0);
    dist(p, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]])
}

/// Sampled every millisecond: every point of the square's path is on a programmed side, or
/// inside the zone's sphere of the corner it is cutting. Returns, per corner, the distances from
/// the corner where the path leaves the programmed sides and where it rejoins them.
fn corner_geometry(p: &Plan, zone: f64) -> Vec<(f64, f64)> {
    let home = p.robot.fk(p.robot.home.joints_deg);
    let mut sides = vec![(home, CORNERS[3])];
    sides.extend((0..5).map(|k| (CORNERS[(k + 3) % 4], CORNERS[k % 4])));
    // A corner path leaves a side with zero curvature, so it stays very close to it at first.
    let on_side = |q: Point| sides.iter().any(|(a, b)| distance_to_segment(q, *a, *b) < 1e-6);
    let mut out = vec![(f64::INFINITY, f64::INFINITY); 4];
    let samples: Vec<_> = p.samples(0.001).collect();
    for w in samples.windows(2) {
        let (q0, q1) = (w[0].tcp, w[1].tcp);
        let (s0, s1) = (on_side(q0), on_side(q1));
        if !s1 {
            let near = CORNERS.iter().map(|c| dist(q1, *c)).fold(f64::INFINITY, f64::min);
            assert!(
                near <= zone + 1e-6,
                "at t={} the path is {near} mm from every corner, outside the {zone} mm zone",
                w[1].t
            );
        }
        if s0 != s1 {
            // The point of leaving (or rejoining) a side: the last (first) point on it.
            let q = if s0 { q0 } else { q1 };
            let k = (0..4).min_by(|&a, &b| dist(q, CORNERS[a]).total_cmp(&dist(q, CORNERS[b]))).unwrap();
            let d = dist(q, CORNERS[k]);
            if s0 {
                out[k].0 = d;
            } else {
                out[k].1 = d;
            }
        }
    }
    out
}

#[test]
fn the_corner_path_begins_and_ends_on_the_zone_sphere_at_low_and_high_speed() {
    for (v, z) in [(50.0, 5.0), (50.0, 20.0), (150.0, 20.0), (250.0, 20.0), (250.0, 30.0)] {
        let p = plan_src(&square(v, &format!("ZONE={z}mm")));
        let corners = corner_geometry(&p, z);
        // The fourth corner is flown by too; the path ends on the first side again.
        for (k, (enter, leave)) in corners.iter().enumerate() {
            // Sampling every ms at up to 250 mm/s places the crossing within 0.25 mm; the
            // planned pieces place it exactly (below).
            assert!(
                (enter - z).abs() < 0.26 && (leave - z).abs() < 0.26,
                "V={v} ZONE={z} corner {k}: {enter} / {leave}"
            );
        }
        for seg in p.segments.iter().filter(|s| s.pieces.first().is_some_and(|c| c.corner)) {
            let c = &seg.pieces[0];
            let target = p.robot.fk(seg.q_start);
            let entry = dist(c.curve.tcp_at(&p.robot, 0.0), target);
            let exit = dist(c.curve.tcp_at(&p.robot, c.len), target);
            assert!((entry - z).abs() < 0.1 && (exit - z).abs() < 0.1, "V={v} ZONE={z}: {entry} / {exit}");
        }
        assert_eq!(p.segments.iter().filter(|s| s.zone_mm == Some(z)).count(), 4, "V={v} ZONE={z}");
    }
}

/// Every corner path of a plan begins and ends within 0.1 mm of its zone's sphere and stays within
/// `slack` of it; returns how many there are.
fn check_corners(p: &Plan, slack: f64) -> usize {
    let mut corners = 0;
    for (i, seg) in p.segments.iter().enumerate() {
        let Some(c) = seg.pieces.first().filter(|c| c.corner) else { continue };
        corners += 1;
        let z = p.segments[i - 1].zone_mm.unwrap();
        let target = p.robot.fk(seg.q_start);
        assert!((dist(c.curve.tcp_at(&p.robot, 0.0), target) - z).abs() < 0.1);
        assert!((dist(c.curve.tcp_at(&p.robot, c.len), target) - z).abs() < 0.1);
        for k in 0..=200 {
            let q = c.curve.tcp_at(&p.robot, c.len * k as f64 / 200.0);
            assert!(dist(q, target) <= z + slack, "the corner leaves its sphere: {}", dist(q, target));
        }
    }
    corners
}

#[test]
fn a_movj_corner_follows_the_same_rule_on_the_tcp_path() {
    let src = "PROC main()\n  MOVJ POSE(200mm, -80mm, 120mm) ZONE=30mm\n  MOVJ POSE(240mm, 60mm, 90mm) ZONE=10mm\n  MOVL POSE(180mm, 60mm, 90mm) V=100mm/s\nEND\n";
    let p = plan_src(src);
    assert_eq!(check_corners(&p, 1e-6), 2);
}

/// Every limit at every millisecond, and acceleration continuous (jerk within its limit).
fn assert_limits(p: &Plan) {
    let m = &p.robot.motion;
    let samples: Vec<_> = p.samples(0.001).collect();
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        assert!(p.robot.check_limits(b.joints).map_or_else(|e| e.by < 1e-6, |_| true), "t={}", b.t);
        let (va, vb) = (a.joint_speeds.actuated(), b.joint_speeds.actuated());
        let (aa, ab) = (a.joint_accels.actuated(), b.joint_accels.actuated());
        let h = b.t - a.t;
        for k in 0..3 {
            assert!(vb[k].abs() <= m.max_speed_deg_s[k] * (1.0 + 1e-6), "t={} speed {k}", b.t);
            assert!(ab[k].abs() <= m.max_accel_deg_s2[k] * (1.0 + 1e-6), "t={} accel {k}", b.t);
            if h > 1e-6 {
                assert!(((ab[k] - aa[k]) / h).abs() <= m.max_jerk_deg_s3[k] * 1.001, "t={} jerk {k}", b.t);
                assert!((vb[k] - va[k]).abs() <= m.max_accel_deg_s2[k] * h * 1.01 + 1e-9, "t={} speed jump {k}", b.t);
            }
        }
        // The TCP limit binds lines, arcs and their corners (not joint moves).
        let seg = &p.segments[p.segments.partition_point(|s| s.t_start <= a.t).saturating_sub(1)];
        let on_tcp_path = seg.t_end >= b.t && seg.pieces.iter().all(|c| c.curve.is_tcp());
        if h > 1e-6 && on_tcp_path {
            let v = dist(a.tcp, b.tcp) / h;
            assert!(v <= m.max_tcp_speed_mm_s * 1.01, "t={} TCP speed {v}", b.t);
        }
    }
}

#[test]
fn the_blend_keeps_every_limit() {
    for (v, z) in [(50.0, 5.0), (150.0, 20.0), (250.0, 20.0), (250.0, 30.0)] {
        assert_limits(&plan_src(&square(v, &format!("ZONE={z}mm"))));
    }
}

#[test]
fn blended_squares_are_faster_than_fine_at_150_and_250_mm_s() {
    for v in [150.0, 250.0] {
        let fine = plan_src(&square(v, "FINE")).duration;
        let zoned = plan_src(&square(v, "ZONE=20mm")).duration;
        assert!(zoned < 0.98 * fine, "V={v}: ZONE=20mm {zoned} s, FINE {fine} s");
    }
}

/// The measurements: at 50 mm/s ZONE=5mm and ZONE=20mm planned identical paths, and at
/// 250 mm/s ZONE=5mm was slower than FINE.
#[test]
fn regression_zone_size_counts_at_low_speed_and_blending_never_loses_to_stopping() {
    let z5 = plan_src(&square(50.0, "ZONE=5mm"));
    let z20 = plan_src(&square(50.0, "ZONE=20mm"));
    assert!(z20.duration < z5.duration - 0.1, "{} vs {}", z20.duration, z5.duration);
    assert!(corner_geometry(&z5, 5.0).iter().all(|(a, b)| (a - 5.0).abs() < 0.1 && (b - 5.0).abs() < 0.1));
    assert!(corner_geometry(&z20, 20.0).iter().all(|(a, b)| (a - 20.0).abs() < 0.1 && (b - 20.0).abs() < 0.1));
    let fine = plan_src(&square(250.0, "FINE"));
    let z5 = plan_src(&square(250.0, "ZONE=5mm"));
    assert!(z5.duration <= fine.duration + 1e-9, "{} vs {}", z5.duration, fine.duration);
    // So tight a corner at 250 mm/s is slower than a stop: the robot stops, and says why, once.
    let w304: Vec<_> = z5.diagnostics.iter().filter(|d| d.code == Code::W304).collect();
    assert_eq!(w304.len(), 1, "{w304:?}");
    assert!(w304[0].message.contains("4 moves") && w304[0].message.contains("stopping"), "{}", w304[0].message);
}

#[test]
fn thousands_of_short_moves_get_one_w304() {
    let mut s = String::from("PROC main()\n  MOVL POSE(255mm, 0mm, 100mm)\n");
    for k in 1..=2000 {
        let a = k as f64 * 0.01;
        s += &format!(
            "  MOVL POSE({:.3}mm, {:.3}mm, 100mm) V=40mm/s ZONE=5mm\n",
            230.0 + 25.0 * a.cos(),
            25.0 * a.sin()
        );
    }
    s += "  MOVL POSE(250mm, 0mm, 100mm)\nEND\n";
    let p = plan_src(&s);
    let w304: Vec<_> = p.diagnostics.iter().filter(|d| d.code == Code::W304).collect();
    assert_eq!(w304.len(), 1, "{:?}", w304.iter().map(|d| &d.message).collect::<Vec<_>>());
    assert!(w304[0].message.contains("2000 moves"), "{}", w304[0].message);
    assert_eq!(w304[0].span.map(|s| s.start), Some(p.segments[1].span.start));
}

fn program(moves: &[(bool, [f64; 3], f64, Option<f64>)]) -> String {
    let mut s = String::from("PROC main()\n");
    for (linear, p, v, zone) in moves {
        let zone = zone.map_or("FINE".to_string(), |z| format!("ZONE={z:.2}mm"));
        if *linear {
            s += &format!("  MOVL POSE({:.2}mm, {:.2}mm, {:.2}mm) V={v:.1}mm/s {zone}\n", p[0], p[1], p[2]);
        } else {
            s += &format!("  MOVJ POSE({:.2}mm, {:.2}mm, {:.2}mm) VJ={:.0}% {zone}\n", p[0], p[1], p[2], v / 2.5);
        }
    }
    s + "END\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Replacing every ZONE by FINE never makes a program faster.
    #[test]
    fn a_zone_is_never_slower_than_fine(
        moves in proptest::collection::vec(
            (any::<bool>(), [170.0..280.0f64, -90.0..90.0f64, 40.0..150.0f64], 20.0..250.0f64, prop_oneof![Just(None), (1.0..40.0f64).prop_map(Some)]),
            2..7,
        )
    ) {
        let zoned = program(&moves);
        let fine: Vec<_> = moves.iter().map(|(l, p, v, _)| (*l, *p, *v, None)).collect();
        let file = SourceFile::new("z.arm", &zoned);
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        if let Some(mp) = c.motion_program() {
            let pz = plan(mp);
            let pf = plan_src(&program(&fine));
            prop_assert!(pz.duration <= pf.duration + 1e-9, "zones {} s, FINE {} s\n{}", pz.duration, pf.duration, zoned);
        }
    }
}

/// A drawing's short lines with zones of nearly half their length: the corners meet in the
/// middle of what is left of each line (within 0.1 mm of their spheres), keep every limit, and
/// the curvature stays up between them, so the path is drawn near its speed.
#[test]
fn short_lines_with_zones_of_half_their_length_are_drawn_smoothly_and_fast() {
    let mut s = String::from("PROC main()\n  MOVL POSE(255mm, 0mm, 100mm)\n");
    let n = 400;
    for k in 1..=n {
        let a = k as f64 * 0.032;
        let zone = if k < n { " ZONE=0.39mm" } else { "" };
        s += &format!("  MOVL POSE({:.4}mm, {:.4}mm, 100mm) V=60mm/s{zone}\n", 230.0 + 25.0 * a.cos(), 25.0 * a.sin());
    }
    s += "END\n";
    let p = plan_src(&s);
    assert!(p.diagnostics.iter().all(|d| d.code != Code::W304), "{:?}", p.diagnostics);
    assert_limits(&p);
    // Corners that meet on a stub end up to half of it (0.1 mm) beyond their sphere.
    assert_eq!(check_corners(&p, 0.1), n - 1);
    // 320 mm of circle at 60 mm/s: within a fifth of the time cruising would take.
    let cruise = 0.032 * 25.0 * n as f64 / 60.0;
    let drawing = p.segments.last().unwrap().t_end - p.segments[1].t_start;
    assert!(drawing < 1.2 * cruise, "{drawing} s against {cruise} s at full speed");
}

/// A path that turns straight back at a fly-by point stops there, and says why.
#[test]
fn a_path_that_turns_back_stops_at_the_target() {
    let zoned = plan_src("PROC main()\n  MOVL POSE(200mm, 0mm, 100mm)\n  MOVL POSE(260mm, 0mm, 100mm) V=200mm/s ZONE=20mm\n  MOVL POSE(210mm, 0mm, 100mm) V=200mm/s\nEND\n");
    let fine = plan_src("PROC main()\n  MOVL POSE(200mm, 0mm, 100mm)\n  MOVL POSE(260mm, 0mm, 100mm) V=200mm/s\n  MOVL POSE(210mm, 0mm, 100mm) V=200mm/s\nEND\n");
    assert!((zoned.duration - fine.duration).abs() < 1e-9);
    assert!(zoned.segments[2].zone_mm.is_none());
    let w304: Vec<_> = zoned.diagnostics.iter().filter(|d| d.code == Code::W304).collect();
    assert_eq!(w304.len(), 1);
    assert!(w304[0].message.contains("turns back"), "{}", w304[0].message);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Random paths of lines, arcs and joint moves with random zones: every corner keeps every
    /// limit and stays within 0.1 mm of its sphere (the stub rule's tolerance), and no sample is NaN.
    #[test]
    fn random_zoned_paths_with_arcs_keep_every_limit(
        moves in proptest::collection::vec(
            (0..3u8, [180.0..270.0f64, -70.0..70.0f64, 60.0..140.0f64], 20.0..250.0f64, prop_oneof![Just(None), (0.2..30.0f64).prop_map(Some)]),
            2..7,
        )
    ) {
        let mut s = String::from("PROC main()\n  MOVL POSE(220mm, 0mm, 100mm)\n");
        let mut prev = [220.0, 0.0, 100.0];
        for (kind, p, v, zone) in &moves {
            let zone = zone.map_or("FINE".to_string(), |z| format!("ZONE={z:.2}mm"));
            let target = format!("POSE({:.2}mm, {:.2}mm, {:.2}mm)", p[0], p[1], p[2]);
            // An arc's via point: off the chord's middle, sideways in the horizontal plane.
            let (dx, dy) = (p[0] - prev[0], p[1] - prev[1]);
            let via = [0.5 * (prev[0] + p[0]) - 0.3 * dy, 0.5 * (prev[1] + p[1]) + 0.3 * dx, 0.5 * (prev[2] + p[2])];
            s += &match kind {
                0 => format!("  MOVL {target} V={v:.1}mm/s {zone}\n"),
                1 => format!("  MOVC POSE({:.2}mm, {:.2}mm, {:.2}mm), {target} V={v:.1}mm/s {zone}\n", via[0], via[1], via[2]),
                _ => format!("  MOVJ {target} VJ={:.0}% {zone}\n", v / 2.5),
            };
            prev = *p;
        }
        s += "END\n";
        let file = SourceFile::new("z.arm", &s);
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        // Paths that leave the workspace are regenerated (too many would fail the test).
        prop_assume!(c.motion_program().is_some());
        if let Some(mp) = c.motion_program() {
            let p = plan(mp);
            prop_assert!(p.duration.is_finite());
            for smp in p.samples(0.005) {
                prop_assert!(smp.joints.to_array().iter().chain(smp.tcp.iter()).all(|x| x.is_finite()), "{s}");
            }
            assert_limits(&p);
            check_corners(&p, 0.1);
        }
    }
}

/// An arc played slower than its V for its own centripetal acceleration says so (not "the joints").
#[test]
fn an_arc_too_tight_for_its_speed_says_why_it_is_slowed() {
    let p = plan_src("PROC main()\n  MOVL POSE(260mm, 0mm, 100mm)\n  MOVC POSE(230mm, 30mm, 100mm), POSE(200mm, 0mm, 100mm) V=250mm/s\nEND\n");
    let w303: Vec<_> = p.diagnostics.iter().filter(|d| d.code == Code::W303).collect();
    assert_eq!(w303.len(), 1);
    assert!(w303[0].message.contains("centripetal") && w303[0].message.contains("radius 30mm"), "{}", w303[0].message);
    // v²/r within the TCP's 1000 mm/s² (a quarter kept for speeding up): about 150 mm/s.
    let v = p.segments[1].v_mm_s.unwrap();
    assert!(v < 1000f64.sqrt() * 30f64.sqrt() && v > 140.0, "{v}");
}
