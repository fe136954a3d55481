//! The messages as bytes: each command's and reply's layout after its type code (docs/protocol.md),
//! written into a caller's buffer and read back, and the versions read from the prefixes every
//! version keeps.

use super::{Command, Reason, Reply, Setpoint, Telemetry, TestDrive, TestSample, MAX_NAME, MAX_SETPOINTS_PER_FRAME};

// The type codes, each payload's first byte: host to firmware below 0x80, firmware to host above.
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
    /// Its type code.
    fn code(&self) -> u8 {
        match self {
            Command::Hello { .. } => HELLO,
            Command::Setpoints { .. } => SETPOINTS,
            Command::Dwell { .. } => DWELL,
            Command::Test { .. } => TEST,
            Command::Stop => STOP,
            Command::Hold => HOLD,
            Command::Resume => RESUME,
            Command::ClearFault => CLEAR_FAULT,
            Command::Heartbeat => HEARTBEAT,
        }
    }

    /// Writes `[type, seq, body…]`; returns the length, or None if `out` is too small.
    pub fn encode(&self, seq: u8, out: &mut [u8]) -> Option<usize> {
        let mut w = W { out, n: 0 };
        w.u8(self.code())?;
        w.u8(seq)?;
        match self {
            Command::Hello { protocol, session } => {
                w.u8(*protocol)?;
                w.bytes(&session.to_le_bytes())?;
            }
            Command::Dwell { session, first, ticks } => {
                w.bytes(&session.to_le_bytes())?;
                w.bytes(&first.to_le_bytes())?;
                w.bytes(&ticks.to_le_bytes())?;
            }
            Command::Setpoints { session, first, count, points } => {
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
            // Real-time commands: the type and the sequence number only.
            Command::Stop | Command::Hold | Command::Resume | Command::ClearFault | Command::Heartbeat => {}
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
    /// Its type code.
    fn code(&self) -> u8 {
        match self {
            Reply::HelloAck { .. } => HELLO_ACK,
            Reply::Ack { .. } => ACK,
            Reply::Nak { .. } => NAK,
            Reply::Telemetry(_) => TELEMETRY,
            Reply::TestSample(_) => TEST_SAMPLE,
        }
    }

    /// Writes `[type, body…]`; returns the length, or None if `out` is too small.
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let mut w = W { out, n: 0 };
        w.u8(self.code())?;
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
                magnet,
            } => {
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
                w.u8(*magnet)?;
            }
            Reply::Ack { seq, free } => {
                w.u8(*seq)?;
                w.bytes(&free.to_le_bytes())?;
            }
            Reply::Nak { seq, reason, detail } => {
                w.u8(*seq)?;
                w.u8(*reason as u8)?;
                w.u8(*detail)?;
            }
            Reply::Telemetry(t) => {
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

    /// Reads a reply; None for anything malformed.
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
                    magnet: r.u8()?,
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
