//! Metrics of evtrack: per-event scoring of predicted labels against ground
//! truth (accuracy, precision, recall, F1, confusion, IoU, id switches),
//! tracking metrics of trajectories (CLEAR MOT, identity metrics) and
//! denoising metrics (signal and noise kept, ROC AUC).
//!
//! Architecture invariant: no IO; depends only on `evtrack-core` (plus serde
//! derives for the report and thiserror).
//!
//! # Per-event scoring ([`score_labels`])
//!
//! Input: per event, in the same event order, the true id `t` (0 = noise /
//! background), the predicted id `p` (0 = noise / removed by the denoiser) and
//! the window index.
//!
//! ## Id matching
//! Predicted ids are arbitrary, so they are first matched to true ids by an
//! optimal one-to-one assignment (Hungarian, [`evtrack_core::hungarian`])
//! maximising the number of events carrying both ids:
//! - **noise is not reassigned**: predicted 0 is always matched to true 0, and
//!   neither takes part in the assignment. Calling noise "noise" is a claim of
//!   the method (the denoiser's output), and letting the assignment map a
//!   cluster onto the noise class would reward a method for putting noise in a
//!   cluster;
//! - pairs without a common event are never matched;
//! - a predicted id left without a partner (more clusters than objects, or a
//!   cluster lying only on noise) becomes a class of its own,
//!   [`ClassKey::Unmatched`]: all its events are wrong.
//!
//! Two matchings are computed:
//! - **whole recording**: one assignment over all events. A tracker that swaps
//!   two ids halfway is wrong on one half. This is the matching of the headline;
//! - **per window**: one assignment per window. Id swaps between windows are
//!   forgiven; what remains measures the segmentation of each window.
//!
//! ## The paper's equations and the multi-class reading
//! The paper (section 4.4, equations 1-3) defines, with TP, FP, FN, TN the
//! true/false positives/negatives:
//!
//! - Accuracy = (TP + TN) / (TP + TN + FP + FN)
//! - Precision = TP / (TP + FP) (1)
//! - Recall = TP / (TP + FN) (2)
//! - F1 = 2 * Precision * Recall / (Precision + Recall) (3)
//!
//! With objects and noise there are several classes, each event has one true
//! and one (matched) predicted class, and the figures are read one-vs-rest per
//! class `c` (noise is a class like the others):
//! TP_c = events with true c predicted c, FP_c = predicted c but true not c,
//! FN_c = true c but predicted not c.
//! - **accuracy** = sum_c TP_c / N, the fraction of events whose matched label
//!   is right (the multi-class accuracy; for two classes it is exactly
//!   (TP + TN) / (TP + TN + FP + FN));
//! - per class: precision_c = TP_c / (TP_c + FP_c), recall_c = TP_c / (TP_c + FN_c),
//!   F1_c = 2 TP_c / (2 TP_c + FP_c + FN_c) (= 2PR/(P+R));
//! - **macro** averages: the unweighted mean of the per-class figures;
//!   **weighted** averages: the mean weighted by true support (TP_c + FN_c).
//!   The weighted recall always equals the accuracy.
//!
//! The class set is the union of the true classes and the matched predicted
//! classes (as scikit-learn does with its default `labels`), so an unmatched
//! predicted id is a class with zero support.
//!
//! ## Empty classes (0/0)
//! A precision or recall whose denominator is 0 is undefined. It is reported
//! as `None` (JSON `null`) in [`ClassScores`], the class is listed in
//! [`LabelScores::undefined`], and it counts as **0 in the macro averages**
//! (scikit-learn's `zero_division=0`, which is also what its default does after
//! its warning). Two cases exist:
//! - a true class that is never predicted: precision undefined (its recall is 0);
//! - an unmatched predicted id: recall undefined (its precision is 0).
//!
//! Excluding them instead would raise the macro figures of a method that
//! misses an object entirely or splits one into several clusters. F1 is always
//! defined (2TP + FP + FN > 0 for every class in the set). Weighted averages are
//! unaffected by zero-support classes.
//!
//! ## Which figure is the headline, and why
//! The headline is the **accuracy with the whole-recording matching**:
//! - the paper reports accuracy as its result (95.35 %, Table 1 and abstract);
//! - accuracy is one figure over all events, independent of how classes are
//!   averaged, which the paper does not state;
//! - the whole-recording matching is what tracking is for: the hybrid method's
//!   point is that ids stay stable from window to window. Per-window matching
//!   would give the regular approach (re-clustered every window, with arbitrary
//!   ids) the same credit for a window as a stable tracker.
//!
//! For comparing precision, recall and F1 with the paper, use the **macro**
//! figures: the paper's F1 is below both its precision and recall (e.g.
//! 78.88 % vs 79.04 % and 82.55 %), which happens for a mean of per-class F1
//! but never for the F1 of the averaged precision and recall, and its recall
//! differs from its accuracy, which rules out support weighting.
//!
//! ## Per-window accuracy and IoU
//! [`LabelReport::windows`] lists, for every window that has at least one
//! event, its accuracy under both matchings. `per_window_accuracy_mean` is the
//! unweighted mean over those windows of the per-window-matching accuracy; a
//! window index without events (an empty window) does not appear and does not
//! count.
//!
//! IoU ([`ObjectIou`]): for every true object g >= 1 and window w where g has
//! events or the predicted id matched to g has events, with T = events of w
//! whose true id is g and P = events of w whose predicted id is matched to g,
//! IoU = |T ∩ P| / |T ∪ P|. Noise is not an object and has no IoU; the events
//! of unmatched predicted ids are in no P. `mean_iou` is the unweighted mean over
//! all such (window, object) entries.
//!
//! ## Id switches from labels
//! For every true object g >= 1 and every window w where at least one of g's
//! events has a non-zero predicted id, the object's label in w is its majority
//! non-zero predicted id (raw, before matching; ties go to the smallest id).
//! Windows where all of g's events are predicted noise are skipped (the object
//! is missed there, not switched). One id switch is counted each time this
//! label differs from its value in the previous window (in window order) where
//! it was defined. `id_switches` is the sum over objects.
//!
//! # Tracking metrics ([`score_tracks`])
//!
//! Input: predicted and true [`evtrack_core::ObjectState`]s (window, id,
//! centroid). In every window (the sorted union of windows with a true or a
//! predicted state) true and predicted objects are matched by centroid
//! distance, a pair being allowed when the distance is at most
//! [`TrackingParams::match_threshold_px`] (default
//! [`DEFAULT_MATCH_THRESHOLD_PX`] = 20 px, justified there). Following CLEAR MOT
//! (Bernardin and Stiefelhagen 2008) as py-motmetrics 1.4 implements it (checked
//! against it by the oracle test):
//! 1. the last correspondence of every true object (from the latest window where
//!    it was matched, also across windows where it was missed) is kept when both
//!    objects are present and still within the threshold;
//! 2. the remaining objects are matched by the Hungarian method minimising the
//!    total distance among allowed pairs (as many pairs as possible first);
//! 3. a match (g, h) where g was last matched (in any earlier window) to a
//!    hypothesis other than h is an id switch (IDSW).
//!
//! Unmatched true states are misses (FN), unmatched predicted states false
//! positives (FP). With GT the number of true states:
//! - MOTA = 1 - (FN + FP + IDSW) / GT (can be negative);
//! - MOTP = mean centroid distance of the matches, in pixels (lower is better).
//!
//! Identity metrics (Ristani et al. 2016): trajectories (all states of an id)
//! are matched one-to-one globally, minimising IDFN + IDFP; with m(g, h) the
//! number of windows where g and h are both present within the threshold,
//! this is the assignment maximising the sum of m, which gives
//! IDTP = sum of m over the matched pairs, IDFN = GT - IDTP,
//! IDFP = (predicted states) - IDTP, and
//! IDP = IDTP / (IDTP + IDFP), IDR = IDTP / (IDTP + IDFN),
//! IDF1 = 2 IDTP / (2 IDTP + IDFP + IDFN).
//!
//! # Denoising metrics ([`denoise_rates`], [`roc_auc`])
//! With per-event truth signal / noise and the filter's kept mask: signal kept
//! = TPR = kept signal / signal, noise kept = FPR = kept noise / noise. Over a
//! parameter sweep, the ROC AUC is the trapezoid area under the (FPR, TPR)
//! points sorted by FPR, with (0, 0) and (1, 1) added; see [`roc_auc`].

mod denoise;
mod error;
mod labels;
mod report;
mod tracking;

pub use denoise::{DenoiseRates, RocPoint, denoise_rates, roc_auc};
pub use error::EvalError;

/// The most distinct ids (labels of events, or objects of tracks) one side of a score may hold:
/// the id matching keeps a dense matrix over them and takes cubic time. A tracker gives one id
/// per object and 0 for noise, far fewer; more is refused with [`EvalError::TooManyIds`].
pub const MAX_IDS: usize = 1000;

/// Refuses more than [`MAX_IDS`] distinct `ids`, which names as `which`.
pub(crate) fn check_id_count(ids: impl IntoIterator<Item = u32>, which: &'static str) -> Result<(), EvalError> {
    let n = ids.into_iter().collect::<std::collections::HashSet<u32>>().len();
    if n > MAX_IDS {
        return Err(EvalError::TooManyIds { which, ids: n, max: MAX_IDS });
    }
    Ok(())
}
pub use labels::{
    ClassKey, ClassScores, ConfusionMatrix, IdPair, LabelReport, LabelScores, ObjectIou, ObjectSwitches, WindowScores,
    check_same_events, majority_ids, match_ids, score_label_rows, score_labels,
};
pub use report::{Averages, MetricsReport};
pub use tracking::{DEFAULT_MATCH_THRESHOLD_PX, TrackingMetrics, TrackingParams, score_tracks};

/// The label rows and object states the API takes (from `evtrack-core`), so that a user of this
/// crate alone need not depend on that one too.
pub use evtrack_core::{LabelRow, ObjectState, TrackMode};
