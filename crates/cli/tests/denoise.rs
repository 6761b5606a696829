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
