//! Why the firmware faulted, refused a command or ended a stream: [`Reason`], a byte in Naks and
//! telemetry, and what each means for people.

wire_enum! {
    /// Why the firmware faulted, refused something, or ended a stream. (A byte that is no
    /// reason's reads as `None`.)
    pub enum Reason else None {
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
        /// [`TEST_MAX_MS`](super::TEST_MAX_MS), a zero step, or a joint with no room to move in the step's direction
        /// (Nak only).
        TestRefused = 14,
        /// Setpoints or a Dwell of a session whose stream ended off the plan (an underrun, the
        /// watchdog): the frames the host had in flight reach an arm at rest, which must not
        /// take them as a jump; a new session (Hello) plays again (Nak only, not latched).
        Ended = 15,
    }
}

impl Reason {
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
            Reason::Ended => "setpoints after this session's stream had ended off the plan (an underrun or the watchdog braked the arm)",
            Reason::TestRefused => {
                "a motor test it cannot run: no such motor, a time out of bounds, no step, or no room to move"
            }
        }
    }
}
