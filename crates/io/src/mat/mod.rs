//! MATLAB MAT files: a generic parsed tree (variables -> values) shared by the
//! Level 5 (v5/v6/v7) reader and the v7.3 (HDF5) reader, and the writers of
//! the `davis` struct.
//!
//! The tree keeps, for every numeric array, both its MATLAB class (what MATLAB
//! shows: `double`, `uint16`, ...) and its stored type (how the file holds the
//! values: MATLAB compacts integer-valued doubles into `uint8`, `int16`, ...).
//! Values of the floating classes are decoded to `f64`, values of the integer
//! and logical classes to `i64`; both conversions are exact.

mod v5read;
mod v5write;
mod v73;

use serde::Serialize;

pub use v5read::parse_v5;
pub use v5write::{V5Options, write_v5};
pub(crate) use v73::V73Source;
pub use v73::{DEFLATE_BAD_LENGTHS, V73Options, write_v73};

/// The size of the MAT file header (Level 5) and of the v7.3 user block prefix
/// that carries the same text.
pub const HEADER_LEN: usize = 128;

/// Which MAT file version a header announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MatVersion {
    /// Level 5 (MATLAB v5/v6/v7: version word 0x0100), the binary data-element format.
    Level5,
    /// v7.3: an HDF5 file behind a 512-byte user block (version word 0x0200).
    V73,
}

/// Byte order of a Level 5 file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Endian {
    /// Little endian (`IM` at bytes 126..128).
    Little,
    /// Big endian (`MI` at bytes 126..128).
    Big,
}

/// Reads the 128-byte header and says which version it announces. The error
/// says what was found instead of a MAT header.
pub fn detect_version(bytes: &[u8]) -> Result<(MatVersion, Endian), String> {
    if bytes.len() < HEADER_LEN {
        return Err(format!("{} bytes, shorter than the 128-byte MAT header", bytes.len()));
    }
    let endian = match &bytes[126..128] {
        b"IM" => Endian::Little,
        b"MI" => Endian::Big,
        other => {
            return Err(format!(
                "no endian indicator `IM`/`MI` at bytes 126..128 (found {:02x} {:02x}); header text starts {:?}",
                other[0],
                other[1],
                printable_prefix(&bytes[..20])
            ));
        }
    };
    let version = match endian {
        Endian::Little => u16::from_le_bytes([bytes[124], bytes[125]]),
        Endian::Big => u16::from_be_bytes([bytes[124], bytes[125]]),
    };
    match version {
        0x0100 => Ok((MatVersion::Level5, endian)),
        0x0200 => Ok((MatVersion::V73, endian)),
        v => Err(format!("unknown MAT version word 0x{v:04x} (expected 0x0100 for v5/v7 or 0x0200 for v7.3)")),
    }
}

/// The header's descriptive text (bytes 0..116), trimmed.
pub fn header_text(bytes: &[u8]) -> String {
    let end = bytes.len().min(116);
    String::from_utf8_lossy(&bytes[..end]).trim_end_matches(['\0', ' ']).to_string()
}

fn printable_prefix(b: &[u8]) -> String {
    b.iter().map(|&c| if c.is_ascii_graphic() || c == b' ' { c as char } else { '.' }).collect()
}

/// A MATLAB array class (`mxCLASS`), as MATLAB's `class()` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MatClass {
    /// `cell`
    Cell,
    /// `struct`
    Struct,
    /// an object (`mxOBJECT_CLASS`)
    Object,
    /// `char`
    Char,
    /// `sparse`
    Sparse,
    /// `double`
    Double,
    /// `single`
    Single,
    /// `int8`
    Int8,
    /// `uint8`
    Uint8,
    /// `int16`
    Int16,
    /// `uint16`
    Uint16,
    /// `int32`
    Int32,
    /// `uint32`
    Uint32,
    /// `int64`
    Int64,
    /// `uint64`
    Uint64,
    /// `logical`
    Logical,
    /// `function_handle`
    Function,
    /// an opaque (MCOS) object such as `string`
    Opaque,
}

impl MatClass {
    /// Class from the Level 5 class code (array flags byte 0).
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            1 => Self::Cell,
            2 => Self::Struct,
            3 => Self::Object,
            4 => Self::Char,
            5 => Self::Sparse,
            6 => Self::Double,
            7 => Self::Single,
            8 => Self::Int8,
            9 => Self::Uint8,
            10 => Self::Int16,
            11 => Self::Uint16,
            12 => Self::Int32,
            13 => Self::Uint32,
            14 => Self::Int64,
            15 => Self::Uint64,
            16 => Self::Function,
            17 | 18 => Self::Opaque,
            _ => return None,
        })
    }

    /// Level 5 class code (for the writer).
    pub fn code(self) -> u8 {
        match self {
            Self::Cell => 1,
            Self::Struct => 2,
            Self::Object => 3,
            Self::Char => 4,
            Self::Sparse => 5,
            Self::Double => 6,
            Self::Single => 7,
            Self::Int8 => 8,
            Self::Uint8 | Self::Logical => 9,
            Self::Int16 => 10,
            Self::Uint16 => 11,
            Self::Int32 => 12,
            Self::Uint32 => 13,
            Self::Int64 => 14,
            Self::Uint64 => 15,
            Self::Function => 16,
            Self::Opaque => 17,
        }
    }

    /// Class from the `MATLAB_class` attribute of a v7.3 file.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "cell" => Self::Cell,
            "struct" => Self::Struct,
            "char" => Self::Char,
            "double" => Self::Double,
            "single" => Self::Single,
            "int8" => Self::Int8,
            "uint8" => Self::Uint8,
            "int16" => Self::Int16,
            "uint16" => Self::Uint16,
            "int32" => Self::Int32,
            "uint32" => Self::Uint32,
            "int64" => Self::Int64,
            "uint64" => Self::Uint64,
            "logical" => Self::Logical,
            "function_handle" => Self::Function,
            _ => return None,
        })
    }

    /// MATLAB's name of the class.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cell => "cell",
            Self::Struct => "struct",
            Self::Object => "object",
            Self::Char => "char",
            Self::Sparse => "sparse",
            Self::Double => "double",
            Self::Single => "single",
            Self::Int8 => "int8",
            Self::Uint8 => "uint8",
            Self::Int16 => "int16",
            Self::Uint16 => "uint16",
            Self::Int32 => "int32",
            Self::Uint32 => "uint32",
            Self::Int64 => "int64",
            Self::Uint64 => "uint64",
            Self::Logical => "logical",
            Self::Function => "function_handle",
            Self::Opaque => "opaque",
        }
    }

    /// Whether values of this class decode to `f64` (`double`, `single`).
    pub fn is_float(self) -> bool {
        matches!(self, Self::Double | Self::Single)
    }

    /// Whether this is a numeric or logical class (decodes to a [`NumericArray`]).
    pub fn is_numeric(self) -> bool {
        matches!(
            self,
            Self::Double
                | Self::Single
                | Self::Int8
                | Self::Uint8
                | Self::Int16
                | Self::Uint16
                | Self::Int32
                | Self::Uint32
                | Self::Int64
                | Self::Uint64
                | Self::Logical
        )
    }
}

impl std::fmt::Display for MatClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the values of an array are stored in the file (Level 5 `miTYPE` or HDF5 datatype).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StoredType {
    /// 8-bit signed integer.
    Int8,
    /// 8-bit unsigned integer.
    Uint8,
    /// 16-bit signed integer.
    Int16,
    /// 16-bit unsigned integer.
    Uint16,
    /// 32-bit signed integer.
    Int32,
    /// 32-bit unsigned integer.
    Uint32,
    /// 64-bit signed integer.
    Int64,
    /// 64-bit unsigned integer.
    Uint64,
    /// IEEE single.
    Single,
    /// IEEE double.
    Double,
    /// UTF-8 text.
    Utf8,
    /// UTF-16 text.
    Utf16,
    /// UTF-32 text.
    Utf32,
}

impl StoredType {
    /// Type from a Level 5 `miTYPE` code.
    pub fn from_mi(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::Int8,
            2 => Self::Uint8,
            3 => Self::Int16,
            4 => Self::Uint16,
            5 => Self::Int32,
            6 => Self::Uint32,
            7 => Self::Single,
            9 => Self::Double,
            12 => Self::Int64,
            13 => Self::Uint64,
            16 => Self::Utf8,
            17 => Self::Utf16,
            18 => Self::Utf32,
            _ => return None,
        })
    }

    /// The Level 5 `miTYPE` code.
    pub fn mi(self) -> u32 {
        match self {
            Self::Int8 => 1,
            Self::Uint8 => 2,
            Self::Int16 => 3,
            Self::Uint16 => 4,
            Self::Int32 => 5,
            Self::Uint32 => 6,
            Self::Single => 7,
            Self::Double => 9,
            Self::Int64 => 12,
            Self::Uint64 => 13,
            Self::Utf8 => 16,
            Self::Utf16 => 17,
            Self::Utf32 => 18,
        }
    }

    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Self::Int8 | Self::Uint8 | Self::Utf8 => 1,
            Self::Int16 | Self::Uint16 | Self::Utf16 => 2,
            Self::Int32 | Self::Uint32 | Self::Single | Self::Utf32 => 4,
            Self::Int64 | Self::Uint64 | Self::Double => 8,
        }
    }

    /// Name as MATLAB would call the equivalent class.
    pub fn name(self) -> &'static str {
        match self {
            Self::Int8 => "int8",
            Self::Uint8 => "uint8",
            Self::Int16 => "int16",
            Self::Uint16 => "uint16",
            Self::Int32 => "int32",
            Self::Uint32 => "uint32",
            Self::Int64 => "int64",
            Self::Uint64 => "uint64",
            Self::Single => "single",
            Self::Double => "double",
            Self::Utf8 => "utf8",
            Self::Utf16 => "utf16",
            Self::Utf32 => "utf32",
        }
    }
}

impl std::fmt::Display for StoredType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Decoded values of a numeric array, in MATLAB's column-major order.
#[derive(Debug, Clone, PartialEq)]
pub enum NumericData {
    /// Values of the `double` and `single` classes.
    F64(Vec<f64>),
    /// Values of the integer and `logical` classes except `uint64`.
    I64(Vec<i64>),
    /// Values of the `uint64` class.
    U64(Vec<u64>),
}

impl NumericData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Self::F64(v) => v.len(),
            Self::I64(v) => v.len(),
            Self::U64(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` as `f64` (integers above 2^53 lose precision).
    pub fn get_f64(&self, i: usize) -> Option<f64> {
        match self {
            Self::F64(v) => v.get(i).copied(),
            Self::I64(v) => v.get(i).map(|&x| x as f64),
            Self::U64(v) => v.get(i).map(|&x| x as f64),
        }
    }
}

/// A numeric (or logical) array with its class, stored type and dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericArray {
    /// MATLAB class.
    pub class: MatClass,
    /// How the file stores the values (may be narrower than the class: storage compaction).
    pub stored: StoredType,
    /// MATLAB dimensions (rows, columns, ...).
    pub dims: Vec<usize>,
    /// The values, column-major.
    pub data: NumericData,
}

/// A MATLAB struct array: field names and, per element (column-major), one value per field.
#[derive(Debug, Clone, PartialEq)]
pub struct StructArray {
    /// MATLAB dimensions.
    pub dims: Vec<usize>,
    /// Field names, in file order.
    pub field_names: Vec<String>,
    /// `elements[i][f]` is field `f` of element `i`.
    pub elements: Vec<Vec<MatValue>>,
}

impl StructArray {
    /// Field `name` of the first element (a 1x1 struct's field).
    pub fn field(&self, name: &str) -> Option<&MatValue> {
        let f = self.field_names.iter().position(|n| n == name)?;
        self.elements.first()?.get(f)
    }

    fn field_mut(&mut self, name: &str) -> Option<&mut MatValue> {
        let f = self.field_names.iter().position(|n| n == name)?;
        self.elements.first_mut()?.get_mut(f)
    }
}

/// One MATLAB value.
#[derive(Debug, Clone, PartialEq)]
pub enum MatValue {
    /// Numeric or logical array.
    Numeric(NumericArray),
    /// Character array (rows joined by `\n`).
    Char {
        /// MATLAB dimensions.
        dims: Vec<usize>,
        /// The text.
        text: String,
    },
    /// Struct array.
    Struct(StructArray),
    /// Cell array.
    Cell {
        /// MATLAB dimensions.
        dims: Vec<usize>,
        /// Elements, column-major.
        elements: Vec<MatValue>,
    },
    /// A value the reader does not decode (sparse, complex, objects, function handles); skipped.
    Unsupported {
        /// Its class.
        class: MatClass,
        /// Why it is not decoded.
        reason: &'static str,
    },
}

impl MatValue {
    /// The value's class (for reports), e.g. `"double"`, `"struct"`.
    pub fn class_name(&self) -> String {
        match self {
            Self::Numeric(a) => {
                if a.stored.name() == a.class.name() {
                    a.class.name().to_string()
                } else {
                    format!("{} (stored as {})", a.class, a.stored)
                }
            }
            Self::Char { .. } => "char".into(),
            Self::Struct(_) => "struct".into(),
            Self::Cell { .. } => "cell".into(),
            Self::Unsupported { class, reason } => format!("{class} ({reason})"),
        }
    }
}

/// A parsed Level 5 MAT file.
#[derive(Debug, Clone, PartialEq)]
pub struct MatFile {
    /// Header text (`MATLAB 5.0 MAT-file, Platform: ...`).
    pub header: String,
    /// Byte order.
    pub endian: Endian,
    /// Whether any variable was stored compressed (`miCOMPRESSED`, MATLAB v7).
    pub compressed: bool,
    /// Top-level variables in file order.
    pub variables: Vec<(String, MatValue)>,
}

impl MatFile {
    /// The top-level variable `name`.
    pub fn variable(&self, name: &str) -> Option<&MatValue> {
        self.variables.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The value at a dotted path through 1x1 structs (`["davis", "dvs", "x"]`).
    pub fn get(&self, path: &[&str]) -> Option<&MatValue> {
        let (first, rest) = path.split_first()?;
        let mut v = self.variable(first)?;
        for name in rest {
            match v {
                MatValue::Struct(s) => v = s.field(name)?,
                _ => return None,
            }
        }
        Some(v)
    }

    /// Mutable access at a dotted path (used to move arrays out without copying).
    pub(crate) fn get_mut(&mut self, path: &[&str]) -> Option<&mut MatValue> {
        let (first, rest) = path.split_first()?;
        let mut v = self.variables.iter_mut().find(|(n, _)| n == first).map(|(_, v)| v)?;
        for name in rest {
            match v {
                MatValue::Struct(s) => v = s.field_mut(name)?,
                _ => return None,
            }
        }
        Some(v)
    }
}
