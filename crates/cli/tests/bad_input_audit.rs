//! Hostile inputs found by the bad-input audit of the CLI: each gets a clear error naming the
//! file and what is accepted, a non-zero exit, no panic, no abort and no output left behind.

use std::path::Path;
use std::process::{Command, Output};

fn evtrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().expect("evtrack runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails with exit code 1 and a message (no panic, no abort, no usage error).
fn fails(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked") && !err.contains("memory allocation"), "{err}");
    err
}

/// A text recording of `n` events on a `w`x`h` sensor (a `# resolution` comment), 1 ms apart.
fn text_recording(path: &Path, w: u32, h: u32, n: usize) {
    let mut s = format!("# resolution {w}x{h}\n");
    for i in 0..n {
        s += &format!("{:.6} {} {} {}\n", i as f64 * 1e-3, 3 + i % 5, 4 + i % 3, i % 2);
    }
    std::fs::write(path, s).unwrap();
}

/// run, render, denoise and label on `rec` with window rule `window`: the subcommands that keep
/// per-pixel maps and cut windows.
fn pixel_map_commands<'a>(rec: &'a str, out: &'a str, masks: &'a str, window: &'a str) -> [Vec<&'a str>; 4] {
    [
        vec!["run", rec, "--out", out, "--window", window],
        vec!["render", rec, "--out", out, "--window", window],
        vec!["denoise", rec, "--out", "x.mat", "--window", window],
        vec!["label", rec, "--masks", masks, "--out", "l.csv", "--window", window],
    ]
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_sensor_too_large_for_per_pixel_maps_is_refused_before_allocating() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("huge.txt");
    // 65535 x 65535: a 16 GB per-pixel map, which aborted run, render, denoise and label
    text_recording(&rec, 65535, 65535, 20);
    let out = d.path().join("out");
    let masks = d.path().join("masks");
    std::fs::create_dir(&masks).unwrap();
    for args in pixel_map_commands(s(&rec), s(&out), s(&masks), "count:10") {
        let err = fails(&evtrack(&args));
        assert!(
            err.contains("huge.txt") && err.contains("65535x65535") && err.contains("4096x4096"),
            "{args:?}: {err}"
        );
        assert!(err.contains("`# resolution WxH` comment"), "names where the size came from: {err}");
    }
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(), "nothing written");
    // info and convert keep no per-pixel map: they still read it
    assert!(evtrack(&["info", s(&rec)]).status.success());
}

#[test]
fn render_refuses_a_scale_that_makes_a_huge_image() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("big.txt");
    text_recording(&rec, 4096, 4096, 10);
    let out = d.path().join("frames");
    let err = fails(&evtrack(&["render", s(&rec), "--out", s(&out), "--window", "count:10", "--scale", "16"]));
    assert!(err.contains("--scale 16") && err.contains("65536x65536"), "{err}");
    assert!(!out.join("frame_00000.png").exists());
}

#[test]
fn simulate_refuses_a_directory_as_the_prefix() {
    let d = tempfile::tempdir().unwrap();
    let dir = format!("{}/", d.path().display());
    for out in [dir.as_str(), s(d.path())] {
        let err = fails(&evtrack(&["simulate", "--frames", "1", "--out", out]));
        assert!(err.contains("expected a file prefix") && err.contains("not a directory"), "{err}");
    }
    // it wrote DIR/.mat, DIR/_gt.csv and DIR/_tracks.csv
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0, "no file written");
}

/// A recording of 40 events cut into 4 windows of 10, with its label file (and the rows).
fn labelled(d: &Path) -> (std::path::PathBuf, std::path::PathBuf, String) {
    let rec = d.join("r.txt");
    text_recording(&rec, 20, 10, 40);
    let labels = d.join("labels.csv");
    let mut csv = String::from("t_us,x,y,p,frame,label\n");
    for i in 0..40 {
        csv += &format!("{},{},{},{},{},{}\n", i * 1000, 3 + i % 5, 4 + i % 3, i % 2, i / 10, 1);
    }
    std::fs::write(&labels, &csv).unwrap();
    (rec, labels, csv)
}

#[test]
fn render_refuses_arrows_of_nan_or_negative_seconds() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, _) = labelled(d.path());
    let out = d.path().join("f");
    for v in ["nan", "-1", "inf"] {
        let arg = format!("--arrow-seconds={v}");
        let o = evtrack(&["render", s(&rec), "--labels", s(&labels), "--out", s(&out), &arg]);
        assert_eq!(o.status.code(), Some(2), "{v}: a usage error");
        assert!(stderr(&o).contains("expected a finite number of seconds >= 0"), "{}", stderr(&o));
    }
    assert!(!out.exists());
}

#[test]
fn render_refuses_tracks_of_windows_the_recording_does_not_have() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, _) = labelled(d.path());
    let tracks = d.path().join("other_tracks.csv");
    std::fs::write(&tracks, "frame,id,mode,cx,cy,vx,vy,hull\n1,1,truth,5,5,0,0,\n9,1,truth,5,5,0,0,\n").unwrap();
    let out = d.path().join("f");
    let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&labels), "--tracks", s(&tracks), "--out", s(&out)]));
    assert!(err.contains("other_tracks.csv") && err.contains("window 9") && err.contains("4 windows"), "{err}");
    let err = fails(&evtrack(&["render", s(&rec), "--window", "count:20", "--tracks", s(&tracks), "--out", s(&out)]));
    assert!(err.contains("2 windows (window rule count:20)"), "{err}");
    assert!(!out.exists(), "nothing drawn");
}

#[test]
fn render_refuses_a_label_file_whose_frame_goes_back() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, csv) = labelled(d.path());
    // the first row claims window 900000: a million empty frames were drawn
    let bad = csv.replacen("\n0,3,4,0,0,1\n", "\n0,3,4,0,900000,1\n", 1);
    assert_ne!(bad, csv);
    std::fs::write(&labels, bad).unwrap();
    let out = d.path().join("f");
    let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&labels), "--out", s(&out)]));
    assert!(err.contains("labels.csv line 3: frame 0 after frame 900000 on line 2"), "{err}");
    assert!(!out.exists());
}

#[test]
fn label_without_any_mask_is_an_error_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let masks = d.path().join("masks");
    std::fs::create_dir(&masks).unwrap();
    let out = d.path().join("gt.csv");
    let err = fails(&evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:10", "--out", s(&out)]));
    assert!(err.contains("none of the 4 masks frame_00000.png .. frame_00003.png"), "{err}");
    assert!(!out.exists());
}

#[test]
fn denoise_checks_its_outputs_before_writing_any() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let out = d.path().join("kept.mat");
    let report = d.path().join("no_such_dir").join("report.json");
    let err = fails(&evtrack(&["denoise", s(&rec), "--out", s(&out), "--window", "count:10", "--report", s(&report)]));
    assert!(err.contains("--report") && err.contains("no_such_dir") && err.contains("does not exist"), "{err}");
    assert!(!out.exists(), "the recording was written before the report failed");
}

#[test]
fn an_error_chain_says_each_thing_once() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let masks = d.path().join("masks");
    std::fs::create_dir(&masks).unwrap();
    evtrack_io::png::write_gray_png_raw(&masks.join("frame_00000.png"), 20, 10, &[0; 200]).unwrap();
    // the output's directory does not exist
    let out = d.path().join("no_such_dir").join("gt.csv");
    let err = fails(&evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:10", "--out", s(&out)]));
    assert_eq!(err.matches("(os error").count(), 1, "the OS error is shown once: {err}");
    assert_eq!(err.matches("gt.csv").count(), 2, "{err}");
    // an existing directory is not replaced
    let err = fails(&evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:10", "--out", s(d.path())]));
    assert!(err.contains("it exists and is a directory; it is not replaced"), "{err}");
}

#[test]
fn denoise_refuses_a_time_scale_whose_squares_overflow() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let out = d.path().join("kept.mat");
    // xyt:1e160 on a 0.04 s recording made every distance infinite: the search never ended
    let err = fails(&evtrack(&["denoise", s(&rec), "--out", s(&out), "--window", "count:10", "--space", "xyt:1e160"]));
    assert!(err.contains("--space 'xyt:1e160'") && err.contains("at most 1e6 pixels per microsecond"), "{err}");
    assert!(!out.exists());
    let o = evtrack(&["denoise", s(&rec), "--out", s(&out), "--window", "count:10", "--space", "xyt:0.001"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn convert_refuses_a_mat_version_for_a_text_output() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let out = d.path().join("out.csv");
    // it wrote an HDF5 file named out.csv
    let err = fails(&evtrack(&["convert", s(&rec), s(&out), "--mat-version", "7.3"]));
    assert!(err.contains("out.csv") && err.contains("--mat-version") && err.contains("CSV"), "{err}");
    assert!(!out.exists());
    let mat = d.path().join("out.mat");
    assert!(evtrack(&["convert", s(&rec), s(&mat), "--mat-version", "7.3"]).status.success());
}

#[test]
fn a_time_rule_that_makes_millions_of_windows_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("gap.txt");
    // two events 10 s apart: time:1 made 10 million windows (run: about 50 GB; render: 10 million PNGs)
    std::fs::write(&rec, "# resolution 10x10\n0 1 1 1\n10000000 2 2 0\n").unwrap();
    let out = d.path().join("out");
    let masks = d.path().join("masks");
    std::fs::create_dir(&masks).unwrap();
    for args in pixel_map_commands(s(&rec), s(&out), s(&masks), "time:1") {
        let err = fails(&evtrack(&args));
        assert!(err.contains("gap.txt: --window time:1 cuts its 10000000 us into 10000001 windows"), "{args:?}: {err}");
        assert!(err.contains("at least time:11"), "{err}");
    }
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(), "nothing written");
    // count:N is bounded the same way (a window per event of a long recording)
    let many = d.path().join("many.txt");
    let mut text = String::from("# resolution 10x10\n");
    for i in 0..1_000_001 {
        text += &format!("{i} 1 1 1\n");
    }
    std::fs::write(&many, text).unwrap();
    let err = fails(&evtrack(&["render", s(&many), "--out", s(&out), "--window", "count:1"]));
    assert!(err.contains("count:1 cuts its 1000001 events into 1000001 windows") && err.contains("count:2"), "{err}");
    let o = evtrack(&["run", s(&rec), "--out", s(&out), "--window", "time:100000"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn simulate_refuses_a_sensor_or_a_noise_rate_that_cannot_fit_in_memory() {
    let d = tempfile::tempdir().unwrap();
    let prefix = d.path().join("sim");
    // both aborted on a failed allocation (34 GB and 6 GB)
    let err = fails(&evtrack(&["simulate", "--frames", "2", "--resolution", "65535x65535", "--out", s(&prefix)]));
    assert!(err.contains("65535x65535") && err.contains("4096x4096") && err.contains("--resolution"), "{err}");
    let err = fails(&evtrack(&["simulate", "--frames", "2", "--noise-hz", "1e12", "--out", s(&prefix)]));
    assert!(err.contains("noise events") && err.contains("--noise-hz"), "{err}");
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0, "no file written");
    let o = evtrack(&["simulate", "--frames", "1", "--noise-hz", "5", "--out", s(&prefix)]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn eval_refuses_a_label_file_with_thousands_of_distinct_ids() {
    let d = tempfile::tempdir().unwrap();
    let (mut gt, mut pred) = (String::from("t_us,x,y,p,frame,label\n"), String::from("t_us,x,y,p,frame,label\n"));
    for i in 0..1500 {
        gt += &format!("{i},1,1,1,{},{}\n", i / 100, i % 3);
        // a distinct id per event: a dense 1500 x 1500 confusion, 51k ids aborted on 21 GB
        pred += &format!("{i},1,1,1,{},{}\n", i / 100, i + 1);
    }
    let (g, p) = (d.path().join("gt.csv"), d.path().join("pred.csv"));
    std::fs::write(&g, gt).unwrap();
    std::fs::write(&p, pred).unwrap();
    let err = fails(&evtrack(&["eval", "--pred", s(&p), "--gt", s(&g)]));
    assert!(err.contains("pred.csv (--pred): 1500 distinct labels, at most 1000"), "{err}");
    let o = evtrack(&["eval", "--pred", s(&g), "--gt", s(&g)]);
    assert!(o.status.success(), "{}", stderr(&o));
    // 3000 tracked ids took 33 s to match (cubic), 10000 some twenty minutes
    let mut tracks = String::from("frame,id,mode,cx,cy,vx,vy,hull\n");
    for i in 0..1001 {
        tracks += &format!("0,{},truth,{}.0,1.0,0,0,\n", i + 1, i);
    }
    let t = d.path().join("many_tracks.csv");
    std::fs::write(&t, tracks).unwrap();
    let err = fails(&evtrack(&["eval", "--pred", s(&g), "--gt", s(&g), "--tracks", s(&t), "--gt-tracks", s(&t)]));
    assert!(err.contains("many_tracks.csv (--tracks): 1001 distinct object ids, at most 1000"), "{err}");
}
