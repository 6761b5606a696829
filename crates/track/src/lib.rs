//! evtrack-track: see the crate description; filled in by its issue.
