//! The error type of the recording readers and writers.

use std::path::PathBuf;

use evtrack_core::EventError;
use thiserror::Error;

/// Why a recording could not be read or written. Every variant names the file;
/// the variants about content also name the field and say what was expected.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IoError {
    /// The operating system refused to open, read or write the file.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is none of the supported formats.
    #[error(
        "{}: not a recognised event recording ({reason}); accepted: MAT v5/v7/v7.3 (.mat), AEDAT4 (.aedat4), \
         Prophesee RAW EVT 2.0/3.0 (.raw; for one without its `%` header, the encoding given: option format, \
         `--input-format evt2` or `evt3`), text \
         `t x y p` (.txt, .csv)",
        file.display()
    )]
    UnknownFormat {
        /// The file.
        file: PathBuf,
        /// What was found instead.
        reason: String,
    },
    /// The file was expected to be a MAT file (by its name or the requested format) but is not one.
    #[error("{}: not a MAT file: {reason}", file.display())]
    NotMat {
        /// The file.
        file: PathBuf,
        /// What was found instead of a MAT header.
        reason: String,
    },
    /// The file ends inside a structure.
    #[error("{}: truncated: {what} at byte {offset} needs {needed} bytes but only {available} remain", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// What was being read.
        what: String,
        /// Byte offset of the structure (in the decompressed stream for compressed MAT variables).
        offset: u64,
        /// Bytes it needs.
        needed: u64,
        /// Bytes left.
        available: u64,
    },
    /// A structure is inconsistent.
    #[error("{}: malformed {format} at byte {offset}: {reason}", file.display())]
    Malformed {
        /// The file.
        file: PathBuf,
        /// The format being parsed (`"MAT v5"`, `"AEDAT4"`, ...).
        format: &'static str,
        /// Byte offset (in the decompressed stream for compressed MAT variables).
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// A size in a header is larger than the file could hold; nothing that large is allocated.
    #[error("{}: absurd size in header: {what} = {size} (at most {limit} possible here); the file is corrupt", file.display())]
    AbsurdSize {
        /// The file.
        file: PathBuf,
        /// Which size.
        what: String,
        /// The size found.
        size: u64,
        /// The largest size that could be valid at that point.
        limit: u64,
    },
    /// A field has a MATLAB class (or HDF5 type) the reader cannot use for it.
    #[error("{}: `{field}` has class {class}, expected {expected}", file.display())]
    UnsupportedClass {
        /// The file.
        file: PathBuf,
        /// The field (`davis.dvs.x`).
        field: String,
        /// Its class.
        class: String,
        /// What would be accepted.
        expected: String,
    },
    /// A struct or field is missing.
    #[error("{}: missing `{field}`; present: {}", file.display(), if present.is_empty() { "nothing".to_string() } else { present.join(", ") })]
    MissingField {
        /// The file.
        file: PathBuf,
        /// The missing struct or field.
        field: String,
        /// What is there instead (names with their classes).
        present: Vec<String>,
    },
    /// An array has a shape its field cannot have (an event field that is a matrix, not a vector).
    #[error("{}: `{field}` is a {} array, expected {expected}", file.display(),
        dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("x"))]
    Shape {
        /// The file.
        file: PathBuf,
        /// The field (`davis.dvs.x`).
        field: String,
        /// Its dimensions, as MATLAB gives them.
        dims: Vec<usize>,
        /// What would be accepted.
        expected: String,
    },
    /// The event fields do not all have the same number of values.
    #[error("{}: event fields have different lengths: {}", file.display(),
        lengths.iter().map(|(n, l)| format!("{n} has {l}")).collect::<Vec<_>>().join(", "))]
    LengthMismatch {
        /// The file.
        file: PathBuf,
        /// Field name and length.
        lengths: Vec<(String, usize)>,
    },
    /// A NaN or infinite value.
    #[error("{}: `{field}`[{index}]{} is {value}, expected a finite number", file.display(), on_line(*line))]
    NonFinite {
        /// The file.
        file: PathBuf,
        /// The field.
        field: String,
        /// 0-based index of the value.
        index: usize,
        /// The value's line in a text recording (1-based), where the file has lines.
        line: Option<usize>,
        /// The value.
        value: f64,
    },
    /// A value that cannot be what the field holds.
    #[error("{}: `{field}`[{index}]{} = {value}: expected {expected}", file.display(), on_line(*line))]
    BadValue {
        /// The file.
        file: PathBuf,
        /// The field.
        field: String,
        /// 0-based index of the value.
        index: usize,
        /// The value's line in a text recording (1-based), where the file has lines.
        line: Option<usize>,
        /// The value, as text.
        value: String,
        /// What would be accepted.
        expected: String,
    },
    /// An event lies outside the sensor.
    #[error(
        "{}: event {index}{} at (x={x}, y={y}) lies outside the {width}x{height} sensor ({detail})",
        file.display(),
        on_line(*line)
    )]
    OutOfSensor {
        /// The file.
        file: PathBuf,
        /// 0-based index of the event.
        index: usize,
        /// The value's line in a text recording (1-based), where the file has lines.
        line: Option<usize>,
        /// Its column, as stored in the file.
        x: i64,
        /// Its row, as stored in the file.
        y: i64,
        /// Sensor width.
        width: u16,
        /// Sensor height.
        height: u16,
        /// How the resolution and coordinate base were obtained.
        detail: String,
    },
    /// Event timestamps go backwards and sorting was not asked for.
    #[error(
        "{}: timestamps go backwards at event {index} (0-based{}): {prev_us} us then {t_us} us; \
         ask for sorting (option sort; `--sort`) to sort the events stably by time",
        file.display(),
        line.map_or_else(String::new, |l| format!("; line {l}"))
    )]
    Unsorted {
        /// The file.
        file: PathBuf,
        /// 0-based index of the first event earlier than its predecessor.
        index: usize,
        /// The value's line in a text recording (1-based), where the file has lines.
        line: Option<usize>,
        /// Timestamp of the predecessor.
        prev_us: i64,
        /// Timestamp of the event.
        t_us: i64,
    },
    /// No events at all.
    #[error("{}: the recording holds no events", file.display())]
    Empty {
        /// The file.
        file: PathBuf,
    },
    /// The data does not say how it is to be read; an override is needed.
    #[error("{}: cannot tell the {what}: {reason}; {hint}", file.display())]
    Ambiguous {
        /// The file.
        file: PathBuf,
        /// What could not be told (`"time unit"`, ...).
        what: String,
        /// Why not.
        reason: String,
        /// Which option settles it.
        hint: String,
    },
    /// The HDF5 layer of a MAT v7.3 file failed.
    #[error("{}: MAT v7.3 (HDF5): {message}", file.display())]
    Hdf5 {
        /// The file.
        file: PathBuf,
        /// What failed.
        message: String,
    },
    /// A text recording has a bad line.
    #[error("{}:{line}: {message}", file.display())]
    Text {
        /// The file.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// The recording cannot be written in the requested format.
    #[error("{}: cannot write {format}: {reason}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The output format.
        format: String,
        /// Why.
        reason: String,
    },
    /// The decoded events do not make a valid recording.
    #[error("{}: {source}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The validation error.
        #[source]
        source: EventError,
    },
}

/// ` (line N)` for a value whose text line is known, else nothing.
fn on_line(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!(" (line {l})"))
}
