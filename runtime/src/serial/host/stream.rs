//! The stream of a run, generated lazily: the plans of the run (the move to HOME, then the
//! program) cut into 10 ms ticks, each tick a setpoint — except the ticks of a WAIT, which go
//! as one Dwell — and the window of what is sent but not yet acknowledged, kept for
//! retransmission. Nothing here grows with the program's duration: setpoints are made from the
//! plan as credit allows (`Plan::sample`), and only the unacknowledged ones are kept.

use armc_fw_core::protocol::{Command, Setpoint, MAX_SETPOINTS_PER_FRAME, SETPOINT_PERIOD_MS};
use armc_planner::plan::Plan;
use armc_robot::Joints;
use std::collections::VecDeque;
use std::time::Instant;

/// The time between ticks (s).
pub const TICK_S: f64 = SETPOINT_PERIOD_MS as f64 / 1000.0;

/// Ticks in a plan: one every 10 ms from 0, and one at exactly the end unless a tick falls
/// there — as `Plan::samples(TICK_S)` yields them.
pub fn ticks_of(plan: &Plan) -> u32 {
    let n = (plan.duration / TICK_S).floor() as u32;
    let on_grid = (n as f64 * TICK_S - plan.duration).abs() < 1e-9;
    n + 1 + u32::from(!on_grid)
}

/// The plan's time at its tick `k` (the last tick is at exactly the end).
pub fn tick_time(plan: &Plan, k: u32) -> f64 {
    (k as f64 * TICK_S).min(plan.duration)
}

struct Leg<'a> {
    plan: &'a Plan,
    /// The stream index of its tick 0.
    first: u32,
    ticks: u32,
    /// The program's own plan (not the move to HOME).
    program: bool,
    /// Before this plan time the magnet stays on whatever the plan says: a part held from the
    /// last run, kept (`--keep-magnet`) until the program's first magnet statement.
    magnet_until: f64,
}

impl Leg<'_> {
    fn time(&self, k: u32) -> f64 {
        tick_time(self.plan, k)
    }

    /// The plan's sample at tick `k`, with the magnet kept on where it must be.
    fn sample(&self, k: u32) -> armc_planner::plan::Sample {
        let t = self.time(k);
        let mut s = self.plan.sample(t);
        s.magnet |= t < self.magnet_until;
        s
    }

    /// The index of the last segment of positive duration that has started by `t`.
    fn segment_at(&self, t: f64) -> Option<usize> {
        let segs = &self.plan.segments;
        let i = segs.partition_point(|s| s.t_start <= t);
        (0..i).rev().find(|&j| segs[j].t_end > segs[j].t_start)
    }

    /// The WAIT at rest that holds tick `k` and the tick before it: the ticks of that WAIT from
    /// `k` on can go as one Dwell. Returns how many.
    fn dwell_from(&self, k: u32) -> u32 {
        if k == 0 || k + 1 >= self.ticks {
            return 0;
        }
        let (t, before) = (self.time(k), self.time(k - 1));
        let Some(s) = self.segment_at(t).map(|i| &self.plan.segments[i]) else { return 0 };
        if !s.kind.is_dwell() || before < s.t_start || t >= s.t_end {
            return 0;
        }
        // Ticks k.. whose time is still inside the WAIT (the last tick of the plan is a setpoint).
        let end = ((s.t_end / TICK_S) - 1e-9).ceil().max(0.0) as u32;
        end.min(self.ticks - 1).saturating_sub(k)
    }
}

/// Where the stream is at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct At {
    pub joints: Joints,
    pub magnet: bool,
    /// The program's source line there; None while moving to HOME.
    pub line: Option<usize>,
    /// The tick since the program's own plan began; None while moving to HOME.
    pub program_tick: Option<usize>,
}

/// The run's plans back to back, in ticks.
pub struct Stream<'a> {
    legs: Vec<Leg<'a>>,
    total: u32,
}

impl<'a> Stream<'a> {
    /// The move to HOME (if any), then the program.
    pub fn new(homing: Option<&'a Plan>, program: &'a Plan) -> Stream<'a> {
        Stream::with_legs(homing.into_iter().collect(), program, f64::NEG_INFINITY)
    }

    /// The plans that bring the arm to the program's start (a release of the magnet, the move
    /// to HOME), then the program, whose magnet stays on before plan time `magnet_until`.
    pub fn with_legs(before: Vec<&'a Plan>, program: &'a Plan, magnet_until: f64) -> Stream<'a> {
        let mut legs = Vec::new();
        let mut first = 0;
        let all = before.into_iter().map(|p| (p, false)).chain([(program, true)]);
        for (plan, is_program) in all {
            let ticks = ticks_of(plan);
            let until = if is_program { magnet_until } else { f64::NEG_INFINITY };
            legs.push(Leg { plan, first, ticks, program: is_program, magnet_until: until });
            first += ticks;
        }
        Stream { legs, total: first }
    }

    /// Ticks in the whole stream.
    pub fn total(&self) -> u32 {
        self.total
    }

    /// The stream index of the program's tick 0.
    pub fn program_first(&self) -> u32 {
        self.legs.iter().find(|l| l.program).map_or(0, |l| l.first)
    }

    fn leg_of(&self, index: u32) -> (&Leg<'a>, u32) {
        let index = index.min(self.total.saturating_sub(1));
        let i = self.legs.partition_point(|l| l.first <= index).saturating_sub(1);
        let leg = &self.legs[i];
        (leg, index - leg.first)
    }

    /// The plan at stream tick `index` (clamped to the stream).
    pub fn at(&self, index: u32) -> At {
        let (leg, k) = self.leg_of(index);
        let t = leg.time(k);
        let s = leg.sample(k);
        let segs = &leg.plan.segments;
        let line =
            leg.program.then(|| leg.segment_at(t).and_then(|i| segs.get(i)).or(segs.first()).map_or(0, |s| s.line));
        At { joints: s.joints, magnet: s.magnet, line, program_tick: leg.program.then_some(k as usize) }
    }

    /// Where the stream ends.
    pub fn end(&self) -> Joints {
        self.at(self.total.saturating_sub(1)).joints
    }

    /// The stream's items from tick 0, made as they are asked for.
    pub fn items(&self) -> Items<'_, 'a> {
        Items { stream: self, leg: 0, k: 0 }
    }
}

/// One queue slot's worth of the stream.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Item {
    Point(Setpoint),
    /// Hold the last setpoint for this many ticks.
    Dwell(u32),
}

/// The stream's items with their first tick index, lazily.
pub struct Items<'s, 'a> {
    stream: &'s Stream<'a>,
    leg: usize,
    k: u32,
}

impl Iterator for Items<'_, '_> {
    type Item = (u32, Item);

    fn next(&mut self) -> Option<(u32, Item)> {
        loop {
            let leg = self.stream.legs.get(self.leg)?;
            if self.k >= leg.ticks {
                self.leg += 1;
                self.k = 0;
                continue;
            }
            let index = leg.first + self.k;
            let dwell = leg.dwell_from(self.k);
            if dwell > 0 {
                self.k += dwell;
                return Some((index, Item::Dwell(dwell)));
            }
            let s = leg.sample(self.k);
            self.k += 1;
            let sp = crate::serial::setpoint(&s);
            return Some((index, Item::Point(sp)));
        }
    }
}

/// An item not yet acknowledged. `last`: it ended a frame when it was sent, so a frame sent
/// again never reaches past it (the firmware accepts frames whole, so its next expected index
/// is always at such a boundary, never inside a frame sent again).
struct Pending {
    index: u32,
    item: Item,
    last: bool,
}

struct InFlight {
    seq: u8,
    /// The stream index after the frame's last tick.
    end: u32,
    slots: usize,
    sent: Instant,
}

/// What is sent and not yet acknowledged: kept for retransmission (go-back-N), and only that.
pub struct Outbox<'s, 'a> {
    items: std::iter::Peekable<Items<'s, 'a>>,
    pending: VecDeque<Pending>,
    /// `pending[..cursor]` is in flight.
    cursor: usize,
    in_flight: VecDeque<InFlight>,
    /// Setpoints per frame: halved when frames are lost, grown back as they arrive.
    frame_max: usize,
    streak: u32,
    session: u16,
}

/// A frame to send: the command and the queue slots it takes.
pub struct Message {
    pub command: Command,
    slots: usize,
    end: u32,
    items: usize,
}

impl<'s, 'a> Outbox<'s, 'a> {
    pub fn new(stream: &'s Stream<'a>, session: u16) -> Outbox<'s, 'a> {
        Outbox {
            items: stream.items().peekable(),
            pending: VecDeque::new(),
            cursor: 0,
            in_flight: VecDeque::new(),
            frame_max: MAX_SETPOINTS_PER_FRAME,
            streak: 0,
            session,
        }
    }

    /// Everything sent and acknowledged.
    pub fn done(&mut self) -> bool {
        self.pending.is_empty() && self.items.peek().is_none()
    }

    /// Frames in flight, and the queue slots they will take.
    pub fn frames_in_flight(&self) -> usize {
        self.in_flight.len()
    }
    pub fn slots_in_flight(&self) -> usize {
        self.in_flight.iter().map(|f| f.slots).sum()
    }

    /// When the oldest frame in flight was sent.
    pub fn oldest_sent(&self) -> Option<Instant> {
        self.in_flight.front().map(|f| f.sent)
    }

    /// Items kept for retransmission (the window's memory).
    pub fn kept(&self) -> usize {
        self.pending.len()
    }

    /// The next frame, if it fits in `free` queue slots: a Dwell alone, or up to `frame_max`
    /// setpoints.
    pub fn next(&mut self, free: usize) -> Option<Message> {
        // Make sure what the next frame may hold is pending.
        while self.pending.len() < self.cursor + self.frame_max {
            let Some((index, item)) = self.items.next() else { break };
            self.pending.push_back(Pending { index, item, last: false });
            if matches!(item, Item::Dwell(_)) {
                break;
            }
        }
        let first = self.pending.get(self.cursor)?;
        if let Item::Dwell(ticks) = first.item {
            if free < 1 {
                return None;
            }
            let command = Command::Dwell { session: self.session, first: first.index, ticks };
            return Some(Message { command, slots: 1, end: first.index + ticks, items: 1 });
        }
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        let mut count = 0;
        for p in self.pending.range(self.cursor..) {
            let Item::Point(sp) = p.item else { break };
            points[count] = sp;
            count += 1;
            if p.last || count == self.frame_max {
                break;
            }
        }
        if count > free {
            return None;
        }
        let command = Command::Setpoints { session: self.session, first: first.index, count: count as u8, points };
        Some(Message { command, slots: count, end: first.index + count as u32, items: count })
    }

    /// `message` went out with sequence number `seq`.
    pub fn sent(&mut self, seq: u8, message: &Message) {
        self.cursor += message.items;
        if let Some(p) = self.pending.get_mut(self.cursor - 1) {
            p.last = true;
        }
        self.in_flight.push_back(InFlight { seq, end: message.end, slots: message.slots, sent: Instant::now() });
    }

    /// Whether frame `seq` is in flight.
    pub fn in_flight(&self, seq: u8) -> bool {
        self.in_flight.iter().any(|f| f.seq == seq)
    }

    /// An Ack for `seq`: that frame and all before it are queued. True if it was in flight.
    pub fn acked(&mut self, seq: u8) -> bool {
        let Some(pos) = self.in_flight.iter().position(|f| f.seq == seq) else { return false };
        let end = self.in_flight[pos].end;
        self.in_flight.drain(..=pos);
        while self.pending.front().is_some_and(|p| p.index < end) {
            self.pending.pop_front();
            self.cursor = self.cursor.saturating_sub(1);
        }
        self.streak += 1;
        if self.streak >= 8 && self.frame_max < MAX_SETPOINTS_PER_FRAME {
            self.frame_max = (self.frame_max * 2).min(MAX_SETPOINTS_PER_FRAME);
            self.streak = 0;
        }
        true
    }

    /// A frame was lost: send again from the oldest one not acknowledged, in smaller frames.
    pub fn go_back(&mut self) {
        self.in_flight.clear();
        self.cursor = 0;
        self.frame_max = (self.frame_max / 2).max(1);
        self.streak = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armc_fw_core::machine::to_mdeg;
    use armc_lang::{compile, eval, RobotChoice, SourceFile};

    fn planned(src: &str) -> Plan {
        let file = SourceFile::new("t.arm", src);
        let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
        armc_planner::build::plan(c.motion_program().expect("the test program checks"))
    }

    const WAITING: &str = "PROC main()\n  MOVJ JOINTS(10deg, 90deg, -90deg)\n  WAIT 2s\n  MOVJ HOME\nEND\n";

    #[test]
    fn a_wait_goes_as_one_dwell_and_the_ticks_add_up() {
        let plan = planned(WAITING);
        let stream = Stream::new(None, &plan);
        let items: Vec<_> = stream.items().collect();
        let ticks: u32 = items.iter().map(|(_, i)| if let Item::Dwell(n) = i { *n } else { 1 }).sum();
        assert_eq!(ticks, stream.total());
        assert_eq!(stream.total(), ticks_of(&plan));
        assert_eq!(plan.samples(TICK_S).count() as u32, ticks_of(&plan));
        let dwells: Vec<u32> =
            items.iter().filter_map(|(_, i)| if let Item::Dwell(n) = i { Some(*n) } else { None }).collect();
        assert_eq!(dwells.len(), 1);
        // 2 s of WAIT: its first tick is a setpoint at rest, the rest one Dwell.
        assert!((198..=200).contains(&dwells[0]), "{dwells:?}");
        // Indices follow the ticks, and every setpoint is the plan's sample at its tick.
        for w in items.windows(2) {
            let n = if let Item::Dwell(n) = w[0].1 { n } else { 1 };
            assert_eq!(w[0].0 + n, w[1].0);
        }
        for (i, s) in plan.samples(TICK_S).enumerate() {
            if let Some((_, Item::Point(sp))) = items.iter().find(|(k, _)| *k == i as u32) {
                assert_eq!(sp.joints_mdeg, s.joints.to_array().map(to_mdeg));
            }
        }
    }

    #[test]
    fn the_move_to_home_comes_first_and_the_program_ticks_count_from_the_program() {
        let plan = planned(WAITING);
        let home = planned("PROC main()\n  MOVJ JOINTS(5deg, 90deg, -90deg)\nEND\n");
        let stream = Stream::new(Some(&home), &plan);
        assert_eq!(stream.total(), ticks_of(&home) + ticks_of(&plan));
        assert_eq!(stream.program_first(), ticks_of(&home));
        assert_eq!(stream.at(0).program_tick, None);
        assert_eq!(stream.at(0).line, None);
        let p = stream.at(stream.program_first() + 3);
        assert_eq!(p.program_tick, Some(3));
        assert_eq!(p.line, Some(2));
        assert!((stream.end().j1).abs() < 1e-9);
    }

    #[test]
    fn the_outbox_keeps_only_what_is_unacknowledged_and_resends_within_frames() {
        let plan = planned(WAITING);
        let stream = Stream::new(None, &plan);
        let mut out = Outbox::new(&stream, 7);
        let m = out.next(256).unwrap();
        let Command::Setpoints { first: 0, count: 16, .. } = m.command else { panic!("{:?}", m.command) };
        out.sent(1, &m);
        let m2 = out.next(256 - out.slots_in_flight()).unwrap();
        out.sent(2, &m2);
        assert_eq!(out.kept(), 32);
        // The first frame's ack arrives, the second is lost: it goes again in halves.
        assert!(out.acked(1));
        assert_eq!(out.kept(), 16);
        out.go_back();
        let m3 = out.next(256).unwrap();
        let Command::Setpoints { first: 16, count: 8, .. } = m3.command else { panic!("{:?}", m3.command) };
        // No room: nothing goes.
        assert!(out.next(4).is_none());
    }

    #[test]
    fn a_long_wait_is_one_dwell_and_memory_stays_small() {
        let plan = planned("PROC main()\n  MOVJ JOINTS(10deg, 90deg, -90deg)\n  WAIT 3600s\n  MOVJ HOME\nEND\n");
        let stream = Stream::new(None, &plan);
        let mut out = Outbox::new(&stream, 7);
        let mut seq = 0u8;
        let mut dwell = None;
        while let Some(m) = out.next(256) {
            if let Command::Dwell { ticks, .. } = m.command {
                dwell = Some(ticks);
            }
            out.sent(seq, &m);
            assert!(out.acked(seq));
            assert!(out.kept() <= MAX_SETPOINTS_PER_FRAME);
            seq = seq.wrapping_add(1);
        }
        assert!(out.done());
        assert!(dwell.is_some_and(|t| t > 359_000), "{dwell:?}");
    }
}
