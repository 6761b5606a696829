//! The pipeline configuration, its defaults (in one place: [`PipelineConfig::default`])
//! and its TOML form.
//!
//! ```toml
//! window = "aps"            # aps | aps-drop-tail | time:US | count:N
//! algorithm = "kmeans"      # kmeans | minibatch | gmm | birch | cure
//! mode = "hybrid"           # hybrid | regular
//! clusters = "2"            # K (1 to 64) | auto | auto:MIN-MAX
//! seed = 0
//! weight_by_events = false  # weighted centroids (events per pixel)
//!
//! [denoise]
//! method = "dbscan"         # dbscan (paper: drop noise) | dbscan-core (reference: core points only) | none
//! eps = "elbow"             # elbow | elbow-kth | elbow-columns | a number of pixels
//! min_pts = 10
//! eps_floor = true          # eps >= 2 px for MinPts 10 (see PipelineConfig::eps_floor)
//! cap_percentile = 90.0     # elbow: the curve's percentile capping eps, its fallback (100: no cap)
//!
//! [tracker]
//! velocity_alpha = 0.5
//! overlap_enter = 0.05
//! overlap_exit = 0.0
//! hull_buffer = 0.5
//! max_tracking_windows = 30
//! gate_px = 60.0
//! max_missed = 5
//! confirm_windows = 1       # automatic k: new tracks confirmed at once; written only when above 1
//! motion_split = true       # hybrid: a track whose halves move apart splits in two
//! warm_from_predicted = true
//! edge_margin_px = 3.0
//! entry_touch_px = 0        # off; written to the file form only when set
//! min_adjacent = 0.5        # the scatter test; unset: 0.5, or 0 with denoise.method = "none"
//! body_neighbours = 2       # body points: at least 2 active 8-neighbours (0: all points)
//! fragment_link_px = 4      # hybrid: linked clusters are fragments of one object (0: off)
//! part_min_points = 8       # geometry leaves out linked clumps of fewer body points (0: off)
//! stray_px = 3.0            # stray points; unset: 3.0, or 0 (off) with denoise.method = "none"
//! ```
//!
//! Every key is optional; missing keys take the default. An unset
//! `tracker.min_adjacent` (the tracker's scatter test,
//! [`TrackerParams::min_adjacent`]) or `tracker.stray_px` (its stray-point
//! rule, [`TrackerParams::stray_px`]) follows `denoise.method`, wherever that
//! is set: off (0) with `none`, so that without noise removal every event gets
//! an object's id, else 0.5 and 3.0 ([`PipelineConfig::tracker_params`]); a
//! set key wins.

use std::str::FromStr;

use evtrack_cluster::{Algorithm, ClusterParams};
use evtrack_core::WindowRule;
use evtrack_denoise::{CurveKind, DbscanParams, ElbowParams, EpsRule, Keep, MinPts};
use serde::{Deserialize, Serialize};

use crate::TrackError;
use crate::tracker::{Approach, ClusterCount, TrackerParams};

/// Noise removal before clustering.
#[derive(Debug, Clone, PartialEq)]
pub enum DenoiseChoice {
    /// No noise removal: every active pixel is clustered.
    None,
    /// DBSCAN with the given parameters (evtrack-denoise).
    Dbscan(DbscanParams),
}

impl DenoiseChoice {
    /// The CLI / TOML name: `none`, `dbscan` or `dbscan-core`.
    pub fn name(&self) -> &'static str {
        match self {
            DenoiseChoice::None => "none",
            DenoiseChoice::Dbscan(p) if p.keep == Keep::CoreOnly => "dbscan-core",
            DenoiseChoice::Dbscan(_) => "dbscan",
        }
    }

    /// Parses `none`, `dbscan` (elbow eps, MinPts 10, drop noise: the paper) or
    /// `dbscan-core` (same, keep core points only: the reference code).
    pub fn parse(s: &str) -> Result<Self, TrackError> {
        match s {
            "none" => Ok(DenoiseChoice::None),
            "dbscan" => Ok(DenoiseChoice::Dbscan(DbscanParams::default())),
            "dbscan-core" => Ok(DenoiseChoice::Dbscan(DbscanParams { keep: Keep::CoreOnly, ..Default::default() })),
            _ => Err(TrackError::Config(format!(
                "denoise method '{s}' is unknown; expected none, dbscan or dbscan-core"
            ))),
        }
    }
}

/// Parses an algorithm name: `kmeans`, `minibatch`, `gmm`, `birch`, `cure`
/// (also `agglo-single|complete|average|ward`).
pub fn parse_algorithm(s: &str) -> Result<Algorithm, TrackError> {
    use evtrack_cluster::Linkage;
    Ok(match s {
        "kmeans" | "k-means" => Algorithm::KMeans,
        "minibatch" | "minibatch-kmeans" => Algorithm::MiniBatchKMeans,
        "gmm" => Algorithm::Gmm,
        "birch" => Algorithm::Birch,
        "cure" => Algorithm::Cure,
        "agglo-single" => Algorithm::Agglomerative(Linkage::Single),
        "agglo-complete" => Algorithm::Agglomerative(Linkage::Complete),
        "agglo-average" => Algorithm::Agglomerative(Linkage::Average),
        "agglo-ward" => Algorithm::Agglomerative(Linkage::Ward),
        _ => {
            return Err(TrackError::Config(format!(
                "algorithm '{s}' is unknown; expected kmeans, minibatch, gmm, birch or cure"
            )));
        }
    })
}

/// Parses `hybrid` or `regular`.
pub fn parse_approach(s: &str) -> Result<Approach, TrackError> {
    match s {
        "hybrid" => Ok(Approach::Hybrid),
        "regular" => Ok(Approach::Regular),
        _ => Err(TrackError::Config(format!("mode '{s}' is unknown; expected hybrid or regular"))),
    }
}

/// Automatic k range used by `auto`: 1 to 6 objects.
pub const AUTO_RANGE: (usize, usize) = (1, 6);

/// Parses `K` (a positive integer), `auto` (k in [`AUTO_RANGE`]) or `auto:MIN-MAX`.
pub fn parse_clusters(s: &str) -> Result<ClusterCount, TrackError> {
    let bad = || TrackError::Config(format!("clusters '{s}' is invalid; expected K (>= 1), auto or auto:MIN-MAX"));
    if s == "auto" {
        return Ok(ClusterCount::Auto { min: AUTO_RANGE.0, max: AUTO_RANGE.1 });
    }
    if let Some(r) = s.strip_prefix("auto:") {
        let (a, b) = r.split_once('-').ok_or_else(bad)?;
        let (min, max) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
        if min == 0 || max < min {
            return Err(TrackError::Config(format!(
                "clusters '{s}' is invalid: auto:MIN-MAX needs 1 <= MIN <= MAX (MIN {min}, MAX {max})"
            )));
        }
        let c = ClusterCount::Auto { min, max };
        return c.check().map(|()| c);
    }
    match s.parse::<usize>() {
        Ok(k) if k >= 1 => ClusterCount::Fixed(k).check().map(|()| ClusterCount::Fixed(k)),
        _ => Err(bad()),
    }
}

/// The text form of a [`ClusterCount`].
pub fn clusters_name(c: &ClusterCount) -> String {
    match c {
        ClusterCount::Fixed(k) => k.to_string(),
        ClusterCount::Auto { min, max } => format!("auto:{min}-{max}"),
    }
}

/// Everything [`crate::run`] needs. `Default` is THE default setting of
/// evtrack (the CLI's defaults come from here):
///
/// | key | default | why |
/// |---|---|---|
/// | window | `aps` (keep tail) | the paper's framing |
/// | denoise | `dbscan` (elbow eps, MinPts 10, drop noise) | the paper; "without noise" rows of Table 1 are best |
/// | algorithm | `kmeans` | `cargo xtask repro` (`docs/results/sim_hands.md`: simulated `hands`, 190 windows, 3 seeds), hybrid after DBSCAN: k-means 94.48 ± 0.03 %, BIRCH 94.48 ± 0.03, minibatch 94.48, GMM 94.52, CURE 94.05 % per-event accuracy: k-means, BIRCH, minibatch and GMM are level within the seeds' spread (in the paper BIRCH leads by 0.15); on `cars` (k = 5, the repro's k: the objects of the ground truth; one seed) BIRCH 98.41 %, minibatch 98.20, GMM 98.19, k-means 98.16, CURE 98.11; on `crowd` (k = 5, one seed) k-means 94.39 %, minibatch 94.02, BIRCH 93.10, GMM 92.80, CURE 41.97. k-means stays the default: level with the best on hands, the best on crowd, 0.25 points below BIRCH on cars (one seed), and the pipeline with it faster than with any other (`runtimes.md`, hands, hybrid after DBSCAN: 1.16 s against 2.18 s with GMM and 2.50 s with BIRCH in its last run; they vary from run to run) and its clustering about 35x faster than BIRCH's on the hands bench (0.015 s against about 0.5 s over 190 windows) |
/// | mode | `hybrid` | after DBSCAN above regular for all five (k-means: 94.48 % hybrid vs 92.94 ± 0.03 % regular; cars 98.16 vs 55.92; crowd 94.39 vs 53.92); without noise removal both are near 82 % on hands (k-means 82.68 hybrid, 81.32 regular: the fit on body points ignores most scattered noise) |
/// | clusters | `2` | the hands experiment |
/// | seed | 0 | |
/// | tracker | [`TrackerParams::default`] | the scatter test `min_adjacent` = 0.5 (off with `denoise = none`), the body points (`body_neighbours` = 2), the fragment rule (`fragment_link_px` = 4), the part rule (`part_min_points` = 8) and the stray-point rule (`stray_px` = 3, off with `denoise = none`): `tests/track_sim.rs` `cars_heavy` and `crowd_heavy` (simulated `cars`, k = 4, and `crowd`, k = 5, seeds 1-3: hybrid overlap-window accuracy 0.966 / 0.969 / 0.970 and 0.925 / 0.927 / 0.927, 0 / 0 / 0 and 1 / 1 / 1 id switches (accuracy 0.937 / 0.939 / 0.940), with the motion split of the touching disc and box (crate docs, step 5; before it 0.922 / 0.924 / 0.924, accuracy 0.931 / 0.934 / 0.933), the touching owners' own points by the vote (crate docs, step 4; before it 0.911 / 0.914 / 0.915, 3 / 3 / 5, accuracy 0.923 / 0.926 / 0.926), the local flow's velocity of tracked objects (crate docs, "Velocity"; before it 0.907 / 0.909 / 0.912, accuracy 0.921 / 0.924 / 0.925), the local flow of step 3 (crate docs; before it 0.966 / 0.971 / 0.971 and 0.895 / 0.897 / 0.900, 0 / 0 / 0 and 7 / 5 / 7, accuracy 0.913 / 0.916 / 0.917), the lead of the edge measurement (crate docs, step 2b; before it 0.893 / 0.897 / 0.897 and 9 / 7 / 9, accuracy 0.909 / 0.913 / 0.912), a tracked pair seen apart clustered again until its objects touch again (crate docs, step 2; before that 0.891 / 0.894 / 0.880 and 8 / 9 / 9, accuracy 0.904 / 0.908 / 0.884), the velocities of the windows next to an overlap not updated ("Velocity"; before that 0.888 / 0.858 / 0.884 and 8 / 7 / 13), the entering objects of step 4 (8 / 8 / 13 before them), the edge measurement of steps up to a quarter of an object's size (crate docs, step 2b) and the leaving match on the swept path (step 5); before them 0.965 / 0.969 / 0.968 and 0.813 / 0.882 / 0.689, 0 / 0 / 0 and 12 / 12 / 16, with the reach of the crate docs' step 3, the component owners of step 4 and the leaving rules of step 5; before them 0.866 / 0.905 / 0.882 and 0.724 / 0.825 / 0.723, 1 / 1 / 1 and 18 / 13 / 13, with the track management of step 5; before it 0.865 / 0.904 / 0.880 and 0.716 / 0.826 / 0.725, 5 / 11 / 7 and 18 / 13 / 13; without the part rule 0.865 / 0.904 / 0.880 and 0.587 / 0.676 / 0.795, 5 / 11 / 7 and 23 / 28 / 16; before the body, fragment and stray rules 0.680 / 0.793 / 0.701 and 0.605 / 0.547 / 0.510, 28 / 15 / 26 and 27 / 25 / 26) |
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineConfig {
    /// How the recording is cut into windows.
    pub window: WindowRule,
    /// Noise removal (also the default of the tracker's scatter test, see
    /// [`PipelineConfig::tracker_params`]).
    pub denoise: DenoiseChoice,
    /// Clustering algorithm and its parameters.
    pub cluster: ClusterParams,
    /// Tracker rules (approach, k, thresholds).
    pub tracker: TrackerParams,
    /// Weight centroids by events per pixel.
    pub weight_by_events: bool,
    /// With an elbow eps on pixels: never let eps fall below
    /// [`evtrack_denoise::lattice_floor_for`]`(MinPts)` (2 px for MinPts 10),
    /// the radius below which even a fully active pixel neighbourhood is not a
    /// core point. On dense windows the k-distance elbow lands near 1.5 px,
    /// and DBSCAN with MinPts 10 would then remove every pixel. Default true;
    /// the pipeline sets [`evtrack_denoise::ElbowParams::lattice_floor`] from
    /// it. Windows where it applied report an `eps_fallback` starting `grid-floor`.
    pub eps_floor: bool,
    /// Seed of every random choice.
    pub seed: u64,
    /// Threads in all, the calling thread included: with more than 1, the
    /// others prepare windows (framing, noise removal) ahead of the tracker,
    /// which runs on the calling thread and prepares windows too while it
    /// waits (see [`crate::run_with_progress`]), and an automatic k's
    /// candidates are fitted and scored on as many threads
    /// (`evtrack_cluster::select_k_on_sample`); 1 (the default, and for 0):
    /// everything on the calling thread. The output does not depend on it. Not
    /// part of the configuration file: it changes how fast, not what.
    pub threads: usize,
}

impl Default for PipelineConfig {
    fn default() -> Self {
        Self {
            window: WindowRule::Aps { keep_tail: true },
            denoise: DenoiseChoice::Dbscan(DbscanParams::default()),
            cluster: ClusterParams::new(Algorithm::KMeans),
            tracker: TrackerParams::default(),
            weight_by_events: false,
            eps_floor: true,
            seed: 0,
            threads: 1,
        }
    }
}

/// The TOML / JSON form of a [`PipelineConfig`] (every field optional when read).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// `aps`, `aps-drop-tail`, `time:US`, `count:N`.
    pub window: Option<String>,
    /// `kmeans`, `minibatch`, `gmm`, `birch`, `cure`.
    pub algorithm: Option<String>,
    /// `hybrid` or `regular`.
    pub mode: Option<String>,
    /// `K`, `auto`, `auto:MIN-MAX` (a TOML integer `K` is read as `"K"`).
    #[serde(default, deserialize_with = "string_or_integer")]
    pub clusters: Option<String>,
    /// Seed.
    pub seed: Option<u64>,
    /// Weighted centroids.
    pub weight_by_events: Option<bool>,
    /// Noise removal.
    pub denoise: Option<DenoiseFile>,
    /// Tracker tuning.
    pub tracker: Option<TrackerFile>,
}

/// A string, or an integer read as its decimal text (`clusters = 2` as `clusters = "2"`).
fn string_or_integer<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Text(String),
        Number(i64),
    }
    Ok(Option::<Either>::deserialize(d)?.map(|e| match e {
        Either::Text(s) => s,
        Either::Number(n) => n.to_string(),
    }))
}

/// The `[denoise]` table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DenoiseFile {
    /// `dbscan`, `dbscan-core` or `none`.
    pub method: Option<String>,
    /// `elbow` (the per-point mean of the 12 nearest distances), `elbow-kth` (the 12th nearest),
    /// `elbow-columns` (the reference code's curve as written,
    /// [`evtrack_denoise::CurveKind::ColumnMeans`]) or a number of pixels.
    pub eps: Option<toml::Value>,
    /// DBSCAN MinPts (the point itself counted); absent: the reference's 10.
    pub min_pts: Option<usize>,
    /// Keep eps at least the grid floor (see [`PipelineConfig::eps_floor`]).
    pub eps_floor: Option<bool>,
    /// With an elbow eps: the percentile of the curve that caps eps and is its fallback
    /// ([`evtrack_denoise::ElbowParams::cap_percentile`], default 90); 100 caps nothing (a knee
    /// is never above the curve's top), as in the reference code, which has no cap.
    pub cap_percentile: Option<f64>,
}

/// The `[tracker]` table (see [`TrackerParams`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct TrackerFile {
    pub velocity_alpha: Option<f64>,
    pub overlap_enter: Option<f64>,
    pub overlap_exit: Option<f64>,
    pub hull_buffer: Option<f64>,
    pub max_tracking_windows: Option<u32>,
    pub gate_px: Option<f64>,
    pub max_missed: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirm_windows: Option<u32>,
    pub motion_split: Option<bool>,
    pub warm_from_predicted: Option<bool>,
    pub edge_margin_px: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entry_touch_px: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_adjacent: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_neighbours: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fragment_link_px: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part_min_points: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stray_px: Option<f64>,
}

/// The elbow eps names the configuration takes, quoted, for its messages:
/// `"elbow", "elbow-kth", "elbow-columns"`.
fn elbow_names() -> String {
    CurveKind::ALL.map(|k| format!("\"{}\"", k.elbow_name())).join(", ")
}

impl PipelineConfig {
    /// Parses the TOML form (see the module docs); missing keys keep the defaults.
    pub fn from_toml(text: &str) -> Result<Self, TrackError> {
        let f: ConfigFile = toml::from_str(text).map_err(|e| TrackError::Config(e.to_string()))?;
        let mut c = PipelineConfig::default();
        c.apply(&f)?;
        Ok(c)
    }

    /// The tracker's parameters as the pipeline runs them: an unset scatter test
    /// ([`TrackerParams::min_adjacent`]) or stray-point rule
    /// ([`TrackerParams::stray_px`]) follows the noise removal, off with
    /// [`DenoiseChoice::None`] (every event then gets an object's id), else
    /// [`crate::tracker::DEFAULT_MIN_ADJACENT`] and
    /// [`crate::tracker::DEFAULT_STRAY_PX`].
    pub fn tracker_params(&self) -> TrackerParams {
        let mut t = self.tracker.clone();
        let denoised = !matches!(self.denoise, DenoiseChoice::None);
        if t.min_adjacent.is_none() {
            t.min_adjacent = Some(if denoised { crate::tracker::DEFAULT_MIN_ADJACENT } else { 0.0 });
        }
        if t.stray_px.is_none() {
            t.stray_px = Some(if denoised { crate::tracker::DEFAULT_STRAY_PX } else { 0.0 });
        }
        t
    }

    /// Overrides the fields set in `f`.
    pub fn apply(&mut self, f: &ConfigFile) -> Result<(), TrackError> {
        if let Some(w) = &f.window {
            self.window = WindowRule::from_str(w).map_err(|e| TrackError::Config(e.to_string()))?;
        }
        if let Some(a) = &f.algorithm {
            self.cluster = ClusterParams::new(parse_algorithm(a)?);
        }
        if let Some(m) = &f.mode {
            self.tracker.approach = parse_approach(m)?;
        }
        if let Some(k) = &f.clusters {
            self.tracker.clusters = parse_clusters(k)?;
        }
        if let Some(s) = f.seed {
            self.seed = s;
        }
        if let Some(w) = f.weight_by_events {
            self.weight_by_events = w;
        }
        if let Some(d) = &f.denoise {
            if let Some(m) = &d.method {
                self.denoise = DenoiseChoice::parse(m)?;
            }
            if let DenoiseChoice::Dbscan(p) = &mut self.denoise {
                match &d.eps {
                    None => {}
                    Some(toml::Value::String(s)) if let Some(curve) = CurveKind::from_elbow_name(s) => {
                        p.eps = EpsRule::Elbow(ElbowParams { curve, ..ElbowParams::default() });
                    }
                    Some(toml::Value::Float(v)) => p.eps = EpsRule::Fixed(*v),
                    Some(toml::Value::Integer(v)) => p.eps = EpsRule::Fixed(*v as f64),
                    Some(v) => {
                        return Err(TrackError::Config(format!(
                            "denoise.eps = {v} is invalid; expected {} or a number of pixels",
                            elbow_names()
                        )));
                    }
                }
                if let Some(m) = d.min_pts {
                    p.min_pts = MinPts::Given(m);
                }
                if let Some(f) = d.eps_floor {
                    self.eps_floor = f;
                }
                if let Some(c) = d.cap_percentile {
                    match &mut p.eps {
                        EpsRule::Elbow(ep) => ep.cap_percentile = c,
                        EpsRule::Fixed(_) => {
                            return Err(TrackError::Config(format!(
                                "denoise.cap_percentile needs an elbow eps (denoise.eps = {})",
                                elbow_names()
                            )));
                        }
                    }
                }
                p.check().map_err(|e| TrackError::Config(format!("denoise: {e}")))?;
            } else if d.eps.is_some() || d.min_pts.is_some() || d.eps_floor.is_some() || d.cap_percentile.is_some() {
                return Err(TrackError::Config(
                    "denoise.eps / denoise.min_pts / denoise.eps_floor / denoise.cap_percentile need method = \"dbscan\" or \"dbscan-core\""
                        .into(),
                ));
            }
        }
        if let Some(t) = &f.tracker {
            let p = &mut self.tracker;
            macro_rules! set {
                ($($f:ident),*) => { $( if let Some(v) = t.$f { p.$f = v; } )* };
            }
            set!(
                velocity_alpha,
                overlap_enter,
                overlap_exit,
                hull_buffer,
                max_tracking_windows,
                gate_px,
                max_missed,
                confirm_windows,
                motion_split,
                warm_from_predicted,
                edge_margin_px,
                entry_touch_px,
                body_neighbours,
                fragment_link_px,
                part_min_points
            );
            if t.stray_px.is_some() {
                p.stray_px = t.stray_px;
            }
            if t.min_adjacent.is_some() {
                p.min_adjacent = t.min_adjacent;
            }
        }
        self.check()
    }

    /// Checks the tracker and clustering parameters.
    pub fn check(&self) -> Result<(), TrackError> {
        self.tracker.check()?;
        self.cluster.check().map_err(|e| TrackError::Config(format!("clustering: {e}")))?;
        if let DenoiseChoice::Dbscan(p) = &self.denoise {
            p.check().map_err(|e| TrackError::Config(format!("denoise: {e}")))?;
        }
        Ok(())
    }

    /// The file form of this configuration (every field set), for
    /// `summary.json` and for writing a config back.
    pub fn to_file(&self) -> ConfigFile {
        let t = &self.tracker;
        let (eps, min_pts, cap_percentile) = match &self.denoise {
            DenoiseChoice::None => (None, None, None),
            DenoiseChoice::Dbscan(p) => {
                let (eps, cap) = match p.eps {
                    EpsRule::Elbow(ep) => (toml::Value::String(ep.curve.elbow_name().into()), Some(ep.cap_percentile)),
                    EpsRule::Fixed(v) => (toml::Value::Float(v), None),
                };
                // (the value MinPts takes, also when it is a rule: the reference's 10, 2 x dims)
                let min_pts = match p.min_pts {
                    MinPts::Given(m) => Some(m),
                    _ => p.check().ok().map(|v| v.min_pts()),
                };
                (Some(eps), min_pts, cap)
            }
        };
        ConfigFile {
            window: Some(self.window.to_string()),
            algorithm: Some(self.cluster.algorithm.name().to_string()),
            mode: Some(t.approach.as_str().to_string()),
            clusters: Some(clusters_name(&t.clusters)),
            seed: Some(self.seed),
            weight_by_events: Some(self.weight_by_events),
            denoise: Some(DenoiseFile {
                method: Some(self.denoise.name().to_string()),
                eps,
                min_pts,
                eps_floor: matches!(self.denoise, DenoiseChoice::Dbscan(_)).then_some(self.eps_floor),
                cap_percentile,
            }),
            tracker: Some(TrackerFile {
                velocity_alpha: Some(t.velocity_alpha),
                overlap_enter: Some(t.overlap_enter),
                overlap_exit: Some(t.overlap_exit),
                hull_buffer: Some(t.hull_buffer),
                max_tracking_windows: Some(t.max_tracking_windows),
                gate_px: Some(t.gate_px),
                max_missed: Some(t.max_missed),
                confirm_windows: (t.confirm_windows > 1).then_some(t.confirm_windows),
                motion_split: Some(t.motion_split),
                warm_from_predicted: Some(t.warm_from_predicted),
                edge_margin_px: Some(t.edge_margin_px),
                entry_touch_px: (t.entry_touch_px > 0).then_some(t.entry_touch_px),
                min_adjacent: t.min_adjacent,
                body_neighbours: Some(t.body_neighbours),
                fragment_link_px: Some(t.fragment_link_px),
                part_min_points: Some(t.part_min_points),
                stray_px: t.stray_px,
            }),
        }
    }

    /// The TOML text of [`PipelineConfig::to_file`].
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.to_file()).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracker::MAX_CLUSTERS;

    /// The TOML form read back gives the same file form (every field set; a MinPts rule is
    /// written as the value it takes, and read back as that value).
    fn round_trips(c: &PipelineConfig) {
        let again = PipelineConfig::from_toml(&c.to_toml()).unwrap();
        assert_eq!(again.to_file(), c.to_file());
        assert_eq!(again.to_toml(), c.to_toml());
    }

    #[test]
    fn toml_round_trip_and_partial_files() {
        let c = PipelineConfig::from_toml("").unwrap();
        assert_eq!(c, PipelineConfig::default());
        let text = r#"
            window = "time:20000"
            algorithm = "birch"
            mode = "regular"
            clusters = "auto:1-4"
            seed = 7
            [denoise]
            method = "dbscan-core"
            eps = 3.5
            min_pts = 6
            [tracker]
            overlap_enter = 0.2
            overlap_exit = 0.05
        "#;
        let c = PipelineConfig::from_toml(text).unwrap();
        assert_eq!(c.window, WindowRule::Time { t_a_us: 20000 });
        assert_eq!(c.cluster.algorithm, Algorithm::Birch);
        assert_eq!(c.tracker.approach, Approach::Regular);
        assert_eq!(c.tracker.clusters, ClusterCount::Auto { min: 1, max: 4 });
        assert_eq!(c.seed, 7);
        match &c.denoise {
            DenoiseChoice::Dbscan(p) => {
                assert_eq!(p.eps, EpsRule::Fixed(3.5));
                assert_eq!(p.min_pts, MinPts::Given(6));
                assert_eq!(p.keep, Keep::CoreOnly);
            }
            DenoiseChoice::None => panic!("dbscan expected"),
        }
        assert_eq!(c.tracker.overlap_enter, 0.2);
        round_trips(&c);
        // the elbow's curves by name, written back by name; other names refused, naming them
        for kind in CurveKind::ALL {
            let c = PipelineConfig::from_toml(&format!("[denoise]\neps = \"{}\"", kind.elbow_name())).unwrap();
            match &c.denoise {
                DenoiseChoice::Dbscan(p) => {
                    assert!(matches!(p.eps, EpsRule::Elbow(ep) if ep.curve == kind), "{kind:?}")
                }
                DenoiseChoice::None => panic!("dbscan expected"),
            }
            assert!(c.to_toml().contains(&format!("eps = \"{}\"", kind.elbow_name())), "{kind:?}");
            round_trips(&c);
        }
        let bad = PipelineConfig::from_toml("[denoise]\neps = \"knee\"").unwrap_err().to_string();
        assert!(bad.contains("denoise.eps") && bad.contains("elbow-columns"), "{bad}");
        let capped = PipelineConfig::from_toml("[denoise]\neps = 3.0\ncap_percentile = 95").unwrap_err().to_string();
        assert!(capped.contains("cap_percentile") && capped.contains("\"elbow-kth\""), "{capped}");
        let d = PipelineConfig::default();
        round_trips(&d);
        // the default MinPts (the reference's rule) is written as its value
        assert_eq!(d.to_file().denoise.and_then(|f| f.min_pts), Some(10));
        // The scatter test and the stray-point rule follow the noise removal.
        assert_eq!(c.tracker_params().min_adjacent, Some(0.5));
        assert_eq!(c.tracker_params().stray_px, Some(3.0));
        let mut n = PipelineConfig::from_toml("[denoise]\nmethod = \"none\"").unwrap();
        assert_eq!(n.tracker_params().min_adjacent, Some(0.0));
        assert_eq!(n.tracker_params().stray_px, Some(0.0));
        round_trips(&n);
        // the noise removal chosen later (the CLI's options after the file) moves the default
        let to_dbscan = |c: &mut PipelineConfig| {
            c.apply(&ConfigFile {
                denoise: Some(DenoiseFile { method: Some("dbscan".into()), ..Default::default() }),
                ..Default::default()
            })
            .unwrap()
        };
        to_dbscan(&mut n);
        assert_eq!(n.tracker_params().min_adjacent, Some(0.5));
        // an explicit key wins over the noise removal's default, also when the noise removal is
        // set afterwards, and is range-checked
        let mut e = PipelineConfig::from_toml("[denoise]\nmethod = \"none\"\n[tracker]\nmin_adjacent = 0.25").unwrap();
        assert_eq!(e.tracker_params().min_adjacent, Some(0.25));
        round_trips(&e);
        to_dbscan(&mut e);
        assert_eq!(e.tracker_params().min_adjacent, Some(0.25));
        let bad = PipelineConfig::from_toml("[tracker]\nmin_adjacent = 2.0").unwrap_err().to_string();
        assert!(bad.contains("min_adjacent"), "{bad}");
        let s = PipelineConfig::from_toml(
            "[denoise]\nmethod = \"none\"\n[tracker]\nstray_px = 5.0\nbody_neighbours = 3\nfragment_link_px = 0\n\
             part_min_points = 0",
        )
        .unwrap();
        assert_eq!(s.tracker.part_min_points, 0);
        assert_eq!(PipelineConfig::default().tracker.part_min_points, 8);
        assert_eq!(s.tracker_params().stray_px, Some(5.0));
        assert_eq!((s.tracker.body_neighbours, s.tracker.fragment_link_px), (3, 0));
        round_trips(&s);
        // tentative tracks: off by default and then absent from the file form
        assert!(!PipelineConfig::default().to_toml().contains("confirm_windows"));
        let c = PipelineConfig::from_toml("[tracker]\nconfirm_windows = 2").unwrap();
        assert_eq!(c.tracker.confirm_windows, 2);
        assert!(c.to_toml().contains("confirm_windows = 2"));
        round_trips(&c);
        for bad in ["stray_px = -1.0", "body_neighbours = 9", "confirm_windows = 0"] {
            let e = PipelineConfig::from_toml(&format!("[tracker]\n{bad}")).unwrap_err().to_string();
            assert!(e.contains(bad.split(' ').next().unwrap()), "{e}");
        }
    }

    #[test]
    fn bad_configs_say_what_is_accepted() {
        for (text, needle) in [
            ("algorithm = \"dbscan\"", "expected kmeans"),
            ("mode = \"fast\"", "hybrid or regular"),
            ("clusters = \"0\"", "expected K"),
            ("clusters = 0", "expected K"),
            ("clusters = 1.5", "clusters"),
            ("clusters = \"auto:3-2\"", "needs 1 <= MIN <= MAX (MIN 3, MAX 2)"),
            ("clusters = \"auto:0-2\"", "needs 1 <= MIN"),
            ("clusters = \"65\"", "expected at most 64"),
            ("clusters = \"auto:2-1000\"", "1000 clusters is more than"),
            ("window = \"fps\"", "expected aps"),
            ("colour = 1", "unknown field"),
            ("[denoise]\nmethod = \"none\"\neps = 3.0", "need method"),
            ("[denoise]\neps = -1.0", "eps"),
            ("[tracker]\noverlap_enter = 0.01\noverlap_exit = 0.5", "must not exceed"),
        ] {
            let e = PipelineConfig::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn cli_style_parsers() {
        assert_eq!(parse_clusters("3").unwrap(), ClusterCount::Fixed(3));
        // a TOML integer is the same as its text
        assert_eq!(PipelineConfig::from_toml("clusters = 3").unwrap().tracker.clusters, ClusterCount::Fixed(3));
        assert_eq!(parse_clusters("auto").unwrap(), ClusterCount::Auto { min: 1, max: 6 });
        assert!(parse_clusters("x").is_err());
        assert_eq!(parse_clusters("64").unwrap(), ClusterCount::Fixed(MAX_CLUSTERS));
        assert!(matches!(parse_clusters("65"), Err(TrackError::TooManyClusters { k: 65, max: 64 })));
        assert_eq!(DenoiseChoice::parse("none").unwrap(), DenoiseChoice::None);
        assert_eq!(DenoiseChoice::parse("dbscan-core").unwrap().name(), "dbscan-core");
        for a in ["kmeans", "minibatch", "gmm", "birch", "cure"] {
            assert_eq!(parse_algorithm(a).unwrap().name(), a);
        }
    }
}
