//! Errors of the tracker and the pipeline.

use thiserror::Error;

/// Why tracking could not run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrackError {
    /// A fixed k of 0.
    #[error("the number of clusters must be at least 1, got 0")]
    ZeroClusters,
    /// An automatic k range that is empty or starts at 0.
    #[error("automatic cluster range {min}..={max} is invalid; expected 1 <= min <= max")]
    BadClusterRange {
        /// Smallest k.
        min: usize,
        /// Largest k.
        max: usize,
    },
    /// A k (fixed, or the top of an automatic range) above [`crate::MAX_CLUSTERS`].
    #[error(
        "{k} clusters is more than this method handles; expected at most {max} (a window with fewer tracked \
         objects than k is clustered cold, with k-means++ restarts, in time growing with k)"
    )]
    TooManyClusters {
        /// The k given.
        k: usize,
        /// The largest k accepted.
        max: usize,
    },
    /// A parameter outside its accepted range.
    #[error("parameter {name} = {value} is out of range; accepted: {accepted}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is accepted.
        accepted: &'static str,
    },
    /// Overlap exit threshold above the entry threshold.
    #[error("overlap_exit ({exit}) must not exceed overlap_enter ({enter})")]
    Hysteresis {
        /// Entry threshold.
        enter: f64,
        /// Exit threshold.
        exit: f64,
    },
    /// Weights given for a different number of points.
    #[error("{weights} weights given for {points} points")]
    WeightsLength {
        /// Points.
        points: usize,
        /// Weights.
        weights: usize,
    },
    /// Event times given for a different number of points.
    #[error("{times} point times given for {points} points")]
    TimesLength {
        /// Points.
        points: usize,
        /// Times.
        times: usize,
    },
    /// A point with a coordinate that is not a finite number.
    #[error("point {index} is ({x}, {y}); expected finite coordinates (pixels)")]
    NonFinitePoint {
        /// Index of the point in the window.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A clusterer returned a result of the wrong shape.
    #[error("the clustering of {points} points into {k} clusters returned labels or centroids of the wrong shape")]
    BadClustering {
        /// Points given.
        points: usize,
        /// Clusters asked for.
        k: usize,
    },
    /// The clustering algorithm failed.
    #[error("clustering window {window} failed: {message}")]
    Cluster {
        /// Window index.
        window: u32,
        /// The algorithm's message.
        message: String,
    },
    /// Noise removal failed.
    #[error("noise removal in window {window} failed: {message}")]
    Denoise {
        /// Window index.
        window: u32,
        /// The message.
        message: String,
    },
    /// The assignment solver failed.
    #[error("id assignment failed: {0}")]
    Assign(String),
    /// Windows could not be made.
    #[error("cutting the recording into windows failed: {0}")]
    Window(String),
    /// The configuration text is not valid.
    #[error("invalid pipeline configuration: {0}")]
    Config(String),
    /// The caller's per-window callback asked the run to stop.
    #[error("the run was stopped by its caller after window {window}")]
    Stopped {
        /// The last window done.
        window: u32,
    },
}
