//! Refusals: setpoints outside the limits, too fast, jumping, or that the arm could not brake
//! from inside the limits are refused and latched until ClearFault; frames out of sequence,
//! beyond the credit, and following errors.

use super::*;

#[test]
fn a_setpoint_the_arm_could_not_brake_from_inside_the_limits_is_refused() {
    let mut b = Bench::new();
    b.hello(1);
    // Accelerating toward j1's limit at full speed, without braking: refused before it is late.
    let mut pts = j1_move(0.0, 25, 360.0)[..25].to_vec();
    let v = 25.0 * 360.0 * DT;
    for _ in 0..60 {
        let p = pts.last().unwrap()[0] + v * DT;
        pts.push([p, 90.0, -90.0]);
    }
    assert_eq!(b.stream(&pts, false), Err(Reason::Limit));
    assert_eq!(b.m.state(), State::Fault);
    let stop = (0..pts.len()).find(|&i| pts[i][0] + v * v / (2.0 * 360.0) > 45.0).unwrap();
    assert!(b.next as usize <= stop, "{} frames taken, the stop was past the limit at {stop}", b.next);
}

#[test]
fn setpoints_past_a_limit_too_fast_or_jumping_are_refused_and_latched() {
    let refused = |joints: [f64; 3]| {
        let mut b = Bench::new();
        b.hello(1);
        match b.frame(1, 0, &[joints], false) {
            Reply::Nak { reason, .. } => {
                assert_eq!(b.m.state(), State::Fault);
                reason
            }
            r => panic!("{r:?}"),
        }
    };
    assert_eq!(refused([50.0, 90.0, -90.0]), Reason::Limit);
    // φ = 100 − 70 = 30° breaks the linkage limit though j2 and j3 are each fine.
    assert_eq!(refused([0.0, 100.0, -70.0]), Reason::Limit);
    // 5° in 10 ms is 500 °/s at the base: over its 90 °/s.
    assert_eq!(refused([5.0, 90.0, -90.0]), Reason::Speed);
    // 0.5° in one tick from rest is 50 °/s, under the speed limit, but 5000 °/s²: a jump.
    assert_eq!(refused([0.5, 90.0, -90.0]), Reason::Accel);
    assert_eq!(refused([i32::MAX as f64 / 1000.0, 90.0, -90.0]), Reason::Limit);
}

#[test]
fn a_latched_fault_is_reported_by_the_hello_and_cleared_by_clear_fault() {
    let mut b = Bench::new();
    b.hello(1);
    assert!(matches!(b.frame(1, 0, &[[5.0, 90.0, -90.0]], false), Reply::Nak { reason: Reason::Speed, .. }));
    // Nothing of the refused frame runs; nothing more is taken, in this session or the next.
    b.play(5);
    assert_eq!(b.j(), HOME);
    let ok = j1_move(0.0, 2, 100.0);
    assert!(matches!(b.frame(1, 0, &ok, false), Reply::Nak { reason: Reason::Speed, .. }));
    match b.hello(2) {
        Reply::HelloAck { state, fault, previous, .. } => {
            assert_eq!((state, fault, previous), (State::Fault as u8, Reason::Speed as u8, 0));
        }
        r => panic!("{r:?}"),
    }
    assert!(matches!(b.frame(2, 0, &ok, false), Reply::Nak { reason: Reason::Speed, .. }));
    assert_eq!(b.cmd(Command::ClearFault), Reply::Ack { seq: b.seq, free: QUEUE as u16 });
    assert_eq!((b.m.state(), b.m.fault()), (State::Idle, Reason::None));
    assert!(matches!(b.hello(2), Reply::HelloAck { fault: 0, .. }));
    assert!(matches!(b.frame(2, 0, &ok, false), Reply::Ack { .. }));
}

#[test]
fn from_a_slumped_start_outside_the_limits_only_motion_back_is_taken() {
    // j2 slumped to 40° (limit 42.5°) while unpowered: φ = 40 − 90 = −50 is inside.
    let cfg = Config { start_deg: Joints::new(0.0, 40.0, -90.0), ..Config::eezybot_mk2() };
    let fresh = || {
        let mut b = Bench::at(cfg);
        match b.hello(1) {
            Reply::HelloAck { commanded_mdeg, .. } => assert_eq!(commanded_mdeg, [0, 40_000, -90_000]),
            r => panic!("{r:?}"),
        }
        b
    };
    let up = |from: f64, n: usize| -> Vec<[f64; 3]> {
        (1..=n).map(|i| [0.0, from + 0.5 * 300.0 * (i as f64 * DT).powi(2), -90.0]).collect()
    };
    // Further down, even by a millidegree: refused.
    let mut b = fresh();
    assert!(matches!(b.frame(1, 0, &[[0.0, 39.999, -90.0]], false), Reply::Nak { reason: Reason::Limit, .. }));
    // Staying is taken; so is moving back up.
    let mut b = fresh();
    assert!(matches!(b.frame(1, 0, &[[0.0, 40.0, -90.0]], false), Reply::Ack { .. }));
    b.next = 1;
    b.stream(&up(40.0, 16), false).unwrap();
    b.play(20);
    // A bound met must stay met: j1 moving sideways out of its limits is refused however slowly.
    let mut c = Bench::at(Config { start_deg: Joints::new(45.0, 40.0, -90.0), ..Config::eezybot_mk2() });
    c.hello(1);
    assert!(matches!(c.frame(1, 0, &[[45.002, 40.001, -90.0]], false), Reply::Nak { reason: Reason::Limit, .. }));
}

#[test]
fn out_of_sequence_frames_are_refused_and_retransmissions_ignored() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = j1_move(0.0, 2, 100.0);
    b.stream(&pts, false).unwrap();
    assert_eq!(b.frame(1, 0, &pts, false), Reply::Ack { seq: b.seq, free: (QUEUE - 4) as u16 });
    assert!(matches!(b.frame(1, 8, &pts, false), Reply::Nak { reason: Reason::Sequence, .. }));
    assert_eq!(b.m.state(), State::Running);
}

#[test]
fn stop_brakes_and_overflow_latches() {
    let mut b = Bench::new();
    b.hello(1);
    b.stream(&j1_move(0.0, 20, 300.0)[..32], false).unwrap();
    b.play(15);
    assert_eq!(b.cmd(Command::Stop), Reply::Ack { seq: b.seq, free: QUEUE as u16 });
    assert_eq!(b.m.state(), State::Braking);
    b.play(30);
    assert_eq!(b.m.state(), State::Idle);
    // The host ignoring its credit: a frame that does not fit latches Overflow.
    b.hello(2);
    let here = b.j();
    for i in 0..QUEUE / 16 {
        assert!(matches!(b.frame(2, (i * 16) as u32, &[here; 16], false), Reply::Ack { .. }));
    }
    assert!(matches!(b.frame(2, QUEUE as u32, &[here], false), Reply::Nak { reason: Reason::Overflow, .. }));
    assert_eq!(b.m.fault(), Reason::Overflow);
}

#[test]
fn a_following_error_latches() {
    let mut b = Bench::new();
    let home = Joints::from(HOME).actuated();
    // Before a session, nothing is checked; the measured position is adopted.
    b.m.check_following(Actuated::new(30.0, 90.0, 0.0));
    assert_eq!(b.m.state(), State::Idle);
    assert!(b.m.adopt_measured(Joints::new(1.0, 90.0, -90.0)));
    b.hello(1);
    assert!(!b.m.adopt_measured(Joints::from(HOME)), "not once a session has started");
    assert_eq!(b.j(), [1.0, 90.0, -90.0]);
    b.m.check_following(Actuated::new(1.0 + 14.9, 90.0, 0.0));
    assert_eq!(b.m.state(), State::Idle);
    b.m.check_following(Actuated::new(home.j1, 90.0, f64::NAN));
    assert_eq!((b.m.state(), b.m.fault()), (State::Fault, Reason::Following));
}
