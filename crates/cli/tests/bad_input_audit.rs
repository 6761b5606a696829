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
    assert!(err.contains("other_tracks.csv: objects in window 9") && err.contains("has 4 windows (0 to 3)"), "{err}");
    let err = fails(&evtrack(&["render", s(&rec), "--window", "count:20", "--tracks", s(&tracks), "--out", s(&out)]));
    assert!(err.contains("r.txt with window rule count:20 has 2 windows (0 to 1)"), "{err}");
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
fn denoise_writes_its_recording_and_report_together_or_neither() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let out = d.path().join("kept.mat");
    let base = ["denoise", s(&rec), "--out", s(&out), "--method", "refractory"];
    // a directory as the report: refused before any work (the recording was written, then the report failed)
    let adir = d.path().join("adir");
    std::fs::create_dir(&adir).unwrap();
    let err = fails(&evtrack(&[&base[..], &["--report", s(&adir)]].concat()));
    assert!(err.contains("--report") && err.contains("adir: this is a directory"), "{err}");
    assert!(!out.exists(), "the recording was written although the report failed");
    let err = fails(&evtrack(&["denoise", s(&rec), "--out", s(&adir), "--method", "refractory"]));
    assert!(err.contains("--out") && err.contains("this is a directory"), "{err}");
    // the report fails only when it is written (a socket is not replaced): the recording is not left either
    #[cfg(unix)]
    {
        let sock = d.path().join("report.sock");
        let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
        let err = fails(&evtrack(&[&base[..], &["--report", s(&sock)]].concat()));
        assert!(err.contains("report.sock") && err.contains("not a regular file"), "{err}");
        assert!(!out.exists(), "the recording was written although the report failed");
    }
    // the same file as the recording and the report: the report replaced the recording
    let same = d.path().join("both.csv");
    let dotted = d.path().join(".").join("both.csv");
    let err =
        fails(&evtrack(&["denoise", s(&rec), "--out", s(&same), "--method", "refractory", "--report", s(&dotted)]));
    assert!(err.contains("are the same file"), "{err}");
    assert!(!same.exists());
    // both written
    let report = d.path().join("report.json");
    let o = evtrack(&[&base[..], &["--report", s(&report)]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.is_file() && report.is_file());
    let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(!names.iter().any(|n| n.to_string_lossy().ends_with(".tmp")), "no temporary file left: {names:?}");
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
    // an existing directory is not replaced (one named as a CSV file too)
    let dir_csv = d.path().join("old.csv");
    std::fs::create_dir(&dir_csv).unwrap();
    let err = fails(&evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:10", "--out", s(&dir_csv)]));
    assert!(err.contains("it exists and is a directory; it is not replaced"), "{err}");
    assert!(dir_csv.is_dir());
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
    // (MinPts 3: with the reference's 10, a core point needs all ten events of its window within eps;
    // none has them, and every event would be removed)
    let o = evtrack(&[
        "denoise",
        s(&rec),
        "--out",
        s(&out),
        "--window",
        "count:10",
        "--space",
        "xyt:0.001",
        "--min-pts",
        "3",
    ]);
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

#[test]
fn convert_and_denoise_refuse_to_write_over_their_input() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("rec.txt");
    text_recording(&rec, 20, 20, 50);
    let before = std::fs::read(&rec).unwrap();
    let dotted = d.path().join(".").join("rec.txt");
    for args in [
        vec!["convert", s(&rec), s(&dotted)],
        vec!["denoise", s(&rec), "--out", s(&dotted), "--method", "refractory"],
        vec!["denoise", s(&rec), "--out", s(&d.path().join("o.txt")), "--report", s(&rec), "--method", "refractory"],
    ] {
        let err = fails(&evtrack(&args));
        assert!(err.contains("rec.txt") && err.contains("the input"), "{args:?}: {err}");
        assert_eq!(std::fs::read(&rec).unwrap(), before, "{args:?} changed its input");
    }
    assert!(!d.path().join("o.txt").exists());
}

#[test]
fn render_and_eval_refuse_a_nan_centroid_or_an_object_twice_in_a_window_alike() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, _) = labelled(d.path());
    let good = d.path().join("good_tracks.csv");
    std::fs::write(&good, "frame,id,mode,cx,cy,vx,vy,hull\n1,1,truth,5,5,0,0,\n").unwrap();
    let out = d.path().join("f");
    for (body, want) in [
        ("1,1,truth,NaN,5,0,0,\n", "bad_tracks.csv: line 2, column 4 (`cx`): expected a finite number of pixels"),
        (
            "1,1,truth,5,5,0,0,\n2,1,truth,5,5,0,0,\n1,1,truth,6,6,0,0,\n",
            "bad_tracks.csv: line 4: object 1 is in window 1 a second time (first on line 2)",
        ),
    ] {
        let bad = d.path().join("bad_tracks.csv");
        std::fs::write(&bad, format!("frame,id,mode,cx,cy,vx,vy,hull\n{body}")).unwrap();
        // render drew the first and skipped the NaN one, silently
        let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&labels), "--tracks", s(&bad), "--out", s(&out)]));
        assert!(err.contains(want), "render: {err}");
        for (pred, truth) in [(&bad, &good), (&good, &bad)] {
            let err = fails(&evtrack(&[
                "eval",
                "--pred",
                s(&labels),
                "--gt",
                s(&labels),
                "--tracks",
                s(pred),
                "--gt-tracks",
                s(truth),
            ]));
            assert!(err.contains(want), "eval: {err}");
        }
    }
    assert!(!out.exists(), "nothing drawn");
}

#[test]
fn a_binary_file_given_as_a_label_csv_is_named_not_text_not_printed() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, _) = labelled(d.path());
    // a MAT v7.3 recording: its text header, padding, then HDF5's binary signature and NUL bytes
    let mat = d.path().join("rec.mat");
    let mut bytes = b"MATLAB 7.3 MAT-file, Platform: evtrack-io, Created by: evtrack HDF5 schema 1.00 .".to_vec();
    bytes.extend_from_slice(&[b' '; 44]);
    bytes.extend_from_slice(b"\x00\x02IM\x00\x00\x00\x00\x89HDF\r\n\x1a\n");
    bytes.extend_from_slice(&[0u8; 4000]);
    std::fs::write(&mat, &bytes).unwrap();
    let out = d.path().join("f");
    for args in [
        vec!["eval", "--pred", s(&mat), "--gt", s(&labels)],
        vec!["render", s(&rec), "--labels", s(&mat), "--out", s(&out)],
    ] {
        let err = fails(&evtrack(&args));
        assert!(
            err.contains(
                "rec.mat: not a text CSV file: its first line holds a NUL byte (it starts `MATLAB 7.3 MAT-file, \
                 Platform: evtrack-i...`)"
            ),
            "{args:?}: {err}"
        );
        assert!(!err.contains('\0') && !err.contains("HDF") && err.len() < 400, "{args:?}: raw bytes shown: {err}");
    }
    assert!(!out.exists());
}

#[test]
fn eval_refuses_tracks_of_windows_the_labels_do_not_have() {
    let d = tempfile::tempdir().unwrap();
    let (_, labels, _) = labelled(d.path());
    let good = d.path().join("gt_tracks.csv");
    std::fs::write(&good, "frame,id,mode,cx,cy,vx,vy,hull\n0,1,truth,5,5,0,0,\n3,1,truth,6,5,0,0,\n").unwrap();
    // tracks of another recording: a window past the labels' last (3), or a frame of 999
    for (name, last) in [("more_windows.csv", 4), ("far.csv", 999)] {
        let other = d.path().join(name);
        std::fs::write(
            &other,
            format!("frame,id,mode,cx,cy,vx,vy,hull\n0,1,truth,5,5,0,0,\n{last},1,truth,5,5,0,0,\n"),
        )
        .unwrap();
        for (pred, truth) in [(&other, &good), (&good, &other)] {
            let l = s(&labels);
            let err = fails(&evtrack(&["eval", "--pred", l, "--gt", l, "--tracks", s(pred), "--gt-tracks", s(truth)]));
            assert!(
                err.contains(&format!("{name}: objects in window {last}, but the `frame` column of"))
                    && err.contains("labels.csv (--gt) has 4 windows (0 to 3)"),
                "{err}"
            );
        }
    }
    let l = s(&labels);
    let o = evtrack(&["eval", "--pred", l, "--gt", l, "--tracks", s(&good), "--gt-tracks", s(&good)]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn eval_checks_its_match_threshold_without_tracks_too() {
    let d = tempfile::tempdir().unwrap();
    let (_, labels, _) = labelled(d.path());
    let l = s(&labels);
    for v in ["nan", "inf", "0", "-3", "x"] {
        let arg = format!("--match-threshold={v}");
        let o = evtrack(&["eval", "--pred", l, "--gt", l, &arg]);
        assert_eq!(o.status.code(), Some(2), "{v}: a usage error: {}", stderr(&o));
        assert!(stderr(&o).contains("a finite number of pixels > 0"), "{v}: {}", stderr(&o));
    }
    assert!(evtrack(&["eval", "--pred", l, "--gt", l, "--match-threshold", "7.5"]).status.success());
    // the help names the command that writes predicted labels
    let help = String::from_utf8(evtrack(&["eval", "--help"]).stdout).unwrap();
    assert!(help.contains("`evtrack run` output") && !help.contains("evtrack track"), "{help}");
}

#[test]
fn render_and_eval_name_a_wrong_row_by_the_same_line_number() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, csv) = labelled(d.path());
    // the fifth event (line 6: the header is line 1) moved to another row of the sensor; render said
    // "event 4 of the recording" and eval "event 5 (1-based...)"
    let bad = csv.replacen("\n4000,7,5,0,0,1\n", "\n4000,7,9,0,0,1\n", 1);
    assert_ne!(bad, csv);
    let moved = d.path().join("moved.csv");
    std::fs::write(&moved, bad).unwrap();
    let out = d.path().join("f");
    let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&moved), "--out", s(&out)]));
    assert!(
        err.contains("moved.csv: line 6 (counting the header as line 1) is the event t_us=4000 x=7 y=9 p=0")
            && err.contains("the recording's event for that line is t_us=4000 x=7 y=5 p=0"),
        "{err}"
    );
    let err = fails(&evtrack(&["eval", "--pred", s(&moved), "--gt", s(&labels)]));
    assert!(
        err.contains("moved.csv (--pred) line 6 (counting the header as line 1) is the event t_us=4000 x=7 y=9 p=0")
            && err.contains("labels.csv (--gt) is t_us=4000 x=7 y=5 p=0"),
        "{err}"
    );
    // too few rows: both files and their row counts, in both commands
    let short = d.path().join("short.csv");
    std::fs::write(&short, csv.lines().take(31).collect::<Vec<_>>().join("\n")).unwrap();
    let err = fails(&evtrack(&["eval", "--pred", s(&short), "--gt", s(&labels)]));
    assert!(
        err.contains("short.csv (--pred) has 30 data rows but") && err.contains("labels.csv (--gt) has 40"),
        "{err}"
    );
    assert!(err.contains("every event needs one row"), "{err}");
    let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&short), "--out", s(&out)]));
    assert!(err.contains("short.csv: 30 data rows, but the recording has 40 events"), "{err}");
    assert!(!out.exists());
}

#[test]
fn render_removes_the_frames_of_an_earlier_render_it_does_not_rewrite() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let out = d.path().join("fr");
    std::fs::create_dir(&out).unwrap();
    // an earlier render of 40 frames with a GIF, and files that are not render's
    let o = evtrack(&["render", s(&rec), "--window", "count:1", "--out", s(&out), "--gif"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let old_first = std::fs::read(out.join("frame_00000.png")).unwrap();
    let keep = ["run.gif.bak", "notes.txt", "frame_7.png", "frame_00009.PNG", "mask_00005.png"];
    for name in &keep {
        std::fs::write(out.join(name), b"old").unwrap();
    }
    std::fs::create_dir(out.join("frame_00070.png")).unwrap();
    let elsewhere = d.path().join("elsewhere.png");
    std::fs::write(&elsewhere, b"a user's file").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&elsewhere, out.join("frame_00080.png")).unwrap();
    // 4 windows: frames 4 to 39 and run.gif stayed, read as part of this render
    let o = evtrack(&["render", s(&rec), "--window", "count:10", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("removed 36 frames (frame_00004.png .. frame_00039.png) and run.gif of an earlier render from"),
        "{err}"
    );
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    let mut want: Vec<String> = (0..4).map(|i| format!("frame_{i:05}.png")).collect();
    want.extend(keep.iter().map(|k| k.to_string()));
    want.push("render.json".into());
    want.push("frame_00070.png".into());
    #[cfg(unix)]
    want.push("frame_00080.png".into());
    want.sort();
    assert_eq!(names, want, "only render's own earlier outputs are removed");
    assert!(std::fs::read(out.join("frame_00000.png")).unwrap() != old_first);
    assert_eq!(std::fs::read(&elsewhere).unwrap(), b"a user's file");
    // a rerun with the GIF removes nothing and says nothing of it
    let o = evtrack(&["render", s(&rec), "--window", "count:10", "--out", s(&out), "--gif"]);
    assert!(o.status.success() && !stderr(&o).contains("removed"), "{}", stderr(&o));
    assert!(out.join("run.gif").is_file());
}

#[test]
fn render_leaves_frames_it_did_not_write_untouched() {
    let d = tempfile::tempdir().unwrap();
    let (rec, labels, _) = labelled(d.path());
    // masks painted for `evtrack label`, given to render as --out by mistake
    let masks = d.path().join("masks");
    std::fs::create_dir(&masks).unwrap();
    for i in 0..6 {
        evtrack_io::png::write_gray_png_raw(&masks.join(format!("frame_{i:05}.png")), 20, 10, &[i as u8; 200]).unwrap();
    }
    let before = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let masks_before = before(&masks);
    let err = fails(&evtrack(&["render", s(&rec), "--labels", s(&labels), "--out", s(&masks), "--gif"]));
    assert!(
        err.contains(
            "frame_00000.png, frame_00001.png, frame_00002.png and 3 more were not written there by evtrack render"
        ),
        "{err}"
    );
    assert_eq!(before(&masks), masks_before, "nothing in the directory was touched");
    // a frame of an earlier render painted over: the rerun stops, the painting stays
    let out = d.path().join("frames");
    let o = evtrack(&["render", s(&rec), "--window", "count:10", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("render.json").is_file());
    let o = evtrack(&["render", s(&rec), "--window", "count:10", "--out", s(&out)]);
    assert!(o.status.success(), "a rerun over its own frames: {}", stderr(&o));
    evtrack_io::png::write_gray_png_raw(&out.join("frame_00002.png"), 20, 10, &[7; 200]).unwrap();
    let painted = std::fs::read(out.join("frame_00002.png")).unwrap();
    let err = fails(&evtrack(&["render", s(&rec), "--window", "count:20", "--out", s(&out)]));
    assert!(
        err.contains("frame_00002.png was not written there by evtrack render, or changed since it wrote it"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("frame_00002.png")).unwrap(), painted);
    assert!(out.join("frame_00003.png").is_file(), "frames past the new last one were not removed");
}

#[test]
fn render_and_run_refuse_an_output_directory_that_is_a_file() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let afile = d.path().join("afile");
    std::fs::write(&afile, b"mine").unwrap();
    for cmd in ["render", "run"] {
        // render said only "File exists (os error 17)"
        let err = fails(&evtrack(&[cmd, s(&rec), "--window", "count:10", "--out", s(&afile)]));
        assert!(err.contains("--out") && err.contains("afile: it is a file, not a directory"), "{cmd}: {err}");
        assert_eq!(std::fs::read(&afile).unwrap(), b"mine");
    }
}

/// A masks directory with masks for windows 0 and 1 (all background).
fn masks_dir(d: &Path) -> std::path::PathBuf {
    let masks = d.join("masks");
    std::fs::create_dir(&masks).unwrap();
    for i in 0..2 {
        evtrack_io::png::write_gray_png_raw(&masks.join(format!("frame_{i:05}.png")), 20, 10, &[0; 200]).unwrap();
    }
    masks
}

#[test]
fn label_refuses_an_output_that_is_an_input_or_not_a_csv() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("rec.csv");
    text_recording(&rec, 20, 10, 40);
    let masks = masks_dir(d.path());
    let mask = masks.join("frame_00000.png");
    let (rec_before, mask_before) = (std::fs::read(&rec).unwrap(), std::fs::read(&mask).unwrap());
    let dotted = masks.join(".").join("frame_00001.png");
    let label = |out: &Path| {
        fails(&evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:20", "--out", s(out)]))
    };
    // it replaced the mask with CSV text, and the recording with its labels
    for (out, input) in [(&mask, mask.clone()), (&dotted, masks.join("frame_00001.png")), (&rec, rec.clone())] {
        let err = label(out);
        assert!(err.contains("--out") && err.contains(&format!("this is the input {}", s(&input))), "{err}");
    }
    // CSV text in a file named .mat (or .png)
    for name in ["x.mat", "x.png", "labels"] {
        let out = d.path().join(name);
        let err = label(&out);
        assert!(
            err.contains(&format!("--out {}: the output is a label CSV", s(&out))) && err.contains(".csv"),
            "{err}"
        );
        assert!(!out.exists());
    }
    assert_eq!((std::fs::read(&rec).unwrap(), std::fs::read(&mask).unwrap()), (rec_before, mask_before));
    let o = evtrack(&[
        "label",
        s(&rec),
        "--masks",
        s(&masks),
        "--window",
        "count:20",
        "--out",
        s(&d.path().join("gt.CSV")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn label_names_masks_for_no_window_and_warns_of_missing_ones_once() {
    let d = tempfile::tempdir().unwrap();
    let (rec, _, _) = labelled(d.path());
    let masks = masks_dir(d.path());
    std::fs::remove_file(masks.join("frame_00001.png")).unwrap();
    // 4 windows of 10 events: frame_00007.png is for none (it was ignored silently)
    evtrack_io::png::write_gray_png_raw(&masks.join("frame_00007.png"), 20, 10, &[0; 200]).unwrap();
    let out = d.path().join("gt.csv");
    let o = evtrack(&["label", s(&rec), "--masks", s(&masks), "--window", "count:10", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("1 mask(s) in")
            && err.contains("are for no window and are not used: frame_00007.png")
            && err.contains("r.txt has 4 windows with rule count:10 (masks frame_00000.png .. frame_00003.png)"),
        "{err}"
    );
    assert_eq!(err.matches("have no mask").count(), 1, "the missing masks are named once: {err}");
    // (the masks are black: background only)
    assert!(err.contains("no event lies on an object's colour"), "{err}");
    assert!(
        err.contains("3 of 4 windows have no mask in")
            && err.contains("frame_00001.png, frame_00002.png, frame_00003.png"),
        "{err}"
    );
}
