//! The real third-party recordings of `../shared/data` (never copied into the
//! repository): the tonic DVXplorer AEDAT4 sample decodes to its documented
//! figures and survives a MAT v7.3 round trip unchanged.

use evtrack_io::{OutFormat, ReadOptions, read_recording, write_recording};
use evtrack_tests::shared_data;

#[test]
fn tonic_dvxplorer_aedat4_decodes_and_round_trips() {
    let Some(dir) = shared_data() else { return };
    let path = dir.join("tonic_dvxplorer_sample.aedat4");
    if !path.is_file() {
        eprintln!("SKIPPED: {} is absent", path.display());
        return;
    }
    let rec = read_recording(&path, &ReadOptions::default()).unwrap().recording;
    // ../shared/data/README.md: 111,954 events in 0.59 s, DVXplorer 320 x 240.
    assert_eq!(rec.events().len(), 111_954);
    assert_eq!((rec.resolution().width, rec.resolution().height), (320, 240));
    let (t0, t1) = rec.time_range().unwrap();
    assert!((580_000..600_000).contains(&(t1 - t0)), "duration {} us", t1 - t0);
    let on = rec.events().iter().filter(|e| e.p).count();
    assert!(on > 0 && on < rec.events().len(), "both polarities present");

    let tmp = tempfile::tempdir().unwrap();
    let mat = tmp.path().join("tonic.mat");
    write_recording(&mat, &rec, OutFormat::MatV73).unwrap();
    let back = read_recording(&mat, &ReadOptions::default()).unwrap().recording;
    assert!(back.events() == rec.events(), "events differ after the MAT v7.3 round trip");
    assert_eq!(back.resolution(), rec.resolution());
}

/// `../shared/data/<name>`, or `None` (with a SKIPPED line) when it is absent.
fn shared_file(name: &str) -> Option<std::path::PathBuf> {
    let path = shared_data()?.join(name);
    if !path.is_file() {
        eprintln!("SKIPPED: {} is absent", path.display());
        return None;
    }
    Some(path)
}

/// The structured array of `expelliarmus_evt3_sample_decoded.npy` (t: i64, x: i16, y: i16, p: u8, then 3
/// padding bytes: 16-byte records), read after checking its header says exactly that.
fn read_npy_events(path: &std::path::Path) -> Vec<(i64, u16, u16, bool)> {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..6], b"\x93NUMPY", "{}: not an .npy file", path.display());
    let (hlen, start) = match b[6] {
        1 => (u16::from_le_bytes([b[8], b[9]]) as usize, 10),
        _ => (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12),
    };
    let header = std::str::from_utf8(&b[start..start + hlen]).unwrap();
    let layout =
        "'descr': [('t', '<i8'), ('x', '<i2'), ('y', '<i2'), ('p', '|u1'), ('', '|V3')], 'fortran_order': False";
    assert!(header.contains(layout), "unexpected .npy layout: {header}");
    b[start + hlen..]
        .chunks_exact(16)
        .map(|r| {
            let t = i64::from_le_bytes(r[..8].try_into().unwrap());
            let (x, y) = (i16::from_le_bytes([r[8], r[9]]), i16::from_le_bytes([r[10], r[11]]));
            (t, x as u16, y as u16, r[12] == 1)
        })
        .collect()
}

/// The EVT 3.0 sample against expelliarmus's decoding of it: the same events in the same order
/// (pixels and polarities), and timestamps that differ only by expelliarmus's time-low overflow
/// count (4096 us for every time-low word below the one before it; see `evtrack_io`'s EVT docs).
#[test]
fn prophesee_evt3_sample_matches_the_reference_decoding() {
    let (Some(raw), Some(npy)) =
        (shared_file("expelliarmus_evt3_sample.raw"), shared_file("expelliarmus_evt3_sample_decoded.npy"))
    else {
        return;
    };
    let loaded = read_recording(&raw, &ReadOptions::default()).unwrap();
    let rec = &loaded.recording;
    assert_eq!(loaded.report.format.to_string(), "evt3");
    // ../shared/data/README.md: 219,596 events in 9 ms, 1280 x 720
    assert_eq!((rec.resolution().width, rec.resolution().height), (1280, 720));
    let reference = read_npy_events(&npy);
    assert_eq!(rec.events().len(), 219_596);
    assert_eq!(reference.len(), rec.events().len());
    let (t0, t1) = rec.time_range().unwrap();
    assert_eq!((t0, t1 - t0), (11_718_656, 8801), "first time and duration in us");

    // the time-low words below their predecessor, counted the way expelliarmus does, as its
    // decoder reaches each event
    let bytes = std::fs::read(&raw).unwrap();
    // the words after the header's `%` lines
    let mut header = 0;
    while bytes[header] == b'%' {
        header += bytes[header..].iter().position(|&c| c == b'\n').unwrap() + 1;
    }
    let data = &bytes[header..];
    let (mut low, mut ovfs, mut ovfs_at_event) = (0u16, 0i64, Vec::new());
    for w in data.chunks_exact(2).map(|w| u16::from_le_bytes([w[0], w[1]])) {
        match w >> 12 {
            0x6 => {
                ovfs += i64::from((w & 0xfff) < low);
                low = w & 0xfff;
            }
            0x2 => ovfs_at_event.push(ovfs),
            0x4 | 0x5 => {
                let bits = if w >> 12 == 0x4 { w & 0xfff } else { w & 0xff };
                ovfs_at_event.extend(std::iter::repeat_n(ovfs, bits.count_ones() as usize));
            }
            _ => {}
        }
    }
    assert_eq!(ovfs_at_event.len(), reference.len());
    for (i, (e, r)) in rec.events().iter().zip(&reference).enumerate() {
        assert_eq!((e.x, e.y, e.p), (r.1, r.2, r.3), "event {i}: pixel or polarity differs");
        assert_eq!(r.0 - e.t, 4096 * ovfs_at_event[i], "event {i}: {} us here, {} us in the reference", e.t, r.0);
    }
    assert!(ovfs > 0, "the sample does exercise the difference");

    // and with expelliarmus's times asked for, its decoding exactly
    let opts = ReadOptions { evt3_expelliarmus_times: true, ..ReadOptions::default() };
    let same = read_recording(&raw, &opts).unwrap().recording;
    let ours: Vec<(i64, u16, u16, bool)> = same.events().iter().map(|e| (e.t, e.x, e.y, e.p)).collect();
    assert!(ours == reference, "expelliarmus's times: not its decoding exactly");
}

/// The two EVT 2.0 samples decode to their documented figures, on the sensor their header's plugin
/// names (640 x 480; the faery file's header has no geometry).
#[test]
fn prophesee_evt2_samples_decode_to_their_documented_figures() {
    // (file, events, duration in us, ON events): ../shared/data/README.md gives the counts and
    // durations (539,481 in 50 ms, 521,252 in 96 ms); the ON counts are the CD_ON words
    for (name, n, duration, on) in [
        ("expelliarmus_evt2_sample.raw", 539_481, 50_000, 367_855),
        ("faery_evt2_640x480.raw", 521_252, 95_871, 185_861),
    ] {
        let Some(path) = shared_file(name) else { continue };
        let loaded = read_recording(&path, &ReadOptions::default()).unwrap();
        let rec = &loaded.recording;
        assert_eq!(loaded.report.format.to_string(), "evt2", "{name}");
        assert_eq!((rec.resolution().width, rec.resolution().height), (640, 480), "{name}");
        assert!(loaded.report.resolution.reason.contains("plugin_name"), "{name}: {}", loaded.report.resolution.reason);
        assert_eq!(rec.events().len(), n, "{name}");
        let (t0, t1) = rec.time_range().unwrap();
        assert_eq!(t1 - t0, duration, "{name}");
        assert_eq!(rec.events().iter().filter(|e| e.p).count(), on, "{name}");
        // a MAT v7.3 round trip keeps every event
        let tmp = tempfile::tempdir().unwrap();
        let mat = tmp.path().join("evt2.mat");
        write_recording(&mat, rec, OutFormat::MatV73).unwrap();
        let back = read_recording(&mat, &ReadOptions::default()).unwrap().recording;
        assert!(back.events() == rec.events(), "{name}: events differ after the MAT v7.3 round trip");
    }
}
