//! Helpers shared by the end-to-end tests.

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The shipped rescue mission.
pub fn rescue_dir() -> PathBuf {
    root().join("missions/rescue")
}
