//! The metrics report: the figures of one evaluation, serialisable (to JSON
//! in the CLI).

use serde::{Deserialize, Serialize};

use crate::{
    ClassScores, ConfusionMatrix, IdPair, LabelReport, LabelScores, ObjectSwitches, TrackingMetrics, WindowScores,
};

/// The averaged figures of one matching.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Averages {
    /// Correct events / all events.
    pub accuracy: f64,
    /// Macro-averaged precision.
    pub precision_macro: f64,
    /// Macro-averaged recall.
    pub recall_macro: f64,
    /// Macro-averaged F1.
    pub f1_macro: f64,
    /// Support-weighted precision.
    pub precision_weighted: f64,
    /// Support-weighted recall (equals accuracy).
    pub recall_weighted: f64,
    /// Support-weighted F1.
    pub f1_weighted: f64,
    /// Mean per-window object IoU.
    pub mean_iou: Option<f64>,
}

impl From<&LabelScores> for Averages {
    fn from(s: &LabelScores) -> Self {
        Averages {
            accuracy: s.accuracy,
            precision_macro: s.precision_macro,
            recall_macro: s.recall_macro,
            f1_macro: s.f1_macro,
            precision_weighted: s.precision_weighted,
            recall_weighted: s.recall_weighted,
            f1_weighted: s.f1_weighted,
            mean_iou: s.mean_iou,
        }
    }
}

/// The figures of one evaluation. The top-level averages use the
/// whole-recording matching (`accuracy` is the headline); the per-window
/// matching is in `per_window_matching`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricsReport {
    /// Events scored.
    pub n_events: u64,
    /// Headline: per-event accuracy with the whole-recording id matching.
    pub accuracy: f64,
    /// Macro-averaged precision (whole-recording matching).
    pub precision_macro: f64,
    /// Macro-averaged recall (whole-recording matching).
    pub recall_macro: f64,
    /// Macro-averaged F1 (whole-recording matching).
    pub f1_macro: f64,
    /// Support-weighted precision (whole-recording matching).
    pub precision_weighted: f64,
    /// Support-weighted recall (whole-recording matching; equals accuracy).
    pub recall_weighted: f64,
    /// Support-weighted F1 (whole-recording matching).
    pub f1_weighted: f64,
    /// Mean per-window object IoU (whole-recording matching).
    pub mean_iou: Option<f64>,
    /// Mean over windows of the per-window accuracy, ids matched per window.
    pub per_window_accuracy_mean: f64,
    /// Id switches from the per-event labels (majority predicted id per true object and window).
    pub id_switches: u64,
    /// Per-class figures (whole-recording matching).
    pub per_class: Vec<ClassScores>,
    /// Classes whose precision or recall is 0/0 (counted as 0 in the macro averages).
    pub undefined_classes: Vec<String>,
    /// Confusion matrix (whole-recording matching).
    pub confusion: ConfusionMatrix,
    /// The whole-recording id matching.
    pub matching: Vec<IdPair>,
    /// The averages with the ids matched separately in every window.
    pub per_window_matching: Averages,
    /// Per-window accuracies.
    pub windows: Vec<WindowScores>,
    /// Id switches per true object.
    pub id_switches_per_object: Vec<ObjectSwitches>,
    /// Tracking metrics, when trajectories were given.
    pub tracking: Option<TrackingMetrics>,
}

impl MetricsReport {
    /// Assembles the report from the per-event scores and, when trajectories
    /// were scored, the tracking metrics.
    pub fn new(labels: &LabelReport, tracking: Option<TrackingMetrics>) -> Self {
        let g = &labels.whole_recording;
        MetricsReport {
            n_events: g.n_events,
            accuracy: g.accuracy,
            precision_macro: g.precision_macro,
            recall_macro: g.recall_macro,
            f1_macro: g.f1_macro,
            precision_weighted: g.precision_weighted,
            recall_weighted: g.recall_weighted,
            f1_weighted: g.f1_weighted,
            mean_iou: g.mean_iou,
            per_window_accuracy_mean: labels.per_window_accuracy_mean,
            id_switches: labels.id_switches,
            per_class: g.per_class.clone(),
            undefined_classes: g.undefined.iter().map(|c| c.to_string()).collect(),
            confusion: g.confusion.clone(),
            matching: labels.matching.clone(),
            per_window_matching: Averages::from(&labels.per_window),
            windows: labels.windows.clone(),
            id_switches_per_object: labels.id_switches_per_object.clone(),
            tracking,
        }
    }
}
