//! Integer-lattice fast paths: occupancy bitsets (one bit per pixel, rows of `u64` words) with
//! global ranks, so that the pixels in a row segment are counted with `popcount` and their
//! indices (in row-major order) read off without any per-pixel map.

use crate::dbscan::{Clustering, NOISE};

/// Row-major occupancy bitset over the bounding box of a point set, padded by `pad` empty pixels
/// on every side so that segment queries never leave it.
pub(crate) struct Bitset {
    pub words: Vec<u64>,
    pub wpr: usize,
    pub x0: i64,
    pub y0: i64,
    pub pad: i64,
    pub rows: usize,
}

impl Bitset {
    /// `None` when the box is too large for the number of points (the caller falls back).
    pub fn new(points: &[[u16; 2]], pad: i64, max_words: usize) -> Option<Self> {
        let (mut x0, mut y0, mut x1, mut y1) = (u16::MAX, u16::MAX, 0u16, 0u16);
        for p in points {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let width = (x1 - x0) as usize + 1 + 2 * pad as usize;
        let rows = (y1 - y0) as usize + 1 + 2 * pad as usize;
        let wpr = width.div_ceil(64) + 1;
        if wpr.checked_mul(rows)? > max_words {
            return None;
        }
        Some(Self { words: vec![0; wpr * rows], wpr, x0: x0 as i64, y0: y0 as i64, pad, rows })
    }

    #[inline]
    pub fn coords(&self, p: &[u16; 2]) -> (usize, usize) {
        ((p[0] as i64 - self.x0 + self.pad) as usize, (p[1] as i64 - self.y0 + self.pad) as usize)
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize) {
        self.words[y * self.wpr + x / 64] |= 1u64 << (x % 64);
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> bool {
        self.words[y * self.wpr + x / 64] >> (x % 64) & 1 == 1
    }

    /// Number of set bits in row `y`, columns `lo..=hi`.
    #[inline]
    pub fn count(&self, y: usize, lo: usize, hi: usize) -> u32 {
        let row = &self.words[y * self.wpr..(y + 1) * self.wpr];
        let (wl, wh) = (lo / 64, hi / 64);
        let ml = !0u64 << (lo % 64);
        let mh = !0u64 >> (63 - hi % 64);
        if wl == wh {
            return (row[wl] & ml & mh).count_ones();
        }
        let mut c = (row[wl] & ml).count_ones() + (row[wh] & mh).count_ones();
        for w in &row[wl + 1..wh] {
            c += w.count_ones();
        }
        c
    }

    /// Calls `f(x)` for every set bit in row `y`, columns `lo..=hi`, in increasing `x`.
    #[inline]
    pub fn for_each(&self, y: usize, lo: usize, hi: usize, mut f: impl FnMut(usize)) {
        let row = &self.words[y * self.wpr..(y + 1) * self.wpr];
        let (wl, wh) = (lo / 64, hi / 64);
        for (wi, &word) in row.iter().enumerate().take(wh + 1).skip(wl) {
            let mut m = word;
            if wi == wl {
                m &= !0u64 << (lo % 64);
            }
            if wi == wh {
                m &= !0u64 >> (63 - hi % 64);
            }
            while m != 0 {
                let b = m.trailing_zeros() as usize;
                f(wi * 64 + b);
                m &= m - 1;
            }
        }
    }
}

/// Global rank (number of set bits before each word), so that the row-major index of a set pixel
/// is `rank[word] + popcount(bits below it in the word)`.
pub(crate) struct Ranked {
    pub bits: Bitset,
    rank: Vec<u32>,
}

impl Ranked {
    pub fn new(bits: Bitset) -> Self {
        let mut rank = Vec::with_capacity(bits.words.len());
        let mut acc = 0u32;
        for w in &bits.words {
            rank.push(acc);
            acc += w.count_ones();
        }
        Self { bits, rank }
    }

    #[inline]
    pub fn index(&self, x: usize, y: usize) -> usize {
        let w = y * self.bits.wpr + x / 64;
        let below = self.bits.words[w] & ((1u64 << (x % 64)) - 1);
        self.rank[w] as usize + below.count_ones() as usize
    }
}

/// Largest `dx >= 0` with `dx^2 + dy^2 <= t2`, for `dy = 0..=r` (`t2` from `eps_sq_bound`).
pub(crate) fn half_widths(t2: f64, r: i64) -> Vec<usize> {
    let lim = t2.floor() as i64;
    (0..=r)
        .map(|dy| {
            let mut dx = 0i64;
            while (dx + 1) * (dx + 1) + dy * dy <= lim {
                dx += 1;
            }
            dx as usize
        })
        .collect()
}

struct UnionFind(Vec<u32>);

impl UnionFind {
    #[inline]
    fn find(&mut self, mut a: u32) -> u32 {
        while self.0[a as usize] != a {
            let p = self.0[self.0[a as usize] as usize];
            self.0[a as usize] = p;
            a = p;
        }
        a
    }
    #[inline]
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Exact DBSCAN on distinct integer pixels (same semantics as `dbscan`); `None` when the points
/// are not distinct, eps is too large for the row-span method, or the bounding box is too sparse.
pub(crate) fn dbscan_lattice(pixels: &[[u16; 2]], t2: f64, min_pts: usize) -> Option<Clustering> {
    let n = pixels.len();
    let r = t2.sqrt().floor() as i64;
    if r > 64 {
        return None;
    }
    let max_words = 32 * n + (1 << 16);
    let mut occ = Bitset::new(pixels, r.max(1), max_words)?;
    // sorted (row-major) position of each input point, detecting duplicates
    let coords: Vec<(usize, usize)> = pixels.iter().map(|p| occ.coords(p)).collect();
    for &(x, y) in &coords {
        if occ.get(x, y) {
            return None;
        }
        occ.set(x, y);
    }
    let occ = Ranked::new(occ);
    let mut sorted = vec![(0usize, 0usize); n];
    let mut orig = vec![0u32; n];
    let mut pos = vec![0u32; n];
    for (i, &(x, y)) in coords.iter().enumerate() {
        let s = occ.index(x, y);
        sorted[s] = (x, y);
        orig[s] = i as u32;
        pos[i] = s as u32;
    }
    let hw = half_widths(t2, r);
    let r = r as usize;
    // 1. core flags by popcount over the disk's row spans, with early exit
    let mut core_bits = occ.bits.shape();
    core_bits.words = vec![0; occ.bits.words.len()];
    let mut core = vec![false; n];
    let need = min_pts as u32;
    for (s, &(x, y)) in sorted.iter().enumerate() {
        let mut c = occ.bits.count(y, x - hw[0], x + hw[0]);
        let mut dy = 1;
        while c < need && dy <= r {
            let w = hw[dy];
            c += occ.bits.count(y - dy, x - w, x + w) + occ.bits.count(y + dy, x - w, x + w);
            dy += 1;
        }
        if c >= need {
            core[s] = true;
            core_bits.set(x, y);
        }
    }
    // 2. union each core point with the core points before it in raster order
    let mut uf = UnionFind((0..n as u32).collect());
    for (s, &(x, y)) in sorted.iter().enumerate() {
        if !core[s] {
            continue;
        }
        for dy in (1..=r).rev() {
            let w = hw[dy];
            core_bits.for_each(y - dy, x - w, x + w, |qx| {
                let q = occ.index(qx, y - dy) as u32;
                uf.union(s as u32, q);
            });
        }
        if hw[0] > 0 {
            core_bits.for_each(y, x - hw[0], x - 1, |qx| {
                let q = occ.index(qx, y) as u32;
                uf.union(s as u32, q);
            });
        }
    }
    // 3. cluster numbers in order of the lowest input index
    let mut id = vec![NOISE; n];
    let mut next = 0u32;
    let mut labels = vec![NOISE; n];
    let mut core_out = vec![false; n];
    for i in 0..n {
        let s = pos[i] as usize;
        if core[s] {
            let root = uf.find(s as u32) as usize;
            if id[root] == NOISE {
                id[root] = next;
                next += 1;
            }
            labels[i] = id[root];
            core_out[i] = true;
        }
    }
    // 4. border points: the lowest cluster number among core neighbours
    for (s, &(x, y)) in sorted.iter().enumerate() {
        if core[s] {
            continue;
        }
        let mut best = NOISE;
        for dy in 0..=2 * r {
            let yy = y + dy - r;
            let w = hw[dy.abs_diff(r)];
            core_bits.for_each(yy, x - w, x + w, |qx| {
                let q = occ.index(qx, yy);
                let l = labels[orig[q] as usize];
                best = best.min(l);
            });
        }
        labels[orig[s] as usize] = best;
    }
    Some(Clustering { labels, core: core_out, n_clusters: next as usize })
}

impl Bitset {
    /// An empty bitset of the same shape.
    fn shape(&self) -> Bitset {
        Bitset { words: Vec::new(), wpr: self.wpr, x0: self.x0, y0: self.y0, pad: self.pad, rows: self.rows }
    }
}

/// Sorted distances to the `k` nearest pixels (self included) of every distinct pixel, flattened;
/// `false` (and nothing written) when the pixels are not distinct.
///
/// Dense points are served by walking the `walk` nearest integer offsets (sorted by distance) in
/// a padded occupancy image: the first `k` occupied ones are the `k` nearest. The others search
/// square rings of cells (side `C` pixels, points bucketed per cell): once the `k`-th candidate
/// distance is at most `r * C` after ring `r`, no point of a farther ring can be nearer (it is at
/// least `r * C + 1` away along one axis).
pub(crate) fn knn_lattice(pixels: &[[u16; 2]], k: usize, walk: &[(i32, i32, i64)], out: &mut Vec<f64>) -> bool {
    let n = pixels.len();
    let (mut x0, mut y0, mut x1, mut y1) = (u16::MAX, u16::MAX, 0u16, 0u16);
    for p in pixels {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let bw = (x1 - x0) as usize + 1;
    let bh = (y1 - y0) as usize + 1;
    // the walk's padded byte image, also the duplicate check
    let pad = walk.iter().map(|o| o.0.abs().max(o.1.abs())).max().unwrap_or(0) as usize;
    let (iw, ih) = (bw + 2 * pad, bh + 2 * pad);
    let use_walk = !walk.is_empty() && iw * ih <= 64 * n + (1 << 20);
    let mut img = if use_walk { vec![false; iw * ih] } else { Vec::new() };
    // cells of side c (a power of two, at least 8) with at most about 4n + 4096 cells
    let mut c = 8usize;
    while bw.div_ceil(c) * bh.div_ceil(c) > 4 * n + 4096 {
        c *= 2;
    }
    let (ncx, ncy) = (bw.div_ceil(c), bh.div_ceil(c));
    let mut start = vec![0u32; ncx * ncy + 1];
    let local: Vec<(i32, i32)> = pixels.iter().map(|p| ((p[0] - x0) as i32, (p[1] - y0) as i32)).collect();
    let cell = |q: (i32, i32)| (q.1 as usize / c) * ncx + q.0 as usize / c;
    for &q in &local {
        start[cell(q) + 1] += 1;
    }
    for i in 0..ncx * ncy {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut bucket = vec![(0i32, 0i32); n];
    for &q in &local {
        let ci = cell(q);
        bucket[fill[ci] as usize] = q;
        fill[ci] += 1;
    }
    if use_walk {
        for &(x, y) in &local {
            let i = (y as usize + pad) * iw + x as usize + pad;
            if img[i] {
                return false;
            }
            img[i] = true;
        }
    } else {
        let mut seen = local.clone();
        seen.sort_unstable();
        if seen.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
    }
    let lin: Vec<isize> = walk.iter().map(|&(dx, dy, _)| dy as isize * iw as isize + dx as isize).collect();
    let max_ring = ncx.max(ncy) as i64;
    let mut cand: Vec<i64> = Vec::new();
    'points: for &(x, y) in &local {
        let before = out.len();
        // dense neighbourhood (own cell at least a quarter full): walk; else search cells
        let own = cell((x, y));
        let dense = (start[own + 1] - start[own]) as usize * 4 >= c * c;
        if use_walk && dense {
            let b = ((y as usize + pad) * iw + x as usize + pad) as isize;
            for (j, &o) in lin.iter().enumerate() {
                if img[(b + o) as usize] {
                    out.push((walk[j].2 as f64).sqrt());
                    if out.len() - before == k {
                        continue 'points;
                    }
                }
            }
            out.truncate(before);
        }
        cand.clear();
        let (cx, cy) = ((x as usize / c) as i64, (y as usize / c) as i64);
        let mut r = 0i64;
        loop {
            let ylo = (cy - r).max(0);
            let yhi = (cy + r).min(ncy as i64 - 1);
            for gy in ylo..=yhi {
                let edge_row = gy == cy - r || gy == cy + r;
                let step = if edge_row { 1 } else { 2 * r.max(1) };
                let mut gx = cx - r;
                while gx <= cx + r {
                    if gx >= 0 && gx < ncx as i64 {
                        let ci = gy as usize * ncx + gx as usize;
                        for &(qx, qy) in &bucket[start[ci] as usize..start[ci + 1] as usize] {
                            let (dx, dy) = ((qx - x) as i64, (qy - y) as i64);
                            cand.push(dx * dx + dy * dy);
                        }
                    }
                    gx += step;
                }
            }
            if cand.len() >= k {
                let reach = r * c as i64;
                let r2 = reach * reach;
                if r > max_ring || cand.iter().filter(|&&d| d <= r2).count() >= k {
                    break;
                }
            }
            r += 1;
        }
        cand.select_nth_unstable(k - 1);
        let first = &mut cand[..k];
        first.sort_unstable();
        out.extend(first.iter().map(|&d2| (d2 as f64).sqrt()));
    }
    true
}
