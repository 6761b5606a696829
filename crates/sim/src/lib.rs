//! evtrack-sim: a seeded DAVIS-like event-camera simulator whose every event
//! carries the id of the object that caused it.
//!
//! ```
//! use evtrack_sim::{Scene, simulate};
//! let scene = Scene::named("hands").unwrap().with_resolution(87, 65).with_frames(10);
//! let sim = simulate(&scene, 7).unwrap();
//! assert_eq!(sim.labels.len(), sim.recording.events().len());
//! assert_eq!(sim.recording.aps_timestamps().len(), 10);
//! let rows = sim.label_rows();
//! assert_eq!(rows.len(), sim.labels.len());
//! ```
//!
//! # Model
//! - **Scene** ([`Scene`]): a static background (linear intensity with a
//!   smooth random texture) and objects ([`ObjectSpec`]) with a shape (hand:
//!   palm ellipse, four finger lobes and a thumb that wiggle, flex and breathe
//!   slightly; rigid box; ellipse), a linear intensity, sinusoidal texture
//!   gratings in the object's frame (interior edges that fire), a path
//!   (linear, piecewise-linear waypoints, sinusoidal with drift) and a
//!   rotation. Objects listed later are in front. Coordinates: pixel `(x, y)`
//!   has its centre at `(x, y)`; objects may lie partly or wholly outside the
//!   sensor (they enter and leave the view; only on-sensor pixels exist).
//! - **Pixels**: each pixel renders the scene with soft edges (a smoothstep
//!   over `edge_blur_px`), composites the objects front to back over the
//!   background, and takes the log of the linear intensity. Like a DVS pixel it
//!   keeps a reference log intensity; every time the current value moves a
//!   threshold (`contrast_on` / `contrast_off`, per-pixel Gaussian variation of
//!   `contrast_sigma`) away from it, it emits an ON / OFF event and moves the
//!   reference by one threshold. Polarity therefore follows the sign of the
//!   change: a bright object on a dark background gives ON at its leading edge
//!   and OFF at its trailing edge, a dark object the opposite.
//! - **Time**: the scene is stepped on a grid of `min(max_step_us,
//!   max_step_px / fastest edge speed)` (about 3 ms for the built-in scenes:
//!   at most 0.6 px of edge motion, less than half the blurred edge, so every
//!   edge passage spans several steps); within a step the log intensity is
//!   interpolated linearly, so each threshold crossing gets its own time
//!   inside the step. Then Gaussian jitter (`jitter_us`) is added and an event
//!   closer than `refractory_us` to the previous emitted event of the same
//!   pixel is dropped (the reference still moves: the change is lost, as on a
//!   real pixel that is still resetting). Only pixels inside an object's
//!   bounding box at the start or end of a step are re-rendered (the
//!   background is static), so the cost is proportional to object area.
//! - **Labels** (occlusion rule): a signal event's label is the id (1-based,
//!   list order) of the frontmost object whose blurred shape covers the pixel
//!   at the start or the end of the step in which the change happened; 0 for
//!   noise. An object hidden behind another one produces no events where it is
//!   hidden (the front object's pixels do not change); where a front object
//!   uncovers a back object, the events belong to the front object (its edge
//!   moved).
//! - **Noise** ([`NoiseParams`], label 0): background activity at `ba_hz`
//!   per pixel, a Poisson process; a fraction `leak_fraction` of it is leak
//!   noise (ON with probability `leak_on_probability`, 0.9 by default), the
//!   rest shot noise (random polarity). `hot_pixels` random pixels fire at
//!   0.5-1.5 x `hot_pixel_hz`. An optional [`Flicker`] region toggles its log
//!   intensity by `contrast` at `hz`, producing bursts of ON then OFF events.
//!   Noise is not subject to the refractory period.
//! - **Frames**: APS timestamps at `(k + 0.5) / fps` for `k < frames`; the
//!   recording lasts `frames / fps`. Windows follow the paper's rule with the
//!   tail kept (`evtrack_core::windows` with `WindowRule::Aps { keep_tail: true }`):
//!   `frames + 1` windows.
//! - **Truth** ([`Simulation::tracks`]): for every window and every object
//!   with at least one pixel of visible area (and a hull of 3 or more vertices
//!   on the sensor) at the middle of the window's
//!   nominal span (window 0: `[0, aps[0])`, window `i`: `[aps[i-1], aps[i])`,
//!   tail: `[aps[n-1], duration)`; independent of the seed): the
//!   centroid of its visible (on-sensor, coverage-weighted) area, the velocity
//!   of its path in px/s, and the convex hull of its outline clipped to the
//!   pixel-centre rectangle `[0, w-1] x [0, h-1]` (counter-clockwise).
//!
//! # Defaults and why
//! DVSMOTION20 hands has 6,002,301 events over 190 APS frames. At the DAVIS346
//! default of 25 fps that is 7.6 s, about 0.79 M events/s or 31.6 k events per
//! frame. The `hands` scene reproduces this at 346 x 260 with two hands of
//! 84 x 116 px (a hand filling 45 % of the sensor height, as when held in front
//! of the camera), skin 3.6-3.8 x brighter than the background (log contrast
//! 1.3, about 6 threshold crossings per edge passage at C = 0.2, a typical
//! DAVIS346 bias setting of 0.2-0.3), moving at up to 115 px/s, with palm
//! texture (creases, shading: two gratings of 7 and 10 px) that makes the
//! inside of the hand fire as well. Noise: background activity of 1.2 Hz per
//! pixel (a DAVIS346 indoors under artificial light; in bright light it drops
//! to ~0.1 Hz, in dim light it exceeds 5 Hz) and 6 hot pixels at ~300 Hz.
//! The paper's Table 1 gains about 10 accuracy points from removing noise,
//! which needs a noise fraction of that order. For comparison, the real
//! DAVIS346 street recording (the `aedat` crate's test file, daylight) has
//! only about 0.01 Hz per pixel of events with no neighbour within 20-50 ms
//! (`evtrack denoise --method baf --dt-us 20000` keeps 76,160 of 78,830);
//! DVSMOTION20's own rate could not be measured here.
//!
//! Measured (seed 1, test `hands_full_size_matches_dvsmotion20`, run with
//! `EVTRACK_HEAVY=1`): 5,951,545 events, of which 5,115,820 signal, 820,677
//! background activity and 15,048 hot-pixel events: 14.0 % noise; 190 APS
//! frames, 191 windows. Generation takes about 2.5 s of CPU (two threads;
//! benchmark `cargo bench -p evtrack-sim --bench hands`).
//!
//! `cars` uses 0.4 Hz per pixel (a street in daylight); `crowd` the default.
//!
//! # Built-in scenes
//! See [`Scene::named`]: `hands` (two hands crossing three times), `cars` (five
//! cars on a four-lane road, passing and overtaking, entering and leaving),
//! `crowd` (five objects, several crossings), `empty` (noise only). Custom
//! scenes come from TOML ([`Scene::from_toml`], example in
//! `fixtures/scenes/example.toml`).

mod engine;
mod named;
mod scene;
mod shape;

use evtrack_core::{EventError, LabelRow, ObjectState, Recording, Rounded, WindowRule, windows};
use thiserror::Error;

pub use scene::{Background, Flicker, Grating, NoiseParams, ObjectSpec, PathSpec, Scene, SensorParams, ShapeSpec};
pub use shape::{Part, Shape, clip_to_rect, convex_hull, signed_area};

/// The most events a simulation makes: 100 million, about 17 times the simulated `hands` scene's 190
/// frames (5.95 M events, 7.6 s), and about 4.4 GB while the simulator sorts them; a scene that would make
/// more stops early with [`SimError::TooManyEvents`] rather than running the machine out of memory.
pub const MAX_EVENTS: usize = 100_000_000;

/// Why a scene could not be built or simulated.
#[derive(Debug, Error, PartialEq)]
pub enum SimError {
    /// No built-in scene has this name.
    #[error("unknown scene '{name}'; built-in scenes are: {known} (or give a .toml file)")]
    UnknownScene {
        /// The name asked for.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// The TOML text is not a valid scene.
    #[error("invalid scene TOML: {message}")]
    Toml {
        /// The parser's message (with line and column).
        message: String,
    },
    /// A parameter is out of range.
    #[error("scene parameter {field} = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The parameter's path, e.g. `objects[1].shape.width`.
        field: String,
        /// Its value.
        value: String,
        /// What is accepted.
        expected: String,
    },
    /// The scene makes more events than [`MAX_EVENTS`].
    #[error(
        "the scene makes more than {limit} events in its {} s, and the simulator holds them all in \
         memory (about 44 bytes each while sorting); expected fewer frames, a smaller sensor or less noise",
        Rounded(*duration_s)
    )]
    TooManyEvents {
        /// [`MAX_EVENTS`].
        limit: usize,
        /// The scene's duration in seconds.
        duration_s: f64,
    },
    /// The scene's noise alone is expected to make more than [`MAX_EVENTS`] events
    /// ([`Scene::expected_noise_events`]); refused before anything is simulated.
    #[error(
        "the scene's background activity and hot pixels are expected to make about {expected:.3e} noise events in \
         its {} s, more than the {limit} a simulation makes; expected a lower noise rate, fewer hot pixels \
         or fewer frames",
        Rounded(*duration_s)
    )]
    TooMuchNoise {
        /// The expected number of noise events.
        expected: f64,
        /// [`MAX_EVENTS`].
        limit: usize,
        /// The scene's duration in seconds.
        duration_s: f64,
    },
    /// The generated events did not form a valid recording (a bug).
    #[error("internal error, the simulated events are not a valid recording: {0}")]
    Recording(#[from] EventError),
}

/// Counts and facts about one simulation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimStats {
    /// Events caused by objects (label >= 1).
    pub signal_events: u64,
    /// Background-activity events (shot and leak noise).
    pub background_events: u64,
    /// Events of hot pixels.
    pub hot_pixel_events: u64,
    /// Events of the flicker region.
    pub flicker_events: u64,
    /// Threshold crossings dropped by the refractory period.
    pub refractory_dropped: u64,
    /// Positions `(x, y)` of the hot pixels.
    pub hot_pixels: Vec<(u16, u16)>,
    /// Simulation time step in microseconds.
    pub step_us: f64,
    /// Duration of the recording in microseconds.
    pub duration_us: i64,
}

impl SimStats {
    /// All noise events (label 0).
    pub fn noise_events(&self) -> u64 {
        self.background_events + self.hot_pixel_events + self.flicker_events
    }
}

/// The output of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Events (sorted by time, ties in generation order) and APS timestamps.
    pub recording: Recording,
    /// Per-event label, same order as the events: 0 noise, 1..=n object id.
    pub labels: Vec<u32>,
    /// True object states per window (see the crate docs), `mode` = `Truth`,
    /// sorted by window then id.
    pub tracks: Vec<ObjectState>,
    /// Counts.
    pub stats: SimStats,
}

impl Simulation {
    /// One label row per event in recording order, with the window index by
    /// the paper's APS rule (tail kept, `evtrack_core::windows`).
    pub fn label_rows(&self) -> Vec<LabelRow> {
        let ev = self.recording.events();
        let mut rows: Vec<LabelRow> = ev
            .iter()
            .zip(&self.labels)
            .map(|(e, &label)| LabelRow { t_us: e.t, x: e.x, y: e.y, p: e.p, frame: 0, label })
            .collect();
        if let Ok(ws) = windows(&self.recording, &WindowRule::Aps { keep_tail: true }) {
            for w in ws {
                for r in &mut rows[w.range] {
                    r.frame = w.index as u32;
                }
            }
        }
        rows
    }
}

/// Simulates `scene` with all randomness drawn from `seed` (ChaCha8). The same
/// scene and seed give identical output on any machine and thread count.
/// Uses two threads (std::thread::scope) over independent bands of rows.
pub fn simulate(scene: &Scene, seed: u64) -> Result<Simulation, SimError> {
    engine::run(scene, seed)
}
