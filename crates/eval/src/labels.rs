//! Per-event scoring of predicted labels against ground-truth labels.
//!
//! See the crate documentation for the definitions; this module implements
//! them on a sparse contingency table `(window, true id, predicted id) -> count`,
//! so that every figure (both matchings, confusion, IoU, id switches) comes from
//! one pass over the events.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt;

use evtrack_core::LabelRow;
use serde::{Deserialize, Serialize};

use crate::EvalError;

/// A class of the per-event scoring: a ground-truth id, or a predicted id that
/// was matched to no ground-truth id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(tag = "kind", content = "id", rename_all = "snake_case")]
pub enum ClassKey {
    /// A ground-truth id (0 = noise / background). Predicted events count for
    /// this class when their predicted id is matched to it (predicted 0 is
    /// always matched to true 0).
    Truth(u32),
    /// A predicted id (never 0) with no ground-truth partner. Its events are
    /// wrong whatever their true label; it is a class of its own with zero
    /// true support (precision 0, recall undefined).
    Unmatched(u32),
}

impl fmt::Display for ClassKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClassKey::Truth(0) => write!(f, "0 (noise)"),
            ClassKey::Truth(g) => write!(f, "{g}"),
            ClassKey::Unmatched(p) => write!(f, "pred {p} (unmatched)"),
        }
    }
}

/// One predicted id matched to one ground-truth id.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct IdPair {
    /// The window of a per-window matching; `None` for the whole-recording matching.
    pub window: Option<u32>,
    /// Predicted id (>= 1).
    pub pred: u32,
    /// Ground-truth id (>= 1).
    pub truth: u32,
    /// Number of events carrying both ids (always > 0: pairs without overlap are not kept).
    pub overlap: u64,
}

/// Confusion matrix over the classes of one scoring: rows are true classes,
/// columns predicted classes (after matching), both in the order of `classes`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ConfusionMatrix {
    /// The classes, sorted: ground-truth ids ascending, then unmatched predicted ids ascending.
    pub classes: Vec<ClassKey>,
    /// Row-major `classes.len() x classes.len()` event counts.
    pub counts: Vec<u64>,
}

impl ConfusionMatrix {
    /// Number of events whose true class is `truth` and whose (matched) predicted class is `pred`;
    /// 0 for classes not in the matrix.
    pub fn count(&self, truth: ClassKey, pred: ClassKey) -> u64 {
        let n = self.classes.len();
        match (self.classes.binary_search(&truth), self.classes.binary_search(&pred)) {
            (Ok(r), Ok(c)) => self.counts[r * n + c],
            _ => 0,
        }
    }

    /// Total number of events.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// One-vs-rest figures of one class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassScores {
    /// The class.
    pub class: ClassKey,
    /// Events whose true class it is (TP + FN).
    pub support: u64,
    /// Events predicted as it (TP + FP).
    pub predicted: u64,
    /// Events both true and predicted as it.
    pub tp: u64,
    /// TP / (TP + FP); `None` (0/0) when the class is never predicted.
    pub precision: Option<f64>,
    /// TP / (TP + FN); `None` (0/0) when the class has no true event (an unmatched predicted id).
    pub recall: Option<f64>,
    /// 2 TP / (2 TP + FP + FN), equal to 2PR/(P+R) when both are defined and 0 when TP = 0.
    pub f1: f64,
}

/// Per-event figures under one id matching.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelScores {
    /// Number of events scored.
    pub n_events: u64,
    /// Correct events / all events.
    pub accuracy: f64,
    /// Unweighted mean of the per-class precisions (undefined ones count as 0).
    pub precision_macro: f64,
    /// Unweighted mean of the per-class recalls (undefined ones count as 0).
    pub recall_macro: f64,
    /// Unweighted mean of the per-class F1 scores.
    pub f1_macro: f64,
    /// Mean of the per-class precisions weighted by true support.
    pub precision_weighted: f64,
    /// Mean of the per-class recalls weighted by true support (always equal to `accuracy`).
    pub recall_weighted: f64,
    /// Mean of the per-class F1 scores weighted by true support.
    pub f1_weighted: f64,
    /// Per-class figures, in the order of `confusion.classes`.
    pub per_class: Vec<ClassScores>,
    /// Classes whose precision or recall is undefined (0/0) and was counted as 0 in the macro averages.
    pub undefined: Vec<ClassKey>,
    /// The confusion matrix.
    pub confusion: ConfusionMatrix,
    /// IoU of every ground-truth object (id >= 1) in every window where it or its matched prediction has events.
    pub iou: Vec<ObjectIou>,
    /// Mean of `iou[..].iou`; `None` when there is no object at all.
    pub mean_iou: Option<f64>,
}

/// IoU of one ground-truth object's event set with the event set predicted for it, in one window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectIou {
    /// Window index.
    pub window: u32,
    /// Ground-truth id (>= 1).
    pub object: u32,
    /// Events of the object in the window.
    pub truth_events: u64,
    /// Events of the window whose predicted id is matched to the object.
    pub pred_events: u64,
    /// Events in both sets.
    pub intersection: u64,
    /// intersection / (truth_events + pred_events - intersection).
    pub iou: f64,
}

/// Accuracy of one window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowScores {
    /// Window index.
    pub window: u32,
    /// Events in the window (always > 0: windows without events do not appear).
    pub n_events: u64,
    /// Accuracy with the ids matched in this window alone.
    pub accuracy: f64,
    /// Accuracy with the whole-recording matching.
    pub accuracy_whole_recording: f64,
}

/// Id switches of one ground-truth object, from the per-event labels.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectSwitches {
    /// Ground-truth id (>= 1).
    pub object: u32,
    /// Windows where at least one of the object's events has a non-zero predicted id.
    pub windows_detected: u64,
    /// Changes of the object's majority predicted id between consecutive such windows.
    pub switches: u64,
}

/// Everything the per-event scoring computes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelReport {
    /// Scores with one matching for the whole recording (the headline; penalises id swaps).
    pub whole_recording: LabelScores,
    /// Scores with the ids matched separately in every window (forgives id swaps between windows).
    pub per_window: LabelScores,
    /// Per-window accuracies, windows ascending.
    pub windows: Vec<WindowScores>,
    /// Mean over windows (each with at least one event) of the per-window-matching accuracy.
    pub per_window_accuracy_mean: f64,
    /// Sum of `id_switches_per_object[..].switches`.
    pub id_switches: u64,
    /// Id switches per ground-truth object, ids ascending.
    pub id_switches_per_object: Vec<ObjectSwitches>,
    /// The whole-recording matching, predicted ids ascending.
    pub matching: Vec<IdPair>,
    /// The per-window matchings, by window then predicted id.
    pub window_matching: Vec<IdPair>,
}

/// One cell of the contingency table.
#[derive(Debug, Clone, Copy)]
struct Cell {
    w: u32,
    t: u32,
    p: u32,
    n: u64,
}

fn check_lengths(truth: &[u32], pred: &[u32], window: &[u32]) -> Result<(), EvalError> {
    if pred.len() != truth.len() {
        return Err(EvalError::LengthMismatch { what: "predicted labels", expected: truth.len(), found: pred.len() });
    }
    if window.len() != truth.len() {
        return Err(EvalError::LengthMismatch { what: "window indices", expected: truth.len(), found: window.len() });
    }
    if truth.is_empty() {
        return Err(EvalError::NoEvents);
    }
    Ok(())
}

fn contingency(truth: &[u32], pred: &[u32], window: &[u32]) -> Vec<Cell> {
    let mut m: HashMap<(u32, u32, u32), u64> = HashMap::new();
    let mut i = 0;
    while i < truth.len() {
        // Runs of identical (window, truth, pred) are common: count them in one step.
        let key = (window[i], truth[i], pred[i]);
        let mut j = i + 1;
        while j < truth.len() && (window[j], truth[j], pred[j]) == key {
            j += 1;
        }
        *m.entry(key).or_insert(0) += (j - i) as u64;
        i = j;
    }
    let mut cells: Vec<Cell> = m.into_iter().map(|((w, t, p), n)| Cell { w, t, p, n }).collect();
    cells.sort_unstable_by_key(|c| (c.w, c.t, c.p));
    cells
}

/// Optimal one-to-one matching of predicted ids to true ids maximising the
/// total overlap, over `(true id, predicted id, count)` triples. Id 0 on either
/// side is ignored (noise is matched to noise by rule). Pairs with zero overlap
/// are dropped. Returns `(pred, truth, overlap)` sorted by predicted id.
fn assign(triples: impl Iterator<Item = (u32, u32, u64)>) -> Result<Vec<(u32, u32, u64)>, EvalError> {
    let mut ov: BTreeMap<(u32, u32), u64> = BTreeMap::new();
    for (t, p, n) in triples {
        if t != 0 && p != 0 {
            *ov.entry((p, t)).or_insert(0) += n;
        }
    }
    let preds: Vec<u32> = ov.keys().map(|k| k.0).collect::<BTreeSet<_>>().into_iter().collect();
    let truths: Vec<u32> = ov.keys().map(|k| k.1).collect::<BTreeSet<_>>().into_iter().collect();
    let (rows, cols) = (preds.len(), truths.len());
    let mut cost = vec![0.0; rows * cols];
    for (&(p, t), &n) in &ov {
        let r = preds.binary_search(&p).unwrap_or(0);
        let c = truths.binary_search(&t).unwrap_or(0);
        cost[r * cols + c] = -(n as f64);
    }
    let a = evtrack_core::hungarian(&cost, rows, cols)?;
    let mut out = Vec::new();
    for (r, c) in a.into_iter().enumerate() {
        if let Some(c) = c {
            let n = ov.get(&(preds[r], truths[c])).copied().unwrap_or(0);
            if n > 0 {
                out.push((preds[r], truths[c], n));
            }
        }
    }
    Ok(out)
}

/// The whole-recording matching of predicted ids to ground-truth ids: an
/// optimal one-to-one assignment (Hungarian) maximising the number of events
/// carrying both ids. Noise (0) is matched to noise and takes no part; pairs
/// with no common event are never matched. Returns pairs sorted by predicted id. More than
/// [`crate::MAX_IDS`] distinct ids on either side are refused ([`EvalError::TooManyIds`]).
///
/// ```
/// // predicted 7 covers true 1, predicted 9 covers true 2
/// let m = evtrack_eval::match_ids(&[1, 1, 2, 2, 0], &[7, 7, 9, 9, 0]).unwrap();
/// assert_eq!(m.iter().map(|p| (p.pred, p.truth)).collect::<Vec<_>>(), vec![(7, 1), (9, 2)]);
/// ```
pub fn match_ids(truth: &[u32], pred: &[u32]) -> Result<Vec<IdPair>, EvalError> {
    if pred.len() != truth.len() {
        return Err(EvalError::LengthMismatch { what: "predicted labels", expected: truth.len(), found: pred.len() });
    }
    crate::check_id_count(pred.iter().copied(), "predicted labels")?;
    crate::check_id_count(truth.iter().copied(), "ground-truth labels")?;
    let triples = truth.iter().zip(pred).map(|(&t, &p)| (t, p, 1u64));
    Ok(assign(triples)?
        .into_iter()
        .map(|(pred, truth, overlap)| IdPair { window: None, pred, truth, overlap })
        .collect())
}

/// Class of a predicted id under a matching (`map`: pred -> truth).
fn class_of(map: &HashMap<u32, u32>, p: u32) -> ClassKey {
    if p == 0 {
        ClassKey::Truth(0)
    } else {
        match map.get(&p) {
            Some(&t) => ClassKey::Truth(t),
            None => ClassKey::Unmatched(p),
        }
    }
}

fn ratio(num: u64, den: u64) -> Option<f64> {
    (den > 0).then(|| num as f64 / den as f64)
}

/// Scores of one matching; `class(cell)` gives the predicted class of a cell.
fn scores(cells: &[Cell], class: impl Fn(&Cell) -> ClassKey) -> LabelScores {
    let mut conf: BTreeMap<(ClassKey, ClassKey), u64> = BTreeMap::new();
    let mut t_set: BTreeMap<(u32, u32), u64> = BTreeMap::new();
    let mut p_set: BTreeMap<(u32, u32), u64> = BTreeMap::new();
    let mut i_set: BTreeMap<(u32, u32), u64> = BTreeMap::new();
    for c in cells {
        let tk = ClassKey::Truth(c.t);
        let pk = class(c);
        *conf.entry((tk, pk)).or_insert(0) += c.n;
        if c.t != 0 {
            *t_set.entry((c.w, c.t)).or_insert(0) += c.n;
        }
        if let ClassKey::Truth(g) = pk
            && g != 0
        {
            *p_set.entry((c.w, g)).or_insert(0) += c.n;
            if g == c.t {
                *i_set.entry((c.w, g)).or_insert(0) += c.n;
            }
        }
    }
    let classes: Vec<ClassKey> = conf.keys().flat_map(|&(a, b)| [a, b]).collect::<BTreeSet<_>>().into_iter().collect();
    let k = classes.len();
    let mut counts = vec![0u64; k * k];
    for (&(a, b), &n) in &conf {
        let r = classes.binary_search(&a).unwrap_or(0);
        let c = classes.binary_search(&b).unwrap_or(0);
        counts[r * k + c] += n;
    }
    let total: u64 = counts.iter().sum();
    let mut per_class = Vec::with_capacity(k);
    let mut undefined = Vec::new();
    for (i, &class) in classes.iter().enumerate() {
        let support: u64 = counts[i * k..(i + 1) * k].iter().sum();
        let predicted: u64 = (0..k).map(|r| counts[r * k + i]).sum();
        let tp = counts[i * k + i];
        let precision = ratio(tp, predicted);
        let recall = ratio(tp, support);
        if precision.is_none() || recall.is_none() {
            undefined.push(class);
        }
        // support + predicted > 0 for every class in the matrix.
        let f1 = ratio(2 * tp, support + predicted).unwrap_or(0.0);
        per_class.push(ClassScores { class, support, predicted, tp, precision, recall, f1 });
    }
    let correct: u64 = (0..k).map(|i| counts[i * k + i]).sum();
    let macro_avg = |f: &dyn Fn(&ClassScores) -> f64| per_class.iter().map(f).sum::<f64>() / k.max(1) as f64;
    let weighted_avg = |f: &dyn Fn(&ClassScores) -> f64| {
        per_class.iter().map(|c| c.support as f64 * f(c)).sum::<f64>() / total.max(1) as f64
    };
    let prec = |c: &ClassScores| c.precision.unwrap_or(0.0);
    let rec = |c: &ClassScores| c.recall.unwrap_or(0.0);
    let f1 = |c: &ClassScores| c.f1;
    let keys: BTreeSet<(u32, u32)> = t_set.keys().chain(p_set.keys()).copied().collect();
    let iou: Vec<ObjectIou> = keys
        .into_iter()
        .map(|key| {
            let truth_events = t_set.get(&key).copied().unwrap_or(0);
            let pred_events = p_set.get(&key).copied().unwrap_or(0);
            let intersection = i_set.get(&key).copied().unwrap_or(0);
            let union = truth_events + pred_events - intersection;
            ObjectIou {
                window: key.0,
                object: key.1,
                truth_events,
                pred_events,
                intersection,
                iou: ratio(intersection, union).unwrap_or(0.0),
            }
        })
        .collect();
    let mean_iou = (!iou.is_empty()).then(|| iou.iter().map(|o| o.iou).sum::<f64>() / iou.len() as f64);
    LabelScores {
        n_events: total,
        accuracy: ratio(correct, total).unwrap_or(0.0),
        precision_macro: macro_avg(&prec),
        recall_macro: macro_avg(&rec),
        f1_macro: macro_avg(&f1),
        precision_weighted: weighted_avg(&prec),
        recall_weighted: weighted_avg(&rec),
        f1_weighted: weighted_avg(&f1),
        per_class,
        undefined,
        confusion: ConfusionMatrix { classes, counts },
        iou,
        mean_iou,
    }
}

/// The per-window majority table: `(true id, window) -> (majority non-zero
/// predicted id, its events)` for every true object (id >= 1) and window where
/// at least one of its events has a non-zero predicted id; ties go to the
/// smallest predicted id.
fn majority_table(cells: &[Cell]) -> BTreeMap<(u32, u32), (u32, u64)> {
    // cells are sorted by (w, t, p), so the first maximum seen is the smallest id.
    let mut best: BTreeMap<(u32, u32), (u32, u64)> = BTreeMap::new();
    for c in cells.iter().filter(|c| c.t != 0 && c.p != 0) {
        let e = best.entry((c.t, c.w)).or_insert((c.p, c.n));
        if c.n > e.1 {
            *e = (c.p, c.n);
        }
    }
    best
}

/// Per true object (id >= 1, ascending), its majority non-zero predicted id in
/// every window where at least one of its events has a non-zero predicted id,
/// as `(window, predicted id)` pairs, windows ascending. Ties go to the
/// smallest predicted id. This is the table the id switches of
/// [`score_labels`] count changes in ([`LabelReport::id_switches`]).
///
/// `truth`, `pred` and `window` are as in [`score_labels`] (same lengths, at
/// least one event).
///
/// ```
/// use evtrack_eval::majority_ids;
/// let truth = [1, 1, 1, 1, 1, 0];
/// let pred = [5, 5, 6, 6, 0, 5];
/// let window = [0, 0, 0, 1, 1, 1];
/// let m = majority_ids(&truth, &pred, &window).unwrap();
/// assert_eq!(m.get(&1), Some(&vec![(0, 5), (1, 6)]));
/// ```
pub fn majority_ids(truth: &[u32], pred: &[u32], window: &[u32]) -> Result<BTreeMap<u32, Vec<(u32, u32)>>, EvalError> {
    check_lengths(truth, pred, window)?;
    let mut out: BTreeMap<u32, Vec<(u32, u32)>> = BTreeMap::new();
    for (&(t, w), &(p, _)) in &majority_table(&contingency(truth, pred, window)) {
        out.entry(t).or_default().push((w, p));
    }
    Ok(out)
}

/// Id switches from the labels: for every true object, its majority non-zero
/// predicted id per window ([`majority_table`]), and the number of changes
/// of it between consecutive windows where it is defined.
fn id_switches(cells: &[Cell]) -> Vec<ObjectSwitches> {
    let best = majority_table(cells);
    let mut out: BTreeMap<u32, ObjectSwitches> = BTreeMap::new();
    let mut last: HashMap<u32, u32> = HashMap::new();
    for (&(t, _w), &(p, _)) in &best {
        let o = out.entry(t).or_insert(ObjectSwitches { object: t, windows_detected: 0, switches: 0 });
        o.windows_detected += 1;
        if let Some(prev) = last.insert(t, p)
            && prev != p
        {
            o.switches += 1;
        }
    }
    // Objects that are never detected have no switches but are listed too.
    for c in cells.iter().filter(|c| c.t != 0) {
        out.entry(c.t).or_insert(ObjectSwitches { object: c.t, windows_detected: 0, switches: 0 });
    }
    out.into_values().collect()
}

/// Scores predicted per-event labels against ground truth.
///
/// `truth`, `pred` and `window` hold one entry per event, in the same event
/// order: the true id (0 = noise / background), the predicted id (0 = noise /
/// removed) and the window index. Windows need not be sorted or contiguous;
/// a window index without events simply does not appear in the per-window
/// figures. See the crate documentation for the definitions.
///
/// ```
/// use evtrack_eval::score_labels;
/// // Two windows; predicted ids are a permutation of the true ones.
/// let truth = [1, 1, 2, 0, 1, 2, 2, 0];
/// let pred = [5, 5, 6, 0, 5, 6, 6, 0];
/// let window = [0, 0, 0, 0, 1, 1, 1, 1];
/// let r = score_labels(&truth, &pred, &window).unwrap();
/// assert_eq!(r.whole_recording.accuracy, 1.0);
/// assert_eq!(r.id_switches, 0);
/// ```
pub fn score_labels(truth: &[u32], pred: &[u32], window: &[u32]) -> Result<LabelReport, EvalError> {
    check_lengths(truth, pred, window)?;
    let cells = contingency(truth, pred, window);
    // (the cells hold every id once per window it is in: fewer than the events)
    crate::check_id_count(cells.iter().map(|c| c.p), "predicted labels")?;
    crate::check_id_count(cells.iter().map(|c| c.t), "ground-truth labels")?;

    // Whole-recording matching.
    let global = assign(cells.iter().map(|c| (c.t, c.p, c.n)))?;
    let gmap: HashMap<u32, u32> = global.iter().map(|&(p, t, _)| (p, t)).collect();
    let matching: Vec<IdPair> =
        global.iter().map(|&(pred, truth, overlap)| IdPair { window: None, pred, truth, overlap }).collect();

    // Per-window matchings.
    let mut wmaps: HashMap<u32, HashMap<u32, u32>> = HashMap::new();
    let mut window_matching = Vec::new();
    let mut start = 0;
    while start < cells.len() {
        let w = cells[start].w;
        let end = start + cells[start..].iter().take_while(|c| c.w == w).count();
        let pairs = assign(cells[start..end].iter().map(|c| (c.t, c.p, c.n)))?;
        let map = wmaps.entry(w).or_default();
        for (pred, truth, overlap) in pairs {
            map.insert(pred, truth);
            window_matching.push(IdPair { window: Some(w), pred, truth, overlap });
        }
        start = end;
    }
    let empty = HashMap::new();
    let wclass = |c: &Cell| class_of(wmaps.get(&c.w).unwrap_or(&empty), c.p);
    let gclass = |c: &Cell| class_of(&gmap, c.p);

    let whole_recording = scores(&cells, gclass);
    let per_window = scores(&cells, wclass);

    // Per-window accuracies: (events, correct per-window, correct global).
    let mut acc: BTreeMap<u32, (u64, u64, u64)> = BTreeMap::new();
    for c in &cells {
        let e = acc.entry(c.w).or_insert((0, 0, 0));
        e.0 += c.n;
        let tk = ClassKey::Truth(c.t);
        if wclass(c) == tk {
            e.1 += c.n;
        }
        if gclass(c) == tk {
            e.2 += c.n;
        }
    }
    let windows: Vec<WindowScores> = acc
        .into_iter()
        .map(|(window, (n, cw, cg))| WindowScores {
            window,
            n_events: n,
            accuracy: cw as f64 / n as f64,
            accuracy_whole_recording: cg as f64 / n as f64,
        })
        .collect();
    let per_window_accuracy_mean = windows.iter().map(|w| w.accuracy).sum::<f64>() / windows.len() as f64;
    let id_switches_per_object = id_switches(&cells);
    let id_switches = id_switches_per_object.iter().map(|o| o.switches).sum();
    Ok(LabelReport {
        whole_recording,
        per_window,
        windows,
        per_window_accuracy_mean,
        id_switches,
        id_switches_per_object,
        matching,
        window_matching,
    })
}

/// Checks that two label files hold the same events (`t_us, x, y, p`) in the
/// same order; the first differing row is named in the error.
pub fn check_same_events(truth: &[LabelRow], pred: &[LabelRow]) -> Result<(), EvalError> {
    if pred.len() != truth.len() {
        return Err(EvalError::LengthMismatch { what: "predicted labels", expected: truth.len(), found: pred.len() });
    }
    let key = |r: &LabelRow| (r.t_us, r.x, r.y, r.p);
    match truth.iter().zip(pred).position(|(a, b)| key(a) != key(b)) {
        Some(i) => Err(EvalError::EventMismatch { row: i + 1, truth: key(&truth[i]), pred: key(&pred[i]) }),
        None => Ok(()),
    }
}

/// [`score_labels`] on label rows: checks that both hold the same events in
/// the same order ([`check_same_events`]) and takes the windows from the
/// ground truth (`truth[i].frame`).
///
/// ```
/// use evtrack_core::LabelRow;
/// let row = |t, label| LabelRow { t_us: t, x: 1, y: 2, p: true, frame: 0, label };
/// let truth = [row(0, 1), row(1, 0)];
/// let pred = [row(0, 4), row(1, 0)];
/// assert_eq!(evtrack_eval::score_label_rows(&truth, &pred).unwrap().whole_recording.accuracy, 1.0);
/// ```
pub fn score_label_rows(truth: &[LabelRow], pred: &[LabelRow]) -> Result<LabelReport, EvalError> {
    check_same_events(truth, pred)?;
    let t: Vec<u32> = truth.iter().map(|r| r.label).collect();
    let p: Vec<u32> = pred.iter().map(|r| r.label).collect();
    let w: Vec<u32> = truth.iter().map(|r| r.frame).collect();
    score_labels(&t, &p, &w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn majority_ids_are_the_table_the_switches_count() {
        // Object 1: ids 5, 5, 6 (tie 6/7 -> 6), 5 over windows 0..=3; object 2
        // only detected in window 2; noise and removed events are ignored.
        let truth = [1, 1, 1, 1, 1, 1, 1, 2, 0, 2];
        let pred = [5, 5, 7, 6, 0, 5, 0, 9, 5, 0];
        let window = [0, 1, 2, 2, 2, 3, 3, 2, 1, 0];
        let m = majority_ids(&truth, &pred, &window).unwrap();
        assert_eq!(m[&1], vec![(0, 5), (1, 5), (2, 6), (3, 5)]);
        assert_eq!(m[&2], vec![(2, 9)]);
        assert_eq!(m.len(), 2);
        let r = score_labels(&truth, &pred, &window).unwrap();
        for o in &r.id_switches_per_object {
            let seq = &m[&o.object];
            let changes = seq.windows(2).filter(|d| d[0].1 != d[1].1).count() as u64;
            assert_eq!((o.switches, o.windows_detected), (changes, seq.len() as u64));
        }
        assert!(majority_ids(&truth, &pred[..3], &window).is_err());
    }
}
