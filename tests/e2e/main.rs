//! The end-to-end tests of the `armc` binary, one test binary for the workspace root (each file a
//! module): one link of the physics, the plots and the rest instead of one per file. The tests
//! that stream to an emulated robot in real time do not share the cores with the twin's and the
//! browser's (`common::Cores`).

mod common;
mod devtools;

mod bounds;
mod check;
mod collide;
#[cfg(unix)]
mod docs;
mod experiment;
mod files;
mod goals;
mod mcap;
mod mirror;
mod plan;
mod plot;
mod robustness;
mod run;
mod serial;
#[cfg(unix)]
mod signals;
mod view;
mod view_cli;
mod warnings;
