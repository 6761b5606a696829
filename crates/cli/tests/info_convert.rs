//! `evtrack info` and `evtrack convert` end to end on the committed MAT fixtures.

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
