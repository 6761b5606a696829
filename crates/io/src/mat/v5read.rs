//! MAT Level 5 reader (MATLAB v5, v6 and v7 files; little and big endian).
//!
//! Layout (MathWorks, "MAT-File Format", Level 5): a 128-byte header, then data
//! elements. A data element is an 8-byte tag (`u32` type, `u32` byte count) and
//! its data padded to 8 bytes, or, in the *small* form, a 4-byte tag (`u16`
//! byte count in the high half, `u16` type in the low half) with up to 4 data
//! bytes packed into the same 8 bytes. Each variable is an `miMATRIX` element,
//! possibly wrapped in an `miCOMPRESSED` element (a zlib stream holding the
//! `miMATRIX` element; MATLAB v7). An `miMATRIX` holds the array flags (class,
//! complex/logical bits), the dimensions, the name, then the class's data: the
//! real part for numeric classes (stored in any integer or float type; MATLAB
//! compacts integer-valued doubles into the narrowest integer type), the
//! characters for `char`, the field-name length, the field names and one
//! nested `miMATRIX` per element and field for `struct`, one nested
//! `miMATRIX` per element for `cell`.
//!
//! Every length is checked against the bytes that remain before anything is
//! allocated, nesting is limited to [`MAX_DEPTH`] levels, and decompression is
//! bounded by the zlib format's maximal ratio.

use std::io::Read;
use std::path::Path;

use super::{
    Endian, HEADER_LEN, MatClass, MatFile, MatValue, MatVersion, NumericArray, NumericData, StoredType, StructArray,
    detect_version, header_text,
};
use crate::IoError;

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;

/// Deepest nesting of structs and cells accepted (a guard against crafted files).
pub const MAX_DEPTH: usize = 32;

/// zlib's deflate cannot expand data by more than about 1032:1.
const MAX_INFLATE_RATIO: u64 = 1032;

const FORMAT: &str = "MAT v5";

/// Parses a whole Level 5 MAT file held in memory. `file` only names the file
/// in errors. Variables the reader does not decode (sparse, complex, objects,
/// function handles) are kept as [`MatValue::Unsupported`].
pub fn parse_v5(bytes: &[u8], file: &Path) -> Result<MatFile, IoError> {
    let (version, endian) =
        detect_version(bytes).map_err(|reason| IoError::NotMat { file: file.to_path_buf(), reason })?;
    if version == MatVersion::V73 {
        return Err(IoError::NotMat {
            file: file.to_path_buf(),
            reason: "the header announces MAT v7.3 (HDF5), not a Level 5 file".into(),
        });
    }
    let mut out = MatFile { header: header_text(bytes), endian, compressed: false, variables: Vec::new() };
    let top = Parser { file, big: endian == Endian::Big, origin: String::new() };
    let mut pos = HEADER_LEN;
    while pos < bytes.len() {
        let rest = &bytes[pos..];
        if rest.len() < 8 {
            if rest.iter().all(|&b| b == 0) {
                break;
            }
            return Err(top.truncated("data element tag", pos as u64, 8, rest.len() as u64));
        }
        let e = top.element(bytes, pos, 0, false)?;
        match e.ty {
            MI_COMPRESSED => {
                out.compressed = true;
                let inner = top.inflate(e.data, pos as u64)?;
                let p =
                    Parser { file, big: top.big, origin: format!(" (in the compressed variable at file byte {pos})") };
                let mut ip = 0;
                while ip + 8 <= inner.len() {
                    let ie = p.element(&inner, ip, 0, true)?;
                    if ie.ty == MI_MATRIX {
                        let (name, v) = p.matrix(ie.data, ie.data_offset, 0)?;
                        push_var(&mut out.variables, name, v);
                    }
                    ip = ie.next;
                }
            }
            MI_MATRIX => {
                let (name, v) = top.matrix(e.data, e.data_offset, 0)?;
                push_var(&mut out.variables, name, v);
            }
            _ => {}
        }
        pos = e.next;
    }
    Ok(out)
}

fn push_var(vars: &mut Vec<(String, MatValue)>, name: String, v: MatValue) {
    // The subsystem data MATLAB appends is an unnamed uint8 array: not a variable.
    if !name.is_empty() && !vars.iter().any(|(n, _)| *n == name) {
        vars.push((name, v));
    }
}

struct Element<'a> {
    ty: u32,
    data: &'a [u8],
    /// Absolute offset (in the current stream) of `data`.
    data_offset: u64,
    /// Index (in the buffer the element was read from) of the next element.
    next: usize,
}

struct Parser<'p> {
    file: &'p Path,
    big: bool,
    /// Appended to error messages: where the current stream lives.
    origin: String,
}

impl Parser<'_> {
    fn truncated(&self, what: &str, offset: u64, needed: u64, available: u64) -> IoError {
        IoError::Truncated {
            file: self.file.to_path_buf(),
            what: format!("{what}{}", self.origin),
            offset,
            needed,
            available,
        }
    }

    fn malformed(&self, offset: u64, reason: impl std::fmt::Display) -> IoError {
        IoError::Malformed {
            file: self.file.to_path_buf(),
            format: FORMAT,
            offset,
            reason: format!("{reason}{}", self.origin),
        }
    }

    fn absurd(&self, what: impl std::fmt::Display, size: u64, limit: u64) -> IoError {
        IoError::AbsurdSize { file: self.file.to_path_buf(), what: format!("{what}{}", self.origin), size, limit }
    }

    fn u32(&self, b: &[u8]) -> u32 {
        let a = [b[0], b[1], b[2], b[3]];
        if self.big { u32::from_be_bytes(a) } else { u32::from_le_bytes(a) }
    }

    fn i32(&self, b: &[u8]) -> i32 {
        self.u32(b) as i32
    }

    /// Reads the element at `buf[pos..]`; `base` is the absolute offset of
    /// `buf[0]`. With `pad`, the next element starts at the following 8-byte
    /// boundary (clamped to the buffer: some writers omit the final padding).
    fn element<'a>(&self, buf: &'a [u8], pos: usize, base: u64, pad: bool) -> Result<Element<'a>, IoError> {
        let off = base + pos as u64;
        let avail = buf.len().saturating_sub(pos);
        if avail < 8 {
            return Err(self.truncated("data element tag", off, 8, avail as u64));
        }
        let w0 = self.u32(&buf[pos..]);
        if w0 >> 16 != 0 {
            let n = (w0 >> 16) as usize;
            let ty = w0 & 0xffff;
            if n > 4 {
                return Err(
                    self.malformed(off, format!("small data element of type {ty} claims {n} bytes (at most 4)"))
                );
            }
            return Ok(Element { ty, data: &buf[pos + 4..pos + 4 + n], data_offset: off + 4, next: pos + 8 });
        }
        let n = self.u32(&buf[pos + 4..]) as u64;
        if n > (avail - 8) as u64 {
            return Err(self.truncated(&format!("data element of type {w0}"), off, n, (avail - 8) as u64));
        }
        let n = n as usize;
        let end = pos + 8 + n;
        let next = if pad { (end.div_ceil(8) * 8).min(buf.len()) } else { end };
        Ok(Element { ty: w0, data: &buf[pos + 8..end], data_offset: off + 8, next })
    }

    fn inflate(&self, data: &[u8], offset: u64) -> Result<Vec<u8>, IoError> {
        let limit = (data.len() as u64).saturating_mul(MAX_INFLATE_RATIO).saturating_add(1 << 16);
        let mut out = Vec::with_capacity(data.len().saturating_mul(4).min(1 << 26));
        let mut dec = flate2::read::ZlibDecoder::new(data).take(limit + 1);
        dec.read_to_end(&mut out)
            .map_err(|e| self.malformed(offset, format!("compressed variable: zlib stream: {e}")))?;
        if out.len() as u64 > limit {
            return Err(self.absurd("decompressed size of a compressed variable", out.len() as u64, limit));
        }
        Ok(out)
    }

    /// Parses the content of an `miMATRIX` element (`content` starts at absolute offset `base`).
    fn matrix(&self, content: &[u8], base: u64, depth: usize) -> Result<(String, MatValue), IoError> {
        if depth > MAX_DEPTH {
            return Err(self.malformed(base, format!("structs/cells nested deeper than {MAX_DEPTH} levels")));
        }
        if content.is_empty() {
            // MATLAB writes an empty miMATRIX for `[]` struct fields.
            let empty = NumericArray {
                class: MatClass::Double,
                stored: StoredType::Double,
                dims: vec![0, 0],
                data: NumericData::F64(Vec::new()),
            };
            return Ok((String::new(), MatValue::Numeric(empty)));
        }
        let flags = self.element(content, 0, base, true)?;
        if flags.ty != MI_UINT32 || flags.data.len() != 8 {
            return Err(self.malformed(
                base,
                format!(
                    "array flags must be an 8-byte miUINT32 element, found type {} with {} bytes",
                    flags.ty,
                    flags.data.len()
                ),
            ));
        }
        let w = self.u32(flags.data);
        let code = (w & 0xff) as u8;
        let bits = (w >> 8) & 0xff;
        let complex = bits & 0x08 != 0;
        let logical = bits & 0x02 != 0;
        let class = MatClass::from_code(code)
            .ok_or_else(|| self.malformed(flags.data_offset, format!("unknown array class code {code}")))?;

        let dims_e = self.element(content, flags.next, base, true)?;
        if dims_e.ty != MI_INT32 || dims_e.data.len() % 4 != 0 || dims_e.data.is_empty() {
            return Err(self.malformed(
                dims_e.data_offset,
                format!("dimensions must be miINT32 values, found type {} with {} bytes", dims_e.ty, dims_e.data.len()),
            ));
        }
        let mut dims = Vec::with_capacity(dims_e.data.len() / 4);
        for c in dims_e.data.chunks_exact(4) {
            let d = self.i32(c);
            if d < 0 {
                return Err(self.malformed(dims_e.data_offset, format!("negative dimension {d}")));
            }
            dims.push(d as usize);
        }
        let count = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).ok_or_else(|| {
            self.absurd(format!("number of elements of dimensions {dims:?}"), u64::MAX, content.len() as u64)
        })?;

        let name_e = self.element(content, dims_e.next, base, true)?;
        if name_e.ty != MI_INT8 && name_e.ty != MI_UINT8 {
            return Err(
                self.malformed(name_e.data_offset, format!("array name must be miINT8, found type {}", name_e.ty))
            );
        }
        let name = String::from_utf8_lossy(name_e.data).trim_end_matches('\0').to_string();
        let pos = name_e.next;

        let value = match class {
            MatClass::Sparse => MatValue::Unsupported { class, reason: "sparse arrays are not decoded" },
            MatClass::Object => MatValue::Unsupported { class, reason: "objects are not decoded" },
            MatClass::Function => MatValue::Unsupported { class, reason: "function handles are not decoded" },
            MatClass::Opaque => MatValue::Unsupported { class, reason: "opaque objects are not decoded" },
            MatClass::Char => self.char_array(content, pos, base, dims)?,
            MatClass::Struct => self.struct_array(content, pos, base, dims, count, depth)?,
            MatClass::Cell => {
                let remaining = content.len().saturating_sub(pos) / 8;
                if count > remaining {
                    return Err(self.absurd(format!("cell element count of `{name}`"), count as u64, remaining as u64));
                }
                let mut elements = Vec::with_capacity(count);
                let mut p = pos;
                for _ in 0..count {
                    let e = self.element(content, p, base, true)?;
                    if e.ty != MI_MATRIX {
                        return Err(self.malformed(
                            e.data_offset.saturating_sub(8),
                            format!("cell element must be miMATRIX, found type {}", e.ty),
                        ));
                    }
                    elements.push(self.matrix(e.data, e.data_offset, depth + 1)?.1);
                    p = e.next;
                }
                MatValue::Cell { dims, elements }
            }
            _ if complex => MatValue::Unsupported { class, reason: "complex numbers are not decoded" },
            _ => {
                let class = if logical { MatClass::Logical } else { class };
                let data_e = self.element(content, pos, base, true)?;
                let stored = match StoredType::from_mi(data_e.ty) {
                    Some(StoredType::Utf8 | StoredType::Utf16 | StoredType::Utf32) | None => {
                        return Err(self.malformed(
                            data_e.data_offset,
                            format!("`{name}` ({class}): data type {} is not a numeric type", data_e.ty),
                        ));
                    }
                    Some(s) => s,
                };
                if data_e.data.len() % stored.size() != 0 {
                    return Err(self.malformed(
                        data_e.data_offset,
                        format!("`{name}`: {} data bytes are not a whole number of {stored} values", data_e.data.len()),
                    ));
                }
                let n = data_e.data.len() / stored.size();
                if n != count {
                    return Err(self.malformed(
                        data_e.data_offset,
                        format!("`{name}`: the data holds {n} values but the dimensions {dims:?} need {count}"),
                    ));
                }
                let data = decode(stored, class, data_e.data, self.big)
                    .map_err(|(i, why)| self.malformed(data_e.data_offset, format!("`{name}`[{i}]: {why}")))?;
                MatValue::Numeric(NumericArray { class, stored, dims, data })
            }
        };
        Ok((name, value))
    }

    fn char_array(&self, content: &[u8], pos: usize, base: u64, dims: Vec<usize>) -> Result<MatValue, IoError> {
        let e = self.element(content, pos, base, true)?;
        let units: Vec<u32> = match StoredType::from_mi(e.ty) {
            Some(StoredType::Utf8) => {
                let text = String::from_utf8_lossy(e.data).into_owned();
                return Ok(MatValue::Char {
                    text: rows_of(&text.chars().map(|c| c as u32).collect::<Vec<_>>(), &dims),
                    dims,
                });
            }
            Some(StoredType::Int8 | StoredType::Uint8) => e.data.iter().map(|&b| u32::from(b)).collect(),
            Some(StoredType::Utf16 | StoredType::Uint16 | StoredType::Int16) => {
                let u16s: Vec<u16> = e
                    .data
                    .chunks_exact(2)
                    .map(|c| if self.big { u16::from_be_bytes([c[0], c[1]]) } else { u16::from_le_bytes([c[0], c[1]]) })
                    .collect();
                let text = String::from_utf16_lossy(&u16s);
                text.chars().map(|c| c as u32).collect()
            }
            Some(StoredType::Utf32 | StoredType::Uint32 | StoredType::Int32) => {
                e.data.chunks_exact(4).map(|c| self.u32(c)).collect()
            }
            _ => return Err(self.malformed(e.data_offset, format!("char data of type {} is not text", e.ty))),
        };
        Ok(MatValue::Char { text: rows_of(&units, &dims), dims })
    }

    fn struct_array(
        &self,
        content: &[u8],
        pos: usize,
        base: u64,
        dims: Vec<usize>,
        count: usize,
        depth: usize,
    ) -> Result<MatValue, IoError> {
        let len_e = self.element(content, pos, base, true)?;
        if len_e.ty != MI_INT32 || len_e.data.len() != 4 {
            return Err(self.malformed(
                len_e.data_offset,
                format!(
                    "struct field-name length must be one miINT32, found type {} with {} bytes",
                    len_e.ty,
                    len_e.data.len()
                ),
            ));
        }
        let name_len = self.i32(len_e.data);
        if name_len < 0 {
            return Err(self.malformed(len_e.data_offset, format!("negative field-name length {name_len}")));
        }
        let name_len = name_len as usize;
        let names_e = self.element(content, len_e.next, base, true)?;
        if names_e.ty != MI_INT8 && names_e.ty != MI_UINT8 {
            return Err(self.malformed(
                names_e.data_offset,
                format!("struct field names must be miINT8, found type {}", names_e.ty),
            ));
        }
        let nfields = names_e.data.len().checked_div(name_len).unwrap_or(0);
        let field_names: Vec<String> = (0..nfields)
            .map(|f| {
                let raw = &names_e.data[f * name_len..(f + 1) * name_len];
                let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
                String::from_utf8_lossy(&raw[..end]).into_owned()
            })
            .collect();
        let mut p = names_e.next;
        let remaining = (content.len().saturating_sub(p) / 8) as u64;
        let needed = (count as u64).saturating_mul(nfields as u64);
        if needed > remaining {
            return Err(self.absurd("struct elements x fields", needed, remaining));
        }
        let mut elements = Vec::with_capacity(if nfields == 0 { 0 } else { count });
        for _ in 0..count {
            let mut values = Vec::with_capacity(nfields);
            for fname in &field_names {
                let e = self.element(content, p, base, true)?;
                if e.ty != MI_MATRIX {
                    return Err(self.malformed(
                        e.data_offset.saturating_sub(8),
                        format!("struct field `{fname}` must be miMATRIX, found type {}", e.ty),
                    ));
                }
                values.push(self.matrix(e.data, e.data_offset, depth + 1)?.1);
                p = e.next;
            }
            elements.push(values);
        }
        Ok(MatValue::Struct(StructArray { dims, field_names, elements }))
    }
}

/// A column-major character matrix as text, rows joined by `\n`.
fn rows_of(units: &[u32], dims: &[usize]) -> String {
    let ch = |u: u32| char::from_u32(u).unwrap_or(char::REPLACEMENT_CHARACTER);
    if dims.len() == 2 && dims[0] > 1 && dims[0].checked_mul(dims[1]) == Some(units.len()) {
        let (r, c) = (dims[0], dims[1]);
        (0..r).map(|i| (0..c).map(|j| ch(units[i + r * j])).collect::<String>()).collect::<Vec<_>>().join("\n")
    } else {
        units.iter().map(|&u| ch(u)).collect()
    }
}

/// Fixed-size values read from bytes of either byte order.
trait Raw: Copy {
    const N: usize;
    fn le(b: &[u8]) -> Self;
    fn be(b: &[u8]) -> Self;
}

macro_rules! raw {
    ($($t:ty),*) => {$(
        impl Raw for $t {
            const N: usize = std::mem::size_of::<$t>();
            #[inline(always)]
            fn le(b: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                <$t>::from_le_bytes(a)
            }
            #[inline(always)]
            fn be(b: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                <$t>::from_be_bytes(a)
            }
        }
    )*};
}
raw!(i8, u8, i16, u16, i32, u32, i64, u64, f32, f64);

/// Appends the values of `bytes` (as `T`, big- or little-endian) to `out`, through `f`.
#[inline]
fn map_vals<T: Raw, U>(bytes: &[u8], big: bool, f: impl Fn(T) -> U, out: &mut Vec<U>) {
    if big {
        out.extend(bytes.chunks_exact(T::N).map(|c| f(T::be(c))));
    } else {
        out.extend(bytes.chunks_exact(T::N).map(|c| f(T::le(c))));
    }
}

/// Converts floats stored for an integer class, appending to `out`; fails on a fraction or
/// out-of-range value (its index in `out`).
fn float_to_int<T: Raw + Into<f64>>(bytes: &[u8], big: bool, out: &mut Vec<i64>) -> Result<(), (usize, String)> {
    out.reserve(bytes.len() / T::N);
    for c in bytes.chunks_exact(T::N) {
        let x: f64 = if big { T::be(c) } else { T::le(c) }.into();
        if x.fract() != 0.0 || !x.is_finite() || x.abs() > 9.2e18 {
            return Err((out.len(), format!("{x} stored for an integer class is not an integer")));
        }
        out.push(x as i64);
    }
    Ok(())
}

impl NumericData {
    /// No values, of the kind [`decode`] gives for `stored` values of `class`, with room for
    /// `len`.
    pub(crate) fn decoded_kind(stored: StoredType, class: MatClass, len: usize) -> Self {
        if class.is_float() {
            Self::F64(Vec::with_capacity(len))
        } else if stored == StoredType::Uint64 && class == MatClass::Uint64 {
            Self::U64(Vec::with_capacity(len))
        } else {
            Self::I64(Vec::with_capacity(len))
        }
    }
}

/// Decodes stored values into the class's representation (`f64` for the
/// floating classes, `i64` otherwise). `Err((index, why))` on a value the class cannot hold.
pub(crate) fn decode(
    stored: StoredType,
    class: MatClass,
    bytes: &[u8],
    big: bool,
) -> Result<NumericData, (usize, String)> {
    let mut out = NumericData::decoded_kind(stored, class, bytes.len() / stored.size().max(1));
    decode_into(stored, class, bytes, big, &mut out)?;
    Ok(out)
}

/// [`decode`], appending to `out` (of [`NumericData::decoded_kind`]; a dataset read block by
/// block decodes into one array, with no copy per block). `Err((index, why))` names the
/// value's index in `out`.
pub(crate) fn decode_into(
    stored: StoredType,
    class: MatClass,
    bytes: &[u8],
    big: bool,
    out: &mut NumericData,
) -> Result<(), (usize, String)> {
    use StoredType as S;
    // (`decoded_kind` is the one rule for the kind of array; another is a caller's mistake)
    if std::mem::discriminant(out) != std::mem::discriminant(&NumericData::decoded_kind(stored, class, 0)) {
        return Err((out.len(), format!("{stored} values of class {class}: wrong kind of array")));
    }
    let not_numeric = |n: usize| Err((n, format!("{stored} is not numeric")));
    match out {
        NumericData::F64(v) => match stored {
            S::Int64 => map_vals::<i64, f64>(bytes, big, |x| x as f64, v),
            S::Uint64 => map_vals::<u64, f64>(bytes, big, |x| x as f64, v),
            S::Single => map_vals::<f32, f64>(bytes, big, f64::from, v),
            S::Double => map_vals::<f64, f64>(bytes, big, |x| x, v),
            S::Utf8 | S::Utf16 | S::Utf32 => return not_numeric(v.len()),
            S::Int8 | S::Uint8 | S::Int16 | S::Uint16 | S::Int32 | S::Uint32 => small_ints(stored, bytes, big, v),
        },
        NumericData::U64(v) => map_vals::<u64, u64>(bytes, big, |x| x, v),
        NumericData::I64(v) => match stored {
            S::Int64 => map_vals::<i64, i64>(bytes, big, |x| x, v),
            S::Uint64 => {
                for c in bytes.chunks_exact(8) {
                    let x = if big { <u64 as Raw>::be(c) } else { <u64 as Raw>::le(c) };
                    if x > i64::MAX as u64 {
                        return Err((v.len(), format!("uint64 value {x} stored for class {class} does not fit")));
                    }
                    v.push(x as i64);
                }
            }
            S::Single => float_to_int::<f32>(bytes, big, v)?,
            S::Double => float_to_int::<f64>(bytes, big, v)?,
            S::Utf8 | S::Utf16 | S::Utf32 => return not_numeric(v.len()),
            S::Int8 | S::Uint8 | S::Int16 | S::Uint16 | S::Int32 | S::Uint32 => small_ints(stored, bytes, big, v),
        },
    }
    Ok(())
}

/// Appends the values of `bytes` stored as an integer type of at most 32 bits (`stored`, one of
/// those: the callers' matches name them) to `out`, for both the `f64` and the `i64` arrays.
fn small_ints<U: From<i8> + From<u8> + From<i16> + From<u16> + From<i32> + From<u32>>(
    stored: StoredType,
    bytes: &[u8],
    big: bool,
    out: &mut Vec<U>,
) {
    use StoredType as S;
    match stored {
        S::Int8 => map_vals::<i8, U>(bytes, big, U::from, out),
        S::Uint8 => map_vals::<u8, U>(bytes, big, U::from, out),
        S::Int16 => map_vals::<i16, U>(bytes, big, U::from, out),
        S::Uint16 => map_vals::<u16, U>(bytes, big, U::from, out),
        S::Int32 => map_vals::<i32, U>(bytes, big, U::from, out),
        S::Uint32 => map_vals::<u32, U>(bytes, big, U::from, out),
        _ => debug_assert!(false, "{stored} is not a small integer type"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le_bytes<T: Copy>(v: &[T], f: impl Fn(T) -> Vec<u8>) -> Vec<u8> {
        v.iter().flat_map(|&x| f(x)).collect()
    }

    /// Decoding block by block into one array gives the values of one decode of all the bytes,
    /// for each kind of array, and an error names the value's index in the whole array (not in
    /// its block).
    #[test]
    fn blocks_decode_into_one_array_and_errors_count_from_its_start() {
        let doubles: Vec<f64> = (0..1000).map(|i| i as f64 * 0.25 - 3.0).collect();
        let ints: Vec<f64> = (0..1000).map(|i| (i * 7 % 300) as f64).collect();
        let wide: Vec<u64> = (0..1000).map(|i| u64::MAX - i).collect();
        let cases = [
            (StoredType::Double, MatClass::Double, le_bytes(&doubles, |x| x.to_le_bytes().to_vec())),
            (StoredType::Double, MatClass::Int32, le_bytes(&ints, |x| x.to_le_bytes().to_vec())),
            (StoredType::Int16, MatClass::Double, le_bytes(&[3i16, -4, 5, 7], |x| x.to_le_bytes().to_vec())),
            (StoredType::Uint64, MatClass::Uint64, le_bytes(&wide, |x| x.to_le_bytes().to_vec())),
        ];
        for (stored, class, bytes) in &cases {
            let whole = decode(*stored, *class, bytes, false).unwrap();
            let mut out = NumericData::decoded_kind(*stored, *class, 0);
            let block = 3 * stored.size() * 37;
            for b in bytes.chunks(block) {
                decode_into(*stored, *class, b, false, &mut out).unwrap();
            }
            assert_eq!(out, whole, "{stored} as {class}");
        }
        // a fraction stored for an integer class, and a uint64 too large for an int64 class, in
        // the second block: named by their index in the whole array
        let mut bad = ints.clone();
        bad[700] = 2.5;
        let bytes = le_bytes(&bad, |x| x.to_le_bytes().to_vec());
        let mut out = NumericData::decoded_kind(StoredType::Double, MatClass::Int64, 0);
        decode_into(StoredType::Double, MatClass::Int64, &bytes[..500 * 8], false, &mut out).unwrap();
        let e = decode_into(StoredType::Double, MatClass::Int64, &bytes[500 * 8..], false, &mut out).unwrap_err();
        assert_eq!(e.0, 700, "{e:?}");
        let bytes = le_bytes(&[1u64, 2, 3, u64::MAX], |x| x.to_le_bytes().to_vec());
        let mut out = NumericData::decoded_kind(StoredType::Uint64, MatClass::Int64, 0);
        decode_into(StoredType::Uint64, MatClass::Int64, &bytes[..16], false, &mut out).unwrap();
        let e = decode_into(StoredType::Uint64, MatClass::Int64, &bytes[16..], false, &mut out).unwrap_err();
        assert_eq!(e.0, 3, "{e:?}");
        // an array of the wrong kind is refused, not filled
        let mut out = NumericData::I64(Vec::new());
        assert!(decode_into(StoredType::Double, MatClass::Double, &bytes, false, &mut out).is_err());
        assert!(out.is_empty());
    }
}
