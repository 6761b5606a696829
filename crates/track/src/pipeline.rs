//! The whole pipeline on a recording: framing, noise removal, clustering,
//! hulls, tracking and per-event labels, with per-stage timings.

use std::ops::{ControlFlow, Range};
use std::time::{Duration, Instant};

use evtrack_cluster::{ClusterParams, ValidParams, select_k_on_sample};
use evtrack_core::{LabelRow, ObjectState, Recording, Window, windows};
use evtrack_denoise::{EpsRule, Fallback, PixelKeep, PixelNeighbours, Space, ValidDbscanParams, WindowReport};

use crate::TrackError;
use crate::config::{DenoiseChoice, PipelineConfig};
use crate::tracker::{ClusterFit, Clusterer, OverlapPair, Tracker, WindowInput};

/// With automatic k and a range starting at 1: one object is chosen when no
/// k >= 2 reaches this mean silhouette.
pub const SINGLE_OBJECT_SILHOUETTE: f64 = 0.5;

/// What happened in one window.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowSummary {
    /// Window index.
    pub index: u32,
    /// Index of the window's first event in the recording: its events are
    /// `first_event..first_event + events` (the events of a window are contiguous).
    pub first_event: usize,
    /// Start (us).
    pub t_start_us: i64,
    /// End (us, exclusive).
    pub t_end_us: i64,
    /// Events in the window.
    pub events: usize,
    /// Distinct active pixels before noise removal.
    pub pixels: usize,
    /// Points (active pixels) left after noise removal.
    pub points: usize,
    /// Events left after noise removal.
    pub events_kept: usize,
    /// DBSCAN eps used (None without noise removal).
    pub eps: Option<f64>,
    /// Why the elbow's knee was not used as eps, if it was not: the fallback's short name, a colon
    /// and what happened (see `fallback_text`).
    pub eps_fallback: Option<String>,
    /// Objects' states (mode, centroid, velocity, hull), by increasing id.
    pub objects: Vec<ObjectState>,
    /// Points attributed to each object of `objects`.
    pub counts: Vec<usize>,
    /// Pairs tracked as overlapping.
    pub overlaps: Vec<OverlapPair>,
    /// Tracks that ended here.
    pub ended: Vec<u32>,
}

/// Seconds spent per stage (measured with `std::time::Instant`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    /// Cutting windows and collecting each window's active pixels.
    pub framing_s: f64,
    /// Noise removal (elbow + DBSCAN).
    pub denoise_s: f64,
    /// Clustering calls (including silhouette selection of k).
    pub clustering_s: f64,
    /// Everything else of the tracker step: hulls, overlaps, attribution, ids.
    pub tracking_s: f64,
    /// Building per-event labels from per-pixel labels.
    pub labels_s: f64,
    /// In the caller's per-window callback ([`run_with_sink`]): writing the labels out, say.
    pub sink_s: f64,
    /// Whole run.
    pub total_s: f64,
}

/// The output of [`run`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Per event of the recording (input order): object id, 0 for noise,
    /// removed, or outside every window.
    pub labels: Vec<u32>,
    /// Per window (each names its events: [`WindowSummary::first_event`],
    /// [`WindowSummary::events`]; [`RunOutput::frames`] gives each event's window).
    pub windows: Vec<WindowSummary>,
    /// Per stage.
    pub timings: StageTimings,
}

impl RunOutput {
    /// Number of events labelled.
    pub fn events(&self) -> usize {
        self.labels.len()
    }

    /// Events per second of the whole run.
    pub fn events_per_second(&self) -> f64 {
        if self.timings.total_s > 0.0 { self.labels.len() as f64 / self.timings.total_s } else { 0.0 }
    }

    /// Per event (input order): its window index; events in no window (the tail dropped by
    /// `aps-drop-tail`, say) get the number of windows. Computed from the windows' event ranges
    /// (the run does not store an array per event for it).
    pub fn frames(&self) -> Vec<u32> {
        frames_of(&self.windows, self.labels.len(), self.windows.len() as u32)
    }

    /// One label row per event of `rec` (which must be the recording that was run).
    pub fn label_rows(&self, rec: &Recording) -> Vec<LabelRow> {
        self.label_rows_iter(rec).collect()
    }

    /// The rows of [`RunOutput::label_rows`] one at a time (for writing them without holding
    /// them all).
    pub fn label_rows_iter<'a>(&'a self, rec: &'a Recording) -> impl Iterator<Item = LabelRow> + 'a {
        self.label_row_runs(rec, 0).flatten()
    }

    /// The rows of [`RunOutput::label_rows_iter`] from event `from` on (without going through
    /// the ones before), in runs: one per window and per gap between windows (for a writer:
    /// each run is a plain iterator, faster to go through than the flattened one).
    pub fn label_row_runs<'a>(
        &'a self,
        rec: &'a Recording,
        from: usize,
    ) -> impl Iterator<Item = impl Iterator<Item = LabelRow> + 'a> + 'a {
        label_row_runs(rec.events(), &self.labels, from, &self.windows, self.windows.len() as u32)
    }

    /// Every window's object states in window order (the rows of tracks.csv).
    pub fn tracks(&self) -> Vec<ObjectState> {
        self.windows.iter().flat_map(|w| w.objects.iter().cloned()).collect()
    }
}

/// A window's noise-removal outcome: per event, or per pixel of the window's pixel list.
enum Kept {
    Events(WindowReport),
    Pixels(PixelKeep),
}

/// evtrack-cluster as a [`Clusterer`], timing its calls.
pub struct ClusterAdapter {
    params: ClusterParams,
    valid: ValidParams,
    window: u32,
    spent: Duration,
    threads: usize,
}

impl ClusterAdapter {
    /// Checks `params`.
    pub fn new(params: ClusterParams) -> Result<Self, TrackError> {
        let valid = params.check().map_err(|e| TrackError::Config(format!("clustering: {e}")))?;
        Ok(Self { params, valid, window: 0, spent: Duration::ZERO, threads: 1 })
    }

    /// Lets [`Clusterer::choose_k`] share its candidates' fits and scoring among up to `threads`
    /// threads (`select_k_on_sample`; the same choice for any number).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.max(1);
        self
    }

    /// Time spent in clustering calls so far.
    pub fn spent(&self) -> Duration {
        self.spent
    }

    /// Sets the window index used in error messages.
    pub fn set_window(&mut self, w: u32) {
        self.window = w;
    }

    fn err(&self, e: impl std::fmt::Display) -> TrackError {
        TrackError::Cluster { window: self.window, message: e.to_string() }
    }
}

impl Clusterer for ClusterAdapter {
    fn fit(
        &mut self,
        points: &[[f64; 2]],
        k: usize,
        warm: Option<&[[f64; 2]]>,
        seed: u64,
    ) -> Result<ClusterFit, TrackError> {
        let t = Instant::now();
        let r = self.valid.fit(points, k, warm, seed);
        self.spent += t.elapsed();
        let c = r.map_err(|e| self.err(e))?;
        Ok(ClusterFit { labels: c.labels, centroids: c.centroids })
    }

    fn choose_k(&mut self, points: &[[f64; 2]], min: usize, max: usize, seed: u64) -> Result<usize, TrackError> {
        // select_k needs 2 <= k < number of points.
        let max = max.min(points.len().saturating_sub(1));
        let lo = min.max(2);
        if lo > max {
            return Ok(min.min(max).max(1));
        }
        let t = Instant::now();
        let r = select_k_on_sample(points, lo..=max, &self.params, seed, self.threads);
        self.spent += t.elapsed();
        let sel = r.map_err(|e| self.err(e))?;
        let best = sel.scores.iter().map(|s| s.silhouette).fold(f64::NEG_INFINITY, f64::max);
        Ok(if min <= 1 && best < SINGLE_OBJECT_SILHOUETTE { 1 } else { sel.best_k })
    }
}

/// The windows prepared ahead of the tracker when several threads run (see
/// [`run_with_sink`]).
struct Queue {
    /// The next window no thread has claimed.
    next: usize,
    /// Windows the tracker has taken (`0..taken`).
    taken: usize,
    /// Prepared windows (or their errors) the tracker has not taken yet.
    ready: std::collections::BTreeMap<usize, Result<Prepared, TrackError>>,
    /// Taken windows' buffers, for reuse.
    spare: Vec<Prepared>,
    /// The tracker stopped: claim nothing more.
    stop: bool,
    /// A worker panicked: the window it held never comes (the scope re-raises the panic).
    panicked: bool,
}

/// [`Queue`] behind a lock, with the condition variable every change of it signals.
struct Shared {
    state: std::sync::Mutex<Queue>,
    changed: std::sync::Condvar,
    /// Windows claimed at most this far past the tracker (bounds the prepared windows held).
    ahead: usize,
    /// Number of windows.
    windows: usize,
}

impl Shared {
    fn lock(&self) -> std::sync::MutexGuard<'_, Queue> {
        // a thread that panicked holding the lock panicked in this module's few lines below, which
        // do not leave the queue half-changed; the scope re-raises its panic anyway
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The next window to prepare, with a buffer for it; `None` when there is none to claim
    /// (all claimed, or the tracker stopped). With `wait`, blocks while the next window is too
    /// far ahead of the tracker; without, returns `None` then.
    fn claim(&self, wait: bool) -> Option<(usize, Prepared)> {
        let mut q = self.lock();
        loop {
            if q.stop || q.next >= self.windows {
                return None;
            }
            if q.next < q.taken + self.ahead {
                let j = q.next;
                q.next += 1;
                return Some((j, q.spare.pop().unwrap_or_default()));
            }
            if !wait {
                return None;
            }
            q = self.changed.wait(q).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Claims the next window ([`Shared::claim`]), prepares it with `prep` and hands it (or its
    /// error) to the tracker; `None` when there was none to claim, else whether it failed.
    fn prepare_next(&self, prep: &mut Preparer<'_>, wins: &[Window], wait: bool) -> Option<bool> {
        let (j, mut p) = self.claim(wait)?;
        let r = prep.prepare(&wins[j], &mut p).map(|()| p);
        let failed = r.is_err();
        self.lock().ready.insert(j, r);
        self.changed.notify_all();
        Some(failed)
    }

    /// Window `wi` if it is prepared (the tracker takes the windows in order); `Err(())` when a
    /// worker panicked, so that it may never be.
    fn take(&self, wi: usize) -> Result<Option<Result<Prepared, TrackError>>, ()> {
        let mut q = self.lock();
        let Some(r) = q.ready.remove(&wi) else {
            return if q.panicked { Err(()) } else { Ok(None) };
        };
        q.taken = wi + 1;
        drop(q);
        self.changed.notify_all();
        Ok(Some(r))
    }

    /// Blocks until window `wi` is prepared or a change may let the caller claim one (or a worker
    /// panicked).
    fn wait_for(&self, wi: usize) {
        let q = self.lock();
        let claimable = q.next < self.windows && q.next < q.taken + self.ahead;
        if !q.ready.contains_key(&wi) && !claimable && !q.panicked {
            drop(self.changed.wait(q).unwrap_or_else(|e| e.into_inner()));
        }
    }

    /// Returns a taken window's buffers for reuse.
    fn recycle(&self, p: Prepared) {
        self.lock().spare.push(p);
    }
}

/// Stops the workers when the tracker's thread leaves the scope.
struct StopOnDrop<'a>(&'a Shared);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.lock().stop = true;
        self.0.changed.notify_all();
    }
}

/// Tells the tracker's thread when a worker unwinds from a panic (it would otherwise wait for
/// that worker's window).
struct FlagPanic<'a>(&'a Shared);

impl Drop for FlagPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.lock().panicked = true;
            self.0.changed.notify_all();
        }
    }
}

/// A window's eps fallback as summary.json shows it: the elbow's (its `Display` text, which
/// starts with its short name), and when the lattice floor raised eps `grid-floor: eps raised to
/// the floor F` (with `, after <the elbow's>`).
fn fallback_text(elbow: Option<&Fallback>, lattice_floor: Option<f64>) -> Option<String> {
    match (lattice_floor, elbow) {
        (Some(floor), Some(f)) => Some(format!("grid-floor: eps raised to the floor {floor:.3}, after {f}")),
        (Some(floor), None) => Some(format!("grid-floor: eps raised to the floor {floor:.3}")),
        (None, f) => f.map(Fallback::to_string),
    }
}

/// Runs the pipeline on `rec`.
pub fn run(rec: &Recording, config: &PipelineConfig) -> Result<RunOutput, TrackError> {
    run_with_progress(rec, config, &mut |_, _| {})
}

/// [`run`], calling `progress(windows_done, windows_total)` after every window.
pub fn run_with_progress(
    rec: &Recording,
    config: &PipelineConfig,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunOutput, TrackError> {
    run_with_sink(rec, config, &mut |p| {
        progress(p.windows_done, p.windows_total);
        ControlFlow::Continue(())
    })
}

/// How far a run is, as [`run_with_sink`] tells its caller after every window.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Windows done (tracked, their events labelled).
    pub windows_done: usize,
    /// Windows in all.
    pub windows_total: usize,
    /// The labels of the events `0..labels.len()` of the recording (input order): final, as
    /// [`RunOutput::labels`] will hold them. They reach the first event of the next window (all
    /// events after the last one), so a caller can write them out while the run goes on.
    pub labels: &'a [u32],
    /// The windows done so far, in order (as [`RunOutput::windows`] will hold them).
    pub windows: &'a [WindowSummary],
}

impl Progress<'_> {
    /// The rows of the final events `from..` (events of `rec`, the recording run on), as
    /// [`RunOutput::label_rows_iter`] gives them.
    pub fn label_rows<'a>(&'a self, rec: &'a Recording, from: usize) -> impl Iterator<Item = LabelRow> + 'a {
        self.label_row_runs(rec, from).flatten()
    }

    /// The rows of [`Progress::label_rows`] in runs, as [`RunOutput::label_row_runs`] gives them.
    pub fn label_row_runs<'a>(
        &'a self,
        rec: &'a Recording,
        from: usize,
    ) -> impl Iterator<Item = impl Iterator<Item = LabelRow> + 'a> + 'a {
        label_row_runs(rec.events(), self.labels, from, self.windows, self.windows_total as u32)
    }

    /// The windows of the events `0..labels.len()`, as [`RunOutput::frames`] will give them.
    pub fn frames(&self) -> Vec<u32> {
        frames_of(self.windows, self.labels.len(), self.windows_total as u32)
    }
}

/// The runs of the events `from..n` that share a window index, in order: `(events, index)` for
/// each window of `windows` (in order, with disjoint event ranges in increasing order), `none`
/// for the events before, between and after them. The windows that end before `from` are
/// skipped by bisection, so that a progress report's rows (from the last window on) cost no walk
/// through every window before.
fn frame_runs(windows: &[WindowSummary], from: usize, n: usize, none: u32) -> Vec<(Range<usize>, u32)> {
    let windows = &windows[windows.partition_point(|w| w.first_event + w.events <= from)..];
    let mut runs = Vec::with_capacity(2 * windows.len() + 1);
    let mut at = from.min(n);
    for w in windows {
        let (start, end) = (w.first_event.clamp(at, n), (w.first_event + w.events).clamp(at, n));
        if at < start {
            runs.push((at..start, none));
        }
        if start < end {
            runs.push((start..end, w.index));
        }
        at = end;
    }
    if at < n {
        runs.push((at..n, none));
    }
    runs
}

/// Per event `0..n`: its window index ([`frame_runs`]).
fn frames_of(windows: &[WindowSummary], n: usize, none: u32) -> Vec<u32> {
    let mut out = Vec::with_capacity(n);
    for (r, f) in frame_runs(windows, 0, n, none) {
        out.resize(r.end, f);
    }
    out
}

/// The label rows of events `from..` of `labels` (the events of `events` with those indices),
/// from their labels and their windows ([`frame_runs`]), one run of rows per window (and per gap
/// between windows): a consumer that takes each run as a plain iterator over two slices formats
/// the rows faster than through one flattened iterator.
fn label_row_runs<'a>(
    events: &'a [evtrack_core::Event],
    labels: &'a [u32],
    from: usize,
    windows: &'a [WindowSummary],
    none: u32,
) -> impl Iterator<Item = impl Iterator<Item = LabelRow> + 'a> + 'a {
    // (another recording than the one run on gives as many rows as both have, not a panic)
    let n = labels.len().min(events.len());
    frame_runs(windows, from, n, none).into_iter().map(move |(r, frame)| {
        events[r.clone()].iter().zip(&labels[r]).map(move |(e, &label)| LabelRow {
            t_us: e.t,
            x: e.x,
            y: e.y,
            p: e.p,
            frame,
            label,
        })
    })
}

/// [`run`], calling `sink` after every window with the events whose labels are final so far
/// ([`Progress`]); when `sink` returns [`ControlFlow::Break`], the run stops with
/// [`TrackError::Stopped`].
///
/// With [`PipelineConfig::threads`] `T` above 1, `T - 1` worker threads prepare the windows
/// (framing and noise removal, which depend on nothing but the window) ahead of the calling
/// thread, which runs the tracker on them in window order and, whenever the window it needs is
/// not ready, prepares the next unclaimed one itself (so `T` threads in all share the work, at
/// most `2 T` windows ahead of the tracker): the output is the same for any number of threads.
/// The stage seconds of [`StageTimings`] are then summed over the threads, and may add up to
/// more than `total_s`. `sink` always runs on the calling thread.
pub fn run_with_sink(
    rec: &Recording,
    config: &PipelineConfig,
    sink: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<RunOutput, TrackError> {
    let t_total = Instant::now();
    config.check()?;
    let mut timings = StageTimings::default();
    let events = rec.events();

    let t = Instant::now();
    let wins = windows(rec, &config.window).map_err(|e| TrackError::Window(e.to_string()))?;
    timings.framing_s += t.elapsed().as_secs_f64();

    // an elbow eps takes its lattice floor from `PipelineConfig::eps_floor`
    let denoiser: Option<ValidDbscanParams> = match &config.denoise {
        DenoiseChoice::None => None,
        DenoiseChoice::Dbscan(p) => {
            let mut p = *p;
            if let EpsRule::Elbow(ep) = &mut p.eps {
                ep.lattice_floor = config.eps_floor;
            }
            Some(p.check().map_err(|e| TrackError::Config(format!("denoise: {e}")))?)
        }
    };
    let mut seq = Sequential {
        config,
        clusterer: ClusterAdapter::new(config.cluster.clone())?.with_threads(config.threads),
        tracker: Tracker::new(config.tracker_params(), config.seed)?,
        labels: vec![0u32; events.len()],
        slot_labels: Vec::new(),
        summaries: Vec::with_capacity(wins.len()),
        timings,
        res: rec.resolution(),
    };
    let threads = config.threads.max(1);
    if threads == 1 || wins.len() < 2 {
        let mut prep = Preparer::new(rec, denoiser.as_ref(), config.weight_by_events);
        let mut p = Prepared::default();
        for (wi, w) in wins.iter().enumerate() {
            prep.prepare(w, &mut p)?;
            seq.take(w, &p)?;
            seq.tell(&wins, wi, sink)?;
        }
    } else {
        let denoiser = denoiser.as_ref();
        let shared = Shared {
            state: std::sync::Mutex::new(Queue {
                next: 0,
                taken: 0,
                ready: std::collections::BTreeMap::new(),
                spare: Vec::new(),
                stop: false,
                panicked: false,
            }),
            changed: std::sync::Condvar::new(),
            ahead: 2 * threads,
            windows: wins.len(),
        };
        std::thread::scope(|s| -> Result<(), TrackError> {
            // the workers stop at the next window they would claim once the calling thread stops,
            // however it stops (an error returned below, or a panic)
            let _stop = StopOnDrop(&shared);
            for _ in 1..threads {
                let (shared, wins) = (&shared, &wins);
                s.spawn(move || {
                    let _flag = FlagPanic(shared);
                    let mut prep = Preparer::new(rec, denoiser, config.weight_by_events);
                    // (a window that failed ends the run: stop there)
                    while shared.prepare_next(&mut prep, wins, true) == Some(false) {}
                });
            }
            // the calling thread tracks the windows in order, and prepares the next unclaimed one
            // whenever the window it needs is not ready yet
            let mut prep = Preparer::new(rec, denoiser, config.weight_by_events);
            for (wi, w) in wins.iter().enumerate() {
                let p = loop {
                    match shared.take(wi) {
                        Ok(Some(r)) => break r?,
                        Ok(None) => {}
                        // (leaving the scope re-raises the worker's panic)
                        Err(()) => return Ok(()),
                    }
                    if shared.prepare_next(&mut prep, &wins, false).is_none() {
                        shared.wait_for(wi);
                    }
                };
                seq.take(w, &p)?;
                shared.recycle(p);
                seq.tell(&wins, wi, sink)?;
            }
            Ok(())
        })?;
    }
    let Sequential { labels, summaries, mut timings, .. } = seq;
    timings.total_s = t_total.elapsed().as_secs_f64();
    Ok(RunOutput { labels, windows: summaries, timings })
}

/// A window ready for the tracker: its points (active pixels) after noise removal, and for each
/// of its events its point (`u32::MAX` when removed).
#[derive(Debug, Default)]
struct Prepared {
    points: Vec<[f64; 2]>,
    /// Events per point, when centroids are weighted by them.
    weights: Vec<f64>,
    /// Mean time of each point's events, microseconds from the window's start.
    times: Vec<f64>,
    /// Time of each point's first event, microseconds from the window's start.
    arrival: Vec<f64>,
    /// Per event of the window: its slot, an index into `slot_point` (its pixel's, or with
    /// per-event decisions its point's or the removed events' slot).
    event_slot: Vec<u32>,
    /// Per slot: its point, `u32::MAX` when removed. (Labels then go slot by slot, then one
    /// gather per event: one pass over the events instead of a per-event point array first.)
    slot_point: Vec<u32>,
    /// Distinct active pixels before noise removal.
    pixels: usize,
    eps: Option<f64>,
    fallback: Option<String>,
    framing_s: f64,
    denoise_s: f64,
}

/// The distinct pixels of the events `ev` in first-seen order, into `pixels` (at least
/// `ev.len()` long; returns how many), and per event its pixel's index in them, into
/// `event_pixel` (as long as `ev`). `seen` (per sensor pixel, all zero, left so) holds 1 + a
/// pixel's index meanwhile; its entries must hold `ev.len()`. Branch-free: every event writes
/// its pixel at the next free slot, which only a first sighting takes.
fn first_seen<T: Copy + Into<u32> + TryFrom<usize> + PartialEq + Default>(
    ev: &[evtrack_core::Event],
    res: evtrack_core::Resolution,
    seen: &mut [T],
    pixels: &mut [[u16; 2]],
    event_pixel: &mut [u32],
) -> usize {
    let zero = T::default();
    debug_assert!(T::try_from(ev.len()).is_ok(), "the table's entries hold the event count");
    let mut np = 0usize;
    for (e, ep) in ev.iter().zip(event_pixel.iter_mut()) {
        let s = &mut seen[res.index(e.x, e.y)];
        pixels[np] = [e.x, e.y];
        let fresh = *s == zero;
        np += fresh as usize;
        // (np <= ev.len(), which T holds: the zero is never taken)
        let v = if fresh { T::try_from(np).unwrap_or(zero) } else { *s };
        *s = v;
        *ep = v.into().wrapping_sub(1);
    }
    for p in &pixels[..np] {
        seen[res.index(p[0], p[1])] = zero;
    }
    np
}

/// Framing and noise removal of windows, one after the other on one thread, with the scratch
/// tables they reuse.
struct Preparer<'a> {
    events: &'a [evtrack_core::Event],
    res: evtrack_core::Resolution,
    denoiser: Option<&'a ValidDbscanParams>,
    /// With an elbow eps on pixels: its k, for the window's nearest-neighbour table.
    elbow_k: Option<usize>,
    weight_by_events: bool,
    /// Per sensor pixel: 1 + its index in the current window's pixel list, 0 when the window has
    /// not seen it (reset through the list after each window): 16-bit entries for windows of
    /// fewer than 2^16 events (half the cache footprint of 32-bit ones; the framing loop's time
    /// is its accesses to this table), 32-bit ones, made at the first such window, for larger.
    seen: Vec<u16>,
    seen_wide: Vec<u32>,
    pixel_buf: Vec<[u16; 2]>,
    /// The k-NN table, reused window after window.
    near: PixelNeighbours,
    /// Per pixel of the window (first-seen order): its events' number, the sum of their times
    /// and the first time, from the window's start (reused window after window).
    pixel_times: Vec<(u32, f64, f64)>,
}

impl<'a> Preparer<'a> {
    fn new(rec: &'a Recording, denoiser: Option<&'a ValidDbscanParams>, weight_by_events: bool) -> Self {
        let elbow_k = denoiser.and_then(|d| match d.params().eps {
            EpsRule::Elbow(ep) if d.params().space == Space::Pixels => Some(ep.k),
            _ => None,
        });
        let res = rec.resolution();
        Self {
            events: rec.events(),
            res,
            denoiser,
            elbow_k,
            weight_by_events,
            seen: vec![0u16; res.pixels()],
            seen_wide: Vec::new(),
            pixel_buf: Vec::new(),
            near: PixelNeighbours::default(),
            pixel_times: Vec::new(),
        }
    }

    /// Fills `out` (cleared first, its allocations reused) for window `w`.
    fn prepare(&mut self, w: &Window, out: &mut Prepared) -> Result<(), TrackError> {
        let g = w.index as u32;
        let ev = &self.events[w.range.clone()];
        let res = self.res;
        let (pixel_buf, event_pixel) = (&mut self.pixel_buf, &mut out.event_slot);

        // The window's distinct active pixels (first-seen order), and each event's.
        let t = Instant::now();
        if pixel_buf.len() < ev.len() {
            pixel_buf.resize(ev.len(), [0, 0]);
        }
        event_pixel.clear();
        event_pixel.resize(ev.len(), 0);
        let np = if ev.len() < 1 << 16 {
            first_seen(ev, res, &mut self.seen, pixel_buf, event_pixel)
        } else {
            if self.seen_wide.is_empty() {
                self.seen_wide = vec![0; res.pixels()];
            }
            first_seen(ev, res, &mut self.seen_wide, pixel_buf, event_pixel)
        };
        let pixel_list = &pixel_buf[..np];
        out.framing_s = t.elapsed().as_secs_f64();

        // Noise removal.
        let t = Instant::now();
        let derr = |e: evtrack_denoise::DenoiseError| TrackError::Denoise { window: g, message: e.to_string() };
        let report = match (self.denoiser, self.elbow_k) {
            (Some(d), Some(k)) if !ev.is_empty() => {
                // the pixels are grouped already; their k-NN serve the elbow's curve and then
                // DBSCAN's core test; events inherit their pixel's decision
                self.near.recompute(pixel_list, k);
                Some(Kept::Pixels(d.keep_neighbours(&self.near).map_err(derr)?))
            }
            // a fixed eps on the pixels grouped above
            (Some(d), _) if !ev.is_empty() && d.params().space == Space::Pixels => {
                Some(Kept::Pixels(d.keep_pixels(pixel_list).map_err(derr)?))
            }
            // points in (x, y, scaled t): per-event decisions
            (Some(d), _) if !ev.is_empty() => Some(Kept::Events(d.denoise_window(ev, res).map_err(derr)?)),
            _ => None,
        };
        out.fallback = match &report {
            Some(Kept::Pixels(r)) => fallback_text(r.fallback(), r.lattice_floor),
            Some(Kept::Events(r)) => fallback_text(r.fallback(), r.lattice_floor),
            None => None,
        };
        out.eps = report.as_ref().map(|r| match r {
            Kept::Events(r) => r.eps,
            Kept::Pixels(r) => r.eps,
        });
        out.denoise_s = t.elapsed().as_secs_f64();

        // Active pixels of the kept events (the clustering's points, first-seen order).
        let t = Instant::now();
        let (points, event_slot, slot_point) = (&mut out.points, &mut out.event_slot, &mut out.slot_point);
        points.clear();
        out.weights.clear();
        slot_point.clear();
        slot_point.resize(pixel_list.len(), u32::MAX);
        out.pixels = pixel_list.len();
        match &report {
            Some(Kept::Events(r)) => {
                // per-event decisions: a pixel becomes a point at its first kept event (the slots
                // hold each pixel's point meanwhile); then each event's slot is its point's plus
                // one, 0 for the removed events
                for (i, q) in event_slot.iter_mut().enumerate() {
                    if !r.keep[i] {
                        *q = 0;
                        continue;
                    }
                    let pq = &mut slot_point[*q as usize];
                    if *pq == u32::MAX {
                        *pq = points.len() as u32;
                        let [x, y] = pixel_list[*q as usize];
                        points.push([x as f64, y as f64]);
                    }
                    *q = *pq + 1;
                }
                slot_point.clear();
                slot_point.push(u32::MAX);
                slot_point.extend(0..points.len() as u32);
            }
            _ => {
                // per-pixel decisions: the kept pixels in first-seen order are the points (the
                // first kept event of a kept pixel is its first event); the slots are the pixels
                // (branch-free: which pixels are kept follows no pattern; every pixel is written
                // at the next free point, which only a kept one takes)
                let keep: Option<&[bool]> = match &report {
                    Some(Kept::Pixels(r)) => Some(&r.keep),
                    _ => None,
                };
                points.resize(pixel_list.len(), [0.0; 2]);
                let mut m = 0usize;
                for (q, (&[x, y], s)) in pixel_list.iter().zip(slot_point.iter_mut()).enumerate() {
                    let kept = keep.is_none_or(|k| k[q]);
                    points[m] = [x as f64, y as f64];
                    *s = if kept { m as u32 } else { u32::MAX };
                    m += usize::from(kept);
                }
                points.truncate(m);
            }
        }
        // Per point: its kept events' number (the weights of weighted centroids), mean time and
        // first time from the window's start (the tracker's local flow), in one pass over the
        // events.
        let mut count = vec![0u32; points.len()];
        out.times.clear();
        out.times.resize(points.len(), 0.0);
        out.arrival.clear();
        out.arrival.resize(points.len(), f64::INFINITY);
        if let Some(Kept::Events(_)) = &report {
            // per-event decisions: only the kept events count
            for (e, &q) in ev.iter().zip(event_slot.iter()) {
                let s = slot_point[q as usize];
                if s != u32::MAX {
                    let t = (e.t - w.t_start) as f64;
                    out.times[s as usize] += t;
                    out.arrival[s as usize] = out.arrival[s as usize].min(t);
                    count[s as usize] += 1;
                }
            }
        } else {
            // per-pixel decisions: a pixel's events are all kept or all removed, so every pixel's
            // sums are taken (no test per event: which are kept follows no pattern), in the
            // events' order as above, and the kept pixels' become their points'
            let acc = &mut self.pixel_times;
            acc.clear();
            acc.resize(pixel_list.len(), (0, 0.0, f64::INFINITY));
            for (e, &q) in ev.iter().zip(event_slot.iter()) {
                let t = (e.t - w.t_start) as f64;
                let a = &mut acc[q as usize];
                *a = (a.0 + 1, a.1 + t, a.2.min(t));
            }
            for (&s, &(c, sum, first)) in slot_point.iter().zip(acc.iter()) {
                if s != u32::MAX {
                    (count[s as usize], out.times[s as usize], out.arrival[s as usize]) = (c, sum, first);
                }
            }
        }
        for (t, &c) in out.times.iter_mut().zip(&count) {
            if c > 0 {
                *t /= f64::from(c);
            }
        }
        if self.weight_by_events {
            out.weights.extend(count.iter().map(|&c| f64::from(c)));
        }
        out.framing_s += t.elapsed().as_secs_f64();
        Ok(())
    }
}

/// The tracker and everything that follows it, window after window in order.
struct Sequential<'a> {
    config: &'a PipelineConfig,
    clusterer: ClusterAdapter,
    tracker: Tracker,
    labels: Vec<u32>,
    /// Per slot of the window being labelled: its label, and bit 32 when its events are kept.
    slot_labels: Vec<u64>,
    summaries: Vec<WindowSummary>,
    timings: StageTimings,
    res: evtrack_core::Resolution,
}

impl Sequential<'_> {
    /// Tells `sink` that window `wi` of `wins` is done: the events before the next window's first
    /// (all after the last window) are final. Windows are in time order, their events in
    /// increasing ranges.
    fn tell(
        &mut self,
        wins: &[Window],
        wi: usize,
        sink: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
    ) -> Result<(), TrackError> {
        let upto = wins.get(wi + 1).map_or(self.labels.len(), |w| w.range.start);
        let p = Progress {
            windows_done: wi + 1,
            windows_total: wins.len(),
            labels: &self.labels[..upto],
            windows: &self.summaries,
        };
        let t = Instant::now();
        let flow = sink(&p);
        self.timings.sink_s += t.elapsed().as_secs_f64();
        match flow {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(()) => Err(TrackError::Stopped { window: wi as u32 }),
        }
    }

    /// The tracker step on prepared window `w`, its events' labels and its summary.
    fn take(&mut self, w: &Window, p: &Prepared) -> Result<(), TrackError> {
        let g = w.index as u32;
        self.timings.framing_s += p.framing_s;
        self.timings.denoise_s += p.denoise_s;

        // Tracker step (clustering time measured inside the adapter).
        let t = Instant::now();
        let before = self.clusterer.spent();
        self.clusterer.set_window(g);
        let input = WindowInput {
            index: g,
            t_start_us: w.t_start,
            t_end_us: w.t_end,
            points: &p.points,
            weights: self.config.weight_by_events.then_some(&p.weights[..]),
            times: Some(&p.times[..]),
            arrival: Some(&p.arrival[..]),
            resolution: self.res,
        };
        let out = self.tracker.step(&input, &mut self.clusterer)?;
        let step = t.elapsed();
        let clustering = self.clusterer.spent() - before;
        self.timings.clustering_s += clustering.as_secs_f64();
        self.timings.tracking_s += step.saturating_sub(clustering).as_secs_f64();

        // Per-event labels.
        let t = Instant::now();
        // (per slot its label, and 1 << 32 when kept, then one gather per event)
        let table = &mut self.slot_labels;
        table.clear();
        table.extend(
            p.slot_point.iter().map(|&s| if s == u32::MAX { 0 } else { u64::from(out.labels[s as usize]) | 1 << 32 }),
        );
        let mut kept = 0u64;
        for (l, &q) in self.labels[w.range.clone()].iter_mut().zip(&p.event_slot) {
            let v = table[q as usize];
            *l = v as u32;
            kept += v >> 32;
        }
        self.timings.labels_s += t.elapsed().as_secs_f64();

        self.summaries.push(WindowSummary {
            index: g,
            first_event: w.range.start,
            t_start_us: w.t_start,
            t_end_us: w.t_end,
            events: w.range.len(),
            pixels: p.pixels,
            points: p.points.len(),
            events_kept: kept as usize,
            eps: p.eps,
            eps_fallback: p.fallback.clone(),
            objects: out.objects,
            counts: out.counts,
            overlaps: out.overlaps,
            ended: out.ended,
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_clusters;
    use evtrack_core::{Event, Resolution};

    /// Two 12x12 squares crossing horizontally, 4 events per pixel per window,
    /// plus a few isolated noise events; 25 windows of 10 ms (APS rule).
    fn crossing_recording() -> (Recording, Vec<u32>) {
        let mut ev = Vec::new();
        let mut truth = Vec::new();
        let mut aps = Vec::new();
        for w in 0..25i64 {
            let t0 = w * 10_000;
            aps.push(t0 + 10_000);
            let a = 20 + 3 * w;
            let b = 140 - 3 * w;
            let mut frame = Vec::new();
            for (id, cx, cy) in [(1u32, a, 40i64), (2, b, 46)] {
                for dx in -6..6 {
                    for dy in -6..6 {
                        for r in 0..4 {
                            frame.push((
                                t0 + r * 2500 + (dx + 6) * 10 + dy + 6,
                                (cx + dx) as u16,
                                (cy + dy) as u16,
                                id,
                            ));
                        }
                    }
                }
            }
            for n in 0..5 {
                frame.push((t0 + n * 1999, (5 + 37 * n + w) as u16 % 160, (80 + 3 * n) as u16, 0));
            }
            frame.sort_by_key(|f| f.0);
            for (t, x, y, id) in frame {
                ev.push(Event::new(t, x, y, id % 2 == 0));
                truth.push(id);
            }
        }
        (Recording::new(Resolution::new(160, 100), ev, aps).unwrap(), truth)
    }

    /// Windows prepared by worker threads give exactly the single-threaded output (labels,
    /// frames, every window's summary) and the same progress calls, with the elbow (the
    /// default), a fixed eps, no noise removal, count windows, an automatic k (`select_k_on`'s
    /// own threads are tested in evtrack-cluster: these windows are below its `THREADS_FROM`), and
    /// noise removal in (x, y, t).
    #[test]
    fn threads_change_nothing() {
        let (rec, _) = crossing_recording();
        for extra in [
            "",
            "[denoise]\neps = 2.5",
            "[denoise]\nmethod = \"none\"",
            "window = \"count:700\"",
            "clusters = \"auto\"",
        ] {
            let mut cfg = PipelineConfig::from_toml(&format!("mode = \"hybrid\"\n{extra}")).unwrap();
            let one = run(&rec, &cfg).unwrap();
            for threads in [2, 3, 7] {
                cfg.threads = threads;
                let mut done = Vec::new();
                let many = run_with_progress(&rec, &cfg, &mut |d, n| done.push((d, n))).unwrap();
                assert_eq!((&many.labels, &many.windows), (&one.labels, &one.windows));
                let n = one.windows.len();
                assert_eq!(done, (1..=n).map(|d| (d, n)).collect::<Vec<_>>(), "progress in window order");
            }
        }
        let mut cfg = PipelineConfig {
            denoise: DenoiseChoice::Dbscan(evtrack_denoise::DbscanParams {
                space: Space::EventsXyt { px_per_us: 0.001 },
                ..Default::default()
            }),
            ..Default::default()
        };
        let one = run(&rec, &cfg).unwrap();
        cfg.threads = 2;
        let many = run(&rec, &cfg).unwrap();
        assert_eq!((&many.labels, &many.windows), (&one.labels, &one.windows));
    }

    #[test]
    fn sink_sees_final_labels_in_order_and_can_stop() {
        let (rec, _) = crossing_recording();
        for window in ["", "window = \"count:700\""] {
            let mut cfg = PipelineConfig::from_toml(&format!("mode = \"hybrid\"\n{window}")).unwrap();
            let all = run(&rec, &cfg).unwrap();
            for threads in [1, 3] {
                cfg.threads = threads;
                let mut seen: Vec<(usize, Vec<u32>, Vec<u32>)> = Vec::new();
                let out = run_with_sink(&rec, &cfg, &mut |p| {
                    seen.push((p.windows_done, p.labels.to_vec(), p.frames()));
                    ControlFlow::Continue(())
                })
                .unwrap();
                assert!((&out.labels, &out.windows) == (&all.labels, &all.windows));
                let frames_all = out.frames();
                let n = out.windows.len();
                assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), (1..=n).collect::<Vec<_>>());
                let mut before = 0;
                for (done, labels, frames) in &seen {
                    // a growing prefix, already final, reaching the next window
                    assert!(labels.len() >= before && labels.len() == frames.len());
                    assert!(labels[..] == out.labels[..labels.len()], "window {done}: labels not final");
                    assert!(frames[..] == frames_all[..frames.len()], "window {done}: frames not final");
                    if *done < n {
                        assert!(frames.iter().all(|&f| (f as usize) < *done), "window {done}");
                    }
                    before = labels.len();
                }
                assert_eq!(before, rec.events().len(), "the last call covers every event");
                // stopping after the third window
                let mut calls = 0;
                let r = run_with_sink(&rec, &cfg, &mut |p| {
                    calls += 1;
                    if p.windows_done == 3 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
                });
                assert!(matches!(r, Err(TrackError::Stopped { window: 2 })), "{r:?}");
                assert_eq!(calls, 3);
            }
        }
    }

    /// With centroids weighted by events, each point's weight is the number of kept events on
    /// its pixel, with per-pixel decisions (the elbow) and per-event ones (x, y, t); every event
    /// maps to its point's slot or to a removed one.
    #[test]
    fn prepared_weights_and_times_are_each_points_kept_events() {
        let (rec, _) = crossing_recording();
        let wins = windows(&rec, &evtrack_core::WindowRule::Aps { keep_tail: true }).unwrap();
        for space in [Space::Pixels, Space::EventsXyt { px_per_us: 0.001 }] {
            let d = evtrack_denoise::DbscanParams { space, ..Default::default() }.check().unwrap();
            let mut prep = Preparer::new(&rec, Some(&d), true);
            let mut p = Prepared::default();
            for w in wins.iter().take(4) {
                prep.prepare(w, &mut p).unwrap();
                let mut count = vec![0.0; p.points.len()];
                let mut t_sum = vec![0.0; p.points.len()];
                let mut first = vec![f64::INFINITY; p.points.len()];
                for (e, &q) in rec.events()[w.range.clone()].iter().zip(&p.event_slot) {
                    let s = p.slot_point[q as usize];
                    if s != u32::MAX {
                        assert_eq!(p.points[s as usize], [e.x as f64, e.y as f64], "{space:?}: an event on its point");
                        count[s as usize] += 1.0;
                        t_sum[s as usize] += (e.t - w.t_start) as f64;
                        first[s as usize] = first[s as usize].min((e.t - w.t_start) as f64);
                    }
                }
                assert_eq!(p.weights, count, "{space:?}, window {}", w.index);
                // each point's time: the mean of its kept events' (from the window's start)
                for ((&t, &n), &sum) in p.times.iter().zip(&count).zip(&t_sum) {
                    assert!((t - sum / n).abs() < 1e-6, "{space:?}, window {}: {t} vs {}", w.index, sum / n);
                }
                assert_eq!(p.times.len(), p.points.len());
                assert_eq!(p.arrival, first, "{space:?}, window {}: each point's first kept event", w.index);
                assert!(count.iter().all(|&c| c >= 1.0), "{space:?}: every point has a kept event");
            }
        }
    }

    /// The first-seen pixel lists with 16- and 32-bit tables agree with a map's up to 2^16 - 1
    /// events, and leave the tables zero; a prepared window with more than 2^16 distinct pixels
    /// (where the pipeline takes the 32-bit table) maps each event to its own pixel.
    #[test]
    fn first_seen_pixels_with_either_table() {
        let res = Resolution::new(346, 260);
        // more than 2^16 distinct pixels (a new pixel at 7 events in 8), and repeats
        let mut fresh = 0u64;
        let mut px_of: Vec<u64> = Vec::new();
        let ev: Vec<Event> = (0..80_000u64)
            .map(|i| {
                let q = if i % 8 == 7 {
                    px_of[(i / 2) as usize]
                } else {
                    fresh += 1;
                    fresh * 7919 % res.pixels() as u64
                };
                px_of.push(q);
                Event::new(i as i64, (q % 346) as u16, (q / 346) as u16, i % 3 == 0)
            })
            .collect();
        let naive = |ev: &[Event]| {
            let mut index = std::collections::HashMap::new();
            let mut pixels = Vec::new();
            let per_event: Vec<u32> = ev
                .iter()
                .map(|e| {
                    *index.entry((e.x, e.y)).or_insert_with(|| {
                        pixels.push([e.x, e.y]);
                        pixels.len() as u32 - 1
                    })
                })
                .collect();
            (pixels, per_event)
        };
        let (mut narrow, mut wide) = (vec![0u16; res.pixels()], vec![0u32; res.pixels()]);
        for n in [0, 1, 1000, (1 << 16) - 1] {
            let (want_px, want_ev) = naive(&ev[..n]);
            let mut px = vec![[0u16; 2]; n];
            let mut per = vec![0u32; n];
            let np = first_seen(&ev[..n], res, &mut narrow, &mut px, &mut per);
            assert_eq!((&px[..np], &per), (&want_px[..], &want_ev), "16-bit, {n} events");
            let np = first_seen(&ev[..n], res, &mut wide, &mut px, &mut per);
            assert_eq!((&px[..np], &per), (&want_px[..], &want_ev), "32-bit, {n} events");
        }
        assert!(narrow.iter().all(|&v| v == 0) && wide.iter().all(|&v| v == 0), "tables left zero");
        let rec = Recording::new(res, ev.clone(), vec![]).unwrap();
        let w = evtrack_core::Window { index: 0, t_start: 0, t_end: 80_000, range: 0..ev.len() };
        let mut prep = Preparer::new(&rec, None, false);
        let mut p = Prepared::default();
        prep.prepare(&w, &mut p).unwrap();
        let (want_px, _) = naive(&ev);
        assert!(want_px.len() > 1 << 16);
        assert_eq!(p.points.len(), want_px.len());
        for (e, &q) in ev.iter().zip(&p.event_slot) {
            assert_eq!(p.points[p.slot_point[q as usize] as usize], [e.x as f64, e.y as f64]);
        }
    }

    /// Each event's window from the windows' event ranges: events before, between and after the
    /// windows take `none`, and the runs start where asked.
    #[test]
    fn frames_come_from_the_windows_event_ranges() {
        let win = |index: u32, first_event: usize, events: usize| WindowSummary {
            index,
            first_event,
            t_start_us: 0,
            t_end_us: 0,
            events,
            pixels: 0,
            points: 0,
            events_kept: 0,
            eps: None,
            eps_fallback: None,
            objects: Vec::new(),
            counts: Vec::new(),
            overlaps: Vec::new(),
            ended: Vec::new(),
        };
        // events 0..2 in no window, 2..5 window 0, 5..5 window 1 (empty), 5..6 none, 6..8 window 2,
        // 8..10 none
        let wins = [win(0, 2, 3), win(1, 5, 0), win(2, 6, 2)];
        assert_eq!(frames_of(&wins, 10, 3), [3, 3, 0, 0, 0, 3, 2, 2, 3, 3]);
        assert_eq!(frame_runs(&wins, 4, 10, 3), [(4..5, 0), (5..6, 3), (6..8, 2), (8..10, 3)]);
        // (from the end of a window, or inside a gap: the windows before are skipped)
        assert_eq!(frame_runs(&wins, 5, 10, 3), [(5..6, 3), (6..8, 2), (8..10, 3)]);
        assert_eq!(frame_runs(&wins, 1, 10, 3)[0], (1..2, 3));
        assert_eq!(frame_runs(&wins, 9, 10, 3), [(9..10, 3)]);
        assert_eq!(frame_runs(&wins, 7, 7, 3), []);
        // a prefix of the events (as a progress report sees them)
        assert_eq!(frames_of(&wins[..2], 6, 3), [3, 3, 0, 0, 0, 3]);
        assert_eq!(frames_of(&[], 2, 0), [0, 0]);
    }

    #[test]
    fn pipeline_labels_every_event_and_keeps_ids() {
        let (rec, truth) = crossing_recording();
        for mode in ["hybrid", "regular"] {
            // Solid squares: the elbow eps (~1.5 px) is below the 2 px that MinPts 10 needs on a
            // full pixel grid, so this test gives eps.
            let cfg = PipelineConfig::from_toml(&format!("mode = \"{mode}\"\n[denoise]\neps = 2.5")).unwrap();
            let out = run(&rec, &cfg).unwrap();
            assert_eq!(out.labels.len(), rec.events().len());
            assert_eq!(out.windows.len(), 26);
            assert!(out.frames().iter().all(|&f| f < 26));
            assert!(out.windows.iter().filter(|w| w.events > 0).all(|w| w.eps.is_some()));
            // Isolated noise is removed.
            let noise_kept = truth.iter().zip(&out.labels).filter(|(t, l)| **t == 0 && **l != 0).count();
            assert!(noise_kept <= 5, "{mode}: {noise_kept} noise events kept");
            let rows = out.label_rows(&rec);
            assert_eq!(rows.len(), rec.events().len());
            assert_eq!(out.tracks().len(), out.windows.iter().map(|w| w.objects.len()).sum::<usize>());
            assert!(out.timings.total_s > 0.0 && out.events_per_second() > 0.0);
            if mode == "hybrid" {
                // The same id for each object in the first and last window.
                let major = |w: u32, id: u32| {
                    let mut n = [0usize; 4];
                    for ((t, l), f) in truth.iter().zip(&out.labels).zip(&out.frames()) {
                        if *f == w && *t == id {
                            n[*l as usize] += 1;
                        }
                    }
                    (0..4).max_by_key(|&i| n[i]).unwrap()
                };
                assert_eq!(major(0, 1), major(24, 1));
                assert_eq!(major(0, 2), major(24, 2));
                assert_ne!(major(0, 1), major(0, 2));
                assert!(out.windows.iter().any(|w| !w.overlaps.is_empty()));
            }
        }
    }

    #[test]
    fn no_denoise_auto_k_and_all_algorithms_run() {
        let (rec, _) = crossing_recording();
        for alg in ["kmeans", "minibatch", "gmm", "birch", "cure"] {
            let mut cfg = PipelineConfig::from_toml(&format!("algorithm = \"{alg}\"")).unwrap();
            cfg.denoise = DenoiseChoice::None;
            let out = run(&rec, &cfg).unwrap();
            assert!(out.labels.iter().all(|&l| l != 0), "{alg}: every pixel is clustered");
        }
        let mut cfg = PipelineConfig::from_toml("[denoise]\neps = 2.5").unwrap();
        cfg.tracker.clusters = parse_clusters("auto:1-4").unwrap();
        let out = run(&rec, &cfg).unwrap();
        assert_eq!(out.windows[0].objects.len(), 2, "two separated squares");
    }
}
