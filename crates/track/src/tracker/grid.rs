//! The tracker's pixel grids: the window's points on the sensor ([`PixelGrid`]: occupancy bitmap,
//! per-pixel point indices, neighbour counts for the scatter test and the body points), the previous
//! window's labels ([`LabelGrid`], [`LabelBits`]) that the touch test and the motion-compensated
//! vote read, the vote's exact rounding of a moved pixel ([`VoteStep`]), and the linked components
//! of the body points ([`components`]).

use super::*;

/// The window's points on the sensor's pixel grid (points rounded; points
/// off the sensor are left out): an occupancy bitmap, and, when the window's
/// labels are kept and the touch test asks, per pixel the index of the point
/// on it. One grid serves the scatter test (active 8-neighbours), the touch
/// test and the motion-compensated vote (the previous window's grid with its
/// labels, [`LabelGrid`], which the vote reads as per-label bitmaps) and the
/// body points (their neighbours counted on an
/// occupancy bitmap, 1 bit per pixel, small enough to stay in cache). The
/// allocations are kept across windows: a fill clears the bitmap, and the
/// per-pixel indices are cleared through the pixels the previous
/// [`PixelGrid::fill_cells`] set.
#[derive(Debug, Clone, Default)]
pub(super) struct PixelGrid {
    pub(super) w: usize,
    pub(super) h: usize,
    /// Point index + 1 per pixel (0: no point).
    pub(super) cell: Vec<u32>,
    /// The pixels set, in point order (the first point on each pixel).
    pub(super) set: Vec<u32>,
    /// Occupancy, `words` 64-bit words per row; pixel `x` is bit `x + 1`
    /// (a zero bit on either side of every row, and a spare word).
    pub(super) bits: Vec<u64>,
    pub(super) words: usize,
    /// Column and row of every point of the last fill (`u16::MAX`: off the grid).
    pub(super) at: Vec<[u16; 2]>,
}

impl PixelGrid {
    /// Puts `pts` on the `res` grid: their pixels and the occupancy bitmap.
    /// The per-pixel point indices ([`PixelGrid::fill_cells`]) are left stale
    /// until asked for. Returns whether some point is off the grid (every NaN or
    /// infinite one is).
    pub(super) fn fill(&mut self, res: Resolution, pts: &[[f64; 2]]) -> bool {
        let (w, h) = (res.width as usize, res.height as usize);
        if (w, h) != (self.w, self.h) {
            let words = (w + 2).div_ceil(64) + 1;
            *self =
                Self { w, h, cell: vec![0; w * h], set: Vec::new(), bits: vec![0; words * h], words, at: Vec::new() };
        } else {
            self.bits.fill(0);
        }
        self.at.clear();
        // (one extend of known length: no capacity check per point)
        let (w, h, words, bits) = (self.w, self.h, self.words, &mut self.bits);
        let mut off = false;
        self.at.extend(pts.iter().map(|&p| match (pixel_of(p[0], w), pixel_of(p[1], h)) {
            (Some(x), Some(y)) => {
                bits[y * words + (x + 1) / 64] |= 1 << ((x + 1) % 64);
                [x as u16, y as u16]
            }
            _ => {
                off = true;
                [u16::MAX; 2]
            }
        }));
        off
    }

    /// The per-pixel point indices of the last fill (the first point on a
    /// pixel holds it), for [`LabelGrid`]; the previous ones are cleared.
    pub(super) fn fill_cells(&mut self) {
        for &c in &self.set {
            self.cell[c as usize] = 0;
        }
        self.set.clear();
        for (i, &[x, y]) in self.at.iter().enumerate() {
            if x != u16::MAX {
                let c = y as usize * self.w + x as usize;
                if self.cell[c] == 0 {
                    self.cell[c] = i as u32 + 1;
                    self.set.push(c as u32);
                }
            }
        }
    }

    /// The column and row of `p` (rounded), `None` off the grid.
    pub(super) fn xy(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        Some((pixel_of(p[0], self.w)?, pixel_of(p[1], self.h)?))
    }

    /// The point on pixel `c`.
    pub(super) fn point(&self, c: usize) -> Option<usize> {
        self.cell[c].checked_sub(1).map(|i| i as usize)
    }

    /// The points on the (up to 8) pixels around pixel `c`.
    pub(super) fn neighbours(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = (c % self.w, c / self.w);
        let (x0, x1) = (x.saturating_sub(1), (x + 1).min(self.w - 1));
        let (y0, y1) = (y.saturating_sub(1), (y + 1).min(self.h - 1));
        (y0..=y1)
            .flat_map(move |yy| (x0..=x1).map(move |xx| yy * self.w + xx))
            .filter(move |&n| n != c)
            .filter_map(|n| self.point(n))
    }

    /// How many of the (up to 8) pixels around pixel `(x, y)` hold a point
    /// (on the occupancy bitmap).
    #[inline]
    pub(super) fn count_neighbours(&self, x: usize, y: usize) -> usize {
        // Bits x .. x + 2 of a row are the pixels x - 1 ..= x + 1, read from two words (every
        // row has a spare last word); in the pixel's own row only x - 1 and x + 1 count.
        let (i, sh) = (x / 64, x % 64);
        let three = |row: usize, mask: u64| {
            let k = row * self.words + i;
            let v = ((self.bits[k] as u128 | (self.bits[k + 1] as u128) << 64) >> sh) as u64;
            (v & mask).count_ones() as usize
        };
        let mut n = three(y, 0b101);
        if y > 0 {
            n += three(y - 1, 0b111);
        }
        if y + 1 < self.h {
            n += three(y + 1, 0b111);
        }
        n
    }

    /// How many pixels of the 5 x 5 around pixel `(x, y)`, itself included, hold a point (on the
    /// occupancy bitmap; pixels off the grid hold none).
    pub(super) fn count_5x5(&self, x: usize, y: usize) -> usize {
        let mut n = 0;
        for yy in y.saturating_sub(2)..(y + 3).min(self.h) {
            for xx in x.saturating_sub(2)..(x + 3).min(self.w) {
                n += (self.bits[yy * self.words + (xx + 1) / 64] >> ((xx + 1) % 64) & 1) as usize;
            }
        }
        n
    }

    /// The pixels holding a point with at least `at_least` (1 to 8) points among their 8
    /// neighbours, as a bitmap laid out like the occupancy's (pixel `x` of row `y` at bit `x + 1`
    /// of the row's words): the 8 neighbour bitmaps of a word are summed bit-sliced (carry-save
    /// adders into a 4-bit count per pixel) and the count compared with `at_least` the same way,
    /// 64 pixels at a time; a word without a point is not computed (it is 0).
    pub(super) fn neighbour_mask(&self, at_least: usize) -> Vec<u64> {
        let (wpr, h) = (self.words, self.h);
        let mut out = vec![0u64; self.bits.len()];
        let row = |y: usize| &self.bits[y * wpr..(y + 1) * wpr];
        let zero = vec![0u64; wpr];
        // a full adder on 64 lanes: (sum, carry)
        let add3 = |a: u64, b: u64, c: u64| (a ^ b ^ c, (a & b) | (c & (a ^ b)));
        let k = at_least as u64;
        for y in 0..h {
            let above = if y > 0 { row(y - 1) } else { &zero[..] };
            let below = if y + 1 < h { row(y + 1) } else { &zero[..] };
            let here = row(y);
            // the row's bits seen from one pixel to the left (west) and to the right (east)
            let west = |r: &[u64], j: usize| r[j] << 1 | if j > 0 { r[j - 1] >> 63 } else { 0 };
            let east = |r: &[u64], j: usize| r[j] >> 1 | if j + 1 < wpr { r[j + 1] << 63 } else { 0 };
            for j in 0..wpr {
                if here[j] == 0 {
                    continue;
                }
                let (s1, c1) = add3(west(above, j), above[j], east(above, j));
                let (s2, c2) = add3(west(below, j), below[j], east(below, j));
                let (wh, eh) = (west(here, j), east(here, j));
                let (s3, c3) = (wh ^ eh, wh & eh);
                let (b0, c4) = add3(s1, s2, s3);
                // four carries of weight 2
                let (t, c5) = add3(c1, c2, c3);
                let (b1, c6) = (t ^ c4, t & c4);
                let (b2, b3) = (c5 ^ c6, c5 & c6);
                // count >= k, most significant bit first
                let (mut gt, mut eq) = (0u64, !0u64);
                for (i, bit) in [b3, b2, b1, b0].into_iter().enumerate() {
                    if k >> (3 - i) & 1 == 0 {
                        gt |= eq & bit;
                        eq &= !bit;
                    } else {
                        eq &= bit;
                    }
                }
                out[y * wpr + j] = (gt | eq) & here[j];
            }
        }
        out
    }

    /// Whether pixel `(x, y)` is set in a bitmap of [`PixelGrid::neighbour_mask`]'s layout.
    pub(super) fn mask_get(&self, mask: &[u64], x: usize, y: usize) -> bool {
        mask[y * self.words + (x + 1) / 64] >> ((x + 1) % 64) & 1 == 1
    }

    /// Whether the pixel of `p` has a point among its 8 neighbours.
    pub(super) fn has_neighbour(&self, p: [f64; 2]) -> bool {
        self.xy(p).is_some_and(|(x, y)| self.count_neighbours(x, y) > 0)
    }

    /// Fraction of the points `members` of `pts` (a deterministic sample of
    /// at most [`ADJACENT_SAMPLE`]) that have an active pixel among their 8
    /// neighbours; 0 for no members.
    pub(super) fn adjacent_fraction(&self, pts: &[[f64; 2]], members: &[usize]) -> f64 {
        if members.is_empty() {
            return 0.0;
        }
        let step = members.len().div_ceil(ADJACENT_SAMPLE);
        let (mut n, mut adjacent) = (0usize, 0usize);
        for &m in members.iter().step_by(step) {
            n += 1;
            adjacent += usize::from(self.has_neighbour(pts[m]));
        }
        adjacent as f64 / n as f64
    }
}

/// The previous window's points ([`PixelGrid`]) with their labels, when kept
/// (`kept`: the window may track a group, see the end of [`Tracker::step`]).
/// The grid's per-pixel point indices are filled when first asked for
/// ([`LabelGrid::cells`]; `cells`: they are), not when the window is kept: the
/// votes read per-label bitmaps ([`LabelGrid::label_bits`]), and only the
/// touch test reads labels by pixel.
#[derive(Debug, Clone, Default)]
pub(super) struct LabelGrid {
    pub(super) grid: PixelGrid,
    pub(super) labels: Vec<u32>,
    pub(super) kept: bool,
    pub(super) cells: bool,
}

impl LabelGrid {
    /// Fills the grid's per-pixel point indices unless they are already.
    pub(super) fn cells(&mut self) {
        if !self.cells {
            self.grid.fill_cells();
            self.cells = true;
        }
    }

    /// How many pixels labelled `a` have an 8-neighbour labelled `b`
    /// (counting stops at `enough`).
    pub(super) fn touching(&mut self, a: u32, b: u32, enough: usize) -> usize {
        self.cells();
        let mut n = 0;
        for &c in &self.grid.set {
            let c = c as usize;
            if self.grid.point(c).is_some_and(|i| self.labels[i] == a)
                && self.grid.neighbours(c).any(|j| self.labels[j] == b)
            {
                n += 1;
                if n >= enough {
                    return n;
                }
            }
        }
        n
    }

    /// The label of the point on the pixel of `p` (0: none); the cells must be filled
    /// ([`LabelGrid::cells`]).
    #[cfg(test)]
    pub(super) fn get(&self, p: [f64; 2]) -> u32 {
        debug_assert!(self.cells);
        self.grid.xy(p).and_then(|(x, y)| self.grid.point(y * self.grid.w + x)).map_or(0, |i| self.labels[i])
    }

    /// The pixels whose label is `id` (a pixel's label is its first point's, as the tests'
    /// `LabelGrid::get` reads it; `id` is a track's, never the 0 of pixels without a point), as
    /// a bitmap.
    pub(super) fn label_bits(&mut self, id: u32) -> LabelBits {
        // (the points in order, with their labels: no read from the per-pixel table unless some
        // pixel has more than one point, when only the first holds it; the occupancy bitmap has
        // a bit per pixel with points)
        let g = &self.grid;
        let pixels: u32 = g.bits.iter().map(|w| w.count_ones()).sum();
        let all_first = pixels as usize == g.at.iter().filter(|a| a[0] != u16::MAX).count();
        if !all_first {
            self.cells();
        }
        let g = &self.grid;
        let wpr = g.w.div_ceil(64);
        let mut bits = vec![0u64; wpr * g.h];
        if all_first && g.w > 0 && g.h > 0 {
            // (branch-free: the labels of the points in order follow no pattern; a point off the
            // grid ORs a zero into the first word)
            for (&[x, y], &l) in g.at.iter().zip(&self.labels) {
                let on = x != u16::MAX && l == id;
                let (x, y) = (usize::from(x) * usize::from(on), usize::from(y) * usize::from(on));
                bits[y * wpr + x / 64] |= u64::from(on) << (x % 64);
            }
        } else {
            for (i, (&[x, y], &l)) in g.at.iter().zip(&self.labels).enumerate() {
                let (x, y) = (x as usize, y as usize);
                if l == id && x != usize::from(u16::MAX) && g.cell[y * g.w + x] as usize == i + 1 {
                    bits[y * wpr + x / 64] |= 1 << (x % 64);
                }
            }
        }
        LabelBits { w: g.w, h: g.h, wpr, bits }
    }
}

/// The pixels of one label of a [`LabelGrid`], one bit each: the motion-compensated vote looks
/// up two of them per point, and a sensor's bitmap (11 KiB for a DAVIS346) stays in cache where
/// the grid's per-pixel point table (350 KiB) and then the labels are two reads from afar.
#[derive(Debug, Clone)]
pub(super) struct LabelBits {
    pub(super) w: usize,
    pub(super) h: usize,
    /// Words per row.
    pub(super) wpr: usize,
    pub(super) bits: Vec<u64>,
}

impl LabelBits {
    /// Whether the pixel of `[p[0] - d[0], p[1] - d[1]]` has the label, for `p` on pixel `at`
    /// exactly (a whole-number point) and `steps` = [`VoteStep::of`] of `d`'s two coordinates:
    /// the pixel is found without rounding.
    #[inline]
    pub(super) fn has_moved(&self, p: [f64; 2], at: [u16; 2], steps: &[VoteStep; 2]) -> bool {
        let (x, y) = (steps[0].pixel(p[0], at[0]), steps[1].pixel(p[1], at[1]));
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let (x, y) = (x as usize, y as usize);
            self.bits[y * self.wpr + x / 64] >> (x % 64) & 1 == 1
        } else {
            false
        }
    }

    /// Whether the pixel of `q` (rounded as [`pixel_of`] does) has the label.
    pub(super) fn has_at(&self, q: [f64; 2]) -> bool {
        match (pixel_of(q[0], self.w), pixel_of(q[1], self.h)) {
            (Some(x), Some(y)) => self.bits[y * self.wpr + x / 64] >> (x % 64) & 1 == 1,
            _ => false,
        }
    }
}

/// How a whole number `p` (at most `u16::MAX`, a pixel) minus a displacement `d` rounds (as in
/// [`pixel_of`]: half away from zero), worked out once per displacement: with `-d = floor(-d) +
/// f`, `f` in `[0, 1)`, the exact `p - d` is `p + floor(-d) + f`.
///
/// - `f` more than 1e-9 from 0.5: it rounds to `p + floor(-d)`, plus one when `f > 0.5`, and
///   so does the computed `p - d` (off by at most half an ulp of a magnitude below 2^21, 2^-32;
///   rounding changes only at halves);
/// - `f` exactly 0.5: `p - d` is exact (a half below 2^21 in magnitude) and rounds up when
///   positive (`p > d`), down when negative;
/// - otherwise (or `d` at or beyond 2^20 in magnitude) it is rounded as it is.
#[derive(Debug, Clone, Copy)]
pub(super) enum VoteStep {
    /// `p + offset`.
    Offset(i64),
    /// `p + floor(-d)`, plus one when `p > d`.
    Half { floor: i64, d: f64 },
    /// Round `p - d` itself.
    Round(f64),
}

impl VoteStep {
    pub(super) fn of(d: f64) -> VoteStep {
        if d.abs() >= f64::from(1u32 << 20) || d.is_nan() {
            return VoteStep::Round(d);
        }
        let fl = (-d).floor();
        let f = -d - fl;
        if f == 0.5 {
            VoteStep::Half { floor: fl as i64, d }
        } else if (f - 0.5).abs() > 1e-9 {
            VoteStep::Offset(fl as i64 + i64::from(f > 0.5))
        } else {
            VoteStep::Round(d)
        }
    }

    /// The pixel (possibly off the grid: negative or too large) of `p - d`, `p` = `at` exactly.
    #[inline]
    pub(super) fn pixel(self, p: f64, at: u16) -> i64 {
        match self {
            VoteStep::Offset(o) => i64::from(at) + o,
            VoteStep::Half { floor, d } => i64::from(at) + floor + i64::from(p > d),
            VoteStep::Round(d) => {
                // (as pixel_of, on an unbounded axis; NaN and huge values fall off the grid)
                let v = p - d;
                if v.abs() < F64_ALL_INTEGERS {
                    let t = v as i64;
                    let f = v - t as f64;
                    t + i64::from(f >= 0.5) - i64::from(f <= -0.5)
                } else {
                    -1
                }
            }
        }
    }
}

/// The linked components of the body points: the sensor is cut into square
/// cells of side `s` px, and body points in the same or in 8-adjacent cells
/// are linked (so points at most `s` px apart on each axis always are, points
/// more than `2 s - 1` px apart only through others); a component is a chain
/// of links. Per point of the grid's last fill (`body` flags them), its component's number (`u32::MAX`: not a body point
/// or off the grid), numbered from 0 in the order of first appearance.
pub(super) fn components(grid: &PixelGrid, body: &[bool], s: usize) -> Vec<u32> {
    let s = s.max(1);
    let (cw, ch) = (grid.w.div_ceil(s), grid.h.div_ceil(s));
    // Cell column and row of every pixel column and row (no division per point).
    let (cx, cy): (Vec<usize>, Vec<usize>) =
        ((0..grid.w).map(|x| x / s).collect(), (0..grid.h).map(|y| y / s).collect());
    let mut parent: Vec<u32> = vec![u32::MAX; cw * ch];
    // The occupied cells (the loops below visit these, not the whole sensor).
    let mut occupied: Vec<u32> = Vec::new();
    // Per point its cell (u32::MAX: not body or off the grid).
    let mut cell = vec![u32::MAX; grid.at.len()];
    for ((k, &[x, y]), &b) in cell.iter_mut().zip(&grid.at).zip(body) {
        if b && x != u16::MAX {
            let c = cy[y as usize] * cw + cx[x as usize];
            if parent[c] == u32::MAX {
                parent[c] = c as u32;
                occupied.push(c as u32);
            }
            *k = c as u32;
        }
    }
    fn root(parent: &mut [u32], mut i: usize) -> usize {
        while parent[i] as usize != i {
            parent[i] = parent[parent[i] as usize];
            i = parent[i] as usize;
        }
        i
    }
    // (a union makes the smaller root the root: every component's root is its smallest cell,
    // whatever the order of the unions)
    for &c in &occupied {
        let c = c as usize;
        let (x, y) = (c % cw, c / cw);
        // The occupied neighbours after c in raster order.
        let mut next = [None; 4];
        if x + 1 < cw {
            next[0] = Some(c + 1);
        }
        if y + 1 < ch {
            next[1] = Some(c + cw);
            if x > 0 {
                next[2] = Some(c + cw - 1);
            }
            if x + 1 < cw {
                next[3] = Some(c + cw + 1);
            }
        }
        for n in next.into_iter().flatten() {
            if parent[n] != u32::MAX {
                let (a, b) = (root(&mut parent, c), root(&mut parent, n));
                if a != b {
                    parent[a.max(b)] = a.min(b) as u32;
                }
            }
        }
    }
    // Every occupied cell points at its root, then the roots are numbered in
    // the order the points first reach them.
    for &c in &occupied {
        parent[c as usize] = root(&mut parent, c as usize) as u32;
    }
    let mut number = vec![u32::MAX; cw * ch];
    let mut count = 0u32;
    // (in place: each point's cell becomes its component's number)
    for c in cell.iter_mut().filter(|c| **c != u32::MAX) {
        let r = parent[*c as usize] as usize;
        if number[r] == u32::MAX {
            number[r] = count;
            count += 1;
        }
        *c = number[r];
    }
    cell
}

/// The component ([`components`]) holding most of the body points among
/// `members` (ties: the smallest number); `None` without body points.
pub(super) fn dominant(comp: &[u32], members: &[usize]) -> Option<u32> {
    dominant_of(&component_counts(comp, members.iter().copied()))
}

/// [`dominant`] from the `(component, points)` counts of [`component_counts`].
pub(super) fn dominant_of(counts: &[(u32, usize)]) -> Option<u32> {
    counts.iter().max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0))).map(|e| e.0)
}

/// `(component, points)` for the components ([`components`]) of the body points among `points`
/// (the others have none), in order of first appearance; few entries, so a list.
pub(super) fn component_counts(comp: &[u32], points: impl Iterator<Item = usize>) -> Vec<(u32, usize)> {
    let mut counts: Vec<(u32, usize)> = Vec::new();
    for c in points.map(|p| comp[p]).filter(|&c| c != u32::MAX) {
        match counts.iter_mut().find(|e| e.0 == c) {
            Some(e) => e.1 += 1,
            None => counts.push((c, 1)),
        }
    }
    counts
}

/// The linked components (`comp`, as [`components`] numbers them) holding at least
/// [`ESTABLISHED_POINTS`] of `points` (body points; the others have no component).
pub(super) fn established_components(comp: &[u32], points: impl Iterator<Item = usize>) -> usize {
    component_counts(comp, points).iter().filter(|e| e.1 >= ESTABLISHED_POINTS).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracker::tests::*;

    /// The grid's 8-neighbour counts equal a brute-force count on every pixel, across 64-bit
    /// word boundaries and at the sensor's edges.
    #[test]
    fn grid_neighbour_counts_match_brute_force() {
        let res = Resolution::new(131, 7);
        let mut state = 7u64;
        let mut pts: Vec<[f64; 2]> = Vec::new();
        for y in 0..7 {
            for x in 0..131 {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                // a quarter of the pixels at random, whole columns at the word boundaries and the
                // edges, and a full block (counts up to 8)
                let block = (1..=5).contains(&y) && (90..100).contains(&x);
                if state >> 62 == 0 || x == 0 || x == 130 || x == 63 || x == 64 || block {
                    pts.push([x as f64, y as f64]);
                }
            }
        }
        let on: std::collections::HashSet<(i64, i64)> = pts.iter().map(|p| (p[0] as i64, p[1] as i64)).collect();
        let mut grid = PixelGrid::default();
        grid.fill(res, &pts);
        for y in 0..7i64 {
            for x in 0..131i64 {
                let want = (-1..=1)
                    .flat_map(|dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
                    .filter(|&q| q != (x, y) && on.contains(&q))
                    .count();
                assert_eq!(grid.count_neighbours(x as usize, y as usize), want, "pixel ({x}, {y})");
            }
        }
        // the bit-sliced masks agree with the counts for every threshold (at the points' pixels)
        for k in 1..=8 {
            let mask = grid.neighbour_mask(k);
            for y in 0..7 {
                for x in 0..131 {
                    let want = on.contains(&(x as i64, y as i64)) && grid.count_neighbours(x, y) >= k;
                    assert_eq!(grid.mask_get(&mask, x, y), want, "k {k}, pixel ({x}, {y})");
                }
            }
        }
    }

    /// Each label's bitmap read at `p - d` through the vote steps says what the label grid read
    /// at the plainly rounded `p - d` does, for whole-number points on and off the grid and
    /// displacements at, near and away from halves.
    #[test]
    fn moved_label_lookup_matches_rounding() {
        let res = Resolution::new(40, 30);
        let pts: Vec<[f64; 2]> = (0..30).flat_map(|y| (0..40).map(move |x| [x as f64, y as f64])).collect();
        // (labels 1 to 5 in stripes, so that every bitmap has pixels on many rows and columns)
        let mut g = LabelGrid {
            labels: (0..pts.len() as u32).map(|i| 1 + i % 37 % 5).collect(),
            kept: true,
            ..LabelGrid::default()
        };
        g.grid.fill(res, &pts);
        g.cells();
        let mut uniform = crate::test_rng::uniform(3u64);
        // points beyond the grid on either side: their own pixels are off it, so the lookups
        // are made from a grid of the larger sensor
        let wide: Vec<[f64; 2]> = (0..60).flat_map(|y| (0..70).map(move |x| [x as f64, y as f64])).collect();
        let mut big = PixelGrid::default();
        big.fill(Resolution::new(70, 60), &wide);
        for k in 0..300 {
            let d = match k % 5 {
                0 => [uniform(-5.0, 5.0), uniform(-5.0, 5.0)],
                1 => [0.5, -1.5],
                2 => [2.5 + 1e-12, -0.5 - 3e-10],
                3 => [-35.5, 20.5],
                _ => [uniform(-3.0, 3.0).round() + 0.5 + uniform(-2e-9, 2e-9), 0.0],
            };
            let steps = [VoteStep::of(d[0]), VoteStep::of(d[1])];
            let maps: Vec<(u32, LabelBits)> = (0..=6).map(|id| (id, g.label_bits(id))).collect();
            for (id, bits) in maps {
                for (i, &p) in wide.iter().enumerate() {
                    let at = big.at[i];
                    let q = [p[0] - d[0], p[1] - d[1]];
                    let want = g.get(q) == id && id != 0;
                    assert_eq!(bits.has_moved(p, at, &steps), want, "{p:?} - {d:?}, label {id}");
                    assert_eq!(bits.has_at(q), want, "{q:?}, label {id}");
                }
            }
        }
    }

    /// With several points on a pixel the first one's label is the pixel's, in the bitmaps as in
    /// the grid; points off the grid are in none.
    #[test]
    fn label_bits_take_each_pixels_first_point() {
        let res = Resolution::new(70, 3);
        let pts = [[1.0, 1.0], [1.0, 1.0], [65.0, 2.0], [2.0, 0.0], [65.0, 2.0], [-4.0, 1.0], [2.0, 0.0]];
        let mut g = LabelGrid { labels: vec![1, 2, 2, 1, 1, 1, 2], kept: true, ..LabelGrid::default() };
        g.grid.fill(res, &pts);
        g.cells();
        let none = [VoteStep::of(0.0), VoteStep::of(0.0)];
        for id in [1, 2] {
            let bits = g.label_bits(id);
            for y in 0..3u16 {
                for x in 0..70u16 {
                    let p = [f64::from(x), f64::from(y)];
                    assert_eq!(bits.has_moved(p, [x, y], &none), g.get(p) == id, "label {id} at {p:?}");
                    assert_eq!(bits.has_at([p[0] + 0.3, p[1] - 0.4]), g.get(p) == id, "label {id} near {p:?}");
                }
            }
        }
        assert!(g.label_bits(1).has_moved([1.0, 1.0], [1, 1], &none));
        assert!(g.label_bits(2).has_moved([65.0, 2.0], [65, 2], &none));
        // one point per pixel (the bitmaps' other loop), some off the grid
        let pts = [[-4.0, 1.0], [1.0, 1.0], [65.0, 2.0], [70.0, 0.0], [0.0, 0.0], [2.0, -1.0]];
        let mut g = LabelGrid { labels: vec![1, 2, 1, 1, 1, 2], kept: true, ..LabelGrid::default() };
        g.grid.fill(res, &pts);
        g.cells();
        for id in [1, 2] {
            let bits = g.label_bits(id);
            let set: Vec<u64> = bits.bits.iter().map(|w| u64::from(w.count_ones())).collect();
            assert_eq!(set.iter().sum::<u64>(), if id == 1 { 2 } else { 1 }, "label {id}");
            for y in 0..3u16 {
                for x in 0..70u16 {
                    let p = [f64::from(x), f64::from(y)];
                    assert_eq!(bits.has_moved(p, [x, y], &none), g.get(p) == id, "label {id} at {p:?}");
                    assert_eq!(bits.has_at([p[0] + 0.3, p[1] - 0.4]), g.get(p) == id, "label {id} near {p:?}");
                }
            }
        }
    }

    /// The linked components against a plain search over the points (linked when their cells
    /// are 8-adjacent or the same), numbered in the order of first appearance, on random
    /// scatters of body and other points, some off the grid, for several cell sides.
    #[test]
    fn linked_components_match_a_plain_search() {
        let mut next = crate::test_rng::below(11u64);
        let res = Resolution::new(90, 70);
        for case in 0..40 {
            let n = 1 + next(400) as usize;
            let pts: Vec<[f64; 2]> =
                (0..n).map(|_| if next(20) == 0 { [-3.0, 5.0] } else { [next(90) as f64, next(70) as f64] }).collect();
            let body: Vec<bool> = (0..n).map(|_| next(4) != 0).collect();
            let mut g = PixelGrid::default();
            g.fill(res, &pts);
            for s in [1usize, 3, 4, 7] {
                let got = components(&g, &body, s);
                // the plain search: cells of the body points on the grid, linked when 8-adjacent
                let cell: Vec<Option<(i64, i64)>> = (0..n)
                    .map(|i| {
                        let [x, y] = g.at[i];
                        (body[i] && x != u16::MAX).then(|| (x as i64 / s as i64, y as i64 / s as i64))
                    })
                    .collect();
                let mut want = vec![u32::MAX; n];
                let mut count = 0;
                for i in 0..n {
                    if cell[i].is_none() || want[i] != u32::MAX {
                        continue;
                    }
                    let mut stack = vec![i];
                    want[i] = count;
                    while let Some(a) = stack.pop() {
                        let ca = cell[a].unwrap();
                        for b in 0..n {
                            if let Some(cb) = cell[b]
                                && want[b] == u32::MAX
                                && (ca.0 - cb.0).abs() <= 1
                                && (ca.1 - cb.1).abs() <= 1
                            {
                                want[b] = count;
                                stack.push(b);
                            }
                        }
                    }
                    count += 1;
                }
                assert_eq!(got, want, "case {case}, cell side {s}");
            }
        }
    }

    #[test]
    fn linked_components_bridge_small_gaps() {
        // Body points on three columns: x = 0 and x = 3 (a 2-pixel gap), and
        // x = 9 (a 5-pixel gap); every point has 2 body neighbours.
        let pts: Vec<[f64; 2]> = [0.0, 3.0, 9.0].iter().flat_map(|&x| (0..5).map(move |y| [x, y as f64])).collect();
        let mut g = PixelGrid::default();
        g.fill(RES, &pts);
        let body = vec![true; pts.len()];
        let c = components(&g, &body, 1);
        assert_eq!((c[0], c[5], c[10]), (0, 1, 2));
        let c = components(&g, &body, 4);
        assert_eq!((c[0], c[5], c[10]), (0, 0, 1));
        assert_eq!(dominant(&c, &[0, 5, 10, 11]), Some(0), "ties: the smallest");
        assert_eq!(dominant(&c, &[10, 11, 0]), Some(1));
    }
}
