//! Silhouette, k selection and the adjusted Rand index.

use std::collections::HashMap;
use std::ops::RangeInclusive;

use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;

use crate::{ClusterError, ClusterParams, Point};

/// Windows up to this many points get the exact silhouette in [`select_k`]; larger ones are scored on a
/// seeded random sample of this many points (the exact score costs n^2 / 2 distances: 2000 points take
/// about 2 ms, 5000 points about 15 ms).
pub const SILHOUETTE_EXACT_MAX: usize = 2000;

/// Mean silhouette coefficient of `labels` over `points` (Euclidean), as scikit-learn's `silhouette_score`:
/// per point `(b - a) / max(a, b)` with `a` the mean distance to the other members of its cluster and `b`
/// the smallest mean distance to another cluster; points alone in their cluster score 0.
/// Needs `2 <= distinct labels <= n - 1`. Exact, O(n^2).
pub fn silhouette_score(points: &[Point], labels: &[usize]) -> Result<f64, ClusterError> {
    if labels.len() != points.len() {
        return Err(ClusterError::LabelsLength { labels: labels.len(), points: points.len() });
    }
    let n = points.len();
    // Compact the labels to 0..m.
    let mut map: HashMap<usize, usize> = HashMap::new();
    let compact: Vec<usize> = labels
        .iter()
        .map(|l| {
            let m = map.len();
            *map.entry(*l).or_insert(m)
        })
        .collect();
    let m = map.len();
    if m < 2 || m + 1 > n {
        return Err(ClusterError::SilhouetteLabels { labels: m, n });
    }
    let mut counts = vec![0usize; m];
    compact.iter().for_each(|&l| counts[l] += 1);
    // sums[i * m + c]: sum of distances of point i to the points of cluster c.
    let mut sums = vec![0.0f64; n * m];
    for i in 0..n {
        let pi = points[i];
        let li = compact[i];
        for j in i + 1..n {
            let dx = pi[0] - points[j][0];
            let dy = pi[1] - points[j][1];
            let d = (dx * dx + dy * dy).sqrt();
            sums[i * m + compact[j]] += d;
            sums[j * m + li] += d;
        }
    }
    let mut total = 0.0;
    for i in 0..n {
        let li = compact[i];
        if counts[li] == 1 {
            continue;
        }
        let a = sums[i * m + li] / (counts[li] - 1) as f64;
        let mut b = f64::INFINITY;
        for c in 0..m {
            if c != li {
                b = b.min(sums[i * m + c] / counts[c] as f64);
            }
        }
        let s = (b - a) / a.max(b);
        // a = b = 0 (duplicate points in both clusters) gives 0/0: score 0, as scikit-learn's nan_to_num.
        total += if s.is_nan() { 0.0 } else { s };
    }
    Ok(total / n as f64)
}

/// The silhouette of a seeded random sample of `sample_size` points (all points if fewer), computed within
/// the sample only, as scikit-learn's `silhouette_score(sample_size=..)`.
pub fn silhouette_sampled(
    points: &[Point],
    labels: &[usize],
    sample_size: usize,
    seed: u64,
) -> Result<f64, ClusterError> {
    if labels.len() != points.len() {
        return Err(ClusterError::LabelsLength { labels: labels.len(), points: points.len() });
    }
    if sample_size < 2 {
        return Err(ClusterError::SilhouetteSample { sample_size });
    }
    if sample_size >= points.len() {
        return silhouette_score(points, labels);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let idx = sample(&mut rng, points.len(), sample_size).into_vec();
    let p: Vec<Point> = idx.iter().map(|&i| points[i]).collect();
    let l: Vec<usize> = idx.iter().map(|&i| labels[i]).collect();
    silhouette_score(&p, &l)
}

/// The silhouette of one candidate k.
#[derive(Debug, Clone, PartialEq)]
pub struct KScore {
    /// The candidate.
    pub k: usize,
    /// Its mean silhouette.
    pub silhouette: f64,
}

/// The outcome of [`select_k`].
#[derive(Debug, Clone, PartialEq)]
pub struct KSelection {
    /// The candidate with the highest mean silhouette (the smallest such k on ties).
    pub best_k: usize,
    /// Every candidate's score, in increasing k.
    pub scores: Vec<KScore>,
    /// Whether the scores were computed on a sample (more than [`SILHOUETTE_EXACT_MAX`] points).
    pub sampled: bool,
}

/// Fits `params` cold (no warm start, `seed`) for every k in `range` and picks the k with the highest mean
/// silhouette: exact up to [`SILHOUETTE_EXACT_MAX`] points, else on a sample of that size drawn with `seed`.
/// The range must be non-empty, start at 2 or more and end below the number of points (the silhouette
/// needs at most n - 1 clusters); a candidate the fit rejects (for example more clusters than distinct
/// points) is that fit's error.
pub fn select_k(
    points: &[Point],
    range: RangeInclusive<usize>,
    params: &ClusterParams,
    seed: u64,
) -> Result<KSelection, ClusterError> {
    let (start, end) = (*range.start(), *range.end());
    if points.is_empty() {
        return Err(ClusterError::NoPoints);
    }
    if start < 2 || start > end || end >= points.len() {
        return Err(ClusterError::KRange { start, end, n: points.len() });
    }
    let valid = params.check()?;
    let sampled = points.len() > SILHOUETTE_EXACT_MAX;
    let mut scores = Vec::with_capacity(end - start + 1);
    for k in range {
        let c = valid.fit(points, k, None, seed)?;
        let s = if sampled {
            silhouette_sampled(points, &c.labels, SILHOUETTE_EXACT_MAX, seed)?
        } else {
            silhouette_score(points, &c.labels)?
        };
        scores.push(KScore { k, silhouette: s });
    }
    let mut best = &scores[0];
    for s in &scores[1..] {
        if s.silhouette > best.silhouette {
            best = s;
        }
    }
    Ok(KSelection { best_k: best.k, scores: scores.clone(), sampled })
}

/// Adjusted Rand index of two labelings of the same points (Hubert and Arabie 1985), as scikit-learn's
/// `adjusted_rand_score`: 1 for identical partitions (up to renaming), about 0 for independent ones.
/// Labelings of different lengths compare only the common prefix; give equal lengths.
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> f64 {
    let n = a.len().min(b.len());
    let mut cont: HashMap<(usize, usize), u64> = HashMap::new();
    let mut ra: HashMap<usize, u64> = HashMap::new();
    let mut rb: HashMap<usize, u64> = HashMap::new();
    for i in 0..n {
        *cont.entry((a[i], b[i])).or_default() += 1;
        *ra.entry(a[i]).or_default() += 1;
        *rb.entry(b[i]).or_default() += 1;
    }
    // scikit-learn's special cases: both trivial, or both all singletons.
    if (ra.len() == rb.len()) && (ra.len() <= 1 || ra.len() == n) {
        return 1.0;
    }
    let c2 = |x: u64| (x * x.saturating_sub(1)) as f64 / 2.0;
    let sum_ij: f64 = cont.values().map(|&x| c2(x)).sum();
    let sum_a: f64 = ra.values().map(|&x| c2(x)).sum();
    let sum_b: f64 = rb.values().map(|&x| c2(x)).sum();
    let total = c2(n as u64);
    let expected = sum_a * sum_b / total;
    let max = (sum_a + sum_b) / 2.0;
    if max == expected {
        return 1.0;
    }
    (sum_ij - expected) / (max - expected)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ari_basics() {
        assert_eq!(adjusted_rand_index(&[0, 0, 1, 1], &[1, 1, 0, 0]), 1.0);
        let v = adjusted_rand_index(&[0, 0, 1, 1], &[0, 1, 0, 1]);
        assert!((v - -0.5).abs() < 1e-12, "{v}");
        // scikit-learn: adjusted_rand_score([0, 0, 1, 2], [0, 0, 1, 1]) = 0.5714285714285715
        let v = adjusted_rand_index(&[0, 0, 1, 2], &[0, 0, 1, 1]);
        assert!((v - 0.571_428_571_428_571_5).abs() < 1e-12, "{v}");
    }

    #[test]
    fn silhouette_rejects_bad_labels() {
        let p = [[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]];
        assert_eq!(silhouette_score(&p, &[0, 0]), Err(ClusterError::LabelsLength { labels: 2, points: 3 }));
        assert_eq!(silhouette_score(&p, &[0, 0, 0]), Err(ClusterError::SilhouetteLabels { labels: 1, n: 3 }));
        assert_eq!(silhouette_score(&p, &[0, 1, 2]), Err(ClusterError::SilhouetteLabels { labels: 3, n: 3 }));
        assert_eq!(silhouette_sampled(&p, &[0, 0, 1], 1, 0), Err(ClusterError::SilhouetteSample { sample_size: 1 }));
    }

    #[test]
    fn silhouette_of_a_hand_computed_case() {
        // a(0)=1, b(0)=4 -> 3/4; a(1)=1, b(1)=3 -> 2/3; point 2 alone -> 0.
        let p = [[0.0, 0.0], [1.0, 0.0], [4.0, 0.0]];
        let s = silhouette_score(&p, &[0, 0, 1]).unwrap();
        let want = (3.0 / 4.0 + 2.0 / 3.0) / 3.0;
        assert!((s - want).abs() < 1e-12, "{s} vs {want}");
    }
}
