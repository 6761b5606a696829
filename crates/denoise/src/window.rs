//! The paper's noise-removal step on one window: DBSCAN with an elbow-chosen eps.

use evtrack_core::{Event, Resolution};
use thiserror::Error;

use crate::dbscan::{Clustering, DbscanError, dbscan, dbscan_pixels_near, keep_pixels_near};
use crate::elbow::{
    ElbowParams, ElbowReport, Fallback, NearRows, PixelNeighbours, apply_lattice_floor, elbow_eps, k_distance_curve,
};

thread_local! {
    /// Pixel -> rank table of [`ValidDbscanParams::denoise_window`], all `u32::MAX` between
    /// calls, kept per thread for its allocation (one entry per sensor pixel).
    static PIXEL_MAP_SCRATCH: std::cell::Cell<Vec<u32>> = const { std::cell::Cell::new(Vec::new()) };
    /// The neighbour table of the last window's elbow on this thread, kept for its allocations
    /// (a few hundred kB per window; allocating them afresh costs page faults).
    static NEIGHBOURS_SCRATCH: std::cell::Cell<PixelNeighbours> = std::cell::Cell::new(PixelNeighbours::default());
}

/// How eps is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EpsRule {
    /// Per window from the k-distance elbow (the paper and the reference code).
    Elbow(ElbowParams),
    /// A given eps (pixels, or pixels in the scaled (x, y, t) space). Finite and `> 0`.
    Fixed(f64),
}

impl Default for EpsRule {
    fn default() -> Self {
        EpsRule::Elbow(ElbowParams::default())
    }
}

/// How MinPts is chosen. It counts the point itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MinPts {
    /// 10, the reference code's `min_samples`.
    #[default]
    Reference,
    /// The paper's rule of thumb, 2 x dimensions: 4 for pixels, 6 for (x, y, t).
    TwiceDims,
    /// A given value (at least 1).
    Given(usize),
}

/// Which events survive the noise removal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Keep {
    /// Drop DBSCAN noise only; core and border points stay (the paper). Default.
    #[default]
    NoiseFree,
    /// Keep core points only; border points are dropped too (the reference code).
    CoreOnly,
}

/// What DBSCAN clusters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Space {
    /// The window's distinct active pixels `(x, y)`, in row-major order (the reference code);
    /// every event inherits its pixel's result. Default.
    #[default]
    Pixels,
    /// The raw events as points `(x, y, s * (t - t0))`, with `t` in microseconds, `t0` the window's
    /// first event time and `s = px_per_us` pixels per microsecond (for example `0.001`: 1 ms of
    /// time weighs as much as 1 pixel). Events at the same pixel and time are distinct points.
    EventsXyt {
        /// Time scale in pixels per microsecond, finite and `> 0`.
        px_per_us: f64,
    },
}

/// Parameters of the DBSCAN noise removal (defaults: the paper's removal rule with the reference
/// code's eps and MinPts). Check them with [`DbscanParams::check`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DbscanParams {
    /// eps rule.
    pub eps: EpsRule,
    /// MinPts rule.
    pub min_pts: MinPts,
    /// Removal mode.
    pub keep: Keep,
    /// Points clustered.
    pub space: Space,
}

/// A broken rule of [`DbscanParams`]; one variant per rule.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParamError {
    /// A fixed eps must be finite and positive.
    #[error("eps must be a finite number > 0, got {eps}")]
    EpsNotPositive {
        /// The value given.
        eps: f64,
    },
    /// The elbow needs at least 2 neighbours (the point itself and one other).
    #[error("the elbow's k counts the point itself and must be at least 2, got {k}")]
    ElbowKTooSmall {
        /// The value given.
        k: usize,
    },
    /// Kneedle's sensitivity must be finite and `>= 0`.
    #[error("the Kneedle sensitivity S must be a finite number >= 0, got {s}")]
    BadSensitivity {
        /// The value given.
        s: f64,
    },
    /// The smoothing polynomial's degree must be 1 to 15.
    #[error("the polynomial degree must be between 1 and 15, got {degree}")]
    BadDegree {
        /// The value given.
        degree: usize,
    },
    /// The cap percentile must be within 0 to 100.
    #[error("the cap percentile must be between 0 and 100, got {p}")]
    BadPercentile {
        /// The value given.
        p: f64,
    },
    /// MinPts must be at least 1.
    #[error("MinPts counts the point itself and must be at least 1, got 0")]
    ZeroMinPts,
    /// MinPts above [`MAX_MIN_PTS`]: no window holds that many points, and the lattice floor's
    /// search grows with it.
    #[error("MinPts must be at most {max}, got {min_pts}")]
    MinPtsTooLarge {
        /// The value given.
        min_pts: usize,
        /// The limit, [`MAX_MIN_PTS`].
        max: usize,
    },
    /// The time scale must be finite and positive.
    #[error("the time scale must be a finite number of pixels per microsecond > 0, got {px_per_us}")]
    BadTimeScale {
        /// The value given.
        px_per_us: f64,
    },
}

/// Parameters that passed [`DbscanParams::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidDbscanParams {
    params: DbscanParams,
    min_pts: usize,
}

impl DbscanParams {
    /// Checks every rule (see [`ParamError`]).
    pub fn check(&self) -> Result<ValidDbscanParams, ParamError> {
        match self.eps {
            EpsRule::Fixed(eps) if !(eps.is_finite() && eps > 0.0) => return Err(ParamError::EpsNotPositive { eps }),
            EpsRule::Elbow(e) => {
                if e.k < 2 {
                    return Err(ParamError::ElbowKTooSmall { k: e.k });
                }
                if !(e.sensitivity.is_finite() && e.sensitivity >= 0.0) {
                    return Err(ParamError::BadSensitivity { s: e.sensitivity });
                }
                if !(1..=15).contains(&e.degree) {
                    return Err(ParamError::BadDegree { degree: e.degree });
                }
                if !(0.0..=100.0).contains(&e.cap_percentile) {
                    return Err(ParamError::BadPercentile { p: e.cap_percentile });
                }
            }
            EpsRule::Fixed(_) => {}
        }
        let dims = match self.space {
            Space::Pixels => 2,
            Space::EventsXyt { px_per_us } => {
                if !(px_per_us.is_finite() && px_per_us > 0.0) {
                    return Err(ParamError::BadTimeScale { px_per_us });
                }
                3
            }
        };
        let min_pts = match self.min_pts {
            MinPts::Reference => 10,
            MinPts::TwiceDims => 2 * dims,
            MinPts::Given(0) => return Err(ParamError::ZeroMinPts),
            MinPts::Given(m) if m > MAX_MIN_PTS => {
                return Err(ParamError::MinPtsTooLarge { min_pts: m, max: MAX_MIN_PTS });
            }
            MinPts::Given(m) => m,
        };
        Ok(ValidDbscanParams { params: *self, min_pts })
    }
}

impl ValidDbscanParams {
    /// The checked parameters.
    pub fn params(&self) -> &DbscanParams {
        &self.params
    }

    /// The MinPts value in force.
    pub fn min_pts(&self) -> usize {
        self.min_pts
    }
}

/// The largest MinPts [`DbscanParams::check`] accepts (2^20): a window has far fewer points,
/// and the lattice floor's disk search ([`crate::lattice_eps_floor`]) grows with MinPts.
pub const MAX_MIN_PTS: usize = 1 << 20;

/// Why a window could not be denoised.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DenoiseError {
    /// The parameters break a rule.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// An event lies outside the sensor.
    #[error("event {index} at (x={x}, y={y}) lies outside the {width}x{height} sensor")]
    OutOfSensor {
        /// Index of the event in the window.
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
    /// The sensor has more pixels than the per-window pixel table is kept for
    /// ([`Resolution::MAX_MAP_PIXELS`]).
    #[error(
        "sensor resolution {width}x{height} has {} pixels; noise removal keeps a table per pixel for at most {} \
         (4096x4096)",
        *width as usize * *height as usize,
        Resolution::MAX_MAP_PIXELS
    )]
    SensorTooLarge {
        /// Width.
        width: u16,
        /// Height.
        height: u16,
    },
    /// DBSCAN rejected its input.
    #[error(transparent)]
    Dbscan(#[from] DbscanError),
    /// [`ValidDbscanParams::denoise_pixels`] was asked for with points in (x, y, scaled t).
    #[error("noise removal on pixels needs the pixel space; the parameters ask for points in (x, y, t)")]
    NotPixelSpace,
}

/// What the noise removal kept of a window's distinct pixels
/// ([`ValidDbscanParams::denoise_pixels`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PixelReport {
    /// Per pixel, in the order given: whether it (and so every event on it) survives.
    pub keep: Vec<bool>,
    /// eps used.
    pub eps: f64,
    /// MinPts used.
    pub min_pts: usize,
    /// The elbow's outcome, `None` for a fixed eps.
    pub elbow: Option<ElbowReport>,
    /// The floor eps was raised to from the elbow's ([`ElbowParams::lattice_floor`]), if it was.
    pub lattice_floor: Option<f64>,
    /// DBSCAN's result on the pixels (same order).
    pub clustering: Clustering,
}

impl PixelReport {
    /// The elbow's fallback, if one applied.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.elbow.as_ref().and_then(|e| e.fallback.as_ref())
    }
}

/// What the noise removal kept of a window's distinct pixels, without DBSCAN's clusters
/// ([`ValidDbscanParams::keep_pixels`], [`ValidDbscanParams::keep_neighbours`]): the same
/// decisions as a [`PixelReport`]'s.
#[derive(Debug, Clone, PartialEq)]
pub struct PixelKeep {
    /// Per pixel, in the order given: whether it (and so every event on it) survives.
    pub keep: Vec<bool>,
    /// eps used.
    pub eps: f64,
    /// MinPts used.
    pub min_pts: usize,
    /// The elbow's outcome, `None` for a fixed eps.
    pub elbow: Option<ElbowReport>,
    /// The floor eps was raised to from the elbow's ([`ElbowParams::lattice_floor`]), if it was.
    pub lattice_floor: Option<f64>,
}

impl PixelKeep {
    /// The elbow's fallback, if one applied.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.elbow.as_ref().and_then(|e| e.fallback.as_ref())
    }
}

/// What the noise removal did to one window.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowReport {
    /// Per event of the window: whether it survives.
    pub keep: Vec<bool>,
    /// eps used.
    pub eps: f64,
    /// MinPts used.
    pub min_pts: usize,
    /// The elbow's outcome, `None` for a fixed eps.
    pub elbow: Option<ElbowReport>,
    /// The floor eps was raised to from the elbow's ([`ElbowParams::lattice_floor`], pixels
    /// only), if it was.
    pub lattice_floor: Option<f64>,
    /// The points clustered: the distinct active pixels in row-major order ([`Space::Pixels`]), or
    /// empty for [`Space::EventsXyt`] (the points are then the events themselves).
    pub pixels: Vec<[u16; 2]>,
    /// DBSCAN's result on the points.
    pub clustering: Clustering,
    /// Events in the window.
    pub events_in: usize,
    /// Events kept.
    pub events_out: usize,
}

impl WindowReport {
    /// The fallback used by the elbow, if any.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.elbow.as_ref().and_then(|e| e.fallback.as_ref())
    }

    /// Number of points clustered.
    pub fn n_points(&self) -> usize {
        self.clustering.labels.len()
    }
}

/// [`ValidDbscanParams::pixel_dbscan`]'s outcome: the eps used, the elbow's report, the floor eps
/// was raised to (if it was), and DBSCAN's result.
struct PixelDbscan {
    eps: f64,
    elbow: Option<ElbowReport>,
    lattice_floor: Option<f64>,
    clustering: Clustering,
}

/// Denoises one window (checks `params` first; see [`ValidDbscanParams::denoise_window`]).
pub fn denoise_window(events: &[Event], res: Resolution, params: &DbscanParams) -> Result<WindowReport, DenoiseError> {
    params.check()?.denoise_window(events, res)
}

impl ValidDbscanParams {
    /// Noise removal on a window's distinct active pixels, given directly in any order (for callers
    /// that have grouped the events by pixel already): eps by the rule ([`EpsRule`]), exact DBSCAN
    /// with the MinPts in force, and per pixel whether it survives by the [`Keep`] mode — the same
    /// decisions [`ValidDbscanParams::denoise_window`] makes for the events on those pixels.
    /// Needs [`Space::Pixels`]; pixels should be distinct (a window's active pixels are): with
    /// duplicates DBSCAN is still exact, but slower, and the elbow's curve counts a pixel once
    /// among its neighbours where scikit-learn would count each copy (at distance 0), so an elbow
    /// eps may differ from the reference's.
    pub fn denoise_pixels(&self, pixels: &[[u16; 2]]) -> Result<PixelReport, DenoiseError> {
        self.pixel_report(pixels, None)
    }

    /// [`ValidDbscanParams::denoise_pixels`] on `nb`'s pixels, reusing their nearest distances
    /// (for the elbow's curve when its `k` is `nb`'s, and for DBSCAN's core test when MinPts is
    /// at most `nb`'s `k`): the same decisions, without searching the neighbours again.
    pub fn denoise_neighbours(&self, nb: &PixelNeighbours) -> Result<PixelReport, DenoiseError> {
        self.pixel_report(nb.pixels(), Some(nb))
    }

    /// [`ValidDbscanParams::denoise_pixels`]'s decisions alone: which pixels survive, without
    /// DBSCAN's clusters, which are never formed (on distinct pixels a pixel survives when it is
    /// a core point, or, with [`Keep::NoiseFree`], when a core point lies within eps of it). For
    /// callers that need only the decisions; faster.
    pub fn keep_pixels(&self, pixels: &[[u16; 2]]) -> Result<PixelKeep, DenoiseError> {
        self.pixel_keep(pixels, None)
    }

    /// [`ValidDbscanParams::keep_pixels`] on `nb`'s pixels, reusing their nearest distances as
    /// [`ValidDbscanParams::denoise_neighbours`] does: its decisions, without the clusters.
    pub fn keep_neighbours(&self, nb: &PixelNeighbours) -> Result<PixelKeep, DenoiseError> {
        self.pixel_keep(nb.pixels(), Some(nb))
    }

    /// [`ValidDbscanParams::denoise_pixels`], with the pixels' nearest distances if known.
    fn pixel_report(&self, pixels: &[[u16; 2]], nb: Option<&PixelNeighbours>) -> Result<PixelReport, DenoiseError> {
        if self.params.space != Space::Pixels {
            return Err(DenoiseError::NotPixelSpace);
        }
        let PixelDbscan { eps, elbow, lattice_floor, clustering } = self.pixel_dbscan(pixels, nb)?;
        let keep = (0..pixels.len()).map(|i| self.keeps(&clustering, i)).collect();
        Ok(PixelReport { keep, eps, min_pts: self.min_pts, elbow, lattice_floor, clustering })
    }

    /// [`ValidDbscanParams::keep_pixels`], with the pixels' nearest distances if known.
    fn pixel_keep(&self, pixels: &[[u16; 2]], nb: Option<&PixelNeighbours>) -> Result<PixelKeep, DenoiseError> {
        if self.params.space != Space::Pixels {
            return Err(DenoiseError::NotPixelSpace);
        }
        let border = self.params.keep == Keep::NoiseFree;
        let (eps, elbow, lattice_floor, keep) =
            self.with_pixel_eps(pixels, nb, |eps, near| keep_pixels_near(pixels, eps, self.min_pts, near, border))?;
        Ok(PixelKeep { keep, eps, min_pts: self.min_pts, elbow, lattice_floor })
    }

    /// eps by the rule (raised by the lattice floor if asked), then DBSCAN on distinct pixels
    /// (with their nearest distances if known).
    fn pixel_dbscan(&self, pixels: &[[u16; 2]], nb: Option<&PixelNeighbours>) -> Result<PixelDbscan, DenoiseError> {
        let (eps, elbow, lattice_floor, clustering) =
            self.with_pixel_eps(pixels, nb, |eps, near| dbscan_pixels_near(pixels, eps, self.min_pts, near))?;
        Ok(PixelDbscan { eps, elbow, lattice_floor, clustering })
    }

    /// eps by the rule for distinct `pixels` (raised by the lattice floor if asked), from `nb`'s
    /// nearest distances when they fit the elbow's `k` (else computed here), then `run(eps, near)`
    /// with the nearest distances as hints ([`NearRows`]; `None` for a fixed eps without `nb`). Returns
    /// eps, the elbow's report, the floor applied, and `run`'s result.
    fn with_pixel_eps<R>(
        &self,
        pixels: &[[u16; 2]],
        nb: Option<&PixelNeighbours>,
        run: impl FnOnce(f64, Option<NearRows<'_>>) -> Result<R, DbscanError>,
    ) -> Result<(f64, Option<ElbowReport>, Option<f64>, R), DenoiseError> {
        let mut own = None;
        let mut floor = None;
        let (eps, elbow) = match self.params.eps {
            EpsRule::Fixed(eps) => (eps, None),
            EpsRule::Elbow(ep) => {
                let nb = match nb {
                    Some(nb) if nb.k() == ep.k.min(pixels.len()) => nb,
                    _ => {
                        let mut scratch = NEIGHBOURS_SCRATCH.take();
                        scratch.recompute(pixels, ep.k);
                        own.insert(scratch)
                    }
                };
                let r = elbow_eps(&nb.curve(ep.curve), &ep);
                let eps;
                (eps, floor) = apply_lattice_floor(r.eps, ep.lattice_floor, self.min_pts);
                (eps, Some(r))
            }
        };
        let near = own.as_ref().or(nb).and_then(PixelNeighbours::near);
        let out = run(eps, near);
        if let Some(scratch) = own {
            NEIGHBOURS_SCRATCH.set(scratch);
        }
        Ok((eps, elbow, floor, out?))
    }

    /// Whether point `i` of a clustering survives by the [`Keep`] mode.
    fn keeps(&self, c: &Clustering, i: usize) -> bool {
        match self.params.keep {
            Keep::NoiseFree => c.labels[i] != crate::NOISE,
            Keep::CoreOnly => c.core[i],
        }
    }

    /// Denoises one window of events: builds the points ([`Space`]), picks eps ([`EpsRule`]), runs
    /// exact DBSCAN with the MinPts in force and keeps events by the [`Keep`] mode. Events need not
    /// be sorted; they must lie on the sensor, of at most [`Resolution::MAX_MAP_PIXELS`] pixels.
    pub fn denoise_window(&self, events: &[Event], res: Resolution) -> Result<WindowReport, DenoiseError> {
        if res.pixels() > Resolution::MAX_MAP_PIXELS {
            return Err(DenoiseError::SensorTooLarge { width: res.width, height: res.height });
        }
        for (index, e) in events.iter().enumerate() {
            if !res.contains(e.x, e.y) {
                return Err(DenoiseError::OutOfSensor { index, x: e.x, y: e.y, width: res.width, height: res.height });
            }
        }
        let p = &self.params;
        let (pixels, event_point, clustering, eps, elbow, lattice_floor) = match p.space {
            Space::Pixels => {
                // a per-sensor-pixel table, all u32::MAX between calls (kept per thread)
                let mut map = PIXEL_MAP_SCRATCH.take();
                if map.len() < res.pixels() {
                    map.resize(res.pixels(), u32::MAX);
                }
                let mut active: Vec<u32> = Vec::new();
                for e in events {
                    let i = res.index(e.x, e.y);
                    if map[i] == u32::MAX {
                        map[i] = 0;
                        active.push(i as u32);
                    }
                }
                active.sort_unstable();
                let w = res.width as u32;
                let pixels: Vec<[u16; 2]> = active.iter().map(|&i| [(i % w) as u16, (i / w) as u16]).collect();
                for (rank, &i) in active.iter().enumerate() {
                    map[i as usize] = rank as u32;
                }
                let event_point: Vec<u32> = events.iter().map(|e| map[res.index(e.x, e.y)]).collect();
                for &i in &active {
                    map[i as usize] = u32::MAX;
                }
                PIXEL_MAP_SCRATCH.set(map);
                let r = self.pixel_dbscan(&pixels, None)?;
                (pixels, event_point, r.clustering, r.eps, r.elbow, r.lattice_floor)
            }
            Space::EventsXyt { px_per_us } => {
                let t0 = events.iter().map(|e| e.t).min().unwrap_or(0);
                let pts: Vec<[f64; 3]> = events
                    .iter()
                    .map(|e| [e.x as f64, e.y as f64, (i128::from(e.t) - i128::from(t0)) as f64 * px_per_us])
                    .collect();
                // (a time scale that puts the times beyond DBSCAN's coordinate limit is named
                // here, before the elbow's curve turns it into an eps of NaN)
                if let Some(index) = pts.iter().position(|q| !q[2].is_finite() || q[2].abs() > crate::MAX_COORDINATE) {
                    let value = pts[index][2];
                    return Err(
                        DbscanError::CoordinateTooLarge { index, dim: 2, value, limit: crate::MAX_COORDINATE }.into()
                    );
                }
                let (eps, elbow) = match p.eps {
                    EpsRule::Fixed(eps) => (eps, None),
                    EpsRule::Elbow(ep) => {
                        let curve = k_distance_curve(&pts, ep.k, ep.curve);
                        let r = elbow_eps(&curve, &ep);
                        (r.eps, Some(r))
                    }
                };
                let c = dbscan(&pts, eps, self.min_pts)?;
                (Vec::new(), (0..events.len() as u32).collect(), c, eps, elbow, None)
            }
        };
        let keep: Vec<bool> = event_point.iter().map(|&i| self.keeps(&clustering, i as usize)).collect();
        let events_out = keep.iter().filter(|&&k| k).count();
        Ok(WindowReport {
            keep,
            eps,
            min_pts: self.min_pts,
            elbow,
            lattice_floor,
            pixels,
            clustering,
            events_in: events.len(),
            events_out,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elbow(f: impl FnOnce(&mut ElbowParams)) -> DbscanParams {
        let mut e = ElbowParams::default();
        f(&mut e);
        DbscanParams { eps: EpsRule::Elbow(e), ..Default::default() }
    }

    /// The lattice floor: a filled block's elbow eps (below 2 px) leaves MinPts 10 no core point
    /// and removes every pixel; with the floor eps is 2 px, reported, and the block stays. The
    /// same through `denoise_window` and `denoise_neighbours`. A one-pixel window's eps (0)
    /// becomes 1 px, or the floor.
    #[test]
    fn lattice_floor_raises_a_dense_windows_eps() {
        assert_eq!(crate::lattice_floor_for(1), 1.0);
        assert_eq!(crate::lattice_floor_for(5), 1.0);
        assert_eq!(crate::lattice_floor_for(9), 2f64.sqrt());
        assert_eq!(crate::lattice_floor_for(10), 2.0);
        assert_eq!(crate::lattice_floor_for(13), 2.0);
        assert_eq!(crate::lattice_floor_for(14), 5f64.sqrt());
        let px: Vec<[u16; 2]> = (0..30u16).flat_map(|y| (0..30u16).map(move |x| [100 + x, 80 + y])).collect();
        let events: Vec<Event> =
            px.iter().enumerate().map(|(i, p)| Event { t: i as i64, x: p[0], y: p[1], p: true }).collect();
        let plain = elbow(|_| {}).check().unwrap();
        let floored = elbow(|e| e.lattice_floor = true).check().unwrap();
        let a = plain.denoise_pixels(&px).unwrap();
        let elbow_eps = a.elbow.as_ref().unwrap().eps;
        assert!(elbow_eps < 2.0, "the block's elbow eps {elbow_eps}");
        assert_eq!((a.eps, a.lattice_floor), (elbow_eps, None));
        assert!(a.keep.iter().all(|&k| !k), "no core point below the floor");
        let b = floored.denoise_pixels(&px).unwrap();
        assert_eq!((b.eps, b.lattice_floor), (2.0, Some(2.0)));
        assert_eq!(b.elbow.as_ref().unwrap().eps, elbow_eps, "the elbow's own eps is reported");
        assert!(b.keep.iter().all(|&k| k));
        let w = floored.denoise_window(&events, Resolution::DAVIS346).unwrap();
        assert_eq!((w.eps, w.lattice_floor, w.events_out), (2.0, Some(2.0), events.len()));
        assert_eq!(floored.denoise_neighbours(&PixelNeighbours::new(&px, 12)).unwrap(), b);
        for (p, want) in [(plain, 1.0), (floored, 2.0)] {
            let one = p.denoise_pixels(&px[..1]).unwrap();
            assert_eq!((one.eps, one.lattice_floor), (want, Some(want)));
        }
    }

    /// `denoise_pixels` on the pixels in first-seen order keeps exactly the events
    /// `denoise_window` keeps, for both keep modes and both eps rules; and it refuses (x, y, t).
    #[test]
    fn pixels_entry_point_agrees_with_windows() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let res = Resolution::DAVIS346;
        for case in 0..12 {
            let mut ev = Vec::new();
            let (cx, cy) = (rng.gen_range(30..300u16), rng.gen_range(30..230u16));
            for i in 0..rng.gen_range(200..3000) {
                let (x, y) = if i % 4 == 0 {
                    (rng.gen_range(0..346), rng.gen_range(0..260))
                } else {
                    (cx + rng.gen_range(0..25), cy + rng.gen_range(0..20))
                };
                ev.push(Event::new(i, x, y, rng.gen_bool(0.5)));
            }
            for keep in [Keep::NoiseFree, Keep::CoreOnly] {
                for eps in [EpsRule::Fixed(rng.gen_range(1.0..4.0)), EpsRule::Elbow(ElbowParams::default())] {
                    let p = DbscanParams { eps, keep, ..Default::default() }.check().unwrap();
                    let w = p.denoise_window(&ev, res).unwrap();
                    let mut slot = std::collections::HashMap::new();
                    let mut px = Vec::new();
                    for e in &ev {
                        slot.entry((e.x, e.y)).or_insert_with(|| {
                            px.push([e.x, e.y]);
                            px.len() - 1
                        });
                    }
                    let r = p.denoise_pixels(&px).unwrap();
                    assert_eq!(r.eps, w.eps, "case {case}");
                    for (i, e) in ev.iter().enumerate() {
                        assert_eq!(r.keep[slot[&(e.x, e.y)]], w.keep[i], "case {case}, event {i}");
                    }
                }
            }
        }
        let xyt = DbscanParams { space: Space::EventsXyt { px_per_us: 0.01 }, ..Default::default() }.check().unwrap();
        assert_eq!(xyt.denoise_pixels(&[[1, 1]]), Err(DenoiseError::NotPixelSpace));
    }

    #[test]
    fn rule_fixed_eps_positive() {
        for eps in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let p = DbscanParams { eps: EpsRule::Fixed(eps), ..Default::default() };
            assert!(matches!(p.check(), Err(ParamError::EpsNotPositive { .. })), "{eps}");
        }
        assert!(DbscanParams { eps: EpsRule::Fixed(2.5), ..Default::default() }.check().is_ok());
    }

    #[test]
    fn rule_elbow_k_at_least_two() {
        assert_eq!(elbow(|e| e.k = 1).check(), Err(ParamError::ElbowKTooSmall { k: 1 }));
        assert!(elbow(|e| e.k = 2).check().is_ok());
    }

    #[test]
    fn rule_sensitivity_finite_non_negative() {
        assert_eq!(elbow(|e| e.sensitivity = -0.5).check(), Err(ParamError::BadSensitivity { s: -0.5 }));
        assert!(matches!(elbow(|e| e.sensitivity = f64::NAN).check(), Err(ParamError::BadSensitivity { .. })));
        assert!(elbow(|e| e.sensitivity = 0.0).check().is_ok());
    }

    #[test]
    fn rule_degree_range() {
        assert_eq!(elbow(|e| e.degree = 0).check(), Err(ParamError::BadDegree { degree: 0 }));
        assert_eq!(elbow(|e| e.degree = 16).check(), Err(ParamError::BadDegree { degree: 16 }));
        assert!(elbow(|e| e.degree = 15).check().is_ok());
    }

    #[test]
    fn rule_percentile_range() {
        assert_eq!(elbow(|e| e.cap_percentile = 101.0).check(), Err(ParamError::BadPercentile { p: 101.0 }));
        assert!(matches!(elbow(|e| e.cap_percentile = f64::NAN).check(), Err(ParamError::BadPercentile { .. })));
        assert!(elbow(|e| e.cap_percentile = 100.0).check().is_ok());
    }

    #[test]
    fn rule_min_pts_at_least_one() {
        let p = DbscanParams { min_pts: MinPts::Given(0), ..Default::default() };
        assert_eq!(p.check(), Err(ParamError::ZeroMinPts));
        let ok = DbscanParams { min_pts: MinPts::Given(1), ..Default::default() }.check().unwrap();
        assert_eq!(ok.min_pts(), 1);
        assert_eq!(DbscanParams::default().check().unwrap().min_pts(), 10);
        assert_eq!(DbscanParams { min_pts: MinPts::TwiceDims, ..Default::default() }.check().unwrap().min_pts(), 4);
    }

    #[test]
    fn rule_time_scale_positive() {
        let p = DbscanParams { space: Space::EventsXyt { px_per_us: 0.0 }, ..Default::default() };
        assert_eq!(p.check(), Err(ParamError::BadTimeScale { px_per_us: 0.0 }));
        let p = DbscanParams {
            space: Space::EventsXyt { px_per_us: 1e-3 },
            min_pts: MinPts::TwiceDims,
            ..Default::default()
        };
        assert_eq!(p.check().unwrap().min_pts(), 6);
        // a scale that puts the times beyond the coordinate limit: named, for the elbow too (its
        // curve made an eps of NaN, and the error spoke of that eps)
        let ev: Vec<Event> = (0..100).map(|i| Event::new(i * 10, (i % 7) as u16, (i % 5) as u16, true)).collect();
        for eps in [EpsRule::Elbow(ElbowParams::default()), EpsRule::Fixed(2.0)] {
            let p = DbscanParams { space: Space::EventsXyt { px_per_us: 1e300 }, eps, ..Default::default() };
            let e = p.check().unwrap().denoise_window(&ev, Resolution::new(8, 8)).unwrap_err();
            assert!(matches!(e, DenoiseError::Dbscan(DbscanError::CoordinateTooLarge { index: 1, dim: 2, .. })), "{e}");
        }
    }

    #[test]
    fn events_inherit_their_pixel_and_modes_differ_on_borders() {
        let res = Resolution::new(20, 10);
        // a 3x3 block (pixel (5,5) fires three times) and a border pixel next to it, plus a lone pixel
        let mut ev = Vec::new();
        for y in 4..7u16 {
            for x in 4..7u16 {
                ev.push(Event::new(ev.len() as i64, x, y, true));
            }
        }
        ev.push(Event::new(100, 5, 5, false));
        ev.push(Event::new(101, 5, 5, true));
        ev.push(Event::new(102, 8, 5, true)); // border: 2 px from (6,5)
        ev.push(Event::new(103, 15, 1, true)); // noise
        let mut p = DbscanParams { eps: EpsRule::Fixed(2.0), min_pts: MinPts::Given(6), ..Default::default() };
        let r = denoise_window(&ev, res, &p).unwrap();
        assert_eq!(r.n_points(), 11);
        assert_eq!(r.events_in, 13);
        assert_eq!(&r.keep[..11], &[true; 11]);
        assert_eq!(r.keep[11..], [true, false]);
        assert_eq!(r.events_out, 12);
        p.keep = Keep::CoreOnly;
        let r = denoise_window(&ev, res, &p).unwrap();
        assert_eq!(r.keep[11..], [false, false]);
        let bad = [Event::new(0, 20, 0, true)];
        assert!(matches!(denoise_window(&bad, res, &p), Err(DenoiseError::OutOfSensor { index: 0, x: 20, .. })));
    }
}
