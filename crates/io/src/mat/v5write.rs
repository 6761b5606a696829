//! MAT Level 5 writer: numeric, logical and char arrays and (nested) structs,
//! optionally each variable zlib-compressed (`miCOMPRESSED`, MATLAB v7), with
//! MATLAB's storage-class compaction (integer-valued doubles stored in the
//! narrowest integer type that holds them) and the small data-element form
//! for data of at most 4 bytes, as MATLAB writes them.

use std::io::Write;

use flate2::Compression;
use flate2::write::ZlibEncoder;

use super::{MatClass, MatValue, NumericArray, NumericData, StoredType};

/// Options of the Level 5 writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct V5Options {
    /// Compress each variable (`miCOMPRESSED`, MATLAB's default since v7).
    pub compress: bool,
    /// Store integer-valued doubles in the narrowest integer type, as MATLAB does.
    pub compact: bool,
    /// Big-endian output (MATLAB on old SPARC/PowerPC machines); little endian otherwise.
    pub big_endian: bool,
}

impl Default for V5Options {
    fn default() -> Self {
        Self { compress: true, compact: true, big_endian: false }
    }
}

/// Header text of files written here.
pub const V5_HEADER_TEXT: &str = "MATLAB 5.0 MAT-file, Platform: evtrack-io, Created by: evtrack";

/// Writes top-level variables as a Level 5 MAT file.
pub fn write_v5<W: Write>(w: &mut W, vars: &[(String, MatValue)], opts: &V5Options) -> std::io::Result<()> {
    let mut header = [b' '; 128];
    header[..V5_HEADER_TEXT.len()].copy_from_slice(V5_HEADER_TEXT.as_bytes());
    header[116..124].fill(0);
    let enc = Enc { big: opts.big_endian, compact: opts.compact };
    header[124..126].copy_from_slice(&enc.u16b(0x0100));
    header[126..128].copy_from_slice(if opts.big_endian { b"MI" } else { b"IM" });
    w.write_all(&header)?;
    for (name, v) in vars {
        let mut buf = Vec::new();
        enc.matrix(&mut buf, name, v)?;
        if opts.compress {
            let mut z = ZlibEncoder::new(Vec::with_capacity(buf.len() / 2), Compression::new(6));
            z.write_all(&buf)?;
            let data = z.finish()?;
            w.write_all(&enc.u32b(15))?;
            w.write_all(&enc.u32b(u32_len(data.len())?))?;
            w.write_all(&data)?;
        } else {
            w.write_all(&buf)?;
        }
    }
    Ok(())
}

fn u32_len(n: usize) -> std::io::Result<u32> {
    u32::try_from(n)
        .map_err(|_| std::io::Error::other(format!("a MAT v5 element of {n} bytes exceeds 4 GiB; use MAT v7.3")))
}

struct Enc {
    big: bool,
    compact: bool,
}

impl Enc {
    fn u16b(&self, v: u16) -> [u8; 2] {
        if self.big { v.to_be_bytes() } else { v.to_le_bytes() }
    }
    fn u32b(&self, v: u32) -> [u8; 4] {
        if self.big { v.to_be_bytes() } else { v.to_le_bytes() }
    }

    /// One data element: small form when it fits in 4 bytes, else tag + data + padding.
    fn element(&self, buf: &mut Vec<u8>, ty: u32, data: &[u8]) -> std::io::Result<()> {
        if data.len() <= 4 && !data.is_empty() {
            buf.extend_from_slice(&self.u32b(((data.len() as u32) << 16) | ty));
            let mut d = [0u8; 4];
            d[..data.len()].copy_from_slice(data);
            buf.extend_from_slice(&d);
            return Ok(());
        }
        buf.extend_from_slice(&self.u32b(ty));
        buf.extend_from_slice(&self.u32b(u32_len(data.len())?));
        buf.extend_from_slice(data);
        pad8(buf);
        Ok(())
    }

    fn header(
        &self,
        buf: &mut Vec<u8>,
        class_code: u8,
        flag_bits: u8,
        dims: &[usize],
        name: &str,
    ) -> std::io::Result<()> {
        let mut flags = Vec::with_capacity(8);
        flags.extend_from_slice(&self.u32b(u32::from(class_code) | (u32::from(flag_bits) << 8)));
        flags.extend_from_slice(&self.u32b(0));
        self.element(buf, 6, &flags)?;
        let mut d = Vec::with_capacity(dims.len() * 4);
        for &x in dims {
            let x =
                i32::try_from(x).map_err(|_| std::io::Error::other(format!("dimension {x} exceeds MAT v5 limits")))?;
            d.extend_from_slice(&self.u32b(x as u32));
        }
        self.element(buf, 5, &d)?;
        if name.is_empty() {
            // An empty name is a normal element with no data (MATLAB's form).
            buf.extend_from_slice(&self.u32b(1));
            buf.extend_from_slice(&self.u32b(0));
            Ok(())
        } else {
            self.element(buf, 1, name.as_bytes())
        }
    }

    fn matrix(&self, buf: &mut Vec<u8>, name: &str, v: &MatValue) -> std::io::Result<()> {
        let start = buf.len();
        buf.extend_from_slice(&self.u32b(14));
        buf.extend_from_slice(&[0; 4]);
        match v {
            MatValue::Numeric(a) => self.numeric(buf, name, a)?,
            MatValue::Char { text, .. } => {
                let units: Vec<u16> = text.encode_utf16().collect();
                self.header(buf, MatClass::Char.code(), 0, &[1, units.len()], name)?;
                let mut d = Vec::with_capacity(units.len() * 2);
                for u in units {
                    d.extend_from_slice(&self.u16b(u));
                }
                self.element(buf, StoredType::Uint16.mi(), &d)?;
            }
            MatValue::Struct(s) => {
                self.header(buf, MatClass::Struct.code(), 0, &s.dims, name)?;
                let len = s.field_names.iter().map(|f| f.len()).max().unwrap_or(0) + 1;
                let len = len.div_ceil(8) * 8;
                self.element(buf, 5, &self.u32b(len as u32))?;
                let mut names = vec![0u8; len * s.field_names.len()];
                for (i, f) in s.field_names.iter().enumerate() {
                    names[i * len..i * len + f.len()].copy_from_slice(f.as_bytes());
                }
                self.element(buf, 1, &names)?;
                for el in &s.elements {
                    for fv in el {
                        self.matrix(buf, "", fv)?;
                    }
                }
            }
            MatValue::Cell { dims, elements } => {
                self.header(buf, MatClass::Cell.code(), 0, dims, name)?;
                for el in elements {
                    self.matrix(buf, "", el)?;
                }
            }
            MatValue::Unsupported { class, reason } => {
                return Err(std::io::Error::other(format!("`{name}` ({class}) cannot be written: {reason}")));
            }
        }
        let n = u32_len(buf.len() - start - 8)?;
        buf[start + 4..start + 8].copy_from_slice(&self.u32b(n));
        Ok(())
    }

    fn numeric(&self, buf: &mut Vec<u8>, name: &str, a: &NumericArray) -> std::io::Result<()> {
        let logical = a.class == MatClass::Logical;
        self.header(buf, a.class.code(), if logical { 0x02 } else { 0 }, &a.dims, name)?;
        let stored = self.storage(a);
        let mut d = Vec::with_capacity(a.data.len() * stored.size());
        macro_rules! put {
            ($iter:expr, $t:ty) => {
                for v in $iter {
                    let v = v as $t;
                    d.extend_from_slice(&if self.big { v.to_be_bytes() } else { v.to_le_bytes() });
                }
            };
        }
        macro_rules! all {
            ($t:ty) => {
                match &a.data {
                    NumericData::F64(v) => put!(v.iter().copied(), $t),
                    NumericData::I64(v) => put!(v.iter().copied(), $t),
                    NumericData::U64(v) => put!(v.iter().copied(), $t),
                }
            };
        }
        match stored {
            StoredType::Int8 => all!(i8),
            StoredType::Uint8 => all!(u8),
            StoredType::Int16 => all!(i16),
            StoredType::Uint16 => all!(u16),
            StoredType::Int32 => all!(i32),
            StoredType::Uint32 => all!(u32),
            StoredType::Int64 => all!(i64),
            StoredType::Uint64 => all!(u64),
            StoredType::Single => all!(f32),
            _ => all!(f64),
        }
        self.element(buf, stored.mi(), &d)
    }

    /// The stored type: the class's own type, or for `double` with compaction
    /// the narrowest integer type holding every (whole) value, as MATLAB chooses it.
    fn storage(&self, a: &NumericArray) -> StoredType {
        let own = match a.class {
            MatClass::Int8 => StoredType::Int8,
            MatClass::Uint8 | MatClass::Logical => StoredType::Uint8,
            MatClass::Int16 => StoredType::Int16,
            MatClass::Uint16 => StoredType::Uint16,
            MatClass::Int32 => StoredType::Int32,
            MatClass::Uint32 => StoredType::Uint32,
            MatClass::Int64 => StoredType::Int64,
            MatClass::Uint64 => StoredType::Uint64,
            MatClass::Single => StoredType::Single,
            _ => StoredType::Double,
        };
        let NumericData::F64(v) = &a.data else { return own };
        if own != StoredType::Double || !self.compact || v.is_empty() {
            return own;
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for &x in v {
            if x.fract() != 0.0 || !x.is_finite() || (x == 0.0 && x.is_sign_negative()) {
                return own;
            }
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if lo >= 0.0 {
            if hi <= f64::from(u8::MAX) {
                StoredType::Uint8
            } else if hi <= f64::from(u16::MAX) {
                StoredType::Uint16
            } else if hi <= f64::from(u32::MAX) {
                StoredType::Uint32
            } else {
                own
            }
        } else if lo >= f64::from(i8::MIN) && hi <= f64::from(i8::MAX) {
            StoredType::Int8
        } else if lo >= f64::from(i16::MIN) && hi <= f64::from(i16::MAX) {
            StoredType::Int16
        } else if lo >= f64::from(i32::MIN) && hi <= f64::from(i32::MAX) {
            StoredType::Int32
        } else {
            own
        }
    }
}

fn pad8(buf: &mut Vec<u8>) {
    let n = buf.len().div_ceil(8) * 8;
    buf.resize(n, 0);
}
