//! `evtrack info` and `evtrack convert` end to end on the committed MAT fixtures, and `info` and `run`
//! on the Prophesee RAW samples of `../shared/data`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/mat").join(name)
}

fn evtrack(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().unwrap()
}

#[test]
fn info_json_has_the_documented_keys() {
    let out = evtrack(&["info", "--json", fixture("davis_v7.mat").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["format"], "mat-v5");
    assert_eq!(v["events"], 500);
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(346), Some(260)));
    assert_eq!(v["aps_frames"], 10);
    assert!(v["t_first_us"].as_i64().unwrap() < v["t_last_us"].as_i64().unwrap());
    assert_eq!(v["time_unit"]["value"], "s");
    assert_eq!(v["coordinate_base"]["value"], "1");
    assert_eq!(v["polarity"]["value"], "0,1");
    assert!(v["fields"].as_array().unwrap().iter().any(|f| f["name"] == "davis.dvs.x" && f["class"] == "double"));
}

#[test]
fn convert_between_mat_versions_and_text_keeps_the_events() {
    let dir = tempfile::tempdir().unwrap();
    let src = fixture("davis_be_compact.mat");
    let mut last = None;
    for (name, extra) in
        [("a.mat", vec!["--mat-version", "7.3"]), ("b.mat", vec!["--mat-version", "5"]), ("c.txt", vec![])]
    {
        let out_path = dir.path().join(name);
        let mut args = vec!["convert", src.to_str().unwrap(), out_path.to_str().unwrap()];
        args.extend(extra);
        let out = evtrack(&args);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let info = evtrack(&["info", "--json", out_path.to_str().unwrap()]);
        let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
        let key = (v["events"].clone(), v["t_first_us"].clone(), v["t_last_us"].clone(), v["width"].clone());
        if let Some(prev) = &last {
            assert_eq!(&key, prev, "{name}");
        }
        last = Some(key);
    }
}

#[test]
fn bad_input_exits_non_zero_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("broken.mat");
    let bytes = std::fs::read(fixture("davis_v5.mat")).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 3]).unwrap();
    let out = evtrack(&["info", p.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.mat") && err.contains("truncated"), "{err}");
}

/// `../shared/data/<name>`, or `None` with a SKIPPED line when it is absent.
fn shared(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("SKIPPED: {} is absent", p.display());
        None
    }
}

#[test]
fn prophesee_raw_files_are_read_and_run() {
    if let Some(evt3) = shared("expelliarmus_evt3_sample.raw") {
        let out = evtrack(&["info", "--json", evt3.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!((v["format"].as_str(), v["events"].as_u64()), (Some("evt3"), Some(219_596)));
        assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(1280), Some(720)));
    }
    let Some(evt2) = shared("expelliarmus_evt2_sample.raw") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    // no APS frames: without --window, 33 ms windows (as `evtrack denoise` takes), said; --window
    // aps is refused with the way out, before the output directory is made
    let o = evtrack(&["run", evt2.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("no APS frame timestamps: windows of 33 ms"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["parameters"]["window"], "time:33000");
    let elsewhere = dir.path().join("aps");
    let o = evtrack(&["run", evt2.to_str().unwrap(), "--out", elsewhere.to_str().unwrap(), "--window", "aps"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("no APS frame timestamps, so --window aps")
            && err.contains("--window time:US"),
        "{err}"
    );
    assert!(!elsewhere.exists());
    // one blob moving on a circle, in 5 ms windows: one track through all 11 windows
    let o = evtrack(&[
        "run",
        evt2.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--window",
        "time:5000",
        "--clusters",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let labels = std::fs::read_to_string(out_dir.join("labels.csv")).unwrap();
    assert_eq!(labels.lines().count(), 539_481 + 1, "one row per event");
    let tracks = std::fs::read_to_string(out_dir.join("tracks.csv")).unwrap();
    let rows: Vec<&str> = tracks.lines().skip(1).collect();
    assert_eq!(rows.len(), 11, "{tracks}");
    assert!(rows.iter().all(|r| r.split(',').nth(1) == Some("1")), "one id throughout: {tracks}");
}

#[test]
fn given_options_that_the_data_contradict_or_the_format_ignores_are_warned_in_plain_text() {
    let dir = tempfile::tempdir().unwrap();
    // davis_v7.mat holds double seconds: read as microseconds, every time collapses to 0-2 us
    let src = fixture("davis_v7.mat");
    let out = dir.path().join("a.csv");
    let o = evtrack(&["convert", src.to_str().unwrap(), out.to_str().unwrap(), "--time-unit", "us"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("davis_v7.mat") && err.contains("read in us as given") && err.contains("look like s"),
        "{err}"
    );
    // stderr is a pipe here: no colour codes
    assert!(!err.contains('\u{1b}'), "{err:?}");
    // text keeps no APS frame timestamps, and the summary line says so
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("10 APS frame timestamps dropped"), "{said}");
    // nor (CSV) the sensor size, which the summary says how to give back
    assert!(said.contains("(not kept in CSV: give --resolution"), "{said}");
    let mat = dir.path().join("a.mat");
    let o = evtrack(&["convert", src.to_str().unwrap(), mat.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("10 APS frame timestamps (not the frames' pixels)") && !said.contains("not kept"), "{said}");
    // info shows the warning with the report, once
    let o = evtrack(&["info", src.to_str().unwrap(), "--time-unit", "us"]);
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(all.matches("read in us as given").count(), 1, "{all}");
    // the detected unit gives no warning
    let o = evtrack(&["convert", src.to_str().unwrap(), out.to_str().unwrap(), "--time-unit", "s"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("as given"), "{}", String::from_utf8_lossy(&o.stderr));
    // a format that fixes unit, base and polarity names the options it ignores
    let Some(raw) = shared("expelliarmus_evt2_sample.raw") else { return };
    let o =
        evtrack(&["convert", raw.to_str().unwrap(), out.to_str().unwrap(), "--time-unit", "ms", "--polarity", "1,2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("--time-unit ms") && err.contains("--polarity") && err.contains("ignored"), "{err}");
}
