//! The mirror: the digital twin in lockstep beside the real arm (`armc run --port --mirror`).
//!
//! The twin is the [`TwinRig`]: the firmware's own loop, built for the same description, driving
//! the twin's motors and physics on a simulated clock. It gets the setpoints the host streams to
//! the real arm — the program's plan sampled every 10 ms (`Plan::samples`), rounded to
//! millidegrees — and is advanced tick by tick as the real arm's telemetry reports its progress.
//! Each report compares the twin with the measured joints: the gap per joint, twin − measured,
//! and its largest and RMS values over the run ([`MirrorGap`]) say how far to trust the twin.
//!
//! Time: `program_tick` counts the 10 ms ticks the real firmware has played of the program's
//! own plan (homing before it is not mirrored: the twin starts at HOME, like `run --sim`). The
//! twin at tick N has played N setpoints, exactly as the real firmware reporting index N. It
//! never runs ahead of the tick it is asked for; a tick earlier than the last one (a late or
//! repeated report) is compared against the twin as it stands. After the last setpoint the twin
//! settles for [`SETTLE_S`] and then holds its final state, so a report long after the plan's
//! end (or a hostile tick) costs nothing.

use crate::report::MirrorGap;
use crate::serial::host::stream::{tick_time, ticks_of, TICK_S};
use crate::twin::rig::TwinRig;
use crate::twin::sim::SETTLE_S;
use armc_fw_core::protocol::{
    Command, Reason, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME, PROTOCOL_VERSION, SETPOINT_PERIOD_MS,
};
use armc_planner::plan::Plan;
use armc_robot::{Joints, Robot};

/// The session the twin's firmware runs the program in (any non-zero value).
const SESSION: u16 = 1;
/// Setpoints sent ahead of the tick being played: two frames, far below the queue's size.
const LEAD: usize = 2 * MAX_SETPOINTS_PER_FRAME;
/// A heartbeat this often (ms) keeps the twin's firmware watchdog quiet when no frame is due.
const HEARTBEAT_MS: u32 = 100;
/// The plan's setpoint period, in seconds.
const PERIOD_S: f64 = TICK_S;

/// The digital twin beside the real arm: see the module's documentation.
pub struct Mirror {
    plan: Plan,
    rig: TwinRig,
    /// Setpoints of the program (as the host streams them: `stream::ticks_of`), and how many
    /// were sent.
    setpoints: usize,
    sent: usize,
    /// The tick the twin stands at, and the last it will run to (the plan's end, settled).
    tick: usize,
    last_tick: usize,
    last_frame_ms: u32,
    max: [f64; 3],
    sum_sq: [f64; 3],
    samples: usize,
    trouble: Option<String>,
}

impl Mirror {
    /// The twin of `robot` at HOME, ready to play `plan` (the program's own plan, as the host
    /// streams it). Fails if the twin cannot be built or the plan is too long for the firmware's
    /// millisecond clock (49 days).
    pub fn new(robot: &Robot, plan: &Plan) -> Result<Mirror, String> {
        if !plan.duration.is_finite() || plan.duration < 0.0 {
            return Err(format!("the mirror cannot follow a plan of {} s", plan.duration));
        }
        let setpoints = ticks_of(plan) as usize;
        let settle = (SETTLE_S / PERIOD_S).ceil() as usize;
        let last_tick = setpoints + settle;
        if last_tick.checked_mul(SETPOINT_PERIOD_MS as usize).is_none_or(|ms| ms > u32::MAX as usize) {
            return Err(format!("the mirror cannot follow a plan of {:.0} s: its clock covers 49 days", plan.duration));
        }
        let mut rig = TwinRig::new(robot)?;
        rig.send(&Command::Hello { protocol: PROTOCOL_VERSION, session: SESSION });
        let mut m = Mirror {
            plan: plan.clone(),
            rig,
            setpoints,
            sent: 0,
            tick: 0,
            last_tick,
            last_frame_ms: 0,
            max: [0.0; 3],
            sum_sq: [0.0; 3],
            samples: 0,
            trouble: None,
        };
        m.feed();
        // The firmware reads the handshake and the first frames at 0 ms.
        m.rig.poll();
        m.collect();
        Ok(m)
    }

    /// Sends the setpoints due within [`LEAD`] ticks, or a heartbeat if none went for a while.
    fn feed(&mut self) {
        let want = (self.tick + LEAD).min(self.setpoints);
        let mut framed = false;
        while self.sent < want {
            let count = (want - self.sent).min(MAX_SETPOINTS_PER_FRAME);
            let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
            for (i, p) in points.iter_mut().take(count).enumerate() {
                let s = self.plan.sample(tick_time(&self.plan, (self.sent + i) as u32));
                *p = crate::serial::setpoint(&s);
            }
            let first = self.sent as u32;
            self.rig.send(&Command::Setpoints { session: SESSION, first, count: count as u8, points });
            self.sent += count;
            framed = true;
        }
        let now = self.rig.now_ms();
        if framed || now.wrapping_sub(self.last_frame_ms) >= HEARTBEAT_MS {
            if !framed {
                self.rig.send(&Command::Heartbeat);
            }
            self.last_frame_ms = now;
        }
    }

    /// Notes the first refusal or fault of the twin's firmware: from then on the twin brakes
    /// off the plan, and the gap no longer measures the model.
    fn collect(&mut self) {
        for r in self.rig.take_replies() {
            let reason = match r {
                Reply::Nak { reason, .. } => Some(reason),
                Reply::Telemetry(t) if t.fault != 0 => Some(Reason::from_u8(t.fault)),
                Reply::Telemetry(_) | Reply::Ack { .. } | Reply::HelloAck { .. } | Reply::TestSample(_) => None,
            };
            if let (Some(reason), None) = (reason, &self.trouble) {
                self.trouble = Some(format!(
                    "the twin's firmware stopped following the plan at t = {:.2} s: {}",
                    self.rig.now_ms() as f64 / 1000.0,
                    reason.describe()
                ));
            }
        }
    }

    /// Advances the twin to `program_tick` (not beyond its settled end; never back) and returns
    /// the gap per joint now, twin − `measured`, in degrees; the gap joins the run's statistics
    /// (a non-finite one does not).
    pub fn observe(&mut self, program_tick: usize, measured: Joints) -> Joints {
        let target = program_tick.min(self.last_tick);
        while self.tick < target {
            self.feed();
            self.tick += 1;
            self.rig.run_to_ms((self.tick * SETPOINT_PERIOD_MS as usize) as u32);
            self.collect();
        }
        let twin = self.twin_joints();
        let gap = Joints::from([0, 1, 2].map(|k| twin[k] - measured[k]));
        if gap.to_array().iter().all(|g| g.is_finite()) {
            for k in 0..3 {
                self.max[k] = self.max[k].max(gap[k].abs());
                self.sum_sq[k] += gap[k] * gap[k];
            }
            self.samples += 1;
        }
        gap
    }

    /// The twin's joints now (j1, j2, j3 in degrees).
    pub fn twin_joints(&self) -> Joints {
        self.rig.motors().joints_deg()
    }

    /// The tick the twin stands at.
    pub fn tick(&self) -> usize {
        self.tick
    }

    /// The gap so far: largest and RMS per joint over every observation.
    pub fn gap(&self) -> MirrorGap {
        let n = self.samples.max(1) as f64;
        MirrorGap { max_deg: self.max, rms_deg: self.sum_sq.map(|s| (s / n).sqrt()), samples: self.samples }
    }

    /// Why the twin stopped following the plan, if it did (its firmware refused a setpoint or
    /// latched a fault): the gap after that compares a braking twin.
    pub fn trouble(&self) -> Option<&str> {
        self.trouble.as_deref()
    }
}

#[cfg(test)]
mod tests;
