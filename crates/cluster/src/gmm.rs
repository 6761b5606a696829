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

/// Result of EM.
pub(crate) struct GmmFit {
    pub means: Vec<Point>,
    pub labels: Vec<usize>,
    pub iterations: usize,
    pub converged: bool,
    pub log_likelihood: f64,
}

/// M-step from responsibilities `resp` (row-major n x k).
fn m_step(points: &[Point], resp: &[f64], k: usize, reg: f64, comps: &mut Vec<Comp>) -> Result<(), ClusterError> {
    let n = points.len();
    comps.clear();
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
        if nk < 10.0 * f64::EPSILON {
            return Err(ClusterError::GmmEmptyComponent { component: j, weight: nk });
        }
        let mu = [sx / nk, sy / nk];
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for (i, p) in points.iter().enumerate() {
            let r = resp[i * k + j];
            let dx = p[0] - mu[0];
            let dy = p[1] - mu[1];
            a += r * dx * dx;
            b += r * dx * dy;
            c += r * dy * dy;
        }
        let (a, b, c) = (a / nk + reg, b / nk, c / nk + reg);
        if a.is_nan() || a <= 0.0 {
            return Err(ClusterError::GmmNotPositiveDefinite { component: j });
        }
        let l11 = a.sqrt();
        let l21 = b / l11;
        let s = c - l21 * l21;
        if !s.is_finite() || s <= 0.0 {
            return Err(ClusterError::GmmNotPositiveDefinite { component: j });
        }
        comps.push(Comp { w: nk / n as f64, mu, l11, l21, l22: s.sqrt() });
    }
    Ok(())
}

/// E-step: fills `resp` and returns the mean log-likelihood.
fn e_step(points: &[Point], comps: &[Comp], resp: &mut [f64]) -> f64 {
    let k = comps.len();
    let mut total = 0.0;
    let lw: Vec<f64> = comps.iter().map(|c| c.w.ln()).collect();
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
        let s: f64 = row.iter().map(|v| (v - mx).exp()).sum();
        let norm = mx + s.ln();
        total += norm;
        row.iter_mut().for_each(|v| *v = (*v - norm).exp());
    }
    total / points.len() as f64
}

/// EM from initial hard labels (every label `< k`).
pub(crate) fn em_from_labels(
    points: &[Point],
    init_labels: &[usize],
    k: usize,
    p: &GmmParams,
) -> Result<GmmFit, ClusterError> {
    let n = points.len();
    let mut resp = vec![0.0; n * k];
    for (i, &l) in init_labels.iter().enumerate() {
        resp[i * k + l] = 1.0;
    }
    let mut comps = Vec::with_capacity(k);
    m_step(points, &resp, k, p.reg_covar, &mut comps)?;
    let mut lower = f64::NEG_INFINITY;
    let mut converged = false;
    let mut iters = 0;
    while (iters as u64) < p.max_iter {
        iters += 1;
        let prev = lower;
        lower = e_step(points, &comps, &mut resp);
        m_step(points, &resp, k, p.reg_covar, &mut comps)?;
        if (lower - prev).abs() < p.tolerance {
            converged = true;
            break;
        }
    }
    // Labels: most responsible component under the final model.
    let ll = e_step(points, &comps, &mut resp);
    let labels = (0..n)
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
    Ok(GmmFit { means: comps.iter().map(|c| c.mu).collect(), labels, iterations: iters, converged, log_likelihood: ll })
}

pub(crate) fn fit_gmm(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    p: &GmmParams,
    kp: &KMeansParams,
    seed: u64,
) -> Result<Clustering, ClusterError> {
    let (labels0, init) = match warm {
        Some(w) => (points.iter().map(|q| nearest(q, w).0).collect::<Vec<_>>(), Init::Warm),
        None => (crate::kmeans::fit_kmeans(points, k, None, kp, seed)?.labels, Init::KMeansLabels),
    };
    let f = em_from_labels(points, &labels0, k, p)?;
    let mut counts = vec![0usize; k];
    f.labels.iter().for_each(|&l| counts[l] += 1);
    let inertia = inertia(points, &f.labels, &f.means);
    Ok(Clustering {
        labels: f.labels,
        centroids: f.means,
        diagnostics: Diagnostics {
            iterations: f.iterations,
            inertia,
            converged: f.converged,
            init,
            empty_clusters: (0..k).filter(|&j| counts[j] == 0).collect(),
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
            let ours = em_from_labels(&pts, &km_labels, 2, &GmmParams::default()).unwrap();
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

    #[test]
    fn far_point_gives_finite_responsibilities() {
        let mut pts = blobs(4);
        pts.push([1e6, -1e6]);
        let labels: Vec<usize> = pts.iter().map(|p| usize::from(p[0] > 165.0)).collect();
        let f = em_from_labels(&pts, &labels, 2, &GmmParams::default()).unwrap();
        assert!(f.means.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
        assert!(f.log_likelihood.is_finite());
    }
}
