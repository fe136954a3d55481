//! The edge of armc, shared by the `armc` binary (`src/main.rs`, `src/cli/`), its tests and
//! benches: reading the files it is given ([`files`]) and writing what it shows ([`output`]).
//! The library crates take text and data and return data; this is where I/O and presentation
//! live.

pub mod files;
pub mod output;
