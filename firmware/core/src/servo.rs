//! Servo outputs: the coordinate each servo turns (j1, j2 or φ) through its calibration to a
//! servo angle, then to a pulse width for a 50 Hz hobby servo — or, for the dissertation's
//! DC-motor-with-encoder servos, the controller's voltage as a signed duty cycle.

/// One servo's calibration (robot description, `[[servos]]`): angle = offset + gain · q.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    pub offset_deg: f64,
    pub gain: f64,
    pub pulse_min_us: f64,
    pub pulse_max_us: f64,
}

/// The PWM period of hobby servos (50 Hz).
pub const PERIOD_US: f64 = 20_000.0;

impl Calibration {
    /// The servo angle (0–180°, clamped) for a coordinate's angle in degrees.
    pub fn servo_angle(&self, q_deg: f64) -> f64 {
        let a = self.offset_deg + self.gain * q_deg;
        a.clamp(0.0, 180.0)
    }

    /// The pulse width in microseconds for a coordinate's angle.
    pub fn pulse_us(&self, q_deg: f64) -> f64 {
        self.pulse_min_us + (self.pulse_max_us - self.pulse_min_us) * self.servo_angle(q_deg) / 180.0
    }

    /// The PWM duty (0–1 of the 20 ms period) for a coordinate's angle.
    pub fn duty(&self, q_deg: f64) -> f64 {
        self.pulse_us(q_deg) / PERIOD_US
    }
}

/// The coordinates the three servos turn, from joint angles j1, j2, j3: (j1, j2, φ = j2 + j3).
pub fn servo_coordinates(joints_deg: [f64; 3]) -> [f64; 3] {
    [joints_deg[0], joints_deg[1], joints_deg[1] + joints_deg[2]]
}

/// A motor voltage as a signed duty cycle of the supply (H-bridge drive).
pub fn voltage_duty(volts: f64, supply: f64) -> f64 {
    (volts / supply).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: Calibration = Calibration { offset_deg: 90.0, gain: 2.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 };
    const ARM: Calibration = Calibration { offset_deg: 0.0, gain: 1.0, pulse_min_us: 500.0, pulse_max_us: 2500.0 };

    #[test]
    fn home_maps_to_the_servos_middle_and_the_gear_doubles_the_base() {
        // robot.md: servo 1 = 90° + 2·j1, servo 2 = j2, servo 3 = 90° + φ.
        assert_eq!(BASE.pulse_us(0.0), 1500.0);
        assert_eq!(BASE.servo_angle(45.0), 180.0);
        assert_eq!(BASE.servo_angle(-45.0), 0.0);
        assert_eq!(ARM.pulse_us(90.0), 1500.0);
        let phi = Calibration { offset_deg: 90.0, ..ARM };
        assert_eq!(phi.pulse_us(servo_coordinates([0.0, 90.0, -90.0])[2]), 1500.0);
        assert!((BASE.duty(0.0) - 0.075).abs() < 1e-12);
    }

    #[test]
    fn out_of_range_commands_are_clamped_to_the_servo() {
        assert_eq!(BASE.pulse_us(90.0), 2500.0);
        assert_eq!(voltage_duty(7.0, 5.0), 1.0);
        assert_eq!(voltage_duty(-2.5, 5.0), -0.5);
    }
}
