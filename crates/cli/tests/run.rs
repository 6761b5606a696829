//! `evtrack run` end to end: the built-in scene, then its written recording
//! with a config file and overrides.

use std::path::Path;
use std::process::{Command, Output};

fn evtrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().expect("evtrack runs")
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p).unwrap().lines().map(str::to_string).collect()
}

#[test]
fn builtin_scene_then_file_with_config() {
    let dir = tempfile::tempdir().unwrap();
    let out1 = dir.path().join("a");
    let o = evtrack(&["run", "--out", out1.to_str().unwrap(), "--frames", "12", "--seed", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("per-event accuracy"), "{stdout}");
    let labels = lines(&out1.join("labels.csv"));
    let truth = lines(&out1.join("truth_labels.csv"));
    assert!(labels[0].starts_with("t_us,x,y,p,frame,label"));
    assert_eq!(labels.len(), truth.len(), "one row per input event");
    // Same events in the same order as the truth.
    for (a, b) in labels.iter().zip(&truth).skip(1).step_by(997) {
        assert_eq!(a.rsplit_once(',').unwrap().0, b.rsplit_once(',').unwrap().0);
    }
    assert!(lines(&out1.join("tracks.csv")).len() > 12);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out1.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["windows"], 13);
    assert_eq!(s["events"].as_u64().unwrap() as usize, labels.len() - 1);
    assert_eq!(s["parameters"]["algorithm"], "kmeans");
    assert_eq!(s["parameters"]["mode"], "hybrid");
    // the MinPts the run used, also when it is the reference's rule
    assert_eq!(s["parameters"]["denoise"]["min_pts"], 10);
    // a fallback is said in words, not as a Rust value (this scene's windows have some: the
    // noise tail's knee)
    let fallbacks: Vec<&str> =
        s["per_window"].as_array().unwrap().iter().filter_map(|w| w["eps_fallback"].as_str()).collect();
    assert!(!fallbacks.is_empty());
    for f in fallbacks {
        assert!(!f.contains('{') && f.contains(": "), "{f}");
    }
    assert!(s["seconds"]["total"].as_f64().unwrap() > 0.0);
    assert!(s["seconds"]["read"].is_null(), "no file read for the built-in scene");
    assert_eq!(s["eps"].as_array().unwrap().len(), 13);
    assert!(s["accuracy"]["accuracy"].as_f64().unwrap() > 0.5);

    // The written scene as input, a config file, and an override on top.
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "mode = \"regular\"\nwindow = \"time:20000\"\n[denoise]\nmethod = \"none\"\n").unwrap();
    let out2 = dir.path().join("b");
    let scene = out1.join("scene.mat");
    let o = evtrack(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--config",
        cfg.to_str().unwrap(),
        "--algorithm",
        "birch",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["parameters"]["mode"], "regular");
    assert!(s["seconds"]["read"].as_f64().is_some_and(|r| r > 0.0), "the file's reading timed");
    assert_eq!(s["parameters"]["window"], "time:20000");
    assert_eq!(s["parameters"]["algorithm"], "birch");
    assert_eq!(s["parameters"]["denoise"]["method"], "none");
    assert!(s["accuracy"].is_null());
    assert_eq!(lines(&out2.join("labels.csv")).len(), labels.len());
    // With no noise removal every event is labelled with an object.
    assert!(lines(&out2.join("labels.csv")).iter().skip(1).all(|l| !l.ends_with(",0")));
}

/// labels.csv is written while the run goes on (the rows of every finished window, then the
/// events after the last window): byte for byte what the library's run gives, for any number of
/// threads, with nothing left beside it.
#[test]
fn labels_written_during_the_run_are_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first");
    let o = evtrack(&["run", "--out", first.to_str().unwrap(), "--frames", "12", "--seed", "5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scene = first.join("scene.mat");
    let rec = evtrack_io::read_recording(&scene, &evtrack_io::ReadOptions::default()).unwrap().recording;
    for (threads, window) in [("1", "aps-drop-tail"), ("3", "aps-drop-tail"), ("2", "count:3000")] {
        let cfg = evtrack_track::PipelineConfig::from_toml(&format!("window = \"{window}\"")).unwrap();
        let lib = evtrack_track::run(&rec, &cfg).unwrap();
        // (the tail after the last APS frame is in no window: frame = number of windows)
        if window == "aps-drop-tail" {
            assert!(lib.frames().last() == Some(&(lib.windows.len() as u32)), "a tail outside every window");
        }
        let mut want = Vec::new();
        evtrack_io::write_labels_to(&mut want, lib.label_rows_iter(&rec)).unwrap();
        let out = dir.path().join(format!("t{threads}-{}", window.replace(':', "")));
        let o = evtrack(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--window",
            window,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(std::fs::read(out.join("labels.csv")).unwrap() == want, "{threads} threads, {window}: labels.csv");
        let mut names: Vec<String> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["labels.csv", "summary.json", "tracks.csv"], "{threads} threads, {window}");
    }
}

#[test]
fn bad_options_say_what_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let o = evtrack(&["run", "--out", dir.path().to_str().unwrap(), "--frames", "3", "--algorithm", "dbscan"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("expected kmeans"), "{err}");
    let o = evtrack(&["run", "--out", dir.path().to_str().unwrap(), "--clusters", "0"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("auto"));
    // a k far above the objects is refused at once, not run for hours
    let o = evtrack(&["run", "--out", dir.path().to_str().unwrap(), "--clusters", "5000"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--clusters 5000") && err.contains("at most 64"), "{err}");
    // reader overrides apply to an input file, and are applied to it
    let o = evtrack(&["run", "--out", dir.path().to_str().unwrap(), "--resolution", "8x8"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("none was given"), "{err}");
    let txt = dir.path().join("five.txt");
    std::fs::write(&txt, "0.001 1 1 1\n0.002 2 2 0\n0.003 5 3 1\n").unwrap();
    let o = evtrack(&[
        "run",
        txt.to_str().unwrap(),
        "--out",
        dir.path().join("r").to_str().unwrap(),
        "--resolution",
        "4x4",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("five.txt") && err.contains("4x4"), "{err}");
    // the option at fault is named
    let o = evtrack(&["run", "--out", dir.path().to_str().unwrap(), "--window", "time:0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--window time:0") && err.contains("positive"), "{err}");
    // a bad input leaves no (empty) output directory; an --out that is a file is refused
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "garbage\n").unwrap();
    let out = dir.path().join("never");
    let o = evtrack(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("bad.txt"));
    assert!(!out.exists(), "the output directory was made for a bad input");
    let o = evtrack(&["run", "--out", bad.to_str().unwrap(), "--frames", "3"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("bad.txt: it is a file, not a directory"), "{err}");
}

/// Ctrl-C or SIGTERM part way through a run: exit status 128 + the signal, no temporary file left,
/// and no labels.csv, tracks.csv or summary.json (they appear together, complete, or not at all).
#[test]
fn an_interrupted_run_leaves_no_temporary_files() {
    for (sig, code) in [("-INT", 130), ("-TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut child = Command::new(env!("CARGO_BIN_EXE_evtrack"))
            .args(["run", "--out", out.to_str().unwrap(), "--frames", "120", "--threads", "1"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // wait until labels.csv is being written (its temporary file is there)
        let writing = || {
            std::fs::read_dir(&out)
                .is_ok_and(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with(".labels.csv.")))
        };
        let t0 = std::time::Instant::now();
        while !writing() {
            assert!(child.try_wait().unwrap().is_none(), "the run ended before labels.csv was being written");
            assert!(t0.elapsed().as_secs() < 120, "labels.csv never started");
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let kill = Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{sig}: {err}");
        assert!(err.contains("interrupted") && err.contains("removed"), "{err}");
        let mut left: Vec<String> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        left.sort();
        // the built-in scene's recording and truth were complete before the run started
        assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{sig}: {left:?}");
        for name in ["labels.csv", "tracks.csv", "summary.json"] {
            assert!(!left.iter().any(|n| n == name), "{sig}: {name} appeared: {left:?}");
        }
    }
}

/// `--print-config` prints the TOML the run would use (defaults, the file, the options), which
/// `--config` reads back to the same run; the input file is never an output.
#[test]
fn the_printed_config_is_a_config_file_and_the_input_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "clusters = 3\n[tracker]\ngate_px = 40.0\n").unwrap();
    let o = evtrack(&["run", "--print-config", "--config", cfg.to_str().unwrap(), "--mode", "regular"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    for key in ["clusters = \"3\"", "mode = \"regular\"", "gate_px = 40.0", "min_pts = 10", "[tracker]"] {
        assert!(printed.contains(key), "{key}: {printed}");
    }
    let again = dir.path().join("again.toml");
    std::fs::write(&again, &printed).unwrap();
    let o = evtrack(&["run", "--print-config", "--config", again.to_str().unwrap()]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), printed);
    // nothing is run or written
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    // a negative number reaches the option's own check
    let o = evtrack(&["run", "--print-config", "--clusters", "-1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("clusters '-1' is invalid"), "{err}");

    // an input inside the output directory under an output's name is refused, and kept
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let rec = out.join("labels.csv");
    std::fs::write(&rec, "t,x,y,p\n0,1,1,1\n1000,2,2,0\n").unwrap();
    let o = evtrack(&["run", rec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--window", "count:1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("the input"), "{err}");
    assert_eq!(std::fs::read_to_string(&rec).unwrap(), "t,x,y,p\n0,1,1,1\n1000,2,2,0\n");
}

#[test]
fn a_scene_file_runs_as_the_built_in_scenes_do() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("s");
    let o = evtrack(&[
        "simulate",
        "--frames",
        "4",
        "--resolution",
        "87x65",
        "--save-scene",
        "--out",
        prefix.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scene = dir.path().join("s_scene.toml");
    // the file's own 4 frames (not the built-in scenes' 60), and the same events as simulate's
    // at the same seed
    let out = dir.path().join("q");
    let o = evtrack(&["run", "--scene", scene.to_str().unwrap(), "--seed", "1", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("simulating the scene file"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("truth_labels.csv"), "the final line names the scene's files");
    assert_eq!(lines(&out.join("truth_labels.csv")), lines(&dir.path().join("s_gt.csv")));
    // --frames overrides the file's
    let o = evtrack(&["run", "--scene", scene.to_str().unwrap(), "--frames", "2", "--out", out.to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("(2 frames, seed 0)"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // a missing or bad file is named, and no output directory is made
    let none = dir.path().join("none");
    let o = evtrack(&["run", "--scene", "nope.toml", "--out", none.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("nope.toml"));
    std::fs::write(dir.path().join("bad.toml"), "name = 3").unwrap();
    let bad = dir.path().join("bad.toml");
    let o = evtrack(&["run", "--scene", bad.to_str().unwrap(), "--out", none.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    assert!(!none.exists());
}

#[test]
fn a_simulated_scene_with_more_objects_than_clusters_is_warned() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = evtrack(&["run", "--scene", "cars", "--frames", "60", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("shows 3 objects") && err.contains("--clusters 3"), "{err}");
    let o = evtrack(&["run", "--scene", "cars", "--frames", "60", "--clusters", "3", "--out", out.to_str().unwrap()]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"), "{}", String::from_utf8_lossy(&o.stderr));
}
