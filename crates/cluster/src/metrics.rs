//! Silhouette, k selection and the adjusted Rand index.

use std::array::from_fn;
use std::collections::HashMap;
use std::ops::RangeInclusive;

use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;

use crate::{ClusterError, ClusterParams, Point, sqdist};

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
    crate::check_points(points)?;
    let n = points.len();
    let (compact, counts) = compact_labels(labels)?;
    let m = counts.len();
    // sums[i * m + c]: sum of distances of point i to the points of cluster c (every pair once)
    let mut sums = vec![0.0f64; n * m];
    for i in 0..n {
        let li = compact[i];
        for j in i + 1..n {
            let d = sqdist(&points[i], &points[j]).sqrt();
            sums[i * m + compact[j]] += d;
            sums[j * m + li] += d;
        }
    }
    Ok(mean_silhouette(&compact, &counts, &sums))
}

/// The labels renumbered `0..m` in order of first appearance, and the size of each cluster; the
/// silhouette needs `2 <= m <= n - 1`.
fn compact_labels(labels: &[usize]) -> Result<(Vec<usize>, Vec<usize>), ClusterError> {
    let n = labels.len();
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
    Ok((compact, counts))
}

/// The mean silhouette from `sums[i * m + c]`, the sum of point `i`'s distances to the points of
/// cluster `c`.
fn mean_silhouette(compact: &[usize], counts: &[usize], sums: &[f64]) -> f64 {
    let m = counts.len();
    let mut total = 0.0;
    for (i, &li) in compact.iter().enumerate() {
        if let Some(s) = point_silhouette(li, counts, &sums[i * m..(i + 1) * m]) {
            total += s;
        }
    }
    total / compact.len() as f64
}

/// The silhouette of one point of cluster `li` from its sums of distances to each cluster's points
/// (`sums[c]`); `None` for a point alone in its cluster (it adds nothing to the total).
#[inline]
fn point_silhouette(li: usize, counts: &[usize], sums: &[f64]) -> Option<f64> {
    if counts[li] == 1 {
        return None;
    }
    let a = sums[li] / (counts[li] - 1) as f64;
    let mut b = f64::INFINITY;
    for (c, (&s, &n)) in sums.iter().zip(counts).enumerate() {
        if c != li {
            b = b.min(s / n as f64);
        }
    }
    let s = (b - a) / a.max(b);
    // a = b = 0 (duplicate points in both clusters) gives 0/0: score 0, as scikit-learn's nan_to_num.
    Some(if s.is_nan() { 0.0 } else { s })
}

/// A labeling checked for the silhouette ([`compact_labels`]): labels renumbered `0..m` and the
/// clusters' sizes.
type Compact = (Vec<usize>, Vec<usize>);

/// The mean silhouettes of several labelings of the same points ([`select_k`]: one per candidate
/// k), each [`silhouette_score`]'s bit for bit, every distance computed once for all of them.
///
/// [`silhouette_score`] adds to point `i`'s sum over cluster `c` its distances to the members of
/// `c` in increasing index order (pairs `(j, i)`, `j < i`, while row `j` is done, then pairs
/// `(i, j)`); here each row is summed in that order too (its zero diagonal adds nothing), and the
/// points' scores are added to each labeling's total in increasing `i`, as there. The distances
/// of a block of `ROWS` rows to all points are computed (`d(i, j)` as `sqdist(p_i, p_j)`:
/// `a - b` is exactly `-(b - a)`, so the squares, and the distances, are the same bits either way)
/// and then summed for every labeling while they are in cache: no `n x n` matrix (2000 points
/// made it 32 MB, written once and read once per labeling, which bound [`select_k`]'s scoring).
/// They are stored point by point, each point's distances to the block's `ROWS` rows side by
/// side, so that a cluster's sums add one contiguous lane group per member (stored row by row,
/// the sums read `ROWS` strided values per member: `select_k` on `crowd` with automatic k
/// 25 % slower).
fn silhouettes(points: &[Point], labelings: &[Compact], threads: usize) -> Vec<f64> {
    /// Rows per block: independent sums, so that the additions of one wait on nothing of the
    /// others (a block's distances, `ROWS x n`, stay in the L2 cache up to a few thousand points).
    const ROWS: usize = 8;
    let n = points.len();
    // per labeling, the points cluster by cluster (increasing index within each) and where each
    // cluster's run starts: a row's sum over a cluster is then one running sum over its run, in
    // the order above, in a register (summing into `sums[c]` point by point in index order did
    // the same additions, but through memory: a store and a load between two additions to the
    // same cluster)
    let runs: Vec<(Vec<usize>, Vec<usize>)> = labelings
        .iter()
        .map(|(compact, counts)| {
            let mut start = Vec::with_capacity(counts.len() + 1);
            start.push(0);
            for &c in counts {
                start.push(start[start.len() - 1] + c);
            }
            let mut at = start.clone();
            let mut order = vec![0usize; compact.len()];
            for (j, &c) in compact.iter().enumerate() {
                order[at[c]] = j;
                at[c] += 1;
            }
            (order, start)
        })
        .collect();
    // every point's score under every labeling (`None`: alone in its cluster), block by block;
    // the blocks are shared among the threads, the totals then summed in point order
    let blocks = n.div_ceil(ROWS);
    let per_block: Vec<Vec<Option<f64>>> = indexed_on(
        blocks,
        threads,
        || (vec![[0.0f64; ROWS]; n], Vec::<f64>::new()),
        |(dist, sums), block| {
            let i0 = block * ROWS;
            let rows = (n - i0).min(ROWS);
            // the block's rows as coordinate lanes (a last, short block repeats its last point:
            // lanes computed and never read)
            let lane = |r: usize| points[i0 + r.min(rows - 1)];
            let (bx, by): ([f64; ROWS], [f64; ROWS]) = (from_fn(|r| lane(r)[0]), from_fn(|r| lane(r)[1]));
            // dist[j][r] = d(p_(i0 + r), p_j): a point's distances to the block's rows side by
            // side, so that the sums below add whole lanes (the same values as sqdist's)
            for (o, pj) in dist.iter_mut().zip(points) {
                for r in 0..ROWS {
                    let (dx, dy) = (bx[r] - pj[0], by[r] - pj[1]);
                    o[r] = (dx * dx + dy * dy).sqrt();
                }
            }
            let mut scores = Vec::with_capacity(labelings.len() * rows);
            for ((compact, counts), (order, start)) in labelings.iter().zip(&runs) {
                let m = counts.len();
                sums.clear();
                sums.resize(rows * m, 0.0);
                for c in 0..m {
                    let mut acc = [0.0f64; ROWS];
                    for &j in &order[start[c]..start[c + 1]] {
                        let d = &dist[j];
                        for r in 0..ROWS {
                            acc[r] += d[r];
                        }
                    }
                    for (r, &a) in acc.iter().enumerate().take(rows) {
                        sums[r * m + c] = a;
                    }
                }
                scores.extend(
                    sums.chunks_exact(m).enumerate().map(|(r, row)| point_silhouette(compact[i0 + r], counts, row)),
                );
            }
            scores
        },
    );
    let mut totals = vec![0.0f64; labelings.len()];
    for (block, scores) in per_block.iter().enumerate() {
        let rows = (n - block * ROWS).min(ROWS);
        for (l, total) in totals.iter_mut().enumerate() {
            for s in scores[l * rows..(l + 1) * rows].iter().flatten() {
                *total += s;
            }
        }
    }
    totals.iter().map(|t| t / n as f64).collect()
}

/// `work(&mut scratch, i)` for every `i` in `0..count`, in index order, on up to `threads` threads
/// (scoped): the indices are handed out one at a time, and each thread has its own `scratch()`. A
/// worker's panic is resumed on the caller.
fn indexed_on<S, R: Send>(
    count: usize,
    threads: usize,
    scratch: impl Fn() -> S + Sync,
    work: impl Fn(&mut S, usize) -> R + Sync,
) -> Vec<R> {
    let threads = threads.clamp(1, count.max(1));
    if threads == 1 {
        let mut s = scratch();
        return (0..count).map(|i| work(&mut s, i)).collect();
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let take = || {
        let mut s = scratch();
        let mut got = Vec::new();
        loop {
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if i >= count {
                break got;
            }
            got.push((i, work(&mut s, i)));
        }
    };
    let mut got = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..threads).map(|_| scope.spawn(take)).collect();
        let mut all = take();
        for h in handles {
            all.extend(h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
        }
        all
    });
    got.sort_unstable_by_key(|g| g.0);
    got.into_iter().map(|g| g.1).collect()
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
    let idx = sample_indices(points.len(), sample_size, seed);
    let p: Vec<Point> = idx.iter().map(|&i| points[i]).collect();
    let l: Vec<usize> = idx.iter().map(|&i| labels[i]).collect();
    silhouette_score(&p, &l)
}

/// The points [`silhouette_sampled`] scores: `size` of the `n` indices, drawn with `seed`.
fn sample_indices(n: usize, size: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    sample(&mut rng, n, size).into_vec()
}

/// [`select_k_on`] uses one thread below this many points: there the fits take a few hundred
/// microseconds, and starting threads for them cost more than they saved (the street recording
/// cut into windows of 100 events: 0.255 s on one thread, 0.328 s on two).
pub const THREADS_FROM: usize = 500;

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
/// silhouette: exact up to [`SILHOUETTE_EXACT_MAX`] points, else on a sample of that size drawn with `seed`
/// (the scores are [`silhouette_score`]'s and [`silhouette_sampled`]'s, bit for bit; each distance between
/// scored points is computed once for all k and kept only while a block of rows is summed). The range must
/// be non-empty, start at 2 or more and end below the number of points (the silhouette needs at most n - 1
/// clusters); a candidate the fit rejects (for example more clusters than distinct points) is that fit's
/// error.
pub fn select_k(
    points: &[Point],
    range: RangeInclusive<usize>,
    params: &ClusterParams,
    seed: u64,
) -> Result<KSelection, ClusterError> {
    select_k_on(points, range, params, seed, 1)
}

/// [`select_k_on`] with the candidates fitted on the sample they are scored on: above
/// [`SILHOUETTE_EXACT_MAX`] points, on the seeded sample of that size [`select_k`] scores (the fits
/// see 2000 points instead of all, so a window of 13,000 costs about a sixth), otherwise exactly
/// [`select_k_on`]. `sampled` is then true. For choosing k where the chosen k is fitted again on all
/// the points (the tracker's automatic k).
pub fn select_k_on_sample(
    points: &[Point],
    range: RangeInclusive<usize>,
    params: &ClusterParams,
    seed: u64,
    threads: usize,
) -> Result<KSelection, ClusterError> {
    if points.len() <= SILHOUETTE_EXACT_MAX {
        return select_k_on(points, range, params, seed, threads);
    }
    let sample: Vec<Point> =
        sample_indices(points.len(), SILHOUETTE_EXACT_MAX, seed).into_iter().map(|i| points[i]).collect();
    let mut sel = select_k_on(&sample, range, params, seed, threads)?;
    sel.sampled = true;
    Ok(sel)
}

/// [`select_k`] on up to `threads` threads (0 counts as 1; one for fewer than [`THREADS_FROM`]
/// points): the candidates' fits (each from its own generator seeded with `seed`, so independent
/// of one another) and then the scoring's blocks of rows are shared among them. The selection,
/// scores and errors are the same for any number of threads (the first error in increasing k is
/// the one returned, as one thread finds it).
pub fn select_k_on(
    points: &[Point],
    range: RangeInclusive<usize>,
    params: &ClusterParams,
    seed: u64,
    threads: usize,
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
    // the points scored: the same sample for every k (silhouette_sampled's, drawn with `seed`), so
    // their distances are computed once
    let sample_idx = sampled.then(|| sample_indices(points.len(), SILHOUETTE_EXACT_MAX, seed));
    let sample_pts: Option<Vec<Point>> = sample_idx.as_ref().map(|idx| idx.iter().map(|&i| points[i]).collect());
    // every candidate's labels (of the scored points), checked as each is fitted (so that the
    // first error is the same as scoring each k as it comes), then scored together
    let ks: Vec<usize> = range.clone().collect();
    let threads = if points.len() < THREADS_FROM { 1 } else { threads.clamp(1, ks.len()) };
    // (the candidates handed out one at a time: the larger k take longer)
    let fits: Vec<Result<Vec<usize>, ClusterError>> =
        indexed_on(ks.len(), threads, || (), |_, i| valid.fit(points, ks[i], None, seed).map(|c| c.labels));
    let mut labelings = Vec::with_capacity(ks.len());
    for fit in fits {
        let labels = fit?;
        let labels = match &sample_idx {
            Some(idx) => idx.iter().map(|&i| labels[i]).collect(),
            None => labels,
        };
        labelings.push(compact_labels(&labels)?);
    }
    let sil = silhouettes(sample_pts.as_deref().unwrap_or(points), &labelings, threads);
    let scores: Vec<KScore> = range.zip(sil).map(|(k, silhouette)| KScore { k, silhouette }).collect();
    let mut best = &scores[0];
    for s in &scores[1..] {
        if s.silhouette > best.silhouette {
            best = s;
        }
    }
    Ok(KSelection { best_k: best.k, scores, sampled })
}

/// Adjusted Rand index of two labelings of the same points (Hubert and Arabie 1985), as scikit-learn's
/// `adjusted_rand_score`: 1 for identical partitions (up to renaming), about 0 for independent ones.
/// Labelings of different lengths are refused ([`ClusterError::LabelingsLength`]).
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> Result<f64, ClusterError> {
    if a.len() != b.len() {
        return Err(ClusterError::LabelingsLength { a: a.len(), b: b.len() });
    }
    Ok(ari(a, b))
}

fn ari(a: &[usize], b: &[usize]) -> f64 {
    let n = a.len();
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

    /// Pixel-like points: integer blobs (many equal distances) with a few far ones.
    fn pixels(seed: u64, n: usize) -> Vec<Point> {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                let (cx, cy) = [(40.0, 50.0), (120.0, 60.0), (80.0, 150.0)][i % 3];
                if i % 17 == 0 {
                    [rng.gen_range(0..346) as f64, rng.gen_range(0..260) as f64]
                } else {
                    [cx + rng.gen_range(-12i32..=12) as f64, cy + rng.gen_range(-9i32..=9) as f64]
                }
            })
            .collect()
    }

    /// select_k's shared distances score every k exactly as silhouette_score (exact case) and
    /// silhouette_sampled (more than SILHOUETTE_EXACT_MAX points) do, bit for bit.
    #[test]
    fn select_k_scores_are_the_silhouette_functions_bit_for_bit() {
        let params = ClusterParams::new(crate::Algorithm::KMeans);
        for (seed, n) in [(1, 40), (2, 333), (3, 1999), (4, 2000), (5, 2001), (6, 4500)] {
            let pts = pixels(seed, n);
            let sel = select_k(&pts, 2..=5, &params, seed).unwrap();
            assert_eq!(sel.sampled, n > SILHOUETTE_EXACT_MAX);
            for s in &sel.scores {
                let c = crate::fit(&pts, s.k, None, &params, seed).unwrap();
                let want = if sel.sampled {
                    silhouette_sampled(&pts, &c.labels, SILHOUETTE_EXACT_MAX, seed).unwrap()
                } else {
                    silhouette_score(&pts, &c.labels).unwrap()
                };
                assert_eq!(s.silhouette.to_bits(), want.to_bits(), "n {n}, k {}", s.k);
            }
        }
        // and on labelings with clusters of one point, duplicates and many clusters
        let mut pts = pixels(9, 300);
        pts.extend([[5.0, 5.0], [5.0, 5.0], [300.0, 200.0]]);
        let labelings: Vec<Vec<usize>> =
            [2usize, 3, 7, 40].iter().map(|&m| (0..pts.len()).map(|i| (i * 7919 + i / 3) % m + 10).collect()).collect();
        let compact: Vec<Compact> = labelings.iter().map(|l| compact_labels(l).unwrap()).collect();
        for (labels, s) in labelings.iter().zip(silhouettes(&pts, &compact, 1)) {
            assert_eq!(s.to_bits(), silhouette_score(&pts, labels).unwrap().to_bits());
        }
    }

    /// select_k_on_sample: select_k_on itself up to SILHOUETTE_EXACT_MAX points; above, select_k_on
    /// on the scored sample (fits and scores on the same 2000 points), which finds the blobs of a
    /// window as the full fits do.
    #[test]
    fn select_k_on_sample_fits_the_scored_sample() {
        let params = ClusterParams::new(crate::Algorithm::KMeans);
        let bits = |s: &KSelection| s.scores.iter().map(|x| (x.k, x.silhouette.to_bits())).collect::<Vec<_>>();
        let small = pixels(1, 1500);
        let (a, b) =
            (select_k_on_sample(&small, 2..=5, &params, 1, 1).unwrap(), select_k(&small, 2..=5, &params, 1).unwrap());
        assert_eq!((bits(&a), a.best_k, a.sampled), (bits(&b), b.best_k, false));
        // three separated blobs of 3000 points each
        let mut pts = Vec::new();
        for (cx, cy) in [(40.0, 40.0), (200.0, 60.0), (120.0, 200.0)] {
            for i in 0..3000 {
                pts.push([cx + (i % 50) as f64 * 0.5, cy + (i / 50) as f64 * 0.5]);
            }
        }
        let sel = select_k_on_sample(&pts, 2..=6, &params, 7, 2).unwrap();
        assert!(sel.sampled);
        assert_eq!(sel.best_k, 3);
        assert_eq!(sel.best_k, select_k(&pts, 2..=6, &params, 7).unwrap().best_k);
        let idx = sample_indices(pts.len(), SILHOUETTE_EXACT_MAX, 7);
        let sample: Vec<Point> = idx.iter().map(|&i| pts[i]).collect();
        assert_eq!(bits(&sel), bits(&select_k_on(&sample, 2..=6, &params, 7, 1).unwrap()));
    }

    /// Threads change nothing: the scores bit for bit, the choice, and the first error.
    #[test]
    fn select_k_is_the_same_on_any_number_of_threads() {
        let params = ClusterParams::new(crate::Algorithm::KMeans);
        for (seed, n) in [(1, 40), (5, 2001), (6, 3000)] {
            let pts = pixels(seed, n);
            let one = select_k(&pts, 2..=6, &params, seed).unwrap();
            for threads in [0, 2, 3, 7] {
                let many = select_k_on(&pts, 2..=6, &params, seed, threads).unwrap();
                let bits = |s: &KSelection| s.scores.iter().map(|x| (x.k, x.silhouette.to_bits())).collect::<Vec<_>>();
                assert_eq!(bits(&many), bits(&one), "n {n}, {threads} threads");
                assert_eq!((many.best_k, many.sampled), (one.best_k, one.sampled));
            }
        }
        // 4 distinct points (enough of them for the threads): k = 5 and 6 cannot be fitted, and
        // the first failing k is the error
        let pts: Vec<Point> = (0..THREADS_FROM + 100).map(|i| [(i % 4) as f64, 0.0]).collect();
        let want = select_k(&pts, 2..=6, &params, 0).unwrap_err();
        assert_eq!(want, ClusterError::TooFewDistinctPoints { k: 5, distinct: 4 });
        for threads in [2, 5] {
            assert_eq!(select_k_on(&pts, 2..=6, &params, 0, threads).unwrap_err(), want);
        }
    }

    #[test]
    fn ari_basics() {
        assert_eq!(adjusted_rand_index(&[0, 0, 1, 1], &[1, 1, 0, 0]), Ok(1.0));
        let v = adjusted_rand_index(&[0, 0, 1, 1], &[0, 1, 0, 1]).unwrap();
        assert!((v - -0.5).abs() < 1e-12, "{v}");
        // scikit-learn: adjusted_rand_score([0, 0, 1, 2], [0, 0, 1, 1]) = 0.5714285714285715
        let v = adjusted_rand_index(&[0, 0, 1, 2], &[0, 0, 1, 1]).unwrap();
        assert!((v - 0.571_428_571_428_571_5).abs() < 1e-12, "{v}");
        // labelings of different lengths are refused (the common prefix [0, 0] would score 1)
        let e = adjusted_rand_index(&[0, 0], &[0, 0, 1]).unwrap_err();
        assert_eq!(e, ClusterError::LabelingsLength { a: 2, b: 3 });
        assert!(e.to_string().contains("2 and 3 labels"), "{e}");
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
