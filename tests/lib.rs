//! Helpers for the workspace-level tests: where the workspace, the shared
//! read-only data and the built `evtrack` binary are.

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the workspace root").to_path_buf()
}

/// `../shared/data` beside the checkout, if present. Tests that need it print
/// a clear message and return early when it is absent.
pub fn shared_data() -> Option<PathBuf> {
    let p = workspace_root().parent()?.join("shared").join("data");
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("SKIPPED: ../shared/data is absent (expected beside the checkout at {})", p.display());
        None
    }
}

/// Runs `cargo metadata` for the workspace and returns its JSON.
pub fn cargo_metadata() -> serde_json::Value {
    let out = std::process::Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1"])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
}

/// Whether the heavy tests were asked for (`EVTRACK_HEAVY=1`).
pub fn heavy() -> bool {
    std::env::var("EVTRACK_HEAVY").is_ok_and(|v| v == "1")
}
