//! The tracking-mode edge measurement (step 2b in the crate docs): a group's robust extent
//! ([`rank_extent`]), each object's edge template ([`track_edges`]), and the shifts that keep the
//! predicted members inside the group's silhouette or pull a lagging one onto its lead
//! ([`edge_shifts`] on an [`EdgeGroup`]).

use super::*;

/// The robust extent `[x_lo, y_lo, x_hi, y_hi]` of the points `idx` of `pts`:
/// on each axis the pixel column (row) at which the [`EDGE_RANK`]-th point is
/// reached counting from either side (coordinates floored to the pixel; `hi`
/// is the far side of that pixel, `lo` its near side, like a footprint).
/// `None` for fewer than `4 * EDGE_RANK` points or a span over 65,536 px.
pub(super) fn rank_extent(pts: &[[f64; 2]], idx: impl Iterator<Item = usize>) -> Option<[f64; 4]> {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    // the floored points, kept for the histograms
    let floored: Vec<[f64; 2]> = idx
        .map(|i| {
            let (x, y) = (floor_exact(pts[i][0]), floor_exact(pts[i][1]));
            // (plain comparisons, one instruction each, not f64::min/max; they differ only on
            // NaN, skipped by both, and on the sign of a zero bound, which no result shows)
            b = [lesser(x, b[0]), lesser(y, b[1]), greater(x, b[2]), greater(y, b[3])];
            [x, y]
        })
        .collect();
    if floored.len() < 4 * EDGE_RANK || b[2] - b[0] > 65535.0 || b[3] - b[1] > 65535.0 {
        return None;
    }
    let (wx, wy) = ((b[2] - b[0]) as usize + 1, (b[3] - b[1]) as usize + 1);
    let mut hx = vec![0u32; wx];
    let mut hy = vec![0u32; wy];
    for &[x, y] in &floored {
        hx[(x - b[0]) as usize] += 1;
        hy[(y - b[1]) as usize] += 1;
    }
    // Bin at which the running count from one end reaches EDGE_RANK.
    let reach = |h: &[u32], from_top: bool| {
        let mut acc = 0usize;
        let pos = |k: usize| if from_top { h.len() - 1 - k } else { k };
        (0..h.len()).map(pos).find(|&i| {
            acc += h[i] as usize;
            acc >= EDGE_RANK
        })
    };
    let (Some(x0), Some(x1), Some(y0), Some(y1)) =
        (reach(&hx, false), reach(&hx, true), reach(&hy, false), reach(&hy, true))
    else {
        return None;
    };
    let (x_lo, x_hi) = (b[0] + x0 as f64, b[0] + x1 as f64 + 1.0);
    let (y_lo, y_hi) = (b[1] + y0 as f64, b[1] + y1 as f64 + 1.0);
    Some([x_lo, y_lo, x_hi, y_hi])
}

/// A clustered object's edge template: its [`rank_extent`] relative to its
/// centroid `c`, and how many of its points lie within that extent (`None`
/// for objects of fewer than `4 * EDGE_RANK` points).
pub(super) fn track_edges(pts: &[[f64; 2]], members: &[usize], c: [f64; 2]) -> Option<([f64; 4], usize)> {
    let e = rank_extent(pts, members.iter().copied())?;
    let inner = members.iter().filter(|&&m| {
        let p = pts[m];
        p[0] >= e[0] && p[0] <= e[2] && p[1] >= e[1] && p[1] <= e[3]
    });
    Some(([e[0] - c[0], e[1] - c[1], e[2] - c[0], e[3] - c[1]], inner.count()))
}

/// One overlapping group as the edge measurement ([`edge_shifts`]) sees it.
pub(super) struct EdgeGroup<'a> {
    /// Every track's predicted centroid and hull (indexed by track).
    pub(super) pred: &'a [([f64; 2], Hull)],
    /// The group's tracks (indices into `pred`).
    pub(super) members: &'a [usize],
    /// Per member: its edge template ([`track_edges`]) relative to its centroid (`None`: it has
    /// none, and is not measured).
    pub(super) tpl: &'a [Option<[f64; 4]>],
    /// Per member: how many points its template's box held.
    pub(super) tpl_n: &'a [usize],
    /// Per member: its predicted step this window (velocity times `dt`), px.
    pub(super) steps: &'a [[f64; 2]],
    /// The predicted hull boxes, grown by the margin, of the tracks outside the group: points
    /// in them are not counted as a member's lead.
    pub(super) foreign: &'a [[f64; 4]],
}

/// Width of the strip, in edge margins, beyond the group's predicted boxes in which a lagging
/// member's lead is counted ([`edge_shifts`]). Measured: 1 margin (3 px) found no lead (a
/// lagging ring's leading arc is sparse), 2 and 3 alike on `crowd` with fixed k (3 slightly
/// fewer switches), 3 worse with automatic k.
pub(super) const LEAD_REACH: f64 = 2.0;

/// Least predicted advance per window, px, of a lagging member towards its lead side relative
/// to every other member of its group ([`edge_shifts`]). Objects that move together (the
/// hands of `crowd` both going down at 35 px/s, 0.2 px per window apart) cannot tell which one
/// makes the group's edge; with any positive advance allowed, `crowd` seed 10's hands took each
/// other's ids for good.
pub(super) const LEAD_MIN_ADVANCE_PX: f64 = 1.0;

/// The tracking-mode measurement of one overlapping group: per member, the
/// shift of its predicted position, and on which axes (`[x, y]`) it was measured.
///
/// The points within `margin` of the union of the members' predicted hull
/// bounding boxes give the group's observed robust extent ([`rank_extent`]);
/// each member's predicted edges are its predicted centroid plus its template.
/// The union of the objects' silhouettes keeps every object inside it, even
/// when one hides the other, so on each side (left, right, top, bottom) a
/// member whose predicted edge lies beyond the observed one is moved back
/// onto it (by at most `margin` per window; a member pushed from both sides
/// of an axis takes the mean). A member inside the union is not moved by it: which
/// object makes an edge is ambiguous where the objects cross, and pulling the
/// outermost prediction out to the edge turns crossings into bounces (the
/// robust extent of two overlapping objects lies farther out than either's
/// template, so the outermost would always be pulled).
///
/// *Lead.* Only when at least [`EDGE_RANK`] points (outside the other tracks'
/// boxes, `foreign`) lie beyond every member's predicted hull box on a side, within
/// [`LEAD_REACH`] margins of the outermost, something of the group moved out
/// farther than predicted there: the member whose predicted box is outermost on that side and
/// that advances towards it faster than every other member (by
/// [`LEAD_MIN_ADVANCE_PX`] per window) lags, and is moved forward by `margin`.
/// A constant-velocity prediction lags an object that accelerates or turns (on
/// `crowd` the disc on its circle, tracked with a hand, fell 24 px behind and its
/// leading half was clustered with the ellipse ahead of it).
///
/// A member without a template is not measured (the others of its group still
/// are). A member is not measured while its predicted robust box holds fewer than
/// [`MIN_SUPPORT`] of its template's `tpl_n` points, nor on a side where its
/// predicted edge reaches within `margin` of the sensor's border (the
/// outermost pixels of `res`).
pub(super) fn edge_shifts(
    g: &EdgeGroup<'_>,
    pts: &[[f64; 2]],
    res: Resolution,
    margin: f64,
) -> Vec<([f64; 2], [bool; 2])> {
    let EdgeGroup { pred, members, tpl, tpl_n, steps, foreign } = *g;
    let n = members.len();
    let mut out = vec![([0.0; 2], [false; 2]); n];
    let boxes_pred: Vec<[f64; 4]> = members.iter().map(|&i| pred[i].1.bbox()).collect();
    let mut ub = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for b in &boxes_pred {
        ub = [ub[0].min(b[0]), ub[1].min(b[1]), ub[2].max(b[2]), ub[3].max(b[3])];
    }
    let u = [ub[0] - margin, ub[1] - margin, ub[2] + margin, ub[3] + margin];
    // The sensor's outermost pixel centres.
    let gr = [0.0, 0.0, f64::from(res.width) - 1.0, f64::from(res.height) - 1.0];
    // (branch-free, as in `support` below: whether a point of a crossing is in a box follows no
    // pattern; every point is written at the next free slot, which only one in the box takes)
    let inside = |p: [f64; 2], b: &[f64; 4]| (p[0] >= b[0]) & (p[0] <= b[2]) & (p[1] >= b[1]) & (p[1] <= b[3]);
    let mut near = vec![0usize; pts.len()];
    let mut m = 0;
    for (i, &p) in pts.iter().enumerate() {
        near[m] = i;
        m += usize::from(inside(p, &u));
    }
    near.truncate(m);
    let Some(e) = rank_extent(pts, near.iter().copied()) else { return out };
    // Support: points inside each member's predicted robust box.
    // (a member without a template: an empty box)
    let boxes: Vec<[f64; 4]> = (0..n)
        .map(|m| {
            let c = pred[members[m]].0;
            tpl[m].map_or([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |t| {
                [c[0] + t[0], c[1] + t[1], c[0] + t[2], c[1] + t[3]]
            })
        })
        .collect();
    let mut support = vec![0usize; n];
    for p in near.iter().map(|&i| pts[i]) {
        for (s, b) in support.iter_mut().zip(&boxes) {
            *s += usize::from(inside(p, b));
        }
    }
    // Lead: the points beyond the union of the predicted boxes on each side, in a strip of
    // LEAD_REACH margins (spanning the union grown by the margin on the other axis).
    let reach = LEAD_REACH * margin;
    let mut lead_n = [0usize; 4];
    for &p in pts {
        let (in_x, in_y) = ((p[0] >= u[0]) & (p[0] <= u[2]), (p[1] >= u[1]) & (p[1] <= u[3]));
        let strip = [
            in_y & (p[0] < ub[0]) & (p[0] >= ub[0] - reach),
            in_x & (p[1] < ub[1]) & (p[1] >= ub[1] - reach),
            in_y & (p[0] > ub[2]) & (p[0] <= ub[2] + reach),
            in_x & (p[1] > ub[3]) & (p[1] <= ub[3] + reach),
        ];
        // (the other tracks' boxes are asked only for the few points in a strip)
        if strip.iter().any(|&s| s) && !foreign.iter().any(|b| inside(p, b)) {
            for (n, s) in lead_n.iter_mut().zip(strip) {
                *n += usize::from(s);
            }
        }
    }
    // Per side, the member that may have lagged there.
    let lagging: [Option<usize>; 4] = std::array::from_fn(|side| {
        let (a, sign) = (side % 2, if side < 2 { -1.0 } else { 1.0 });
        let edge = |k: usize| sign * boxes_pred[k][side];
        let leads = |m: usize| {
            (0..n).all(|k| k == m || (edge(k) < edge(m) && sign * (steps[m][a] - steps[k][a]) > LEAD_MIN_ADVANCE_PX))
        };
        (lead_n[side] >= EDGE_RANK).then(|| (0..n).find(|&m| leads(m))).flatten()
    });
    let mut cnt = vec![[0u32; 2]; n];
    for (m, (o, measured)) in out.iter_mut().enumerate() {
        let Some(tpl) = tpl[m] else { continue };
        if (support[m] as f64) < MIN_SUPPORT * tpl_n[m] as f64 {
            continue;
        }
        let c = pred[members[m]].0;
        for side in 0..4 {
            let a = side % 2;
            // How far the predicted edge sticks out of the observed union.
            let sign = if side < 2 { -1.0 } else { 1.0 };
            let beyond = sign * (c[a] + tpl[side] - e[side]);
            let at_border = sign * (c[a] + tpl[side] - gr[side]) > -margin;
            if at_border {
                continue;
            }
            if beyond > 0.0 {
                o[a] -= sign * beyond.min(margin);
            } else if lagging[side] == Some(m) {
                o[a] += sign * margin;
            } else {
                continue;
            }
            cnt[m][a] += 1;
            measured[a] = true;
        }
        for a in 0..2 {
            if cnt[m][a] > 1 {
                o[a] /= cnt[m][a] as f64;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracker::tests::*;

    /// [`edge_shifts`] of members `0..pred.len()` standing still (no lead), none foreign.
    fn shifts_of(
        pred: &[([f64; 2], Hull)],
        tpl: &[Option<[f64; 4]>],
        tpl_n: &[usize],
        pts: &[[f64; 2]],
    ) -> Vec<([f64; 2], [bool; 2])> {
        let members: Vec<usize> = (0..pred.len()).collect();
        let steps = vec![[0.0; 2]; pred.len()];
        let g = EdgeGroup { pred, members: &members, tpl, tpl_n, steps: &steps, foreign: &[] };
        edge_shifts(&g, pts, RES, 3.0)
    }

    #[test]
    fn rank_extent_ignores_stray_pixels_and_edge_shifts_push_back_only() {
        let mut pts = blob([50.0, 50.0], 30); // x, y in 35..=65
        let body = rank_extent(&pts, 0..pts.len()).unwrap();
        // 100th point from the left: column 35 has 31 points, so column 38.
        assert_eq!(body, [38.0, 38.0, 63.0, 63.0]);
        pts.extend((0..40).map(|i| [80.0 + (i % 5) as f64, 20.0 + i as f64]));
        // 40 stray pixels to the right (x 80..=84, y 20..=59): the edges move
        // by a column or two (the strays count towards the rank), not to them.
        let e = rank_extent(&pts, 0..pts.len()).unwrap();
        assert_eq!(e, [38.0, 37.0, 65.0, 63.0]);
        assert!(rank_extent(&pts[..50], 0..50).is_none(), "fewer than 4 x EDGE_RANK points");

        // Two members with the same template; the union spans 35..=65 on x.
        let pts = blob([50.0, 50.0], 30);
        let tpl = [Some([-12.0, -12.0, 13.0, 13.0]); 2];
        let hull = |c: [f64; 2]| Hull::from_points(&blob(c, 30), 0.5).unwrap();
        // Member 0 predicted 2 px too far left (sticks out), member 1 inside.
        let pred = vec![([48.0, 50.0], hull([48.0, 50.0])), ([50.0, 50.0], hull([50.0, 50.0]))];
        let s = shifts_of(&pred, &tpl, &[100, 100], &pts);
        assert_eq!(s[0], ([2.0, 0.0], [true, false]));
        assert_eq!(s[1], ([0.0, 0.0], [false, false]), "inside the union: not moved");
        // A prediction far outside is moved by at most the margin.
        let pred = vec![([40.0, 50.0], hull([40.0, 50.0])), ([50.0, 50.0], hull([50.0, 50.0]))];
        let s = shifts_of(&pred, &tpl, &[100, 100], &pts);
        assert_eq!(s[0].0, [3.0, 0.0]);
        // Not where the prediction reaches within the margin of the sensor's
        // border (object leaving the view): the scene moved left so that
        // member 0's predicted left edge (x = 28 - shift) is 8 px, then 2 px,
        // from the border at x = 0.
        let moved = |dx: f64| {
            let p: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] - dx, p[1]]).collect();
            let q: Vec<([f64; 2], Hull)> =
                pred.iter().map(|(c, h)| ([c[0] - dx, c[1]], h.translated(-dx, 0.0))).collect();
            shifts_of(&q, &tpl, &[100, 100], &p)
        };
        assert_eq!(moved(20.0)[0].0, [3.0, 0.0]);
        assert_eq!(moved(26.0)[0].0, [0.0, 0.0]);
        // Nor without support (fewer points than half its template).
        let s = shifts_of(&pred, &tpl, &[2000, 100], &pts);
        assert_eq!(s[0].0, [0.0, 0.0]);
    }

    #[test]
    fn a_member_without_a_template_leaves_the_others_measured() {
        let pts = blob([50.0, 50.0], 30);
        let t = [-12.0, -12.0, 13.0, 13.0];
        let hull = |c: [f64; 2]| Hull::from_points(&blob(c, 30), 0.5).unwrap();
        // Member 0 predicted 2 px too far left (it sticks out of the union), member 1 inside.
        let pred = vec![([48.0, 50.0], hull([48.0, 50.0])), ([50.0, 50.0], hull([50.0, 50.0]))];
        let s = shifts_of(&pred, &[Some(t), None], &[100, 0], &pts);
        assert_eq!(s[0], ([2.0, 0.0], [true, false]), "measured beside a member without a template");
        assert_eq!(s[1], ([0.0, 0.0], [false, false]));
        // Without its own template the member sticking out is not measured.
        let s = shifts_of(&pred, &[None, Some(t)], &[0, 100], &pts);
        assert_eq!(s[0], ([0.0, 0.0], [false, false]));
    }

    #[test]
    fn edge_shifts_pull_a_lagging_member_forward_only_where_its_lead_is_seen() {
        // Member 0 predicted at x = 50 (where it is), member 1 at x = 80 but truly at 86: the
        // 6 columns of member 1 beyond both predicted boxes (x 96..=101, 186 points) are its lead.
        let tpl = [Some([-12.0, -12.0, 13.0, 13.0]); 2];
        let hull = |c: [f64; 2]| Hull::from_points(&blob(c, 30), 0.5).unwrap();
        let pred = vec![([50.0, 50.0], hull([50.0, 50.0])), ([80.0, 50.0], hull([80.0, 50.0]))];
        let run = |ahead: f64, steps: [[f64; 2]; 2], foreign: &[[f64; 4]]| {
            let mut pts = blob([50.0, 50.0], 30);
            pts.extend(blob([80.0 + ahead, 50.0], 30));
            let g = EdgeGroup { pred: &pred, members: &[0, 1], tpl: &tpl, tpl_n: &[100, 100], steps: &steps, foreign };
            edge_shifts(&g, &pts, RES, 3.0)
        };
        // member 1 moving right at 4 px per window, member 0 left at 2
        let apart = [[-2.0, 0.0], [4.0, 0.0]];
        let s = run(6.0, apart, &[]);
        assert_eq!(s[1], ([3.0, 0.0], [true, false]), "the lagging member is pulled by the margin");
        assert_eq!(s[0], ([0.0, 0.0], [false, false]));
        // Where it stands on its prediction nothing lies beyond: no pull (nor on y, where the
        // two predicted boxes end alike).
        assert_eq!(run(0.0, apart, &[])[1], ([0.0, 0.0], [false, false]));
        // Two columns ahead (62 points) are too few to tell a lead from stray pixels.
        assert_eq!(run(2.0, apart, &[])[1].0, [0.0, 0.0]);
        // Moving with the other (no advance of its own): the group's edge could be either's.
        assert_eq!(run(6.0, [[4.0, 0.0], [4.0, 0.0]], &[])[1].0, [0.0, 0.0]);
        // Moving away from that side: not its lead either.
        assert_eq!(run(6.0, [[2.0, 0.0], [-4.0, 0.0]], &[])[1].0, [0.0, 0.0]);
        // The points beyond lie in another track's predicted box: that track's, not a lead.
        assert_eq!(run(6.0, apart, &[[95.0, 30.0, 120.0, 70.0]])[1].0, [0.0, 0.0]);
    }
}
