//! Agglomerative clustering by the nearest-neighbour chain algorithm (exact for the reducible linkages
//! single, complete, average and Ward) with Lance-Williams distance updates on a condensed distance matrix:
//! O(n^2) time, n (n - 1) / 2 doubles of memory. Ward works on squared Euclidean distances (the same merge
//! order as scipy's and scikit-learn's Euclidean Ward heights).

use crate::{AgglomerativeParams, ClusterError, Clustering, Init, Linkage, Point, clustering_from_labels, sqdist};

#[inline]
fn idx(i: usize, j: usize) -> usize {
    let (a, b) = if i > j { (i, j) } else { (j, i) };
    a * (a - 1) / 2 + b
}

/// Labels (ids in order of first appearance) of the `k`-cluster cut of the hierarchy of `points`.
/// `points.len() >= k >= 1`.
pub(crate) fn agglomerate(points: &[Point], k: usize, linkage: Linkage) -> Vec<usize> {
    let n = points.len();
    if n == 1 {
        return vec![0];
    }
    let mut d = vec![0.0f64; n * (n - 1) / 2];
    for i in 1..n {
        let row = &mut d[i * (i - 1) / 2..i * (i - 1) / 2 + i];
        for (j, v) in row.iter_mut().enumerate() {
            let s = sqdist(&points[i], &points[j]);
            *v = if linkage == Linkage::Ward { s } else { s.sqrt() };
        }
    }
    let mut size = vec![1.0f64; n];
    let mut alive: Vec<usize> = (0..n).collect();
    let mut pos: Vec<usize> = (0..n).collect();
    let mut chain: Vec<usize> = Vec::with_capacity(n);
    let mut merges: Vec<(f64, u32, u32)> = Vec::with_capacity(n - 1);
    while alive.len() > 1 {
        if chain.is_empty() {
            chain.push(alive[0]);
        }
        loop {
            let x = *chain.last().expect("non-empty chain");
            let prev = if chain.len() >= 2 { Some(chain[chain.len() - 2]) } else { None };
            let mut best = match prev {
                Some(p) => (p, d[idx(x, p)]),
                None => (usize::MAX, f64::INFINITY),
            };
            for &y in &alive {
                if y != x {
                    let v = d[idx(x, y)];
                    if v < best.1 {
                        best = (y, v);
                    }
                }
            }
            if Some(best.0) == prev {
                break;
            }
            chain.push(best.0);
        }
        let y = chain.pop().expect("pair");
        let x = chain.pop().expect("pair");
        let dxy = d[idx(x, y)];
        merges.push((dxy, x as u32, y as u32));
        // The union lives in slot x; slot y dies.
        let (nx, ny) = (size[x], size[y]);
        for &z in &alive {
            if z == x || z == y {
                continue;
            }
            let dxz = d[idx(x, z)];
            let dyz = d[idx(y, z)];
            let v = match linkage {
                Linkage::Single => dxz.min(dyz),
                Linkage::Complete => dxz.max(dyz),
                Linkage::Average => (nx * dxz + ny * dyz) / (nx + ny),
                Linkage::Ward => {
                    let nz = size[z];
                    ((nx + nz) * dxz + (ny + nz) * dyz - nz * dxy) / (nx + ny + nz)
                }
            };
            d[idx(x, z)] = v;
        }
        size[x] = nx + ny;
        let py = pos[y];
        alive.swap_remove(py);
        if py < alive.len() {
            pos[alive[py]] = py;
        }
    }
    // Cut: apply the n - k lowest merges (stable order on ties).
    merges.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(p: &mut [u32], mut a: u32) -> u32 {
        while p[a as usize] != a {
            p[a as usize] = p[p[a as usize] as usize];
            a = p[a as usize];
        }
        a
    }
    for &(_, a, b) in merges.iter().take(n - k) {
        let ra = find(&mut parent, a);
        let rb = find(&mut parent, b);
        if ra != rb {
            parent[ra as usize] = rb;
        }
    }
    let mut id_of_root = vec![usize::MAX; n];
    let mut next = 0;
    (0..n as u32)
        .map(|i| {
            let r = find(&mut parent, i) as usize;
            if id_of_root[r] == usize::MAX {
                id_of_root[r] = next;
                next += 1;
            }
            id_of_root[r]
        })
        .collect()
}

pub(crate) fn fit_agglomerative(
    points: &[Point],
    k: usize,
    linkage: Linkage,
    p: &AgglomerativeParams,
) -> Result<Clustering, ClusterError> {
    if points.len() > p.max_points {
        return Err(ClusterError::AgglomerativeTooManyPoints { n: points.len(), max_points: p.max_points });
    }
    let labels = agglomerate(points, k, linkage);
    // Every cluster of the cut has at least one point, the fallback is never used.
    let fallback = vec![[0.0, 0.0]; k];
    Ok(clustering_from_labels(points, labels, &fallback, points.len() - k, true, Init::None, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive O(n^3) agglomeration with the same linkage definitions, for comparison.
    fn naive(points: &[Point], k: usize, linkage: Linkage) -> Vec<usize> {
        let mut clusters: Vec<Vec<usize>> = (0..points.len()).map(|i| vec![i]).collect();
        let dist = |a: &[usize], b: &[usize]| -> f64 {
            let ds = a.iter().flat_map(|&i| b.iter().map(move |&j| sqdist(&points[i], &points[j]).sqrt()));
            match linkage {
                Linkage::Single => ds.fold(f64::INFINITY, f64::min),
                Linkage::Complete => ds.fold(0.0, f64::max),
                Linkage::Average => ds.sum::<f64>() / (a.len() * b.len()) as f64,
                Linkage::Ward => {
                    let m = |c: &[usize]| {
                        let s = c.iter().fold([0.0, 0.0], |s, &i| [s[0] + points[i][0], s[1] + points[i][1]]);
                        [s[0] / c.len() as f64, s[1] / c.len() as f64]
                    };
                    let (na, nb) = (a.len() as f64, b.len() as f64);
                    2.0 * na * nb / (na + nb) * sqdist(&m(a), &m(b))
                }
            }
        };
        while clusters.len() > k {
            let mut best = (0, 1, f64::INFINITY);
            for i in 0..clusters.len() {
                for j in i + 1..clusters.len() {
                    let v = dist(&clusters[i], &clusters[j]);
                    if v < best.2 {
                        best = (i, j, v);
                    }
                }
            }
            let b = clusters.swap_remove(best.1);
            clusters[best.0].extend(b);
        }
        let mut labels = vec![0; points.len()];
        for (c, m) in clusters.iter().enumerate() {
            for &i in m {
                labels[i] = c;
            }
        }
        labels
    }

    #[test]
    fn nn_chain_equals_naive_agglomeration() {
        use rand::{Rng, SeedableRng};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for trial in 0..20 {
            let n = 8 + trial * 3;
            let pts: Vec<Point> = (0..n).map(|_| [r.gen_range(0.0..100.0), r.gen_range(0.0..100.0)]).collect();
            for linkage in [Linkage::Single, Linkage::Complete, Linkage::Average, Linkage::Ward] {
                for k in [1, 2, 3, 5] {
                    let a = agglomerate(&pts, k, linkage);
                    let b = naive(&pts, k, linkage);
                    assert!(
                        (crate::adjusted_rand_index(&a, &b) - 1.0).abs() < 1e-12,
                        "trial {trial} {linkage:?} k {k}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }
}
