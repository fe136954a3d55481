//! The robot's cell as plain data, parsed from text (no file reading here):
//! - [`scene`]: the table, fixtures (feeders, pallets) and ferromagnetic parts of a cell;
//! - [`simtwo`]: the arm's solids (shape, mass, pose) from its SimTwo model;
//! - [`arm`]: the arm's collision shapes (parry3d), posed for any joint angles;
//! - [`sweep`]: a planned motion swept through a scene, for `armc check` (E305);
//! - [`magnet`]: what its magnet statements do to the parts, for `armc check` (W306, W307).
//!
//! The twin (`armc-runtime`) builds its rapier bodies and its links' colliders from these, so
//! that the checker and the twin collide the same shapes.

pub mod arm;
pub mod magnet;
pub mod probe;
pub mod scene;
pub mod simtwo;
pub mod sweep;
