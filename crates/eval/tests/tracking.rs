//! Hand-computed cases of the tracking metrics.

use evtrack_core::{ObjectState, TrackMode};
use evtrack_eval::{DEFAULT_MATCH_THRESHOLD_PX, EvalError, TrackingMetrics, TrackingParams, score_tracks};

fn s(window: u32, id: u32, x: f64, y: f64) -> ObjectState {
    ObjectState { window, id, mode: TrackMode::Truth, centroid: [x, y], velocity: [0.0; 2], hull: vec![] }
}

fn run(truth: &[ObjectState], pred: &[ObjectState]) -> TrackingMetrics {
    score_tracks(truth, pred, &TrackingParams::default()).unwrap()
}

fn close(a: Option<f64>, b: f64) {
    let a = a.expect("defined");
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

/// Two objects moving right, far apart, for `n` windows.
fn two_objects(n: u32, ids: [u32; 2]) -> Vec<ObjectState> {
    (0..n).flat_map(|w| [s(w, ids[0], 10.0 + w as f64, 50.0), s(w, ids[1], 200.0 - w as f64, 100.0)]).collect()
}

#[test]
fn perfect_tracks() {
    let truth = two_objects(3, [1, 2]);
    let m = run(&truth, &two_objects(3, [10, 20]));
    assert_eq!(m.mota, Some(1.0));
    assert_eq!(m.motp_px, Some(0.0));
    assert_eq!(m.idf1, Some(1.0));
    assert_eq!((m.idp, m.idr), (Some(1.0), Some(1.0)));
    assert_eq!((m.matches, m.false_negatives, m.false_positives, m.id_switches), (6, 0, 0, 0));
    assert_eq!((m.num_truth, m.num_pred, m.num_truth_ids, m.num_pred_ids, m.frames), (6, 6, 2, 2, 3));
    assert_eq!(m.match_threshold_px, DEFAULT_MATCH_THRESHOLD_PX);
}

#[test]
fn one_id_switch() {
    let truth: Vec<_> = (0..4).map(|w| s(w, 1, 50.0, 50.0)).collect();
    let pred: Vec<_> = (0..4).map(|w| s(w, if w < 2 { 1 } else { 2 }, 51.0, 50.0)).collect();
    let m = run(&truth, &pred);
    assert_eq!(m.id_switches, 1);
    close(m.mota, 0.75);
    close(m.motp_px, 1.0);
    assert_eq!((m.idtp, m.idfp, m.idfn), (2, 2, 2));
    close(m.idf1, 0.5);
    close(m.idp, 0.5);
    close(m.idr, 0.5);
}

#[test]
fn switch_after_a_gap_is_counted() {
    // object missed in window 1, re-found under another id in window 2.
    let truth: Vec<_> = (0..3).map(|w| s(w, 1, 50.0, 50.0)).collect();
    let pred = [s(0, 7, 50.0, 50.0), s(2, 8, 50.0, 50.0)];
    let m = run(&truth, &pred);
    assert_eq!((m.false_negatives, m.id_switches), (1, 1));
    close(m.mota, 1.0 / 3.0);
    // IDTP 1 (either 7 or 8), IDFN 2, IDFP 1
    close(m.idf1, 2.0 / (2.0 + 1.0 + 2.0));
}

#[test]
fn missed_object() {
    let truth = two_objects(3, [1, 2]);
    let pred: Vec<_> =
        truth.iter().filter(|o| o.id == 1).map(|o| s(o.window, 5, o.centroid[0], o.centroid[1])).collect();
    let m = run(&truth, &pred);
    assert_eq!((m.false_negatives, m.false_positives, m.id_switches), (3, 0, 0));
    close(m.mota, 0.5);
    assert_eq!((m.idtp, m.idfp, m.idfn), (3, 0, 3));
    close(m.idf1, 2.0 / 3.0);
    close(m.idp, 1.0);
    close(m.idr, 0.5);
}

#[test]
fn false_track() {
    let truth = [s(0, 1, 50.0, 50.0), s(1, 1, 52.0, 50.0)];
    let mut pred = truth.to_vec();
    pred.extend([s(0, 9, 300.0, 200.0), s(1, 9, 300.0, 200.0)]);
    let m = run(&truth, &pred);
    assert_eq!((m.false_negatives, m.false_positives), (0, 2));
    close(m.mota, 0.0);
    close(m.idf1, 4.0 / 6.0);
    close(m.idp, 0.5);
    close(m.idr, 1.0);
}

#[test]
fn threshold_is_inclusive_and_applies() {
    let truth = [s(0, 1, 0.0, 0.0)];
    for (dx, matched) in [(15.0, true), (20.0, true), (25.0, false)] {
        let m = run(&truth, &[s(0, 1, dx, 0.0)]);
        if matched {
            assert_eq!((m.matches, m.mota, m.motp_px), (1, Some(1.0), Some(dx)), "{dx}");
        } else {
            assert_eq!((m.matches, m.false_negatives, m.false_positives), (0, 1, 1));
            assert_eq!((m.mota, m.motp_px, m.idf1), (Some(-1.0), None, Some(0.0)));
        }
    }
    let m = score_tracks(&truth, &[s(0, 1, 25.0, 0.0)], &TrackingParams { match_threshold_px: 30.0 }).unwrap();
    assert_eq!(m.matches, 1);
}

#[test]
fn previous_matches_are_kept_while_valid() {
    // Window 1: the nearest-pair assignment would swap (cost 2 + 2 < 10 + 10),
    // but both previous correspondences are still within 20 px: kept, no switch.
    let truth = [s(0, 1, 0.0, 0.0), s(0, 2, 100.0, 0.0), s(1, 1, 0.0, 0.0), s(1, 2, 12.0, 0.0)];
    let pred = [s(0, 1, 0.0, 0.0), s(0, 2, 100.0, 0.0), s(1, 1, 10.0, 0.0), s(1, 2, 2.0, 0.0)];
    let m = run(&truth, &pred);
    assert_eq!(m.id_switches, 0);
    close(m.motp_px, 5.0);
    close(m.mota, 1.0);
    // Without a valid previous match (window 0 far away), the Hungarian picks the cheaper swap.
    let pred = [s(0, 1, 0.0, 0.0), s(0, 2, 100.0, 0.0), s(1, 1, 12.0, 0.0), s(1, 2, 0.0, 0.0)];
    let truth2 = [s(0, 1, 0.0, 0.0), s(0, 2, 100.0, 0.0), s(1, 1, 0.0, 0.0), s(1, 2, 40.0, 0.0)];
    let m = run(&truth2, &pred);
    // gt 2 moved 60 px: its old match is gone; gt 1 keeps pred 1 (12 px);
    // gt 2 (40) vs pred 2 (0): 40 px, no match.
    assert_eq!((m.matches, m.false_negatives, m.false_positives, m.id_switches), (3, 1, 1, 0));
}

#[test]
fn last_match_is_kept_across_a_gap() {
    // gt 1 matched to 5 in window 0, missed in window 1; in window 2 pred 5 is
    // 15 px away and pred 6 only 1 px: 5 is kept, 6 is a false positive.
    let truth = [s(0, 1, 0.0, 0.0), s(1, 1, 0.0, 0.0), s(2, 1, 0.0, 0.0)];
    let pred = [s(0, 5, 0.0, 0.0), s(2, 5, 15.0, 0.0), s(2, 6, 1.0, 0.0)];
    let m = run(&truth, &pred);
    assert_eq!((m.matches, m.false_negatives, m.false_positives, m.id_switches), (2, 1, 1, 0));
    close(m.motp_px, 7.5);
}

#[test]
fn hungarian_maximises_matches_then_minimises_distance() {
    // gt a at 0, gt b at 30; hyp p at 15, hyp q at 34: a-p (15) + b-q (4) = 19
    // beats a-q (34, invalid) and b-p (15).
    let truth = [s(0, 1, 0.0, 0.0), s(0, 2, 30.0, 0.0)];
    let pred = [s(0, 5, 15.0, 0.0), s(0, 6, 34.0, 0.0)];
    let m = run(&truth, &pred);
    assert_eq!(m.matches, 2);
    close(m.motp_px, (15.0 + 4.0) / 2.0);
    // one hyp between two gts, within reach of both: one match only.
    let pred = [s(0, 5, 15.0, 0.0)];
    let m = run(&truth, &pred);
    assert_eq!((m.matches, m.false_negatives), (1, 1));
    // a hyp 10 px from b and 18 px from a, another 19 px from a only (a at 0, b at 28):
    // matching the first to a would leave b unmatched; both must be matched.
    let truth = [s(0, 1, 0.0, 0.0), s(0, 2, 28.0, 0.0)];
    let pred = [s(0, 5, 18.0, 0.0), s(0, 6, -19.0, 0.0)];
    let m = run(&truth, &pred);
    assert_eq!(m.matches, 2);
}

#[test]
fn empty_inputs() {
    let m = run(&[], &[]);
    assert_eq!((m.mota, m.motp_px, m.idf1, m.idp, m.idr), (None, None, None, None, None));
    let m = run(&[], &[s(0, 1, 0.0, 0.0)]);
    assert_eq!((m.mota, m.idp, m.idf1), (None, Some(0.0), Some(0.0)));
    let m = run(&[s(0, 1, 0.0, 0.0)], &[]);
    assert_eq!((m.mota, m.idr), (Some(0.0), Some(0.0)));
}

#[test]
fn rejects_bad_input() {
    let ok = [s(0, 1, 0.0, 0.0)];
    assert_eq!(
        score_tracks(&ok, &[s(0, 1, 0.0, 0.0), s(0, 1, 5.0, 0.0)], &TrackingParams::default()),
        Err(EvalError::DuplicateObject { which: "predicted", window: 0, id: 1 })
    );
    assert!(matches!(
        score_tracks(&[s(3, 2, f64::NAN, 0.0)], &ok, &TrackingParams::default()),
        Err(EvalError::NonFiniteCentroid { which: "ground-truth", window: 3, id: 2, .. })
    ));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            score_tracks(&ok, &ok, &TrackingParams { match_threshold_px: bad }),
            Err(EvalError::InvalidThreshold { .. })
        ));
        assert!(matches!(TrackingParams { match_threshold_px: bad }.check(), Err(EvalError::InvalidThreshold { .. })));
    }
    TrackingParams { match_threshold_px: 0.5 }.check().unwrap();
}
