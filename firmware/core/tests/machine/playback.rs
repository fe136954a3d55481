//! Playback: setpoints played in order at 100 Hz, dwells in one slot, Hold and Resume along the
//! path, underruns braked inside the limits, the magnet kept, and commands between ticks.

use super::*;

#[test]
fn setpoints_play_in_order_with_credits() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = j1_move(0.0, 5, 200.0);
    assert_eq!(b.frame(1, 0, &pts, false), Reply::Ack { seq: 2, free: (QUEUE - 10) as u16 });
    assert_eq!(b.m.state(), State::Running);
    for _ in 0..10 {
        b.tick();
    }
    assert!((b.j()[0] - pts[9][0]).abs() < 1e-3, "{:?}", b.j());
    assert_eq!(b.m.index(), 10);
    b.tick();
    assert_eq!(b.m.state(), State::Idle);
    assert_eq!(b.m.ended(), Reason::None);
}

#[test]
fn a_stream_that_starves_while_moving_is_an_underrun_braked_inside_the_limits() {
    let mut b = Bench::new();
    b.hello(1);
    // Toward j1's limit (45°) at 80 °/s, then nothing more: braking must stay inside.
    let mut pts = j1_move(0.0, 22, 360.0)[..22].to_vec();
    let v = 22.0 * 360.0 * DT;
    while pts.last().unwrap()[0] < 30.0 {
        let p = pts.last().unwrap()[0] + v * DT;
        pts.push([p, 90.0, -90.0]);
    }
    b.stream(&pts, false).unwrap();
    b.play(pts.len() + 1);
    assert_eq!(b.m.state(), State::Braking);
    assert_eq!(b.m.ended(), Reason::Underrun);
    b.play(40);
    assert_eq!(b.m.state(), State::Idle);
    assert!(b.j()[0] <= 45.001, "{:?}", b.j());
    assert_eq!(b.m.fault(), Reason::None);
    // The frames the host still had in flight reach an arm at rest: refused, not latched.
    let late = j1_move(b.j()[0], 3, 100.0);
    let first = pts.len() as u32;
    assert!(matches!(b.frame(1, first, &late, false), Reply::Nak { reason: Reason::Ended, .. }));
    assert_eq!((b.m.state(), b.m.fault()), (State::Idle, Reason::None));
    // The next session hears of it, and plays.
    assert!(matches!(b.hello(2), Reply::HelloAck { previous: 7, fault: 0, .. }));
    assert!(matches!(b.frame(2, 0, &[b.j(); 3], false), Reply::Ack { .. }));
}

#[test]
fn a_stream_that_ends_at_rest_is_no_underrun() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = [0.005, 0.015, 0.025, 0.03, 0.032, 0.032].map(|d| [d, 90.0, -90.0]);
    b.stream(&pts, false).unwrap();
    b.play(10);
    assert_eq!(b.m.state(), State::Idle);
    assert_eq!(b.m.ended(), Reason::None);
    assert!((b.j()[0] - 0.032).abs() < 1e-9);
}

#[test]
fn hold_decelerates_along_the_path_and_resume_continues_on_it() {
    let cfg = Config::eezybot_mk2();
    let mut b = Bench::new();
    b.hello(1);
    // j1 and φ both move, at different rates: the path is a line in (j1, φ).
    let mut pts = Vec::new();
    let (mut p, mut v) = ([0.0f64; 2], [0.0f64; 2]);
    for i in 0..200 {
        let a = if i < 10 {
            [100.0, -150.0]
        } else if i >= 190 {
            [-100.0, 150.0]
        } else {
            [0.0; 2]
        };
        for k in 0..2 {
            v[k] += a[k] * DT;
            p[k] += v[k] * DT;
        }
        pts.push(Actuated::new(p[0], 90.0, p[1]).joints().to_array());
    }
    b.stream(&pts[..160], false).unwrap();
    b.play(40);
    b.cmd(Command::Hold);
    assert_eq!(b.m.state(), State::Hold);
    let now = b.m.commanded();
    let mut history = [now.position, Actuated::from([0, 1, 2].map(|k| now.position[k] - now.speed[k] * DT))];
    let mut check = |b: &Bench| {
        let q = b.m.commanded().position;
        for k in 0..3 {
            let v1 = (q[k] - history[0][k]) / DT;
            let v0 = (history[0][k] - history[1][k]) / DT;
            assert!(((v1 - v0) / DT).abs() <= cfg.max_accel_deg_s2[k] * 1.0001, "coordinate {k}");
        }
        // On the path: j1 and φ stay in the ratio of the path (2:−3).
        let line = -q.phi * 2.0 / 3.0;
        assert!((q.j1 - line).abs() < 0.5, "{q:?} off the path");
        history = [q, history[0]];
    };
    // Decelerates to rest along the path, within the acceleration limits.
    for _ in 0..60 {
        b.play(1);
        check(&b);
    }
    assert!(b.m.commanded().at_rest(), "{:?}", b.m.commanded());
    let held = b.m.commanded().position;
    let index = b.m.index();
    b.play(20);
    assert_eq!(b.m.commanded().position, held);
    assert_eq!(b.m.index(), index);
    // More setpoints may be queued while held.
    b.stream(&pts[160..], false).unwrap();
    b.cmd(Command::Resume);
    assert_eq!(b.m.state(), State::Running);
    for _ in 0..200 {
        b.play(1);
        check(&b);
    }
    // The whole path played, and the arm at its end.
    assert_eq!(b.m.index(), 200);
    assert!((b.m.commanded().position.j1 - p[0]).abs() < 1e-3);
    assert_eq!(b.m.state(), State::Idle);
}

#[test]
fn a_dwell_plays_its_ticks_in_one_slot() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = j1_move(0.0, 5, 200.0);
    b.stream(&pts, false).unwrap();
    assert!(
        matches!(b.cmd(Command::Dwell { session: 1, first: 10, ticks: 1000 }), Reply::Ack { free, .. } if free as usize == QUEUE - 11)
    );
    // A retransmission of it is acknowledged and ignored.
    assert!(
        matches!(b.cmd(Command::Dwell { session: 1, first: 10, ticks: 1000 }), Reply::Ack { free, .. } if free as usize == QUEUE - 11)
    );
    b.next = 1010;
    b.stream(&j1_move(pts[9][0], 5, -200.0), false).unwrap();
    b.play(10);
    let at = b.j();
    for _ in 0..1000 {
        assert_eq!(b.m.state(), State::Dwell);
        b.play(1);
        assert_eq!(b.j(), at);
    }
    assert_eq!(b.m.index(), 1010);
    assert_eq!(b.m.telemetry(Joints::default(), [0; 3]).queued, 10);
    b.play(11);
    assert_eq!(b.m.index(), 1020);
    assert_eq!(b.m.state(), State::Idle);
    assert!(b.j()[0].abs() < 1e-3);
}

#[test]
fn a_dwell_of_u32_max_ticks_overflows_nothing() {
    let mut b = Bench::new();
    b.hello(1);
    b.stream(&[HOME], false).unwrap();
    assert!(matches!(b.cmd(Command::Dwell { session: 1, first: 1, ticks: u32::MAX }), Reply::Ack { .. }));
    b.play(50);
    assert_eq!(b.m.state(), State::Dwell);
    assert_eq!(b.m.index(), 50);
    // The dwell's ticks run past u32's index space: whatever claims an index it covers is a
    // retransmission, what goes beyond is out of sequence, and nothing wraps to accept it.
    assert!(matches!(b.frame(1, u32::MAX, &[HOME], false), Reply::Ack { .. }));
    assert!(matches!(b.frame(1, u32::MAX, &[HOME, HOME], false), Reply::Nak { reason: Reason::Sequence, .. }));
    assert!(matches!(b.frame(1, 0, &[HOME], false), Reply::Ack { .. }));
    assert!(matches!(
        b.cmd(Command::Dwell { session: 1, first: u32::MAX, ticks: u32::MAX }),
        Reply::Nak { reason: Reason::Sequence, .. }
    ));
    let t = b.m.telemetry(Joints::default(), [0; 3]);
    assert_eq!((t.index, t.queued), (50, 1));
    // Stop ends it.
    b.cmd(Command::Stop);
    assert_eq!(b.m.state(), State::Idle);
}

#[test]
fn the_magnet_is_kept_on_hold_stop_a_fault_a_watchdog_trip_and_a_new_session() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = j1_move(0.0, 10, 200.0);
    b.stream(&pts[..16], true).unwrap();
    b.play(3);
    assert!(b.m.magnet());
    b.cmd(Command::Hold);
    b.play(30);
    assert!(b.m.magnet());
    b.cmd(Command::Resume);
    b.play(2);
    // A refused frame latches a fault: the part is not dropped.
    assert!(matches!(b.frame(1, 16, &[[50.0, 90.0, -90.0]], false), Reply::Nak { reason: Reason::Limit, .. }));
    b.play(30);
    assert_eq!(b.m.state(), State::Fault);
    assert!(b.m.magnet());
    b.cmd(Command::ClearFault);
    b.hello(2);
    assert!(b.m.magnet());
    b.stream(&j1_move(b.j()[0], 10, -200.0), true).unwrap();
    b.play(5);
    b.cmd(Command::Stop);
    b.play(30);
    assert!(b.m.magnet());
    b.stream(&j1_move(b.j()[0], 30, 100.0), true).unwrap();
    b.play(5);
    for _ in 0..60 {
        b.tick(); // silent: the watchdog trips
    }
    assert_eq!(b.m.ended(), Reason::Watchdog);
    assert!(b.m.magnet());
    // Only a setpoint switches it.
    b.hello(3);
    b.stream(&[b.j()], false).unwrap();
    b.play(2);
    assert!(!b.m.magnet());
}

#[test]
fn commands_are_interpolated_between_ticks() {
    let mut b = Bench::new();
    b.hello(1);
    let pts = j1_move(0.0, 2, 100.0);
    b.stream(&pts, false).unwrap();
    b.tick();
    b.tick();
    let (p, v) = b.m.actuated_at(b.now + 5);
    let half = 0.5 * (pts[0][0] + pts[1][0]);
    assert!((p[0] - half).abs() < 1e-9, "{p:?}");
    assert!((v[0] - (pts[1][0] - pts[0][0]) / DT).abs() < 1e-6);
    assert_eq!(b.m.actuated_at(b.now + 20).0[0], b.j()[0]);
}
