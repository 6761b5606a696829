//! Streaming noise filters with one protocol ([`EventFilter`]), in the style of dv-processing's
//! noise filters: push a batch, get its survivors appended to a caller-owned buffer, in input order.
//!
//! Common rules:
//! - the sensor resolution and every duration are explicit, typed parameters
//!   ([`Resolution`], [`std::time::Duration`], whole microseconds, at least 1 µs);
//! - the filters keep state across batches (a pixel's last time, counts); time must never go back
//!   within or across batches: the first such event stops the batch ([`FilterError::TimeWentBack`],
//!   with its index in the batch and both times); the events before it are consumed, it and the
//!   rest are not; likewise for an event outside the sensor ([`FilterError::OutOfSensor`]);
//! - counters of events in and out ([`Counters`]) cover every accepted batch;
//! - the per-event path allocates nothing: the state is a flat `Vec<i64>` (or `Vec<u32>`) per pixel
//!   and survivors are written branch-free into the output buffer.

use std::time::Duration;

use evtrack_core::{Event, Resolution};
use thiserror::Error;

/// Events that went into a filter and came out of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Events pushed (in accepted batches).
    pub events_in: u64,
    /// Events that survived.
    pub events_out: u64,
}

/// Why a filter could not be built or refused a batch.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    /// Input went back in time.
    #[error(
        "event {index} of the batch goes back in time: {t_us} us after {prev_us} us (filters need time-sorted input)"
    )]
    TimeWentBack {
        /// Index of the event in the batch.
        index: usize,
        /// The latest time seen before it.
        prev_us: i64,
        /// Its time.
        t_us: i64,
    },
    /// An event lies outside the sensor.
    #[error("event {index} of the batch at (x={x}, y={y}) lies outside the {width}x{height} sensor")]
    OutOfSensor {
        /// Index of the event in the batch.
        index: usize,
        /// Column.
        x: u16,
        /// Row.
        y: u16,
        /// Sensor width.
        width: u16,
        /// Sensor height.
        height: u16,
    },
    /// A duration is shorter than one microsecond.
    #[error("the {what} must be at least 1 microsecond, got {nanos} ns")]
    DurationTooShort {
        /// Which parameter.
        what: &'static str,
        /// The value given, in nanoseconds.
        nanos: u128,
    },
    /// The sensor has no pixels.
    #[error("sensor resolution {width}x{height} has no pixels")]
    EmptySensor {
        /// Width.
        width: u16,
        /// Height.
        height: u16,
    },
    /// The support count of the correlation filter is out of range.
    #[error("the support must be between 1 and {max} neighbours, got {support}")]
    BadSupport {
        /// The value given.
        support: usize,
        /// Largest accepted value (8, or 9 when the pixel itself counts).
        max: usize,
    },
    /// The hot-pixel rate threshold is not a finite number `>= 0`.
    #[error("the hot-pixel rate threshold must be a finite number of events per second >= 0, got {rate_hz}")]
    BadRate {
        /// The value given.
        rate_hz: f64,
    },
    /// A given hot pixel lies outside the sensor.
    #[error("hot pixel {index} at (x={x}, y={y}) lies outside the sensor")]
    HotPixelOutside {
        /// Index in the list.
        index: usize,
        /// Column.
        x: u16,
        /// Row.
        y: u16,
    },
}

/// The protocol every streaming filter follows.
pub trait EventFilter {
    /// Filters a batch: appends the surviving events of `input` to `out`, in input order.
    /// On error (an event going back in time or off the sensor), the events before the offending
    /// one have been filtered and counted (their survivors are in `out`); the offending event and
    /// the rest of the batch are not consumed, so the caller may fix them and push them again.
    fn filter(&mut self, input: &[Event], out: &mut Vec<Event>) -> Result<(), FilterError>;
    /// Same decision as [`EventFilter::filter`], but appends one flag per input event to `mask`
    /// (`true` = survives), for scoring against ground truth.
    fn filter_mask(&mut self, input: &[Event], mask: &mut Vec<bool>) -> Result<(), FilterError>;
    /// Events in and out so far.
    fn counters(&self) -> Counters;
    /// The sensor resolution.
    fn resolution(&self) -> Resolution;
    /// Forgets all state (as if newly built), counters included.
    fn reset(&mut self);
}

/// A boxed filter is a filter (so `Box<dyn EventFilter>` works wherever a filter is expected).
impl<F: EventFilter + ?Sized> EventFilter for Box<F> {
    fn filter(&mut self, input: &[Event], out: &mut Vec<Event>) -> Result<(), FilterError> {
        (**self).filter(input, out)
    }
    fn filter_mask(&mut self, input: &[Event], mask: &mut Vec<bool>) -> Result<(), FilterError> {
        (**self).filter_mask(input, mask)
    }
    fn counters(&self) -> Counters {
        (**self).counters()
    }
    fn resolution(&self) -> Resolution {
        (**self).resolution()
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

fn micros(what: &'static str, d: Duration) -> Result<i64, FilterError> {
    let us = d.as_micros();
    if us == 0 {
        return Err(FilterError::DurationTooShort { what, nanos: d.as_nanos() });
    }
    Ok(us.min(i64::MAX as u128 / 4) as i64)
}

fn check_res(res: Resolution) -> Result<(), FilterError> {
    if res.pixels() == 0 {
        return Err(FilterError::EmptySensor { width: res.width, height: res.height });
    }
    Ok(())
}

/// Shared bookkeeping: resolution, latest time, counters.
#[derive(Debug, Clone)]
struct Base {
    res: Resolution,
    last_t: i64,
    counters: Counters,
}

impl Base {
    fn new(res: Resolution) -> Self {
        Self { res, last_t: i64::MIN, counters: Counters::default() }
    }

    /// Length of the valid prefix of `chunk` (time never going back from `prev`, on the sensor),
    /// and the error at its end if it is not the whole chunk (`offset` = index of the chunk).
    #[inline]
    fn valid_prefix(&self, chunk: &[Event], prev: i64, offset: usize) -> (usize, Option<FilterError>) {
        let (w, h) = (self.res.width, self.res.height);
        let mut p = prev;
        let mut bad = false;
        for e in chunk {
            bad |= (e.t < p) | (e.x >= w) | (e.y >= h);
            p = e.t;
        }
        if !bad {
            return (chunk.len(), None);
        }
        let mut p = prev;
        for (i, e) in chunk.iter().enumerate() {
            let index = offset + i;
            if e.x >= w || e.y >= h {
                return (i, Some(FilterError::OutOfSensor { index, x: e.x, y: e.y, width: w, height: h }));
            }
            if e.t < p {
                return (i, Some(FilterError::TimeWentBack { index, prev_us: p, t_us: e.t }));
            }
            p = e.t;
        }
        (chunk.len(), None)
    }
}

/// Per-event decision of a filter (input already validated).
trait Kernel {
    fn accept(&mut self, e: &Event) -> bool;
}

const CHUNK: usize = 4096;

fn run_filter<K: Kernel>(k: &mut K, base: &mut Base, input: &[Event], out: &mut Vec<Event>) -> Result<(), FilterError> {
    for (ci, chunk) in input.chunks(CHUNK).enumerate() {
        let (len, err) = base.valid_prefix(chunk, base.last_t, ci * CHUNK);
        let chunk = &chunk[..len];
        let start = out.len();
        out.resize(start + chunk.len(), Event::default());
        let dst = &mut out[start..];
        let mut w = 0usize;
        for e in chunk {
            dst[w] = *e;
            w += k.accept(e) as usize;
        }
        out.truncate(start + w);
        if let Some(e) = chunk.last() {
            base.last_t = e.t;
        }
        base.counters.events_in += chunk.len() as u64;
        base.counters.events_out += w as u64;
        if let Some(err) = err {
            return Err(err);
        }
    }
    Ok(())
}

fn run_mask<K: Kernel>(k: &mut K, base: &mut Base, input: &[Event], mask: &mut Vec<bool>) -> Result<(), FilterError> {
    mask.reserve(input.len());
    for (ci, chunk) in input.chunks(CHUNK).enumerate() {
        let (len, err) = base.valid_prefix(chunk, base.last_t, ci * CHUNK);
        let chunk = &chunk[..len];
        let mut kept = 0u64;
        for e in chunk {
            let a = k.accept(e);
            kept += a as u64;
            mask.push(a);
        }
        if let Some(e) = chunk.last() {
            base.last_t = e.t;
        }
        base.counters.events_in += chunk.len() as u64;
        base.counters.events_out += kept;
        if let Some(err) = err {
            return Err(err);
        }
    }
    Ok(())
}

macro_rules! impl_event_filter {
    ($t:ty) => {
        impl EventFilter for $t {
            fn filter(&mut self, input: &[Event], out: &mut Vec<Event>) -> Result<(), FilterError> {
                run_filter(&mut self.kernel, &mut self.base, input, out)
            }
            fn filter_mask(&mut self, input: &[Event], mask: &mut Vec<bool>) -> Result<(), FilterError> {
                run_mask(&mut self.kernel, &mut self.base, input, mask)
            }
            fn counters(&self) -> Counters {
                self.base.counters
            }
            fn resolution(&self) -> Resolution {
                self.base.res
            }
            fn reset(&mut self) {
                self.base = Base::new(self.base.res);
                self.kernel.reset();
            }
        }
    };
}

/// Neighbourhood-support kernel shared by the background-activity and correlation filters.
#[derive(Debug, Clone)]
struct Support {
    /// Last event time per pixel, padded by one pixel on every side (the pad never fires).
    map: Vec<i64>,
    stride: usize,
    window_us: i64,
    support: u32,
    with_self: bool,
}

impl Support {
    fn new(res: Resolution, window_us: i64, support: u32, with_self: bool) -> Self {
        let stride = res.width as usize + 2;
        Self { map: vec![i64::MIN; stride * (res.height as usize + 2)], stride, window_us, support, with_self }
    }

    fn reset(&mut self) {
        self.map.iter_mut().for_each(|v| *v = i64::MIN);
    }
}

impl Kernel for Support {
    #[inline(always)]
    fn accept(&mut self, e: &Event) -> bool {
        let s = self.stride;
        let i = (e.y as usize + 1) * s + e.x as usize + 1;
        // a neighbour supports the event iff it fired at t_n >= t - window
        let th = e.t.saturating_sub(self.window_us).max(i64::MIN + 1);
        let up = &self.map[i - s - 1..i - s + 2];
        let mid = &self.map[i - 1..i + 2];
        let down = &self.map[i + s - 1..i + s + 2];
        let n = (up[0] >= th) as u32
            + (up[1] >= th) as u32
            + (up[2] >= th) as u32
            + (mid[0] >= th) as u32
            + (mid[2] >= th) as u32
            + (down[0] >= th) as u32
            + (down[1] >= th) as u32
            + (down[2] >= th) as u32
            + (self.with_self & (mid[1] >= th)) as u32;
        self.map[i] = e.t;
        n >= self.support
    }
}

/// Background-activity filter (dv-processing's `BackgroundActivityNoiseFilter`, jAER's BAF): an
/// event survives iff at least one of its 8 neighbouring pixels (and, with `with_self`, its own
/// pixel) had an event at a time `t_n` with `t - t_n <= window`. Every event, surviving or not,
/// then stores its time at its pixel. Pixels on the sensor's edge have fewer neighbours.
#[derive(Debug, Clone)]
pub struct BackgroundActivityFilter {
    base: Base,
    kernel: Support,
}

impl BackgroundActivityFilter {
    /// Builds the filter for a sensor with a correlation `window` (at least 1 µs).
    pub fn new(res: Resolution, window: Duration, with_self: bool) -> Result<Self, FilterError> {
        check_res(res)?;
        let us = micros("background-activity window", window)?;
        Ok(Self { base: Base::new(res), kernel: Support::new(res, us, 1, with_self) })
    }
}

impl_event_filter!(BackgroundActivityFilter);

/// Spatio-temporal correlation filter (STCF, the k-support generalisation of the
/// background-activity filter): an event survives iff at least `support` of its 8 neighbouring
/// pixels (9 with `with_self`) had an event within `window` before it (`t - t_n <= window`).
/// `support = 1` is the background-activity filter.
#[derive(Debug, Clone)]
pub struct StcfFilter {
    base: Base,
    kernel: Support,
}

impl StcfFilter {
    /// Builds the filter; `support` is 1 to 8 (1 to 9 with `with_self`).
    pub fn new(res: Resolution, window: Duration, support: usize, with_self: bool) -> Result<Self, FilterError> {
        check_res(res)?;
        let us = micros("correlation window", window)?;
        let max = if with_self { 9 } else { 8 };
        if support == 0 || support > max {
            return Err(FilterError::BadSupport { support, max });
        }
        Ok(Self { base: Base::new(res), kernel: Support::new(res, us, support as u32, with_self) })
    }
}

impl_event_filter!(StcfFilter);

#[derive(Debug, Clone)]
struct Refractory {
    last: Vec<i64>,
    width: usize,
    period_us: i64,
}

impl Kernel for Refractory {
    #[inline(always)]
    fn accept(&mut self, e: &Event) -> bool {
        let i = e.y as usize * self.width + e.x as usize;
        let last = self.last[i];
        let ok = e.t >= last.saturating_add(self.period_us) || last == i64::MIN;
        self.last[i] = if ok { e.t } else { last };
        ok
    }
}

impl Refractory {
    fn reset(&mut self) {
        self.last.iter_mut().for_each(|v| *v = i64::MIN);
    }
}

/// Refractory filter: an event survives iff its pixel's last *surviving* event is at least
/// `period` older (`t - t_last >= period`), or it is the pixel's first event. A pixel firing
/// faster than `1 / period` is thus thinned to at most one event per `period`.
#[derive(Debug, Clone)]
pub struct RefractoryFilter {
    base: Base,
    kernel: Refractory,
}

impl RefractoryFilter {
    /// Builds the filter with a refractory `period` (at least 1 µs).
    pub fn new(res: Resolution, period: Duration) -> Result<Self, FilterError> {
        check_res(res)?;
        let period_us = micros("refractory period", period)?;
        Ok(Self {
            base: Base::new(res),
            kernel: Refractory { last: vec![i64::MIN; res.pixels()], width: res.width as usize, period_us },
        })
    }
}

impl_event_filter!(RefractoryFilter);

/// How the hot-pixel filter knows its hot pixels.
#[derive(Debug, Clone, PartialEq)]
pub enum HotPixelRule {
    /// Learned: over a calibration period starting at the first event, count events per pixel;
    /// when it ends (at the first event with `t >= t_first + calibration`), the pixels whose rate
    /// over the period exceeded `max_rate_hz` events per second (count > `max_rate_hz x
    /// calibration`) are hot. Events during calibration all pass (nothing is known yet).
    Calibrate {
        /// Length of the calibration period (at least 1 µs).
        calibration: Duration,
        /// Rate above which a pixel is hot, events per second (finite, `>= 0`).
        max_rate_hz: f64,
    },
    /// A given list of hot pixels `(x, y)`.
    Given(Vec<(u16, u16)>),
}

#[derive(Debug, Clone)]
struct HotPixels {
    hot: Vec<bool>,
    counts: Vec<u32>,
    width: usize,
    /// Calibration: (period in µs, max count, end time once the first event is seen).
    calib: Option<(i64, f64, Option<i64>)>,
    initial: Vec<bool>,
    initial_calib: Option<(i64, f64, Option<i64>)>,
}

impl HotPixels {
    #[cold]
    fn finish(&mut self) {
        if let Some((_, max_count, _)) = self.calib.take() {
            for (h, &c) in self.hot.iter_mut().zip(&self.counts) {
                *h |= c as f64 > max_count;
            }
        }
    }

    fn reset(&mut self) {
        self.hot.clone_from(&self.initial);
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.calib = self.initial_calib;
    }
}

impl Kernel for HotPixels {
    #[inline(always)]
    fn accept(&mut self, e: &Event) -> bool {
        let i = e.y as usize * self.width + e.x as usize;
        if let Some((period, _, end)) = &mut self.calib {
            let end = *end.get_or_insert(e.t.saturating_add(*period));
            if e.t < end {
                self.counts[i] = self.counts[i].saturating_add(1);
                return true;
            }
            self.finish();
        }
        !self.hot[i]
    }
}

/// Hot-pixel filter: drops every event of a hot pixel (see [`HotPixelRule`] for how hot pixels are
/// known).
#[derive(Debug, Clone)]
pub struct HotPixelFilter {
    base: Base,
    kernel: HotPixels,
}

impl HotPixelFilter {
    /// Builds the filter.
    pub fn new(res: Resolution, rule: HotPixelRule) -> Result<Self, FilterError> {
        check_res(res)?;
        let mut hot = vec![false; res.pixels()];
        let mut calib = None;
        match rule {
            HotPixelRule::Calibrate { calibration, max_rate_hz } => {
                let us = micros("hot-pixel calibration period", calibration)?;
                if !(max_rate_hz.is_finite() && max_rate_hz >= 0.0) {
                    return Err(FilterError::BadRate { rate_hz: max_rate_hz });
                }
                calib = Some((us, max_rate_hz * us as f64 * 1e-6, None));
            }
            HotPixelRule::Given(list) => {
                for (index, &(x, y)) in list.iter().enumerate() {
                    if !res.contains(x, y) {
                        return Err(FilterError::HotPixelOutside { index, x, y });
                    }
                    hot[res.index(x, y)] = true;
                }
            }
        }
        let kernel = HotPixels {
            initial: hot.clone(),
            hot,
            counts: vec![0; res.pixels()],
            width: res.width as usize,
            calib,
            initial_calib: calib,
        };
        Ok(Self { base: Base::new(res), kernel })
    }

    /// The hot pixels known so far (row-major), `(x, y)`.
    pub fn hot_pixels(&self) -> Vec<(u16, u16)> {
        let w = self.base.res.width as usize;
        self.kernel.hot.iter().enumerate().filter(|(_, h)| **h).map(|(i, _)| ((i % w) as u16, (i / w) as u16)).collect()
    }

    /// Whether the calibration period is still running.
    pub fn calibrating(&self) -> bool {
        self.kernel.calib.is_some()
    }
}

impl_event_filter!(HotPixelFilter);

#[cfg(test)]
mod tests {
    use super::*;

    const RES: Resolution = Resolution { width: 10, height: 8 };
    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn baf_keeps_supported_events_only() {
        let mut f = BackgroundActivityFilter::new(RES, MS, false).unwrap();
        let ev = [
            Event::new(0, 3, 3, true),    // nothing before: dropped
            Event::new(10, 4, 3, true),   // neighbour fired 10 us ago: kept
            Event::new(2000, 9, 7, true), // corner, alone: dropped
            Event::new(2500, 3, 3, true), // neighbour (4,3) fired 2490 us ago: dropped
            Event::new(3000, 8, 6, true), // (9,7) fired 1000 us ago: kept (inclusive)
        ];
        let mut out = Vec::new();
        f.filter(&ev, &mut out).unwrap();
        assert_eq!(out, vec![ev[1], ev[4]]);
        assert_eq!(f.counters(), Counters { events_in: 5, events_out: 2 });
        let mut g = BackgroundActivityFilter::new(RES, MS, true).unwrap();
        let mut mask = Vec::new();
        g.filter_mask(&[Event::new(0, 0, 0, true), Event::new(5, 0, 0, true)], &mut mask).unwrap();
        assert_eq!(mask, vec![false, true]);
    }

    #[test]
    fn stcf_needs_k_supports() {
        let mut f = StcfFilter::new(RES, MS, 2, false).unwrap();
        let ev = [Event::new(0, 2, 2, true), Event::new(1, 3, 2, true), Event::new(2, 2, 3, true)];
        let mut mask = Vec::new();
        f.filter_mask(&ev, &mut mask).unwrap();
        assert_eq!(mask, vec![false, false, true]);
        assert_eq!(StcfFilter::new(RES, MS, 9, false).unwrap_err(), FilterError::BadSupport { support: 9, max: 8 });
        assert!(StcfFilter::new(RES, MS, 9, true).is_ok());
        assert!(matches!(
            StcfFilter::new(RES, Duration::from_nanos(10), 1, true),
            Err(FilterError::DurationTooShort { .. })
        ));
    }

    #[test]
    fn refractory_thins_a_fast_pixel() {
        let mut f = RefractoryFilter::new(RES, Duration::from_micros(100)).unwrap();
        let ev: Vec<Event> = (0..10).map(|i| Event::new(i * 30, 1, 1, true)).collect();
        let mut out = Vec::new();
        f.filter(&ev, &mut out).unwrap();
        let ts: Vec<i64> = out.iter().map(|e| e.t).collect();
        assert_eq!(ts, vec![0, 120, 240]);
    }

    #[test]
    fn hot_pixels_learned_and_given() {
        // 1 ms calibration, hot above 5000 Hz = more than 5 events in 1 ms
        let rule = HotPixelRule::Calibrate { calibration: MS, max_rate_hz: 5000.0 };
        let mut f = HotPixelFilter::new(RES, rule).unwrap();
        let mut ev: Vec<Event> = (0..8).map(|i| Event::new(i * 100, 2, 2, true)).collect();
        ev.push(Event::new(500, 5, 5, true));
        ev.sort_by_key(|e| e.t);
        let mut out = Vec::new();
        f.filter(&ev, &mut out).unwrap();
        assert_eq!(out.len(), ev.len());
        assert!(f.calibrating());
        out.clear();
        f.filter(&[Event::new(1000, 2, 2, true), Event::new(1001, 5, 5, true)], &mut out).unwrap();
        assert_eq!(out, vec![Event::new(1001, 5, 5, true)]);
        assert_eq!(f.hot_pixels(), vec![(2, 2)]);
        let mut g = HotPixelFilter::new(RES, HotPixelRule::Given(vec![(1, 1)])).unwrap();
        out.clear();
        g.filter(&[Event::new(0, 1, 1, true), Event::new(0, 1, 2, true)], &mut out).unwrap();
        assert_eq!(out, vec![Event::new(0, 1, 2, true)]);
        assert_eq!(
            HotPixelFilter::new(RES, HotPixelRule::Given(vec![(10, 0)])).unwrap_err(),
            FilterError::HotPixelOutside { index: 0, x: 10, y: 0 }
        );
        assert!(matches!(
            HotPixelFilter::new(RES, HotPixelRule::Calibrate { calibration: MS, max_rate_hz: -1.0 }),
            Err(FilterError::BadRate { .. })
        ));
    }

    #[test]
    fn rejects_time_going_back_after_consuming_the_prefix() {
        let mut f = BackgroundActivityFilter::new(RES, MS, false).unwrap();
        let mut out = Vec::new();
        f.filter(&[Event::new(100, 1, 1, true)], &mut out).unwrap();
        let err = f.filter(&[Event::new(150, 1, 2, true), Event::new(90, 1, 2, true)], &mut out).unwrap_err();
        assert_eq!(err, FilterError::TimeWentBack { index: 1, prev_us: 150, t_us: 90 });
        assert_eq!(out, vec![Event::new(150, 1, 2, true)]);
        let err = f.filter(&[Event::new(149, 1, 2, true)], &mut out).unwrap_err();
        assert_eq!(err, FilterError::TimeWentBack { index: 0, prev_us: 150, t_us: 149 });
        let err = f.filter(&[Event::new(200, 10, 2, true)], &mut out).unwrap_err();
        assert!(matches!(err, FilterError::OutOfSensor { index: 0, x: 10, .. }));
        assert_eq!(out.len(), 1);
        assert_eq!(f.counters(), Counters { events_in: 2, events_out: 1 });
        // an error deep in a long batch reports its index in the batch
        let mut long: Vec<Event> = (0..10_000).map(|i| Event::new(200 + i, 3, 3, true)).collect();
        long[9_000].t = 0;
        let mut mask = Vec::new();
        let err = f.filter_mask(&long, &mut mask).unwrap_err();
        assert_eq!(err, FilterError::TimeWentBack { index: 9_000, prev_us: 200 + 8_999, t_us: 0 });
        assert_eq!(mask.len(), 9_000);
        f.reset();
        assert_eq!(f.counters(), Counters::default());
        assert!(f.filter(&[Event::new(0, 1, 1, true)], &mut out).is_ok());
        assert_eq!(
            BackgroundActivityFilter::new(Resolution::new(0, 5), MS, false).unwrap_err(),
            FilterError::EmptySensor { width: 0, height: 5 }
        );
    }
}
