//! Execution backends for armc programs: the digital twin (the motor model and the firmware's
//! own controller in rapier3d physics) and, later, the serial link.
pub use armc_fw_core as firmware;
pub use armc_lang as lang;

pub mod motor;
pub mod serial;
pub mod servo_loop;
pub mod twin;
