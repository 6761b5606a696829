//! The whole pipeline on a recording: framing, noise removal, clustering,
//! hulls, tracking and per-event labels, with per-stage timings.

use std::time::{Duration, Instant};

use evtrack_cluster::{ClusterParams, ValidParams, select_k};
use evtrack_core::{LabelRow, ObjectState, Recording, windows};
use evtrack_denoise::{EpsRule, Fallback, PixelNeighbours, PixelReport, Space, ValidDbscanParams, WindowReport};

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
    /// Why the elbow was not used, if it was not (Debug text of the fallback).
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
    /// Whole run.
    pub total_s: f64,
}

/// The output of [`run`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Per event of the recording (input order): object id, 0 for noise,
    /// removed, or outside every window.
    pub labels: Vec<u32>,
    /// Per event: its window index; events in no window (the tail dropped by
    /// `aps-drop-tail`) get the number of windows.
    pub frames: Vec<u32>,
    /// Per window.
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

    /// One label row per event of `rec` (which must be the recording that was run).
    pub fn label_rows(&self, rec: &Recording) -> Vec<LabelRow> {
        self.label_rows_iter(rec).collect()
    }

    /// The rows of [`RunOutput::label_rows`] one at a time (for writing them without holding
    /// them all).
    pub fn label_rows_iter<'a>(&'a self, rec: &'a Recording) -> impl Iterator<Item = LabelRow> + 'a {
        rec.events().iter().zip(self.labels.iter().zip(&self.frames)).map(|(e, (&label, &frame))| LabelRow {
            t_us: e.t,
            x: e.x,
            y: e.y,
            p: e.p,
            frame,
            label,
        })
    }

    /// Every window's object states in window order (the rows of tracks.csv).
    pub fn tracks(&self) -> Vec<ObjectState> {
        self.windows.iter().flat_map(|w| w.objects.iter().cloned()).collect()
    }
}

/// A window's noise-removal outcome: per event, or per pixel of the window's pixel list.
enum Kept {
    Events(WindowReport),
    Pixels(PixelReport),
}

/// evtrack-cluster as a [`Clusterer`], timing its calls.
pub struct ClusterAdapter {
    params: ClusterParams,
    valid: ValidParams,
    window: u32,
    spent: Duration,
}

impl ClusterAdapter {
    /// Checks `params`.
    pub fn new(params: ClusterParams) -> Result<Self, TrackError> {
        let valid = params.check().map_err(|e| TrackError::Config(format!("clustering: {e}")))?;
        Ok(Self { params, valid, window: 0, spent: Duration::ZERO })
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
        let r = select_k(points, lo..=max, &self.params, seed);
        self.spent += t.elapsed();
        let sel = r.map_err(|e| self.err(e))?;
        let best = sel.scores.iter().map(|s| s.silhouette).fold(f64::NEG_INFINITY, f64::max);
        Ok(if min <= 1 && best < SINGLE_OBJECT_SILHOUETTE { 1 } else { sel.best_k })
    }
}

/// A window's eps fallback as summary.json shows it: the elbow's (`Debug` form), and `GridFloor`
/// (or `GridFloor after <the elbow's>`) when the lattice floor raised eps.
fn fallback_text(elbow: Option<&Fallback>, lattice_floor: Option<f64>) -> Option<String> {
    let f = elbow.map(|f| format!("{f:?}"));
    match (lattice_floor, f) {
        (Some(_), Some(f)) => Some(format!("GridFloor after {f}")),
        (Some(_), None) => Some("GridFloor".to_string()),
        (None, f) => f,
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
    let t_total = Instant::now();
    config.check()?;
    let mut timings = StageTimings::default();
    let res = rec.resolution();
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
    // with an elbow eps on pixels: its k, for the window's nearest-neighbour table
    let elbow_k: Option<usize> = denoiser.as_ref().and_then(|d| match d.params().eps {
        EpsRule::Elbow(ep) if d.params().space == Space::Pixels => Some(ep.k),
        _ => None,
    });
    let mut pixel_buf: Vec<[u16; 2]> = Vec::new();
    // the 12-NN table, reused window after window
    let mut near = PixelNeighbours::default();
    let mut clusterer = ClusterAdapter::new(config.cluster.clone())?;
    let mut tracker = Tracker::new(config.tracker_params(), config.seed)?;

    let n_windows = wins.len() as u32;
    let mut labels = vec![0u32; events.len()];
    let mut frames = vec![n_windows; events.len()];
    let mut summaries = Vec::with_capacity(wins.len());

    // Per sensor pixel: 1 + its index in the current window's `pixel_list`, 0 when the window
    // has not seen it (reset through `pixel_list` after each window).
    let mut seen = vec![0u32; res.pixels()];
    // Per event of the window: index of its pixel in `pixel_list`; per listed pixel: its point.
    let mut event_pixel: Vec<u32> = Vec::new();
    let mut pixel_point: Vec<u32> = Vec::new();
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut weights: Vec<f64> = Vec::new();
    let mut event_point: Vec<u32> = Vec::new();

    for (wi, w) in wins.iter().enumerate() {
        let g = wi as u32;
        let ev = &events[w.range.clone()];

        // The window's distinct active pixels (first-seen order), and each event's. Branch-free:
        // every event writes its pixel at the next free slot, which only a first sighting takes.
        let t = Instant::now();
        if pixel_buf.len() < ev.len() {
            pixel_buf.resize(ev.len(), [0, 0]);
        }
        event_pixel.clear();
        event_pixel.resize(ev.len(), 0);
        let mut np = 0usize;
        for (e, ep) in ev.iter().zip(event_pixel.iter_mut()) {
            let s = &mut seen[res.index(e.x, e.y)];
            pixel_buf[np] = [e.x, e.y];
            let fresh = *s == 0;
            np += fresh as usize;
            let v = if fresh { np as u32 } else { *s };
            *s = v;
            *ep = v - 1;
        }
        let pixel_list = &pixel_buf[..np];
        for p in pixel_list {
            seen[res.index(p[0], p[1])] = 0;
        }
        timings.framing_s += t.elapsed().as_secs_f64();

        // Noise removal.
        let t = Instant::now();
        let derr = |e: evtrack_denoise::DenoiseError| TrackError::Denoise { window: g, message: e.to_string() };
        let report = match (&denoiser, elbow_k) {
            (Some(d), Some(k)) if !ev.is_empty() => {
                // the pixels are grouped already; their k-NN serve the elbow's curve and then
                // DBSCAN's core test; events inherit their pixel's decision
                near.recompute(pixel_list, k);
                Some(Kept::Pixels(d.denoise_neighbours(&near).map_err(derr)?))
            }
            // a fixed eps on the pixels grouped above
            (Some(d), _) if !ev.is_empty() && d.params().space == Space::Pixels => {
                Some(Kept::Pixels(d.denoise_pixels(pixel_list).map_err(derr)?))
            }
            // points in (x, y, scaled t): per-event decisions
            (Some(d), _) if !ev.is_empty() => Some(Kept::Events(d.denoise_window(ev, res).map_err(derr)?)),
            _ => None,
        };
        let fallback = match &report {
            Some(Kept::Pixels(r)) => fallback_text(r.fallback(), r.lattice_floor),
            Some(Kept::Events(r)) => fallback_text(r.fallback(), r.lattice_floor),
            None => None,
        };
        timings.denoise_s += t.elapsed().as_secs_f64();

        // Active pixels of the kept events (the clustering's points, first-seen order).
        let t = Instant::now();
        points.clear();
        weights.clear();
        event_point.clear();
        pixel_point.clear();
        pixel_point.resize(pixel_list.len(), u32::MAX);
        let pixels = pixel_list.len();
        let mut kept_events = 0usize;
        match &report {
            Some(Kept::Events(r)) => {
                // per-event decisions: a pixel becomes a point at its first kept event
                for (i, &q) in event_pixel.iter().enumerate() {
                    let q = q as usize;
                    if !r.keep[i] {
                        event_point.push(u32::MAX);
                        continue;
                    }
                    kept_events += 1;
                    if pixel_point[q] == u32::MAX {
                        pixel_point[q] = points.len() as u32;
                        let [x, y] = pixel_list[q];
                        points.push([x as f64, y as f64]);
                    }
                    event_point.push(pixel_point[q]);
                }
            }
            _ => {
                // per-pixel decisions: the kept pixels in first-seen order are the points (the
                // first kept event of a kept pixel is its first event)
                let keep = |q: usize| match &report {
                    Some(Kept::Pixels(r)) => r.keep[q],
                    _ => true,
                };
                for (q, &[x, y]) in pixel_list.iter().enumerate() {
                    if keep(q) {
                        pixel_point[q] = points.len() as u32;
                        points.push([x as f64, y as f64]);
                    }
                }
                event_point.extend(event_pixel.iter().map(|&q| pixel_point[q as usize]));
                kept_events = event_point.iter().filter(|&&s| s != u32::MAX).count();
            }
        }
        if config.weight_by_events {
            weights.resize(points.len(), 0.0);
            for &s in &event_point {
                if s != u32::MAX {
                    weights[s as usize] += 1.0;
                }
            }
        }
        timings.framing_s += t.elapsed().as_secs_f64();

        // Tracker step (clustering time measured inside the adapter).
        let t = Instant::now();
        let before = clusterer.spent();
        clusterer.set_window(g);
        let input = WindowInput {
            index: g,
            t_start_us: w.t_start,
            t_end_us: w.t_end,
            points: &points,
            weights: config.weight_by_events.then_some(&weights[..]),
        };
        let out = tracker.step(&input, &mut clusterer)?;
        let step = t.elapsed();
        let clustering = clusterer.spent() - before;
        timings.clustering_s += clustering.as_secs_f64();
        timings.tracking_s += step.saturating_sub(clustering).as_secs_f64();

        // Per-event labels.
        let t = Instant::now();
        for (k, &s) in event_point.iter().enumerate() {
            let i = w.range.start + k;
            frames[i] = g;
            labels[i] = if s == u32::MAX { 0 } else { out.labels[s as usize] };
        }
        timings.labels_s += t.elapsed().as_secs_f64();

        summaries.push(WindowSummary {
            index: g,
            t_start_us: w.t_start,
            t_end_us: w.t_end,
            events: ev.len(),
            pixels,
            points: points.len(),
            events_kept: kept_events,
            eps: report.as_ref().map(|r| match r {
                Kept::Events(r) => r.eps,
                Kept::Pixels(r) => r.eps,
            }),
            eps_fallback: fallback,
            objects: out.objects,
            counts: out.counts,
            overlaps: out.overlaps,
            ended: out.ended,
        });
        progress(wi + 1, wins.len());
    }
    timings.total_s = t_total.elapsed().as_secs_f64();
    Ok(RunOutput { labels, frames, windows: summaries, timings })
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
            assert!(out.frames.iter().all(|&f| f < 26));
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
                    for ((t, l), f) in truth.iter().zip(&out.labels).zip(&out.frames) {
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
