//! Readers and writers of event recordings and of evtrack's own files.
//!
//! Architecture invariant: this crate (with the CLI, xtask and tests) is the
//! only one that touches the filesystem. Every output file is written through
//! [`atomic_write`], so a failed write never leaves a partial file.

mod atomic;
pub mod labels;
pub mod tracks;
pub mod png;
pub mod gif;

pub use atomic::atomic_write;
pub use labels::{CsvError, LABELS_HEADER, read_labels, read_labels_from, write_labels, write_labels_to};
pub use self::gif::{GifFrame, GifWriter, gif_palette, read_gif, write_gif};
pub use self::png::{ImageError, RgbImage, read_png_rgb, write_gray_png, write_rgb_png};
pub use tracks::{TRACKS_HEADER, read_tracks, read_tracks_from, write_tracks, write_tracks_to};
