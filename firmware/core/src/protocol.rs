//! The messages between the host (`armc run --port`) and the firmware, as payloads of frames
//! (see `frame.rs` and docs/protocol.md). All numbers are little-endian; angles are in
//! thousandths of a degree (i32), voltages in millivolts (i16). Version 3 added sessions, dwells,
//! the commanded state in telemetry and the firmware's version in a refusal; version 4 adds the
//! motor test (an open-loop or velocity-loop step on one motor, streamed as fast samples) and the
//! board's capabilities in the HelloAck.

/// Declares an enum carried as one byte (`#[repr(u8)]`, its variants' codes given) with its
/// `from_u8`, made from those codes so that the decoding cannot miss a variant: the variant of a
/// byte, or None for a byte that is none's — or, declared `enum Name else Variant`, that variant.
macro_rules! wire_enum {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $code:literal,)+ }) => {
        wire_enum!(@enum $(#[$meta])* $name { $($(#[$vmeta])* $variant = $code,)+ });
        impl $name {
            /// The variant whose code is `v`, if any.
            pub fn from_u8(v: u8) -> Option<$name> {
                match v {
                    $($code => Some($name::$variant),)+
                    _ => None,
                }
            }
        }
    };
    ($(#[$meta:meta])* pub enum $name:ident else $fallback:ident { $($(#[$vmeta:meta])* $variant:ident = $code:literal,)+ }) => {
        wire_enum!(@enum $(#[$meta])* $name { $($(#[$vmeta])* $variant = $code,)+ });
        impl $name {
            /// The variant whose code is `v`, the fallback if none's is.
            pub fn from_u8(v: u8) -> $name {
                match v {
                    $($code => $name::$variant,)+
                    _ => $name::$fallback,
                }
            }
        }
    };
    (@enum $(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $code:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(u8)]
        pub enum $name {
            $($(#[$vmeta])* $variant = $code,)+
        }
    };
}

mod codec;
mod motor_test;
mod reason;
pub use codec::{hello_ack_versions, hello_version, SETPOINT_BYTES};
pub use motor_test::{TestDrive, TestEnd, TestSample};
pub use reason::Reason;

/// The protocol's version: a host and a firmware talk only if theirs are equal. The first
/// bytes of Hello (`[type, seq, protocol]`), HelloAck (`[type, protocol, firmware[3]]`) and of a
/// version Nak (`[type, seq, reason, detail]`) keep their layout in every version, so that each
/// end can name the other's version even when the rest has changed.
pub const PROTOCOL_VERSION: u8 = 6;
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

wire_enum! {
    /// What the firmware is doing.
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
        /// The magnet now (1 on, 0 off): kept through a Stop and a new session, so a part the
        /// last run held may still hang on it (protocol 5).
        magnet: u8,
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
