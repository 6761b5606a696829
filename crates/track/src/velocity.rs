//! Velocity from centroid displacement, exponentially smoothed.
//!
//! The raw velocity between two successive windows is the centroid
//! displacement divided by the time between the two windows' centres,
//! `v_raw = (c_now - c_prev) / (t_now - t_prev)` in px/s, so windows of
//! different lengths are handled. It is smoothed exponentially:
//! `v = alpha * v_raw + (1 - alpha) * v_prev`, with `alpha` =
//! [`Velocity::DEFAULT_ALPHA`] (0.5) unless configured. The first raw
//! measurement initialises `v` directly (there is no earlier value to blend).

/// A smoothed velocity estimate in px/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Velocity {
    v: [f64; 2],
    samples: u32,
}

impl Velocity {
    /// Default smoothing factor (weight of the newest raw measurement).
    pub const DEFAULT_ALPHA: f64 = 0.5;

    /// No measurement yet: zero velocity.
    pub fn new() -> Self {
        Self::default()
    }

    /// Current estimate `(vx, vy)` in px/s.
    pub fn get(&self) -> [f64; 2] {
        self.v
    }

    /// Number of raw measurements folded in.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Folds in the displacement `prev -> now` over `dt_s` seconds (ignored when
    /// `dt_s` is not positive and finite, or the raw velocity is not finite).
    /// `alpha` is clamped to `[0, 1]`.
    pub fn update(&mut self, prev: [f64; 2], now: [f64; 2], dt_s: f64, alpha: f64) {
        self.fold(prev, now, dt_s, alpha, [true, true]);
    }

    /// [`Velocity::update`] on the axes where `axes` is true only (`[x, y]`);
    /// the other components keep their value. Needs an earlier measurement
    /// (ignored on a velocity without samples).
    pub fn update_axes(&mut self, prev: [f64; 2], now: [f64; 2], dt_s: f64, alpha: f64, axes: [bool; 2]) {
        if self.samples > 0 {
            self.fold(prev, now, dt_s, alpha, axes);
        }
    }

    /// Blends in a velocity `raw` (px/s) measured otherwise than by a
    /// displacement (the local flow of a tracked object, crate docs step 5), as
    /// [`Velocity::update`] blends a displacement's. Needs an earlier
    /// measurement, like [`Velocity::update_axes`]; a non-finite `raw` is ignored.
    pub fn blend(&mut self, raw: [f64; 2], alpha: f64) {
        if self.samples > 0 {
            self.fold_raw(raw, alpha, [true, true]);
        }
    }

    /// The common body: the raw velocity on the `axes` blended in (the first
    /// sample is taken as it is).
    fn fold(&mut self, prev: [f64; 2], now: [f64; 2], dt_s: f64, alpha: f64, axes: [bool; 2]) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        self.fold_raw([(now[0] - prev[0]) / dt_s, (now[1] - prev[1]) / dt_s], alpha, axes);
    }

    fn fold_raw(&mut self, raw: [f64; 2], alpha: f64, axes: [bool; 2]) {
        if (0..2).any(|k| axes[k] && !raw[k].is_finite()) {
            return;
        }
        let a = if self.samples == 0 { 1.0 } else { alpha.clamp(0.0, 1.0) };
        for k in (0..2).filter(|&k| axes[k]) {
            self.v[k] = a * raw[k] + (1.0 - a) * self.v[k];
        }
        self.samples += 1;
    }

    /// The displacement over `dt_s` seconds at the current velocity.
    pub fn displacement(&self, dt_s: f64) -> [f64; 2] {
        [self.v[0] * dt_s, self.v[1] * dt_s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unequal_windows_and_smoothing() {
        let mut v = Velocity::new();
        assert_eq!(v.get(), [0.0, 0.0]);
        // 10 px in 0.01 s = 1000 px/s.
        v.update([0.0, 0.0], [10.0, 0.0], 0.01, 0.5);
        assert_eq!(v.get(), [1000.0, 0.0]);
        // Same speed over a window twice as long: unchanged.
        v.update([10.0, 0.0], [30.0, 0.0], 0.02, 0.5);
        assert!((v.get()[0] - 1000.0).abs() < 1e-9);
        // A new raw speed of 0 halves it with alpha 0.5.
        v.update([30.0, 0.0], [30.0, 0.0], 0.02, 0.5);
        assert!((v.get()[0] - 500.0).abs() < 1e-9);
        // Non-positive dt is ignored.
        v.update([30.0, 0.0], [99.0, 0.0], 0.0, 0.5);
        assert_eq!(v.samples(), 3);
        assert!((v.displacement(0.1)[0] - 50.0).abs() < 1e-9);
        // One axis only: y keeps its value, x blends 1000 px/s in.
        let mut v = Velocity::new();
        v.update_axes([0.0, 0.0], [1.0, 1.0], 0.01, 0.5, [true, false]);
        assert_eq!(v.samples(), 0, "no earlier measurement: ignored");
        v.update([0.0, 0.0], [0.0, 2.0], 0.01, 0.5);
        v.update_axes([0.0, 2.0], [10.0, 9.0], 0.01, 0.5, [true, false]);
        assert_eq!(v.get(), [500.0, 200.0]);
        assert_eq!(v.samples(), 2);
        // A non-finite raw velocity is ignored (on a measured axis).
        v.update([0.0, 0.0], [f64::INFINITY, 0.0], 0.01, 0.5);
        v.update_axes([0.0, 0.0], [0.0, f64::NAN], 0.01, 0.5, [false, true]);
        assert_eq!((v.get(), v.samples()), ([500.0, 200.0], 2));
        // A velocity measured otherwise (the local flow) blends in like a displacement's, once
        // there is an earlier measurement; a non-finite one is ignored.
        let mut v = Velocity::new();
        v.blend([100.0, 0.0], 0.5);
        assert_eq!((v.get(), v.samples()), ([0.0, 0.0], 0), "no earlier measurement: ignored");
        v.update([0.0, 0.0], [2.0, 0.0], 0.01, 0.5);
        v.blend([100.0, 40.0], 0.5);
        assert_eq!((v.get(), v.samples()), ([150.0, 20.0], 2));
        v.blend([f64::NAN, 0.0], 0.5);
        assert_eq!((v.get(), v.samples()), ([150.0, 20.0], 2));
    }
}
