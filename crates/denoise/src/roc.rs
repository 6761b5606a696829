//! Signal/noise survival of a filter over a parameter sweep (points of an ROC curve).

use evtrack_core::Event;
use thiserror::Error;

use crate::filters::{EventFilter, FilterError};

/// One point of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RocPoint<P> {
    /// The parameter value.
    pub param: P,
    /// Fraction of the signal events that survived (NaN when there is no signal event).
    pub signal_kept: f64,
    /// Fraction of the noise events that survived (NaN when there is no noise event).
    pub noise_kept: f64,
    /// Signal events in the input.
    pub signal_in: usize,
    /// Noise events in the input.
    pub noise_in: usize,
}

/// Why a sweep failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RocError {
    /// One ground-truth flag per event is needed.
    #[error("{events} events but {flags} ground-truth flags: one flag per event is needed")]
    LengthMismatch {
        /// Number of events.
        events: usize,
        /// Number of flags.
        flags: usize,
    },
    /// Building or running the filter for one parameter value failed.
    #[error("parameter value {index} of the sweep: {source}")]
    Filter {
        /// Index of the parameter value.
        index: usize,
        /// The filter's error.
        source: FilterError,
    },
}

/// For each parameter value, builds a fresh filter with `build`, runs it over all `events` (one
/// batch, time-sorted) and measures which fraction of the signal events (`is_signal[i]`) and of the
/// noise events (`!is_signal[i]`) survived.
pub fn roc_sweep<P: Clone, F: EventFilter>(
    events: &[Event],
    is_signal: &[bool],
    params: &[P],
    mut build: impl FnMut(&P) -> Result<F, FilterError>,
) -> Result<Vec<RocPoint<P>>, RocError> {
    if events.len() != is_signal.len() {
        return Err(RocError::LengthMismatch { events: events.len(), flags: is_signal.len() });
    }
    let signal_in = is_signal.iter().filter(|&&s| s).count();
    let noise_in = events.len() - signal_in;
    let mut mask = Vec::with_capacity(events.len());
    let mut out = Vec::with_capacity(params.len());
    for (index, p) in params.iter().enumerate() {
        let mut f = build(p).map_err(|source| RocError::Filter { index, source })?;
        mask.clear();
        f.filter_mask(events, &mut mask).map_err(|source| RocError::Filter { index, source })?;
        let (mut s, mut n) = (0usize, 0usize);
        for (&kept, &sig) in mask.iter().zip(is_signal) {
            s += (kept & sig) as usize;
            n += (kept & !sig) as usize;
        }
        out.push(RocPoint {
            param: p.clone(),
            signal_kept: s as f64 / signal_in as f64,
            noise_kept: n as f64 / noise_in as f64,
            signal_in,
            noise_in,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BackgroundActivityFilter;
    use evtrack_core::Resolution;
    use std::time::Duration;

    #[test]
    fn sweep_counts_signal_and_noise() {
        let res = Resolution::new(10, 10);
        // signal: a pair of neighbours firing together; noise: isolated events far apart in time
        let ev = vec![
            Event::new(0, 1, 1, true),
            Event::new(5, 2, 1, true),
            Event::new(1000, 8, 8, true),
            Event::new(1500, 7, 8, true),
        ];
        let truth = [true, true, false, false];
        let pts = roc_sweep(&ev, &truth, &[10u64, 1000], |&us| {
            BackgroundActivityFilter::new(res, Duration::from_micros(us), false)
        })
        .unwrap();
        assert_eq!((pts[0].signal_kept, pts[0].noise_kept), (0.5, 0.0));
        assert_eq!((pts[1].signal_kept, pts[1].noise_kept), (0.5, 0.5));
        assert_eq!(pts[1].noise_in, 2);
        assert!(matches!(
            roc_sweep(&ev, &truth[..3], &[1u64], |_| BackgroundActivityFilter::new(
                res,
                Duration::from_micros(1),
                false
            )),
            Err(RocError::LengthMismatch { .. })
        ));
        let e =
            roc_sweep(&ev, &truth, &[0u64], |&us| BackgroundActivityFilter::new(res, Duration::from_micros(us), false));
        assert!(matches!(e, Err(RocError::Filter { index: 0, .. })));
    }
}
