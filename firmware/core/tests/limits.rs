//! The firmware refuses exactly what the checker refuses: both call armc-robot's one limit
//! check, the firmware with its millidegree tolerance. A property test over random joints sends
//! each as a setpoint to the state machine and compares its verdict with the checker's
//! (`Robot::check_limits`, what the evaluator and the planner use).

use armc_fw_core::machine::{to_mdeg, Config, Machine, LIMIT_TOLERANCE_DEG};
use armc_fw_core::protocol::{Command, Reason, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION};
use armc_robot::{Joints, Robot};
use proptest::prelude::*;

/// The firmware's verdict on one setpoint at `q`: whether it is taken. The arm starts at rest at
/// `q` moved into the limits (a few millidegrees away at most when `q` is near them, so no speed
/// or acceleration limit applies; from inside the limits, a setpoint outside them is refused
/// however near it is).
fn firmware_takes(q: Joints) -> bool {
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0].joints_mdeg = q.to_array().map(to_mdeg);
    let mut buf = [0u8; 256];
    let mut m = Machine::new(Config { start_deg: inside(q), ..Config::eezybot_mk2() });
    let n = Command::Hello { protocol: PROTOCOL_VERSION, session: 1 }.encode(0, &mut buf).unwrap();
    assert!(matches!(m.on_payload(&buf[..n], 0), Some(Reply::HelloAck { .. })));
    let n = Command::Setpoints { session: 1, first: 0, count: 1, points }.encode(1, &mut buf).unwrap();
    match m.on_payload(&buf[..n], 0) {
        Some(Reply::Ack { .. }) => true,
        Some(Reply::Nak { reason: Reason::Limit, .. }) => false,
        other => panic!("{q:?}: {other:?}"),
    }
}

/// `q` moved into the limits: j1 and j2 clamped, then j3 clamped to what its limits and φ's
/// allow beside j2.
fn inside(q: Joints) -> Joints {
    let l = Robot::default_robot().limits;
    let j1 = q.j1.clamp(l.j1_deg[0], l.j1_deg[1]);
    let j2 = q.j2.clamp(l.j2_deg[0], l.j2_deg[1]);
    let lo = l.j3_deg[0].max(l.phi_deg[0] - j2);
    let hi = l.j3_deg[1].min(l.phi_deg[1] - j2);
    Joints::new(j1, j2, q.j3.clamp(lo, hi))
}

/// Joints on the firmware's millidegree grid, over and beyond every limit.
fn joints() -> impl Strategy<Value = Joints> {
    let mdeg = |lo: f64, hi: f64| ((lo * 1000.0) as i32..=(hi * 1000.0) as i32).prop_map(|v| v as f64 / 1000.0);
    (mdeg(-60.0, 60.0), mdeg(30.0, 140.0), mdeg(-160.0, -45.0)).prop_map(|(a, b, c)| Joints::new(a, b, c))
}

/// Joints within a few millidegrees of a limit (where the tolerances differ).
fn near_a_limit() -> impl Strategy<Value = Joints> {
    let home = Robot::default_robot().home.joints_deg;
    let l = Robot::default_robot().limits;
    (0..4usize, 0..2usize, -5..=5i32).prop_map(move |(k, side, d)| {
        let edge = l.limit(k)[side] + d as f64 / 1000.0;
        let mut q = home;
        match k {
            3 => q.j3 = edge - q.j2,
            _ => q[k] = edge,
        }
        q.map(|v| (v * 1000.0).round() / 1000.0)
    })
}

fn agrees(q: Joints) -> Result<(), TestCaseError> {
    let robot = Robot::default_robot();
    let firmware = firmware_takes(q);
    // The checker's verdict: strict on the host; the firmware allows one millidegree more.
    let checker = robot.check_limits(q).is_ok();
    let checker_with_tolerance = robot.limits.check(q, LIMIT_TOLERANCE_DEG).is_ok();
    prop_assert!(!checker || firmware, "{q:?}: the checker accepts it, the firmware refuses it");
    prop_assert_eq!(firmware, checker_with_tolerance, "{:?}", q);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn the_firmware_refuses_what_the_checker_refuses(q in joints()) {
        agrees(q)?;
    }

    #[test]
    fn and_agrees_at_the_limits(q in near_a_limit()) {
        agrees(q)?;
    }
}

#[test]
fn the_firmware_enforces_the_built_in_description() {
    let robot = Robot::default_robot();
    let cfg = Config::eezybot_mk2();
    assert_eq!(cfg, Config::from(&armc_robot::BuiltIn::of(&robot)));
    assert_eq!(cfg.limits, robot.limits);
    assert_eq!(cfg.start_deg, robot.home.joints_deg);
    assert_eq!(cfg.servos.as_slice(), robot.servos.as_slice());
}
