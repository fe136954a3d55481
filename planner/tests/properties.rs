//! Properties of plans over random moves and programs: limits are never exceeded at any
//! sample, motion is continuous, FINE moves end exactly at their targets, MOVL stays on its
//! line and under its speed, and rest-to-rest MOVJ is time-optimal.

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_planner::build::plan;
use armc_planner::plan::{Plan, SegmentKind};
use armc_planner::profile::{Limits, Profile};
use armc_robot::{Joints, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

fn robot() -> Robot {
    Robot::default_robot()
}

/// Plans a program; None when it does not check (a random path may leave the workspace).
fn plan_src(src: &str) -> Option<Plan> {
    let file = SourceFile::new("p.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let mp = c.motion_program()?;
    let p = plan(mp);
    (!p.diagnostics.iter().any(|d| d.is_error())).then_some(p)
}

/// Legal joint angles from three unit numbers.
fn legal(u: [f64; 3]) -> [f64; 3] {
    let r = robot();
    let l = &r.limits;
    let j1 = l.j1_deg[0] + u[0] * (l.j1_deg[1] - l.j1_deg[0]);
    let j2 = l.j2_deg[0] + u[1] * (l.j2_deg[1] - l.j2_deg[0]);
    let lo = l.j3_deg[0].max(l.phi_deg[0] - j2);
    let hi = l.j3_deg[1].min(l.phi_deg[1] - j2);
    [j1, j2, lo + u[2] * (hi - lo).max(0.0)]
}

#[derive(Debug, Clone)]
struct Step {
    joints: [f64; 3],
    linear: bool,
    speed: f64,
    acc: f64,
    zone: Option<f64>,
}

fn step() -> impl Strategy<Value = Step> {
    (
        [0.05..0.95f64, 0.05..0.95f64, 0.05..0.95f64],
        any::<bool>(),
        0.1..1.0f64,
        0.2..1.0f64,
        prop_oneof![Just(None), (1.0..20.0f64).prop_map(Some)],
    )
        .prop_map(|(u, linear, speed, acc, zone)| Step { joints: legal(u), linear, speed, acc, zone })
}

fn source(steps: &[Step]) -> String {
    let r = robot();
    let mut s = String::from("PROC main()\n");
    for st in steps {
        let p = r.fk(st.joints);
        let zone = st.zone.map(|z| format!(" ZONE={z:.3}mm")).unwrap_or_default();
        if st.linear {
            s.push_str(&format!(
                "  MOVL POSE({:.6}mm, {:.6}mm, {:.6}mm) V={:.3}mm/s ACC={:.1}%{zone}\n",
                p[0],
                p[1],
                p[2],
                st.speed * 250.0,
                st.acc * 100.0
            ));
        } else {
            s.push_str(&format!(
                "  MOVJ JOINTS({:.6}deg, {:.6}deg, {:.6}deg) VJ={:.1}% ACC={:.1}%{zone}\n",
                st.joints[0],
                st.joints[1],
                st.joints[2],
                st.speed * 100.0,
                st.acc * 100.0
            ));
        }
    }
    s.push_str("END\n");
    s
}

const DT: f64 = 0.001;

/// Checks every limit at every sample of a plan; returns a description of the first violation.
fn violations(p: &Plan) -> Option<String> {
    let r = &p.robot;
    let m = &r.motion;
    let samples: Vec<_> = p.samples(DT).collect();
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        if r.check_limits(b.joints.map(|v| v)).is_err() {
            let q = b.joints;
            if let Err(e) = r.check_limits(q) {
                if e.by > 1e-6 {
                    return Some(format!("t={}: {}", b.t, e.describe()));
                }
            }
        }
        let (ca, cb) = (a.joints.actuated(), b.joints.actuated());
        let (va, vb) = (a.joint_speeds.actuated(), b.joint_speeds.actuated());
        let (aa, ab) = (a.joint_accels.actuated(), b.joint_accels.actuated());
        let h = b.t - a.t;
        for k in 0..3 {
            if vb[k].abs() > m.max_speed_deg_s[k] * (1.0 + 1e-6) {
                return Some(format!("t={}: coordinate {k} speed {}", b.t, vb[k]));
            }
            if ab[k].abs() > m.max_accel_deg_s2[k] * (1.0 + 1e-6) {
                return Some(format!("t={}: coordinate {k} acceleration {}", b.t, ab[k]));
            }
            if h > 1e-9 && ((ab[k] - aa[k]) / h).abs() > m.max_jerk_deg_s3[k] * (1.0 + 1e-3) {
                return Some(format!("t={}: coordinate {k} jerk {}", b.t, (ab[k] - aa[k]) / h));
            }
            // Continuity: position moves no more than the speed limit allows, speed likewise.
            if (cb[k] - ca[k]).abs() > m.max_speed_deg_s[k] * h * 1.01 + 1e-9 {
                return Some(format!("t={}: coordinate {k} jumps by {}", b.t, cb[k] - ca[k]));
            }
            if (vb[k] - va[k]).abs() > m.max_accel_deg_s2[k] * h * 1.01 + 1e-9 {
                return Some(format!("t={}: coordinate {k} speed jumps by {}", b.t, vb[k] - va[k]));
            }
        }
    }
    None
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn limits_hold_and_motion_is_continuous(steps in proptest::collection::vec(step(), 1..6)) {
        let src = source(&steps);
        let Some(p) = plan_src(&src) else { return Ok(()) };
        if let Some(v) = violations(&p) {
            prop_assert!(false, "{v}\n{src}");
        }
    }

    #[test]
    fn fine_moves_end_exactly_at_their_targets(steps in proptest::collection::vec(step(), 1..5)) {
        let steps: Vec<Step> = steps.into_iter().map(|s| Step { zone: None, ..s }).collect();
        let Some(p) = plan_src(&source(&steps)) else { return Ok(()) };
        let r = robot();
        for seg in p.segments.iter().filter(|s| matches!(s.kind, SegmentKind::Movj | SegmentKind::Movl)) {
            let at_end = p.sample(seg.t_end);
            let target = r.fk(seg.q_end);
            prop_assert!(armc_robot::geometry::dist(at_end.tcp, target) < 1e-9, "{:?} vs {:?}", at_end.tcp, target);
            prop_assert!(at_end.joint_speeds.to_array().iter().all(|v| v.abs() < 1e-9));
        }
    }

    #[test]
    fn movl_stays_on_its_line_and_under_its_speed(a in [0.1..0.9f64, 0.1..0.9f64, 0.1..0.9f64], b in [0.1..0.9f64, 0.1..0.9f64, 0.1..0.9f64], v in 0.05..1.0f64) {
        let steps = [
            Step { joints: legal(a), linear: false, speed: 1.0, acc: 1.0, zone: None },
            Step { joints: legal(b), linear: true, speed: v, acc: 1.0, zone: None },
        ];
        let Some(p) = plan_src(&source(&steps)) else { return Ok(()) };
        let seg = p.segments.iter().find(|s| s.kind == SegmentKind::Movl).unwrap();
        let vmax = seg.v_mm_s.unwrap();
        let written: f64 = format!("{:.3}", v * 250.0).parse().unwrap();
        prop_assert!(vmax <= written + 1e-9);
        let r = robot();
        let (p0, p1) = (r.fk(seg.q_start), r.fk(seg.q_end));
        let dir = Vector3::from(p1) - Vector3::from(p0);
        let len = dir.norm();
        let mut last: Option<[f64; 3]> = None;
        let n = ((seg.t_end - seg.t_start) / DT) as usize;
        for i in 0..=n {
            let s = p.sample(seg.t_start + i as f64 * DT);
            let rel = Vector3::from(s.tcp) - Vector3::from(p0);
            let off = rel.cross(&dir).norm() / len.max(1e-12);
            prop_assert!(off < 1e-3, "{off} mm off the line"); // 1 µm
            if let Some(l) = last {
                prop_assert!(armc_robot::geometry::dist(s.tcp, l) / DT <= vmax * (1.0 + 1e-6) + 1e-9);
            }
            last = Some(s.tcp);
        }
    }
}

/// The shortest rest-to-rest time over `d` under (v, a, j), found by a search over the
/// symmetric profile's free durations — independent of the bisection in `Profile`.
fn reference_time(d: f64, lim: Limits) -> f64 {
    if d == 0.0 {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    let n = 400;
    // Jerk time: the acceleration limit, and a peak speed j·tj² within the speed limit.
    let tj_max = (lim.a / lim.j).min((lim.v / lim.j).sqrt());
    for i in 1..=n {
        let tj = tj_max * i as f64 / n as f64;
        // Constant-acceleration time t2: with a peak speed vp = j·tj·(tj + t2) ≤ v.
        let t2_max = (lim.v / (lim.j * tj) - tj).max(0.0);
        for k in 0..=n {
            let t2 = t2_max * k as f64 / n as f64;
            let vp = lim.j * tj * (tj + t2);
            let ta = 2.0 * tj + t2;
            let moved = vp * ta;
            if moved > d {
                // Too far even without cruising: shorten (a smaller t2 or tj will be tried).
                continue;
            }
            let t = 2.0 * ta + (d - moved) / vp;
            best = best.min(t);
        }
    }
    best
}

#[test]
fn rest_to_rest_movj_is_time_optimal() {
    let r = robot();
    let m = &r.motion;
    let mut cases = 0;
    for (a, b) in [
        ([0.0, 90.0, -90.0], [30.0, 60.0, -100.0]),
        ([-40.0, 100.0, -120.0], [40.0, 80.0, -70.0]),
        ([0.0, 90.0, -90.0], [1.0, 90.5, -90.5]),
        ([10.0, 70.0, -110.0], [-20.0, 115.0, -130.0]),
    ] {
        for frac in [1.0, 0.5, 0.2] {
            let src = format!(
                "PROC main()\n  MOVJ JOINTS({}deg, {}deg, {}deg)\n  MOVJ JOINTS({}deg, {}deg, {}deg) VJ={}%\nEND\n",
                a[0],
                a[1],
                a[2],
                b[0],
                b[1],
                b[2],
                frac * 100.0
            );
            let p = plan_src(&src).expect("plans");
            let seg = p.segments.iter().filter(|s| s.kind == SegmentKind::Movj).nth(1).unwrap();
            let duration = seg.t_end - seg.t_start;
            // The binding coordinate alone sets the time: the slowest of the three.
            let (ca, cb) = (Joints::from(a).actuated(), Joints::from(b).actuated());
            let optimal = (0..3)
                .map(|k| {
                    let d = (cb[k] - ca[k]).abs();
                    let lim =
                        Limits { v: frac * m.max_speed_deg_s[k], a: m.max_accel_deg_s2[k], j: m.max_jerk_deg_s3[k] };
                    reference_time(d, lim)
                })
                .fold(0.0, f64::max);
            assert!(duration <= optimal * 1.01, "{a:?} -> {b:?} at {frac}: {duration} vs optimal {optimal}");
            assert!(duration >= optimal * 0.995, "{duration} is faster than optimal {optimal}?");
            cases += 1;
        }
    }
    assert_eq!(cases, 12);
    // The profile and the search agree on one-dimensional moves too.
    let lim = Limits { v: 150.0, a: 600.0, j: 6000.0 };
    for d in [0.1, 2.0, 20.0, 60.0, 300.0] {
        let t = Profile::new(d, 0.0, 0.0, lim).duration;
        let r = reference_time(d, lim);
        assert!(t <= r * 1.01 && t >= r * 0.995, "{d}: {t} vs {r}");
    }
}

/// The random programs above are mostly plannable, so the properties are not vacuous.
#[test]
fn random_programs_mostly_plan() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = proptest::collection::vec(step(), 1..6);
    let (mut planned, mut zoned) = (0, 0);
    for _ in 0..60 {
        let steps = strategy.new_tree(&mut runner).unwrap().current();
        if let Some(p) = plan_src(&source(&steps)) {
            planned += 1;
            zoned += usize::from(p.segments.iter().any(|s| s.zone_mm.is_some()));
            assert!(violations(&p).is_none());
        }
    }
    assert!(planned >= 30, "only {planned} of 60 random programs planned");
    assert!(zoned >= 10, "only {zoned} plans blended a zone");
}
