//! Where the events are in a MAT file: the `davis` struct (`davis.dvs.{x,y,p,t}`,
//! `davis.aps.t`, `davis.size`) or top-level `x`, `y`, `p`, `t` variables. Works
//! on any [`Source`] (the Level 5 tree or a v7.3 file read on demand).

use std::path::Path;

use crate::IoError;
use crate::mat::{MatClass, MatFile, MatValue, NumericArray, NumericData, StoredType};

/// What is at a path of a MAT file.
#[derive(Debug, Clone)]
pub(crate) enum Node {
    /// A 1x1 struct (or HDF5 group) with these fields.
    Struct { fields: Vec<String> },
    /// A numeric or logical array.
    Numeric { class: MatClass, stored: StoredType, dims: Vec<usize>, len: usize },
    /// Anything else (its class, for messages).
    Other { class: String },
}

impl Node {
    pub(crate) fn class_name(&self) -> String {
        match self {
            Node::Struct { .. } => "struct".into(),
            Node::Numeric { class, stored, .. } => {
                if class.name() == stored.name() {
                    class.name().into()
                } else {
                    format!("{class} (stored as {stored})")
                }
            }
            Node::Other { class } => class.clone(),
        }
    }
}

/// A MAT file whose arrays can be looked up by path and moved out.
pub(crate) trait Source {
    /// The node at `path` (empty path: the top level, as a struct of the variables).
    fn node(&self, path: &[&str]) -> Result<Option<Node>, IoError>;
    /// Moves (or reads) the numeric array at `path` out of the file. `spare` is an empty buffer
    /// that a source decoding from the file may decode `f64` values into (its capacity reused:
    /// a column's worth of fresh pages fewer); a source holding the values already drops it.
    fn take(&mut self, path: &[&str], spare: Vec<f64>) -> Result<NumericArray, IoError>;
}

/// A parsed Level 5 file as a [`Source`].
pub(crate) struct V5Source {
    pub(crate) mat: MatFile,
}

fn node_of(v: &MatValue) -> Node {
    match v {
        MatValue::Numeric(a) => {
            Node::Numeric { class: a.class, stored: a.stored, dims: a.dims.clone(), len: a.data.len() }
        }
        MatValue::Struct(s) if s.elements.len() == 1 => Node::Struct { fields: s.field_names.clone() },
        MatValue::Struct(s) => Node::Other { class: format!("struct array with {} elements", s.elements.len()) },
        other => Node::Other { class: other.class_name() },
    }
}

impl Source for V5Source {
    fn node(&self, path: &[&str]) -> Result<Option<Node>, IoError> {
        if path.is_empty() {
            return Ok(Some(Node::Struct { fields: self.mat.variables.iter().map(|(n, _)| n.clone()).collect() }));
        }
        Ok(self.mat.get(path).map(node_of))
    }

    fn take(&mut self, path: &[&str], _spare: Vec<f64>) -> Result<NumericArray, IoError> {
        let placeholder = MatValue::Unsupported { class: MatClass::Double, reason: "moved out" };
        match self.mat.get_mut(path) {
            Some(v @ MatValue::Numeric(_)) => match std::mem::replace(v, placeholder) {
                MatValue::Numeric(a) => Ok(a),
                _ => unreachable!("matched as numeric just above"),
            },
            _ => Ok(NumericArray {
                class: MatClass::Double,
                stored: StoredType::Double,
                dims: vec![0, 0],
                data: NumericData::F64(Vec::new()),
            }),
        }
    }
}

/// The paths of the event arrays in a file.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// `"davis struct"` or `"top-level variables"`.
    pub(crate) kind: &'static str,
    /// Paths of x, y, p, t.
    pub(crate) x: Vec<String>,
    pub(crate) y: Vec<String>,
    pub(crate) p: Vec<String>,
    pub(crate) t: Vec<String>,
    /// `davis.size` (or top-level `size`), if present.
    pub(crate) size: Option<Vec<String>>,
    /// `davis.aps.t`, if present.
    pub(crate) aps_t: Option<Vec<String>>,
    /// Things seen and not used (for the report).
    pub(crate) notes: Vec<String>,
}

fn path_of(parts: &[&str]) -> Vec<String> {
    parts.iter().map(|s| s.to_string()).collect()
}

/// Dotted name of a path.
pub(crate) fn dotted(path: &[String]) -> String {
    path.join(".")
}

/// Names and classes of the fields under `path`, for "present: ..." messages.
fn listing(src: &dyn Source, path: &[&str]) -> Result<Vec<String>, IoError> {
    let Some(Node::Struct { fields }) = src.node(path)? else { return Ok(Vec::new()) };
    let mut out = Vec::with_capacity(fields.len());
    for f in &fields {
        let mut p = path.to_vec();
        p.push(f);
        let prefix = if path.is_empty() { String::new() } else { format!("{}.", path.join(".")) };
        let class = src.node(&p)?.map(|n| n.class_name()).unwrap_or_else(|| "?".into());
        out.push(format!("{prefix}{f} ({class})"));
    }
    Ok(out)
}

fn expect_numeric(src: &dyn Source, file: &Path, path: &[&str], expected: &str) -> Result<(), IoError> {
    match src.node(path)? {
        // An event field is a column or a row: a matrix would be read in MATLAB's column-major
        // order, which no recorder writes, so it is refused rather than flattened.
        Some(Node::Numeric { dims, .. }) if dims.iter().filter(|&&d| d > 1).count() > 1 => Err(IoError::Shape {
            file: file.to_path_buf(),
            field: path.join("."),
            dims,
            expected: "a vector (N x 1 or 1 x N) with one value per event".into(),
        }),
        Some(Node::Numeric { .. }) => Ok(()),
        Some(other) => Err(IoError::UnsupportedClass {
            file: file.to_path_buf(),
            field: path.join("."),
            class: other.class_name(),
            expected: expected.into(),
        }),
        None => {
            let parent = &path[..path.len() - 1];
            Err(IoError::MissingField {
                file: file.to_path_buf(),
                field: path.join("."),
                present: listing(src, parent)?,
            })
        }
    }
}

const EVENT_CLASSES: &str = "a numeric or logical array (double, single, int8..uint64, logical)";

/// Finds the event arrays: `davis.dvs.{x,y,p,t}` when a `davis` variable
/// exists, else top-level `x`, `y`, `p`, `t`.
pub(crate) fn locate(src: &dyn Source, file: &Path) -> Result<Layout, IoError> {
    let top = match src.node(&[])? {
        Some(Node::Struct { fields }) => fields,
        _ => Vec::new(),
    };
    if top.iter().any(|f| f == "davis") {
        match src.node(&["davis"])? {
            Some(Node::Struct { fields }) => {
                if !fields.iter().any(|f| f == "dvs") {
                    return Err(IoError::MissingField {
                        file: file.to_path_buf(),
                        field: "davis.dvs".into(),
                        present: listing(src, &["davis"])?,
                    });
                }
                match src.node(&["davis", "dvs"])? {
                    Some(Node::Struct { .. }) => {}
                    Some(other) => {
                        return Err(IoError::UnsupportedClass {
                            file: file.to_path_buf(),
                            field: "davis.dvs".into(),
                            class: other.class_name(),
                            expected: "a 1x1 struct with fields x, y, p, t".into(),
                        });
                    }
                    None => unreachable!("listed as a field"),
                }
                for f in ["x", "y", "p", "t"] {
                    expect_numeric(src, file, &["davis", "dvs", f], EVENT_CLASSES)?;
                }
                let mut notes = Vec::new();
                let size = match src.node(&["davis", "size"])? {
                    Some(Node::Numeric { .. }) => Some(path_of(&["davis", "size"])),
                    Some(other) => {
                        notes.push(format!("davis.size ignored: class {}", other.class_name()));
                        None
                    }
                    None => None,
                };
                let aps_t = match src.node(&["davis", "aps"])? {
                    Some(Node::Struct { .. }) => match src.node(&["davis", "aps", "t"])? {
                        Some(Node::Numeric { .. }) => Some(path_of(&["davis", "aps", "t"])),
                        Some(other) => {
                            notes.push(format!("davis.aps.t ignored: class {}", other.class_name()));
                            None
                        }
                        None => {
                            notes.push("davis.aps has no field t: no APS frame timestamps".into());
                            None
                        }
                    },
                    Some(other) => {
                        notes.push(format!("davis.aps ignored: class {}", other.class_name()));
                        None
                    }
                    None => None,
                };
                if let Some(Node::Struct { fields }) = src.node(&["davis", "aps"])? {
                    let other: Vec<&String> = fields.iter().filter(|f| *f != "t").collect();
                    if !other.is_empty() {
                        notes.push(format!(
                            "davis.aps fields not loaded (APS frames are not used): {}",
                            other.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                        ));
                    }
                }
                Ok(Layout {
                    kind: "davis struct",
                    x: path_of(&["davis", "dvs", "x"]),
                    y: path_of(&["davis", "dvs", "y"]),
                    p: path_of(&["davis", "dvs", "p"]),
                    t: path_of(&["davis", "dvs", "t"]),
                    size,
                    aps_t,
                    notes,
                })
            }
            Some(other) => Err(IoError::UnsupportedClass {
                file: file.to_path_buf(),
                field: "davis".into(),
                class: other.class_name(),
                expected: "a 1x1 struct with fields dvs (x, y, p, t), aps (t) and size".into(),
            }),
            None => unreachable!("listed as a variable"),
        }
    } else if ["x", "y", "p", "t"].iter().all(|f| top.iter().any(|n| n == f)) {
        for f in ["x", "y", "p", "t"] {
            expect_numeric(src, file, &[f], EVENT_CLASSES)?;
        }
        let size = match src.node(&["size"])? {
            Some(Node::Numeric { .. }) => Some(path_of(&["size"])),
            _ => None,
        };
        let aps_t = match src.node(&["aps_t"])? {
            Some(Node::Numeric { .. }) => Some(path_of(&["aps_t"])),
            _ => None,
        };
        Ok(Layout {
            kind: "top-level variables",
            x: path_of(&["x"]),
            y: path_of(&["y"]),
            p: path_of(&["p"]),
            t: path_of(&["t"]),
            size,
            aps_t,
            notes: Vec::new(),
        })
    } else {
        Err(IoError::MissingField {
            file: file.to_path_buf(),
            field: "davis (struct with dvs.x, dvs.y, dvs.p, dvs.t) or top-level variables x, y, p, t".into(),
            present: listing(src, &[])?,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::mat::{
        MatClass, MatValue, NumericArray, NumericData, StoredType, StructArray, V5Options, V73Options, write_v5,
        write_v73,
    };
    use crate::{IoError, ReadOptions, read_recording_bytes};

    fn arr(dims: Vec<usize>, v: Vec<f64>) -> MatValue {
        MatValue::Numeric(NumericArray {
            class: MatClass::Double,
            stored: StoredType::Double,
            dims,
            data: NumericData::F64(v),
        })
    }

    fn st(fields: Vec<(&str, MatValue)>) -> MatValue {
        let (names, vals): (Vec<_>, Vec<_>) = fields.into_iter().map(|(n, v)| (n.to_string(), v)).unzip();
        MatValue::Struct(StructArray { dims: vec![1, 1], field_names: names, elements: vec![vals] })
    }

    /// A davis struct of 6 events whose x has the shape `x_dims`.
    fn davis(x_dims: Vec<usize>) -> Vec<(String, MatValue)> {
        let dvs = st(vec![
            ("x", arr(x_dims, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0])),
            ("y", arr(vec![6, 1], vec![1.0, 1.0, 2.0, 2.0, 3.0, 3.0])),
            ("p", arr(vec![6, 1], vec![0.0, 1.0, 0.0, 1.0, 0.0, 1.0])),
            ("t", arr(vec![6, 1], vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6])),
        ]);
        vec![("davis".into(), st(vec![("dvs", dvs), ("size", arr(vec![1, 2], vec![4.0, 8.0]))]))]
    }

    fn read_v5(vars: &[(String, MatValue)]) -> Result<crate::Loaded, IoError> {
        let mut out = Vec::new();
        write_v5(&mut out, vars, &V5Options { compress: false, ..V5Options::default() }).unwrap();
        read_recording_bytes(out, Path::new("m.mat"), &ReadOptions::default())
    }

    fn read_v73(vars: &[(String, MatValue)]) -> Result<crate::Loaded, IoError> {
        let mut out = Vec::new();
        write_v73(&mut out, vars, &V73Options::default()).unwrap();
        read_recording_bytes(out, Path::new("m.mat"), &ReadOptions::default())
    }

    #[test]
    fn an_event_field_that_is_a_matrix_is_refused_not_flattened() {
        for read in [read_v5, read_v73] {
            for good in [vec![6, 1], vec![1, 6]] {
                assert_eq!(read(&davis(good)).unwrap().recording.events().len(), 6);
            }
            let e = read(&davis(vec![2, 3])).unwrap_err();
            let msg = e.to_string();
            assert!(
                matches!(&e, IoError::Shape { field, dims, .. } if field == "davis.dvs.x" && *dims == [2, 3]),
                "{msg}"
            );
            assert_eq!(
                msg,
                "m.mat: `davis.dvs.x` is a 2x3 array, expected a vector (N x 1 or 1 x N) with one value per event"
            );
        }
    }

    #[test]
    fn a_v73_dataset_of_a_type_matlab_does_not_write_names_its_storage() {
        use hdf5_pure::{AttrValue, Datatype, DatatypeByteOrder, FloatingPointLayout};
        let half = Datatype::FloatingPoint {
            size: 2,
            byte_order: DatatypeByteOrder::LittleEndian,
            layout: FloatingPointLayout {
                bit_offset: 0,
                bit_precision: 16,
                exponent_location: 10,
                exponent_size: 5,
                mantissa_location: 0,
                mantissa_size: 10,
                exponent_bias: 15,
            },
        };
        let class = |c: &str| AttrValue::String(c.into());
        let mut fb = hdf5_pure::FileBuilder::new();
        fb.with_userblock(512);
        let mut davis = fb.create_group("davis");
        davis.set_attr("MATLAB_class", class("struct"));
        let mut dvs = davis.create_group("dvs");
        dvs.set_attr("MATLAB_class", class("struct"));
        // x as IEEE half floats 1.0 and 2.0, labelled double
        dvs.create_dataset("x")
            .with_raw_data(half, vec![0x00, 0x3c, 0x00, 0x40], 2)
            .with_shape(&[1, 2])
            .set_attr("MATLAB_class", class("double"));
        for f in ["y", "p", "t"] {
            dvs.create_dataset(f)
                .with_f64_data(&[1.0, 1.0])
                .with_shape(&[1, 2])
                .set_attr("MATLAB_class", class("double"));
        }
        davis.add_group(dvs.finish());
        fb.add_group(davis.finish());
        let mut bytes = fb.finish().unwrap();
        let mut head = [b' '; 128];
        head[..30].copy_from_slice(b"MATLAB 7.3 MAT-file, test only");
        head[116..124].fill(0);
        head[124..].copy_from_slice(&[0x00, 0x02, b'I', b'M']);
        bytes[..128].copy_from_slice(&head);
        let e = read_recording_bytes(bytes, Path::new("h.mat"), &ReadOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, IoError::UnsupportedClass { .. }), "{msg}");
        // not "has class double, expected ... double"
        assert!(msg.starts_with("h.mat: `davis.dvs.x` has class double stored as HDF5 "), "{msg}");
        assert!(msg.contains("which MATLAB does not write"), "{msg}");
    }
}
