//! Readers and writers of event recordings and of evtrack's own files.
//!
//! Architecture invariant: this crate (with the CLI, xtask and tests) is the
//! only one that touches the filesystem. Every output file is written through
//! [`atomic_write`], so a failed write never leaves a partial file.

mod aedat4;
mod atomic;
mod convert;
mod davis;
mod direct;
mod error;
mod evt;
pub mod gif;
pub mod labels;
pub mod mat;
pub mod png;
mod recording;
mod text;
pub mod tracks;

pub use self::gif::{GifFrame, GifWriter, gif_palette, read_gif, write_gif};
pub use self::png::{ImageError, RgbImage, read_png_rgb, stage_gray_png, stage_rgb_png, write_gray_png, write_rgb_png};
pub use aedat4::AEDAT4_MAGIC;
pub use atomic::{Staged, atomic_write, commit_all, remove_pending, stage_write};
pub use convert::{
    CoordinateBase, Decision, FieldReport, InFormat, Origin, PolarityEncoding, ReadOptions, ReadReport, SensorSize,
    SortReport, TimeUnit,
};
pub use error::IoError;
pub use labels::{
    CsvError, LABELS_HEADER, LabelSink, LabelsWriter, check_label_rows, read_labels, read_labels_from,
    stage_labels_while, write_labels, write_labels_to, write_labels_while,
};
pub use recording::{
    Loaded, OutFormat, davis_struct, read_recording, read_recording_bytes, stage_recording, write_recording,
};
pub use tracks::{TRACKS_HEADER, check_track_windows, read_tracks, read_tracks_from, write_tracks, write_tracks_to};

/// The types the readers and writers take and give (from `evtrack-core`), so that a user of this
/// crate alone need not depend on that one too.
pub use evtrack_core::{Event, LabelRow, ObjectState, Recording, Resolution, TrackMode};
