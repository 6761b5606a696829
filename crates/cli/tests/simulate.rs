//! `evtrack simulate` end to end: the files it writes read back (with the
//! evtrack-io readers) to exactly the events, labels and tracks that the
//! simulator produces in memory.

use std::path::Path;
use std::process::Command;

use evtrack_io::{ReadOptions, read_labels, read_recording, read_tracks};
use evtrack_sim::{Scene, simulate};

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).arg("simulate").args(args).output().expect("running evtrack")
}

fn check_round_trip(dir: &Path, mat_version: &str, scene_args: &[&str], scene: Scene, seed: u64) {
    let prefix = dir.join(format!("sim_v{mat_version}"));
    let seed_s = seed.to_string();
    let mut args = vec!["--seed", &seed_s, "--out", prefix.to_str().unwrap(), "--mat-version", mat_version];
    args.extend_from_slice(scene_args);
    let out = run(&args);
    assert!(out.status.success(), "evtrack simulate failed: {}", String::from_utf8_lossy(&out.stderr));
    let sim = simulate(&scene, seed).unwrap();
    let loaded = read_recording(&dir.join(format!("sim_v{mat_version}.mat")), &ReadOptions::default()).unwrap();
    let rec = &loaded.recording;
    assert_eq!(rec.resolution(), sim.recording.resolution(), "{}", loaded.report.summary());
    assert_eq!(rec.aps_timestamps(), sim.recording.aps_timestamps());
    assert!(
        rec.events() == sim.recording.events(),
        "events differ after MAT v{mat_version}: {}",
        loaded.report.summary()
    );
    let rows = read_labels(&dir.join(format!("sim_v{mat_version}_gt.csv"))).unwrap();
    assert!(rows == sim.label_rows(), "label rows differ");
    let labels: Vec<u32> = rows.iter().map(|r| r.label).collect();
    assert_eq!(labels, sim.labels);
    let tracks = read_tracks(&dir.join(format!("sim_v{mat_version}_tracks.csv"))).unwrap();
    assert_eq!(tracks.len(), sim.tracks.len());
    for (a, b) in tracks.iter().zip(&sim.tracks) {
        assert_eq!((a.window, a.id, a.mode, a.hull.len()), (b.window, b.id, b.mode, b.hull.len()));
        assert!((a.centroid[0] - b.centroid[0]).abs() < 1e-3 && (a.centroid[1] - b.centroid[1]).abs() < 1e-3);
    }
}

#[test]
fn simulate_writes_files_that_read_back_identically() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::named("hands").unwrap().with_resolution(173, 130).with_frames(15).with_noise_hz(2.0);
    let args = ["--scene", "hands", "--resolution", "173x130", "--frames", "15", "--noise-hz", "2"];
    check_round_trip(dir.path(), "5", &args, scene.clone(), 4);
    check_round_trip(dir.path(), "7.3", &args, scene, 4);
}

#[test]
fn simulate_reads_a_toml_scene() {
    let dir = tempfile::tempdir().unwrap();
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|d| d.join("fixtures/scenes/example.toml"))
        .find(|f| f.is_file())
        .expect("fixtures/scenes/example.toml above the crate");
    let scene = Scene::from_toml(&std::fs::read_to_string(&file).unwrap()).unwrap().with_frames(10);
    check_round_trip(dir.path(), "7", &["--scene", file.to_str().unwrap(), "--frames", "10"], scene, 2);
}

#[test]
fn simulate_reports_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out_prefix = dir.path().join("x");
    let prefix = out_prefix.to_str().unwrap();
    let out = run(&["--scene", "boats", "--out", prefix]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown scene 'boats'"));
    let out = run(&["--scene", "hands", "--out", prefix, "--frames", "0"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("frames"), "{}", String::from_utf8_lossy(&out.stderr));
    let out = run(&["--scene", "hands", "--out", prefix, "--resolution", "12by4"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("WIDTHxHEIGHT"));
    let out = run(&["--scene", "hands", "--out", dir.path().join("missing/x").to_str().unwrap(), "--frames", "2"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
    assert!(!dir.path().join("x.mat").exists());
}

/// Runs `evtrack simulate ARGS` expecting exit code 1 and nothing written in `dir`; returns stderr.
fn fails_writing_nothing(dir: &Path, args: &[&str]) -> String {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.iter().all(|n| n == "afile"), "{args:?} wrote {left:?}");
    err
}

#[test]
fn a_scene_that_makes_no_events_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("b");
    let p = prefix.to_str().unwrap();
    // 5 frames at 1e9 fps: 5 ns, which wrote a recording of no events (evtrack info refuses it)
    let err = fails_writing_nothing(dir.path(), &["--frames", "5", "--fps", "1e9", "--out", p]);
    assert!(err.contains("scene hands made no events, nothing written"), "{err}");
    assert!(err.contains("its 5 frames at 1000000000 fps last 0.000000005 s, shorter than one event"), "{err}");
    assert!(err.contains("give more --frames or a lower --fps"), "{err}");
    let err =
        fails_writing_nothing(dir.path(), &["--scene", "empty", "--noise-hz", "0", "--hot-pixels", "0", "--out", p]);
    assert!(err.contains("scene empty made no events") && err.contains("no objects and no noise"), "{err}");
}

#[test]
fn messages_name_the_option_that_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p");
    let p = p.to_str().unwrap();
    // it said "noise.hot_pixels = 6 is invalid", a field the user never set
    let err = fails_writing_nothing(dir.path(), &["--resolution", "1x1", "--out", p]);
    assert!(err.contains("--resolution 1x1: too small for scene hands, whose 6 hot pixels need"), "{err}");
    assert!(err.contains("at least 12 pixels") && err.contains("--hot-pixels 0"), "{err}");
    let err = fails_writing_nothing(dir.path(), &["--resolution", "3x3", "--hot-pixels", "5", "--out", p]);
    assert!(err.contains("--hot-pixels 5: at most half the sensor's pixels, 4 on 3x3"), "{err}");
    // it said "output directory afile does not exist"
    std::fs::write(dir.path().join("afile"), "").unwrap();
    let inside = dir.path().join("afile").join("b");
    let err = fails_writing_nothing(dir.path(), &["--frames", "1", "--out", inside.to_str().unwrap()]);
    assert!(err.contains("afile is a file, not a directory"), "{err}");
    // it said "in its 0.19999999999999998 s"
    let err = fails_writing_nothing(dir.path(), &["--frames", "5", "--noise-hz", "1e12", "--out", p]);
    assert!(err.contains("noise events in its 0.2 s,"), "{err}");
    // a 1x1 sensor without hot pixels is simulated
    assert!(run(&["--resolution", "1x1", "--hot-pixels", "0", "--frames", "3", "--out", p]).status.success());
}
