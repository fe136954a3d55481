//! Taking setpoints and dwells into the queue: only in the current session, in sequence (a
//! retransmission of what is queued is acknowledged and ignored), within the host's credit, and
//! a frame whole or not at all — each of its setpoints admitted (`admission.rs`) from the state
//! the one before leaves. A refusal that breaks the invariant's promise latches a fault.

use super::config::mdeg;
use super::motion::{Motion, Slot};
use super::{admission, Machine, QUEUE};
use crate::protocol::{Reason, Setpoint, State, MAX_SETPOINTS_PER_FRAME};

impl Machine {
    /// Whether a frame for ticks `first..end` may be queued now: Ok(true) to queue it, Ok(false)
    /// for a retransmission of what is queued already (acknowledged, ignored), or the refusal.
    fn may_queue(&mut self, session: u16, first: u32, end: u64, slots: usize) -> Result<bool, Reason> {
        if !self.started() || session != self.session {
            return Err(Reason::Session);
        }
        // The stream ended off the plan: what the host still had in flight would follow a
        // stream the arm no longer plays. Refused, not latched: the next session plays.
        if self.ended != Reason::None {
            return Err(Reason::Ended);
        }
        match self.state {
            State::Fault => return Err(self.fault),
            State::Braking | State::Test => return Err(Reason::Busy),
            State::Idle | State::Running | State::Hold | State::Dwell => {}
        }
        let first = u64::from(first);
        if end <= self.next_index && first < self.next_index {
            return Ok(false);
        }
        if first != self.next_index {
            return Err(Reason::Sequence);
        }
        if slots > usize::from(self.free()) {
            self.latch(Reason::Overflow);
            return Err(Reason::Overflow);
        }
        Ok(true)
    }

    fn refuse(&mut self, reason: Reason) -> Result<(), Reason> {
        self.latch(reason);
        Err(reason)
    }

    fn push(&mut self, slot: Slot) {
        self.queue[(self.cursor.head + self.cursor.len) % QUEUE] = slot;
        self.cursor.len += 1;
    }

    /// The queue is no longer empty: an Idle machine plays.
    fn queued(&mut self, tail: Motion, end: u64) {
        self.tail = tail;
        self.next_index = end;
        if self.state == State::Idle {
            self.state = self.playing_state();
        }
    }

    pub(super) fn take_setpoints(
        &mut self,
        session: u16,
        first: u32,
        count: u8,
        points: &[Setpoint; MAX_SETPOINTS_PER_FRAME],
    ) -> Result<(), Reason> {
        let count = usize::from(count).min(MAX_SETPOINTS_PER_FRAME);
        let end = u64::from(first) + count as u64;
        if count == 0 || !self.may_queue(session, first, end, count)? {
            return Ok(());
        }
        // Check the whole frame before queueing any of it.
        let mut tail = self.tail();
        for p in &points[..count] {
            match admission::admit_point(&self.cfg, tail, mdeg(p.joints_mdeg).actuated()) {
                Ok(next) => tail = next,
                Err(reason) => return self.refuse(reason),
            }
        }
        for p in &points[..count] {
            self.push(Slot::Point { position: mdeg(p.joints_mdeg).actuated(), magnet: p.magnet });
        }
        self.queued(tail, end);
        Ok(())
    }

    pub(super) fn take_dwell(&mut self, session: u16, first: u32, ticks: u32) -> Result<(), Reason> {
        let end = u64::from(first) + u64::from(ticks);
        if ticks == 0 || !self.may_queue(session, first, end, 1)? {
            return Ok(());
        }
        match admission::admit_dwell(&self.cfg, self.tail()) {
            Ok(tail) => {
                self.push(Slot::Dwell { ticks });
                self.queued(tail, end);
                Ok(())
            }
            Err(reason) => self.refuse(reason),
        }
    }
}
