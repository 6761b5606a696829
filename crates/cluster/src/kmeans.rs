//! k-means and minibatch k-means through linfa-clustering.
//!
//! linfa's batch k-means is "m_k-means": each update counts the old centroid as one more point, so its
//! centroids only approach the member means geometrically. After linfa stops, exact Lloyd steps
//! (labels to the nearest centroid, centroids to the mean of their members) run until the labels no longer
//! change; the returned centroids are then exactly the means of their members, and the labels are the
//! nearest centroid of every point, like scikit-learn's result.

use linfa::DatasetBase;
use linfa::prelude::*;
use linfa_clustering::{IncrKMeansError, KMeans, KMeansInit};
use ndarray::{Array2, ArrayView2};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::{
    ClusterError, Clustering, Diagnostics, Init, KMeansBackend, KMeansParams, MiniBatchParams, Point, inertia, nearest,
};

fn view(points: &[Point]) -> ArrayView2<'_, f64> {
    // Shape (n, 2) over the flat slice: cannot fail.
    ArrayView2::from_shape((points.len(), 2), points.as_flattened()).expect("n x 2 view of [[f64; 2]]")
}

fn to_array(c: &[Point]) -> Array2<f64> {
    Array2::from_shape_vec((c.len(), 2), c.as_flattened().to_vec()).expect("k x 2 array")
}

fn from_array(a: &Array2<f64>, out: &mut Vec<Point>) {
    out.clear();
    out.extend(a.rows().into_iter().map(|r| [r[0], r[1]]));
}

/// Exact Lloyd iterations from `centroids` until the labels are stable (or `max_iter`). Empty clusters
/// keep their centroid. Returns (iterations, converged, empty ids).
pub(crate) fn lloyd(
    points: &[Point],
    weights: Option<&[f64]>,
    centroids: &mut [Point],
    labels: &mut Vec<usize>,
    max_iter: u64,
) -> (usize, bool, Vec<usize>) {
    let k = centroids.len();
    labels.clear();
    labels.extend(points.iter().map(|p| nearest(p, centroids).0));
    let mut sums = vec![[0.0f64; 3]; k];
    let mut iters = 0;
    let mut converged = false;
    while (iters as u64) < max_iter {
        iters += 1;
        sums.iter_mut().for_each(|s| *s = [0.0; 3]);
        for (i, (p, &l)) in points.iter().zip(labels.iter()).enumerate() {
            let w = weights.map_or(1.0, |w| w[i]);
            let s = &mut sums[l];
            s[0] += w * p[0];
            s[1] += w * p[1];
            s[2] += w;
        }
        for (c, s) in centroids.iter_mut().zip(&sums) {
            if s[2] > 0.0 {
                *c = [s[0] / s[2], s[1] / s[2]];
            }
        }
        let mut changed = false;
        for (p, l) in points.iter().zip(labels.iter_mut()) {
            let n = nearest(p, centroids).0;
            if n != *l {
                *l = n;
                changed = true;
            }
        }
        if !changed {
            converged = true;
            break;
        }
    }
    let mut counts = vec![0usize; k];
    labels.iter().for_each(|&l| counts[l] += 1);
    let empty = (0..k).filter(|&j| counts[j] == 0).collect();
    (iters, converged, empty)
}

pub(crate) fn fit_kmeans(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    p: &KMeansParams,
    seed: u64,
) -> Result<Clustering, ClusterError> {
    if let (Some(w), KMeansBackend::Native) = (warm, p.backend) {
        return Ok(lloyd_to_fixed_point(points, w.to_vec(), p.max_iter, Init::Warm));
    }
    let rng = ChaCha8Rng::seed_from_u64(seed);
    let (init, runs, init_kind) = match warm {
        Some(w) => (KMeansInit::Precomputed(to_array(w)), 1, Init::Warm),
        None => (KMeansInit::KMeansPlusPlus, p.n_runs, Init::KMeansPlusPlus { runs: p.n_runs }),
    };
    let valid = KMeans::params_with_rng(k, rng)
        .n_runs(runs)
        .tolerance(p.tolerance)
        .max_n_iterations(p.max_iter)
        .init_method(init)
        .check()
        .map_err(|e| ClusterError::Linfa { algorithm: "k-means", message: e.to_string() })?;
    let ds = DatasetBase::new(view(points), ());
    let model = valid.fit(&ds).map_err(|e| ClusterError::Linfa { algorithm: "k-means", message: e.to_string() })?;
    let mut centroids = Vec::with_capacity(k);
    from_array(model.centroids(), &mut centroids);
    Ok(lloyd_to_fixed_point(points, centroids, p.max_iter, init_kind))
}

/// Exact Lloyd steps from `centroids` until the labels are stable (or `max_iter`), with the
/// diagnostics of the result.
fn lloyd_to_fixed_point(points: &[Point], mut centroids: Vec<Point>, max_iter: u64, init: Init) -> Clustering {
    let mut labels = Vec::with_capacity(points.len());
    let (iters, converged, empty) = lloyd(points, None, &mut centroids, &mut labels, max_iter);
    let inertia = inertia(points, &labels, &centroids);
    Clustering {
        labels,
        centroids,
        diagnostics: Diagnostics {
            iterations: iters,
            inertia,
            converged,
            init,
            empty_clusters: empty,
            summary_size: None,
            log_likelihood: None,
            reordered: false,
        },
    }
}

/// Minibatch k-means: batches of `batch_size` points from a seeded shuffle (reshuffled every epoch) are fed
/// to linfa's `fit_with`, which moves each centroid by the running mean of the points assigned to it (per
/// cluster counts start at zero, so the warm centroids only seed the first assignment). The fit stops at the
/// first batch that moves the centroids by less than `tolerance` (linfa returns `Ok`), or after
/// `max_batches` batches (`converged = false`). Labels are the nearest final centroid.
pub(crate) fn fit_minibatch(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    p: &MiniBatchParams,
    seed: u64,
) -> Result<Clustering, ClusterError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let linfa_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15);
    let (init, init_kind) = match warm {
        Some(w) => (KMeansInit::Precomputed(to_array(w)), Init::Warm),
        None => (KMeansInit::KMeansPlusPlus, Init::KMeansPlusPlus { runs: p.n_runs }),
    };
    let valid = KMeans::params_with_rng(k, linfa_rng)
        .n_runs(p.n_runs)
        .tolerance(p.tolerance)
        .init_method(init)
        .check()
        .map_err(|e| ClusterError::Linfa { algorithm: "minibatch k-means", message: e.to_string() })?;
    let n = points.len();
    let bs = p.batch_size.min(n).max(k);
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut buf: Vec<f64> = Vec::with_capacity(2 * bs);
    let mut model = None;
    let mut pos = n; // forces a shuffle first
    let mut batches = 0usize;
    let mut converged = false;
    while (batches as u64) < p.max_batches {
        buf.clear();
        while buf.len() < 2 * bs {
            if pos == n {
                order.shuffle(&mut rng);
                pos = 0;
            }
            let q = points[order[pos] as usize];
            buf.extend_from_slice(&q);
            pos += 1;
        }
        let batch = ArrayView2::from_shape((bs, 2), &buf[..]).expect("batch view");
        let ds = DatasetBase::new(batch, ());
        batches += 1;
        match valid.fit_with(model.take(), &ds) {
            Ok(m) => {
                model = Some(m);
                converged = true;
                break;
            }
            Err(IncrKMeansError::NotConverged(m)) => model = Some(m),
            Err(e) => return Err(ClusterError::Linfa { algorithm: "minibatch k-means", message: e.to_string() }),
        }
    }
    let model = model.expect("at least one batch ran");
    let mut centroids = Vec::with_capacity(k);
    from_array(model.centroids(), &mut centroids);
    let labels: Vec<usize> = points.iter().map(|q| nearest(q, &centroids).0).collect();
    let mut counts = vec![0usize; k];
    labels.iter().for_each(|&l| counts[l] += 1);
    let inertia = inertia(points, &labels, &centroids);
    Ok(Clustering {
        labels,
        centroids,
        diagnostics: Diagnostics {
            iterations: batches,
            inertia,
            converged,
            init: init_kind,
            empty_clusters: (0..k).filter(|&j| counts[j] == 0).collect(),
            summary_size: None,
            log_likelihood: None,
            reordered: false,
        },
    })
}
