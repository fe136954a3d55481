//! Motor outputs beyond hobby servos: for the dissertation's DC-motor-with-encoder servos, the
//! controller's voltage as a signed duty cycle. Hobby servos' pulses come from their
//! calibration, [`armc_robot::Servo`].

/// A motor voltage as a signed duty cycle of the supply (H-bridge drive).
pub fn voltage_duty(volts: f64, supply: f64) -> f64 {
    (volts / supply).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_voltages_are_clamped_to_the_supply() {
        assert_eq!(voltage_duty(7.0, 5.0), 1.0);
        assert_eq!(voltage_duty(-2.5, 5.0), -0.5);
    }
}
