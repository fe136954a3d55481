//! The arm's model, shared by the host tools and the firmware: coordinates as types, the limit
//! check, forward and inverse kinematics, the DH chain and path geometry — all `no_std`, without
//! an allocator, and the robot description's sections as plain structs ([`section`], the default
//! arm's in [`builtin`]). The `std` feature (on by default) adds the robot description file: the
//! TOML [`Robot`], its validation and the built-in descriptions.
//!
//! Conventions:
//! - Angles in degrees, lengths in millimetres, times in seconds.
//! - Joint angles are [`Joints`] (j1, j2, j3); what the servos turn is [`Actuated`]
//!   (j1, j2, φ = j2 + j3). Convert with [`Joints::actuated`] and [`Actuated::joints`] only.
//! - TCP points and directions are plain `[f64; 3]` ([`kinematics::Point`]): the planner works
//!   on them coordinate by coordinate (jets, per-axis limits), and outputs print them as they
//!   are. nalgebra does the vector algebra inside ([`geometry`], [`dh`]).
//! - Poses and frames are `nalgebra::Isometry3<f64>` (the TCP's pose, the DH frames).
#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod builtin;
pub mod coords;
pub mod dh;
pub mod fmt;
pub mod geometry;
pub mod kinematics;
pub mod limits;
mod math;
pub mod section;
pub mod servo;

#[cfg(feature = "std")]
pub mod description;
#[cfg(feature = "std")]
pub mod strict;

pub use builtin::BuiltIn;
pub use coords::{Actuated, Joints};
pub use kinematics::{Elbow, Geometry, IkError, Point, ReachCheck};
pub use limits::{LimitBreak, Limits, LIMIT_TOLERANCE_DEG};
pub use nalgebra;
pub use section::{Controller, Home, Magnet, MotionLimits, Motor, Sensor};
pub use servo::{Coordinate, Servo};

#[cfg(feature = "std")]
pub use description::{LoadError, ReadText, Robot};
