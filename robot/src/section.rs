//! The sections of the robot description that hold only numbers, one struct each, shared by the
//! TOML description (`description.rs`, std: the serde derives are behind the `std` feature) and
//! the built-in arm of boards without a file system (`builtin.rs`, no_std). The other sections'
//! structs live beside what they describe: `[geometry]` is [`crate::Geometry`], `[limits]`
//! [`crate::Limits`], `[[servos]]` [`crate::Servo`]; `[twin]`, which names files, is std only.

use crate::coords::Joints;

/// `[home]`: where HOME is.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Home {
    pub joints_deg: Joints,
}

/// `[motion]`: limits of the actuated coordinates (j1, j2, φ) and of the TCP.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct MotionLimits {
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub max_speed_deg_s: [f64; 3],
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub max_accel_deg_s2: [f64; 3],
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub max_jerk_deg_s3: [f64; 3],
    pub max_tcp_speed_mm_s: f64,
    pub max_tcp_accel_mm_s2: f64,
    pub max_tcp_jerk_mm_s3: f64,
    /// How far a measured actuated coordinate may lag the commanded one before a run faults.
    pub following_error_deg: f64,
}

/// `[motor]`: the identified DC motor at its output shaft, the same for the three servos.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Motor {
    pub resistance_ohm: f64,
    pub back_emf_v_s_rad: f64,
    pub viscous_friction: f64,
    pub coulomb_friction_nm: f64,
    pub inertia_kg_m2: f64,
    pub supply_v: f64,
    pub current_limit_a: f64,
    /// Motor turns per coordinate turn (j1, j2, φ).
    #[cfg_attr(feature = "std", serde(deserialize_with = "crate::strict::array"))]
    pub gear_ratio: [f64; 3],
}

/// `[controller]`: the velocity PI with feed-forward, and the position loop above it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Controller {
    pub rate_hz: f64,
    pub pi_b1: f64,
    pub pi_b0: f64,
    pub pi_a1: f64,
    pub feedforward: f64,
    /// The position loop's gain (1/s): speed reference = plan speed + gain · position error.
    pub position_gain_per_s: f64,
}

/// `[magnet]`: the electromagnet at the tool, as the twin models it. Its face (a square, facing
/// down from the TCP) pulls the first steel part in front of it with
/// `holding_force_n · overlap / (1 + gap / falloff_mm)²` up to `reach_mm` away, where overlap is
/// the share of the face over the part; a part on the face stays while the motion asks for less
/// than that pull (along the face's normal) and less than `friction` times what is left of it
/// (along the face). A description without the section gets the built-in arm's
/// ([`Magnet::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Magnet {
    /// Its mass, carried by the tool at the magnet's face (g).
    pub mass_g: f64,
    /// The pull on a steel part covering the whole face, at contact (N).
    pub holding_force_n: f64,
    /// The side of the face (mm).
    pub face_mm: f64,
    /// The gap at which the pull falls to a quarter (mm).
    pub falloff_mm: f64,
    /// Beyond this gap the magnet pulls nothing (mm).
    pub reach_mm: f64,
    /// Friction coefficient of a steel part on the face.
    pub friction: f64,
    /// The magnet's body above its face, for collisions: a block of the face's width (mm).
    pub height_mm: f64,
    /// A touch from above this deep at most is a pick or a place, not a collision; `armc check`
    /// counts a part whose top is this close under the face at MAGNET ON as picked (mm).
    pub touch_mm: f64,
}

impl Magnet {
    /// The largest gap (mm) from which the magnet lifts a part of `mass_kg` covering its whole
    /// face: where its pull, `holding_force_n / (1 + gap / falloff_mm)²`, equals the part's
    /// weight (the twin's law; at most `reach_mm`). None if it cannot lift the part even in
    /// contact. 3 mm for a 63 g cube at 10 N and a 1 mm falloff.
    pub fn lift_gap_mm(&self, mass_kg: f64) -> Option<f64> {
        let ratio = self.holding_force_n / (mass_kg * 9.81);
        (ratio > 1.0).then(|| (self.falloff_mm * (crate::math::sqrt(ratio) - 1.0)).min(self.reach_mm))
    }
}

/// `[sensor]`: the joint sensors as the twin's controllers read them. Ideal encoders, or (with
/// `potentiometer`) the servos' potentiometers — each reading the true angle plus Gaussian noise
/// of `noise_deg` (standard deviation), drawn from a generator seeded by `seed` — through the
/// firmware's exponential filter `y = filter_alpha·x + (1 − filter_alpha)·y′` at the controller's
/// rate, the speed being the filtered angle's change over the period. A missing section or field
/// is the built-in arm's ([`Sensor::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields, default))]
pub struct Sensor {
    pub potentiometer: bool,
    pub noise_deg: f64,
    pub filter_alpha: f64,
    pub seed: u64,
}
