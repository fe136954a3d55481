//! The tick, every 10 ms: the watchdog, then braking to rest off the path (Braking, Fault) or
//! playing the queue at a time scale that Hold lowers to 0 and Resume raises back to 1, both
//! within the acceleration limits; an underrun when the path ends while the arm moves.

use super::motion::{accel_within, bounds, brake_step, clamp, moved, next_scale, within, Slot};
use super::{admission, Machine, WATCHDOG_MS};
use crate::protocol::{Reason, State, TestEnd};
use armc_robot::Actuated;

impl Machine {
    /// What playback is doing: Hold if requested, Dwell in a dwell, Running while setpoints
    /// play or the arm still moves, else Idle.
    pub(super) fn playing_state(&self) -> State {
        if self.hold {
            return State::Hold;
        }
        match self.cursor.head_slot(&self.queue) {
            Some(Slot::Dwell { .. }) => State::Dwell,
            Some(Slot::Point { .. }) => State::Running,
            None if self.motion.at_rest() => State::Idle,
            None => State::Running,
        }
    }

    /// Advances by one setpoint period (10 ms) at time `now_ms`.
    pub fn tick(&mut self, now_ms: u32) {
        // Signed difference: a frame stamped a little after this tick's nominal time is fresh,
        // and the millisecond clock may wrap.
        let silent = now_ms.wrapping_sub(self.last_frame_ms) as i32;
        let watched = matches!(self.state, State::Running | State::Dwell | State::Test)
            || (!self.motion.at_rest() && !matches!(self.state, State::Fault | State::Braking));
        if watched && silent > WATCHDOG_MS as i32 {
            self.ended = Reason::Watchdog;
            self.end_test(TestEnd::Watchdog);
            self.drop_queue();
            self.state = State::Braking;
        }
        self.before = self.motion.position;
        self.tick_ms = now_ms;
        match self.state {
            State::Fault | State::Braking => self.brake(),
            State::Idle | State::Running | State::Hold | State::Dwell => self.play(),
            // The tested coordinate is where it is measured (`observe_test`), the others at rest.
            State::Test => {}
        }
    }

    /// One tick of braking off the path; Braking ends in Idle at rest.
    fn brake(&mut self) {
        let b = bounds(&self.cfg.limits, self.motion.position);
        let next = brake_step(self.motion, self.cfg.max_accel_deg_s2);
        self.motion = if within(&b, next.position) { next } else { moved(self.motion, clamp(&b, next.position)) };
        self.cursor.reset(self.motion.position);
        if self.state == State::Braking && self.motion.at_rest() {
            self.state = State::Idle;
        }
    }

    /// One tick along the queued path at the time scale (1 when playing, lowered toward 0 by
    /// Hold and raised back by Resume as fast as the acceleration limits allow).
    fn play(&mut self) {
        let amax = self.cfg.max_accel_deg_s2;
        let target = if self.hold { 0.0 } else { 1.0 };
        let tolerant = Actuated::from([0, 1, 2].map(|k| admission::accel_allowed(&self.cfg, k)));
        let s = next_scale(self.cursor, &self.queue, self.motion, [amax, tolerant], self.scale, target);
        let w = self.cursor.walk(&self.queue, s);
        if w.ran_out && !accel_within(self.motion, w.position, amax) {
            // The path ended while the arm moved faster than one tick of braking stops it: an
            // underrun. Brake off the path from the commanded state.
            self.ended = Reason::Underrun;
            self.drop_queue();
            self.state = State::Braking;
            self.brake();
            return;
        }
        let b = bounds(&self.cfg.limits, self.motion.position);
        let position = if within(&b, w.position) { w.position } else { clamp(&b, w.position) };
        self.motion = moved(self.motion, position);
        self.cursor = w.cursor;
        self.scale = s;
        if self.cursor.len == 0 {
            // The path is played out: what comes next is admitted against the commanded state,
            // and so plays at full scale from it.
            self.cursor.from = self.motion.position;
            self.scale = 1.0;
        }
        self.state = self.playing_state();
    }
}
