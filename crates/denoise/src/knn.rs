//! Exact k-nearest-neighbour distances (the point itself counts as its own first neighbour, at
//! distance 0, as scikit-learn's `NearestNeighbors.kneighbors(X)` on the fitted `X`).
//!
//! Two implementations: one for distinct integer pixels, giving exact squared distances (the
//! lattice searches of `crate::lattice`; an occupancy image walked along integer offsets sorted by
//! distance as fallback and cross-check), and one for general `f64` points (a uniform grid
//! searched in rings of cells).

use std::sync::OnceLock;

/// Offsets within this radius are precomputed for the pixel search; farther neighbours are found
/// by a brute-force scan (only points with fewer than `k` pixels within this radius need it).
const MAX_R: i32 = 40;

/// `(dx, dy, dx^2 + dy^2)` with `dx^2 + dy^2 <= MAX_R^2`, sorted by squared distance.
fn offsets() -> &'static [(i32, i32, i64)] {
    static OFFS: OnceLock<Vec<(i32, i32, i64)>> = OnceLock::new();
    OFFS.get_or_init(|| {
        let mut v = Vec::new();
        for dy in -MAX_R..=MAX_R {
            for dx in -MAX_R..=MAX_R {
                let d2 = (dx * dx + dy * dy) as i64;
                if d2 <= (MAX_R * MAX_R) as i64 {
                    v.push((dx, dy, d2));
                }
            }
        }
        v.sort_by_key(|&(dx, dy, d2)| (d2, dy, dx));
        v
    })
}

/// Sorted squared distances to the `k` nearest pixels (self included) of every pixel, flattened
/// (`out[i * k .. (i + 1) * k]`). Pixels must be distinct; `k <= pixels.len()`.
#[cfg(test)]
pub(crate) fn knn_pixels(pixels: &[[u16; 2]], k: usize) -> Vec<u64> {
    let (mut rows, mut row_of) = (Vec::new(), Vec::new());
    knn_pixels_into(pixels, k, &mut rows, &mut row_of, &mut None);
    row_of.iter().flat_map(|&r| rows[r as usize * k..(r as usize + 1) * k].iter().copied()).collect()
}

/// [`knn_pixels`] as rows: `rows` receives rows of `k` sorted squared distances and `row_of` one
/// row index per pixel (input order); pixel `i`'s distances are
/// `rows[row_of[i] * k .. (row_of[i] + 1) * k]`. Pixels with the same distances may share a row
/// (the lattice search's dense pixels do, one row per neighbourhood shape; see
/// `crate::lattice::knn_lattice`). Both are cleared first, their allocations reused.
pub(crate) fn knn_pixels_into(
    pixels: &[[u16; 2]],
    k: usize,
    rows: &mut Vec<u64>,
    row_of: &mut Vec<u32>,
    occupied: &mut Option<crate::lattice::Occupied>,
) {
    rows.clear();
    row_of.clear();
    *occupied = None;
    if pixels.is_empty() || k == 0 {
        return;
    }
    if crate::lattice::knn_lattice(pixels, k, offsets(), rows, row_of, occupied) {
        return;
    }
    rows.clear();
    *rows = knn_pixels_walk(pixels, k, std::mem::take(rows));
    row_of.clear();
    row_of.extend(0..pixels.len() as u32);
}

/// The offset-walk kNN (fallback and cross-check of the bitset one).
pub(crate) fn knn_pixels_walk(pixels: &[[u16; 2]], k: usize, mut out: Vec<u64>) -> Vec<u64> {
    let (x0, y0, x1, y1) = crate::lattice::bounding_box(pixels);
    let pad = MAX_R as usize;
    let w = (x1 - x0) as usize + 1 + 2 * pad;
    let h = (y1 - y0) as usize + 1 + 2 * pad;
    let mut occ = vec![false; w * h];
    let at = |p: &[u16; 2]| (p[1] - y0) as usize + pad;
    let base = |p: &[u16; 2]| at(p) * w + (p[0] - x0) as usize + pad;
    for p in pixels {
        occ[base(p)] = true;
    }
    let offs = offsets();
    let lin: Vec<isize> = offs.iter().map(|&(dx, dy, _)| dy as isize * w as isize + dx as isize).collect();
    let mut scratch: Vec<i64> = Vec::new();
    for p in pixels {
        let b = base(p) as isize;
        let before = out.len();
        for (j, &o) in lin.iter().enumerate() {
            if occ[(b + o) as usize] {
                out.push(offs[j].2 as u64);
                if out.len() - before == k {
                    break;
                }
            }
        }
        if out.len() - before < k {
            // fewer than k pixels within MAX_R: brute force for this one
            out.truncate(before);
            scratch.clear();
            scratch.extend(pixels.iter().map(|q| {
                let dx = q[0] as i64 - p[0] as i64;
                let dy = q[1] as i64 - p[1] as i64;
                dx * dx + dy * dy
            }));
            scratch.select_nth_unstable(k - 1);
            scratch[..k].sort_unstable();
            out.extend(scratch[..k].iter().map(|&d2| d2 as u64));
        }
    }
    out
}

/// Sorted distances to the `k` nearest points (self included) of every point, flattened.
/// Coordinates must be finite; `k <= points.len()`. Distances are
/// `sqrt(sum of squared differences in dimension order)`.
pub(crate) fn knn_points<const D: usize>(points: &[[f64; D]], k: usize) -> Vec<f64> {
    let n = points.len();
    let mut out = Vec::with_capacity(n * k);
    if n == 0 || k == 0 {
        return out;
    }
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for p in points {
        for d in 0..D {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    // cell side: about k points per cell on average over the bounding box
    let mut vol = 1.0;
    let mut used = 0;
    for d in 0..D {
        let e = hi[d] - lo[d];
        if e > 0.0 {
            vol *= e;
            used += 1;
        }
    }
    let mut side = if used == 0 { 1.0 } else { (vol * k as f64 / n as f64).powf(1.0 / used as f64) };
    for d in 0..D {
        // keep the number of cells per axis bounded
        side = side.max((hi[d] - lo[d]) / 4096.0);
    }
    if !(side.is_finite() && side > 0.0) {
        side = 1.0;
    }
    let cell = |p: &[f64; D]| -> [i64; D] {
        let mut c = [0i64; D];
        for d in 0..D {
            c[d] = ((p[d] - lo[d]) / side).floor() as i64;
        }
        c
    };
    let cells: Vec<[i64; D]> = points.iter().map(cell).collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by(|&a, &b| cells[a as usize].cmp(&cells[b as usize]));
    let mut keys: Vec<[i64; D]> = Vec::new();
    let mut start: Vec<usize> = Vec::new();
    for (pos, &i) in order.iter().enumerate() {
        if keys.last() != Some(&cells[i as usize]) {
            keys.push(cells[i as usize]);
            start.push(pos);
        }
    }
    start.push(n);
    let mut max_c = [0i64; D];
    for c in &keys {
        for d in 0..D {
            max_c[d] = max_c[d].max(c[d]);
        }
    }
    let max_ring = max_c.iter().copied().max().unwrap_or(0) + 1;
    // Rings visit (2r + 1)^(D - 1) cells or more: when points lie along one axis of a wide grid
    // (events spread in time with `xyt`) almost all of them are empty, and ring after ring could
    // visit billions. Past this many cell visits for one point, every point is measured instead
    // (the same distances, so the same answer).
    let visit_limit = 4 * keys.len() + 64;
    let sq_dist = |p: &[f64; D], b: &[f64; D]| {
        let mut s = 0.0;
        for d in 0..D {
            let v = p[d] - b[d];
            s += v * v;
        }
        s
    };
    let mut cand: Vec<f64> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let c = cells[i];
        cand.clear();
        let mut r = 0i64;
        let mut visits = 0usize;
        loop {
            if visits > visit_limit {
                cand.clear();
                cand.extend(points.iter().map(|b| sq_dist(p, b)));
                break;
            }
            // visit the cells at Chebyshev distance exactly r: all combinations of the first
            // D - 1 offsets; along the last axis every offset when one of them is on the ring,
            // else only -r and +r
            let side_len = 2 * r + 1;
            let total = side_len.pow(D as u32 - 1);
            for code in 0..total {
                let mut q = c;
                let mut rem = code;
                let mut on_ring = false;
                for qd in q.iter_mut().take(D - 1) {
                    let o = rem % side_len - r;
                    rem /= side_len;
                    on_ring |= o.abs() == r;
                    *qd += o;
                }
                let last = c[D - 1];
                let mut visit = |z: i64, cand: &mut Vec<f64>| {
                    q[D - 1] = last + z;
                    visits += 1;
                    if let Ok(j) = keys.binary_search(&q) {
                        for &m in &order[start[j]..start[j + 1]] {
                            cand.push(sq_dist(p, &points[m as usize]));
                        }
                    }
                };
                if on_ring || r == 0 {
                    for z in -r..=r {
                        visit(z, &mut cand);
                    }
                } else {
                    visit(-r, &mut cand);
                    visit(r, &mut cand);
                }
            }
            if cand.len() >= k {
                let (_, kth, _) = cand.select_nth_unstable_by(k - 1, f64::total_cmp);
                let kth = *kth;
                // any point in ring r + 1 or beyond is farther than r * side
                let reach = r as f64 * side;
                if kth.sqrt() <= reach || r > max_ring {
                    break;
                }
            }
            r += 1;
        }
        cand.select_nth_unstable_by(k - 1, f64::total_cmp);
        let first = &mut cand[..k];
        first.sort_unstable_by(f64::total_cmp);
        out.extend(first.iter().map(|s| s.sqrt()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute<const D: usize>(pts: &[[f64; D]], k: usize) -> Vec<f64> {
        let mut out = Vec::new();
        for p in pts {
            let mut d: Vec<f64> = pts
                .iter()
                .map(|q| {
                    let mut s = 0.0;
                    for i in 0..D {
                        s += (p[i] - q[i]) * (p[i] - q[i]);
                    }
                    s.sqrt()
                })
                .collect();
            d.sort_by(f64::total_cmp);
            out.extend_from_slice(&d[..k]);
        }
        out
    }

    #[test]
    fn points_along_one_axis_of_a_wide_grid_are_quick_and_exact() {
        // events 1 ms apart in (x, y, t) with 1 px per microsecond: the grid is 1 x 1 x ~700
        // cells wide, and its rings used to visit billions of empty cells (a 10-minute hang)
        let pts: Vec<[f64; 3]> = (0..40).map(|i| [(i % 3) as f64, (i % 2) as f64, 1000.0 * i as f64]).collect();
        for k in [1, 10, 12, 40] {
            assert_eq!(knn_points(&pts, k), brute(&pts, k), "k {k}");
        }
        let line: Vec<[f64; 2]> = (0..300).map(|i| [0.0, (i * i) as f64]).collect();
        assert_eq!(knn_points(&line, 12), brute(&line, 12));
    }

    /// Brute-force k smallest squared distances of distinct pixels.
    fn brute_pixels(px: &[[u16; 2]], k: usize) -> Vec<u64> {
        let mut out = Vec::new();
        let mut d2: Vec<i64> = Vec::new();
        for p in px {
            d2.clear();
            d2.extend(px.iter().map(|q| {
                let (dx, dy) = (q[0] as i64 - p[0] as i64, q[1] as i64 - p[1] as i64);
                dx * dx + dy * dy
            }));
            d2.sort_unstable();
            out.extend(d2[..k].iter().map(|&v| v as u64));
        }
        out
    }

    /// Windows like the pipeline's: dense blobs (filled and half-filled) plus uniform noise on a
    /// 346 x 260 sensor, and the same spread over a 4000 x 3000 lattice (the cell search); k from
    /// 1 to 40 (beyond the 25-offset walk) and k = n for the smaller sets.
    #[test]
    fn lattice_knn_matches_brute_force_on_window_like_sets() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for case in 0..16 {
            let (w, h) = if case % 4 == 3 { (4000u16, 3000u16) } else { (346, 260) };
            let mut set = std::collections::BTreeSet::new();
            let blobs = rng.gen_range(1..4);
            for _ in 0..blobs {
                let (cx, cy) = (rng.gen_range(0..w), rng.gen_range(0..h));
                let r: i32 = rng.gen_range(3..20);
                let fill = if rng.gen_bool(0.5) { 1.0 } else { 0.5 };
                for dy in -r..=r {
                    for dx in -r..=r {
                        let (x, y) = (cx as i32 + dx, cy as i32 + dy);
                        if dx * dx + dy * dy <= r * r
                            && x >= 0
                            && y >= 0
                            && x < w as i32
                            && y < h as i32
                            && rng.gen_bool(fill)
                        {
                            set.insert((y as u16, x as u16));
                        }
                    }
                }
            }
            for _ in 0..rng.gen_range(0..800) {
                set.insert((rng.gen_range(0..h), rng.gen_range(0..w)));
            }
            let px: Vec<[u16; 2]> = set.into_iter().map(|(y, x)| [x, y]).collect();
            if px.is_empty() {
                continue;
            }
            let n = px.len();
            for k in [1, 12, 25, 26, 40, n] {
                if k > n || (k == n && n > 500) {
                    continue;
                }
                assert_eq!(knn_pixels(&px, k), brute_pixels(&px, k), "case {case}, n {n}, k {k}");
            }
            // in any input order (the table search visits the pixels in row-major order and
            // writes each one's row by its input index)
            let mut shuffled = px.clone();
            shuffled.shuffle(&mut rng);
            assert_eq!(knn_pixels(&shuffled, 12.min(n)), brute_pixels(&shuffled, 12.min(n)), "case {case}, shuffled");
        }
    }

    /// Uniform noise alone on a 346 x 260 sensor, from about 0.4 % to 1 % of the pixels: the
    /// square searches' half-sides spread over the short search's largest disks (h up to 22) and
    /// past them (the long search).
    #[test]
    fn sparse_noise_knn_matches_brute_force_around_the_largest_short_disks() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        for n in [350, 450, 550, 700, 900] {
            let mut set = std::collections::BTreeSet::new();
            while set.len() < n {
                set.insert((rng.gen_range(0..260u16), rng.gen_range(0..346u16)));
            }
            let px: Vec<[u16; 2]> = set.into_iter().map(|(y, x)| [x, y]).collect();
            for k in [12, 16] {
                assert_eq!(knn_pixels(&px, k), brute_pixels(&px, k), "n {n}, k {k}");
            }
        }
    }

    /// More than 2^16 pixels (a full 300 x 300 block) and isolated pixels whose square searches
    /// grow past half-side 128, where the squares' counts (taken modulo 2^16) can wrap.
    #[test]
    fn isolated_pixels_beside_a_block_of_more_than_65536() {
        let mut px: Vec<[u16; 2]> = (0..300u16).flat_map(|y| (0..300u16).map(move |x| [x, y])).collect();
        let lone = [[560u16, 150u16], [700, 10], [431, 299], [1000, 0]];
        px.extend(lone);
        let k = 12;
        let got = knn_pixels(&px, k);
        let n = px.len();
        for i in (n - lone.len()..n).chain([0, 299, 45_150]) {
            let mut d2: Vec<u64> = px
                .iter()
                .map(|q| {
                    let (dx, dy) = (q[0] as i64 - px[i][0] as i64, q[1] as i64 - px[i][1] as i64);
                    (dx * dx + dy * dy) as u64
                })
                .collect();
            d2.sort_unstable();
            assert_eq!(&got[i * k..(i + 1) * k], &d2[..k], "pixel {:?}", px[i]);
        }
    }

    #[test]
    fn pixel_and_grid_knn_match_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..30 {
            let n = rng.gen_range(12..400);
            let spread = if case % 3 == 0 { 200 } else { 30 };
            let mut set = std::collections::BTreeSet::new();
            while set.len() < n {
                set.insert((rng.gen_range(0..spread) as u16, rng.gen_range(0..spread / 2 + 1) as u16));
            }
            let px: Vec<[u16; 2]> = set.into_iter().map(|(x, y)| [x, y]).collect();
            let k = rng.gen_range(1..12.min(n) + 1);
            let f: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
            let want = brute(&f, k);
            let root = |d2: Vec<u64>| d2.into_iter().map(|v| (v as f64).sqrt()).collect::<Vec<f64>>();
            assert_eq!(root(knn_pixels(&px, k)), want, "case {case}");
            assert_eq!(root(knn_pixels_walk(&px, k, Vec::new())), want, "case {case} walk");
            assert_eq!(knn_points(&f, k), want, "case {case}");
            let f3: Vec<[f64; 3]> = f.iter().map(|p| [p[0], p[1], rng.gen_range(0.0..20.0)]).collect();
            assert_eq!(knn_points(&f3, k), brute(&f3, k), "case {case} 3-D");
        }
    }
}
