//! Oracle tests against scikit-learn / SciPy (labels) and py-motmetrics
//! (tracks). The fixtures come from `fixtures/eval/gen_oracle.py`.

use evtrack_core::{ObjectState, TrackMode};
use evtrack_eval::{LabelScores, TrackingParams, score_labels, score_tracks};
use serde_json::Value;

const LABELS: &str = include_str!("../../../fixtures/eval/oracle_labels.json");
const TRACKS: &str = include_str!("../../../fixtures/eval/oracle_tracks.json");

fn u32s(v: &Value) -> Vec<u32> {
    v.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as u32).collect()
}

fn check(name: &str, got: f64, want: &Value) {
    let want = want.as_f64().unwrap_or_else(|| panic!("{name}: no expected value"));
    assert!((got - want).abs() < 1e-9, "{name}: got {got}, scikit-learn {want}");
}

fn check_scores(case: usize, s: &LabelScores, want: &Value) {
    let got = [
        ("accuracy", s.accuracy),
        ("precision_macro", s.precision_macro),
        ("recall_macro", s.recall_macro),
        ("f1_macro", s.f1_macro),
        ("precision_weighted", s.precision_weighted),
        ("recall_weighted", s.recall_weighted),
        ("f1_weighted", s.f1_weighted),
    ];
    for (k, v) in got {
        check(&format!("case {case} {k}"), v, &want[k]);
    }
}

#[test]
fn labels_match_scikit_learn() {
    let cases: Vec<Value> = serde_json::from_str(LABELS).unwrap();
    assert!(cases.len() >= 10);
    for (i, c) in cases.iter().enumerate() {
        let r = score_labels(&u32s(&c["truth"]), &u32s(&c["pred"]), &u32s(&c["window"])).unwrap();
        check_scores(i, &r.whole_recording, &c["whole_recording"]);
        check_scores(i, &r.per_window, &c["per_window"]);
        check(
            &format!("case {i} per_window_accuracy_mean"),
            r.per_window_accuracy_mean,
            &c["per_window_accuracy_mean"],
        );
    }
}

fn states(v: &Value) -> Vec<ObjectState> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| ObjectState {
            window: r[0].as_u64().unwrap() as u32,
            id: r[1].as_u64().unwrap() as u32,
            mode: TrackMode::Truth,
            centroid: [r[2].as_f64().unwrap(), r[3].as_f64().unwrap()],
            velocity: [0.0; 2],
            hull: vec![],
        })
        .collect()
}

#[test]
fn tracks_match_py_motmetrics() {
    let cases: Vec<Value> = serde_json::from_str(TRACKS).unwrap();
    assert!(cases.len() >= 5);
    let mut switches = 0;
    for (i, c) in cases.iter().enumerate() {
        let params = TrackingParams { match_threshold_px: c["threshold"].as_f64().unwrap() };
        let m = score_tracks(&states(&c["truth"]), &states(&c["pred"]), &params).unwrap();
        let e = &c["expected"];
        let n = |k: &str| e[k].as_f64().unwrap() as u64;
        assert_eq!(m.num_truth, n("num_objects"), "case {i}");
        // py-motmetrics counts switching matches apart from the others.
        assert_eq!(m.matches, n("num_matches") + n("num_switches"), "case {i}");
        assert_eq!(m.false_negatives, n("num_misses"), "case {i}");
        assert_eq!(m.false_positives, n("num_false_positives"), "case {i}");
        assert_eq!(m.id_switches, n("num_switches"), "case {i}");
        check(&format!("case {i} mota"), m.mota.unwrap(), &e["mota"]);
        check(&format!("case {i} motp"), m.motp_px.unwrap(), &e["motp"]);
        check(&format!("case {i} idf1"), m.idf1.unwrap(), &e["idf1"]);
        check(&format!("case {i} idp"), m.idp.unwrap(), &e["idp"]);
        check(&format!("case {i} idr"), m.idr.unwrap(), &e["idr"]);
        switches += m.id_switches;
    }
    // The fixtures exercise switches at all.
    assert!(switches > 0);
}
