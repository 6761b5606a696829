//! The RGB8 canvas and its drawing primitives.
//!
//! Coordinates: pixel `(i, j)` is column `i`, row `j` (origin top-left), and
//! its centre is the point `(i, j)`, the same convention as event
//! coordinates, so an event at `(x, y)` is drawn on pixel `(x, y)` and a
//! hull computed from event coordinates outlines exactly those pixels.
//! Everything is clipped to the canvas; nothing panics on coordinates.

use evtrack_core::FrameImage;

use crate::font;
use crate::geom::scanline_spans;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// An 8-bit RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Canvas {
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

impl Canvas {
    /// A `width x height` canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: Rgb) -> Self {
        let n = width as usize * height as usize;
        let mut pixels = Vec::with_capacity(n * 3);
        for _ in 0..n {
            pixels.extend_from_slice(&background);
        }
        Self { width, height, pixels }
    }

    /// A canvas showing a grayscale synthetic frame (gray `g` becomes `(g, g, g)`).
    pub fn from_frame(frame: &FrameImage) -> Self {
        let pixels = frame.pixels.iter().flat_map(|&g| [g, g, g]).collect();
        Self { width: frame.width as u32, height: frame.height as u32, pixels }
    }

    /// Wraps an RGB8 buffer; `None` if its length is not `width * height * 3`.
    pub fn from_rgb(width: u32, height: u32, pixels: Vec<u8>) -> Option<Self> {
        (pixels.len() == width as usize * height as usize * 3).then_some(Self { width, height, pixels })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The RGB8 bytes, row-major.
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// Takes the RGB8 bytes.
    pub fn into_pixels(self) -> Vec<u8> {
        self.pixels
    }

    #[inline]
    fn offset(&self, x: i64, y: i64) -> Option<usize> {
        (x >= 0 && y >= 0 && (x as u64) < self.width as u64 && (y as u64) < self.height as u64)
            .then(|| (y as usize * self.width as usize + x as usize) * 3)
    }

    /// The colour at `(x, y)`, `None` outside.
    pub fn get(&self, x: i64, y: i64) -> Option<Rgb> {
        self.offset(x, y).map(|i| [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]])
    }

    /// Sets pixel `(x, y)` (ignored outside the canvas).
    #[inline]
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if let Some(i) = self.offset(x, y) {
            self.pixels[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Blends `c` over pixel `(x, y)` with opacity `alpha` (0 = keep, 255 = replace).
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: u8) {
        if let Some(i) = self.offset(x, y) {
            let a = alpha as u32;
            for (dst, src) in self.pixels[i..i + 3].iter_mut().zip(c) {
                *dst = ((src as u32 * a + *dst as u32 * (255 - a) + 127) / 255) as u8;
            }
        }
    }

    /// Fills every pixel with `c`.
    pub fn clear(&mut self, c: Rgb) {
        for px in self.pixels.chunks_exact_mut(3) {
            px.copy_from_slice(&c);
        }
    }

    /// Fills the `w x h` rectangle whose top-left pixel is `(x, y)`.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: u32, h: u32, c: Rgb) {
        let x0 = x.max(0);
        let y0 = y.max(0);
        let x1 = (x + w as i64).min(self.width as i64);
        let y1 = (y + h as i64).min(self.height as i64);
        for yy in y0..y1 {
            for xx in x0..x1 {
                self.set(xx, yy, c);
            }
        }
    }

    /// Outlines the `w x h` rectangle whose top-left pixel is `(x, y)` (1 pixel wide).
    pub fn rect(&mut self, x: i64, y: i64, w: u32, h: u32, c: Rgb) {
        if w == 0 || h == 0 {
            return;
        }
        let (x1, y1) = (x + w as i64 - 1, y + h as i64 - 1);
        self.line(x, y, x1, y, c, 1);
        self.line(x, y1, x1, y1, c, 1);
        self.line(x, y, x, y1, c, 1);
        self.line(x1, y, x1, y1, c, 1);
    }

    /// Stamps a `t x t` square centred on `(x, y)` (a single pixel for `t <= 1`).
    fn stamp(&mut self, x: i64, y: i64, c: Rgb, t: u32) {
        if t <= 1 {
            self.set(x, y, c);
            return;
        }
        let lo = -((t as i64 - 1) / 2);
        for dy in lo..lo + t as i64 {
            for dx in lo..lo + t as i64 {
                self.set(x + dx, y + dy, c);
            }
        }
    }

    /// A straight line from `(x0, y0)` to `(x1, y1)`, both endpoints included
    /// (Bresenham), `thickness` pixels wide (a square brush).
    pub fn line(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb, thickness: u32) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        // Clip hopelessly long lines to keep the loop bounded.
        if dx > 1 << 20 || -dy > 1 << 20 {
            return;
        }
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            self.stamp(x, y, c, thickness);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// A line between real-valued points (rounded to the nearest pixel).
    pub fn line_f(&mut self, a: [f64; 2], b: [f64; 2], c: Rgb, thickness: u32) {
        if a.iter().chain(&b).all(|v| v.is_finite() && v.abs() < 1e7) {
            self.line(a[0].round() as i64, a[1].round() as i64, b[0].round() as i64, b[1].round() as i64, c, thickness);
        }
    }

    /// An open polyline through `points`.
    pub fn polyline(&mut self, points: &[[f64; 2]], c: Rgb, thickness: u32) {
        if let [p] = points {
            self.line_f(*p, *p, c, thickness);
        }
        for w in points.windows(2) {
            self.line_f(w[0], w[1], c, thickness);
        }
    }

    /// A closed polygon outline (last vertex joined to the first). One or two
    /// vertices draw a point or a segment.
    pub fn polygon(&mut self, points: &[[f64; 2]], c: Rgb, thickness: u32) {
        self.polyline(points, c, thickness);
        if points.len() > 2 {
            self.line_f(points[points.len() - 1], points[0], c, thickness);
        }
    }

    /// Fills a polygon (any simple or self-intersecting polygon, even-odd
    /// rule). Rasterisation rule: pixel `(i, j)` is filled exactly when its
    /// centre, the point `(i, j)`, is inside by [`crate::point_in_polygon`]
    /// (edges crossing row `j` are those with one end `> j` and the other
    /// `<= j`; a pixel is inside when an odd number of crossings lie strictly
    /// right of it). So a polygon's left/top boundary points count as inside and
    /// its right/bottom ones as outside, and adjacent polygons sharing an edge
    /// never both fill a pixel.
    pub fn fill_polygon(&mut self, points: &[[f64; 2]], c: Rgb) {
        for (j, spans) in scanline_spans(points, 0, self.height as i64 - 1) {
            for (a, b) in spans {
                for i in a.max(0)..b.min(self.width as i64) {
                    self.set(i, j, c);
                }
            }
        }
    }

    /// Circle outline of radius `r` around `(cx, cy)`: pixels whose centre is
    /// within `thickness / 2` of the circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, c: Rgb, thickness: u32) {
        if !(cx.is_finite() && cy.is_finite() && (0.0..=1e5).contains(&r)) {
            return;
        }
        let half = (thickness.max(1) as f64) / 2.0;
        let ro = r + half;
        let ri = (r - half).max(0.0);
        for y in (cy - ro).floor() as i64..=(cy + ro).ceil() as i64 {
            for x in (cx - ro).floor() as i64..=(cx + ro).ceil() as i64 {
                let d2 = (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2);
                if d2 <= ro * ro && d2 >= ri * ri {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// Filled disc: every pixel whose centre is within `r` of `(cx, cy)`.
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        if !(cx.is_finite() && cy.is_finite() && (0.0..=1e5).contains(&r)) {
            return;
        }
        for y in (cy - r).floor() as i64..=(cy + r).ceil() as i64 {
            for x in (cx - r).floor() as i64..=(cx + r).ceil() as i64 {
                if (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2) <= r * r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// An arrow from `from` to `to` with a two-stroke head of length `head`
    /// pixels at `to` (30 degrees each side).
    pub fn arrow(&mut self, from: [f64; 2], to: [f64; 2], c: Rgb, thickness: u32, head: f64) {
        self.line_f(from, to, c, thickness);
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if !(len.is_finite() && len > 0.0) {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let (s, co) = (std::f64::consts::FRAC_PI_6.sin(), std::f64::consts::FRAC_PI_6.cos());
        for sign in [-1.0, 1.0] {
            let bx = -ux * co - sign * -uy * s;
            let by = -uy * co - sign * ux * s;
            self.line_f(to, [to[0] + bx * head, to[1] + by * head], c, thickness);
        }
    }

    /// Draws `text` with the embedded 5x7 font, top-left at `(x, y)`, each font
    /// pixel a `scale x scale` block. `\n` starts a new line. Returns the
    /// bounding box `(width, height)` (see [`font::text_size`] for one line).
    pub fn text(&mut self, x: i64, y: i64, text: &str, c: Rgb, scale: u32) -> (u32, u32) {
        let s = scale.max(1) as i64;
        let (mut w, mut lines) = (0u32, 0u32);
        for (li, line) in text.split('\n').enumerate() {
            let ly = y + li as i64 * font::LINE_H as i64 * s;
            for (ci, ch) in line.chars().enumerate() {
                let cx = x + ci as i64 * font::ADVANCE as i64 * s;
                for col in 0..font::GLYPH_W {
                    for row in 0..font::GLYPH_H {
                        if font::pixel(ch, col, row) {
                            self.fill_rect(cx + col as i64 * s, ly + row as i64 * s, s as u32, s as u32, c);
                        }
                    }
                }
            }
            w = w.max(font::text_size(line, s as u32).0);
            lines += 1;
        }
        let h = if w == 0 { 0 } else { ((lines - 1) * font::LINE_H + font::GLYPH_H) * s as u32 };
        (w, h)
    }

    /// Draws one line of text rotated 90 degrees counter-clockwise (reading
    /// bottom to top), with its bounding box's top-left at `(x, y)`. Returns
    /// `(width, height)` of that box.
    pub fn text_vertical(&mut self, x: i64, y: i64, text: &str, c: Rgb, scale: u32) -> (u32, u32) {
        let s = scale.max(1) as i64;
        let (len, glyph_h) = font::text_size(text, s as u32);
        for (ci, ch) in text.chars().enumerate() {
            for col in 0..font::GLYPH_W {
                for row in 0..font::GLYPH_H {
                    if font::pixel(ch, col, row) {
                        // Unrotated position (u, v) maps to (v, len - 1 - u).
                        let u = (ci as i64 * font::ADVANCE as i64 + col as i64) * s;
                        let v = row as i64 * s;
                        self.fill_rect(x + v, y + len as i64 - u - s, s as u32, s as u32, c);
                    }
                }
            }
        }
        (glyph_h, len)
    }

    /// Draws text (colours `[foreground, background]`) on a filled background
    /// box with a margin of `scale` pixels (for labels over busy images).
    /// Returns the box size.
    pub fn text_boxed(&mut self, x: i64, y: i64, text: &str, [fg, bg]: [Rgb; 2], scale: u32) -> (u32, u32) {
        let pad = scale.max(1);
        let mut probe = Canvas::new(0, 0, bg);
        let (w, h) = probe.text(0, 0, text, fg, scale);
        self.fill_rect(x, y, w + 2 * pad, h + 2 * pad, bg);
        self.text(x + pad as i64, y + pad as i64, text, fg, scale);
        (w + 2 * pad, h + 2 * pad)
    }

    /// Nearest-neighbour upscale by an integer factor (`factor <= 1` copies).
    pub fn upscale(&self, factor: u32) -> Canvas {
        let f = factor.max(1);
        if f == 1 {
            return self.clone();
        }
        let (w, h) = (self.width * f, self.height * f);
        let mut pixels = Vec::with_capacity(w as usize * h as usize * 3);
        for y in 0..self.height as usize {
            let row = &self.pixels[y * self.width as usize * 3..(y + 1) * self.width as usize * 3];
            let start = pixels.len();
            for px in row.chunks_exact(3) {
                for _ in 0..f {
                    pixels.extend_from_slice(px);
                }
            }
            let end = pixels.len();
            for _ in 1..f {
                pixels.extend_from_within(start..end);
            }
        }
        Canvas { width: w, height: h, pixels }
    }

    /// Copies `src` onto this canvas with its top-left at `(x, y)` (clipped).
    pub fn blit(&mut self, src: &Canvas, x: i64, y: i64) {
        for sy in 0..src.height as i64 {
            for sx in 0..src.width as i64 {
                if let Some(c) = src.get(sx, sy) {
                    self.set(x + sx, y + sy, c);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colors::{BLACK, RED, WHITE};

    fn count(c: &Canvas, col: Rgb) -> usize {
        c.pixels().chunks_exact(3).filter(|p| *p == col).count()
    }

    #[test]
    fn line_endpoints_set_and_length() {
        let mut c = Canvas::new(20, 10, BLACK);
        c.line(2, 3, 15, 8, WHITE, 1);
        assert_eq!(c.get(2, 3), Some(WHITE));
        assert_eq!(c.get(15, 8), Some(WHITE));
        assert_eq!(count(&c, WHITE), 14, "one pixel per step of the major axis");
        let mut c = Canvas::new(20, 10, BLACK);
        c.line(15, 8, 2, 3, WHITE, 1);
        assert_eq!(count(&c, WHITE), 14);
        let mut c = Canvas::new(20, 10, BLACK);
        c.line(0, 5, 19, 5, RED, 3);
        assert_eq!(count(&c, RED), 60);
        assert_eq!(c.get(0, 4), Some(RED));
        assert_eq!(c.get(0, 7), Some(BLACK));
        // Clipping: a line far outside draws only the visible part.
        let mut c = Canvas::new(5, 5, BLACK);
        c.line(-100, 2, 100, 2, WHITE, 1);
        assert_eq!(count(&c, WHITE), 5);
    }

    #[test]
    fn filled_square_covers_exactly_its_area() {
        let mut c = Canvas::new(20, 20, BLACK);
        c.fill_polygon(&[[3.0, 4.0], [10.0, 4.0], [10.0, 9.0], [3.0, 9.0]], WHITE);
        // Pixel centres 3..10 x 4..9 (left/top inclusive, right/bottom exclusive).
        assert_eq!(count(&c, WHITE), 7 * 5);
        for y in 0..20 {
            for x in 0..20 {
                let inside = (3..10).contains(&x) && (4..9).contains(&y);
                assert_eq!(c.get(x, y) == Some(WHITE), inside, "({x},{y})");
            }
        }
        let mut c = Canvas::new(20, 20, BLACK);
        c.fill_rect(3, 4, 7, 5, WHITE);
        assert_eq!(count(&c, WHITE), 35);
        c.rect(0, 0, 20, 20, RED);
        assert_eq!(count(&c, RED), 76);
    }

    #[test]
    fn disc_circle_arrow() {
        let mut c = Canvas::new(21, 21, BLACK);
        c.disc(10.0, 10.0, 3.0, WHITE);
        assert_eq!(count(&c, WHITE), 29, "lattice points within radius 3");
        let mut c = Canvas::new(21, 21, BLACK);
        c.circle(10.0, 10.0, 5.0, WHITE, 1);
        assert_eq!(c.get(15, 10), Some(WHITE));
        assert_eq!(c.get(10, 10), Some(BLACK));
        let mut c = Canvas::new(21, 21, BLACK);
        c.arrow([2.0, 10.0], [18.0, 10.0], RED, 1, 4.0);
        assert_eq!(c.get(2, 10), Some(RED));
        assert_eq!(c.get(18, 10), Some(RED));
        assert_eq!(c.get(15, 8), Some(RED), "upper head stroke");
        assert_eq!(c.get(15, 12), Some(RED), "lower head stroke");
    }

    #[test]
    fn text_renders_inside_its_box() {
        let mut c = Canvas::new(100, 30, BLACK);
        let (w, h) = c.text(5, 6, "Ab1", WHITE, 2);
        assert_eq!((w, h), (34, 14));
        let mut n = 0;
        for y in 0..30 {
            for x in 0..100 {
                if c.get(x, y) == Some(WHITE) {
                    n += 1;
                    assert!((5..5 + w as i64).contains(&x) && (6..6 + h as i64).contains(&y), "({x},{y}) outside");
                }
            }
        }
        assert!(n > 20, "text left {n} pixels");
        let mut v = Canvas::new(30, 100, BLACK);
        let (vw, vh) = v.text_vertical(3, 4, "Ab1", WHITE, 2);
        assert_eq!((vw, vh), (14, 34));
        let mut m = 0;
        for y in 0..100 {
            for x in 0..30 {
                if v.get(x, y) == Some(WHITE) {
                    m += 1;
                    assert!((3..3 + vw as i64).contains(&x) && (4..4 + vh as i64).contains(&y), "({x},{y}) outside");
                }
            }
        }
        assert_eq!(m, n, "rotation keeps every pixel");
    }

    #[test]
    fn upscale_and_blend() {
        let mut c = Canvas::new(2, 1, BLACK);
        c.set(1, 0, WHITE);
        let u = c.upscale(3);
        assert_eq!((u.width(), u.height()), (6, 3));
        assert_eq!(u.get(2, 2), Some(BLACK));
        assert_eq!(u.get(3, 0), Some(WHITE));
        assert_eq!(u.get(5, 2), Some(WHITE));
        let mut b = Canvas::new(1, 1, [0, 0, 0]);
        b.blend(0, 0, [255, 255, 255], 128);
        assert_eq!(b.get(0, 0), Some([128, 128, 128]));
        let f = Canvas::from_frame(&FrameImage { width: 2, height: 1, pixels: vec![0, 255] });
        assert_eq!(f.get(1, 0), Some(WHITE));
        assert!(Canvas::from_rgb(2, 2, vec![0; 11]).is_none());
    }
}
