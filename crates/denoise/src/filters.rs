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
//! - the per-event path allocates nothing and has no per-event error handling: each batch is
//!   validated in chunks of [`CHUNK`] events (still in cache when they are filtered), the state is a
//!   flat per-pixel map (the correlation filters: 32-bit times relative to a moving base, padded
//!   so that a 3 x 3 neighbourhood is three contiguous loads without edge branches) and survivors
//!   are written branch-free into the output buffer (every event is written at the end, which
//!   advances by the decision); `filter` and `filter_mask` share each filter's decision code.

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
    /// The sensor has more pixels than per-pixel maps are kept for ([`Resolution::MAX_MAP_PIXELS`]).
    #[error(
        "sensor resolution {width}x{height} has {} pixels; the filters keep a map per pixel for at most {} (4096x4096)",
        *width as usize * *height as usize,
        Resolution::MAX_MAP_PIXELS
    )]
    SensorTooLarge {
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
    if res.pixels() > Resolution::MAX_MAP_PIXELS {
        return Err(FilterError::SensorTooLarge { width: res.width, height: res.height });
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

/// Per-event decision of a simple filter (input already validated).
trait Decide {
    fn accept(&mut self, e: &Event) -> bool;
}

/// Decisions on a validated chunk: time-sorted, on the sensor, not before the previous chunk.
trait Kernel {
    /// Writes every event of `chunk` to `dst` (as long as `chunk`) with its survivors first, in
    /// order; returns their number.
    fn filter_chunk(&mut self, chunk: &[Event], dst: &mut [Event]) -> usize;
    /// Writes one flag per event of `chunk` to `mask` (as long as `chunk`); returns the survivors.
    fn mask_chunk(&mut self, chunk: &[Event], mask: &mut [bool]) -> usize;
}

/// The survivor write shared by every filter path: each event is written at the current end,
/// which advances by the decision (no branch).
#[inline(always)]
fn compact(chunk: &[Event], dst: &mut [Event], mut accept: impl FnMut(&Event) -> bool) -> usize {
    let mut w = 0usize;
    for e in chunk {
        dst[w] = *e;
        w += accept(e) as usize;
    }
    w
}

#[inline(always)]
fn flags(chunk: &[Event], mask: &mut [bool], mut accept: impl FnMut(&Event) -> bool) -> usize {
    let mut kept = 0usize;
    for (e, m) in chunk.iter().zip(mask.iter_mut()) {
        let a = accept(e);
        *m = a;
        kept += a as usize;
    }
    kept
}

macro_rules! kernel_from_decide {
    ($t:ty) => {
        impl Kernel for $t {
            fn filter_chunk(&mut self, chunk: &[Event], dst: &mut [Event]) -> usize {
                compact(chunk, dst, |e| self.accept(e))
            }
            fn mask_chunk(&mut self, chunk: &[Event], mask: &mut [bool]) -> usize {
                flags(chunk, mask, |e| self.accept(e))
            }
        }
    };
}

/// Events per validation chunk (64 KiB of events, still in L2 when filtered; measured faster than
/// 1024 or 16384 on the benchmarks).
const CHUNK: usize = 4096;

fn run_filter<K: Kernel>(k: &mut K, base: &mut Base, input: &[Event], out: &mut Vec<Event>) -> Result<(), FilterError> {
    out.reserve(input.len());
    for (ci, chunk) in input.chunks(CHUNK).enumerate() {
        let (len, err) = base.valid_prefix(chunk, base.last_t, ci * CHUNK);
        let chunk = &chunk[..len];
        if !chunk.is_empty() {
            let start = out.len();
            out.resize(start + chunk.len(), Event::default());
            let w = k.filter_chunk(chunk, &mut out[start..]);
            out.truncate(start + w);
            base.last_t = chunk[chunk.len() - 1].t;
            base.counters.events_in += chunk.len() as u64;
            base.counters.events_out += w as u64;
        }
        if let Some(e) = err {
            return Err(e);
        }
    }
    Ok(())
}

fn run_mask<K: Kernel>(k: &mut K, base: &mut Base, input: &[Event], mask: &mut Vec<bool>) -> Result<(), FilterError> {
    mask.reserve(input.len());
    for (ci, chunk) in input.chunks(CHUNK).enumerate() {
        let (len, err) = base.valid_prefix(chunk, base.last_t, ci * CHUNK);
        let chunk = &chunk[..len];
        if !chunk.is_empty() {
            let start = mask.len();
            mask.resize(start + chunk.len(), false);
            let kept = k.mask_chunk(chunk, &mut mask[start..]);
            base.last_t = chunk[chunk.len() - 1].t;
            base.counters.events_in += chunk.len() as u64;
            base.counters.events_out += kept as u64;
        }
        if let Some(e) = err {
            return Err(e);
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

/// Longest correlation window kept in the compact 32-bit map; longer ones use 64-bit times.
const NARROW_MAX_WINDOW_US: i64 = 1 << 29;
/// Largest stamp of the 32-bit map.
const STAMP_MAX: i64 = i32::MAX as i64;

/// Neighbourhood-support kernel shared by the background-activity and correlation filters.
///
/// The last event time of every pixel is kept in a map padded by one pixel on the left, top and
/// bottom and two on the right (so that each of the three rows of a 3 x 3 neighbourhood is one
/// load of 4 contiguous entries, always in bounds; the pad never fires). Times are stored relative
/// to a base, `t - base + 1` in an `i32` (0 = never fired, or so long ago that it can support no
/// later event); the base moves forward (every entry shifted, stale ones cleared) when a stamp
/// would overflow. Windows longer than [`NARROW_MAX_WINDOW_US`] keep absolute `i64` times.
#[derive(Debug, Clone)]
struct Support {
    stamps: Stamps,
    stride: usize,
    window_us: i64,
    support: u32,
    with_self: bool,
}

#[derive(Debug, Clone)]
enum Stamps {
    /// `t - base + 1`, 0 = never.
    Narrow { map: Vec<i32>, base: i64 },
    /// Absolute times, `i64::MIN` = never.
    Wide(Vec<i64>),
}

impl Support {
    fn new(res: Resolution, window_us: i64, support: u32, with_self: bool) -> Self {
        let stride = res.width as usize + 3;
        let len = stride * (res.height as usize + 2);
        let stamps = if window_us <= NARROW_MAX_WINDOW_US {
            Stamps::Narrow { map: vec![0; len], base: i64::MIN }
        } else {
            Stamps::Wide(vec![i64::MIN; len])
        };
        Self { stamps, stride, window_us, support, with_self }
    }

    fn reset(&mut self) {
        match &mut self.stamps {
            Stamps::Narrow { map, base } => {
                map.iter_mut().for_each(|v| *v = 0);
                *base = i64::MIN;
            }
            Stamps::Wide(map) => map.iter_mut().for_each(|v| *v = i64::MIN),
        }
    }

    /// Runs `narrow` on the longest prefixes of `chunk` whose stamps fit the narrow map (moving the
    /// base forward first when needed), or `wide` on the whole chunk for the wide map. `narrow`
    /// gets the prefix, its offset in `chunk`, the survivors so far, `out` and the map state; both
    /// return the survivors.
    #[inline(always)]
    fn pieces<O: ?Sized>(
        &mut self,
        chunk: &[Event],
        out: &mut O,
        mut narrow: impl FnMut(&[Event], usize, usize, &mut O, &mut [i32], i64) -> usize,
        wide: impl FnOnce(&[Event], &mut O, &mut [i64]) -> usize,
    ) -> usize {
        let window = self.window_us;
        match &mut self.stamps {
            Stamps::Wide(map) => wide(chunk, out, map),
            Stamps::Narrow { map, base } => {
                let mut kept = 0;
                let mut off = 0;
                while off < chunk.len() {
                    let rest = &chunk[off..];
                    let fits = |b: i64, t: i64| (t as i128) - (b as i128) < STAMP_MAX as i128;
                    let mut n = rest.len();
                    if !fits(*base, rest[n - 1].t) {
                        // afterwards rest[0] has stamp <= window + 1: at least one event fits
                        rebase(map, base, rest[0].t.saturating_sub(window));
                        n = rest.partition_point(|e| fits(*base, e.t));
                    }
                    kept += narrow(&rest[..n], off, kept, out, map, *base);
                    off += n;
                }
                kept
            }
        }
    }
}

/// Moves the base of a narrow map forward to `new_base` (entries older than it are cleared).
#[cold]
fn rebase(map: &mut [i32], base: &mut i64, new_base: i64) {
    let delta = (new_base as i128 - *base as i128).max(0);
    for v in map.iter_mut() {
        *v = if (*v as i128) > delta { (*v as i128 - delta) as i32 } else { 0 };
    }
    *base = new_base;
}

/// Number of supporting neighbours of the event at map index `i` (its own pixel counted when
/// `with_self`): entries `>= th`. Each row is one load of 4 entries, the 4th ignored.
#[inline(always)]
fn count_support<T: Copy + PartialOrd>(map: &[T], i: usize, s: usize, th: T, with_self: bool) -> u32 {
    let row = |a: usize| -> [T; 4] { map[a..a + 4].try_into().unwrap_or([th; 4]) };
    let (up, mid, down) = (row(i - s - 1), row(i - 1), row(i + s - 1));
    let c = |v: T| (v >= th) as u32;
    c(up[0])
        + c(up[1])
        + c(up[2])
        + c(mid[0])
        + c(mid[2])
        + c(down[0])
        + c(down[1])
        + c(down[2])
        + (with_self & (mid[1] >= th)) as u32
}

/// [`count_support`] for the 32-bit map, column by column (4 lanes: one vector compare per row).
#[inline(always)]
fn count_support_lanes(map: &[i32], i: usize, s: usize, th: i32, with_self: bool) -> u32 {
    let row = |a: usize| -> [i32; 4] { map[a..a + 4].try_into().unwrap_or([th; 4]) };
    let (u, m, d) = (row(i - s - 1), row(i - 1), row(i + s - 1));
    let mut col = [0i32; 4];
    for k in 0..4 {
        col[k] = (u[k] >= th) as i32 + (m[k] >= th) as i32 + (d[k] >= th) as i32;
    }
    let centre = (m[1] >= th) as i32 & !with_self as i32;
    (col[0] + col[1] + col[2] - centre) as u32
}

/// The narrow decision for one event: `stamp = t - base + 1`; a neighbour supports iff its
/// stamp is `>= max(stamp - window, 1)` (that is `t_n >= t - window`, and it fired).
#[inline(always)]
fn narrow_accept(map: &mut [i32], s: usize, e: &Event, base: i64, window: i32, support: u32, with_self: bool) -> bool {
    let i = (e.y as usize + 1) * s + e.x as usize + 1;
    let stamp = (e.t - base + 1) as i32;
    let th = (stamp - window).max(1);
    let n = count_support_lanes(map, i, s, th, with_self);
    map[i] = stamp;
    n >= support
}

#[inline(always)]
fn wide_accept(map: &mut [i64], s: usize, e: &Event, window: i64, support: u32, with_self: bool) -> bool {
    let i = (e.y as usize + 1) * s + e.x as usize + 1;
    let th = e.t.saturating_sub(window).max(i64::MIN + 1);
    let n = count_support(map, i, s, th, with_self);
    map[i] = e.t;
    n >= support
}

impl Kernel for Support {
    fn filter_chunk(&mut self, chunk: &[Event], dst: &mut [Event]) -> usize {
        let (s, window, support, with_self) = (self.stride, self.window_us, self.support, self.with_self);
        self.pieces(
            chunk,
            dst,
            |piece, _, w, dst, map, base| {
                compact(piece, &mut dst[w..], |e| narrow_accept(map, s, e, base, window as i32, support, with_self))
            },
            |all, dst, map| compact(all, dst, |e| wide_accept(map, s, e, window, support, with_self)),
        )
    }

    fn mask_chunk(&mut self, chunk: &[Event], mask: &mut [bool]) -> usize {
        let (s, window, support, with_self) = (self.stride, self.window_us, self.support, self.with_self);
        self.pieces(
            chunk,
            mask,
            |piece, off, _, mask, map, base| {
                flags(piece, &mut mask[off..], |e| narrow_accept(map, s, e, base, window as i32, support, with_self))
            },
            |all, mask, map| flags(all, mask, |e| wide_accept(map, s, e, window, support, with_self)),
        )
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

impl Decide for Refractory {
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

kernel_from_decide!(Refractory);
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

impl Decide for HotPixels {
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

kernel_from_decide!(HotPixels);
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

    #[test]
    fn support_at_exactly_the_window_survives_a_base_move() {
        // E lands exactly one window before B, and B is the first event whose 32-bit stamp would
        // overflow: the base moves to E's time, and E must still support B (inclusive window)
        let e_t = (1i64 << 31) - 1002;
        let ev = [Event::new(0, 1, 1, true), Event::new(e_t, 1, 1, true), Event::new(e_t + 1000, 2, 1, true)];
        let w = Duration::from_micros(1000);
        for cut in 0..=ev.len() {
            let mut f = BackgroundActivityFilter::new(RES, w, false).unwrap();
            let mut mask = Vec::new();
            f.filter_mask(&ev[..cut], &mut mask).unwrap();
            f.filter_mask(&ev[cut..], &mut mask).unwrap();
            assert_eq!(mask, vec![false, false, true], "batches cut at {cut}");
        }
        let mut f = BackgroundActivityFilter::new(RES, w, false).unwrap();
        let mut mask = Vec::new();
        f.filter_mask(&[ev[0], ev[1], Event::new(e_t + 1001, 2, 1, true)], &mut mask).unwrap();
        assert_eq!(mask, vec![false, false, false]);
    }

    /// The documented rule, naively: absolute times, `None` = never fired, 128-bit differences.
    fn naive_support(res: Resolution, ev: &[Event], window_us: i64, support: u32, with_self: bool) -> Vec<bool> {
        let (w, h) = (res.width as i32, res.height as i32);
        let mut last: Vec<Option<i64>> = vec![None; res.pixels()];
        let mut out = Vec::new();
        for e in ev {
            let mut n = 0;
            for dy in -1..=1i32 {
                for dx in -1..=1i32 {
                    let (x, y) = (e.x as i32 + dx, e.y as i32 + dy);
                    if (dx, dy) == (0, 0) && !with_self || x < 0 || y < 0 || x >= w || y >= h {
                        continue;
                    }
                    if let Some(tn) = last[(y * w + x) as usize] {
                        n += (e.t as i128 - tn as i128 <= window_us as i128) as u32;
                    }
                }
            }
            last[res.index(e.x, e.y)] = Some(e.t);
            out.push(n >= support);
        }
        out
    }

    fn stream() -> impl proptest::strategy::Strategy<Value = (i64, Vec<Event>)> {
        use proptest::prelude::*;
        let step = prop_oneof![
            6 => 0i64..40,
            2 => 0i64..3_000,
            1 => (1i64 << 28)..(1i64 << 34),
        ];
        (-(1i64 << 40)..(1i64 << 40), prop::collection::vec((step, 0u16..10, 0u16..8, any::<bool>()), 0..1500))
            .prop_map(|(t0, v)| {
                let mut t = t0;
                let ev = v
                    .into_iter()
                    .map(|(dt, x, y, p)| {
                        t += dt;
                        Event::new(t, x, y, p)
                    })
                    .collect();
                (t0, ev)
            })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(96))]

        /// The compact 32-bit map (with its base moving on long gaps) and the 64-bit map for
        /// long windows decide exactly as the documented rule, in any batching.
        #[test]
        fn support_filters_match_the_naive_rule(
            (_t0, ev) in stream(),
            wi in 0usize..7,
            small in 1i64..3_000,
            support in 1u32..5,
            with_self: bool,
            cut in 0usize..1500,
        ) {
            let window_us = [small, 1, NARROW_MAX_WINDOW_US - 1, NARROW_MAX_WINDOW_US, NARROW_MAX_WINDOW_US + 1, 1 << 31, 1 << 40][wi];
            let expected = naive_support(RES, &ev, window_us, support, with_self);
            let w = Duration::from_micros(window_us as u64);
            let mut f = StcfFilter::new(RES, w, support as usize, with_self).unwrap();
            let cut = cut.min(ev.len());
            let mut mask = Vec::new();
            f.filter_mask(&ev[..cut], &mut mask).unwrap();
            f.filter_mask(&ev[cut..], &mut mask).unwrap();
            proptest::prop_assert_eq!(&mask, &expected);
            let mut g = BackgroundActivityFilter::new(RES, w, with_self).unwrap();
            let mut out = Vec::new();
            g.filter(&ev[cut..], &mut out).unwrap_or(());
            g.reset();
            out.clear();
            g.filter(&ev, &mut out).unwrap();
            let baf = naive_support(RES, &ev, window_us, 1, with_self);
            let kept: Vec<Event> = ev.iter().zip(&baf).filter(|(_, k)| **k).map(|(e, _)| *e).collect();
            proptest::prop_assert_eq!(out, kept);
        }
    }
}
