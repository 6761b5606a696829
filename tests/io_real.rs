//! The real DAVIS346 street recording (shipped in the aedat 1.3.3 crate): read
//! exactly, and converted to MAT v5, v7 and v7.3 and read back identically.

use evtrack_io::{InFormat, OutFormat, ReadOptions, read_recording, write_recording};
use evtrack_tests::aedat_street;

#[test]
fn street_recording_reads_and_converts_exactly() {
    let Some(path) = aedat_street() else { return };
    let l = read_recording(&path, &ReadOptions::default()).unwrap();
    let (rec, r) = (&l.recording, &l.report);
    assert_eq!(r.format, InFormat::Aedat4);
    assert_eq!(rec.events().len(), 78_830);
    assert_eq!((rec.resolution().width, rec.resolution().height), (346, 260));
    assert_eq!(rec.aps_timestamps().len(), 59);
    let (a, b) = rec.time_range().unwrap();
    assert!((2_300_000..2_400_000).contains(&(b - a)), "2.36 s, got {} us", b - a);
    assert!(rec.events().iter().any(|e| e.p) && rec.events().iter().any(|e| !e.p));

    let dir = tempfile::tempdir().unwrap();
    for (fmt, name) in [
        (OutFormat::MatV5, "street_v5.mat"),
        (OutFormat::MatV7, "street_v7.mat"),
        (OutFormat::MatV73, "street_v73.mat"),
        (OutFormat::MatV73Deflate, "street_v73z.mat"),
        (OutFormat::Text, "street.txt"),
    ] {
        let p = dir.path().join(name);
        write_recording(&p, rec, fmt).unwrap();
        let back = read_recording(&p, &ReadOptions::default()).unwrap();
        assert_eq!(back.recording.events(), rec.events(), "{name}: events differ");
        assert_eq!(back.recording.resolution(), rec.resolution(), "{name}");
        if fmt != OutFormat::Text {
            assert_eq!(back.recording.aps_timestamps(), rec.aps_timestamps(), "{name}: APS timestamps differ");
            assert_eq!(back.report.coordinate_base.value, evtrack_io::CoordinateBase::One, "{name}");
        }
        assert_eq!(
            back.report.time_unit.value,
            evtrack_io::TimeUnit::Seconds,
            "{name}: {}",
            back.report.time_unit.reason
        );
    }
}
