//! The default arm's numbers for users without the description file (the firmware): the part of
//! `robots/eezybot-mk2.toml` a board needs. A host test pins [`EEZYBOT_MK2`] to what parsing that
//! file gives, so the two cannot drift.

use crate::coords::{Actuated, Joints};
use crate::kinematics::{Elbow, Geometry};
use crate::limits::Limits;
use crate::servo::{Coordinate, Servo};

/// What a board built for one description knows of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuiltIn {
    pub name: &'static str,
    pub geometry: Geometry,
    pub limits: Limits,
    pub home: Joints,
    /// Limits of the actuated coordinates, per second and per second squared.
    pub max_speed_deg_s: Actuated,
    pub max_accel_deg_s2: Actuated,
    /// How far a measured actuated coordinate may lag the commanded one (`motion.following_error_deg`).
    pub following_error_deg: f64,
    /// Servos 1–3: j1, j2, φ.
    pub servos: [Servo; 3],
}

/// `robots/eezybot-mk2.toml`'s numbers.
pub const EEZYBOT_MK2: BuiltIn = BuiltIn {
    name: "eezybot-mk2",
    geometry: Geometry { d1_mm: 92.0, d2_mm: 135.0, d3_mm: 147.0, tool_dx_mm: 87.0, tool_dz_mm: 0.0, elbow: Elbow::Up },
    limits: Limits { j1_deg: [-45.0, 45.0], j2_deg: [42.5, 125.0], j3_deg: [-145.0, -60.0], phi_deg: [-65.0, 20.0] },
    home: Joints::new(0.0, 90.0, -90.0),
    max_speed_deg_s: Actuated::new(90.0, 150.0, 150.0),
    max_accel_deg_s2: Actuated::new(360.0, 600.0, 600.0),
    following_error_deg: 15.0,
    servos: [
        Servo { coordinate: Coordinate::J1, offset_deg: 90.0, gain: 2.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
        Servo { coordinate: Coordinate::J2, offset_deg: 0.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
        Servo { coordinate: Coordinate::Phi, offset_deg: 90.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
    ],
};

/// The electromagnet's numbers: what `[magnet]` of `robots/eezybot-mk2.toml` says, and the default
/// of a description without that section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagnetNumbers {
    /// Carried by the tool at the magnet's face (g): the Grove board with its coil, an estimate.
    pub mass_g: f64,
    pub holding_force_n: f64,
    pub face_mm: f64,
    pub falloff_mm: f64,
    pub reach_mm: f64,
    pub friction: f64,
    /// The body above the face, for collisions (mm).
    pub height_mm: f64,
    /// How deep a touch from above may go and still be a pick or a place (mm).
    pub touch_mm: f64,
}

/// The Grove electromagnet of the dissertation's gripper (robot.md: about 1 kg, 10 N, at contact).
pub const MAGNET: MagnetNumbers = MagnetNumbers {
    mass_g: 18.0,
    holding_force_n: 10.0,
    face_mm: 20.0,
    falloff_mm: 1.0,
    reach_mm: 10.0,
    friction: 0.4,
    height_mm: 15.0,
    touch_mm: 5.0,
};

/// The joint sensor model's numbers: what `[sensor]` of `robots/eezybot-mk2.toml` says, and the
/// default of a description without that section (off: the identified arm's encoders).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNumbers {
    pub potentiometer: bool,
    pub noise_deg: f64,
    pub filter_alpha: f64,
    pub seed: u64,
}

/// The servos' potentiometers as the dissertation found them (§3.3: "considerable noise",
/// smoothed on the microcontroller by an exponential filter, at the cost of a delay). It gives no
/// figures: the noise and the filter's weight are estimates, the model is off by default.
pub const SENSOR: SensorNumbers = SensorNumbers { potentiometer: false, noise_deg: 0.5, filter_alpha: 0.3, seed: 1 };
