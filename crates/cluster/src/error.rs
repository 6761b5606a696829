//! The one error type of the crate: every rule a parameter or an input must follow has its own variant,
//! carrying the offending values.

use thiserror::Error;

/// Why a clustering call was rejected or could not produce a result.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ClusterError {
    // ---- inputs ----
    /// `k = 0` was asked for.
    #[error("k = 0: at least one cluster is required (accepted: 1 <= k <= number of points)")]
    ZeroK,
    /// The window holds no points.
    #[error("the window has no points: there is nothing to cluster (give at least k points)")]
    NoPoints,
    /// More clusters than points were asked for.
    #[error("k = {k} is greater than the number of points ({n}); accepted: 1 <= k <= {n}")]
    KExceedsPoints {
        /// Clusters asked for.
        k: usize,
        /// Points given.
        n: usize,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} is not finite: ({x}, {y}); every coordinate must be a finite number")]
    NonFinitePoint {
        /// Index of the point.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A point lies so far from the origin that squared distances between points could overflow.
    #[error(
        "point {index} at ({x:e}, {y:e}) is too far from the origin: every coordinate must be at most {limit:e} \
         in magnitude (squared distances between points must stay finite)"
    )]
    CoordinateTooLarge {
        /// Index of the point.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// The largest magnitude accepted ([`crate::MAX_COORDINATE`]).
        limit: f64,
    },
    /// There are fewer distinct points than clusters (for example all points equal).
    #[error("only {distinct} distinct point(s) for k = {k} clusters: k distinct points are needed")]
    TooFewDistinctPoints {
        /// Clusters asked for.
        k: usize,
        /// Distinct points found (at most k - 1).
        distinct: usize,
    },
    /// The warm start does not have one centroid per cluster.
    #[error("the warm start has {got} centroids but k = {k}: give exactly one previous centroid per cluster")]
    WarmShape {
        /// Clusters asked for.
        k: usize,
        /// Centroids given.
        got: usize,
    },
    /// A warm-start centroid has a NaN or infinite coordinate.
    #[error("warm-start centroid {index} is not finite: ({x}, {y})")]
    NonFiniteWarm {
        /// Index of the centroid.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A warm-start centroid lies so far from the origin that its distances could overflow.
    #[error(
        "warm-start centroid {index} at ({x:e}, {y:e}) is too far from the origin: every coordinate must be at \
         most {limit:e} in magnitude"
    )]
    WarmTooLarge {
        /// Index of the centroid.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// The largest magnitude accepted ([`crate::MAX_COORDINATE`]).
        limit: f64,
    },
    /// Labels and points differ in length (silhouette).
    #[error("{labels} labels were given for {points} points: give one label per point")]
    LabelsLength {
        /// Labels given.
        labels: usize,
        /// Points given.
        points: usize,
    },
    /// Two labelings to compare (the adjusted Rand index) differ in length.
    #[error("the two labelings have {a} and {b} labels: give one label per point in each")]
    LabelingsLength {
        /// Labels in the first.
        a: usize,
        /// Labels in the second.
        b: usize,
    },
    /// The silhouette needs between 2 and n - 1 distinct labels.
    #[error("the silhouette needs 2 <= distinct labels <= n - 1, got {labels} distinct labels for {n} points")]
    SilhouetteLabels {
        /// Distinct labels.
        labels: usize,
        /// Points.
        n: usize,
    },
    /// The candidate range for k is empty, starts below 2, or reaches the number of points.
    #[error(
        "candidate k range {start}..={end} is invalid for {n} points: it must be non-empty, start at 2 or more and end below {n}"
    )]
    KRange {
        /// First candidate.
        start: usize,
        /// Last candidate.
        end: usize,
        /// Points given.
        n: usize,
    },

    // ---- parameters ----
    /// k-means: `n_runs = 0`.
    #[error("k-means n_runs = 0: at least one run is required")]
    KMeansRuns {
        /// The value given.
        n_runs: usize,
    },
    /// An iteration cap of 0.
    #[error("{algorithm}: max_iter = 0: at least one iteration is required")]
    MaxIterations {
        /// Which algorithm's parameter.
        algorithm: &'static str,
        /// The value given.
        max_iter: u64,
    },
    /// A convergence tolerance that is not finite and positive.
    #[error("{algorithm}: tolerance = {tolerance}: it must be finite and > 0")]
    Tolerance {
        /// Which algorithm's parameter.
        algorithm: &'static str,
        /// The value given.
        tolerance: f64,
    },
    /// Minibatch k-means: batch size 0.
    #[error("minibatch k-means batch_size = 0: it must be at least 1")]
    BatchSize {
        /// The value given.
        batch_size: usize,
    },
    /// GMM: the covariance regularisation is negative or not finite.
    #[error("GMM reg_covar = {reg_covar}: it must be finite and >= 0")]
    GmmRegCovar {
        /// The value given.
        reg_covar: f64,
    },
    /// BIRCH: the subcluster radius threshold is not finite and positive.
    #[error("BIRCH threshold = {threshold}: the subcluster radius threshold must be finite and > 0")]
    BirchThreshold {
        /// The value given.
        threshold: f64,
    },
    /// BIRCH: the branching factor is below 2.
    #[error("BIRCH branching_factor = {branching_factor}: it must be at least 2")]
    BirchBranchingFactor {
        /// The value given.
        branching_factor: usize,
    },
    /// CURE: no representatives per cluster.
    #[error("CURE representatives c = {c}: at least one representative per cluster is required")]
    CureRepresentatives {
        /// The value given.
        c: usize,
    },
    /// CURE: the shrink factor is outside [0, 1].
    #[error("CURE alpha = {alpha}: the shrink factor must be in [0, 1]")]
    CureAlpha {
        /// The value given.
        alpha: f64,
    },
    /// CURE sampling: the sample size is below 2.
    #[error("CURE sample_size = {sample_size}: it must be at least 2")]
    CureSampleSize {
        /// The value given.
        sample_size: usize,
    },
    /// CURE sampling: zero partitions.
    #[error("CURE partitions = 0: at least one partition is required")]
    CurePartitions {
        /// The value given.
        partitions: usize,
    },
    /// CURE sampling: the per-partition reduction factor is not finite and > 1.
    #[error("CURE reduction = {reduction}: each partition is reduced by this factor, it must be finite and > 1")]
    CureReduction {
        /// The value given.
        reduction: f64,
    },
    /// Agglomerative clustering: the point cap is 0.
    #[error("agglomerative max_points = 0: it must be at least 1")]
    AgglomerativeMaxPoints {
        /// The value given.
        max_points: usize,
    },
    /// Silhouette sample size below 2.
    #[error("silhouette sample_size = {sample_size}: it must be at least 2")]
    SilhouetteSample {
        /// The value given.
        sample_size: usize,
    },

    // ---- outcomes ----
    /// Agglomerative clustering on more points than its O(n^2) memory cap allows.
    #[error("agglomerative clustering of {n} points exceeds max_points = {max_points} (it needs O(n^2) memory)")]
    AgglomerativeTooManyPoints {
        /// Points given.
        n: usize,
        /// The cap.
        max_points: usize,
    },
    /// linfa reported an error that validation should have prevented.
    #[error("linfa {algorithm} failed: {message}")]
    Linfa {
        /// Which linfa algorithm.
        algorithm: &'static str,
        /// linfa's message.
        message: String,
    },
}
