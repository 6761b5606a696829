//! Gaussian mixture (full covariance) by expectation-maximisation, written here for 2-D points.
//!
//! Why not linfa's `GaussianMixtureModel` directly: it cannot take initial means (its only inits are its own
//! k-means and random responsibilities), and it evaluates `ln(sum(exp(.)))` without shifting by the maximum,
//! so a point far from every component yields `ln(0)` and NaN responsibilities. This EM follows linfa's
//! (and scikit-learn's) steps exactly: initial hard responsibilities -> M-step -> repeat { E-step, M-step }
//! until the mean log-likelihood of the E-step changes by less than `tolerance`; `reg_covar` is added to the
//! covariance diagonals; labels are the most responsible component of the final model. The start differs:
//! - cold: the hard labels of a cold k-means (linfa, k-means++, n_runs and seed from the k-means parameters),
//!   which is what linfa and scikit-learn do;
//! - warm: every point to its nearest previous mean, so the first M-step starts next to the previous frame.
//!
//! linfa's GMM is the test oracle: started from the same k-means labels, this EM gives the same means.
//!
//! A per-window fit never fails on the data (scikit-learn and linfa would raise here):
//! - a component whose total responsibility falls below [`EMPTY_RESPONSIBILITY`] (a warm mean far from
//!   every point, or responsibilities that underflow to 0) keeps its previous mean and covariance (on the
//!   first M-step: its warm mean or k-means centroid, with the covariance of all points plus `reg_covar`),
//!   gets a weight floor of 1e-10 (the weights are renormalised) and EM continues; a component that ends with
//!   no point is listed in `Diagnostics::empty_clusters`, its centroid being that kept mean;
//! - a covariance that is numerically not positive definite (possible with `reg_covar = 0`) gets a small
//!   diagonal jitter (`1e-6 * max(1, trace / 2)`, raised tenfold until its Cholesky factor exists).

use crate::{ClusterError, Clustering, Diagnostics, GmmParams, Init, KMeansParams, Point, inertia, nearest};

const LN_2PI: f64 = 1.837_877_066_409_345_5; // ln(2 pi)

#[derive(Debug, Clone, Copy)]
struct Comp {
    w: f64,
    mu: Point,
    // Cholesky factor of the covariance: [[l11, 0], [l21, l22]].
    l11: f64,
    l21: f64,
    l22: f64,
}

impl Comp {
    #[inline]
    fn log_pdf(&self, p: &Point) -> f64 {
        let d1 = p[0] - self.mu[0];
        let d2 = p[1] - self.mu[1];
        let z1 = d1 / self.l11;
        let z2 = (d2 - self.l21 * z1) / self.l22;
        -0.5 * (z1 * z1 + z2 * z2 + 2.0 * LN_2PI) - (self.l11.ln() + self.l22.ln())
    }
}

/// Total responsibility (in points) below which a component counts as empty in an M-step.
pub(crate) const EMPTY_RESPONSIBILITY: f64 = 1e-8;

/// Weight of an empty component (before the weights are renormalised): small, never 0, so `ln(w)` stays
/// finite and the component can take points back if they come near its mean.
const WEIGHT_FLOOR: f64 = 1e-10;

/// Result of EM.
pub(crate) struct GmmFit {
    pub means: Vec<Point>,
    pub labels: Vec<usize>,
    pub iterations: usize,
    pub converged: bool,
    pub log_likelihood: f64,
    /// Components that got no point in the final labels.
    pub empty: Vec<usize>,
}

/// Cholesky factor `(l11, l21, l22)` of `[[a, b], [b, c]]`, or `None` when it is not (numerically) positive
/// definite.
fn chol(a: f64, b: f64, c: f64) -> Option<(f64, f64, f64)> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) || a <= 0.0 {
        return None;
    }
    let l11 = a.sqrt();
    let l21 = b / l11;
    let s = c - l21 * l21;
    if !s.is_finite() || s <= 0.0 || l11 <= f64::MIN_POSITIVE {
        return None;
    }
    Some((l11, l21, s.sqrt()))
}

/// Cholesky factor of `[[a, b], [b, c]]`; when it is not positive definite (possible with `reg_covar = 0`
/// or rounding on a degenerate component) jitter `1e-6 * max(1, (a + c) / 2)` is added to the diagonal and
/// raised tenfold until the factor exists (at worst it is the identity scaled by the jitter).
fn chol_regularised(a: f64, b: f64, c: f64) -> (f64, f64, f64) {
    if let Some(f) = chol(a, b, c) {
        return f;
    }
    let scale = if (a + c).is_finite() { ((a + c) / 2.0).max(1.0) } else { 1.0 };
    let mut jitter = 1e-6 * scale;
    for _ in 0..20 {
        if let Some(f) = chol(a + jitter, b, c + jitter) {
            return f;
        }
        jitter *= 10.0;
    }
    let s = (1e-6 * scale).sqrt();
    (s, 0.0, s)
}

/// Covariance `(a, b, c)` of all points, with `reg` on the diagonal: the covariance an empty
/// component gets when it has no previous one.
fn data_covariance(points: &[Point], reg: f64) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
    for p in points {
        let dx = p[0] - mx;
        let dy = p[1] - my;
        a += dx * dx;
        b += dx * dy;
        c += dy * dy;
    }
    (a / n + reg, b / n, c / n + reg)
}

/// M-step from responsibilities `resp` (row-major n x k). A component whose total responsibility is below
/// [`EMPTY_RESPONSIBILITY`] keeps its previous mean and covariance (`comps` on entry; on the first step
/// `fallback_means[j]` and the data covariance plus `reg` on the diagonal) and the weight floor; its id is
/// pushed to `empty`. Weights are renormalised when a floor was used.
fn m_step(
    points: &[Point],
    resp: &[f64],
    k: usize,
    reg: f64,
    fallback_means: &[Point],
    comps: &mut Vec<Comp>,
    empty: &mut Vec<usize>,
) {
    let n = points.len();
    let prev = std::mem::take(comps);
    empty.clear();
    let mut data_cov = None;
    for j in 0..k {
        let mut nk = 0.0;
        let mut sx = 0.0;
        let mut sy = 0.0;
        for (i, p) in points.iter().enumerate() {
            let r = resp[i * k + j];
            nk += r;
            sx += r * p[0];
            sy += r * p[1];
        }
        let mu = [sx / nk, sy / nk];
        if nk.is_nan() || nk < EMPTY_RESPONSIBILITY || !(mu[0].is_finite() && mu[1].is_finite()) {
            empty.push(j);
            let c = match prev.get(j) {
                Some(c) => Comp { w: WEIGHT_FLOOR, ..*c },
                None => {
                    let (a, b, c) = *data_cov.get_or_insert_with(|| data_covariance(points, reg));
                    let (l11, l21, l22) = chol_regularised(a, b, c);
                    Comp { w: WEIGHT_FLOOR, mu: fallback_means[j], l11, l21, l22 }
                }
            };
            comps.push(c);
            continue;
        }
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for (i, p) in points.iter().enumerate() {
            let r = resp[i * k + j];
            let dx = p[0] - mu[0];
            let dy = p[1] - mu[1];
            a += r * dx * dx;
            b += r * dx * dy;
            c += r * dy * dy;
        }
        let (l11, l21, l22) = chol_regularised(a / nk + reg, b / nk, c / nk + reg);
        comps.push(Comp { w: nk / n as f64, mu, l11, l21, l22 });
    }
    if !empty.is_empty() {
        let total: f64 = comps.iter().map(|c| c.w).sum();
        comps.iter_mut().for_each(|c| c.w /= total);
    }
}

/// E-step: fills `resp` and returns the mean log-likelihood. Responsibilities are `exp(v - logsumexp(v))`
/// with the log-sum-exp shifted by the row maximum, so a point far from every component still gets finite
/// responsibilities that sum to 1. A row whose log densities are all `-inf` (not reachable with finite
/// points and factors, kept as a guard) goes wholly to the component with the nearest mean.
fn e_step(points: &[Point], comps: &[Comp], resp: &mut [f64]) -> f64 {
    let k = comps.len();
    let mut total = 0.0;
    let lw: Vec<f64> = comps.iter().map(|c| c.w.ln()).collect();
    let means: Vec<Point> = comps.iter().map(|c| c.mu).collect();
    for (i, p) in points.iter().enumerate() {
        let row = &mut resp[i * k..(i + 1) * k];
        let mut mx = f64::NEG_INFINITY;
        for (j, c) in comps.iter().enumerate() {
            let v = c.log_pdf(p) + lw[j];
            row[j] = v;
            if v > mx {
                mx = v;
            }
        }
        if !mx.is_finite() {
            let near = nearest(p, &means).0;
            row.iter_mut().enumerate().for_each(|(j, v)| *v = if j == near { 1.0 } else { 0.0 });
            continue;
        }
        let s: f64 = row.iter().map(|v| (v - mx).exp()).sum();
        let norm = mx + s.ln();
        total += norm;
        row.iter_mut().for_each(|v| *v = (*v - norm).exp());
    }
    total / points.len() as f64
}

/// EM from initial hard labels (every label `< k`); a component with no initial point starts at
/// `fallback_means[j]` (the warm mean, or the k-means centroid).
pub(crate) fn em_from_labels(
    points: &[Point],
    init_labels: &[usize],
    fallback_means: &[Point],
    p: &GmmParams,
) -> GmmFit {
    let k = fallback_means.len();
    let n = points.len();
    let mut resp = vec![0.0; n * k];
    for (i, &l) in init_labels.iter().enumerate() {
        resp[i * k + l] = 1.0;
    }
    let mut comps = Vec::with_capacity(k);
    let mut empty = Vec::new();
    m_step(points, &resp, k, p.reg_covar, fallback_means, &mut comps, &mut empty);
    let mut lower = f64::NEG_INFINITY;
    let mut converged = false;
    let mut iters = 0;
    while (iters as u64) < p.max_iter {
        iters += 1;
        let prev = lower;
        lower = e_step(points, &comps, &mut resp);
        m_step(points, &resp, k, p.reg_covar, fallback_means, &mut comps, &mut empty);
        if (lower - prev).abs() < p.tolerance {
            converged = true;
            break;
        }
    }
    // Labels: most responsible component under the final model.
    let ll = e_step(points, &comps, &mut resp);
    let labels: Vec<usize> = (0..n)
        .map(|i| {
            let row = &resp[i * k..(i + 1) * k];
            let mut best = 0;
            for j in 1..k {
                if row[j] > row[best] {
                    best = j;
                }
            }
            best
        })
        .collect();
    let mut counts = vec![0usize; k];
    labels.iter().for_each(|&l| counts[l] += 1);
    let empty = (0..k).filter(|&j| counts[j] == 0).collect();
    GmmFit {
        means: comps.iter().map(|c| c.mu).collect(),
        labels,
        iterations: iters,
        converged,
        log_likelihood: ll,
        empty,
    }
}

pub(crate) fn fit_gmm(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    p: &GmmParams,
    kp: &KMeansParams,
    seed: u64,
) -> Result<Clustering, ClusterError> {
    let (labels0, fallback, init) = match warm {
        Some(w) => (points.iter().map(|q| nearest(q, w).0).collect::<Vec<_>>(), w.to_vec(), Init::Warm),
        None => {
            let km = crate::kmeans::fit_kmeans(points, k, None, kp, seed)?;
            (km.labels, km.centroids, Init::KMeansLabels)
        }
    };
    let f = em_from_labels(points, &labels0, &fallback, p);
    let inertia = inertia(points, &f.labels, &f.means);
    Ok(Clustering {
        labels: f.labels,
        centroids: f.means,
        diagnostics: Diagnostics {
            iterations: f.iterations,
            inertia,
            converged: f.converged,
            init,
            empty_clusters: f.empty,
            summary_size: None,
            log_likelihood: Some(f.log_likelihood),
            reordered: false,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use linfa::DatasetBase;
    use linfa::prelude::*;
    use linfa_clustering::{GaussianMixtureModel, KMeans};
    use ndarray::Array2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn blobs(seed: u64) -> Vec<Point> {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        let mut v = Vec::new();
        for (cx, cy, s, n) in [(100.0, 120.0, 12.0, 400), (230.0, 140.0, 18.0, 600)] {
            for _ in 0..n {
                // Sum of uniforms: roughly normal, elongated in x.
                let u: f64 = (0..4).map(|_| r.r#gen::<f64>() - 0.5).sum();
                let w: f64 = (0..4).map(|_| r.r#gen::<f64>() - 0.5).sum();
                v.push([cx + 2.0 * s * u, cy + s * w + 0.3 * s * u]);
            }
        }
        v
    }

    /// linfa's GMM, started from linfa's k-means with the same rng, is the oracle of `em_from_labels`.
    #[test]
    fn em_matches_linfa_gmm_from_the_same_kmeans_labels() {
        for seed in [1u64, 2, 3] {
            let pts = blobs(seed);
            let arr = Array2::from_shape_vec((pts.len(), 2), pts.as_flattened().to_vec()).unwrap();
            let ds = DatasetBase::new(arr, ());
            let rng = ChaCha8Rng::seed_from_u64(seed);
            let gmm = GaussianMixtureModel::params_with_rng(2, rng.clone()).check().unwrap().fit(&ds).unwrap();
            let km = KMeans::params_with_rng(2, rng).check().unwrap().fit(&ds).unwrap();
            let km_labels: Vec<usize> = km.predict(ds.records()).to_vec();
            let cents: Vec<Point> = km.centroids().rows().into_iter().map(|r| [r[0], r[1]]).collect();
            let ours = em_from_labels(&pts, &km_labels, &cents, &GmmParams::default());
            let theirs: Vec<usize> = gmm.predict(ds.records()).to_vec();
            assert_eq!(ours.labels, theirs, "seed {seed}");
            for j in 0..2 {
                for d in 0..2 {
                    let a = ours.means[j][d];
                    let b = gmm.means()[[j, d]];
                    assert!((a - b).abs() < 1e-6, "seed {seed} mean {j}: {a} vs {b}");
                }
            }
        }
    }

    fn finite(f: &GmmFit) -> bool {
        f.means.iter().all(|m| m[0].is_finite() && m[1].is_finite()) && f.log_likelihood.is_finite()
    }

    /// Two far, dense blobs and a third warm mean far from every point: the third component starts empty,
    /// keeps its warm mean and is reported, the other two fit the blobs.
    #[test]
    fn warm_mean_far_from_every_point_keeps_an_empty_component() {
        let pts = blobs(5);
        let warm = [[100.0, 120.0], [230.0, 140.0], [-4000.0, 9000.0]];
        let labels: Vec<usize> = pts.iter().map(|q| nearest(q, &warm).0).collect();
        assert!(labels.iter().all(|&l| l < 2));
        let f = em_from_labels(&pts, &labels, &warm, &GmmParams::default());
        assert!(finite(&f));
        assert_eq!(f.means.len(), 3);
        assert_eq!(f.empty, vec![2]);
        assert_eq!(f.means[2], warm[2]);
        assert!(f.labels.iter().all(|&l| l < 2));
        assert!((f.means[0][0] - 100.0).abs() < 3.0 && (f.means[1][0] - 230.0).abs() < 3.0, "{:?}", f.means);
    }

    /// A component so narrow and far that the responsibility of every point underflows to exactly 0
    /// (exp of about -1e17): the M-step keeps its previous mean and covariance at the weight floor, the
    /// weights still sum to 1, and EM continued from there stays finite with the component listed empty.
    #[test]
    fn responsibilities_underflowing_to_zero_keep_the_previous_component() {
        let pts = blobs(6);
        let n = pts.len();
        let p = GmmParams::default();
        let near = Comp { w: 0.5, mu: [100.0, 120.0], l11: 10.0, l21: 0.0, l22: 10.0 };
        let far = Comp { w: 0.5, mu: [1e6, 1e6], l11: 1e-3, l21: 0.0, l22: 1e-3 };
        let mut resp = vec![0.0; n * 2];
        let ll = e_step(&pts, &[near, far], &mut resp);
        assert!(ll.is_finite());
        assert!(resp.iter().skip(1).step_by(2).all(|&r| r == 0.0), "component 1 must underflow to 0");
        assert!(resp.iter().step_by(2).all(|&r| r == 1.0));
        let mut comps = vec![near, far];
        let mut empty = Vec::new();
        m_step(&pts, &resp, 2, p.reg_covar, &[[0.0; 2]; 2], &mut comps, &mut empty);
        assert_eq!(empty, vec![1]);
        assert_eq!((comps[1].mu, comps[1].l11, comps[1].l22), (far.mu, far.l11, far.l22));
        assert!(comps.iter().all(|c| c.w > 0.0 && c.w.is_finite()));
        assert!((comps.iter().map(|c| c.w).sum::<f64>() - 1.0).abs() < 1e-12);
        // The same situation end to end: everything starts in component 0, component 1 at (1e6, 1e6).
        let f = em_from_labels(&pts, &vec![0; n], &[[0.0; 2], [1e6, 1e6]], &p);
        assert!(finite(&f));
        assert_eq!(f.empty, vec![1]);
        assert_eq!(f.means[1], [1e6, 1e6]);
        assert!(f.converged);
    }

    #[test]
    fn zero_reg_covar_on_a_line_is_jittered_not_an_error() {
        // Every component's points on one row: singular covariance with reg_covar = 0.
        let pts: Vec<Point> = (0..60).map(|i| [(i % 30) as f64 + if i < 30 { 0.0 } else { 100.0 }, 7.0]).collect();
        let labels: Vec<usize> = (0..60).map(|i| usize::from(i >= 30)).collect();
        let p = GmmParams { reg_covar: 0.0, ..GmmParams::default() };
        let f = em_from_labels(&pts, &labels, &[[0.0; 2]; 2], &p);
        assert!(finite(&f));
        assert_eq!(f.labels, labels);
        assert!(f.empty.is_empty());
    }

    #[test]
    fn far_point_gives_finite_responsibilities() {
        let mut pts = blobs(4);
        pts.push([1e6, -1e6]);
        let labels: Vec<usize> = pts.iter().map(|p| usize::from(p[0] > 165.0)).collect();
        let f = em_from_labels(&pts, &labels, &[[100.0, 120.0], [230.0, 140.0]], &GmmParams::default());
        assert!(f.means.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
        assert!(f.log_likelihood.is_finite());
    }
}
