//! Object geometry: unions of ellipses and rectangles in sensor coordinates.
//!
//! Coordinates are in pixels with the centre of pixel `(x, y)` at the point
//! `(x, y)` (so the sensor's pixel centres span `[0, width-1] x [0, height-1]`),
//! `x` to the right and `y` down, as in the events.

/// One convex piece of a [`Shape`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Part {
    /// An ellipse with semi-axes `semi_axes = [a, b]` along its rotated local
    /// `u` and `v` axes.
    Ellipse {
        /// Centre in pixels.
        center: [f64; 2],
        /// Semi-axes `[a, b]` in pixels (both > 0).
        semi_axes: [f64; 2],
        /// Rotation of the local `u` axis from the sensor `x` axis, radians.
        angle: f64,
    },
    /// A rectangle with half-sizes `half_size = [hw, hh]`.
    Rect {
        /// Centre in pixels.
        center: [f64; 2],
        /// Half width and half height in pixels (both > 0).
        half_size: [f64; 2],
        /// Rotation, radians.
        angle: f64,
    },
}

impl Part {
    /// Signed distance from `(x, y)` to the part's boundary: negative inside.
    /// Exact for rectangles; for ellipses the first-order approximation
    /// `(f - 1) / |grad f|` with `f = sqrt(u^2/a^2 + v^2/b^2)`, exact on the
    /// boundary and accurate to a fraction of a pixel within a few pixels of it.
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        match *self {
            Part::Ellipse { center, semi_axes: [a, b], angle } => {
                let (s, c) = angle.sin_cos();
                let (dx, dy) = (x - center[0], y - center[1]);
                let u = dx * c + dy * s;
                let v = -dx * s + dy * c;
                ellipse_sd(u, v, 1.0 / (a * a), 1.0 / (b * b), a.min(b))
            }
            Part::Rect { center, half_size, angle } => {
                let (s, c) = angle.sin_cos();
                let (dx, dy) = (x - center[0], y - center[1]);
                let u = dx * c + dy * s;
                let v = -dx * s + dy * c;
                rect_sd(u, v, half_size[0], half_size[1])
            }
        }
    }

    /// `n` points on the part's boundary (counter-clockwise in the
    /// mathematical sense of the `(x, y)` plane).
    pub fn boundary(&self, n: usize) -> Vec<[f64; 2]> {
        match *self {
            Part::Ellipse { center, semi_axes: [a, b], angle } => {
                let (s, c) = angle.sin_cos();
                (0..n)
                    .map(|k| {
                        let th = std::f64::consts::TAU * k as f64 / n as f64;
                        let (u, v) = (a * th.cos(), b * th.sin());
                        [center[0] + u * c - v * s, center[1] + u * s + v * c]
                    })
                    .collect()
            }
            Part::Rect { center, half_size: [hw, hh], angle } => {
                let (s, c) = angle.sin_cos();
                [[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]]
                    .iter()
                    .map(|&[u, v]| [center[0] + u * c - v * s, center[1] + u * s + v * c])
                    .collect()
            }
        }
    }

    /// Axis-aligned bounding box `[x0, y0, x1, y1]`.
    pub fn bbox(&self) -> [f64; 4] {
        match *self {
            Part::Ellipse { center, semi_axes: [a, b], angle } => {
                let (s, c) = angle.sin_cos();
                let ex = ((a * c).powi(2) + (b * s).powi(2)).sqrt();
                let ey = ((a * s).powi(2) + (b * c).powi(2)).sqrt();
                [center[0] - ex, center[1] - ey, center[0] + ex, center[1] + ey]
            }
            Part::Rect { center, half_size: [hw, hh], angle } => {
                let (s, c) = angle.sin_cos();
                let ex = (hw * c).abs() + (hh * s).abs();
                let ey = (hw * s).abs() + (hh * c).abs();
                [center[0] - ex, center[1] - ey, center[0] + ex, center[1] + ey]
            }
        }
    }
}

/// Signed distance to an ellipse in its local frame (see [`Part::signed_distance`]).
#[inline]
pub(crate) fn ellipse_sd(u: f64, v: f64, ia2: f64, ib2: f64, min_axis: f64) -> f64 {
    let f2 = u * u * ia2 + v * v * ib2;
    if f2 < 0.25 {
        // Deep inside: at least half the smaller semi-axis from the boundary.
        return -(1.0 - f2.sqrt()) * min_axis;
    }
    let f = f2.sqrt();
    let gx = u * ia2;
    let gy = v * ib2;
    let g = (gx * gx + gy * gy).sqrt() / f;
    (f - 1.0) / g
}

/// Exact signed distance to an axis-aligned rectangle centred at the origin.
#[inline]
pub(crate) fn rect_sd(u: f64, v: f64, hw: f64, hh: f64) -> f64 {
    let qx = u.abs() - hw;
    let qy = v.abs() - hh;
    let ox = qx.max(0.0);
    let oy = qy.max(0.0);
    (ox * ox + oy * oy).sqrt() + qx.max(qy).min(0.0)
}

/// An object's true shape at one instant: the union of its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The object's reference point (path position) in pixels.
    pub origin: [f64; 2],
    /// The object's rotation in radians (the frame of its texture).
    pub angle: f64,
    /// Convex pieces whose union is the shape.
    pub parts: Vec<Part>,
}

impl Shape {
    /// Signed distance to the outline of the union: the minimum of the parts'
    /// signed distances (negative inside; exact sign, magnitude exact near the
    /// outline for rectangles, first-order for ellipses).
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        self.parts.iter().map(|p| p.signed_distance(x, y)).fold(f64::INFINITY, f64::min)
    }

    /// Whether `(x, y)` lies inside the shape.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.signed_distance(x, y) <= 0.0
    }

    /// Axis-aligned bounding box `[x0, y0, x1, y1]` of the union.
    pub fn bbox(&self) -> [f64; 4] {
        let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for p in &self.parts {
            let q = p.bbox();
            b = [b[0].min(q[0]), b[1].min(q[1]), b[2].max(q[2]), b[3].max(q[3])];
        }
        b
    }

    /// Points sampled on the parts' boundaries (48 per ellipse, the corners of
    /// rectangles); their convex hull is the shape's convex hull up to the
    /// ellipse sampling (within 0.3 % of the semi-axis).
    pub fn outline_points(&self) -> Vec<[f64; 2]> {
        self.parts.iter().flat_map(|p| p.boundary(48)).collect()
    }

    /// Convex hull of the outline, counter-clockwise (positive signed area in
    /// the `(x, y)` plane), not closed.
    pub fn hull(&self) -> Vec<[f64; 2]> {
        convex_hull(self.outline_points())
    }
}

/// Andrew's monotone chain: convex hull, counter-clockwise (positive signed
/// area), not closed, collinear points removed. Fewer than three distinct
/// points are returned as they are (deduplicated).
pub fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.retain(|p| p[0].is_finite() && p[1].is_finite());
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for &p in &pts {
        while h.len() >= 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
            h.pop();
        }
        h.push(p);
    }
    let lower = h.len() + 1;
    for &p in pts.iter().rev().skip(1) {
        while h.len() >= lower && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
            h.pop();
        }
        h.push(p);
    }
    h.pop();
    h
}

/// Clips a convex polygon to the rectangle `[x0, x1] x [y0, y1]`
/// (Sutherland-Hodgman); keeps the orientation. May return an empty polygon.
pub fn clip_to_rect(poly: &[[f64; 2]], x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    let mut out = poly.to_vec();
    // Each edge: inside test value (>= 0 inside) as a linear function of the point.
    let edges: [(f64, f64, f64); 4] = [(1.0, 0.0, -x0), (-1.0, 0.0, x1), (0.0, 1.0, -y0), (0.0, -1.0, y1)];
    for (a, b, c) in edges {
        if out.is_empty() {
            break;
        }
        let f = |p: [f64; 2]| a * p[0] + b * p[1] + c;
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let cur = input[i];
            let prev = input[(i + input.len() - 1) % input.len()];
            let (fc, fp) = (f(cur), f(prev));
            if fc >= 0.0 {
                if fp < 0.0 {
                    out.push(lerp(prev, cur, fp / (fp - fc)));
                }
                out.push(cur);
            } else if fp >= 0.0 {
                out.push(lerp(prev, cur, fp / (fp - fc)));
            }
        }
    }
    out.dedup();
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
}

/// Signed area of a polygon (positive when counter-clockwise in `(x, y)`).
pub fn signed_area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_distance_is_exact_on_axes_and_signed() {
        let e = Part::Ellipse { center: [10.0, 5.0], semi_axes: [6.0, 3.0], angle: 0.0 };
        assert!((e.signed_distance(16.0, 5.0)).abs() < 1e-9);
        assert!((e.signed_distance(18.0, 5.0) - 2.0).abs() < 1e-9);
        assert!((e.signed_distance(10.0, 9.0) - 1.0).abs() < 1e-9);
        assert!(e.signed_distance(10.0, 5.0) < -1.0);
        let r = Part::Rect { center: [0.0, 0.0], half_size: [2.0, 1.0], angle: std::f64::consts::FRAC_PI_2 };
        assert!((r.signed_distance(0.0, 3.0) - 1.0).abs() < 1e-9);
        assert!((r.signed_distance(1.0, 0.0)).abs() < 1e-9);
    }

    #[test]
    fn hull_is_ccw_and_contains_all_points() {
        let s = Shape {
            origin: [0.0, 0.0],
            angle: 0.0,
            parts: vec![
                Part::Ellipse { center: [0.0, 0.0], semi_axes: [5.0, 2.0], angle: 0.3 },
                Part::Rect { center: [8.0, 3.0], half_size: [2.0, 2.0], angle: 0.0 },
            ],
        };
        let h = s.hull();
        assert!(signed_area(&h) > 0.0);
        let n = h.len();
        for p in s.outline_points() {
            for i in 0..n {
                let (a, b) = (h[i], h[(i + 1) % n]);
                let cr = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                assert!(cr >= -1e-9, "point {p:?} outside hull edge {a:?}-{b:?}");
            }
        }
    }

    #[test]
    fn clipping_keeps_orientation_and_bounds() {
        let sq = vec![[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]];
        let c = clip_to_rect(&sq, 0.0, 0.0, 10.0, 10.0);
        assert!((signed_area(&c) - 4.0).abs() < 1e-9);
        assert!(clip_to_rect(&sq, 5.0, 5.0, 10.0, 10.0).is_empty());
    }
}
