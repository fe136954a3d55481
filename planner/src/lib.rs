//! Motion planning for armc: a motion program in, a time-parameterised plan out, sampled at any
//! time. See [`build::plan`].
// Joint-by-joint arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod bounds;
pub mod build;
mod chain;
pub mod corner;
pub mod curve;
pub mod jet;
mod moves;
pub mod plan;
pub mod profile;
mod speeds;
mod zones;
