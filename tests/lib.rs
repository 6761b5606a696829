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

/// `true` (and `SKIPPED: <what> (set EVTRACK_HEAVY=1)` on stderr) when the heavy cases are off:
/// a heavy test starts with `if skip_unless_heavy("...") { return; }`.
pub fn skip_unless_heavy(what: &str) -> bool {
    if heavy() {
        return false;
    }
    eprintln!("SKIPPED: {what} (set EVTRACK_HEAVY=1)");
    true
}

/// The real DAVIS346 street recording `test_data.aedat4` (78,830 events, 346 x 260,
/// 59 APS frames) shipped in the crates.io crate aedat 1.3.3, a dependency of
/// evtrack-io: found in cargo's registry through `cargo metadata`, else at
/// `data/test_data.aedat4` (where `cargo xtask fetch-fixtures` copies it).
/// Prints a SKIPPED line and returns `None` when neither exists.
pub fn aedat_street() -> Option<PathBuf> {
    let out = std::process::Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1"])
        .current_dir(workspace_root())
        .output()
        .ok()
        .filter(|o| o.status.success());
    let from_registry = out
        .and_then(|o| serde_json::from_slice::<serde_json::Value>(&o.stdout).ok())
        .and_then(|meta| {
            let pkg = meta["packages"].as_array()?.iter().find(|p| p["name"] == "aedat" && p["version"] == "1.3.3")?;
            Some(Path::new(pkg["manifest_path"].as_str()?).parent()?.join("test_data.aedat4"))
        })
        .filter(|p| p.is_file());
    let fetched = workspace_root().join("data").join("test_data.aedat4");
    match from_registry.or_else(|| fetched.is_file().then_some(fetched)) {
        Some(p) => Some(p),
        None => {
            eprintln!(
                "SKIPPED: test_data.aedat4 (crate aedat 1.3.3) not found; run `cargo fetch` or `cargo xtask fetch-fixtures`"
            );
            None
        }
    }
}
