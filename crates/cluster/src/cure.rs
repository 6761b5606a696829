//! CURE (Guha, Rastogi, Shim 1998).
//!
//! Every point starts as a cluster; the two clusters whose representatives are closest are merged until k
//! remain. A merged cluster's mean is the size-weighted mean; its `c` representatives are chosen among its
//! points as well-scattered points (the first farthest from the mean, each next one farthest from the ones
//! chosen; the last on ties, as pyclustering) and shrunk toward the mean: `r = p + alpha (mean - p)`.
//!
//! The closest pair is found with a binary heap of (distance to closest cluster, cluster) entries with lazy
//! invalidation, and closest-cluster queries are exact ring searches on a uniform grid of the live
//! representatives. Only a new cluster is queried after a merge (against every live cluster), and a cluster
//! popped from the heap whose closest cluster has been merged away is re-queried and pushed back. This
//! finds the globally closest pair at every step: for the closest pair, the younger cluster was queried
//! after the older one existed, and its stored distance is always a true distance to a live cluster (the
//! argument behind pyclustering's update rule). A test checks it against the exhaustive eager update.
//!
//! Large windows (more than `sampling.sample_size` points): a seeded random sample of `sample_size` points is
//! split into `partitions` random partitions; each partition of m points is first clustered down to
//! `max(k, m / reduction)` clusters, then all partial clusters are merged down to k; finally every point of
//! the window takes the cluster of its nearest representative (the paper's sections 4.1-4.3, without the
//! outlier elimination). A `sample_size` smaller than k could not yield k clusters: such a window is
//! clustered by exact CURE on all its points instead (`Diagnostics::summary_size` is then n).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;

use crate::{ClusterError, Clustering, CureParams, Init, Point, clustering_from_labels, sqdist};

struct Cl {
    /// Indices (into the working point set) of the members.
    members: Vec<u32>,
    mean: Point,
    reps: Vec<Point>,
    closest: usize,
    dist: f64,
    alive: bool,
    version: u32,
}

#[derive(PartialEq)]
struct Entry {
    dist: f64,
    id: usize,
    version: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on distance, then lower id.
        o.dist.total_cmp(&self.dist).then_with(|| o.id.cmp(&self.id))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

#[inline]
fn cl_dist(a: &Cl, b: &Cl) -> f64 {
    let mut best = f64::INFINITY;
    for p in &a.reps {
        for q in &b.reps {
            let d = sqdist(p, q);
            if d < best {
                best = d;
            }
        }
    }
    best
}

struct Cure<'a> {
    pts: &'a [Point],
    c: usize,
    alpha: f64,
    cl: Vec<Cl>,
    live: Vec<usize>,
    heap: BinaryHeap<Entry>,
    merges: usize,
    scratch: Vec<f64>,
    /// Lazy mode (the default): a grid of the live representatives answers exact closest-cluster queries;
    /// only a new cluster and clusters popped with a dead closest cluster are queried.
    grid: Option<RepGrid>,
}

impl<'a> Cure<'a> {
    fn new(pts: &'a [Point], c: usize, alpha: f64) -> Self {
        Cure {
            pts,
            c,
            alpha,
            cl: Vec::new(),
            live: Vec::new(),
            heap: BinaryHeap::new(),
            merges: 0,
            scratch: Vec::new(),
            grid: None,
        }
    }

    fn add_singletons(&mut self, members: impl Iterator<Item = u32>) {
        for m in members {
            let p = self.pts[m as usize];
            self.cl.push(Cl {
                members: vec![m],
                mean: p,
                reps: vec![p],
                closest: usize::MAX,
                dist: f64::INFINITY,
                alive: true,
                version: 0,
            });
        }
    }

    fn add_cluster(&mut self, members: Vec<u32>, mean: Point, reps: Vec<Point>) {
        self.cl.push(Cl { members, mean, reps, closest: usize::MAX, dist: f64::INFINITY, alive: true, version: 0 });
    }

    /// Computes every live cluster's closest cluster through the representative grid and fills the heap.
    fn init_closest(&mut self) {
        self.live = (0..self.cl.len()).filter(|&i| self.cl[i].alive).collect();
        self.heap.clear();
        let nreps: usize = self.live.iter().map(|&i| self.cl[i].reps.len()).sum();
        let mut g = RepGrid::new(self.pts, nreps);
        for &i in &self.live {
            for r in &self.cl[i].reps {
                g.insert(i as u32, *r);
            }
        }
        self.grid = Some(g);
        for a in 0..self.live.len() {
            let i = self.live[a];
            let (j, d) = self.query(i);
            self.set_closest(i, j, d);
        }
    }

    /// Exact closest live cluster of `i` (lowest id on ties) through the grid.
    fn query(&self, i: usize) -> (usize, f64) {
        let g = self.grid.as_ref().expect("grid built by init_closest");
        let mut best = (usize::MAX, f64::INFINITY);
        for r in &self.cl[i].reps {
            g.nearest_other(i as u32, r, &mut best);
        }
        best
    }

    /// The exhaustive O(m^2 c^2) start, kept as the reference of the grid queries in tests.
    #[cfg(test)]
    fn init_closest_full_scan(&mut self) {
        self.live = (0..self.cl.len()).filter(|&i| self.cl[i].alive).collect();
        self.heap.clear();
        for a in 0..self.live.len() {
            let i = self.live[a];
            for b in a + 1..self.live.len() {
                let j = self.live[b];
                let d = cl_dist(&self.cl[i], &self.cl[j]);
                if d < self.cl[i].dist {
                    self.cl[i].dist = d;
                    self.cl[i].closest = j;
                }
                if d < self.cl[j].dist {
                    self.cl[j].dist = d;
                    self.cl[j].closest = i;
                }
            }
        }
        for &i in &self.live {
            let c = &self.cl[i];
            self.heap.push(Entry { dist: c.dist, id: i, version: c.version });
        }
    }

    fn set_closest(&mut self, i: usize, j: usize, d: f64) {
        let c = &mut self.cl[i];
        c.closest = j;
        c.dist = d;
        c.version += 1;
        self.heap.push(Entry { dist: d, id: i, version: c.version });
    }

    fn rescan(&mut self, i: usize) {
        let mut best = (usize::MAX, f64::INFINITY);
        for &j in &self.live {
            if j != i {
                let d = cl_dist(&self.cl[i], &self.cl[j]);
                if d < best.1 {
                    best = (j, d);
                }
            }
        }
        self.set_closest(i, best.0, best.1);
    }

    /// Merges until `target` clusters remain (needs `init_closest` first).
    fn run(&mut self, target: usize) {
        while self.live.len() > target.max(1) {
            let Some(e) = self.heap.pop() else { break };
            let u = e.id;
            if !self.cl[u].alive || self.cl[u].version != e.version {
                continue;
            }
            let v = self.cl[u].closest;
            if self.grid.is_some() && !self.cl[v].alive {
                let (j, d) = self.query(u);
                self.set_closest(u, j, d);
                continue;
            }
            self.merge(u, v);
        }
    }

    fn merge(&mut self, u: usize, v: usize) {
        self.merges += 1;
        let (nu, nv) = (self.cl[u].members.len() as f64, self.cl[v].members.len() as f64);
        let (mu, mv) = (self.cl[u].mean, self.cl[v].mean);
        let mean = [(nu * mu[0] + nv * mv[0]) / (nu + nv), (nu * mu[1] + nv * mv[1]) / (nu + nv)];
        let mut members = std::mem::take(&mut self.cl[u].members);
        members.extend_from_slice(&self.cl[v].members);
        self.cl[v].members = Vec::new();
        let reps = self.scattered(&members, &mean);
        let mut old_reps = [Vec::new(), Vec::new()];
        for (slot, x) in [u, v].into_iter().enumerate() {
            self.cl[x].alive = false;
            old_reps[slot] = std::mem::take(&mut self.cl[x].reps);
        }
        self.live.retain(|&i| i != u && i != v);
        let w = self.cl.len();
        if let Some(g) = self.grid.as_mut() {
            for x in [u, v] {
                for r in &old_reps[usize::from(x == v)] {
                    g.remove(x as u32, r);
                }
            }
            for r in &reps {
                g.insert(w as u32, *r);
            }
            self.cl.push(Cl { members, mean, reps, closest: usize::MAX, dist: f64::INFINITY, alive: true, version: 0 });
            self.live.push(w);
            if self.live.len() > 1 {
                let (j, d) = self.query(w);
                self.set_closest(w, j, d);
            }
            return;
        }
        self.cl.push(Cl { members, mean, reps, closest: usize::MAX, dist: f64::INFINITY, alive: true, version: 0 });
        let mut best = (usize::MAX, f64::INFINITY);
        let mut rescans = Vec::new();
        for a in 0..self.live.len() {
            let x = self.live[a];
            let d = cl_dist(&self.cl[x], &self.cl[w]);
            if d < best.1 {
                best = (x, d);
            }
            let cx = &self.cl[x];
            if cx.closest == u || cx.closest == v {
                if d <= cx.dist {
                    self.set_closest(x, w, d);
                } else {
                    rescans.push(x);
                }
            } else if d < cx.dist {
                self.set_closest(x, w, d);
            }
        }
        self.live.push(w);
        for x in rescans {
            self.rescan(x);
        }
        if best.0 != usize::MAX {
            self.set_closest(w, best.0, best.1);
        }
    }

    /// Well-scattered points of `members`, shrunk toward `mean`.
    fn scattered(&mut self, members: &[u32], mean: &Point) -> Vec<Point> {
        let mut chosen: Vec<Point> = Vec::with_capacity(self.c);
        // scratch[i]: squared distance of member i to the nearest chosen point (to the mean first).
        self.scratch.clear();
        self.scratch.extend(members.iter().map(|&m| sqdist(&self.pts[m as usize], mean)));
        for _ in 0..self.c {
            let mut best = (usize::MAX, -1.0);
            for (i, &d) in self.scratch.iter().enumerate() {
                if d >= best.1 {
                    best = (i, d);
                }
            }
            let p = self.pts[members[best.0] as usize];
            if chosen.contains(&p) {
                break;
            }
            chosen.push(p);
            if chosen.len() == 1 {
                // From now on: distance to the chosen points, not to the mean.
                for (i, &m) in members.iter().enumerate() {
                    self.scratch[i] = sqdist(&self.pts[m as usize], &p);
                }
            } else {
                for (i, &m) in members.iter().enumerate() {
                    let d = sqdist(&self.pts[m as usize], &p);
                    if d < self.scratch[i] {
                        self.scratch[i] = d;
                    }
                }
            }
        }
        chosen.iter().map(|p| [p[0] + self.alpha * (mean[0] - p[0]), p[1] + self.alpha * (mean[1] - p[1])]).collect()
    }

    fn live_clusters(&self) -> impl Iterator<Item = &Cl> {
        self.live.iter().map(|&i| &self.cl[i])
    }
}

/// A uniform grid of the live representatives (owner cluster, point) over the bounding box of the working
/// points (every representative, shrunk toward a mean of member points, stays inside it).
struct RepGrid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<(u32, Point)>>,
}

impl RepGrid {
    fn new(pts: &[Point], nreps: usize) -> RepGrid {
        let (x0, y0, w, h) = crate::grid::extent(pts);
        let cell = (w * h * 2.0 / nreps.max(1) as f64).sqrt().max(w.max(h) / 2048.0).max(1e-9);
        let nx = (w / cell) as usize + 1;
        let ny = (h / cell) as usize + 1;
        RepGrid { x0, y0, cell, nx, ny, cells: vec![Vec::new(); nx * ny] }
    }

    fn coords(&self, p: &Point) -> (usize, usize) {
        let cx = ((p[0] - self.x0) / self.cell).floor().clamp(0.0, (self.nx - 1) as f64) as usize;
        let cy = ((p[1] - self.y0) / self.cell).floor().clamp(0.0, (self.ny - 1) as f64) as usize;
        (cx, cy)
    }

    fn insert(&mut self, owner: u32, p: Point) {
        let (cx, cy) = self.coords(&p);
        self.cells[cy * self.nx + cx].push((owner, p));
    }

    fn remove(&mut self, owner: u32, p: &Point) {
        let (cx, cy) = self.coords(p);
        let c = &mut self.cells[cy * self.nx + cx];
        if let Some(i) = c.iter().position(|(o, q)| *o == owner && q == p) {
            c.swap_remove(i);
        }
    }

    /// Improves `best` (owner, squared distance) with the representatives of other owners nearest to `q`.
    fn nearest_other(&self, owner: u32, q: &Point, best: &mut (usize, f64)) {
        let (gx, gy) = self.coords(q);
        let rmax = self.nx.max(self.ny);
        for r in 0..=rmax {
            crate::grid::ring_cells(self.nx, self.ny, gx, gy, r, |c| {
                for (o, p) in &self.cells[c] {
                    if *o != owner {
                        let d = sqdist(q, p);
                        if d < best.1 || (d == best.1 && (*o as usize) < best.0) {
                            *best = (*o as usize, d);
                        }
                    }
                }
            });
            let lb = r as f64 * self.cell;
            if lb * lb > best.1 {
                break;
            }
        }
    }
}

pub(crate) fn fit_cure(points: &[Point], k: usize, p: &CureParams, seed: u64) -> Result<Clustering, ClusterError> {
    let n = points.len();
    // labels[i] = cluster of point i when it was part of the hierarchy, usize::MAX otherwise.
    let mut labels = vec![usize::MAX; n];
    let (work, merges, summary): (Vec<(Point, Vec<Point>)>, usize, usize);
    match &p.sampling {
        // A sample smaller than k could not give k clusters: exact CURE on all points instead.
        Some(s) if n > s.sample_size && s.sample_size >= k => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let idx = sample(&mut rng, n, s.sample_size).into_vec();
            let sp: Vec<Point> = idx.iter().map(|&i| points[i]).collect();
            summary = sp.len();
            // The sample is already in random order: consecutive chunks are random partitions.
            let parts = s.partitions.min(sp.len() / k).max(1);
            let chunk = sp.len().div_ceil(parts);
            let mut partial: Vec<(Vec<u32>, Point, Vec<Point>)> = Vec::new();
            let mut m = 0;
            for start in (0..sp.len()).step_by(chunk) {
                let end = (start + chunk).min(sp.len());
                let mut c = Cure::new(&sp, p.representatives, p.alpha);
                c.add_singletons(start as u32..end as u32);
                c.init_closest();
                let target = (((end - start) as f64 / s.reduction) as usize).max(k);
                c.run(target);
                m += c.merges;
                partial.extend(c.live_clusters().map(|cl| (cl.members.clone(), cl.mean, cl.reps.clone())));
            }
            let mut c = Cure::new(&sp, p.representatives, p.alpha);
            for (mem, mean, reps) in partial {
                c.add_cluster(mem, mean, reps);
            }
            c.init_closest();
            c.run(k);
            merges = m + c.merges;
            for (j, cl) in c.live_clusters().enumerate() {
                for &mi in &cl.members {
                    labels[idx[mi as usize]] = j;
                }
            }
            work = c.live_clusters().map(|cl| (cl.mean, cl.reps.clone())).collect();
        }
        _ => {
            let mut c = Cure::new(points, p.representatives, p.alpha);
            c.add_singletons(0..n as u32);
            c.init_closest();
            c.run(k);
            merges = c.merges;
            summary = n;
            for (j, cl) in c.live_clusters().enumerate() {
                for &mi in &cl.members {
                    labels[mi as usize] = j;
                }
            }
            work = c.live_clusters().map(|cl| (cl.mean, cl.reps.clone())).collect();
        }
    }
    // Points outside the sample go to the cluster of their nearest representative.
    let reps: Vec<(usize, Point)> =
        work.iter().enumerate().flat_map(|(j, (_, r))| r.iter().map(move |q| (j, *q))).collect();
    for (x, l) in points.iter().zip(labels.iter_mut()) {
        if *l == usize::MAX {
            let mut best = (0, f64::INFINITY);
            for (j, r) in &reps {
                let d = sqdist(x, r);
                if d < best.1 {
                    best = (*j, d);
                }
            }
            *l = best.0;
        }
    }
    let fallback: Vec<Point> = work.iter().map(|(m, _)| *m).collect();
    Ok(clustering_from_labels(points, labels, &fallback, merges, true, Init::None, Some(summary)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memberships(c: &Cure<'_>, n: usize) -> Vec<usize> {
        let mut l = vec![0; n];
        for (j, cl) in c.live_clusters().enumerate() {
            for &m in &cl.members {
                l[m as usize] = j;
            }
        }
        l
    }

    /// The grid-driven lazy merging and the exhaustive eager merging give the same hierarchy (float points:
    /// no ties), down to every k.
    #[test]
    fn lazy_grid_merging_equals_full_scan_merging() {
        use rand::{Rng, SeedableRng};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for trial in 0..4 {
            let n = 150 + 120 * trial;
            let pts: Vec<Point> = (0..n)
                .map(|i| {
                    let c = [[60.0, 80.0], [220.0, 150.0], [150.0, 40.0]][i % 3];
                    [c[0] + r.gen_range(-35.0..35.0f64), c[1] + r.gen_range(-30.0..30.0f64)]
                })
                .collect();
            for k in [1, 2, 3, 6, 20] {
                let mut a = Cure::new(&pts, 5, 0.5);
                a.add_singletons(0..n as u32);
                a.init_closest();
                a.run(k);
                let mut b = Cure::new(&pts, 5, 0.5);
                b.add_singletons(0..n as u32);
                b.init_closest_full_scan();
                b.run(k);
                let (la, lb) = (memberships(&a, n), memberships(&b, n));
                assert_eq!(crate::adjusted_rand_index(&la, &lb).unwrap(), 1.0, "trial {trial} k {k}");
                assert_eq!(a.live.len(), k.max(1));
            }
        }
    }

    #[test]
    fn exact_cure_separates_two_far_blobs_and_keeps_c_representatives() {
        let mut pts = Vec::new();
        for i in 0..30 {
            pts.push([10.0 + (i % 6) as f64, 10.0 + (i / 6) as f64]);
            pts.push([200.0 + (i % 5) as f64, 100.0 + (i / 5) as f64]);
        }
        let mut c = Cure::new(&pts, 4, 0.5);
        c.add_singletons(0..pts.len() as u32);
        c.init_closest();
        c.run(2);
        let cl: Vec<&Cl> = c.live_clusters().collect();
        assert_eq!(cl.len(), 2);
        for x in cl {
            assert_eq!(x.members.len(), 30);
            assert_eq!(x.reps.len(), 4);
        }
        assert_eq!(c.merges, 58);
    }
}
