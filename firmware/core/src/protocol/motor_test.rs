//! The motor test's messages (protocol 4): what drives the tested motor, its samples, and why it
//! ended.

/// What drives the tested motor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TestDrive {
    /// An open-loop voltage step (mV); the firmware caps it to keep the joint under its speed
    /// limit.
    Millivolts(i16),
    /// A step of the velocity PI's reference (mrad/s at the motor's shaft), capped likewise.
    SpeedMradS(i16),
}

wire_enum! {
    /// Why a motor test ended.
    pub enum TestEnd {
        /// It goes on.
        Running = 0,
        /// Its time ran out.
        Time = 1,
        /// The joint came to the end of its travel: stopped where it can still brake inside its
        /// limits.
        Travel = 2,
        /// The joint went faster than its speed limit.
        Speed = 3,
        /// Another command than a Heartbeat arrived.
        Command = 4,
        /// The link went silent (the watchdog).
        Watchdog = 5,
        /// A held joint lagged beyond the following tolerance (a fault latched).
        Fault = 6,
    }
}

/// One sample of a motor test.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TestSample {
    pub session: u16,
    /// Since the test started (ms).
    pub t_ms: u32,
    pub motor: u8,
    /// The motor's shaft speed (mrad/s), the coordinate's position (millidegrees), the voltage
    /// applied (mV) and the current ([`NOT_MEASURED_MA`] where not measured).
    pub speed_mrad_s: i32,
    pub position_mdeg: i32,
    pub millivolts: i16,
    pub milliamps: i16,
    /// [`TestEnd`] as a byte: 0 while it runs.
    pub end: u8,
}
