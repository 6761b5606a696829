//! Windows ("synthetic frames" of the paper): how a recording is cut into
//! consecutive groups of events.

use std::ops::Range;
use std::str::FromStr;

use thiserror::Error;

use crate::Recording;

/// How a recording is cut into windows. Every rule yields consecutive,
/// non-overlapping windows that together cover every event exactly once
/// (except [`WindowRule::Aps`] with `keep_tail: false`, which drops the tail).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WindowRule {
    /// By APS frame timestamps `a[0] < a[1] < ...` (the paper's rule):
    /// window 0 holds the events with `t < a[0]`, window `i` (for
    /// `1 <= i < n`) the events with `a[i-1] <= t < a[i]`. The tail
    /// `t >= a[n-1]` is a final window `n` when `keep_tail` is true; the
    /// reference code drops it (`keep_tail: false`). There are `n` or `n + 1`
    /// windows, some possibly empty.
    Aps {
        /// Keep the events after the last APS timestamp as a final window.
        keep_tail: bool,
    },
    /// By a fixed accumulation time `t_a` in microseconds: window `k` holds the
    /// events with `t0 + k t_a <= t < t0 + (k + 1) t_a`, where `t0` is the
    /// first event's time. Empty windows in between are kept so that window
    /// index is proportional to time.
    Time {
        /// Accumulation time in microseconds (> 0).
        t_a_us: i64,
    },
    /// By event count: consecutive groups of `n` events in time order; the last
    /// window may hold fewer.
    Count {
        /// Events per window (> 0).
        n: usize,
    },
}

impl Default for WindowRule {
    /// The paper's rule, keeping the tail.
    fn default() -> Self {
        WindowRule::Aps { keep_tail: true }
    }
}

impl FromStr for WindowRule {
    type Err = WindowError;

    /// Parses `aps`, `aps-drop-tail`, `time:US` or `count:N`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || WindowError::Parse { text: s.to_string() };
        match s {
            "aps" => Ok(WindowRule::Aps { keep_tail: true }),
            "aps-drop-tail" => Ok(WindowRule::Aps { keep_tail: false }),
            _ => {
                if let Some(v) = s.strip_prefix("time:") {
                    let t_a_us: i64 = v.parse().map_err(|_| bad())?;
                    if t_a_us <= 0 {
                        return Err(WindowError::NonPositiveTime { t_a_us });
                    }
                    Ok(WindowRule::Time { t_a_us })
                } else if let Some(v) = s.strip_prefix("count:") {
                    let n: usize = v.parse().map_err(|_| bad())?;
                    if n == 0 {
                        return Err(WindowError::ZeroCount);
                    }
                    Ok(WindowRule::Count { n })
                } else {
                    Err(bad())
                }
            }
        }
    }
}

impl std::fmt::Display for WindowRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WindowRule::Aps { keep_tail: true } => write!(f, "aps"),
            WindowRule::Aps { keep_tail: false } => write!(f, "aps-drop-tail"),
            WindowRule::Time { t_a_us } => write!(f, "time:{t_a_us}"),
            WindowRule::Count { n } => write!(f, "count:{n}"),
        }
    }
}

/// Why windows could not be made.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum WindowError {
    /// The APS rule needs APS timestamps.
    #[error("the recording has no APS frame timestamps; use --window time:US or count:N")]
    NoApsTimestamps,
    /// Accumulation time must be positive.
    #[error("accumulation time must be positive, got {t_a_us} us")]
    NonPositiveTime {
        /// The value given.
        t_a_us: i64,
    },
    /// Event count must be positive.
    #[error("events per window must be positive, got 0")]
    ZeroCount,
    /// The text is not a window rule.
    #[error("'{text}' is not a window rule; expected aps, aps-drop-tail, time:US (microseconds) or count:N")]
    Parse {
        /// The text given.
        text: String,
    },
}

/// One window: a contiguous range of the recording's events and its time span.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Window {
    /// Index of the window (0-based), the `frame` column of the label CSV.
    pub index: usize,
    /// Indices of its events in the recording.
    pub range: Range<usize>,
    /// Start of its time span in microseconds (inclusive).
    pub t_start: i64,
    /// End of its time span in microseconds (exclusive).
    pub t_end: i64,
}

impl Window {
    /// Duration of the window's span in microseconds.
    pub fn duration_us(&self) -> i64 {
        self.t_end - self.t_start
    }

    /// Number of events.
    pub fn len(&self) -> usize {
        self.range.len()
    }

    /// Whether it holds no event.
    pub fn is_empty(&self) -> bool {
        self.range.is_empty()
    }
}

/// Cuts a recording into windows by `rule`. See [`WindowRule`] for each rule.
pub fn windows(rec: &Recording, rule: &WindowRule) -> Result<Vec<Window>, WindowError> {
    let ev = rec.events();
    let first_index = |t: i64| ev.partition_point(|e| e.t < t);
    match *rule {
        WindowRule::Aps { keep_tail } => {
            let aps = rec.aps_timestamps();
            if aps.is_empty() {
                return Err(WindowError::NoApsTimestamps);
            }
            let mut out = Vec::with_capacity(aps.len() + 1);
            let t0 = ev.first().map_or(aps[0], |e| e.t.min(aps[0]));
            let mut start = 0usize;
            let mut t_start = t0;
            for (i, &a) in aps.iter().enumerate() {
                let end = first_index(a);
                out.push(Window { index: i, range: start..end, t_start, t_end: a });
                start = end;
                t_start = a;
            }
            if keep_tail {
                let t_end = ev.last().map_or(t_start, |e| e.t.max(t_start - 1) + 1);
                out.push(Window { index: aps.len(), range: start..ev.len(), t_start, t_end });
            }
            Ok(out)
        }
        WindowRule::Time { t_a_us } => {
            if t_a_us <= 0 {
                return Err(WindowError::NonPositiveTime { t_a_us });
            }
            let Some((t0, t1)) = rec.time_range() else { return Ok(Vec::new()) };
            let n = ((t1 - t0) / t_a_us + 1) as usize;
            let mut out = Vec::with_capacity(n);
            let mut start = 0usize;
            for k in 0..n {
                let ts = t0 + k as i64 * t_a_us;
                let te = ts + t_a_us;
                let end = start + ev[start..].partition_point(|e| e.t < te);
                out.push(Window { index: k, range: start..end, t_start: ts, t_end: te });
                start = end;
            }
            Ok(out)
        }
        WindowRule::Count { n } => {
            if n == 0 {
                return Err(WindowError::ZeroCount);
            }
            Ok(ev
                .chunks(n)
                .enumerate()
                .map(|(k, c)| {
                    let start = k * n;
                    Window { index: k, range: start..start + c.len(), t_start: c[0].t, t_end: c[c.len() - 1].t + 1 }
                })
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Event, Resolution};

    fn rec(ts: &[i64], aps: &[i64]) -> Recording {
        let ev = ts.iter().map(|&t| Event::new(t, 0, 0, true)).collect();
        Recording::new(Resolution::new(2, 2), ev, aps.to_vec()).unwrap()
    }

    #[test]
    fn aps_rule_is_half_open_and_keeps_or_drops_tail() {
        let r = rec(&[0, 5, 10, 10, 15, 20, 30], &[10, 20]);
        let w = windows(&r, &WindowRule::Aps { keep_tail: true }).unwrap();
        let ranges: Vec<_> = w.iter().map(|w| w.range.clone()).collect();
        assert_eq!(ranges, vec![0..2, 2..5, 5..7]);
        assert_eq!((w[1].t_start, w[1].t_end), (10, 20));
        assert_eq!((w[2].t_start, w[2].t_end), (20, 31));
        let w = windows(&r, &WindowRule::Aps { keep_tail: false }).unwrap();
        assert_eq!(w.len(), 2);
        assert_eq!(w[1].range, 2..5);
        assert_eq!(windows(&rec(&[1], &[]), &WindowRule::default()), Err(WindowError::NoApsTimestamps));
    }

    #[test]
    fn time_rule_keeps_empty_windows() {
        let r = rec(&[100, 101, 350], &[]);
        let w = windows(&r, &WindowRule::Time { t_a_us: 100 }).unwrap();
        let ranges: Vec<_> = w.iter().map(|w| w.range.clone()).collect();
        assert_eq!(ranges, vec![0..2, 2..2, 2..3]);
        assert_eq!(w[2].t_start, 300);
    }

    #[test]
    fn count_rule_and_parse() {
        let r = rec(&[1, 2, 3, 4, 5], &[]);
        let w = windows(&r, &"count:2".parse().unwrap()).unwrap();
        assert_eq!(w.iter().map(|w| w.len()).collect::<Vec<_>>(), vec![2, 2, 1]);
        assert_eq!("time:33000".parse::<WindowRule>().unwrap(), WindowRule::Time { t_a_us: 33000 });
        assert!("time:0".parse::<WindowRule>().is_err());
        assert!("count:0".parse::<WindowRule>().is_err());
        assert!("fps".parse::<WindowRule>().is_err());
        for s in ["aps", "aps-drop-tail", "time:5", "count:7"] {
            assert_eq!(s.parse::<WindowRule>().unwrap().to_string(), s);
        }
    }
}
