//! The state machine's behaviour, one promise at a time, through its public interface. (A reply
//! other than the one expected is a failure, whichever it is: hence the wildcard arms.)
#![allow(clippy::wildcard_enum_match_arm)]

mod playback;
mod refusals;
mod sessions;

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
