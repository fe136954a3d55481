//! The firmware's state machine: it takes commands from frames, queues setpoints after
//! checking them against the limits it enforces whatever the host sends, plays them every
//! 10 ms, watches the link, and says what it does.
//!
//! States: Idle (at rest) → Running (playing the queue) ⇄ Hold (paused on request); Stop
//! empties the queue (Stopped); a fault — a refused setpoint, a silent link while moving, an
//! overflow — latches Fault until ClearFault. Whenever the arm must stop (Hold, Stop, Fault) it
//! decelerates within its acceleration limits rather than freezing mid-motion.

use crate::protocol::{
    Command, Reason, Reply, Setpoint, State, Telemetry, MAX_NAME, PROTOCOL_VERSION, SETPOINT_PERIOD_MS,
};
use armc_robot::builtin::EEZYBOT_MK2;
use armc_robot::{Actuated, Joints, Limits, Servo};

/// The firmware's version, reported in the handshake.
pub const FIRMWARE_VERSION: [u8; 3] = [0, 1, 0];
/// Setpoints the queue holds: 2.56 s of motion at 100 Hz.
pub const QUEUE: usize = 256;
/// No valid frame for this long while moving is a fault.
pub const WATCHDOG_MS: u32 = 200;

/// Millidegrees round: a setpoint may pass a limit by one of them.
pub const LIMIT_TOLERANCE_DEG: f64 = 0.001;

/// What the firmware enforces and drives: the robot's limits, speeds and accelerations, its
/// servos' calibrations and its name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// j1, j2, j3 and φ = j2 + j3.
    pub limits: Limits,
    /// Of the actuated coordinates: degrees per second and per second squared.
    pub max_speed_deg_s: Actuated,
    pub max_accel_deg_s2: Actuated,
    /// Servos 1–3: j1, j2, φ.
    pub servos: [Servo; 3],
    pub name: [u8; MAX_NAME],
    pub name_len: u8,
    /// Where the arm is when the firmware starts.
    pub start_deg: Joints,
}

impl Config {
    /// What a board built for the default description enforces: armc-robot's built-in
    /// [`EEZYBOT_MK2`], which a host test pins to `robots/eezybot-mk2.toml`.
    pub fn eezybot_mk2() -> Config {
        let b = EEZYBOT_MK2;
        let mut name = [0u8; MAX_NAME];
        let n = b.name.len().min(MAX_NAME);
        name[..n].copy_from_slice(&b.name.as_bytes()[..n]);
        Config {
            limits: b.limits,
            max_speed_deg_s: b.max_speed_deg_s,
            max_accel_deg_s2: b.max_accel_deg_s2,
            servos: b.servos,
            name,
            name_len: n as u8,
            start_deg: b.home,
        }
    }

    /// A digest of what the firmware enforces, so that a host can refuse a robot whose limits
    /// differ from its description: FNV-1a over the limits, speeds and accelerations (as
    /// little-endian f64) and the name.
    pub fn limits_digest(&self) -> u32 {
        let mut h: u32 = 0x811C_9DC5;
        let mut eat = |bytes: &[u8]| {
            for &b in bytes {
                h ^= b as u32;
                h = h.wrapping_mul(0x0100_0193);
            }
        };
        for k in 0..4 {
            let l = self.limits.limit(k);
            eat(&l[0].to_le_bytes());
            eat(&l[1].to_le_bytes());
        }
        for k in 0..3 {
            eat(&self.max_speed_deg_s[k].to_le_bytes());
            eat(&self.max_accel_deg_s2[k].to_le_bytes());
        }
        eat(&self.name[..self.name_len as usize]);
        h
    }
}

/// Degrees to the nearest millidegree (no_std has no `f64::round`).
pub fn to_mdeg(v: f64) -> i32 {
    let x = v * 1000.0;
    if x >= 0.0 {
        (x + 0.5) as i32
    } else {
        (x - 0.5) as i32
    }
}

fn mdeg(q: [i32; 3]) -> Joints {
    Joints::from(q.map(|v| v as f64 / 1000.0))
}

pub struct Machine {
    cfg: Config,
    state: State,
    fault: Reason,
    queue: [Setpoint; QUEUE],
    head: usize,
    len: usize,
    /// The index the next setpoint in a frame must have.
    next_index: u32,
    /// The index of the setpoint being played.
    playing: u32,
    /// The commanded position and speed of the actuated coordinates.
    position: Actuated,
    speed: Actuated,
    magnet: bool,
    last_frame_ms: u32,
    /// The last queued setpoint, which the next one is checked against.
    last_queued: Actuated,
    /// The position at the previous tick, and when the latest tick was: for interpolation.
    previous: Actuated,
    tick_ms: u32,
    session: u16,
}

impl Machine {
    pub fn new(cfg: Config) -> Machine {
        let start = cfg.start_deg.actuated();
        Machine {
            cfg,
            state: State::Idle,
            fault: Reason::None,
            queue: [Setpoint::default(); QUEUE],
            head: 0,
            len: 0,
            next_index: 0,
            playing: 0,
            position: start,
            speed: Actuated::default(),
            magnet: false,
            last_frame_ms: 0,
            last_queued: start,
            previous: start,
            tick_ms: 0,
            session: 0,
        }
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn fault(&self) -> Reason {
        self.fault
    }

    fn free(&self) -> u16 {
        (QUEUE - self.len) as u16
    }

    /// The commanded actuated coordinates (j1, j2, φ) at `now_ms`, interpolated between the last
    /// two ticks — for outputs that update faster than setpoints arrive (a DC motor's controller)
    /// — and their speed, in degrees and degrees per second.
    pub fn actuated_at(&self, now_ms: u32) -> (Actuated, Actuated) {
        let dt = SETPOINT_PERIOD_MS as f64;
        let f = (now_ms.wrapping_sub(self.tick_ms) as i32 as f64 / dt).clamp(0.0, 1.0);
        let p = Actuated::from([0, 1, 2].map(|k| self.previous[k] + (self.position[k] - self.previous[k]) * f));
        (p, self.speed)
    }

    /// The commanded joints j1, j2, j3 in degrees.
    pub fn joints_deg(&self) -> Joints {
        self.position.joints()
    }

    pub fn magnet(&self) -> bool {
        self.magnet
    }

    fn latch(&mut self, reason: Reason) {
        self.state = State::Fault;
        self.fault = reason;
        self.len = 0;
    }

    /// Checks a setpoint against the limits and against the one before it (speed).
    fn admissible(&self, prev: Actuated, sp: &Setpoint) -> Result<Actuated, Reason> {
        let q = mdeg(sp.joints_mdeg);
        self.cfg.limits.check(q, LIMIT_TOLERANCE_DEG).map_err(|_| Reason::Limit)?;
        let c = q.actuated();
        let dt = SETPOINT_PERIOD_MS as f64 / 1000.0;
        for k in 0..3 {
            if (c[k] - prev[k]).abs() > self.cfg.max_speed_deg_s[k] * dt * 1.05 + 0.002 {
                return Err(Reason::Speed);
            }
        }
        Ok(c)
    }

    /// Handles one frame's payload at time `now_ms`; returns the reply to send.
    pub fn on_payload(&mut self, payload: &[u8], now_ms: u32) -> Option<Reply> {
        let Some((seq, cmd)) = Command::decode(payload) else {
            // Undecodable but with a good CRC: a host speaking another protocol.
            return Some(Reply::Nak { seq: payload.get(1).copied().unwrap_or(0), reason: Reason::Unknown, detail: 0 });
        };
        self.last_frame_ms = now_ms;
        let ack = Reply::Ack { seq, free: 0 };
        let reply = match cmd {
            Command::Hello { protocol, session } => {
                if protocol != PROTOCOL_VERSION {
                    return Some(Reply::Nak { seq, reason: Reason::Version, detail: PROTOCOL_VERSION });
                }
                // TRANSITIONAL (protocol v3 skeleton): sessions are not yet enforced.
                self.session = session;
                // A new host: what was only reported to the last one (an underrun) is forgotten;
                // a latched fault stays until it is cleared.
                if self.state != State::Fault {
                    self.fault = Reason::None;
                }
                return Some(Reply::HelloAck {
                    protocol: PROTOCOL_VERSION,
                    firmware: FIRMWARE_VERSION,
                    name: self.cfg.name,
                    name_len: self.cfg.name_len,
                    limits_digest: self.cfg.limits_digest(),
                    session: self.session,
                    state: self.state as u8,
                    fault: if self.state == State::Fault { self.fault as u8 } else { 0 },
                    previous: 0,
                    commanded_mdeg: self.joints_deg().to_array().map(to_mdeg),
                });
            }
            Command::Heartbeat => ack,
            // TRANSITIONAL: dwells are not yet played.
            Command::Dwell { .. } => Reply::Nak { seq, reason: Reason::Unknown, detail: 0 },
            Command::Stop => {
                self.len = 0;
                if self.state != State::Fault {
                    self.state = State::Braking;
                }
                ack
            }
            Command::Hold => {
                if matches!(self.state, State::Running | State::Idle) {
                    self.state = State::Hold;
                }
                ack
            }
            Command::Resume => {
                if matches!(self.state, State::Hold | State::Braking) {
                    self.state = if self.len > 0 { State::Running } else { State::Idle };
                }
                ack
            }
            Command::ClearFault => {
                if self.state == State::Fault {
                    self.state = State::Idle;
                    self.fault = Reason::None;
                    // Resume from where the arm stands: the host restarts its stream.
                    self.last_queued = self.position;
                    self.next_index = 0;
                }
                ack
            }
            Command::Setpoints { session: _, first, count, points } => {
                if self.state == State::Fault {
                    return Some(Reply::Nak { seq, reason: self.fault, detail: 0 });
                }
                let count = count as usize;
                let end = first.wrapping_add(count as u32);
                if end <= self.next_index && first < self.next_index {
                    // A retransmission of setpoints already queued: acknowledge, change nothing.
                    return Some(Reply::Ack { seq, free: self.free() });
                }
                if first != self.next_index {
                    return Some(Reply::Nak { seq, reason: Reason::Sequence, detail: 0 });
                }
                if count > QUEUE - self.len {
                    self.latch(Reason::Overflow);
                    return Some(Reply::Nak { seq, reason: Reason::Overflow, detail: 0 });
                }
                // Check the whole frame before queueing any of it.
                let mut prev = self.last_queued;
                for p in &points[..count] {
                    match self.admissible(prev, p) {
                        Ok(c) => prev = c,
                        Err(reason) => {
                            self.latch(reason);
                            return Some(Reply::Nak { seq, reason, detail: 0 });
                        }
                    }
                }
                for p in &points[..count] {
                    self.queue[(self.head + self.len) % QUEUE] = *p;
                    self.len += 1;
                }
                self.last_queued = prev;
                self.next_index = end;
                if matches!(self.state, State::Idle | State::Braking) && count > 0 {
                    self.state = State::Running;
                }
                ack
            }
        };
        Some(match reply {
            Reply::Ack { seq, .. } => Reply::Ack { seq, free: self.free() },
            r @ (Reply::HelloAck { .. } | Reply::Nak { .. } | Reply::Telemetry(_)) => r,
        })
    }

    /// Advances by one setpoint period (10 ms) at time `now_ms`.
    pub fn tick(&mut self, now_ms: u32) {
        let moving = self.speed.to_array().iter().any(|v| v.abs() > 1e-9);
        let watched = matches!(self.state, State::Running) || (moving && self.state != State::Fault);
        // Signed difference: a frame stamped a little after this tick's nominal time is fresh,
        // and the millisecond clock may wrap.
        let silent = now_ms.wrapping_sub(self.last_frame_ms) as i32;
        if watched && silent > WATCHDOG_MS as i32 {
            self.latch(Reason::Watchdog);
        }
        let dt = SETPOINT_PERIOD_MS as f64 / 1000.0;
        self.previous = self.position;
        self.tick_ms = now_ms;
        if self.state == State::Running {
            if self.len == 0 {
                // The stream ended: come to rest where the last setpoint was. A stream that ends
                // at rest stops within this tick; one that starves while moving faster than one
                // tick of braking can stop is an underrun: the arm brakes off the plan, and the
                // host hears of it (reported, not latched: the next session starts normally).
                self.state = State::Idle;
                let starved = (0..3).any(|k| self.speed[k].abs() > self.cfg.max_accel_deg_s2[k] * dt);
                if starved {
                    self.fault = Reason::Underrun;
                }
            } else {
                let sp = self.queue[self.head];
                self.head = (self.head + 1) % QUEUE;
                self.len -= 1;
                let c = mdeg(sp.joints_mdeg).actuated();
                for k in 0..3 {
                    self.speed[k] = (c[k] - self.position[k]) / dt;
                }
                self.position = c;
                self.magnet = sp.magnet;
                self.playing = self.playing.wrapping_add(1);
                return;
            }
        }
        // Not running: brake to a stop within the acceleration limits.
        for k in 0..3 {
            let dv = self.cfg.max_accel_deg_s2[k] * dt;
            let v = self.speed[k];
            let nv = if v.abs() <= dv { 0.0 } else { v - dv * v.signum() };
            self.position[k] += 0.5 * (v + nv) * dt;
            self.speed[k] = nv;
        }
    }

    pub fn telemetry(&self, measured_deg: Joints, millivolts: [i16; 3]) -> Telemetry {
        Telemetry {
            state: self.state as u8,
            fault: self.fault as u8,
            queued: self.len as u16,
            index: self.playing,
            ended: 0,
            session: self.session,
            commanded_mdeg: self.joints_deg().to_array().map(to_mdeg),
            measured_mdeg: measured_deg.to_array().map(to_mdeg),
            millivolts,
            magnet: self.magnet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::MAX_SETPOINTS_PER_FRAME;

    fn cfg() -> Config {
        Config::eezybot_mk2()
    }

    fn frame(first: u32, joints: &[[f64; 3]]) -> [u8; 256] {
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        for (p, j) in points.iter_mut().zip(joints) {
            p.joints_mdeg = j.map(to_mdeg);
        }
        let mut buf = [0u8; 256];
        Command::Setpoints { first, count: joints.len() as u8, points }.encode(first as u8, &mut buf).unwrap();
        buf
    }

    fn send(m: &mut Machine, first: u32, joints: &[[f64; 3]], now: u32) -> Reply {
        let buf = frame(first, joints);
        let n = 7 + 13 * joints.len();
        m.on_payload(&buf[..n], now).unwrap()
    }

    /// A slow ramp of j1 from HOME, `n` setpoints starting at index `first`.
    fn ramp(first: u32, n: usize) -> [[f64; 3]; MAX_SETPOINTS_PER_FRAME] {
        let mut out = [[0.0; 3]; MAX_SETPOINTS_PER_FRAME];
        for (i, o) in out.iter_mut().take(n).enumerate() {
            *o = [0.2 * (first as usize + i + 1) as f64, 90.0, -90.0];
        }
        out
    }

    #[test]
    fn setpoints_play_in_order_with_credits() {
        let mut m = Machine::new(cfg());
        let pts = ramp(0, 10);
        assert_eq!(send(&mut m, 0, &pts[..10], 0), Reply::Ack { seq: 0, free: (QUEUE - 10) as u16 });
        assert_eq!(m.state(), State::Running);
        for t in 1..=10 {
            m.tick(t * 10);
        }
        assert!((m.joints_deg()[0] - 2.0).abs() < 1e-9);
        m.tick(110);
        assert_eq!(m.state(), State::Idle);
    }

    #[test]
    fn the_firmware_refuses_setpoints_past_a_limit_or_too_fast() {
        let mut m = Machine::new(cfg());
        assert_eq!(send(&mut m, 0, &[[50.0, 90.0, -90.0]], 0), Reply::Nak { seq: 0, reason: Reason::Limit });
        assert_eq!(m.state(), State::Fault);
        let mut m = Machine::new(cfg());
        // φ = 100 − 70 = 30° breaks the linkage limit though j2 and j3 are each fine.
        assert_eq!(send(&mut m, 0, &[[0.0, 100.0, -70.0]], 0), Reply::Nak { seq: 0, reason: Reason::Limit });
        let mut m = Machine::new(cfg());
        // 5° in 10 ms is 500°/s at the base: over its 90°/s.
        assert_eq!(send(&mut m, 0, &[[5.0, 90.0, -90.0]], 0), Reply::Nak { seq: 0, reason: Reason::Speed });
        // Nothing of a refused frame runs.
        for t in 1..5 {
            m.tick(t * 10);
        }
        assert_eq!(m.joints_deg(), [0.0, 90.0, -90.0]);
        // And nothing more is taken until the fault is cleared.
        let ok = ramp(0, 1);
        assert!(matches!(send(&mut m, 0, &ok[..1], 50), Reply::Nak { .. }));
        let mut buf = [0u8; 8];
        let n = Command::ClearFault.encode(9, &mut buf).unwrap();
        assert_eq!(m.on_payload(&buf[..n], 60), Some(Reply::Ack { seq: 9, free: QUEUE as u16 }));
        assert!(matches!(send(&mut m, 0, &ok[..1], 70), Reply::Ack { .. }));
    }

    #[test]
    fn a_silent_link_while_moving_latches_a_watchdog_fault_and_the_arm_brakes() {
        let mut m = Machine::new(cfg());
        // A fast move of j1: 0.8° per 10 ms = 80°/s.
        let mut first = 0;
        let mut pts = [[0.0; 3]; MAX_SETPOINTS_PER_FRAME];
        for (i, p) in pts.iter_mut().enumerate() {
            *p = [0.8 * (i + 1) as f64, 90.0, -90.0];
        }
        send(&mut m, first, &pts, 0);
        first += 16;
        let _ = first;
        let mut t = 0;
        for _ in 0..16 {
            t += 10;
            m.tick(t);
        }
        // The host goes silent with the arm moving at 80°/s: it brakes, then the watchdog trips.
        let mut last = m.joints_deg()[0];
        let mut fault_at = None;
        for _ in 0..60 {
            t += 10;
            m.tick(t);
            let j = m.joints_deg()[0];
            assert!(j >= last - 1e-9, "no reversal while braking");
            last = j;
            if m.state() == State::Fault && fault_at.is_none() {
                fault_at = Some(t);
            }
        }
        let fault_at = fault_at.expect("a watchdog fault");
        assert!(fault_at <= 160 + WATCHDOG_MS + 10, "{fault_at}");
        assert_eq!(m.fault(), Reason::Watchdog);
        // At rest within v²/2a = 80²/720 ≈ 9° of where the stream stopped.
        assert!(m.joints_deg()[0] < 12.8 + 9.5, "{}", m.joints_deg()[0]);
    }

    #[test]
    fn a_stream_that_starves_while_moving_reports_an_underrun_and_a_new_host_starts_clean() {
        let mut m = Machine::new(cfg());
        let mut pts = [[0.0; 3]; MAX_SETPOINTS_PER_FRAME];
        for (i, p) in pts.iter_mut().enumerate() {
            *p = [0.8 * (i + 1) as f64, 90.0, -90.0]; // j1 at 80°/s
        }
        send(&mut m, 0, &pts, 0);
        let mut t = 0;
        for _ in 0..17 {
            t += 10;
            m.tick(t);
        }
        // Ran dry at 80°/s: braking, reported, not latched.
        assert_eq!(m.state(), State::Idle);
        assert_eq!(m.fault(), Reason::Underrun);
        let mut buf = [0u8; 8];
        let n = Command::Hello { protocol: PROTOCOL_VERSION }.encode(1, &mut buf).unwrap();
        assert!(matches!(m.on_payload(&buf[..n], t), Some(Reply::HelloAck { .. })));
        assert_eq!(m.fault(), Reason::None);
    }

    #[test]
    fn a_stream_that_ends_at_rest_is_no_underrun() {
        let mut m = Machine::new(cfg());
        // Creeping to a stop: the last steps are far below one tick of braking.
        let pts = [0.05, 0.09, 0.12, 0.14, 0.15, 0.151].map(|d| [d, 90.0, -90.0]);
        send(&mut m, 0, &pts, 0);
        for t in 1..10 {
            m.tick(t * 10);
        }
        assert_eq!(m.state(), State::Idle);
        assert_eq!(m.fault(), Reason::None);
    }

    #[test]
    fn commands_are_interpolated_between_ticks() {
        let mut m = Machine::new(cfg());
        let pts = ramp(0, 2);
        send(&mut m, 0, &pts[..2], 0);
        m.tick(10);
        m.tick(20);
        let (p, v) = m.actuated_at(25);
        assert!((p[0] - 0.3).abs() < 1e-9, "{p:?}"); // halfway from 0.2° to 0.4°
        assert!((v[0] - 20.0).abs() < 1e-9);
        assert_eq!(m.actuated_at(40).0[0], 0.4);
    }

    #[test]
    fn a_frame_stamped_after_the_tick_is_not_a_silence() {
        let mut m = Machine::new(cfg());
        let pts = ramp(0, 4);
        send(&mut m, 0, &pts[..4], 1057);
        m.tick(1050); // the tick that was due before the frame arrived
        assert_eq!(m.state(), State::Running);
    }

    #[test]
    fn out_of_sequence_frames_are_refused_and_retransmissions_ignored() {
        let mut m = Machine::new(cfg());
        let pts = ramp(0, 4);
        send(&mut m, 0, &pts[..4], 0);
        assert_eq!(send(&mut m, 0, &pts[..4], 5), Reply::Ack { seq: 0, free: (QUEUE - 4) as u16 });
        let later = ramp(8, 2);
        assert_eq!(send(&mut m, 8, &later[..2], 6), Reply::Nak { seq: 8, reason: Reason::Sequence });
        assert_eq!(m.state(), State::Running);
    }

    #[test]
    fn hold_stop_and_resume() {
        let mut m = Machine::new(cfg());
        let pts = ramp(0, 8);
        send(&mut m, 0, &pts[..8], 0);
        m.tick(10);
        let mut buf = [0u8; 8];
        let n = Command::Hold.encode(1, &mut buf).unwrap();
        m.on_payload(&buf[..n], 11);
        assert_eq!(m.state(), State::Hold);
        let n = Command::Resume.encode(2, &mut buf).unwrap();
        m.on_payload(&buf[..n], 12);
        assert_eq!(m.state(), State::Running);
        let n = Command::Stop.encode(3, &mut buf).unwrap();
        assert_eq!(m.on_payload(&buf[..n], 13), Some(Reply::Ack { seq: 3, free: QUEUE as u16 }));
        assert_eq!(m.state(), State::Braking);
    }

    #[test]
    fn the_limits_digest_is_the_one_hosts_know() {
        // FNV-1a over j1, j2, j3, φ limits, then speed and acceleration per coordinate, then the
        // name: the value the protocol's handshake has always carried for the default board.
        assert_eq!(cfg().limits_digest(), 0x19DF_95F2);
    }

    #[test]
    fn the_handshake_names_the_robot_and_its_limits() {
        let mut m = Machine::new(cfg());
        let mut buf = [0u8; 8];
        let n = Command::Hello { protocol: PROTOCOL_VERSION }.encode(0, &mut buf).unwrap();
        match m.on_payload(&buf[..n], 0) {
            Some(Reply::HelloAck { name, name_len, limits_digest, .. }) => {
                assert_eq!(&name[..name_len as usize], b"eezybot-mk2");
                assert_eq!(limits_digest, cfg().limits_digest());
                let mut other = cfg();
                other.limits.j1_deg[1] = 50.0;
                assert_ne!(limits_digest, other.limits_digest());
            }
            r => panic!("{r:?}"),
        }
        let n = Command::Hello { protocol: 99 }.encode(0, &mut buf).unwrap();
        assert_eq!(m.on_payload(&buf[..n], 0), Some(Reply::Nak { seq: 0, reason: Reason::Unknown }));
    }
}
