//! Servo calibrations: the coordinate each servo turns (j1, j2 or φ) through
//! angle = offset + gain · coordinate to a servo angle, then to a pulse width for a 50 Hz
//! hobby servo.

/// Which actuated coordinate a servo turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "lowercase"))]
pub enum Coordinate {
    J1,
    J2,
    Phi,
}

/// One servo's calibration (robot description, `[[servos]]`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Servo {
    pub coordinate: Coordinate,
    pub offset_deg: f64,
    pub gain: f64,
    pub pulse_min_us: f64,
    pub pulse_max_us: f64,
}

/// The PWM period of hobby servos (50 Hz).
pub const PERIOD_US: f64 = 20_000.0;

impl Servo {
    /// The servo angle (0–180°, clamped) for its coordinate's angle in degrees.
    pub fn servo_angle(&self, q_deg: f64) -> f64 {
        let a = self.offset_deg + self.gain * q_deg;
        a.clamp(0.0, 180.0)
    }

    /// The pulse width in microseconds for its coordinate's angle.
    pub fn pulse_us(&self, q_deg: f64) -> f64 {
        self.pulse_min_us + (self.pulse_max_us - self.pulse_min_us) * self.servo_angle(q_deg) / 180.0
    }

    /// The PWM duty (0–1 of the 20 ms period) for its coordinate's angle.
    pub fn duty(&self, q_deg: f64) -> f64 {
        self.pulse_us(q_deg) / PERIOD_US
    }
}

#[cfg(test)]
mod tests {
    use crate::builtin::EEZYBOT_MK2;
    use crate::coords::Joints;

    #[test]
    fn home_maps_to_the_servos_middle_and_the_gear_doubles_the_base() {
        // robot.md: servo 1 = 90° + 2·j1, servo 2 = j2, servo 3 = 90° + φ.
        let [base, arm, phi] = EEZYBOT_MK2.servos;
        assert_eq!(base.pulse_us(0.0), 1500.0);
        assert_eq!(base.servo_angle(45.0), 180.0);
        assert_eq!(base.servo_angle(-45.0), 0.0);
        assert_eq!(arm.pulse_us(90.0), 1500.0);
        assert_eq!(phi.pulse_us(Joints::new(0.0, 90.0, -90.0).actuated().phi), 1500.0);
        assert!((base.duty(0.0) - 0.075).abs() < 1e-12);
        // Out of range commands are clamped to the servo.
        assert_eq!(base.pulse_us(90.0), 2500.0);
    }
}
