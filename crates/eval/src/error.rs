//! Why an evaluation was rejected.

use thiserror::Error;

/// Why an evaluation was rejected. Every variant names the offending input.
#[derive(Debug, Error, PartialEq)]
pub enum EvalError {
    /// Two per-event slices that must describe the same events differ in length.
    #[error(
        "{what} has {found} entries but the ground-truth labels have {expected}: every slice must hold one entry per event, in the same event order"
    )]
    LengthMismatch {
        /// Which slice is off (`"predicted labels"`, `"window indices"`, `"kept mask"`).
        what: &'static str,
        /// Length of the ground truth.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// Two label files do not hold the same events in the same order.
    #[error(
        "event {row} (1-based; line {} of a label file, after its header) differs: the prediction has t_us={} x={} y={} p={}, the ground truth t_us={} x={} y={} p={}; both must hold the same events in the same order",
        row + 1, pred.0, pred.1, pred.2, u8::from(pred.3), truth.0, truth.1, truth.2, u8::from(truth.3)
    )]
    EventMismatch {
        /// 1-based row (event) number.
        row: usize,
        /// The ground-truth event `(t_us, x, y, p)`.
        truth: (i64, u16, u16, bool),
        /// The predicted event `(t_us, x, y, p)`.
        pred: (i64, u16, u16, bool),
    },
    /// There is nothing to score.
    #[error("no events to score: the label slices are empty (at least one event is needed)")]
    NoEvents,
    /// An object state has a NaN or infinite centroid.
    #[error("{which} object {id} in window {window} has a non-finite centroid {centroid:?}")]
    NonFiniteCentroid {
        /// `"predicted"` or `"ground-truth"`.
        which: &'static str,
        /// Window index.
        window: u32,
        /// Object id.
        id: u32,
        /// The centroid.
        centroid: [f64; 2],
    },
    /// The same object id appears twice in one window.
    #[error(
        "{which} object {id} appears more than once in window {window}: each object has at most one state per window"
    )]
    DuplicateObject {
        /// `"predicted"` or `"ground-truth"`.
        which: &'static str,
        /// Window index.
        window: u32,
        /// Object id.
        id: u32,
    },
    /// The centroid matching threshold is not a positive finite number of pixels.
    #[error("match threshold {value} px is invalid: it must be a finite number of pixels > 0")]
    InvalidThreshold {
        /// The value given.
        value: f64,
    },
    /// A ROC point is not inside the unit square.
    #[error("ROC point {index} (fpr {fpr}, tpr {tpr}) is invalid: both rates must be finite and within [0, 1]")]
    InvalidRocPoint {
        /// Position in the slice.
        index: usize,
        /// False-positive rate given.
        fpr: f64,
        /// True-positive rate given.
        tpr: f64,
    },
    /// The assignment solver rejected its input (an internal error: the costs built here are finite).
    #[error("assignment failed: {0}")]
    Assign(#[from] evtrack_core::AssignError),
}
