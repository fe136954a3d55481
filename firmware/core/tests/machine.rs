//! The state machine's behaviour, one promise at a time, through its public interface. (A reply
//! other than the one expected is a failure, whichever it is: hence the wildcard arms.)
#![allow(clippy::wildcard_enum_match_arm)]

use armc_fw_core::machine::{to_mdeg, Config, Machine, QUEUE};
use armc_fw_core::protocol::{
    Command, Reason, Reply, Setpoint, State, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION, SETPOINT_PERIOD_MS,
};
use armc_robot::{Actuated, Joints};

const DT: f64 = SETPOINT_PERIOD_MS as f64 / 1000.0;
const HOME: [f64; 3] = [0.0, 90.0, -90.0];

/// A host on the bench: a machine, a clock, and the session it talks in.
struct Bench {
    m: Machine,
    now: u32,
    seq: u8,
    session: u16,
    next: u32,
}

impl Bench {
    fn new() -> Bench {
        Bench::at(Config::eezybot_mk2())
    }

    fn at(cfg: Config) -> Bench {
        Bench { m: Machine::new(cfg), now: 0, seq: 0, session: 0, next: 0 }
    }

    fn cmd(&mut self, c: Command) -> Reply {
        let mut buf = [0u8; 256];
        self.seq = self.seq.wrapping_add(1);
        let n = c.encode(self.seq, &mut buf).unwrap();
        self.m.on_payload(&buf[..n], self.now).unwrap()
    }

    fn hello(&mut self, session: u16) -> Reply {
        let r = self.cmd(Command::Hello { protocol: PROTOCOL_VERSION, session });
        if matches!(r, Reply::HelloAck { .. }) && session != self.session {
            self.session = session;
            self.next = 0;
        }
        r
    }

    /// Sends joints (degrees) as setpoints at `first` in `session`.
    fn frame(&mut self, session: u16, first: u32, joints: &[[f64; 3]], magnet: bool) -> Reply {
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        for (p, j) in points.iter_mut().zip(joints) {
            *p = Setpoint { joints_mdeg: j.map(to_mdeg), magnet };
        }
        self.cmd(Command::Setpoints { session, first, count: joints.len() as u8, points })
    }

    /// Streams joints in frames of 16 at the bench's index, ticking between frames to keep the
    /// link alive; returns the first refusal.
    fn stream(&mut self, joints: &[[f64; 3]], magnet: bool) -> Result<(), Reason> {
        for chunk in joints.chunks(MAX_SETPOINTS_PER_FRAME) {
            match self.frame(self.session, self.next, chunk, magnet) {
                Reply::Ack { .. } => self.next += chunk.len() as u32,
                Reply::Nak { reason, .. } => return Err(reason),
                r => panic!("{r:?}"),
            }
        }
        Ok(())
    }

    fn tick(&mut self) {
        self.now += 10;
        self.m.tick(self.now);
    }

    /// Ticks with a heartbeat every 50 ms.
    fn play(&mut self, n: usize) {
        for i in 0..n {
            if i % 5 == 0 {
                self.cmd(Command::Heartbeat);
            }
            self.tick();
        }
    }

    fn j(&self) -> [f64; 3] {
        self.m.joints_deg().to_array()
    }
}

/// j1 from `from` accelerating at `a` °/s² for `n` ticks, then braking at `a` to rest: the
/// setpoints of a smooth move (j2, j3 at HOME).
fn j1_move(from: f64, n: usize, a: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    let (mut p, mut v) = (from, 0.0);
    for i in 0..2 * n {
        v += if i < n { a * DT } else { -a * DT };
        p += v * DT;
        out.push([p, 90.0, -90.0]);
    }
    out
}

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
    // The next session hears of it.
    assert!(matches!(b.hello(2), Reply::HelloAck { previous: 7, fault: 0, .. }));
}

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
