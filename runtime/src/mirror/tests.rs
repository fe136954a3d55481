use super::*;
use crate::report::TraceRow;
use crate::twin::sim;
use armc_cell::scene::Scene;
use armc_lang::{compile, eval, RobotChoice, SourceFile};

fn planned(src: &str) -> Plan {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    armc_planner::build::plan(c.motion_program().unwrap())
}

/// A short program that moves every joint, waits, and returns.
const PROGRAM: &str = "PROC main()\n  MOVJ JOINTS(25deg, 70deg, -100deg)\n  WAIT 0.2s\n  MOVJ HOME\nEND\n";

/// The nominal twin's own run, built independently of the mirror: a rig fed the host's setpoints
/// (`Plan::samples(0.01)`, rounded to millidegrees) frame by frame as credit would allow, and
/// its joints at every tick `0..=ticks`.
fn nominal_run(plan: &Plan, ticks: usize) -> Vec<Joints> {
    let robot = &plan.robot;
    let mut rig = TwinRig::new(robot).unwrap();
    rig.send(&Command::Hello { protocol: PROTOCOL_VERSION, session: 7 });
    let points: Vec<Setpoint> = plan.samples(0.01).map(|s| crate::serial::setpoint(&s)).collect();
    let mut sent = 0;
    let mut send_upto = |rig: &mut TwinRig, upto: usize| {
        while sent < upto.min(points.len()) {
            let count = (points.len() - sent).min(MAX_SETPOINTS_PER_FRAME);
            let mut frame = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
            frame[..count].copy_from_slice(&points[sent..sent + count]);
            rig.send(&Command::Setpoints { session: 7, first: sent as u32, count: count as u8, points: frame });
            sent += count;
        }
        rig.send(&Command::Heartbeat);
    };
    send_upto(&mut rig, 64);
    rig.poll();
    let mut out = vec![rig.motors().joints_deg()];
    for k in 1..=ticks {
        if k % 16 == 0 {
            send_upto(&mut rig, k + 64);
        }
        rig.run_to_ms(k as u32 * 10);
        for r in rig.take_replies() {
            assert!(!matches!(r, Reply::Nak { .. }), "{r:?}");
        }
        out.push(rig.motors().joints_deg());
    }
    out
}

fn close(a: Joints, b: Joints, tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

#[test]
fn the_setpoint_grid_is_the_hosts() {
    let p = planned(PROGRAM);
    // The mirror and the host cut a plan into the same ticks, those of `Plan::samples`.
    let host: Vec<f64> = p.samples(0.01).map(|s| s.t).collect();
    assert_eq!(ticks_of(&p) as usize, host.len());
    for (k, t) in host.iter().enumerate() {
        assert_eq!(tick_time(&p, k as u32), *t, "setpoint {k}");
    }
    for d in [0.0, 0.01, 0.3, 1.005, 2.0] {
        let p = Plan { duration: d, ..p.clone() };
        assert_eq!(ticks_of(&p) as usize, p.samples(0.01).count(), "{d} s");
    }
}

#[test]
fn against_the_nominal_twins_own_run_the_gap_is_zero_and_against_a_shifted_one_the_shift() {
    let p = planned(PROGRAM);
    let ticks = ticks_of(&p) as usize + 20;
    let nominal = nominal_run(&p, ticks);
    // The twin really moves: the reference is not the arm standing at HOME.
    assert!(nominal.iter().any(|q| (q[0] - 0.0).abs() > 20.0), "the reference run moves j1");
    let mut m = Mirror::new(&p.robot, &p).unwrap();
    for (k, q) in nominal.iter().enumerate().step_by(5) {
        let gap = m.observe(k, *q);
        assert!(close(gap, Joints::from([0.0; 3]), 1e-9), "tick {k}: gap {gap:?}");
    }
    assert!(m.gap().max_deg.iter().all(|g| *g < 1e-9), "{:?}", m.gap());
    assert_eq!(m.gap().samples, nominal.len().div_ceil(5));
    assert!(m.trouble().is_none(), "{:?}", m.trouble());

    let shift = [1.5, -2.0, 0.25];
    let mut m = Mirror::new(&p.robot, &p).unwrap();
    for (k, q) in nominal.iter().enumerate().step_by(5) {
        let gap = m.observe(k, Joints::from([0, 1, 2].map(|j| q[j] + shift[j])));
        assert!(close(gap, Joints::from(shift.map(|s| -s)), 1e-9), "tick {k}: gap {gap:?}");
    }
    let g = m.gap();
    for (j, s) in shift.iter().enumerate() {
        assert!((g.max_deg[j] - s.abs()).abs() < 1e-9, "{g:?}");
        assert!((g.rms_deg[j] - s.abs()).abs() < 1e-9, "{g:?}");
    }
}

#[test]
fn late_irregular_and_repeated_ticks_never_run_the_twin_ahead_or_back() {
    let p = planned(PROGRAM);
    let nominal = nominal_run(&p, 120);
    let zero = Joints::from([0.0; 3]);
    let mut m = Mirror::new(&p.robot, &p).unwrap();
    // Telemetry every 50 ms with jitter, a repeat, a retransmitted old report, a long silence.
    for k in [0, 5, 9, 16, 16, 20, 25, 31, 60, 61, 100, 117] {
        assert!(close(m.observe(k, nominal[k]), zero, 1e-9), "tick {k}");
        assert_eq!(m.tick(), k);
    }
    // A report of an earlier tick is compared with the twin as it stands (tick 117).
    let gap = m.observe(40, nominal[40]);
    assert_eq!(m.tick(), 117);
    assert!(close(gap, Joints::from([0, 1, 2].map(|j| nominal[117][j] - nominal[40][j])), 1e-9), "{gap:?}");
    assert!(close(m.observe(118, nominal[118]), zero, 1e-9));
    assert_eq!(m.gap().samples, 14);
}

#[test]
fn beyond_the_plans_end_the_twin_settles_then_holds_its_final_state() {
    let p = planned(PROGRAM);
    let end = ticks_of(&p) as usize;
    let mut m = Mirror::new(&p.robot, &p).unwrap();
    let home = p.robot.home.joints_deg;
    m.observe(end + 10_000, home);
    let settled = m.twin_joints();
    assert!(close(settled, home, 1.0), "the twin ends near HOME, where the plan does: {settled:?}");
    // A hostile tick costs nothing and changes nothing.
    m.observe(usize::MAX, home);
    assert_eq!(m.twin_joints(), settled);
    assert_eq!(m.tick(), end + (SETTLE_S / PERIOD_S).ceil() as usize);
    assert!(m.trouble().is_none(), "{:?}", m.trouble());
}

#[test]
fn the_mirrors_twin_tracks_like_run_sim() {
    // Two paths to the same physics: `run --sim` (its own controller loop sampling the plan) and
    // the firmware's loop in the rig (10 ms setpoints, interpolated): they agree to within the
    // firmware's 10–20 ms of command latency.
    let p = planned(PROGRAM);
    let mut rows: Vec<TraceRow> = Vec::new();
    let r =
        sim::run(&p, &Scene::default(), sim::Options::default(), &mut |row| rows.push(*row), &mut |_, _| {}).unwrap();
    assert!(r.ok());
    let mut m = Mirror::new(&p.robot, &p).unwrap();
    let mut worst: f64 = 0.0;
    for row in &rows {
        let tick = (row.t / PERIOD_S).round() as usize;
        let gap = m.observe(tick, row.meas_deg);
        worst = (0..3).map(|k| gap[k].abs()).fold(worst, f64::max);
    }
    eprintln!("mirror vs run --sim: largest gap {worst:.2}°, {:?}", m.gap());
    assert!(worst < 3.0, "{worst}");
    assert!(m.gap().max_deg.iter().any(|g| *g > 0.0), "two different loops do not agree bit for bit");
}
