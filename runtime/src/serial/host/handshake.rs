//! The start of a run: a new session (Hello, five tries waiting longer each time: 4.4 s), the robot's answer checked (protocol
//! version, name, limits), what it says of the previous run, a latched fault refused or cleared
//! (`--clear-fault`), and a wait until the arm is at rest and Idle in the new session.

use super::{Event, RunOptions, SILENCE_MS};
use crate::report::FaultKind;
use crate::serial::link::Link;
use armc_fw_core::protocol::{
    hello_ack_versions, Command, Reason, Reply, State, Telemetry, MAX_NAME, PROTOCOL_VERSION,
};
use armc_robot::Robot;
use std::time::{Duration, Instant};

/// Hellos sent before the robot counts as silent (each waits `SILENCE_MS`).
const HELLO_TRIES: usize = 3;
/// The waits for a HelloAck, one per try, longer each time (a noisy link loses a frame now and
/// then; a silent one stays silent): 4.4 s in all before "no answer".
pub const HELLO_WAITS_MS: [u64; 5] = [300, 500, 800, 1200, 1600];
/// The longest wait for an arm still braking from an earlier stream to come to rest and go
/// Idle (braking from full speed takes a fraction of a second on any arm armc drives).
pub const IDLE_WAIT_MS: u64 = 3000;

/// A random nonzero session id: the clock and the process id through the standard library's
/// randomly keyed hasher.
pub fn new_session() -> u16 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    h.write_u128(now);
    h.write_u32(std::process::id());
    let v = h.finish();
    let s = (v ^ (v >> 16) ^ (v >> 32) ^ (v >> 48)) as u16;
    s.max(1)
}

/// A robot ready for the session's stream.
pub struct Ready {
    /// Where the firmware commands the arm, at rest and Idle: the stream starts exactly there.
    pub commanded_deg: [f64; 3],
    /// What the build can do (protocol.rs, `CAP_MOTOR_TEST`).
    pub capabilities: u8,
    /// The magnet is on: a part the last run held may still hang on it.
    pub magnet_on: bool,
}

/// How a handshake ends.
pub enum Outcome {
    Ready(Ready),
    /// The robot answered but cannot run this program now: the run ends with this fault.
    Refused(FaultKind, String),
}

fn mdeg(v: [i32; 3]) -> [f64; 3] {
    v.map(|x| x as f64 / 1000.0)
}

/// A version-2 firmware refuses a version-3 Hello with a Nak of its own layout,
/// `[0x83, seq, reason]` (no detail byte), which no longer decodes.
fn is_old_refusal(p: &[u8]) -> bool {
    matches!(p, [0x83, _, r] if *r == Reason::Unknown as u8)
}

/// Starts session `session` with the robot on `link`.
pub fn connect(
    link: &mut Link,
    session: u16,
    robot: &Robot,
    opts: &RunOptions,
    events: &mut dyn FnMut(Event),
) -> Result<Outcome, String> {
    let path = link.path.to_string();
    link.release_control_lines();
    let hello = Command::Hello { protocol: PROTOCOL_VERSION, session };
    let mut answer = None;
    let mut telemetry: Option<Telemetry> = None;
    let seq = link.send(&hello)?;
    let (started, dropped_before) = (Instant::now(), link.dropped());
    let mut heard = 0u32;
    // CRC-valid frames that decode as no reply: how many, the last one's length and kind byte.
    let mut malformed: Option<(u32, usize, u8)> = None;
    'tries: for (attempt, wait_ms) in HELLO_WAITS_MS.iter().enumerate() {
        if attempt > 0 {
            link.resend(seq, &hello)?;
        }
        let asked = Instant::now();
        while asked.elapsed() < Duration::from_millis(*wait_ms) {
            for p in link.poll()? {
                heard += 1;
                match Reply::decode(&p) {
                    Some(r @ Reply::HelloAck { .. }) => {
                        answer = Some(r);
                        break 'tries;
                    }
                    Some(Reply::Nak { reason: Reason::Version, detail, .. }) => {
                        return Err(format!(
                            "the robot at {path} speaks protocol version {detail}, armc speaks version \
                             {PROTOCOL_VERSION}: update the firmware or armc so that both match"
                        ));
                    }
                    Some(Reply::Telemetry(t)) if t.session == session => telemetry = Some(t),
                    Some(_) => {}
                    None => {
                        malformed = Some((
                            malformed.map_or(0, |m: (u32, usize, u8)| m.0) + 1,
                            p.len(),
                            p.first().copied().unwrap_or(0),
                        ));
                        if let Some((protocol, fw)) = hello_ack_versions(&p).filter(|(v, _)| *v != PROTOCOL_VERSION) {
                            return Err(format!(
                                "the robot at {path} answers in protocol version {protocol} (firmware {}.{}.{}), \
                                 armc speaks version {PROTOCOL_VERSION}: update the firmware or armc so that both match",
                                fw[0], fw[1], fw[2]
                            ));
                        }
                        if is_old_refusal(&p) {
                            return Err(format!(
                                "the robot at {path} speaks an older protocol version than armc's \
                                 {PROTOCOL_VERSION}: update its firmware"
                            ));
                        }
                    }
                }
            }
        }
    }
    let Some(Reply::HelloAck {
        protocol,
        firmware,
        name,
        name_len,
        limits_digest,
        session: acked,
        state,
        fault,
        previous,
        commanded_mdeg,
        capabilities,
        magnet,
    }) = answer
    else {
        if let Some((n, len, kind)) = malformed {
            return Err(format!(
                "a malformed answer from the board at {path}, {n} times: its CRC holds but it decodes as no reply of \
                 protocol {PROTOCOL_VERSION} (the last: {len} bytes, kind byte 0x{kind:02x}; expected a HelloAck of its size)"
            ));
        }
        let corrupted = link.dropped().saturating_sub(dropped_before);
        if heard > 0 || corrupted > 0 {
            let secs = started.elapsed().as_secs_f64();
            return Err(format!(
                "the robot at {path} answers, but its answer to Hello never arrived intact in {} tries over {secs:.1} s: \
                 {corrupted} frames corrupted and {heard} others received ({:.0} corrupted a second) — a noisy \
                 link: check the cable, the connectors and the baud rate",
                HELLO_WAITS_MS.len(),
                f64::from(corrupted) / secs.max(1e-3)
            ));
        }
        return Err(format!("no answer from {path}: is the robot connected and its firmware running?"));
    };
    let fw = format!("{}.{}.{}", firmware[0], firmware[1], firmware[2]);
    if protocol != PROTOCOL_VERSION {
        return Err(format!(
            "the robot at {path} answers in protocol version {protocol} (firmware {fw}), armc speaks version \
             {PROTOCOL_VERSION}: update the firmware or armc so that both match"
        ));
    }
    if acked != session {
        return Err(format!("the robot at {path} answered for session {acked}, not this run's {session}"));
    }
    let name = String::from_utf8_lossy(&name[..(name_len as usize).min(MAX_NAME)]).into_owned();
    let expected = crate::serial::firmware_config(robot, robot.home.joints_deg).limits_digest();
    if name != robot.name || limits_digest != expected {
        return Ok(Outcome::Refused(
            FaultKind::Refused,
            format!(
                "the robot at {path} is '{name}' (firmware {fw}) and enforces other limits than the description '{}': \
                 refusing to run (digest {limits_digest:08x}, expected {expected:08x})",
                robot.name
            ),
        ));
    }
    events(Event::Note(&format!("connected to '{name}' (firmware {fw}) at {path}")));
    let previous = Reason::from_u8(previous);
    if previous != Reason::None {
        events(Event::Note(&format!(
            "the previous run ended: {}; the arm braked to rest",
            previous.describe().trim_end_matches(" (watchdog)")
        )));
    }
    let fault = Reason::from_u8(fault);
    if fault != Reason::None || state == State::Fault as u8 {
        if !opts.clear_fault {
            return Ok(Outcome::Refused(
                FaultKind::FirmwareFault,
                format!(
                    "the robot at {path} has a latched fault: {}; run again with --clear-fault to clear it",
                    fault.describe()
                ),
            ));
        }
        events(Event::Note(&format!(
            "the robot had a latched fault: {}; clearing it (--clear-fault)",
            fault.describe()
        )));
        clear_fault(link)?;
    }
    let mut commanded = mdeg(commanded_mdeg);
    let t = match wait_until_idle(link, session, state, telemetry, events)? {
        Ok(t) => t,
        Err(refusal) => return Ok(refusal),
    };
    if t.state == State::Idle as u8 {
        commanded = mdeg(t.commanded_mdeg);
    }
    // On if either report says so: a held part is the danger.
    let magnet_on = magnet != 0 || t.magnet;
    Ok(Outcome::Ready(Ready { commanded_deg: commanded, capabilities, magnet_on }))
}

/// Sends ClearFault until it is acknowledged (three tries).
fn clear_fault(link: &mut Link) -> Result<(), String> {
    for _ in 0..HELLO_TRIES {
        let seq = link.send(&Command::ClearFault)?;
        let asked = Instant::now();
        while asked.elapsed() < Duration::from_millis(SILENCE_MS) {
            for p in link.poll()? {
                if let Some(Reply::Ack { seq: s, .. }) = Reply::decode(&p) {
                    if s == seq {
                        return Ok(());
                    }
                }
            }
        }
    }
    Err(format!("the robot at {} did not acknowledge ClearFault", link.path))
}

/// Waits (bounded) for telemetry of this session saying Idle with no fault: an arm still
/// braking from an earlier stream comes to rest first. Heartbeats keep the link fed meanwhile.
fn wait_until_idle(
    link: &mut Link,
    session: u16,
    state: u8,
    mut last: Option<Telemetry>,
    events: &mut dyn FnMut(Event),
) -> Result<Result<Telemetry, Outcome>, String> {
    if state == State::Braking as u8 {
        events(Event::Note("the arm is still braking from the previous stream: waiting for it to come to rest"));
    }
    let started = Instant::now();
    let mut heard = Instant::now();
    let mut beat = Instant::now();
    loop {
        if let Some(t) = last.filter(|t| t.state == State::Idle as u8 && t.fault == 0) {
            return Ok(Ok(t));
        }
        if heard.elapsed() > Duration::from_millis(SILENCE_MS) {
            let m = match last {
                None => format!("the robot at {} answered the handshake but sends no telemetry", link.path),
                Some(_) => format!("the robot at {} went silent after the handshake", link.path),
            };
            return Ok(Err(Outcome::Refused(FaultKind::LinkLost, m)));
        }
        if started.elapsed() > Duration::from_millis(IDLE_WAIT_MS) {
            let t = last.unwrap_or_default();
            let what = match State::from_u8(t.state) {
                Some(State::Fault) => format!("reports a fault ({})", Reason::from_u8(t.fault).describe()),
                Some(s) => format!("is still {s:?}"),
                None => format!("reports an unknown state {}", t.state),
            };
            return Ok(Err(Outcome::Refused(
                FaultKind::FirmwareFault,
                format!("the robot at {} {what} after {IDLE_WAIT_MS} ms: it is not at rest and ready", link.path),
            )));
        }
        if beat.elapsed() > Duration::from_millis(super::HEARTBEAT_MS) {
            link.send(&Command::Heartbeat)?;
            beat = Instant::now();
        }
        for p in link.poll()? {
            heard = Instant::now();
            if let Some(Reply::Telemetry(t)) = Reply::decode(&p) {
                if t.session == session {
                    last = Some(t);
                }
            }
        }
    }
}
