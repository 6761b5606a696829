//! eps from the k-distance elbow.
//!
//! The curve and the fallback rule are in [`elbow_eps`]'s documentation (public; this module is
//! not).

use crate::kneedle::{Knee, kneedle_convex_increasing, numpy_sum};
use crate::knn::{knn_pixels_into, knn_points};

/// How each point's `k` neighbour distances become one value of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveKind {
    /// Mean of the `k` sorted distances (self included) per point: the reference code's curve as
    /// it is described (the code as written computes [`CurveKind::ColumnMeans`]).
    #[default]
    MeanOfK,
    /// The `k`-th distance (self included): the textbook k-distance.
    KthNeighbour,
    /// The reference code as written (`calculate_eps_elbow_new` in the paper's `main.py`):
    /// `np.sort(d, axis=0)[:, ::-1]` sorts every neighbour column of the `n x k` distance matrix
    /// across the points on its own and reverses the columns, and `np.mean(d[:, 1:], axis=1)` then
    /// drops the `k`-th neighbour's column (not the point itself: its zero column stays) and
    /// averages the rest rank by rank. Value `i` of the curve is the mean over `j = 0..k-1`
    /// (self first) of the `i`-th smallest distance to the `j`-th neighbour: one number per rank,
    /// mixing the distances of different points, ascending as it comes. numpy's summation order
    /// (columns `k - 2` down to 0, pairwise), so the values are bit-identical to the reference's.
    /// A completely filled region gives `(0 + 4 + 4 sqrt 2 + 2 x 2) / 11 = 1.24` px where
    /// [`CurveKind::MeanOfK`] gives 1.30 (the per-point mean is how the reference is described;
    /// the code computes this). With one point (`k` capped at 1) the curve is `[0]`.
    ColumnMeans,
}

impl CurveKind {
    /// Every kind, in the order of [`CurveKind::elbow_name`]'s list.
    pub const ALL: [CurveKind; 3] = [CurveKind::MeanOfK, CurveKind::KthNeighbour, CurveKind::ColumnMeans];

    /// The name of the elbow eps with this curve in configurations and on command lines:
    /// `elbow` (the mean), `elbow-kth` or `elbow-columns`.
    pub fn elbow_name(self) -> &'static str {
        match self {
            CurveKind::MeanOfK => "elbow",
            CurveKind::KthNeighbour => "elbow-kth",
            CurveKind::ColumnMeans => "elbow-columns",
        }
    }

    /// The kind whose [`CurveKind::elbow_name`] is `name`.
    pub fn from_elbow_name(name: &str) -> Option<CurveKind> {
        CurveKind::ALL.into_iter().find(|k| k.elbow_name() == name)
    }
}

/// Parameters of the elbow rule (defaults: the reference code's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElbowParams {
    /// Neighbours per point, the point itself included (reference: 12). At least 2.
    pub k: usize,
    /// Curve kind (default [`CurveKind::MeanOfK`]; the reference code as written:
    /// [`CurveKind::ColumnMeans`]).
    pub curve: CurveKind,
    /// Kneedle sensitivity `S` (reference: 1.0). Finite and `>= 0`.
    pub sensitivity: f64,
    /// Degree of kneed's polynomial smoothing (kneed's default: 7). 1 to 15.
    pub degree: usize,
    /// Percentile (0 to 100) of the curve that caps eps and serves as the fallback (default 90).
    pub cap_percentile: f64,
    /// When DBSCAN runs on pixels ([`crate::Space::Pixels`]): raise an elbow eps below
    /// [`lattice_floor_for`]`(MinPts)` to that floor, the radius below which not even a fully
    /// active pixel neighbourhood is a core point. On dense windows the elbow lands near 1.5 px,
    /// where DBSCAN with MinPts 10 would remove every pixel. Default `false`: the reference code
    /// has no floor. Either way an elbow eps that is not a finite number `> 0` (the curve of a
    /// one-pixel window is 0) becomes the floor, or 1 px. Reported per window as `lattice_floor`
    /// ([`crate::PixelReport`], [`crate::WindowReport`]).
    pub lattice_floor: bool,
}

impl Default for ElbowParams {
    fn default() -> Self {
        Self {
            k: 12,
            curve: CurveKind::MeanOfK,
            sensitivity: 1.0,
            degree: 7,
            cap_percentile: 90.0,
            lattice_floor: false,
        }
    }
}

/// Why the elbow's knee was not used.
#[derive(Debug, Clone, PartialEq)]
pub enum Fallback {
    /// Fewer points than `max(k, degree + 1)`.
    TooFewPoints {
        /// Points in the window.
        n: usize,
        /// Points needed.
        needed: usize,
    },
    /// kneed finds no knee (flat curve, or no threshold crossing).
    NoKnee,
    /// The knee's value is above the cap: it lies in the noise tail.
    KneeInNoiseTail {
        /// The knee kneed found.
        knee: Knee,
        /// The knee of the curve's part at or below the cap, if it has one (then eps is its value).
        retry: Option<Knee>,
    },
}

impl Fallback {
    /// Short name for reports: `too-few-points`, `no-knee` or `knee-in-noise-tail`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Fallback::TooFewPoints { .. } => "too-few-points",
            Fallback::NoKnee => "no-knee",
            Fallback::KneeInNoiseTail { .. } => "knee-in-noise-tail",
        }
    }
}

/// `short-name: what happened`, for reports read by people (`knee-in-noise-tail: the knee 7.312
/// (index 2901) lies above the cap; eps is the knee of the curve at or below it, 3.204 (index
/// 2750)`).
impl std::fmt::Display for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = self.as_str();
        match self {
            Fallback::TooFewPoints { n, needed } => write!(f, "{name}: {n} points, the elbow needs {needed}"),
            Fallback::NoKnee => write!(f, "{name}: the curve has no knee"),
            Fallback::KneeInNoiseTail { knee, retry } => {
                write!(f, "{name}: the knee {:.3} (index {}) lies above the cap; ", knee.value, knee.index)?;
                match retry {
                    Some(r) => {
                        write!(f, "eps is the knee of the curve at or below it, {:.3} (index {})", r.value, r.index)
                    }
                    None => write!(f, "eps is the cap"),
                }
            }
        }
    }
}

/// What the elbow rule chose for one window.
#[derive(Debug, Clone, PartialEq)]
pub struct ElbowReport {
    /// The eps chosen.
    pub eps: f64,
    /// The knee kneed found, if any (also when it was rejected).
    pub knee: Option<Knee>,
    /// The cap (the curve's `cap_percentile`-th percentile; 0 for an empty curve).
    pub cap: f64,
    /// Which fallback applied, `None` when eps is the knee's value.
    pub fallback: Option<Fallback>,
}

/// The smallest eps at which a completely filled integer lattice gives every pixel at least
/// `min_pts` neighbours (itself included): below it, DBSCAN on pixels finds no core point at all
/// (for example an elbow eps of 1.6 with MinPts 10: the 3 x 3 disk holds only 9 pixels).
/// 0 for `min_pts <= 1`. A `min_pts` above [`crate::MAX_MIN_PTS`] (which the DBSCAN parameters
/// refuse) is taken as that bound.
pub fn lattice_eps_floor(min_pts: usize) -> f64 {
    let m = min_pts.clamp(1, crate::MAX_MIN_PTS) as u64;
    // lattice points within squared distance `d2` of a pixel, itself included (Gauss's circle)
    let within = |d2: u64| -> u64 {
        let r = d2.isqrt();
        (0..=r).map(|dx| (2 * (d2 - dx * dx).isqrt() + 1) * if dx == 0 { 1 } else { 2 }).sum()
    };
    // the m-th smallest squared distance: the least d2 with at least m points within it (the
    // disk of squared radius m holds more than m points)
    let (mut lo, mut hi) = (0u64, m);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if within(mid) >= m { hi = mid } else { lo = mid + 1 }
    }
    (lo as f64).sqrt()
}

/// The floor [`ElbowParams::lattice_floor`] applies: [`lattice_eps_floor`]`(min_pts)`, and at
/// least 1 px (the pixel spacing: a smaller eps joins no two pixels).
pub fn lattice_floor_for(min_pts: usize) -> f64 {
    lattice_eps_floor(min_pts).max(1.0)
}

/// The eps DBSCAN on pixels uses for an elbow eps `eps` (see [`ElbowParams::lattice_floor`]) and,
/// when it differs, the value it was raised to: the floor when `floor` is on and `eps` is below
/// it; an eps that is not a finite number `> 0` (the curve of a one-pixel window is 0) becomes
/// the floor, or 1 px without it.
pub fn apply_lattice_floor(eps: f64, floor: bool, min_pts: usize) -> (f64, Option<f64>) {
    let f = if floor { lattice_floor_for(min_pts) } else { 1.0 };
    if (floor && eps < f) || !(eps.is_finite() && eps > 0.0) { (f, Some(f)) } else { (eps, None) }
}

/// numpy's `percentile(a, p)` with the default "linear" method, for sorted `a`.
pub fn percentile_sorted(a: &[f64], p: f64) -> f64 {
    let n = a.len();
    if n == 0 {
        return f64::NAN;
    }
    let q = p / 100.0;
    let vi = (n - 1) as f64 * q;
    let prev = vi.floor().clamp(0.0, (n - 1) as f64);
    let gamma = vi - vi.floor();
    let i = prev as usize;
    let j = (i + 1).min(n - 1);
    let (lo, hi) = (a[i], a[j]);
    if vi <= 0.0 {
        return a[0];
    }
    if vi >= (n - 1) as f64 {
        return a[n - 1];
    }
    let diff = hi - lo;
    if gamma >= 0.5 { hi - diff * (1.0 - gamma) } else { lo + diff * gamma }
}

fn reduce(knn: &[f64], k: usize, kind: CurveKind) -> Vec<f64> {
    let curve: Vec<f64> = match kind {
        CurveKind::MeanOfK => knn.chunks_exact(k).map(|c| numpy_sum(c) / k as f64).collect(),
        CurveKind::KthNeighbour => knn.chunks_exact(k).map(|c| c[k - 1]).collect(),
        CurveKind::ColumnMeans => {
            let columns = (0..k.saturating_sub(1))
                .map(|j| sort_curve(knn.chunks_exact(k).map(|c| c[j]).collect()))
                .collect::<Vec<_>>();
            return column_means(&columns, knn.len() / k);
        }
    };
    sort_curve(curve)
}

/// [`CurveKind::ColumnMeans`] from the sorted neighbour columns `columns` (`k - 1` of them, the
/// point itself first, each `n` long): per rank the mean of the columns' values in numpy's order
/// (the last column first); `n` zeros without columns (`k = 1`).
fn column_means(columns: &[Vec<f64>], n: usize) -> Vec<f64> {
    if columns.is_empty() {
        return vec![0.0; n];
    }
    let mut row = vec![0.0; columns.len()];
    (0..n)
        .map(|i| {
            for (r, c) in row.iter_mut().zip(columns.iter().rev()) {
                *r = c[i];
            }
            numpy_sum(&row) / columns.len() as f64
        })
        .collect()
}

/// Sorts a curve of non-negative values ascending: their IEEE bit patterns order as the values do,
/// so they sort as integers.
fn sort_curve(curve: Vec<f64>) -> Vec<f64> {
    let mut bits: Vec<u64> = curve.into_iter().map(f64::to_bits).collect();
    if bits.iter().all(|&b| b >> 63 == 0) {
        bits.sort_unstable();
        bits.into_iter().map(f64::from_bits).collect()
    } else {
        let mut c: Vec<f64> = bits.into_iter().map(f64::from_bits).collect();
        c.sort_unstable_by(f64::total_cmp);
        c
    }
}

/// Square roots of the small integers, for the pixels' squared distances (the same correctly
/// rounded `f64::sqrt`, looked up).
const ROOTS: usize = 1 << 12;

fn roots() -> &'static [f64; ROOTS] {
    static T: std::sync::OnceLock<Box<[f64; ROOTS]>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let mut t = Box::new([0.0; ROOTS]);
        for (i, v) in t.iter_mut().enumerate() {
            *v = (i as f64).sqrt();
        }
        t
    })
}

/// [`reduce`] for squared pixel distances given as rows (see [`NearRows`]): each is rooted first,
/// so the values are those of the distances themselves.
///
/// Each row's value is computed once: a row shared by several pixels (the lattice search's dense
/// pixels share one per neighbourhood shape, and most pixels of a window are dense) enters the
/// sorted curve as one run (a counting sort), merged with the values of the rows of one pixel,
/// sorted. The multiset, and so the curve, is that of one value per pixel.
fn reduce_sq(near: NearRows<'_>, kind: CurveKind) -> Vec<f64> {
    let k = near.k;
    let t = roots();
    let root = |d2: u64| if (d2 as usize) < ROOTS { t[d2 as usize] } else { (d2 as f64).sqrt() };
    let mut buf = vec![0.0; k];
    // one pixel's value as IEEE bits (non-negative: the values sort as integers)
    let mut value = |c: &[u64]| -> u64 {
        match kind {
            CurveKind::MeanOfK if k == 12 && c[11] < ROOTS as u64 => {
                // the default k, every distance in the table (the row is sorted: its last is the
                // largest): the same sum with fixed indices and no test per distance
                let c: &[u64; 12] = c.try_into().expect("rows of k");
                let v = |i: usize| t[c[i] as usize & (ROOTS - 1)];
                let r = ((v(0) + v(1)) + (v(2) + v(3))) + ((v(4) + v(5)) + (v(6) + v(7)));
                (((((r + v(8)) + v(9)) + v(10)) + v(11)) / 12.0).to_bits()
            }
            CurveKind::MeanOfK if (8..16).contains(&k) => {
                // numpy's sum of 8 to 15 values: the first eight pairwise, then the rest in order
                // (the roots summed as they are looked up, not stored first: an array written
                // value by value and read back in pairs stalls on store forwarding)
                let v = |i: usize| root(c[i]);
                let mut r = ((v(0) + v(1)) + (v(2) + v(3))) + ((v(4) + v(5)) + (v(6) + v(7)));
                for &d2 in &c[8..k] {
                    r += root(d2);
                }
                (r / k as f64).to_bits()
            }
            CurveKind::MeanOfK => {
                for (b, &d2) in buf.iter_mut().zip(c) {
                    *b = root(d2);
                }
                (numpy_sum(&buf) / k as f64).to_bits()
            }
            CurveKind::KthNeighbour => root(c[k - 1]).to_bits(),
            CurveKind::ColumnMeans => unreachable!("the column curve is reduced by columns"),
        }
    };
    let mut count = vec![0u32; near.rows.len() / k];
    for &r in near.row_of {
        count[r as usize] += 1;
    }
    if kind == CurveKind::ColumnMeans {
        // each column's values over the pixels: a row's distance once per pixel that has the row,
        // sorted as squared distances (which order as their roots do) by counting those in the
        // root table, the rare larger ones by a sort
        let mut hist = vec![0u32; ROOTS];
        let columns: Vec<Vec<f64>> = (0..k - 1)
            .map(|j| {
                hist.fill(0);
                let mut large: Vec<(u64, u32)> = Vec::new();
                for (c, &m) in near.rows.chunks_exact(k).zip(&count) {
                    match hist.get_mut(c[j] as usize) {
                        Some(h) => *h += m,
                        None => large.push((c[j], m)),
                    }
                }
                large.sort_unstable();
                let mut col = Vec::with_capacity(near.row_of.len());
                for (d2, &m) in hist.iter().enumerate().filter(|&(_, &m)| m > 0) {
                    col.extend(std::iter::repeat_n(t[d2], m as usize));
                }
                for &(d2, m) in &large {
                    col.extend(std::iter::repeat_n(root(d2), m as usize));
                }
                col
            })
            .collect();
        return column_means(&columns, near.row_of.len());
    }
    // rows of one pixel: their values, sorted; shared rows: (value, pixels), sorted
    let mut bits: Vec<u64> = Vec::with_capacity(count.len());
    let mut runs: Vec<(u64, u32)> = Vec::new();
    for (c, &m) in near.rows.chunks_exact(k).zip(&count) {
        match m {
            0 => {}
            1 => bits.push(value(c)),
            _ => runs.push((value(c), m)),
        }
    }
    runs.sort_unstable();
    bits.sort_unstable();
    let mut out = Vec::with_capacity(near.row_of.len());
    let mut rest = bits.as_slice();
    for (v, c) in runs {
        let below = rest.partition_point(|&b| b < v);
        out.extend(rest[..below].iter().map(|&b| f64::from_bits(b)));
        rest = &rest[below..];
        out.extend(std::iter::repeat_n(f64::from_bits(v), c as usize));
    }
    out.extend(rest.iter().map(|&b| f64::from_bits(b)));
    out
}

/// The sorted k-distance curve of distinct pixels `[x, y]`; `k` is capped at the number of pixels.
pub fn k_distance_curve_pixels(pixels: &[[u16; 2]], k: usize, kind: CurveKind) -> Vec<f64> {
    let k = k.min(pixels.len());
    if k == 0 {
        return Vec::new();
    }
    let (mut rows, mut row_of) = (Vec::new(), Vec::new());
    knn_pixels_into(pixels, k, &mut rows, &mut row_of, &mut None);
    reduce_sq(NearRows { rows: &rows, row_of: &row_of, k, occupied: None }, kind)
}

/// Every distinct pixel's sorted squared distances to its `k` nearest pixels (itself included,
/// first, at 0), computed once so that both the elbow's curve ([`PixelNeighbours::curve`]) and
/// DBSCAN's core test ([`crate::ValidDbscanParams::denoise_neighbours`]) read them. Pixel
/// distances are square roots of integers: they are kept squared, exactly. Pixels with the same
/// distances may share one stored row of them (most pixels of a window do).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PixelNeighbours {
    pixels: Vec<[u16; 2]>,
    k: usize,
    /// Rows of `k` sorted squared distances.
    rows: Vec<u64>,
    /// Each pixel's row (input order).
    row_of: Vec<u32>,
    /// The pixels' occupancy bitset that the 12-NN search built, when it built one (the keep
    /// decisions read it again).
    occupied: Option<crate::lattice::Occupied>,
}

/// A view of [`PixelNeighbours`]' distances: pixel `i`'s `k` sorted squared distances are
/// `rows[row_of[i] * k .. (row_of[i] + 1) * k]`; a row may serve several pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NearRows<'a> {
    /// Rows of `k` sorted squared distances.
    pub rows: &'a [u64],
    /// Each pixel's row.
    pub row_of: &'a [u32],
    /// Distances per row (at least 1).
    pub k: usize,
    /// The pixels' occupancy bitset, if the search kept one.
    pub occupied: Option<&'a crate::lattice::Occupied>,
}

impl PixelNeighbours {
    /// The `k` nearest (capped at the number of pixels) of each of `pixels`, which must be
    /// distinct.
    pub fn new(pixels: &[[u16; 2]], k: usize) -> Self {
        let mut nb = PixelNeighbours::default();
        nb.recompute(pixels, k);
        nb
    }

    /// Replaces the contents by [`PixelNeighbours::new`]`(pixels, k)`, reusing the allocations
    /// (a caller that processes window after window avoids allocating a few hundred kB each).
    pub fn recompute(&mut self, pixels: &[[u16; 2]], k: usize) {
        self.k = k.min(pixels.len());
        self.pixels.clear();
        self.pixels.extend_from_slice(pixels);
        knn_pixels_into(pixels, self.k, &mut self.rows, &mut self.row_of, &mut self.occupied);
    }

    /// The pixels, in the order given.
    pub fn pixels(&self) -> &[[u16; 2]] {
        &self.pixels
    }

    /// Neighbours per pixel (the `k` asked for, capped at the number of pixels).
    pub fn k(&self) -> usize {
        self.k
    }

    /// Pixel `i`'s `k` sorted squared distances (the first is 0, the pixel itself); empty with
    /// `k = 0`. Panics when `i` is not a pixel's index, as slice indexing does.
    pub fn squared_distances(&self, i: usize) -> &[u64] {
        if self.k == 0 {
            assert!(i < self.pixels().len(), "pixel {i} of {}", self.pixels().len());
            return &[];
        }
        let r = self.row_of[i] as usize;
        &self.rows[r * self.k..(r + 1) * self.k]
    }

    /// The distances as rows; `None` when there are none (`k = 0`).
    pub(crate) fn near(&self) -> Option<NearRows<'_>> {
        (self.k > 0).then_some(NearRows {
            rows: &self.rows,
            row_of: &self.row_of,
            k: self.k,
            occupied: self.occupied.as_ref(),
        })
    }

    /// The sorted k-distance curve (see [`elbow_eps`] for the curve's definition).
    pub fn curve(&self, kind: CurveKind) -> Vec<f64> {
        match self.near() {
            Some(near) => reduce_sq(near, kind),
            None => Vec::new(),
        }
    }
}

/// The sorted k-distance curve of finite points; `k` is capped at the number of points.
pub fn k_distance_curve<const D: usize>(points: &[[f64; D]], k: usize, kind: CurveKind) -> Vec<f64> {
    let k = k.min(points.len());
    if k == 0 {
        return Vec::new();
    }
    if D == 0 {
        // (points of no dimension are all at distance 0 from each other)
        return vec![0.0; points.len()];
    }
    reduce(&knn_points(points, k), k, kind)
}

/// Applies the elbow rule to a sorted curve of `n_points` points. `params` are taken as given:
/// check them first with [`DbscanParams::check`](crate::DbscanParams::check) (as
/// [`denoise_window`](crate::denoise_window) does), which refuses a `k` below 2, a degree outside
/// 1 to 15, a cap percentile outside 0 to 100 and a sensitivity that is not a finite `>= 0`.
///
/// The k-distance curve: for every point, the sorted distances to its `k` nearest points, the point
/// itself included (so the first distance is 0, as with scikit-learn's
/// `NearestNeighbors(n_neighbors=k).fit(X).kneighbors(X)`); reduced per point to one number, then
/// sorted ascending:
/// - [`CurveKind::MeanOfK`] (the reference code as described): the mean of the `k` distances
///   (numpy's summation order, so the values are bit-identical to `distances.mean(axis=1)`);
/// - [`CurveKind::KthNeighbour`] (the textbook k-distance): the `k`-th distance (self counted, so
///   the distance to the `(k-1)`-th other point);
/// - [`CurveKind::ColumnMeans`] (the reference code as written): every neighbour column sorted on
///   its own and the first `k - 1` averaged rank by rank (see there; no sort of per-point values).
///
/// The knee is Kneedle as kneed computes it ([`kneedle_convex_increasing`]). Fallback rule (every
/// window reports which applied): let `cap` be the curve's `cap_percentile`-th percentile (numpy's
/// default "linear" percentile).
/// - Fewer points than `max(k, degree + 1)`: eps = `cap` ([`Fallback::TooFewPoints`]).
/// - kneed finds no knee: eps = `cap` ([`Fallback::NoKnee`]).
/// - The knee's value is above `cap`: the knee lies in the noise tail (the sparse points at the top
///   of the curve, typical when uniform noise is a large share of the window). Kneedle is run again
///   on the part of the curve at or below `cap` (same settings); eps is that knee's value if there
///   is one, else `cap` ([`Fallback::KneeInNoiseTail`], which records both knees).
/// - Otherwise eps is the knee's value (no fallback): exactly the reference code's eps.
pub fn elbow_eps(curve: &[f64], params: &ElbowParams) -> ElbowReport {
    let n = curve.len();
    let cap = if n == 0 { 0.0 } else { percentile_sorted(curve, params.cap_percentile) };
    let needed = params.k.max(params.degree + 1);
    if n < needed {
        return ElbowReport { eps: cap, knee: None, cap, fallback: Some(Fallback::TooFewPoints { n, needed }) };
    }
    match kneedle_convex_increasing(curve, params.sensitivity, params.degree) {
        None => ElbowReport { eps: cap, knee: None, cap, fallback: Some(Fallback::NoKnee) },
        Some(knee) if knee.value > cap => {
            // retry on the part of the curve at or below the cap
            let m = curve.partition_point(|&v| v <= cap);
            let retry = if m >= needed {
                kneedle_convex_increasing(&curve[..m], params.sensitivity, params.degree).filter(|r| r.value <= cap)
            } else {
                None
            };
            let eps = retry.as_ref().map_or(cap, |r| r.value);
            ElbowReport {
                eps,
                knee: Some(knee.clone()),
                cap,
                fallback: Some(Fallback::KneeInNoiseTail { knee, retry }),
            }
        }
        Some(knee) => ElbowReport { eps: knee.value, knee: Some(knee), cap, fallback: None },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_matches_numpy_examples() {
        // numpy.percentile([1, 2, 3, 4], [0, 25, 50, 90, 100]) = [1, 1.75, 2.5, 3.7, 4]
        let a = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile_sorted(&a, 0.0), 1.0);
        assert_eq!(percentile_sorted(&a, 25.0), 1.75);
        assert_eq!(percentile_sorted(&a, 50.0), 2.5);
        assert!((percentile_sorted(&a, 90.0) - 3.7).abs() < 1e-15);
        assert_eq!(percentile_sorted(&a, 100.0), 4.0);
        assert_eq!(percentile_sorted(&[5.0], 40.0), 5.0);
    }

    /// The reference code's column curve on a filled region: its low end is the interior's
    /// `(0 + 4 + 4 sqrt 2 + 2 x 2) / 11` (the 12th neighbour's column dropped, the zero kept),
    /// below the per-point mean's `(0 + 4 + 4 sqrt 2 + 3 x 2) / 12`; the curve ascends; one pixel
    /// gives `[0]`; pixel rows and points agree.
    #[test]
    fn column_curve_of_a_filled_region() {
        let px: Vec<[u16; 2]> = (0..30 * 30).map(|i| [(100 + i % 30) as u16, (50 + i / 30) as u16]).collect();
        let cols = k_distance_curve_pixels(&px, 12, CurveKind::ColumnMeans);
        let mean = k_distance_curve_pixels(&px, 12, CurveKind::MeanOfK);
        let s2 = 2f64.sqrt();
        assert!((cols[0] - (8.0 + 4.0 * s2) / 11.0).abs() < 1e-12, "{}", cols[0]);
        assert!((mean[0] - (10.0 + 4.0 * s2) / 12.0).abs() < 1e-12, "{}", mean[0]);
        assert!(cols.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(cols.len(), px.len());
        let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        assert_eq!(k_distance_curve(&pts, 12, CurveKind::ColumnMeans), cols);
        assert_eq!(k_distance_curve_pixels(&[[3, 4]], 12, CurveKind::ColumnMeans), vec![0.0]);
        // far apart (squared distances beyond the root table's 4096): the same on both paths
        let far: Vec<[u16; 2]> = (0..30u16).map(|i| [5 + 67 * (i % 5) + i, 3 + 51 * (i / 5)]).collect();
        let pts: Vec<[f64; 2]> = far.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        let cols = k_distance_curve_pixels(&far, 12, CurveKind::ColumnMeans);
        assert!(cols[cols.len() - 1] > 64.0, "{cols:?}");
        assert_eq!(k_distance_curve(&pts, 12, CurveKind::ColumnMeans), cols);
    }

    /// The pixel curve (squared lattice distances, rooted by table, summed by the fixed-size fast
    /// path for 8 to 15 values) is bit-identical to the general one on the same points as `f64`.
    #[test]
    fn pixel_curve_matches_the_general_curve_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for case in 0..6 {
            let noise = rng.gen_range(50..300);
            // a blob filled to about 42 % (even cases) or 86 % (odd: 5 x 5 neighbourhoods full)
            let blob = if case % 2 == 0 { 400 } else { 1500 };
            let px = crate::test_sets::blob_and_noise(&mut rng, blob, noise);
            let f: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
            for k in [1, 5, 8, 12, 15, 16, 20, 25, 30] {
                // the dense pixels' shared rows (k <= 25) and the counting sort they allow ran
                let nb = PixelNeighbours::new(&px, k);
                let near = nb.near().unwrap();
                let shared = px.len() - near.rows.len() / k;
                if k > 25 {
                    assert_eq!(shared, 0, "case {case}, k {k}");
                } else if k <= 12 || case % 2 == 1 {
                    assert!(shared > 0, "case {case}, k {k}: no shared row");
                }
                // the same distances with a row per pixel
                let flat: Vec<u64> = (0..px.len()).flat_map(|i| nb.squared_distances(i).to_vec()).collect();
                let own: Vec<u32> = (0..px.len() as u32).collect();
                for kind in [CurveKind::MeanOfK, CurveKind::KthNeighbour] {
                    let a = k_distance_curve_pixels(&px, k, kind);
                    let b = k_distance_curve(&f, k, kind);
                    let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&a), bits(&b), "case {case}, k {k}, {kind:?}");
                    assert_eq!(nb.curve(kind), a);
                    assert_eq!(
                        reduce_sq(NearRows { rows: &flat, row_of: &own, k, occupied: None }, kind),
                        a,
                        "a row per pixel"
                    );
                }
            }
        }
    }

    #[test]
    fn lattice_floor_fills_min_pts() {
        assert_eq!(lattice_eps_floor(1), 0.0);
        assert_eq!(lattice_eps_floor(5), 1.0);
        assert_eq!(lattice_eps_floor(9), 2f64.sqrt());
        assert_eq!(lattice_eps_floor(10), 2.0);
        assert_eq!(lattice_eps_floor(13), 2.0);
        assert_eq!(lattice_eps_floor(14), 5f64.sqrt());
        assert_eq!(lattice_eps_floor(0), 0.0);
        assert_eq!(k_distance_curve::<0>(&[[], []], 2, CurveKind::MeanOfK), [0.0, 0.0]);
        // the definition: the min_pts-th smallest squared distance of the lattice, sorted
        let r = 40i64;
        let mut d2: Vec<i64> = (-r..=r).flat_map(|dx| (-r..=r).map(move |dy| dx * dx + dy * dy)).collect();
        d2.sort_unstable();
        for m in 1..=4000 {
            assert_eq!(lattice_eps_floor(m), (d2[m - 1] as f64).sqrt(), "min_pts {m}");
        }
        // beyond MAX_MIN_PTS: its floor, with no table of that size (it aborted on a huge one)
        let top = lattice_eps_floor(crate::MAX_MIN_PTS);
        assert!(top > 500.0 && top < 600.0, "{top}");
        assert_eq!(lattice_eps_floor(usize::MAX), top);
        assert_eq!(lattice_floor_for(1 << 40), top);
    }

    #[test]
    fn fallbacks_are_reported() {
        let p = ElbowParams::default();
        let r = elbow_eps(&[1.0, 2.0, 3.0], &p);
        assert_eq!(r.fallback, Some(Fallback::TooFewPoints { n: 3, needed: 12 }));
        assert_eq!(r.fallback.as_ref().unwrap().to_string(), "too-few-points: 3 points, the elbow needs 12");
        assert_eq!(r.eps, r.cap);
        let r = elbow_eps(&[2.0; 40], &p);
        assert_eq!(r.fallback, Some(Fallback::NoKnee));
        assert_eq!(r.eps, 2.0);
        // a curve whose knee is right at the top: a long flat part, a few huge values
        let mut c: Vec<f64> = (0..100).map(|i| 1.0 + i as f64 * 1e-3).collect();
        c.extend((0..5).map(|i| 50.0 + i as f64 * 10.0));
        let strict = ElbowParams { cap_percentile: 50.0, ..p };
        let r = elbow_eps(&c, &strict);
        match &r.fallback {
            Some(Fallback::KneeInNoiseTail { knee, retry }) => {
                assert!(knee.value > r.cap);
                assert_eq!(r.eps, retry.as_ref().map_or(r.cap, |k| k.value));
                assert!(r.eps <= r.cap);
                let text = r.fallback.as_ref().unwrap().to_string();
                assert!(text.starts_with("knee-in-noise-tail: the knee ") && text.contains("above the cap"), "{text}");
                assert!(!text.contains("Knee {"), "{text}");
            }
            other => panic!("expected a noise-tail fallback, got {other:?} (knee {:?})", r.knee),
        }
    }
}
