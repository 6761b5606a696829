//! k-means and minibatch k-means: linfa-clustering's algorithms, k-means by default written out here.
//!
//! linfa's batch k-means is "m_k-means": each update counts the old centroid as one more point, so its
//! centroids only approach the member means geometrically. Its cold fit (k-means++ restarts) runs natively
//! by default, bit-identical to linfa ([`KMeansBackend::Native`]); linfa itself runs with
//! [`KMeansBackend::Linfa`], and for minibatch k-means. After the m_k-means runs stop, exact Lloyd steps
//! (labels to the nearest centroid, centroids to the mean of their members) run until the labels no longer
//! change; the returned centroids are then exactly the means of their members, and the labels are the
//! nearest centroid of every point, like scikit-learn's result.

use linfa::DatasetBase;
use linfa::prelude::*;
use linfa_clustering::{IncrKMeansError, KMeans, KMeansInit};
use ndarray::{Array2, ArrayView2};
use rand::SeedableRng;
use rand::distributions::{Distribution, Uniform};
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::{
    ClusterError, Clustering, Diagnostics, Init, KMeansBackend, KMeansParams, MiniBatchParams, Point, for_each_nearest,
    inertia, nearest, sqdist,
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
    labels.resize(points.len(), 0);
    for_each_nearest(points, centroids, |i, j, _| labels[i] = j);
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
        for_each_nearest(points, centroids, |i, j, _| {
            changed |= j != labels[i];
            labels[i] = j;
        });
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
    match (warm, p.backend) {
        (Some(w), KMeansBackend::Native) => {
            return Ok(lloyd_to_fixed_point(points, w.to_vec(), p.max_iter, Init::Warm));
        }
        (None, KMeansBackend::Native) => {
            let centroids = linfa_cold_fit(points, k, p, seed)?;
            return Ok(lloyd_to_fixed_point(points, centroids, p.max_iter, Init::KMeansPlusPlus { runs: p.n_runs }));
        }
        _ => {}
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

/// linfa-clustering 0.8's cold `KMeans::fit` (`KMeansInit::KMeansPlusPlus`, `L2Dist`, the rng
/// `ChaCha8Rng::seed_from_u64(seed)`), written out without ndarray: the centroids of the run of
/// lowest inertia, bit for bit those linfa returns (the test `cold_fit_is_linfas_bit_for_bit`).
/// The same random draws (rand's `WeightedIndex` on the same weights, in the same order) and the
/// same floating-point operations in the same order:
/// - k-means++: the first centroid drawn with equal weights, every next one with weights the
///   squared distance to the nearest centroid so far (index 0 when they are all 0);
/// - then m_k-means steps: every point to its nearest centroid (the first of equal squared
///   distances), each centroid to (its old value + the sum of its points) / (1 + their number),
///   until the centroids (as one vector) move by less than `tolerance` or after `max_iter` steps;
///   the run's inertia is the sum (ndarray's eightfold unrolled order) of the points' squared
///   distances in the last step;
/// - `n_runs` runs from one random stream; the first of the lowest inertia wins.
///
/// It is several times faster than linfa on these 2-D points: no array view per point, no thread
/// pool (linfa's per-point loops run on rayon, so a one-thread pipeline would not be one thread).
/// The inputs are the checked ones of [`crate::ValidParams::fit`]: `1 <= k <= n`, finite.
fn linfa_cold_fit(points: &[Point], k: usize, p: &KMeansParams, seed: u64) -> Result<Vec<Point>, ClusterError> {
    let n = points.len();
    // linfa's `closest_centroid` (centroid 0, then every one strictly nearer, by ndarray-stats'
    // `sq_l2_dist(centroid, point)` = `(0 + dx^2) + dy^2`) is `nearest` here: the same squares
    // (`c - q` is exactly `-(q - c)`), the same sum, and for finite distances the same index
    let bad = |what: &str| ClusterError::Linfa { algorithm: "k-means", message: what.to_string() };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut memberships = vec![0usize; n];
    let mut dists = vec![0.0f64; n];
    let mut cum = Vec::with_capacity(n);
    let mut min_inertia = f64::INFINITY;
    let mut best = None;
    for _ in 0..p.n_runs {
        // k-means++ (linfa's `weighted_k_means_plusplus` with unit weights: multiplying by them
        // changes no distance)
        let mut centroids = vec![[0.0f64; 2]; k];
        centroids[0] = points[uniform_draw(n, &mut rng)];
        for c in 1..k {
            // the squared distance to the nearest of centroids 0..c, as a running minimum over the
            // centroids (the same value as the nearest's over all of them: a minimum rounds nothing)
            let newest = centroids[c - 1];
            for (d, q) in dists.iter_mut().zip(points) {
                let e = sqdist(q, &newest);
                *d = if c == 1 || e < *d { e } else { *d };
            }
            let i = weighted_draw(&dists, &mut cum, &mut rng).unwrap_or(0);
            centroids[c] = points[i];
        }
        let mut iterations = 0u64;
        let inertia = loop {
            for_each_nearest(points, &centroids, |i, m, d| (memberships[i], dists[i]) = (m, d));
            // linfa's `compute_centroids`: counts from 1, sums from 0, then + the old centroid
            let mut sums = vec![[0.0f64; 2]; k];
            let mut counts = vec![1usize; k];
            for (q, &m) in points.iter().zip(&memberships) {
                sums[m][0] += q[0];
                sums[m][1] += q[1];
                counts[m] += 1;
            }
            let mut moved = 0.0f64;
            for ((s, c), &cnt) in sums.iter_mut().zip(&centroids).zip(&counts) {
                for d in 0..2 {
                    s[d] = (s[d] + c[d]) / cnt as f64;
                    let diff = c[d] - s[d];
                    moved += diff * diff;
                }
            }
            centroids = sums;
            iterations += 1;
            if moved.sqrt() < p.tolerance || iterations == p.max_iter {
                break unrolled_sum(&dists);
            }
        };
        if inertia < min_inertia {
            min_inertia = inertia;
            best = Some(centroids);
        }
    }
    best.ok_or_else(|| bad("no run reached a finite inertia"))
}

/// rand 0.8's `WeightedIndex::new(weights)` and then `sample(rng)`, over `f64` weights, with the
/// cumulative sums in `cum` (reused; `WeightedIndex` allocates them per draw, and k-means++ draws
/// k times per run): the same sums in the same order (each weight added to the total of those
/// before it), the same draw (`Uniform::new(0, total)`, the distribution `WeightedIndex` samples)
/// and the same search (the first cumulative sum above the draw), so the same index from the same
/// rng state. `None`, drawing nothing, where `WeightedIndex::new` fails: no weight, a negative or
/// NaN one, or all zero. The weights' total must be finite (`Uniform::new` panics otherwise, as
/// `WeightedIndex::new` does): squared distances between points within
/// [`crate::MAX_COORDINATE`] keep it so.
fn weighted_draw(weights: &[f64], cum: &mut Vec<f64>, rng: &mut ChaCha8Rng) -> Option<usize> {
    let (&first, rest) = weights.split_first()?;
    cum.clear();
    let mut total = first;
    let mut valid = first >= 0.0;
    for &w in rest {
        valid &= w >= 0.0;
        cum.push(total);
        total += w;
    }
    if !valid || total == 0.0 {
        return None;
    }
    let chosen = Uniform::new(0.0, total).sample(rng);
    Some(cum.partition_point(|&w| w <= chosen))
}

/// [`weighted_draw`] with `n` weights of 1 (k-means++'s first centroid): their cumulative sums
/// are the whole numbers `1 ..= n - 1`, exact, so the first above the draw (in `[0, n)`) is at
/// index `floor(draw)`; the same draw, the same index, no sums.
fn uniform_draw(n: usize, rng: &mut ChaCha8Rng) -> usize {
    Uniform::new(0.0, n as f64).sample(rng).floor() as usize
}

/// ndarray's `sum` of a contiguous `f64` array: eight running sums, combined as
/// `((((0 + (p0 + p4)) + (p1 + p5)) + (p2 + p6)) + (p3 + p7))`, then the rest in order.
fn unrolled_sum(xs: &[f64]) -> f64 {
    let mut p = [0.0f64; 8];
    let mut chunks = xs.chunks_exact(8);
    for c in &mut chunks {
        for j in 0..8 {
            p[j] += c[j];
        }
    }
    let mut acc = 0.0;
    for j in 0..4 {
        acc += p[j] + p[j + 4];
    }
    for &x in chunks.remainder() {
        acc += x;
    }
    acc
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;
    use rand::distributions::WeightedIndex;

    /// linfa's cold fit (the centroids it returns, before the Lloyd steps that both backends then
    /// take) is [`linfa_cold_fit`]'s bit for bit, on pixels and on points off the grid: a sum taken
    /// in another order would show here, where the Lloyd steps after it could hide it.
    #[test]
    fn cold_fit_centroids_are_linfas_before_the_lloyd_steps() {
        let mut draws = ChaCha8Rng::seed_from_u64(11);
        for round in 0..8 {
            let n = [60, 700, 2500][round % 3];
            let pts: Vec<Point> = (0..n)
                .map(|i| {
                    let (cx, cy) = [(60.0, 50.0), (200.0, 120.0), (120.0, 220.0)][i % 3];
                    let p = [cx + draws.gen_range(-30i32..=30) as f64, cy + draws.gen_range(-25i32..=25) as f64];
                    if round % 2 == 1 { [p[0] + 0.1 * (i % 7) as f64, p[1] * 1.000_000_1] } else { p }
                })
                .collect();
            let p = KMeansParams::default();
            for k in [2, 3, 6] {
                for seed in [0, 5] {
                    let native = linfa_cold_fit(&pts, k, &p, seed).unwrap();
                    let model = KMeans::params_with_rng(k, ChaCha8Rng::seed_from_u64(seed))
                        .n_runs(p.n_runs)
                        .tolerance(p.tolerance)
                        .max_n_iterations(p.max_iter)
                        .init_method(KMeansInit::KMeansPlusPlus)
                        .fit(&DatasetBase::new(view(&pts), ()))
                        .unwrap();
                    let mut linfa = Vec::new();
                    from_array(model.centroids(), &mut linfa);
                    let bits = |c: &[Point]| c.iter().map(|q| [q[0].to_bits(), q[1].to_bits()]).collect::<Vec<_>>();
                    assert_eq!(bits(&native), bits(&linfa), "round {round}, k {k}, seed {seed}");
                }
            }
        }
    }

    /// The draws are rand's `WeightedIndex`'s, index for index and rng state for rng state, on
    /// weights with zeros, ties, one weight, all zero and invalid ones, and for the uniform first
    /// draw on 1 to 300 weights.
    #[test]
    fn weighted_draws_are_rands() {
        let mut draws = ChaCha8Rng::seed_from_u64(7);
        let mut cum = Vec::new();
        for case in 0..400 {
            let n = 1 + case % 37;
            let mut w: Vec<f64> = (0..n)
                .map(|_| match draws.gen_range(0..4) {
                    0 => 0.0,
                    1 => draws.gen_range(0..5) as f64,
                    _ => draws.gen_range(0.0..1e3),
                })
                .collect();
            match case % 50 {
                0 => w.iter_mut().for_each(|v| *v = 0.0),
                1 => w[n / 2] = -1.0,
                2 => w[n - 1] = f64::NAN,
                _ => {}
            }
            let seed = draws.r#gen::<u64>();
            let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(seed), ChaCha8Rng::seed_from_u64(seed));
            let want = WeightedIndex::new(&w).ok().map(|d| d.sample(&mut a));
            assert_eq!(weighted_draw(&w, &mut cum, &mut b), want, "case {case}: {w:?}");
            assert_eq!(a.r#gen::<u64>(), b.r#gen::<u64>(), "case {case}: the rng states part");
        }
        assert_eq!(weighted_draw(&[], &mut cum, &mut ChaCha8Rng::seed_from_u64(1)), None);
        for n in 1..300 {
            let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(n as u64), ChaCha8Rng::seed_from_u64(n as u64));
            for _ in 0..20 {
                let want = WeightedIndex::new(std::iter::repeat_n(1.0f64, n)).unwrap().sample(&mut a);
                assert_eq!(uniform_draw(n, &mut b), want, "n {n}");
            }
        }
    }
}
