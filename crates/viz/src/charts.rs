//! Charts for the paper's figures: line plots (the k-distance elbow with its
//! eps marker; dotted measured points), scatter plots (events coloured by
//! label, with hulls, centroids and velocity arrows) and
//! grouped bar charts (Table 1). Each chart renders to a [`Canvas`] of the
//! requested size with a white background, a title, labelled axes with
//! "nice" ticks (steps of 1, 2 or 5 times a power of ten) and, when series
//! are named, a legend. Non-finite values are skipped.
//!
//! Text size follows the canvas: font scale `max(1, min(width, height) / 300)`.

use crate::Canvas;
use crate::Rgb;
use crate::colors::{BLACK, DARK_GRAY, LIGHT_GRAY, WHITE};
use crate::font::text_size;

/// A named series of points of a line plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Points `(x, y)` in data units, drawn joined in order.
    pub points: Vec<[f64; 2]>,
    /// Line colour.
    pub color: Rgb,
    /// Points drawn as dots on the line (data units; e.g. the measured points of a curve whose
    /// `points` also hold added end points). Empty: none.
    pub marks: Vec<[f64; 2]>,
}

/// A horizontal or vertical marker line at a data value, with a label.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position in data units (y for horizontal, x for vertical markers).
    pub value: f64,
    /// Text written beside the line (may be empty).
    pub label: String,
    /// Line colour.
    pub color: Rgb,
}

/// A line plot, e.g. the sorted k-distance curve with `eps` marked
/// (`hlines: [eps]`, `vlines: [knee index]`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Horizontal markers (at y values).
    pub hlines: Vec<Marker>,
    /// Vertical markers (at x values).
    pub vlines: Vec<Marker>,
}

/// One point of a scatter plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScatterPoint {
    /// x in data units.
    pub x: f64,
    /// y in data units.
    pub y: f64,
    /// Colour.
    pub color: Rgb,
}

/// A scatter plot, e.g. a window's events coloured by label with the
/// objects' hulls drawn over them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScatterPlot {
    /// Title above the plot.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The points, drawn in order (later ones on top).
    pub points: Vec<ScatterPoint>,
    /// Polygon outlines (closed) drawn over the points, with their colours.
    pub polygons: Vec<(Vec<[f64; 2]>, Rgb)>,
    /// Arrows `(from, to, colour)` in data units drawn over the polygons, each with a dot at
    /// `from` (an object's centroid and its velocity; `from == to`: the dot alone).
    pub arrows: Vec<([f64; 2], [f64; 2], Rgb)>,
    /// x range; `None` = from the data.
    pub x_range: Option<(f64, f64)>,
    /// y range; `None` = from the data.
    pub y_range: Option<(f64, f64)>,
    /// Whether y grows downwards (image coordinates, as in event frames).
    pub y_down: bool,
    /// Point radius in canvas pixels (0 = single pixels).
    pub point_radius: f64,
    /// Legend entries (text, colour).
    pub legend: Vec<(String, Rgb)>,
    /// One unit on x as long as one on y (the plot area is narrowed or shortened, centred): for
    /// pictures of the sensor, so that a 346 x 260 frame keeps its shape.
    pub equal_aspect: bool,
}

/// A grouped bar chart, e.g. Table 1: groups = scenarios, one bar per
/// algorithm in each group.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarChart {
    /// Title above the chart.
    pub title: String,
    /// Label of the value axis.
    pub y_label: String,
    /// Group names, along the x axis.
    pub groups: Vec<String>,
    /// Bar series (legend text, colour): one bar per series in each group.
    pub series: Vec<(String, Rgb)>,
    /// `values[g][s]`: the bar of series `s` in group `g` (missing entries
    /// and non-finite values draw no bar).
    pub values: Vec<Vec<f64>>,
    /// `errors[g][s]`: the half-length of an error bar on that bar (a standard deviation, say),
    /// drawn in black; missing, zero and non-finite entries draw none.
    pub errors: Vec<Vec<f64>>,
    /// Value range; `None` = from 0 (or the minimum if negative) to the maximum.
    pub y_range: Option<(f64, f64)>,
}

/// "Nice" tick positions covering `[lo, hi]` with about `target` ticks.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let step = nice_step((hi - lo) / target.max(1) as f64);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).take(1000).map(|k| k as f64 * step).collect()
}

fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Formats a tick value with as many decimals as the tick step needs.
pub fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() { (-step.log10().floor()).max(0.0) as usize } else { 0 };
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

fn font_scale(w: u32, h: u32) -> u32 {
    (w.min(h) / 300).max(1)
}

fn range_of(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if hi - lo < 1e-12 {
        return Some((lo - 1.0, hi + 1.0));
    }
    Some((lo, hi))
}

fn pad_range((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let d = (hi - lo) * frac;
    (lo - d, hi + d)
}

/// Where a chart's plot area (the axes box, data drawn inside) lies on its
/// canvas, in pixels, all bounds inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotArea {
    /// Leftmost column.
    pub left: i64,
    /// Top row.
    pub top: i64,
    /// Rightmost column.
    pub right: i64,
    /// Bottom row.
    pub bottom: i64,
}

impl PlotArea {
    /// Whether pixel `(x, y)` lies in the area.
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= self.left && x <= self.right && y >= self.top && y <= self.bottom
    }
}

/// Plot area and data-to-pixel mapping.
#[derive(Debug, Clone, Copy)]
struct Axes {
    left: i64,
    top: i64,
    right: i64,
    bottom: i64,
    x: (f64, f64),
    y: (f64, f64),
    y_down: bool,
    scale: u32,
}

/// The largest scale up to `preferred` (at least 1) at which `text` is at most `max_w` wide.
fn fit_scale(text: &str, max_w: u32, preferred: u32) -> u32 {
    (1..=preferred.max(1)).rev().find(|&sc| text_size(text, sc).0 <= max_w).unwrap_or(1)
}

impl Axes {
    /// Places the plot area: the y tick labels' width on the left, the
    /// legend (outside the plot, so it never hides data) on the right.
    fn layout(
        w: u32,
        h: u32,
        x: (f64, f64),
        y: (f64, f64),
        y_down: bool,
        has_title: bool,
        legend: &[(&str, Rgb)],
    ) -> Self {
        let s = font_scale(w, h);
        let ch = 8 * s as i64;
        let yt = nice_ticks(y.0.min(y.1), y.0.max(y.1), 6);
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        let tick_w = yt.iter().map(|&v| text_size(&tick_label(v, ystep), s).0).max().unwrap_or(0) as i64;
        // y label column, gap, tick labels, tick marks.
        let left = ch / 2 + 7 * s as i64 + ch / 2 + tick_w + 2 + ch / 2 + 1;
        let top = if has_title { 3 * ch + ch / 2 } else { ch };
        let legend_w = legend_width(legend, s);
        let right = w as i64 - ch - if legend_w > 0 { legend_w + ch } else { ch };
        let bottom = h as i64 - 4 * ch;
        Self { left, top, right: right.max(left + 1), bottom: bottom.max(top + 1), x, y, y_down, scale: s }
    }

    fn area(&self) -> PlotArea {
        PlotArea { left: self.left, top: self.top, right: self.right, bottom: self.bottom }
    }

    /// Narrows (or shortens) the plot area, keeping it centred, so that a unit on x and a unit
    /// on y have the same length in pixels.
    fn equalise(&mut self) {
        let (w, h) = ((self.right - self.left) as f64, (self.bottom - self.top) as f64);
        let (sx, sy) = (w / (self.x.1 - self.x.0), h / (self.y.1 - self.y.0));
        if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
            return;
        }
        if sx > sy {
            let nw = (sy * (self.x.1 - self.x.0)).round() as i64;
            self.left += ((w as i64) - nw) / 2;
            self.right = self.left + nw;
        } else {
            let nh = (sx * (self.y.1 - self.y.0)).round() as i64;
            self.top += ((h as i64) - nh) / 2;
            self.bottom = self.top + nh;
        }
    }

    fn px(&self, x: f64, y: f64) -> [f64; 2] {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let mut fy = (y - self.y.0) / (self.y.1 - self.y.0);
        if !self.y_down {
            fy = 1.0 - fy;
        }
        [
            self.left as f64 + fx * (self.right - self.left) as f64,
            self.top as f64 + fy * (self.bottom - self.top) as f64,
        ]
    }

    fn inside(&self, p: [f64; 2]) -> bool {
        p[0] >= self.left as f64 && p[0] <= self.right as f64 && p[1] >= self.top as f64 && p[1] <= self.bottom as f64
    }

    /// Title, axis box, ticks, tick labels, grid and axis labels.
    fn draw_frame(&self, c: &mut Canvas, title: &str, x_label: &str, y_label: &str, x_ticks: bool) {
        let s = self.scale;
        let ch = 8 * s as i64;
        // (a text too long for its place at its scale is drawn smaller, never cut at the edge)
        let ts = fit_scale(title, c.width().saturating_sub(2 * ch as u32), s * 2);
        let (tw, _) = text_size(title, ts);
        c.text((c.width() as i64 - tw as i64).max(0) / 2, ch / 2, title, BLACK, ts);
        let yt = nice_ticks(self.y.0.min(self.y.1), self.y.0.max(self.y.1), 6);
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for &v in &yt {
            let p = self.px(self.x.0, v);
            let py = p[1].round() as i64;
            c.line(self.left + 1, py, self.right - 1, py, LIGHT_GRAY, 1);
            c.line(self.left - ch / 2, py, self.left, py, BLACK, 1);
            let label = tick_label(v, ystep);
            let (lw, lh) = text_size(&label, s);
            c.text(self.left - ch / 2 - 2 - lw as i64, py - lh as i64 / 2, &label, DARK_GRAY, s);
        }
        if x_ticks {
            let xt = nice_ticks(self.x.0, self.x.1, 8);
            let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
            for &v in &xt {
                let px = self.px(v, self.y.0)[0].round() as i64;
                c.line(px, self.top + 1, px, self.bottom - 1, LIGHT_GRAY, 1);
                c.line(px, self.bottom, px, self.bottom + ch / 2, BLACK, 1);
                let label = tick_label(v, xstep);
                let (lw, _) = text_size(&label, s);
                c.text(px - lw as i64 / 2, self.bottom + ch / 2 + 2, &label, DARK_GRAY, s);
            }
        }
        c.rect(self.left, self.top, (self.right - self.left + 1) as u32, (self.bottom - self.top + 1) as u32, BLACK);
        let xs = fit_scale(x_label, c.width().saturating_sub(ch as u32), s);
        let (xw, _) = text_size(x_label, xs);
        let x0 = ((self.left + self.right - xw as i64) / 2).clamp(0, (c.width() as i64 - xw as i64).max(0));
        c.text(x0, self.bottom + 2 * ch + 2, x_label, BLACK, xs);
        // (the y label runs along the plot's height: text_size's width is its length)
        let ys = fit_scale(y_label, (self.bottom - self.top).max(1) as u32, s);
        let (yl, _) = text_size(y_label, ys);
        c.text_vertical(ch / 2, (self.top + self.bottom - yl as i64) / 2, y_label, BLACK, ys);
    }

    /// The legend, right of the plot area, top-aligned with it.
    fn legend(&self, c: &mut Canvas, entries: &[(&str, Rgb)]) {
        let s = self.scale;
        let bw = legend_width(entries, s);
        if bw == 0 {
            return;
        }
        let entries: Vec<_> = entries.iter().filter(|(t, _)| !t.is_empty()).collect();
        let ch = 8 * s as i64;
        let row = ch + 2 * s as i64;
        let bh = entries.len() as i64 * row + 2 * s as i64;
        let (x0, y0) = (self.right + ch, self.top);
        c.fill_rect(x0, y0, bw as u32, bh as u32, WHITE);
        c.rect(x0, y0, bw as u32, bh as u32, DARK_GRAY);
        for (i, (t, col)) in entries.iter().enumerate() {
            let y = y0 + 2 * s as i64 + i as i64 * row;
            c.fill_rect(x0 + 2 * s as i64, y, (ch - s as i64) as u32, (ch - s as i64) as u32, *col);
            c.text(x0 + ch + 3 * s as i64, y, t, BLACK, s);
        }
    }
}

/// Width of the legend box for `entries` (0 when no entry has text).
fn legend_width(entries: &[(&str, Rgb)], s: u32) -> i64 {
    let tw = entries.iter().filter(|(t, _)| !t.is_empty()).map(|(t, _)| text_size(t, s).0).max();
    tw.map_or(0, |tw| tw as i64 + 8 * s as i64 + 5 * s as i64)
}

fn clip_segment(ax: &Axes, a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    // Liang-Barsky clipping to the plot area.
    let (x0, y0, x1, y1) = (ax.left as f64, ax.top as f64, ax.right as f64, ax.bottom as f64);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then(|| ([a[0] + t0 * dx, a[1] + t0 * dy], [a[0] + t1 * dx, a[1] + t1 * dy]))
}

impl LinePlot {
    /// Renders the plot on a new `width x height` canvas.
    pub fn render(&self, width: u32, height: u32) -> Canvas {
        self.render_with_area(width, height).0
    }

    /// Renders the plot and returns where its plot area (the axes box) is.
    pub fn render_with_area(&self, width: u32, height: u32) -> (Canvas, PlotArea) {
        let mut c = Canvas::new(width, height, WHITE);
        let pts = || self.series.iter().flat_map(|s| s.points.iter());
        let xr = range_of(pts().map(|p| p[0]).chain(self.vlines.iter().map(|m| m.value))).unwrap_or((0.0, 1.0));
        let yr = range_of(pts().map(|p| p[1]).chain(self.hlines.iter().map(|m| m.value))).unwrap_or((0.0, 1.0));
        let entries: Vec<(&str, Rgb)> = self.series.iter().map(|s| (s.label.as_str(), s.color)).collect();
        let ax = Axes::layout(
            width,
            height,
            pad_range(xr, 0.02),
            pad_range(yr, 0.05),
            false,
            !self.title.is_empty(),
            &entries,
        );
        ax.draw_frame(&mut c, &self.title, &self.x_label, &self.y_label, true);
        let t = ax.scale;
        for (k, m) in self.hlines.iter().enumerate() {
            if m.value.is_finite() {
                let y = ax.px(ax.x.0, m.value)[1].round() as i64;
                c.line(ax.left + 1, y, ax.right - 1, y, m.color, t);
                // (every other line's label at the right end, so that near lines' labels do not
                // meet)
                let (lw, lh) = text_size(&m.label, t);
                let lx = if k % 2 == 0 { ax.left + 4 * t as i64 } else { ax.right - 4 * t as i64 - lw as i64 };
                c.text(lx, y - lh as i64 - 2 * t as i64, &m.label, m.color, t);
            }
        }
        for (k, m) in self.vlines.iter().enumerate() {
            if m.value.is_finite() {
                let x = ax.px(m.value, ax.y.0)[0].round() as i64;
                c.line(x, ax.top + 1, x, ax.bottom - 1, m.color, t);
                // (right of the line, or left of it where the label would leave the plot; each
                // line's label a row below the one before, so that near lines' labels do not meet)
                let (lw, lh) = text_size(&m.label, t);
                let lx = if x + 3 * t as i64 + lw as i64 > ax.right {
                    x - 3 * t as i64 - lw as i64
                } else {
                    x + 3 * t as i64
                };
                c.text(lx, ax.top + 4 * t as i64 + k as i64 * (lh + 3 * t) as i64, &m.label, m.color, t);
            }
        }
        for s in &self.series {
            let finite: Vec<[f64; 2]> =
                s.points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).copied().collect();
            if let [p] = finite.as_slice() {
                let q = ax.px(p[0], p[1]);
                c.disc(q[0], q[1], t as f64, s.color);
            }
            for w in finite.windows(2) {
                if let Some((a, b)) = clip_segment(&ax, ax.px(w[0][0], w[0][1]), ax.px(w[1][0], w[1][1])) {
                    c.line_f(a, b, s.color, t.max(2));
                }
            }
            for m in s.marks.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
                let q = ax.px(m[0], m[1]);
                if ax.inside(q) {
                    c.disc(q[0], q[1], 1.5 * t.max(2) as f64, s.color);
                }
            }
        }
        ax.legend(&mut c, &entries);
        (c, ax.area())
    }
}

impl ScatterPlot {
    /// Renders the plot on a new `width x height` canvas.
    pub fn render(&self, width: u32, height: u32) -> Canvas {
        self.render_with_area(width, height).0
    }

    /// Renders the plot and returns where its plot area (the axes box) is.
    pub fn render_with_area(&self, width: u32, height: u32) -> (Canvas, PlotArea) {
        let mut c = Canvas::new(width, height, WHITE);
        let poly_pts = || self.polygons.iter().flat_map(|(p, _)| p.iter());
        let xr = self
            .x_range
            .or_else(|| {
                range_of(self.points.iter().map(|p| p.x).chain(poly_pts().map(|p| p[0]))).map(|r| pad_range(r, 0.03))
            })
            .unwrap_or((0.0, 1.0));
        let yr = self
            .y_range
            .or_else(|| {
                range_of(self.points.iter().map(|p| p.y).chain(poly_pts().map(|p| p[1]))).map(|r| pad_range(r, 0.03))
            })
            .unwrap_or((0.0, 1.0));
        let entries: Vec<(&str, Rgb)> = self.legend.iter().map(|(s, c)| (s.as_str(), *c)).collect();
        let mut ax = Axes::layout(width, height, xr, yr, self.y_down, !self.title.is_empty(), &entries);
        if self.equal_aspect {
            ax.equalise();
        }
        ax.draw_frame(&mut c, &self.title, &self.x_label, &self.y_label, true);
        for p in &self.points {
            if !(p.x.is_finite() && p.y.is_finite()) {
                continue;
            }
            let q = ax.px(p.x, p.y);
            if !ax.inside(q) {
                continue;
            }
            if self.point_radius > 0.0 {
                disc_clipped(&mut c, &ax, q, self.point_radius, p.color);
            } else {
                c.set(q[0].round() as i64, q[1].round() as i64, p.color);
            }
        }
        let t = ax.scale.max(2);
        for (poly, col) in &self.polygons {
            let pts: Vec<[f64; 2]> = poly.iter().map(|p| ax.px(p[0], p[1])).collect();
            let n = pts.len();
            for i in 0..n {
                let j = if n > 2 { (i + 1) % n } else { (i + 1).min(n - 1) };
                if let Some((a, b)) = clip_segment(&ax, pts[i], pts[j]) {
                    c.line_f(a, b, *col, t);
                }
            }
        }
        for &(from, to, col) in &self.arrows {
            if !from.iter().chain(&to).all(|v| v.is_finite()) {
                continue;
            }
            let (a, b) = (ax.px(from[0], from[1]), ax.px(to[0], to[1]));
            if !ax.inside(a) {
                continue;
            }
            if a != b
                && let Some((p, q)) = clip_segment(&ax, a, b)
            {
                c.arrow(p, q, col, t, 4.0 * t as f64);
            }
            disc_clipped(&mut c, &ax, a, 2.0 * t as f64, col);
            disc_clipped(&mut c, &ax, a, t as f64, WHITE);
        }
        ax.legend(&mut c, &entries);
        (c, ax.area())
    }
}

fn disc_clipped(c: &mut Canvas, ax: &Axes, q: [f64; 2], r: f64, col: Rgb) {
    let r = r.min(1e3);
    for y in (q[1] - r).floor() as i64..=(q[1] + r).ceil() as i64 {
        for x in (q[0] - r).floor() as i64..=(q[0] + r).ceil() as i64 {
            let inside_plot = x > ax.left && x < ax.right && y > ax.top && y < ax.bottom;
            if inside_plot && (x as f64 - q[0]).powi(2) + (y as f64 - q[1]).powi(2) <= r * r {
                c.set(x, y, col);
            }
        }
    }
}

impl BarChart {
    /// Renders the chart on a new `width x height` canvas.
    pub fn render(&self, width: u32, height: u32) -> Canvas {
        self.render_with_area(width, height).0
    }

    /// Renders the chart and returns where its plot area (the axes box) is.
    pub fn render_with_area(&self, width: u32, height: u32) -> (Canvas, PlotArea) {
        let mut c = Canvas::new(width, height, WHITE);
        let vals = || self.values.iter().flatten().copied();
        let yr = self.y_range.unwrap_or_else(|| {
            let (lo, hi) = range_of(vals()).unwrap_or((0.0, 1.0));
            let (lo, hi) = (lo.min(0.0), hi.max(0.0));
            let (lo, hi) = if hi - lo < 1e-12 { (lo, lo + 1.0) } else { (lo, hi) };
            (lo, hi + (hi - lo) * 0.15)
        });
        let ng = self.groups.len().max(1);
        let entries: Vec<(&str, Rgb)> = self.series.iter().map(|(s, c)| (s.as_str(), *c)).collect();
        let ax = Axes::layout(width, height, (0.0, ng as f64), yr, false, !self.title.is_empty(), &entries);
        ax.draw_frame(&mut c, &self.title, "", &self.y_label, false);
        let ns = self.series.len().max(1) as f64;
        let base = 0.0f64.clamp(yr.0.min(yr.1), yr.0.max(yr.1));
        for (g, name) in self.groups.iter().enumerate() {
            for (s, (_, col)) in self.series.iter().enumerate() {
                let Some(&v) = self.values.get(g).and_then(|r| r.get(s)) else { continue };
                if !v.is_finite() {
                    continue;
                }
                let x0 = g as f64 + 0.1 + 0.8 * s as f64 / ns;
                let x1 = x0 + 0.8 / ns;
                let v = v.clamp(yr.0.min(yr.1), yr.0.max(yr.1));
                let a = ax.px(x0, base);
                let b = ax.px(x1, v);
                let (l, r) = (a[0].round() as i64 + 1, b[0].round() as i64 - 1);
                let (t, btm) = (a[1].min(b[1]).round() as i64, a[1].max(b[1]).round() as i64);
                if r >= l && btm >= t {
                    c.fill_rect(l, t, (r - l + 1) as u32, (btm - t + 1) as u32, *col);
                }
                if let Some(&e) = self.errors.get(g).and_then(|r| r.get(s))
                    && e.is_finite()
                    && e > 0.0
                {
                    let (lo, hi) = ((v - e).max(yr.0.min(yr.1)), (v + e).min(yr.0.max(yr.1)));
                    let xm = ax.px((x0 + x1) / 2.0, lo)[0].round() as i64;
                    let (y_lo, y_hi) = (ax.px(x0, lo)[1].round() as i64, ax.px(x0, hi)[1].round() as i64);
                    let cap = ((r - l) / 4).max(2);
                    c.line(xm, y_lo, xm, y_hi, BLACK, 1);
                    c.line(xm - cap, y_lo, xm + cap, y_lo, BLACK, 1);
                    c.line(xm - cap, y_hi, xm + cap, y_hi, BLACK, 1);
                }
            }
            let cx = ax.px(g as f64 + 0.5, yr.0)[0].round() as i64;
            let s = ax.scale;
            let max_w = ((ax.right - ax.left) as f64 / ng as f64) as u32;
            let mut label = name.clone();
            while text_size(&label, s).0 > max_w && label.chars().count() > 1 {
                label.pop();
            }
            let (lw, _) = text_size(&label, s);
            c.text(cx - lw as i64 / 2, ax.bottom + 8 * s as i64 / 2 + 2, &label, BLACK, s);
        }
        ax.legend(&mut c, &entries);
        (c, ax.area())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colors::{BLACK, ID_PALETTE, RED};

    const BLUE: Rgb = [0, 102, 255];

    fn pixels_of(c: &Canvas, col: Rgb) -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        for y in 0..c.height() as i64 {
            for x in 0..c.width() as i64 {
                if c.get(x, y) == Some(col) {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn ticks_are_nice() {
        assert_eq!(nice_ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = nice_ticks(0.13, 0.61, 5);
        let want = [0.2, 0.3, 0.4, 0.5, 0.6];
        assert_eq!(t.len(), want.len(), "{t:?}");
        assert!(t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{t:?}");
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(2000.0, 500.0), "2000");
    }

    #[test]
    fn line_plot_draws_inside_its_plot_area_with_markers() {
        let curve: Vec<[f64; 2]> = (0..200).map(|i| [i as f64, (i as f64 / 40.0).exp()]).collect();
        let plot = LinePlot {
            title: "k-distance".into(),
            x_label: "points sorted by distance".into(),
            y_label: "12-NN distance".into(),
            series: vec![Series { label: "k=12".into(), points: curve, color: BLUE, marks: Vec::new() }],
            hlines: vec![Marker { value: 20.0, label: "eps = 20".into(), color: RED }],
            vlines: vec![Marker { value: 120.0, label: "knee".into(), color: RED }],
        };
        let (c, ax) = plot.render_with_area(640, 480);
        let all_blue = pixels_of(&c, BLUE);
        let (blue, outside): (Vec<_>, Vec<_>) = all_blue.into_iter().partition(|&(x, y)| ax.contains(x, y));
        assert!(blue.len() > 300, "curve drawn: {}", blue.len());
        // Outside the plot area only the legend swatch (7 x 7 at font scale 1), right of the area.
        assert_eq!(outside.len(), 49);
        assert!(outside.iter().all(|p| p.0 > ax.right), "{outside:?}");
        let red = pixels_of(&c, RED);
        assert!(red.len() > 400, "markers drawn");
        // The curve rises left to right: its leftmost pixels are lower (larger y) than its rightmost.
        let left = blue.iter().filter(|p| p.0 < ax.left + 20).map(|p| p.1).min().unwrap();
        let right = blue.iter().filter(|p| p.0 > ax.right - 40).map(|p| p.1).max().unwrap();
        assert!(left > right);
        // Title and axis text are black and sit outside the plot area.
        let black_outside = pixels_of(&c, BLACK).iter().filter(|(x, y)| *y < ax.top || *x < ax.left).count();
        assert!(black_outside > 100);
    }

    #[test]
    fn scatter_plot_places_points_and_hulls() {
        let mut points = Vec::new();
        for i in 0..50 {
            points.push(ScatterPoint { x: 10.0 + (i % 10) as f64, y: 20.0 + (i / 10) as f64, color: ID_PALETTE[0] });
        }
        points.push(ScatterPoint { x: 300.0, y: 200.0, color: ID_PALETTE[1] });
        let plot = ScatterPlot {
            title: "labelled events".into(),
            x_label: "x (px)".into(),
            y_label: "y (px)".into(),
            points,
            polygons: vec![(vec![[10.0, 20.0], [19.0, 20.0], [19.0, 24.0], [10.0, 24.0]], RED)],
            arrows: Vec::new(),
            x_range: Some((0.0, 346.0)),
            y_range: Some((0.0, 260.0)),
            y_down: true,
            point_radius: 2.0,
            legend: vec![("object 1".into(), ID_PALETTE[0]), ("object 2".into(), ID_PALETTE[1])],
            equal_aspect: false,
        };
        // with equal_aspect the area keeps the sensor's 346:260 shape, centred in the free area
        let (_, free) = plot.render_with_area(700, 520);
        let (_, eq) = ScatterPlot { equal_aspect: true, ..plot.clone() }.render_with_area(700, 520);
        let ratio = (eq.right - eq.left) as f64 / (eq.bottom - eq.top) as f64;
        assert!((ratio - 346.0 / 260.0).abs() < 0.01, "aspect {ratio}");
        assert!(eq.right - eq.left <= free.right - free.left && eq.bottom - eq.top <= free.bottom - free.top);
        assert!(((eq.left + eq.right) - (free.left + free.right)).abs() <= 2);
        assert!(((eq.top + eq.bottom) - (free.top + free.bottom)).abs() <= 2);
        let (c, ax) = plot.render_with_area(700, 520);
        let orange: Vec<_> = pixels_of(&c, ID_PALETTE[1]).into_iter().filter(|p| ax.contains(p.0, p.1)).collect();
        let q = [
            ax.left as f64 + 300.0 / 346.0 * (ax.right - ax.left) as f64,
            ax.top as f64 + 200.0 / 260.0 * (ax.bottom - ax.top) as f64,
        ];
        assert!(!orange.is_empty());
        for (x, y) in &orange {
            assert!((*x as f64 - q[0]).abs() <= 3.0 && (*y as f64 - q[1]).abs() <= 3.0, "({x},{y}) vs {q:?}");
        }
        // y grows downwards: the cluster near y = 20 is in the upper part of the plot.
        let hull_red = pixels_of(&c, RED);
        assert!(!hull_red.is_empty());
        assert!(hull_red.iter().all(|p| (p.1 as f64) < (ax.top + ax.bottom) as f64 / 2.0));
        // An arrow from the first cluster's centroid 100 px to the right: its pixels run from
        // the centroid's place rightwards at that height, with a dot at its start.
        let arrow_col = [1, 2, 3];
        let with_arrow = ScatterPlot { arrows: vec![([14.5, 22.0], [114.5, 22.0], arrow_col)], ..plot.clone() };
        let (c, ax) = with_arrow.render_with_area(700, 520);
        let px = |x: f64, y: f64| {
            [
                ax.left as f64 + x / 346.0 * (ax.right - ax.left) as f64,
                ax.top as f64 + y / 260.0 * (ax.bottom - ax.top) as f64,
            ]
        };
        let (a, b) = (px(14.5, 22.0), px(114.5, 22.0));
        let black: Vec<_> = pixels_of(&c, arrow_col).into_iter().filter(|p| ax.contains(p.0, p.1)).collect();
        assert!(
            black
                .iter()
                .all(|&(x, y)| (x as f64) >= a[0] - 8.0 && (x as f64) <= b[0] + 3.0 && (y as f64 - a[1]).abs() <= 8.0)
        );
        assert!(black.iter().any(|&(x, _)| (x as f64) > b[0] - 2.0), "reaches its head");
        assert!(black.iter().filter(|&&(x, _)| (x as f64 - a[0]).abs() <= 4.0).count() >= 12, "dot at the start");
    }

    #[test]
    fn bar_chart_bar_heights_follow_values() {
        let chart = BarChart {
            title: "Table 1".into(),
            y_label: "accuracy".into(),
            groups: vec!["regular".into(), "hybrid".into()],
            series: vec![("k-means".into(), ID_PALETTE[0]), ("BIRCH".into(), ID_PALETTE[2])],
            values: vec![vec![0.5, 1.0], vec![0.25, f64::NAN]],
            errors: vec![vec![0.1, 0.0]],
            y_range: Some((0.0, 1.0)),
        };
        let (c, ax) = chart.render_with_area(600, 400);
        let height_of = |col: Rgb, x_lo: i64, x_hi: i64| {
            let ys: Vec<i64> = pixels_of(&c, col)
                .into_iter()
                .filter(|p| p.0 >= x_lo && p.0 < x_hi && ax.contains(p.0, p.1))
                .map(|p| p.1)
                .collect();
            ys.iter().max().map_or(0, |m| m - ys.iter().min().unwrap() + 1)
        };
        let mid = (ax.left + ax.right) / 2;
        let plot_h = (ax.bottom - ax.top) as f64;
        let h_km0 = height_of(ID_PALETTE[0], ax.left, mid) as f64;
        let h_km1 = height_of(ID_PALETTE[0], mid, ax.right) as f64;
        assert!((h_km0 - 0.5 * plot_h).abs() <= 2.0, "{h_km0} vs {}", 0.5 * plot_h);
        assert!((h_km1 - 0.25 * plot_h).abs() <= 2.0, "{h_km1}");
        // BIRCH: a full bar in group 0, none in group 1 (NaN).
        let h_b0 = height_of(ID_PALETTE[2], ax.left, mid) as f64;
        assert!((h_b0 - plot_h).abs() <= 2.0, "{h_b0} vs {plot_h}");
        assert_eq!(height_of(ID_PALETTE[2], mid, ax.right), 0);
        // the error bar of k-means in group 0: black, 0.2 of the plot high, in its bar
        let black: Vec<(i64, i64)> = pixels_of(&c, BLACK)
            .into_iter()
            .filter(|p| p.0 > ax.left + 2 && p.0 < mid && p.1 > ax.top + 2 && p.1 < ax.bottom - 2)
            .collect();
        let span = black.iter().map(|p| p.1).max().unwrap() - black.iter().map(|p| p.1).min().unwrap();
        assert!((span as f64 - 0.2 * plot_h).abs() <= 2.0, "{span} vs {}", 0.2 * plot_h);
    }
}
