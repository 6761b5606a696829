//! The tracks CSV: one row per window and object, header
//! `frame,id,mode,cx,cy,vx,vy,hull`.
//!
//! - `frame`: window index; `id`: object id (>= 1); `mode`: `clustering`,
//!   `tracking` (from the tracker) or `truth` (the simulator's trajectories);
//! - `cx,cy`: centroid in pixels; `vx,vy`: velocity in pixels per second;
//! - `hull`: the bounding polygon's vertices as `x1 y1;x2 y2;...` (empty for
//!   an object without vertices). Nothing is quoted (no field holds a comma).
//!
//! Floats are written with 3 decimals (a thousandth of a pixel, or of a pixel
//! per second), so a round trip is exact to 0.0005; `NaN` and `inf` are
//! written and read as such. Reading accepts extra trailing columns, `\r\n`
//! and empty lines; errors name the file, line, column and what was expected.
//!
//! Reading refuses what no tracker writes and no reader can use: a centroid
//! that is not finite (`NaN`, `inf`), and an object id given twice in one
//! window (each object has at most one state per window). Every command that
//! reads a tracks file (`render`, `eval`) gets these checks, and the same
//! message, from here.

use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use evtrack_core::{ObjectState, TrackMode};

use crate::labels::{CsvError, STREAM_NAME, field_error, fields, parse_u64, push_u64, read_rows};

/// The exact header of a tracks file.
pub const TRACKS_HEADER: &str = "frame,id,mode,cx,cy,vx,vy,hull";

const TRACK_COLUMNS: [&str; 8] = ["frame", "id", "mode", "cx", "cy", "vx", "vy", "hull"];

fn push_f64(buf: &mut Vec<u8>, v: f64) {
    // -0.000 is written 0.000 so that equal files mean equal values.
    let v = if v.abs() < 0.0005 { 0.0 } else { v };
    let _ = write!(buf, "{v:.3}");
}

/// Writes the header and one line per state to `w` (not flushed).
pub fn write_tracks_to<W: Write>(mut w: W, states: &[ObjectState]) -> io::Result<()> {
    let mut buf = Vec::with_capacity(1 << 14);
    buf.extend_from_slice(TRACKS_HEADER.as_bytes());
    buf.push(b'\n');
    for s in states {
        push_u64(&mut buf, s.window as u64);
        buf.push(b',');
        push_u64(&mut buf, s.id as u64);
        buf.push(b',');
        buf.extend_from_slice(s.mode.as_str().as_bytes());
        for v in [s.centroid[0], s.centroid[1], s.velocity[0], s.velocity[1]] {
            buf.push(b',');
            push_f64(&mut buf, v);
        }
        buf.push(b',');
        for (i, [x, y]) in s.hull.iter().enumerate() {
            if i > 0 {
                buf.push(b';');
            }
            push_f64(&mut buf, *x);
            buf.push(b' ');
            push_f64(&mut buf, *y);
        }
        buf.push(b'\n');
        if buf.len() >= 1 << 14 {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

/// Writes a tracks file atomically.
pub fn write_tracks(path: &Path, states: &[ObjectState]) -> Result<(), CsvError> {
    crate::atomic_write(path, |w| write_tracks_to(w, states))
        .map_err(|source| CsvError::Io { file: path.to_path_buf(), source })
}

fn parse_f64(s: &[u8]) -> Option<f64> {
    std::str::from_utf8(s).ok()?.trim().parse().ok()
}

fn parse_track_line(line: &[u8], lineno: u64) -> Result<ObjectState, CsvError> {
    let cols: Vec<&[u8]> = fields(line).collect();
    if cols.len() < TRACK_COLUMNS.len() {
        return Err(CsvError::Columns {
            file: PathBuf::from(STREAM_NAME),
            line: lineno,
            found: cols.len(),
            expected: TRACK_COLUMNS.len(),
            header: TRACKS_HEADER,
        });
    }
    let window = parse_u64(cols[0], u32::MAX as u64)
        .ok_or_else(|| field_error(lineno, 1, "frame", "a window index 0..=4294967295", cols[0]))?
        as u32;
    let id = parse_u64(cols[1], u32::MAX as u64)
        .ok_or_else(|| field_error(lineno, 2, "id", "an object id 0..=4294967295", cols[1]))? as u32;
    let mode = std::str::from_utf8(cols[2])
        .ok()
        .and_then(|m| TrackMode::parse(m.trim()))
        .ok_or_else(|| field_error(lineno, 3, "mode", "clustering, tracking or truth", cols[2]))?;
    let mut nums = [0.0f64; 4];
    for (k, name) in ["cx", "cy", "vx", "vy"].into_iter().enumerate() {
        nums[k] = parse_f64(cols[3 + k]).ok_or_else(|| field_error(lineno, 4 + k, name, "a number", cols[3 + k]))?;
        // a centroid is where the object is drawn and matched: NaN or inf has no place
        if k < 2 && !nums[k].is_finite() {
            return Err(field_error(lineno, 4 + k, name, "a finite number of pixels (a centroid)", cols[3 + k]));
        }
    }
    let hull_text = cols[7].trim_ascii();
    let mut hull = Vec::new();
    if !hull_text.is_empty() {
        for vertex in hull_text.split(|&b| b == b';') {
            let bad = || field_error(lineno, 8, "hull", "vertices `x y` separated by `;`", vertex);
            let text = std::str::from_utf8(vertex).map_err(|_| bad())?;
            let mut it = text.split_ascii_whitespace();
            let (Some(x), Some(y), None) = (it.next(), it.next(), it.next()) else { return Err(bad()) };
            let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) else { return Err(bad()) };
            hull.push([x, y]);
        }
    }
    Ok(ObjectState { window, id, mode, centroid: [nums[0], nums[1]], velocity: [nums[2], nums[3]], hull })
}

/// Reads a tracks file from a stream, rows in file order. Errors name
/// [`STREAM_NAME`] as the file. A centroid that is not finite and an id given
/// twice in one window are refused (see the module documentation).
pub fn read_tracks_from<R: BufRead>(r: R) -> Result<Vec<ObjectState>, CsvError> {
    // (window, id) -> the line of its state
    let mut seen: HashMap<(u32, u32), u64> = HashMap::new();
    read_rows(r, &TRACK_COLUMNS, TRACKS_HEADER, |line, lineno| {
        let s = parse_track_line(line, lineno)?;
        if let Some(&first_line) = seen.get(&(s.window, s.id)) {
            return Err(CsvError::DuplicateObject {
                file: PathBuf::from(STREAM_NAME),
                line: lineno,
                first_line,
                window: s.window,
                id: s.id,
            });
        }
        seen.insert((s.window, s.id), lineno);
        Ok(s)
    })
}

/// Checks that every state of the tracks file `file` is in one of the `windows` windows
/// `0..windows` of the recording it tracks; `of` says where those windows come from (``the `frame`
/// column of gt.csv``, `rec.mat with window rule aps`). Tracks of another recording or window rule
/// are refused, naming the file, its largest window and the windows there are.
pub fn check_track_windows(states: &[ObjectState], file: &Path, windows: usize, of: &str) -> Result<(), CsvError> {
    match states.iter().map(|s| s.window).max() {
        Some(window) if window as usize >= windows => {
            Err(CsvError::NotTheWindows { file: file.to_path_buf(), window, windows, of: of.to_string() })
        }
        _ => Ok(()),
    }
}

/// Reads a tracks file, rows in file order.
pub fn read_tracks(path: &Path) -> Result<Vec<ObjectState>, CsvError> {
    let file = File::open(path).map_err(|source| CsvError::Io { file: path.to_path_buf(), source })?;
    read_tracks_from(BufReader::new(file)).map_err(|e| e.with_file(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(window: u32, id: u32, mode: TrackMode, hull: Vec<[f64; 2]>) -> ObjectState {
        ObjectState { window, id, mode, centroid: [10.25, 20.5], velocity: [-3.0, 1234.5678], hull }
    }

    #[test]
    fn exact_text_and_round_trip() {
        let states = vec![
            state(0, 1, TrackMode::Clustering, vec![[1.0, 2.0], [3.5, 2.0], [3.5, 4.125]]),
            state(1, 2, TrackMode::Tracking, vec![]),
            state(2, 3, TrackMode::Truth, vec![[0.0, -0.0001]]),
        ];
        let mut out = Vec::new();
        write_tracks_to(&mut out, &states).unwrap();
        let text = String::from_utf8(out.clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], TRACKS_HEADER);
        assert_eq!(lines[1], "0,1,clustering,10.250,20.500,-3.000,1234.568,1.000 2.000;3.500 2.000;3.500 4.125");
        assert_eq!(lines[2], "1,2,tracking,10.250,20.500,-3.000,1234.568,");
        assert_eq!(lines[3], "2,3,truth,10.250,20.500,-3.000,1234.568,0.000 0.000");
        let back = read_tracks_from(&out[..]).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in states.iter().zip(&back) {
            assert_eq!((a.window, a.id, a.mode, a.hull.len()), (b.window, b.id, b.mode, b.hull.len()));
            for (u, v) in a.centroid.iter().chain(&a.velocity).zip(b.centroid.iter().chain(&b.velocity)) {
                assert!((u - v).abs() <= 5e-4, "{u} vs {v}");
            }
            for (u, v) in a.hull.iter().zip(&b.hull) {
                assert!((u[0] - v[0]).abs() <= 5e-4 && (u[1] - v[1]).abs() <= 5e-4);
            }
        }
    }

    #[test]
    fn nan_and_extra_columns() {
        let text = "frame,id,mode,cx,cy,vx,vy,hull,extra\r\n3,1,tracking,1,2,NaN,inf,1 2;3 4,x\r\n";
        let s = read_tracks_from(text.as_bytes()).unwrap();
        assert!(s[0].velocity[0].is_nan() && s[0].velocity[1].is_infinite());
        assert_eq!(s[0].hull, vec![[1.0, 2.0], [3.0, 4.0]]);
    }

    #[test]
    fn errors_name_line_and_column() {
        let h = "frame,id,mode,cx,cy,vx,vy,hull\n";
        let cases: [(&str, usize, &str); 4] = [
            ("0,1,flying,1,2,3,4,\n", 3, "mode"),
            ("0,1,truth,1,2,abc,4,\n", 6, "vx"),
            ("0,1,truth,1,2,3,4,1 2;3\n", 8, "hull"),
            ("x,1,truth,1,2,3,4,\n", 1, "frame"),
        ];
        for (body, col, name) in cases {
            let e = read_tracks_from(format!("{h}{body}").as_bytes()).unwrap_err().with_file(Path::new("t.csv"));
            match &e {
                CsvError::Field { line: 2, column, name: n, .. } => assert_eq!((*column, *n), (col, name), "{e}"),
                other => panic!("{body}: wrong error {other}"),
            }
            assert!(e.to_string().starts_with("t.csv: line 2, column"), "{e}");
        }
        let e = read_tracks_from(format!("{h}0,1,truth\n").as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Columns { found: 3, expected: 8, .. }), "{e}");
        let e = read_tracks_from("frame,id,cx\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Header { .. }), "{e}");
    }

    #[test]
    fn a_centroid_that_is_not_finite_or_an_id_twice_in_a_window_is_refused() {
        let h = "frame,id,mode,cx,cy,vx,vy,hull\n";
        for (body, col, name) in [("0,1,truth,NaN,2,3,4,\n", 4, "cx"), ("0,1,truth,1,-inf,3,4,\n", 5, "cy")] {
            let e = read_tracks_from(format!("{h}{body}").as_bytes()).unwrap_err().with_file(Path::new("t.csv"));
            match &e {
                CsvError::Field { line: 2, column, name: n, .. } => assert_eq!((*column, *n), (col, name), "{e}"),
                other => panic!("{body}: wrong error {other}"),
            }
            assert!(e.to_string().contains("a finite number of pixels (a centroid)"), "{e}");
        }
        let text = format!("{h}0,1,truth,1,2,3,4,\n0,2,truth,1,2,3,4,\n\n1,1,truth,1,2,3,4,\n0,1,tracking,5,5,0,0,\n");
        let e = read_tracks_from(text.as_bytes()).unwrap_err().with_file(Path::new("t.csv"));
        assert!(matches!(e, CsvError::DuplicateObject { line: 6, first_line: 2, window: 0, id: 1, .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "t.csv: line 6: object 1 is in window 0 a second time (first on line 2): each object has at most one \
             state per window"
        );
        // the same id in other windows, and other ids in the same window, are fine
        assert_eq!(
            read_tracks_from(format!("{h}0,1,truth,1,2,NaN,inf,\n1,1,truth,1,2,3,4,\n").as_bytes()).unwrap().len(),
            2
        );
    }

    #[test]
    fn states_outside_the_windows_are_refused() {
        let states = vec![state(0, 1, TrackMode::Truth, vec![]), state(3, 1, TrackMode::Truth, vec![])];
        let f = Path::new("t.csv");
        check_track_windows(&states, f, 4, "r.mat with window rule aps").unwrap();
        check_track_windows(&[], f, 0, "r.mat with window rule aps").unwrap();
        let e = check_track_windows(&states, f, 3, "the `frame` column of gt.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: objects in window 3, but the `frame` column of gt.csv has 3 windows (0 to 2): the tracks must \
             come from the same recording and window rule"
        );
        let e = check_track_windows(&states, f, 1, "r.mat").unwrap_err();
        assert!(e.to_string().contains("r.mat has 1 window (0):"), "{e}");
    }

    #[test]
    fn file_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("tracks.csv");
        let states = vec![state(5, 7, TrackMode::Clustering, vec![[1.0, 1.0], [2.0, 1.0]])];
        write_tracks(&p, &states).unwrap();
        let back = read_tracks(&p).unwrap();
        assert_eq!(back[0].hull, states[0].hull);
        assert_eq!(back[0].centroid, states[0].centroid);
    }
}
