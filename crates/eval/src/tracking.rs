//! Tracking metrics of predicted trajectories against true ones: CLEAR MOT
//! (MOTA, MOTP, id switches) and the identity metrics (IDF1, IDP, IDR).
//!
//! See the crate documentation for the definitions.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use evtrack_core::ObjectState;
use serde::{Deserialize, Serialize};

use crate::EvalError;

/// Default centroid matching threshold in pixels (for a DAVIS346, 346 x 260).
///
/// 20 px is about 6 % of the sensor width and 8 % of its height. A hand or a car
/// in DVSMOTION20 and in the simulated scenes spans roughly 40-120 px, so a
/// prediction whose centroid is within 20 px of the true centroid lies on the
/// object (well inside half its size), while two distinct objects closer than
/// 20 px overlap and are handled by the tracker's overlap mode anyway.
/// Centroid jitter from clustering a window (a few px) stays well below it.
/// For another sensor, scale it with the object size (for example with the
/// sensor diagonal).
pub const DEFAULT_MATCH_THRESHOLD_PX: f64 = 20.0;

/// Parameters of the tracking metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingParams {
    /// A predicted and a true object can be matched in a window when their
    /// centroids are at most this far apart (Euclidean, pixels, inclusive).
    pub match_threshold_px: f64,
}

impl TrackingParams {
    /// Checks the parameters: the threshold is a finite number of pixels > 0
    /// ([`EvalError::InvalidThreshold`] otherwise). [`score_tracks`] calls it; a program may call it
    /// on its options before any work.
    ///
    /// ```
    /// use evtrack_eval::TrackingParams;
    /// assert!(TrackingParams { match_threshold_px: 20.0 }.check().is_ok());
    /// assert!(TrackingParams { match_threshold_px: f64::NAN }.check().is_err());
    /// ```
    pub fn check(&self) -> Result<(), EvalError> {
        let thr = self.match_threshold_px;
        if thr.is_finite() && thr > 0.0 { Ok(()) } else { Err(EvalError::InvalidThreshold { value: thr }) }
    }
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams { match_threshold_px: DEFAULT_MATCH_THRESHOLD_PX }
    }
}

/// CLEAR MOT and identity metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingMetrics {
    /// The threshold used.
    pub match_threshold_px: f64,
    /// Windows scored (those with at least one true or predicted object).
    pub frames: u64,
    /// True object states (GT).
    pub num_truth: u64,
    /// Predicted object states.
    pub num_pred: u64,
    /// Distinct true ids.
    pub num_truth_ids: u64,
    /// Distinct predicted ids.
    pub num_pred_ids: u64,
    /// Matched (true, predicted) pairs over all windows.
    pub matches: u64,
    /// True states left unmatched (misses, FN).
    pub false_negatives: u64,
    /// Predicted states left unmatched (FP).
    pub false_positives: u64,
    /// CLEAR MOT identity switches (IDSW).
    pub id_switches: u64,
    /// 1 - (FN + FP + IDSW) / GT; `None` when there is no true state. Can be negative.
    pub mota: Option<f64>,
    /// Mean centroid distance of the matched pairs in pixels (lower is better); `None` without matches.
    pub motp_px: Option<f64>,
    /// Identity true positives (states matched within the global trajectory matching).
    pub idtp: u64,
    /// Identity false positives.
    pub idfp: u64,
    /// Identity false negatives.
    pub idfn: u64,
    /// IDTP / (IDTP + IDFP); `None` when there is no predicted state.
    pub idp: Option<f64>,
    /// IDTP / (IDTP + IDFN); `None` when there is no true state.
    pub idr: Option<f64>,
    /// 2 IDTP / (2 IDTP + IDFP + IDFN); `None` when there is no state at all.
    pub idf1: Option<f64>,
}

/// The objects of one window: (id, centroid), sorted by id.
type Frame = Vec<(u32, [f64; 2])>;

/// Groups states by window, validating them.
fn by_window(states: &[ObjectState], which: &'static str) -> Result<BTreeMap<u32, Frame>, EvalError> {
    let mut m: BTreeMap<u32, Frame> = BTreeMap::new();
    for s in states {
        if !s.centroid.iter().all(|v| v.is_finite()) {
            return Err(EvalError::NonFiniteCentroid { which, window: s.window, id: s.id, centroid: s.centroid });
        }
        m.entry(s.window).or_default().push((s.id, s.centroid));
    }
    for (&window, v) in m.iter_mut() {
        v.sort_by_key(|e| e.0);
        if let Some(d) = v.windows(2).find(|d| d[0].0 == d[1].0) {
            return Err(EvalError::DuplicateObject { which, window, id: d[0].0 });
        }
    }
    Ok(m)
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Scores predicted trajectories against true ones.
///
/// Both inputs are object states (rows of a tracks file), any order; per
/// window, each id appears at most once. Only `window`, `id` and `centroid`
/// are used.
///
/// ```
/// use evtrack_core::{ObjectState, TrackMode};
/// use evtrack_eval::{TrackingParams, score_tracks};
/// let s = |window, id, x| ObjectState {
///     window, id, mode: TrackMode::Truth, centroid: [x, 50.0], velocity: [0.0; 2], hull: vec![],
/// };
/// let truth = [s(0, 1, 10.0), s(1, 1, 12.0)];
/// let pred = [s(0, 4, 11.0), s(1, 4, 13.0)];
/// let m = score_tracks(&truth, &pred, &TrackingParams::default()).unwrap();
/// assert_eq!(m.mota, Some(1.0));
/// assert_eq!(m.idf1, Some(1.0));
/// assert_eq!(m.motp_px, Some(1.0));
/// ```
pub fn score_tracks(
    truth: &[ObjectState],
    pred: &[ObjectState],
    params: &TrackingParams,
) -> Result<TrackingMetrics, EvalError> {
    params.check()?;
    crate::check_id_count(pred.iter().map(|o| o.id), "predicted tracks")?;
    crate::check_id_count(truth.iter().map(|o| o.id), "ground-truth tracks")?;
    let thr = params.match_threshold_px;
    let gt = by_window(truth, "ground-truth")?;
    let hy = by_window(pred, "predicted")?;
    let frames: BTreeSet<u32> = gt.keys().chain(hy.keys()).copied().collect();
    let none = Vec::new();

    // CLEAR MOT state: the last matched hypothesis of every true id. It persists
    // across gaps; it is kept when still valid and a different match is a switch.
    let mut last: HashMap<u32, u32> = HashMap::new();
    let (mut matches, mut fn_, mut fp, mut idsw) = (0u64, 0u64, 0u64, 0u64);
    let mut dist_sum = 0.0;
    // Identity: per (true id, predicted id), windows where they are within the threshold.
    let mut co: BTreeMap<(u32, u32), u64> = BTreeMap::new();

    for &f in &frames {
        let g = gt.get(&f).unwrap_or(&none);
        let h = hy.get(&f).unwrap_or(&none);
        let d: Vec<f64> = g.iter().flat_map(|a| h.iter().map(move |b| dist(a.1, b.1))).collect();
        let valid = |i: usize, j: usize| d[i * h.len() + j] <= thr;
        for (i, a) in g.iter().enumerate() {
            for (j, b) in h.iter().enumerate() {
                if valid(i, j) {
                    *co.entry((a.0, b.0)).or_insert(0) += 1;
                }
            }
        }
        let mut g_used = vec![false; g.len()];
        let mut h_used = vec![false; h.len()];
        let mut now: HashMap<u32, u32> = HashMap::new();
        // 1. Keep the last correspondences that are still valid.
        for i in 0..g.len() {
            if let Some(&hid) = last.get(&g[i].0)
                && let Ok(j) = h.binary_search_by_key(&hid, |e| e.0)
                && !h_used[j]
                && valid(i, j)
            {
                g_used[i] = true;
                h_used[j] = true;
                now.insert(g[i].0, hid);
                matches += 1;
                dist_sum += d[i * h.len() + j];
            }
        }
        // 2. Hungarian on the remaining pairs by centroid distance; pairs beyond
        // the threshold cost more than any set of valid pairs, then are dropped.
        let gi: Vec<usize> = (0..g.len()).filter(|&i| !g_used[i]).collect();
        let hj: Vec<usize> = (0..h.len()).filter(|&j| !h_used[j]).collect();
        if !gi.is_empty() && !hj.is_empty() {
            let big = thr * (gi.len().min(hj.len()) + 1) as f64 + 1.0;
            let mut cost = Vec::with_capacity(gi.len() * hj.len());
            for &i in &gi {
                for &j in &hj {
                    cost.push(if valid(i, j) { d[i * h.len() + j] } else { big });
                }
            }
            let a = evtrack_core::hungarian(&cost, gi.len(), hj.len())?;
            for (r, c) in a.into_iter().enumerate() {
                let Some(c) = c else { continue };
                let (i, j) = (gi[r], hj[c]);
                if !valid(i, j) {
                    continue;
                }
                g_used[i] = true;
                h_used[j] = true;
                let (gid, hid) = (g[i].0, h[j].0);
                if last.get(&gid).is_some_and(|&p| p != hid) {
                    idsw += 1;
                }
                now.insert(gid, hid);
                matches += 1;
                dist_sum += d[i * h.len() + j];
            }
        }
        fn_ += g_used.iter().filter(|u| !**u).count() as u64;
        fp += h_used.iter().filter(|u| !**u).count() as u64;
        last.extend(now);
    }

    // Identity metrics: global one-to-one matching of trajectories maximising
    // the number of co-located windows (equivalent to Ristani et al.'s min-cost
    // matching with IDFN + IDFP costs).
    let gids: Vec<u32> = truth.iter().map(|s| s.id).collect::<BTreeSet<_>>().into_iter().collect();
    let hids: Vec<u32> = pred.iter().map(|s| s.id).collect::<BTreeSet<_>>().into_iter().collect();
    let mut cost = vec![0.0; gids.len() * hids.len()];
    for (&(a, b), &n) in &co {
        let r = gids.binary_search(&a).unwrap_or(0);
        let c = hids.binary_search(&b).unwrap_or(0);
        cost[r * hids.len() + c] = -(n as f64);
    }
    let assignment = evtrack_core::hungarian(&cost, gids.len(), hids.len())?;
    let idtp: u64 = assignment
        .iter()
        .enumerate()
        .filter_map(|(r, c)| c.map(|c| co.get(&(gids[r], hids[c])).copied().unwrap_or(0)))
        .sum();
    let num_truth = truth.len() as u64;
    let num_pred = pred.len() as u64;
    let idfp = num_pred - idtp;
    let idfn = num_truth - idtp;
    let frac = |n: u64, d: u64| (d > 0).then(|| n as f64 / d as f64);
    Ok(TrackingMetrics {
        match_threshold_px: thr,
        frames: frames.len() as u64,
        num_truth,
        num_pred,
        num_truth_ids: gids.len() as u64,
        num_pred_ids: hids.len() as u64,
        matches,
        false_negatives: fn_,
        false_positives: fp,
        id_switches: idsw,
        mota: (num_truth > 0).then(|| 1.0 - (fn_ + fp + idsw) as f64 / num_truth as f64),
        motp_px: (matches > 0).then(|| dist_sum / matches as f64),
        idtp,
        idfp,
        idfn,
        idp: frac(idtp, idtp + idfp),
        idr: frac(idtp, idtp + idfn),
        idf1: frac(2 * idtp, 2 * idtp + idfp + idfn),
    })
}
