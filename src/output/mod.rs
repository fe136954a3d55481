//! What armc shows and writes: diagnostics (terminal and JSON), plans (CSV, JSON), plots (SVG
//! or PNG: plans, runs, experiments), and runs (the summary JSON, the trace CSV). The library crates return data;
//! only this module turns it into text and pictures.

pub mod diag;
pub mod plan;
pub mod plot;
pub mod run;
pub mod view;
