//! The tracker on the real DAVIS346 street recording shipped with the crate
//! aedat 1.3.3 (`test_data.aedat4`: fixed camera over a street, cars, 78,830
//! events, 59 APS frames). Skipped with a message when the file is absent.
//!
//! What was checked by eye on the rendered windows (`evtrack render`), see
//! the track crate's report: two cars are visible from the start, a third
//! enters from the right; near the end two cars come close, one moving down
//! to the left.

use evtrack_io::{ReadOptions, read_recording};
use evtrack_tests::aedat_street;
use evtrack_track::{PipelineConfig, RunOutput, run};

fn run_street(clusters: &str) -> Option<RunOutput> {
    let path = aedat_street()?;
    let rec = read_recording(&path, &ReadOptions::default()).expect("the street recording reads").recording;
    let cfg = PipelineConfig::from_toml(&format!("clusters = \"{clusters}\"")).unwrap();
    let out = run(&rec, &cfg).expect("the pipeline runs on the street recording");
    assert_eq!(out.labels.len(), rec.events().len(), "one label per event");
    assert_eq!(out.windows.len(), 60, "59 APS frames and the tail");
    Some(out)
}

/// Objects with at least `min` points in window `w`, largest first.
fn seen(out: &RunOutput, w: usize, min: usize) -> Vec<u32> {
    let win = &out.windows[w];
    let mut v: Vec<(usize, u32)> =
        win.objects.iter().zip(&win.counts).filter(|(_, c)| **c >= min).map(|(o, c)| (*c, o.id)).collect();
    v.sort_unstable_by(|a, b| b.cmp(a));
    v.into_iter().map(|(_, id)| id).collect()
}

fn check(out: &RunOutput) {
    // The cars are found: two objects with real support in most windows.
    let with_two = (1..60).filter(|&w| seen(out, w, 30).len() >= 2).count();
    assert!(with_two >= 50, "two objects found in only {with_two} of 59 windows");
    // Most events of the moving cars are labelled (noise removal keeps the cars).
    let labelled = out.labels.iter().filter(|&&l| l != 0).count();
    assert!(labelled * 2 > out.labels.len(), "only {labelled} of {} events labelled", out.labels.len());
    // The two cars that come close at the end keep distinct ids, and have held them
    // since before they came close (window 45).
    let end = seen(out, 59, 50);
    assert!(end.len() >= 2, "window 59: {end:?}");
    let (a, b) = (end[0], end[1]);
    assert_ne!(a, b);
    for w in 45..60 {
        let ids: Vec<u32> = out.windows[w].objects.iter().map(|o| o.id).collect();
        assert!(ids.contains(&a) && ids.contains(&b), "window {w}: ids {ids:?}, expected {a} and {b}");
    }
    for w in [45, 50] {
        let s = seen(out, w, 20);
        assert!(s.contains(&a) && s.contains(&b), "window {w}: objects with points {s:?}, expected {a} and {b}");
    }
}

#[test]
fn street_fixed_k() {
    if let Some(out) = run_street("3") {
        check(&out);
    }
}

#[test]
fn street_auto_k() {
    if let Some(out) = run_street("auto") {
        check(&out);
        // Three cars and the short-lived sliver at the border (windows 23-28): no more ids.
        // The parts the clustering cuts off a car near the end, which touch the car's
        // predicted hull, stay tentative and take no id (six ids without that rule).
        let ids: std::collections::BTreeSet<u32> =
            out.windows.iter().flat_map(|w| w.objects.iter().map(|o| o.id)).collect();
        assert!(ids.len() <= 4, "ids {ids:?}: more tracks than the three cars and the border sliver");
    }
}
