//! The entry points: [`read_recording`] (any supported format, detected by
//! magic bytes then extension) and [`write_recording`].

use std::fs::File;
use std::io::Read;
use std::path::Path;

use evtrack_core::Recording;

use crate::IoError;
use crate::aedat4::{AEDAT4_MAGIC, read_aedat4};
use crate::convert::{Col, CoordinateBase, FieldReport, InFormat, ReadOptions, ReadReport, Spec, assemble};
use crate::davis::{Node, Source, V5Source, dotted, locate};
use crate::evt::{read_evt, sniff_evt};
use crate::mat::{
    Endian, MatClass, MatValue, MatVersion, NumericArray, NumericData, StoredType, StructArray, V5Options, V73Options,
    V73Source, detect_version, header_text, parse_v5, write_v5, write_v73,
};
use crate::text::{read_text, write_text};

/// A recording and how it was read.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The validated recording.
    pub recording: Recording,
    /// What was found and decided.
    pub report: ReadReport,
}

/// The HDF5 signature, found at byte 512 of a MAT v7.3 file.
const HDF5_MAGIC: &[u8] = b"\x89HDF\r\n\x1a\n";

fn io_err(file: &Path, source: std::io::Error) -> IoError {
    IoError::Io { file: file.to_path_buf(), source }
}

/// Which format the first bytes (and the file name) say.
fn sniff(head: &[u8], path: &Path) -> Result<InFormat, IoError> {
    if head.starts_with(AEDAT4_MAGIC) {
        return Ok(InFormat::Aedat4);
    }
    if let Some(enc) = sniff_evt(head) {
        return enc.map_err(|reason| IoError::UnknownFormat { file: path.to_path_buf(), reason });
    }
    if head.len() >= 520 && &head[512..520] == HDF5_MAGIC {
        return Ok(InFormat::MatV73);
    }
    match detect_version(head) {
        Ok((MatVersion::V73, _)) => return Ok(InFormat::MatV73),
        Ok((MatVersion::Level5, _)) => return Ok(InFormat::MatV5),
        Err(reason) => {
            let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
            match ext.as_deref() {
                Some("mat") => return Err(IoError::NotMat { file: path.to_path_buf(), reason }),
                Some("aedat4") => {
                    return Err(IoError::UnknownFormat {
                        file: path.to_path_buf(),
                        reason: "named .aedat4 but no `#!AER-DAT4.0` magic".into(),
                    });
                }
                Some("txt" | "csv") => return Ok(InFormat::Text),
                Some("raw") => {
                    return Err(IoError::UnknownFormat {
                        file: path.to_path_buf(),
                        reason: "named .raw but no Prophesee RAW header (`% evt 3.0`, ...) at its start".into(),
                    });
                }
                Some("dat") => {
                    return Err(IoError::UnknownFormat {
                        file: path.to_path_buf(),
                        reason: "Prophesee .dat files are not read (RAW EVT 2.0 and EVT 3.0 are)".into(),
                    });
                }
                _ => {}
            }
        }
    }
    if head.starts_with(HDF5_MAGIC) {
        return Err(IoError::UnknownFormat {
            file: path.to_path_buf(),
            reason: "a plain HDF5 file without the 512-byte MATLAB user block (not MAT v7.3)".into(),
        });
    }
    let printable = head.iter().take(256).all(|&b| b == b'\n' || b == b'\r' || b == b'\t' || (0x20..0x7f).contains(&b));
    if printable && !head.is_empty() {
        return Ok(InFormat::Text);
    }
    Err(IoError::UnknownFormat { file: path.to_path_buf(), reason: "unrecognised first bytes".into() })
}

/// Reads a recording: MAT v5/v7 (Level 5) or v7.3 (HDF5) holding the `davis`
/// struct or top-level `x`, `y`, `p`, `t`; AEDAT4; Prophesee RAW (EVT 2.0, EVT 3.0); or text `t x y p` / CSV.
/// The format comes from `opts.format`, else the magic bytes, else the
/// extension. Time unit, coordinate base, polarity encoding and resolution are
/// detected (or taken from `opts`) and reported with their reasons.
pub fn read_recording(path: &Path, opts: &ReadOptions) -> Result<Loaded, IoError> {
    let mut f = File::open(path).map_err(|e| io_err(path, e))?;
    let mut head = Vec::with_capacity(1024);
    (&mut f).take(1024).read_to_end(&mut head).map_err(|e| io_err(path, e))?;
    let format = match opts.format {
        Some(fmt) => fmt,
        None => sniff(&head, path)?,
    };
    tracing::info!(file = %path.display(), %format, "reading recording");
    if format == InFormat::MatV73 {
        drop(f);
        check_v73_header(&head, path)?;
        let src = V73Source::open(path)?;
        let header = header_text(&head);
        return read_mat(
            Box::new(src),
            path,
            opts,
            InFormat::MatV73,
            "MAT v7.3 (HDF5 behind a 512-byte user block)".into(),
            header,
        );
    }
    let mut bytes = head;
    f.read_to_end(&mut bytes).map_err(|e| io_err(path, e))?;
    read_bytes_as(bytes, path, opts, format)
}

/// Reads a recording held in memory (`name` is used in messages and for the
/// extension fallback). Same behaviour as [`read_recording`].
pub fn read_recording_bytes(bytes: Vec<u8>, name: &Path, opts: &ReadOptions) -> Result<Loaded, IoError> {
    let format = match opts.format {
        Some(fmt) => fmt,
        None => sniff(&bytes[..bytes.len().min(1024)], name)?,
    };
    read_bytes_as(bytes, name, opts, format)
}

fn read_bytes_as(bytes: Vec<u8>, path: &Path, opts: &ReadOptions, format: InFormat) -> Result<Loaded, IoError> {
    match format {
        InFormat::MatV5 => {
            let mat = parse_v5(&bytes, path)?;
            drop(bytes);
            let order = match mat.endian {
                Endian::Little => "little endian",
                Endian::Big => "big endian",
            };
            let version = if mat.compressed {
                format!("MAT v7 (Level 5 with compressed variables, {order})")
            } else {
                format!("MAT v5 (Level 5, uncompressed, {order})")
            };
            let header = mat.header.clone();
            read_mat(Box::new(V5Source { mat }), path, opts, InFormat::MatV5, version, header)
        }
        InFormat::MatV73 => {
            check_v73_header(&bytes, path)?;
            let header = header_text(&bytes);
            let src = V73Source::from_bytes(bytes, path)?;
            read_mat(
                Box::new(src),
                path,
                opts,
                InFormat::MatV73,
                "MAT v7.3 (HDF5 behind a 512-byte user block)".into(),
                header,
            )
        }
        InFormat::Aedat4 => {
            let (recording, report) = read_aedat4(&bytes, path, opts)?;
            Ok(Loaded { recording, report })
        }
        InFormat::Text => {
            let (recording, report) = read_text(&bytes, path, opts)?;
            Ok(Loaded { recording, report })
        }
        InFormat::Evt2 | InFormat::Evt3 => {
            let (recording, report) = read_evt(&bytes, path, opts)?;
            Ok(Loaded { recording, report })
        }
    }
}

fn check_v73_header(head: &[u8], path: &Path) -> Result<(), IoError> {
    if head.len() < 520 || &head[512..520] != HDF5_MAGIC {
        return Err(IoError::NotMat {
            file: path.to_path_buf(),
            reason: "the header announces v7.3 but no HDF5 signature follows the 512-byte user block".into(),
        });
    }
    Ok(())
}

fn read_mat(
    mut src: Box<dyn Source>,
    path: &Path,
    opts: &ReadOptions,
    format: InFormat,
    version: String,
    header: String,
) -> Result<Loaded, IoError> {
    let layout = locate(src.as_ref(), path)?;
    let mut report = ReadReport::new(format, version, Some(header), layout.kind.to_string());
    report.notes.extend(layout.notes.iter().cloned());
    let mut len = None;
    let mut lengths = Vec::new();
    let mut classes: Vec<String> = Vec::new();
    for p in [&layout.x, &layout.y, &layout.p, &layout.t] {
        let parts: Vec<&str> = p.iter().map(String::as_str).collect();
        let Some(Node::Numeric { class, stored, len: n, .. }) = src.node(&parts)? else {
            unreachable!("locate checked the field is numeric")
        };
        report.fields.push(FieldReport {
            name: dotted(p),
            class: class.name().into(),
            stored: stored.name().into(),
            count: n,
        });
        classes.push(class.name().into());
        lengths.push((dotted(p), n));
        len.get_or_insert(n);
    }
    if lengths.iter().any(|(_, n)| Some(*n) != len) {
        return Err(IoError::LengthMismatch { file: path.to_path_buf(), lengths });
    }
    let mut take_opt =
        |p: &Option<Vec<String>>, report: &mut ReadReport| -> Result<Option<(String, NumericArray)>, IoError> {
            let Some(p) = p else { return Ok(None) };
            let parts: Vec<&str> = p.iter().map(String::as_str).collect();
            let a = src.take(&parts, Vec::new())?;
            report.fields.push(FieldReport {
                name: dotted(p),
                class: a.class.name().into(),
                stored: a.stored.name().into(),
                count: a.data.len(),
            });
            Ok(Some((dotted(p), a)))
        };
    let size = take_opt(&layout.size, &mut report)?;
    let aps_t = take_opt(&layout.aps_t, &mut report)?;
    let spec = Spec {
        file: path,
        names: [dotted(&layout.x), dotted(&layout.y), dotted(&layout.p), dotted(&layout.t)],
        classes: [classes[0].clone(), classes[1].clone(), classes[2].clone(), classes[3].clone()],
        len: len.unwrap_or(0),
        default_base: (CoordinateBase::One, "MATLAB indexes pixels from 1, so 1-based is assumed for MAT files"),
        size,
        aps_t,
        time_unit: None,
    };
    let paths = [layout.x.clone(), layout.y.clone(), layout.p.clone(), layout.t.clone()];
    let mut fetch = |c: Col, spare: Vec<f64>| {
        let p = &paths[match c {
            Col::X => 0,
            Col::Y => 1,
            Col::P => 2,
            Col::T => 3,
        }];
        let parts: Vec<&str> = p.iter().map(String::as_str).collect();
        tracing::info!(field = %dotted(p), "decoding");
        src.take(&parts, spare)
    };
    let recording = assemble(spec, &mut fetch, opts, &mut report)?;
    tracing::info!(events = report.events, aps = report.aps_frames, "recording read");
    Ok(Loaded { recording, report })
}

/// Output formats of [`write_recording`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutFormat {
    /// MAT Level 5, uncompressed (`save -v6`).
    MatV5,
    /// MAT Level 5 with compressed variables (`save -v7`, MATLAB's default).
    MatV7,
    /// MAT v7.3 (HDF5), contiguous uncompressed datasets (HDF5 1.8 format, loadable by every MATLAB release).
    MatV73,
    /// MAT v7.3 (HDF5) with deflate-compressed chunked datasets (HDF5 1.10 format, MATLAB R2021b or later).
    MatV73Deflate,
    /// RPG text: `t x y p` lines, t in seconds.
    Text,
    /// CSV with a `t,x,y,p` header, t in seconds.
    Csv,
}

impl OutFormat {
    /// The format for a file name: `.mat` -> [`OutFormat::MatV7`] (compressed Level 5),
    /// `.txt` -> [`OutFormat::Text`], `.csv` -> [`OutFormat::Csv`].
    pub fn from_path(path: &Path) -> Result<Self, IoError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("mat") => Ok(Self::MatV7),
            Some("txt") => Ok(Self::Text),
            Some("csv") => Ok(Self::Csv),
            other => Err(IoError::Write {
                file: path.to_path_buf(),
                format: other.map(|e| format!(".{e}")).unwrap_or_else(|| "a file without extension".into()),
                reason: "writable formats are .mat (MAT v5/v7/v7.3), .txt (t x y p) and .csv".into(),
            }),
        }
    }

    /// The MAT format for a `--mat-version` value: `5`, `7`, `7.3` or `7.3-deflate`.
    pub fn mat_version(v: &str) -> Result<Self, String> {
        match v {
            "5" | "6" | "v5" | "v6" => Ok(Self::MatV5),
            "7" | "v7" => Ok(Self::MatV7),
            "7.3" | "v7.3" => Ok(Self::MatV73),
            "7.3-deflate" | "7.3z" => Ok(Self::MatV73Deflate),
            _ => Err(format!("unknown MAT version `{v}`: expected 5, 7, 7.3 or 7.3-deflate")),
        }
    }

    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::MatV5 => "MAT v5",
            Self::MatV7 => "MAT v7",
            Self::MatV73 => "MAT v7.3",
            Self::MatV73Deflate => "MAT v7.3 (deflate)",
            Self::Text => "text t x y p",
            Self::Csv => "CSV",
        }
    }
}

/// The `davis` struct of a recording, laid out as DVSMOTION20 (MATLAB) has it:
/// `davis.dvs.{x,y,p,t}` as double column vectors with 1-based x, y (MATLAB
/// indexing), p in {0, 1} (1 = ON), t in seconds; `davis.aps.t` in the same
/// unit; `davis.size = [height width]`. When some timestamp would not come back
/// exactly from double seconds, or all of them are whole seconds (which a reader
/// could not tell from microseconds), t and aps.t are written as int64
/// microseconds instead.
pub fn davis_struct(rec: &Recording) -> MatValue {
    let ev = rec.events();
    let n = ev.len();
    let col = |v: Vec<f64>| {
        MatValue::Numeric(NumericArray {
            class: MatClass::Double,
            stored: StoredType::Double,
            dims: vec![v.len(), 1],
            data: NumericData::F64(v),
        })
    };
    let seconds_ok = |ts: &mut dyn Iterator<Item = i64>| {
        let mut any_frac = false;
        for t in ts {
            let s = t as f64 / 1e6;
            if (s * 1e6).round() as i64 != t {
                return false;
            }
            any_frac |= s.fract() != 0.0;
        }
        any_frac
    };
    let all_zero = ev.iter().all(|e| e.t == 0) && rec.aps_timestamps().iter().all(|&t| t == 0);
    let as_seconds = all_zero || seconds_ok(&mut ev.iter().map(|e| e.t).chain(rec.aps_timestamps().iter().copied()));
    let times = |ts: Vec<i64>| {
        if as_seconds {
            col(ts.into_iter().map(|t| t as f64 / 1e6).collect())
        } else {
            MatValue::Numeric(NumericArray {
                class: MatClass::Int64,
                stored: StoredType::Int64,
                dims: vec![ts.len(), 1],
                data: NumericData::I64(ts),
            })
        }
    };
    let st = |names: &[&str], vals: Vec<MatValue>| {
        MatValue::Struct(StructArray {
            dims: vec![1, 1],
            field_names: names.iter().map(|s| s.to_string()).collect(),
            elements: vec![vals],
        })
    };
    let mut x = Vec::with_capacity(n);
    let mut y = Vec::with_capacity(n);
    let mut p = Vec::with_capacity(n);
    for e in ev {
        x.push(f64::from(e.x) + 1.0);
        y.push(f64::from(e.y) + 1.0);
        p.push(if e.p { 1.0 } else { 0.0 });
    }
    let dvs = st(&["x", "y", "p", "t"], vec![col(x), col(y), col(p), times(ev.iter().map(|e| e.t).collect())]);
    let aps = st(&["t"], vec![times(rec.aps_timestamps().to_vec())]);
    let r = rec.resolution();
    let size = MatValue::Numeric(NumericArray {
        class: MatClass::Double,
        stored: StoredType::Double,
        dims: vec![1, 2],
        data: NumericData::F64(vec![f64::from(r.height), f64::from(r.width)]),
    });
    st(&["dvs", "aps", "size"], vec![dvs, aps, size])
}

/// Writes a recording atomically (temporary file, then rename) in `format`:
/// the `davis` struct for the MAT formats (see [`davis_struct`]), lines for text.
pub fn write_recording(path: &Path, rec: &Recording, format: OutFormat) -> Result<(), IoError> {
    stage_recording(path, rec, format)?.commit().map_err(|e| IoError::Write {
        file: path.to_path_buf(),
        format: format.name().into(),
        reason: e.to_string(),
    })
}

/// [`write_recording`] up to the rename ([`crate::stage_write`]): the complete file, which
/// appears at `path` on [`crate::Staged::commit`] (with the other outputs of a command).
pub fn stage_recording(path: &Path, rec: &Recording, format: OutFormat) -> Result<crate::Staged, IoError> {
    tracing::info!(file = %path.display(), format = format.name(), events = rec.events().len(), "writing recording");
    let res = match format {
        OutFormat::MatV5 | OutFormat::MatV7 | OutFormat::MatV73 | OutFormat::MatV73Deflate => {
            let vars = vec![("davis".to_string(), davis_struct(rec))];
            crate::stage_write(path, |w| match format {
                OutFormat::MatV5 => write_v5(w, &vars, &V5Options { compress: false, ..V5Options::default() }),
                OutFormat::MatV7 => write_v5(w, &vars, &V5Options::default()),
                OutFormat::MatV73 => write_v73(w, &vars, &V73Options::default()),
                _ => write_v73(w, &vars, &V73Options { deflate: Some(4), ..V73Options::default() }),
            })
        }
        OutFormat::Text | OutFormat::Csv => {
            if !rec.aps_timestamps().is_empty() {
                tracing::warn!(
                    frames = rec.aps_timestamps().len(),
                    "text output holds no APS frame timestamps; they are dropped"
                );
            }
            crate::stage_write(path, |w| write_text(w, rec, format == OutFormat::Csv))
        }
    };
    res.map_err(|e| IoError::Write { file: path.to_path_buf(), format: format.name().into(), reason: e.to_string() })
}
