//! Prophesee RAW files in the EVT 2.0 and EVT 3.0 encodings (Metavision / OpenEB `.raw`).
//!
//! A RAW file is an ASCII header of lines `% key value` (`% evt 3.0`, `% format EVT3;height=720;width=1280`,
//! `% geometry 1280x720`, `% plugin_name hal_plugin_gen41_evk3`, ..., in newer files ending with `% end`),
//! then little-endian words:
//!
//! - **EVT 2.0**, 32-bit words, type in bits 31..28: `CD_OFF` (0x0) and `CD_ON` (0x1) carry the 6 low
//!   bits of the timestamp (27..22), x (21..11) and y (10..0); `EVT_TIME_HIGH` (0x8) carries the 28 high
//!   bits (a timestamp is `time_high << 6 | low`, in microseconds); `EXT_TRIGGER` (0xA), `OTHERS` (0xE)
//!   and `CONTINUED` (0xF) carry no CD event.
//! - **EVT 3.0**, 16-bit words, type in bits 15..12, a state machine: `EVT_ADDR_Y` (0x0) sets y;
//!   `EVT_ADDR_X` (0x2) is one event at x (10..0) with polarity bit 11; `VECT_BASE_X` (0x3) sets the base
//!   x and polarity of the vectors that follow; `VECT_12` (0x4) and `VECT_8` (0x5) are up to 12 or 8
//!   events at base x + i for each set bit i, then advance the base by 12 or 8; `EVT_TIME_LOW` (0x6) and
//!   `EVT_TIME_HIGH` (0x8) set the 12 low and 12 high bits of a 24-bit microsecond time; `CONTINUED_4`
//!   (0x7), `EXT_TRIGGER` (0xA), `OTHERS` (0xE) and `CONTINUED_12` (0xF) carry no CD event.
//!
//! Time is kept as the encoding defines it: the time-high field counts its wrap-arounds (a time high
//! below the previous one starts the next period: 2^24 us for EVT 3.0, 2^34 us for EVT 2.0), and a
//! time low only sets the low bits. expelliarmus 1.x (whose decoding of the EVT 3.0 sample in
//! `../shared/data` is the reference used by the tests) also counts every time low that is below the
//! previous one as an overflow of the time-high field, and never resets that count when the time high
//! moves on: the camera re-sends time lows a few microseconds back at every millisecond, so its
//! timestamps run ahead by 4096 us per such step (53.9 ms for a recording of 8.8 ms). The events, their
//! order, pixels and polarities are the reference's exactly; the tests check that its timestamps differ
//! from these by exactly that count (`tests/io_shared.rs`), and
//! [`ReadOptions::evt3_expelliarmus_times`](crate::ReadOptions::evt3_expelliarmus_times) adds that
//! count, for comparing with data decoded by expelliarmus: then the sample decodes to its reference
//! event for event.
//!
//! CD events before the first time high (their time is unknown) and EVT 3.0 events before the first
//! `EVT_ADDR_Y` (their row is unknown) are dropped, as OpenEB does, and the report says how many.
//!
//! The resolution comes from `ReadOptions::resolution`, else the header's `geometry` or `format`
//! (`width=`, `height=`), else the sensor the header's `plugin_name` names (Gen3 / Gen3.1 VGA 640x480,
//! Gen4 / Gen4.1 / IMX636 HD 1280x720, GenX320 320x320); without any of these it is an error asking for
//! it. EVT 2.1 (64-bit vectorised words) and the `.dat` format are not read: a clear error says so.

use std::path::Path;

use evtrack_core::{Event, Recording, Resolution};

use crate::IoError;
use crate::convert::{
    CoordinateBase, Decision, FieldReport, InFormat, Origin, PolarityEncoding, ReadOptions, ReadReport, SensorSize,
    TimeUnit, check_order, finish,
};

/// The header of a RAW file: its `% key value` lines and where the event words start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct RawHeader {
    /// `(key, value)` per header line, in order.
    pub lines: Vec<(String, String)>,
    /// Byte offset of the first event word.
    pub data_start: usize,
}

impl RawHeader {
    /// The value of the first line with this key.
    fn get(&self, key: &str) -> Option<&str> {
        self.lines.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The encoding the header announces: `evt` (`2.0`, `3.0`, `2.1`) or `format` (`EVT3;...`).
    fn encoding(&self) -> Option<String> {
        if let Some(v) = self.get("evt") {
            return Some(v.trim().to_string());
        }
        let f = self.get("format")?;
        let name = f.split(';').next()?.trim().to_ascii_uppercase();
        Some(
            match name.as_str() {
                "EVT2" => "2.0",
                "EVT21" => "2.1",
                "EVT3" => "3.0",
                other => other,
            }
            .to_string(),
        )
    }
}

/// Parses the header: lines that start with `% ` (or are just `%`), printable ASCII up to a newline,
/// until `% end` or the first byte that does not start such a line. `None` when the file does not
/// start with a header line.
pub(crate) fn parse_header(bytes: &[u8]) -> Option<RawHeader> {
    let mut pos = 0;
    let mut lines = Vec::new();
    while bytes.get(pos) == Some(&b'%') {
        let rest = &bytes[pos..];
        let nl = rest.iter().take(4096).position(|&b| b == b'\n')?;
        let line = &rest[..nl];
        let text = line.strip_suffix(b"\r").unwrap_or(line);
        if !text.iter().all(|&b| (0x20..0x7f).contains(&b) || b == b'\t') || !(text == b"%" || text.starts_with(b"% "))
        {
            // binary data that happens to start with '%'
            break;
        }
        let body = std::str::from_utf8(&text[1..]).ok()?.trim();
        pos += nl + 1;
        if body == "end" {
            lines.push(("end".to_string(), String::new()));
            break;
        }
        let (k, v) = body.split_once(char::is_whitespace).unwrap_or((body, ""));
        lines.push((k.to_string(), v.trim().to_string()));
    }
    (!lines.is_empty()).then_some(RawHeader { lines, data_start: pos })
}

/// Keys that only a Prophesee RAW header has: with one of them, a `%` header is a RAW file's.
const RAW_KEYS: [&str; 6] = ["evt", "format", "geometry", "plugin_name", "integrator_name", "serial_number"];

/// For format detection: `None` when the first bytes are not a Prophesee RAW header, else the
/// encoding it announces, or why it cannot be read.
pub(crate) fn sniff_evt(head: &[u8]) -> Option<Result<InFormat, String>> {
    let h = parse_header(head)?;
    h.lines.iter().any(|(k, _)| RAW_KEYS.contains(&k.as_str())).then(|| raw_encoding(&h))
}

/// The encoding a header announces, or why it is not one evtrack reads.
fn raw_encoding(h: &RawHeader) -> Result<InFormat, String> {
    match h.encoding().as_deref() {
        Some("2.0") => Ok(InFormat::Evt2),
        Some("3.0") => Ok(InFormat::Evt3),
        Some(v) => Err(format!("the header announces EVT {v}; evtrack reads EVT 2.0 and EVT 3.0")),
        None => Err("the RAW header has no `% evt` or `% format` line naming the encoding; evtrack reads EVT 2.0 \
                     and EVT 3.0"
            .into()),
    }
}

/// The sensor a header names: `geometry WxH`, `format ...;width=W;height=H`, or the plugin's sensor.
fn header_resolution(h: &RawHeader) -> Option<(Resolution, String)> {
    if let Some(g) = h.get("geometry")
        && let Some((w, hh)) = g.split_once('x')
        && let (Ok(w), Ok(hh)) = (w.trim().parse::<u16>(), hh.trim().parse::<u16>())
        && w > 0
        && hh > 0
    {
        return Some((Resolution::new(w, hh), format!("`geometry {g}` in the header")));
    }
    if let Some(f) = h.get("format") {
        let field = |name: &str| {
            f.split(';')
                .find_map(|kv| kv.split_once('=').filter(|(k, _)| k.trim() == name)?.1.trim().parse::<u16>().ok())
        };
        if let (Some(w), Some(hh)) = (field("width"), field("height"))
            && w > 0
            && hh > 0
        {
            return Some((Resolution::new(w, hh), format!("`format {f}` in the header")));
        }
    }
    let plugin = h.get("plugin_name")?.to_ascii_lowercase();
    let (w, hh, sensor) = if plugin.contains("genx320") {
        (320, 320, "GenX320")
    } else if plugin.contains("gen4") || plugin.contains("imx636") {
        (1280, 720, "Gen4 / Gen4.1 / IMX636 HD")
    } else if plugin.contains("gen3") {
        (640, 480, "Gen3 / Gen3.1 VGA")
    } else {
        return None;
    };
    Some((Resolution::new(w, hh), format!("`plugin_name {plugin}` in the header: a {sensor} sensor, {w}x{hh}")))
}

/// What a decoder found besides the events.
#[derive(Debug, Default)]
struct Decoded {
    events: Vec<Event>,
    /// CD events before the first time high.
    before_time: usize,
    /// EVT 3.0 events before the first `EVT_ADDR_Y`.
    before_row: usize,
    /// Wrap-arounds of the time-high field.
    time_loops: u64,
    /// Words of types that carry no CD event (triggers, others, continued).
    other_words: usize,
}

/// The reader options that a format fixing its time unit (microseconds), coordinate base (0) and
/// polarity encoding does not use, as warnings (`fixed` says how the format stores them).
pub(crate) fn ignored_overrides(opts: &ReadOptions, format: &str, fixed: &str) -> Vec<String> {
    let mut given = Vec::new();
    if let Some(u) = opts.time_unit.filter(|&u| u != TimeUnit::Microseconds) {
        given.push(format!("--time-unit {u}"));
    }
    if opts.coordinate_base == Some(CoordinateBase::One) {
        given.push("--coordinate-base 1".to_string());
    }
    if let Some(p) = opts.polarity {
        given.push(format!("--polarity {p}"));
    }
    if given.is_empty() {
        return Vec::new();
    }
    vec![format!("{} ignored: {format} fixes them ({fixed})", given.join(", "))]
}

fn malformed(file: &Path, format: &'static str, offset: usize, reason: String) -> IoError {
    IoError::Malformed { file: file.to_path_buf(), format, offset: offset as u64, reason }
}

/// The start of the next time-high period, or an error once times would pass 2^62 us (a corrupt
/// file whose time high goes back at almost every word).
fn next_period(base: u64, period: u64, file: &Path, format: &'static str, offset: usize) -> Result<u64, IoError> {
    base.checked_add(period).filter(|&b| b < 1 << 62).ok_or_else(|| {
        malformed(file, format, offset, "the time-high field wraps around so often that times pass 2^62 us".into())
    })
}

fn decode_evt2(data: &[u8], start: usize, file: &Path) -> Result<Decoded, IoError> {
    let mut d = Decoded::default();
    d.events.reserve(data.len() / 4);
    let mut time_high: Option<u64> = None;
    let mut base = 0u64;
    for (i, w) in data.chunks_exact(4).enumerate() {
        let w = u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
        match w >> 28 {
            0x0 | 0x1 => {
                let Some(th) = time_high else {
                    d.before_time += 1;
                    continue;
                };
                let t = base + (th << 6 | u64::from(w >> 22 & 0x3f));
                d.events.push(Event::new(t as i64, (w >> 11 & 0x7ff) as u16, (w & 0x7ff) as u16, w >> 28 == 1));
            }
            0x8 => {
                let th = u64::from(w & 0x0fff_ffff);
                if time_high.is_some_and(|prev| th < prev) {
                    base = next_period(base, 1 << 34, file, "Prophesee EVT 2.0", start + 4 * i)?;
                    d.time_loops += 1;
                }
                time_high = Some(th);
            }
            0xa | 0xe | 0xf => d.other_words += 1,
            ty => {
                return Err(malformed(
                    file,
                    "Prophesee EVT 2.0",
                    start + 4 * i,
                    format!("word 0x{w:08x} has event type 0x{ty:x}; EVT 2.0 defines 0x0, 0x1, 0x8, 0xA, 0xE, 0xF"),
                ));
            }
        }
    }
    Ok(d)
}

/// Decodes EVT 3.0 words; `expelliarmus` adds expelliarmus 1.x's count of time lows below the
/// previous one, 4096 us each ([`crate::ReadOptions::evt3_expelliarmus_times`]).
fn decode_evt3(data: &[u8], start: usize, file: &Path, expelliarmus: bool) -> Result<Decoded, IoError> {
    let mut d = Decoded::default();
    d.events.reserve(data.len() / 2);
    let (mut time_high, mut time_low) = (None::<u64>, 0u64);
    // (expelliarmus's overflows: 4096 us for every time low below the previous one)
    let mut base = 0u64;
    let mut low_drops = 0u64;
    let mut y: Option<u16> = None;
    let (mut base_x, mut vect_p) = (0u16, false);
    for (i, w) in data.chunks_exact(2).enumerate() {
        let w = u16::from_le_bytes([w[0], w[1]]);
        let t = time_high.map(|th| (base + (th << 12 | time_low) + (low_drops << 12)) as i64);
        let emit = |x: u16, p: bool, d: &mut Decoded| match (t, y) {
            (Some(t), Some(y)) => d.events.push(Event::new(t, x, y, p)),
            (None, _) => d.before_time += 1,
            (_, None) => d.before_row += 1,
        };
        match w >> 12 {
            0x0 => y = Some(w & 0x7ff),
            0x2 => emit(w & 0x7ff, w >> 11 & 1 == 1, &mut d),
            0x3 => {
                base_x = w & 0x7ff;
                vect_p = w >> 11 & 1 == 1;
            }
            ty @ (0x4 | 0x5) => {
                let (n, bits) = if ty == 0x4 { (12, w & 0xfff) } else { (8, w & 0xff) };
                let mut b = bits;
                while b != 0 {
                    emit(base_x.wrapping_add(b.trailing_zeros() as u16), vect_p, &mut d);
                    b &= b - 1;
                }
                base_x = base_x.wrapping_add(n);
            }
            0x6 => {
                let low = u64::from(w & 0xfff);
                low_drops += u64::from(expelliarmus && low < time_low);
                time_low = low;
            }
            0x8 => {
                let th = u64::from(w & 0xfff);
                if time_high.is_some_and(|prev| th < prev) {
                    base = next_period(base, 1 << 24, file, "Prophesee EVT 3.0", start + 2 * i)?;
                    d.time_loops += 1;
                }
                time_high = Some(th);
            }
            0x7 | 0xa | 0xe | 0xf => d.other_words += 1,
            ty => {
                return Err(malformed(
                    file,
                    "Prophesee EVT 3.0",
                    start + 2 * i,
                    format!("word 0x{w:04x} has event type 0x{ty:x}; EVT 3.0 defines 0x0, 0x2 to 0x8, 0xA, 0xE, 0xF"),
                ));
            }
        }
    }
    Ok(d)
}

/// Reads a Prophesee RAW file in EVT 2.0 or EVT 3.0 (see the module docs).
pub(crate) fn read_evt(bytes: &[u8], file: &Path, opts: &ReadOptions) -> Result<(Recording, ReadReport), IoError> {
    // The encoding given (`--input-format evt2|evt3`) is taken over the header's, which a file
    // may lack or get wrong; said in a warning where the header names another.
    let given = opts.format.filter(|f| matches!(f, InFormat::Evt2 | InFormat::Evt3));
    let header = match (parse_header(bytes), given) {
        (Some(h), _) => h,
        (None, Some(_)) => RawHeader { lines: Vec::new(), data_start: 0 },
        (None, None) => {
            return Err(IoError::UnknownFormat {
                file: file.to_path_buf(),
                reason: "a Prophesee RAW file starts with `% ` header lines (`% evt 3.0`, ...); this one has none; \
                         give its encoding (option format; `--input-format evt2` or `evt3`) to read it without one"
                    .into(),
            });
        }
    };
    let mut given_warning = None;
    let format = match (raw_encoding(&header), given) {
        (Ok(announced), Some(g)) if announced != g => {
            given_warning =
                Some(format!("the RAW header announces {announced}, and the events were read as {g} (--input-format)"));
            g
        }
        (_, Some(g)) => g,
        (Ok(announced), None) => announced,
        (Err(reason), None) => {
            return Err(IoError::UnknownFormat {
                file: file.to_path_buf(),
                reason: format!("{reason}; give the encoding (option format; `--input-format evt2` or `evt3`)"),
            });
        }
    };
    let (word, name) = if format == InFormat::Evt2 { (4, "Prophesee EVT 2.0") } else { (2, "Prophesee EVT 3.0") };
    let start = header.data_start;
    let data = &bytes[start..];
    if !data.len().is_multiple_of(word) {
        return Err(IoError::Truncated {
            file: file.to_path_buf(),
            what: format!("{name} event words ({word} bytes each)"),
            offset: (start + data.len() / word * word) as u64,
            needed: word as u64,
            available: (data.len() % word) as u64,
        });
    }
    let mut d = if format == InFormat::Evt2 {
        decode_evt2(data, start, file)?
    } else {
        decode_evt3(data, start, file, opts.evt3_expelliarmus_times)?
    };
    tracing::debug!(events = d.events.len(), loops = d.time_loops, "Prophesee RAW decoded");
    if d.events.is_empty() {
        return Err(IoError::Empty { file: file.to_path_buf() });
    }
    let (res, origin, reason) = match (opts.resolution, header_resolution(&header)) {
        (Some(r), _) => (r, Origin::Override, format!("given as {}x{}", r.width, r.height)),
        (None, Some((r, why))) => (r, Origin::Format, why),
        (None, None) => {
            return Err(IoError::Ambiguous {
                file: file.to_path_buf(),
                what: "sensor resolution".into(),
                reason: "the RAW header has no `geometry`, no `format` with width and height, and no known \
                         `plugin_name`"
                    .into(),
                hint: "give it (option resolution; `--resolution WxH`)".into(),
            });
        }
    };
    if let Some((i, e)) = d.events.iter().enumerate().find(|(_, e)| !res.contains(e.x, e.y)) {
        return Err(IoError::OutOfSensor {
            line: None,
            file: file.to_path_buf(),
            index: i,
            x: i64::from(e.x),
            y: i64::from(e.y),
            width: res.width,
            height: res.height,
            detail: format!("resolution {}x{} ({reason}); {name} coordinates are 0-based", res.width, res.height),
        });
    }
    let mut notes = Vec::new();
    let warnings = ignored_overrides(opts, name, "us, 0-based, one polarity bit");
    if d.before_time > 0 {
        notes.push(format!(
            "{} CD events before the first time-high word dropped (their time is unknown)",
            d.before_time
        ));
    }
    if d.before_row > 0 {
        notes.push(format!(
            "{} CD events before the first EVT_ADDR_Y word dropped (their row is unknown)",
            d.before_row
        ));
    }
    if d.time_loops > 0 {
        notes.push(format!("the time-high field wrapped around {} time(s)", d.time_loops));
    }
    if d.other_words > 0 {
        notes.push(format!("{} words without CD events (triggers, others, continued) skipped", d.other_words));
    }
    let header_text: String = header.lines.iter().map(|(k, v)| format!("% {k} {v}\n")).collect();
    let mut report = ReadReport::new(format, name.to_string(), Some(header_text), format!("{word}-byte words"));
    let n = d.events.len();
    report.fields = ["t", "x", "y", "p"]
        .iter()
        .map(|f| FieldReport { name: format!("cd.{f}"), class: "bits".into(), stored: name.into(), count: n })
        .collect();
    report.time_unit = Decision {
        value: TimeUnit::Microseconds,
        origin: Origin::Format,
        reason: format!("{name} timestamps are microseconds"),
    };
    report.coordinate_base = Decision {
        value: CoordinateBase::Zero,
        origin: Origin::Format,
        reason: format!("{name} coordinates are 0-based"),
    };
    report.polarity = Decision {
        value: PolarityEncoding::Bool,
        origin: Origin::Format,
        reason: format!("{name} stores one polarity bit (1 = ON)"),
    };
    report.resolution = Decision { value: SensorSize { width: res.width, height: res.height }, origin, reason };
    report.notes = notes;
    report.warnings = warnings;
    report.warnings.extend(given_warning);
    check_order(file, &mut d.events, opts.sort, &mut report)?;
    let rec = finish(file, res, d.events, Vec::new(), &mut report)?;
    Ok((rec, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(header: &str, words: &[u8]) -> Vec<u8> {
        let mut v = header.as_bytes().to_vec();
        v.extend_from_slice(words);
        v
    }

    fn w16(ws: &[u16]) -> Vec<u8> {
        ws.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    fn w32(ws: &[u32]) -> Vec<u8> {
        ws.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    fn read(bytes: &[u8]) -> Result<(Recording, ReadReport), IoError> {
        read_evt(bytes, Path::new("t.raw"), &ReadOptions::default())
    }

    #[test]
    fn header_lines_keys_and_the_data_start() {
        let h = parse_header(b"% evt 3.0\n% geometry 4x3\n% end\n%\x00\x01").unwrap();
        assert_eq!(h.get("evt"), Some("3.0"));
        assert_eq!(h.data_start, 31);
        // without `% end`, binary data starting with '%' is not a header line
        let h = parse_header(b"% evt 2.0\n%\x8a\x01\x02\n").unwrap();
        assert_eq!((h.lines.len(), h.data_start), (1, 10));
        assert!(parse_header(b"\x00% evt 3.0\n").is_none());
        assert_eq!(sniff_evt(b"% format EVT3;height=720;width=1280\n% end\n"), Some(Ok(InFormat::Evt3)));
        assert!(sniff_evt(b"% evt 2.1\n").unwrap().unwrap_err().contains("EVT 2.1"));
        // a `%` comment line that is not a RAW header: not a RAW file (text, say)
        assert_eq!(sniff_evt(b"% t x y p\n1 2 3 1\n"), None);
    }

    #[test]
    fn evt3_state_machine_vectors_and_time_wrap() {
        let words = w16(&[
            0x8001, // time high 1
            0x6002, // time low 2 -> t = 4098
            0x0003, // y = 3
            0x2805, // x = 5, ON
            0x3002, // base x = 2, OFF
            0x4005, // VECT_12: bits 0 and 2 -> x = 2, 4; base -> 14
            0x5801, // VECT_8: bit 0 -> x = 14; base -> 22
            0x8000, // time high 0 < 1: next 2^24 period
            0x2001, // x = 1, OFF at 2^24 + 2
        ]);
        let (rec, report) = read(&raw("% evt 3.0\n% geometry 32x8\n", &words)).unwrap();
        let ev: Vec<(i64, u16, u16, bool)> = rec.events().iter().map(|e| (e.t, e.x, e.y, e.p)).collect();
        assert_eq!(
            ev,
            [
                (4098, 5, 3, true),
                (4098, 2, 3, false),
                (4098, 4, 3, false),
                (4098, 14, 3, false),
                ((1 << 24) + 2, 1, 3, false)
            ]
        );
        assert!(report.notes.iter().any(|n| n.contains("wrapped around 1 time")), "{:?}", report.notes);
        assert_eq!((report.width, report.height), (32, 8));
    }

    #[test]
    fn evt2_words_and_events_before_the_first_time_high() {
        let cd = |on: u32, low: u32, x: u32, y: u32| on << 28 | low << 22 | x << 11 | y;
        let words = w32(&[cd(1, 1, 2, 3), 0x8000_0002, cd(1, 5, 7, 1), cd(0, 6, 639, 479), 0xa000_0000]);
        let (rec, report) = read(&raw("% evt 2.0\n% plugin_name hal_plugin_gen3_fx3\n", &words)).unwrap();
        let ev: Vec<(i64, u16, u16, bool)> = rec.events().iter().map(|e| (e.t, e.x, e.y, e.p)).collect();
        assert_eq!(ev, [(2 << 6 | 5, 7, 1, true), (2 << 6 | 6, 639, 479, false)]);
        assert_eq!((report.width, report.height), (640, 480));
        assert!(report.notes.iter().any(|n| n.starts_with("1 CD events before the first time-high")));
    }

    #[test]
    fn a_given_encoding_is_taken_over_the_header() {
        let words = w16(&[0x8001, 0x6002, 0x0003, 0x2805]);
        let given =
            |f| ReadOptions { format: Some(f), resolution: Some(Resolution::new(32, 8)), ..ReadOptions::default() };
        let read_as = |bytes: &[u8], f| read_evt(bytes, Path::new("t.raw"), &given(f));
        // no header at all: read with the encoding and size given
        let (rec, _) = read_as(&words, InFormat::Evt3).unwrap();
        assert_eq!(rec.events().iter().map(|e| (e.t, e.x, e.y)).collect::<Vec<_>>(), [(4098, 5, 3)]);
        let e = read(&words).unwrap_err().to_string();
        assert!(e.contains("--input-format evt2") && e.contains("has none"), "{e}");
        // a header naming no encoding, or another one: the given encoding, the latter with a warning
        let (_, report) = read_as(&raw("% geometry 32x8\n", &words), InFormat::Evt3).unwrap();
        assert!(report.warnings.is_empty(), "{:?}", report.warnings);
        let (rec, report) = read_as(&raw("% evt 2.0\n", &words), InFormat::Evt3).unwrap();
        assert_eq!(rec.events().len(), 1);
        assert!(
            report.warnings.iter().any(|w| w.contains("announces evt2") && w.contains("read as evt3")),
            "{:?}",
            report.warnings
        );
        let e = read(&raw("% geometry 32x8\n", &words)).unwrap_err().to_string();
        assert!(e.contains("no `% evt`") && e.contains("--input-format"), "{e}");
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let e = read(&raw("% evt 2.1\n", &[0; 8])).unwrap_err().to_string();
        assert!(e.contains("EVT 2.1") && e.contains("EVT 2.0 and EVT 3.0"), "{e}");
        let e = read(&raw("% evt 3.0\n% geometry 8x8\n", &[0x01, 0x80, 0x00])).unwrap_err().to_string();
        assert!(e.contains("EVT 3.0 event words") && e.contains("t.raw"), "{e}");
        let e = read(&raw("% evt 3.0\n% geometry 8x8\n", &w16(&[0x8001, 0x0001, 0x9000]))).unwrap_err().to_string();
        assert!(e.contains("type 0x9") && e.contains("at byte 29"), "{e}");
        let e = read(&raw("% evt 3.0\n", &w16(&[0x8001, 0x0001, 0x2001]))).unwrap_err().to_string();
        assert!(e.contains("sensor resolution") && e.contains("--resolution"), "{e}");
        let e = read(&raw("% evt 3.0\n% geometry 8x8\n", &w16(&[0x8001, 0x0001, 0x2009]))).unwrap_err();
        assert!(matches!(e, IoError::OutOfSensor { index: 0, x: 9, y: 1, width: 8, height: 8, .. }), "{e}");
        let e = read(&raw("% evt 3.0\n% geometry 8x8\n", &w16(&[0x8001, 0x6001]))).unwrap_err();
        assert!(matches!(e, IoError::Empty { .. }), "{e}");
    }
}
