//! The messages between the host (`armc run --port`) and the firmware, as payloads of frames
//! (see `frame.rs` and docs/protocol.md). All numbers are little-endian; angles are in
//! thousandths of a degree (i32), voltages in millivolts (i16).

/// The protocol's version: a host and a firmware talk only if theirs are equal.
pub const PROTOCOL_VERSION: u8 = 2;
/// Setpoints are 10 ms apart (100 Hz): the firmware interpolates between them.
pub const SETPOINT_PERIOD_MS: u32 = 10;
/// The most setpoints in one frame.
pub const MAX_SETPOINTS_PER_FRAME: usize = 16;
/// The longest robot name in a handshake.
pub const MAX_NAME: usize = 32;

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
    /// At rest, waiting for setpoints.
    Idle = 0,
    /// Following setpoints.
    Running = 1,
    /// Holding still on request; setpoints wait in the queue.
    Hold = 2,
    /// A fault latched: holding still until ClearFault.
    Fault = 3,
    /// Stopped on request: the queue is empty, the arm holds still.
    Stopped = 4,
}

impl State {
    pub fn from_u8(v: u8) -> Option<State> {
        Some(match v {
            0 => State::Idle,
            1 => State::Running,
            2 => State::Hold,
            3 => State::Fault,
            4 => State::Stopped,
            _ => return None,
        })
    }
}

/// Why the firmware faulted or refused something.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reason {
    None = 0,
    /// No valid frame for the watchdog's time while moving.
    Watchdog = 1,
    /// A setpoint outside a joint or linkage limit.
    Limit = 2,
    /// A setpoint too far from the one before it: faster than a speed limit.
    Speed = 3,
    /// The queue had no room (the host ignored its credits).
    Overflow = 4,
    /// Setpoints out of sequence (a frame was lost).
    Sequence = 5,
    /// A message the firmware does not know, or the wrong protocol version.
    Unknown = 6,
    /// The queue ran dry while running: the host did not keep up.
    Underrun = 7,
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
            _ => Reason::None,
        }
    }
}

/// Host to firmware. (Setpoints are carried inline, not boxed: the firmware has no heap.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    Hello {
        protocol: u8,
    },
    /// Setpoints `first`, `first + 1`, … (their index in the run).
    Setpoints {
        first: u32,
        count: u8,
        points: [Setpoint; MAX_SETPOINTS_PER_FRAME],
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
    },
    /// A command accepted; `free` setpoints fit in the queue now (the host's credit).
    Ack {
        seq: u8,
        free: u16,
    },
    /// A command refused, and why.
    Nak {
        seq: u8,
        reason: Reason,
    },
    Telemetry(Telemetry),
}

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Telemetry {
    pub state: u8,
    pub fault: u8,
    pub queued: u16,
    /// The index of the setpoint being executed.
    pub index: u32,
    pub joints_mdeg: [i32; 3],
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
const HELLO_ACK: u8 = 0x81;
const ACK: u8 = 0x82;
const NAK: u8 = 0x83;
const TELEMETRY: u8 = 0x84;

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
            Command::Hello { protocol } => {
                w.u8(HELLO)?;
                w.u8(seq)?;
                w.u8(*protocol)?;
            }
            Command::Setpoints { first, count, points } => {
                w.u8(SETPOINTS)?;
                w.u8(seq)?;
                w.bytes(&first.to_le_bytes())?;
                w.u8(*count)?;
                for p in points.iter().take(*count as usize) {
                    for j in p.joints_mdeg {
                        w.bytes(&j.to_le_bytes())?;
                    }
                    w.u8(u8::from(p.magnet))?;
                }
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
            HELLO => Command::Hello { protocol: r.u8()? },
            SETPOINTS => {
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
                Command::Setpoints { first, count, points }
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

impl Reply {
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let mut w = W { out, n: 0 };
        match self {
            Reply::HelloAck { protocol, firmware, name, name_len, limits_digest } => {
                w.u8(HELLO_ACK)?;
                w.u8(*protocol)?;
                w.bytes(firmware)?;
                w.u8(*name_len)?;
                w.bytes(&name[..(*name_len as usize).min(MAX_NAME)])?;
                w.bytes(&limits_digest.to_le_bytes())?;
            }
            Reply::Ack { seq, free } => {
                w.u8(ACK)?;
                w.u8(*seq)?;
                w.bytes(&free.to_le_bytes())?;
            }
            Reply::Nak { seq, reason } => {
                w.u8(NAK)?;
                w.u8(*seq)?;
                w.u8(*reason as u8)?;
            }
            Reply::Telemetry(t) => {
                w.u8(TELEMETRY)?;
                w.u8(t.state)?;
                w.u8(t.fault)?;
                w.bytes(&t.queued.to_le_bytes())?;
                w.bytes(&t.index.to_le_bytes())?;
                for j in t.joints_mdeg {
                    w.bytes(&j.to_le_bytes())?;
                }
                for v in t.millivolts {
                    w.bytes(&v.to_le_bytes())?;
                }
                w.u8(u8::from(t.magnet))?;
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
                Reply::HelloAck { protocol, firmware, name, name_len, limits_digest: r.u32()? }
            }
            ACK => Reply::Ack { seq: r.u8()?, free: r.u16()? },
            NAK => Reply::Nak { seq: r.u8()?, reason: Reason::from_u8(r.u8()?) },
            TELEMETRY => Reply::Telemetry(Telemetry {
                state: r.u8()?,
                fault: r.u8()?,
                queued: r.u16()?,
                index: r.u32()?,
                joints_mdeg: [r.i32()?, r.i32()?, r.i32()?],
                millivolts: [r.i16()?, r.i16()?, r.i16()?],
                magnet: r.u8()? != 0,
            }),
            _ => return None,
        };
        r.done().then_some(reply)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_round_trip() {
        let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
        points[0] = Setpoint { joints_mdeg: [1, -90_000, 123_456], magnet: true };
        points[1] = Setpoint { joints_mdeg: [i32::MIN, i32::MAX, 0], magnet: false };
        let cmds = [
            Command::Hello { protocol: PROTOCOL_VERSION },
            Command::Setpoints { first: 70_000, count: 2, points },
            Command::Stop,
            Command::Hold,
            Command::Resume,
            Command::ClearFault,
            Command::Heartbeat,
        ];
        for (i, c) in cmds.iter().enumerate() {
            let mut buf = [0u8; 256];
            let n = c.encode(i as u8, &mut buf).unwrap();
            let (seq, back) = Command::decode(&buf[..n]).unwrap();
            assert_eq!(seq, i as u8);
            // Only the counted setpoints travel.
            match (c, back) {
                (
                    Command::Setpoints { first, count, points },
                    Command::Setpoints { first: f2, count: c2, points: p2 },
                ) => {
                    assert_eq!((*first, *count), (f2, c2));
                    assert_eq!(&points[..*count as usize], &p2[..c2 as usize]);
                }
                (a, b) => assert_eq!(*a, b),
            }
        }
    }

    #[test]
    fn replies_round_trip() {
        let mut name = [0u8; MAX_NAME];
        name[..11].copy_from_slice(b"eezybot-mk2");
        let replies = [
            Reply::HelloAck { protocol: 1, firmware: [0, 1, 0], name, name_len: 11, limits_digest: 0xDEADBEEF },
            Reply::Ack { seq: 7, free: 200 },
            Reply::Nak { seq: 8, reason: Reason::Limit },
            Reply::Telemetry(Telemetry {
                state: 1,
                fault: 0,
                queued: 12,
                index: 99,
                joints_mdeg: [1, 2, 3],
                millivolts: [-5000, 0, 5000],
                magnet: true,
            }),
        ];
        for r in replies {
            let mut buf = [0u8; 256];
            let n = r.encode(&mut buf).unwrap();
            assert_eq!(Reply::decode(&buf[..n]), Some(r));
        }
    }

    #[test]
    fn malformed_payloads_are_refused() {
        assert_eq!(Command::decode(&[]), None);
        assert_eq!(Command::decode(&[0x42, 0]), None);
        assert_eq!(Command::decode(&[SETPOINTS, 0, 0, 0, 0, 0, 200]), None); // count over the maximum
        assert_eq!(Command::decode(&[STOP, 0, 1]), None); // trailing bytes
        assert_eq!(Command::decode(&[SETPOINTS, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2]), None);
        // magnet 2
    }
}
