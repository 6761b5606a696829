//! Denoising metrics: how much signal and how much noise a filter keeps, and
//! the area under the ROC curve of a parameter sweep.

use serde::{Deserialize, Serialize};

use crate::EvalError;

/// What a denoising filter kept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DenoiseRates {
    /// Signal events (true object events).
    pub signal: u64,
    /// Noise events.
    pub noise: u64,
    /// Signal events kept.
    pub signal_kept: u64,
    /// Noise events kept.
    pub noise_kept: u64,
    /// signal_kept / signal: the true-positive rate; `None` without signal events.
    pub tpr: Option<f64>,
    /// noise_kept / noise: the false-positive rate; `None` without noise events.
    pub fpr: Option<f64>,
}

/// Signal kept fraction (TPR) and noise kept fraction (FPR) of a kept mask.
///
/// `is_signal[i]` says whether event `i` is signal (for label files: true label
/// != 0), `kept[i]` whether the filter kept it.
///
/// ```
/// let r = evtrack_eval::denoise_rates(&[true, true, false, false], &[true, false, true, false]).unwrap();
/// assert_eq!((r.tpr, r.fpr), (Some(0.5), Some(0.5)));
/// ```
pub fn denoise_rates(is_signal: &[bool], kept: &[bool]) -> Result<DenoiseRates, EvalError> {
    if kept.len() != is_signal.len() {
        return Err(EvalError::LengthMismatch { what: "kept mask", expected: is_signal.len(), found: kept.len() });
    }
    let (mut signal, mut noise, mut signal_kept, mut noise_kept) = (0u64, 0u64, 0u64, 0u64);
    for (&s, &k) in is_signal.iter().zip(kept) {
        if s {
            signal += 1;
            signal_kept += k as u64;
        } else {
            noise += 1;
            noise_kept += k as u64;
        }
    }
    let frac = |n: u64, d: u64| (d > 0).then(|| n as f64 / d as f64);
    Ok(DenoiseRates {
        signal,
        noise,
        signal_kept,
        noise_kept,
        tpr: frac(signal_kept, signal),
        fpr: frac(noise_kept, noise),
    })
}

/// One operating point of a filter: (false-positive rate, true-positive rate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RocPoint {
    /// Noise kept fraction.
    pub fpr: f64,
    /// Signal kept fraction.
    pub tpr: f64,
}

/// Area under the ROC curve through the given operating points of a parameter
/// sweep, by the trapezoid rule.
///
/// The end points (0, 0) (a filter that drops everything) and (1, 1) (one that
/// keeps everything) are always added, since both are reachable by any filter's
/// extreme parameters. Points are sorted by FPR, then TPR; the polyline through
/// them is integrated as given (no convex hull is taken), so a sweep that is not
/// monotone is scored as measured. Equal-FPR points form a vertical segment of
/// zero area. An empty sweep gives the chance diagonal, 0.5.
///
/// ```
/// use evtrack_eval::{RocPoint, roc_auc};
/// let auc = roc_auc(&[RocPoint { fpr: 0.0, tpr: 1.0 }]).unwrap();
/// assert_eq!(auc, 1.0);
/// ```
pub fn roc_auc(points: &[RocPoint]) -> Result<f64, EvalError> {
    for (index, p) in points.iter().enumerate() {
        let ok = |v: f64| v.is_finite() && (0.0..=1.0).contains(&v);
        if !(ok(p.fpr) && ok(p.tpr)) {
            return Err(EvalError::InvalidRocPoint { index, fpr: p.fpr, tpr: p.tpr });
        }
    }
    let mut v: Vec<RocPoint> = Vec::with_capacity(points.len() + 2);
    v.push(RocPoint { fpr: 0.0, tpr: 0.0 });
    v.extend_from_slice(points);
    v.push(RocPoint { fpr: 1.0, tpr: 1.0 });
    v.sort_by(|a, b| a.fpr.total_cmp(&b.fpr).then(a.tpr.total_cmp(&b.tpr)));
    Ok(v.windows(2).map(|w| (w[1].fpr - w[0].fpr) * (w[0].tpr + w[1].tpr) / 2.0).sum())
}
