//! BIRCH (Zhang, Ramakrishnan, Livny 1996) with scikit-learn's rules.
//!
//! A CF-tree of clustering features (N, linear sum LS, scalar square sum SS) is built one point at a time:
//! - in every node the point descends to the subcluster whose centroid is closest (argmin of
//!   `|c|^2 - 2 c.x`, first on ties, as scikit-learn);
//! - at a leaf it joins that subcluster if the merged radius `sqrt(SS/N - |LS/N|^2)` stays `<= threshold`,
//!   else it becomes a new subcluster;
//! - a node holding `branching_factor + 1` subclusters is split: the farthest pair of its subcluster
//!   centroids seeds two nodes, every other subcluster goes to the closer seed (the first on ties);
//!   the parent entry is replaced by the two new entries; a split root grows the tree by one level.
//!
//! Global step: cold, Ward agglomerative clustering of the leaf subcluster centroids (unweighted, as
//! scikit-learn's default `AgglomerativeClustering`); warm, Lloyd k-means on the leaf subcluster centroids
//! weighted by their N, started from the warm centroids. Every point then takes the label of its nearest
//! leaf subcluster centroid (scikit-learn's `predict`; the lowest index on exact ties, where scikit-learn's
//! `|c|^2 - 2 c.x` argmin may round either way); the returned centroids are the means of the points.
//!
//! When the threshold leaves fewer leaf subclusters than k (scikit-learn warns and returns fewer clusters),
//! the distinct points of the window, weighted by their multiplicity, are used as the subclusters instead;
//! `Diagnostics::summary_size` then reports their number.

use crate::grid::Grid;
use crate::hier::agglomerate;
use crate::kmeans::lloyd;
use crate::{BirchParams, ClusterError, Clustering, Init, Linkage, Point, clustering_from_labels};

#[derive(Debug, Clone, Copy)]
struct Cf {
    n: f64,
    ls: Point,
    ss: f64,
    centroid: Point,
    sq_norm: f64,
    child: Option<u32>,
}

impl Cf {
    fn of_point(p: &Point) -> Cf {
        let ss = p[0] * p[0] + p[1] * p[1];
        Cf { n: 1.0, ls: *p, ss, centroid: *p, sq_norm: ss, child: None }
    }

    fn empty() -> Cf {
        Cf { n: 0.0, ls: [0.0, 0.0], ss: 0.0, centroid: [0.0, 0.0], sq_norm: 0.0, child: None }
    }

    fn update(&mut self, o: &Cf) {
        self.n += o.n;
        self.ls[0] += o.ls[0];
        self.ls[1] += o.ls[1];
        self.ss += o.ss;
        self.centroid = [self.ls[0] / self.n, self.ls[1] / self.n];
        self.sq_norm = self.centroid[0] * self.centroid[0] + self.centroid[1] * self.centroid[1];
    }

    /// scikit-learn's `merge_subcluster`: merge if the new squared radius is `<= threshold^2`.
    fn try_merge(&mut self, o: &Cf, t2: f64) -> bool {
        let n = self.n + o.n;
        let ls = [self.ls[0] + o.ls[0], self.ls[1] + o.ls[1]];
        let ss = self.ss + o.ss;
        let inv = 1.0 / n;
        let c = [inv * ls[0], inv * ls[1]];
        let sq_norm = c[0] * c[0] + c[1] * c[1];
        let sq_radius = ss / n - sq_norm;
        if sq_radius <= t2 {
            *self = Cf { n, ls, ss, centroid: c, sq_norm, child: self.child };
            true
        } else {
            false
        }
    }
}

struct Node {
    subs: Vec<Cf>,
    leaf: bool,
}

/// A CF-tree.
pub(crate) struct CfTree {
    nodes: Vec<Node>,
    root: u32,
    t2: f64,
    bf: usize,
}

impl CfTree {
    pub(crate) fn new(p: &BirchParams) -> CfTree {
        CfTree {
            nodes: vec![Node { subs: Vec::with_capacity(p.branching_factor + 1), leaf: true }],
            root: 0,
            t2: p.threshold * p.threshold,
            bf: p.branching_factor,
        }
    }

    pub(crate) fn insert_point(&mut self, p: &Point) {
        let cf = Cf::of_point(p);
        if self.insert(self.root, &cf) {
            let (a, b) = self.split(self.root);
            let mut subs = Vec::with_capacity(self.bf + 1);
            subs.push(a);
            subs.push(b);
            self.nodes.push(Node { subs, leaf: false });
            self.root = (self.nodes.len() - 1) as u32;
        }
    }

    /// Inserts into `node`; returns whether `node` now needs a split.
    fn insert(&mut self, node: u32, cf: &Cf) -> bool {
        let subs = &self.nodes[node as usize].subs;
        if subs.is_empty() {
            self.nodes[node as usize].subs.push(*cf);
            return false;
        }
        let mut closest = 0;
        let mut best = f64::INFINITY;
        for (i, s) in subs.iter().enumerate() {
            let d = s.sq_norm - 2.0 * (s.centroid[0] * cf.centroid[0] + s.centroid[1] * cf.centroid[1]);
            if d < best {
                best = d;
                closest = i;
            }
        }
        if let Some(child) = subs[closest].child {
            if !self.insert(child, cf) {
                self.nodes[node as usize].subs[closest].update(cf);
                return false;
            }
            let (a, b) = self.split(child);
            let subs = &mut self.nodes[node as usize].subs;
            subs[closest] = a;
            subs.push(b);
            return subs.len() > self.bf;
        }
        let leaf = &mut self.nodes[node as usize];
        if leaf.subs[closest].try_merge(cf, self.t2) {
            return false;
        }
        leaf.subs.push(*cf);
        leaf.subs.len() > self.bf
    }

    /// Splits `node` into itself and a new node; returns the two parent entries.
    fn split(&mut self, node: u32) -> (Cf, Cf) {
        let subs = std::mem::take(&mut self.nodes[node as usize].subs);
        let leaf = self.nodes[node as usize].leaf;
        let m = subs.len();
        // Farthest pair (first maximum in row-major order), squared distances as scikit-learn.
        let d = |i: usize, j: usize| {
            let a = &subs[i];
            let b = &subs[j];
            (a.sq_norm + b.sq_norm - 2.0 * (a.centroid[0] * b.centroid[0] + a.centroid[1] * b.centroid[1])).max(0.0)
        };
        let (mut fi, mut fj, mut best) = (0, 0, f64::NEG_INFINITY);
        for i in 0..m {
            for j in 0..m {
                let v = if i == j { 0.0 } else { d(i, j) };
                if v > best {
                    best = v;
                    fi = i;
                    fj = j;
                }
            }
        }
        let mut s1 = Vec::with_capacity(self.bf + 1);
        let mut s2 = Vec::with_capacity(self.bf + 1);
        let mut cf1 = Cf::empty();
        let mut cf2 = Cf::empty();
        for (i, s) in subs.iter().enumerate() {
            let d1 = if i == fi { 0.0 } else { d(fi, i) };
            let d2 = if i == fj { 0.0 } else { d(fj, i) };
            if i == fi || d1 < d2 {
                s1.push(*s);
                cf1.update(s);
            } else {
                s2.push(*s);
                cf2.update(s);
            }
        }
        self.nodes[node as usize].subs = s1;
        self.nodes.push(Node { subs: s2, leaf });
        cf1.child = Some(node);
        cf2.child = Some((self.nodes.len() - 1) as u32);
        (cf1, cf2)
    }

    /// Leaf subclusters (centroid, N), depth first.
    pub(crate) fn leaves(&self) -> (Vec<Point>, Vec<f64>) {
        let mut c = Vec::new();
        let mut w = Vec::new();
        let mut stack = vec![self.root];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if node.leaf {
                for s in &node.subs {
                    c.push(s.centroid);
                    w.push(s.n);
                }
            } else {
                for s in node.subs.iter().rev() {
                    if let Some(ch) = s.child {
                        stack.push(ch);
                    }
                }
            }
        }
        (c, w)
    }
}

/// The leaf subclusters (centroid, number of points) of the CF-tree that BIRCH builds on `points`, in the
/// tree's depth-first order (scikit-learn's `subcluster_centers_` as a set).
pub fn birch_leaf_subclusters(points: &[Point], params: &BirchParams) -> Result<Vec<(Point, usize)>, ClusterError> {
    let mut p = crate::ClusterParams::new(crate::Algorithm::Birch);
    p.birch = params.clone();
    p.check()?;
    crate::validate_input(points, 1, None)?;
    let mut tree = CfTree::new(params);
    for q in points {
        tree.insert_point(q);
    }
    let (c, w) = tree.leaves();
    Ok(c.into_iter().zip(w).map(|(c, w)| (c, w as usize)).collect())
}

/// The distinct points (sorted by x, then y) and how often each occurs.
fn distinct_points(points: &[Point]) -> (Vec<Point>, Vec<f64>) {
    let mut sorted = points.to_vec();
    sorted.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut subs: Vec<Point> = Vec::new();
    let mut weights: Vec<f64> = Vec::new();
    for q in sorted {
        match (subs.last(), weights.last_mut()) {
            (Some(last), Some(w)) if *last == q => *w += 1.0,
            _ => {
                subs.push(q);
                weights.push(1.0);
            }
        }
    }
    (subs, weights)
}

pub(crate) fn fit_birch(
    points: &[Point],
    k: usize,
    warm: Option<&[Point]>,
    p: &BirchParams,
) -> Result<Clustering, ClusterError> {
    let mut tree = CfTree::new(p);
    for q in points {
        tree.insert_point(q);
    }
    let (mut subs, mut weights) = tree.leaves();
    if subs.len() < k {
        // The threshold merged the window into fewer than k subclusters: the distinct points themselves
        // (with their multiplicities) are the subclusters. validate_input guarantees at least k of them.
        (subs, weights) = distinct_points(points);
    }
    let (sub_labels, iterations, converged, init, fallback) = match warm {
        Some(w) => {
            let mut cents = w.to_vec();
            let mut labels = Vec::with_capacity(subs.len());
            let (it, conv, _) = lloyd(&subs, Some(&weights), &mut cents, &mut labels, 300);
            (labels, it, conv, Init::Warm, cents)
        }
        None => {
            let labels = agglomerate(&subs, k, Linkage::Ward);
            let mut cents = Vec::with_capacity(k);
            crate::means_of_labels(&subs, &labels, &vec![[0.0, 0.0]; k], &mut cents);
            (labels, subs.len() - k, true, Init::Agglomerative, cents)
        }
    };
    // scikit-learn's predict: the label of the nearest subcluster centroid (exact, through a grid).
    let grid = Grid::new(&subs, 2.0);
    let labels: Vec<usize> = points.iter().map(|x| sub_labels[grid.nearest(&subs, x)]).collect();
    Ok(clustering_from_labels(points, labels, &fallback, iterations, converged, init, Some(subs.len())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_tree(t: &CfTree, node: u32) -> (f64, Point, f64) {
        let nd = &t.nodes[node as usize];
        assert!(!nd.subs.is_empty() && nd.subs.len() <= t.bf, "node size {}", nd.subs.len());
        let mut tot = (0.0, [0.0, 0.0], 0.0);
        for s in &nd.subs {
            if let Some(ch) = s.child {
                assert!(!nd.leaf);
                let (n, ls, ss) = check_tree(t, ch);
                assert!(
                    (n - s.n).abs() < 1e-9 && (ls[0] - s.ls[0]).abs() < 1e-6 && (ss - s.ss).abs() < 1e-3 * ss.max(1.0)
                );
            } else {
                assert!(nd.leaf);
                let r2 = s.ss / s.n - s.sq_norm;
                assert!(r2 <= t.t2 + 1e-9, "leaf radius^2 {r2} > threshold^2 {}", t.t2);
            }
            tot.0 += s.n;
            tot.1[0] += s.ls[0];
            tot.1[1] += s.ls[1];
            tot.2 += s.ss;
        }
        tot
    }

    #[test]
    fn cf_tree_invariants_hold() {
        use rand::{Rng, SeedableRng};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<Point> = (0..3000).map(|_| [r.gen_range(0.0..346.0), r.gen_range(0.0..260.0)]).collect();
        let p = BirchParams { threshold: 3.0, branching_factor: 7 };
        let mut t = CfTree::new(&p);
        for q in &pts {
            t.insert_point(q);
        }
        let (n, ls, _) = check_tree(&t, t.root);
        assert_eq!(n, 3000.0);
        let sx: f64 = pts.iter().map(|p| p[0]).sum();
        assert!((ls[0] - sx).abs() < 1e-6);
        assert!(!t.nodes[t.root as usize].leaf, "3000 points with bf 7 must grow the tree");
        let (subs, w) = t.leaves();
        assert_eq!(w.iter().sum::<f64>(), 3000.0);
        assert!(subs.len() > 7);
    }
}
