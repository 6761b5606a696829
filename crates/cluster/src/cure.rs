//! CURE (Guha, Rastogi, Shim 1998).
//!
//! Every point starts as a cluster; the two clusters whose representatives are closest are merged until k
//! remain. A merged cluster's mean is the size-weighted mean; its `c` representatives are chosen among its
//! points as well-scattered points (the first farthest from the mean, each next one farthest from the ones
//! chosen; the last on ties, as pyclustering) and shrunk toward the mean: `r = p + alpha (mean - p)`.
//!
//! The closest pair is found with a binary heap of (distance to closest cluster, cluster) entries with lazy
//! invalidation; after a merge, every live cluster's distance to the new one is computed once, and only the
//! clusters whose closest cluster was merged away and is now farther than the new cluster are rescanned
//! (the paper's update rule).
//!
//! Large windows (more than `sampling.sample_size` points): a seeded random sample of `sample_size` points is
//! split into `partitions` random partitions; each partition of m points is first clustered down to
//! `max(k, m / reduction)` clusters, then all partial clusters are merged down to k; finally every point of
//! the window takes the cluster of its nearest representative (the paper's sections 4.1-4.3, without the
//! outlier elimination).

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

    /// Computes every live cluster's closest cluster (O(m^2 c^2)) and fills the heap.
    fn init_closest(&mut self) {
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
        for x in [u, v] {
            self.cl[x].alive = false;
            self.cl[x].reps = Vec::new();
        }
        self.live.retain(|&i| i != u && i != v);
        let w = self.cl.len();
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

pub(crate) fn fit_cure(points: &[Point], k: usize, p: &CureParams, seed: u64) -> Result<Clustering, ClusterError> {
    let n = points.len();
    // labels[i] = cluster of point i when it was part of the hierarchy, usize::MAX otherwise.
    let mut labels = vec![usize::MAX; n];
    let (work, merges, summary): (Vec<(Point, Vec<Point>)>, usize, usize);
    match &p.sampling {
        Some(s) if n > s.sample_size => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let idx = sample(&mut rng, n, s.sample_size).into_vec();
            if idx.len() < k {
                return Err(ClusterError::CureSampleTooSmall { sample: idx.len(), k });
            }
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
