//! The firmware's logic, independent of any board: it builds for the ESP32 and is tested
//! on the host. Protocol, controller, servo mapping and watchdog arrive with their issues.
#![no_std]
