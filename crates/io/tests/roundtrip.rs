//! Writers against readers: every output format read back gives the same
//! recording, and the reader's detections on evtrack's own files are the
//! documented ones (seconds, 1-based, {0,1}, [height width]).

use evtrack_core::{Event, Recording, Resolution};
use evtrack_io::mat::{MatValue, parse_v5};
use evtrack_io::{
    CoordinateBase, InFormat, OutFormat, PolarityEncoding, ReadOptions, TimeUnit, read_recording, write_recording,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random(seed: u64, n: usize, t0: i64, res: Resolution, aps: usize) -> Recording {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut t = t0;
    let ev = (0..n)
        .map(|_| {
            t += rng.gen_range(0..40);
            Event::new(t, rng.gen_range(0..res.width), rng.gen_range(0..res.height), rng.gen_bool(0.5))
        })
        .collect();
    let aps_t = (0..aps as i64).map(|k| t0 + 5_000 * k + 17).collect();
    Recording::new(res, ev, aps_t).unwrap()
}

const ALL: &[(OutFormat, &str)] = &[
    (OutFormat::MatV5, "mat"),
    (OutFormat::MatV7, "mat"),
    (OutFormat::MatV73, "mat"),
    (OutFormat::MatV73Deflate, "mat"),
    (OutFormat::Text, "txt"),
    (OutFormat::Csv, "csv"),
];

#[test]
fn every_format_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("small", random(1, 3000, 0, Resolution::DAVIS346, 12)),
        // Absolute DV-style timestamps (us since 1970): double seconds must still come back exactly.
        ("absolute", random(2, 2000, 1_700_000_000_123_456, Resolution::DAVIS346, 5)),
        ("odd sensor", random(3, 500, 42, Resolution::new(17, 300), 0)),
    ];
    for (label, rec) in &cases {
        for (i, (fmt, ext)) in ALL.iter().enumerate() {
            let p = dir.path().join(format!("{}_{i}.{ext}", label.replace(' ', "_")));
            write_recording(&p, rec, *fmt).unwrap();
            let back = read_recording(&p, &ReadOptions::default()).unwrap_or_else(|e| panic!("{label} {fmt:?}: {e}"));
            let r = &back.report;
            let want_aps: &[i64] =
                if matches!(fmt, OutFormat::Text | OutFormat::Csv) { &[] } else { rec.aps_timestamps() };
            assert_eq!(back.recording.events(), rec.events(), "{label} {fmt:?}");
            assert_eq!(back.recording.aps_timestamps(), want_aps, "{label} {fmt:?}");
            if *fmt != OutFormat::Csv {
                // CSV carries no resolution: it is inferred from the coordinates there.
                assert_eq!(back.recording.resolution(), rec.resolution(), "{label} {fmt:?}: {}", r.resolution.reason);
            }
            assert_eq!(r.time_unit.value, TimeUnit::Seconds, "{label} {fmt:?}: {}", r.time_unit.reason);
            assert!(r.sorted.is_none());
            match fmt {
                OutFormat::Text | OutFormat::Csv => {
                    assert_eq!(r.format, InFormat::Text);
                    assert_eq!(r.coordinate_base.value, CoordinateBase::Zero);
                }
                _ => {
                    assert_eq!(r.coordinate_base.value, CoordinateBase::One, "{}", r.coordinate_base.reason);
                    assert_eq!(r.polarity.value, PolarityEncoding::ZeroOne);
                    let v73 = matches!(fmt, OutFormat::MatV73 | OutFormat::MatV73Deflate);
                    assert_eq!(r.format, if v73 { InFormat::MatV73 } else { InFormat::MatV5 });
                }
            }
        }
    }
}

#[test]
fn level5_writer_compacts_like_matlab_and_compresses_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let rec = random(4, 1000, 0, Resolution::DAVIS346, 3);
    let (plain, packed) = (dir.path().join("v5.mat"), dir.path().join("v7.mat"));
    write_recording(&plain, &rec, OutFormat::MatV5).unwrap();
    write_recording(&packed, &rec, OutFormat::MatV7).unwrap();
    let a = std::fs::read(&plain).unwrap();
    let b = std::fs::read(&packed).unwrap();
    assert!(b.len() < a.len(), "compressed {} vs {}", b.len(), a.len());
    let m = parse_v5(&a, &plain).unwrap();
    assert!(!m.compressed && parse_v5(&b, &packed).unwrap().compressed);
    let stored = |path: &[&str]| match m.get(path) {
        Some(MatValue::Numeric(n)) => (n.class.name(), n.stored.name()),
        other => panic!("{path:?}: {other:?}"),
    };
    assert_eq!(stored(&["davis", "dvs", "x"]), ("double", "uint16"));
    assert_eq!(stored(&["davis", "dvs", "p"]), ("double", "uint8"));
    assert_eq!(stored(&["davis", "dvs", "t"]), ("double", "double"));
    assert_eq!(stored(&["davis", "size"]), ("double", "uint16"));
}

#[test]
fn whole_second_timestamps_are_written_as_int64_microseconds() {
    // 0 s, 1 s, 2 s as double seconds would read back as ambiguous whole numbers.
    let ev = vec![Event::new(0, 1, 1, true), Event::new(1_000_000, 2, 2, false), Event::new(2_000_000, 3, 3, true)];
    let rec = Recording::new(Resolution::new(8, 8), ev, vec![]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (fmt, name) in [(OutFormat::MatV7, "a.mat"), (OutFormat::MatV73, "b.mat")] {
        let p = dir.path().join(name);
        write_recording(&p, &rec, fmt).unwrap();
        let back = read_recording(&p, &ReadOptions::default()).unwrap();
        assert_eq!(back.recording, rec);
        assert_eq!(back.report.time_unit.value, TimeUnit::Microseconds);
        let t = back.report.fields.iter().find(|f| f.name == "davis.dvs.t").unwrap();
        assert_eq!(t.class, "int64");
    }
}

#[test]
fn v73_output_has_the_matlab_layout() {
    let dir = tempfile::tempdir().unwrap();
    let rec = random(5, 100, 0, Resolution::DAVIS346, 2);
    let p = dir.path().join("layout.mat");
    write_recording(&p, &rec, OutFormat::MatV73).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    assert!(bytes.starts_with(b"MATLAB 7.3 MAT-file"));
    assert_eq!(&bytes[124..128], b"\x00\x02IM");
    assert_eq!(&bytes[512..520], b"\x89HDF\r\n\x1a\n");
    let f = hdf5_pure::File::open(&p).unwrap();
    let class = |attrs: std::collections::HashMap<String, hdf5_pure::AttrValue>| {
        attrs.get("MATLAB_class").and_then(|a| a.as_str().map(str::to_string)).unwrap()
    };
    assert_eq!(class(f.group("davis").unwrap().attrs().unwrap()), "struct");
    assert_eq!(class(f.group("davis/dvs").unwrap().attrs().unwrap()), "struct");
    for name in ["x", "y", "p", "t"] {
        let ds = f.dataset(&format!("davis/dvs/{name}")).unwrap();
        assert_eq!(ds.shape().unwrap(), vec![1, 100], "{name}: MATLAB 100 x 1 is HDF5 1 x 100");
        assert_eq!(class(ds.attrs().unwrap()), "double");
    }
    assert_eq!(f.dataset("davis/size").unwrap().read_f64().unwrap(), vec![260.0, 346.0]);
}
