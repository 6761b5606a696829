//! Integer-lattice fast paths: occupancy bitsets (one bit per pixel, rows of `u64` words) with
//! global ranks, so that the pixels in a row segment are counted with `popcount` and their
//! indices (in row-major order) read off without any per-pixel map.

use crate::dbscan::{Clustering, NOISE};

/// `(x_min, y_min, x_max, y_max)` of non-empty pixels.
pub(crate) fn bounding_box(pixels: &[[u16; 2]]) -> (u16, u16, u16, u16) {
    let (mut x0, mut y0, mut x1, mut y1) = (u16::MAX, u16::MAX, 0u16, 0u16);
    for p in pixels {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    (x0, y0, x1, y1)
}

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
        let (x0, y0, x1, y1) = bounding_box(points);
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

    /// Row `y`, columns `lo..=hi` (fewer than 64) as one word, bit `j` = column `lo + j` (read
    /// across a word boundary; every row has a spare last word).
    #[inline(always)]
    fn short_span(&self, y: usize, lo: usize, hi: usize) -> u64 {
        let i = y * self.wpr + lo / 64;
        let two = self.words[i] as u128 | (self.words.get(i + 1).copied().unwrap_or(0) as u128) << 64;
        (two >> (lo % 64)) as u64 & (u64::MAX >> (63 - (hi - lo)))
    }

    /// Number of set bits in row `y`, columns `lo..=hi`.
    #[inline]
    pub fn count(&self, y: usize, lo: usize, hi: usize) -> u32 {
        if hi - lo < 64 {
            return self.short_span(y, lo, hi).count_ones();
        }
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

    /// Calls `f(x)` for set bits of row `y`, columns `lo..=hi`, in increasing `x`: every one, or
    /// with `run_starts` only the first bit of every run of consecutive set bits (a run cut by
    /// `lo` starts at its first bit inside).
    #[inline(always)]
    pub fn for_each_in(&self, y: usize, lo: usize, hi: usize, run_starts: bool, mut f: impl FnMut(usize)) {
        if hi - lo < 64 {
            let m = self.short_span(y, lo, hi);
            let mut bits = if run_starts { m & !(m << 1) } else { m };
            while bits != 0 {
                f(lo + bits.trailing_zeros() as usize);
                bits &= bits - 1;
            }
            return;
        }
        let row = y * self.wpr;
        let (wl, wh) = (lo / 64, hi / 64);
        let mut carry = 0u64;
        for wi in wl..=wh {
            let mut m = self.words[row + wi];
            if wi == wl {
                m &= !0u64 << (lo % 64);
            }
            if wi == wh {
                m &= !0u64 >> (63 - hi % 64);
            }
            let mut bits = if run_starts { m & !((m << 1) | carry) } else { m };
            carry = m >> 63;
            while bits != 0 {
                f(wi * 64 + bits.trailing_zeros() as usize);
                bits &= bits - 1;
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
    /// Joins the set of root `ra` with the set of `b`; returns the merged set's root (the lower
    /// index, so a root is always its set's first point).
    #[inline]
    fn union_root(&mut self, ra: u32, b: u32) -> u32 {
        let rb = self.find(b);
        if ra == rb {
            return ra;
        }
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.0[hi as usize] = lo;
        lo
    }
}

/// Exact DBSCAN on distinct integer pixels (same semantics as `dbscan`); `None` when the points
/// are not distinct, eps is too large for the row-span method, or the bounding box is too sparse.
///
/// `near`: optionally each pixel's sorted distances to its `k` nearest pixels (self included),
/// flattened in input order (`near.0[i * k .. (i + 1) * k]`, `near.1 = k`), as the elbow computed
/// them. With `min_pts <= k` the core test reads the `min_pts`-th distance instead of counting
/// (at least `min_pts` pixels within eps exactly when it is within eps), and a non-core pixel
/// whose nearest other pixel is beyond eps is noise without a search.
pub(crate) fn dbscan_lattice(
    pixels: &[[u16; 2]],
    t2: f64,
    min_pts: usize,
    near: Option<(&[f64], usize)>,
) -> Option<Clustering> {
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
    let lim = t2.floor() as i64;
    // squared distance of pixel i's j-th nearest (exact: the distances are square roots of
    // integers, so squaring and rounding to nearest gives the integer back)
    let near = near.filter(|(d, k)| *k >= 1 && d.len() == n * k);
    let near_d2 = |i: usize, j: usize| near.map(|(d, k)| (d[i * k + j] * d[i * k + j] + 0.5) as i64);
    for (s, &(x, y)) in sorted.iter().enumerate() {
        if let Some((_, k)) = near
            && min_pts >= 1
            && min_pts <= k
        {
            if near_d2(orig[s] as usize, min_pts - 1).is_some_and(|d2| d2 <= lim) {
                core[s] = true;
                core_bits.set(x, y);
            }
            continue;
        }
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
    // 2. union each core point with the core points before it in raster order. With eps >= 1,
    // horizontally adjacent core points are joined when the right one is visited, so every run
    // of adjacent core points in an earlier row (or earlier in this row) is already one set when
    // a later point reaches it: joining the first point of each run within reach is enough.
    let mut uf = UnionFind((0..n as u32).collect());
    let runs = hw[0] > 0;
    for (s, &(x, y)) in sorted.iter().enumerate() {
        if !core[s] {
            continue;
        }
        // nothing has joined s yet (joins only look back): it is its own root until it joins
        let mut root = s as u32;
        if runs && core_bits.get(x - 1, y) {
            // the core point just left of s is within eps and has joined everything in its own
            // half-disk; s's half-disk adds only the last column of each earlier row
            root = uf.union_root(root, occ.index(x - 1, y) as u32);
            for (dy, &w) in hw.iter().enumerate().skip(1) {
                let qx = x + w;
                if core_bits.get(qx, y - dy) {
                    root = uf.union_root(root, occ.index(qx, y - dy) as u32);
                }
            }
            continue;
        }
        for dy in (1..=r).rev() {
            let w = hw[dy];
            core_bits.for_each_in(y - dy, x - w, x + w, runs, |qx| {
                root = uf.union_root(root, occ.index(qx, y - dy) as u32);
            });
        }
        if runs {
            core_bits.for_each_in(y, x - hw[0], x - 1, true, |qx| {
                root = uf.union_root(root, occ.index(qx, y) as u32);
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
        if near.is_some_and(|(_, k)| k >= 2) && near_d2(orig[s] as usize, 1).is_some_and(|d2| d2 > lim) {
            // no other pixel within eps: noise (labels[] starts as NOISE)
            continue;
        }
        // (a run of adjacent core points is one cluster: its first point within reach suffices)
        let mut best = NOISE;
        for dy in 0..=2 * r {
            let yy = y + dy - r;
            let w = hw[dy.abs_diff(r)];
            core_bits.for_each_in(yy, x - w, x + w, runs, |qx| {
                let q = occ.index(qx, yy);
                best = best.min(labels[orig[q] as usize]);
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

/// Squared radius of the offset walk: dense pixels test the integer offsets with
/// `dx^2 + dy^2 <= WALK_D2` in order of distance; pixels with fewer than `k` pixels that near
/// search the cells instead.
const WALK_D2: i64 = 32;

/// Side of the square cells of the sparse search (pixels).
const CELL: usize = 8;

/// Sorted distances to the `k` nearest pixels (self included) of every distinct pixel, flattened;
/// `false` (and nothing written) when the pixels are not distinct.
///
/// When a table per pixel of the bounding box is affordable (at most `64 n + 2^20` pixels, always
/// the case for a window of a DAVIS-sized sensor), [`knn_table`]; else the cell search
/// [`knn_cells`].
pub(crate) fn knn_lattice(pixels: &[[u16; 2]], k: usize, walk: &[(i32, i32, i64)], out: &mut Vec<f64>) -> bool {
    match knn_table(pixels, k, walk, out) {
        Some(distinct) => distinct,
        None => knn_cells(pixels, k, walk, out),
    }
}

/// The offset walk: with `lin` the image offsets of integer displacements in order of distance
/// and `dist` their lengths, appends the distances of the first `k` occupied ones around image
/// index `b` (they are the `k` nearest) and returns `true`; `false`, writing nothing, when fewer
/// than `k` are occupied. Branch-free: every offset's distance is written to `hits` (at least
/// `min(k, lin.len())` long), the count advancing on a hit.
#[inline]
fn walk_nearest(
    img: &[u8],
    b: isize,
    lin: &[isize],
    dist: &[f64],
    k: usize,
    hits: &mut [f64],
    out: &mut Vec<f64>,
) -> bool {
    let mut got = 0usize;
    for (&o, &d) in lin.iter().zip(dist) {
        hits[got] = d;
        got += img[(b + o) as usize] as usize;
        if got == k {
            out.extend_from_slice(&hits[..k]);
            return true;
        }
    }
    false
}

/// Half-widths `floor(sqrt(2 h^2 - dy^2))` for `dy = 0..=floor(h sqrt 2)`: the rows of the disk of
/// squared radius `2 h^2`, computed once per `h` and kept in `cache`.
fn half_width_table(cache: &mut Vec<Vec<u32>>, h: usize) -> &[u32] {
    if cache.len() <= h {
        cache.resize(h + 1, Vec::new());
    }
    if cache[h].is_empty() {
        let bound = 2 * (h as i64) * (h as i64);
        let mut w = bound.isqrt();
        let mut dy = 0i64;
        while dy * dy <= bound {
            while w * w + dy * dy > bound {
                w -= 1;
            }
            cache[h].push(w as u32);
            dy += 1;
        }
    }
    &cache[h]
}

/// The per-pixel table search of [`knn_lattice`]; `None` when the bounding box is too large.
///
/// A summed-area table counts the pixels of any square in four reads. For each pixel `p`, let `h`
/// be the smallest half-side with at least `k` pixels in the square of side `2h + 1` centred on
/// `p` (a square that holds `k` pixels bounds the `k`-th distance by `h sqrt 2`):
/// - `h <= 2`: the `k` nearest lie within the 25 offsets of squared length at most 8 (that disk
///   is exactly the 5 x 5 square), so walking those offsets in order of distance in a byte image
///   and taking the first `k` occupied ones gives the answer (branch-free: every offset's distance
///   is written, the count advances on a hit);
/// - else every pixel of the disk of squared radius `2 h^2` is read off the rows of an occupancy
///   bitset (its half-widths per row computed once per `h`), and the `k` smallest squared
///   distances are selected (the disk holds at least the square's `k` pixels). `h` is searched by
///   galloping from the previous sparse pixel's and bisecting (the density varies slowly).
fn knn_table(pixels: &[[u16; 2]], k: usize, walk: &[(i32, i32, i64)], out: &mut Vec<f64>) -> Option<bool> {
    let n = pixels.len();
    let (x0, y0, x1, y1) = bounding_box(pixels);
    let bw = (x1 - x0) as usize + 1;
    let bh = (y1 - y0) as usize + 1;
    const PAD: usize = 2;
    let (iw, ih) = (bw + 2 * PAD, bh + 2 * PAD);
    if k > n || iw * ih > 64 * n + (1 << 20) || walk.len() < 25 || walk[24].2 != 8 {
        return None;
    }
    let walk = &walk[..25];
    // byte image (padded for the walk), also the duplicate check; occupancy bitset rows
    let mut img = vec![0u8; iw * ih];
    let mut bits = Bitset::new(pixels, 0, usize::MAX)?;
    let local: Vec<(usize, usize)> = pixels.iter().map(|p| ((p[0] - x0) as usize, (p[1] - y0) as usize)).collect();
    for &(x, y) in &local {
        let i = (y + PAD) * iw + x + PAD;
        if img[i] != 0 {
            return Some(false);
        }
        img[i] = 1;
        bits.set(x, y);
    }
    // summed-area table: sat[(y + 1) * sw + x + 1] = pixels in [0, x] x [0, y]
    let sw = bw + 1;
    let mut sat = vec![0u32; sw * (bh + 1)];
    for y in 0..bh {
        let mut row = 0u32;
        for x in 0..bw {
            row += img[(y + PAD) * iw + x + PAD] as u32;
            sat[(y + 1) * sw + x + 1] = sat[y * sw + x + 1] + row;
        }
    }
    let (bwi, bhi) = (bw as i64, bh as i64);
    let square = |x: i64, y: i64, h: i64| -> usize {
        let (xl, xh) = ((x - h).max(0) as usize, (x + h).min(bwi - 1) as usize + 1);
        let (yl, yh) = ((y - h).max(0) as usize, (y + h).min(bhi - 1) as usize + 1);
        (sat[yh * sw + xh] + sat[yl * sw + xl] - sat[yl * sw + xh] - sat[yh * sw + xl]) as usize
    };
    let lin: Vec<isize> = walk.iter().map(|&(dx, dy, _)| dy as isize * iw as isize + dx as isize).collect();
    let walk_dist: Vec<f64> = walk.iter().map(|o| (o.2 as f64).sqrt()).collect();
    let mut hits = [0.0f64; 25];
    let mut cand: Vec<i64> = Vec::new();
    let mut widths: Vec<Vec<u32>> = Vec::new();
    let mut guess = 3i64;
    let hmax = bwi.max(bhi);
    out.reserve(n * k);
    'points: for &(ux, uy) in &local {
        let (x, y) = (ux as i64, uy as i64);
        if k <= 25 && square(x, y, 2) >= k {
            let b = ((uy + PAD) * iw + ux + PAD) as isize;
            if walk_nearest(&img, b, &lin, &walk_dist, k, &mut hits, out) {
                continue 'points;
            }
            // (not reached: the 25 offsets cover the square; fall through to the row scan)
        }
        // smallest h >= 3 with k pixels in the square: gallop from the last one, then bisect
        let (mut lo, mut hi) = (2i64, guess.max(3));
        while square(x, y, hi) < k {
            lo = hi;
            hi = (hi * 2).min(hmax);
        }
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if square(x, y, mid) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        guess = hi;
        // every pixel of the disk of squared radius 2 h^2 (it holds at least k)
        let hw = half_width_table(&mut widths, hi as usize);
        cand.clear();
        for (dy, &w) in hw.iter().enumerate() {
            let (dy, w) = (dy as i64, w as i64);
            let (lo, hi) = ((x - w).max(0) as usize, (x + w).min(bwi - 1) as usize);
            let dy2 = dy * dy;
            // row y - dy, and y + dy unless it is the same row
            let rows = [y - dy, if dy == 0 { -1 } else { y + dy }];
            for yy in rows {
                if yy >= 0 && yy < bhi {
                    bits.for_each_in(yy as usize, lo, hi, false, |qx| {
                        let dx = qx as i64 - x;
                        cand.push(dx * dx + dy2);
                    });
                }
            }
        }
        // a few dozen candidates: a full sort is cheaper than selecting first
        cand.sort_unstable();
        out.extend(cand[..k].iter().map(|&d2| (d2 as f64).sqrt()));
    }
    Some(true)
}

/// The cell search of [`knn_lattice`] for pixels spread over a bounding box too large for a
/// per-pixel table. Dense pixels (at least a quarter of their `CELL x CELL` cell occupied) walk
/// the integer offsets within `sqrt(WALK_D2)` in order of distance in a padded occupancy image:
/// when `k` of them are occupied, they are the `k` nearest. The others search square rings of
/// cells around their own, keeping the `k` smallest squared distances seen in a sorted buffer: a
/// cell is skipped when its nearest pixel is not nearer than the current `k`-th, and the search
/// stops once the `k`-th is not farther than the nearest pixel outside the searched block of
/// cells (ties at the `k`-th distance cannot change the `k` distances).
fn knn_cells(pixels: &[[u16; 2]], k: usize, walk: &[(i32, i32, i64)], out: &mut Vec<f64>) -> bool {
    let n = pixels.len();
    let (x0, y0, x1, y1) = bounding_box(pixels);
    let bw = (x1 - x0) as usize + 1;
    let bh = (y1 - y0) as usize + 1;
    let walk = &walk[..walk.partition_point(|o| o.2 <= WALK_D2)];
    // the walk's padded byte image, also the duplicate check
    let pad = walk.iter().map(|o| o.0.abs().max(o.1.abs())).max().unwrap_or(0) as usize;
    let (iw, ih) = (bw + 2 * pad, bh + 2 * pad);
    let use_walk = !walk.is_empty() && iw * ih <= 64 * n + (1 << 20);
    let mut img = if use_walk { vec![0u8; iw * ih] } else { Vec::new() };
    // cells of side c (a power of two, at least CELL) with at most about 4n + 4096 cells
    let mut c = CELL;
    while bw.div_ceil(c) * bh.div_ceil(c) > 4 * n + 4096 {
        c *= 2;
    }
    let ci = c as i64;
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
            if img[i] != 0 {
                return false;
            }
            img[i] = 1;
        }
    } else {
        let mut seen = local.clone();
        seen.sort_unstable();
        if seen.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
    }
    let lin: Vec<isize> = walk.iter().map(|&(dx, dy, _)| dy as isize * iw as isize + dx as isize).collect();
    let (gw, gh) = (ncx as i64, ncy as i64);
    let walk_dist: Vec<f64> = walk.iter().map(|o| (o.2 as f64).sqrt()).collect();
    let mut hits = vec![0.0f64; k.min(walk.len()).max(1)];
    let mut best: Vec<i64> = vec![0; k];
    out.reserve(n * k);
    'points: for &(x, y) in &local {
        let own = cell((x, y));
        let dense = (start[own + 1] - start[own]) as usize * 4 >= c * c;
        if use_walk && dense {
            let b = ((y as usize + pad) * iw + x as usize + pad) as isize;
            if walk_nearest(&img, b, &lin, &walk_dist, k, &mut hits, out) {
                continue 'points;
            }
        }
        let mut nb = 0usize;
        let (x, y) = (x as i64, y as i64);
        let (cx, cy) = (x / ci, y / ci);
        let mut r = 0i64;
        loop {
            let ylo = (cy - r).max(0);
            let yhi = (cy + r).min(gh - 1);
            for gy in ylo..=yhi {
                let edge_row = gy == cy - r || gy == cy + r;
                let step = if edge_row { 1 } else { 2 * r.max(1) };
                let ddy = (gy * ci - y).max(y - (gy * ci + ci - 1)).max(0);
                let mut gx = cx - r;
                while gx <= cx + r {
                    if gx >= 0 && gx < gw {
                        let ddx = (gx * ci - x).max(x - (gx * ci + ci - 1)).max(0);
                        let full = nb == k;
                        if !full || ddx * ddx + ddy * ddy < best[k - 1] {
                            let cidx = gy as usize * ncx + gx as usize;
                            for &(qx, qy) in &bucket[start[cidx] as usize..start[cidx + 1] as usize] {
                                let (dx, dy) = (qx as i64 - x, qy as i64 - y);
                                let d2 = dx * dx + dy * dy;
                                // insertion into the sorted buffer, from its end
                                let mut i = if nb < k {
                                    nb += 1;
                                    nb - 1
                                } else if d2 < best[k - 1] {
                                    k - 1
                                } else {
                                    continue;
                                };
                                while i > 0 && best[i - 1] > d2 {
                                    best[i] = best[i - 1];
                                    i -= 1;
                                }
                                best[i] = d2;
                            }
                        }
                    }
                    gx += step;
                }
            }
            // nearest pixel outside the searched block, per side (none when the block reaches
            // the grid's edge there)
            let covers = cx - r <= 0 && cy - r <= 0 && cx + r >= gw - 1 && cy + r >= gh - 1;
            if nb == k {
                let mut m = i64::MAX;
                if cx - r > 0 {
                    m = m.min(x - (cx - r) * ci + 1);
                }
                if cy - r > 0 {
                    m = m.min(y - (cy - r) * ci + 1);
                }
                if cx + r < gw - 1 {
                    m = m.min((cx + r + 1) * ci - x);
                }
                if cy + r < gh - 1 {
                    m = m.min((cy + r + 1) * ci - y);
                }
                if covers || best[k - 1] <= m.saturating_mul(m) {
                    break;
                }
            } else if covers {
                break;
            }
            r += 1;
        }
        out.extend(best[..nb].iter().map(|&d2| (d2 as f64).sqrt()));
    }
    true
}
