//! The robot's cell as plain data, parsed from text (no file reading here):
//! - [`scene`]: the fixtures (tables, feeders, pallets) and the ferromagnetic parts of a cell;
//! - [`simtwo`]: the arm's solids (shape, mass, pose) from its SimTwo model.
//!
//! The twin (`armc-runtime`) builds its rapier bodies from these; the collision sweep that
//! `armc check --scene` will run over a plan belongs here too, so that the checker and the twin
//! collide the same shapes.

pub mod scene;
pub mod simtwo;
