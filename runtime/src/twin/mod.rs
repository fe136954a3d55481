//! The digital twin: the arm in rapier3d physics with the identified motor models and the
//! firmware's own controller, parts that an electromagnet picks, and the run that ties them
//! to a plan; the rig closes the firmware's own loop through the twin (`armc emulate --twin`,
//! the mirror).

pub mod arm;
pub mod contact;
pub mod incidents;
pub mod magnet;
pub mod rig;
pub mod sim;
