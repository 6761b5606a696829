//! Why an evaluation was rejected.

use thiserror::Error;

/// Why an evaluation was rejected. Every variant names the offending input.
#[derive(Debug, Error, PartialEq)]
pub enum EvalError {
    /// Two per-event slices that must describe the same events differ in length.
    #[error(
        "{what}: {found} entries, but the ground truth has {expected} events: one entry per event is needed, in the \
         same event order"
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
        "line {} of the label files (counting the header as line 1) differs: the prediction has t_us={} x={} y={} \
         p={}, the ground truth t_us={} x={} y={} p={}; both must hold the same events in the same order",
        row + 1, pred.0, pred.1, pred.2, u8::from(pred.3), truth.0, truth.1, truth.2, u8::from(truth.3)
    )]
    EventMismatch {
        /// 1-based data row (event) number: line `row + 1` of a label file, whose line 1 is the header.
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
    /// More distinct ids than are scored ([`crate::MAX_IDS`]): the id matching keeps a dense
    /// matrix over them and takes cubic time (51,000 distinct ids aborted on a 21 GB allocation).
    #[error(
        "the {which} hold {ids} distinct ids, at most {max} are scored (one id per object, 0 for noise); are they \
         event indices?"
    )]
    TooManyIds {
        /// `"predicted labels"`, `"ground-truth labels"`, `"predicted tracks"` or `"ground-truth tracks"`.
        which: &'static str,
        /// Distinct ids found.
        ids: usize,
        /// The limit, [`crate::MAX_IDS`].
        max: usize,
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
