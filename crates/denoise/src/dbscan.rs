//! Exact DBSCAN on a uniform grid.
//!
//! The semantics are in [`dbscan`]'s documentation (public; this module is not).
//!
//! Algorithm: cells of side `eps / sqrt(D)` (slightly shrunk), so that any two points of a cell are
//! neighbours; cells holding at least `min_pts` points are all core without a distance; the other
//! points count neighbours in the 5^D surrounding cells with early exit; clusters are a union-find
//! over cells (two core cells are joined as soon as one pair of their core points are neighbours);
//! border points look at the cluster numbers of neighbouring core cells in increasing order.

use std::cmp::Ordering;

use crate::elbow::NearRows;

use thiserror::Error;

/// Label of a point that belongs to no cluster.
pub const NOISE: u32 = u32::MAX;

/// What DBSCAN made of a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PointKind {
    /// At least `min_pts` neighbours (itself included).
    Core,
    /// Not core, but a neighbour of a core point; belongs to a cluster.
    Border,
    /// Neither: belongs to no cluster.
    Noise,
}

/// Result of DBSCAN: one label and one core flag per input point, in input order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Clustering {
    /// Cluster number per point (`0..n_clusters`), or [`NOISE`].
    pub labels: Vec<u32>,
    /// Whether each point is a core point.
    pub core: Vec<bool>,
    /// Number of clusters.
    pub n_clusters: usize,
}

impl Clustering {
    /// Cluster of point `i`, `None` for noise.
    pub fn label(&self, i: usize) -> Option<u32> {
        let l = self.labels[i];
        (l != NOISE).then_some(l)
    }

    /// Kind of point `i`.
    pub fn kind(&self, i: usize) -> PointKind {
        if self.core[i] {
            PointKind::Core
        } else if self.labels[i] != NOISE {
            PointKind::Border
        } else {
            PointKind::Noise
        }
    }

    /// Kind of every point, in input order.
    pub fn kinds(&self) -> Vec<PointKind> {
        (0..self.labels.len()).map(|i| self.kind(i)).collect()
    }

    /// Number of points of each kind: (core, border, noise).
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for i in 0..self.labels.len() {
            match self.kind(i) {
                PointKind::Core => c.0 += 1,
                PointKind::Border => c.1 += 1,
                PointKind::Noise => c.2 += 1,
            }
        }
        c
    }
}

/// Why DBSCAN could not run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DbscanError {
    /// eps must be finite and `>= 0`.
    #[error("eps must be a finite number >= 0, got {eps}")]
    BadEps {
        /// The value given.
        eps: f64,
    },
    /// min_pts must be at least 1.
    #[error("min_pts must be at least 1 (it counts the point itself), got 0")]
    ZeroMinPts,
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate in dimension {dim}: {value}")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Dimension.
        dim: usize,
        /// Its value.
        value: f64,
    },
    /// A coordinate's magnitude is above [`MAX_COORDINATE`]: squared distances would overflow.
    #[error("point {index} has the coordinate {value:e} in dimension {dim}; at most {limit:e} in magnitude is taken")]
    CoordinateTooLarge {
        /// Index of the point.
        index: usize,
        /// Dimension.
        dim: usize,
        /// Its value.
        value: f64,
        /// [`MAX_COORDINATE`].
        limit: f64,
    },
    /// The points spread over too many cells of side eps (more than 2^52 along one axis).
    #[error(
        "the points span {extent} along dimension {dim}, too large for eps = {eps} (extent / eps must stay below 2^52)"
    )]
    ExtentTooLarge {
        /// Dimension.
        dim: usize,
        /// Extent of the points along it.
        extent: f64,
        /// eps.
        eps: f64,
    },
}

/// The largest coordinate magnitude [`dbscan`] takes (1e100): the squared distances of points
/// within it (at most about 1e201 in 3-D) stay finite, so that the neighbour test is exact.
pub const MAX_COORDINATE: f64 = 1e100;

/// The largest `d2` such that `sqrt(d2) <= eps` in `f64` (sqrt is monotone, so
/// `sqrt(d2) <= eps` iff `d2 <= eps_sq_bound(eps)`).
pub(crate) fn eps_sq_bound(eps: f64) -> f64 {
    let mut t = eps * eps;
    // walk up while still inside, then down while outside
    while t.sqrt() <= eps {
        let next = f64::from_bits(t.to_bits() + 1);
        if next.sqrt() <= eps && next.is_finite() {
            t = next;
        } else {
            break;
        }
    }
    while t > 0.0 && t.sqrt() > eps {
        t = f64::from_bits(t.to_bits() - 1);
    }
    t
}

#[inline(always)]
fn d2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = a[k] - b[k];
        s += d * d;
    }
    s
}

struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self { parent: (0..n as u32).collect() }
    }
    #[inline]
    fn find(&mut self, mut a: u32) -> u32 {
        while self.parent[a as usize] != a {
            let p = self.parent[a as usize];
            self.parent[a as usize] = self.parent[p as usize];
            a = p;
        }
        a
    }
    #[inline]
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// Checks the arguments shared by every DBSCAN entry point.
pub(crate) fn check_args(eps: f64, min_pts: usize) -> Result<(), DbscanError> {
    if !eps.is_finite() || eps < 0.0 {
        return Err(DbscanError::BadEps { eps });
    }
    if min_pts == 0 {
        return Err(DbscanError::ZeroMinPts);
    }
    Ok(())
}

/// Exact DBSCAN over points in `D` dimensions.
///
/// Semantics (the textbook ones, as scikit-learn's `DBSCAN`):
/// - the distance between two points is the `f64` value
///   `sqrt((a0-b0)^2 + (a1-b1)^2 [+ (a2-b2)^2])` (squares summed in dimension order, square root
///   correctly rounded); `b` is a neighbour of `a` iff that distance is `<= eps` (ties at exactly
///   `eps` are neighbours);
/// - a point is *core* iff at least `min_pts` points, itself included, are neighbours of it;
/// - two core points are in the same cluster iff they are linked by a chain of core points, each a
///   neighbour of the next;
/// - clusters are numbered `0, 1, ...` in the order of their lowest point index;
/// - a non-core point with a core neighbour is a *border* point; it joins, among the clusters of its
///   core neighbours, the one with the lowest number. That is exactly what scikit-learn's
///   expansion order does (clusters are expanded one after another, starting from the lowest
///   unlabelled core index; a border point keeps the first cluster that reaches it);
/// - every other point is *noise*.
///
/// So the labels are a pure function of the points and their order, identical to a naive
/// O(n^2) implementation that scans points in index order.
///
/// ```
/// use evtrack_denoise::{dbscan, PointKind};
/// let pts = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [10.0, 10.0]];
/// let c = dbscan(&pts, 1.0, 2).unwrap();
/// assert_eq!(c.labels[..3], [0, 0, 0]);
/// assert_eq!(c.kind(3), PointKind::Noise);
/// ```
pub fn dbscan<const D: usize>(points: &[[f64; D]], eps: f64, min_pts: usize) -> Result<Clustering, DbscanError> {
    check_args(eps, min_pts)?;
    let n = points.len();
    if n == 0 {
        return Ok(Clustering { labels: Vec::new(), core: Vec::new(), n_clusters: 0 });
    }
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for (index, p) in points.iter().enumerate() {
        for dim in 0..D {
            let value = p[dim];
            if !value.is_finite() {
                return Err(DbscanError::NonFinite { index, dim, value });
            }
            if value.abs() > MAX_COORDINATE {
                return Err(DbscanError::CoordinateTooLarge { index, dim, value, limit: MAX_COORDINATE });
            }
            lo[dim] = lo[dim].min(value);
            hi[dim] = hi[dim].max(value);
        }
    }
    if eps == 0.0 {
        return Ok(dbscan_eps_zero(points, min_pts));
    }
    let side = eps / (D as f64).sqrt() * (1.0 - 1e-9);
    let mut ext = [0i64; D];
    for dim in 0..D {
        let cells = ((hi[dim] - lo[dim]) / side).floor();
        if cells >= (1u64 << 52) as f64 {
            return Err(DbscanError::ExtentTooLarge { dim, extent: hi[dim] - lo[dim], eps });
        }
        ext[dim] = cells as i64 + 1;
    }
    let cell_of = |p: &[f64; D]| -> [i64; D] {
        let mut c = [0i64; D];
        for dim in 0..D {
            c[dim] = (((p[dim] - lo[dim]) / side).floor() as i64).clamp(0, ext[dim] - 1);
        }
        c
    };
    let grid = Grid::build(points, &ext, cell_of);
    Ok(grid.run(eps_sq_bound(eps), min_pts))
}

/// eps = 0: neighbours are identical points.
fn dbscan_eps_zero<const D: usize>(points: &[[f64; D]], min_pts: usize) -> Clustering {
    let n = points.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    let key = |i: u32| points[i as usize].map(|v| if v == 0.0 { 0.0 } else { v });
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        for k in 0..D {
            match ka[k].total_cmp(&kb[k]) {
                Ordering::Equal => {}
                o => return o,
            }
        }
        a.cmp(&b)
    });
    let mut group = vec![0u32; n];
    let mut size = Vec::new();
    let mut g = 0u32;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 && key(order[k - 1]) != key(i) {
            g += 1;
        }
        if size.len() <= g as usize {
            size.push(0usize);
        }
        size[g as usize] += 1;
        group[i as usize] = g;
    }
    let mut id = vec![NOISE; size.len()];
    let mut next = 0u32;
    let mut labels = vec![NOISE; n];
    let mut core = vec![false; n];
    for i in 0..n {
        let g = group[i] as usize;
        if size[g] >= min_pts {
            core[i] = true;
            if id[g] == NOISE {
                id[g] = next;
                next += 1;
            }
            labels[i] = id[g];
        }
    }
    Clustering { labels, core, n_clusters: next as usize }
}

/// Points sorted by cell, with the adjacency of non-empty cells.
struct Grid<const D: usize> {
    /// Points in cell order.
    pts: Vec<[f64; D]>,
    /// Original index of each sorted point.
    orig: Vec<u32>,
    /// Cell `c` holds sorted points `start[c]..start[c+1]`.
    start: Vec<u32>,
    /// Non-empty neighbour cells of cell `c` (itself excluded, ascending): `adj[adj_start[c]..adj_start[c+1]]`.
    adj_start: Vec<u32>,
    adj: Vec<u32>,
}

impl<const D: usize> Grid<D> {
    fn build(points: &[[f64; D]], ext: &[i64; D], cell_of: impl Fn(&[f64; D]) -> [i64; D]) -> Self {
        let n = points.len();
        // neighbour offsets in [-R, R]^D: with side eps / sqrt(D) (shrunk), a neighbour is at most
        // floor(sqrt(D) / shrink) + 1 cells away along each axis (2 for D = 2 and 3)
        let r = ((D as f64).sqrt() / (1.0 - 1e-9)).floor() as i64 + 1;
        let mut offsets: Vec<[i64; D]> = Vec::new();
        let total = (2 * r + 1).pow(D as u32);
        for code in 0..total {
            let mut o = [0i64; D];
            let mut c = code;
            for v in o.iter_mut() {
                *v = c % (2 * r + 1) - r;
                c /= 2 * r + 1;
            }
            if o.iter().any(|&v| v != 0) {
                offsets.push(o);
            }
        }
        let padded: Vec<i64> = ext.iter().map(|e| e + 2 * r).collect();
        let dense_cells = padded.iter().try_fold(1i64, |acc, &e| acc.checked_mul(e));
        let dense_limit = (8 * n as i64).max(1 << 16);
        let cells: Vec<[i64; D]> = points.iter().map(&cell_of).collect();
        match dense_cells {
            Some(total) if total <= dense_limit => {
                let mut stride = [0i64; D];
                let mut s = 1i64;
                for dim in (0..D).rev() {
                    stride[dim] = s;
                    s *= padded[dim];
                }
                let lin = |c: &[i64; D]| -> usize {
                    let mut l = 0i64;
                    for dim in 0..D {
                        l += (c[dim] + r) * stride[dim];
                    }
                    l as usize
                };
                let off_lin: Vec<i64> = offsets.iter().map(|o| (0..D).map(|dim| o[dim] * stride[dim]).sum()).collect();
                // counting sort of points by linear cell
                let mut count = vec![0u32; total as usize + 1];
                let keys: Vec<usize> = cells.iter().map(lin).collect();
                for &k in &keys {
                    count[k + 1] += 1;
                }
                // compact: dense id per non-empty cell, in linear order
                let mut dense_id = vec![u32::MAX; total as usize];
                let mut start = Vec::new();
                let mut acc = 0u32;
                let mut nonempty = Vec::new();
                for k in 0..total as usize {
                    let c = count[k + 1];
                    if c > 0 {
                        dense_id[k] = start.len() as u32;
                        start.push(acc);
                        nonempty.push(k);
                        acc += c;
                    }
                }
                start.push(acc);
                let mut fill: Vec<u32> = start[..start.len() - 1].to_vec();
                let mut pts = vec![[0.0; D]; n];
                let mut orig = vec![0u32; n];
                for (i, &k) in keys.iter().enumerate() {
                    let c = dense_id[k] as usize;
                    let pos = fill[c] as usize;
                    fill[c] += 1;
                    pts[pos] = points[i];
                    orig[pos] = i as u32;
                }
                let mut adj_start = Vec::with_capacity(nonempty.len() + 1);
                let mut adj = Vec::new();
                for &k in &nonempty {
                    adj_start.push(adj.len() as u32);
                    let from = adj.len();
                    for &o in &off_lin {
                        let nb = dense_id[(k as i64 + o) as usize];
                        if nb != u32::MAX {
                            adj.push(nb);
                        }
                    }
                    adj[from..].sort_unstable();
                }
                adj_start.push(adj.len() as u32);
                Grid { pts, orig, start, adj_start, adj }
            }
            _ => {
                // sparse: sort by cell key, binary search neighbours
                let mut order: Vec<u32> = (0..n as u32).collect();
                order.sort_by(|&a, &b| cells[a as usize].cmp(&cells[b as usize]).then(a.cmp(&b)));
                let mut keys: Vec<[i64; D]> = Vec::new();
                let mut start = Vec::new();
                for (pos, &i) in order.iter().enumerate() {
                    if keys.last() != Some(&cells[i as usize]) {
                        keys.push(cells[i as usize]);
                        start.push(pos as u32);
                    }
                }
                start.push(n as u32);
                let pts = order.iter().map(|&i| points[i as usize]).collect();
                let mut adj_start = Vec::with_capacity(keys.len() + 1);
                let mut adj = Vec::new();
                for key in &keys {
                    adj_start.push(adj.len() as u32);
                    let from = adj.len();
                    for o in &offsets {
                        let mut q = *key;
                        for dim in 0..D {
                            q[dim] += o[dim];
                        }
                        if let Ok(j) = keys.binary_search(&q) {
                            adj.push(j as u32);
                        }
                    }
                    adj[from..].sort_unstable();
                }
                adj_start.push(adj.len() as u32);
                Grid { pts, orig: order, start, adj_start, adj }
            }
        }
    }

    #[inline]
    fn range(&self, c: usize) -> std::ops::Range<usize> {
        self.start[c] as usize..self.start[c + 1] as usize
    }

    #[inline]
    fn neighbours(&self, c: usize) -> &[u32] {
        &self.adj[self.adj_start[c] as usize..self.adj_start[c + 1] as usize]
    }

    fn run(&self, t2: f64, min_pts: usize) -> Clustering {
        let n = self.pts.len();
        let ncells = self.start.len() - 1;
        // 1. core flags (sorted order)
        let mut core = vec![false; n];
        for c in 0..ncells {
            let r = self.range(c);
            let size = r.len();
            if size >= min_pts {
                core[r].iter_mut().for_each(|v| *v = true);
                continue;
            }
            for p in r {
                let a = &self.pts[p];
                let mut count = size;
                'cells: for &nb in self.neighbours(c) {
                    for q in self.range(nb as usize) {
                        if d2(a, &self.pts[q]) <= t2 {
                            count += 1;
                            if count >= min_pts {
                                break 'cells;
                            }
                        }
                    }
                }
                core[p] = count >= min_pts;
            }
        }
        // core points per cell, contiguous list
        let mut core_start = Vec::with_capacity(ncells + 1);
        let mut core_pts: Vec<u32> = Vec::new();
        for c in 0..ncells {
            core_start.push(core_pts.len() as u32);
            core_pts.extend(self.range(c).filter(|&p| core[p]).map(|p| p as u32));
        }
        core_start.push(core_pts.len() as u32);
        let cores_of = |c: usize| &core_pts[core_start[c] as usize..core_start[c + 1] as usize];
        // 2. union of core cells
        let mut uf = UnionFind::new(ncells);
        for c in 0..ncells {
            let ca = cores_of(c);
            if ca.is_empty() {
                continue;
            }
            for &nb in self.neighbours(c) {
                let nb = nb as usize;
                if nb < c {
                    continue;
                }
                let cb = cores_of(nb);
                if cb.is_empty() || uf.find(c as u32) == uf.find(nb as u32) {
                    continue;
                }
                let linked =
                    ca.iter().any(|&p| cb.iter().any(|&q| d2(&self.pts[p as usize], &self.pts[q as usize]) <= t2));
                if linked {
                    uf.union(c as u32, nb as u32);
                }
            }
        }
        // 3. cluster ids in order of the lowest original index
        let mut pos = vec![0u32; n];
        for (p, &o) in self.orig.iter().enumerate() {
            pos[o as usize] = p as u32;
        }
        let mut cell_of_sorted = vec![0u32; n];
        for c in 0..ncells {
            for p in self.range(c) {
                cell_of_sorted[p] = c as u32;
            }
        }
        let mut root_id = vec![NOISE; ncells];
        let mut next = 0u32;
        let mut labels = vec![NOISE; n];
        let mut core_out = vec![false; n];
        for i in 0..n {
            let p = pos[i] as usize;
            if core[p] {
                let r = uf.find(cell_of_sorted[p]) as usize;
                if root_id[r] == NOISE {
                    root_id[r] = next;
                    next += 1;
                }
                labels[i] = root_id[r];
                core_out[i] = true;
            }
        }
        // cluster id of each cell holding core points
        let mut cell_id = vec![NOISE; ncells];
        for (c, id) in cell_id.iter_mut().enumerate() {
            if !cores_of(c).is_empty() {
                *id = root_id[uf.find(c as u32) as usize];
            }
        }
        // 4. border points: lowest cluster id among neighbouring core points
        for c in 0..ncells {
            for p in self.range(c) {
                if core[p] {
                    continue;
                }
                let a = &self.pts[p];
                // own cell: every point of it is a neighbour
                let mut best = cell_id[c];
                for &nb in self.neighbours(c) {
                    let nb = nb as usize;
                    if cell_id[nb] >= best {
                        continue;
                    }
                    if cores_of(nb).iter().any(|&q| d2(a, &self.pts[q as usize]) <= t2) {
                        best = cell_id[nb];
                    }
                }
                labels[self.orig[p] as usize] = best;
            }
        }
        Clustering { labels, core: core_out, n_clusters: next as usize }
    }
}

/// Exact DBSCAN over integer pixel coordinates `[x, y]` (for example a window's distinct active
/// pixels). Same semantics as [`dbscan`] on the points converted to `f64` (distances between
/// integer points are `sqrt` of exact integer squares, so ties at exactly `eps` are exact).
///
/// Distinct pixels take a lattice fast path (occupancy bitsets: neighbours are counted by
/// `popcount` over the rows of the eps-disk); repeated pixels, large eps or very sparse boxes use
/// the general grid.
pub fn dbscan_pixels(pixels: &[[u16; 2]], eps: f64, min_pts: usize) -> Result<Clustering, DbscanError> {
    dbscan_pixels_near(pixels, eps, min_pts, None)
}

/// [`dbscan_pixels`], optionally given each pixel's sorted squared nearest distances (rows, see
/// [`NearRows`]) for the lattice path's core test.
pub(crate) fn dbscan_pixels_near(
    pixels: &[[u16; 2]],
    eps: f64,
    min_pts: usize,
    near: Option<NearRows<'_>>,
) -> Result<Clustering, DbscanError> {
    check_args(eps, min_pts)?;
    if pixels.is_empty() {
        return Ok(Clustering { labels: Vec::new(), core: Vec::new(), n_clusters: 0 });
    }
    if eps > 0.0
        && let Some(c) = crate::lattice::dbscan_lattice(pixels, eps_sq_bound(eps), min_pts, near)
    {
        return Ok(c);
    }
    dbscan_pixels_general(pixels, eps, min_pts)
}

/// The pixels as `f64` points through the general grid ([`dbscan`]): the path for what the lattice
/// declines (repeated pixels, eps of 65 px or more, very sparse boxes).
fn dbscan_pixels_general(pixels: &[[u16; 2]], eps: f64, min_pts: usize) -> Result<Clustering, DbscanError> {
    let pts: Vec<[f64; 2]> = pixels.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
    dbscan(&pts, eps, min_pts)
}

/// Which of the distinct `pixels` DBSCAN does not call noise ([`dbscan_pixels_near`]'s labels
/// other than [`NOISE`] with `border`, its core flags without), decided without forming the
/// clusters on the lattice path (`near` as there).
pub(crate) fn keep_pixels_near(
    pixels: &[[u16; 2]],
    eps: f64,
    min_pts: usize,
    near: Option<NearRows<'_>>,
    border: bool,
) -> Result<Vec<bool>, DbscanError> {
    check_args(eps, min_pts)?;
    if pixels.is_empty() {
        return Ok(Vec::new());
    }
    if eps > 0.0
        && let Some(keep) = crate::lattice::keep_lattice(pixels, eps_sq_bound(eps), min_pts, near, border)
    {
        return Ok(keep);
    }
    // (dbscan_lattice would decline for the same reasons, its Occupancy's: straight to the grid)
    let c = dbscan_pixels_general(pixels, eps, min_pts)?;
    Ok(if border { c.labels.iter().map(|&l| l != NOISE).collect() } else { c.core })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lattice path given the pixels' nearest distances (the elbow's k-NN) decides core points
    /// and isolated noise from them: the result must be identical to counting, for MinPts below,
    /// at and above k, and for eps exactly at lattice distances (ties).
    #[test]
    fn nearest_distance_hints_change_nothing() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for case in 0..20 {
            let n = rng.gen_range(50..2500);
            let px = crate::test_sets::blob_and_noise(&mut rng, n * 3 / 5, n * 2 / 5);
            let nb = crate::PixelNeighbours::new(&px, 12);
            for eps in [1.0, 2f64.sqrt(), 2.0, 5f64.sqrt(), 3.0, rng.gen_range(1.0..6.0)] {
                for min_pts in [1, 5, 10, 12, 13] {
                    let plain = dbscan_pixels(&px, eps, min_pts).unwrap();
                    let hinted = dbscan_pixels_near(&px, eps, min_pts, nb.near()).unwrap();
                    assert_eq!(plain, hinted, "case {case}, eps {eps}, MinPts {min_pts}");
                }
            }
        }
    }

    /// The keep decisions reading the 12-NN search's occupancy bitset (the pipeline's path) are
    /// DBSCAN's: core points, and with `border` every clustered point, for eps whose disks fit
    /// that bitset's padding and for larger ones (their own bitset).
    #[test]
    fn keep_decisions_on_the_searchs_bitset_are_dbscans() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(33);
        let mut shared = 0;
        for case in 0..12 {
            let n = rng.gen_range(50..2500);
            let px = crate::test_sets::blob_and_noise(&mut rng, n * 3 / 5, n * 2 / 5);
            let nb = crate::PixelNeighbours::new(&px, 12);
            shared += usize::from(nb.near().is_some_and(|d| d.occupied.is_some()));
            for eps in [1.0, 2.0, 5f64.sqrt(), 3.5, rng.gen_range(1.0..8.0), 31.9, 33.5] {
                for min_pts in [5, 10, 13] {
                    let plain = dbscan_pixels(&px, eps, min_pts).unwrap();
                    for border in [false, true] {
                        let got = keep_pixels_near(&px, eps, min_pts, nb.near(), border).unwrap();
                        let want: Vec<bool> = if border {
                            plain.labels.iter().map(|&l| l != NOISE).collect()
                        } else {
                            plain.core.clone()
                        };
                        assert_eq!(got, want, "case {case}, eps {eps}, MinPts {min_pts}, border {border}");
                    }
                }
            }
        }
        assert!(shared >= 10, "the search kept its bitset in {shared} of 12 cases");
    }

    #[test]
    fn eps_bound_matches_sqrt_predicate() {
        for eps in [0.0, 1.0, 2.0f64.sqrt(), 5.22, 3.0, 1e-3, 7.5, 5.0f64.sqrt()] {
            let t = eps_sq_bound(eps);
            assert!(t.sqrt() <= eps);
            assert!(f64::from_bits(t.to_bits() + 1).sqrt() > eps);
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        assert_eq!(dbscan(&[[0.0, 0.0]], -1.0, 2), Err(DbscanError::BadEps { eps: -1.0 }));
        assert!(matches!(dbscan(&[[0.0, 0.0]], f64::NAN, 2), Err(DbscanError::BadEps { .. })));
        assert_eq!(dbscan(&[[0.0, 0.0]], 1.0, 0), Err(DbscanError::ZeroMinPts));
        assert!(matches!(
            dbscan(&[[0.0, 0.0], [f64::INFINITY, 0.0]], 1.0, 2),
            Err(DbscanError::NonFinite { index: 1, dim: 0, .. })
        ));
        assert!(matches!(dbscan(&[[0.0, 0.0], [1e90, 0.0]], 1e-3, 2), Err(DbscanError::ExtentTooLarge { .. })));
        assert!(matches!(dbscan(&[[0.0, 0.0], [1e300, 0.0]], 1e-3, 2), Err(DbscanError::CoordinateTooLarge { .. })));
    }

    #[test]
    fn eps_zero_groups_identical_points() {
        let c = dbscan(&[[1.0, 1.0], [2.0, 2.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], 0.0, 2).unwrap();
        assert_eq!(c.labels, vec![0, 1, 0, 1, NOISE]);
    }
}
