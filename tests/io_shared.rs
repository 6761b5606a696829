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
