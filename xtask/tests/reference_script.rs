//! `xtask/python/reference_pipeline.py` (the scikit-learn side of `cargo xtask bench`) on a small
//! label file, in both its forms: the JSON the bench reads (windows, events, per-stage seconds,
//! file output for `--as-written`), and evtrack's eps with the reference code's settings equal to
//! the script's, as main.py computes it, window by window. Skipped, saying so, where Python lacks
//! scikit-learn, scipy, kneed or numpy.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python").join("reference_pipeline.py")
}

fn python_ok() -> bool {
    Command::new("python3")
        .args(["-c", "import sklearn, scipy, kneed, numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// Four frames, each two filled 12 x 12 squares (two events a pixel) and 150 scattered pixels;
/// returns the CSV and its number of events.
fn labels_csv() -> (String, usize) {
    let mut csv = String::from("t_us,x,y,p,frame,label\n");
    let mut state = 12345u64;
    let mut next = |m: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % m
    };
    let mut n = 0;
    for frame in 0..4u32 {
        let mut t = 1000 * frame as u64;
        for (ox, oy) in [(40 + 3 * frame, 50), (200 - 2 * frame, 120)] {
            for _ in 0..2 {
                for dy in 0..12 {
                    for dx in 0..12 {
                        t += 1;
                        let _ = writeln!(csv, "{t},{},{},1,{frame},1", ox + dx, oy + dy);
                        n += 1;
                    }
                }
            }
        }
        for _ in 0..150 {
            t += 1;
            let _ = writeln!(csv, "{t},{},{},0,{frame},0", next(346), next(260));
            n += 1;
        }
    }
    (csv, n)
}

fn run(labels: &Path, flags: &[&str]) -> serde_json::Value {
    let o = Command::new("python3").arg(script()).arg(labels).args(flags).output().unwrap();
    assert!(o.status.success(), "{flags:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn reference_script_times_both_forms() {
    if !python_ok() {
        eprintln!(
            "skipped: python3 with scikit-learn, scipy, kneed and numpy is not available \
             (`pip install scikit-learn scipy kneed numpy`)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let labels = dir.path().join("labels.csv");
    let (csv, n) = labels_csv();
    std::fs::write(&labels, csv).unwrap();
    let forms: [(&[&str], &[&str]); 2] = [
        (&["--one-core"], &["dbscan", "elbow", "kmeans"]),
        (&["--one-core", "--as-written"], &["dbscan", "elbow", "hulls", "image", "kmeans", "labels"]),
    ];
    for (flags, stages) in forms {
        let j = run(&labels, flags);
        assert_eq!(j["windows"], 4, "{flags:?}: {j}");
        assert_eq!(j["events"].as_u64(), Some(n as u64), "{flags:?}: {j}");
        let st = j["stages"].as_object().unwrap();
        let mut keys: Vec<&str> = st.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, stages, "{flags:?}");
        let sum: f64 = st.values().map(|v| v.as_f64().unwrap()).sum();
        let secs = j["seconds"].as_f64().unwrap();
        assert!(st.values().all(|v| v.as_f64().unwrap() >= 0.0) && secs > 0.0, "{flags:?}: {j}");
        assert!((secs - sum).abs() <= 1e-9 * secs.max(1.0), "{flags:?}: {j}");
        assert!((j["ms_per_window"].as_f64().unwrap() - 1000.0 * secs / 4.0).abs() < 1e-9, "{flags:?}: {j}");
        assert!(j["no_knee"].as_u64().unwrap() <= 4, "{flags:?}: {j}");
        let files = j.get("file_output_seconds").and_then(serde_json::Value::as_f64);
        assert_eq!(files.is_some_and(|s| s > 0.0), flags.contains(&"--as-written"), "{flags:?}: {j}");
    }
    // an unknown option is refused, naming it
    let o = Command::new("python3").arg(script()).arg(&labels).arg("--fast").output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--fast"));
}

/// evtrack with the reference code's elbow as written (`elbow-columns`, no lattice floor, no
/// cap: `xtask::bench::REFERENCE_AS_WRITTEN`) gives every window the eps main.py gives it, to the
/// bit: the simulated `cars` scene (its windows as evtrack labels them, so that both cut the
/// events alike).
#[test]
fn elbow_columns_eps_is_main_pys_window_by_window() {
    if !python_ok() {
        eprintln!("skipped: python3 with scikit-learn, scipy, kneed and numpy is not available");
        return;
    }
    let scene = evtrack_sim::Scene::named("cars").unwrap().with_frames(24);
    let rec = evtrack_sim::simulate(&scene, 3).unwrap().recording;
    // (the bench's configuration: 33 ms windows)
    let cfg = evtrack_track::PipelineConfig::from_toml(xtask::bench::REFERENCE_AS_WRITTEN).unwrap();
    let out = evtrack_track::run(&rec, &cfg).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let labels = dir.path().join("labels.csv");
    evtrack_io::write_labels(&labels, out.label_rows_iter(&rec)).unwrap();
    let j = run(&labels, &["--as-written"]);
    // (exact: xtask's serde_json parses floats correctly rounded, `float_roundtrip`)
    let theirs = j["eps"].as_array().unwrap();
    assert_eq!(theirs.len(), out.windows.len());
    let mut compared = 0;
    for (w, e) in out.windows.iter().zip(theirs) {
        if let Some(e) = e.as_f64() {
            assert_eq!(w.eps, Some(e), "window {}: evtrack {:?}, main.py {e}", w.index, w.eps);
            compared += 1;
        }
    }
    assert!(compared >= 20, "only {compared} windows had a knee");
}
