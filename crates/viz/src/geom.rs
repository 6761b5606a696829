//! Polygon rasterisation and the matching point-in-polygon test.

/// Whether the point `(x, y)` is inside the polygon `poly` (vertices in
/// order, not closed) by the even-odd rule, with the same boundary
/// convention as [`crate::Canvas::fill_polygon`]: an edge crosses the row
/// `y` when one end has `y_end > y` and the other `y_end <= y`; the point is
/// inside when an odd number of those crossings lie strictly to its right
/// (`x < x_crossing`). Polygons with fewer than 3 vertices contain nothing.
pub fn point_in_polygon(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    if poly.len() < 3 {
        return false;
    }
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[j], poly[i]);
        if (a[1] > y) != (b[1] > y) && x < crossing_x(a, b, y) {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The x at which edge `a-b` crosses the horizontal line at `y` (the edge is
/// known to cross it). Shared by the point test and the scanline fill so the
/// two agree bit for bit.
#[inline]
fn crossing_x(a: [f64; 2], b: [f64; 2], y: f64) -> f64 {
    a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
}

/// For each integer row `j` in `row_min..=row_max` crossed by the polygon,
/// the half-open integer column spans `[a, b)` of pixel centres inside it.
pub(crate) fn scanline_spans(poly: &[[f64; 2]], row_min: i64, row_max: i64) -> Vec<(i64, Vec<(i64, i64)>)> {
    let mut out = Vec::new();
    if poly.len() < 3 || poly.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return out;
    }
    let ymin = poly.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    let ymax = poly.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
    let lo = (ymin.floor() as i64).max(row_min);
    let hi = (ymax.ceil() as i64).min(row_max);
    let mut xs: Vec<f64> = Vec::new();
    for j in lo..=hi {
        let y = j as f64;
        xs.clear();
        let mut k = poly.len() - 1;
        for i in 0..poly.len() {
            let (a, b) = (poly[k], poly[i]);
            if (a[1] > y) != (b[1] > y) {
                xs.push(crossing_x(a, b, y));
            }
            k = i;
        }
        if xs.is_empty() {
            continue;
        }
        xs.sort_by(f64::total_cmp);
        // Pixel i is inside iff the number of crossings > i is odd, i.e.
        // xs[2m] <= i < xs[2m+1] for some m: columns ceil(xs[2m])..ceil(xs[2m+1]).
        let spans: Vec<(i64, i64)> = xs
            .chunks_exact(2)
            .map(|p| (clamp_col(p[0].ceil()), clamp_col(p[1].ceil())))
            .filter(|(a, b)| a < b)
            .collect();
        if !spans.is_empty() {
            out.push((j, spans));
        }
    }
    out
}

fn clamp_col(v: f64) -> i64 {
    v.clamp(-1e12, 1e12) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_boundary_convention() {
        let sq = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
        assert!(point_in_polygon(&sq, 0.0, 0.0), "top-left corner inside");
        assert!(point_in_polygon(&sq, 3.0, 3.0));
        assert!(!point_in_polygon(&sq, 4.0, 2.0), "right edge outside");
        assert!(!point_in_polygon(&sq, 2.0, 4.0), "bottom edge outside");
        assert!(!point_in_polygon(&sq[..2], 0.0, 0.0));
    }
}
