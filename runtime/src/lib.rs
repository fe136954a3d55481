//! Execution backends for armc programs. The digital twin and the serial link arrive with
//! their issues; for now this crate only ties the pipeline together.
pub use armc_fw_core as firmware;
pub use armc_lang as lang;
