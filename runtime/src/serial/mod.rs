//! The real robot's side: the link to the ESP32 over serial (`host`), and the firmware's own
//! logic on this computer behind a pseudo-terminal (`emulator`, Unix only) to test it without a
//! robot.

#[cfg(unix)]
pub mod emulator;
pub mod host;
pub mod link;

use armc_fw_core::machine::{to_mdeg, Config};
use armc_fw_core::protocol::Setpoint;
/// The longest robot name the protocol carries (bytes).
pub use armc_fw_core::protocol::MAX_NAME;
use armc_planner::plan::Sample;
use armc_robot::{BuiltIn, Joints, Robot};

/// Refuses a description whose name the handshake cannot carry: no firmware could answer to it,
/// and no host could recognise one built for it.
pub fn check_name(robot: &Robot) -> Result<(), String> {
    if robot.name.len() > MAX_NAME {
        return Err(format!(
            "the robot description's name '{}' is {} bytes long; the serial protocol carries at most {MAX_NAME}: \
             shorten the name in the description (and the board's)",
            robot.name,
            robot.name.len()
        ));
    }
    Ok(())
}

/// The setpoint the firmware is sent for a sample of the plan: the one mapping from what the plan
/// commands (joints and outputs) to the wire, for the stream, the mirror and their tests.
pub fn setpoint(s: &Sample) -> Setpoint {
    Setpoint { joints_mdeg: s.joints.to_array().map(to_mdeg), magnet: s.magnet }
}

/// What the firmware enforces for a robot description (its limits, speeds, servos and name),
/// commanded at `start_deg` when it starts: what a board built for it would hold.
pub fn firmware_config(robot: &Robot, start_deg: Joints) -> Config {
    Config { start_deg, ..Config::from(&BuiltIn::of(robot)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_board_build_enforces_exactly_the_default_description() {
        let robot = Robot::default_robot();
        assert_eq!(firmware_config(&robot, robot.home.joints_deg), Config::eezybot_mk2());
        assert_eq!(
            firmware_config(&robot, robot.home.joints_deg).limits_digest(),
            Config::eezybot_mk2().limits_digest()
        );
    }
}
