//! The per-window state machine: clustering, overlap detection, tracking.
//!
//! See the crate documentation for the rules; this module implements them on
//! plain points (one per active pixel), independent of how the window was
//! made, denoised or clustered (the clustering algorithm is a [`Clusterer`]).

use std::collections::{HashMap, HashSet};

use evtrack_core::{ObjectState, Resolution, TrackMode, hungarian};

use crate::TrackError;
use crate::geometry::{Hull, InnerRows, OuterRows, centroid, overlap_ratio};
use crate::velocity::Velocity;

mod edges;
mod flow;
mod grid;
mod split;

use edges::*;
use flow::*;
use grid::*;
use split::*;

/// Regular (each window clustered alone) or hybrid (warm starts + tracking
/// through overlaps), the paper's two approaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Approach {
    /// Every window clustered cold; ids carried from window to window by an
    /// optimal assignment of centroids; no tracking mode.
    Regular,
    /// First window cold; later ones warm from the tracks' centroids; objects
    /// whose hulls overlap are tracked by their velocity.
    #[default]
    Hybrid,
}

impl Approach {
    /// Lowercase name (`regular`, `hybrid`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Approach::Regular => "regular",
            Approach::Hybrid => "hybrid",
        }
    }
}

/// The largest k accepted, fixed or as the top of an automatic range.
///
/// The method clusters the active pixels of each window into k objects; a window with fewer tracked
/// objects than k (objects entering, or a k above the objects there are) is clustered cold with
/// k-means++ restarts, whose cost grows with k: on the simulated `hands` (2 objects, 60 frames),
/// k = 2 takes 0.15 s and k = 20 about 19 s. 64 objects is well beyond the scenes this method is
/// made for.
pub const MAX_CLUSTERS: usize = 64;

/// How many clusters each window has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClusterCount {
    /// At most `k` objects at once (ids from 1; a new object after one left or gave its slot up
    /// gets the next unused id, so ids go beyond `k`).
    Fixed(usize),
    /// Chosen per clustered window by the highest mean silhouette over `min..=max`, on the
    /// pool's body points (evtrack-cluster's `select_k_on_sample`: the candidates fitted on the
    /// silhouette's 2000-point sample); in hybrid mode `min` is raised to the tracks seen last
    /// window whose predicted hulls hold an established object's body points, and a fit that
    /// puts two such tracks' objects in one cluster is fitted again with one cluster more (up
    /// to `max`). New objects get new ids.
    Auto {
        /// Smallest k tried (>= 1; 1 means "one object" is allowed when no
        /// k >= 2 scores a positive silhouette).
        min: usize,
        /// Largest k tried.
        max: usize,
    },
}

/// The scatter test's threshold after noise removal ([`TrackerParams::min_adjacent`]).
pub const DEFAULT_MIN_ADJACENT: f64 = 0.5;

/// Default of [`TrackerParams::body_neighbours`].
pub const DEFAULT_BODY_NEIGHBOURS: u32 = 2;

/// The stray-point rule's distance after noise removal ([`TrackerParams::stray_px`]).
pub const DEFAULT_STRAY_PX: f64 = 3.0;

/// Default of [`TrackerParams::fragment_link_px`].
pub const DEFAULT_FRAGMENT_LINK_PX: u32 = 4;

/// Default of [`TrackerParams::part_min_points`].
pub const DEFAULT_PART_MIN_POINTS: u32 = 8;

/// Body points a track needs in a window to count as an established object
/// there (for the fragment rule: [`Tracker`]'s pairs of distinct objects; and
/// in its predicted hull, for automatic k's smallest k in hybrid mode).
/// Fragments of scattered noise that passed the scatter test hold a few
/// dozen; the objects of the simulated scenes hold hundreds to thousands.
const ESTABLISHED_POINTS: usize = 50;

/// The tracker's tuning. [`TrackerParams::default`] is the documented default.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerParams {
    /// Regular or hybrid.
    pub approach: Approach,
    /// Fixed k or automatic.
    pub clusters: ClusterCount,
    /// Velocity smoothing factor, weight of the newest measurement (default 0.5).
    pub velocity_alpha: f64,
    /// Half-side of the pixel footprint added around hull points (default 0.5 px).
    pub hull_buffer: f64,
    /// A pair of objects starts overlapping when the overlap ratio of their
    /// predicted hulls reaches this (default 0.05).
    pub overlap_enter: f64,
    /// An overlapping pair stops overlapping when the ratio of their predicted
    /// hulls falls to this or below (default 0.0: the predicted hulls are
    /// disjoint or only touch).
    pub overlap_exit: f64,
    /// A pair that has overlapped (been tracked) for this many windows in a row is forced back
    /// to clustering, and is not allowed to re-enter tracking until its ratio first falls to
    /// `overlap_exit` (default 30). Counted per pair: an object tracked through a chain of
    /// crossings (one pair, then another) is not forced out by the windows of the first.
    pub max_tracking_windows: u32,
    /// A cluster whose centroid lies farther than this from the predicted
    /// centroid, the predicted hull and the last-seen hull of the track the
    /// assignment would match it to is not matched: it is a new object
    /// (default 60 px; automatic k's cold fits, and fixed k in hybrid mode;
    /// with fixed k it takes the slot of the track missing longest, once that
    /// one has had no points for 2 windows, else its points stay label 0; a
    /// cluster of fewer than 16 points starts no track: crate docs, steps 4 and
    /// 5). With fixed k also the reach of a warm start (its reseeding).
    pub gate_px: f64,
    /// Automatic k: a track that gets no cluster for more than this many
    /// windows in a row ends (default 5). Fixed k: so does one whose hull is at
    /// the sensor's border (crate docs, step 5).
    pub max_missed: u32,
    /// Automatic k: a new track (after the first window with objects) is
    /// tentative until it has had points in this many windows in a row: its
    /// points are labelled 0 and it is not reported, and it ends at its first
    /// window without points; once confirmed it gets the next id (default 1:
    /// every new track is confirmed at once; 2 drops the one-window clumps
    /// that would each take an id, and costs every object that enters its
    /// first window). Whatever its value, a new track whose hull meets a
    /// confirmed track's predicted hull is tentative for at least two windows
    /// (a part the clustering cut off an object it touches). See the crate
    /// docs, step 5.
    pub confirm_windows: u32,
    /// Hybrid: a track whose two halves (two-means of its body points) move apart steadily for
    /// five clustered windows in a row is split into two tracks, the half with more points
    /// keeping the id (default true; with fixed k only while a slot is free). Two objects that
    /// touch when first seen are one linked component and so one track until then. See the
    /// crate docs, step 5.
    pub motion_split: bool,
    /// Warm-start from the predicted centroids `c + v dt` (true, default) or
    /// from the previous centroids `c` as the paper describes (false).
    pub warm_from_predicted: bool,
    /// Tracking mode: the predictions of an overlapping group are kept inside
    /// the group's observed robust extent, measured on the points within this
    /// many pixels of the members' predicted bounding boxes, and a member
    /// lagging its own lead (seen within two of these margins beyond them) is
    /// pulled forward; also the largest correction per window (default 3 px; 0
    /// turns the correction off: pure constant-velocity prediction). See the
    /// crate docs, step 2b.
    pub edge_margin_px: f64,
    /// A cluster is an object only when at least this fraction of its points
    /// has an active pixel among its 8 neighbours, or it holds 50 body points
    /// (0 turns the test off). See
    /// the crate docs, step 4. `None` (the default): [`DEFAULT_MIN_ADJACENT`]
    /// after noise removal, 0 without it (the pipeline decides; the scatter test
    /// is noise removal too).
    pub min_adjacent: Option<f64>,
    /// Touch test for entering an overlap (default 0: off): a pair may start
    /// overlapping only when, in the previous window, at least this many
    /// pixels labelled with one of the two had an 8-neighbour labelled with
    /// the other (their clusters touched). See the crate docs, step 2.
    pub entry_touch_px: u32,
    /// A point is in its object's *body* when at least this many of its 8
    /// neighbour pixels are active (default 2; 0: every point is). The
    /// clustering fit and each object's geometry (centroid, hull, edge
    /// template) use the body points only; the other points (scattered noise
    /// that denoising kept) take the label of the nearest fitted centroid.
    /// See the crate docs, step 4.
    pub body_neighbours: u32,
    /// Hybrid: clusters whose body points are linked (in the
    /// same or 8-adjacent square cells of this side, chained; so two body
    /// points at most this many pixels apart on each axis always are) are
    /// fragments of one object and merged, unless their tracks are known to
    /// be distinct objects (default 4 px; 0 turns the merging off). See the
    /// crate docs, step 4.
    pub fragment_link_px: u32,
    /// An object's centroid and hull leave out its body points in linked
    /// components (cells as for `fragment_link_px`, at least 1 px) of fewer
    /// than this many of its body points: clumps of noise that happen to
    /// have active neighbours, scattered over the sensor, would stretch the
    /// hull far beyond the object (default 8; 0: every body point counts).
    /// See the crate docs, step 4.
    pub part_min_points: u32,
    /// A point that is not a body point (see `body_neighbours`) and lies
    /// farther than this from its object's hull (clustered: the body's hull;
    /// tracked: the predicted hull) is scattered noise: label 0 (0 turns the
    /// rule off: such points take their object's id). `None` (the default):
    /// [`DEFAULT_STRAY_PX`] after noise removal, 0 without it (the pipeline
    /// decides, as for `min_adjacent`). See the crate docs, step 4.
    pub stray_px: Option<f64>,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            approach: Approach::Hybrid,
            clusters: ClusterCount::Fixed(2),
            velocity_alpha: Velocity::DEFAULT_ALPHA,
            hull_buffer: Hull::DEFAULT_BUFFER,
            overlap_enter: 0.05,
            overlap_exit: 0.0,
            max_tracking_windows: 30,
            gate_px: 60.0,
            max_missed: 5,
            confirm_windows: 1,
            motion_split: true,
            warm_from_predicted: true,
            edge_margin_px: 3.0,
            min_adjacent: None,
            entry_touch_px: 0,
            body_neighbours: DEFAULT_BODY_NEIGHBOURS,
            fragment_link_px: DEFAULT_FRAGMENT_LINK_PX,
            part_min_points: DEFAULT_PART_MIN_POINTS,
            stray_px: None,
        }
    }
}

impl ClusterCount {
    /// Checks the count: a fixed k of at least 1, an automatic range `1 <= min <= max`, and k (or
    /// the range's top) at most [`MAX_CLUSTERS`].
    pub fn check(self) -> Result<(), TrackError> {
        match self {
            ClusterCount::Fixed(0) => Err(TrackError::ZeroClusters),
            ClusterCount::Auto { min, max } if min == 0 || max < min => Err(TrackError::BadClusterRange { min, max }),
            ClusterCount::Fixed(k) | ClusterCount::Auto { max: k, .. } if k > MAX_CLUSTERS => {
                Err(TrackError::TooManyClusters { k, max: MAX_CLUSTERS })
            }
            _ => Ok(()),
        }
    }
}

impl TrackerParams {
    /// Checks the values; see [`TrackError`] for the rules.
    pub fn check(&self) -> Result<(), TrackError> {
        self.clusters.check()?;
        let unit = |name: &'static str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(TrackError::OutOfRange { name, value: v, accepted: "0..=1" })
            }
        };
        unit("velocity_alpha", self.velocity_alpha)?;
        unit("overlap_enter", self.overlap_enter)?;
        unit("overlap_exit", self.overlap_exit)?;
        if let Some(v) = self.min_adjacent {
            unit("min_adjacent", v)?;
        }
        if let Some(v) = self.stray_px
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(TrackError::OutOfRange { name: "stray_px", value: v, accepted: "a finite value >= 0" });
        }
        if self.overlap_exit > self.overlap_enter {
            return Err(TrackError::Hysteresis { enter: self.overlap_enter, exit: self.overlap_exit });
        }
        let nonneg = |name: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(TrackError::OutOfRange { name, value: v, accepted: "a finite value >= 0" })
            }
        };
        if self.confirm_windows == 0 {
            return Err(TrackError::OutOfRange { name: "confirm_windows", value: 0.0, accepted: "at least 1" });
        }
        nonneg("hull_buffer", self.hull_buffer)?;
        nonneg("gate_px", self.gate_px)?;
        nonneg("edge_margin_px", self.edge_margin_px)?;
        if self.body_neighbours > 8 {
            return Err(TrackError::OutOfRange {
                name: "body_neighbours",
                value: f64::from(self.body_neighbours),
                accepted: "0..=8 (of the 8 neighbour pixels)",
            });
        }
        Ok(())
    }
}

/// The result of clustering one set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterFit {
    /// Cluster of every point, in `0..k`.
    pub labels: Vec<usize>,
    /// Centroid of every cluster. With a warm start, cluster `i` continues
    /// warm centroid `i`.
    pub centroids: Vec<[f64; 2]>,
}

/// A clustering algorithm as the tracker sees it.
pub trait Clusterer {
    /// Clusters `points` into `k` clusters (`1 <= k <= points.len()`, points
    /// distinct), starting from `warm` (k centroids, in id order) if given.
    fn fit(
        &mut self,
        points: &[[f64; 2]],
        k: usize,
        warm: Option<&[[f64; 2]]>,
        seed: u64,
    ) -> Result<ClusterFit, TrackError>;
    /// Chooses k in `min..=max` for `points` (highest mean silhouette).
    fn choose_k(&mut self, points: &[[f64; 2]], min: usize, max: usize, seed: u64) -> Result<usize, TrackError>;
}

/// First internal id of the tentative tracks (automatic k's new tracks, crate docs step 5), above every
/// public id.
const TENTATIVE_BASE: u32 = 1 << 31;

/// One window as the tracker sees it.
#[derive(Debug, Clone, Copy)]
pub struct WindowInput<'a> {
    /// Window index (the `frame` column).
    pub index: u32,
    /// Start of the window in microseconds.
    pub t_start_us: i64,
    /// End of the window in microseconds.
    pub t_end_us: i64,
    /// The points to attribute: one per active pixel left after denoising.
    pub points: &'a [[f64; 2]],
    /// Optional weights (events per pixel) for weighted centroids.
    pub weights: Option<&'a [f64]>,
    /// Optional mean event time of each point, microseconds from the window's
    /// start: the local flow of step 3.
    pub times: Option<&'a [f64]>,
    /// Optional time of each point's first event, microseconds from the
    /// window's start: the local flow's velocity of tracked objects (step 5).
    pub arrival: Option<&'a [f64]>,
    /// The sensor's size (the pixel grid of the points; points off it have
    /// no neighbours, and its border is where objects leave the view).
    pub resolution: Resolution,
}

/// Two objects found overlapping in a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlapPair {
    /// Smaller id.
    pub a: u32,
    /// Larger id.
    pub b: u32,
    /// Overlap ratio of their predicted hulls.
    pub ratio: f64,
}

/// The tracker's output for one window.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindowOutput {
    /// Object id of every input point (0: not attributed).
    pub labels: Vec<u32>,
    /// Every live object's state, by increasing id.
    pub objects: Vec<ObjectState>,
    /// Points attributed to each object of `objects`.
    pub counts: Vec<usize>,
    /// Pairs tracked as overlapping in this window.
    pub overlaps: Vec<OverlapPair>,
    /// Ids of the tracks that ended in this window.
    pub ended: Vec<u32>,
}

#[derive(Debug, Clone)]
struct Track {
    id: u32,
    centroid: [f64; 2],
    hull: Hull,
    velocity: Velocity,
    mode: TrackMode,
    missed: u32,
    /// The edge template ([`track_edges`]) from its last clustered window,
    /// made only when that window had tracks close to meeting
    /// ([`Tracker::pairs_close`]); `None` otherwise.
    edges: Option<([f64; 4], usize)>,
    /// The hull of its last window with points (clustered, or tracked with points): a track
    /// that coasts on a wrong velocity is still matched to its object's cluster there.
    seen: Hull,
    /// Its velocity before its last clustered window's update (the same when that window did
    /// not update it): an overlap that starts in the next window takes it back (step 2).
    before: Velocity,
    /// Tracked last window in a group whose points held two or more established linked
    /// components (the objects were apart in the image): the group's overlap ends (step 2).
    apart: bool,
    /// Windows in which it had points (saturating).
    seen_windows: u32,
    /// The halves of its body points in its last clustered windows in a row, oldest first, at
    /// most [`SPLIT_WINDOWS`] (step 5's motion split).
    halves: Vec<HalvesSeen>,
    /// Its id in the outputs: the same as `id` for a confirmed track, 0 while it is tentative
    /// (crate docs step 5: automatic k's new tracks, whose internal ids lie from [`TENTATIVE_BASE`]).
    public: u32,
    /// Windows in a row with points a tentative track needs to be confirmed (crate docs step 5):
    /// `confirm_windows`, at least 2 for one started (automatic k) with its hull meeting a
    /// confirmed track's predicted hull, a part of that object the clustering cut off more likely
    /// than an object of its own (see [`TrackerParams::confirm_windows`]).
    confirm_after: u32,
}

impl Track {
    /// Its centroid and hull moved by its velocity over `dt` seconds (step 1).
    fn predicted(&self, dt: f64) -> ([f64; 2], Hull) {
        let d = self.velocity.displacement(dt);
        ([self.centroid[0] + d[0], self.centroid[1] + d[1]], self.hull.translated(d[0], d[1]))
    }
}

/// The tracker: feed it windows in time order with [`Tracker::step`].
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    tracks: Vec<Track>,
    next_id: u32,
    /// Internal id of the next tentative track, from [`TENTATIVE_BASE`].
    next_tentative: u32,
    last_t: Option<f64>,
    /// The overlapping pairs of the last window (step 2), with the windows in a row each has
    /// overlapped.
    pairs: HashMap<(u32, u32), u32>,
    /// Pairs of tracks known to be distinct objects (the fragment rule, step
    /// 4): both established, in different linked components, in some window
    /// since which both have stayed established.
    distinct: HashSet<(u32, u32)>,
    suppressed: HashSet<(u32, u32)>,
    /// Pairs whose overlap ended because their objects were seen apart (step 2): they may start
    /// again once their predicted hulls have separated, or once their clusters are in one linked
    /// component again (the objects touch).
    held: HashSet<(u32, u32)>,
    seed: u64,
    /// This window's points (kept between windows for its allocation).
    grid: PixelGrid,
    /// The previous window's points and labels.
    last_labels: LabelGrid,
}

impl Tracker {
    /// A tracker with checked parameters; `seed` seeds every clustering call
    /// (mixed with the window index).
    pub fn new(params: TrackerParams, seed: u64) -> Result<Self, TrackError> {
        params.check()?;
        Ok(Self {
            params,
            tracks: Vec::new(),
            next_id: 1,
            next_tentative: TENTATIVE_BASE,
            last_t: None,
            pairs: HashMap::new(),
            suppressed: HashSet::new(),
            held: HashSet::new(),
            distinct: HashSet::new(),
            seed,
            grid: PixelGrid::default(),
            last_labels: LabelGrid::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TrackerParams {
        &self.params
    }

    /// Ids of the live tracks (not the tentative ones, which have none yet).
    pub fn live_ids(&self) -> Vec<u32> {
        self.tracks.iter().filter(|t| t.public != 0).map(|t| t.public).collect()
    }

    /// Whether two live tracks' hull bounding boxes are closer than the
    /// distance both may cover in two windows of `dt` (plus 2 px), i.e.
    /// whether an overlap may start in the next window.
    fn pairs_close(&self, dt: f64) -> bool {
        let dt = if dt > 0.0 { dt } else { 0.0 };
        let boxes: Vec<([f64; 4], f64)> = self
            .tracks
            .iter()
            .map(|t| {
                let v = t.velocity.get();
                (t.hull.bbox(), (v[0].abs() + v[1].abs()) * dt * 2.0 + 1.0)
            })
            .collect();
        (0..boxes.len()).any(|i| {
            (i + 1..boxes.len()).any(|j| {
                let ((a, ra), (b, rb)) = (boxes[i], boxes[j]);
                let g = ra + rb;
                a[0] - g <= b[2] && b[0] - g <= a[2] && a[1] - g <= b[3] && b[1] - g <= a[3]
            })
        })
    }

    fn k_total(&self) -> Option<usize> {
        match self.params.clusters {
            ClusterCount::Fixed(k) => Some(k),
            ClusterCount::Auto { .. } => None,
        }
    }

    /// Processes one window (windows must come in time order): the steps of the crate docs, one
    /// method each, in order.
    pub fn step(&mut self, w: &WindowInput<'_>, clusterer: &mut dyn Clusterer) -> Result<WindowOutput, TrackError> {
        let pts = w.points;
        if let Some(ws) = w.weights
            && ws.len() != pts.len()
        {
            return Err(TrackError::WeightsLength { points: pts.len(), weights: ws.len() });
        }
        for ts in [w.times, w.arrival].into_iter().flatten() {
            if ts.len() != pts.len() {
                return Err(TrackError::TimesLength { points: pts.len(), times: ts.len() });
            }
        }
        let mut grid = std::mem::take(&mut self.grid);
        // (every object's hull and centroid need finite points: a cluster of NaNs has neither;
        // a NaN or infinite point is off the grid, so the search runs only when the fill found
        // points off it)
        if grid.fill(w.resolution, pts)
            && let Some(index) = pts.iter().position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            self.grid = grid;
            let [x, y] = pts[index];
            return Err(TrackError::NonFinitePoint { index, x, y });
        }
        let tc = (w.t_start_us as f64 + w.t_end_us as f64) * 0.5e-6;
        let dt = match self.last_t {
            Some(t) if !self.tracks.is_empty() => tc - t,
            _ => 0.0,
        };
        // Body points (step 4).
        let bn = self.params.body_neighbours as usize;
        let body: Vec<bool> = if bn > 0 {
            let mask = grid.neighbour_mask(bn);
            grid.at.iter().map(|&[x, y]| x != u16::MAX && grid.mask_get(&mask, x as usize, y as usize)).collect()
        } else {
            vec![true; pts.len()]
        };

        // 1. Predictions.
        let mut pred: Vec<([f64; 2], Hull)> = self.tracks.iter().map(|t| t.predicted(dt)).collect();
        // 2. Overlap groups (hybrid only), with hysteresis.
        let groups = self.overlap_groups(&mut pred, dt);
        // The local flow (the gradient of the points' event times) for the points step 3's vote
        // leaves undecided and for the tracked velocities of step 5: the per-pixel point indices
        // it reads are filled here, for this window's points, whichever times are given.
        if groups.any() && (w.times.is_some() || w.arrival.is_some()) {
            grid.fill_cells();
        }
        let fr = self.frame(w, &grid, body, dt, tc);
        // 2b. Edge measurement.
        let measured = self.measure_edges(&fr, &groups, &mut pred);
        // 3. Points of overlapping groups.
        let mut labels = vec![0u32; pts.len()];
        // every track's displacement this window (predicted, edge-corrected), for the votes of
        // steps 3 and 4
        let disp: Vec<[f64; 2]> = (0..self.tracks.len())
            .map(|i| [pred[i].0[0] - self.tracks[i].centroid[0], pred[i].0[1] - self.tracks[i].centroid[1]])
            .collect();
        let (pool, mut group_pts) = self.attribute_groups(&fr, &groups, &pred, &disp, &mut labels);
        // 4. Cluster the pool among the tracks in clustering mode.
        let mut found = Found { assigned: vec![None; self.tracks.len()], new_tracks: Vec::new() };
        if !pool.is_empty() {
            let at = Attributed { groups: &groups, pred: &pred, disp: &disp, pool: &pool };
            self.cluster_pool(&fr, clusterer, &at, &mut found, &mut group_pts, &mut labels)?;
        }
        // 5. Update the tracks.
        self.mark_apart(&fr, &groups, &group_pts);
        let mut done = self.update_tracks(&fr, &groups, &pred, &measured, &group_pts, found.assigned, &mut labels);
        self.start_tracks(&fr, &pred, found.new_tracks, &mut done, &mut labels);
        self.motion_splits(&fr, &groups, &group_pts, &mut done, &mut labels);
        // 6. End lost tracks (automatic k), and the tracks that gave their slot to a new object
        //    (fixed k); confirm tentative ones; the pairs' states for the next window.
        let ended_ids = self.end_tracks(std::mem::take(&mut done.ended));
        for t in self.tracks.iter_mut().filter(|t| t.public == 0 && t.missed == 0 && t.seen_windows >= t.confirm_after)
        {
            // A tentative track seen in its `confirm_after` windows in a row is confirmed: the
            // next id.
            t.public = self.next_id;
            self.next_id += 1;
        }
        self.release_held(&fr, &done.clustered);
        if fr.fragments {
            self.update_distinct(&fr, &groups, &group_pts, &done.clustered);
        }
        drop(fr);
        if !self.tracks.is_empty() {
            self.last_t = Some(tc);
        }
        self.keep_labels(&mut grid, &labels, pts, &done.clustered, dt);
        self.grid = grid;
        Ok(self.outputs(w.index, labels, groups.overlaps, &ended_ids, &done.counts))
    }

    /// The window's [`Frame`]: its inputs, grid and body points, and the rules that apply.
    fn frame<'f, 'w>(
        &self,
        w: &WindowInput<'w>,
        grid: &'f PixelGrid,
        body: Vec<bool>,
        dt: f64,
        tc: f64,
    ) -> Frame<'f, 'w> {
        let p = &self.params;
        let stray = p.stray_px.unwrap_or(DEFAULT_STRAY_PX);
        let fixed_k = self.k_total().is_some();
        Frame {
            w: *w,
            grid,
            body,
            dt,
            tc,
            seed: self.seed ^ (w.index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            stray,
            // After noise removal (the stray-point rule on): the reach of step 3, the edge
            // measurement's quarter step (2b) and the leaving match's swept path (step 5) apply.
            denoised: stray > 0.0,
            fixed_k,
            // Track management (the gate, leaving, the points a new track needs, the victim's
            // missing windows: crate docs, steps 4 and 5) is the hybrid's, and automatic k's;
            // regular mode with fixed k is the paper's baseline, ids carried by the optimal
            // assignment alone.
            managed: p.approach == Approach::Hybrid || !fixed_k,
            fragments: p.approach == Approach::Hybrid && p.fragment_link_px > 0,
            link: p.fragment_link_px as usize,
            has_body: p.body_neighbours > 0,
            min_part: p.part_min_points as usize,
            buffer: p.hull_buffer,
            comp: std::cell::OnceCell::new(),
        }
    }

    /// Step 2: the pairs of tracks whose predicted hulls overlap (with hysteresis, the entry
    /// touch test, the held and suppressed pairs), grouped; `self.pairs` becomes this window's.
    /// With fixed k a group of three or more is clustered instead, and a member whose overlap
    /// starts now takes back its velocity of before its last clustered window (`pred` is
    /// predicted again from it).
    fn overlap_groups(&mut self, pred: &mut [([f64; 2], Hull)], dt: f64) -> Groups {
        let n_tr = self.tracks.len();
        let fixed_k = self.k_total().is_some();
        let mut in_group = vec![false; n_tr];
        let mut overlaps = Vec::new();
        let mut new_pairs = HashMap::new();
        let mut parent: Vec<usize> = (0..n_tr).collect();
        if self.params.approach == Approach::Hybrid {
            for i in 0..n_tr {
                for j in i + 1..n_tr {
                    if fixed_k && (self.tracks[i].missed > 0 || self.tracks[j].missed > 0) {
                        // A track that got no point last window is not seen:
                        // it cannot occlude, nor pause another's clustering.
                        continue;
                    }
                    let key = pair_key(self.tracks[i].id, self.tracks[j].id);
                    let r = overlap_ratio(&pred[i].1, &pred[j].1);
                    if r <= self.params.overlap_exit {
                        self.suppressed.remove(&key);
                        self.held.remove(&key);
                    }
                    let age = self.pairs.get(&key).copied();
                    let was = age.is_some();
                    let mut over = if was { r > self.params.overlap_exit } else { r >= self.params.overlap_enter };
                    let touch = self.params.entry_touch_px as usize;
                    if over
                        && !was
                        && touch > 0
                        && self.last_labels.kept
                        && self.last_labels.touching(self.tracks[i].id, self.tracks[j].id, touch) < touch
                    {
                        // Their clusters did not touch last window: the
                        // predicted hulls meet, the objects do not yet.
                        over = false;
                    }
                    if over && was && (self.tracks[i].apart || self.tracks[j].apart) {
                        // Its objects were seen apart last window: the overlap is over, and does
                        // not start again before the predicted hulls have separated or the objects
                        // touch again (`held`, released in step 6).
                        self.held.insert(key);
                    }
                    if self.held.contains(&key) {
                        over = false;
                    }
                    let limit = self.params.max_tracking_windows;
                    if over && age.is_some_and(|a| a >= limit) {
                        self.suppressed.insert(key);
                    }
                    if self.suppressed.contains(&key) {
                        over = false;
                    }
                    if over {
                        new_pairs.insert(key, age.map_or(1, |a| a + 1));
                        overlaps.push(OverlapPair { a: key.0, b: key.1, ratio: r });
                        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                        parent[ri] = rj;
                        in_group[i] = true;
                        in_group[j] = true;
                    }
                }
            }
        }
        let root: Vec<usize> = (0..n_tr).map(|i| find(&mut parent, i)).collect();
        // Velocity prediction is for a crossing pair: a tangle of three or
        // more objects is clustered instead.
        if fixed_k && in_group.iter().filter(|&&g| g).count() > 2 {
            let mut size = vec![0usize; n_tr];
            for (&r, _) in root.iter().zip(&in_group).filter(|(_, g)| **g) {
                size[r] += 1;
            }
            for (g, &r) in in_group.iter_mut().zip(&root) {
                if *g && size[r] > 2 {
                    *g = false;
                }
            }
            let ids: Vec<u32> = (0..n_tr).filter(|&i| in_group[i]).map(|i| self.tracks[i].id).collect();
            new_pairs.retain(|(a, b), _| ids.contains(a) && ids.contains(b));
            overlaps.retain(|o| ids.contains(&o.a) && ids.contains(&o.b));
        }
        // An overlap starting this window: in the window before, the two clusters touched (their
        // predicted hulls meet now), and the cut k-means made between them moved both centroids
        // towards each other, so that window's displacement is no measurement of their motion:
        // each member clustered then takes back the velocity it had before it, and is predicted
        // again from it. With automatic k only a member whose update there reversed its velocity
        // (a negative dot product with the one before): there every member taking it back lost
        // more than it mended (crate docs, Limitations).
        for i in 0..n_tr {
            let t = &self.tracks[i];
            let starts =
                || new_pairs.keys().any(|&(a, b)| (a == t.id || b == t.id) && !self.pairs.contains_key(&(a, b)));
            let reversed = || {
                let (v, b) = (t.velocity.get(), t.before.get());
                v[0] * b[0] + v[1] * b[1] < 0.0
            };
            if in_group[i]
                && t.mode == TrackMode::Clustering
                && t.before.samples() > 0
                && starts()
                && (fixed_k || reversed())
            {
                let t = &mut self.tracks[i];
                t.velocity = t.before;
                pred[i] = t.predicted(dt);
            }
        }
        self.pairs = new_pairs;
        let ids = self.tracks.iter().map(|t| t.id).collect();
        Groups { in_group, overlaps, root, ids }
    }

    /// Step 2b, edge measurement: grouped predictions that stick out of the group's observed
    /// robust extent are moved back inside it (`pred`); per track, the axes measured so.
    fn measure_edges(&self, fr: &Frame<'_, '_>, groups: &Groups, pred: &mut [([f64; 2], Hull)]) -> Vec<[bool; 2]> {
        let n_tr = self.tracks.len();
        let mut measured = vec![[false; 2]; n_tr];
        if self.params.edge_margin_px <= 0.0 || !groups.any() {
            return measured;
        }
        let in_group = &groups.in_group;
        let mut by_root: Vec<(usize, Vec<usize>)> = Vec::new();
        for i in (0..n_tr).filter(|&i| in_group[i]) {
            let r = groups.root[i];
            match by_root.iter_mut().find(|(gr, _)| *gr == r) {
                Some((_, m)) => m.push(i),
                None => by_root.push((r, vec![i])),
            }
        }
        for (_, members) in &by_root {
            let tpl: Vec<Option<([f64; 4], usize)>> = members.iter().map(|&i| self.tracks[i].edges).collect();
            // (members without a template are not measured, the others of their group are:
            // edge_shifts)
            if tpl.iter().all(|t| t.is_none()) {
                continue;
            }
            let tpl_n: Vec<usize> = tpl.iter().map(|t| t.map_or(0, |t| t.1)).collect();
            let tpl: Vec<Option<[f64; 4]>> = tpl.iter().map(|t| t.map(|t| t.0)).collect();
            // Plausible motion only: a member predicted to move more than
            // MAX_STEP (without noise removal MAX_STEP_NOISY) of its own size per window is
            // following clusters that jumped between objects, not an object.
            let most = if fr.denoised { MAX_STEP } else { MAX_STEP_NOISY };
            let plausible = members.iter().zip(&tpl).all(|(&i, t)| {
                let d = self.tracks[i].velocity.displacement(fr.dt);
                // (without a template, its predicted hull's box)
                let size = t.unwrap_or_else(|| pred[i].1.bbox());
                d[0].abs() <= most * (size[2] - size[0]) && d[1].abs() <= most * (size[3] - size[1])
            });
            if !plausible {
                continue;
            }
            let margin = self.params.edge_margin_px;
            let steps: Vec<[f64; 2]> = members.iter().map(|&i| self.tracks[i].velocity.displacement(fr.dt)).collect();
            let foreign: Vec<[f64; 4]> = (0..n_tr)
                .filter(|i| !members.contains(i))
                .map(|i| {
                    let b = pred[i].1.bbox();
                    [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin]
                })
                .collect();
            let group = EdgeGroup { pred: &*pred, members, tpl: &tpl, tpl_n: &tpl_n, steps: &steps, foreign: &foreign };
            let shifts = edge_shifts(&group, fr.w.points, fr.w.resolution, margin);
            for (&i, (s, m)) in members.iter().zip(shifts) {
                measured[i] = m;
                if s != [0.0, 0.0] {
                    let (c, h) = &pred[i];
                    pred[i] = ([c[0] + s[0], c[1] + s[1]], h.translated(s[0], s[1]));
                }
            }
        }
        measured
    }

    /// Step 3: the points of overlapping groups go to the nearest predicted hull, ties by the
    /// nearest predicted centroid, then the motion-compensated previous labels and the local
    /// flow (labelled in `labels`); the others go to the clustering pool. Returns the pool and
    /// each track's points (empty for the tracks not grouped).
    fn attribute_groups(
        &mut self,
        fr: &Frame<'_, '_>,
        groups: &Groups,
        pred: &[([f64; 2], Hull)],
        disp: &[[f64; 2]],
        labels: &mut [u32],
    ) -> (Vec<usize>, Vec<Vec<usize>>) {
        let (pts, grid, body, w) = (fr.w.points, fr.grid, &fr.body, &fr.w);
        let n_tr = self.tracks.len();
        let mut pool: Vec<usize> = Vec::with_capacity(pts.len());
        let mut group_pts: Vec<Vec<usize>> = vec![Vec::new(); n_tr];
        if !groups.any() {
            pool.extend(0..pts.len());
            return (pool, group_pts);
        }
        let (in_group, roots) = (&groups.in_group, &groups.root);
        let steps: Vec<[VoteStep; 2]> = disp.iter().map(|d| [VoteStep::of(d[0]), VoteStep::of(d[1])]).collect();
        let boxes: Vec<[f64; 4]> = pred.iter().map(|(_, h)| h.bbox()).collect();
        let inner: Vec<InnerRows> = pred.iter().map(|(_, h)| h.inner_rows()).collect();
        let outer: Vec<OuterRows> = pred.iter().map(|(_, h)| h.outer_rows()).collect();
        // The grouped track of every point (u32::MAX: the pool; BEYOND_REACH: none), then the
        // members sized up front.
        let mut owner = vec![u32::MAX; pts.len()];
        // the previous window's pixels of each grouped track, for the votes
        let vote_bits: Vec<Option<LabelBits>> = (0..n_tr)
            .map(|j| (in_group[j] && self.last_labels.kept).then(|| self.last_labels.label_bits(self.tracks[j].id)))
            .collect();
        // A point farther than half of gate_px from the predicted hull of the grouped track
        // it is nearest to is no tracked object's (crate docs, step 3): label 0, not the
        // track's point, nor the pool's. Not without noise removal (the stray-point rule
        // off): there every point is some object's.
        let reach = if fr.denoised { 0.5 * self.params.gate_px } else { 0.0 };
        // (the previous window's pixels of free tracks, read when a pool point's vote needs them)
        let mut free_bits: Vec<Option<LabelBits>> = vec![None; n_tr];
        let vel: Vec<[f64; 2]> = self.tracks.iter().map(|t| t.velocity.get()).collect();
        let flow_pick = |pi: usize, t: usize, grid: &PixelGrid| -> Option<usize> {
            let g = local_time_gradient(grid, w.times?, pi, f64::NEG_INFINITY)?;
            let members = (0..n_tr).filter(|&j| in_group[j] && roots[j] == roots[t]);
            flow_choice(g, members.map(|j| (j, vel[j])))
        };
        for (pi, &p) in pts.iter().enumerate() {
            let mut t = nearest_track(pred, &boxes, &inner, &outer, p);
            let t_near = t;
            let mut decided = false;
            // Whether track j's previous pixels `b` hold p moved back by j's displacement (p on
            // its own pixel, a whole number: p - d found through the vote steps).
            let at = grid.at[pi];
            let whole = at[0] != u16::MAX && f64::from(at[0]) == p[0] && f64::from(at[1]) == p[1];
            let holds = |b: &LabelBits, j: usize| {
                if whole { b.has_moved(p, at, &steps[j]) } else { b.has_at([p[0] - disp[j][0], p[1] - disp[j][1]]) }
            };
            if in_group[t] && self.last_labels.kept {
                // Motion-compensated previous labels: a grouped track
                // votes when the previous window's label at p - d (its
                // displacement) is its own id; a single vote decides.
                let voters = (0..n_tr).filter(|&j| {
                    in_group[j] && roots[j] == roots[t] && vote_bits[j].as_ref().is_some_and(|b| holds(b, j))
                });
                if let Some(j) = sole(voters) {
                    t = j;
                    decided = true;
                }
            }
            // Local flow: where no single vote decides, the member whose velocity moves the
            // edge through p as its events' times say.
            if !decided
                && in_group[t_near]
                && let Some(j) = flow_pick(pi, t_near, grid)
            {
                t = j;
            }
            // A point nearest a free track's hull that exactly one grouped track's previous
            // pixels (moved by its displacement) hold, and that free track's do not, within
            // reach of the grouped track's predicted hull, stays that grouped object's (its
            // predicted hull lagging its object on one side left a strip of it nearer another
            // object's hull).
            if fr.denoised && !in_group[t] && self.last_labels.kept {
                let voter = sole((0..n_tr).filter(|&j| vote_bits[j].as_ref().is_some_and(|b| holds(b, j))));
                if let Some(j) = voter.filter(|&j| pred[j].1.within(p, 0.5 * self.params.gate_px)) {
                    let own = free_bits[t].get_or_insert_with(|| self.last_labels.label_bits(self.tracks[t].id));
                    if !holds(own, t) {
                        t = j;
                    }
                }
            }
            if in_group[t] && reach > 0.0 && !inner[t].contains(p) && !pred[t].1.within(p, reach) {
                owner[pi] = BEYOND_REACH;
            } else if in_group[t] {
                if body[pi] || stray_near(&pred[t].1, p, fr.stray) {
                    labels[pi] = self.tracks[t].id;
                }
                owner[pi] = t as u32;
            }
        }
        let mut sizes = vec![0usize; n_tr];
        for &t in owner.iter().filter(|&&t| (t as usize) < n_tr) {
            sizes[t as usize] += 1;
        }
        for (g, &n) in group_pts.iter_mut().zip(&sizes) {
            g.reserve_exact(n);
        }
        for (pi, &t) in owner.iter().enumerate() {
            match group_pts.get_mut(t as usize) {
                Some(g) => g.push(pi),
                None if t == BEYOND_REACH => {}
                None => pool.push(pi),
            }
        }
        (pool, group_pts)
    }

    /// Step 4: clusters the pool (at least one point) among the tracks in clustering mode (the
    /// number of clusters: the free tracks' slots with fixed k, else the silhouette's choice),
    /// matches the clusters to those tracks (`found.assigned`; the others are new objects,
    /// `found.new_tracks`), and applies the fragment, entering-part and part rules (a cluster's
    /// part that is a grouped object's goes to its points, `group_pts`, and is labelled).
    fn cluster_pool(
        &mut self,
        fr: &Frame<'_, '_>,
        clusterer: &mut dyn Clusterer,
        at: &Attributed<'_>,
        found: &mut Found,
        group_pts: &mut [Vec<usize>],
        labels: &mut [u32],
    ) -> Result<(), TrackError> {
        let (pts, body, pool, pred, disp) = (fr.w.points, &fr.body, at.pool, at.pred, at.disp);
        let n_tr = self.tracks.len();
        let in_group = &at.groups.in_group;
        let free: Vec<usize> = (0..n_tr).filter(|&i| !in_group[i]).collect();
        let n_grouped = n_tr - free.len();
        let pool_pts: Vec<[f64; 2]> = pool.iter().map(|&i| pts[i]).collect();
        // (automatic k, hybrid: the free tracks that hold an established object's body points
        // in their predicted hulls, and the largest k tried)
        let mut supported: Vec<usize> = Vec::new();
        let mut k_max = 0;
        let k_want = match self.params.clusters {
            ClusterCount::Fixed(k) => k.saturating_sub(n_grouped),
            ClusterCount::Auto { min, max } => {
                let max = max.min(pool_pts.len());
                k_max = max;
                if max <= 1 {
                    max
                } else {
                    // (hybrid: not fewer clusters than the tracks seen last window whose
                    // predicted hulls hold an established object's body points now: two
                    // objects that meet are still two, and tracking takes over once their
                    // hulls overlap)
                    if self.params.approach == Approach::Hybrid {
                        supported.extend(free.iter().copied().filter(|&f| {
                            self.tracks[f].missed == 0
                                && pool
                                    .iter()
                                    .filter(|&&i| body[i] && pred[f].1.within(pts[i], 0.0))
                                    .take(ESTABLISHED_POINTS)
                                    .count()
                                    >= ESTABLISHED_POINTS
                        }));
                    }
                    let min = min.max(supported.len()).min(max);
                    // (on the body points, as the fit: scattered noise is no object's; every
                    // point is body with body_neighbours = 0)
                    let body_pts: Vec<[f64; 2]> = pool.iter().filter(|&&i| body[i]).map(|&i| pts[i]).collect();
                    if body_pts.len() > max {
                        clusterer.choose_k(&body_pts, min, max, fr.seed)?
                    } else {
                        clusterer.choose_k(&pool_pts, min, max, fr.seed)?
                    }
                }
            }
        };
        let mut k = k_want.min(pool_pts.len());
        if k == 0 {
            return Ok(());
        }
        let hybrid = self.params.approach == Approach::Hybrid;
        let mut warm_ok = hybrid && k == free.len() && !free.is_empty();
        let warm: Option<Vec<[f64; 2]>> = warm_ok.then(|| {
            let w: Vec<[f64; 2]> = free
                .iter()
                .map(|&i| if self.params.warm_from_predicted { pred[i].0 } else { self.tracks[i].centroid })
                .collect();
            if fr.fixed_k { reseed_unsupported(&pool_pts, w, self.params.gate_px) } else { w }
        });
        // The fit sees the body points only (when there are at least
        // k); the others take the nearest fitted centroid's cluster.
        let mut body_pool: Vec<usize> = Vec::new();
        if fr.has_body {
            body_pool.reserve_exact(pool.len());
            body_pool.extend((0..pool.len()).filter(|&j| body[pool[j]]));
        }
        let use_body = body_pool.len() >= k && body_pool.len() < pool.len();
        let fit_pts: Vec<[f64; 2]> =
            if use_body { body_pool.iter().map(|&j| pool_pts[j]).collect() } else { pool_pts.clone() };
        let mut fit = clusterer.fit(&fit_pts, k, warm.as_deref(), fr.seed)?;
        // (automatic k: two supported tracks whose predicted hulls' points fell mostly in
        // one cluster are two objects the fit merged, k too small for what is in view:
        // fitted again, cold, with one cluster more; crowd with automatic k, an ellipse
        // entering while the silhouette kept k at the tracks' number: the warm fit gave it
        // the cluster of the disc, which shared a hand's)
        if supported.len() >= 2 && k < k_max && k < fit_pts.len() && fit.labels.len() == fit_pts.len() {
            let majority = |f: usize| {
                let mut n = vec![0usize; k];
                for (p, &l) in fit_pts.iter().zip(&fit.labels) {
                    if l < k && pred[f].1.within(*p, 0.0) {
                        n[l] += 1;
                    }
                }
                (0..k).max_by_key(|&l| n[l])
            };
            let major: Vec<Option<usize>> = supported.iter().map(|&f| majority(f)).collect();
            // (each of the two holding an established object's points of the cluster that
            // the other's hull does not hold: a track whose prediction slid onto another
            // object shares its points, it does not tell of a merge)
            let own = |l: usize, a: usize, b: usize| {
                fit_pts
                    .iter()
                    .zip(&fit.labels)
                    .filter(|&(p, &m)| m == l && pred[a].1.within(*p, 0.0) && !pred[b].1.within(*p, 0.0))
                    .take(ESTABLISHED_POINTS)
                    .count()
                    >= ESTABLISHED_POINTS
            };
            let merged = (0..supported.len()).any(|a| {
                (a + 1..supported.len()).any(|b| match (major[a], major[b]) {
                    (Some(la), Some(lb)) if la == lb => {
                        let (fa, fb) = (supported[a], supported[b]);
                        own(la, fa, fb) && own(la, fb, fa)
                    }
                    _ => false,
                })
            });
            if merged {
                k += 1;
                warm_ok = false;
                fit = clusterer.fit(&fit_pts, k, None, fr.seed)?;
            }
        }
        if fit.labels.len() != fit_pts.len() || fit.centroids.len() != k || fit.labels.iter().any(|&l| l >= k) {
            return Err(TrackError::BadClustering { points: fit_pts.len(), k });
        }
        // The cluster of every pool point, then the members (in pool order) sized up front.
        let nearest_labels: Vec<usize>;
        let pool_labels: &[usize] = if use_body {
            // body_pool is in pool order: fit label f of body point f.
            let mut f = 0;
            nearest_labels = pool
                .iter()
                .enumerate()
                .map(|(j, &pi)| {
                    if body[pi] {
                        f += 1;
                        fit.labels[f - 1]
                    } else {
                        let p = pool_pts[j];
                        (0..k).min_by(|&a, &b| d2(p, fit.centroids[a]).total_cmp(&d2(p, fit.centroids[b]))).unwrap_or(0)
                    }
                })
                .collect();
            &nearest_labels
        } else {
            &fit.labels
        };
        let mut sizes = vec![0usize; k];
        for &l in pool_labels {
            sizes[l] += 1;
        }
        let mut members: Vec<Vec<usize>> = sizes.iter().map(|&n| Vec::with_capacity(n)).collect();
        for (&pi, &l) in pool.iter().zip(pool_labels) {
            members[l].push(pi);
        }
        // Scattered clusters (noise the denoiser left) are not objects:
        // their points stay unattributed and no track takes them. A cluster that holds
        // ESTABLISHED_POINTS body points (with body_neighbours above 0) is an object's,
        // however many scattered points took its centroid as the nearest (the fit saw its body
        // points only).
        let min_adjacent = self.params.min_adjacent.unwrap_or(DEFAULT_MIN_ADJACENT);
        let bodied = |m: &[usize]| {
            fr.has_body && m.iter().filter(|&&i| body[i]).take(ESTABLISHED_POINTS).count() >= ESTABLISHED_POINTS
        };
        let mut objects: Vec<usize> = (0..k)
            .filter(|&c| {
                let m = &members[c];
                !m.is_empty()
                    && (m.len() < ADJACENT_MIN_POINTS
                        || min_adjacent <= 0.0
                        || bodied(m)
                        || fr.grid.adjacent_fraction(pts, m) >= min_adjacent)
            })
            .collect();
        let mut cent = fit.centroids.clone();
        let matching = Matching { free: &free, pred, warm_ok };
        let mut mapping = self.match_clusters(fr, &matching, &objects, &cent)?;
        if fr.fragments && objects.len() > 1 {
            let mut clusters = Clusters { objects: &objects, members: &mut members, cent: &cent, mapping: &mapping };
            if self.regroup_fragments(fr, &free, disp, &mut clusters) {
                objects.retain(|&c| !members[c].is_empty());
                for &c in &objects {
                    let b: Vec<[f64; 2]> = fr.body_of(&members[c]).iter().map(|&i| pts[i]).collect();
                    if let Some(m) = centroid(&b, None) {
                        cent[c] = m;
                    }
                }
                mapping = self.match_clusters(fr, &matching, &objects, &cent)?;
            }
        }
        // Entering objects: a linked component of a cluster other than its main one, of at
        // least NEW_TRACK_MIN_POINTS body points, that touches the sensor's border and lies
        // farther than half of gate_px from the predicted hull of the cluster's track is an
        // object entering beside that one (k-means gave its first points, a strip along the
        // border, to the nearest object's cluster): it is a new cluster, which step 5 gives
        // a new track or, with fixed k and no slot to free, leaves unattributed (crate
        // docs, step 4).
        // (per entry of `free`, the entering part it takes)
        let mut part_of: Vec<Option<Vec<usize>>> = vec![None; free.len()];
        if fr.fragments && fr.managed {
            let comp = fr.comp();
            let reach = 0.5 * self.params.gate_px;
            // (the tracks no cluster continues, for the parts at their predicted hulls)
            let mut unclaimed: Vec<usize> = (0..free.len()).filter(|f| !mapping.contains(&Some(*f))).collect();
            for (&c, slot) in objects.iter().zip(&mapping) {
                let hull = slot.map(|f| &pred[free[f]].1);
                for part in entering_parts(comp, &members[c], pts, fr.w.resolution, hull, reach) {
                    let (split, rest): (Vec<usize>, Vec<usize>) = members[c].iter().partition(|&&i| comp[i] == part);
                    members[c] = rest;
                    // A part within reach of the predicted hull of a track that no
                    // cluster continues is that track's object (a leaving object's last
                    // part in view, which the fit gave to another's cluster), the nearest
                    // such track's; otherwise a new object.
                    let at = centroid(&fr.body_of(&split).iter().map(|&i| pts[i]).collect::<Vec<_>>(), None);
                    let owner = at.and_then(|at| {
                        unclaimed
                            .iter()
                            .map(|&f| (pred[free[f]].1.distance(at), f))
                            .filter(|e| e.0 <= reach)
                            .min_by(|a, b| a.0.total_cmp(&b.0))
                    });
                    match owner {
                        Some((_, f)) => {
                            unclaimed.retain(|&u| u != f);
                            part_of[f] = Some(split);
                        }
                        None => found.new_tracks.push(split),
                    }
                }
            }
        }
        // Parts of a tracked object: the points of a cluster in a linked component that
        // holds more of a grouped track's body points (step 3) than of the cluster's, other
        // than the main component of a cluster that continues a track (an unmatched
        // cluster lying mostly in it: all its points), are that object's part: that
        // track's points.
        if fr.denoised && fr.fragments && fr.managed && at.groups.any() {
            let comp = fr.comp();
            let grouped: Vec<(usize, Vec<(u32, usize)>)> = (0..n_tr)
                .filter(|&t| in_group[t])
                .map(|t| (t, component_counts(comp, group_pts[t].iter().copied())))
                .collect();
            let holder = |c: u32, m: usize| {
                grouped
                    .iter()
                    .filter_map(|(t, e)| e.iter().find(|x| x.0 == c).map(|x| (x.1, *t)))
                    .max()
                    .filter(|x| x.0 > m)
                    .map(|x| x.1)
            };
            for r in 0..objects.len() {
                let mem = &members[objects[r]];
                let counts = component_counts(comp, mem.iter().copied());
                let main = dominant_of(&counts);
                let n_body = counts.iter().map(|e| e.1).sum::<usize>();
                let mut take: Vec<(u32, usize)> = Vec::new();
                for &(c, m) in &counts {
                    if Some(c) == main && (mapping[r].is_some() || 2 * m < n_body) {
                        continue;
                    }
                    if let Some(t) = holder(c, m) {
                        take.push((c, t));
                    }
                }
                if take.is_empty() {
                    continue;
                }
                let whole = mapping[r].is_none() && take.iter().any(|e| Some(e.0) == main);
                let (moved, kept): (Vec<usize>, Vec<usize>) = std::mem::take(&mut members[objects[r]])
                    .into_iter()
                    .partition(|&i| whole || take.iter().any(|e| e.0 == comp[i]));
                members[objects[r]] = kept;
                for i in moved {
                    let t = take.iter().find(|e| e.0 == comp[i]).map_or(take[0].1, |e| e.1);
                    if body[i] || stray_near(&pred[t].1, pts[i], fr.stray) {
                        labels[i] = self.tracks[t].id;
                    }
                    group_pts[t].push(i);
                }
            }
            for g in group_pts.iter_mut() {
                g.sort_unstable();
            }
        }
        // Parts inside a prediction: an unmatched cluster with INSIDE_SHARE of its body
        // points inside the predicted hull of a track that took another cluster is a part
        // of that object, and starts no track; its points stay unattributed (crate docs,
        // step 5: a car's sparse last window gave its front and rear edges two unlinked
        // clusters, and the rear one started a track).
        if fr.managed && mapping.iter().any(Option::is_none) {
            for r in (0..objects.len()).filter(|&r| mapping[r].is_none()) {
                let b = fr.body_of(&members[objects[r]]);
                let need = ((INSIDE_SHARE * b.len() as f64).ceil() as usize).max(1);
                let inside = (0..objects.len()).any(|h| {
                    mapping[h].is_some_and(|f| {
                        let hull = &pred[free[f]].1;
                        b.iter().filter(|&&i| hull.within(pts[i], INSIDE_PX)).take(need).count() >= need
                    })
                });
                if inside {
                    members[objects[r]].clear();
                }
            }
        }
        for (f, part) in part_of.into_iter().enumerate() {
            if let Some(part) = part {
                found.assigned[free[f]] = Some(part);
            }
        }
        for (&c, slot) in objects.iter().zip(mapping) {
            let mem = std::mem::take(&mut members[c]);
            match slot {
                Some(f) => found.assigned[free[f]] = Some(mem),
                None if mem.is_empty() => {}
                None => found.new_tracks.push(mem),
            }
        }
        Ok(())
    }

    /// Step 4's matching of clusters to tracks: per cluster of `objects` (centroids `cent`), the
    /// entry of `m.free` whose track it continues, if any.
    fn match_clusters(
        &self,
        fr: &Frame<'_, '_>,
        m: &Matching<'_>,
        objects: &[usize],
        cent: &[[f64; 2]],
    ) -> Result<Vec<Option<usize>>, TrackError> {
        let (free, pred) = (m.free, m.pred);
        // The gate (step 4): cluster centroid `c` lies farther than gate_px from the predicted
        // centroid, the predicted hull and the last-seen hull of track `free[f]`.
        let gate = self.params.gate_px;
        let beyond_gate = |f: usize, c: [f64; 2]| {
            let t = free[f];
            dist(c, pred[t].0) > gate && !pred[t].1.within(c, gate) && !self.tracks[t].seen.within(c, gate)
        };
        if m.warm_ok && !fr.fixed_k {
            // Cluster c continues track free[c], leaving or not (the leaving test of the
            // gate below measured here too: crowd with automatic k MOTA 0.47 -> 0.44),
            // unless it lies beyond the gate of it (the rest of the gate below): then
            // it is a new object (an object entering while a clump's track coasted far
            // away took that track's id).
            return Ok(objects.iter().map(|&c| (!beyond_gate(c, cent[c])).then_some(c)).collect());
        }
        let cols = free.len();
        let rows = objects.len();
        let mut cost = Vec::with_capacity(rows * cols);
        for &c in objects {
            for &f in free {
                cost.push(dist(cent[c], pred[f].0));
            }
        }
        let cost = &cost;
        let assign = |rs: &[usize], cs: &[usize]| -> Result<Vec<Option<usize>>, TrackError> {
            if rs.is_empty() || cs.is_empty() {
                return Ok(vec![None; rs.len()]);
            }
            let sub: Vec<f64> = rs.iter().flat_map(|&r| cs.iter().map(move |&f| cost[r * cols + f])).collect();
            let a = hungarian(&sub, rs.len(), cs.len()).map_err(|e| TrackError::Assign(e.to_string()))?;
            Ok(a.into_iter().map(|j| j.map(|j| cs[j])).collect())
        };
        let all_rows: Vec<usize> = (0..rows).collect();
        let all_cols: Vec<usize> = (0..cols).collect();
        if !fr.managed {
            return assign(&all_rows, &all_cols);
        }
        // Managed: with automatic k a matching cascade, the tracks seen last window
        // first, then the clusters left over against the tracks missing since
        // earlier (so a track coasting without points does not take an object from
        // the track that followed it; on the street recording a coasting empty
        // hull took a car); with fixed k one stage (the cascade measured there:
        // cars, k-means, 93.6 -> 85.4 %, hands with CURE 92.7 -> 57.5 %). Each
        // match is gated: refused when the cluster centroid is
        // farther than gate_px from the predicted centroid, the predicted hull
        // (a large object's cluster may move its size in a window) and the hull
        // where the track was last seen (a track that coasted on a wrong velocity
        // still finds its object there).
        // (a track predicted off the sensor is leaving: only a cluster whose centroid
        // lies on its predicted hull, or after noise removal on the path it swept, is
        // its object's last part in view; its last-seen hull at the border took the
        // next car to enter there)
        let sweep = if fr.denoised { gate } else { 0.0 };
        let far = |r: usize, f: usize| {
            if !on_sensor(pred[free[f]].0, fr.w.resolution) {
                return !leaving_match(&pred[free[f]].1, self.tracks[free[f]].velocity.get(), cent[objects[r]], sweep);
            }
            beyond_gate(f, cent[objects[r]])
        };
        let mut m = vec![None; rows];
        let (seen_last, missing): (Vec<usize>, Vec<usize>) = if fr.fixed_k {
            (all_cols, Vec::new())
        } else {
            all_cols.iter().partition(|&&f| self.tracks[free[f]].missed == 0)
        };
        for stage in [seen_last, missing] {
            let rs: Vec<usize> = (0..rows).filter(|&r| m[r].is_none()).collect();
            for (&r, f) in rs.iter().zip(assign(&rs, &stage)?) {
                if let Some(f) = f
                    && !far(r, f)
                {
                    m[r] = Some(f);
                }
            }
        }
        Ok(m)
    }

    /// Step 4's fragment rule: every body point belongs with the object that owns its linked
    /// component; a cluster that owns none is a fragment and joins the owner of the component
    /// its body lies mostly in. Moves points between `c.members`; whether any moved.
    fn regroup_fragments(
        &mut self,
        fr: &Frame<'_, '_>,
        free: &[usize],
        disp: &[[f64; 2]],
        c: &mut Clusters<'_>,
    ) -> bool {
        let (pts, body) = (fr.w.points, &fr.body);
        let (objects, cent, mapping) = (c.objects, c.cent, c.mapping);
        let members = &mut *c.members;
        let n = objects.len();
        let known_distinct = |a: usize, b: usize| {
            matches!((mapping[a], mapping[b]), (Some(fa), Some(fb))
                if self.distinct.contains(&pair_key(self.tracks[free[fa]].id, self.tracks[free[fb]].id)))
        };
        let comp = fr.comp();
        let counts: Vec<Vec<(u32, usize)>> =
            objects.iter().map(|&c| component_counts(comp, members[c].iter().copied())).collect();
        let dom: Vec<Option<u32>> = counts.iter().map(|e| dominant_of(e)).collect();
        // The owners of each component some cluster's body lies mostly in: those
        // of its clusters matched to known-distinct tracks (touching objects stay
        // apart), with any other cluster that holds an established object's body
        // points in it and is known distinct from one of them (an object of separate
        // parts, as the box's edge bands, one of which touches another object), else
        // the largest of them (ties: the first).
        // (per cluster the components other than its main one where it holds such a
        // part that was its track's last window: most of its body points there are on
        // the track's last pixels moved by its displacement)
        let mut parts: Vec<Vec<u32>> = vec![Vec::new(); n];
        for r in 0..n {
            let Some(f) = mapping[r].filter(|_| self.last_labels.kept) else { continue };
            let i = free[f];
            let d = disp[i];
            let mut bits: Option<LabelBits> = None;
            for &(c, m) in &counts[r] {
                if Some(c) == dom[r] || m < ESTABLISHED_POINTS {
                    continue;
                }
                let bits = bits.get_or_insert_with(|| self.last_labels.label_bits(self.tracks[i].id));
                let on = members[objects[r]]
                    .iter()
                    .filter(|&&q| comp[q] == c && bits.has_at([pts[q][0] - d[0], pts[q][1] - d[1]]))
                    .count();
                if 2 * on >= m {
                    parts[r].push(c);
                }
            }
        }
        let mut owners: Vec<(u32, Vec<usize>)> = Vec::new();
        for c in dom.iter().flatten().copied() {
            if owners.iter().any(|e| e.0 == c) {
                continue;
            }
            let main: Vec<usize> = (0..n).filter(|&r| dom[r] == Some(c)).collect();
            let s: Vec<usize> = (0..n)
                .filter(|&r| main.contains(&r) || (parts[r].contains(&c) && main.iter().any(|&b| known_distinct(r, b))))
                .collect();
            let mut o: Vec<usize> = s.iter().copied().filter(|&a| s.iter().any(|&b| known_distinct(a, b))).collect();
            if o.is_empty() {
                let largest = s.iter().copied().rev().max_by_key(|&r| members[objects[r]].len());
                o.extend(largest);
            }
            owners.push((c, o));
        }
        // (looked up per point: per component number its entry in `owners`, per cluster
        // whether it owns a component)
        let mut entry = vec![u32::MAX; owners.iter().map(|e| e.0 as usize + 1).max().unwrap_or(0)];
        for (j, e) in owners.iter().enumerate() {
            entry[e.0 as usize] = j as u32;
        }
        let owners_of =
            |c: u32| entry.get(c as usize).filter(|&&j| j != u32::MAX).map(|&j| owners[j as usize].1.as_slice());
        let owns: Vec<bool> = (0..n).map(|r| owners.iter().any(|e| e.1.contains(&r))).collect();
        // Among several owners (known-distinct objects touching), the motion-compensated
        // vote of step 3 decides: a point goes to the owner whose track's pixels of the
        // previous window, moved by its displacement, hold it, when exactly one does;
        // otherwise to the owner whose cluster centroid is nearest (their clusters are
        // often halves of the objects, so that alone gave half of one car to the other).
        // An owner's own body points go by the vote too, else stay (k-means cuts a large
        // object touching a small one halfway between their centroids, inside the large).
        let votes: Vec<Option<(LabelBits, [f64; 2])>> = (0..n)
            .map(|r| {
                if !self.last_labels.kept || !owners.iter().any(|e| e.1.len() > 1 && e.1.contains(&r)) {
                    return None;
                }
                let i = free[mapping[r]?];
                Some((self.last_labels.label_bits(self.tracks[i].id), disp[i]))
            })
            .collect();
        let voted = |os: &[usize], p: [f64; 2]| -> Option<usize> {
            sole(
                os.iter()
                    .copied()
                    .filter(|&o| votes[o].as_ref().is_some_and(|(bits, d)| bits.has_at([p[0] - d[0], p[1] - d[1]]))),
            )
        };
        let owner_for = |os: &[usize], p: [f64; 2]| -> usize {
            voted(os, p).unwrap_or_else(|| {
                let by_centroid = |a: &usize, b: &usize| d2(p, cent[objects[*a]]).total_cmp(&d2(p, cent[objects[*b]]));
                os.iter().copied().min_by(by_centroid).expect("a component's owners are some clusters")
            })
        };
        let mut target: Vec<(usize, usize)> = Vec::new(); // (point, new cluster) of moved points
        for (r, &c) in objects.iter().enumerate() {
            for &i in &members[c] {
                let to = match (comp[i] != u32::MAX).then(|| owners_of(comp[i])).flatten() {
                    Some(os) if os.len() > 1 && os.contains(&r) && body[i] => voted(os, pts[i]).unwrap_or(r),
                    Some(os) if os.contains(&r) => r,
                    Some(os) => owner_for(os, pts[i]),
                    None if owns[r] => r,
                    None => dom[r].and_then(owners_of).map_or(r, |os| owner_for(os, pts[i])),
                };
                if to != r {
                    target.push((i, to));
                }
            }
        }
        if !target.is_empty() {
            target.sort_unstable();
            for &c in objects {
                members[c].retain(|i| target.binary_search_by_key(i, |t| t.0).is_err());
            }
            for &(i, to) in &target {
                members[objects[to]].push(i);
            }
        }
        !target.is_empty()
    }

    /// Step 5, groups seen apart (after noise removal): the tracks of a group whose points hold
    /// two or more linked components of at least ESTABLISHED_POINTS body points each are `apart`
    /// (the group's overlap ends in the next window's step 2).
    fn mark_apart(&mut self, fr: &Frame<'_, '_>, groups: &Groups, group_pts: &[Vec<usize>]) {
        let n_tr = self.tracks.len();
        let mut apart = vec![false; n_tr];
        if fr.denoised && groups.any() {
            let comp = fr.comp();
            for r in 0..n_tr {
                let members: Vec<usize> = (0..n_tr).filter(|&i| groups.in_group[i] && groups.root[i] == r).collect();
                let points = members.iter().flat_map(|&i| group_pts[i].iter().copied());
                if members.len() >= 2 && established_components(comp, points) >= 2 {
                    for &i in &members {
                        apart[i] = true;
                    }
                }
            }
        }
        for (t, a) in self.tracks.iter_mut().zip(apart) {
            t.apart = a;
        }
    }

    /// Step 5: every track updated, tracked (grouped: its prediction, its measured axes and its
    /// local flow's velocity), clustered (its cluster `assigned`: centroid, hull, velocity, the
    /// motion split's halves; labelled) or coasting (no points). Returns what the next stages
    /// need.
    #[allow(clippy::too_many_arguments)]
    fn update_tracks(
        &mut self,
        fr: &Frame<'_, '_>,
        groups: &Groups,
        pred: &[([f64; 2], Hull)],
        measured: &[[bool; 2]],
        group_pts: &[Vec<usize>],
        mut assigned: Vec<Option<Vec<usize>>>,
        labels: &mut [u32],
    ) -> Updated {
        let (w, pts, dt) = (&fr.w, fr.w.points, fr.dt);
        let n_tr = self.tracks.len();
        let alpha = self.params.velocity_alpha;
        // Clustered this window: (id, body members, centroid), for the edge
        // templates and the distinct pairs.
        let mut clustered: Vec<(u32, Vec<usize>, [f64; 2])> = Vec::new();
        let mut counts_by_track = vec![0usize; n_tr];
        // Step 5's motion split: on (hybrid, managed; with fixed k while a slot is free, so the
        // halves cost nothing once k objects are tracked), and the tracks whose halves move apart
        // with their points.
        let split_on = self.params.approach == Approach::Hybrid
            && fr.managed
            && self.params.motion_split
            && self.k_total().is_none_or(|k| n_tr < k);
        let mut splits: Vec<(usize, Vec<usize>)> = Vec::new();
        for i in 0..n_tr {
            let (pc, ph) = pred[i].clone();
            let t = &mut self.tracks[i];
            if groups.in_group[i] {
                if measured[i] != [false, false] {
                    t.velocity.update_axes(t.centroid, pc, dt, alpha, measured[i]);
                }
                // Its local flow (step 5): the velocity its points' edges move at.
                if let Some(arrival) = w.arrival
                    && let Some(vf) =
                        flow_velocity(fr.grid, arrival, &group_pts[i], &fr.body, w.t_end_us - w.t_start_us)
                {
                    t.velocity.blend(vf, alpha);
                }
                t.centroid = pc;
                t.hull = ph;
                t.mode = TrackMode::Tracking;
                // A tracked object that received no point was not seen.
                t.missed = if group_pts[i].is_empty() { t.missed + 1 } else { 0 };
                counts_by_track[i] = group_pts[i].len();
            } else if let Some(mem) = assigned[i].take() {
                let (b, c, h, left) = fr.geometry(&mem);
                // Step 5's motion split: this window's halves, warm from the last clustered
                // window's moved by the track's displacement (a track on the sensor's border
                // enters or leaves: its visible part grows or shrinks, so no history there).
                let in_view = split_on && !near_border(&h, w.resolution);
                if !(in_view && t.mode == TrackMode::Clustering && t.missed == 0) {
                    t.halves.clear();
                }
                if in_view {
                    let d = [c[0] - t.centroid[0], c[1] - t.centroid[1]];
                    let init = t.halves.last().map(|hv| hv.c.map(|q| [q[0] + d[0], q[1] + d[1]]));
                    match HalvesSeen::of(pts, &b, init, fr.tc) {
                        Some(hs) => {
                            if t.halves.len() == SPLIT_WINDOWS {
                                t.halves.remove(0);
                            }
                            t.halves.push(hs);
                        }
                        None => t.halves.clear(),
                    }
                    if moving_apart(&t.halves, ESTABLISHED_POINTS) {
                        splits.push((i, mem.clone()));
                    }
                }
                // (the velocity before this window's update, for an overlap starting next window)
                let before = t.velocity;
                if t.missed > 0 && near_border(&h, w.resolution) {
                    // Re-acquired at the sensor's border after windows without points: an object
                    // leaving (or entering) whose part in view came back; that part's centroid is
                    // no measurement of its motion, so its velocity stands (restarted at 0, the
                    // track of a car's last sliver coasted at the border for 20 windows and took
                    // the next car to enter there: cars, k = 4).
                } else if t.missed > 0 {
                    // Re-acquired after windows without points: its coasted
                    // position is no measurement, so its motion restarts.
                    t.velocity = Velocity::new();
                } else if t.mode == TrackMode::Tracking {
                    // Clustered again after an overlap (tracked last window, with points): the
                    // displacement from its tracked prediction to its first cluster is the
                    // prediction's drift plus the cut between objects that still touch, no
                    // measurement of its motion, so its velocity stands.
                } else if fr.managed && !on_sensor(pc, w.resolution) {
                    // Leaving (predicted off the sensor): the centroid of the part still in view
                    // is no measurement of its motion, so its velocity stands (measured from the
                    // predicted centroid, it turned a car leaving at 118 px/s into one coming
                    // back at 234 px/s, which took the next car to enter).
                } else {
                    t.velocity.update(t.centroid, c, dt, alpha);
                }
                // (a window that did not update it, restarted or standing, has nothing to take back)
                t.before = if t.velocity.samples() > before.samples() { before } else { t.velocity };
                t.edges = None;
                t.centroid = c;
                t.hull = h;
                t.mode = TrackMode::Clustering;
                t.missed = 0;
                fr.label_object(labels, &mem, &left, &t.hull, t.id);
                counts_by_track[i] = mem.len();
                clustered.push((t.id, b, c));
            } else {
                // No points: coast on the prediction.
                t.centroid = pc;
                t.hull = ph;
                t.mode = TrackMode::Tracking;
                t.missed += 1;
            }
        }
        // the hulls of the tracks seen this window, for the gate's last-seen test
        for t in self.tracks.iter_mut().filter(|t| t.missed == 0) {
            t.seen.clone_from(&t.hull);
            t.seen_windows = t.seen_windows.saturating_add(1);
        }
        let counts: Vec<(u32, usize)> = self.tracks.iter().zip(&counts_by_track).map(|(t, &c)| (t.id, c)).collect();
        // Leaving: a track that got no point and whose (coasted) centroid lies off the sensor has
        // left the view and ends (its slot is free at once with fixed k).
        // (with fixed k also a track at the sensor's border that got no point for more than
        // max_missed windows: an object that stood at the border and vanished there, whose coasted
        // centroid stays on the sensor; with automatic k such a track ends in step 6 anyway)
        let capacity = self.k_total();
        let border_lost =
            |t: &Track| capacity.is_some() && t.missed > self.params.max_missed && near_border(&t.hull, w.resolution);
        let ended: Vec<u32> = (0..n_tr)
            .filter(|&i| {
                fr.managed
                    && counts_by_track[i] == 0
                    && (!on_sensor(self.tracks[i].centroid, w.resolution) || border_lost(&self.tracks[i]))
            })
            .map(|i| self.tracks[i].id)
            .collect();
        Updated { clustered, counts_by_track, counts, ended, splits }
    }

    /// Step 5, new objects: a track for every cluster of `new_tracks` that is object-like and
    /// large enough (with fixed k only when a slot is free, or freed by the track missing
    /// longest); automatic k's new tracks are tentative (crate docs, step 5).
    fn start_tracks(
        &mut self,
        fr: &Frame<'_, '_>,
        pred: &[([f64; 2], Hull)],
        new_tracks: Vec<Vec<usize>>,
        done: &mut Updated,
        labels: &mut [u32],
    ) {
        let (pts, w) = (fr.w.points, &fr.w);
        let n_tr = done.counts_by_track.len();
        let capacity = self.k_total();
        let managed = fr.managed;
        for mem in new_tracks {
            if managed && mem.len() < NEW_TRACK_MIN_POINTS {
                // Too few points to be an object: they stay unattributed.
                continue;
            }
            if managed && !object_like(&fr.body_of(&mem), fr.comp(), pts, fr.grid, fr.buffer, fr.has_body) {
                continue;
            }
            if let Some(k) = capacity
                && self.tracks.len() - done.ended.len() >= k
            {
                // Fixed k: an unmatched cluster is a new object; the track
                // without points that has been missing
                // longest (then: farthest from the cluster) ends to free its
                // slot. Without such a track the points stay unattributed.
                let (c, _) = object_geometry(pts, w.weights, &fr.body_of(&mem), fr.buffer).expect("non-empty cluster");
                let victim = (0..n_tr.min(self.tracks.len()))
                    .filter(|&i| {
                        done.counts_by_track[i] == 0
                            && (!managed || self.tracks[i].missed >= VICTIM_MISSED)
                            && !done.ended.contains(&self.tracks[i].id)
                    })
                    .max_by(|&a, &b| {
                        let (ta, tb) = (&self.tracks[a], &self.tracks[b]);
                        ta.missed.cmp(&tb.missed).then(d2(ta.centroid, c).total_cmp(&d2(tb.centroid, c)))
                    });
                let Some(v) = victim else { continue };
                done.ended.push(self.tracks[v].id);
            }
            let (b, c, h, left) = fr.geometry(&mem);
            // (automatic k, after the first window: a new cluster whose hull meets a confirmed
            // track's predicted hull; the street recording's cars each shed such a part near the
            // end, which took an id and was then tracked with its car as an overlap)
            let after_first = capacity.is_none() && self.last_t.is_some();
            let born_touching = after_first
                && (0..n_tr).any(|i| {
                    let t = &self.tracks[i];
                    t.public != 0 && !done.ended.contains(&t.id) && h.meets(&pred[i].1)
                });
            let confirm_after =
                if born_touching { self.params.confirm_windows.max(2) } else { self.params.confirm_windows };
            let tentative = after_first && confirm_after > 1;
            let id = if tentative {
                self.next_tentative = self.next_tentative.saturating_add(1);
                self.next_tentative - 1
            } else {
                self.next_id += 1;
                self.next_id - 1
            };
            fr.label_object(labels, &mem, &left, &h, id);
            done.counts.push((id, mem.len()));
            self.tracks.push(Track {
                id,
                centroid: c,
                hull: h.clone(),
                velocity: Velocity::new(),
                mode: TrackMode::Clustering,
                missed: 0,
                edges: None,
                seen: h,
                before: Velocity::new(),
                apart: false,
                seen_windows: 1,
                halves: Vec::new(),
                public: if tentative { 0 } else { id },
                confirm_after,
            });
            done.clustered.push((id, b, c));
        }
    }

    /// Step 5's motion split: a track whose halves moved apart is two objects; with fixed k
    /// only while a slot is free. Its points go to the nearer half's centroid; the half with
    /// more body points keeps the id, the other is a new track, and the two are distinct.
    fn motion_splits(
        &mut self,
        fr: &Frame<'_, '_>,
        groups: &Groups,
        group_pts: &[Vec<usize>],
        done: &mut Updated,
        labels: &mut [u32],
    ) {
        let pts = fr.w.points;
        let n_tr = done.counts_by_track.len();
        let capacity = self.k_total();
        for (i, mem) in std::mem::take(&mut done.splits) {
            if let Some(k) = capacity
                && self.tracks.len() - done.ended.len() >= k
            {
                continue;
            }
            // Not while the track shares a linked component with another track, tracked or
            // clustered (after noise removal): a cluster touching a tracked object can take a
            // strip of it, which then moves apart from the cluster's own object (crowd,
            // automatic k: a hand's strip in the ellipse's cluster split off as a sixth track);
            // and the halves of an object touching another are no evidence of two objects
            // (crowd 190 frames, automatic k, seed 18: the box's cut turned with its motion while
            // it touched a clustered hand, the box split, and its old id went onto the hand).
            if fr.denoised && fr.fragments {
                let comp = fr.comp();
                let mine: Vec<u32> = component_counts(comp, mem.iter().copied())
                    .into_iter()
                    .filter(|e| e.1 >= ESTABLISHED_POINTS)
                    .map(|e| e.0)
                    .collect();
                let holds = |q: &[usize]| {
                    q.iter().filter(|&&q| mine.contains(&comp[q])).take(ESTABLISHED_POINTS).count()
                        >= ESTABLISHED_POINTS
                };
                let me = self.tracks[i].id;
                let touches = (0..n_tr).filter(|&g| groups.in_group[g]).any(|g| holds(&group_pts[g]))
                    || done.clustered.iter().any(|(id, b, _)| *id != me && holds(b));
                if touches {
                    continue;
                }
            }
            let hist = std::mem::take(&mut self.tracks[i].halves);
            let Some(last) = hist.last().copied() else { continue };
            let cut = Bisector::of(&last.c);
            let (s1, s0): (Vec<usize>, Vec<usize>) = mem.iter().partition(|&&p| cut.second(pts[p]));
            if s0.is_empty() || s1.is_empty() {
                continue;
            }
            let keep0 = last.n[0] >= last.n[1];
            let (kept, other) = if keep0 { (s0, s1) } else { (s1, s0) };
            let (kk, ko) = if keep0 { (0, 1) } else { (1, 0) };
            let velocity_of = |k: usize| {
                let mut v = Velocity::new();
                v.update([0.0, 0.0], half_velocity(&hist, k), 1.0, 1.0);
                v
            };
            for &p in &mem {
                labels[p] = 0;
            }
            let id = self.next_id;
            self.next_id += 1;
            let (b, c, h, left) = fr.geometry(&kept);
            let t = &mut self.tracks[i];
            t.velocity = velocity_of(kk);
            t.before = t.velocity;
            t.centroid = c;
            t.hull = h.clone();
            t.seen = h;
            fr.label_object(labels, &kept, &left, &t.hull, t.id);
            let kept_id = t.id;
            if let Some(e) = done.counts.iter_mut().find(|e| e.0 == kept_id) {
                e.1 = kept.len();
            }
            if let Some(e) = done.clustered.iter_mut().find(|e| e.0 == kept_id) {
                *e = (kept_id, b, c);
            }
            let (b, c, h, left) = fr.geometry(&other);
            fr.label_object(labels, &other, &left, &h, id);
            done.counts.push((id, other.len()));
            let v = velocity_of(ko);
            self.tracks.push(Track {
                id,
                centroid: c,
                hull: h.clone(),
                velocity: v,
                mode: TrackMode::Clustering,
                missed: 0,
                edges: None,
                seen: h,
                before: v,
                apart: false,
                seen_windows: 1,
                halves: Vec::new(),
                public: id,
                confirm_after: 1,
            });
            done.clustered.push((id, b, c));
            self.distinct.insert(pair_key(kept_id, id));
        }
    }

    /// Step 6: ends the lost tracks (automatic k: missing more than `max_missed` windows, a
    /// tentative one after one) and those in `ended` (left the view, or gave their slot with
    /// fixed k), and forgets their pairs. Returns the (internal, public) ids of the tracks that
    /// ended (a tentative one's public id is 0).
    fn end_tracks(&mut self, ended: Vec<u32>) -> Vec<(u32, u32)> {
        let mut ended_ids: Vec<(u32, u32)> = Vec::new();
        let auto = self.k_total().is_none();
        if !auto && ended.is_empty() {
            return ended_ids;
        }
        let max_missed = self.params.max_missed;
        self.tracks.retain(|t| {
            let most = if t.public == 0 { 0 } else { max_missed };
            let keep = !ended.contains(&t.id) && (!auto || t.missed <= most);
            if !keep {
                ended_ids.push((t.id, t.public));
            }
            keep
        });
        if !ended_ids.is_empty() {
            let gone = |a: &u32, b: &u32| ended_ids.iter().any(|e| e.0 == *a || e.0 == *b);
            self.pairs.retain(|(a, b), _| !gone(a, b));
            self.suppressed.retain(|(a, b)| !gone(a, b));
            self.held.retain(|(a, b)| !gone(a, b));
            self.distinct.retain(|(a, b)| !gone(a, b));
        }
        ended_ids
    }

    /// Step 6: held pairs (step 2) whose clusters lie mostly in one linked component touch
    /// again: an overlap may start anew.
    fn release_held(&mut self, fr: &Frame<'_, '_>, clustered: &[(u32, Vec<usize>, [f64; 2])]) {
        if self.held.is_empty() {
            return;
        }
        let comp = fr.comp();
        let doms: Vec<(u32, Option<u32>)> = clustered.iter().map(|(id, b, _)| (*id, dominant(comp, b))).collect();
        let dom = |id: u32| doms.iter().find(|e| e.0 == id).and_then(|e| e.1);
        self.held.retain(|&(a, b)| !matches!((dom(a), dom(b)), (Some(x), Some(y)) if x == y));
    }

    /// Step 6, the fragment rule's distinct pairs: tracks established this window (clustered or
    /// tracked with at least ESTABLISHED_POINTS body points) in different linked components, or
    /// tracked as an overlapping pair. A pair stays distinct while both stay established.
    fn update_distinct(
        &mut self,
        fr: &Frame<'_, '_>,
        groups: &Groups,
        group_pts: &[Vec<usize>],
        clustered: &[(u32, Vec<usize>, [f64; 2])],
    ) {
        let body = &fr.body;
        let big = |m: &[usize]| m.iter().filter(|&&i| body[i]).count() >= ESTABLISHED_POINTS;
        // Established this window: (id, its body points).
        let mut est: Vec<(u32, &[usize])> = Vec::new();
        for (id, b, _) in clustered {
            if big(b) {
                est.push((*id, b));
            }
        }
        // (by the ids of step 2: the tracks that ended are gone from `self.tracks`, so its
        // indices are no longer those of `group_pts`)
        for (i, &id) in groups.ids.iter().enumerate() {
            if groups.in_group[i] && big(&group_pts[i]) {
                est.push((id, &group_pts[i]));
            }
        }
        let is_est = |id: u32| est.iter().any(|e| e.0 == id);
        self.distinct.retain(|&(a, b)| is_est(a) && is_est(b));
        for o in &groups.overlaps {
            if is_est(o.a) && is_est(o.b) {
                self.distinct.insert((o.a, o.b));
            }
        }
        let pending = |d: &HashSet<(u32, u32)>| {
            (0..est.len()).any(|a| (a + 1..est.len()).any(|b| !d.contains(&pair_key(est[a].0, est[b].0))))
        };
        if pending(&self.distinct) {
            let comp = fr.comp();
            let doms: Vec<(u32, Option<u32>)> = est.iter().map(|&(id, m)| (id, dominant(comp, m))).collect();
            for a in 0..doms.len() {
                for b in a + 1..doms.len() {
                    if let (Some(da), Some(db)) = (doms[a].1, doms[b].1)
                        && da != db
                    {
                        self.distinct.insert(pair_key(doms[a].0, doms[b].0));
                    }
                }
            }
        }
    }

    /// The label grid is kept (this window's `grid` and `labels`) only when the next window may
    /// track a group (some pair tracked now or about to meet), so other windows pay nothing. The
    /// same holds for the edge templates of the objects clustered here.
    fn keep_labels(
        &mut self,
        grid: &mut PixelGrid,
        labels: &[u32],
        pts: &[[f64; 2]],
        clustered: &[(u32, Vec<usize>, [f64; 2])],
        dt: f64,
    ) {
        self.last_labels.kept = false;
        if self.params.approach == Approach::Hybrid && (!self.pairs.is_empty() || self.pairs_close(dt)) {
            std::mem::swap(&mut self.last_labels.grid, grid);
            self.last_labels.labels.clear();
            self.last_labels.labels.extend_from_slice(labels);
            self.last_labels.kept = true;
            self.last_labels.cells = false;
            if self.params.edge_margin_px > 0.0 {
                for (id, mem, c) in clustered {
                    if let Some(t) = self.tracks.iter_mut().find(|t| t.id == *id) {
                        t.edges = track_edges(pts, mem, *c);
                    }
                }
            }
        }
    }

    /// The window's outputs, in public ids: a tentative track's points are labelled 0, and it
    /// is not reported (internal ids below TENTATIVE_BASE are public ones).
    fn outputs(
        &self,
        window: u32,
        mut labels: Vec<u32>,
        mut overlaps: Vec<OverlapPair>,
        ended_ids: &[(u32, u32)],
        counts_map: &[(u32, usize)],
    ) -> WindowOutput {
        if self.next_tentative > TENTATIVE_BASE {
            let tracks = self.tracks.iter().map(|t| (t.id, t.public));
            let public = |id: u32| {
                if id < TENTATIVE_BASE {
                    return id;
                }
                tracks.clone().chain(ended_ids.iter().copied()).find(|e| e.0 == id).map_or(0, |e| e.1)
            };
            for l in labels.iter_mut().filter(|l| **l >= TENTATIVE_BASE) {
                *l = public(*l);
            }
            overlaps.retain(|o| public(o.a) != 0 && public(o.b) != 0);
            for o in &mut overlaps {
                let (a, b) = (public(o.a), public(o.b));
                (o.a, o.b) = (a.min(b), a.max(b));
            }
        }
        let ended: Vec<u32> = ended_ids.iter().filter(|e| e.1 != 0).map(|e| e.1).collect();
        let mut order: Vec<usize> = (0..self.tracks.len()).filter(|&i| self.tracks[i].public != 0).collect();
        order.sort_by_key(|&i| self.tracks[i].public);
        let objects: Vec<ObjectState> = order
            .iter()
            .map(|&i| {
                let t = &self.tracks[i];
                ObjectState {
                    window,
                    id: t.public,
                    mode: t.mode,
                    centroid: t.centroid,
                    velocity: t.velocity.get(),
                    hull: t.hull.vertices().to_vec(),
                }
            })
            .collect();
        let counts = order
            .iter()
            .map(|&i| counts_map.iter().find(|(id, _)| *id == self.tracks[i].id).map_or(0, |(_, c)| *c))
            .collect();
        WindowOutput { labels, objects, counts, overlaps, ended }
    }
}

/// One window as every stage of [`Tracker::step`] reads it: its input, its points on the grid and
/// their body flags, the time step, and the rules that apply (from the parameters).
struct Frame<'f, 'w> {
    w: WindowInput<'w>,
    grid: &'f PixelGrid,
    /// Per point: a body point (step 4: with at least `body_neighbours` active 8-neighbours;
    /// every point with `body_neighbours = 0`).
    body: Vec<bool>,
    /// `body_neighbours` above 0: body points are a subset (the fit's, step 4).
    has_body: bool,
    /// Seconds since the last window with tracks (0 without one).
    dt: f64,
    /// The window's middle time (s).
    tc: f64,
    /// The seed of this window's clustering calls (the tracker's, mixed with the window index).
    seed: u64,
    /// The stray distance (`stray_px`; 0: the rule off).
    stray: f64,
    /// After noise removal (the stray-point rule on).
    denoised: bool,
    fixed_k: bool,
    /// Track management on (hybrid, or automatic k).
    managed: bool,
    /// The fragment rule on (hybrid, `fragment_link_px > 0`).
    fragments: bool,
    link: usize,
    min_part: usize,
    buffer: f64,
    /// The linked components of the body points, computed when first needed (the link of the
    /// first use: `link`, or at least 1 for the part rule).
    comp: std::cell::OnceCell<Vec<u32>>,
}

impl Frame<'_, '_> {
    /// The linked components of the body points (`fragment_link_px`).
    fn comp(&self) -> &[u32] {
        self.comp.get_or_init(|| components(self.grid, &self.body, self.link))
    }

    /// The body points of `m` (all of them when none is body).
    // (vectors sized up front: a filtered collect grows by reallocation)
    fn body_of(&self, m: &[usize]) -> Vec<usize> {
        let mut b = Vec::with_capacity(m.len());
        b.extend(m.iter().copied().filter(|&i| self.body[i]));
        if b.is_empty() { m.to_vec() } else { b }
    }

    /// An object's body points, its centroid and hull (of its main parts: the part rule), and
    /// the body points the part rule left out (sorted).
    fn geometry(&self, mem: &[usize]) -> (Vec<usize>, [f64; 2], Hull, Vec<usize>) {
        let b = self.body_of(mem);
        let (g, left) = if self.min_part == 0 {
            (b.clone(), Vec::new())
        } else {
            let comp = self.comp.get_or_init(|| components(self.grid, &self.body, self.link.max(1)));
            main_parts(comp, &b, self.min_part)
        };
        let (c, h) = object_geometry(self.w.points, self.w.weights, &g, self.buffer).expect("non-empty cluster");
        (b, c, h, left)
    }

    /// Labels an object's points `id`: the body points of its main parts (not in `left`), and
    /// the others within the stray distance of its hull `h`.
    fn label_object(&self, labels: &mut [u32], mem: &[usize], left: &[usize], h: &Hull, id: u32) {
        for &p in mem {
            if (self.body[p] && left.binary_search(&p).is_err()) || stray_near(h, self.w.points[p], self.stray) {
                labels[p] = id;
            }
        }
    }
}

/// Step 2's overlap groups: which tracks are grouped, the overlapping pairs, and each track's
/// group (the root of its union-find tree).
struct Groups {
    in_group: Vec<bool>,
    overlaps: Vec<OverlapPair>,
    root: Vec<usize>,
    /// The tracks' ids (by index, as the window started).
    ids: Vec<u32>,
}

impl Groups {
    /// Whether any track is grouped.
    fn any(&self) -> bool {
        self.in_group.iter().any(|&g| g)
    }
}

/// Steps 1-3 as step 4 reads them: the groups, every track's prediction (edge-corrected) and
/// displacement, and the points left to the clustering (the pool).
struct Attributed<'a> {
    groups: &'a Groups,
    pred: &'a [([f64; 2], Hull)],
    disp: &'a [[f64; 2]],
    pool: &'a [usize],
}

/// Step 4's outcome: per track the points of the cluster it continues, and the clusters of new
/// objects.
struct Found {
    assigned: Vec<Option<Vec<usize>>>,
    new_tracks: Vec<Vec<usize>>,
}

/// What step 4's matching of clusters to tracks reads: the free tracks (those clustered), their
/// predictions, and whether the fit was warm from them (cluster `c` from `free[c]`).
struct Matching<'a> {
    free: &'a [usize],
    pred: &'a [([f64; 2], Hull)],
    warm_ok: bool,
}

/// Step 4's clusters for the fragment rule: the object clusters, every cluster's points, the
/// fitted centroids and the clusters' matches (entries of the free tracks).
struct Clusters<'a> {
    objects: &'a [usize],
    members: &'a mut Vec<Vec<usize>>,
    cent: &'a [[f64; 2]],
    mapping: &'a [Option<usize>],
}

/// What step 5 gathers for the next stages.
struct Updated {
    /// Clustered this window: (id, body members, centroid), for the edge templates and the
    /// distinct pairs.
    clustered: Vec<(u32, Vec<usize>, [f64; 2])>,
    /// Per track of the window's start (by index): its points this window.
    counts_by_track: Vec<usize>,
    /// Per track id: its points this window (the outputs' counts).
    counts: Vec<(u32, usize)>,
    /// Ids of the tracks that end: left the view, or gave their slot (fixed k).
    ended: Vec<u32>,
    /// The tracks whose halves move apart, with their points (the motion split).
    splits: Vec<(usize, Vec<usize>)>,
}

/// The one item of `it`, if it has exactly one (the motion-compensated vote's rule: a single
/// vote decides); it reads at most two.
fn sole<T>(mut it: impl Iterator<Item = T>) -> Option<T> {
    let first = it.next()?;
    it.next().is_none().then_some(first)
}

/// Step 3's owner of a point beyond the reach of the grouped track nearest to it: neither a
/// track's nor the pool's.
const BEYOND_REACH: u32 = u32::MAX - 1;

/// Whether a cluster centroid `c` is the last part in view of a leaving track (step 5): it lies
/// on the track's predicted hull `h`, or on the path that hull swept along the track's velocity
/// `v` over the last `sweep` px (the visible part of an object leaving the view lags behind it,
/// and its prediction runs ahead of it; 0: the hull alone), i.e. the segment from `c` `sweep` px
/// along `v` meets `h`.
fn leaving_match(h: &Hull, v: [f64; 2], c: [f64; 2], sweep: f64) -> bool {
    let speed = v[0].hypot(v[1]);
    if !(speed > 0.0 && speed.is_finite() && sweep > 0.0) {
        return h.within(c, 0.0);
    }
    let d = sweep / speed;
    h.within(c, 0.0) || h.meets_segment(c, [c[0] + v[0] * d, c[1] + v[1] * d])
}

/// Whether `c` lies on the sensor (its pixels' area, -0.5 to the width or height - 0.5).
fn on_sensor(c: [f64; 2], res: Resolution) -> bool {
    c[0] >= -0.5 && c[0] <= f64::from(res.width) - 0.5 && c[1] >= -0.5 && c[1] <= f64::from(res.height) - 0.5
}

/// Warm starts without support are reseeded: a warm centroid with no point of
/// `pts` within `gate` (its object left the view or vanished) is replaced,
/// one after the other, by the point farthest from every other seed (the
/// deterministic farthest-point step of k-means++), so the fit does not drag
/// that cluster across the sensor towards whatever points remain.
fn reseed_unsupported(pts: &[[f64; 2]], mut warm: Vec<[f64; 2]>, gate: f64) -> Vec<[f64; 2]> {
    let g2 = gate * gate;
    let unsupported: Vec<usize> = (0..warm.len()).filter(|&i| pts.iter().all(|&p| d2(p, warm[i]) > g2)).collect();
    if unsupported.is_empty() {
        return warm;
    }
    let mut seeds: Vec<[f64; 2]> = (0..warm.len()).filter(|i| !unsupported.contains(i)).map(|i| warm[i]).collect();
    for &u in &unsupported {
        let far = pts
            .iter()
            .map(|&p| (p, seeds.iter().map(|&s| d2(p, s)).fold(f64::INFINITY, f64::min)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((p, _)) = far {
            warm[u] = p;
            seeds.push(p);
        }
    }
    warm
}

/// Points sampled per cluster by [`PixelGrid::adjacent_fraction`] (a
/// deterministic stride): enough to tell the about 0.1-0.4 of scattered
/// noise from the 0.8-1.0 of an object (standard error under 0.07).
const ADJACENT_SAMPLE: usize = 64;

/// Fixed k: a track gives its slot to a new object only after this many windows in a row
/// without points (this one included). An object whose points a clustering gave to another
/// cluster for one window (a noise cluster took its slot, two objects in one cluster) keeps its
/// track: with 1, one bad window ended it and the object came back under a new id.
const VICTIM_MISSED: u32 = 2;

/// An unmatched cluster of fewer points starts no track (its points stay label 0): the spare
/// clusters of a fixed k above the objects in view land on a few isolated noise pixels, too few
/// for the scatter test to judge, and such a track would coast on for the rest of the run.
const NEW_TRACK_MIN_POINTS: usize = ADJACENT_MIN_POINTS;

/// An unmatched cluster whose largest linked component ([`components`]) holds less than this
/// share of its body points starts no track either (its points stay label 0): noise the
/// noise removal kept, spread over a region in clumps (a hot pixel among them), that each pass
/// the scatter test. Crate docs, step 5.
const NEW_TRACK_MIN_LINKED: f64 = 0.3;

/// Least body points per square pixel of their hull (the hull buffer included) for an unmatched
/// cluster to start a track (step 5). Measured: the clusters of objects, first seen or entering,
/// 0.029 and above on `hands`, `cars` and `crowd`; noise clumps over a region 0.004-0.005.
const NEW_TRACK_MIN_DENSITY: f64 = 0.01;

/// Least share of an unmatched cluster's body points with [`NEW_TRACK_FILLED_PIXELS`] active
/// pixels in their 5 x 5 for it to start a track (step 5). Measured: new objects' clusters 0.71
/// and above (`cars`, `crowd`, `hands`, the street recording); the noise clumps that the free
/// slot of fixed k or automatic k took on `crowd` 0.00-0.07.
const NEW_TRACK_MIN_FILLED: f64 = 0.25;

/// Active pixels (the point's own included) in the 5 x 5 around a body point for
/// [`NEW_TRACK_MIN_FILLED`]: the points step 3's local time gradient needs for its plane.
const NEW_TRACK_FILLED_PIXELS: usize = 6;

/// Whether the body points `b` of an unmatched cluster may start a track (step 5; its points
/// stay unattributed otherwise). Not when its largest linked component (`comp`, [`components`])
/// holds less than [`NEW_TRACK_MIN_LINKED`] of them (noise the noise removal kept, over a region,
/// in clumps that each pass the scatter test); nor when they are fewer than
/// [`NEW_TRACK_MIN_DENSITY`] per square pixel of their hull (with `buffer`: noise in clumps over
/// a region that a free slot of fixed k took); nor, with the body rule on (`surface`), when fewer
/// than [`NEW_TRACK_MIN_FILLED`] of them have [`NEW_TRACK_FILLED_PIXELS`] active pixels in their
/// 5 x 5 on `grid` (noise clumps, a few active pixels each).
fn object_like(b: &[usize], comp: &[u32], pts: &[[f64; 2]], grid: &PixelGrid, buffer: f64, surface: bool) -> bool {
    let share = |n: usize, of: f64| n as f64 >= of * b.len() as f64;
    let top = component_counts(comp, b.iter().copied()).iter().map(|e| e.1).max().unwrap_or(0);
    if !share(top, NEW_TRACK_MIN_LINKED) {
        return false;
    }
    let bp: Vec<[f64; 2]> = b.iter().map(|&i| pts[i]).collect();
    if Hull::from_points(&bp, buffer).is_some_and(|h| (b.len() as f64) < NEW_TRACK_MIN_DENSITY * h.area()) {
        return false;
    }
    !surface || {
        let filled = b
            .iter()
            .filter(|&&m| {
                let [x, y] = grid.at[m];
                x != u16::MAX && grid.count_5x5(x as usize, y as usize) >= NEW_TRACK_FILLED_PIXELS
            })
            .count();
        share(filled, NEW_TRACK_MIN_FILLED)
    }
}

/// Step 5's parts inside a prediction: the share of an unmatched cluster's body points inside
/// (within [`INSIDE_PX`] of) the predicted hull of a track that took another cluster for it to be
/// a part of that object, which starts no track.
const INSIDE_SHARE: f64 = 0.9;

/// The distance from a predicted hull within which a point counts as inside it for
/// [`INSIDE_SHARE`], px.
const INSIDE_PX: f64 = 1.0;

/// Clusters of fewer points are not given the scatter test (too few to
/// judge: the standard error of the fraction would exceed 0.125); they are
/// objects.
const ADJACENT_MIN_POINTS: usize = 16;

/// Points counted in from each side for an object's robust extent
/// ([`rank_extent`]): stray pixels left by noise removal around an object
/// (fewer than this many beyond its body) move its measured edges by a column
/// or row or two, not out to them.
const EDGE_RANK: usize = 100;

/// A tracked member is edge-measured only while its predicted robust box
/// holds at least this fraction of the points its template's box held (an
/// object that left the view or vanished is not pulled into the others).
const MIN_SUPPORT: f64 = 0.5;

/// Largest predicted step per window, as a fraction of the object's robust
/// width (height), for which a group is edge-measured (after noise removal).
const MAX_STEP: f64 = 0.25;

/// [`MAX_STEP`] without noise removal, where the clusters' extents include the noise around
/// them (a quarter there: `crowd` k-means "with noise" 47.4 -> 32.1 % in the repro).
const MAX_STEP_NOISY: f64 = 0.1;

/// 2^52: every `f64` of at least this magnitude is an integer, and below it the truncating
/// cast to `i64` and back is exact.
const F64_ALL_INTEGERS: f64 = 4_503_599_627_370_496.0;

/// The pixel `v.round()` (half away from zero) on an axis of `n` pixels, `None` when that is
/// off the axis (below 0, at or above `n`) or `v` is NaN.
///
/// Integer arithmetic instead of `f64::round`, which on the x86-64 baseline (no SSE4.1) is a
/// call into libm: below 2^52 in magnitude `t = v as i64` truncates exactly and `v - t` is the
/// exact fractional part (the low bits of `v`), so `t` plus or minus one when that part reaches
/// one half is exactly `round(v)`. At or above 2^52 (and for infinities and NaN) `v` is off any
/// grid of at most `u16::MAX` pixels, or not a number: `None` either way, as with the rounding.
#[inline]
fn pixel_of(v: f64, n: usize) -> Option<usize> {
    // Whole numbers (pixel centres, the usual points) first: their own pixel. (The cast
    // saturates and sends NaN to 0, so it gives `v` back exactly when `v` is a whole number in
    // the i32 range.)
    let w = v as i32;
    if f64::from(w) == v {
        return (w >= 0 && (w as usize) < n).then_some(w as usize);
    }
    if v.abs() < F64_ALL_INTEGERS {
        let t = v as i64;
        let f = v - t as f64;
        let r = t + i64::from(f >= 0.5) - i64::from(f <= -0.5);
        (r >= 0 && (r as u64) < n as u64).then_some(r as usize)
    } else {
        None
    }
}

/// `v.floor()` without the libm call `f64::floor` compiles to on the x86-64 baseline: below 2^52 in
/// magnitude the truncating cast is exact, and truncation is the floor except for negative
/// non-integers (one less); at or above 2^52 (and for infinities and NaN) `v` is its own floor.
/// Integers are returned as they are (so -0.0 stays -0.0, as with `floor`).
#[inline]
fn floor_exact(v: f64) -> f64 {
    if v.abs() < F64_ALL_INTEGERS {
        let t = v as i64 as f64;
        if t == v {
            v
        } else if t > v {
            t - 1.0
        } else {
            t
        }
    } else {
        v
    }
}

/// Whether `v` is a whole number, the same answer as `v.fract() == 0.0` (which calls libm's
/// `trunc` on the x86-64 baseline): below 2^52 in magnitude exactly when the truncating cast
/// gives it back, above every finite value is whole.
#[inline]
fn is_whole(v: f64) -> bool {
    if v.abs() < F64_ALL_INTEGERS { v as i64 as f64 == v } else { v.is_finite() }
}

/// `v` when below `bound`, else `bound` (a NaN `v` leaves `bound` as it is).
#[inline]
fn lesser(v: f64, bound: f64) -> f64 {
    if v < bound { v } else { bound }
}

/// `v` when above `bound`, else `bound` (a NaN `v` leaves `bound` as it is).
#[inline]
fn greater(v: f64, bound: f64) -> f64 {
    if v > bound { v } else { bound }
}

/// `members` split into those in the linked components (`comp`, numbered from 0) that hold at
/// least `min` of them ([`TrackerParams::part_min_points`]) and the others (sorted); all of
/// them are kept when no component is that large.
fn main_parts(comp: &[u32], members: &[usize], min: usize) -> (Vec<usize>, Vec<usize>) {
    // points per component (grown to the largest number met)
    let mut count: Vec<usize> = Vec::new();
    for &m in members {
        let c = comp[m] as usize;
        if comp[m] != u32::MAX {
            if c >= count.len() {
                count.resize(c + 1, 0);
            }
            count[c] += 1;
        }
    }
    let (mut kept, mut left) = (Vec::with_capacity(members.len()), Vec::new());
    for &m in members {
        if comp[m] != u32::MAX && count[comp[m] as usize] >= min {
            kept.push(m);
        } else {
            left.push(m);
        }
    }
    if kept.is_empty() {
        return (members.to_vec(), Vec::new());
    }
    left.sort_unstable();
    (kept, left)
}

/// Centroid and hull of the points `members` of `pts`. Points on integer rows
/// are reduced to each row's extreme points before the hull (same hull).
fn object_geometry(
    pts: &[[f64; 2]],
    weights: Option<&[f64]>,
    members: &[usize],
    buffer: f64,
) -> Option<([f64; 2], Hull)> {
    if members.is_empty() {
        return None;
    }
    let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
    for &m in members {
        let w = weights.map_or(1.0, |ws| ws[m]);
        sx += pts[m][0] * w;
        sy += pts[m][1] * w;
        sw += w;
    }
    let c = if sw > 0.0 {
        [sx / sw, sy / sw]
    } else {
        centroid(&members.iter().map(|&m| pts[m]).collect::<Vec<_>>(), None)?
    };
    Some((c, Hull::from_points(&row_extremes(pts, members), buffer)?))
}

/// For points on integer rows: per row the leftmost and rightmost point (the
/// convex hull of these equals the hull of all). Otherwise all points.
pub(crate) fn row_extremes(pts: &[[f64; 2]], members: &[usize]) -> Vec<[f64; 2]> {
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut integer_rows = true;
    for &m in members {
        let y = pts[m][1];
        integer_rows &= is_whole(y);
        // (as in rank_extent: the sign of a zero y0 never shows, y0 + r is +0.0 either way)
        y0 = lesser(y, y0);
        y1 = greater(y, y1);
    }
    if !integer_rows || members.len() < 16 || y1 - y0 > 65535.0 {
        return members.iter().map(|&m| pts[m]).collect();
    }
    let rows = (y1 - y0) as usize + 1;
    let mut lo = vec![f64::INFINITY; rows];
    let mut hi = vec![f64::NEG_INFINITY; rows];
    for &m in members {
        let r = (pts[m][1] - y0) as usize;
        lo[r] = lo[r].min(pts[m][0]);
        hi[r] = hi[r].max(pts[m][0]);
    }
    let mut out = Vec::with_capacity(rows * 2);
    for r in 0..rows {
        if lo[r].is_finite() {
            let y = y0 + r as f64;
            out.push([lo[r], y]);
            if hi[r] != lo[r] {
                out.push([hi[r], y]);
            }
        }
    }
    out
}

/// The predicted object nearest to `p`: smallest squared distance to its hull, ties (within
/// 1e-9) by the nearest centroid: the hulls are taken in order and hull `i` becomes the best
/// when its distance is below the best's by more than 1e-9, or within 1e-9 of it with a nearer
/// centroid. `boxes` are the hulls' bounding boxes: a hull whose box is clearly farther than the
/// best so far cannot win and is not measured. `inner` and `outer` are the hulls' [`InnerRows`]
/// and [`OuterRows`].
///
/// Fast paths, with the same result as the rule above measured in full:
/// - a point in a hull's inner rows is at distance 0 from it (what [`Hull::distance_sq`] gives);
/// - a point its outer rows call far is more than [`OuterRows::MARGIN`] from it (a squared
///   distance above `1e-6` less rounding): while the best's is below [`FAR_BEST`] that hull
///   cannot win, and it is farther than 1e-9;
/// - once a best is known, a hull is only asked for its distance when within 1e-9 of the best's
///   ([`Hull::distance_sq_unless_beyond`]): a farther one changes nothing;
/// - when `p` is in the inner rows of hull `j` and every hull before it is farther than 1e-9,
///   whatever the rule did before `j`, its best was farther than 1e-9, so `j` (at distance 0)
///   becomes the best at its turn: the rule resumes there.
fn nearest_track(
    pred: &[([f64; 2], Hull)],
    boxes: &[[f64; 4]],
    inner: &[InnerRows],
    outer: &[OuterRows],
    p: [f64; 2],
) -> usize {
    // The rule from hull `from` on, with the best so far.
    let resume = |from: usize, mut best: usize, mut best_h: f64, mut best_c: f64| {
        for i in from..pred.len() {
            let ((c, h), b) = (&pred[i], &boxes[i]);
            let (bx, by) = ((b[0] - p[0]).max(p[0] - b[2]).max(0.0), (b[1] - p[1]).max(p[1] - b[3]).max(0.0));
            if bx * bx + by * by > best_h + 1e-6 || (best_h < FAR_BEST && outer[i].far(p)) {
                continue;
            }
            let dh = if inner[i].contains(p) {
                0.0
            } else if best_h.is_finite() {
                h.distance_sq_unless_beyond(p, best_h + 1e-9)
            } else {
                h.distance_sq(p)
            };
            let dc = d2(*c, p);
            if dh < best_h - 1e-9 || ((dh - best_h).abs() <= 1e-9 && dc < best_c) {
                best = i;
                best_h = dh;
                best_c = dc;
            }
        }
        best
    };
    if let Some(j) = (0..pred.len()).find(|&j| inner[j].contains(p))
        && (0..j).all(|i| outer[i].far(p) || pred[i].1.distance_sq_unless_beyond(p, 1e-9) > 1e-9)
    {
        return resume(j + 1, j, 0.0, d2(pred[j].0, p));
    }
    resume(0, 0, f64::INFINITY, f64::INFINITY)
}

/// Below this best squared distance a hull whose [`OuterRows`] call the point far cannot win in
/// [`nearest_track`]: its squared distance exceeds `0.99 MARGIN^2` (`9.9e-7`), more than this
/// plus the 1e-9 of a tie.
const FAR_BEST: f64 = 0.5e-6;

/// Whether `p` lies within `d` px of hull `h` (always for `d` = 0: the
/// stray-point rule off).
fn stray_near(h: &Hull, p: [f64; 2], d: f64) -> bool {
    d <= 0.0 || h.within(p, d)
}

/// Points this near the sensor's border (on either axis, in pixels) touch it, for
/// [`entering_parts`].
const BORDER_PX: f64 = 2.0;

/// Whether point `p` lies within [`BORDER_PX`] of the sensor's border.
fn at_border(p: [f64; 2], res: Resolution) -> bool {
    let (w, h) = (f64::from(res.width), f64::from(res.height));
    p[0] < BORDER_PX || p[1] < BORDER_PX || p[0] > w - 1.0 - BORDER_PX || p[1] > h - 1.0 - BORDER_PX
}

/// Whether hull `h`'s bounding box comes within [`BORDER_PX`] of the sensor's border.
fn near_border(h: &Hull, res: Resolution) -> bool {
    let [x0, y0, x1, y1] = h.bbox();
    at_border([x0, y0], res) || at_border([x1, y1], res)
}

/// The linked components (`comp`, as [`components`] numbers them) of a cluster's `members` that
/// are an object entering the view beside the cluster's own (step 4): not the cluster's main
/// component ([`dominant`]), at least [`NEW_TRACK_MIN_POINTS`] of its points, one of them within
/// [`BORDER_PX`] of the sensor's border, and none within `reach` of `hull` (the predicted hull of
/// the cluster's track; `None`: the cluster has none). In order of first appearance in `members`.
fn entering_parts(
    comp: &[u32],
    members: &[usize],
    pts: &[[f64; 2]],
    res: Resolution,
    hull: Option<&Hull>,
    reach: f64,
) -> Vec<u32> {
    let Some(main) = dominant(comp, members) else { return Vec::new() };
    // (component, points, touches the border, within reach of the hull); few entries
    let mut parts: Vec<(u32, usize, bool, bool)> = Vec::new();
    for &i in members.iter().filter(|&&i| comp[i] != u32::MAX && comp[i] != main) {
        let (border, near) = (at_border(pts[i], res), hull.is_some_and(|hl| hl.within(pts[i], reach)));
        match parts.iter_mut().find(|e| e.0 == comp[i]) {
            Some(e) => {
                e.1 += 1;
                e.2 |= border;
                e.3 |= near;
            }
            None => parts.push((comp[i], 1, border, near)),
        }
    }
    parts.into_iter().filter(|e| e.1 >= NEW_TRACK_MIN_POINTS && e.2 && !e.3).map(|e| e.0).collect()
}

fn pair_key(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

#[inline]
fn d2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

#[inline]
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    d2(a, b).sqrt()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The integer fast paths give what `f64::round`, `f64::floor` and `f64::fract` would, on
    /// halves, near-halves, signed zeros, both sides of 2^52 and 2^63, infinities and NaN.
    #[test]
    fn integer_rounding_matches_std() {
        let reference_pixel = |v: f64, n: usize| {
            let x = v.round();
            (x >= 0.0 && (x as i64) < n as i64).then_some(x as usize)
        };
        let mut vals = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            0.49999999999999994,
            -0.49999999999999994,
            1.5,
            2.5,
            -1.5,
            345.5,
            345.49999999999994,
            346.0,
            F64_ALL_INTEGERS,
            F64_ALL_INTEGERS - 0.5,
            -F64_ALL_INTEGERS + 0.5,
            2f64.powi(63),
            -(2f64.powi(63)),
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        let mut state = 11u64;
        for _ in 0..20_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            vals.push((u - 0.3) * 500.0);
            vals.push(((u - 0.5) * 1000.0).round() + 0.5);
            vals.push(f64::from_bits(state));
        }
        for &v in &vals {
            for n in [1, 346, 65535] {
                assert_eq!(pixel_of(v, n), reference_pixel(v, n), "pixel of {v:e} on {n}");
            }
            let f = floor_exact(v);
            assert!(f.to_bits() == v.floor().to_bits() || (f.is_nan() && v.is_nan()), "floor {v:e}");
            assert_eq!(is_whole(v), v.fract() == 0.0, "whole {v:e}");
        }
    }

    /// `nearest_track` with its fast paths picks what the plain rule picks (every hull measured
    /// in full unless its box is clearly farther than the best): two to four hulls, overlapping,
    /// nested, touching and apart, at fractional offsets, on every pixel around them.
    #[test]
    fn nearest_track_matches_the_plain_rule() {
        let plain = |pred: &[([f64; 2], Hull)], boxes: &[[f64; 4]], p: [f64; 2]| {
            let (mut best, mut best_h, mut best_c) = (0, f64::INFINITY, f64::INFINITY);
            for (i, ((c, h), b)) in pred.iter().zip(boxes).enumerate() {
                let (bx, by) = ((b[0] - p[0]).max(p[0] - b[2]).max(0.0), (b[1] - p[1]).max(p[1] - b[3]).max(0.0));
                if bx * bx + by * by > best_h + 1e-6 {
                    continue;
                }
                let (dh, dc) = (h.distance_sq(p), d2(*c, p));
                if dh < best_h - 1e-9 || ((dh - best_h).abs() <= 1e-9 && dc < best_c) {
                    (best, best_h, best_c) = (i, dh, dc);
                }
            }
            best
        };
        let mut uniform = crate::test_rng::uniform(21u64);
        let mut points = 0;
        for case in 0..60 {
            let k = 2 + case % 3;
            let pred: Vec<([f64; 2], Hull)> = (0..k)
                .map(|m| {
                    // nested (same centre), touching (whole offsets) or overlapping blobs
                    let c = match case % 4 {
                        0 => [60.0, 60.0],
                        1 => [40.0 + 11.0 * m as f64, 60.0],
                        _ => [uniform(40.0, 80.0), uniform(40.0, 80.0)],
                    };
                    let side = [11, 5, 21][m % 3];
                    let h = Hull::from_points(&blob(c, side), 0.5).unwrap();
                    let (dx, dy) = if case % 5 == 0 { (0.5, 0.0) } else { (uniform(-2.0, 2.0), uniform(-2.0, 2.0)) };
                    ([c[0] + dx, c[1] + dy], h.translated(dx, dy))
                })
                .collect();
            let boxes: Vec<[f64; 4]> = pred.iter().map(|(_, h)| h.bbox()).collect();
            let inner: Vec<InnerRows> = pred.iter().map(|(_, h)| h.inner_rows()).collect();
            let outer: Vec<OuterRows> = pred.iter().map(|(_, h)| h.outer_rows()).collect();
            for y in 20..100 {
                for x in 20..100 {
                    for p in [[x as f64, y as f64], [x as f64 + 0.5, y as f64 - 0.25]] {
                        assert_eq!(
                            nearest_track(&pred, &boxes, &inner, &outer, p),
                            plain(&pred, &boxes, p),
                            "case {case}, {p:?}"
                        );
                        points += 1;
                    }
                }
            }
        }
        assert!(points > 100_000);
    }

    /// A plain Lloyd k-means for the unit tests (k-means++-free: cold starts
    /// take the points farthest apart), so this module is tested alone.
    pub(crate) struct Lloyd;

    impl Clusterer for Lloyd {
        fn fit(
            &mut self,
            points: &[[f64; 2]],
            k: usize,
            warm: Option<&[[f64; 2]]>,
            _seed: u64,
        ) -> Result<ClusterFit, TrackError> {
            let mut c: Vec<[f64; 2]> = match warm {
                Some(w) => w.to_vec(),
                None => {
                    let mut c = vec![points[0]];
                    while c.len() < k {
                        let far = points
                            .iter()
                            .max_by(|a, b| {
                                let da = c.iter().map(|q| d2(**a, *q)).fold(f64::INFINITY, f64::min);
                                let db = c.iter().map(|q| d2(**b, *q)).fold(f64::INFINITY, f64::min);
                                da.total_cmp(&db)
                            })
                            .unwrap();
                        c.push(*far);
                    }
                    c
                }
            };
            let mut labels = vec![0; points.len()];
            for _ in 0..50 {
                for (l, p) in labels.iter_mut().zip(points) {
                    *l = (0..k).min_by(|&a, &b| d2(*p, c[a]).total_cmp(&d2(*p, c[b]))).unwrap();
                }
                let mut s = vec![[0.0, 0.0, 0.0]; k];
                for (l, p) in labels.iter().zip(points) {
                    s[*l][0] += p[0];
                    s[*l][1] += p[1];
                    s[*l][2] += 1.0;
                }
                for (ci, si) in c.iter_mut().zip(&s) {
                    if si[2] > 0.0 {
                        *ci = [si[0] / si[2], si[1] / si[2]];
                    }
                }
            }
            Ok(ClusterFit { labels, centroids: c })
        }

        fn choose_k(&mut self, points: &[[f64; 2]], min: usize, max: usize, _seed: u64) -> Result<usize, TrackError> {
            // Count blobs separated by more than 10 px along x (test scenes are 1-D arrangements).
            let mut xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
            xs.sort_by(f64::total_cmp);
            let blobs = 1 + xs.windows(2).filter(|w| w[1] - w[0] > 10.0).count();
            Ok(blobs.clamp(min, max))
        }
    }

    /// The sensor of the unit tests' windows.
    pub(crate) const RES: Resolution = Resolution { width: 346, height: 260 };

    /// A filled square of side `s` px centred at `c`.
    pub(crate) fn blob(c: [f64; 2], s: i32) -> Vec<[f64; 2]> {
        let mut v = Vec::new();
        for dx in -s / 2..=s / 2 {
            for dy in -s / 2..=s / 2 {
                v.push([(c[0].round() as i32 + dx) as f64, (c[1].round() as i32 + dy) as f64]);
            }
        }
        v
    }

    /// The pixels of the rectangle x0..=x1 by y0..=y1, column by column.
    pub(crate) fn rect(x0: i32, x1: i32, y0: i32, y1: i32) -> Vec<[f64; 2]> {
        (x0..=x1).flat_map(|x| (y0..=y1).map(move |y| [f64::from(x), f64::from(y)])).collect()
    }

    /// Two squares moving towards each other along x at 3 px per window,
    /// crossing at window 20, each carrying its true id (1: from the left,
    /// 2: from the right; 0 for the pixels they share).
    fn crossing(t: usize) -> (Vec<[f64; 2]>, Vec<u32>) {
        let a = [20.0 + 3.0 * t as f64, 50.0];
        let b = [140.0 - 3.0 * t as f64, 54.0];
        let mut pts = Vec::new();
        let mut truth = Vec::new();
        for (id, c) in [(1, a), (2, b)] {
            for p in blob(c, 10) {
                if let Some(j) = pts.iter().position(|q| *q == p) {
                    truth[j] = 0; // shared pixel: ambiguous
                } else {
                    pts.push(p);
                    truth.push(id);
                }
            }
        }
        (pts, truth)
    }

    /// Window `t` of 10 ms (those of [`crossing`] and of the other scripted scenes) over `pts`.
    fn crossing_window(t: usize, pts: &[[f64; 2]]) -> WindowInput<'_> {
        WindowInput {
            index: t as u32,
            t_start_us: t as i64 * 10_000,
            t_end_us: (t as i64 + 1) * 10_000,
            points: pts,
            weights: None,
            times: None,
            arrival: None,
            resolution: RES,
        }
    }

    fn run(approach: Approach, clusters: ClusterCount) -> Vec<(WindowOutput, Vec<u32>)> {
        let params = TrackerParams { approach, clusters, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let mut out = Vec::new();
        for t in 0..41 {
            let (pts, truth) = crossing(t);
            out.push((tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap(), truth));
        }
        out
    }

    fn id_of_truth(o: &WindowOutput, truth: &[u32], want: u32) -> u32 {
        let mut n = [0usize; 8];
        for (l, t) in o.labels.iter().zip(truth) {
            if *t == want {
                n[*l as usize] += 1;
            }
        }
        (0..8).max_by_key(|&i| n[i]).unwrap() as u32
    }

    #[test]
    fn hybrid_keeps_ids_through_a_crossing_and_tracks_during_overlap() {
        let out = run(Approach::Hybrid, ClusterCount::Fixed(2));
        let first_a = id_of_truth(&out[0].0, &out[0].1, 1);
        let first_b = id_of_truth(&out[0].0, &out[0].1, 2);
        assert_ne!(first_a, first_b);
        let mut tracked = 0;
        for (o, truth) in &out {
            assert_eq!(id_of_truth(o, truth, 1), first_a, "window {}", o.objects[0].window);
            assert_eq!(id_of_truth(o, truth, 2), first_b, "window {}", o.objects[0].window);
            if o.objects.iter().all(|s| s.mode == TrackMode::Tracking) {
                tracked += 1;
                assert_eq!(o.overlaps.len(), 1);
            }
        }
        assert!(tracked >= 2, "tracking mode was used in {tracked} windows");
        // After the crossing, clustering resumed.
        assert!(out.last().unwrap().0.objects.iter().all(|s| s.mode == TrackMode::Clustering));
        // Velocity: 3 px per 10 ms window = 300 px/s.
        let v = out[5].0.objects.iter().find(|s| s.id == first_a).unwrap().velocity;
        assert!((v[0] - 300.0).abs() < 1.0 && v[1].abs() < 1.0, "{v:?}");
    }

    /// The windows next to an overlap measure no motion: in the window an overlap starts, each
    /// member takes back the velocity it had before its last clustered window (whose clusters
    /// touched), and in the first window clustered after it, the velocity it was tracked with
    /// stands.
    #[test]
    fn the_windows_next_to_an_overlap_do_not_update_velocities() {
        let out = run(Approach::Hybrid, ClusterCount::Fixed(2));
        let mode = |t: usize| out[t].0.objects[0].mode;
        let v = |t: usize| -> Vec<[f64; 2]> { out[t].0.objects.iter().map(|s| s.velocity).collect() };
        let start = (1..out.len()).find(|&t| mode(t) == TrackMode::Tracking).expect("an overlap");
        let end = (start..out.len()).find(|&t| mode(t) == TrackMode::Clustering).expect("its end");
        assert!(start >= 3 && out[start - 1].0.objects.iter().all(|s| s.mode == TrackMode::Clustering));
        assert_eq!(v(start), v(start - 2), "window {start}");
        assert_ne!(v(start - 1), v(start - 2), "window {}: the touching window updated them", start - 1);
        assert_eq!(v(end), v(end - 1), "window {end}");
    }

    /// A tracked pair whose objects are seen apart (two linked components of established size
    /// among the group's points) is clustered again in the next window, although the predicted
    /// hulls still overlap: one square of the crossing stops and turns back one window into the
    /// overlap, the other goes on; once they touch again, the overlap starts again.
    #[test]
    fn a_pair_seen_apart_is_clustered_again() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(2), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let mut outs = Vec::new();
        let mut start = None;
        for t in 0..30 {
            let (pts, truth) = match start {
                // square 2 back where it was 5 windows before the overlap started (7 empty columns
                // between the squares in the next window, 4 in the one after)
                Some(s) if t > s => {
                    let mut pts = blob([20.0 + 3.0 * t as f64, 50.0], 10);
                    let n = pts.len();
                    pts.extend(blob([140.0 - 3.0 * (s - 5) as f64, 54.0], 10));
                    let truth: Vec<u32> = (0..pts.len()).map(|i| if i < n { 1 } else { 2 }).collect();
                    (pts, truth)
                }
                _ => crossing(t),
            };
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            if start.is_none() && o.objects.iter().all(|s| s.mode == TrackMode::Tracking) {
                start = Some(t);
            }
            outs.push((o, truth));
            if start.is_some_and(|s| t == s + 3) {
                break;
            }
        }
        let s = start.expect("an overlap");
        let (last, truth) = &outs[s + 2];
        assert!(last.objects.iter().all(|o| o.mode == TrackMode::Clustering), "window {}", s + 2);
        assert!(last.overlaps.is_empty());
        let (a, b) = (id_of_truth(&outs[0].0, &outs[0].1, 1), id_of_truth(&outs[0].0, &outs[0].1, 2));
        assert_eq!((id_of_truth(last, truth, 1), id_of_truth(last, truth, 2)), (a, b));
        // Square 1 goes on into square 2, which stands: in window s + 2 their clusters touch (one
        // linked component), so the overlap starts again in the next window.
        let (next, truth) = &outs[s + 3];
        assert!(next.objects.iter().all(|o| o.mode == TrackMode::Tracking), "window {}", s + 3);
        assert_eq!((id_of_truth(next, truth, 1), id_of_truth(next, truth, 2)), (a, b));
    }

    #[test]
    fn regular_swaps_or_mixes_where_hybrid_does_not() {
        let score = |out: &[(WindowOutput, Vec<u32>)]| {
            let a = id_of_truth(&out[0].0, &out[0].1, 1);
            let b = id_of_truth(&out[0].0, &out[0].1, 2);
            let mut ok = 0;
            let mut n = 0;
            for (o, truth) in &out[17..24] {
                for (l, t) in o.labels.iter().zip(truth) {
                    if *t != 0 {
                        n += 1;
                        ok += usize::from((*t == 1 && *l == a) || (*t == 2 && *l == b));
                    }
                }
            }
            ok as f64 / n as f64
        };
        let h = score(&run(Approach::Hybrid, ClusterCount::Fixed(2)));
        let r = score(&run(Approach::Regular, ClusterCount::Fixed(2)));
        assert!(h > r, "hybrid {h} vs regular {r}");
        assert!(h > 0.9, "hybrid {h}");
        let rout = run(Approach::Regular, ClusterCount::Fixed(2));
        assert!(rout.iter().all(|(o, _)| o.objects.iter().all(|s| s.mode == TrackMode::Clustering)));
    }

    #[test]
    fn auto_k_starts_and_ends_tracks() {
        let params = TrackerParams { clusters: ClusterCount::Auto { min: 1, max: 4 }, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let mut ids_seen = Vec::new();
        for t in 0..20u32 {
            // Object 1 always; object 2 appears at t = 5 and leaves after t = 9.
            let mut pts = blob([30.0 + t as f64, 30.0], 6);
            if (5..10).contains(&t) {
                pts.extend(blob([150.0, 100.0 - t as f64], 6));
            }
            let w = WindowInput {
                index: t,
                t_start_us: t as i64 * 1000,
                t_end_us: t as i64 * 1000 + 1000,
                points: &pts,
                weights: None,
                times: None,
                arrival: None,
                resolution: RES,
            };
            let o = tr.step(&w, &mut Lloyd).unwrap();
            ids_seen.push(o.objects.iter().map(|s| s.id).collect::<Vec<_>>());
            if t == 15 {
                assert_eq!(o.ended, vec![2], "ends at its 6th window without points (max_missed = 5)");
            }
            assert!(o.labels.iter().all(|&l| l != 0));
        }
        assert_eq!(ids_seen[0], vec![1]);
        assert_eq!(ids_seen[5], vec![1, 2]);
        assert_eq!(ids_seen[14], vec![1, 2]);
        assert_eq!(ids_seen[15], vec![1]);
        assert_eq!(ids_seen[19], vec![1]);
    }

    /// Automatic k: when an object enters while the chosen k stays at the tracks' number, the
    /// warm fit that gives it a track's cluster and merges that track's object with another's
    /// is fitted again with one cluster more (two tracks each holding an established object's
    /// points of one cluster, points the other's hull does not hold): both keep their ids.
    #[test]
    fn auto_k_refits_when_two_tracks_objects_fall_in_one_cluster() {
        let params = TrackerParams { clusters: ClusterCount::Auto { min: 1, max: 4 }, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        for t in 0..8 {
            // A (id 1) and B (id 2) 40 px apart; from t = 5 a large C below B, within B's
            // columns (the test clusterer's choose_k counts blobs along x: still 2). From the
            // warm seeds C first joins B's cluster, whose centroid then draws C's way and leaves
            // B to A's.
            let (a, b) = (blob([100.0, 50.0], 10), blob([140.0, 50.0], 10));
            let mut pts = [a.clone(), b.clone()].concat();
            if t >= 5 {
                pts.extend(blob([150.0, 120.0], 30));
            }
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            let (la, lb) = (&o.labels[..a.len()], &o.labels[a.len()..a.len() + b.len()]);
            assert!(la.iter().all(|&l| l == 1), "window {t}: A's points {:?}", &la[..5]);
            assert!(lb.iter().all(|&l| l == 2), "window {t}: B's points {:?}", &lb[..5]);
            if t >= 5 {
                assert!(o.labels[a.len() + b.len()..].iter().all(|&l| l == 3), "window {t}: C is a new object");
            }
        }
    }

    /// Automatic k: with `confirm_windows = 2` a one-window clump gets no id (its points are
    /// labelled 0, it is never reported, not even as ended), and an object that stays gets the
    /// next id from its second window on; with 1 the clump is a track that coasts `max_missed`
    /// windows.
    #[test]
    fn auto_k_tentative_tracks() {
        for confirm in [1, 2] {
            let params = TrackerParams {
                clusters: ClusterCount::Auto { min: 1, max: 4 },
                confirm_windows: confirm,
                ..TrackerParams::default()
            };
            let mut tr = Tracker::new(params, 0).unwrap();
            for t in 0..14u32 {
                // Object 1 always; a clump in window 3 only; an object from window 10 on.
                let mut pts = blob([30.0 + f64::from(t), 30.0], 6);
                let first = pts.len();
                if t == 3 {
                    pts.extend(blob([150.0, 100.0], 6));
                }
                if t >= 10 {
                    pts.extend(blob([250.0, 60.0 + f64::from(t)], 6));
                }
                let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
                let ids: Vec<u32> = o.objects.iter().map(|s| s.id).collect();
                assert!(o.labels[..first].iter().all(|&l| l == 1), "confirm {confirm}, window {t}");
                let rest: Vec<u32> = o.labels[first..].to_vec();
                match (confirm, t) {
                    (1, 3) => assert!(ids == [1, 2] && rest.iter().all(|&l| l == 2)),
                    (1, 4..=8) => assert!(ids == [1, 2] && o.ended.is_empty()),
                    // its 6th window without points
                    (1, 9) => assert!(ids == [1] && o.ended == [2]),
                    (1, 10..) => assert!(ids == [1, 3] && rest.iter().all(|&l| l == 3), "window {t}: {ids:?}"),
                    (2, 3) => assert!(ids == [1] && rest.iter().all(|&l| l == 0) && o.ended.is_empty()),
                    (2, 10) => assert!(ids == [1] && rest.iter().all(|&l| l == 0), "{ids:?}"),
                    (2, 11..) => assert!(ids == [1, 2] && rest.iter().all(|&l| l == 2), "window {t}: {ids:?}"),
                    _ => assert!(ids == [1] && o.ended.is_empty() && rest.is_empty(), "confirm {confirm}, window {t}"),
                }
            }
        }
        let bad = TrackerParams { confirm_windows: 0, ..TrackerParams::default() };
        assert!(Tracker::new(bad, 0).is_err());
    }

    /// Automatic k's warm fits are gated: an object that enters while a clump's track coasts far
    /// away, the fit warm from both tracks, gets a new id, not the clump's.
    #[test]
    fn auto_k_warm_fits_are_gated() {
        let params = TrackerParams { clusters: ClusterCount::Auto { min: 1, max: 4 }, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        for t in 0..8u32 {
            let mut pts = blob([30.0 + f64::from(t), 30.0], 6);
            let first = pts.len();
            if t == 3 {
                pts.extend(blob([150.0, 100.0], 6));
            }
            if t >= 5 {
                pts.extend(blob([250.0, 60.0 + f64::from(t)], 6));
            }
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
            let ids: Vec<u32> = o.objects.iter().map(|s| s.id).collect();
            if t >= 5 {
                // the clump's track 2 still coasts (5 windows), 100 px from the new object
                assert_eq!(ids, [1, 2, 3], "window {t}");
                assert!(o.labels[first..].iter().all(|&l| l == 3), "window {t}");
            }
        }
    }

    /// One window of `pts` with the default tracker: its first `first` points (an object) take id
    /// 1, and the rest is either left unattributed with no second track (`false`) or all a second
    /// track's (`true`); anything else fails the calling test.
    fn the_rest_starts_a_track(pts: &[[f64; 2]], first: usize) -> bool {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        let o = tr.step(&crossing_window(0, pts), &mut Lloyd).unwrap();
        assert!(o.labels[..first].iter().all(|&l| l == 1), "the object's points");
        let rest = &o.labels[first..];
        if rest.iter().all(|&l| l == 0) {
            assert_eq!(o.objects.len(), 1, "no track for the rest");
            false
        } else {
            assert!(rest.iter().all(|&l| l == 2), "the rest is one track's");
            assert_eq!(o.objects.len(), 2);
            true
        }
    }

    /// Three clumps of 3 x 3 pixels 80 px apart (a third of the body points in one linked
    /// component, so the linked share passes): 27 body points over a hull of about 3,200 square
    /// pixels start no track (step 5's density); packed 10 px apart they are an object.
    #[test]
    fn a_sparse_cluster_starts_no_track() {
        for gap in [80.0, 10.0] {
            let mut pts = blob([50.0, 50.0], 10);
            let first = pts.len();
            for c in [[220.0, 120.0], [220.0 + gap, 120.0], [220.0, 120.0 + gap]] {
                pts.extend(blob(c, 2));
            }
            assert_eq!(the_rest_starts_a_track(&pts, first), gap < 50.0, "gap {gap}");
        }
    }

    /// `max_tracking_windows` counts the windows a pair has overlapped, not the windows one of
    /// its members has been tracked in a row: a long object crossed by one square and, while
    /// that one is still on it, by a second (a chain of two crossings, as `crowd`'s hand meeting
    /// the other hand and then the box, with automatic k) is tracked to the end of the second
    /// crossing. Counted by the member (limit 24 here), the long object was forced back to
    /// clustering at its 24th tracked window, in the middle of the second crossing.
    #[test]
    fn the_tracking_limit_counts_a_pairs_own_windows() {
        let params = TrackerParams {
            clusters: ClusterCount::Auto { min: 1, max: 4 },
            max_tracking_windows: 24,
            ..TrackerParams::default()
        };
        let mut tr = Tracker::new(params, 0).unwrap();
        // a (31 x 11 px) still at x = 100; b and c (11 x 11) from the right at 2 px a window,
        // c 24 px behind b: each crossing lasts about 20 windows, the two together 33
        let at = |t: u32| [100.0, 140.0 - 2.0 * f64::from(t), 164.0 - 2.0 * f64::from(t)];
        let mut ids = [0u32; 3];
        let mut a_modes = Vec::new();
        let mut pairs_ac = 0;
        for t in 0..70 {
            let x = at(t);
            let mut pts = rect(85, 115, 55, 65);
            for q in blob([x[1], 60.0], 10).into_iter().chain(blob([x[2], 60.0], 10)) {
                if !pts.contains(&q) {
                    pts.push(q);
                }
            }
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
            let nearest = |x: f64| {
                let d = |s: &ObjectState| (s.centroid[0] - x).abs() + (s.centroid[1] - 60.0).abs();
                o.objects.iter().min_by(|p, q| d(p).total_cmp(&d(q))).unwrap()
            };
            for (id, &x0) in ids.iter_mut().zip(&x) {
                let s = nearest(x0);
                if t == 0 {
                    *id = s.id;
                }
                // (where two objects' centroids are within 6 px the nearest is ambiguous)
                let alone = x.iter().filter(|&&y| (y - x0).abs() < 6.0).count() == 1;
                if alone && (s.centroid[0] - x0).abs() < 3.0 {
                    assert_eq!(s.id, *id, "window {t}: the object at x = {x0} has id {}, not {id}", s.id);
                }
            }
            a_modes.push(o.objects.iter().find(|s| s.id == ids[0]).unwrap().mode);
            pairs_ac += o.overlaps.iter().filter(|p| pair_key(p.a, p.b) == pair_key(ids[0], ids[2])).count();
        }
        let first = a_modes.iter().position(|&m| m == TrackMode::Tracking).unwrap();
        let last = a_modes.iter().rposition(|&m| m == TrackMode::Tracking).unwrap();
        assert!(a_modes[first..=last].iter().all(|&m| m == TrackMode::Tracking), "{a_modes:?}");
        assert!(last - first >= 30, "a tracked in windows {first}..={last}");
        assert!(pairs_ac >= 20, "a and c overlapped in {pairs_ac} windows");
    }

    /// An object of two separate parts (a box's two edge bands, each its own linked component)
    /// keeps the part that comes to touch another, known-distinct object: the part was its
    /// track's in the last window, so it co-owns the other's component there. Before, the
    /// fragment rule gave the band to the other object (the component's only owner), and the
    /// box's centroid jumped to its far band (`crowd`'s box touching a hand at the end).
    #[test]
    fn a_separate_part_touching_another_object_stays_its_objects() {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        // the box: bands x 100..=105 and 114..=117 (y 50..=70), 8 px apart; the square comes
        // from the right at 2 px a window and stops 2 px from the right band
        let bands = [rect(100, 105, 50, 70), rect(114, 117, 50, 70)].concat();
        let right_band = 6 * 21..bands.len();
        let mut box_id = None;
        for t in 0..30 {
            let x0 = (160 - 2 * t).max(120);
            let mut pts = bands.clone();
            pts.extend(rect(x0, x0 + 19, 50, 69));
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
            let id = *box_id.get_or_insert(o.labels[0]);
            assert_ne!(id, 0);
            let band = &o.labels[right_band.clone()];
            let of_box = band.iter().filter(|&&l| l == id).count();
            assert!(
                of_box == band.len(),
                "window {t} (square at x = {x0}): {of_box} of the box's right band's {} points",
                band.len()
            );
            assert!(o.labels[bands.len()..].iter().all(|&l| l != id && l != 0), "window {t}");
        }
    }

    /// An unmatched cluster with fewer than a quarter of its body points inside a surface (6
    /// active pixels in their 5 x 5) starts no track: a clump of 2 x 2 px noise blocks 3 px apart
    /// (all body, one linked component, dense enough for the density rule) beside an object. The
    /// same clump of 3 x 3 px blocks (each block's centre sees 9) starts one.
    #[test]
    fn a_clump_of_small_blocks_starts_no_track() {
        for side in [2, 3] {
            let object = blob([60.0, 60.0], 10);
            let mut pts = object.clone();
            for i in 0..3 {
                for j in 0..3 {
                    let (x, y) = (200 + (side + 3) * i, 150 + (side + 3) * j);
                    pts.extend(rect(x, x + side - 1, y, y + side - 1));
                }
            }
            assert_eq!(the_rest_starts_a_track(&pts, object.len()), side == 3, "blocks of {side}");
        }
    }

    /// A cluster of clumps spread over a region (each 3 x 3, every point with active neighbours:
    /// it passes the scatter test) starts no track, its points stay label 0; the same points
    /// packed into one square do.
    #[test]
    fn a_cluster_of_scattered_clumps_starts_no_track() {
        for packed in [false, true] {
            let mut pts = blob([50.0, 50.0], 10);
            let first = pts.len();
            if packed {
                pts.extend(blob([250.0, 150.0], 8));
            } else {
                for i in 0..3 {
                    for j in 0..3 {
                        pts.extend(blob([220.0 + 25.0 * f64::from(i), 120.0 + 25.0 * f64::from(j)], 2));
                    }
                }
            }
            assert_eq!(the_rest_starts_a_track(&pts, first), packed, "packed {packed}");
        }
    }

    /// Fixed k: an object that leaves the view ends its track, an object that appears far from
    /// every track's prediction gets a new id (not the id of the slot's vanished object), and a
    /// few stray points start no track.
    #[test]
    fn fixed_k_ends_leaving_tracks_and_gives_entering_objects_new_ids() {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        let mut step = |t: u32, pts: &[[f64; 2]]| {
            let w = crossing_window(t as usize, pts);
            tr.step(&w, &mut Lloyd).unwrap()
        };
        let b = |t: u32| blob([100.0 + f64::from(t), 150.0], 10);
        // Object 1 moves right at 10 px per window, object 2 slowly.
        for t in 0..4 {
            let mut pts = blob([300.0 + 10.0 * f64::from(t), 60.0], 10);
            pts.extend(b(t));
            let o = step(t, &pts);
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t}");
        }
        // Object 1 is gone (its edge at x = 335 last seen): its track coasts to x = 340, still
        // on the sensor; two stray pixels start nothing.
        let mut pts = b(4);
        pts.extend([[10.0, 250.0], [200.0, 5.0]]);
        let o = step(4, &pts);
        assert!(o.ended.is_empty());
        assert_eq!(
            o.objects.iter().map(|s| (s.id, s.mode)).collect::<Vec<_>>(),
            [(1, TrackMode::Tracking), (2, TrackMode::Clustering)]
        );
        assert_eq!(&o.labels[o.labels.len() - 2..], &[0, 0]);
        // Its track coasts off the sensor and ends; a third object entering at the left gets a
        // new id.
        let mut pts = b(5);
        pts.extend(blob([8.0, 60.0], 10));
        let o = step(5, &pts);
        assert_eq!(o.ended, vec![1]);
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![2, 3]);
        // Object 3 vanishes mid-sensor (it stopped: no events) and object 4 appears 150 px
        // away: the slot's coasting track is no claim on it, so it ends and 4 gets a new id.
        let o = step(6, &b(6));
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![2, 3]);
        let mut pts = b(7);
        pts.extend(blob([160.0, 40.0], 10));
        let o = step(7, &pts);
        assert_eq!(o.ended, vec![3]);
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![2, 4]);
        assert!(o.labels[..b(7).len()].iter().all(|&l| l == 2));
        assert!(o.labels[b(7).len()..].iter().all(|&l| l == 4));
        // One window without object 4, while a fifth object appears far away: track 4 has missed
        // one window only, so it keeps its slot and the newcomer's points stay unattributed; then
        // object 4 is back where it was last seen and keeps its id.
        let mut pts = b(8);
        pts.extend(blob([300.0, 220.0], 10));
        let o = step(8, &pts);
        assert!(o.ended.is_empty());
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![2, 4]);
        assert!(o.labels[b(8).len()..].iter().all(|&l| l == 0));
        let mut pts = b(9);
        pts.extend(blob([160.0, 40.0], 10));
        let o = step(9, &pts);
        assert_eq!(
            o.objects.iter().map(|s| (s.id, s.mode)).collect::<Vec<_>>(),
            [(2, TrackMode::Clustering), (4, TrackMode::Clustering)]
        );
        assert!(o.labels[b(9).len()..].iter().all(|&l| l == 4));
    }

    /// While the crossing squares are tracked, a small object 150 px away (nearest to one of the
    /// grouped hulls, as every point is) is beyond their reach: label 0, and not counted as the
    /// track's points; the ids still hold.
    #[test]
    fn points_beyond_a_tracked_groups_reach_are_no_ones() {
        let plain = run(Approach::Hybrid, ClusterCount::Fixed(2));
        let params = TrackerParams { clusters: ClusterCount::Fixed(2), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let far = blob([80.0, 200.0], 4);
        let mut tracked = 0;
        for (t, (o0, truth)) in plain.iter().enumerate() {
            let (mut pts, _) = crossing(t);
            let n = pts.len();
            // the far object appears in the windows the plain run tracked
            let grouped = o0.objects.iter().all(|s| s.mode == TrackMode::Tracking);
            if grouped {
                pts.extend(&far);
            }
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            assert_eq!(o.labels[..n], o0.labels[..], "window {t}");
            assert_eq!(id_of_truth(&o, truth, 1), id_of_truth(o0, truth, 1), "window {t}");
            if grouped {
                tracked += 1;
                assert!(o.labels[n..].iter().all(|&l| l == 0), "window {t}: {:?}", &o.labels[n..]);
                assert_eq!(o.counts, o0.counts, "window {t}");
            }
        }
        assert!(tracked >= 2);
    }

    /// While the crossing squares are tracked, A has a strip downwards, and a third object C
    /// (free, clustered) rises towards it: each window more of the strip lies nearer C's
    /// predicted hull than the pair's. The strip's pixels that A's previous pixels, moved by its
    /// displacement, hold (and C's do not) stay the pair's (step 3): none of A's strip pixels
    /// goes to C in the next window.
    #[test]
    fn a_tracked_objects_strip_nearer_a_free_objects_hull_stays_its_own() {
        let plain = run(Approach::Hybrid, ClusterCount::Fixed(2));
        let params = TrackerParams { clusters: ClusterCount::Fixed(3), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let mut first = None;
        let mut checked = 0;
        let mut last: Option<Vec<u32>> = None;
        for (t, (o0, _)) in plain.iter().enumerate() {
            let (mut pts, _) = crossing(t);
            let n = pts.len();
            let grouped = o0.objects.iter().all(|s| s.mode == TrackMode::Tracking);
            if grouped && first.is_none() {
                first = Some(t);
            }
            // A's centre (20 + 3 t, 50); the strip: columns x - 5..=x - 3 (A's left edge, away
            // from B, which comes from the right) below A, rows 56..=85
            // (column by column: pixel j of a window is pixel j of the next, moved with A)
            let ax = 20 + 3 * t as i32;
            let strip = if first.is_some() { rect(ax - 5, ax - 3, 56, 85) } else { Vec::new() };
            pts.extend(&strip);
            // C: a 10 px square below the strip, its top at row 90, rising by 4 px a window once
            // the pair is tracked
            let rise = first.map_or(0.0, |f| 4.0 * (t - f) as f64);
            pts.extend(blob([(ax - 4) as f64, 95.0 - rise], 10));
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            let s = o.labels[n..n + strip.len()].to_vec();
            if let Some(prev) = last.as_ref().filter(|_| grouped) {
                for (j, (&p, &l)) in prev.iter().zip(&s).enumerate() {
                    assert!(!(p == 1 && l == 3), "window {t}: A's strip pixel {j} went to C");
                }
                checked += 1;
            }
            last = (!strip.is_empty()).then_some(s);
        }
        assert!(checked >= 2, "{checked}");
    }

    /// Fixed k: an object that stood at the left border and vanished there (its velocity about
    /// 0, so its coasted centroid stays on the sensor) ends once it has had no point for more than
    /// `max_missed` windows at the border; an object entering there later is a new object, not
    /// the one that vanished.
    #[test]
    fn a_track_lost_at_the_border_ends_with_fixed_k() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(2), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let a = blob([250.0, 100.0], 10);
        let mut b_id = None;
        let mut ended = Vec::new();
        for t in 0..26 {
            let mut pts = a.clone();
            let n = pts.len();
            match t {
                0..=9 => pts.extend(blob([6.0, 100.0], 10)),
                21.. => pts.extend(blob([8.0 + 3.0 * (t - 21) as f64, 100.0], 10)),
                _ => {}
            }
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            ended.extend(o.ended.iter().copied());
            let other = &o.labels[n..];
            if t == 0 {
                b_id = other.first().copied();
            }
            if t >= 21 {
                assert!(other.iter().all(|&l| l != 0 && Some(l) != b_id), "window {t}: {:?}", &other[..3]);
            }
        }
        assert!(b_id.is_some_and(|b| ended.contains(&b)), "{b_id:?} ended: {ended:?}");
    }

    /// An object leaving at the left border (3 px per window: 300 px/s) whose last sliver in view
    /// came back after a window without points keeps its velocity (re-acquired at the border, the
    /// sliver's centroid is no measurement of its motion): its track is predicted off the sensor
    /// and ends two windows later, not after coasting at the border.
    #[test]
    fn a_leaving_objects_sliver_back_at_the_border_keeps_its_velocity() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(2), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let a = blob([250.0, 100.0], 10);
        let mut b_id = None;
        let mut ended_at = None;
        for t in 0..20 {
            let mut pts = a.clone();
            let n = pts.len();
            match t {
                0..=9 => pts.extend(blob([40.0 - 3.0 * t as f64, 100.0], 10)),
                11 => pts.extend(rect(0, 1, 95, 105)),
                _ => {}
            }
            let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
            if t == 0 {
                b_id = o.labels[n..].first().copied();
            }
            if t == 11 {
                let b = o.objects.iter().find(|s| Some(s.id) == b_id).expect("the sliver keeps its id");
                assert!(b.velocity[0] < -200.0, "{:?}", b.velocity);
            }
            if ended_at.is_none() && o.ended.iter().any(|&e| Some(e) == b_id) {
                ended_at = Some(t);
            }
        }
        assert!(ended_at.is_some_and(|t| t <= 14), "{b_id:?} ended at {ended_at:?}");
    }

    /// Two known-distinct objects that come to touch share a linked component; each is cut in two
    /// halves, and the owners are the halves the assignment matched (the right half of each);
    /// the points of the other halves go by the motion-compensated vote: B's left half, nearer
    /// A's owner than B's by centroid at its left columns, stays B's. (By nearest centroid alone
    /// those columns went to A: `cars` k = 5.)
    #[test]
    fn touching_objects_keep_their_points_by_the_vote() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(4), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        // A stands at x 80..=110, y 95..=105; B moves left 4 px per window in the lane below
        // (y 107..=117) until it touches A's corner (x 111..=141) in the last window.
        let a = rect(80, 110, 95, 105);
        let last: u32 = 6;
        for t in 0..=last {
            let x0 = 111 + 4 * (last - t) as i32;
            let b = rect(x0, x0 + 30, 107, 117);
            let pts: Vec<[f64; 2]> = a.iter().chain(&b).copied().collect();
            let w = crossing_window(t as usize, &pts);
            // each object cut in two halves
            let cuts = vec![95.0, f64::from(x0), f64::from(x0 + 15)];
            let o = tr.step(&w, &mut Bands(cuts)).unwrap();
            let (la, lb) = o.labels.split_at(a.len());
            assert!(la.iter().all(|&l| l == 1), "window {t}: A {la:?}");
            assert!(lb.iter().all(|&l| l == 2), "window {t}: B {lb:?}");
        }
    }

    /// Two known-distinct objects that touch, each cluster an owner of their linked component
    /// but the cut between them inside the larger one (k-means' halfway boundary between a large
    /// object's centroid and a small one's): the owners' own points go by the vote too, so the
    /// larger one's columns beyond the cut stay its own. (Kept by cluster, they took the smaller
    /// one's id: `crowd`, a hand and the box after their overlap.)
    #[test]
    fn touching_owners_points_go_by_the_vote() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(2), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        // A stands at x 60..=110; B, 11 px wide, moves left 4 px per window until it touches A.
        let a = rect(60, 110, 95, 105);
        let last: u32 = 6;
        for t in 0..=last {
            let x0 = 111 + 4 * (last - t) as i32;
            let pts: Vec<[f64; 2]> = a.iter().chain(&rect(x0, x0 + 10, 95, 105)).copied().collect();
            let cut = if t == last { 100.0 } else { f64::from(x0) };
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Bands(vec![cut])).unwrap();
            let (la, lb) = o.labels.split_at(a.len());
            let wrong = la.iter().filter(|&&l| l != 1).count() + lb.iter().filter(|&&l| l != 2).count();
            assert_eq!(wrong, 0, "window {t}: points of A not 1 or of B not 2");
        }
    }

    /// Windows 0-4 of the leaving scenes (default parameters, k = 2): object 1, an 11 x 11
    /// square, moves right at 10 px per window (windows of 10 ms: 1000 px/s), x 295..=305 at
    /// window 0 to 335..=345 at 4, beside object 2, a square standing at (100, 150); ids 1 and 2
    /// in every window. Returns object 1's velocity after window 4 and object 2's points.
    fn leave_right(tr: &mut Tracker) -> ([f64; 2], Vec<[f64; 2]>) {
        let b = blob([100.0, 150.0], 10);
        let mut v4 = [0.0; 2];
        for t in 0..5u32 {
            let mut pts = blob([300.0 + 10.0 * f64::from(t), 60.0], 10);
            pts.extend(&b);
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t}");
            v4 = o.objects[0].velocity;
        }
        assert!(v4[0] > 900.0, "{v4:?}");
        (v4, b)
    }

    /// A car leaving at the right border: its last column in view keeps its id (its velocity
    /// standing), its track is then predicted off the sensor and does not take a second car
    /// entering 40 px below (within the gate of its last-seen hull): the leaving track ends and
    /// the newcomer gets a new id.
    #[test]
    fn a_leaving_track_does_not_take_an_object_entering_beside_it() {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        let (v4, b) = leave_right(&mut tr);
        let mut step = |t: u32, pts: &[[f64; 2]]| {
            let w = crossing_window(t as usize, pts);
            tr.step(&w, &mut Lloyd).unwrap()
        };
        // Window 5: its last column in view (x = 345), on its predicted hull: still object 1.
        let mut pts: Vec<[f64; 2]> = (55..=65).map(|y| [345.0, f64::from(y)]).collect();
        let n = pts.len();
        pts.extend(&b);
        let o = step(5, &pts);
        assert!(o.labels[..n].iter().all(|&l| l == 1), "{:?}", &o.labels[..n]);
        // That column's centroid is no measurement of its motion: the velocity stands.
        assert_eq!(o.objects[0].velocity, v4);
        // Window 6: object 3 enters at the right border 40 px below; track 1 (predicted at x = 360,
        // off the sensor) does not take it, gets no point and ends; object 3 has a new id, and keeps
        // it in window 7.
        let c = |t: u32| -> Vec<[f64; 2]> { blob([341.0 - f64::from(t - 6), 100.0], 8) };
        for t in [6, 7] {
            let mut pts = c(t);
            let n = pts.len();
            pts.extend(&b);
            let o = step(t, &pts);
            assert_eq!(o.ended, if t == 6 { vec![1] } else { vec![] }, "window {t}");
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![2, 3], "window {t}");
            assert!(o.labels[..n].iter().all(|&l| l == 3), "window {t}: {:?}", &o.labels[..n]);
        }
    }

    /// A car leaving at the right border whose last part in view lags behind its prediction (the
    /// visible part of a leaving object slows, its prediction does not): the part is on the path
    /// its predicted hull swept along its velocity, so it keeps the car's id. (Matched only on the
    /// predicted hull, it was an unmatched cluster: label 0 with k = 2 here, a new id on `cars`.)
    #[test]
    fn a_leaving_objects_last_part_behind_its_prediction_keeps_its_id() {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        let (_, b) = leave_right(&mut tr);
        // Window 5: predicted at x 345..=355 (centroid 350, off the sensor); in view x 335..=339,
        // centroid 337, 8 px short of the predicted hull.
        let mut pts: Vec<[f64; 2]> = rect(335, 339, 55, 65);
        let n = pts.len();
        pts.extend(&b);
        let o = tr.step(&crossing_window(5, &pts), &mut Lloyd).unwrap();
        assert!(o.labels[..n].iter().all(|&l| l == 1), "{:?}", &o.labels[..n]);
        assert!(o.labels[n..].iter().all(|&l| l == 2));
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2]);
    }

    /// A clusterer that cuts the points into vertical bands at the given x positions (k = cuts
    /// + 1), whatever the points: it makes the clusterings k-means makes of objects in a row.
    struct Bands(Vec<f64>);

    impl Clusterer for Bands {
        fn fit(
            &mut self,
            points: &[[f64; 2]],
            k: usize,
            _warm: Option<&[[f64; 2]]>,
            _seed: u64,
        ) -> Result<ClusterFit, TrackError> {
            assert_eq!(k, self.0.len() + 1);
            let labels: Vec<usize> = points.iter().map(|p| self.0.iter().filter(|&&c| p[0] >= c).count()).collect();
            let centroids = (0..k)
                .map(|c| {
                    let m: Vec<[f64; 2]> =
                        points.iter().zip(&labels).filter(|(_, l)| **l == c).map(|(p, _)| *p).collect();
                    centroid(&m, None).unwrap_or([0.0, 0.0])
                })
                .collect();
            Ok(ClusterFit { labels, centroids })
        }

        fn choose_k(
            &mut self,
            _points: &[[f64; 2]],
            _min: usize,
            _max: usize,
            _seed: u64,
        ) -> Result<usize, TrackError> {
            Ok(self.0.len() + 1)
        }
    }

    /// Automatic k: an object leaving at the right border, whose last part in view the fit gave
    /// to another object's cluster (the band clusterer's cut beyond the sensor), is that part's
    /// object by its predicted hull (step 4's entering parts): it keeps its id, and no new track
    /// starts.
    #[test]
    fn a_leaving_objects_last_part_in_anothers_cluster_keeps_its_id() {
        // (at most 2 clusters: with more, the fit that merged the part with A would be made
        // again with 3, which the band clusterer cannot make)
        let params = TrackerParams { clusters: ClusterCount::Auto { min: 1, max: 2 }, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        let a = blob([100.0, 60.0], 20);
        for t in 0..4 {
            let pts: Vec<[f64; 2]> = a.iter().copied().chain(blob([300.0 + 10.0 * t as f64, 60.0], 20)).collect();
            let o = tr.step(&crossing_window(t, &pts), &mut Bands(vec![200.0])).unwrap();
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t}");
        }
        // window 4: predicted at x 330..=350; in view x 338..=345
        let part: Vec<[f64; 2]> = rect(338, 345, 50, 70);
        let pts: Vec<[f64; 2]> = a.iter().copied().chain(part.iter().copied()).collect();
        let o = tr.step(&crossing_window(4, &pts), &mut Bands(vec![400.0])).unwrap();
        assert!(o.labels[..a.len()].iter().all(|&l| l == 1));
        assert!(o.labels[a.len()..].iter().all(|&l| l == 2), "{:?}", &o.labels[a.len()..]);
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2]);
    }

    /// An object entering at the top border beside another whose cluster k-means gave its first
    /// points (a strip 48 px above that object's hull, here the band clusterer's cut): with a slot
    /// free (k = 3, two objects), the strip is a new object under a new id, and the object beside
    /// it keeps its own; with no slot (k = 2, both tracks seen) it is no object's (label 0), not
    /// the other's; away from the border, or within reach of the object's predicted hull, it
    /// stays in the cluster k-means gave it to.
    #[test]
    fn an_object_entering_beside_another_gets_a_new_id() {
        let (a, b) = (blob([100.0, 60.0], 20), blob([250.0, 150.0], 20));
        // 3 rows of 21 pixels, x 95..=115, from row `y0` down
        let strip = |y0: i32| -> Vec<[f64; 2]> {
            (y0..y0 + 3).flat_map(|y| (95..=115).map(move |x| [f64::from(x), f64::from(y)])).collect()
        };
        let labels_of = |k: usize, y0: i32| -> (Vec<u32>, Vec<u32>) {
            let params = TrackerParams { clusters: ClusterCount::Fixed(k), ..TrackerParams::default() };
            let mut tr = Tracker::new(params, 0).unwrap();
            let cuts = if k == 3 { vec![180.0, 300.0] } else { vec![180.0] };
            let ab: Vec<[f64; 2]> = a.iter().chain(&b).copied().collect();
            for t in 0..3 {
                let o = tr.step(&crossing_window(t, &ab), &mut Bands(cuts.clone())).unwrap();
                assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t}");
            }
            let pts: Vec<[f64; 2]> = ab.iter().copied().chain(strip(y0)).collect();
            let o = tr.step(&crossing_window(3, &pts), &mut Bands(cuts)).unwrap();
            (o.labels[..ab.len()].to_vec(), o.labels[ab.len()..].to_vec())
        };
        let (objects, entering) = labels_of(3, 0);
        assert!(entering.iter().all(|&l| l == 3), "{entering:?}");
        assert!(objects[..a.len()].iter().all(|&l| l == 1) && objects[a.len()..].iter().all(|&l| l == 2));
        let (objects, entering) = labels_of(2, 0);
        assert!(entering.iter().all(|&l| l == 0), "no slot: {entering:?}");
        assert!(objects[..a.len()].iter().all(|&l| l == 1) && objects[a.len()..].iter().all(|&l| l == 2));
        // away from the border (rows 5-7); within half the gate (30 px) of A's hull
        for y0 in [5, 25] {
            let (_, entering) = labels_of(3, y0);
            assert!(entering.iter().all(|&l| l == 1), "rows from {y0}: {entering:?}");
        }
    }

    /// The fragment rule's component owners: with a fixed k above the objects in view, a cluster
    /// that straddles two objects 14 px apart (the right part of one square, the left part of the
    /// other) is cut between them, and each square is one object under one id in every window.
    /// (Merged whole into the square it lies mostly in, as the rule first did, that square's
    /// object took four columns of the other: on `cars` an overtaking car's track then lost its
    /// car.)
    /// Two squares side by side when first seen, moving apart at 150 px/s each, joined by a
    /// bridge of points 3 px high (so one linked component throughout: one track): the motion
    /// split (step 5) gives them two ids within a few windows, kept to the end; without it they
    /// stay one object.
    #[test]
    fn touching_objects_that_move_apart_split() {
        // (points, truth: 1 the left square, 2 the right one, 0 the bridge)
        let scene = |t: usize| {
            let (a, b) = (100.0 - 1.5 * t as f64, 121.0 + 1.5 * t as f64);
            let (mut pts, mut truth) = (Vec::new(), Vec::new());
            for (id, c) in [(1, a), (2, b)] {
                let sq = blob([c, 100.0], 20);
                truth.extend(std::iter::repeat_n(id, sq.len()));
                pts.extend(sq);
            }
            let (x0, x1) = (a.round() as i32 + 11, b.round() as i32 - 11);
            for x in x0..=x1 {
                for y in 99..=101 {
                    pts.push([f64::from(x), f64::from(y)]);
                    truth.push(0);
                }
            }
            (pts, truth)
        };
        // the windows in which the two squares' majority ids differ
        let apart = |motion_split: bool| {
            let mut tr = Tracker::new(TrackerParams { motion_split, ..TrackerParams::default() }, 0).unwrap();
            let mut apart = Vec::new();
            for t in 0..20 {
                let (pts, truth) = scene(t);
                let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
                let (a, b) = (id_of_truth(&o, &truth, 1), id_of_truth(&o, &truth, 2));
                assert!(a > 0 && b > 0, "window {t}: both labelled");
                if a != b {
                    apart.push(t);
                }
            }
            apart
        };
        let on = apart(true);
        assert!(on.first().is_some_and(|&t| t <= 6), "split late or never: {on:?}");
        assert_eq!(on.len(), 20 - on[0], "once split, two ids to the end: {on:?}");
        assert!(apart(false).is_empty(), "without the split one object");
    }

    /// A 30 x 20 px box moving right at 2 px a window (k = 3, so spare clusters), whose last
    /// window shows only its front and rear edges, 5 px wide and 21 px apart (unlinked): the
    /// cluster of the edge the track does not take lies inside the box's predicted hull and
    /// starts no track (step 5).
    #[test]
    fn a_part_inside_a_prediction_starts_no_track() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(3), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        for t in 0..6 {
            let x0 = 100 + 2 * t;
            let pts = rect(x0, x0 + 30, 90, 110);
            let o = tr.step(&crossing_window(t as usize, &pts), &mut Lloyd).unwrap();
            assert_eq!(o.objects.len(), 1, "window {t}");
        }
        let x0 = 112;
        let (mut pts, rear) = (rect(x0 + 27, x0 + 31, 90, 110), rect(x0 + 1, x0 + 5, 90, 110));
        let n_front = pts.len();
        pts.extend(rear);
        let o = tr.step(&crossing_window(6, &pts), &mut Lloyd).unwrap();
        assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1], "no new track for the rear edge");
        // (the edge nearer the predicted centroid keeps the id; the other's points are no one's)
        let (front, rear) = o.labels.split_at(n_front);
        let whole = |ls: &[u32], id: u32| ls.iter().all(|&l| l == id);
        assert!(whole(front, 1) && whole(rear, 0) || whole(front, 0) && whole(rear, 1), "{front:?} {rear:?}");
    }

    #[test]
    fn a_cluster_straddling_two_objects_is_cut_between_them() {
        let params = TrackerParams { clusters: ClusterCount::Fixed(3), ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        // x 95..=105 and 120..=130; the bands x < 99 | 99..124 (7 columns of a, 4 of b) | >= 124
        let (a, b) = (blob([100.0, 100.0], 10), blob([125.0, 100.0], 10));
        let pts: Vec<[f64; 2]> = a.iter().chain(&b).copied().collect();
        for t in 0..3 {
            let w = crossing_window(t as usize, &pts);
            let o = tr.step(&w, &mut Bands(vec![99.0, 124.0])).unwrap();
            let (la, lb) = o.labels.split_at(a.len());
            assert!(la.iter().all(|&l| l == 1), "window {t}: {la:?}");
            assert!(lb.iter().all(|&l| l == 2), "window {t}: {lb:?}");
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t}");
        }
    }

    /// Automatic k never takes fewer clusters than the tracks seen last window whose predicted
    /// hulls hold an object's points: two objects that come within a few pixels (the test
    /// clusterer's choice of k then sees one blob) keep their own ids and points.
    #[test]
    fn auto_k_keeps_two_meeting_objects_apart() {
        let params = TrackerParams { clusters: ClusterCount::Auto { min: 1, max: 4 }, ..TrackerParams::default() };
        let mut tr = Tracker::new(params, 0).unwrap();
        for t in 0..12u32 {
            // 11 x 11 squares, their gap closing from 29 px by 4 px a window down to 5 px
            let gap = (29 - 4 * t as i32).max(5);
            let a = blob([100.0, 50.0], 10);
            let b = blob([100.0 + 11.0 + f64::from(gap), 50.0], 10);
            let mut pts = a.clone();
            pts.extend(&b);
            let w = crossing_window(t as usize, &pts);
            let o = tr.step(&w, &mut Lloyd).unwrap();
            assert_eq!(o.objects.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2], "window {t} (gap {gap})");
            assert!(o.labels[..a.len()].iter().all(|&l| l == 1), "window {t} (gap {gap})");
            assert!(o.labels[a.len()..].iter().all(|&l| l == 2), "window {t} (gap {gap})");
        }
    }

    #[test]
    fn empty_and_tiny_windows_and_bad_params() {
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        let w = |i: u32, p: &'static [[f64; 2]]| WindowInput {
            index: i,
            t_start_us: i as i64 * 10,
            t_end_us: i as i64 * 10 + 10,
            points: p,
            weights: None,
            times: None,
            arrival: None,
            resolution: RES,
        };
        let o = tr.step(&w(0, &[]), &mut Lloyd).unwrap();
        assert!(o.objects.is_empty() && o.labels.is_empty());
        // One point with k = 2: too few points to start a track, label 0.
        let o = tr.step(&w(1, &[[1.0, 1.0]]), &mut Lloyd).unwrap();
        assert!(o.objects.is_empty());
        assert_eq!(o.labels, vec![0]);
        // A 4 x 4 square: 16 points, one track made (too few points for the scatter test).
        let square: &'static [[f64; 2]] =
            Box::leak((0..16).map(|i| [f64::from(i % 4) + 1.0, f64::from(i / 4) + 1.0]).collect());
        let o = tr.step(&w(2, square), &mut Lloyd).unwrap();
        assert_eq!(o.labels, vec![1; 16]);
        let o = tr.step(&w(3, &[]), &mut Lloyd).unwrap();
        assert_eq!(o.objects.len(), 1);
        assert_eq!(o.objects[0].mode, TrackMode::Tracking);
        for bad in [
            TrackerParams { clusters: ClusterCount::Fixed(0), ..Default::default() },
            TrackerParams { clusters: ClusterCount::Auto { min: 3, max: 2 }, ..Default::default() },
            TrackerParams { clusters: ClusterCount::Fixed(MAX_CLUSTERS + 1), ..Default::default() },
            TrackerParams { clusters: ClusterCount::Auto { min: 1, max: MAX_CLUSTERS + 1 }, ..Default::default() },
            TrackerParams { overlap_enter: 0.1, overlap_exit: 0.2, ..Default::default() },
            TrackerParams { velocity_alpha: 1.5, ..Default::default() },
            TrackerParams { hull_buffer: f64::NAN, ..Default::default() },
        ] {
            assert!(Tracker::new(bad, 0).is_err());
        }
        let pts = [[0.0, 0.0]];
        let bad = WindowInput { weights: Some(&[1.0, 2.0]), ..w(4, &[]) };
        let bad = WindowInput { points: &pts, ..bad };
        assert!(matches!(tr.step(&bad, &mut Lloyd), Err(TrackError::WeightsLength { .. })));
        let bad = WindowInput { points: &pts, times: Some(&[1.0, 2.0]), ..w(4, &[]) };
        let e = tr.step(&bad, &mut Lloyd).unwrap_err();
        assert!(matches!(e, TrackError::TimesLength { times: 2, .. }), "{e}");
        let bad = WindowInput { points: &pts, arrival: Some(&[]), ..w(4, &[]) };
        let e = tr.step(&bad, &mut Lloyd).unwrap_err();
        assert!(matches!(e, TrackError::TimesLength { times: 0, .. }), "{e}");
        // a window of NaN points is refused, naming the point (it would have no hull)
        let nan = [[1.0, 2.0], [f64::NAN, 3.0], [f64::NAN, f64::NAN]];
        let e = tr.step(&WindowInput { points: &nan, ..w(5, &[]) }, &mut Lloyd).unwrap_err();
        assert!(matches!(e, TrackError::NonFinitePoint { index: 1, .. }), "{e}");
        assert!(e.to_string().contains("point 1"), "{e}");
    }

    #[test]
    fn windows_with_one_kind_of_point_times_run() {
        // The crossing scene with the points' mean times in even windows and their first times
        // only in odd ones (a caller that has one or the other): every window's flow reads the
        // per-pixel indices of its own points, filled for either kind (while the blobs merge a
        // window holds fewer points than the one before; indices left from it would point past
        // this window's times).
        let mut tr = Tracker::new(TrackerParams::default(), 0).unwrap();
        for t in 0..40 {
            let (pts, _) = crossing(t);
            let times: Vec<f64> = pts.iter().map(|p| 1000.0 + 100.0 * p[0]).collect();
            let w = crossing_window(t, &pts);
            let w = if t % 2 == 0 {
                WindowInput { times: Some(&times), ..w }
            } else {
                WindowInput { arrival: Some(&times), ..w }
            };
            tr.step(&w, &mut Lloyd).unwrap();
        }
    }

    #[test]
    fn scattered_clusters_are_not_objects() {
        // k = 2: one 10 x 10 object and 40 isolated pixels scattered far from it
        // (no two of them adjacent): the second cluster is scatter, its points
        // stay unattributed and no second track starts; with the test off it
        // is an object.
        let mut pts = blob([30.0, 30.0], 10);
        let n_obj = pts.len();
        pts.extend((0..40).map(|i| [100.0 + 3.0 * (i % 8) as f64, 60.0 + 3.0 * (i / 8) as f64]));
        let mut occ = PixelGrid::default();
        occ.fill(RES, &pts);
        let obj: Vec<usize> = (0..n_obj).collect();
        let noise: Vec<usize> = (n_obj..pts.len()).collect();
        assert_eq!(occ.adjacent_fraction(&pts, &obj), 1.0);
        assert_eq!(occ.adjacent_fraction(&pts, &noise), 0.0);
        for (min_adjacent, tracks) in [(None, 1), (Some(0.5), 1), (Some(0.0), 2)] {
            // The body rule off: the fit sees the scattered pixels too.
            let params = TrackerParams { min_adjacent, body_neighbours: 0, ..TrackerParams::default() };
            let mut tr = Tracker::new(params, 0).unwrap();
            let w = crossing_window(0, &pts);
            let o = tr.step(&w, &mut Lloyd).unwrap();
            assert_eq!(o.objects.len(), tracks, "min_adjacent {min_adjacent:?}");
            assert!(o.labels[..n_obj].iter().all(|&l| l == 1));
            let unattributed = o.labels[n_obj..].iter().filter(|&&l| l == 0).count();
            assert_eq!(unattributed, if tracks == 1 { 40 } else { 0 });
        }
        assert!(Tracker::new(TrackerParams { min_adjacent: Some(1.5), ..Default::default() }, 0).is_err());
    }

    #[test]
    fn body_points_make_the_geometry_and_fragments_merge() {
        // An 11 x 11 object (x, y in 25..=35), an isolated pixel 2.5 px from
        // its hull, and 40 isolated pixels far from it.
        let mut pts = blob([30.0, 30.0], 11);
        pts.push([38.0, 30.0]);
        let n_obj = pts.len();
        pts.extend((0..40).map(|i| [100.0 + 3.0 * (i % 8) as f64, 60.0 + 3.0 * (i / 8) as f64]));
        let step = |params: TrackerParams| {
            let mut tr = Tracker::new(params, 0).unwrap();
            let w = crossing_window(0, &pts);
            tr.step(&w, &mut Lloyd).unwrap()
        };
        // Defaults: k = 2 is fitted to the object's points alone (the isolated
        // pixels are no body), which splits it; the two halves are linked, so
        // they are one object. The isolated pixels join the nearest cluster,
        // but the centroid and the hull are the object's, and those farther
        // than 3 px from its hull are strays (label 0).
        let o = step(TrackerParams::default());
        assert_eq!(o.objects.len(), 1);
        assert!(o.labels[..n_obj].iter().all(|&l| l == 1) && o.labels[n_obj..].iter().all(|&l| l == 0));
        assert_eq!(o.objects[0].centroid, [30.0, 30.0]);
        assert_eq!(Hull::from_ccw(o.objects[0].hull.clone()).bbox(), [24.5, 24.5, 35.5, 35.5]);
        let o = step(TrackerParams { stray_px: Some(0.0), ..TrackerParams::default() });
        assert!(o.labels.iter().all(|&l| l == 1), "the stray rule off");
        assert_eq!(o.objects[0].centroid, [30.0, 30.0]);
        // Without the fragment rule the two halves are two objects, both
        // inside the object.
        let o = step(TrackerParams { fragment_link_px: 0, ..TrackerParams::default() });
        assert_eq!(o.objects.len(), 2);
        for s in &o.objects {
            let b = Hull::from_ccw(s.hull.clone()).bbox();
            assert!(b[0] >= 24.5 && b[1] >= 24.5 && b[2] <= 35.5 && b[3] <= 35.5, "{b:?}");
        }
        // Without the body rule (and the scatter test) the isolated pixels
        // are a cluster of their own.
        let o = step(TrackerParams { body_neighbours: 0, min_adjacent: Some(0.0), ..TrackerParams::default() });
        assert_eq!(o.objects.len(), 2);
        assert!(o.labels[..n_obj].iter().all(|&l| l == 1) && o.labels[n_obj..].iter().all(|&l| l == 2));
        assert!(Tracker::new(TrackerParams { body_neighbours: 9, ..Default::default() }, 0).is_err());
        assert!(Tracker::new(TrackerParams { stray_px: Some(f64::NAN), ..Default::default() }, 0).is_err());
    }

    #[test]
    fn small_clumps_are_no_part_of_the_geometry() {
        // An 11 x 11 object and three 2 x 2 clumps of noise (each pixel a body point: 3 active
        // neighbours) 20-40 px away, all one cluster (k = 1)
        let mut pts = blob([30.0, 30.0], 11);
        for c in [[60.0, 30.0], [30.0, 60.0], [70.0, 70.0]] {
            pts.extend([[c[0], c[1]], [c[0] + 1.0, c[1]], [c[0], c[1] + 1.0], [c[0] + 1.0, c[1] + 1.0]]);
        }
        let step = |part_min_points: u32| {
            let params =
                TrackerParams { clusters: ClusterCount::Fixed(1), part_min_points, ..TrackerParams::default() };
            let mut tr = Tracker::new(params, 0).unwrap();
            let w = crossing_window(0, &pts);
            tr.step(&w, &mut Lloyd).unwrap()
        };
        // by default (8) the clumps of 4 are left out: the object's own centroid and hull
        let o = step(DEFAULT_PART_MIN_POINTS);
        assert_eq!(o.objects[0].centroid, [30.0, 30.0]);
        assert_eq!(Hull::from_ccw(o.objects[0].hull.clone()).bbox(), [24.5, 24.5, 35.5, 35.5]);
        // clumps far from that hull are strays; off (0) they stretch the hull and pull the centroid
        assert!(o.labels[121..].iter().all(|&l| l == 0));
        let o = step(0);
        assert_eq!(Hull::from_ccw(o.objects[0].hull.clone()).bbox(), [24.5, 24.5, 71.5, 71.5]);
        assert!(o.objects[0].centroid[0] > 31.0);
        // a threshold no component reaches keeps every body point
        let o = step(1000);
        assert_eq!(Hull::from_ccw(o.objects[0].hull.clone()).bbox(), [24.5, 24.5, 71.5, 71.5]);
    }

    /// A warm centroid is reseeded (onto a point) exactly when no point lies within the gate,
    /// points on and across the gate, and the supported ones stay.
    #[test]
    fn warm_starts_without_a_point_in_the_gate_are_reseeded() {
        let mut next = crate::test_rng::below(3u64);
        let mut reseeded = 0;
        for n in 1..60usize {
            let pts: Vec<[f64; 2]> = (0..n).map(|_| [next(200) as f64, next(100) as f64]).collect();
            let warm: Vec<[f64; 2]> = (0..3).map(|_| [next(300) as f64 - 50.0, next(200) as f64 - 50.0]).collect();
            let gate = [0.0, 5.0, 20.0][n % 3];
            let got = reseed_unsupported(&pts, warm.clone(), gate);
            for (i, (&w, &g)) in warm.iter().zip(&got).enumerate() {
                let plain = pts.iter().all(|&p| d2(p, w) > gate * gate);
                if plain {
                    assert!(pts.contains(&g), "n {n}, seed {i}: reseeded onto a point");
                    reseeded += 1;
                } else {
                    assert_eq!(g, w, "n {n}, seed {i}: supported, kept");
                }
            }
        }
        // a point exactly on the gate supports the seed
        assert_eq!(reseed_unsupported(&[[3.0, 4.0]], vec![[0.0, 0.0]], 5.0), vec![[0.0, 0.0]]);
        assert!(reseeded > 20, "{reseeded} seeds reseeded");
    }

    #[test]
    fn touch_test_counts_adjacent_pixels_and_delays_entry() {
        // Two 5 x 5 squares labelled 1 and 2, side by side (touching along a
        // column of 5 pixels), and a third labelled 3 two pixels apart.
        let mut pts = Vec::new();
        let mut lab = Vec::new();
        for (id, x0) in [(1u32, 0.0), (2, 5.0), (3, 12.0)] {
            for p in blob([x0 + 2.0, 2.0], 5) {
                pts.push(p);
                lab.push(id);
            }
        }
        let mut g = LabelGrid { labels: lab, kept: true, ..LabelGrid::default() };
        g.grid.fill(RES, &pts);
        g.cells();
        assert_eq!(g.touching(1, 2, 100), 5);
        assert_eq!(g.touching(2, 1, 3), 3, "stops at enough");
        assert_eq!(g.touching(2, 3, 100), 0);
        // The crossing squares: with the touch test the overlap is entered
        // later (once k-means's two clusters touch), and ids still persist.
        let first = |touch: u32| {
            let params = TrackerParams { entry_touch_px: touch, ..TrackerParams::default() };
            let mut tr = Tracker::new(params, 0).unwrap();
            let mut first = None;
            for t in 0..41 {
                let (pts, truth) = crossing(t);
                let o = tr.step(&crossing_window(t, &pts), &mut Lloyd).unwrap();
                assert_ne!(id_of_truth(&o, &truth, 1), id_of_truth(&o, &truth, 2), "window {t}");
                if first.is_none() && !o.overlaps.is_empty() {
                    first = Some(t);
                }
            }
            first.expect("the crossing was tracked")
        };
        assert!(first(3) > first(0), "entry {} vs {}", first(3), first(0));
    }

    #[test]
    fn row_extremes_keep_the_hull() {
        let pts = blob([20.0, 20.0], 20);
        let idx: Vec<usize> = (0..pts.len()).collect();
        let r = row_extremes(&pts, &idx);
        assert!(r.len() < pts.len() / 4);
        assert_eq!(Hull::from_points(&r, 0.5), Hull::from_points(&pts, 0.5));
    }
}
