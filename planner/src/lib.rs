//! Motion planning for armc: a motion program in, a time-parameterised plan out, sampled at any
//! time. See [`plan::plan`].
// Joint-by-joint arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod bounds;
pub mod chain;
pub mod corner;
pub mod curve;
pub mod jet;
pub mod plan;
pub mod profile;
