//! The metrics report and its JSON form.

use evtrack_core::{ObjectState, TrackMode};
use evtrack_eval::{MetricsReport, TrackingParams, score_labels, score_tracks};

#[test]
fn json_has_the_required_keys() {
    let truth = [1, 1, 1, 2, 2, 2, 1, 1, 2, 2, 0];
    let pred = [1, 1, 1, 2, 2, 2, 2, 2, 1, 1, 0];
    let window = [0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1];
    let labels = score_labels(&truth, &pred, &window).unwrap();
    let s = |window, id| ObjectState {
        window,
        id,
        mode: TrackMode::Truth,
        centroid: [10.0 * id as f64, 0.0],
        velocity: [0.0; 2],
        hull: vec![],
    };
    let tracks = score_tracks(&[s(0, 1), s(1, 1)], &[s(0, 1), s(1, 1)], &TrackingParams::default()).unwrap();
    let report = MetricsReport::new(&labels, Some(tracks));
    let v = serde_json::to_value(&report).unwrap();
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
        "per_class",
        "confusion",
        "mean_iou",
        "per_window_matching",
        "windows",
        "tracking",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {v}");
    }
    assert_eq!(v["accuracy"], serde_json::json!(labels.whole_recording.accuracy));
    assert_eq!(v["accuracy"].as_f64().unwrap(), 7.0 / 11.0);
    assert_eq!(v["per_window_accuracy_mean"], serde_json::json!(1.0));
    assert_eq!(v["id_switches"], serde_json::json!(2));
    assert_eq!(v["tracking"]["mota"], serde_json::json!(1.0));
    assert_eq!(v["per_class"][0]["class"], serde_json::json!({"kind": "truth", "id": 0}));
    // Round trip.
    let back: MetricsReport = serde_json::from_value(v).unwrap();
    assert_eq!(back, report);
}
