//! Execution backends for armc programs: the digital twin (the motor model and the firmware's
//! own controller in rapier3d physics) and the real robot over serial (the host side of the
//! protocol, and an emulator of the firmware behind a pseudo-terminal). Both return one
//! [`report::RunReport`]. The [`mirror::Mirror`] runs the twin beside the real arm.
pub use armc_fw_core as firmware;
pub use armc_lang as lang;

pub mod experiment;
pub mod mirror;
pub mod motor;
pub mod report;
pub mod serial;
pub mod servo_loop;
pub mod twin;
