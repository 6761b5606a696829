//! evtrack-cluster: clustering of a window's active pixels with warm starts.
//!
//! One entry point, [`fit`] (or [`ValidParams::fit`] after [`ClusterParams::check`]), runs any
//! [`Algorithm`] on 2-D points with `k` clusters, an optional warm start (the previous frame's
//! centroids in id order) and an explicit seed, and returns a [`Clustering`].
//!
//! | algorithm | implementation | warm start |
//! |---|---|---|
//! | k-means | linfa-clustering's `KMeans` (k-means++, `n_runs` 10, m_k-means steps): by default its algorithm written out here, bit-identical and ~4x faster ([`KMeansBackend::Native`]; linfa is the oracle, `tests/cold_kmeans.rs`), or linfa itself; then exact Lloyd steps until the labels are stable | exact Lloyd steps from the previous centroids ([`KMeansBackend::Native`], the default), or linfa `KMeansInit::Precomputed`, one run |
//! | minibatch k-means | linfa-clustering `fit_with` over seeded batches | `KMeansInit::Precomputed` |
//! | GMM | EM written here (2-D, full covariance, log-sum-exp); linfa's GMM is its test oracle | responsibilities from the nearest previous mean |
//! | BIRCH | CF-tree written here (scikit-learn's rules), Ward on the leaf subclusters | weighted k-means on the leaf subclusters from the previous centroids |
//! | CURE | written here, with sampling and partitioning for large windows | ids matched only |
//! | agglomerative | nearest-neighbour chain, Lance-Williams updates | ids matched only |
//!
//! Output invariants: `labels.len() == points.len()`, every label is `< k`, `centroids.len() == k`,
//! no centroid is NaN. With a warm start the ids are permuted after the fit by an optimal assignment
//! (squared distance between previous and new centroids, [`evtrack_core::hungarian`]), so id 0 stays id 0.
//! Without one, ids are in the algorithm's own order.
//!
//! Errors are for invalid input and parameters only (k = 0, k above the number of points or of distinct
//! points, non-finite points, a bad parameter, agglomerative above its `max_points` memory cap). What the
//! data does to a fit is a result, never an error, because a tracker calls this per window: a cluster that
//! gets no point keeps its warm (or last) centroid and is listed in [`Diagnostics::empty_clusters`] (GMM: a
//! component whose responsibility underflows keeps its previous mean and covariance at a small weight);
//! BIRCH with fewer leaf subclusters than k clusters the distinct points; CURE with a sample smaller than k
//! runs exactly on all points.
//!
//! k can be chosen by [`select_k`] (mean silhouette, [`silhouette_score`]), or by [`select_k_on`] with its
//! candidates fitted and scored on several threads (the same choice), or by [`select_k_on_sample`] with the
//! candidates fitted on the silhouette's sample only (the tracker's automatic k); points beyond [`MAX_COORDINATE`] in
//! magnitude are refused ([`ClusterError::CoordinateTooLarge`]).
//!
//! Cost per window (`cargo bench -p evtrack-cluster`, 5354 distinct pixels of two hands, k = 2, medians on a
//! loaded 2-core machine; scikit-learn 1.9.1 and pyclustering 0.10.1.2 timed on the same points, in the same
//! session, one BLAS/OpenMP thread, by `fixtures/cluster/time_reference.py`):
//!
//! | | evtrack | reference |
//! |---|---|---|
//! | k-means warm | 0.09 ms ([`KMeansBackend::Native`], the default), 0.35 ms (linfa) | `KMeans(init=prev, n_init=1)` 2.3 ms |
//! | k-means cold, 10 runs | 2.3 ms ([`KMeansBackend::Native`], the default), 10.3 ms (linfa), same centroids | `KMeans(n_init=10)` 25 ms |
//! | minibatch warm | 1.1 ms | `MiniBatchKMeans` 24 ms |
//! | GMM warm / cold | 1.2 / 7.3 ms | `GaussianMixture` 29 / 15 ms |
//! | BIRCH cold / warm | 12.8 / 2.3 ms | `Birch(0.5, 50, 2)` 1267 ms |
//! | CURE sampled / exact | 6.8 / 44 ms | pyclustering CURE (C++ core) 1969 ms |
//! | silhouette, exact | 56 ms | `silhouette_score` 443 ms |

mod birch;
mod cure;
mod error;
mod gmm;
mod grid;
mod hier;
mod kmeans;
mod metrics;
mod params;

pub use birch::birch_leaf_subclusters;
pub use error::ClusterError;
pub use metrics::{
    KScore, KSelection, SILHOUETTE_EXACT_MAX, THREADS_FROM, adjusted_rand_index, select_k, select_k_on,
    select_k_on_sample, silhouette_sampled, silhouette_score,
};
pub use params::{
    AgglomerativeParams, Algorithm, BirchParams, ClusterParams, CureParams, CureSampling, GmmParams, KMeansBackend,
    KMeansParams, Linkage, MiniBatchParams, ValidParams,
};

/// A 2-D point (x, y) in pixels.
pub type Point = [f64; 2];

/// How a fit was started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Init {
    /// From the given warm-start centroids.
    Warm,
    /// k-means++ (best of `runs` runs).
    KMeansPlusPlus {
        /// Runs made.
        runs: usize,
    },
    /// GMM started from the hard labels of a cold k-means.
    KMeansLabels,
    /// BIRCH's global step: Ward agglomerative clustering of the leaf subclusters.
    Agglomerative,
    /// Hierarchical algorithms (CURE, agglomerative) need no start.
    None,
}

/// What a fit did.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostics {
    /// Iterations (k-means: linfa's plus the final exact Lloyd steps; minibatch: batches; GMM: EM steps;
    /// BIRCH warm: weighted k-means steps; hierarchical: merges).
    pub iterations: usize,
    /// Sum over points of the squared distance to the centroid of their cluster.
    pub inertia: f64,
    /// Whether the algorithm met its convergence rule before its iteration cap (always true for the
    /// hierarchical algorithms).
    pub converged: bool,
    /// How the fit was started.
    pub init: Init,
    /// Cluster ids that got no point (their centroid is the warm centroid, or the algorithm's last one).
    pub empty_clusters: Vec<usize>,
    /// BIRCH: leaf subclusters of the CF-tree; CURE: points the hierarchy was built on (the sample).
    pub summary_size: Option<usize>,
    /// GMM: final mean log-likelihood per point.
    pub log_likelihood: Option<f64>,
    /// Whether the warm-start id matching permuted the ids.
    pub reordered: bool,
}

/// The result of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    /// Cluster id of every point, in `0..k`.
    pub labels: Vec<usize>,
    /// Centroid of every cluster id (k-means, BIRCH, CURE, agglomerative: the mean of its points;
    /// minibatch: linfa's running means; GMM: the component means).
    pub centroids: Vec<Point>,
    /// What the fit did.
    pub diagnostics: Diagnostics,
}

/// Clusters `points` into `k` clusters with `params`, starting from `warm` (the previous frame's
/// centroids, in id order) when given, all randomness from `seed`.
///
/// ```
/// use evtrack_cluster::{fit, Algorithm, ClusterParams};
/// let pts: Vec<[f64; 2]> = (0..40).map(|i| [(i % 2) as f64 * 100.0 + (i / 2) as f64 * 0.1, 5.0]).collect();
/// let p = ClusterParams::new(Algorithm::KMeans);
/// let c = fit(&pts, 2, None, &p, 0).unwrap();
/// let again = fit(&pts, 2, Some(&c.centroids), &p, 0).unwrap();
/// assert_eq!(c.labels, again.labels);
/// ```
pub fn fit(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    params: &ClusterParams,
    seed: u64,
) -> Result<Clustering, ClusterError> {
    params.check()?.fit(points, k, warm, seed)
}

impl ValidParams {
    /// Same as [`fit`], with parameters already checked (what a tracker calls per window).
    pub fn fit(
        &self,
        points: &[Point],
        k: usize,
        warm: Option<&[Point]>,
        seed: u64,
    ) -> Result<Clustering, ClusterError> {
        validate_input(points, k, warm)?;
        let p = &self.0;
        let mut c = match p.algorithm {
            Algorithm::KMeans => kmeans::fit_kmeans(points, k, warm, &p.kmeans, seed)?,
            Algorithm::MiniBatchKMeans => kmeans::fit_minibatch(points, k, warm, &p.minibatch, seed)?,
            Algorithm::Gmm => gmm::fit_gmm(points, k, warm, &p.gmm, &p.kmeans, seed)?,
            Algorithm::Birch => birch::fit_birch(points, k, warm, &p.birch)?,
            Algorithm::Cure => cure::fit_cure(points, k, &p.cure, seed)?,
            Algorithm::Agglomerative(l) => hier::fit_agglomerative(points, k, l, &p.agglomerative)?,
        };
        if let Some(w) = warm {
            c.diagnostics.reordered = match_ids(&mut c, w);
        }
        Ok(c)
    }
}

/// Checks points, k and the warm start (shape, finiteness, enough distinct points).
/// The largest coordinate magnitude the fits accept: squared distances between such points (at
/// most `8e200`), and sums of millions of them, stay finite (k-means++ draws with weights the
/// squared distances, and an infinite total weight has no distribution).
pub const MAX_COORDINATE: f64 = 1e100;

/// Refuses a point that is not finite, or beyond [`MAX_COORDINATE`] in magnitude.
pub(crate) fn check_points(points: &[Point]) -> Result<(), ClusterError> {
    if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(ClusterError::NonFinitePoint { index: i, x: points[i][0], y: points[i][1] });
    }
    if let Some(i) = points.iter().position(|p| p[0].abs().max(p[1].abs()) > MAX_COORDINATE) {
        return Err(ClusterError::CoordinateTooLarge {
            index: i,
            x: points[i][0],
            y: points[i][1],
            limit: MAX_COORDINATE,
        });
    }
    Ok(())
}

pub(crate) fn validate_input(points: &[Point], k: usize, warm: Option<&[Point]>) -> Result<(), ClusterError> {
    if k == 0 {
        return Err(ClusterError::ZeroK);
    }
    if points.is_empty() {
        return Err(ClusterError::NoPoints);
    }
    if k > points.len() {
        return Err(ClusterError::KExceedsPoints { k, n: points.len() });
    }
    check_points(points)?;
    if let Some(w) = warm {
        if w.len() != k {
            return Err(ClusterError::WarmShape { k, got: w.len() });
        }
        if let Some(i) = w.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(ClusterError::NonFiniteWarm { index: i, x: w[i][0], y: w[i][1] });
        }
        if let Some(i) = w.iter().position(|p| p[0].abs().max(p[1].abs()) > MAX_COORDINATE) {
            return Err(ClusterError::WarmTooLarge { index: i, x: w[i][0], y: w[i][1], limit: MAX_COORDINATE });
        }
    }
    let distinct = count_distinct_up_to(points, k);
    if distinct < k {
        return Err(ClusterError::TooFewDistinctPoints { k, distinct });
    }
    Ok(())
}

/// Number of distinct points, counting stops at `cap`. O(n cap).
fn count_distinct_up_to(points: &[Point], cap: usize) -> usize {
    let mut seen: Vec<Point> = Vec::with_capacity(cap);
    for p in points {
        if !seen.contains(p) {
            seen.push(*p);
            if seen.len() >= cap {
                break;
            }
        }
    }
    seen.len()
}

#[inline]
pub(crate) fn sqdist(a: &Point, b: &Point) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    dx * dx + dy * dy
}

/// `f(i, j, d)` for every point `i` with [`nearest`]'s `(j, d)` among `centroids`, with the loop
/// over the centroids unrolled for up to 8 of them (their number known to the compiler: a loop of
/// a few iterations cost as much in its own counting as in the distances).
#[inline]
pub(crate) fn for_each_nearest(points: &[Point], centroids: &[Point], mut f: impl FnMut(usize, usize, f64)) {
    #[inline(always)]
    fn run<const K: usize>(points: &[Point], centroids: &[Point], f: &mut impl FnMut(usize, usize, f64)) {
        let c: &[Point; K] = centroids.try_into().expect("K centroids");
        for (i, p) in points.iter().enumerate() {
            let (j, d) = nearest(p, c);
            f(i, j, d);
        }
    }
    match centroids.len() {
        1 => run::<1>(points, centroids, &mut f),
        2 => run::<2>(points, centroids, &mut f),
        3 => run::<3>(points, centroids, &mut f),
        4 => run::<4>(points, centroids, &mut f),
        5 => run::<5>(points, centroids, &mut f),
        6 => run::<6>(points, centroids, &mut f),
        7 => run::<7>(points, centroids, &mut f),
        8 => run::<8>(points, centroids, &mut f),
        _ => {
            for (i, p) in points.iter().enumerate() {
                let (j, d) = nearest(p, centroids);
                f(i, j, d);
            }
        }
    }
}

/// Index of the nearest centroid (first on ties) and the squared distance.
#[inline]
pub(crate) fn nearest(p: &Point, centroids: &[Point]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (j, c) in centroids.iter().enumerate() {
        let d = sqdist(p, c);
        if d < best.1 {
            best = (j, d);
        }
    }
    best
}

/// Means of the points of each label; an empty cluster keeps `fallback[j]`. Returns the empty ids.
pub(crate) fn means_of_labels(
    points: &[Point],
    labels: &[usize],
    fallback: &[Point],
    out: &mut Vec<Point>,
) -> Vec<usize> {
    let k = fallback.len();
    let mut sums = vec![[0.0f64; 3]; k];
    for (p, &l) in points.iter().zip(labels) {
        let s = &mut sums[l];
        s[0] += p[0];
        s[1] += p[1];
        s[2] += 1.0;
    }
    out.clear();
    let mut empty = Vec::new();
    for (j, s) in sums.iter().enumerate() {
        if s[2] > 0.0 {
            out.push([s[0] / s[2], s[1] / s[2]]);
        } else {
            out.push(fallback[j]);
            empty.push(j);
        }
    }
    empty
}

pub(crate) fn inertia(points: &[Point], labels: &[usize], centroids: &[Point]) -> f64 {
    points.iter().zip(labels).map(|(p, &l)| sqdist(p, &centroids[l])).sum()
}

/// Builds a clustering whose centroids are the means of the labelled points (used by the hierarchical
/// algorithms and BIRCH).
pub(crate) fn clustering_from_labels(
    points: &[Point],
    labels: Vec<usize>,
    fallback: &[Point],
    iterations: usize,
    converged: bool,
    init: Init,
    summary_size: Option<usize>,
) -> Clustering {
    let mut centroids = Vec::with_capacity(fallback.len());
    let empty = means_of_labels(points, &labels, fallback, &mut centroids);
    let inertia = inertia(points, &labels, &centroids);
    Clustering {
        labels,
        centroids,
        diagnostics: Diagnostics {
            iterations,
            inertia,
            converged,
            init,
            empty_clusters: empty,
            summary_size,
            log_likelihood: None,
            reordered: false,
        },
    }
}

/// Permutes the ids of `c` so that new id i is the cluster matched to warm centroid i by a minimum total
/// squared distance assignment. Returns whether the ids changed.
pub(crate) fn match_ids(c: &mut Clustering, warm: &[Point]) -> bool {
    let k = warm.len();
    let mut cost = Vec::with_capacity(k * k);
    for w in warm {
        for m in &c.centroids {
            cost.push(sqdist(w, m));
        }
    }
    // Finite by construction (validated inputs, finite centroids); on the impossible error keep the ids.
    let Ok(assign) = evtrack_core::hungarian(&cost, k, k) else { return false };
    // assign[i] = Some(j): warm id i takes old cluster j.
    let mut new_of_old = vec![usize::MAX; k];
    for (i, a) in assign.iter().enumerate() {
        if let Some(j) = a {
            new_of_old[*j] = i;
        }
    }
    if new_of_old.iter().enumerate().all(|(o, &n)| o == n) {
        return false;
    }
    let old = c.centroids.clone();
    for (o, &n) in new_of_old.iter().enumerate() {
        c.centroids[n] = old[o];
    }
    for l in &mut c.labels {
        *l = new_of_old[*l];
    }
    for e in &mut c.diagnostics.empty_clusters {
        *e = new_of_old[*e];
    }
    c.diagnostics.empty_clusters.sort_unstable();
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The passes with the number of centroids fixed (1 to 8) and the general one (9, 10) give
    /// [`nearest`]'s answers: on whole numbers (many exact ties, duplicate centroids), on fractions,
    /// and with infinite distances.
    #[test]
    fn for_each_nearest_is_nearest() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for case in 0..3000 {
            let k = 1 + case % 10;
            let coord = |v: u64| if case % 3 == 0 { (v % 9) as f64 } else { (v % 100_000) as f64 / 777.0 };
            let mut c: Vec<Point> = (0..k).map(|_| [coord(next()), coord(next())]).collect();
            if case % 7 == 0 && k > 1 {
                c[k - 1] = c[0];
            }
            if case % 11 == 0 {
                c[case % k] = [f64::MAX, f64::MAX];
            }
            let pts: Vec<Point> = (0..40).map(|_| [coord(next()), coord(next())]).collect();
            let mut got = Vec::new();
            for_each_nearest(&pts, &c, |i, j, d| got.push((i, j, d.to_bits())));
            let want: Vec<_> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let (j, d) = nearest(p, &c);
                    (i, j, d.to_bits())
                })
                .collect();
            assert_eq!(got, want, "case {case}, k {k}");
        }
    }
}
