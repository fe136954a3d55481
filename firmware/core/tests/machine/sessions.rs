//! Sessions and the link: a Hello starts a stream from index 0 and drops the old one, the
//! handshake names the robot, its limits' digest and what ended the last stream, the watchdog
//! brakes a silent host's arm without latching.

use super::*;

#[test]
fn setpoints_need_a_session_and_the_current_one() {
    let mut b = Bench::new();
    let pts = j1_move(0.0, 2, 100.0);
    // Before any Hello, even session 0 is nobody's.
    assert!(matches!(b.frame(0, 0, &pts, false), Reply::Nak { reason: Reason::Session, .. }));
    assert!(matches!(b.hello(0), Reply::Nak { reason: Reason::Session, .. }));
    b.hello(5);
    assert!(matches!(b.frame(4, 0, &pts, false), Reply::Nak { reason: Reason::Session, .. }));
    assert!(matches!(
        b.cmd(Command::Dwell { session: 4, first: 0, ticks: 3 }),
        Reply::Nak { reason: Reason::Session, .. }
    ));
    // Not latched: the current session's frame is taken.
    assert_eq!(b.m.state(), State::Idle);
    assert!(matches!(b.frame(5, 0, &pts, false), Reply::Ack { .. }));
}

#[test]
fn a_second_session_after_a_finished_stream_plays_from_index_0() {
    let mut b = Bench::new();
    b.hello(1);
    let out = j1_move(0.0, 20, 300.0);
    b.stream(&out, false).unwrap();
    b.play(60);
    assert_eq!(b.m.state(), State::Idle);
    assert_eq!(b.m.index(), 40);
    let end = b.j()[0];
    // The next run: a new session, its stream from index 0 again, from where the arm stands.
    match b.hello(2) {
        Reply::HelloAck { session, state, fault, previous, commanded_mdeg, .. } => {
            assert_eq!((session, state, fault, previous), (2, State::Idle as u8, 0, 0));
            assert_eq!(commanded_mdeg[0], to_mdeg(end));
        }
        r => panic!("{r:?}"),
    }
    assert_eq!(b.m.index(), 0);
    let back = j1_move(end, 20, -300.0);
    b.stream(&back, false).unwrap();
    b.play(60);
    assert_eq!(b.m.index(), 40);
    assert!(b.j()[0].abs() < 0.01, "{:?}", b.j());
    // A Hello repeating the session changes nothing.
    assert!(matches!(b.hello(2), Reply::HelloAck { session: 2, .. }));
    assert_eq!(b.m.index(), 40);
}

#[test]
fn a_session_change_mid_stream_drops_the_old_queue_and_brakes() {
    let mut b = Bench::new();
    b.hello(1);
    b.stream(&j1_move(0.0, 30, 300.0)[..48], false).unwrap();
    b.play(25);
    assert_eq!(b.m.state(), State::Running);
    let v = b.m.commanded().speed[0];
    assert!(v > 50.0, "{v}");
    match b.hello(2) {
        Reply::HelloAck { state, .. } => assert_eq!(state, State::Braking as u8),
        r => panic!("{r:?}"),
    }
    // Setpoints wait for rest; the old session's are refused.
    let here = b.j();
    assert!(matches!(b.frame(2, 0, &[here], false), Reply::Nak { reason: Reason::Busy, .. }));
    assert!(matches!(b.frame(1, 48, &[here], false), Reply::Nak { reason: Reason::Session, .. }));
    let mut last = b.j()[0];
    for _ in 0..40 {
        b.play(1);
        assert!(b.j()[0] >= last, "no reversal while braking");
        last = b.j()[0];
    }
    assert_eq!(b.m.state(), State::Idle);
    assert_eq!(b.m.telemetry(Joints::default(), [0; 3]).queued, 0);
    assert_eq!(b.m.fault(), Reason::None);
    // At rest about v²/2a past where the new session began.
    assert!(last < here[0] + v * v / (2.0 * 360.0) + 0.1, "{last}");
    assert!(matches!(b.frame(2, 0, &[b.j()], false), Reply::Ack { .. }));
}

#[test]
fn a_watchdog_trip_brakes_is_not_latched_and_the_next_hello_reports_it() {
    let mut b = Bench::new();
    b.hello(1);
    b.stream(&j1_move(0.0, 30, 300.0)[..48], false).unwrap();
    b.play(20);
    // The host goes silent while the arm moves.
    for _ in 0..80 {
        b.tick();
        assert_ne!(b.m.state(), State::Fault);
    }
    assert_eq!(b.m.state(), State::Idle);
    assert_eq!(b.m.ended(), Reason::Watchdog);
    assert_eq!(b.m.fault(), Reason::None);
    assert_eq!(b.m.telemetry(Joints::default(), [0; 3]).ended, Reason::Watchdog as u8);
    let previous = |r: Reply| match r {
        Reply::HelloAck { previous, fault, .. } => (previous, fault),
        r => panic!("{r:?}"),
    };
    assert_eq!(previous(b.hello(2)), (Reason::Watchdog as u8, 0));
    // Said again to a repeated Hello of that session (its HelloAck may have been lost), not to
    // the one after.
    assert_eq!(previous(b.hello(2)), (Reason::Watchdog as u8, 0));
    assert_eq!(b.m.ended(), Reason::None);
    assert_eq!(previous(b.hello(3)), (0, 0));
    // And the new session streams normally.
    b.stream(&j1_move(b.j()[0], 5, -100.0), false).unwrap();
}

#[test]
fn a_frame_stamped_after_the_tick_is_not_a_silence() {
    let mut b = Bench::new();
    b.now = 1057;
    b.hello(1);
    b.stream(&j1_move(0.0, 2, 100.0), false).unwrap();
    b.m.tick(1050); // the tick that was due before the frame arrived
    assert_eq!(b.m.state(), State::Running);
}

#[test]
fn the_limits_digest_is_the_one_hosts_know() {
    // FNV-1a over j1, j2, j3, φ limits, then speed and acceleration per coordinate, then the
    // name: the value the protocol's handshake has always carried for the default board.
    assert_eq!(Config::eezybot_mk2().limits_digest(), 0x19DF_95F2);
}

#[test]
fn the_handshake_names_the_robot_and_its_limits_and_refuses_other_versions() {
    let mut b = Bench::new();
    match b.hello(1) {
        Reply::HelloAck { protocol, name, name_len, limits_digest, session, .. } => {
            assert_eq!((protocol, session), (PROTOCOL_VERSION, 1));
            assert_eq!(&name[..name_len as usize], b"eezybot-mk2");
            assert_eq!(limits_digest, Config::eezybot_mk2().limits_digest());
            let mut other = Config::eezybot_mk2();
            other.limits.j1_deg[1] = 50.0;
            assert_ne!(limits_digest, other.limits_digest());
        }
        r => panic!("{r:?}"),
    }
    let r = b.cmd(Command::Hello { protocol: 99, session: 1 });
    assert_eq!(r, Reply::Nak { seq: b.seq, reason: Reason::Version, detail: PROTOCOL_VERSION });
    let nak = Some(Reply::Nak { seq: 7, reason: Reason::Version, detail: PROTOCOL_VERSION });
    // A version-2 Hello (no session) is named too; garbage is Unknown.
    assert_eq!(b.m.on_payload(&[0x01, 7, 2], 0), nak);
    assert_eq!(b.m.on_payload(&[0x55, 7, 2], 0), Some(Reply::Nak { seq: 7, reason: Reason::Unknown, detail: 0 }));
    assert_eq!(b.m.on_payload(&[], 0), Some(Reply::Nak { seq: 0, reason: Reason::Unknown, detail: 0 }));
}
