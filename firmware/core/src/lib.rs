//! The firmware's logic, independent of any board: it builds for the ESP32 and is tested
//! on the host. The digital twin runs the same controller code.
#![no_std]

pub mod app;
pub mod controller;
pub mod frame;
pub mod machine;
pub mod protocol;
pub mod sensor;
pub mod servo;
