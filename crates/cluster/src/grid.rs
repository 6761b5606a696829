//! A static uniform grid over a point set for exact nearest-neighbour queries (ring search), used to
//! label every point of a window by its nearest BIRCH leaf subcluster.

use crate::{Point, sqdist};

pub(crate) struct Grid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell c holds items[start[c]..start[c + 1]].
    start: Vec<u32>,
    items: Vec<u32>,
}

/// The bounding box of `pts`: lower corner `(x0, y0)` and side lengths
/// `(w, h)`, each at least 1e-9 so that cell sizes stay positive. Shared by
/// every uniform grid of the crate.
pub(crate) fn extent(pts: &[Point]) -> (f64, f64, f64, f64) {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    (x0, y0, (x1 - x0).max(1e-9), (y1 - y0).max(1e-9))
}

impl Grid {
    /// A grid with about `per_cell` points per occupied cell on average. `pts` must be non-empty and finite.
    pub(crate) fn new(pts: &[Point], per_cell: f64) -> Grid {
        let (x0, y0, w, h) = extent(pts);
        let cell = (w * h * per_cell / pts.len() as f64).sqrt().max(w.max(h) / 4096.0).max(1e-9);
        let nx = (w / cell) as usize + 1;
        let ny = (h / cell) as usize + 1;
        let mut g = Grid { x0, y0, cell, nx, ny, start: vec![0; nx * ny + 1], items: vec![0; pts.len()] };
        for p in pts {
            let c = g.cell_of(p);
            g.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            g.start[c + 1] += g.start[c];
        }
        let mut fill = g.start.clone();
        for (i, p) in pts.iter().enumerate() {
            let c = g.cell_of(p);
            g.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        g
    }

    fn coords(&self, p: &Point) -> (usize, usize) {
        let cx = ((p[0] - self.x0) / self.cell).floor().clamp(0.0, (self.nx - 1) as f64) as usize;
        let cy = ((p[1] - self.y0) / self.cell).floor().clamp(0.0, (self.ny - 1) as f64) as usize;
        (cx, cy)
    }

    fn cell_of(&self, p: &Point) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.nx + cx
    }

    /// Index of the nearest point of `pts` (the set the grid was built on) to `q`; the lowest index on ties.
    pub(crate) fn nearest(&self, pts: &[Point], q: &Point) -> usize {
        let (cx, cy) = self.coords(q);
        // Distance from q to its (clamped) cell: 0 when q is inside the grid.
        let bx0 = self.x0 + cx as f64 * self.cell;
        let by0 = self.y0 + cy as f64 * self.cell;
        let ox = (bx0 - q[0]).max(q[0] - (bx0 + self.cell)).max(0.0);
        let oy = (by0 - q[1]).max(q[1] - (by0 + self.cell)).max(0.0);
        let out = (ox * ox + oy * oy).sqrt();
        let mut best = (usize::MAX, f64::INFINITY);
        let rmax = self.nx.max(self.ny);
        for r in 0..=rmax {
            ring_cells(self.nx, self.ny, cx, cy, r, |c| {
                for &i in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    let i = i as usize;
                    let d = sqdist(q, &pts[i]);
                    if d < best.1 || (d == best.1 && i < best.0) {
                        best = (i, d);
                    }
                }
            });
            let bound = r as f64 * self.cell - out;
            if best.0 != usize::MAX && bound > 0.0 && best.1 < bound * bound {
                break;
            }
        }
        best.0
    }
}

/// Calls `f` with the index `cy * nx + cx` of every cell of an `nx x ny` grid at Chebyshev
/// distance exactly `r` from cell `(gx, gy)` (clipped to the grid), row by row, left to right:
/// the ring searches of the uniform grids here, in CURE and in the agglomerative clustering.
pub(crate) fn ring_cells(nx: usize, ny: usize, gx: usize, gy: usize, r: usize, mut f: impl FnMut(usize)) {
    let (xa, xb) = (gx as isize - r as isize, gx as isize + r as isize);
    let (ya, yb) = (gy as isize - r as isize, gy as isize + r as isize);
    for cy in ya.max(0)..=yb.min(ny as isize - 1) {
        let edge_row = cy == ya || cy == yb;
        let mut cx = xa.max(0);
        while cx <= xb.min(nx as isize - 1) {
            f(cy as usize * nx + cx as usize);
            // Inside rows only the two edge columns belong to ring r.
            cx = if edge_row || cx == xb { cx + 1 } else { xb };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn grid_nearest_equals_brute_force() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for trial in 0..10 {
            let n = 1 + trial * 37;
            let pts: Vec<Point> =
                (0..n).map(|_| [r.gen_range(0.0..346.0f64).round(), r.gen_range(0.0..260.0f64).round()]).collect();
            let g = Grid::new(&pts, 2.0);
            for _ in 0..300 {
                let q = [r.gen_range(-50.0..400.0), r.gen_range(-50.0..300.0)];
                let got = g.nearest(&pts, &q);
                let mut want = 0;
                for i in 0..n {
                    if sqdist(&q, &pts[i]) < sqdist(&q, &pts[want]) {
                        want = i;
                    }
                }
                assert_eq!(got, want, "trial {trial} q {q:?}");
            }
        }
    }
}
