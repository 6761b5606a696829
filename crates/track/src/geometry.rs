//! Per-object geometry: centroids, convex hulls, hull areas and the overlap test.
//!
//! # Hulls are pixel footprints
//!
//! A cluster is a set of active pixels. Its hull is the convex hull of the
//! pixels' *footprints*: every point `(x, y)` stands for the square
//! `[x - b, x + b] x [y - b, y + b]` with `b` = [`Hull::DEFAULT_BUFFER`]
//! (half a pixel) unless another buffer is chosen. The hull is therefore the
//! convex hull of the point centres, Minkowski-summed with that square. This
//! removes every degenerate case with one rule: a single pixel gives a
//! `2b x 2b` square, two pixels or a collinear run a `2b`-wide rectangle, so
//! every hull of a non-empty cluster is a proper counter-clockwise polygon with
//! positive area (at least `4 b^2`, 1 px^2 for the default).
//!
//! With a buffer of 0 the plain hull of the centres is kept; a hull of 1-2
//! points or collinear points is then a degenerate polygon of zero area (one
//! vertex, or the two end points of the segment), see [`overlap_ratio`] for
//! how those are compared.
//!
//! The convex hull is computed by geo's QuickHull (`geo::algorithm::convex_hull::quick_hull`),
//! intersections by geo's `BooleanOps`, and segments against hulls by geo's `Intersects`.
//!
//! # Overlap
//!
//! Two hulls `A`, `B` overlap with ratio `r = area(A ∩ B) / min(area(A), area(B))`
//! ([`overlap_ratio`], in `[0, 1]`; 1 when one hull is nested in the other).
//! Hulls that only touch (share an edge or a vertex) have an intersection of
//! zero area, so `r = 0`: touching is *not* overlapping. The tracker calls a
//! pair overlapping when `r` reaches an entry threshold and keeps it so while
//! `r` stays above a lower exit threshold (hysteresis), see the crate docs.

use geo::{Area, BooleanOps, Coord, Intersects, Line, LineString, Polygon};

/// A convex hull: counter-clockwise vertices (not closed), its area and its bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct Hull {
    vertices: Vec<[f64; 2]>,
    area: f64,
    /// `[min_x, min_y, max_x, max_y]` of the vertices (infinite for no vertex).
    bbox: [f64; 4],
    /// Per vertex `i` the edge arriving at it, `[dx, dy, dx^2 + dy^2]` with `[dx, dy]` =
    /// `v[i] - v[i - 1]` (`v[n - 1]` before `v[0]`), computed once from the vertices so the
    /// distance queries, which take them edge by edge, reuse the very values they would compute.
    edges: Vec<[f64; 3]>,
}

impl Hull {
    /// Half the side of the square footprint of a pixel: 0.5 px.
    pub const DEFAULT_BUFFER: f64 = 0.5;

    /// The hull of `points`, each buffered by the square of half-side
    /// `buffer` (>= 0; negative or non-finite values are treated as 0).
    /// Returns `None` for no points. Non-finite points are ignored.
    pub fn from_points(points: &[[f64; 2]], buffer: f64) -> Option<Hull> {
        let b = if buffer.is_finite() && buffer > 0.0 { buffer } else { 0.0 };
        let mut coords: Vec<Coord<f64>> = points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .map(|p| Coord { x: p[0], y: p[1] })
            .collect();
        if coords.is_empty() {
            return None;
        }
        let centre_hull = open_ring(geo::algorithm::convex_hull::quick_hull(&mut coords));
        let ring = if b > 0.0 {
            let mut corners: Vec<Coord<f64>> = Vec::with_capacity(centre_hull.len() * 4);
            for c in &centre_hull {
                for (dx, dy) in [(-b, -b), (b, -b), (b, b), (-b, b)] {
                    corners.push(Coord { x: c[0] + dx, y: c[1] + dy });
                }
            }
            open_ring(geo::algorithm::convex_hull::quick_hull(&mut corners))
        } else {
            centre_hull
        };
        Some(Hull::from_ccw(ring))
    }

    /// Builds a hull from counter-clockwise, unclosed vertices of a convex polygon
    /// (not checked). Used for hulls read back from files.
    pub fn from_ccw(vertices: Vec<[f64; 2]>) -> Hull {
        let area = shoelace(&vertices).abs();
        let bbox = bounding_box(&vertices);
        let edges = edge_vectors(&vertices);
        Hull { vertices, area, bbox, edges }
    }

    /// Vertices, counter-clockwise, not closed (the first is not repeated).
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Area in px^2 (0 for degenerate hulls built with buffer 0).
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Whether the hull has zero area (only possible with buffer 0).
    pub fn is_degenerate(&self) -> bool {
        self.vertices.len() < 3 || self.area <= 0.0
    }

    /// The hull moved by `(dx, dy)`.
    pub fn translated(&self, dx: f64, dy: f64) -> Hull {
        let vertices: Vec<[f64; 2]> = self.vertices.iter().map(|v| [v[0] + dx, v[1] + dy]).collect();
        let bbox = bounding_box(&vertices);
        // (from the moved vertices: their differences may round differently from the originals')
        let edges = edge_vectors(&vertices);
        Hull { vertices, area: self.area, bbox, edges }
    }

    /// Euclidean distance from `p` to the hull: 0 inside or on the boundary.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        self.distance_sq(p).sqrt()
    }

    /// Squared distance from `p` to the hull (0 inside or on the boundary).
    pub fn distance_sq(&self, p: [f64; 2]) -> f64 {
        self.nearest_sq(p, f64::NEG_INFINITY)
    }

    /// Whether `p` lies within distance `d` of the hull (inside or on it included): the same
    /// answer as `distance_sq(p) <= d * d`, sooner. A point outside the bounding box grown by `d`
    /// is rejected without a look at the edges, and the edges stop at the first one within `d`.
    pub fn within(&self, p: [f64; 2], d: f64) -> bool {
        let b = &self.bbox;
        if p[0] < b[0] - d || p[0] > b[2] + d || p[1] < b[1] - d || p[1] > b[3] + d {
            return false;
        }
        let d2 = d * d;
        self.nearest_sq(p, d2) <= d2
    }

    /// [`Hull::distance_sq`], except that once an edge within squared distance `stop` is found
    /// that edge's squared distance is returned (so the result is `<= stop` exactly when the
    /// distance is).
    fn nearest_sq(&self, p: [f64; 2], stop: f64) -> f64 {
        let v = &self.vertices;
        match v.len() {
            0 => f64::INFINITY,
            1 => d2(p, v[0]),
            2 => seg_d2(p, v[0], v[1]),
            _ => match self.strictly_inside(p) {
                Ok(()) => 0.0,
                Err(_) => self.boundary_sq(p, stop),
            },
        }
    }

    /// The inside test of [`Hull::nearest_sq`] (3 or more vertices): `Ok` when `p` is strictly
    /// inside, else `Err` with an edge (index into `edges`) the test found `p` not strictly left
    /// of, or the outer edge of the fan triangle towards `p`.
    #[inline]
    fn strictly_inside(&self, p: [f64; 2]) -> Result<(), usize> {
        let (v, n) = (&self.vertices, self.vertices.len());
        // (> 0: p strictly left of a -> b, the inner side of a counter-clockwise edge)
        let left = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        // The same for the hull's edge `i` (from v[i - 1] to v[i]), with its stored
        // difference: the same value, bit for bit.
        let e = &self.edges;
        let left_of_edge = |i: usize, a: [f64; 2]| e[i][0] * (p[1] - a[1]) - e[i][1] * (p[0] - a[0]);
        // (a comparison that a NaN fails, as the tests below)
        let inner_side = |i: usize, a: [f64; 2]| left_of_edge(i, a) > 0.0;
        // strictly inside: the fan of triangles from v[0] bisected for p's (log n)
        let v0 = v[0];
        if !inner_side(1, v0) {
            return Err(1);
        }
        if !inner_side(0, v[n - 1]) {
            return Err(0);
        }
        let (mut lo, mut hi) = (1, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if left(v0, v[mid]) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if inner_side(lo + 1, v[lo]) { Ok(()) } else { Err(lo + 1) }
    }

    /// The squared distance of a point not strictly inside (3 or more vertices) to the
    /// boundary, with [`Hull::nearest_sq`]'s `stop`.
    fn boundary_sq(&self, p: [f64; 2], stop: f64) -> f64 {
        let v = &self.vertices;
        // p is on the boundary when no edge has it on its right. Outside, its nearest
        // boundary point lies on an edge that has p on its right (a nearest point inside an
        // edge is seen along the edge's outward normal; a nearest vertex ends such an
        // edge), so only those edges are measured, in one pass.
        let mut best = f64::INFINITY;
        let mut a = v[v.len() - 1];
        for (&b, &[ex, ey, len2]) in v.iter().zip(&self.edges) {
            // (left(a, b) and seg_d2(p, a, b), on the stored edge)
            let (ax, ay) = (p[0] - a[0], p[1] - a[1]);
            if ex * ay - ey * ax < 0.0 {
                best = best.min(if len2 <= 0.0 {
                    d2(p, a)
                } else {
                    let t = ((ax * ex + ay * ey) / len2).clamp(0.0, 1.0);
                    d2(p, [a[0] + t * ex, a[1] + t * ey])
                });
                if best <= stop {
                    return best;
                }
            }
            a = b;
        }
        if best.is_finite() { best } else { 0.0 }
    }

    /// [`Hull::distance_sq`], or [`f64::INFINITY`] when that is certainly above `limit` (a
    /// squared distance): for a caller that only needs the distance when it is at most `limit`.
    ///
    /// Shortcut: the inside test runs as in [`Hull::distance_sq`] (a point it finds inside gets
    /// 0, as there). Else it names an edge `i` with `p` not strictly on its inner side; when the
    /// same floating-point `L_i` (see [`InnerRows`]) is negative and `L_i^2 >= r^2 |e_i|^2` with
    /// `r = sqrt(limit) + 1e-3`, `p` lies at least about `r` beyond the edge's line, which bounds
    /// the whole hull: every edge [`Hull::distance_sq`] would measure is then farther than
    /// `sqrt(limit) + 1e-3` less rounding errors of order `u S` (`u` = 2^-53, `S` the coordinate
    /// magnitude, at most 1e7 here), so its squared distance exceeds `limit`, and the scan of
    /// the edges is skipped. Hulls or points with coordinates beyond 1e7, and limits of 1e12 or
    /// more, take the full query.
    pub(crate) fn distance_sq_unless_beyond(&self, p: [f64; 2], limit: f64) -> f64 {
        const MARGIN: f64 = 1e-3;
        const SMALL: f64 = 1e7;
        let n = self.vertices.len();
        let b = self.bbox;
        let small = b.iter().all(|c| c.abs() <= SMALL) && p[0].abs() <= SMALL && p[1].abs() <= SMALL;
        if n < 3 || !small || !(0.0..1e12).contains(&limit) {
            return self.distance_sq(p);
        }
        match self.strictly_inside(p) {
            Ok(()) => 0.0,
            Err(i) => {
                let a = self.vertices[(i + n - 1) % n];
                let [ex, ey, len2] = self.edges[i];
                let l = ex * (p[1] - a[1]) - ey * (p[0] - a[0]);
                let r = limit.sqrt() + MARGIN;
                if l < 0.0 && l * l >= r * r * len2 { f64::INFINITY } else { self.boundary_sq(p, f64::NEG_INFINITY) }
            }
        }
    }

    /// The rows of [`InnerRows`] for this hull: for many distance queries against one hull.
    pub(crate) fn inner_rows(&self) -> InnerRows {
        InnerRows::new(self)
    }

    /// The rows of [`OuterRows`] for this hull: for many distance queries against one hull.
    pub(crate) fn outer_rows(&self) -> OuterRows {
        OuterRows::new(self)
    }

    /// Area of the intersection with `other` (geo `BooleanOps`); 0 when either
    /// hull is degenerate or they only touch.
    pub fn intersection_area(&self, other: &Hull) -> f64 {
        if self.is_degenerate() || other.is_degenerate() || !self.bbox_intersects(other) {
            return 0.0;
        }
        self.to_polygon().intersection(&other.to_polygon()).unsigned_area()
    }

    /// Whether the segment from `a` to `b` meets the hull (inside or on it; geo's `Intersects`).
    pub fn meets_segment(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        Line::new(Coord { x: a[0], y: a[1] }, Coord { x: b[0], y: b[1] }).intersects(&self.to_polygon())
    }

    /// Whether the two hulls meet: they overlap, touch, or one holds the other (no gap between
    /// them: a vertex of either on or inside the other, or two edges crossing).
    pub fn meets(&self, other: &Hull) -> bool {
        self.bbox_intersects(other) && hull_gap_sq(self, other) == 0.0
    }

    /// The hull as a closed geo polygon.
    pub fn to_polygon(&self) -> Polygon<f64> {
        let ls: LineString<f64> = self.vertices.iter().map(|v| Coord { x: v[0], y: v[1] }).collect();
        Polygon::new(ls, vec![])
    }

    /// Axis-aligned bounding box `[min_x, min_y, max_x, max_y]`.
    pub fn bbox(&self) -> [f64; 4] {
        self.bbox
    }

    fn bbox_intersects(&self, other: &Hull) -> bool {
        let a = self.bbox();
        let b = other.bbox();
        a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
    }
}

/// Per integer row `y` of a hull's bounding box, a range of `x` in which every point `(x, y)` is
/// certainly found strictly inside the hull by [`Hull::distance_sq`] (which then returns 0): a
/// lookup in place of its inside test, for the many points of a window measured against the
/// same hulls.
///
/// # Why a point in a row's range gets distance 0, exactly as without the rows
///
/// The inside test returns 0 when three values `L_i(p) = ex_i (p_y - a_y) - ey_i (p_x - a_x)`
/// computed in floating point are positive, each for a hull edge `i` (from vertex `a`, stored
/// difference `[ex_i, ey_i]`; which edges depends on the bisection, but they are hull edges).
/// Computed exactly, `L_i` is affine in `p`, so on a row's segment `[lo, hi]` it is at least its
/// smaller value at the two ends. A row's range is kept only when, for *every* edge, the
/// floating-point `L_i` at both ends exceeds `t_i = 1e-9 S (|ex_i| + |ey_i|)`, `S` the largest
/// coordinate magnitude of the bounding box plus 1. The rounding error of the floating-point
/// `L_i` at any point of the box is below `4 u (|ex_i| |p_y - a_y| + |ey_i| |p_x - a_x|) <=
/// 8 u S (|ex_i| + |ey_i|)` (`u` = 2^-53), far below `t_i / 2`; so every point of the segment has
/// an exact `L_i` above `t_i` minus one error and a computed `L_i` above `t_i` minus two: positive,
/// for every edge, so for the three the test looks at. Ranges are first computed with twice
/// the margin so that the check nearly always passes; a row that fails it is left empty.
#[derive(Debug, Clone, Default)]
pub(crate) struct InnerRows {
    /// The first row.
    y0: i64,
    /// `[lo, hi]` per row from `y0` (empty: `lo > hi`).
    rows: Vec<[f64; 2]>,
}

impl InnerRows {
    /// Rows larger than this many are not tabulated (no hull of a sensor is that tall).
    const MAX_ROWS: f64 = 65536.0;

    fn new(h: &Hull) -> InnerRows {
        let (v, e, b) = (&h.vertices, &h.edges, h.bbox);
        if v.len() < 3 || !b.iter().all(|c| c.is_finite() && c.abs() < 1e9) || b[3] - b[1] > Self::MAX_ROWS {
            return InnerRows::default();
        }
        let s = b.iter().fold(0.0f64, |m, c| m.max(c.abs())) + 1.0;
        // The edges as (start vertex, difference, check threshold).
        let prev = |i: usize| v[(i + v.len() - 1) % v.len()];
        let edges: Vec<([f64; 2], [f64; 2], f64)> =
            (0..v.len()).map(|i| (prev(i), [e[i][0], e[i][1]], 1e-9 * s * (e[i][0].abs() + e[i][1].abs()))).collect();
        // (thresholds far from underflow, so that the relative error bound holds; a hull with a
        // zero-length or vanishing edge is not tabulated)
        if edges.iter().any(|&(_, _, t)| t.is_nan() || t < 1e-200) {
            return InnerRows::default();
        }
        // (the same expression as in Hull::nearest_sq's inside test)
        let left = |a: [f64; 2], ex: f64, ey: f64, p: [f64; 2]| ex * (p[1] - a[1]) - ey * (p[0] - a[0]);
        let (y0, y1) = (b[1].ceil() as i64, b[3].floor() as i64);
        let rows = (y0..=y1)
            .map(|yi| {
                let y = yi as f64;
                let (mut lo, mut hi) = (b[0], b[2]);
                for &(a, [ex, ey], t) in &edges {
                    // L = c - ey (x - a_x) >= 2 t: a bound on x on one side (ey != 0), or
                    // none / no x at all (ey = 0)
                    let c = ex * (y - a[1]) - 2.0 * t;
                    if ey > 0.0 {
                        hi = hi.min(a[0] + c / ey);
                    } else if ey < 0.0 {
                        lo = lo.max(a[0] + c / ey);
                    } else if c.is_nan() || c < 0.0 {
                        return [1.0, 0.0];
                    }
                }
                let certain = lo <= hi
                    && edges
                        .iter()
                        .all(|&(a, [ex, ey], t)| left(a, ex, ey, [lo, y]) > t && left(a, ex, ey, [hi, y]) > t);
                if certain { [lo, hi] } else { [1.0, 0.0] }
            })
            .collect();
        InnerRows { y0, rows }
    }

    /// Whether `p` is on a tabulated row within its range (then [`Hull::distance_sq`] is 0).
    #[inline]
    pub(crate) fn contains(&self, p: [f64; 2]) -> bool {
        // (the row must be p's y exactly: a whole number, which the cast gives back)
        let yi = p[1] as i64;
        if yi as f64 != p[1] {
            return false;
        }
        match self.rows.get(yi.wrapping_sub(self.y0) as usize) {
            Some(&[lo, hi]) => p[0] >= lo && p[0] <= hi,
            None => false,
        }
    }
}

/// Per integer row `y` around a hull, a range of `x` outside which every point `(x, y)` is
/// farther than [`OuterRows::MARGIN`] from the hull: a lookup that answers "not within 1e-9" for
/// most points outside a hull's silhouette, in place of the distance query.
///
/// # Why a point outside a row's range is that far
///
/// A row's range is the `x` extent of the hull within the slab `[y - M, y + M]` (`M` =
/// [`OuterRows::MARGIN`]), widened by `2 M` on each side. A hull point `q` with `|q_y - y| > M`
/// is more than `M` from `(x, y)`; one in the slab has `q_x` within the extent, so more than `M`
/// from an `x` outside the widened range. The extent of a convex polygon in a slab is that of
/// its vertices in the slab and of its edges' crossings of the slab's two lines, computed here
/// with rounding errors below `1e-9` for the coordinates tabulated (at most `1e6` in magnitude),
/// far below the `M` of widening that covers them. Rows farther than `M` from the bounding box
/// hold no point of the hull, so every point on them is far too.
#[derive(Debug, Clone, Default)]
pub(crate) struct OuterRows {
    /// The first row.
    y0: i64,
    /// `[lo, hi]` per row from `y0`.
    rows: Vec<[f64; 2]>,
    /// Whether the rows were tabulated (a hull of at least 3 vertices, coordinates at most
    /// `1e6` in magnitude); `false`: no point is said to be far.
    tabulated: bool,
}

impl OuterRows {
    /// Distance beyond which a point is said to be far (so its squared distance from the hull,
    /// computed, exceeds `1e-6` less rounding).
    pub(crate) const MARGIN: f64 = 1e-3;

    fn new(h: &Hull) -> OuterRows {
        let (v, b) = (&h.vertices, h.bbox);
        let m = Self::MARGIN;
        if v.len() < 3 || !b.iter().all(|c| c.is_finite() && c.abs() <= 1e6) || b[3] - b[1] > InnerRows::MAX_ROWS {
            return OuterRows::default();
        }
        let (y0, y1) = ((b[1] - m).ceil() as i64, (b[3] + m).floor() as i64);
        let rows = (y0..=y1)
            .map(|yi| {
                let (s0, s1) = (yi as f64 - m, yi as f64 + m);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for (i, &a) in v.iter().enumerate() {
                    if a[1] >= s0 && a[1] <= s1 {
                        (lo, hi) = (lo.min(a[0]), hi.max(a[0]));
                    }
                    let c = v[(i + 1) % v.len()];
                    for s in [s0, s1] {
                        if (a[1] < s && c[1] > s) || (a[1] > s && c[1] < s) {
                            let x = a[0] + (s - a[1]) / (c[1] - a[1]) * (c[0] - a[0]);
                            (lo, hi) = (lo.min(x), hi.max(x));
                        }
                    }
                }
                [lo - 2.0 * m, hi + 2.0 * m]
            })
            .collect();
        OuterRows { y0, rows, tabulated: true }
    }

    /// Whether `p`, on a whole-number row, is certainly farther than [`OuterRows::MARGIN`] from
    /// the hull (`false` when not known).
    #[inline]
    pub(crate) fn far(&self, p: [f64; 2]) -> bool {
        let yi = p[1] as i64;
        if !self.tabulated || yi as f64 != p[1] {
            return false;
        }
        match self.rows.get(yi.wrapping_sub(self.y0) as usize) {
            Some(&[lo, hi]) => p[0] < lo || p[0] > hi,
            // (a row more than the margin from the bounding box)
            None => true,
        }
    }
}

/// Per vertex the edge arriving at it, see [`Hull`]'s `edges`.
fn edge_vectors(v: &[[f64; 2]]) -> Vec<[f64; 3]> {
    let mut a = match v.last() {
        Some(&a) => a,
        None => return Vec::new(),
    };
    v.iter()
        .map(|&b| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            a = b;
            [dx, dy, dx * dx + dy * dy]
        })
        .collect()
}

/// `[min_x, min_y, max_x, max_y]` of `vertices` (infinite, min above max, for none).
fn bounding_box(vertices: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for v in vertices {
        b[0] = b[0].min(v[0]);
        b[1] = b[1].min(v[1]);
        b[2] = b[2].max(v[0]);
        b[3] = b[3].max(v[1]);
    }
    b
}

/// The overlap ratio of two hulls, in `[0, 1]`:
/// `area(A ∩ B) / min(area(A), area(B))`.
///
/// - Disjoint or merely touching hulls (shared edge or vertex): 0.
/// - One hull nested in the other: 1.
/// - A degenerate hull (zero area, only with buffer 0) against any hull: 1 if
///   it lies within distance `1e-9` of the other's points (inside it or touching
///   it), else 0 — a point or segment cannot be "partly" overlapping, and
///   without area there is no way to tell touching from crossing.
pub fn overlap_ratio(a: &Hull, b: &Hull) -> f64 {
    if a.is_degenerate() || b.is_degenerate() {
        return if hull_gap_sq(a, b) <= 1e-18 { 1.0 } else { 0.0 };
    }
    let small = a.area.min(b.area);
    (a.intersection_area(b) / small).clamp(0.0, 1.0)
}

/// Squared distance between two hulls (0 when they touch or intersect).
fn hull_gap_sq(a: &Hull, b: &Hull) -> f64 {
    if a.vertices.is_empty() || b.vertices.is_empty() {
        return f64::INFINITY;
    }
    if a.vertices.iter().any(|&p| b.distance_sq(p) == 0.0) || b.vertices.iter().any(|&p| a.distance_sq(p) == 0.0) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    let (na, nb) = (a.vertices.len(), b.vertices.len());
    for i in 0..na {
        let (p1, p2) = (a.vertices[i], a.vertices[(i + 1) % na]);
        for j in 0..nb {
            let (q1, q2) = (b.vertices[j], b.vertices[(j + 1) % nb]);
            best = best.min(seg_seg_d2(p1, p2, q1, q2));
        }
    }
    best
}

fn seg_seg_d2(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> f64 {
    let o = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if o(p1, p2, q1) * o(p1, p2, q2) < 0.0 && o(q1, q2, p1) * o(q1, q2, p2) < 0.0 {
        return 0.0;
    }
    seg_d2(p1, q1, q2).min(seg_d2(p2, q1, q2)).min(seg_d2(q1, p1, p2)).min(seg_d2(q2, p1, p2))
}

/// The centroid of `points`: their mean, or with `weights` (same length,
/// non-negative) the weighted mean. `None` for no points or zero total weight.
pub fn centroid(points: &[[f64; 2]], weights: Option<&[f64]>) -> Option<[f64; 2]> {
    let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
    match weights {
        Some(w) => {
            for (p, &w) in points.iter().zip(w) {
                sx += p[0] * w;
                sy += p[1] * w;
                sw += w;
            }
        }
        None => {
            for p in points {
                sx += p[0];
                sy += p[1];
            }
            sw = points.len() as f64;
        }
    }
    (sw > 0.0).then(|| [sx / sw, sy / sw])
}

fn open_ring(ls: LineString<f64>) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = ls.0.iter().map(|c| [c.x, c.y]).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    v
}

fn shoelace(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    if n < 3 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let a = v[i];
        let b = v[(i + 1) % n];
        s += a[0] * b[1] - b[0] * a[1];
    }
    s / 2.0
}

#[inline]
fn d2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    dx * dx + dy * dy
}

#[inline]
fn seg_d2(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    if len2 <= 0.0 {
        return d2(p, a);
    }
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
    d2(p, [a[0] + t * ab[0], a[1] + t * ab[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment meets a hull when it crosses it, ends inside it or touches its boundary; not when
    /// it stops short of it or passes beside it; a one-pixel hull is met by a segment through it.
    #[test]
    fn segments_meet_hulls() {
        let h = Hull::from_points(&square(10.0, 10.0, 20.0, 20.0), 0.5).unwrap(); // 9.5..=20.5
        assert!(h.meets_segment([0.0, 15.0], [30.0, 15.0]), "across");
        assert!(h.meets_segment([0.0, 15.0], [12.0, 15.0]), "ends inside");
        assert!(h.meets_segment([12.0, 12.0], [14.0, 14.0]), "wholly inside");
        assert!(h.meets_segment([0.0, 9.5], [30.0, 9.5]), "along an edge");
        assert!(!h.meets_segment([0.0, 15.0], [9.0, 15.0]), "short of it");
        assert!(!h.meets_segment([0.0, 25.0], [30.0, 25.0]), "beside it");
        let dot = Hull::from_points(&[[5.0, 5.0]], 0.5).unwrap();
        assert!(dot.meets_segment([0.0, 5.2], [10.0, 5.2]));
        assert!(!dot.meets_segment([0.0, 5.7], [10.0, 5.7]));
    }

    /// Hulls meet when they overlap, touch or one holds the other, also when they cross with no
    /// vertex inside the other; not when a gap separates them, whichever is asked.
    #[test]
    fn hulls_meet_when_they_overlap_touch_or_hold_one_another() {
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| Hull::from_ccw(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
        let a = rect(10.0, 10.0, 20.0, 20.0);
        let cases = [
            (rect(15.0, 15.0, 25.0, 25.0), true, "overlap"),
            (rect(20.0, 12.0, 30.0, 18.0), true, "touching edges"),
            (rect(20.0, 20.0, 30.0, 30.0), true, "touching corners"),
            (rect(12.0, 12.0, 14.0, 14.0), true, "held"),
            (rect(0.0, 0.0, 30.0, 30.0), true, "holding"),
            (rect(14.0, 0.0, 16.0, 30.0), true, "crossing, no vertex inside"),
            (rect(21.0, 10.0, 30.0, 20.0), false, "a gap of 1"),
            (rect(10.0, 20.5, 20.0, 30.0), false, "a gap of 0.5 above"),
        ];
        for (b, meets, what) in cases {
            assert_eq!(a.meets(&b), meets, "{what}");
            assert_eq!(b.meets(&a), meets, "{what}, asked the other way");
        }
        // pixels' hulls (buffered by half a pixel): adjacent pixels' hulls touch
        let p = Hull::from_points(&[[5.0, 5.0]], 0.5).unwrap();
        assert!(p.meets(&Hull::from_points(&[[6.0, 5.0]], 0.5).unwrap()));
        assert!(!p.meets(&Hull::from_points(&[[7.0, 5.0]], 0.5).unwrap()));
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
        let mut v = Vec::new();
        for x in (x0 as i32)..=(x1 as i32) {
            for y in (y0 as i32)..=(y1 as i32) {
                v.push([x as f64, y as f64]);
            }
        }
        v
    }

    #[test]
    fn degenerate_clusters_get_footprints() {
        let one = Hull::from_points(&[[3.0, 4.0]], 0.5).unwrap();
        assert_eq!(one.vertices().len(), 4);
        assert!((one.area() - 1.0).abs() < 1e-12);
        let two = Hull::from_points(&[[0.0, 0.0], [3.0, 0.0]], 0.5).unwrap();
        assert!((two.area() - 4.0).abs() < 1e-12, "{}", two.area());
        let line = Hull::from_points(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], 0.5).unwrap();
        assert!(line.area() > 0.0 && !line.is_degenerate());
        assert!(Hull::from_points(&[], 0.5).is_none());
        // Buffer 0: degenerate polygons with zero area.
        let p = Hull::from_points(&[[1.0, 1.0], [1.0, 1.0]], 0.0).unwrap();
        assert!(p.is_degenerate() && p.area() == 0.0 && p.vertices().len() == 1);
        let s = Hull::from_points(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], 0.0).unwrap();
        assert!(s.is_degenerate() && s.vertices().len() == 2, "{:?}", s.vertices());
    }

    #[test]
    fn hull_is_ccw_convex_and_contains_all_points() {
        let mut s = 7u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1000) as f64 / 10.0
        };
        for _ in 0..50 {
            let pts: Vec<[f64; 2]> = (0..60).map(|_| [rnd(), rnd()]).collect();
            for b in [0.0, 0.5] {
                let h = Hull::from_points(&pts, b).unwrap();
                let v = h.vertices();
                let n = v.len();
                for i in 0..n {
                    let (a, bb, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
                    let cross = (bb[0] - a[0]) * (c[1] - bb[1]) - (bb[1] - a[1]) * (c[0] - bb[0]);
                    assert!(cross > 0.0, "not strictly convex ccw");
                }
                for p in &pts {
                    assert!(h.distance(*p) < 1e-9);
                    if b > 0.0 {
                        assert!(h.distance([p[0] + b, p[1] - b]) < 1e-9);
                    }
                }
                // Brute-force area check against geo.
                assert!((h.area() - h.to_polygon().unsigned_area()).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn distance_matches_geo() {
        use geo::{Distance, Euclidean, Point};
        let h = Hull::from_points(&square(0.0, 0.0, 5.0, 3.0), 0.5).unwrap();
        let poly = h.to_polygon();
        for p in [[-3.0, 1.0], [2.0, 2.0], [10.0, 10.0], [5.5, 3.5], [2.0, -0.6]] {
            let g = Euclidean.distance(&Point::new(p[0], p[1]), &poly);
            assert!((h.distance(p) - g).abs() < 1e-9, "{p:?}: {} vs {g}", h.distance(p));
        }
        assert_eq!(h.distance([2.0, 2.0]), 0.0);
        // random hulls (a few to a few hundred points, with and without the footprint buffer)
        // and points inside, on and around them
        // (a fixed-seed 64-bit LCG: uniform in [lo, hi))
        let mut uniform = crate::test_rng::uniform(3u64);
        let mut checked = 0;
        for case in 0..200 {
            let n = uniform(1.0, 300.0) as usize;
            let (cx, cy, r) = (uniform(0.0, 300.0), uniform(0.0, 200.0), uniform(1.0, 60.0));
            let pts: Vec<[f64; 2]> =
                (0..n).map(|_| [(cx + uniform(-r, r)).round(), (cy + uniform(-r, r)).round()]).collect();
            let Some(h) = Hull::from_points(&pts, if case % 2 == 0 { 0.5 } else { 0.0 }) else { continue };
            if h.vertices().len() < 3 {
                continue;
            }
            let poly = h.to_polygon();
            for _ in 0..50 {
                let p = [cx + uniform(-2.0 * r, 2.0 * r), cy + uniform(-2.0 * r, 2.0 * r)];
                let g = Euclidean.distance(&Point::new(p[0], p[1]), &poly);
                let inside = geo::Contains::contains(&poly, &Point::new(p[0], p[1]));
                let d = h.distance(p);
                assert!((d - if inside { 0.0 } else { g }).abs() < 1e-9, "case {case}, {p:?}: {d} vs geo {g}");
                // within: the same answer as the distance, also at the distance itself and on
                // translated copies (whose bounding box moves with them)
                for r in [0.0, 1.0, 3.0, d, 0.5 * d] {
                    assert_eq!(h.within(p, r), h.distance_sq(p) <= r * r, "case {case}, {p:?}, r {r}");
                }
                let t = h.translated(-3.25, 7.5);
                assert_eq!(t.within([p[0] - 3.25, p[1] + 7.5], 3.0), t.distance_sq([p[0] - 3.25, p[1] + 7.5]) <= 9.0);
            }
            for &v in h.vertices() {
                assert_eq!(h.distance_sq(v), 0.0, "case {case}: a vertex is on the hull");
            }
            checked += 1;
        }
        assert!(checked > 150, "{checked} hulls checked");
    }

    /// 120 cases of random hulls (with their case numbers): up to 200 pixels around a random
    /// centre, buffered by 0 (every third case) or 0.5, moved by a whole, half or arbitrary
    /// offset (as predicted hulls are); cases without a hull are left out.
    fn random_hulls(seed: u64) -> Vec<(usize, Hull)> {
        let mut uniform = crate::test_rng::uniform(seed);
        let mut out = Vec::new();
        for case in 0..120 {
            let n = uniform(1.0, 200.0) as usize;
            let (cx, cy, r) = (uniform(0.0, 300.0), uniform(0.0, 200.0), uniform(1.0, 40.0));
            let pts: Vec<[f64; 2]> =
                (0..n).map(|_| [(cx + uniform(-r, r)).round(), (cy + uniform(-r, r)).round()]).collect();
            let Some(h) = Hull::from_points(&pts, if case % 3 == 0 { 0.0 } else { 0.5 }) else { continue };
            let (dx, dy) = match case % 4 {
                0 => (0.0, 0.0),
                1 => (0.5, -0.5),
                _ => (uniform(-3.0, 3.0), uniform(-3.0, 3.0)),
            };
            out.push((case, h.translated(dx, dy)));
        }
        out
    }

    /// A point the outer rows call far is farther than their margin from the hull, on random
    /// hulls at fractional offsets, at and just beyond the rows' ends and on every pixel around;
    /// and they call far most pixels of the bounding box that are not within a pixel of it.
    #[test]
    fn outer_rows_call_far_only_points_beyond_the_margin() {
        let m2 = OuterRows::MARGIN * OuterRows::MARGIN;
        let (mut away, mut called) = (0usize, 0usize);
        for (case, h) in random_hulls(7) {
            let rows = h.outer_rows();
            for (i, &[lo, hi]) in rows.rows.iter().enumerate() {
                let y = (rows.y0 + i as i64) as f64;
                for p in [[lo, y], [hi, y], [lo - 1e-12, y], [hi + 1e-12, y], [lo - 1e-3, y], [hi + 0.7, y]] {
                    if rows.far(p) {
                        assert!(h.distance_sq(p) > m2 * 0.99, "case {case}: {p:?} called far");
                    }
                }
            }
            let b = h.bbox();
            for y in (b[1].floor() as i64 - 2)..=(b[3].ceil() as i64 + 2) {
                for x in (b[0].floor() as i64 - 2)..=(b[2].ceil() as i64 + 2) {
                    for p in [[x as f64, y as f64], [x as f64 + 0.5, y as f64]] {
                        let d = h.distance_sq(p);
                        if rows.far(p) {
                            assert!(d > m2 * 0.99, "case {case}: {p:?} called far at squared distance {d}");
                            called += 1;
                        }
                        away += usize::from(d > 2.0);
                    }
                }
            }
        }
        assert!(called * 10 >= away * 9, "{called} of {away} points beyond sqrt 2 called far");
    }

    /// A point the inner rows hold gets distance 0 from the hull (the rows' promise), on random
    /// hulls at fractional offsets (as predicted hulls are), at the rows' end points and on every
    /// pixel around; and the rows hold nearly every pixel the inside test finds inside.
    #[test]
    fn inner_rows_hold_only_points_at_distance_zero() {
        let (mut inside, mut held) = (0usize, 0usize);
        for (case, h) in random_hulls(5) {
            let rows = h.inner_rows();
            let b = h.bbox();
            for (i, &[lo, hi]) in rows.rows.iter().enumerate() {
                let y = (rows.y0 + i as i64) as f64;
                for p in [[lo, y], [hi, y], [(lo + hi) * 0.5, y]] {
                    if rows.contains(p) {
                        assert_eq!(h.distance_sq(p), 0.0, "case {case}: {p:?} held, not inside");
                    }
                }
            }
            for y in (b[1].floor() as i64 - 1)..=(b[3].ceil() as i64 + 1) {
                for x in (b[0].floor() as i64 - 1)..=(b[2].ceil() as i64 + 1) {
                    let p = [x as f64, y as f64];
                    let d = h.distance_sq(p);
                    if rows.contains(p) {
                        assert_eq!(d, 0.0, "case {case}: {p:?} held, not inside");
                        held += 1;
                    }
                    inside += usize::from(d == 0.0);
                    // off the rows: a fractional y is never held
                    assert!(!rows.contains([p[0], p[1] + 0.25]));
                }
            }
        }
        assert!(held as f64 > 0.8 * inside as f64, "{held} of {inside} inside pixels held");
    }

    /// `distance_sq_unless_beyond` gives the distance, or infinity only when the distance is
    /// above the limit: on random hulls at fractional offsets, pixels around them and limits from
    /// 0 to beyond the distances.
    #[test]
    fn distance_unless_beyond_is_the_distance_or_beyond() {
        let mut uniform = crate::test_rng::uniform(9u64);
        let (mut skipped, mut checked) = (0usize, 0usize);
        for case in 0..80 {
            let n = uniform(1.0, 200.0) as usize;
            let (cx, cy, r) = (uniform(0.0, 300.0), uniform(0.0, 200.0), uniform(1.0, 40.0));
            let pts: Vec<[f64; 2]> =
                (0..n).map(|_| [(cx + uniform(-r, r)).round(), (cy + uniform(-r, r)).round()]).collect();
            let Some(h) = Hull::from_points(&pts, if case % 3 == 0 { 0.0 } else { 0.5 }) else { continue };
            let h = h.translated(uniform(-3.0, 3.0), if case % 2 == 0 { 0.5 } else { uniform(-3.0, 3.0) });
            let b = h.bbox();
            for y in (b[1].floor() as i64 - 6)..=(b[3].ceil() as i64 + 6) {
                for x in (b[0].floor() as i64 - 6)..=(b[2].ceil() as i64 + 6) {
                    let p = [x as f64, y as f64];
                    let d = h.distance_sq(p);
                    for limit in [0.0, 1e-9, 0.25, d, d * 0.999, uniform(0.0, 50.0)] {
                        let u = h.distance_sq_unless_beyond(p, limit);
                        if u == f64::INFINITY {
                            assert!(d > limit, "case {case}, {p:?}, limit {limit}: {d} skipped");
                            skipped += 1;
                        } else {
                            assert_eq!(u.to_bits(), d.to_bits(), "case {case}, {p:?}, limit {limit}");
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(skipped > checked / 4, "{skipped} of {checked} skipped");
    }

    #[test]
    fn overlap_disjoint_touching_nested_partial() {
        let a = Hull::from_points(&square(0.0, 0.0, 9.0, 9.0), 0.5).unwrap(); // [-0.5, 9.5]^2
        let far = Hull::from_points(&square(20.0, 0.0, 29.0, 9.0), 0.5).unwrap();
        assert_eq!(overlap_ratio(&a, &far), 0.0);
        // Touching: footprints share the edge x = 9.5.
        let touch = Hull::from_points(&square(10.0, 0.0, 19.0, 9.0), 0.5).unwrap();
        assert_eq!(overlap_ratio(&a, &touch), 0.0);
        // Touching at a corner only.
        let corner = Hull::from_points(&square(10.0, 10.0, 12.0, 12.0), 0.5).unwrap();
        assert_eq!(overlap_ratio(&a, &corner), 0.0);
        // Nested: ratio 1 whatever the size difference.
        let inner = Hull::from_points(&square(3.0, 3.0, 4.0, 4.0), 0.5).unwrap();
        assert!((overlap_ratio(&a, &inner) - 1.0).abs() < 1e-9);
        assert!((overlap_ratio(&inner, &a) - 1.0).abs() < 1e-9);
        // Partial: a 10x10 square shifted by 5 in x overlaps half.
        let half = a.translated(5.0, 0.0);
        assert!((overlap_ratio(&a, &half) - 0.5).abs() < 1e-9);
        // Symmetric.
        assert_eq!(overlap_ratio(&half, &a), overlap_ratio(&a, &half));
    }

    #[test]
    fn overlap_with_degenerate_hulls() {
        let a = Hull::from_points(&square(0.0, 0.0, 9.0, 9.0), 0.0).unwrap(); // [0, 9]^2
        let pin = Hull::from_points(&[[4.0, 4.0]], 0.0).unwrap();
        let pout = Hull::from_points(&[[14.0, 4.0]], 0.0).unwrap();
        let ponb = Hull::from_points(&[[9.0, 4.0]], 0.0).unwrap();
        assert_eq!(overlap_ratio(&a, &pin), 1.0);
        assert_eq!(overlap_ratio(&pout, &a), 0.0);
        assert_eq!(overlap_ratio(&a, &ponb), 1.0);
        // A segment crossing the square with both ends outside.
        let seg = Hull::from_points(&[[-5.0, 4.0], [15.0, 4.0]], 0.0).unwrap();
        assert_eq!(overlap_ratio(&a, &seg), 1.0);
        // Two crossing segments, and two parallel ones.
        let s2 = Hull::from_points(&[[0.0, -5.0], [0.0, 5.0]], 0.0).unwrap();
        let s3 = Hull::from_points(&[[-5.0, 0.0], [5.0, 0.0]], 0.0).unwrap();
        let s4 = Hull::from_points(&[[-5.0, 1.0], [5.0, 1.0]], 0.0).unwrap();
        assert_eq!(overlap_ratio(&s2, &s3), 1.0);
        assert_eq!(overlap_ratio(&s3, &s4), 0.0);
    }

    #[test]
    fn centroid_plain_and_weighted() {
        let pts = [[0.0, 0.0], [2.0, 0.0], [4.0, 6.0]];
        assert_eq!(centroid(&pts, None), Some([2.0, 2.0]));
        assert_eq!(centroid(&pts, Some(&[1.0, 1.0, 2.0])), Some([2.5, 3.0]));
        assert_eq!(centroid(&[], None), None);
        assert_eq!(centroid(&pts, Some(&[0.0, 0.0, 0.0])), None);
    }
}
