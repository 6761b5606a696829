//! Integer-lattice fast paths: occupancy bitsets (one bit per pixel, rows of `u64` words) with
//! global ranks, so that the pixels in a row segment are counted with `popcount` and their
//! indices (in row-major order) read off without any per-pixel map.

use crate::dbscan::{Clustering, NOISE};
use crate::elbow::NearRows;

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
#[derive(Debug, Clone, PartialEq)]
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
        let (bw, bh) = ((x1 - x0) as usize + 1, (y1 - y0) as usize + 1);
        let (wpr, rows) = Self::layout(bw, bh, pad);
        if wpr.checked_mul(rows)? > max_words {
            return None;
        }
        Some(Self { words: vec![0; wpr * rows], wpr, x0: x0 as i64, y0: y0 as i64, pad, rows })
    }

    /// Words per row and rows of the bitset of a `bw` x `bh` bounding box padded by `pad`.
    fn layout(bw: usize, bh: usize, pad: i64) -> (usize, usize) {
        let pad = 2 * pad as usize;
        ((bw + pad).div_ceil(64) + 1, bh + pad)
    }

    #[inline]
    pub fn coords(&self, p: &[u16; 2]) -> (usize, usize) {
        ((p[0] as i64 - self.x0 + self.pad) as usize, (p[1] as i64 - self.y0 + self.pad) as usize)
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize) {
        self.words[y * self.wpr + x / 64] |= 1u64 << (x % 64);
    }

    /// Sets the bit of `(x, y)` when `on` (branch-free; the word is written either way).
    #[inline]
    pub fn set_to(&mut self, x: usize, y: usize, on: bool) {
        self.words[y * self.wpr + x / 64] |= u64::from(on) << (x % 64);
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> bool {
        self.words[y * self.wpr + x / 64] >> (x % 64) & 1 == 1
    }

    /// Row `y`, columns `lo..=hi` (fewer than 64) as one word, bit `j` = column `lo + j` (read
    /// across a word boundary; every row has a spare last word).
    #[inline(always)]
    fn short_span(&self, y: usize, lo: usize, hi: usize) -> u64 {
        span64(&self.words, y * self.wpr + lo / 64, lo % 64) & (u64::MAX >> (63 - (hi - lo)))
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

/// The 64 bits of `words` from bit `sh` (below 64) of word `i` on (reading into word `i + 1`; a
/// row's spare last word keeps that inside the row).
#[inline(always)]
fn span64(words: &[u64], i: usize, sh: usize) -> u64 {
    let w = &words[i..i + 2];
    join_shift(w[0], w[1], sh)
}

/// The 64 bits from bit `sh` (below 64) of `lo` on, reading into `hi`.
#[inline(always)]
fn join_shift(lo: u64, hi: u64, sh: usize) -> u64 {
    // (the shift masked to 6 bits, as `sh` is: one double-word shift, no test for 64 or more)
    ((lo as u128 | (hi as u128) << 64) >> (sh & 63)) as u64
}

/// Global rank (number of set bits before each word), so that the row-major index of a set pixel
/// is `rank[word] + popcount(bits below it in the word)`.
pub(crate) struct Ranked {
    pub bits: Bitset,
    rank: Vec<u32>,
}

impl Ranked {
    pub fn new(bits: Bitset) -> Self {
        let rank = word_ranks(&bits.words);
        Self { bits, rank }
    }

    #[inline]
    pub fn index(&self, x: usize, y: usize) -> usize {
        rank_of(&self.bits, &self.rank, x, y)
    }
}

/// Per word of `words`, the number of set bits in the words before it.
fn word_ranks(words: &[u64]) -> Vec<u32> {
    let mut acc = 0u32;
    words
        .iter()
        .map(|w| {
            let r = acc;
            acc += w.count_ones();
            r
        })
        .collect()
}

/// The row-major index of set pixel `(x, y)` of `bits` among its set pixels, with `rank` its
/// [`word_ranks`].
#[inline]
fn rank_of(bits: &Bitset, rank: &[u32], x: usize, y: usize) -> usize {
    let w = y * bits.wpr + x / 64;
    let below = bits.words[w] & ((1u64 << (x % 64)) - 1);
    rank[w] as usize + below.count_ones() as usize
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
/// `near`: optionally each pixel's sorted squared distances to its `k` nearest pixels (self
/// included; rows as the elbow computed them, see [`NearRows`]). With `min_pts <= k` the core
/// test reads the `min_pts`-th distance instead of counting (at least `min_pts` pixels within
/// eps exactly when it is within eps), and a non-core pixel whose nearest other pixel is beyond
/// eps is noise without a search.
pub(crate) fn dbscan_lattice(
    pixels: &[[u16; 2]],
    t2: f64,
    min_pts: usize,
    near: Option<NearRows<'_>>,
) -> Option<Clustering> {
    let n = pixels.len();
    let Occupancy { bits: occ, coords, hw, r } = Occupancy::new(pixels, t2)?;
    let occ = Ranked::new(occ);
    let mut sorted = vec![(0u32, 0u32); n];
    let mut orig = vec![0u32; n];
    let mut pos = vec![0u32; n];
    for (i, &(x, y)) in coords.iter().enumerate() {
        let s = occ.index(x as usize, y as usize);
        sorted[s] = (x, y);
        orig[s] = i as u32;
        pos[i] = s as u32;
    }
    // 1. core flags by popcount over the disk's row spans, with early exit
    let mut core_bits = occ.bits.shape();
    core_bits.words = vec![0; occ.bits.words.len()];
    let mut core = vec![false; n];
    // the hints, read once in input order and kept in raster order
    let hint_in = hints(near, n, min_pts, t2);
    let mut hint = vec![0u8; hint_in.len()];
    for (i, &h) in hint_in.iter().enumerate() {
        hint[pos[i] as usize] = h;
    }
    for (s, &(x, y)) in sorted.iter().enumerate() {
        let (x, y) = (x as usize, y as usize);
        let is_core = match hint.get(s) {
            Some(&h) if h & CORE_KNOWN != 0 => h & CORE != 0,
            _ => counts_core(&occ.bits, x, y, &hw, min_pts),
        };
        if is_core {
            core[s] = true;
            core_bits.set(x, y);
        }
    }
    // 2. union each core point with the core points before it in raster order. With eps >= 1,
    // horizontally adjacent core points are within eps, so each run of adjacent core points in a
    // row is one set, and it is joined as a whole: a core point of an earlier row `dy` above lies
    // within eps of some point of the run `x0..=x1` exactly when its column is in
    // `x0 - w .. x1 + w` (`w` the disk's half-width at `dy`), and every run of core points there
    // is already one set, so joining the first point of each run within that span is enough
    // (likewise left of the run in its own row). The sets, so the clusters, are those of joining
    // every pair within eps; only the order of the joins differs.
    let mut uf = UnionFind((0..n as u32).collect());
    let runs = hw[0] > 0;
    // (with eps < 1 no other pixel is within eps: every core point stays a set of its own)
    let mut s = if runs { 0 } else { n };
    while s < n {
        if !core[s] {
            s += 1;
            continue;
        }
        let (x, y) = (sorted[s].0 as usize, sorted[s].1 as usize);
        // nothing has joined s yet (joins only look back): it is its own root until it joins
        let mut root = s as u32;
        let mut e = s;
        while e + 1 < n && core[e + 1] && sorted[e + 1] == ((x + e + 1 - s) as u32, y as u32) {
            e += 1;
        }
        let x1 = x + (e - s);
        for dy in (1..=r).rev() {
            let w = hw[dy];
            core_bits.for_each_in(y - dy, x - w, x1 + w, true, |qx| {
                root = uf.union_root(root, occ.index(qx, y - dy) as u32);
            });
        }
        core_bits.for_each_in(y, x - hw[0], x - 1, true, |qx| {
            root = uf.union_root(root, occ.index(qx, y) as u32);
        });
        for t in s + 1..=e {
            uf.0[t] = root;
        }
        s = e + 1;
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
    let mut cores_near: Option<CellCounts> = None;
    for (s, &(x, y)) in sorted.iter().enumerate() {
        let (x, y) = (x as usize, y as usize);
        if core[s] {
            continue;
        }
        if hint.get(s).is_some_and(|&h| h & ALONE != 0) {
            // no other pixel within eps: noise (labels[] starts as NOISE)
            continue;
        }
        // no core pixel in the square of half-side r around it (which holds its disk): noise
        // without the row search (the cells are built at the first pixel that asks; for disks
        // of a few rows the search is as quick)
        if r >= CELL_TEST_R {
            let cells = cores_near.get_or_insert_with(|| CellCounts::new(&occ.bits, &sorted, &core));
            if cells.square(x - r, y - r, x + r, y + r) == 0 {
                continue;
            }
        }
        // (a run of adjacent core points is one cluster: its first point within reach suffices;
        // the rows from the pixel's own outwards, until cluster 0, the lowest, is found)
        let mut best = NOISE;
        for d in 0..=2 * r {
            let (a, yy) = if d % 2 == 0 { (d / 2, y + d / 2) } else { (d / 2 + 1, y - (d / 2 + 1)) };
            core_bits.for_each_in(yy, x - hw[a], x + hw[a], runs, |qx| {
                let q = occ.index(qx, yy);
                best = best.min(labels[orig[q] as usize]);
            });
            if best == 0 {
                break;
            }
        }
        labels[orig[s] as usize] = best;
    }
    Some(Clustering { labels, core: core_out, n_clusters: next as usize })
}

/// The occupancy bitset of [`dbscan_lattice`] and [`keep_lattice`]: the pixels padded by
/// `r = floor(sqrt(t2))` (at least 1) empty pixels, each pixel's bitset coordinates (input order),
/// and the disk's half-width per row offset (`hw[dy]`, `dy = 0..=r`).
struct Occupancy {
    bits: Bitset,
    coords: Vec<(u32, u32)>,
    hw: Vec<usize>,
    r: usize,
}

impl Occupancy {
    /// Largest `floor(eps)` of the row-span method.
    const MAX_R: i64 = 64;

    /// Most words of the bitset for `n` pixels (a sparser box falls back).
    fn max_words(n: usize) -> usize {
        32 * n + (1 << 16)
    }

    /// `None` when the pixels are not distinct, eps is too large for the row-span method
    /// (`r > 64`), or the bounding box is too sparse for a bitset.
    fn new(pixels: &[[u16; 2]], t2: f64) -> Option<Self> {
        let n = pixels.len();
        let r = t2.sqrt().floor() as i64;
        if r > Self::MAX_R {
            return None;
        }
        let mut bits = Bitset::new(pixels, r.max(1), Self::max_words(n))?;
        // (u32 pairs: half the memory of usize ones, for the scattered writes that use them)
        let coords: Vec<(u32, u32)> = pixels
            .iter()
            .map(|p| {
                let (x, y) = bits.coords(p);
                (x as u32, y as u32)
            })
            .collect();
        for &(x, y) in &coords {
            let (x, y) = (x as usize, y as usize);
            if bits.get(x, y) {
                return None;
            }
            bits.set(x, y);
        }
        Some(Self { bits, coords, hw: half_widths(t2, r), r: r as usize })
    }
}

/// The occupancy bitset [`knn_table`] built (padded by [`TABLE_PAD`]) and each pixel's
/// bitset coordinates (input order), kept with the pixels' neighbours so that [`keep_lattice`]
/// reads them instead of building its own ([`Occupancy::new`]) for the same pixels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Occupied {
    bits: Bitset,
    coords: Vec<(u32, u32)>,
    /// The pixels' bounding box's width.
    bw: usize,
}

/// [`hints`]: the `min_pts`-th nearest distance is within eps (core).
const CORE: u8 = 1;
/// [`hints`]: no other pixel within eps.
const ALONE: u8 = 2;
/// [`hints`]: the [`CORE`] bit is known (`min_pts <= k`).
const CORE_KNOWN: u8 = 4;

/// Per pixel (input order) what its `k` nearest squared distances `near` tell DBSCAN with
/// squared radius `t2` (bits [`CORE`], [`ALONE`], [`CORE_KNOWN`]; read once per row of `near`);
/// empty without usable hints.
fn hints(near: Option<NearRows<'_>>, n: usize, min_pts: usize, t2: f64) -> Vec<u8> {
    let Some(NearRows { rows, row_of, k, .. }) = near.filter(|d| d.k >= 1 && d.row_of.len() == n) else {
        return Vec::new();
    };
    let lim = t2.floor() as i64 as u64;
    let core_known = min_pts >= 1 && min_pts <= k;
    let of_row: Vec<u8> = rows
        .chunks_exact(k)
        .map(|c| {
            let core = core_known && c[min_pts.max(1) - 1] <= lim;
            let alone = k >= 2 && c[1.min(k - 1)] > lim;
            core as u8 | (alone as u8) << 1 | (core_known as u8) << 2
        })
        .collect();
    row_of.iter().map(|&r| of_row[r as usize]).collect()
}

/// Whether bitset pixel `(x, y)` has at least `min_pts` pixels within the disk of half-widths
/// `hw` (popcounts over its row spans, from its own row outwards, stopping once enough).
#[inline]
fn counts_core(bits: &Bitset, x: usize, y: usize, hw: &[usize], min_pts: usize) -> bool {
    let need = min_pts as u32;
    let mut c = bits.count(y, x - hw[0], x + hw[0]);
    let mut dy = 1;
    while c < need && dy < hw.len() {
        let w = hw[dy];
        c += bits.count(y - dy, x - w, x + w) + bits.count(y + dy, x - w, x + w);
        dy += 1;
    }
    c >= need
}

/// Which pixels exact DBSCAN (same semantics as [`dbscan_lattice`], same `near` hints) does not
/// call noise, without its clusters: with `border` the core pixels and the others that have a
/// core pixel within eps (DBSCAN's border points, which join some cluster), else the core pixels
/// only. No cluster is joined or numbered. `None` as for [`dbscan_lattice`].
pub(crate) fn keep_lattice(
    pixels: &[[u16; 2]],
    t2: f64,
    min_pts: usize,
    near: Option<NearRows<'_>>,
    border: bool,
) -> Option<Vec<bool>> {
    let n = pixels.len();
    // the 12-NN's bitset when it serves: padded enough, and where Occupancy::new would build one
    // (the same limits, so that the same windows take this path)
    let r = t2.sqrt().floor() as i64;
    let shared = near.and_then(|d| d.occupied).filter(|o| {
        let pad = r.max(1);
        let (wpr, rows) = Bitset::layout(o.bw, o.bits.rows - 2 * o.bits.pad as usize, pad);
        o.coords.len() == n
            && r <= Occupancy::MAX_R
            && pad <= o.bits.pad
            && wpr.checked_mul(rows).is_some_and(|w| w <= Occupancy::max_words(n))
    });
    let (own_bits, own_coords);
    let (bits, coords, hw, r) = match shared {
        Some(o) => (&o.bits, &o.coords[..], half_widths(t2, r), r as usize),
        None => {
            let Occupancy { bits, coords, hw, r } = Occupancy::new(pixels, t2)?;
            (own_bits, own_coords) = (bits, coords);
            (&own_bits, &own_coords[..], hw, r)
        }
    };
    let hint = hints(near, n, min_pts, t2);
    let mut core_bits = bits.shape();
    core_bits.words = vec![0; bits.words.len()];
    let mut keep = vec![false; n];
    // With `border`, the pixels the border search asks about (not core, not alone), gathered as
    // the core ones are marked. (Both branch-free: whether a pixel is core follows no pattern,
    // and a branch on it is mispredicted about as often as not.)
    let mut ask: Vec<u32> = if border { vec![0; n] } else { Vec::new() };
    let mut asked = 0usize;
    for (i, &(x, y)) in coords.iter().enumerate() {
        let (x, y) = (x as usize, y as usize);
        let h = hint.get(i).copied().unwrap_or(0);
        let is_core = if h & CORE_KNOWN != 0 { h & CORE != 0 } else { counts_core(bits, x, y, &hw, min_pts) };
        keep[i] = is_core;
        core_bits.set_to(x, y, is_core);
        if border {
            ask[asked] = i as u32;
            asked += usize::from(!is_core && h & ALONE == 0);
        }
    }
    if !border {
        return Some(keep);
    }
    // (as in dbscan_lattice's border search: the core pixels counted per cell first, for disks
    // of more than a few rows)
    let cores_near = (r >= CELL_TEST_R && asked > 0).then(|| CellCounts::new(bits, coords, &keep));
    for &i in &ask[..asked] {
        let i = i as usize;
        let (x, y) = coords[i];
        let (x, y) = (x as usize, y as usize);
        if let Some(cells) = &cores_near
            && cells.square(x - r, y - r, x + r, y + r) == 0
        {
            continue;
        }
        // a core pixel in some row of the disk, from the pixel's own row outwards
        keep[i] = (0..=r).any(|dy| {
            let w = hw[dy];
            core_bits.count(y - dy, x - w, x + w) > 0 || core_bits.count(y + dy, x - w, x + w) > 0
        });
    }
    Some(keep)
}

/// Smallest `floor(eps)` for which the border searches first ask [`CellCounts`] whether any core
/// pixel is near (below, the `2 floor(eps) + 1` rows are read about as fast).
const CELL_TEST_R: usize = 4;

/// Side of [`CellCounts`]' cells (a power of two).
const COUNT_CELL: usize = 8;

/// Points counted per square cell of [`COUNT_CELL`] pixels of a [`Bitset`]'s area, with a
/// summed-area table over the cells: the points of the cells a rectangle touches (a superset of
/// its own) in four reads, from a table of a sixty-fourth of the area (in cache).
struct CellCounts {
    /// `sat[(cy + 1) * cw + cx + 1]`: points in the cells `[0, cx] x [0, cy]`.
    sat: Vec<u32>,
    cw: usize,
}

impl CellCounts {
    /// The points `points[i]` (bitset coordinates, any order) with `keep[i]`.
    fn new(bits: &Bitset, points: &[(u32, u32)], keep: &[bool]) -> Self {
        let (ncx, ncy) = ((bits.wpr * 64).div_ceil(COUNT_CELL), bits.rows.div_ceil(COUNT_CELL));
        let cw = ncx + 1;
        let mut sat = vec![0u32; cw * (ncy + 1)];
        for (&(x, y), _) in points.iter().zip(keep).filter(|(_, k)| **k) {
            sat[(y as usize / COUNT_CELL + 1) * cw + x as usize / COUNT_CELL + 1] += 1;
        }
        for cy in 1..=ncy {
            let mut acc = 0u32;
            for cx in 1..cw {
                acc += sat[cy * cw + cx];
                sat[cy * cw + cx] = acc + sat[(cy - 1) * cw + cx];
            }
        }
        Self { sat, cw }
    }

    /// Points in the cells touched by the pixels `[x0, x1] x [y0, y1]` (inside the bitset).
    #[inline]
    fn square(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> u32 {
        let (a, b) = (x0 / COUNT_CELL, x1 / COUNT_CELL + 1);
        let (c, d) = (y0 / COUNT_CELL, y1 / COUNT_CELL + 1);
        let s = &self.sat;
        s[d * self.cw + b] + s[c * self.cw + a] - s[c * self.cw + b] - s[d * self.cw + a]
    }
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

/// Sorted squared distances to the `k` nearest pixels (self included) of every distinct pixel, as
/// rows (`rows`, `k` per row) and one row index per pixel (`row_of`, input order; see
/// `crate::knn::knn_pixels_into`); `false` (and nothing written) when the pixels are not distinct.
///
/// When a table per pixel of the bounding box is affordable (at most `64 n + 2^20` pixels, always
/// the case for a window of a DAVIS-sized sensor), [`knn_table`]: its dense pixels share one row
/// per [`shell key`](shell_key) (pixels with the same key have the same distances), the others
/// have a row each. Else the cell search [`knn_cells`], a row per pixel.
pub(crate) fn knn_lattice(
    pixels: &[[u16; 2]],
    k: usize,
    walk: &[(i32, i32, i64)],
    rows: &mut Vec<u64>,
    row_of: &mut Vec<u32>,
    occupied: &mut Option<Occupied>,
) -> bool {
    row_of.clear();
    *occupied = None;
    match knn_table(pixels, k, rows, row_of, occupied) {
        Some(distinct) => distinct,
        None => {
            row_of.clear();
            let distinct = knn_cells(pixels, k, walk, rows);
            if distinct {
                row_of.extend(0..pixels.len() as u32);
            }
            distinct
        }
    }
}

/// Number of distinct [`shell_key`]s.
const SHELL_KEYS: usize = 5 * 5 * 5 * 9 * 5;

/// The shell counts of a 5 x 5 neighbourhood `word` (see [`SHELLS`]: at most 4, 4, 4, 8 and 4
/// pixels at squared distances 1, 2, 4, 5 and 8) as one number below [`SHELL_KEYS`]: two dense
/// pixels with the same key have the same sorted squared distances to their `k` nearest.
#[inline]
fn shell_key(word: u32) -> u16 {
    let c = |s: usize| (word & SHELLS[s].1).count_ones();
    (c(0) + 5 * (c(1) + 5 * (c(2) + 5 * (c(3) + 9 * c(4))))) as u16
}

/// The offset walk: with `lin` the image offsets of integer displacements in order of distance
/// and `d2` their squared lengths, appends the squared distances of the first `k` occupied ones
/// around image index `b` (they are the `k` nearest) and returns `true`; `false`, writing nothing,
/// when fewer than `k` are occupied. Branch-free: every offset's distance is written to `hits`
/// (at least `min(k, lin.len())` long), the count advancing on a hit.
#[inline]
fn walk_nearest(
    img: &[u8],
    b: isize,
    lin: &[isize],
    d2: &[u64],
    k: usize,
    hits: &mut [u64],
    out: &mut Vec<u64>,
) -> bool {
    let mut got = 0usize;
    for (&o, &d) in lin.iter().zip(d2) {
        hits[got] = d;
        got += img[(b + o) as usize] as usize;
        if got == k {
            out.extend_from_slice(&hits[..k]);
            return true;
        }
    }
    false
}

/// The 5 x 5 neighbourhood as a 25-bit word: bit `5 (dy + 2) + (dx + 2)` for offset `(dx, dy)`.
/// Shells of equal squared length, nearest first: `(d2, mask)`; the centre (`d2 = 0`) is bit 12.
const SHELLS: [(u64, u32); 5] = {
    let mut masks = [0u32; 5];
    let d2s = [1i32, 2, 4, 5, 8];
    let mut dy = -2i32;
    while dy <= 2 {
        let mut dx = -2i32;
        while dx <= 2 {
            let d2 = dx * dx + dy * dy;
            let mut s = 0;
            while s < 5 {
                if d2s[s] == d2 {
                    masks[s] |= 1 << (5 * (dy + 2) + dx + 2);
                }
                s += 1;
            }
            dx += 1;
        }
        dy += 1;
    }
    [(1, masks[0]), (2, masks[1]), (4, masks[2]), (5, masks[3]), (8, masks[4])]
};

/// Largest half-side of the square search whose disk rows are read as single words (the disk's
/// half-width `floor(h sqrt 2)`, 31, leaves a span of 63 columns) and whose squared distances
/// (at most `2 h^2 = 968`) fit the 16-bit selection.
const SHORT_H: i64 = 22;

/// Empty pixels around the table search's bitset: the short search's disk (half-width and
/// half-height `floor(SHORT_H sqrt 2) = 31`) never leaves it.
const TABLE_PAD: usize = 32;
// (a multiple of 8: the summed-area table's build reads the bitset's rows byte by byte)
const _: () = assert!(TABLE_PAD.is_multiple_of(8));

/// `b` (ascending, padded with `i16::MAX`) with the candidates `cand` (all `>= 0`) inserted,
/// keeping the 16 smallest: lane by lane `b[i] = min(b[i], max(b[i - 1], d))` with `b[-1] = 0`
/// (branch-free; the compiler keeps the 16 lanes in two vector registers).
#[inline]
fn insert16(mut b: [i16; 16], cand: &[i16]) -> [i16; 16] {
    for &d in cand {
        let mut prev = [0i16; 16];
        prev[1..].copy_from_slice(&b[..15]);
        for i in 0..16 {
            b[i] = b[i].min(prev[i].max(d));
        }
    }
    b
}

/// The `N` smallest squared distances (self included) of a pixel whose 5 x 5 neighbourhood
/// `word` (see [`SHELLS`]) holds at least `N` pixels: lane `j` is the sum over shells `s` of
/// `d2_s - d2_{s-1}` for every shell that the `j` nearest do not fill (branch-free).
#[inline]
fn shell_fill<const N: usize>(word: u32) -> [u16; N] {
    let mut f = [0u16; N];
    let mut nearer = 1u16;
    let mut prev = 0u16;
    for &(d2, mask) in &SHELLS {
        let step = d2 as u16 - prev;
        for (j, v) in f.iter_mut().enumerate() {
            *v += step * ((j as u16) >= nearer) as u16;
        }
        nearer += (word & mask).count_ones() as u16;
        prev = d2 as u16;
    }
    f
}

/// The disk of squared radius `2 h^2` of the square search, computed once per `h`: with
/// `D = floor(h sqrt 2)` (`hw.len() - 1`), `hw[a]` is the half-width of rows `dy = -a` and `a`,
/// and for the short search (`h <= SHORT_H`) `rows[i]` is, for the row `dy = i - D` (top to
/// bottom), the mask of its columns within a span of `2 D + 1` columns centred on the pixel (bit
/// `D + dx` for offset `dx`) and `dy^2` (empty masks for larger `h`).
struct Disk {
    hw: Vec<i64>,
    /// (64 entries, the rows past `2 D` empty: a row's bit index needs no bounds check)
    rows: Box<[(u64, i16); 64]>,
}

/// Length of the short search's candidate buffer: at least the disk's bounding square (63 x 63)
/// plus two spare slots, a power of two so that indices taken modulo it need no bounds check.
const SHORT_LEN: usize = 4096;

/// The rows of one pixel's disk in the occupancy bitset, read off its column-major copy: the 64
/// words from the disk's top row (`dy = -D`) down of the word column holding the span's first
/// column (`lo`) and of the next (`hi`), and the span's bit offset in `lo` (`sh`). A row's words
/// are then found without a multiply or a bounds check.
struct DiskRows<'a> {
    lo: &'a [u64; 64],
    hi: &'a [u64; 64],
    sh: usize,
    disk: &'a Disk,
}

impl DiskRows<'_> {
    /// Appends to `short` from `m` the squared distances of the disk's pixels in the rows of
    /// `rows` (bit `i`: the row `dy = i - D`, top to bottom): each row's first two set bits
    /// branch-free, the rare others in a loop. Returns the new count.
    #[inline]
    fn read(&self, short: &mut [i16; SHORT_LEN], mut rows: u64, mut m: usize) -> usize {
        let (lo, hi, sh) = (self.lo, self.hi, self.sh);
        let span = |i: usize| join_shift(lo[i & 63], hi[i & 63], sh);
        // (j - D)^2 for bit j, computed rather than looked up: no load on the chain from a bit to
        // its distance (an empty span's 64 gives a value that is never counted)
        let d = self.disk.hw.len() - 1;
        let sq = |j: u32| {
            let x = j as i16 - d as i16;
            x * x
        };
        while rows != 0 {
            let i = rows.trailing_zeros() as usize;
            rows &= rows - 1;
            let (mask, dy2) = self.disk.rows[i & 63];
            let row = span(i) & mask;
            let rest = row & row.wrapping_sub(1);
            short[m % SHORT_LEN] = sq(row.trailing_zeros()) + dy2;
            short[(m + 1) % SHORT_LEN] = sq(rest.trailing_zeros()) + dy2;
            m += (row.count_ones() as usize).min(2);
            let mut more = rest & rest.wrapping_sub(1);
            while more != 0 {
                short[m % SHORT_LEN] = sq(more.trailing_zeros()) + dy2;
                m += 1;
                more &= more - 1;
            }
        }
        m
    }
}

/// Columns per group of [`knn_table`]'s row occupancy (see `group_rows` there).
const GROUP_COLUMNS: usize = 8;

fn disk(cache: &mut Vec<Option<Disk>>, h: usize) -> &Disk {
    if cache.len() <= h {
        cache.resize_with(h + 1, || None);
    }
    cache[h].get_or_insert_with(|| {
        let bound = 2 * (h as i64) * (h as i64);
        let d = bound.isqrt();
        let hw: Vec<i64> = (0..=d).map(|a| (bound - a * a).isqrt()).collect();
        let mut rows = Box::new([(0u64, 0i16); 64]);
        if h as i64 <= SHORT_H {
            for (r, dy) in rows.iter_mut().zip(-d..=d) {
                let w = hw[dy.unsigned_abs() as usize];
                *r = ((u64::MAX >> (63 - 2 * w)) << (d - w), (dy * dy) as i16);
            }
        }
        Disk { hw, rows }
    })
}

/// Per byte `b`, entry `i` is the number of set bits among bits `0..=i` of `b` (the running
/// counts of 8 columns, for [`knn_table`]'s summed-area table).
const BYTE_PREFIX: [[u16; 8]; 256] = {
    let mut t = [[0u16; 8]; 256];
    let mut b = 0;
    while b < 256 {
        let mut n = 0u16;
        let mut i = 0;
        while i < 8 {
            n += (b >> i & 1) as u16;
            t[b][i] = n;
            i += 1;
        }
        b += 1;
    }
    t
};

thread_local! {
    /// The summed-area table of [`knn_table`], kept per thread for its allocation.
    static SAT_SCRATCH: std::cell::Cell<Vec<u16>> = const { std::cell::Cell::new(Vec::new()) };
    /// The disks of [`knn_table`] by `h` (they depend on nothing else), kept per thread from
    /// window to window.
    static DISK_CACHE: std::cell::Cell<Vec<Option<Disk>>> = const { std::cell::Cell::new(Vec::new()) };
}

/// The per-pixel table search of [`knn_lattice`]; `None` when the bounding box is too large.
///
/// Pixels are read off an occupancy bitset (rows of `u64` words) padded by [`TABLE_PAD`] empty
/// pixels on every side.
/// - Dense pixels: the 5 x 5 neighbourhood is read as one 25-bit word (five row spans). The
///   offsets of squared length at most 8 are exactly that square, so when it holds at least `k`
///   pixels the `k` nearest lie in it, and counting its pixels shell by shell (squared lengths
///   0, 1, 2, 4, 5, 8, one mask each) gives the `k` sorted squared distances directly. Pixels
///   with the same counts (the same [`shell_key`]) share one row, written when the key is first
///   met.
/// - Others: a summed-area table counts the pixels of any square in four reads. With `h` the
///   smallest half-side with at least `k` pixels in the square of side `2h + 1` centred on the
///   pixel (found by galloping from the previous such pixel's `h` and bisecting; the density
///   varies slowly), the square bounds the `k`-th distance by `h sqrt 2`, so every pixel of the
///   disk of squared radius `2 h^2` is read off the bitset rows (per-row half-widths computed
///   once per `h`) and the `k` smallest squared distances are selected. For `h <= SHORT_H` and
///   `k <= 16` every row is one word inside the padding, its first two set bits are taken
///   branch-free (more in the rare fuller rows) and the selection is a 16-lane insertion; the
///   rows `|dy| <= h` are read first (they hold the square), and of the others only those with
///   `dy^2` below the `k`-th smallest so far. Only rows that can hold a pixel are read: a bitset
///   of rows per group of [`GROUP_COLUMNS`] columns, OR-ed over the groups the disk's columns
///   meet, says which (a sparse pixel's disk has mostly empty rows). Else the candidates are
///   sorted.
fn knn_table(
    pixels: &[[u16; 2]],
    k: usize,
    out: &mut Vec<u64>,
    row_of: &mut Vec<u32>,
    occupied: &mut Option<Occupied>,
) -> Option<bool> {
    let n = pixels.len();
    let (x0, y0, x1, y1) = bounding_box(pixels);
    let bw = (x1 - x0) as usize + 1;
    let bh = (y1 - y0) as usize + 1;
    if k > n || bw * bh > 64 * n + (1 << 20) {
        return None;
    }
    const PAD: usize = TABLE_PAD;
    let mut bits = Bitset::new(pixels, PAD as i64, usize::MAX)?;
    let local: Vec<(u32, u32)> = pixels.iter().map(|p| ((p[0] - x0) as u32, (p[1] - y0) as u32)).collect();
    for &(x, y) in &local {
        let (x, y) = (x as usize + PAD, y as usize + PAD);
        if bits.get(x, y) {
            return Some(false);
        }
        bits.set(x, y);
    }
    // The pixels are searched in the bitset's row-major order (`order`: input index and local
    // coordinates), whatever their input order (the pipeline's is first-seen): a pixel's
    // neighbourhood rows, square counts and disk rows are then mostly near the one before's (in
    // cache; the 5 x 5 rows reused below). Each pixel's distances do not depend on the order;
    // `row_of` is written by input index. (About 4 % less time on the simulated hands' windows.)
    let mut order = vec![(0u32, 0u32, 0u32); n];
    {
        let rank = word_ranks(&bits.words);
        for (i, &(x, y)) in local.iter().enumerate() {
            order[rank_of(&bits, &rank, x as usize + PAD, y as usize + PAD)] = (i as u32, x, y);
        }
    }
    // summed-area table: sat[(y + 1) * sw + x + 1] = pixels in [0, x] x [0, y] (local coordinates)
    // modulo 2^16, built when the first pixel needs the wider search (half the memory of full
    // counts). A square's count taken modulo 2^16 is exact below 2^16 pixels and never above the
    // true count: a square read as holding k pixels holds them, so the search's h is never too
    // small (it could only come out larger than the smallest, for squares of 2^16 pixels or more,
    // and its disk then still holds the k nearest).
    // (the row stride is rounded so that the rows fill in whole chunks of 8 columns; the columns
    // past the box's are never read)
    let sw = 1 + bw.next_multiple_of(8);
    // (its allocation is reused across calls on a thread: a sensor-sized table is a few hundred
    // kB, and allocating it afresh per window costs page faults)
    let mut sat: Vec<u16> = SAT_SCRATCH.take();
    let mut sat_built = false;
    let build_sat = |sat: &mut Vec<u16>| {
        sat.resize(sw * (bh + 1), 0);
        sat[..sw].fill(0);
        for y in 0..bh {
            let r = (y + PAD) * bits.wpr;
            let (above, row) = sat[y * sw..(y + 2) * sw].split_at_mut(sw);
            row[0] = 0;
            // 8 columns at a time: the count of the row's pixels before them, plus their byte's
            // prefix counts, plus the row above (one vector add; PAD is a multiple of 8, so the
            // byte of local columns 8 j .. 8 j + 7 never straddles two words). The count before
            // bitset column `c` is the set bits of the row's words before `c`'s word (`base`)
            // plus those below `c` in it (the padding's bits are clear): no chain from one byte's
            // table lookup to the next, as a running sum of the bytes' counts had (it bound the
            // build: 0.036 -> 0.028 ms per window, cars 33 ms and hands alike).
            let words = &bits.words[r..r + bits.wpr];
            let (mut base, mut wi) = (0u16, PAD / 64);
            let (out, _) = row[1..].as_chunks_mut::<8>();
            let (up, _) = above[1..].as_chunks::<8>();
            for (j, (out, up)) in out.iter_mut().zip(up).enumerate() {
                let c = PAD + 8 * j;
                if c / 64 != wi {
                    base = base.wrapping_add(words[wi].count_ones() as u16);
                    wi = c / 64;
                }
                let word = words[wi];
                let before = base.wrapping_add((word & ((1u64 << (c % 64)) - 1)).count_ones() as u16);
                let pre = &BYTE_PREFIX[(word >> (c % 64)) as u8 as usize];
                // (whole arrays: one vector add of three)
                *out = std::array::from_fn(|i| before.wrapping_add(pre[i]).wrapping_add(up[i]));
            }
        }
    };
    // Per group of GROUP_COLUMNS bitset columns, a bitset of the rows with a pixel in them (`gw`
    // words per group, a spare one included for two-word reads): which rows of a disk can hold a
    // pixel, read off a few groups before any row of the disk is (most rows of a sparse pixel's
    // disk are empty). Built when the short search first needs it (empty until then).
    let gw = (bh + 2 * PAD).div_ceil(64) + 1;
    let mut group_rows: Vec<u64> = Vec::new();
    // The bitset column-major (`cstride` rows per word column), for the short search's disk
    // rows; built when first needed.
    let cstride = bits.rows + 64;
    let mut columns: Vec<u64> = Vec::new();
    let (bwi, bhi) = (bw as i64, bh as i64);
    let square = |sat: &[u16], x: i64, y: i64, h: i64| -> usize {
        let (xl, xh) = ((x - h).max(0) as usize, (x + h).min(bwi - 1) as usize + 1);
        let (yl, yh) = ((y - h).max(0) as usize, (y + h).min(bhi - 1) as usize + 1);
        let v = |i: usize| sat[i] as u32;
        (v(yh * sw + xh) + v(yl * sw + xl)).wrapping_sub(v(yl * sw + xh) + v(yh * sw + xl)) as u16 as usize
    };
    // padded bitset columns and rows
    let (pw, ph) = ((bw + 2 * PAD) as i64, (bh + 2 * PAD) as i64);
    let mut cand: Vec<u64> = Vec::new();
    // candidates of the short search
    let mut short = [0i16; SHORT_LEN];
    let mut disks = DISK_CACHE.take();
    let mut guess = 3i64;
    let hmax = bwi.max(bhi);
    // the row of each shell key seen so far (dense pixels share them)
    let mut key_row = vec![u32::MAX; SHELL_KEYS];
    // rows written so far
    let mut n_rows = 0u32;
    out.reserve(n * k);
    row_of.resize(n, 0);
    // The 5 x 5 neighbourhoods' rows: the two words of each of the five rows around a pixel's
    // column group (`near_at`: the top row's first word), kept while the next pixels share them
    // (the next pixel in row-major order is mostly the next column).
    let mut near_at = usize::MAX;
    let mut near_rows = [0u128; 5];
    for &(i, ux, uy) in &order {
        let (px, py) = (ux as usize + PAD, uy as usize + PAD);
        if k <= 25 {
            let at = (py - 2) * bits.wpr + (px - 2) / 64;
            if at != near_at {
                near_at = at;
                let w = &bits.words[at..at + 4 * bits.wpr + 2];
                for (r, v) in near_rows.iter_mut().enumerate() {
                    *v = w[r * bits.wpr] as u128 | (w[r * bits.wpr + 1] as u128) << 64;
                }
            }
            let sh = (px - 2) % 64;
            let mut word = 0u32;
            for (r, v) in near_rows.iter().enumerate() {
                word |= ((v >> sh) as u32 & 31) << (5 * r);
            }
            if word.count_ones() as usize >= k {
                let row = &mut key_row[shell_key(word) as usize];
                if *row == u32::MAX {
                    *row = n_rows;
                    n_rows += 1;
                    if k <= 16 {
                        out.extend(shell_fill::<16>(word)[..k].iter().map(|&d| d as u64));
                    } else {
                        out.extend(shell_fill::<25>(word)[..k].iter().map(|&d| d as u64));
                    }
                }
                row_of[i as usize] = *row;
                continue;
            }
        }
        row_of[i as usize] = n_rows;
        n_rows += 1;
        if !sat_built {
            build_sat(&mut sat);
            sat_built = true;
        }
        // smallest h >= 3 with k pixels in the square: gallop away from the last one (in steps
        // of 1, 2, 4, ...: the density varies slowly, h is mostly within a step or two of it),
        // then bisect
        let (x, y) = (ux as i64, uy as i64);
        let g = guess.max(3);
        let (mut lo, mut hi);
        if square(&sat, x, y, g) >= k {
            hi = g;
            lo = g - 1;
            let mut step = 1;
            while lo > 2 && square(&sat, x, y, lo) >= k {
                hi = lo;
                step *= 2;
                lo = (lo - step).max(2);
            }
        } else {
            lo = g;
            hi = (g + 1).min(hmax);
            let mut step = 1;
            while square(&sat, x, y, hi) < k {
                lo = hi;
                step *= 2;
                hi = (hi + step).min(hmax);
            }
        }
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if square(&sat, x, y, mid) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        guess = hi;
        // every pixel of the disk of squared radius 2 h^2 (it holds at least k)
        let (cx, cy) = (px as i64, py as i64);
        if hi <= SHORT_H && k <= 16 {
            let dk = disk(&mut disks, hi as usize);
            let d = dk.hw.len() - 1;
            // the span of columns px - D ..= px + D of any row: two words from `col`, shifted
            let lo = px - d;
            let (col, sh) = (lo / 64, lo % 64);
            let top = py - d;
            // (the column-major copy: column c's rows from c * cstride, 64 empty rows past the
            // last, so that any disk's 64 rows from its top lie in it)
            if columns.is_empty() {
                columns.resize(bits.wpr * cstride, 0);
                for (y, row) in bits.words.chunks_exact(bits.wpr).enumerate() {
                    for (c, &w) in row.iter().enumerate() {
                        columns[c * cstride + y] = w;
                    }
                }
            }
            let at = |c: usize| -> &[u64; 64] {
                columns[c * cstride + top..][..64].try_into().expect("64 rows below the top")
            };
            let rows = DiskRows { lo: at(col), hi: at(col + 1), sh, disk: dk };
            // the disk's rows that can hold a pixel (bit i: row dy = i - D): those with one in a
            // column group meeting the span px - D ..= px + D
            if group_rows.is_empty() {
                group_rows.resize((bw + 2 * PAD).div_ceil(GROUP_COLUMNS) * gw, 0);
                for &(x, y) in &local {
                    let (x, y) = (x as usize + PAD, y as usize + PAD);
                    group_rows[x / GROUP_COLUMNS * gw + y / 64] |= 1u64 << (y % 64);
                }
            }
            let mut any = 0u64;
            for g in lo / GROUP_COLUMNS..=(px + d) / GROUP_COLUMNS {
                any |= span64(&group_rows, g * gw + top / 64, top % 64);
            }
            let occupied = any & u64::MAX >> (63 - 2 * d);
            // the rows |dy| <= h first: they hold the square's k pixels, so their k-th smallest
            // bounds the answer; then only the farther rows with dy^2 below that bound
            let h = hi as usize;
            let band = |r: usize| (u64::MAX >> (63 - 2 * r)) << (d - r);
            let m = rows.read(&mut short, occupied & band(h), 0);
            let best = insert16([i16::MAX; 16], &short[..m]);
            let bound = best[k - 1] as usize;
            let mut far = h + 1;
            while far <= d && far * far < bound {
                far += 1;
            }
            let m2 = rows.read(&mut short, occupied & band(far - 1) & !band(h), m);
            let best = insert16(best, &short[m..m2]);
            out.extend(best[..k].iter().map(|&d| d as u64));
        } else {
            cand.clear();
            let hw = &disk(&mut disks, hi as usize).hw;
            let d = hw.len() as i64 - 1;
            for dy in -d..=d {
                let yy = cy + dy;
                if yy < 0 || yy >= ph {
                    continue;
                }
                let w = hw[dy.unsigned_abs() as usize];
                let (lo, hi) = ((cx - w).max(0) as usize, (cx + w).min(pw - 1) as usize);
                let dy2 = (dy * dy) as u64;
                bits.for_each_in(yy as usize, lo, hi, false, |qx| {
                    let dx = qx.abs_diff(px) as u64;
                    cand.push(dx * dx + dy2);
                });
            }
            cand.select_nth_unstable(k - 1);
            cand[..k].sort_unstable();
            out.extend_from_slice(&cand[..k]);
        }
    }
    SAT_SCRATCH.set(sat);
    DISK_CACHE.set(disks);
    let coords = local.iter().map(|&(x, y)| (x + PAD as u32, y + PAD as u32)).collect();
    *occupied = Some(Occupied { bits, coords, bw });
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
fn knn_cells(pixels: &[[u16; 2]], k: usize, walk: &[(i32, i32, i64)], out: &mut Vec<u64>) -> bool {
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
    let walk_d2: Vec<u64> = walk.iter().map(|o| o.2 as u64).collect();
    let mut hits = vec![0u64; k.min(walk.len()).max(1)];
    let mut best: Vec<i64> = vec![0; k];
    out.reserve(n * k);
    'points: for &(x, y) in &local {
        let own = cell((x, y));
        let dense = (start[own + 1] - start[own]) as usize * 4 >= c * c;
        if use_walk && dense {
            let b = ((y as usize + pad) * iw + x as usize + pad) as isize;
            if walk_nearest(&img, b, &lin, &walk_d2, k, &mut hits, out) {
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
        out.extend(best[..nb].iter().map(|&d2| d2 as u64));
    }
    true
}
