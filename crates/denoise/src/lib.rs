//! evtrack-denoise: noise removal for event cameras, usable on its own (it depends only on
//! `evtrack-core`'s event types and `thiserror`).
//!
//! Two families:
//!
//! - **DBSCAN noise removal with an elbow-chosen eps** (the first step of Ghorab et al.'s hybrid
//!   method): [`denoise_window`] clusters one window's distinct active pixels (or its raw events in
//!   scaled (x, y, t), [`Space`]) with exact DBSCAN ([`dbscan`], [`dbscan_pixels`]); eps comes from
//!   the k-distance elbow found as Python's kneed does ([`elbow_eps`], [`ElbowParams`]) or is
//!   given ([`EpsRule`]); MinPts is the reference's 10, 2 x dimensions or given ([`MinPts`]); the
//!   paper drops DBSCAN noise, the reference code keeps core points only ([`Keep`]). Every window
//!   reports its eps and fallback ([`WindowReport`]). Callers that need only which pixels survive
//!   get the same decisions faster, without the clusters ([`ValidDbscanParams::keep_pixels`],
//!   [`PixelKeep`]). The elbow's curve ([`CurveKind`]) is the per-point mean of the 12 nearest
//!   distances (the default, as the paper describes the reference), the 12th nearest, or the
//!   reference code's curve as written ([`CurveKind::ColumnMeans`]: with no cap and no lattice
//!   floor, the eps of the paper's `main.py` to the bit).
//! - **Streaming filters** with one protocol ([`EventFilter`]): the background-activity filter
//!   ([`BackgroundActivityFilter`]), its k-support generalisation, the spatio-temporal correlation
//!   filter ([`StcfFilter`]), the refractory filter ([`RefractoryFilter`]) and the hot-pixel filter
//!   ([`HotPixelFilter`]); and [`roc_sweep`] to measure signal/noise survival over a parameter sweep.
//!
//! ```
//! use evtrack_denoise::{denoise_window, DbscanParams, ElbowParams, EpsRule, Event, Keep, MinPts, Resolution};
//!
//! // a dense 6x6 blob of events and two isolated noise events
//! let mut events = Vec::new();
//! for y in 10..16u16 {
//!     for x in 20..26u16 {
//!         events.push(Event::new(events.len() as i64, x, y, true));
//!     }
//! }
//! events.push(Event::new(100, 100, 50, false));
//! events.push(Event::new(101, 300, 200, true));
//!
//! // the reference setting: elbow eps (k = 12, mean curve, kneed), MinPts 10, paper's removal.
//! // On so small a window the knee lands below 2 px, where no pixel can have 10 neighbours (a
//! // disk of radius below 2 holds 9 pixels): everything goes, as in the reference code
//! let report = denoise_window(&events, Resolution::DAVIS346, &DbscanParams::default()).unwrap();
//! assert_eq!(report.events_in, 38);
//! assert!(report.eps < 2.0);
//! assert_eq!(report.events_out, 0);
//!
//! // the lattice floor (on in `evtrack run`) raises such an eps to the smallest at which a full
//! // disk holds MinPts pixels: the blob stays, the isolated events go
//! let elbow = ElbowParams { lattice_floor: true, ..Default::default() };
//! let floored = DbscanParams { eps: EpsRule::Elbow(elbow), ..Default::default() };
//! let report = denoise_window(&events, Resolution::DAVIS346, &floored).unwrap();
//! assert_eq!((report.eps, report.events_out), (2.0, 36));
//!
//! // a given eps and MinPts: exactly textbook DBSCAN on the active pixels
//! let params = DbscanParams { eps: EpsRule::Fixed(1.5), min_pts: MinPts::Given(4), keep: Keep::NoiseFree, ..Default::default() };
//! let report = denoise_window(&events, Resolution::DAVIS346, &params).unwrap();
//! assert_eq!(report.events_out, 36);
//! assert_eq!(report.keep[36..], [false, false]);
//! ```

mod dbscan;
mod elbow;
mod filters;
mod kneedle;
mod knn;
mod lattice;
mod roc;
mod window;

pub use dbscan::{Clustering, DbscanError, MAX_COORDINATE, NOISE, PointKind, dbscan, dbscan_pixels};
pub use elbow::{
    CurveKind, ElbowParams, ElbowReport, Fallback, PixelNeighbours, apply_lattice_floor, elbow_eps, k_distance_curve,
    k_distance_curve_pixels, lattice_eps_floor, lattice_floor_for, percentile_sorted,
};
pub use filters::{
    BackgroundActivityFilter, Counters, EventFilter, FilterError, HotPixelFilter, HotPixelRule, RefractoryFilter,
    StcfFilter,
};
pub use kneedle::{Knee, kneedle_convex_increasing};
pub use roc::{RocError, RocPoint, roc_sweep};
pub use window::{
    DbscanParams, DenoiseError, EpsRule, Keep, MAX_MIN_PTS, MinPts, ParamError, PixelKeep, PixelReport, Space,
    ValidDbscanParams, WindowReport, denoise_window,
};

/// The event and sensor types of the API, and the cutting of a recording into windows (from
/// `evtrack-core`), so that a user of this crate alone need not depend on that one too.
pub use evtrack_core::{Event, Recording, Resolution, Window, WindowRule, windows};

/// Window-like pixel sets for the unit tests.
#[cfg(test)]
pub(crate) mod test_sets {
    use rand::Rng;

    /// Distinct pixels (sorted) of a DAVIS346 window: `blob` draws in a 30 x 25 box at a random
    /// place, `noise` draws uniform over the sensor.
    pub fn blob_and_noise(rng: &mut impl Rng, blob: usize, noise: usize) -> Vec<[u16; 2]> {
        let mut set = std::collections::BTreeSet::new();
        let (cx, cy) = (rng.gen_range(20..300u16), rng.gen_range(20..220u16));
        for _ in 0..blob {
            set.insert([cx + rng.gen_range(0..30), cy + rng.gen_range(0..25)]);
        }
        for _ in 0..noise {
            set.insert([rng.gen_range(0..346), rng.gen_range(0..260)]);
        }
        set.into_iter().collect()
    }
}
