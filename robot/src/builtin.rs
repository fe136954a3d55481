//! The default arm's numbers for users without the description file (the firmware): every
//! section of `robots/eezybot-mk2.toml` but `[twin]` (which names files), as [`BuiltIn`]. A host
//! test pins [`EEZYBOT_MK2`] to [`BuiltIn::of`] the parsed file, as one whole struct, so the two
//! cannot drift and a new field cannot be left out.

use crate::coords::Joints;
use crate::kinematics::{Elbow, Geometry};
use crate::limits::Limits;
use crate::section::{Controller, Home, Magnet, MotionLimits, Motor, Sensor};
use crate::servo::{Coordinate, Servo};

/// A robot description without its files: what a board built for one knows of it. The same
/// section structs as the TOML description's; the name is borrowed (`'static` for a built-in, the
/// description's own for [`BuiltIn::of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuiltIn<'a> {
    pub name: &'a str,
    pub geometry: Geometry,
    pub limits: Limits,
    pub home: Home,
    pub motion: MotionLimits,
    /// Servos 1–3: j1, j2, φ.
    pub servos: [Servo; 3],
    pub motor: Motor,
    pub controller: Controller,
    pub magnet: Magnet,
    pub sensor: Sensor,
}

#[cfg(feature = "std")]
impl<'a> BuiltIn<'a> {
    /// The built-in view of a loaded description: every section but the twin's.
    pub fn of(robot: &'a crate::Robot) -> BuiltIn<'a> {
        // Named field by field, none left to `..`: a new section of the description is a compile
        // error here until it is put in the built-in or left out on purpose.
        let crate::Robot {
            name,
            geometry,
            limits,
            home,
            motion,
            servos,
            motor,
            controller,
            twin: _,
            magnet,
            sensor,
            origin: _,
        } = robot;
        BuiltIn {
            name,
            geometry: *geometry,
            limits: *limits,
            home: *home,
            motion: *motion,
            servos: *servos,
            motor: *motor,
            controller: *controller,
            magnet: *magnet,
            sensor: *sensor,
        }
    }
}

/// `robots/eezybot-mk2.toml`'s numbers.
pub const EEZYBOT_MK2: BuiltIn<'static> = BuiltIn {
    name: "eezybot-mk2",
    geometry: Geometry { d1_mm: 92.0, d2_mm: 135.0, d3_mm: 147.0, tool_dx_mm: 87.0, tool_dz_mm: 0.0, elbow: Elbow::Up },
    limits: Limits { j1_deg: [-45.0, 45.0], j2_deg: [42.5, 125.0], j3_deg: [-145.0, -60.0], phi_deg: [-65.0, 20.0] },
    home: Home { joints_deg: Joints::new(0.0, 90.0, -90.0) },
    motion: MotionLimits {
        max_speed_deg_s: [90.0, 150.0, 150.0],
        max_accel_deg_s2: [360.0, 600.0, 600.0],
        max_jerk_deg_s3: [3600.0, 6000.0, 6000.0],
        max_tcp_speed_mm_s: 250.0,
        max_tcp_accel_mm_s2: 1000.0,
        max_tcp_jerk_mm_s3: 10000.0,
        following_error_deg: 15.0,
    },
    servos: [
        Servo { coordinate: Coordinate::J1, offset_deg: 90.0, gain: 2.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
        Servo { coordinate: Coordinate::J2, offset_deg: 0.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
        Servo { coordinate: Coordinate::Phi, offset_deg: 90.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 },
    ],
    motor: Motor {
        resistance_ohm: 7.29,
        back_emf_v_s_rad: 1.2,
        viscous_friction: 0.0133,
        coulomb_friction_nm: 0.0396,
        inertia_kg_m2: 0.0176,
        supply_v: 5.0,
        current_limit_a: 0.8,
        gear_ratio: [2.0, 1.0, 1.0],
    },
    controller: Controller {
        rate_hz: 30.0,
        pi_b1: 0.1067,
        pi_b0: 1.355,
        pi_a1: 0.07874,
        feedforward: 0.47418,
        position_gain_per_s: 8.0,
    },
    // The Grove electromagnet of the dissertation's gripper (robot.md: about 1 kg, 10 N, at
    // contact); its mass, the Grove board with its coil, is an estimate.
    magnet: Magnet {
        mass_g: 18.0,
        holding_force_n: 10.0,
        face_mm: 20.0,
        falloff_mm: 1.0,
        reach_mm: 10.0,
        friction: 0.4,
        height_mm: 15.0,
        touch_mm: 5.0,
    },
    // The servos' potentiometers as the dissertation found them (§3.3: "considerable noise",
    // smoothed on the microcontroller by an exponential filter, at the cost of a delay). It gives
    // no figures: the noise and the filter's weight are estimates, and the model is off.
    sensor: Sensor { potentiometer: false, noise_deg: 0.5, filter_alpha: 0.3, seed: 1 },
};

/// The built-in arm's magnet.
impl Default for Magnet {
    fn default() -> Magnet {
        EEZYBOT_MK2.magnet
    }
}

/// The built-in arm's sensors.
impl Default for Sensor {
    fn default() -> Sensor {
        EEZYBOT_MK2.sensor
    }
}
