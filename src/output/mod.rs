//! What armc shows and writes: diagnostics (terminal and JSON), plans (CSV, JSON, SVG), and
//! runs (the summary JSON, the trace CSV, the twin's SVG). The library crates return data;
//! only this module turns it into text and pictures.

pub mod diag;
pub mod plan;
pub mod plot;
pub mod plot_experiment;
pub mod run;
