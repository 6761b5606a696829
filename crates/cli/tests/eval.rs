//! End-to-end runs of `evtrack eval` on small hand-made files.

use std::path::Path;
use std::process::{Command, Output};

const HEADER: &str = "t_us,x,y,p,frame,label\n";

/// Writes a label file from `(frame, label)` rows; events are (i, i, i, 1).
fn labels(dir: &Path, name: &str, rows: &[(u32, u32)]) -> String {
    let mut s = String::from(HEADER);
    for (i, (frame, label)) in rows.iter().enumerate() {
        s.push_str(&format!("{i},{i},{i},1,{frame},{label}\n"));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p.to_str().unwrap().to_string()
}

fn eval(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).arg("eval").args(args).output().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "evtrack eval failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn id_swap_json() {
    let dir = tempfile::tempdir().unwrap();
    // window 0: 3 + 3 events, ids right (as 5 and 6); window 1: 2 + 2 events, swapped.
    let gt =
        labels(dir.path(), "gt.csv", &[(0, 1), (0, 1), (0, 1), (0, 2), (0, 2), (0, 2), (1, 1), (1, 1), (1, 2), (1, 2)]);
    let pred = labels(
        dir.path(),
        "pred.csv",
        &[(0, 5), (0, 5), (0, 5), (0, 6), (0, 6), (0, 6), (1, 6), (1, 6), (1, 5), (1, 5)],
    );
    let v = json(&eval(&["--pred", &pred, "--gt", &gt, "--json"]));
    for key in [
        "accuracy",
        "precision_macro",
        "recall_macro",
        "f1_macro",
        "precision_weighted",
        "recall_weighted",
        "f1_weighted",
        "per_window_accuracy_mean",
        "id_switches",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!((v["accuracy"].as_f64().unwrap() - 0.6).abs() < 1e-12);
    assert_eq!(v["per_window_accuracy_mean"].as_f64(), Some(1.0));
    assert_eq!(v["id_switches"].as_u64(), Some(2));
    assert!(v["tracking"].is_null());
}

#[test]
fn table_and_tracks() {
    let dir = tempfile::tempdir().unwrap();
    let gt = labels(dir.path(), "gt.csv", &[(0, 1), (0, 0), (1, 1)]);
    let pred = labels(dir.path(), "pred.csv", &[(0, 3), (0, 0), (1, 3)]);
    let tracks_header = "frame,id,mode,cx,cy,vx,vy,hull\n";
    let gtt = dir.path().join("gtt.csv");
    std::fs::write(&gtt, format!("{tracks_header}0,1,truth,10,10,0,0,\n1,1,truth,20,10,0,0,\n")).unwrap();
    let pt = dir.path().join("pt.csv");
    std::fs::write(&pt, format!("{tracks_header}0,3,clustering,13,14,0,0,\n1,3,tracking,50,10,0,0,\n")).unwrap();
    let (gtt, pt) = (gtt.to_str().unwrap(), pt.to_str().unwrap());
    let out = eval(&["--pred", &pred, "--gt", &gt, "--tracks", pt, "--gt-tracks", gtt]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("accuracy (headline)") && text.contains("100.00 %"), "{text}");
    assert!(text.contains("MOTA 0.0000"), "{text}");
    // A wider threshold matches window 1 too (30 px apart).
    let v = json(&eval(&[
        "--pred",
        &pred,
        "--gt",
        &gt,
        "--tracks",
        pt,
        "--gt-tracks",
        gtt,
        "--json",
        "--match-threshold",
        "30",
    ]));
    assert_eq!(v["tracking"]["mota"].as_f64(), Some(1.0));
    assert_eq!(v["tracking"]["motp_px"].as_f64(), Some(17.5));
}

#[test]
fn different_events_are_rejected_naming_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let gt = labels(dir.path(), "gt.csv", &[(0, 1), (0, 1), (0, 2)]);
    let mut text = String::from(HEADER);
    text.push_str("0,0,0,1,0,1\n1,1,1,1,0,1\n2,2,7,1,0,2\n");
    let pred = dir.path().join("pred.csv");
    std::fs::write(&pred, text).unwrap();
    let out = eval(&["--pred", pred.to_str().unwrap(), "--gt", &gt]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "pred.csv (--pred) line 4 (counting the header as line 1) is the event t_us=2 x=2 y=7 p=1, but \
             line 4 of"
        ) && err.contains("gt.csv (--gt) is t_us=2 x=2 y=2 p=1"),
        "{err}"
    );

    let short = labels(dir.path(), "short.csv", &[(0, 1)]);
    let out = eval(&["--pred", &short, "--gt", &gt]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("short.csv (--pred) has 1 data rows but")
            && err.contains("gt.csv (--gt) has 3: a label file holds one row per event of the recording"),
        "{err}"
    );

    let out = eval(&["--pred", &short, "--gt", &gt, "--tracks", &gt]);
    assert!(!out.status.success(), "--tracks without --gt-tracks must be refused");
}
