//! MAT v7.3: an HDF5 file behind a 512-byte user block whose first 128 bytes
//! are a MAT header (text, version word 0x0200, `IM`). Structs are HDF5
//! groups with `MATLAB_class = "struct"` (and a `MATLAB_fields` attribute),
//! arrays are datasets with `MATLAB_class` naming their class; HDF5 stores the
//! transposed MATLAB shape, so a MATLAB N x 1 column is an HDF5 dataset of
//! shape 1 x N. Empty arrays carry `MATLAB_empty = 1`.
//!
//! Reading uses hdf5-pure (pure Rust) in streaming mode: metadata and data are
//! fetched on demand, never the whole file at once, so loading a recording
//! costs little more than the decoded arrays.

use std::io::Write;
use std::path::{Path, PathBuf};

use hdf5_pure::mat::{Compression, MatBuilder, Options};
use hdf5_pure::{AttrValue, DType, Datatype, DatatypeByteOrder, Layout};

use super::{MatClass, MatValue, NumericArray, NumericData, StoredType};
use crate::IoError;
use crate::davis::{Node, Source};

/// Options of the v7.3 writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct V73Options {
    /// Deflate level (1-9) for chunked, compressed datasets (as MATLAB's `save -v7.3` does by
    /// default); `None` writes contiguous, uncompressed datasets. Compression needs the HDF5 1.10
    /// file format, which MATLAB releases before R2021b cannot open; uncompressed files use the
    /// HDF5 1.8 format every MATLAB release reads.
    pub deflate: Option<u8>,
    /// Deflate arrays of any length, also those of [`DEFLATE_BAD_LENGTHS`] elements, which
    /// libhdf5 2.0 then cannot open (hdf5-pure, and so evtrack, reads them): for tests and
    /// benchmarks of readers of compressed files. Off by default (see [`write_v73`]).
    pub deflate_any_length: bool,
}

/// The header text written into the user block (MATLAB writes
/// `MATLAB 7.3 MAT-file, Platform: ..., Created on: ... HDF5 schema 1.00 .`).
pub const V73_HEADER_TEXT: &str = "MATLAB 7.3 MAT-file, Platform: evtrack-io, Created by: evtrack HDF5 schema 1.00 .";

/// Writes top-level variables as a MAT v7.3 file to `w`. Supported values:
/// numeric and logical arrays, char arrays and 1x1 structs of those.
///
/// Deflate is left out (with a warning) when an array holds [`DEFLATE_BAD_LENGTHS`] elements:
/// hdf5-pure 0.47 writes each compressed array as one chunk, and the size of a chunk of 65,536
/// to 16,777,215 elements in 4 bytes where libhdf5 2.0 (h5py 3.16, the reference code's reader)
/// requires the 3 the size needs, and refuses the dataset. hdf5-pure's MAT writer offers no
/// smaller chunks, so those files are written uncompressed, which every reader opens.
pub fn write_v73<W: Write>(w: W, vars: &[(String, MatValue)], opts: &V73Options) -> std::io::Result<()> {
    let mut options = Options::default();
    let bad =
        vars.iter().filter(|_| !opts.deflate_any_length).find_map(|(name, v)| bad_length_in(v).map(|n| (name, n)));
    if let (Some(_), Some((name, n))) = (opts.deflate, bad) {
        tracing::warn!(
            "MAT v7.3 written without deflate: `{name}` holds an array of {n} elements, and a compressed array of \
             65,536 to 16,777,215 elements would be unreadable by libhdf5 2.0 (h5py) as hdf5-pure 0.47 writes it"
        );
    }
    if let (Some(level), None) = (opts.deflate, bad) {
        options.compression = Compression::Deflate { level: level.clamp(1, 9), shuffle: true };
        options.libver = hdf5_pure::LibVer::V110;
    }
    let mut mb = MatBuilder::new(options);
    for (name, v) in vars {
        write_value(&mut mb, name, v).map_err(std::io::Error::other)?;
    }
    let mut w = HeaderPatch { inner: w, written: 0 };
    mb.finish_to(&mut w).map_err(std::io::Error::other)?;
    Ok(())
}

/// Element counts of a compressed array that hdf5-pure 0.47 writes in a form libhdf5 2.0 refuses
/// (see [`write_v73`]).
pub const DEFLATE_BAD_LENGTHS: std::ops::RangeInclusive<usize> = 0x1_0000..=0xFF_FFFF;

/// The element count of an array in `v` (structs searched through) within
/// [`DEFLATE_BAD_LENGTHS`], if there is one.
fn bad_length_in(v: &MatValue) -> Option<usize> {
    match v {
        MatValue::Numeric(a) => Some(a.dims.iter().product()).filter(|n| DEFLATE_BAD_LENGTHS.contains(n)),
        MatValue::Char { text, .. } => Some(text.chars().count()).filter(|n| DEFLATE_BAD_LENGTHS.contains(n)),
        MatValue::Struct(s) => s.elements.iter().flatten().find_map(bad_length_in),
        _ => None,
    }
}

/// Replaces the description text of the user block (bytes 0..116) with
/// [`V73_HEADER_TEXT`] as the file streams out; the version word and endian
/// indicator that follow are kept.
struct HeaderPatch<W> {
    inner: W,
    written: usize,
}

impl<W: Write> Write for HeaderPatch<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.written >= 116 {
            let n = self.inner.write(buf)?;
            self.written += n;
            return Ok(n);
        }
        let mut text = [b' '; 116];
        let t = V73_HEADER_TEXT.as_bytes();
        text[..t.len()].copy_from_slice(t);
        let take = buf.len().min(116 - self.written);
        let mut head = buf[..take].to_vec();
        head.copy_from_slice(&text[self.written..self.written + take]);
        self.inner.write_all(&head)?;
        self.written += take;
        Ok(take)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

fn write_value(mb: &mut MatBuilder, name: &str, v: &MatValue) -> Result<(), String> {
    let e = |e: hdf5_pure::mat::MatError| format!("`{name}`: {e}");
    match v {
        MatValue::Numeric(a) => {
            let dims = &a.dims;
            match (&a.data, a.class) {
                (NumericData::F64(d), MatClass::Single) => {
                    let f: Vec<f32> = d.iter().map(|&x| x as f32).collect();
                    mb.write_f32(name, dims, &f).map_err(e)?;
                }
                (NumericData::F64(d), _) => {
                    mb.write_f64(name, dims, d).map_err(e)?;
                }
                (NumericData::I64(d), class) => write_int(mb, name, class, dims, d).map_err(e)?,
                (NumericData::U64(d), _) => {
                    mb.write_u64(name, dims, d).map_err(e)?;
                }
            }
        }
        MatValue::Char { text, .. } => {
            mb.write_char(name, text).map_err(e)?;
        }
        MatValue::Struct(s) => {
            if s.elements.len() != 1 {
                return Err(format!(
                    "`{name}`: only 1x1 structs can be written, this one has {} elements",
                    s.elements.len()
                ));
            }
            mb.struct_(name, |sw| {
                for (f, fv) in s.field_names.iter().zip(&s.elements[0]) {
                    write_value(sw.builder(), f, fv).map_err(hdf5_pure::mat::MatError::Custom)?;
                }
                Ok(())
            })
            .map_err(e)?;
        }
        MatValue::Cell { .. } | MatValue::Unsupported { .. } => {
            return Err(format!("`{name}`: {} values cannot be written", v.class_name()));
        }
    }
    Ok(())
}

fn write_int(
    mb: &mut MatBuilder,
    name: &str,
    class: MatClass,
    dims: &[usize],
    d: &[i64],
) -> Result<(), hdf5_pure::mat::MatError> {
    macro_rules! w {
        ($t:ty, $m:ident) => {{
            let v: Vec<$t> = d.iter().map(|&x| x as $t).collect();
            mb.$m(name, dims, &v)?;
        }};
    }
    match class {
        MatClass::Int8 => w!(i8, write_i8),
        MatClass::Uint8 => w!(u8, write_u8),
        MatClass::Int16 => w!(i16, write_i16),
        MatClass::Uint16 => w!(u16, write_u16),
        MatClass::Int32 => w!(i32, write_i32),
        MatClass::Uint32 => w!(u32, write_u32),
        MatClass::Uint64 => w!(u64, write_u64),
        MatClass::Logical => {
            let v: Vec<u8> = d.iter().map(|&x| u8::from(x != 0)).collect();
            mb.write_logical(name, dims, &v)?;
        }
        _ => {
            mb.write_i64(name, dims, d)?;
        }
    }
    Ok(())
}

/// A MAT v7.3 file opened for reading.
pub(crate) struct V73Source {
    file: hdf5_pure::File,
    path: PathBuf,
    /// Whether `path` is the file on disk (datasets are then read straight from it, block by block).
    on_disk: bool,
}

impl V73Source {
    /// Opens `path` (streaming: nothing but metadata is read yet).
    pub(crate) fn open(path: &Path) -> Result<Self, IoError> {
        let file = guard(path, || hdf5_pure::File::open_streaming(path))?;
        Ok(Self { file, path: path.to_path_buf(), on_disk: true })
    }

    /// Opens a v7.3 file held in memory (`bytes` is the whole file, user block included).
    pub(crate) fn from_bytes(bytes: Vec<u8>, path: &Path) -> Result<Self, IoError> {
        let file = guard(path, || hdf5_pure::File::from_bytes(bytes))?;
        Ok(Self { file, path: path.to_path_buf(), on_disk: false })
    }

    fn err(&self, e: impl std::fmt::Display) -> IoError {
        IoError::Hdf5 { file: self.path.clone(), message: e.to_string() }
    }

    fn class_of(&self, attrs: &std::collections::HashMap<String, AttrValue>) -> Option<String> {
        attrs.get("MATLAB_class").and_then(AttrValue::as_str).map(str::to_string)
    }

    fn members(&self, g: &hdf5_pure::Group) -> Result<Vec<String>, IoError> {
        let mut names = guard(&self.path, || g.groups())?;
        names.extend(guard(&self.path, || g.datasets())?);
        names.retain(|n| !n.starts_with('#'));
        // Keep MATLAB's field order when the group says it.
        if let Ok(attrs) = g.attrs()
            && let Some(order) = attrs.get("MATLAB_fields").and_then(AttrValue::as_strings)
        {
            let mut ordered: Vec<String> = order.iter().filter(|f| names.contains(f)).cloned().collect();
            ordered.extend(names.iter().filter(|n| !order.contains(n)).cloned());
            return Ok(ordered);
        }
        names.sort();
        Ok(names)
    }
}

const FILTER_DEFLATE: u16 = 1;
const FILTER_SHUFFLE: u16 = 2;
/// Bytes read per block from a contiguous dataset.
const BLOCK: usize = 1 << 20;
/// Bytes of the blocks a shuffled chunk is gathered into before decoding (in the first-level
/// cache).
const UNSHUFFLE_BLOCK: usize = 16 << 10;

impl V73Source {
    /// Reads a numeric dataset straight from the file, block by block (contiguous) or chunk by
    /// chunk (deflate and shuffle filters), decoding into the output as it goes, so no second
    /// copy of the whole dataset is ever held. `None` for layouts this path does not handle
    /// (the caller then uses hdf5-pure's reader).
    /// `spare` (empty) is decoded into when the values are `f64` and it has room for them.
    fn direct(
        &self,
        ds: &hdf5_pure::Dataset,
        stored: StoredType,
        class: MatClass,
        len: usize,
        spare: Vec<f64>,
    ) -> Result<Option<NumericData>, IoError> {
        use std::io::{Read, Seek, SeekFrom};
        if !self.on_disk {
            return Ok(None);
        }
        let big = match guard(&self.path, || ds.datatype())? {
            Datatype::FixedPoint { byte_order, .. } | Datatype::FloatingPoint { byte_order, .. } => match byte_order {
                DatatypeByteOrder::LittleEndian => false,
                DatatypeByteOrder::BigEndian => true,
                _ => return Ok(None),
            },
            _ => return Ok(None),
        };
        let esz = stored.size();
        let file_len = self.file.file_size();
        let io = |e: std::io::Error| IoError::Io { file: self.path.clone(), source: e };
        // (straight into the output, block by block; an error names the value's index in the
        // whole dataset)
        let dec = |bytes: &[u8], out: &mut NumericData| {
            super::v5read::decode_into(stored, class, bytes, big, out)
                .map_err(|(i, why)| self.err(format!("value {i}: {why}")))
        };
        let mut out = match NumericData::decoded_kind(stored, class, 0) {
            NumericData::F64(_) if spare.is_empty() && spare.capacity() >= len => NumericData::F64(spare),
            _ => NumericData::decoded_kind(stored, class, len),
        };
        let filters = ds.filters();
        match guard(&self.path, || ds.layout())? {
            Layout::Contiguous { address: Some(addr), size } if filters.is_empty() => {
                let bytes = len as u64 * esz as u64;
                if size < bytes || addr.saturating_add(bytes) > file_len {
                    return Ok(None);
                }
                let mut f = std::fs::File::open(&self.path).map_err(io)?;
                f.seek(SeekFrom::Start(addr)).map_err(io)?;
                let block = BLOCK / esz * esz;
                let mut buf = vec![0u8; block];
                let mut left = bytes as usize;
                while left > 0 {
                    let n = left.min(block);
                    f.read_exact(&mut buf[..n]).map_err(io)?;
                    dec(&buf[..n], &mut out)?;
                    left -= n;
                }
            }
            Layout::Chunked { chunk_shape, .. } => {
                let shuffle = match filters.as_slice() {
                    [] | [FILTER_DEFLATE] => false,
                    [FILTER_SHUFFLE, FILTER_DEFLATE] => true,
                    _ => return Ok(None),
                };
                let deflate = !filters.is_empty();
                let shape = guard(&self.path, || ds.shape())?;
                // Only vectors (one dimension above 1), as MATLAB stores columns and rows.
                let long: Vec<usize> = (0..shape.len()).filter(|&k| shape[k] > 1).collect();
                let axis = match long.as_slice() {
                    [k] => *k,
                    _ => return Ok(None),
                };
                if chunk_shape.len() != shape.len() || chunk_shape.iter().enumerate().any(|(k, &c)| k != axis && c != 1)
                {
                    return Ok(None);
                }
                let clen = chunk_shape[axis] as usize;
                let mut chunks = guard(&self.path, || ds.chunks())?;
                chunks.sort_by_key(|c| c.offset.get(axis).copied().unwrap_or(0));
                let mut f = std::fs::File::open(&self.path).map_err(io)?;
                let mut raw = Vec::new();
                let mut done = 0usize;
                for c in &chunks {
                    let start = c.offset.get(axis).copied().unwrap_or(u64::MAX);
                    if start != done as u64 || c.filter_mask != 0 || c.address.saturating_add(c.storage_size) > file_len
                    {
                        return Ok(None);
                    }
                    raw.resize(c.storage_size as usize, 0);
                    f.seek(SeekFrom::Start(c.address)).map_err(io)?;
                    f.read_exact(&mut raw).map_err(io)?;
                    let full = clen * esz;
                    let data = if deflate {
                        let mut d = Vec::with_capacity(full);
                        flate2::read::ZlibDecoder::new(&raw[..])
                            .take(full as u64)
                            .read_to_end(&mut d)
                            .map_err(|e| self.err(format!("chunk at byte {}: {e}", c.address)))?;
                        d
                    } else {
                        std::mem::take(&mut raw)
                    };
                    let n = clen.min(len - done);
                    if data.len() < n * esz {
                        return Err(self.err(format!(
                            "chunk at byte {} holds {} bytes, needs {}",
                            c.address,
                            data.len(),
                            n * esz
                        )));
                    }
                    if shuffle {
                        // Gather small blocks of elements from the byte planes (no unshuffled copy
                        // of the chunk): each plane's run of the block read in order and spread
                        // over the block's elements, which stay in cache (byte by byte across
                        // the planes, element after element, the gather was a third of a
                        // deflated file's reading)
                        let planes = data.len() / esz;
                        let step = (UNSHUFFLE_BLOCK / esz).max(1);
                        let mut tmp = vec![0u8; step * esz];
                        for i0 in (0..n).step_by(step) {
                            let m = step.min(n - i0);
                            let block = &mut tmp[..m * esz];
                            for j in 0..esz {
                                let plane = &data[j * planes + i0..j * planes + i0 + m];
                                for (e, &b) in block.chunks_exact_mut(esz).zip(plane) {
                                    e[j] = b;
                                }
                            }
                            dec(block, &mut out)?;
                        }
                    } else {
                        dec(&data[..n * esz], &mut out)?;
                    }
                    done += n;
                    if done == len {
                        break;
                    }
                }
                if done != len {
                    return Ok(None);
                }
            }
            _ => return Ok(None),
        }
        Ok(Some(out))
    }
}

/// Runs an hdf5-pure call, turning its errors and (defensively) any panic in
/// the decoder into an [`IoError::Hdf5`].
fn guard<T>(path: &Path, f: impl FnOnce() -> Result<T, hdf5_pure::Error>) -> Result<T, IoError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(IoError::Hdf5 { file: path.to_path_buf(), message: e.to_string() }),
        Err(_) => {
            Err(IoError::Hdf5 { file: path.to_path_buf(), message: "the HDF5 decoder failed on malformed data".into() })
        }
    }
}

fn stored_of(dt: &DType) -> Option<StoredType> {
    Some(match dt {
        DType::F32 => StoredType::Single,
        DType::F64 => StoredType::Double,
        DType::I8 => StoredType::Int8,
        DType::I16 => StoredType::Int16,
        DType::I32 => StoredType::Int32,
        DType::I64 => StoredType::Int64,
        DType::U8 => StoredType::Uint8,
        DType::U16 => StoredType::Uint16,
        DType::U32 => StoredType::Uint32,
        DType::U64 => StoredType::Uint64,
        _ => return None,
    })
}

fn class_from_stored(s: StoredType) -> MatClass {
    match s {
        StoredType::Int8 => MatClass::Int8,
        StoredType::Uint8 => MatClass::Uint8,
        StoredType::Int16 => MatClass::Int16,
        StoredType::Uint16 => MatClass::Uint16,
        StoredType::Int32 => MatClass::Int32,
        StoredType::Uint32 => MatClass::Uint32,
        StoredType::Int64 => MatClass::Int64,
        StoredType::Uint64 => MatClass::Uint64,
        StoredType::Single => MatClass::Single,
        _ => MatClass::Double,
    }
}

impl Source for V73Source {
    fn node(&self, path: &[&str]) -> Result<Option<Node>, IoError> {
        let p = if path.is_empty() { "/".to_string() } else { path.join("/") };
        if path.is_empty() {
            let root = self.file.root();
            return Ok(Some(Node::Struct { fields: self.members(&root)? }));
        }
        if let Ok(g) = self.file.group(&p) {
            let attrs = guard(&self.path, || g.attrs())?;
            return Ok(Some(match self.class_of(&attrs).as_deref() {
                None | Some("struct") => Node::Struct { fields: self.members(&g)? },
                Some(other) => Node::Other { class: other.to_string() },
            }));
        }
        let Ok(ds) = self.file.dataset(&p) else { return Ok(None) };
        let attrs = guard(&self.path, || ds.attrs())?;
        let class_name = self.class_of(&attrs);
        let dtype = guard(&self.path, || ds.dtype())?;
        let shape = guard(&self.path, || ds.shape())?;
        let Some(stored) = stored_of(&dtype) else {
            // Name the storage too: `MATLAB_class = "double"` over half floats would otherwise
            // read as "has class double, expected ... double".
            let class = match class_name {
                Some(c) => format!("{c} stored as HDF5 {dtype}, which MATLAB does not write"),
                None => format!("HDF5 {dtype}"),
            };
            return Ok(Some(Node::Other { class }));
        };
        let class = match class_name.as_deref() {
            None => class_from_stored(stored),
            Some(c) => match MatClass::from_name(c) {
                Some(cls) if cls.is_numeric() => cls,
                _ => return Ok(Some(Node::Other { class: c.to_string() })),
            },
        };
        let empty = attrs.get("MATLAB_empty").and_then(AttrValue::as_i64).is_some_and(|v| v != 0);
        let mut dims: Vec<usize> = shape.iter().rev().map(|&d| d as usize).collect();
        if empty {
            dims = vec![0, 0];
        }
        let len = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).unwrap_or(usize::MAX);
        Ok(Some(Node::Numeric { class, stored, dims, len }))
    }

    fn take(&mut self, path: &[&str], spare: Vec<f64>) -> Result<NumericArray, IoError> {
        let Some(Node::Numeric { class, stored, dims, len }) = self.node(path)? else {
            return Err(self.err(format!("`{}` is not a numeric dataset", path.join("."))));
        };
        if len == 0 {
            let data = if class.is_float() { NumericData::F64(Vec::new()) } else { NumericData::I64(Vec::new()) };
            return Ok(NumericArray { class, stored, dims, data });
        }
        let p = path.join("/");
        let ds = self.file.dataset(&p).map_err(|e| self.err(e))?;
        // Bound the allocation by what the file can hold (uncompressed data never exceeds
        // the file; compressed data is bounded by deflate's ratio).
        let size = self.file.file_size();
        let limit = size.saturating_mul(1032) / stored.size() as u64 + 16;
        if len as u64 > limit {
            return Err(IoError::AbsurdSize {
                file: self.path.clone(),
                what: format!("length of `{}`", path.join(".")),
                size: len as u64,
                limit,
            });
        }
        let data = if let Some(d) = self.direct(&ds, stored, class, len, spare)? {
            d
        } else if class.is_float() {
            NumericData::F64(guard(&self.path, || ds.read_f64())?)
        } else if stored == StoredType::Uint64 {
            NumericData::U64(guard(&self.path, || ds.read_u64())?)
        } else {
            NumericData::I64(guard(&self.path, || ds.read_i64())?)
        };
        if data.len() != len {
            return Err(self.err(format!("`{}` decoded {} values, its shape says {len}", path.join("."), data.len())));
        }
        Ok(NumericArray { class, stored, dims, data })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mat::{MatValue, StructArray};

    /// A file of one struct `s` holding `v`, `n` doubles, deflated at any length.
    fn file(deflate: Option<u8>, n: usize) -> (tempfile::TempDir, PathBuf, Vec<f64>) {
        file_with(&V73Options { deflate, deflate_any_length: true }, n)
    }

    fn file_with(opts: &V73Options, n: usize) -> (tempfile::TempDir, PathBuf, Vec<f64>) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.mat");
        let v: Vec<f64> = (0..n).map(|i| (i as f64) * 0.5 - 7.0).collect();
        let arr = MatValue::Numeric(NumericArray {
            class: MatClass::Double,
            stored: StoredType::Double,
            dims: vec![n, 1],
            data: NumericData::F64(v.clone()),
        });
        let s = MatValue::Struct(StructArray {
            dims: vec![1, 1],
            field_names: vec!["v".into()],
            elements: vec![vec![arr]],
        });
        let mut out = Vec::new();
        write_v73(&mut out, &[("s".into(), s)], opts).unwrap();
        std::fs::write(&p, out).unwrap();
        (dir, p, v)
    }

    /// Deflate only where libhdf5 2.0 can open the result: arrays of 65,536 to 16,777,215
    /// elements are written uncompressed (hdf5-pure encodes their one chunk's size in a form
    /// libhdf5 2.0 refuses), shorter ones deflated; the values come back either way.
    #[test]
    fn deflate_is_left_out_where_libhdf5_would_refuse_the_file() {
        for (n, deflated) in [(65_535, true), (65_536, false), (300_000, false)] {
            let (_d, p, v) = file_with(&V73Options { deflate: Some(4), ..V73Options::default() }, n);
            let src = V73Source::open(&p).unwrap();
            let ds = src.file.dataset("s/v").unwrap();
            assert_eq!(!ds.filters().is_empty(), deflated, "{n} elements");
            assert_eq!(ds.read_f64().unwrap(), v, "{n} elements");
        }
    }

    /// Shuffled and deflated integer columns of 1, 2 and 4 bytes (the gather from the byte
    /// planes, blocks and a partial last one) decode as hdf5-pure reads them.
    #[test]
    fn direct_reads_shuffled_integer_columns_like_hdf5_pure() {
        let dir = tempfile::tempdir().unwrap();
        let n = 100_003usize;
        for (class, stored, modulo) in [
            (MatClass::Uint8, StoredType::Uint8, 251i64),
            (MatClass::Uint16, StoredType::Uint16, 65_521),
            (MatClass::Int32, StoredType::Int32, 1 << 30),
        ] {
            let v: Vec<i64> = (0..n as i64).map(|i| (i * 7919 + i * i) % modulo).collect();
            let arr =
                MatValue::Numeric(NumericArray { class, stored, dims: vec![n, 1], data: NumericData::I64(v.clone()) });
            let st = MatValue::Struct(StructArray {
                dims: vec![1, 1],
                field_names: vec!["v".into()],
                elements: vec![vec![arr]],
            });
            let p = dir.path().join(format!("{class}.mat"));
            let mut out = Vec::new();
            write_v73(&mut out, &[("s".into(), st)], &V73Options { deflate: Some(4), deflate_any_length: true })
                .unwrap();
            std::fs::write(&p, out).unwrap();
            let src = V73Source::open(&p).unwrap();
            let ds = src.file.dataset("s/v").unwrap();
            assert!(!ds.filters().is_empty(), "{class}: deflated");
            let direct = src.direct(&ds, stored, class, n, Vec::new()).unwrap();
            assert_eq!(direct, Some(NumericData::I64(v.clone())), "{class}: the direct path must apply");
            assert_eq!(ds.read_i64().unwrap(), v, "{class}: hdf5-pure");
        }
    }

    #[test]
    fn direct_reads_contiguous_and_deflated_datasets_like_hdf5_pure() {
        for deflate in [None, Some(4)] {
            let (_d, p, v) = file(deflate, 300_000);
            let src = V73Source::open(&p).unwrap();
            let ds = src.file.dataset("s/v").unwrap();
            let direct = src.direct(&ds, StoredType::Double, MatClass::Double, v.len(), Vec::new()).unwrap();
            assert_eq!(direct, Some(NumericData::F64(v.clone())), "deflate {deflate:?}: the direct path must apply");
            assert_eq!(ds.read_f64().unwrap(), v);
            // a spare buffer with room is decoded into (its allocation reused), one without is not
            let spare: Vec<f64> = Vec::with_capacity(v.len() + 5);
            let at = spare.as_ptr();
            let got = src.direct(&ds, StoredType::Double, MatClass::Double, v.len(), spare).unwrap();
            let Some(NumericData::F64(got)) = got else { panic!("the direct path must apply") };
            assert!(got == v && got.as_ptr() == at, "deflate {deflate:?}: decoded into the spare");
            let small: Vec<f64> = Vec::with_capacity(10);
            let at = small.as_ptr();
            let Some(NumericData::F64(got)) =
                src.direct(&ds, StoredType::Double, MatClass::Double, v.len(), small).unwrap()
            else {
                panic!("the direct path must apply")
            };
            assert!(got == v && got.as_ptr() != at);
        }
    }
}
