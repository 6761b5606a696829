//! Readers and writers of event recordings and of evtrack's own files.
//!
//! Architecture invariant: this crate (with the CLI, xtask and tests) is the
//! only one that touches the filesystem. Every output file is written through
//! [`atomic_write`], so a failed write never leaves a partial file.

mod atomic;

pub use atomic::atomic_write;
