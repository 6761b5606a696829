//! `evtrack denoise` end to end: with a given eps and MinPts the kept events
//! are exactly those of a textbook DBSCAN (checked here against a naive
//! O(n^2) DBSCAN) on every window's distinct active pixels; the report names
//! every window; bad options fail with a clear message and write nothing.

use std::collections::{HashMap, HashSet};
use std::process::Command;

use evtrack_core::{Event, WindowRule, windows};
use evtrack_io::{OutFormat, ReadOptions, read_recording, write_recording};
use evtrack_sim::{Scene, simulate};

fn evtrack(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().expect("running evtrack")
}

/// Naive DBSCAN core/border/noise: returns whether each pixel is kept
/// (core or border, i.e. not noise).
fn naive_kept(px: &[[u16; 2]], eps: f64, min_pts: usize) -> Vec<bool> {
    let n = px.len();
    let near = |a: [u16; 2], b: [u16; 2]| {
        let dx = a[0] as f64 - b[0] as f64;
        let dy = a[1] as f64 - b[1] as f64;
        (dx * dx + dy * dy).sqrt() <= eps
    };
    let core: Vec<bool> = (0..n).map(|i| (0..n).filter(|&j| near(px[i], px[j])).count() >= min_pts).collect();
    (0..n).map(|i| core[i] || (0..n).any(|j| core[j] && near(px[i], px[j]))).collect()
}

#[test]
fn fixed_eps_is_textbook_dbscan_per_window() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::named("hands").unwrap().with_resolution(87, 65).with_frames(40);
    let sim = simulate(&scene, 3).unwrap();
    let input = dir.path().join("in.mat");
    write_recording(&input, &sim.recording, OutFormat::MatV7).unwrap();
    let out = dir.path().join("out.mat");
    let report = dir.path().join("report.json");
    let o = evtrack(&[
        "denoise",
        input.to_str().unwrap(),
        "--method",
        "dbscan",
        "--eps",
        "1.5",
        "--min-pts",
        "5",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "evtrack denoise failed: {}", String::from_utf8_lossy(&o.stderr));

    let rec = &sim.recording;
    let mut expected: Vec<Event> = Vec::new();
    let ws = windows(rec, &WindowRule::Aps { keep_tail: true }).unwrap();
    for w in &ws {
        let ev = &rec.events()[w.range.clone()];
        let mut px: Vec<[u16; 2]> = ev.iter().map(|e| [e.x, e.y]).collect::<HashSet<_>>().into_iter().collect();
        px.sort_unstable();
        let kept = naive_kept(&px, 1.5, 5);
        let keep: HashMap<[u16; 2], bool> = px.iter().copied().zip(kept).collect();
        expected.extend(ev.iter().filter(|e| keep[&[e.x, e.y]]).copied());
    }
    let got = read_recording(&out, &ReadOptions::default()).unwrap().recording;
    assert!(expected.len() < rec.events().len(), "the scene has noise to remove");
    assert!(!expected.is_empty(), "the scene has signal to keep");
    assert_eq!(got.events().len(), expected.len(), "kept event count");
    assert!(got.events() == expected.as_slice(), "kept events differ from textbook DBSCAN");

    let rep: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let text = rep.to_string();
    assert!(text.contains("1.5"), "the report states the eps used: {text}");
    assert_eq!(rep["windows"].as_array().map(|w| w.len()), Some(ws.len()), "one report entry per window: {text}");
}

#[test]
fn bad_options_fail_clearly_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::named("hands").unwrap().with_resolution(87, 65).with_frames(5);
    let sim = simulate(&scene, 1).unwrap();
    let input = dir.path().join("in.mat");
    write_recording(&input, &sim.recording, OutFormat::MatV5).unwrap();
    let out = dir.path().join("out.mat");
    for (flag, value) in [("--eps", "-1"), ("--min-pts", "zero"), ("--method", "magic"), ("--keep", "all")] {
        let o = evtrack(&["denoise", input.to_str().unwrap(), "--out", out.to_str().unwrap(), flag, value]);
        assert!(!o.status.success(), "{flag} {value} must fail");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("error"), "{flag} {value}: {err}");
        assert!(!err.contains("panicked"), "{flag} {value} panicked: {err}");
        assert!(!out.exists(), "{flag} {value} left an output file");
    }
    let o = evtrack(&["denoise", dir.path().join("missing.mat").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.mat"));
}

/// A small recording for the option checks: 20 x 10 pixels, 40 events 1 ms apart.
fn small_recording(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("small.txt");
    let mut text = String::from("# resolution 20x10\n");
    for i in 0..40 {
        text += &format!("{:.6} {} {} {}\n", i as f64 * 1e-3, 3 + i % 5, 4 + i % 3, i % 2);
    }
    std::fs::write(&path, text).unwrap();
    path
}

/// [`small_recording`] in a new directory, and an output path `out.csv` beside it.
fn small_case() -> (tempfile::TempDir, std::path::PathBuf, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let input = small_recording(dir.path());
    let out = dir.path().join("out.csv");
    (dir, input, out)
}

#[test]
fn options_the_method_does_not_use_are_refused() {
    let (_dir, input, out) = small_case();
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    for (method, option, value, applies_to) in [
        ("baf", "--eps", Some("3"), "--method dbscan only"),
        ("baf", "--min-pts", Some("5"), "--method dbscan only"),
        ("stcf", "--keep", Some("core"), "--method dbscan only"),
        ("refractory", "--space", Some("pixels"), "--method dbscan only"),
        ("hotpixel", "--eps-floor", None, "--method dbscan only"),
        ("baf", "--cap-percentile", Some("80"), "--method dbscan only"),
        ("dbscan", "--dt-us", Some("2000"), "--method baf and stcf"),
        ("refractory", "--with-self", None, "--method baf and stcf"),
        ("baf", "--support", Some("2"), "--method stcf only"),
        ("hotpixel", "--period-us", Some("10"), "--method refractory only"),
        ("stcf", "--calibration-us", Some("1000"), "--method hotpixel only"),
        ("dbscan", "--max-rate-hz", Some("10"), "--method hotpixel only"),
    ] {
        let mut args = vec!["denoise", i, "--out", o, "--method", method, option];
        args.extend(value);
        let r = evtrack(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(&format!("{option} applies to {applies_to}, not to --method {method}")), "{err}");
        assert!(!out.exists(), "{args:?} wrote its output");
    }
    // the options of the method given (even at their default values) are accepted
    for args in [
        vec!["--method", "stcf", "--dt-us", "20000", "--support", "2", "--with-self"],
        vec!["--eps", "elbow", "--min-pts", "10", "--keep", "noise-free", "--cap-percentile", "90", "--eps-floor"],
        vec!["--method", "hotpixel", "--calibration-us", "10000", "--max-rate-hz", "1000"],
    ] {
        let r = evtrack(&[&["denoise", i, "--out", o], &args[..]].concat());
        assert!(r.status.success(), "{args:?}: {}", String::from_utf8_lossy(&r.stderr));
    }
}

#[test]
fn durations_and_rates_are_checked_in_the_options_units() {
    let (_dir, input, out) = small_case();
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    for (method, option, value, expected) in [
        ("baf", "--dt-us", "0", "a whole number of microseconds, at least 1"),
        ("stcf", "--dt-us", "0.5", "a whole number of microseconds, at least 1"),
        ("refractory", "--period-us", "0", "a whole number of microseconds, at least 1"),
        ("hotpixel", "--calibration-us", "0", "a whole number of microseconds, at least 1"),
        ("hotpixel", "--max-rate-hz", "-1", "a finite number of events per second, at least 0"),
        ("hotpixel", "--max-rate-hz", "nan", "a finite number of events per second, at least 0"),
    ] {
        let r = evtrack(&["denoise", i, "--out", o, "--method", method, option, value]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{option} {value}: a usage error: {err}");
        // it said "the background-activity window must be at least 1 microsecond, got 0 ns"
        assert!(err.contains(&format!("'{value}' for '{option} ")) && err.contains(expected), "{err}");
        assert!(!err.contains(" ns"), "{err}");
        assert!(!out.exists());
    }
    let r = evtrack(&["denoise", i, "--out", o, "--method", "stcf", "--support", "9"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("--support 9: the support must be between 1 and 8 neighbours"), "{err}");
}

#[test]
fn removing_every_event_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let input = small_recording(dir.path());
    let out = dir.path().join("out.mat");
    let report = dir.path().join("report.json");
    let (i, o, r) = (input.to_str().unwrap(), out.to_str().unwrap(), report.to_str().unwrap());
    // both wrote a recording of no events, which `evtrack info` then refused
    for (args, hint) in [
        (vec!["--min-pts", "1000000"], "a lower --min-pts (it is 1000000) or a larger --eps"),
        (vec!["--method", "stcf", "--support", "9", "--with-self"], "a lower --support (it is 9) or a longer --dt-us"),
    ] {
        let o = evtrack(&[&["denoise", i, "--out", o, "--report", r], &args[..]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("small.txt") && err.contains("removed every event (kept 0 of 40)"), "{err}");
        assert!(err.contains(hint), "{err}");
        assert!(!out.exists() && !report.exists(), "{args:?} wrote an output");
    }
}

#[test]
fn a_hot_pixel_calibration_longer_than_the_recording_is_refused() {
    // 40 events 1 ms apart: 39000 us from the first to the last
    let (_dir, input, out) = small_case();
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    // the default 1 s calibration passed every event of a shorter recording, silently
    for (extra, given) in [
        (vec![], "--calibration-us 1000000, the default"),
        (vec!["--calibration-us", "39001"], "--calibration-us 39001"),
    ] {
        let r = evtrack(&[&["denoise", i, "--out", o, "--method", "hotpixel"], &extra[..]].concat());
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{err}");
        assert!(err.contains("small.txt: the recording lasts 39000 us (0.039 s)") && err.contains(given), "{err}");
        assert!(err.contains("none would be filtered; give a shorter --calibration-us (at most 39000)"), "{err}");
        assert!(!out.exists());
    }
    // the events at first + calibration and after are judged: a calibration as long as the recording is accepted
    let r = evtrack(&["denoise", i, "--out", o, "--method", "hotpixel", "--calibration-us", "39000"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

/// The README's example (`--eps elbow --min-pts 10`) floors eps as `evtrack run` does: on the
/// hands scene's dense windows the elbow lands near 1.5 px, where with MinPts 10 no pixel can be
/// core, and without the floor (`--no-eps-floor`, the reference code) those windows lose every
/// event.
#[test]
fn the_elbow_eps_is_floored_by_default_as_in_run() {
    let dir = tempfile::tempdir().unwrap();
    let sim = simulate(&Scene::named("hands").unwrap().with_frames(20), 1).unwrap();
    let input = dir.path().join("sim.mat");
    write_recording(&input, &sim.recording, OutFormat::MatV7).unwrap();
    let windows_of = |extra: &[&str]| -> Vec<serde_json::Value> {
        let (out, report) = (dir.path().join("clean.mat"), dir.path().join("eps.json"));
        let mut args = vec!["denoise", input.to_str().unwrap(), "--method", "dbscan", "--eps", "elbow"];
        args.extend(["--min-pts", "10", "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap()]);
        args.extend(extra);
        let o = evtrack(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
        v["windows"].as_array().unwrap().clone()
    };
    let emptied = |ws: &[serde_json::Value]| {
        ws.iter().filter(|w| w["events_in"].as_u64() > Some(1000) && w["events_out"] == 0).count()
    };
    let floored = windows_of(&[]);
    assert_eq!(emptied(&floored), 0, "a busy window lost every event");
    assert!(floored.iter().any(|w| w["raised_to_floor"] == true));
    assert_eq!(windows_of(&["--eps-floor"]), floored, "--eps-floor is the default");
    let bare = windows_of(&["--no-eps-floor"]);
    assert!(emptied(&bare) > 0 && bare.iter().all(|w| w["raised_to_floor"] == false));
}
