//! From decoded arrays to a validated [`Recording`], with provenance: the time
//! unit, the coordinate base, the polarity encoding and the resolution are
//! detected from the data (or given as overrides), and every decision is
//! reported with the evidence it rests on. Nothing is guessed silently: when
//! the data cannot settle a question, reading stops with
//! [`IoError::Ambiguous`] naming the option that settles it.
//!
//! The rules ([`ReadOptions`] overrides each of them):
//! - **Time unit.** An integer class (`int64`, `uint32`, ...) is integer
//!   microseconds. A floating class with any fractional value is seconds
//!   (MATLAB exports, RPG text). A floating class whose values are all whole
//!   numbers is microseconds stored as double when the largest is at least
//!   1000, and ambiguous below that (an error asking for `--time-unit`).
//!   Seconds are converted with `round(t * 1e6)`; the largest rounding
//!   residual is reported.
//! - **Coordinate base.** A coordinate equal to 0 means 0-based. Otherwise a
//!   largest x equal to the width (or y equal to the height) of the size
//!   means 1-based, which 0-based data cannot reach. Otherwise the format's
//!   convention decides and the report says so: 1-based for MAT files
//!   (MATLAB indexes from 1), 0-based for text; AEDAT4 is always 0-based.
//! - **Resolution.** `davis.size = [a b]` (or `[a b c]` with `c` a channel count of 1 or 3, noted in the
//!   report) is read as `[height width]` (the
//!   MATLAB/DAVIS order, `[260 346]` for a DAVIS346) unless only `[width
//!   height]` fits the largest coordinates; without a size, from the largest
//!   coordinates (reported as inferred).
//! - **Polarity.** `{0,1}` (1 = ON), `{-1,1}`, `{1,2}` (2 = ON) or logical;
//!   a single value 1 reads as ON (and says so); anything else is an error.
//! - **Order.** Timestamps going backwards are an error naming the first such
//!   event, unless `sort` is set: then the events are sorted stably and the
//!   report records where time first went back.

use std::path::Path;
use std::str::FromStr;

use evtrack_core::{Event, Recording, Resolution};
use serde::Serialize;

use crate::IoError;
use crate::mat::{MatClass, NumericArray, NumericData};

/// Unit of the timestamps in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TimeUnit {
    /// Seconds (usually floating point, as MATLAB exports and RPG text files hold them).
    #[serde(rename = "s")]
    Seconds,
    /// Milliseconds.
    #[serde(rename = "ms")]
    Milliseconds,
    /// Microseconds (DV, jAER and evtrack's internal unit).
    #[serde(rename = "us")]
    Microseconds,
    /// Nanoseconds.
    #[serde(rename = "ns")]
    Nanoseconds,
}

impl TimeUnit {
    /// Microseconds per unit.
    pub fn us_per_unit(self) -> f64 {
        match self {
            Self::Seconds => 1e6,
            Self::Milliseconds => 1e3,
            Self::Microseconds => 1.0,
            Self::Nanoseconds => 1e-3,
        }
    }

    /// Short name (`s`, `ms`, `us`, `ns`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Seconds => "s",
            Self::Milliseconds => "ms",
            Self::Microseconds => "us",
            Self::Nanoseconds => "ns",
        }
    }
}

impl FromStr for TimeUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "s" | "sec" | "seconds" => Self::Seconds,
            "ms" | "milliseconds" => Self::Milliseconds,
            "us" | "µs" | "microseconds" => Self::Microseconds,
            "ns" | "nanoseconds" => Self::Nanoseconds,
            _ => return Err(format!("unknown time unit `{s}`: expected s, ms, us or ns")),
        })
    }
}

impl std::fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether pixel coordinates in a file start at 0 or at 1 (MATLAB indexing).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CoordinateBase {
    /// The top-left pixel is (0, 0).
    #[serde(rename = "0")]
    Zero,
    /// The top-left pixel is (1, 1).
    #[serde(rename = "1")]
    One,
}

impl CoordinateBase {
    /// 0 or 1.
    pub fn offset(self) -> i64 {
        match self {
            Self::Zero => 0,
            Self::One => 1,
        }
    }
}

impl FromStr for CoordinateBase {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "0" => Ok(Self::Zero),
            "1" => Ok(Self::One),
            _ => Err(format!("unknown coordinate base `{s}`: expected 0 or 1")),
        }
    }
}

impl std::fmt::Display for CoordinateBase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}-based", self.offset())
    }
}

/// How polarity is encoded in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PolarityEncoding {
    /// A boolean / logical (true = ON).
    #[serde(rename = "bool")]
    Bool,
    /// 0 = OFF, 1 = ON.
    #[serde(rename = "0,1")]
    ZeroOne,
    /// -1 = OFF, 1 = ON.
    #[serde(rename = "-1,1")]
    MinusOneOne,
    /// 1 = OFF, 2 = ON (1-based index into {OFF, ON}).
    #[serde(rename = "1,2")]
    OneTwo,
}

impl PolarityEncoding {
    /// The (OFF, ON) values.
    pub fn values(self) -> (i64, i64) {
        match self {
            Self::Bool | Self::ZeroOne => (0, 1),
            Self::MinusOneOne => (-1, 1),
            Self::OneTwo => (1, 2),
        }
    }
}

impl FromStr for PolarityEncoding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s.replace(' ', "").as_str() {
            "bool" | "logical" => Self::Bool,
            "0,1" | "01" => Self::ZeroOne,
            "-1,1" => Self::MinusOneOne,
            "1,2" | "12" => Self::OneTwo,
            _ => return Err(format!("unknown polarity encoding `{s}`: expected 0,1 or -1,1 or 1,2")),
        })
    }
}

impl std::fmt::Display for PolarityEncoding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Bool => f.write_str("boolean (true = ON)"),
            _ => {
                let (off, on) = self.values();
                write!(f, "{{{off},{on}}} ({on} = ON, {off} = OFF)")
            }
        }
    }
}

/// Overrides for what a reader would otherwise detect, and the sort option.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Input format; `None` detects it from the magic bytes, then the extension.
    pub format: Option<InFormat>,
    /// Unit of the timestamps in the file.
    pub time_unit: Option<TimeUnit>,
    /// Base of the pixel coordinates in the file.
    pub coordinate_base: Option<CoordinateBase>,
    /// Sensor resolution (overrides `davis.size` and the AEDAT4 header).
    pub resolution: Option<Resolution>,
    /// Polarity encoding.
    pub polarity: Option<PolarityEncoding>,
    /// Sort events (stably) by time when timestamps go backwards, instead of failing.
    pub sort: bool,
    /// Prophesee EVT 3.0 times as expelliarmus 1.x decodes them, 4096 us more for every time-low
    /// word below the one before it (see the EVT module's docs: it reproduces expelliarmus's
    /// decoding of the sample in `../shared/data` exactly, which runs 53.9 ms for a recording of
    /// 8.8 ms); for comparing with data decoded that way. Off: the times the encoding defines.
    pub evt3_expelliarmus_times: bool,
}

/// Recording formats that can be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum InFormat {
    /// MAT Level 5 (v5/v6/v7).
    #[serde(rename = "mat-v5")]
    MatV5,
    /// MAT v7.3 (HDF5).
    #[serde(rename = "mat-v7.3")]
    MatV73,
    /// AEDAT 4.0 (iniVation DV).
    #[serde(rename = "aedat4")]
    Aedat4,
    /// Text `t x y p` (RPG) or CSV with a header.
    #[serde(rename = "text")]
    Text,
    /// Prophesee RAW, EVT 2.0 encoding.
    #[serde(rename = "evt2")]
    Evt2,
    /// Prophesee RAW, EVT 3.0 encoding.
    #[serde(rename = "evt3")]
    Evt3,
}

impl std::fmt::Display for InFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::MatV5 => "mat-v5",
            Self::MatV73 => "mat-v7.3",
            Self::Aedat4 => "aedat4",
            Self::Text => "text",
            Self::Evt2 => "evt2",
            Self::Evt3 => "evt3",
        })
    }
}

/// How a value in the report was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Origin {
    /// Detected from the data.
    Detected,
    /// Given in [`ReadOptions`].
    Override,
    /// Fixed by the file format.
    Format,
}

/// A decision with its origin and the reason for it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decision<T> {
    /// The value decided.
    pub value: T,
    /// Where it came from.
    pub origin: Origin,
    /// Why (the evidence).
    pub reason: String,
}

/// A sensor size (serialisable twin of [`Resolution`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SensorSize {
    /// Columns.
    pub width: u16,
    /// Rows.
    pub height: u16,
}

/// One field found in the file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FieldReport {
    /// Its path (`davis.dvs.x`).
    pub name: String,
    /// Its class (`double`, `int64`, `decimal text`, ...).
    pub class: String,
    /// How the values are stored (`uint16` for a compacted double, ...).
    pub stored: String,
    /// Number of values.
    pub count: usize,
}

/// Where timestamps first went backwards, when the events were sorted on request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SortReport {
    /// 0-based index (in file order) of the first event earlier than its predecessor.
    pub first_backwards_index: usize,
    /// Its predecessor's time.
    pub prev_us: i64,
    /// Its time.
    pub t_us: i64,
}

/// What a reader found and decided.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadReport {
    /// Input format.
    pub format: InFormat,
    /// Format version and details (`MAT v7 (Level 5, little endian, compressed variables)`).
    pub version: String,
    /// Header text of the file, if it has one.
    pub header: Option<String>,
    /// Where the events were found (`davis struct`, `top-level variables`, `event stream 0`, ...).
    pub layout: String,
    /// Fields used, with their classes.
    pub fields: Vec<FieldReport>,
    /// Number of events.
    pub events: usize,
    /// Sensor width.
    pub width: u16,
    /// Sensor height.
    pub height: u16,
    /// First event time (us).
    pub t_first_us: Option<i64>,
    /// Last event time (us).
    pub t_last_us: Option<i64>,
    /// Number of APS frame timestamps.
    pub aps_frames: usize,
    /// Time unit of the file.
    pub time_unit: Decision<TimeUnit>,
    /// Largest |t * scale - round(t * scale)| in microseconds when converting (0 when exact).
    pub max_time_rounding_us: f64,
    /// Coordinate base of the file.
    pub coordinate_base: Decision<CoordinateBase>,
    /// Polarity encoding of the file.
    pub polarity: Decision<PolarityEncoding>,
    /// Sensor resolution.
    pub resolution: Decision<SensorSize>,
    /// Set when timestamps went backwards and the events were sorted (option `sort`).
    pub sorted: Option<SortReport>,
    /// Anything else worth knowing (fields skipped, ...).
    pub notes: Vec<String>,
    /// What every command reading the file should tell its user, not only `evtrack info`: options
    /// that were given but do not apply to the format, and given options that the data contradict.
    pub warnings: Vec<String>,
}

impl ReadReport {
    /// A report with the format-level facts filled in; the decisions are set by the reader.
    pub(crate) fn new(format: InFormat, version: String, header: Option<String>, layout: String) -> Self {
        let pending = |v| Decision { value: v, origin: Origin::Format, reason: String::new() };
        Self {
            format,
            version,
            header,
            layout,
            fields: Vec::new(),
            events: 0,
            width: 0,
            height: 0,
            t_first_us: None,
            t_last_us: None,
            aps_frames: 0,
            time_unit: pending(TimeUnit::Microseconds),
            max_time_rounding_us: 0.0,
            coordinate_base: Decision { value: CoordinateBase::Zero, origin: Origin::Format, reason: String::new() },
            polarity: Decision { value: PolarityEncoding::Bool, origin: Origin::Format, reason: String::new() },
            resolution: Decision {
                value: SensorSize { width: 0, height: 0 },
                origin: Origin::Format,
                reason: String::new(),
            },
            sorted: None,
            notes: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// A multi-line human-readable summary.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "format:      {} ({})", self.format, self.version);
        if let Some(h) = &self.header {
            let _ = writeln!(s, "header:      {h}");
        }
        let _ = writeln!(s, "layout:      {}", self.layout);
        for f in &self.fields {
            let stored = if f.stored == f.class { String::new() } else { format!(", stored as {}", f.stored) };
            let _ = writeln!(s, "field:       {} ({}{stored}), {} values", f.name, f.class, f.count);
        }
        let _ = writeln!(s, "events:      {}", self.events);
        let _ = writeln!(
            s,
            "resolution:  {}x{} [{:?}] {}",
            self.width, self.height, self.resolution.origin, self.resolution.reason
        );
        match (self.t_first_us, self.t_last_us) {
            (Some(a), Some(b)) => {
                let _ = writeln!(s, "time range:  {a} us .. {b} us ({:.6} s)", (b - a) as f64 / 1e6);
            }
            _ => {
                let _ = writeln!(s, "time range:  (none)");
            }
        }
        let _ = writeln!(
            s,
            "time unit:   {} [{:?}] {}",
            self.time_unit.value, self.time_unit.origin, self.time_unit.reason
        );
        if self.max_time_rounding_us > 0.0 {
            let _ = writeln!(
                s,
                "             largest rounding to whole microseconds: {:.3e} us",
                self.max_time_rounding_us
            );
        }
        let _ = writeln!(
            s,
            "coordinates: {} [{:?}] {}",
            self.coordinate_base.value, self.coordinate_base.origin, self.coordinate_base.reason
        );
        let _ =
            writeln!(s, "polarity:    {} [{:?}] {}", self.polarity.value, self.polarity.origin, self.polarity.reason);
        let _ = writeln!(s, "APS frames:  {}", self.aps_frames);
        if let Some(so) = &self.sorted {
            let _ = writeln!(
                s,
                "sorted:      yes; time first went backwards at event {} ({} us after {} us)",
                so.first_backwards_index, so.t_us, so.prev_us
            );
        }
        for n in &self.notes {
            let _ = writeln!(s, "note:        {n}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning:     {w}");
        }
        s
    }
}

/// Which column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Col {
    X,
    Y,
    P,
    T,
}

/// What a format contributes to the conversion of its arrays.
pub(crate) struct Spec<'a> {
    pub file: &'a Path,
    /// Display names of x, y, p, t.
    pub names: [String; 4],
    /// Class labels of x, y, p, t (for reasons: `double`, `decimal text`).
    pub classes: [String; 4],
    /// Number of events.
    pub len: usize,
    /// Base to assume when the data does not show one, and why.
    pub default_base: (CoordinateBase, &'static str),
    /// `davis.size` values and its name, if present.
    pub size: Option<(String, NumericArray)>,
    /// APS timestamps and their name, if present.
    pub aps_t: Option<(String, NumericArray)>,
    /// The time unit the file itself states (a text header's `t_s`, a `# t [s]` comment) and
    /// why: taken unless the options give one, and not second-guessed by the detection.
    pub time_unit: Option<(TimeUnit, String)>,
}

/// The error for the non-finite value `value` at `index` of column `field`.
fn non_finite(file: &Path, field: &str, index: usize, value: f64) -> IoError {
    IoError::NonFinite { line: None, file: file.to_path_buf(), field: field.into(), index, value }
}

fn bad(file: &Path, field: &str, index: usize, value: impl ToString, expected: &str) -> IoError {
    // (a huge or tiny number in exponent form: `1e300`, not three hundred digits)
    let mut value = value.to_string();
    if value.len() > 24
        && let Ok(v) = value.parse::<f64>()
    {
        value = format!("{v:e}");
    }
    IoError::BadValue {
        line: None,
        file: file.to_path_buf(),
        field: field.to_string(),
        index,
        value,
        expected: expected.to_string(),
    }
}

/// Whether `x` is a whole number (`x.fract() == 0.0`, without the libm call `trunc` is on the
/// x86-64 baseline): below 2^52 in magnitude exactly when the truncating cast gives it back;
/// above, every finite value is whole (infinities and NaN are not).
#[inline]
fn is_whole(x: f64) -> bool {
    if x.abs() < 4_503_599_627_370_496.0 { x as i64 as f64 == x } else { x.is_finite() }
}

/// `x.round() as i64` (halves away from zero) without libm's `round`, for `|x| <= I64_US`:
/// below 2^52 in magnitude the truncation `t` is exact and `x - t` is the exact fraction, so
/// `t` moved by one when that reaches one half is the rounding; above, `x` is whole. Larger or
/// non-finite values give some number, for a caller that rejects them.
#[inline]
fn round_half_away(x: f64) -> i64 {
    let t = x as i64;
    let f = x - t as f64;
    // (wrapping: out of that range, or for NaN, the cast saturates and the result is unused)
    t.wrapping_add(i64::from(f >= 0.5)).wrapping_sub(i64::from(f <= -0.5))
}

/// `uint64` values as `i64` (failing on values above `i64::MAX`), so the conversions see two representations.
fn normalize(a: NumericArray, name: &str, file: &Path) -> Result<NumericArray, IoError> {
    let NumericData::U64(v) = &a.data else { return Ok(a) };
    if let Some(i) = v.iter().position(|&x| x > i64::MAX as u64) {
        return Err(bad(file, name, i, v[i], "a value below 2^63"));
    }
    let data = NumericData::I64(v.iter().map(|&x| x as i64).collect());
    Ok(NumericArray { data, ..a })
}

/// Largest magnitude (in the file's unit) whose conversion to microseconds fits in i64.
const I64_US: f64 = 9.2e18;

/// Decides the time unit from the values of `t`.
fn detect_time_unit(t: &NumericArray, name: &str, class: &str, file: &Path) -> Result<(TimeUnit, String), IoError> {
    match &t.data {
        NumericData::U64(_) => Err(bad(file, name, 0, "uint64 data", "int64 data (uint64 is converted first)")),
        NumericData::I64(v) => {
            let max = v.iter().map(|x| x.unsigned_abs()).max().unwrap_or(0);
            Ok((
                TimeUnit::Microseconds,
                format!(
                    "{name} is {class} (integer values, largest |t| = {max}): integer microseconds, as DV and jAER store time"
                ),
            ))
        }
        NumericData::F64(v) => {
            // one branch-free pass for the usual case (every value finite), then the first
            // fractional value looked for only if there is one; the first non-finite value, if
            // any, is found again for the error
            let (mut max, mut finite, mut whole) = (0.0f64, true, true);
            for &x in v {
                finite &= x.is_finite();
                max = max.max(x.abs());
                whole &= is_whole(x);
            }
            if !finite {
                let i = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
                return Err(non_finite(file, name, i, v[i]));
            }
            let first_frac = if whole { None } else { v.iter().position(|&x| !is_whole(x)) };
            if let Some(i) = first_frac {
                let big = if max > 1e7 { " (absolute times, e.g. since 1970)" } else { "" };
                Ok((
                    TimeUnit::Seconds,
                    format!(
                        "{name} is {class} with fractional values (first at index {i}: {}), largest |t| = {max}{big}: \
                         floating-point seconds",
                        v[i]
                    ),
                ))
            } else if max == 0.0 {
                Ok((TimeUnit::Microseconds, format!("{name} is {class} and all zero: the unit does not matter")))
            } else if max >= 1000.0 {
                Ok((
                    TimeUnit::Microseconds,
                    format!(
                        "{name} is {class} but every value is a whole number and the largest is {max} (>= 1000): \
                         integer microseconds stored as {class} (whole seconds over {max} s would be implausible)"
                    ),
                ))
            } else {
                Err(IoError::Ambiguous {
                    file: file.to_path_buf(),
                    what: "time unit".into(),
                    reason: format!(
                        "{name} is {class}, every value is a whole number and the largest is only {max}: \
                         this could be seconds or microseconds"
                    ),
                    hint: "give the unit (option time_unit; `--time-unit s|ms|us|ns`)".into(),
                })
            }
        }
    }
}

/// Converts `t` to microseconds, reusing its allocation; returns the times and the
/// largest rounding residual in us.
fn times_of(t: NumericArray, unit: TimeUnit, name: &str, file: &Path) -> Result<(Vec<i64>, f64), IoError> {
    let too_big =
        |i: usize, x: String| bad(file, name, i, x, &format!("a time that fits in 64-bit microseconds (unit {unit})"));
    match t.data {
        NumericData::U64(_) => Err(bad(file, name, 0, "uint64 data", "int64 data (uint64 is converted first)")),
        NumericData::F64(v) => {
            let scale = unit.us_per_unit();
            // One pass, checking and converting in place (f64 and i64 have the same size and
            // alignment, so `into_iter().map().collect()` reuses the allocation: no second
            // buffer of the column's size, whose fresh pages cost a fault each), keeping the
            // first value that fails (non-finite, or too large once scaled) for the error.
            // (`us.abs() <= I64_US` is false for a NaN, which is what a non-finite `x` gives)
            let fits = |us: f64| us.abs() <= I64_US;
            let mut max_res = 0.0f64;
            let mut first_bad: Option<(usize, f64)> = None;
            let out: Vec<i64> = v
                .into_iter()
                .enumerate()
                .map(|(i, x)| {
                    let us = x * scale;
                    if !fits(us) && first_bad.is_none() {
                        first_bad = Some((i, x));
                    }
                    let r = round_half_away(us);
                    max_res = max_res.max((us - r as f64).abs());
                    r
                })
                .collect();
            match first_bad {
                Some((i, x)) if !x.is_finite() => Err(non_finite(file, name, i, x)),
                Some((i, x)) => Err(too_big(i, x.to_string())),
                None => Ok((out, max_res)),
            }
        }
        NumericData::I64(v) => {
            let mut max_res = 0.0f64;
            let (mul, div) = match unit {
                TimeUnit::Seconds => (1_000_000, 1),
                TimeUnit::Milliseconds => (1000, 1),
                TimeUnit::Microseconds => (1, 1),
                TimeUnit::Nanoseconds => (1, 1000),
            };
            for (i, &x) in v.iter().enumerate() {
                if x.checked_mul(mul).is_none() {
                    return Err(too_big(i, x.to_string()));
                }
                if div > 1 {
                    let r = x.rem_euclid(div);
                    max_res = max_res.max(r.min(div - r) as f64 / div as f64);
                }
            }
            let conv = move |x: i64| {
                if div > 1 {
                    let (q, r) = (x.div_euclid(div), x.rem_euclid(div));
                    if r * 2 >= div { q + 1 } else { q }
                } else {
                    x * mul
                }
            };
            Ok((v.into_iter().map(conv).collect(), max_res))
        }
    }
}

/// A spent column's buffer, emptied, when it holds `f64` values (else an empty one).
fn spare_of(a: NumericArray) -> Vec<f64> {
    match a.data {
        NumericData::F64(mut v) => {
            v.clear();
            v
        }
        _ => Vec::new(),
    }
}

/// Coordinates as stored (the base is removed later), with their smallest and largest value.
fn coords_of(a: &NumericArray, name: &str, file: &Path) -> Result<(Vec<u16>, i64, i64), IoError> {
    let expected = "a whole, non-negative pixel coordinate below 65536";
    let (mut min, mut max) = (i64::MAX, i64::MIN);
    let out: Vec<u16> = match &a.data {
        NumericData::U64(_) => return Err(bad(file, name, 0, "uint64 data", "int64 data (uint64 is converted first)")),
        NumericData::F64(v) => {
            // One branch-free pass: a value is a whole number in 0..65536 exactly when its
            // (saturating) conversion to u16 gives it back (NaN gives 0, infinities saturate);
            // the first bad value is found again for the error.
            let fits = |x: f64| f64::from(x as u16) == x;
            let (mut lo, mut hi, mut ok) = (u16::MAX, 0u16, true);
            let out: Vec<u16> = v
                .iter()
                .map(|&x| {
                    let u = x as u16;
                    ok &= fits(x);
                    lo = lo.min(u);
                    hi = hi.max(u);
                    u
                })
                .collect();
            // (the first value failing the same test: non-finite, fractional or out of range)
            match if ok { None } else { v.iter().position(|&x| !fits(x)) } {
                Some(i) if !v[i].is_finite() => return Err(non_finite(file, name, i, v[i])),
                Some(i) => return Err(bad(file, name, i, v[i], expected)),
                None => {}
            }
            if !out.is_empty() {
                (min, max) = (i64::from(lo), i64::from(hi));
            }
            out
        }
        NumericData::I64(v) => {
            for (i, &x) in v.iter().enumerate() {
                if !(0..65536).contains(&x) {
                    return Err(bad(file, name, i, x, expected));
                }
                min = min.min(x);
                max = max.max(x);
            }
            v.iter().map(|&x| x as u16).collect()
        }
    };
    let mut out = out;
    out.shrink_to_fit();
    Ok((out, min, max))
}

/// Decides the polarity encoding from the distinct values of `p`.
fn detect_polarity(
    p: &NumericArray,
    name: &str,
    class: &str,
    file: &Path,
) -> Result<(PolarityEncoding, String, [bool; 4]), IoError> {
    // Which of -1, 0, 1, 2 occur.
    let mut seen = [false; 4];
    let expected = "a polarity value: one of {0,1}, {-1,1} or {1,2}";
    let mut mark = |i: usize, v: i64| -> Result<(), IoError> {
        match v {
            -1..=2 => {
                seen[(v + 1) as usize] = true;
                Ok(())
            }
            _ => Err(bad(file, name, i, v, expected)),
        }
    };
    match &p.data {
        NumericData::U64(_) => return Err(bad(file, name, 0, "uint64 data", "int64 data (uint64 is converted first)")),
        NumericData::F64(v) => {
            // One branch-free pass of comparisons for values among -1, 0, 1, 2 (a NaN equals
            // none); on any other value the pass below finds the first for the error.
            let is = |x: f64| [x == -1.0, x == 0.0, x == 1.0, x == 2.0];
            let known = |x: f64| is(x).iter().any(|&b| b);
            let mut ok = true;
            for &x in v {
                let is = is(x);
                ok &= is.iter().any(|&b| b);
                for (s, i) in seen.iter_mut().zip(is) {
                    *s |= i;
                }
            }
            // (the first value failing the same test: non-finite, fractional (shown as read), or
            // whole but not a polarity value (shown as an integer, as for integer columns))
            match if ok { None } else { v.iter().position(|&x| !known(x)) } {
                Some(i) if !v[i].is_finite() => return Err(non_finite(file, name, i, v[i])),
                Some(i) if !is_whole(v[i]) => return Err(bad(file, name, i, v[i], expected)),
                Some(i) => return Err(bad(file, name, i, v[i] as i64, expected)),
                None => {}
            }
        }
        NumericData::I64(v) => {
            for (i, &x) in v.iter().enumerate() {
                mark(i, x)?;
            }
        }
    }
    let values: Vec<i64> = (0..4).filter(|&k| seen[k]).map(|k| k as i64 - 1).collect();
    let shown = format!("{{{}}}", values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(","));
    if p.class == MatClass::Logical {
        return Ok((PolarityEncoding::Bool, format!("{name} is logical"), seen));
    }
    let enc = match (seen[0], seen[1], seen[2], seen[3]) {
        (true, true, ..) => {
            return Err(IoError::Ambiguous {
                file: file.to_path_buf(),
                what: "polarity encoding".into(),
                reason: format!("{name} holds the values {shown}, which is no known two-valued encoding"),
                hint: "give the encoding (option polarity; `--polarity 0,1|-1,1|1,2`)".into(),
            });
        }
        (true, _, _, true) | (_, true, _, true) => {
            return Err(IoError::Ambiguous {
                file: file.to_path_buf(),
                what: "polarity encoding".into(),
                reason: format!("{name} holds the values {shown}, more than two values"),
                hint: "give the encoding (option polarity; `--polarity 0,1|-1,1|1,2`)".into(),
            });
        }
        (true, false, _, false) => {
            (PolarityEncoding::MinusOneOne, format!("{name} ({class}) holds {shown}: -1 = OFF, 1 = ON"))
        }
        (false, true, _, false) => {
            (PolarityEncoding::ZeroOne, format!("{name} ({class}) holds {shown}: 0 = OFF, 1 = ON"))
        }
        (false, false, _, true) => (
            PolarityEncoding::OneTwo,
            format!("{name} ({class}) holds {shown}: 1 = OFF, 2 = ON (1-based index of OFF, ON)"),
        ),
        (false, false, true, false) => (
            PolarityEncoding::ZeroOne,
            format!(
                "{name} ({class}) holds only the value 1: read as ON (as in both {{0,1}} and {{-1,1}}); \
                 give the encoding 1,2 (option polarity; `--polarity 1,2`) if 1 means OFF"
            ),
        ),
        (false, false, false, false) => (PolarityEncoding::ZeroOne, format!("{name} is empty")),
    };
    Ok((enc.0, enc.1, seen))
}

fn polarity_of(p: &NumericArray, enc: PolarityEncoding, name: &str, file: &Path) -> Result<Vec<bool>, IoError> {
    let (off, on) = enc.values();
    let expected = format!("{off} (OFF) or {on} (ON) under the encoding {enc}");
    let mut out: Vec<bool> = match &p.data {
        NumericData::U64(_) => return Err(bad(file, name, 0, "uint64 data", "int64 data (uint64 is converted first)")),
        NumericData::F64(v) => {
            // (one pass, checking as it converts; the first bad value found again for the error)
            let (on, off) = (on as f64, off as f64);
            let mut ok = true;
            let out: Vec<bool> = v
                .iter()
                .map(|&x| {
                    ok &= x == on || x == off;
                    x == on
                })
                .collect();
            if !ok {
                let i = v.iter().position(|&x| x != on && x != off).unwrap_or(0);
                return Err(bad(file, name, i, v[i], &expected));
            }
            out
        }
        NumericData::I64(v) => {
            if enc == PolarityEncoding::Bool {
                v.iter().map(|&x| x != 0).collect()
            } else {
                if let Some(i) = v.iter().position(|&x| x != on && x != off) {
                    return Err(bad(file, name, i, v[i], &expected));
                }
                v.iter().map(|&x| x == on).collect()
            }
        }
    };
    out.shrink_to_fit();
    Ok(out)
}

/// Sensor size values from `davis.size`: two values, whole and in 1..=65535, or three when the third is a
/// channel count of 1 or 3 (MATLAB's `size` of a grey or RGB frame; a note in `notes` says it was read so).
fn size_values(name: &str, a: &NumericArray, file: &Path, notes: &mut Vec<String>) -> Result<(u16, u16), IoError> {
    let expected = "two values [height width] (or [height width channels] with 1 or 3 channels)";
    match a.data.len() {
        2 => {}
        3 => {
            let c = a.data.get_f64(2).unwrap_or(f64::NAN);
            if c != 1.0 && c != 3.0 {
                return Err(bad(file, name, 2, c, expected));
            }
            notes.push(format!("{name} has three values: the third ({c}) read as the frame's channel count"));
        }
        n => return Err(bad(file, name, 0, format!("{n} values"), expected)),
    }
    let mut out = [0u16; 2];
    for (i, o) in out.iter_mut().enumerate() {
        let v = a.data.get_f64(i).unwrap_or(f64::NAN);
        if !(v.is_finite() && v.fract() == 0.0 && (1.0..=65535.0).contains(&v)) {
            return Err(bad(file, name, i, v, "a whole sensor size between 1 and 65535"));
        }
        *o = v as u16;
    }
    Ok((out[0], out[1]))
}

/// The arrays of a recording are fetched one at a time through `fetch`, so a
/// reader that loads on demand holds at most one decoded array beside the
/// events. `report` receives the decisions.
pub(crate) fn assemble(
    spec: Spec<'_>,
    fetch: &mut dyn FnMut(Col, Vec<f64>) -> Result<NumericArray, IoError>,
    opts: &ReadOptions,
    report: &mut ReadReport,
) -> Result<Recording, IoError> {
    let file = spec.file;
    let [nx, ny, np, nt] = &spec.names;
    let [_, _, cp, ct] = &spec.classes;
    if spec.len == 0 {
        return Err(IoError::Empty { file: file.to_path_buf() });
    }
    // (`spare`: an emptied f64 column's buffer, for the next column to decode into)
    let mut fetch = |c: Col, spare: Vec<f64>| -> Result<NumericArray, IoError> {
        let a = fetch(c, spare)?;
        let name = match c {
            Col::X => nx,
            Col::Y => ny,
            Col::P => np,
            Col::T => nt,
        };
        normalize(a, name, file)
    };
    let check_len = |a: &NumericArray, name: &str| -> Result<(), IoError> {
        if a.data.len() != spec.len {
            return Err(IoError::LengthMismatch {
                file: file.to_path_buf(),
                lengths: vec![(nt.clone(), spec.len), (name.to_string(), a.data.len())],
            });
        }
        Ok(())
    };

    // Time.
    let t = fetch(Col::T, Vec::new())?;
    check_len(&t, nt)?;
    let (unit, origin, reason) = match (opts.time_unit, &spec.time_unit) {
        (Some(u), _) => (u, Origin::Override, format!("given as {u}")),
        (None, Some((u, why))) => (*u, Origin::Format, why.clone()),
        (None, None) => {
            let (u, r) = detect_time_unit(&t, nt, ct, file)?;
            (u, Origin::Detected, r)
        }
    };
    // A given unit that the data contradict is said (the user asked for it: it is used): a
    // wrong one scales every time by a power of 1000, or collapses them to a few microseconds.
    if origin == Origin::Override
        && let Ok((detected, why)) = detect_time_unit(&t, nt, ct, file)
        && detected != unit
    {
        report.warnings.push(format!(
            "{nt}: read in {unit} as given, but the values look like {detected} ({why}); check --time-unit"
        ));
    }
    let (ts, max_res) = times_of(t, unit, nt, file)?;
    report.max_time_rounding_us = max_res;
    report.time_unit = Decision { value: unit, origin, reason };

    // Coordinates (as stored; the base is removed once decided).
    // (each double column's buffer is decoded into again by the next: large buffers are mapped
    // afresh by the allocator, and each fresh page costs a fault)
    let x = fetch(Col::X, Vec::new())?;
    check_len(&x, nx)?;
    let (xs, min_x, max_x) = coords_of(&x, nx, file)?;
    let y = fetch(Col::Y, spare_of(x))?;
    check_len(&y, ny)?;
    let (ys, min_y, max_y) = coords_of(&y, ny, file)?;

    // Polarity.
    let p = fetch(Col::P, spare_of(y))?;
    check_len(&p, np)?;
    let (enc, origin, reason) = match opts.polarity {
        Some(e) => (e, Origin::Override, format!("given as {e}")),
        None => {
            let (e, r, _) = detect_polarity(&p, np, cp, file)?;
            (e, Origin::Detected, r)
        }
    };
    let ps = polarity_of(&p, enc, np, file)?;
    drop(p);
    report.polarity = Decision { value: enc, origin, reason };

    // Size, base and resolution.
    let size = match &spec.size {
        Some((name, a)) => {
            Some((name.clone(), size_values(name, &normalize(a.clone(), name, file)?, file, &mut report.notes)?))
        }
        None => None,
    };
    let (base, base_origin, base_reason) = decide_base(&spec, opts, size.as_ref(), (min_x, max_x, min_y, max_y));
    let b = base.offset();
    let (res, res_origin, res_reason) = match (opts.resolution, &size) {
        (Some(r), _) => (r, Origin::Override, format!("given as {}x{}", r.width, r.height)),
        (None, Some((name, (a, bb)))) => orient_size(name, *a, *bb, b, (max_x, max_y)),
        (None, None) => {
            let w = (max_x - b + 1).clamp(1, 65535) as u16;
            let h = (max_y - b + 1).clamp(1, 65535) as u16;
            (
                Resolution::new(w, h),
                Origin::Detected,
                format!(
                    "no size in the file: inferred from the largest coordinates (x up to {max_x}, y up to {max_y}, \
                     {b}-based); give the resolution (option resolution; `--resolution WxH`) to set it"
                ),
            )
        }
    };
    let (w, h) = (i64::from(res.width), i64::from(res.height));
    let off_sensor = xs.iter().zip(&ys).position(|(&x, &y)| {
        let (x, y) = (i64::from(x) - b, i64::from(y) - b);
        x < 0 || y < 0 || x >= w || y >= h
    });
    if let Some(i) = off_sensor {
        return Err(IoError::OutOfSensor {
            line: None,
            file: file.to_path_buf(),
            index: i,
            x: i64::from(xs[i]),
            y: i64::from(ys[i]),
            width: res.width,
            height: res.height,
            detail: format!("resolution {res_reason}; coordinates {b}-based: {base_reason}"),
        });
    }
    let b16 = b as u16;
    let mut events: Vec<Event> = Vec::with_capacity(spec.len);
    events.extend(ts.iter().zip(&xs).zip(&ys).zip(&ps).map(|(((&t, &x), &y), &p)| Event::new(t, x - b16, y - b16, p)));
    drop((ts, xs, ys, ps));
    report.coordinate_base = Decision { value: base, origin: base_origin, reason: base_reason };
    report.resolution =
        Decision { value: SensorSize { width: res.width, height: res.height }, origin: res_origin, reason: res_reason };
    report.width = res.width;
    report.height = res.height;

    check_order(file, &mut events, opts.sort, report)?;

    // APS frame timestamps (same unit as the events).
    let aps = match &spec.aps_t {
        Some((name, a)) => {
            let a = normalize(a.clone(), name, file)?;
            let (mut aps, _) = times_of(a, unit, name, file)?;
            if let Some(i) = (1..aps.len()).find(|&i| aps[i] < aps[i - 1]) {
                if !opts.sort {
                    return Err(bad(
                        file,
                        name,
                        i,
                        format!("{} us after {} us", aps[i], aps[i - 1]),
                        "non-decreasing APS frame timestamps (pass --sort to sort them)",
                    ));
                }
                aps.sort_unstable();
                report.notes.push(format!("{name}: APS timestamps went backwards at frame {i}; sorted"));
            }
            aps
        }
        None => Vec::new(),
    };
    finish(file, res, events, aps, report)
}

/// Fails when timestamps go backwards (naming the first such event), or sorts
/// the events stably by time when `sort` is set and records where it happened.
pub(crate) fn check_order(
    file: &Path,
    events: &mut [Event],
    sort: bool,
    report: &mut ReadReport,
) -> Result<(), IoError> {
    if let Some(i) = (1..events.len()).find(|&i| events[i].t < events[i - 1].t) {
        let (prev_us, t_us) = (events[i - 1].t, events[i].t);
        if !sort {
            return Err(IoError::Unsorted { line: None, file: file.to_path_buf(), index: i, prev_us, t_us });
        }
        events.sort_by_key(|e| e.t);
        report.sorted = Some(SortReport { first_backwards_index: i, prev_us, t_us });
    }
    Ok(())
}

/// Validates and builds the recording, and completes the report's counts.
pub(crate) fn finish(
    file: &Path,
    res: Resolution,
    events: Vec<Event>,
    aps: Vec<i64>,
    report: &mut ReadReport,
) -> Result<Recording, IoError> {
    let rec =
        Recording::new(res, events, aps).map_err(|source| IoError::Invalid { file: file.to_path_buf(), source })?;
    report.events = rec.events().len();
    report.aps_frames = rec.aps_timestamps().len();
    report.width = res.width;
    report.height = res.height;
    if let Some((a, b)) = rec.time_range() {
        report.t_first_us = Some(a);
        report.t_last_us = Some(b);
    }
    Ok(rec)
}

/// Decides the coordinate base from the smallest and largest coordinates and the size.
fn decide_base(
    spec: &Spec<'_>,
    opts: &ReadOptions,
    size: Option<&(String, (u16, u16))>,
    (min_x, max_x, min_y, max_y): (i64, i64, i64, i64),
) -> (CoordinateBase, Origin, String) {
    if let Some(b) = opts.coordinate_base {
        return (b, Origin::Override, format!("given as {b}"));
    }
    let [nx, ny, ..] = &spec.names;
    if min_x == 0 || min_y == 0 {
        let which = if min_x == 0 { nx } else { ny };
        return (
            CoordinateBase::Zero,
            Origin::Detected,
            format!("{which} takes the value 0, which 1-based data cannot"),
        );
    }
    // With a size, a coordinate equal to a side can only be 1-based.
    let res_ok = opts.resolution.map(|r| (r.width, r.height));
    // Only the orientation `orient_size` will pick: [height width] when the data fits it.
    let fits1 = |(w, h): (u16, u16)| max_x <= i64::from(w) && max_y <= i64::from(h);
    let sides: Vec<(u16, u16)> = match (res_ok, size) {
        (Some(r), _) => vec![r],
        (None, Some((_, (a, b)))) if fits1((*b, *a)) => vec![(*b, *a)],
        (None, Some((_, (a, b)))) if fits1((*a, *b)) => vec![(*a, *b)],
        _ => Vec::new(),
    };
    for (w, h) in &sides {
        if max_x == i64::from(*w) || max_y == i64::from(*h) {
            let (which, v, side) = if max_x == i64::from(*w) { (nx, max_x, "width") } else { (ny, max_y, "height") };
            let from = match (res_ok, size) {
                (Some(_), _) => "the given resolution".to_string(),
                (None, Some((name, (a, b)))) => format!("{name} = [{a} {b}]"),
                _ => String::new(),
            };
            return (
                CoordinateBase::One,
                Origin::Detected,
                format!("the largest {which} is {v}, equal to the {side} from {from}, which 0-based data cannot reach"),
            );
        }
    }
    let (b, why) = spec.default_base;
    (
        b,
        Origin::Detected,
        format!(
            "no coordinate is 0 (smallest {nx} = {min_x}, smallest {ny} = {min_y}) and none reaches the sensor edge \
             among {} events; {why}",
            spec.len
        ),
    )
}

/// Reads `[a b]` as `[height width]` (MATLAB/DAVIS order) or `[width height]`, whichever
/// the largest coordinates fit; `[height width]` when both fit.
fn orient_size(name: &str, a: u16, b: u16, base: i64, (max_x, max_y): (i64, i64)) -> (Resolution, Origin, String) {
    let fits = |w: u16, h: u16| max_x - base < i64::from(w) && max_y - base < i64::from(h);
    let hw = fits(b, a);
    let wh = fits(a, b);
    let (res, why) = if a == b {
        (Resolution::new(a, a), format!("{name} = [{a} {b}] (square sensor)"))
    } else if hw && !wh {
        (
            Resolution::new(b, a),
            format!(
                "{name} = [{a} {b}] read as [height width] (MATLAB/DAVIS order): the largest x ({max_x}) needs width {b}"
            ),
        )
    } else if wh && !hw {
        (
            Resolution::new(a, b),
            format!(
                "{name} = [{a} {b}] read as [width height]: the largest x ({max_x}) exceeds {b}, but fits width {a}"
            ),
        )
    } else if hw && wh {
        (
            Resolution::new(b, a),
            format!(
                "{name} = [{a} {b}]: the coordinates (x up to {max_x}, y up to {max_y}) fit either order; \
                 read as [height width], the MATLAB/DAVIS order"
            ),
        )
    } else {
        (
            Resolution::new(b, a),
            format!(
                "{name} = [{a} {b}] read as [height width]; the coordinates (x up to {max_x}, y up to {max_y}) fit \
                 neither order"
            ),
        )
    };
    (res, Origin::Detected, why)
}
