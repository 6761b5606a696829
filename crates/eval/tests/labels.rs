//! Hand-computed cases of the per-event scoring.

use evtrack_eval::{ClassKey, EvalError, LabelScores, match_ids, score_labels};

const T0: ClassKey = ClassKey::Truth(0);
const T1: ClassKey = ClassKey::Truth(1);
const T2: ClassKey = ClassKey::Truth(2);

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

fn class(s: &LabelScores, k: ClassKey) -> &evtrack_eval::ClassScores {
    s.per_class.iter().find(|c| c.class == k).unwrap_or_else(|| panic!("class {k} missing: {:?}", s.per_class))
}

fn all_averages(s: &LabelScores) -> [f64; 7] {
    [s.accuracy, s.precision_macro, s.recall_macro, s.f1_macro, s.precision_weighted, s.recall_weighted, s.f1_weighted]
}

#[test]
fn perfect() {
    let truth = [0, 1, 1, 2, 2, 0];
    let window = [0, 0, 0, 1, 1, 1];
    let r = score_labels(&truth, &truth, &window).unwrap();
    for s in [&r.whole_recording, &r.per_window] {
        assert_eq!(all_averages(s), [1.0; 7]);
        assert_eq!(s.mean_iou, Some(1.0));
        assert!(s.undefined.is_empty());
        assert_eq!(s.confusion.classes, vec![T0, T1, T2]);
        assert_eq!(s.confusion.counts, vec![2, 0, 0, 0, 2, 0, 0, 0, 2]);
    }
    assert_eq!(r.per_window_accuracy_mean, 1.0);
    assert_eq!(r.id_switches, 0);
    assert_eq!(r.windows.len(), 2);
}

#[test]
fn all_wrong_everything_predicted_noise() {
    let r = score_labels(&[1, 1, 2, 2], &[0, 0, 0, 0], &[0; 4]).unwrap();
    let s = &r.whole_recording;
    assert_eq!(s.accuracy, 0.0);
    assert_eq!(s.confusion.classes, vec![T0, T1, T2]);
    // noise: predicted 4 times, never true -> precision 0, recall 0/0
    let c0 = class(s, T0);
    assert_eq!((c0.support, c0.predicted, c0.tp, c0.precision, c0.recall, c0.f1), (0, 4, 0, Some(0.0), None, 0.0));
    // objects: never predicted -> precision 0/0, recall 0
    let c1 = class(s, T1);
    assert_eq!((c1.support, c1.predicted, c1.precision, c1.recall), (2, 0, None, Some(0.0)));
    assert_eq!(s.undefined, vec![T0, T1, T2]);
    assert_eq!(all_averages(s), [0.0; 7]);
    assert_eq!(s.mean_iou, Some(0.0));
    assert_eq!(r.id_switches, 0);
    assert!(r.id_switches_per_object.iter().all(|o| o.windows_detected == 0));
}

#[test]
fn all_wrong_cluster_on_noise_is_unmatched() {
    // predicted 5 lies only on true noise: it is matched to nothing.
    let r = score_labels(&[1, 1, 0, 0], &[0, 0, 5, 5], &[0; 4]).unwrap();
    let s = &r.whole_recording;
    assert!(r.matching.is_empty());
    assert_eq!(s.accuracy, 0.0);
    assert_eq!(s.confusion.classes, vec![T0, T1, ClassKey::Unmatched(5)]);
    assert_eq!(s.confusion.count(T1, T0), 2);
    assert_eq!(s.confusion.count(T0, ClassKey::Unmatched(5)), 2);
    assert_eq!(s.confusion.total(), 4);
    assert_eq!(all_averages(s), [0.0; 7]);
}

#[test]
fn all_noise() {
    let r = score_labels(&[0, 0, 0], &[0, 0, 0], &[0, 1, 1]).unwrap();
    let s = &r.whole_recording;
    assert_eq!(all_averages(s), [1.0; 7]);
    assert_eq!(s.confusion.classes, vec![T0]);
    assert_eq!(s.mean_iou, None);
    assert!(r.id_switches_per_object.is_empty());

    // Clusters where there is only noise: unmatched, wrong.
    let r = score_labels(&[0, 0, 0, 0], &[0, 3, 3, 0], &[0; 4]).unwrap();
    let s = &r.whole_recording;
    close(s.accuracy, 0.5);
    // noise: P = 2/2, R = 2/4; unmatched 3: P = 0, R undefined
    let c0 = class(s, T0);
    assert_eq!((c0.precision, c0.recall), (Some(1.0), Some(0.5)));
    close(c0.f1, 2.0 / 3.0);
    close(s.precision_macro, 0.5);
    close(s.recall_macro, 0.25);
    close(s.f1_macro, 1.0 / 3.0);
    close(s.precision_weighted, 1.0);
    close(s.recall_weighted, 0.5);
    close(s.f1_weighted, 2.0 / 3.0);
    assert_eq!(s.undefined, vec![ClassKey::Unmatched(3)]);
}

#[test]
fn permuted_ids_are_perfect_after_matching() {
    let truth = [1, 1, 1, 2, 2, 0, 3];
    let pred = [2, 2, 2, 1, 1, 0, 9];
    let r = score_labels(&truth, &pred, &[0, 0, 0, 0, 1, 1, 1]).unwrap();
    assert_eq!(all_averages(&r.whole_recording), [1.0; 7]);
    assert_eq!(all_averages(&r.per_window), [1.0; 7]);
    let pairs: Vec<_> = r.matching.iter().map(|p| (p.pred, p.truth, p.overlap)).collect();
    assert_eq!(pairs, vec![(1, 2, 2), (2, 1, 3), (9, 3, 1)]);
    assert_eq!(match_ids(&truth, &pred).unwrap(), r.matching);
    assert_eq!(r.id_switches, 0);
}

#[test]
fn id_swap_halfway_is_perfect_per_window_but_not_for_the_recording() {
    // window 0: ids right; window 1: ids swapped.
    let truth = [1, 1, 1, 2, 2, 2, 1, 1, 2, 2];
    let pred = [1, 1, 1, 2, 2, 2, 2, 2, 1, 1];
    let window = [0, 0, 0, 0, 0, 0, 1, 1, 1, 1];
    let r = score_labels(&truth, &pred, &window).unwrap();
    assert_eq!(all_averages(&r.per_window), [1.0; 7]);
    assert_eq!(r.per_window_accuracy_mean, 1.0);
    assert_eq!(r.per_window.mean_iou, Some(1.0));
    let g = &r.whole_recording;
    // the recording matching keeps 1->1, 2->2 (overlap 3 + 3 against 2 + 2)
    close(g.accuracy, 0.6);
    for k in [T1, T2] {
        let c = class(g, k);
        assert_eq!((c.support, c.predicted, c.tp), (5, 5, 3));
        close(c.f1, 0.6);
    }
    close(g.precision_macro, 0.6);
    close(g.f1_weighted, 0.6);
    // IoU: window 0 perfect, window 1 disjoint
    let ious: Vec<_> = g.iou.iter().map(|o| (o.window, o.object, o.iou)).collect();
    assert_eq!(ious, vec![(0, 1, 1.0), (0, 2, 1.0), (1, 1, 0.0), (1, 2, 0.0)]);
    assert_eq!(g.mean_iou, Some(0.5));
    let w: Vec<_> = r.windows.iter().map(|w| (w.window, w.n_events, w.accuracy, w.accuracy_whole_recording)).collect();
    assert_eq!(w, vec![(0, 6, 1.0, 1.0), (1, 4, 1.0, 0.0)]);
    // one switch per object
    assert_eq!(r.id_switches, 2);
    assert!(r.id_switches_per_object.iter().all(|o| o.switches == 1 && o.windows_detected == 2));
    // per-window matchings
    let wm: Vec<_> = r.window_matching.iter().map(|p| (p.window, p.pred, p.truth)).collect();
    assert_eq!(wm, vec![(Some(0), 1, 1), (Some(0), 2, 2), (Some(1), 1, 2), (Some(1), 2, 1)]);
}

#[test]
fn empty_window_is_skipped_and_windows_are_averaged_unweighted() {
    // window 1 has no events; window 0: 4/4 right; window 2: 1/2 right.
    let truth = [1, 1, 0, 0, 1, 0];
    let pred = [4, 4, 0, 0, 0, 0];
    let window = [0, 0, 0, 0, 2, 2];
    let r = score_labels(&truth, &pred, &window).unwrap();
    let w: Vec<_> = r.windows.iter().map(|w| (w.window, w.n_events, w.accuracy)).collect();
    assert_eq!(w, vec![(0, 4, 1.0), (2, 2, 0.5)]);
    close(r.per_window_accuracy_mean, 0.75);
    close(r.whole_recording.accuracy, 5.0 / 6.0);
    close(r.per_window.accuracy, 5.0 / 6.0);
    // the object is missed (all noise) in window 2: no switch, detected once
    assert_eq!(r.id_switches, 0);
    assert_eq!(r.id_switches_per_object[0].windows_detected, 1);
    // IoU: window 0 perfect, window 2: T = 1, P = 0
    let ious: Vec<_> = r.whole_recording.iou.iter().map(|o| (o.window, o.iou)).collect();
    assert_eq!(ious, vec![(0, 1.0), (2, 0.0)]);
}

#[test]
fn class_never_predicted_has_undefined_precision_counted_as_zero() {
    let truth = [1, 1, 1, 2, 0, 0];
    let pred = [1, 1, 1, 1, 0, 0];
    let r = score_labels(&truth, &pred, &[0; 6]).unwrap();
    let s = &r.whole_recording;
    let c2 = class(s, T2);
    assert_eq!((c2.support, c2.predicted, c2.precision, c2.recall, c2.f1), (1, 0, None, Some(0.0), 0.0));
    let c1 = class(s, T1);
    assert_eq!((c1.precision, c1.recall), (Some(0.75), Some(1.0)));
    close(c1.f1, 6.0 / 7.0);
    assert_eq!(s.undefined, vec![T2]);
    close(s.accuracy, 5.0 / 6.0);
    close(s.precision_macro, (1.0 + 0.75 + 0.0) / 3.0);
    close(s.recall_macro, 2.0 / 3.0);
    close(s.f1_macro, (1.0 + 6.0 / 7.0) / 3.0);
    close(s.precision_weighted, (2.0 + 3.0 * 0.75) / 6.0);
    close(s.recall_weighted, 5.0 / 6.0);
    close(s.f1_weighted, 16.0 / 21.0);
}

#[test]
fn extra_cluster_is_an_unmatched_class() {
    // one object split into two clusters: 1 gets it, 2 is unmatched.
    let r = score_labels(&[1, 1, 1, 1], &[1, 1, 1, 2], &[0; 4]).unwrap();
    let s = &r.whole_recording;
    assert_eq!(s.confusion.classes, vec![T1, ClassKey::Unmatched(2)]);
    close(s.accuracy, 0.75);
    let u = class(s, ClassKey::Unmatched(2));
    assert_eq!((u.support, u.predicted, u.precision, u.recall, u.f1), (0, 1, Some(0.0), None, 0.0));
    close(s.precision_macro, 0.5);
    close(s.recall_macro, 0.375);
    close(s.f1_macro, 3.0 / 7.0);
    close(s.precision_weighted, 1.0);
    close(s.recall_weighted, 0.75);
    close(s.f1_weighted, 6.0 / 7.0);
    assert_eq!(s.iou[0].iou, 0.75);
    assert_eq!(r.id_switches, 0);
}

#[test]
fn noise_is_never_reassigned() {
    // Predicted 0 sits on object 1 and predicted 1 on noise; a free assignment
    // would swap them, the rule keeps 0 -> 0 and leaves predicted 1 unmatched.
    let r = score_labels(&[1, 1, 0, 0], &[0, 0, 1, 1], &[0; 4]).unwrap();
    assert!(r.matching.is_empty());
    assert_eq!(r.whole_recording.accuracy, 0.0);
    assert_eq!(r.whole_recording.confusion.count(T0, ClassKey::Unmatched(1)), 2);
}

#[test]
fn id_switches_follow_the_majority_label() {
    // object 1: w0 majority 3, w1 majority 4, w2 all noise (skipped), w3 tie 4/5 -> 4.
    let truth = [1, 1, 1, 1, 1, 1, 1, 1, 1, 1];
    let pred = [3, 3, 4, 4, 4, 3, 0, 0, 5, 4];
    let window = [0, 0, 0, 1, 1, 1, 2, 2, 3, 3];
    let r = score_labels(&truth, &pred, &window).unwrap();
    assert_eq!(r.id_switches, 1);
    assert_eq!(r.id_switches_per_object[0].windows_detected, 3);
}

#[test]
fn order_of_events_does_not_matter() {
    let truth = [1, 2, 0, 1, 2, 2, 1, 0];
    let pred = [7, 8, 0, 8, 8, 7, 7, 7];
    let window = [0, 0, 0, 1, 1, 1, 2, 2];
    let a = score_labels(&truth, &pred, &window).unwrap();
    let rev = |v: &[u32]| v.iter().rev().copied().collect::<Vec<_>>();
    let b = score_labels(&rev(&truth), &rev(&pred), &rev(&window)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn rejects_bad_input() {
    assert_eq!(
        score_labels(&[1, 2], &[1], &[0, 0]),
        Err(EvalError::LengthMismatch { what: "predicted labels", expected: 2, found: 1 })
    );
    assert_eq!(
        score_labels(&[1, 2], &[1, 2], &[0]),
        Err(EvalError::LengthMismatch { what: "window indices", expected: 2, found: 1 })
    );
    assert_eq!(score_labels(&[], &[], &[]), Err(EvalError::NoEvents));
    let msg = score_labels(&[1, 2], &[1], &[0, 0]).unwrap_err().to_string();
    assert!(msg.contains("predicted labels: 1 entries, but the ground truth has 2 events"), "{msg}");
}

#[test]
fn label_rows_must_hold_the_same_events() {
    use evtrack_core::LabelRow;
    use evtrack_eval::{check_same_events, score_label_rows};
    let row = |t, y, frame, label| LabelRow { t_us: t, x: 3, y, p: t % 2 == 0, frame, label };
    let truth = [row(0, 1, 0, 1), row(1, 1, 0, 2), row(2, 1, 1, 1)];
    // windows come from the truth: the prediction's frame column is ignored.
    let pred = [row(0, 1, 9, 7), row(1, 1, 9, 8), row(2, 1, 9, 8)];
    let r = score_label_rows(&truth, &pred).unwrap();
    let w: Vec<_> = r.windows.iter().map(|w| w.window).collect();
    assert_eq!(w, vec![0, 1]);
    close(r.whole_recording.accuracy, 2.0 / 3.0);
    let bad = [row(0, 1, 0, 1), row(1, 5, 0, 2), row(2, 1, 1, 1)];
    let e = check_same_events(&truth, &bad).unwrap_err();
    assert_eq!(e, EvalError::EventMismatch { row: 2, truth: (1, 3, 1, false), pred: (1, 3, 5, false) });
    assert!(e.to_string().contains("line 3 of the label files (counting the header as line 1) differs"), "{e}");
    assert!(matches!(score_label_rows(&truth, &bad[..2]), Err(EvalError::LengthMismatch { found: 2, .. })));
}

#[test]
fn more_distinct_ids_than_are_scored_is_an_error_not_an_abort() {
    // a label per event (an index, say): the dense matching would need n^2 cells
    let n = 5000u32;
    let truth: Vec<u32> = (0..n).map(|i| i % 2).collect();
    let pred: Vec<u32> = (0..n).collect();
    let window = vec![0u32; n as usize];
    let e = evtrack_eval::score_labels(&truth, &pred, &window).unwrap_err();
    assert!(
        matches!(e, evtrack_eval::EvalError::TooManyIds { which: "predicted labels", ids: 5000, max: 1000 }),
        "{e}"
    );
    let e = evtrack_eval::score_labels(&pred, &truth, &window).unwrap_err();
    assert!(e.to_string().contains("ground-truth labels hold 5000 distinct ids, at most 1000"), "{e}");
    // the matching alone too
    let e = evtrack_eval::match_ids(&truth, &pred).unwrap_err();
    assert!(matches!(e, evtrack_eval::EvalError::TooManyIds { ids: 5000, .. }), "{e}");
    // at the limit it scores
    let pred: Vec<u32> = (0..n).map(|i| i % 1000).collect();
    evtrack_eval::score_labels(&truth, &pred, &window).unwrap();
}
