//! The committed MAT fixtures (written by scipy, h5py and an independent
//! big-endian writer; see fixtures/mat/gen_mat.py) against their golden manifests.

use std::path::{Path, PathBuf};

use evtrack_io::mat::{MatValue, NumericData, parse_v5};
use evtrack_io::{ReadOptions, read_recording};
use serde_json::Value;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/mat")
}

fn fnv(bytes: impl IntoIterator<Item = u8>) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn manifest(name: &str) -> Value {
    let text = std::fs::read_to_string(dir().join(format!("{name}.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn f64_digest(d: &NumericData) -> String {
    let v: Vec<f64> = (0..d.len()).map(|i| d.get_f64(i).unwrap()).collect();
    fnv(v.iter().flat_map(|x| x.to_le_bytes()))
}

const DAVIS: &[&str] = &["davis_v5.mat", "davis_v7.mat", "davis_v73.mat", "davis_be_compact.mat", "top_level_int.mat"];

#[test]
fn recordings_match_their_manifests() {
    for name in DAVIS {
        let m = manifest(name);
        let loaded =
            read_recording(&dir().join(name), &ReadOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (rec, rep) = (&loaded.recording, &loaded.report);
        let r = serde_json::to_value(rep).unwrap();
        assert_eq!(r["format"], m["format"], "{name}");
        for key in ["events", "width", "height", "t_first_us", "t_last_us", "aps_frames"] {
            assert_eq!(r[key], m[key], "{name}: {key}");
        }
        assert_eq!(r["time_unit"]["value"], m["time_unit"], "{name}: {}", rep.time_unit.reason);
        assert_eq!(r["coordinate_base"]["value"], m["coordinate_base"], "{name}: {}", rep.coordinate_base.reason);
        assert_eq!(r["polarity"]["value"], m["polarity"], "{name}: {}", rep.polarity.reason);
        for (field, want) in m["fields"].as_object().unwrap() {
            let got =
                rep.fields.iter().find(|f| f.name == *field).unwrap_or_else(|| panic!("{name}: no field {field}"));
            assert_eq!(got.class, want["class"].as_str().unwrap(), "{name}: {field} class");
            assert_eq!(got.stored, want["stored"].as_str().unwrap(), "{name}: {field} stored");
            assert_eq!(got.count as u64, want["count"].as_u64().unwrap(), "{name}: {field} count");
        }
        let ev = rec.events();
        let d = &m["decoded"];
        assert_eq!(fnv(ev.iter().flat_map(|e| e.t.to_le_bytes())), d["t"], "{name}: t");
        assert_eq!(fnv(ev.iter().flat_map(|e| e.x.to_le_bytes())), d["x"], "{name}: x");
        assert_eq!(fnv(ev.iter().flat_map(|e| e.y.to_le_bytes())), d["y"], "{name}: y");
        assert_eq!(fnv(ev.iter().map(|e| u8::from(e.p))), d["p"], "{name}: p");
        assert_eq!(fnv(rec.aps_timestamps().iter().flat_map(|t| t.to_le_bytes())), d["aps_t"], "{name}: aps_t");
    }
}

#[test]
fn level5_trees_hold_the_manifest_values() {
    for name in DAVIS.iter().copied().chain(["classes_v5.mat", "numeric_v7.mat"]).filter(|n| !n.contains("v73")) {
        let m = manifest(name);
        let bytes = std::fs::read(dir().join(name)).unwrap();
        let mat = parse_v5(&bytes, Path::new(name)).unwrap();
        for (field, want) in m["fields"].as_object().unwrap() {
            let path: Vec<&str> = field.split('.').collect();
            let Some(MatValue::Numeric(a)) = mat.get(&path) else { panic!("{name}: {field} is not numeric") };
            assert_eq!(a.class.name(), want["class"].as_str().unwrap(), "{name}: {field}");
            assert_eq!(a.stored.name(), want["stored"].as_str().unwrap(), "{name}: {field}");
            assert_eq!(f64_digest(&a.data), want["fnv1a64_f64"].as_str().unwrap(), "{name}: {field} values");
            if let Some(dims) = want.get("dims") {
                let dims: Vec<usize> = dims.as_array().unwrap().iter().map(|d| d.as_u64().unwrap() as usize).collect();
                assert_eq!(a.dims, dims, "{name}: {field} dims");
            }
        }
    }
}

#[test]
fn classes_fixture_chars_structs_and_cells() {
    let bytes = std::fs::read(dir().join("classes_v5.mat")).unwrap();
    let mat = parse_v5(&bytes, Path::new("classes_v5.mat")).unwrap();
    assert!(matches!(mat.get(&["a_char"]), Some(MatValue::Char { text, .. }) if text == "hello evtrack"));
    assert!(matches!(mat.get(&["a_struct", "inner", "name"]), Some(MatValue::Char { text, .. }) if text == "deep"));
    let Some(MatValue::Numeric(v)) = mat.get(&["a_struct", "inner", "value"]) else { panic!("nested value") };
    assert_eq!(v.data, NumericData::F64(vec![1.5, 2.5]));
    let Some(MatValue::Cell { elements, dims }) = mat.get(&["a_cell"]) else { panic!("cell") };
    assert_eq!(dims, &vec![1, 2]);
    assert!(matches!(&elements[1], MatValue::Char { text, .. } if text == "text"));
}

#[test]
fn numeric_arrays_agree_with_the_matfile_oracle() {
    // matfile (an independent parser, numeric arrays only) must decode every array to the same values.
    let m = manifest("numeric_v7.mat");
    let bytes = std::fs::read(dir().join("numeric_v7.mat")).unwrap();
    let mat = parse_v5(&bytes, Path::new("numeric_v7.mat")).unwrap();
    assert!(mat.compressed);
    let oracle = matfile::MatFile::parse(&bytes[..]).unwrap();
    let mut compared = 0;
    for (name, _) in m["fields"].as_object().unwrap() {
        let Some(arr) = oracle.find_by_name(name) else { continue };
        let theirs: Vec<f64> = match arr.data() {
            matfile::NumericData::Int8 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::UInt8 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::Int16 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::UInt16 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::Int32 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::UInt32 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::Int64 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::UInt64 { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::Single { real, .. } => real.iter().map(|&v| v as f64).collect(),
            matfile::NumericData::Double { real, .. } => real.clone(),
        };
        let Some(MatValue::Numeric(mine)) = mat.get(&[name]) else { panic!("{name}") };
        let mine: Vec<f64> = (0..mine.data.len()).map(|i| mine.data.get_f64(i).unwrap()).collect();
        assert_eq!(mine, theirs, "{name}");
        assert_eq!(arr.size(), &mat_dims(&mat, name), "{name} dims");
        compared += 1;
    }
    assert!(compared >= 10, "the oracle compared {compared} arrays");
}

fn mat_dims(mat: &evtrack_io::mat::MatFile, name: &str) -> Vec<usize> {
    match mat.get(&[name]) {
        Some(MatValue::Numeric(a)) => a.dims.clone(),
        _ => Vec::new(),
    }
}
