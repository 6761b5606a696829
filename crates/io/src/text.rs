//! Text recordings: RPG's `t x y p` lines (t in seconds, whitespace-separated,
//! no header), or CSV with a header naming the columns (`t,x,y,p` in any
//! order; `timestamp`/`time`/`ts`, `polarity`/`pol`/`on` accepted). Lines
//! starting with `#` or `%` are comments; a comment `resolution WxH` (which
//! the writer emits) gives the sensor size.

use std::io::Write;
use std::path::Path;

use evtrack_core::{Recording, Resolution};

use crate::IoError;
use crate::convert::{
    Col, CoordinateBase, Decision, FieldReport, InFormat, Origin, ReadOptions, ReadReport, SensorSize, Spec, TimeUnit,
    assemble,
};
use crate::mat::{MatClass, NumericArray, NumericData, StoredType};

fn text_err(file: &Path, line: usize, message: impl Into<String>) -> IoError {
    IoError::Text { file: file.to_path_buf(), line, message: message.into() }
}

fn column_of(name: &str) -> Option<Col> {
    Some(match name.trim().trim_matches('"').to_ascii_lowercase().as_str() {
        "t" | "ts" | "time" | "timestamp" | "t_s" | "t_ms" | "t_us" | "t_ns" => Col::T,
        "x" => Col::X,
        "y" => Col::Y,
        "p" | "pol" | "polarity" | "on" => Col::P,
        _ => return None,
    })
}

/// The time unit a header's time column names (`t_s`, `t_ms`, `t_us`, `t_ns`), if it names one.
/// The time unit a comment names as `t [s]`, `t [ms]`, `t [us]` or `t [ns]` (as evtrack's text
/// files' first line does).
fn unit_comment(comment: &str) -> Option<TimeUnit> {
    let (_, rest) = comment.split_once("t [")?;
    let (unit, _) = rest.split_once(']')?;
    Some(match unit.trim() {
        "s" => TimeUnit::Seconds,
        "ms" => TimeUnit::Milliseconds,
        "us" | "µs" => TimeUnit::Microseconds,
        "ns" => TimeUnit::Nanoseconds,
        _ => return None,
    })
}

fn unit_of(name: &str) -> Option<TimeUnit> {
    Some(match name.trim().trim_matches('"').to_ascii_lowercase().as_str() {
        "t_s" => TimeUnit::Seconds,
        "t_ms" => TimeUnit::Milliseconds,
        "t_us" => TimeUnit::Microseconds,
        "t_ns" => TimeUnit::Nanoseconds,
        _ => return None,
    })
}

/// Parses the sensor size of a `# ... resolution WxH` comment. `Ok(None)` when the comment
/// does not give one (no `resolution` word, or no number after it); an error when it starts to
/// give one (a digit follows) but is not `WIDTHxHEIGHT` with both in 1..=65535, so that a
/// mistyped size is not silently replaced by one inferred from the coordinates.
fn resolution_comment(comment: &str, file: &Path, line: usize) -> Result<Option<Resolution>, IoError> {
    let Some(r) = comment.split("resolution").nth(1) else { return Ok(None) };
    let r = r.trim().trim_start_matches([':', '=']).trim();
    if !r.starts_with(|c: char| c.is_ascii_digit()) {
        return Ok(None);
    }
    let token = r.split(|c: char| c.is_whitespace() || c == ';' || c == ',').next().unwrap_or(r);
    let size = token.split_once(['x', 'X']).and_then(|(w, h)| Some((w.parse::<u16>().ok()?, h.parse::<u16>().ok()?)));
    match size {
        Some((w, h)) if w > 0 && h > 0 => Ok(Some(Resolution::new(w, h))),
        _ => Err(text_err(
            file,
            line,
            format!(
                "resolution comment `{}` gives the size `{token}`; expected `resolution WIDTHxHEIGHT` with both in \
                 1..=65535 (e.g. `# resolution 346x260`)",
                comment.trim()
            ),
        )),
    }
}

/// Whether `line` looks like data (`t x y p` numbers) rather than a header.
fn is_numeric_line(line: &str) -> bool {
    line.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).all(|tok| tok.parse::<f64>().is_ok())
}

/// Parses a text recording.
pub(crate) fn read_text(bytes: &[u8], file: &Path, opts: &ReadOptions) -> Result<(Recording, ReadReport), IoError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        text_err(file, line, format!("not UTF-8 text ({e}); expected lines `t x y p`"))
    })?;
    // A byte-order mark (spreadsheet exports) is not part of the first line.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut order = [Col::T, Col::X, Col::Y, Col::P];
    let mut header: Option<String> = None;
    let mut res_comment: Option<(Resolution, usize)> = None;
    // The unit named by the header's time column (`t_us`, ...), with the column's name.
    let mut header_unit: Option<(TimeUnit, String)> = None;
    // The unit a comment names (`# ... t [s] ...`), with its line.
    let mut comment_unit: Option<(TimeUnit, usize)> = None;
    let mut t_int: Vec<i64> = Vec::new();
    let mut t_f: Option<Vec<f64>> = None;
    let mut cols: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut csv = false;
    let mut seen_data = false;
    // Each event's 1-based line, for the errors found once the columns are read.
    let mut lines: Vec<u32> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let ln = ln + 1;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(c) = line.strip_prefix('#').or_else(|| line.strip_prefix('%')) {
            if let Some(r) = resolution_comment(c, file, ln)? {
                res_comment = Some((r, ln));
            }
            if comment_unit.is_none()
                && let Some(u) = unit_comment(c)
            {
                comment_unit = Some((u, ln));
            }
            continue;
        }
        if !seen_data && header.is_none() && !is_numeric_line(line) {
            let names: Vec<&str> =
                line.split(|c: char| c == ',' || c == ';' || c.is_whitespace()).filter(|s| !s.is_empty()).collect();
            let mapped: Vec<Option<Col>> = names.iter().map(|n| column_of(n)).collect();
            if mapped.iter().all(Option::is_none) {
                return Err(text_err(
                    file,
                    ln,
                    format!(
                        "`{line}` is neither an event (4 numbers `t x y p`, separated by spaces, tabs or commas) \
                         nor a header naming the columns t, x, y, p"
                    ),
                ));
            }
            let mut o = Vec::new();
            for c in [Col::T, Col::X, Col::Y, Col::P] {
                if !mapped.contains(&Some(c)) {
                    return Err(text_err(
                        file,
                        ln,
                        format!(
                            "header `{line}` lacks a {c:?} column; expected columns t (or timestamp), x, y, p (or polarity)"
                        ),
                    ));
                }
            }
            for m in &mapped {
                o.push(*m);
            }
            if o.len() != 4 || o.iter().any(Option::is_none) {
                return Err(text_err(
                    file,
                    ln,
                    format!("header `{line}`: expected exactly the four columns t, x, y, p in some order"),
                ));
            }
            for (k, c) in o.into_iter().enumerate() {
                order[k] = c.unwrap_or(Col::T);
                if c == Some(Col::T) {
                    header_unit = unit_of(names[k]).map(|u| (u, names[k].trim().trim_matches('"').to_string()));
                }
            }
            header = Some(line.to_string());
            csv = line.contains(',');
            continue;
        }
        if !seen_data {
            csv = csv || line.contains(',');
            seen_data = true;
        }
        let mut toks = if csv {
            line.split(',').map(str::trim).collect::<Vec<_>>()
        } else {
            line.split_whitespace().collect::<Vec<_>>()
        };
        toks.retain(|s| !s.is_empty());
        if toks.len() != 4 {
            return Err(text_err(file, ln, format!("{} values in `{line}`; expected 4 (t x y p)", toks.len())));
        }
        lines.push(u32::try_from(ln).unwrap_or(u32::MAX));
        for (k, tok) in toks.iter().enumerate() {
            match order[k] {
                Col::T => {
                    if t_f.is_none() {
                        if let Ok(v) = tok.parse::<i64>() {
                            t_int.push(v);
                            continue;
                        }
                        t_f = Some(t_int.drain(..).map(|v| v as f64).collect());
                    }
                    let v: f64 =
                        tok.parse().map_err(|_| text_err(file, ln, format!("time `{tok}` is not a number")))?;
                    if let Some(f) = t_f.as_mut() {
                        f.push(v);
                    }
                }
                c => {
                    let v: f64 =
                        tok.parse().map_err(|_| text_err(file, ln, format!("{c:?} value `{tok}` is not a number")))?;
                    let idx = match c {
                        Col::X => 0,
                        Col::Y => 1,
                        _ => 2,
                    };
                    cols[idx].push(v);
                }
            }
        }
    }
    let n = cols[0].len();
    let (t_arr, t_class) = match t_f {
        Some(v) => (
            NumericArray {
                class: MatClass::Double,
                stored: StoredType::Double,
                dims: vec![v.len(), 1],
                data: NumericData::F64(v),
            },
            "decimal text",
        ),
        None => (
            NumericArray {
                class: MatClass::Int64,
                stored: StoredType::Int64,
                dims: vec![t_int.len(), 1],
                data: NumericData::I64(t_int),
            },
            "integer text",
        ),
    };
    let version = if csv { "CSV with header" } else { "text t x y p (RPG)" };
    let version = if header.is_none() && csv { "CSV without header (t,x,y,p)" } else { version };
    let mut report = ReadReport::new(InFormat::Text, version.to_string(), header, "columns".into());
    report.fields = vec![
        FieldReport { name: "t".into(), class: t_class.into(), stored: t_class.into(), count: n },
        FieldReport { name: "x".into(), class: "text".into(), stored: "text".into(), count: n },
        FieldReport { name: "y".into(), class: "text".into(), stored: "text".into(), count: n },
        FieldReport { name: "p".into(), class: "text".into(), stored: "text".into(), count: n },
    ];
    let mut o = opts.clone();
    if o.resolution.is_none()
        && let Some((r, _)) = res_comment
    {
        o.resolution = Some(r);
    }
    // the unit the file states: the header's time column, else a `t [s]` comment
    let stated_unit = match (&header_unit, comment_unit) {
        (Some((u, name)), _) => Some((*u, format!("the header names the time column `{name}`: {u}"))),
        (None, Some((u, line))) => Some((u, format!("the comment on line {line} gives the time as `t [{u}]`"))),
        (None, None) => None,
    };
    let mk = |v: Vec<f64>| NumericArray {
        class: MatClass::Double,
        stored: StoredType::Double,
        dims: vec![v.len(), 1],
        data: NumericData::F64(v),
    };
    let [xs, ys, ps] = cols;
    let mut slots = [Some(mk(xs)), Some(mk(ys)), Some(mk(ps)), Some(t_arr)];
    let spec = Spec {
        file,
        names: ["x".into(), "y".into(), "p".into(), "t".into()],
        classes: ["text".into(), "text".into(), "text".into(), t_class.into()],
        len: n,
        default_base: (CoordinateBase::Zero, "text event files (RPG, DV CSV export) use 0-based pixel coordinates"),
        size: None,
        aps_t: None,
        time_unit: stated_unit,
    };
    let mut fetch = |c: Col, _spare: Vec<f64>| {
        let k = match c {
            Col::X => 0,
            Col::Y => 1,
            Col::P => 2,
            Col::T => 3,
        };
        Ok(slots[k].take().unwrap_or_else(|| mk(Vec::new())))
    };
    let comment = res_comment.filter(|_| opts.resolution.is_none());
    // (an event's line, for the errors that name an event: the values are one per data line)
    let line_of = |index: usize| lines.get(index).map(|&l| l as usize);
    let rec = assemble(spec, &mut fetch, &o, &mut report).map_err(|e| match (e, comment) {
        // The size came from the file, not from an option: say so.
        (IoError::OutOfSensor { file, index, x, y, width, height, detail, .. }, Some((r, line))) => {
            let given = format!("given as {}x{}", r.width, r.height);
            let from = format!("from the file's `# resolution {}x{}` comment (line {line})", r.width, r.height);
            let detail = detail.replacen(&given, &from, 1);
            IoError::OutOfSensor { file, index, line: line_of(index), x, y, width, height, detail }
        }
        (IoError::OutOfSensor { file, index, x, y, width, height, detail, .. }, None) => {
            IoError::OutOfSensor { file, index, line: line_of(index), x, y, width, height, detail }
        }
        (IoError::Unsorted { file, index, prev_us, t_us, .. }, _) => {
            IoError::Unsorted { file, index, line: line_of(index), prev_us, t_us }
        }
        (IoError::NonFinite { file, field, index, value, .. }, _) => {
            IoError::NonFinite { file, field, index, line: line_of(index), value }
        }
        (IoError::BadValue { file, field, index, value, expected, .. }, _) => {
            IoError::BadValue { file, field, index, line: line_of(index), value, expected }
        }
        (e, _) => e,
    })?;
    if let Some((_, line)) = comment {
        report.resolution = Decision {
            value: SensorSize { width: rec.resolution().width, height: rec.resolution().height },
            origin: Origin::Format,
            reason: format!("from the file's `# resolution WxH` comment (line {line})"),
        };
    }
    Ok((rec, report))
}

/// Writes `t x y p` lines (t in seconds with 6 decimals, exact; x, y 0-based; p 1 = ON, 0 = OFF).
/// `csv` writes a `t_s,x,y,p` header (the unit in the column's name, so that whole seconds read
/// back as seconds) and commas; otherwise RPG style with a leading comment giving the unit
/// (`t [s]`) and the resolution, which the reader takes back.
pub(crate) fn write_text<W: Write>(w: &mut W, rec: &Recording, csv: bool) -> std::io::Result<()> {
    let r = rec.resolution();
    if csv {
        writeln!(w, "t_s,x,y,p")?;
    } else {
        writeln!(
            w,
            "# evtrack events: t [s] x y p (0-based pixels, p 1 = ON, 0 = OFF); resolution {}x{}",
            r.width, r.height
        )?;
    }
    let sep = if csv { ',' } else { ' ' };
    let mut line = String::with_capacity(64);
    for e in rec.events() {
        line.clear();
        use std::fmt::Write as _;
        let sign = if e.t < 0 { "-" } else { "" };
        let a = e.t.unsigned_abs();
        let _ = writeln!(
            line,
            "{sign}{}.{:06}{sep}{}{sep}{}{sep}{}",
            a / 1_000_000,
            a % 1_000_000,
            e.x,
            e.y,
            u8::from(e.p)
        );
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::convert::{Origin, ReadOptions, TimeUnit};
    use crate::{IoError, read_recording_bytes};
    use evtrack_core::Recording;

    use super::write_text;

    fn read(text: &str, opts: &ReadOptions) -> Result<crate::Loaded, IoError> {
        read_recording_bytes(text.as_bytes().to_vec(), Path::new("ev.csv"), opts)
    }

    fn times(l: &crate::Loaded) -> Vec<i64> {
        l.recording.events().iter().map(|e| e.t).collect()
    }

    #[test]
    fn a_header_naming_the_time_unit_decides_it() {
        // whole seconds: without the header's unit these read as 1 and 2 microseconds
        let l = read("t_s,x,y,p\n1,1,2,1\n2,2,2,0\n", &ReadOptions::default()).unwrap();
        assert_eq!(times(&l), vec![1_000_000, 2_000_000]);
        assert_eq!((l.report.time_unit.value, l.report.time_unit.origin), (TimeUnit::Seconds, Origin::Format));
        assert!(l.report.time_unit.reason.contains("`t_s`"), "{}", l.report.time_unit.reason);
        // fractional microseconds: without the header's unit these read as seconds
        let l = read("x,y,t_us,p\n1,2,100.5,1\n2,2,200.25,0\n", &ReadOptions::default()).unwrap();
        assert_eq!(times(&l), vec![101, 200]);
        assert_eq!(l.report.time_unit.value, TimeUnit::Microseconds);
        let l = read("t_ms,x,y,p\n1.5,1,2,1\n", &ReadOptions::default()).unwrap();
        assert_eq!(times(&l), vec![1500]);
        let l = read("t_ns,x,y,p\n1500,1,2,1\n", &ReadOptions::default()).unwrap();
        assert_eq!(times(&l), vec![2]);
        // an explicit option still wins
        let opts = ReadOptions { time_unit: Some(TimeUnit::Milliseconds), ..Default::default() };
        let l = read("t_s,x,y,p\n1,1,2,1\n", &opts).unwrap();
        assert_eq!((times(&l), l.report.time_unit.origin), (vec![1000], Origin::Override));
        // a header without a unit keeps the detection
        let l = read("t,x,y,p\n1,1,2,1\n", &ReadOptions::default()).unwrap();
        assert_eq!((times(&l), l.report.time_unit.origin), (vec![1], Origin::Detected));
    }

    #[test]
    fn a_mistyped_resolution_comment_is_an_error_naming_its_line() {
        let opts = ReadOptions::default();
        for bad in ["70000x10", "0x5", "346x", "346x260x3", "12"] {
            let text = format!("# evtrack events\n# resolution {bad}\n0.1 1 2 1\n");
            let e = read(&text, &opts).unwrap_err();
            let msg = e.to_string();
            assert!(matches!(e, IoError::Text { line: 2, .. }), "{bad}: {msg}");
            assert!(msg.contains("ev.csv:2") && msg.contains(bad) && msg.contains("WIDTHxHEIGHT"), "{msg}");
        }
        // comments that give no size are still ignored
        let l = read("# resolution unknown\n# the resolution: see README\n0.1 1 2 1\n", &opts).unwrap();
        assert_eq!((l.report.width, l.report.height), (2, 3));
        // the writer's own comment
        let l = read("# evtrack events: t [s] x y p; resolution 8x4\n0.1 1 2 1\n", &opts).unwrap();
        assert_eq!((l.report.width, l.report.height, l.report.resolution.origin), (8, 4, Origin::Format));
        assert!(l.report.resolution.reason.contains("line 1"), "{}", l.report.resolution.reason);
    }

    #[test]
    fn a_byte_order_mark_is_skipped_and_a_line_that_is_no_header_says_so() {
        let opts = ReadOptions::default();
        let l = read("\u{feff}t,x,y,p\r\n0.1,1,2,1\r\n", &opts).unwrap();
        assert_eq!(times(&l), vec![100_000]);
        let l = read("\u{feff}0.1 1 2 1\n", &opts).unwrap();
        assert_eq!(times(&l), vec![100_000]);
        for bad in ["0x10 1 2 1", "0.1;1;2;1", "0.1 1 2 true"] {
            let e = read(&format!("{bad}\n"), &opts).unwrap_err().to_string();
            assert!(e.starts_with(&format!("ev.csv:1: `{bad}` is neither an event")), "{e}");
        }
        // a header naming some columns still says which one is missing
        let e = read("t,x,y\n0.1,1,2\n", &opts).unwrap_err().to_string();
        assert!(e.contains("lacks a P column"), "{e}");
    }

    #[test]
    fn an_event_off_a_commented_sensor_names_the_comment_not_an_option() {
        let e = read("# resolution 10x10\n0.1 1 2 1\n0.2 30 2 1\n", &ReadOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, IoError::OutOfSensor { index: 1, x: 30, .. }), "{msg}");
        assert!(msg.contains("`# resolution 10x10` comment (line 1)") && !msg.contains("given as"), "{msg}");
    }

    #[test]
    fn errors_about_an_event_name_its_line() {
        // comments, a header and blank lines come before and between the events
        let head = "# a recording\nt,x,y,p\n\n0,1,2,1\n# note\n10,3,4,0\n";
        let opts = ReadOptions { resolution: Some(evtrack_core::Resolution::new(8, 8)), ..ReadOptions::default() };
        let cases = [
            ("5,3,4,1\n", "timestamps go backwards at event 2 (0-based; line 7): 10 us then 5 us"),
            ("20,30,4,1\n", "event 2 (line 7) at (x=30, y=4) lies outside the 8x8 sensor"),
            ("20,nan,4,1\n", "`x`[2] (line 7) is NaN"),
            ("20,3,4,7\n", "`p`[2] (line 7) = 7"),
        ];
        for (last, expected) in cases {
            let e = read(&format!("{head}{last}"), &opts).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(expected), "{msg}");
            assert!(
                matches!(
                    e,
                    IoError::Unsorted { line: Some(7), .. }
                        | IoError::OutOfSensor { line: Some(7), .. }
                        | IoError::NonFinite { line: Some(7), .. }
                        | IoError::BadValue { line: Some(7), .. }
                ),
                "{msg}"
            );
        }
    }

    #[test]
    fn evtrack_text_and_csv_read_back_in_seconds_also_when_every_time_is_whole() {
        // whole seconds up to 1990 s: the detection alone reads them as microseconds
        let events: Vec<evtrack_core::Event> = (0..200)
            .map(|i| evtrack_core::Event::new(i * 10_000_000, (i % 20) as u16, (i % 15) as u16, i % 2 == 0))
            .collect();
        let rec = Recording::new(evtrack_core::Resolution::new(20, 20), events, Vec::new()).unwrap();
        for csv in [false, true] {
            let mut bytes = Vec::new();
            write_text(&mut bytes, &rec, csv).unwrap();
            let l = read(std::str::from_utf8(&bytes).unwrap(), &ReadOptions::default()).unwrap();
            assert_eq!(l.recording.events(), rec.events(), "csv {csv}");
            assert_eq!(l.report.time_unit.value, TimeUnit::Seconds);
            assert!(l.report.warnings.is_empty(), "csv {csv}: {:?}", l.report.warnings);
        }
        // any `t [unit]` comment states the unit; an option still overrides it
        let l = read("# t [ms] x y p\n1 1 2 1\n2 2 2 0\n", &ReadOptions::default()).unwrap();
        assert_eq!(times(&l), vec![1000, 2000]);
        assert!(l.report.time_unit.reason.contains("comment on line 1"), "{}", l.report.time_unit.reason);
        let opts = ReadOptions { time_unit: Some(TimeUnit::Microseconds), ..Default::default() };
        assert_eq!(times(&read("# t [ms] x y p\n1 1 2 1\n2 2 2 0\n", &opts).unwrap()), vec![1, 2]);
    }
}
