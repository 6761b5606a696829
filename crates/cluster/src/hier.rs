//! Agglomerative clustering, exact, O(n^2) time:
//! - single linkage: Prim's minimum spanning tree with distances computed on the fly (O(n) memory), cut at
//!   its k - 1 longest edges;
//! - Ward: the nearest-neighbour chain algorithm on cluster centroids and sizes, with the Ward distance
//!   `2 na nb / (na + nb) |ca - cb|^2` computed on the fly (O(n) memory; the same merge order as scipy's and
//!   scikit-learn's Euclidean Ward heights);
//! - complete and average linkage: the nearest-neighbour chain algorithm with Lance-Williams updates on a
//!   condensed distance matrix (n (n - 1) / 2 doubles).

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
    let merges = match linkage {
        Linkage::Single => prim_mst(points),
        Linkage::Ward => ward_chain(points, WARD_GRID_MIN),
        Linkage::Complete | Linkage::Average => matrix_chain(points, linkage),
    };
    cut(merges, n, k)
}

/// Minimum spanning tree edges (length, a, b) by Prim's algorithm, O(n^2) time and O(n) memory.
fn prim_mst(points: &[Point]) -> Vec<(f64, u32, u32)> {
    let n = points.len();
    let mut best = vec![f64::INFINITY; n];
    let mut from = vec![0u32; n];
    let mut out_of_tree: Vec<u32> = (1..n as u32).collect();
    let mut edges = Vec::with_capacity(n - 1);
    let mut last = 0usize;
    while !out_of_tree.is_empty() {
        let lp = points[last];
        let mut arg = 0;
        let mut min = f64::INFINITY;
        for (pos, &j) in out_of_tree.iter().enumerate() {
            let j = j as usize;
            let d = sqdist(&lp, &points[j]);
            if d < best[j] {
                best[j] = d;
                from[j] = last as u32;
            }
            if best[j] < min {
                min = best[j];
                arg = pos;
            }
        }
        let j = out_of_tree.swap_remove(arg) as usize;
        edges.push((best[j].sqrt(), from[j], j as u32));
        last = j;
    }
    edges
}

/// Below this many live clusters the Ward nearest-neighbour search is a linear scan, above it a ring
/// search on a uniform grid of the cluster centroids.
const WARD_GRID_MIN: usize = 256;

/// Ward merges by the nearest-neighbour chain on centroids and sizes.
///
/// The live clusters are kept in position-indexed arrays (x, y, size) for the linear scan, and in a uniform
/// grid of their centroids for a ring search: Ward's distance `2 na nb / (na + nb) d^2` is at least
/// `2 na / (na + 1) d^2`, so the search stops at the first ring whose lower bound exceeds the best distance.
/// Both searches are exact (ties keep the chain's previous element, as the algorithm requires).
fn ward_chain(points: &[Point], grid_min: usize) -> Vec<(f64, u32, u32)> {
    let n = points.len();
    let mut xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
    let mut ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
    let mut ns = vec![1.0f64; n];
    // slot (original index, the cluster's id) <-> position in the arrays.
    let mut slot_of: Vec<usize> = (0..n).collect();
    let mut pos_of: Vec<usize> = (0..n).collect();
    let mut chain: Vec<usize> = Vec::with_capacity(n); // slots
    let mut merges = Vec::with_capacity(n - 1);
    let mut grid = DynGrid::new(points);
    let ward = |xs: &[f64], ys: &[f64], ns: &[f64], a: usize, b: usize| {
        let (dx, dy) = (xs[a] - xs[b], ys[a] - ys[b]);
        2.0 * ns[a] * ns[b] / (ns[a] + ns[b]) * (dx * dx + dy * dy)
    };
    while xs.len() > 1 {
        if chain.is_empty() {
            chain.push(slot_of[0]);
        }
        loop {
            let x = pos_of[*chain.last().expect("non-empty chain")];
            let prev = if chain.len() >= 2 { Some(pos_of[chain[chain.len() - 2]]) } else { None };
            let (mut bi, mut bv) = match prev {
                Some(p) => (p, ward(&xs, &ys, &ns, x, p)),
                None => (usize::MAX, f64::INFINITY),
            };
            let (cx, cy, nx) = (xs[x], ys[x], ns[x]);
            if xs.len() < grid_min {
                for (j, ((&px, &py), &ny)) in xs.iter().zip(&ys).zip(&ns).enumerate() {
                    let (dx, dy) = (cx - px, cy - py);
                    let v = 2.0 * nx * ny / (nx + ny) * (dx * dx + dy * dy);
                    if v < bv && j != x {
                        bi = j;
                        bv = v;
                    }
                }
            } else {
                let f = 2.0 * nx / (nx + 1.0);
                let (gx, gy) = grid.coords(cx, cy);
                let rmax = grid.nx.max(grid.ny);
                for r in 0..=rmax {
                    grid.ring(gx, gy, r, |slot| {
                        let j = pos_of[slot as usize];
                        if j != x {
                            let (dx, dy) = (cx - xs[j], cy - ys[j]);
                            let ny = ns[j];
                            let v = 2.0 * nx * ny / (nx + ny) * (dx * dx + dy * dy);
                            if v < bv {
                                bi = j;
                                bv = v;
                            }
                        }
                    });
                    let lb = r as f64 * grid.cell;
                    if f * lb * lb > bv {
                        break;
                    }
                }
            }
            if Some(bi) == prev {
                break;
            }
            chain.push(slot_of[bi]);
        }
        let sy = chain.pop().expect("pair");
        let sx = chain.pop().expect("pair");
        let (x, y) = (pos_of[sx], pos_of[sy]);
        merges.push((ward(&xs, &ys, &ns, x, y), sx as u32, sy as u32));
        grid.remove(xs[x], ys[x], sx as u32);
        grid.remove(xs[y], ys[y], sy as u32);
        let (nx, ny) = (ns[x], ns[y]);
        let t = nx + ny;
        xs[x] = (nx * xs[x] + ny * xs[y]) / t;
        ys[x] = (nx * ys[x] + ny * ys[y]) / t;
        ns[x] = t;
        grid.insert(xs[x], ys[x], sx as u32);
        // Remove position y (swap with the last).
        xs.swap_remove(y);
        ys.swap_remove(y);
        ns.swap_remove(y);
        slot_of.swap_remove(y);
        if y < slot_of.len() {
            pos_of[slot_of[y]] = y;
        }
    }
    merges
}

/// A uniform grid of cluster ids by centroid, with insertion and removal.
struct DynGrid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl DynGrid {
    fn new(points: &[Point]) -> DynGrid {
        let (x0, y0, w, h) = crate::grid::extent(points);
        // About 4 points per cell at the start, at most 4096 cells a side.
        let cell = (w * h * 4.0 / points.len() as f64).sqrt().max(w.max(h) / 4096.0).max(1e-9);
        let nx = (w / cell) as usize + 1;
        let ny = (h / cell) as usize + 1;
        let mut g = DynGrid { x0, y0, cell, nx, ny, cells: vec![Vec::new(); nx * ny] };
        for (i, p) in points.iter().enumerate() {
            g.insert(p[0], p[1], i as u32);
        }
        g
    }

    fn coords(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = ((x - self.x0) / self.cell).floor().clamp(0.0, (self.nx - 1) as f64) as usize;
        let cy = ((y - self.y0) / self.cell).floor().clamp(0.0, (self.ny - 1) as f64) as usize;
        (cx, cy)
    }

    fn insert(&mut self, x: f64, y: f64, id: u32) {
        let (cx, cy) = self.coords(x, y);
        self.cells[cy * self.nx + cx].push(id);
    }

    fn remove(&mut self, x: f64, y: f64, id: u32) {
        let (cx, cy) = self.coords(x, y);
        let c = &mut self.cells[cy * self.nx + cx];
        if let Some(i) = c.iter().position(|&v| v == id) {
            c.swap_remove(i);
        }
    }

    /// Calls `f` on every id in the cells at Chebyshev distance exactly `r` from (gx, gy).
    fn ring(&self, gx: usize, gy: usize, r: usize, mut f: impl FnMut(u32)) {
        crate::grid::ring_cells(self.nx, self.ny, gx, gy, r, |c| {
            for &id in &self.cells[c] {
                f(id);
            }
        });
    }
}

/// Complete or average linkage merges by the nearest-neighbour chain on a condensed distance matrix.
fn matrix_chain(points: &[Point], linkage: Linkage) -> Vec<(f64, u32, u32)> {
    let n = points.len();
    let mut d = vec![0.0f64; n * (n - 1) / 2];
    for i in 1..n {
        let row = &mut d[i * (i - 1) / 2..i * (i - 1) / 2 + i];
        for (j, v) in row.iter_mut().enumerate() {
            let s = sqdist(&points[i], &points[j]);
            *v = s.sqrt();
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
                Linkage::Complete => dxz.max(dyz),
                _ => (nx * dxz + ny * dyz) / (nx + ny),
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
    merges
}

/// Labels of the cut that applies the n - k lowest merges (stable order on ties), ids in order of first
/// appearance.
fn cut(mut merges: Vec<(f64, u32, u32)>, n: usize, k: usize) -> Vec<usize> {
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
    fn ward_grid_search_equals_linear_search() {
        use rand::{Rng, SeedableRng};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for trial in 0..4 {
            let n = 300 + trial * 250;
            let pts: Vec<Point> = (0..n)
                .map(|i| {
                    let c = if i % 2 == 0 { 80.0 } else { 250.0 };
                    [c + r.gen_range(-40.0..40.0f64), 130.0 + r.gen_range(-60.0..60.0f64)]
                })
                .collect();
            let lin = ward_chain(&pts, usize::MAX);
            let grid = ward_chain(&pts, 0);
            let mut a: Vec<f64> = lin.iter().map(|m| m.0).collect();
            let mut b: Vec<f64> = grid.iter().map(|m| m.0).collect();
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "trial {trial}: heights {x} vs {y}");
            }
            for k in [2, 3, 7] {
                let la = cut(lin.clone(), n, k);
                let lb = cut(grid.clone(), n, k);
                assert_eq!(la, lb, "trial {trial} k {k}");
            }
        }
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
                        (crate::adjusted_rand_index(&a, &b).unwrap() - 1.0).abs() < 1e-12,
                        "trial {trial} {linkage:?} k {k}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }
}
