//! The local flow (step 3 and "Velocity" in the crate docs): the plane fitted to the event times
//! around a point gives its edge's time gradient ([`local_time_gradient`]); it picks the group
//! member whose velocity moves that edge ([`flow_choice`]) and gives a tracked object's velocity
//! from its body points' arrival-time gradients ([`flow_velocity`]).

use super::*;

/// Points whose first event in the window came within this fraction of the window's length
/// from its start are left out of [`flow_velocity`] (and of the gradients it fits): the window
/// cut their events, so their first time is the window's start, not when the edge arrived.
/// Measured on `crowd` (40 ms windows): 5 ms (an eighth) brought the disc's fitted speed to within
/// 15 % of the truth; without the cut (or with the mean times) it came out 1.2-1.5 times too fast.
pub(super) const ARRIVAL_CUT: f64 = 0.125;

/// Least number of body points with a local gradient for [`flow_velocity`].
pub(super) const FLOW_VELOCITY_MIN_POINTS: usize = 50;

/// Least share of [`flow_velocity`]'s gradients that its velocity must explain (within
/// [`FLOW_TOLERANCE`]); measured (with the arrival times in step 3 too): a half let a car's
/// spurious vertical gradients through (`cars` MOTA 0.963 -> 0.950), 0.6 and 0.7 alike
/// elsewhere.
pub(super) const FLOW_VELOCITY_INLIERS: f64 = 0.7;

/// The velocity (px/s) of a tracked object from the local flow of its body points among
/// `members`: the least-squares solution of `g . v = 1` over their arrival-time gradients
/// ([`local_time_gradient`] of the first event times `arrival`, leaving out the points the
/// window's start cut, [`ARRIVAL_CUT`] of `window_us`), solved again on the gradients it
/// explains within [`FLOW_TOLERANCE`]. `None` with fewer than [`FLOW_VELOCITY_MIN_POINTS`]
/// gradients, edges of one direction only (the normal equations' determinant below a twentieth
/// of their trace squared: the aperture problem), or fewer than [`FLOW_VELOCITY_INLIERS`]
/// explained. (At most 1,500 members are read, evenly spaced.)
pub(super) fn flow_velocity(
    grid: &PixelGrid,
    arrival: &[f64],
    members: &[usize],
    body: &[bool],
    window_us: i64,
) -> Option<[f64; 2]> {
    let cut = ARRIVAL_CUT * window_us as f64;
    let gs: Vec<[f64; 2]> = members
        .iter()
        .step_by(members.len().div_ceil(1500).max(1))
        .filter(|&&m| body[m] && arrival[m] >= cut)
        .filter_map(|&m| local_time_gradient(grid, arrival, m, cut))
        .collect();
    let solve = |gs: &mut dyn Iterator<Item = &[f64; 2]>| -> Option<([f64; 2], usize)> {
        let (mut axx, mut axy, mut ayy, mut bx, mut by, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0usize);
        for g in gs {
            // (each gradient as its edge's unit normal and normal speed, `n . v = 1 / |g|`: every
            // point weighs alike in px/s, however slow its edge)
            let w = 1.0 / (g[0] * g[0] + g[1] * g[1]);
            if !w.is_finite() {
                continue;
            }
            axx += w * g[0] * g[0];
            axy += w * g[0] * g[1];
            ayy += w * g[1] * g[1];
            bx += w * g[0];
            by += w * g[1];
            n += 1;
        }
        let det = axx * ayy - axy * axy;
        let tr = axx + ayy;
        (n >= FLOW_VELOCITY_MIN_POINTS && det > 0.05 * tr * tr)
            .then(|| ([(ayy * bx - axy * by) / det, (axx * by - axy * bx) / det], n))
    };
    let (v0, _) = solve(&mut gs.iter())?;
    let explains = |g: &&[f64; 2]| (g[0] * v0[0] + g[1] * v0[1] - 1.0).abs() < FLOW_TOLERANCE;
    let (v, n) = solve(&mut gs.iter().filter(explains))?;
    (n as f64 >= FLOW_VELOCITY_INLIERS * gs.len() as f64 && v.iter().all(|c| c.is_finite())).then_some(v)
}

/// Largest `|g . v - 1|` of the member the local flow picks ([`flow_choice`]): its velocity
/// explains the edge's normal speed through the point within half.
pub(super) const FLOW_TOLERANCE: f64 = 0.5;

/// Least lead of the local flow's pick over the next member ([`flow_choice`]), in `|g . v - 1|`.
pub(super) const FLOW_MARGIN: f64 = 0.5;

/// The member (of `members`: index and velocity in px/s) whose velocity `v` best explains the
/// local time gradient `g` (s/px): an edge moving at `v` sweeps pixels at times `t0 + n . x /
/// (n . v)` (`n` its normal), so `g . v = 1` for its own velocity, whatever the edge's direction;
/// the best `|g . v - 1|` must be at most [`FLOW_TOLERANCE`] and below every other member's by
/// [`FLOW_MARGIN`] (an edge along the motion, or two members moving alike, decide nothing).
pub(super) fn flow_choice(g: [f64; 2], members: impl Iterator<Item = (usize, [f64; 2])>) -> Option<usize> {
    let (mut best, mut second) = (None::<(usize, f64)>, f64::INFINITY);
    for (j, v) in members {
        let score = (g[0] * v[0] + g[1] * v[1] - 1.0).abs();
        match best {
            Some((_, b)) if score >= b => second = second.min(score),
            _ => {
                second = second.min(best.map_or(f64::INFINITY, |(_, b)| b));
                best = Some((j, score));
            }
        }
    }
    let (j, b) = best?;
    (b <= FLOW_TOLERANCE && second - b >= FLOW_MARGIN).then_some(j)
}

/// The gradient of the points' event `times` (microseconds) around point `pi` (a plane fitted
/// over the points in the 5 x 5 pixels around it whose time is at least `cut`), in seconds per
/// pixel; `None` with fewer than 6 such points or a degenerate fit.
pub(super) fn local_time_gradient(grid: &PixelGrid, times: &[f64], pi: usize, cut: f64) -> Option<[f64; 2]> {
    let [x, y] = grid.at[pi];
    if x == u16::MAX {
        return None;
    }
    let (x, y) = (x as usize, y as usize);
    // The sums of the plane's normal equations: the offsets' (small integers, exact in any
    // order) as integers, the times' in the order of the offsets (dy, then dx), a left-out
    // pixel adding zero (a sum that starts at +0.0 and adds finite values is never -0.0, so
    // adding a zero of either sign leaves it as it was): the same values as adding only the
    // pixels kept, without a branch per pixel.
    let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0i32, 0i32, 0i32, 0i32, 0i32, 0i32);
    let (mut st, mut sxt, mut syt) = (0.0f64, 0.0f64, 0.0f64);
    let mut add = |dx: i32, dy: i32, c: u32| {
        // (a pixel without a point reads the first point's time and is left out)
        let t = times[c.max(1) as usize - 1];
        let keep = c != 0 && t >= cut;
        let k = i32::from(keep);
        let tk = if keep { t } else { 0.0 };
        let (fx, fy) = (f64::from(dx), f64::from(dy));
        n += k;
        sx += k * dx;
        sy += k * dy;
        sxx += k * dx * dx;
        syy += k * dy * dy;
        sxy += k * dx * dy;
        st += tk;
        sxt += fx * tk;
        syt += fy * tk;
    };
    if x >= 2 && y >= 2 && x + 2 < grid.w && y + 2 < grid.h {
        // inside: the 5 x 5 rows read as slices, no test per pixel
        for dy in -2i32..=2 {
            let row = &grid.cell[(y as i64 + i64::from(dy)) as usize * grid.w + x - 2..][..5];
            for (dx, &c) in (-2i32..=2).zip(row) {
                add(dx, dy, c);
            }
        }
    } else {
        for dy in -2i32..=2 {
            let yy = y as i64 + i64::from(dy);
            if yy < 0 || yy >= grid.h as i64 {
                continue;
            }
            for dx in -2i32..=2 {
                let xx = x as i64 + i64::from(dx);
                if xx < 0 || xx >= grid.w as i64 {
                    continue;
                }
                add(dx, dy, grid.cell[yy as usize * grid.w + xx as usize]);
            }
        }
    }
    let (n, sx, sy, sxx, syy, sxy) =
        (f64::from(n), f64::from(sx), f64::from(sy), f64::from(sxx), f64::from(syy), f64::from(sxy));
    if n < 6.0 {
        return None;
    }
    // normal equations [sxx sxy sx; sxy syy sy; sx sy n] [a b c] = [sxt syt st]
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let m = [[sxx, sxy, sx], [sxy, syy, sy], [sx, sy, n]];
    let d = det3(m);
    if d.abs() < 1e-6 * n * n * n {
        return None;
    }
    let ma = [[sxt, sxy, sx], [syt, syy, sy], [st, sy, n]];
    let mb = [[sxx, sxt, sx], [sxy, syt, sy], [sx, st, n]];
    Some([det3(ma) / d * 1e-6, det3(mb) / d * 1e-6])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracker::tests::*;

    #[test]
    fn local_time_gradient_fits_the_plane_of_event_times() {
        // A 7 x 7 block whose events come at t = 1000 + 40 x + 25 y us: 40 and 25 us per pixel.
        let pts: Vec<[f64; 2]> = (0..49).map(|i| [(20 + i % 7) as f64, (30 + i / 7) as f64]).collect();
        let times: Vec<f64> = pts.iter().map(|p| 1000.0 + 40.0 * p[0] + 25.0 * p[1]).collect();
        let mut grid = PixelGrid::default();
        grid.fill(RES, &pts);
        grid.fill_cells();
        for pi in [0, 24, 48] {
            let g = local_time_gradient(&grid, &times, pi, f64::NEG_INFINITY).unwrap();
            assert!((g[0] - 40e-6).abs() < 1e-12 && (g[1] - 25e-6).abs() < 1e-12, "{pi}: {g:?}");
        }
        // One row: no plane (its y slope is undetermined).
        let row: Vec<[f64; 2]> = (0..9).map(|i| [(20 + i) as f64, 30.0]).collect();
        let mut grid = PixelGrid::default();
        grid.fill(RES, &row);
        grid.fill_cells();
        assert_eq!(local_time_gradient(&grid, &times[..9], 4, f64::NEG_INFINITY), None);
        // An isolated pixel and its few neighbours: too few points.
        let few = [[50.0, 50.0], [51.0, 50.0], [50.0, 51.0]];
        let mut grid = PixelGrid::default();
        grid.fill(RES, &few);
        grid.fill_cells();
        assert_eq!(local_time_gradient(&grid, &times[..3], 0, f64::NEG_INFINITY), None);
    }

    #[test]
    fn the_local_flow_gives_a_tracked_objects_velocity_from_two_edge_directions() {
        // An object moving at (400, 200) px/s, seen as two edges: a vertical one whose pixels
        // the edge reaches at x / 400 s, and a horizontal one reached at y / 200 s (each alone
        // tells only the speed across it: g . v = 1 for every v on a line).
        let (vx, vy) = (400.0, 200.0);
        let mut pts = Vec::new();
        let mut arrival = Vec::new();
        for i in 0..81 {
            let (a, b) = ((i % 9) as f64, (i / 9) as f64);
            pts.push([20.0 + a, 20.0 + b]);
            arrival.push(10_000.0 + 1e6 * a / vx);
            pts.push([60.0 + a, 20.0 + b]);
            arrival.push(10_000.0 + 1e6 * b / vy);
        }
        let body = vec![true; pts.len()];
        let mut grid = PixelGrid::default();
        grid.fill(RES, &pts);
        grid.fill_cells();
        let all: Vec<usize> = (0..pts.len()).collect();
        let v = flow_velocity(&grid, &arrival, &all, &body, 40_000).unwrap();
        assert!((v[0] - vx).abs() < 1e-6 && (v[1] - vy).abs() < 1e-6, "{v:?}");
        // One edge direction only: the aperture problem, no velocity.
        let vertical: Vec<usize> = (0..pts.len()).step_by(2).collect();
        assert_eq!(flow_velocity(&grid, &arrival, &vertical, &body, 40_000), None);
        // Points the window's start cut (first event within an eighth of it) are left out:
        // with the whole object before 5 ms (times scaled into 0.9-4.5 ms) there is nothing to fit.
        let early: Vec<f64> = arrival.iter().map(|t| 0.09 * t).collect();
        assert_eq!(flow_velocity(&grid, &early, &all, &body, 40_000), None);
        // Times of another motion on a third of the horizontal edge's rows (wrong gradients
        // there): still the object's velocity, from the gradients it explains.
        let mut mixed = arrival.clone();
        for (k, t) in mixed.iter_mut().enumerate() {
            if k % 2 == 1 && (k / 2) / 9 < 3 {
                *t = 10_000.0 + 1e6 * ((k / 2) % 9) as f64 / 50.0;
            }
        }
        let v = flow_velocity(&grid, &mixed, &all, &body, 40_000).unwrap();
        assert!((v[0] - vx).abs() < 0.05 * vx && (v[1] - vy).abs() < 0.05 * vy, "{v:?}");
        // Not body points: not read.
        assert_eq!(flow_velocity(&grid, &arrival, &all, &vec![false; pts.len()], 40_000), None);
    }

    #[test]
    fn the_local_flow_picks_the_member_moving_the_edge() {
        // An edge sweeping right at 64 px/s: 1/64 s per pixel along x.
        let g = [1.0 / 64.0, 0.0];
        let apart = [(0, [64.0, 35.0]), (1, [-64.0, 35.0])];
        assert_eq!(flow_choice(g, apart.into_iter()), Some(0));
        assert_eq!(flow_choice(g, apart.into_iter().rev()), Some(0), "order does not matter");
        // An edge along the motion (sweeping down at 35 px/s, as both move down): either's.
        assert_eq!(flow_choice([0.0, 1.0 / 35.0], apart.into_iter()), None);
        // Neither explains it within the tolerance (the edge moves at 64 px/s, the members at
        // 200 px/s and left).
        assert_eq!(flow_choice(g, [(0, [200.0, 0.0]), (1, [-64.0, 0.0])].into_iter()), None);
        // Two members moving alike: no margin.
        assert_eq!(flow_choice(g, [(0, [64.0, 0.0]), (1, [60.0, 0.0])].into_iter()), None);
        assert_eq!(flow_choice(g, std::iter::empty()), None);
    }
}
