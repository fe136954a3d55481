//! The binary's access to files for the libraries: the reader handed to robot loading (the
//! description file and the twin model it names). The one seam where a guarded reader goes.

use armc_robot::ReadText;
use std::sync::Arc;

/// Reads a whole text file.
pub fn read_text() -> ReadText {
    Arc::new(|path: &std::path::Path| std::fs::read_to_string(path).map_err(|e| e.to_string()))
}
