//! Bad input, one test each: a clear error naming what is wrong, never a panic.

use std::path::Path;

use evtrack_io::mat::{MatClass, MatValue, NumericArray, NumericData, StoredType, StructArray, V5Options, write_v5};
use evtrack_io::{IoError, ReadOptions, read_recording, read_recording_bytes};

fn col(v: &[f64]) -> MatValue {
    MatValue::Numeric(NumericArray {
        class: MatClass::Double,
        stored: StoredType::Double,
        dims: vec![v.len(), 1],
        data: NumericData::F64(v.to_vec()),
    })
}

fn st(fields: Vec<(&str, MatValue)>) -> MatValue {
    let (names, vals): (Vec<_>, Vec<_>) = fields.into_iter().map(|(n, v)| (n.to_string(), v)).unzip();
    MatValue::Struct(StructArray { dims: vec![1, 1], field_names: names, elements: vec![vals] })
}

/// A davis struct with dvs fields given, size [4 5] (4 rows, 5 columns).
fn davis(dvs: Vec<(&str, MatValue)>) -> Vec<u8> {
    let d = st(vec![("dvs", st(dvs)), ("size", col(&[4.0, 5.0]))]);
    mat(vec![("davis", d)])
}

fn mat(vars: Vec<(&str, MatValue)>) -> Vec<u8> {
    let vars: Vec<(String, MatValue)> = vars.into_iter().map(|(n, v)| (n.to_string(), v)).collect();
    let mut out = Vec::new();
    write_v5(&mut out, &vars, &V5Options { compress: false, ..V5Options::default() }).unwrap();
    out
}

fn good_dvs() -> Vec<(&'static str, MatValue)> {
    vec![
        ("x", col(&[1.0, 2.0, 5.0])),
        ("y", col(&[1.0, 4.0, 2.0])),
        ("p", col(&[0.0, 1.0, 1.0])),
        ("t", col(&[0.1, 0.2, 0.25])),
    ]
}

fn read(bytes: Vec<u8>) -> Result<evtrack_io::Loaded, IoError> {
    read_recording_bytes(bytes, Path::new("test.mat"), &ReadOptions::default())
}

fn with(mut dvs: Vec<(&'static str, MatValue)>, name: &str, v: MatValue) -> Vec<(&'static str, MatValue)> {
    for f in &mut dvs {
        if f.0 == name {
            f.1 = v.clone();
        }
    }
    dvs
}

#[test]
fn the_good_file_reads() {
    let l = read(davis(good_dvs())).unwrap();
    assert_eq!(l.recording.events().len(), 3);
    assert_eq!((l.report.width, l.report.height), (5, 4));
}

#[test]
fn not_a_mat_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("notes.mat");
    std::fs::write(&p, b"this is not a MAT file, just some text that is long enough to fill a header").unwrap();
    let e = read_recording(&p, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::NotMat { .. }), "{e}");
    assert!(e.to_string().contains("notes.mat") && e.to_string().contains("not a MAT file"), "{e}");
}

#[test]
fn truncated_file() {
    let bytes = davis(good_dvs());
    for cut in [130, bytes.len() / 2, bytes.len() - 9] {
        let e = read(bytes[..cut].to_vec()).unwrap_err();
        assert!(matches!(e, IoError::Truncated { .. }), "cut at {cut}: {e}");
        assert!(e.to_string().contains("truncated"), "{e}");
    }
}

#[test]
fn unsupported_class() {
    let dvs = with(good_dvs(), "x", MatValue::Char { dims: vec![1, 3], text: "abc".into() });
    let e = read(davis(dvs)).unwrap_err();
    let IoError::UnsupportedClass { field, class, .. } = &e else { panic!("{e}") };
    assert_eq!((field.as_str(), class.as_str()), ("davis.dvs.x", "char"));
    assert!(e.to_string().contains("expected a numeric"), "{e}");
}

#[test]
fn missing_struct_or_field_lists_what_is_present() {
    let dvs: Vec<_> = good_dvs().into_iter().filter(|(n, _)| *n != "p").collect();
    let e = read(davis(dvs)).unwrap_err();
    let IoError::MissingField { field, present, .. } = &e else { panic!("{e}") };
    assert_eq!(field, "davis.dvs.p");
    assert_eq!(present.len(), 3, "{present:?}");
    assert!(present[0].starts_with("davis.dvs.x (double"), "{present:?}");
    // No davis struct and no top-level x, y, p, t at all.
    let e = read(mat(vec![("events", col(&[1.0])), ("label", MatValue::Char { dims: vec![1, 2], text: "hi".into() })]))
        .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("missing `davis") && msg.contains("events (double") && msg.contains("label (char)"), "{msg}");
}

#[test]
fn differing_field_lengths() {
    let e = read(davis(with(good_dvs(), "y", col(&[1.0, 2.0])))).unwrap_err();
    let IoError::LengthMismatch { lengths, .. } = &e else { panic!("{e}") };
    assert!(lengths.contains(&("davis.dvs.y".to_string(), 2)) && lengths.contains(&("davis.dvs.x".to_string(), 3)));
    assert!(e.to_string().contains("davis.dvs.y has 2"), "{e}");
}

#[test]
fn nan_and_inf() {
    let e = read(davis(with(good_dvs(), "t", col(&[0.1, f64::NAN, 0.3])))).unwrap_err();
    assert!(matches!(&e, IoError::NonFinite { field, index: 1, .. } if field == "davis.dvs.t"), "{e}");
    let e = read(davis(with(good_dvs(), "x", col(&[1.0, f64::INFINITY, 2.0])))).unwrap_err();
    assert!(matches!(&e, IoError::NonFinite { field, index: 1, .. } if field == "davis.dvs.x"), "{e}");
    assert!(e.to_string().contains("expected a finite number"), "{e}");
}

#[test]
fn coordinates_outside_the_sensor() {
    // size [4 5]: width 5, 1-based; x = 9 cannot be on it.
    let e = read(davis(with(good_dvs(), "x", col(&[1.0, 9.0, 2.0])))).unwrap_err();
    let IoError::OutOfSensor { index, x, width, height, detail, .. } = &e else { panic!("{e}") };
    assert_eq!((*index, *x, *width, *height), (1, 9, 5, 4));
    assert!(detail.contains("davis.size"), "{detail}");
    // Negative and fractional coordinates are refused as values.
    let e = read(davis(with(good_dvs(), "y", col(&[1.0, -2.0, 2.0])))).unwrap_err();
    assert!(matches!(&e, IoError::BadValue { field, index: 1, .. } if field == "davis.dvs.y"), "{e}");
    let e = read(davis(with(good_dvs(), "y", col(&[1.0, 2.5, 2.0])))).unwrap_err();
    assert!(e.to_string().contains("whole, non-negative pixel coordinate"), "{e}");
}

#[test]
fn timestamps_going_backwards_and_the_sort_option() {
    let bytes = davis(with(good_dvs(), "t", col(&[0.3, 0.2, 0.25])));
    let e = read(bytes.clone()).unwrap_err();
    let IoError::Unsorted { index, prev_us, t_us, .. } = &e else { panic!("{e}") };
    assert_eq!((*index, *prev_us, *t_us), (1, 300_000, 200_000));
    assert!(e.to_string().contains("--sort"), "{e}");
    let opts = ReadOptions { sort: true, ..ReadOptions::default() };
    let l = read_recording_bytes(bytes, Path::new("test.mat"), &opts).unwrap();
    let ts: Vec<i64> = l.recording.events().iter().map(|e| e.t).collect();
    assert_eq!(ts, vec![200_000, 250_000, 300_000]);
    // Stable: the event with x = 1 (file index 0) moved to the end with its own coordinates.
    assert_eq!(l.recording.events()[2].x, 0);
    assert_eq!(l.report.sorted.unwrap().first_backwards_index, 1);
}

#[test]
fn empty_recording() {
    let dvs = vec![("x", col(&[])), ("y", col(&[])), ("p", col(&[])), ("t", col(&[]))];
    let e = read(davis(dvs)).unwrap_err();
    assert!(matches!(e, IoError::Empty { .. }), "{e}");
    assert!(e.to_string().contains("no events"), "{e}");
}

#[test]
fn absurd_sizes_in_headers_allocate_nothing() {
    let good = davis(good_dvs());
    // 1. The first element claims 4 GiB.
    let mut b = good.clone();
    b[132..136].copy_from_slice(&0xffff_fff0u32.to_le_bytes());
    let e = read(b).unwrap_err();
    assert!(matches!(e, IoError::Truncated { needed: 0xffff_fff0, .. }), "{e}");
    // 2. The davis struct claims 2^31 x 2^31 elements (its dimensions are the data at bytes 160..168).
    let mut b = good.clone();
    assert_eq!(&b[152..168], &[5, 0, 0, 0, 8, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
    b[160..168].copy_from_slice(&[0xff, 0xff, 0xff, 0x7f, 0xff, 0xff, 0xff, 0x7f]);
    let e = read(b).unwrap_err();
    assert!(matches!(e, IoError::AbsurdSize { .. }), "{e}");
    // 3. A compressed variable claiming more bytes than the file has.
    let vars = vec![("x".to_string(), col(&[1.0; 64]))];
    let mut z = Vec::new();
    write_v5(&mut z, &vars, &V5Options::default()).unwrap();
    z[132..136].copy_from_slice(&0x7fff_ffffu32.to_le_bytes());
    let e = read(z).unwrap_err();
    assert!(matches!(e, IoError::Truncated { .. }), "{e}");
}

#[test]
fn ambiguous_time_unit_asks_for_an_override() {
    // Whole numbers up to 3: seconds or microseconds?
    let e = read(davis(with(good_dvs(), "t", col(&[1.0, 2.0, 3.0])))).unwrap_err();
    assert!(matches!(e, IoError::Ambiguous { .. }) && e.to_string().contains("--time-unit"), "{e}");
    let opts = ReadOptions { time_unit: Some(evtrack_io::TimeUnit::Seconds), ..ReadOptions::default() };
    let l =
        read_recording_bytes(davis(with(good_dvs(), "t", col(&[1.0, 2.0, 3.0]))), Path::new("t.mat"), &opts).unwrap();
    assert_eq!(l.recording.events()[2].t, 3_000_000);
}

#[test]
fn polarity_outside_the_known_encodings() {
    let e = read(davis(with(good_dvs(), "p", col(&[0.0, 7.0, 1.0])))).unwrap_err();
    assert!(matches!(&e, IoError::BadValue { field, index: 1, .. } if field == "davis.dvs.p"), "{e}");
}

#[test]
fn a_size_of_three_values_is_read_only_with_a_channel_count() {
    let sized = |size: &[f64]| mat(vec![("davis", st(vec![("dvs", st(good_dvs())), ("size", col(size))]))]);
    // [height width channels], as MATLAB's size() of a grey or RGB frame gives it: read, with a note
    for c in [1.0, 3.0] {
        let l = read(sized(&[4.0, 5.0, c])).unwrap();
        assert_eq!((l.recording.resolution().width, l.recording.resolution().height), (5, 4));
        assert!(l.report.notes.iter().any(|n| n.contains("davis.size has three values")), "{:?}", l.report.notes);
    }
    // anything else names the field and the value at fault
    let e = read(sized(&[4.0, 5.0, 7.0])).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("davis.size") && msg.contains('7') && msg.contains("[height width channels]"), "{msg}");
    for size in [&[4.0][..], &[4.0, 5.0, 1.0, 1.0]] {
        let e = read(sized(size)).unwrap_err().to_string();
        assert!(e.contains(&format!("{} values", size.len())) && e.contains("two values [height width]"), "{e}");
    }
}

/// The double-column checks run as one pass with the first bad value looked for afterwards: the
/// error names that first value (the kind of its own fault, not of a later value's), for every
/// column and fault.
#[test]
fn the_first_bad_value_of_a_column_is_the_one_named() {
    let field = |e: &IoError| match e {
        IoError::NonFinite { field, index, .. } => format!("non-finite {field}[{index}]"),
        IoError::BadValue { field, index, .. } => format!("bad {field}[{index}]"),
        other => format!("other: {other}"),
    };
    let cases: [(&str, &[f64], &str); 13] = [
        ("x", &[1.0, 2.5, f64::NAN], "bad davis.dvs.x[1]"),
        ("x", &[1.0, f64::NAN, 2.5], "non-finite davis.dvs.x[1]"),
        ("x", &[1.0, 2.0, 65536.0], "bad davis.dvs.x[2]"),
        ("x", &[1.0, f64::NEG_INFINITY, -1.0], "non-finite davis.dvs.x[1]"),
        ("y", &[1.0, 1e300, 2.0], "bad davis.dvs.y[1]"),
        ("p", &[0.0, 0.5, f64::NAN], "bad davis.dvs.p[1]"),
        ("p", &[0.0, f64::INFINITY, 0.5], "non-finite davis.dvs.p[1]"),
        ("p", &[0.0, 1.0, 300.0], "bad davis.dvs.p[2]"),
        ("p", &[0.0, 1.0, -2.0], "bad davis.dvs.p[2]"),
        ("t", &[0.1, 0.2, f64::NAN], "non-finite davis.dvs.t[2]"),
        // (the unit's detection sees every time first: a NaN anywhere is named before a time too
        // large for microseconds)
        ("t", &[0.1, 1e300, f64::NAN], "non-finite davis.dvs.t[2]"),
        ("t", &[0.1, 1e300, 0.3], "bad davis.dvs.t[1]"),
        ("t", &[f64::INFINITY, 1e300, 0.3], "non-finite davis.dvs.t[0]"),
    ];
    for (name, v, want) in cases {
        let e = read(davis(with(good_dvs(), name, col(v)))).unwrap_err();
        assert_eq!(field(&e), want, "{name} = {v:?}: {e}");
        // (1e300 shown as such, not as three hundred digits)
        assert!(e.to_string().len() < 200, "{e}");
    }
    // an encoding given: a value outside it is named (the column is not detected first)
    let opts = ReadOptions { polarity: Some(evtrack_io::PolarityEncoding::ZeroOne), ..ReadOptions::default() };
    let bytes = davis(with(good_dvs(), "p", col(&[0.0, 1.0, 2.0])));
    let e = read_recording_bytes(bytes, Path::new("test.mat"), &opts).unwrap_err();
    assert_eq!(field(&e), "bad davis.dvs.p[2]", "{e}");
    // a time unit given: the conversion's own check names the first bad time (nothing detected
    // first)
    let opts = ReadOptions { time_unit: Some(evtrack_io::TimeUnit::Seconds), ..ReadOptions::default() };
    for (v, want) in [
        (&[0.1, 1e300, f64::NAN][..], "bad davis.dvs.t[1]"),
        (&[0.1, f64::NAN, 1e300], "non-finite davis.dvs.t[1]"),
        (&[0.1, 0.2, f64::NEG_INFINITY], "non-finite davis.dvs.t[2]"),
        (&[-1e300, 0.2, 0.3], "bad davis.dvs.t[0]"),
    ] {
        let e = read_recording_bytes(davis(with(good_dvs(), "t", col(v))), Path::new("test.mat"), &opts).unwrap_err();
        assert_eq!(field(&e), want, "t = {v:?}: {e}");
    }
    // and the good values convert as before: times rounded half away from zero (residual
    // reported), coordinates and polarities as given
    let dvs = vec![
        ("x", col(&[1.0, 2.0, 5.0])),
        ("y", col(&[1.0, 4.0, 2.0])),
        ("p", col(&[-1.0, 1.0, -1.0])),
        ("t", col(&[0.0000025, 0.0000035, 0.25])),
    ];
    let l = read(davis(dvs)).unwrap();
    let t: Vec<i64> = l.recording.events().iter().map(|e| e.t).collect();
    assert_eq!(t, [3, 4, 250_000]);
    let p: Vec<bool> = l.recording.events().iter().map(|e| e.p).collect();
    assert_eq!(p, [false, true, false]);
    assert!((l.report.max_time_rounding_us - 0.5).abs() < 1e-6, "{}", l.report.max_time_rounding_us);
}
