//! Parameters of every algorithm, linfa style: build a [`ClusterParams`], call [`ClusterParams::check`],
//! and only the returned [`ValidParams`] can fit.

use crate::ClusterError;

/// Linkage of agglomerative clustering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Linkage {
    /// Distance between the closest members.
    Single,
    /// Distance between the farthest members.
    Complete,
    /// Mean distance between members (UPGMA).
    Average,
    /// Ward's minimum increase of within-cluster variance (what BIRCH's global step uses, as scikit-learn).
    Ward,
}

/// Which clustering algorithm [`crate::fit`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// Lloyd k-means through linfa-clustering.
    KMeans,
    /// Minibatch k-means through linfa-clustering's incremental `fit_with`.
    MiniBatchKMeans,
    /// Gaussian mixture, full covariance, expectation-maximisation.
    Gmm,
    /// BIRCH: a CF-tree, then a global clustering of its leaf subclusters.
    Birch,
    /// CURE: hierarchical merging by shrunk, well-scattered representatives.
    Cure,
    /// Agglomerative (hierarchical) clustering of the points themselves.
    Agglomerative(Linkage),
}

impl Algorithm {
    /// A short lowercase name (`kmeans`, `minibatch`, `gmm`, `birch`, `cure`, `agglo-single`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::KMeans => "kmeans",
            Algorithm::MiniBatchKMeans => "minibatch",
            Algorithm::Gmm => "gmm",
            Algorithm::Birch => "birch",
            Algorithm::Cure => "cure",
            Algorithm::Agglomerative(Linkage::Single) => "agglo-single",
            Algorithm::Agglomerative(Linkage::Complete) => "agglo-complete",
            Algorithm::Agglomerative(Linkage::Average) => "agglo-average",
            Algorithm::Agglomerative(Linkage::Ward) => "agglo-ward",
        }
    }
}

/// Who runs k-means: linfa-clustering, or the same algorithms written out here.
///
/// The default is [`KMeansBackend::Native`]. Warm: it reaches the same fixed point as linfa (identical
/// labels on all 190 windows of the simulated hands scene) about 6x faster (0.13 ms vs 0.80 ms per
/// 13k-pixel window), which the pipeline's throughput target needs. Cold: linfa's k-means++ restarts and
/// m_k-means steps, bit for bit (the same random draws and floating-point operations; `tests/cold_kmeans.rs`
/// holds it to linfa), about 4x faster (2.3 ms vs 10.3 ms for 10 runs on 5.3k pixels), which makes
/// `--clusters auto` (a cold fit per candidate k per window) about 3x faster end to end. linfa stays
/// selectable and both are held to scikit-learn's k-means from the same start (`tests/oracle.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KMeansBackend {
    /// linfa-clustering's `KMeans`: k-means++ cold, `KMeansInit::Precomputed` warm (then exact Lloyd steps to
    /// the fixed point).
    Linfa,
    /// Written here, without linfa (no ndarray views per point, no rayon): warm, exact Lloyd steps from the
    /// previous centroids (same fixed point); cold, linfa's k-means++ and m_k-means runs (same centroids).
    #[default]
    Native,
}

/// k-means parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct KMeansParams {
    /// Who iterates a warm start.
    pub backend: KMeansBackend,
    /// Runs of k-means++ for a cold start; the lowest inertia wins (the reference: n_init = 10).
    /// A warm start always runs once.
    pub n_runs: usize,
    /// Iteration cap of one run.
    pub max_iter: u64,
    /// linfa's stop: a run ends when its centroids (all of them, as one vector) move by less than this, in
    /// pixels. Exact Lloyd steps then run until the labels no longer change, so the result is a Lloyd fixed
    /// point whatever this value; a loose value only moves iterations from linfa to those exact steps (which
    /// are several times cheaper per iteration than linfa's).
    pub tolerance: f64,
}

impl Default for KMeansParams {
    fn default() -> Self {
        KMeansParams { backend: KMeansBackend::default(), n_runs: 10, max_iter: 300, tolerance: 0.5 }
    }
}

/// Minibatch k-means parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MiniBatchParams {
    /// Points per batch (scikit-learn's default is 1024). Batches are drawn from a seeded shuffle of the
    /// window, epoch after epoch.
    pub batch_size: usize,
    /// Cap on the number of batches (`fit_with` calls).
    pub max_batches: u64,
    /// linfa's convergence rule: a batch that moves the centroids (all of them, as one vector) by less than
    /// this (pixels) ends the fit. With running-mean updates a batch moves a centroid by about
    /// `spread / sqrt(batch share) / batches so far`: 0.1 px is reached after a few epochs of a 5k-point window.
    pub tolerance: f64,
    /// k-means++ runs on the first batch for a cold start.
    pub n_runs: usize,
}

impl Default for MiniBatchParams {
    fn default() -> Self {
        MiniBatchParams { batch_size: 1024, max_batches: 50, tolerance: 0.1, n_runs: 3 }
    }
}

/// Gaussian mixture parameters (full covariance).
#[derive(Debug, Clone, PartialEq)]
pub struct GmmParams {
    /// EM stops when the mean log-likelihood changes by less than this (linfa and scikit-learn: 1e-3).
    pub tolerance: f64,
    /// Added to the covariance diagonals (linfa and scikit-learn: 1e-6).
    pub reg_covar: f64,
    /// EM iteration cap (linfa and scikit-learn: 100).
    pub max_iter: u64,
}

impl Default for GmmParams {
    fn default() -> Self {
        GmmParams { tolerance: 1e-3, reg_covar: 1e-6, max_iter: 100 }
    }
}

/// BIRCH parameters (scikit-learn's names and defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct BirchParams {
    /// A point joins a leaf subcluster only if the merged subcluster's radius stays at or below this (pixels).
    pub threshold: f64,
    /// Maximum subclusters per node; a node that gets one more is split.
    pub branching_factor: usize,
}

impl Default for BirchParams {
    fn default() -> Self {
        BirchParams { threshold: 0.5, branching_factor: 50 }
    }
}

/// CURE's sampling and partitioning speed-up (Guha, Rastogi, Shim 1998, sections 4.1-4.2).
#[derive(Debug, Clone, PartialEq)]
pub struct CureSampling {
    /// Windows with more points than this are clustered on a seeded random sample of this size; all points
    /// are then labelled by their nearest representative. A sample smaller than k is not drawn: such a
    /// window is clustered exactly on all its points.
    pub sample_size: usize,
    /// The sample is split into this many partitions, each clustered separately first.
    pub partitions: usize,
    /// Each partition of m points is first reduced to m / reduction clusters (the paper's q).
    pub reduction: f64,
}

impl Default for CureSampling {
    fn default() -> Self {
        CureSampling { sample_size: 1000, partitions: 2, reduction: 3.0 }
    }
}

/// CURE parameters (pyclustering's defaults: 5 representatives, compression 0.5).
#[derive(Debug, Clone, PartialEq)]
pub struct CureParams {
    /// Well-scattered representatives per cluster (c).
    pub representatives: usize,
    /// Shrink factor toward the cluster mean (alpha; pyclustering's `compression`).
    pub alpha: f64,
    /// Sampling and partitioning for large windows; `None` runs exact CURE on all points.
    pub sampling: Option<CureSampling>,
}

impl Default for CureParams {
    fn default() -> Self {
        CureParams { representatives: 5, alpha: 0.5, sampling: Some(CureSampling::default()) }
    }
}

/// Agglomerative clustering parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct AgglomerativeParams {
    /// Largest window accepted (the distance matrix takes n^2 / 2 doubles: 5000 points = 100 MB).
    pub max_points: usize,
}

impl Default for AgglomerativeParams {
    fn default() -> Self {
        AgglomerativeParams { max_points: 6000 }
    }
}

/// Everything [`crate::fit`] needs besides the points, k, the warm start and the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterParams {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// k-means parameters (also the cold start of GMM).
    pub kmeans: KMeansParams,
    /// Minibatch k-means parameters.
    pub minibatch: MiniBatchParams,
    /// GMM parameters.
    pub gmm: GmmParams,
    /// BIRCH parameters.
    pub birch: BirchParams,
    /// CURE parameters.
    pub cure: CureParams,
    /// Agglomerative parameters.
    pub agglomerative: AgglomerativeParams,
}

impl ClusterParams {
    /// Defaults for `algorithm`.
    pub fn new(algorithm: Algorithm) -> Self {
        ClusterParams {
            algorithm,
            kmeans: KMeansParams::default(),
            minibatch: MiniBatchParams::default(),
            gmm: GmmParams::default(),
            birch: BirchParams::default(),
            cure: CureParams::default(),
            agglomerative: AgglomerativeParams::default(),
        }
    }

    /// Checks every rule (all sub-parameters, whatever the algorithm) and returns the validated parameters.
    pub fn check(&self) -> Result<ValidParams, ClusterError> {
        let k = &self.kmeans;
        if k.n_runs == 0 {
            return Err(ClusterError::KMeansRuns { n_runs: k.n_runs });
        }
        check_iter("k-means", k.max_iter)?;
        check_tol("k-means", k.tolerance)?;
        let m = &self.minibatch;
        if m.batch_size == 0 {
            return Err(ClusterError::BatchSize { batch_size: m.batch_size });
        }
        if m.n_runs == 0 {
            return Err(ClusterError::KMeansRuns { n_runs: m.n_runs });
        }
        check_iter("minibatch k-means", m.max_batches)?;
        check_tol("minibatch k-means", m.tolerance)?;
        let g = &self.gmm;
        check_iter("GMM", g.max_iter)?;
        check_tol("GMM", g.tolerance)?;
        if !(g.reg_covar.is_finite() && g.reg_covar >= 0.0) {
            return Err(ClusterError::GmmRegCovar { reg_covar: g.reg_covar });
        }
        let b = &self.birch;
        if !(b.threshold.is_finite() && b.threshold > 0.0) {
            return Err(ClusterError::BirchThreshold { threshold: b.threshold });
        }
        if b.branching_factor < 2 {
            return Err(ClusterError::BirchBranchingFactor { branching_factor: b.branching_factor });
        }
        let c = &self.cure;
        if c.representatives == 0 {
            return Err(ClusterError::CureRepresentatives { c: c.representatives });
        }
        if !(0.0..=1.0).contains(&c.alpha) {
            return Err(ClusterError::CureAlpha { alpha: c.alpha });
        }
        if let Some(s) = &c.sampling {
            if s.sample_size < 2 {
                return Err(ClusterError::CureSampleSize { sample_size: s.sample_size });
            }
            if s.partitions == 0 {
                return Err(ClusterError::CurePartitions { partitions: s.partitions });
            }
            if !(s.reduction.is_finite() && s.reduction > 1.0) {
                return Err(ClusterError::CureReduction { reduction: s.reduction });
            }
        }
        if self.agglomerative.max_points == 0 {
            return Err(ClusterError::AgglomerativeMaxPoints { max_points: 0 });
        }
        Ok(ValidParams(self.clone()))
    }
}

fn check_iter(algorithm: &'static str, max_iter: u64) -> Result<(), ClusterError> {
    if max_iter == 0 { Err(ClusterError::MaxIterations { algorithm, max_iter }) } else { Ok(()) }
}

fn check_tol(algorithm: &'static str, tolerance: f64) -> Result<(), ClusterError> {
    if tolerance.is_finite() && tolerance > 0.0 {
        Ok(())
    } else {
        Err(ClusterError::Tolerance { algorithm, tolerance })
    }
}

/// Parameters that passed [`ClusterParams::check`]; the only way to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidParams(pub(crate) ClusterParams);

impl ValidParams {
    /// The validated parameters.
    pub fn params(&self) -> &ClusterParams {
        &self.0
    }
}
