//! What the firmware enforces and drives ([`Config`]), and the millidegree conversions.

use crate::protocol::MAX_NAME;
use armc_robot::builtin::{BuiltIn, EEZYBOT_MK2};
use armc_robot::{Actuated, Joints, Limits, Servo};

// A board built for the default description must be able to say its name in a HelloAck.
const _: () = assert!(EEZYBOT_MK2.name.len() <= MAX_NAME);

/// What the firmware enforces and drives: the robot's limits, speeds and accelerations, its
/// servos' calibrations and its name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// j1, j2, j3 and φ = j2 + j3.
    pub limits: Limits,
    /// Of the actuated coordinates: degrees per second and per second squared.
    pub max_speed_deg_s: Actuated,
    pub max_accel_deg_s2: Actuated,
    /// Boards that measure (encoders): the most an actuated coordinate may be measured from where
    /// it is commanded before the firmware latches `Following` (the description's
    /// `motion.following_error_deg`).
    pub following_error_deg: f64,
    /// Servos 1–3: j1, j2, φ.
    pub servos: [Servo; 3],
    pub name: [u8; MAX_NAME],
    pub name_len: u8,
    /// Where the arm is commanded when the firmware starts (boards that measure adopt the
    /// measured position at the first session instead).
    pub start_deg: Joints,
}

/// What a board built for a description enforces and drives: its limits, speeds and
/// accelerations, following tolerance, servos and name (cut to [`MAX_NAME`] bytes: a host refuses
/// a longer one), starting at HOME.
impl From<&BuiltIn<'_>> for Config {
    fn from(b: &BuiltIn<'_>) -> Config {
        let mut name = [0u8; MAX_NAME];
        let n = b.name.len().min(MAX_NAME);
        name[..n].copy_from_slice(&b.name.as_bytes()[..n]);
        Config {
            limits: b.limits,
            max_speed_deg_s: Actuated::from(b.motion.max_speed_deg_s),
            max_accel_deg_s2: Actuated::from(b.motion.max_accel_deg_s2),
            following_error_deg: b.motion.following_error_deg,
            servos: b.servos,
            name,
            name_len: n as u8,
            start_deg: b.home.joints_deg,
        }
    }
}

impl Config {
    /// What a board built for the default description enforces: armc-robot's built-in
    /// [`EEZYBOT_MK2`], which a host test pins to `robots/eezybot-mk2.toml`.
    pub fn eezybot_mk2() -> Config {
        Config::from(&EEZYBOT_MK2)
    }

    /// A digest of what the firmware enforces, so that a host can refuse a robot whose limits
    /// differ from its description: FNV-1a over the limits, speeds and accelerations (as
    /// little-endian f64) and the name. (The following-error tolerance is the host's to check
    /// too, and is not in it: the digest's value is pinned by hosts in the field.)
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

/// Degrees to the nearest millidegree (no_std has no `f64::round`), saturating at the ends of
/// `i32`.
pub fn to_mdeg(v: f64) -> i32 {
    let x = v * 1000.0;
    if x >= 0.0 {
        (x + 0.5) as i32
    } else {
        (x - 0.5) as i32
    }
}

/// Millidegrees to joints in degrees.
pub(super) fn mdeg(q: [i32; 3]) -> Joints {
    Joints::from(q.map(|v| v as f64 / 1000.0))
}
