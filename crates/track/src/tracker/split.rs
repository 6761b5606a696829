//! Motion split (step 5 in the crate docs): two objects that touch when first seen are one
//! linked component, so one cluster and one track. The track's body points are cut in two
//! each window by two-means ([`halves`], warm from the last window's halves moved by the
//! track's displacement); when the two halves' centroids move apart at a steady rate for
//! several windows in a row ([`moving_apart`]), they are two objects and the track splits.

use super::*;

/// Lloyd iterations of [`halves`] at most (it stops once no centroid moves by
/// [`HALVES_SETTLED_PX`]).
const HALVES_ITERATIONS: usize = 12;

/// [`halves`] has settled when neither centroid moved by this much in an iteration, px.
const HALVES_SETTLED_PX: f64 = 0.1;

/// The perpendicular bisector of two centroids: `p . (c1 - c0) > (|c1|^2 - |c0|^2) / 2` holds
/// exactly when `p` is nearer the second (ties: the first).
#[derive(Debug, Clone, Copy)]
pub(super) struct Bisector {
    u: [f64; 2],
    h: f64,
}

impl Bisector {
    pub(super) fn of(c: &[[f64; 2]; 2]) -> Self {
        let u = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
        let h = 0.5 * (c[1][0] * c[1][0] + c[1][1] * c[1][1] - c[0][0] * c[0][0] - c[0][1] * c[0][1]);
        Bisector { u, h }
    }

    /// Whether `p` is nearer the second centroid.
    #[inline]
    pub(super) fn second(&self, p: [f64; 2]) -> bool {
        p[0] * self.u[0] + p[1] * self.u[1] > self.h
    }
}

/// The two-means of the points `idx` of `pts`, started from `init` (or, without it, from the
/// two ends of their principal axis: the points on either side of the centroid along the
/// direction of largest spread): the two centroids, each point's side given by their
/// [`Bisector`]. `None` with fewer than two points or when a side ends empty. Deterministic.
pub(super) fn halves(pts: &[[f64; 2]], idx: &[usize], init: Option<[[f64; 2]; 2]>) -> Option<[[f64; 2]; 2]> {
    if idx.len() < 2 {
        return None;
    }
    let mut c = match init {
        Some(c) => c,
        None => axis_ends(pts, idx)?,
    };
    // (the points gathered once; each iteration sums the second centroid's side alone)
    let q: Vec<[f64; 2]> = idx.iter().map(|&i| pts[i]).collect();
    let total = q.iter().fold([0.0f64; 2], |s, p| [s[0] + p[0], s[1] + p[1]]);
    for _ in 0..HALVES_ITERATIONS {
        let cut = Bisector::of(&c);
        let (mut sx, mut sy, mut n1) = (0.0f64, 0.0f64, 0usize);
        for &p in &q {
            if cut.second(p) {
                sx += p[0];
                sy += p[1];
                n1 += 1;
            }
        }
        let n0 = q.len() - n1;
        if n0 == 0 || n1 == 0 {
            return None;
        }
        let next = [[(total[0] - sx) / n0 as f64, (total[1] - sy) / n0 as f64], [sx / n1 as f64, sy / n1 as f64]];
        let moved = d2(next[0], c[0]).max(d2(next[1], c[1]));
        c = next;
        if moved < HALVES_SETTLED_PX * HALVES_SETTLED_PX {
            break;
        }
    }
    let cut = Bisector::of(&c);
    let n1 = q.iter().filter(|&&p| cut.second(p)).count();
    (n1 > 0 && n1 < q.len()).then_some(c)
}

/// The means of the points on either side of the centroid along the principal axis.
fn axis_ends(pts: &[[f64; 2]], idx: &[usize]) -> Option<[[f64; 2]; 2]> {
    let n = idx.len() as f64;
    let (mut mx, mut my) = (0.0, 0.0);
    for &i in idx {
        mx += pts[i][0];
        my += pts[i][1];
    }
    let (mx, my) = (mx / n, my / n);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for &i in idx {
        let (dx, dy) = (pts[i][0] - mx, pts[i][1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    // the principal direction of the 2x2 scatter matrix
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (ux, uy) = (theta.cos(), theta.sin());
    let mut sum = [[0.0f64; 2]; 2];
    let mut cnt = [0usize; 2];
    for &i in idx {
        let k = ((pts[i][0] - mx) * ux + (pts[i][1] - my) * uy > 0.0) as usize;
        sum[k][0] += pts[i][0];
        sum[k][1] += pts[i][1];
        cnt[k] += 1;
    }
    if cnt[0] == 0 || cnt[1] == 0 {
        return None;
    }
    Some([
        [sum[0][0] / cnt[0] as f64, sum[0][1] / cnt[0] as f64],
        [sum[1][0] / cnt[1] as f64, sum[1][1] / cnt[1] as f64],
    ])
}

/// Windows in a row of a track's halves that [`moving_apart`] reads.
pub(super) const SPLIT_WINDOWS: usize = 5;

/// Least growth (px) of the distance between a track's halves over [`SPLIT_WINDOWS`] windows,
/// by the least-squares line through them, for [`moving_apart`].
pub(super) const SPLIT_GROWTH_PX: f64 = 8.0;

/// Most growth of the halves' mean spread (their RMS distance from their centroids) as a share
/// of their distance's growth, for [`moving_apart`]: an object coming closer grows as a whole
/// (its halves' spread by about half of their distance's growth), two objects moving apart do not.
pub(super) const SPLIT_SPREAD_SHARE: f64 = 0.35;

/// Most distance (px, on either axis) of the halves' separation vector (the second centroid
/// less the first) in any window of [`moving_apart`] from its least-squares line over the
/// windows: two objects moving apart at their own velocities move steadily apart; when the
/// two-means cut turns within one object, or another object joins its cluster, the vector
/// jumps (`crowd` 190 frames, seed 7: a box's halves turned by 90 degrees, 9.6 px off the
/// line, where the touching disc and box start at most 5.9 px off it).
pub(super) const SPLIT_RESIDUAL_PX: f64 = 7.0;

/// One clustered window's halves of a track ([`halves`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct HalvesSeen {
    /// The window's centre time, s.
    pub(super) t: f64,
    /// The two halves' centroids.
    pub(super) c: [[f64; 2]; 2],
    /// The halves' mean spread, px.
    pub(super) spread: f64,
    /// Body points in each half.
    pub(super) n: [usize; 2],
}

impl HalvesSeen {
    /// The halves of the body points `idx` of `pts` seen at time `t`, warm from `init`.
    pub(super) fn of(pts: &[[f64; 2]], idx: &[usize], init: Option<[[f64; 2]; 2]>, t: f64) -> Option<Self> {
        let c = halves(pts, idx, init)?;
        let cut = Bisector::of(&c);
        let mut r = [0.0f64; 2];
        let mut n = [0usize; 2];
        for &i in idx {
            let k = cut.second(pts[i]) as usize;
            r[k] += d2(pts[i], c[k]);
            n[k] += 1;
        }
        let spread = 0.5 * ((r[0] / n[0] as f64).sqrt() + (r[1] / n[1] as f64).sqrt());
        Some(HalvesSeen { t, c, spread, n })
    }

    fn separation(&self) -> f64 {
        dist(self.c[0], self.c[1])
    }
}

/// The least-squares slope of `ys` over `ts` (0 when the times do not vary).
fn slope(ts: &[f64], ys: &[f64]) -> f64 {
    let n = ts.len() as f64;
    let (mt, my) = (ts.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let (mut stt, mut sty) = (0.0, 0.0);
    for (t, y) in ts.iter().zip(ys) {
        stt += (t - mt) * (t - mt);
        sty += (t - mt) * (y - my);
    }
    if stt > 0.0 { sty / stt } else { 0.0 }
}

/// Whether a track's halves of its last [`SPLIT_WINDOWS`] clustered windows in a row (`hist`,
/// oldest first) are two objects moving apart: each half held `min_points` body points or more
/// in every window, their distance grew by [`SPLIT_GROWTH_PX`] or more (by the least-squares
/// line through the windows, and from the first window to the last), their spread by no
/// more than [`SPLIT_SPREAD_SHARE`] of that, and their separation vector kept to a line
/// ([`SPLIT_RESIDUAL_PX`]).
pub(super) fn moving_apart(hist: &[HalvesSeen], min_points: usize) -> bool {
    if hist.len() < SPLIT_WINDOWS || hist.iter().any(|h| h.n[0] < min_points || h.n[1] < min_points) {
        return false;
    }
    let hist = &hist[hist.len() - SPLIT_WINDOWS..];
    let ts: Vec<f64> = hist.iter().map(|h| h.t).collect();
    let span = ts[ts.len() - 1] - ts[0];
    let sep: Vec<f64> = hist.iter().map(HalvesSeen::separation).collect();
    let spread: Vec<f64> = hist.iter().map(|h| h.spread).collect();
    let grew = slope(&ts, &sep) * span;
    let steady = (0..2).all(|k| {
        let v: Vec<f64> = hist.iter().map(|h| h.c[1][k] - h.c[0][k]).collect();
        max_residual(&ts, &v) <= SPLIT_RESIDUAL_PX
    });
    grew >= SPLIT_GROWTH_PX
        && sep[sep.len() - 1] - sep[0] >= SPLIT_GROWTH_PX
        && slope(&ts, &spread) * span <= SPLIT_SPREAD_SHARE * grew
        && steady
}

/// The largest distance of `ys` from their least-squares line over `ts`.
fn max_residual(ts: &[f64], ys: &[f64]) -> f64 {
    let n = ts.len() as f64;
    let (mt, my) = (ts.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let b = slope(ts, ys);
    ts.iter().zip(ys).map(|(t, y)| (y - (my + b * (t - mt))).abs()).fold(0.0, f64::max)
}

/// The velocity (px/s) of half `k` over `hist`: the least-squares slope of its centroid.
pub(super) fn half_velocity(hist: &[HalvesSeen], k: usize) -> [f64; 2] {
    let ts: Vec<f64> = hist.iter().map(|h| h.t).collect();
    let xs: Vec<f64> = hist.iter().map(|h| h.c[k][0]).collect();
    let ys: Vec<f64> = hist.iter().map(|h| h.c[k][1]).collect();
    [slope(&ts, &xs), slope(&ts, &ys)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A history of `SPLIT_WINDOWS` windows 40 ms apart: halves `sep(i)` px apart along x
    /// (then `jump` px along y in the last window), spread `spread(i)`, 100 points each.
    fn history(sep: impl Fn(f64) -> f64, spread: impl Fn(f64) -> f64, jump: f64) -> Vec<HalvesSeen> {
        (0..SPLIT_WINDOWS)
            .map(|i| {
                let f = i as f64;
                let dy = if i + 1 == SPLIT_WINDOWS { jump } else { 0.0 };
                HalvesSeen {
                    t: 0.04 * f,
                    c: [[100.0, 100.0], [100.0 + sep(f), 100.0 + dy]],
                    spread: spread(f),
                    n: [100, 100],
                }
            })
            .collect()
    }

    #[test]
    fn moving_apart_wants_steady_growth_of_the_distance_alone() {
        // 3 px a window apart, the spread steady: two objects
        assert!(moving_apart(&history(|i| 30.0 + 3.0 * i, |_| 20.0, 0.0), 50));
        // too slow (4 px over the windows)
        assert!(!moving_apart(&history(|i| 30.0 + 1.0 * i, |_| 20.0, 0.0), 50));
        // one object coming closer: the spread grows half as fast as the distance
        assert!(!moving_apart(&history(|i| 30.0 + 3.0 * i, |i| 20.0 + 1.5 * i, 0.0), 50));
        // the cut turned in the last window: the separation vector jumps 25 px off its line (the
        // line through the five takes 60 % of a last jump: 10 px off); 15 px: 6 px off, kept
        assert!(!moving_apart(&history(|i| 30.0 + 3.0 * i, |_| 20.0, 25.0), 50));
        assert!(moving_apart(&history(|i| 30.0 + 3.0 * i, |_| 20.0, 15.0), 50));
        // a half of too few points
        let mut h = history(|i| 30.0 + 3.0 * i, |_| 20.0, 0.0);
        h[2].n[1] = 49;
        assert!(!moving_apart(&h, 50));
        // too short a history
        assert!(!moving_apart(&history(|i| 30.0 + 3.0 * i, |_| 20.0, 0.0)[1..], 50));
    }

    #[test]
    fn halves_cut_two_blobs_apart_and_follow_a_warm_start() {
        let mut pts = crate::tracker::tests::blob([50.0, 50.0], 10);
        pts.extend(crate::tracker::tests::blob([80.0, 54.0], 10));
        let idx: Vec<usize> = (0..pts.len()).collect();
        let c = halves(&pts, &idx, None).unwrap();
        let side: Vec<bool> = pts.iter().map(|&p| Bisector::of(&c).second(p)).collect();
        let n = pts.len() / 2;
        assert!(side[..n].iter().all(|&s| s == side[0]) && side[n..].iter().all(|&s| s != side[0]));
        let k = side[0] as usize;
        assert!(dist(c[k], [50.0, 50.0]) < 1e-9 && dist(c[1 - k], [80.0, 54.0]) < 1e-9);
        // warm from swapped centroids: the sides follow the start
        let w = halves(&pts, &idx, Some([c[1], c[0]])).unwrap();
        assert_eq!(w, [c[1], c[0]]);
        assert!(halves(&pts, &idx[..1], None).is_none());
        // all points at one place: no second side
        assert!(halves(&[[1.0, 1.0]; 4], &[0, 1, 2, 3], None).is_none());
    }
}
