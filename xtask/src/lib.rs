//! The library half of xtask: the reproduction and benchmark logic, callable
//! from `cargo xtask` and from xtask's own tests (the results freshness test).

pub mod bench;
pub mod compare;
pub mod repro;
pub mod roc;

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask sits in the workspace root").to_path_buf()
}
