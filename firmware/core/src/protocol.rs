//! The messages between the host (`armc run --port`) and the firmware, as payloads of frames
//! (see `frame.rs` and docs/protocol.md). All numbers are little-endian; angles are in
//! thousandths of a degree (i32), voltages in millivolts (i16). Version 3 added sessions, dwells,
//! the commanded state in telemetry and the firmware's version in a refusal; version 4 adds the
//! motor test (an open-loop or velocity-loop step on one motor, streamed as fast samples) and the
//! board's capabilities in the HelloAck.

mod motor_test;
pub use motor_test::{TestDrive, TestEnd, TestSample};

/// The protocol's version: a host and a firmware talk only if theirs are equal. The first
/// bytes of Hello (`[type, seq, protocol]`), HelloAck (`[type, protocol, firmware[3]]`) and of a
/// version Nak (`[type, seq, reason, detail]`) keep their layout in every version, so that each
/// end can name the other's version even when the rest has changed.
pub const PROTOCOL_VERSION: u8 = 4;
/// Setpoints are 10 ms apart (100 Hz): the firmware plays one per tick.
pub const SETPOINT_PERIOD_MS: u32 = 10;
/// The most setpoints in one frame.
pub const MAX_SETPOINTS_PER_FRAME: usize = 16;
/// The longest robot name in a handshake, in bytes (UTF-8).
pub const MAX_NAME: usize = 32;
/// HelloAck capability: the build drives DC motors and measures their speed, so it can run a
/// motor test ([`Command::Test`]). Hobby-servo builds do not.
pub const CAP_MOTOR_TEST: u8 = 0x01;
/// The longest motor test the firmware runs (ms).
pub const TEST_MAX_MS: u16 = 3000;
/// A motor test's samples are this far apart (ms): 200 Hz.
pub const TEST_SAMPLE_MS: u32 = 5;
/// A sample's current where the board does not measure it.
pub const NOT_MEASURED_MA: i16 = i16::MIN;

/// One setpoint: joint angles in millidegrees and the magnet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Setpoint {
    pub joints_mdeg: [i32; 3],
    pub magnet: bool,
}

/// What the firmware is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// At rest, no stream playing: ready for a session's setpoints.
    Idle = 0,
    /// Playing the queue.
    Running = 1,
    /// Paused on request: decelerating along the queued path, or at rest on it; Resume goes on.
    Hold = 2,
    /// A fault latched: braking to rest, refusing setpoints until ClearFault.
    Fault = 3,
    /// The stream ended off the plan (Stop, a silent host, an underrun, a new session while
    /// moving): braking to rest, then Idle. Setpoints wait until then.
    Braking = 4,
    /// Holding in place for a Dwell (a WAIT): the index advances, nothing moves.
    Dwell = 5,
    /// A motor test: one motor driven open loop (or by its velocity loop), the others held.
    Test = 6,
}

impl State {
    pub fn from_u8(v: u8) -> Option<State> {
        Some(match v {
            0 => State::Idle,
            1 => State::Running,
            2 => State::Hold,
            3 => State::Fault,
            4 => State::Braking,
            5 => State::Dwell,
            6 => State::Test,
            _ => return None,
        })
    }
}

/// Why the firmware faulted, refused something, or ended a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reason {
    None = 0,
    /// No valid frame for the watchdog's time while moving: the arm braked (not latched).
    Watchdog = 1,
    /// A setpoint outside a joint or linkage limit, or one the arm could not brake from inside
    /// them (latched).
    Limit = 2,
    /// A setpoint faster than a speed limit from the state before it (latched).
    Speed = 3,
    /// The queue had no room: the host ignored its credits (latched).
    Overflow = 4,
    /// Setpoints out of sequence: a frame was lost (Nak only).
    Sequence = 5,
    /// A message the firmware does not know (Nak only).
    Unknown = 6,
    /// The queue ran dry while moving: the host fell behind; the arm braked (not latched).
    Underrun = 7,
    /// A Hello in another protocol version; the Nak's detail is the firmware's (Nak only).
    Version = 8,
    /// Setpoints or a Dwell of another session than the current one (Nak only).
    Session = 9,
    /// A setpoint needing more acceleration than the limit from the state before it: it does
    /// not continue the current motion (latched).
    Accel = 10,
    /// The measured joints lag the commanded ones beyond the tolerance (boards that measure;
    /// latched).
    Following = 11,
    /// Setpoints while the arm brakes to rest: wait for Idle (Nak only).
    Busy = 12,
    /// A motor test on a build that cannot run one: it does not drive DC motors and measure
    /// their speed (Nak only).
    Unsupported = 13,
    /// A motor test the firmware refuses: no such motor, no time or longer than
    /// [`TEST_MAX_MS`], a zero step, or a joint with no room to move in the step's direction
    /// (Nak only).
    TestRefused = 14,
}

impl Reason {
    pub fn from_u8(v: u8) -> Reason {
        match v {
            1 => Reason::Watchdog,
            2 => Reason::Limit,
            3 => Reason::Speed,
            4 => Reason::Overflow,
            5 => Reason::Sequence,
            6 => Reason::Unknown,
            7 => Reason::Underrun,
            8 => Reason::Version,
            9 => Reason::Session,
            10 => Reason::Accel,
            11 => Reason::Following,
            12 => Reason::Busy,
            13 => Reason::Unsupported,
            14 => Reason::TestRefused,
            _ => Reason::None,
        }
    }

    /// What it means, for people.
    pub fn describe(self) -> &'static str {
        match self {
            Reason::None => "no fault",
            Reason::Watchdog => "the link went silent while the arm moved (watchdog)",
            Reason::Limit => "a setpoint outside the joint limits, or one it could not brake from inside them",
            Reason::Speed => "a setpoint faster than a speed limit",
            Reason::Overflow => "more setpoints than the queue had room for",
            Reason::Sequence => "setpoints out of sequence",
            Reason::Unknown => "a message the firmware does not know",
            Reason::Underrun => "the setpoint queue ran dry while the arm moved",
            Reason::Version => "another protocol version",
            Reason::Session => "setpoints of another session",
            Reason::Accel => "a setpoint that does not continue the current motion (over an acceleration limit)",
            Reason::Following => "the measured joints lagged the commanded ones beyond the tolerance",
            Reason::Busy => "setpoints while the arm was still braking",
            Reason::Unsupported => "a motor test on a build that does not drive DC motors and measure their speed",
            Reason::TestRefused => {
                "a motor test it cannot run: no such motor, a time out of bounds, no step, or no room to move"
            }
        }
    }
}

/// Host to firmware. (Setpoints are carried inline, not boxed: the firmware has no heap.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Starts a new session (`session` ≠ 0, the host's choice): nothing of an earlier stream
    /// survives it. A Hello repeating the current session is answered again and changes nothing.
    Hello {
        protocol: u8,
        session: u16,
    },
    /// Setpoints `first`, `first + 1`, … (their tick index in the session's stream).
    Setpoints {
        session: u16,
        first: u32,
        count: u8,
        points: [Setpoint; MAX_SETPOINTS_PER_FRAME],
    },
    /// Stay at the last queued setpoint for `ticks` ticks (indices `first` … `first + ticks − 1`):
    /// a WAIT, in one queue slot.
    Dwell {
        session: u16,
        first: u32,
        ticks: u32,
    },
    /// A motor test: `motor` (0, 1, 2: the motors of j1, j2, φ) stepped by `drive` for at
    /// most `duration_ms` (≤ [`TEST_MAX_MS`]) while the others hold; only from Idle, on builds
    /// with [`CAP_MOTOR_TEST`]. Any command but a Heartbeat ends it.
    Test {
        session: u16,
        motor: u8,
        drive: TestDrive,
        duration_ms: u16,
    },
    /// Real-time commands: they bypass the queue.
    Stop,
    Hold,
    Resume,
    ClearFault,
    Heartbeat,
}

/// Firmware to host.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reply {
    HelloAck {
        protocol: u8,
        firmware: [u8; 3],
        name: [u8; MAX_NAME],
        name_len: u8,
        limits_digest: u32,
        /// The session now current (the Hello's).
        session: u16,
        state: u8,
        /// The latched fault's cause (0: none): it needs ClearFault.
        fault: u8,
        /// Why the previous session's stream ended off the plan, if it did (Watchdog, Underrun):
        /// reported once, needs no clearing.
        previous: u8,
        /// Where the firmware commands the arm now.
        commanded_mdeg: [i32; 3],
        /// What the build can do: [`CAP_MOTOR_TEST`].
        capabilities: u8,
    },
    /// A command accepted; `free` queue slots are free now (the host's credit).
    Ack {
        seq: u8,
        free: u16,
    },
    /// A command refused, and why; `detail` is the firmware's protocol version for
    /// `Reason::Version`, 0 otherwise.
    Nak {
        seq: u8,
        reason: Reason,
        detail: u8,
    },
    Telemetry(Telemetry),
    /// One sample of a motor test, every [`TEST_SAMPLE_MS`] while it runs, and a last one when it
    /// ends (`end` ≠ Running).
    TestSample(TestSample),
}

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Telemetry {
    pub state: u8,
    /// The latched fault's cause (0: none).
    pub fault: u8,
    /// Why this session's stream ended off the plan (Watchdog, Underrun), 0 if it did not.
    pub ended: u8,
    pub session: u16,
    /// Queue slots in use.
    pub queued: u16,
    /// Ticks of the stream played so far (setpoints and dwell ticks).
    pub index: u32,
    /// Where the firmware commands the arm, and where the arm is measured (the commanded joints
    /// again on boards that measure nothing).
    pub commanded_mdeg: [i32; 3],
    pub measured_mdeg: [i32; 3],
    pub millivolts: [i16; 3],
    pub magnet: bool,
}

const HELLO: u8 = 0x01;
const SETPOINTS: u8 = 0x02;
const STOP: u8 = 0x03;
const HOLD: u8 = 0x04;
const RESUME: u8 = 0x05;
const CLEAR_FAULT: u8 = 0x06;
const HEARTBEAT: u8 = 0x07;
const DWELL: u8 = 0x08;
const TEST: u8 = 0x09;
const HELLO_ACK: u8 = 0x81;
const ACK: u8 = 0x82;
const NAK: u8 = 0x83;
const TELEMETRY: u8 = 0x84;
const TEST_SAMPLE: u8 = 0x85;

/// Bytes of one setpoint in a frame.
pub const SETPOINT_BYTES: usize = 13;

struct W<'a> {
    out: &'a mut [u8],
    n: usize,
}

impl W<'_> {
    fn bytes(&mut self, b: &[u8]) -> Option<()> {
        self.out.get_mut(self.n..self.n + b.len())?.copy_from_slice(b);
        self.n += b.len();
        Some(())
    }
    fn u8(&mut self, v: u8) -> Option<()> {
        self.bytes(&[v])
    }
}

struct R<'a> {
    data: &'a [u8],
    n: usize,
}

impl R<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let b = self.data.get(self.n..self.n + N)?;
        self.n += N;
        b.try_into().ok()
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }
    fn u16(&mut self) -> Option<u16> {
        self.take().map(u16::from_le_bytes)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn i32(&mut self) -> Option<i32> {
        self.take().map(i32::from_le_bytes)
    }
    fn i16(&mut self) -> Option<i16> {
        self.take().map(i16::from_le_bytes)
    }
    fn done(&self) -> bool {
        self.n == self.data.len()
    }
}

impl Command {
    /// Writes `[type, seq, body…]`; returns the length, or None if `out` is too small.
    pub fn encode(&self, seq: u8, out: &mut [u8]) -> Option<usize> {
        let mut w = W { out, n: 0 };
        match self {
            Command::Hello { protocol, session } => {
                w.u8(HELLO)?;
                w.u8(seq)?;
                w.u8(*protocol)?;
                w.bytes(&session.to_le_bytes())?;
            }
            Command::Dwell { session, first, ticks } => {
                w.u8(DWELL)?;
                w.u8(seq)?;
                w.bytes(&session.to_le_bytes())?;
                w.bytes(&first.to_le_bytes())?;
                w.bytes(&ticks.to_le_bytes())?;
            }
            Command::Setpoints { session, first, count, points } => {
                w.u8(SETPOINTS)?;
                w.u8(seq)?;
                w.bytes(&session.to_le_bytes())?;
                w.bytes(&first.to_le_bytes())?;
                w.u8(*count)?;
                for p in points.iter().take(*count as usize) {
                    for j in p.joints_mdeg {
                        w.bytes(&j.to_le_bytes())?;
                    }
                    w.u8(u8::from(p.magnet))?;
                }
            }
            Command::Test { session, motor, drive, duration_ms } => {
                w.u8(TEST)?;
                w.u8(seq)?;
                w.bytes(&session.to_le_bytes())?;
                w.u8(*motor)?;
                let (mode, value) = match drive {
                    TestDrive::Millivolts(v) => (0, *v),
                    TestDrive::SpeedMradS(v) => (1, *v),
                };
                w.u8(mode)?;
                w.bytes(&value.to_le_bytes())?;
                w.bytes(&duration_ms.to_le_bytes())?;
            }
            Command::Stop => {
                w.u8(STOP)?;
                w.u8(seq)?;
            }
            Command::Hold => {
                w.u8(HOLD)?;
                w.u8(seq)?;
            }
            Command::Resume => {
                w.u8(RESUME)?;
                w.u8(seq)?;
            }
            Command::ClearFault => {
                w.u8(CLEAR_FAULT)?;
                w.u8(seq)?;
            }
            Command::Heartbeat => {
                w.u8(HEARTBEAT)?;
                w.u8(seq)?;
            }
        }
        Some(w.n)
    }

    /// Reads a command: its sequence number and body; None for anything malformed.
    pub fn decode(data: &[u8]) -> Option<(u8, Command)> {
        let mut r = R { data, n: 0 };
        let kind = r.u8()?;
        let seq = r.u8()?;
        let cmd = match kind {
            HELLO => Command::Hello { protocol: r.u8()?, session: r.u16()? },
            DWELL => Command::Dwell { session: r.u16()?, first: r.u32()?, ticks: r.u32()? },
            SETPOINTS => {
                let session = r.u16()?;
                let first = r.u32()?;
                let count = r.u8()?;
                if count as usize > MAX_SETPOINTS_PER_FRAME {
                    return None;
                }
                let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
                for p in points.iter_mut().take(count as usize) {
                    p.joints_mdeg = [r.i32()?, r.i32()?, r.i32()?];
                    p.magnet = match r.u8()? {
                        0 => false,
                        1 => true,
                        _ => return None,
                    };
                }
                Command::Setpoints { session, first, count, points }
            }
            TEST => {
                let session = r.u16()?;
                let motor = r.u8()?;
                let mode = r.u8()?;
                let value = r.i16()?;
                let drive = match mode {
                    0 => TestDrive::Millivolts(value),
                    1 => TestDrive::SpeedMradS(value),
                    _ => return None,
                };
                Command::Test { session, motor, drive, duration_ms: r.u16()? }
            }
            STOP => Command::Stop,
            HOLD => Command::Hold,
            RESUME => Command::Resume,
            CLEAR_FAULT => Command::ClearFault,
            HEARTBEAT => Command::Heartbeat,
            _ => return None,
        };
        r.done().then_some((seq, cmd))
    }
}

/// The protocol version of a Hello in any version (`[type, seq, protocol, …]`).
pub fn hello_version(data: &[u8]) -> Option<u8> {
    match data {
        [HELLO, _, protocol, ..] => Some(*protocol),
        _ => None,
    }
}

/// The protocol and firmware versions of a HelloAck in any version
/// (`[type, protocol, firmware[3], …]`).
pub fn hello_ack_versions(data: &[u8]) -> Option<(u8, [u8; 3])> {
    match data {
        [HELLO_ACK, protocol, a, b, c, ..] => Some((*protocol, [*a, *b, *c])),
        _ => None,
    }
}

impl Reply {
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let mut w = W { out, n: 0 };
        match self {
            Reply::HelloAck {
                protocol,
                firmware,
                name,
                name_len,
                limits_digest,
                session,
                state,
                fault,
                previous,
                commanded_mdeg,
                capabilities,
            } => {
                w.u8(HELLO_ACK)?;
                w.u8(*protocol)?;
                w.bytes(firmware)?;
                w.u8(*name_len)?;
                w.bytes(name.get(..*name_len as usize)?)?;
                w.bytes(&limits_digest.to_le_bytes())?;
                w.bytes(&session.to_le_bytes())?;
                w.u8(*state)?;
                w.u8(*fault)?;
                w.u8(*previous)?;
                for j in commanded_mdeg {
                    w.bytes(&j.to_le_bytes())?;
                }
                w.u8(*capabilities)?;
            }
            Reply::Ack { seq, free } => {
                w.u8(ACK)?;
                w.u8(*seq)?;
                w.bytes(&free.to_le_bytes())?;
            }
            Reply::Nak { seq, reason, detail } => {
                w.u8(NAK)?;
                w.u8(*seq)?;
                w.u8(*reason as u8)?;
                w.u8(*detail)?;
            }
            Reply::Telemetry(t) => {
                w.u8(TELEMETRY)?;
                w.u8(t.state)?;
                w.u8(t.fault)?;
                w.u8(t.ended)?;
                w.bytes(&t.session.to_le_bytes())?;
                w.bytes(&t.queued.to_le_bytes())?;
                w.bytes(&t.index.to_le_bytes())?;
                for j in t.commanded_mdeg.iter().chain(&t.measured_mdeg) {
                    w.bytes(&j.to_le_bytes())?;
                }
                for v in t.millivolts {
                    w.bytes(&v.to_le_bytes())?;
                }
                w.u8(u8::from(t.magnet))?;
            }
            Reply::TestSample(s) => {
                w.u8(TEST_SAMPLE)?;
                w.bytes(&s.session.to_le_bytes())?;
                w.bytes(&s.t_ms.to_le_bytes())?;
                w.u8(s.motor)?;
                w.bytes(&s.speed_mrad_s.to_le_bytes())?;
                w.bytes(&s.position_mdeg.to_le_bytes())?;
                w.bytes(&s.millivolts.to_le_bytes())?;
                w.bytes(&s.milliamps.to_le_bytes())?;
                w.u8(s.end)?;
            }
        }
        Some(w.n)
    }

    pub fn decode(data: &[u8]) -> Option<Reply> {
        let mut r = R { data, n: 0 };
        let reply = match r.u8()? {
            HELLO_ACK => {
                let protocol = r.u8()?;
                let firmware = r.take::<3>()?;
                let name_len = r.u8()?;
                if name_len as usize > MAX_NAME {
                    return None;
                }
                let mut name = [0u8; MAX_NAME];
                for b in name.iter_mut().take(name_len as usize) {
                    *b = r.u8()?;
                }
                Reply::HelloAck {
                    protocol,
                    firmware,
                    name,
                    name_len,
                    limits_digest: r.u32()?,
                    session: r.u16()?,
                    state: r.u8()?,
                    fault: r.u8()?,
                    previous: r.u8()?,
                    commanded_mdeg: [r.i32()?, r.i32()?, r.i32()?],
                    capabilities: r.u8()?,
                }
            }
            ACK => Reply::Ack { seq: r.u8()?, free: r.u16()? },
            NAK => Reply::Nak { seq: r.u8()?, reason: Reason::from_u8(r.u8()?), detail: r.u8()? },
            TELEMETRY => Reply::Telemetry(Telemetry {
                state: r.u8()?,
                fault: r.u8()?,
                ended: r.u8()?,
                session: r.u16()?,
                queued: r.u16()?,
                index: r.u32()?,
                commanded_mdeg: [r.i32()?, r.i32()?, r.i32()?],
                measured_mdeg: [r.i32()?, r.i32()?, r.i32()?],
                millivolts: [r.i16()?, r.i16()?, r.i16()?],
                magnet: r.u8()? != 0,
            }),
            TEST_SAMPLE => Reply::TestSample(TestSample {
                session: r.u16()?,
                t_ms: r.u32()?,
                motor: r.u8()?,
                speed_mrad_s: r.i32()?,
                position_mdeg: r.i32()?,
                millivolts: r.i16()?,
                milliamps: r.i16()?,
                end: r.u8()?,
            }),
            _ => return None,
        };
        r.done().then_some(reply)
    }
}

#[cfg(test)]
mod tests;
