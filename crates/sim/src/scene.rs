//! Scene description: sensor, noise, objects with shapes, textures and paths.
//! Parsed from TOML (see `fixtures/scenes/example.toml`) or built by name.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::shape::{Part, Shape};

/// A complete scene. Every field has a documented default so that a TOML file
/// only needs `name` and `[[objects]]`. Object ids are 1..=n in list order;
/// objects listed later are in front of objects listed earlier (painter's
/// order), which decides occlusion and labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name of the scene (free text).
    pub name: String,
    /// Sensor width in pixels (default 346, the DAVIS346).
    #[serde(default = "d_width")]
    pub width: u16,
    /// Sensor height in pixels (default 260).
    #[serde(default = "d_height")]
    pub height: u16,
    /// APS frame rate in frames per second (default 25, the DAVIS346 default).
    #[serde(default = "d_fps")]
    pub fps: f64,
    /// Number of APS frames; the simulated duration is `frames / fps` seconds
    /// (default 190, like DVSMOTION20 hands).
    #[serde(default = "d_frames")]
    pub frames: u32,
    /// Static background.
    #[serde(default)]
    pub background: Background,
    /// Pixel and timing parameters of the sensor.
    #[serde(default)]
    pub sensor: SensorParams,
    /// Sensor noise.
    #[serde(default)]
    pub noise: NoiseParams,
    /// Moving objects (at most 250).
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
}

fn d_width() -> u16 {
    346
}
fn d_height() -> u16 {
    260
}
fn d_fps() -> f64 {
    25.0
}
fn d_frames() -> u32 {
    190
}

/// The static background: linear intensity with a smooth random texture (the
/// texture makes uncovered background fire when an object leaves it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Background {
    /// Mean linear intensity, > 0 (default 0.25; objects are brighter).
    pub intensity: f64,
    /// Relative amplitude of the texture in [0, 0.9] (default 0.2).
    pub texture: f64,
    /// Size of the texture's features in pixels, > 0 (default 14).
    pub texture_px: f64,
}

impl Default for Background {
    fn default() -> Self {
        Self { intensity: 0.25, texture: 0.2, texture_px: 14.0 }
    }
}

/// Pixel model: log-intensity change detector with per-pixel thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorParams {
    /// Mean ON contrast threshold (log intensity), > 0 (default 0.2).
    pub contrast_on: f64,
    /// Mean OFF contrast threshold, > 0 (default 0.2).
    pub contrast_off: f64,
    /// Relative standard deviation of the per-pixel thresholds, in [0, 0.5]
    /// (default 0.1, i.e. about 0.02 in log units).
    pub contrast_sigma: f64,
    /// Refractory period in microseconds, >= 0 (default 250).
    pub refractory_us: f64,
    /// Standard deviation of the Gaussian timestamp jitter in microseconds,
    /// >= 0 (default 60).
    pub jitter_us: f64,
    /// Width of the blurred object edge (optics) in pixels, > 0 (default 1.5).
    pub edge_blur_px: f64,
    /// Largest simulation time step in microseconds, > 0 (default 4000).
    pub max_step_us: f64,
    /// Largest edge displacement per time step in pixels, > 0 (default 0.6);
    /// the step is `min(max_step_us, max_step_px / fastest speed)`.
    pub max_step_px: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            contrast_on: 0.2,
            contrast_off: 0.2,
            contrast_sigma: 0.1,
            refractory_us: 250.0,
            jitter_us: 60.0,
            edge_blur_px: 1.5,
            max_step_us: 4000.0,
            max_step_px: 0.6,
        }
    }
}

/// Sensor noise (label 0). All rates are Poisson processes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseParams {
    /// Background activity per pixel in Hz (shot plus leak noise), >= 0
    /// (default 1.2).
    pub ba_hz: f64,
    /// Fraction of the background activity that is leak noise, in [0, 1]
    /// (default 0.3); the rest is shot noise.
    pub leak_fraction: f64,
    /// Probability that a leak event is ON, in [0, 1] (default 0.9); shot
    /// noise is ON with probability 0.5.
    pub leak_on_probability: f64,
    /// Number of hot pixels at random positions (default 6).
    pub hot_pixels: u32,
    /// Mean event rate of a hot pixel in Hz, >= 0 (default 300; each hot pixel
    /// gets 0.5x to 1.5x of it).
    pub hot_pixel_hz: f64,
    /// Optional flickering region (a lamp): none by default.
    pub flicker: Option<Flicker>,
}

impl Default for NoiseParams {
    fn default() -> Self {
        Self {
            ba_hz: 1.2,
            leak_fraction: 0.3,
            leak_on_probability: 0.9,
            hot_pixels: 6,
            hot_pixel_hz: 300.0,
            flicker: None,
        }
    }
}

/// A rectangular region whose brightness toggles: every half period the log
/// intensity steps by `contrast` up then down, so each pixel emits about
/// `contrast / threshold` ON events, then as many OFF events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Flicker {
    /// Region `[x0, y0, x1, y1]` in pixels (inclusive, clipped to the sensor;
    /// a region wholly off the sensor produces nothing).
    pub region: [u16; 4],
    /// Flicker frequency in Hz (one ON and one OFF burst per period), > 0.
    pub hz: f64,
    /// Log-intensity step, > 0 (default 0.6).
    #[serde(default = "d_flicker_contrast")]
    pub contrast: f64,
}

fn d_flicker_contrast() -> f64 {
    0.6
}

/// One moving object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Geometry.
    pub shape: ShapeSpec,
    /// Mean linear intensity, > 0 (default 0.7; the background is 0.25).
    #[serde(default = "d_intensity")]
    pub intensity: f64,
    /// Sinusoidal gratings in the object's own frame: interior edges that fire
    /// when the object moves (default none).
    #[serde(default)]
    pub texture: Vec<Grating>,
    /// Trajectory of the object's reference point.
    pub path: PathSpec,
    /// Rotation in degrees (default 0; for hands 0 means fingers up).
    #[serde(default)]
    pub rotation_deg: f64,
    /// Rotation speed in degrees per second (default 0).
    #[serde(default)]
    pub spin_deg_per_s: f64,
}

fn d_intensity() -> f64 {
    0.7
}

/// A grating: relative intensity `amplitude * sin(2 pi (u cos a + v sin a) / period_px + phase)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grating {
    /// Relative amplitude in [0, 0.9].
    pub amplitude: f64,
    /// Period in pixels, > 0.
    pub period_px: f64,
    /// Direction of the intensity variation in degrees (default 0).
    #[serde(default)]
    pub angle_deg: f64,
    /// Phase in degrees (default 0).
    #[serde(default)]
    pub phase_deg: f64,
}

/// Geometry of an object, in its own frame (before rotation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A hand: palm ellipse, four finger lobes and a thumb, fingers up. The
    /// fingers wiggle (angle) and flex (length) slightly, the palm breathes.
    Hand {
        /// Overall width in pixels, > 0.
        width: f64,
        /// Overall height in pixels (wrist to fingertip), > 0.
        height: f64,
        /// Thumb on the left (`true`) or on the right (default false).
        #[serde(default)]
        thumb_left: bool,
        /// Finger wiggle amplitude in degrees (default 6).
        #[serde(default = "d_wiggle_deg")]
        wiggle_deg: f64,
        /// Finger wiggle frequency in Hz (default 1.5).
        #[serde(default = "d_wiggle_hz")]
        wiggle_hz: f64,
    },
    /// A rigid rectangle (a car seen from above).
    Box {
        /// Width in pixels, > 0.
        width: f64,
        /// Height in pixels, > 0.
        height: f64,
    },
    /// A rigid ellipse.
    Ellipse {
        /// Width (full axis) in pixels, > 0.
        width: f64,
        /// Height (full axis) in pixels, > 0.
        height: f64,
    },
}

fn d_wiggle_deg() -> f64 {
    6.0
}
fn d_wiggle_hz() -> f64 {
    1.5
}

/// Trajectory of an object's reference point in pixels, as a function of time
/// in seconds from the start of the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum PathSpec {
    /// From `from` at `start_s` to `to` at `end_s` at constant speed; before
    /// `start_s` it waits at `from`, after `end_s` at `to` (put them outside the
    /// sensor to make the object enter and leave).
    Linear {
        /// Start point.
        from: [f64; 2],
        /// End point.
        to: [f64; 2],
        /// Start time in seconds (default 0).
        #[serde(default)]
        start_s: f64,
        /// End time in seconds, > `start_s`.
        end_s: f64,
    },
    /// Piecewise linear through `[t_s, x, y]` waypoints (times increasing);
    /// constant before the first and after the last.
    Waypoints {
        /// The waypoints `[t_s, x, y]`, at least one, times strictly increasing.
        points: Vec<[f64; 3]>,
    },
    /// `center + drift t + amplitude * sin(2 pi t / period_s + phase)` per axis
    /// (a period of 0 disables that axis' oscillation).
    Sine {
        /// Centre at t = 0.
        center: [f64; 2],
        /// Amplitudes per axis in pixels.
        amplitude: [f64; 2],
        /// Periods per axis in seconds (>= 0).
        period_s: [f64; 2],
        /// Phases per axis in degrees (default 0).
        #[serde(default)]
        phase_deg: [f64; 2],
        /// Constant drift in pixels per second (default 0).
        #[serde(default)]
        drift: [f64; 2],
    },
}

impl PathSpec {
    /// Position at time `t` seconds.
    pub fn position(&self, t: f64) -> [f64; 2] {
        match self {
            PathSpec::Linear { from, to, start_s, end_s } => {
                let u = ((t - start_s) / (end_s - start_s)).clamp(0.0, 1.0);
                [from[0] + (to[0] - from[0]) * u, from[1] + (to[1] - from[1]) * u]
            }
            PathSpec::Waypoints { points } => {
                let Some(first) = points.first() else { return [0.0, 0.0] };
                if t <= first[0] {
                    return [first[1], first[2]];
                }
                for w in points.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    if t <= b[0] {
                        let u = (t - a[0]) / (b[0] - a[0]);
                        return [a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u];
                    }
                }
                let l = points[points.len() - 1];
                [l[1], l[2]]
            }
            PathSpec::Sine { center, amplitude, period_s, phase_deg, drift } => {
                let mut p = [0.0; 2];
                for k in 0..2 {
                    let osc = if period_s[k] > 0.0 {
                        amplitude[k] * (TAU * t / period_s[k] + phase_deg[k].to_radians()).sin()
                    } else {
                        0.0
                    };
                    p[k] = center[k] + drift[k] * t + osc;
                }
                p
            }
        }
    }

    /// Velocity at time `t` seconds in pixels per second (central difference
    /// over +-0.5 ms).
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        let h = 5e-4;
        let (a, b) = (self.position(t - h), self.position(t + h));
        [(b[0] - a[0]) / (2.0 * h), (b[1] - a[1]) / (2.0 * h)]
    }

    fn scale(&mut self, sx: f64, sy: f64) {
        match self {
            PathSpec::Linear { from, to, .. } => {
                *from = [from[0] * sx, from[1] * sy];
                *to = [to[0] * sx, to[1] * sy];
            }
            PathSpec::Waypoints { points } => {
                for p in points {
                    p[1] *= sx;
                    p[2] *= sy;
                }
            }
            PathSpec::Sine { center, amplitude, drift, .. } => {
                *center = [center[0] * sx, center[1] * sy];
                *amplitude = [amplitude[0] * sx, amplitude[1] * sy];
                *drift = [drift[0] * sx, drift[1] * sy];
            }
        }
    }
}

/// A finger-like lobe: an ellipse from `base` of length `len` and half width
/// `half_w`, tilted `tilt_deg` from "up" (-y) towards +x.
fn lobe(base: [f64; 2], len: f64, half_w: f64, tilt_deg: f64) -> Part {
    let th = tilt_deg.to_radians();
    let dir = [th.sin(), -th.cos()];
    Part::Ellipse {
        center: [base[0] + dir[0] * len / 2.0, base[1] + dir[1] * len / 2.0],
        semi_axes: [half_w, len / 2.0],
        angle: th,
    }
}

impl ShapeSpec {
    /// The parts in the object's own frame (origin = reference point, fingers
    /// up = towards -y), at time `t` seconds (hands deform with time).
    fn local_parts(&self, t: f64) -> Vec<Part> {
        match *self {
            ShapeSpec::Box { width, height } => {
                vec![Part::Rect { center: [0.0, 0.0], half_size: [width / 2.0, height / 2.0], angle: 0.0 }]
            }
            ShapeSpec::Ellipse { width, height } => {
                vec![Part::Ellipse { center: [0.0, 0.0], semi_axes: [width / 2.0, height / 2.0], angle: 0.0 }]
            }
            ShapeSpec::Hand { width: w, height: h, thumb_left, wiggle_deg, wiggle_hz } => {
                let breathe = 1.0 + 0.02 * (TAU * 0.7 * t).sin();
                let mut parts = vec![Part::Ellipse {
                    center: [0.0, 0.2 * h],
                    semi_axes: [0.36 * w * breathe, 0.3 * h * breathe],
                    angle: 0.0,
                }];
                // Four fingers: base x (fraction of width), length (fraction of height), fan angle (deg).
                let fingers = [(-0.27, 0.34, -11.0), (-0.09, 0.42, -4.0), (0.09, 0.40, 4.0), (0.27, 0.33, 11.0)];
                for (i, &(bx, len, fan)) in fingers.iter().enumerate() {
                    let ph = 1.3 * i as f64;
                    let wig = wiggle_deg * (TAU * wiggle_hz * t + ph).sin();
                    let flex = 1.0 + 0.06 * (TAU * wiggle_hz * 0.7 * t + 2.0 * ph).sin();
                    parts.push(lobe([bx * w, -0.02 * h], len * h * flex, 0.075 * w, fan + wig));
                }
                // Thumb: from the palm's side, pointing outwards and up.
                let side = if thumb_left { -1.0 } else { 1.0 };
                let wig = wiggle_deg * (TAU * wiggle_hz * 0.8 * t + 4.0).sin();
                parts.push(lobe([side * 0.3 * w, 0.22 * h], 0.3 * h, 0.09 * w, side * (55.0 + wig)));
                parts
            }
        }
    }

    fn scale(&mut self, s: f64) {
        match self {
            ShapeSpec::Hand { width, height, .. }
            | ShapeSpec::Box { width, height }
            | ShapeSpec::Ellipse { width, height } => {
                *width *= s;
                *height *= s;
            }
        }
    }

    fn size(&self) -> (f64, f64) {
        match *self {
            ShapeSpec::Hand { width, height, .. }
            | ShapeSpec::Box { width, height }
            | ShapeSpec::Ellipse { width, height } => (width, height),
        }
    }
}

impl ObjectSpec {
    /// The object's rotation at time `t` seconds, radians.
    pub fn angle(&self, t: f64) -> f64 {
        (self.rotation_deg + self.spin_deg_per_s * t).to_radians()
    }

    /// The object's true shape at time `t` seconds, in sensor coordinates.
    pub fn shape_at(&self, t: f64) -> Shape {
        let origin = self.path.position(t);
        let angle = self.angle(t);
        let (s, c) = angle.sin_cos();
        let tr = |p: [f64; 2]| [origin[0] + p[0] * c - p[1] * s, origin[1] + p[0] * s + p[1] * c];
        let parts = self
            .shape
            .local_parts(t)
            .into_iter()
            .map(|p| match p {
                Part::Ellipse { center, semi_axes, angle: a } => {
                    Part::Ellipse { center: tr(center), semi_axes, angle: a + angle }
                }
                Part::Rect { center, half_size, angle: a } => {
                    Part::Rect { center: tr(center), half_size, angle: a + angle }
                }
            })
            .collect();
        Shape { origin, angle, parts }
    }

    /// An upper bound on the speed of any point of the object's outline in
    /// pixels per second, sampled over `[0, duration_s]`.
    pub(crate) fn max_edge_speed(&self, duration_s: f64) -> f64 {
        let n = 2000usize;
        let mut v: f64 = 0.0;
        for k in 0..=n {
            let t = duration_s * k as f64 / n as f64;
            let d = self.path.velocity(t);
            v = v.max(d[0].hypot(d[1]));
        }
        let (w, h) = self.shape.size();
        let r = w.hypot(h) / 2.0;
        let spin = self.spin_deg_per_s.to_radians().abs() * r;
        let deform = match self.shape {
            ShapeSpec::Hand { height, wiggle_deg, wiggle_hz, .. } => {
                wiggle_deg.to_radians().abs() * TAU * wiggle_hz.abs() * 0.45 * height
                    + 0.06 * TAU * wiggle_hz.abs() * 0.42 * height
            }
            _ => 0.0,
        };
        v + spin + deform
    }
}

impl Scene {
    /// Names of the built-in scenes.
    pub const NAMES: [&'static str; 4] = ["hands", "cars", "crowd", "empty"];

    /// A built-in scene: `hands`, `cars`, `crowd` or `empty` (no objects:
    /// noise only). See the crate documentation for their parameters.
    pub fn named(name: &str) -> Result<Scene, SimError> {
        match name {
            "hands" => Ok(crate::named::hands()),
            "cars" => Ok(crate::named::cars()),
            "crowd" => Ok(crate::named::crowd()),
            "empty" => Ok(crate::named::empty()),
            _ => Err(SimError::UnknownScene { name: name.to_string(), known: Scene::NAMES.join(", ") }),
        }
    }

    /// Parses a scene from TOML text and validates it.
    pub fn from_toml(text: &str) -> Result<Scene, SimError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SimError::Toml { message: e.to_string() })?;
        scene.validate()?;
        Ok(scene)
    }

    /// The scene as TOML text (parsable by [`Scene::from_toml`]).
    pub fn to_toml(&self) -> Result<String, SimError> {
        toml::to_string(self).map_err(|e| SimError::Toml { message: e.to_string() })
    }

    /// Sets the number of APS frames (the duration is `frames / fps`; paths
    /// keep their timing, so fewer frames show the beginning of the scene).
    pub fn with_frames(mut self, frames: u32) -> Self {
        self.frames = frames;
        self
    }

    /// Sets the APS frame rate.
    pub fn with_fps(mut self, fps: f64) -> Self {
        self.fps = fps;
        self
    }

    /// Sets the background activity rate in Hz per pixel.
    pub fn with_noise_hz(mut self, hz: f64) -> Self {
        self.noise.ba_hz = hz;
        self
    }

    /// Sets the number of hot pixels.
    pub fn with_hot_pixels(mut self, n: u32) -> Self {
        self.noise.hot_pixels = n;
        self
    }

    /// Removes all noise (background activity, hot pixels, flicker).
    pub fn without_noise(mut self) -> Self {
        self.noise.ba_hz = 0.0;
        self.noise.hot_pixels = 0;
        self.noise.flicker = None;
        self
    }

    /// Sets the flickering region.
    pub fn with_flicker(mut self, flicker: Option<Flicker>) -> Self {
        self.noise.flicker = flicker;
        self
    }

    /// Changes the resolution and scales the whole scene with it: positions by
    /// `width / old width` and `height / old height`, sizes and texture periods
    /// by the geometric mean of the two. Signal event counts scale roughly with
    /// the square of the factor.
    pub fn with_resolution(mut self, width: u16, height: u16) -> Self {
        if self.width == 0 || self.height == 0 {
            self.width = width;
            self.height = height;
            return self;
        }
        let sx = f64::from(width) / f64::from(self.width);
        let sy = f64::from(height) / f64::from(self.height);
        let s = (sx * sy).sqrt();
        for o in &mut self.objects {
            o.path.scale(sx, sy);
            o.shape.scale(s);
            for g in &mut o.texture {
                g.period_px *= s;
            }
        }
        self.background.texture_px *= s;
        if let Some(f) = &mut self.noise.flicker {
            let sc = |v: u16, k: f64| (f64::from(v) * k).round().clamp(0.0, f64::from(u16::MAX)) as u16;
            f.region = [sc(f.region[0], sx), sc(f.region[1], sy), sc(f.region[2], sx), sc(f.region[3], sy)];
        }
        self.width = width;
        self.height = height;
        self
    }

    /// The expected number of noise events: background activity over every pixel and the hot
    /// pixels' events, for the scene's duration (flicker not counted).
    pub fn expected_noise_events(&self) -> f64 {
        let pixels = f64::from(self.width) * f64::from(self.height);
        let n = &self.noise;
        (n.ba_hz * pixels + f64::from(n.hot_pixels) * n.hot_pixel_hz) * self.duration_us() * 1e-6
    }

    /// Duration of the simulated recording in microseconds.
    pub fn duration_us(&self) -> f64 {
        f64::from(self.frames) * 1e6 / self.fps
    }

    /// APS frame timestamps in microseconds: `round((k + 0.5) * 1e6 / fps)`
    /// for `k` in `0..frames` (window 0 and the tail are half a frame long).
    pub fn aps_timestamps(&self) -> Vec<i64> {
        let period = 1e6 / self.fps;
        (0..self.frames).map(|k| ((f64::from(k) + 0.5) * period).round() as i64).collect()
    }

    /// The true shape of object `id` (1-based) at time `t_us` microseconds, or
    /// `None` when there is no such object. The shape may lie partly or wholly
    /// outside the sensor.
    pub fn shape_at(&self, id: u32, t_us: f64) -> Option<Shape> {
        let idx = (id as usize).checked_sub(1)?;
        self.objects.get(idx).map(|o| o.shape_at(t_us * 1e-6))
    }

    /// Checks every parameter; the error names the field, its value and what
    /// is accepted.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |field: String, value: f64, expected: &str| {
            Err(SimError::InvalidParameter { field, value: value.to_string(), expected: expected.to_string() })
        };
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { bad(field.into(), v, "a finite number > 0") }
        };
        let nonneg = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 { Ok(()) } else { bad(field.into(), v, "a finite number >= 0") }
        };
        let unit = |field: &str, v: f64, hi: f64| {
            if v.is_finite() && (0.0..=hi).contains(&v) {
                Ok(())
            } else {
                bad(field.into(), v, &format!("a number in [0, {hi}]"))
            }
        };
        if self.width == 0 || self.height == 0 {
            return bad(
                "width x height".into(),
                f64::from(self.width) * f64::from(self.height),
                "at least 1 x 1 pixels",
            );
        }
        pos("fps", self.fps)?;
        if self.frames == 0 {
            return bad("frames".into(), 0.0, "at least 1 APS frame");
        }
        if self.duration_us() > 3.6e9 {
            return Err(SimError::InvalidParameter {
                field: "frames / fps (seconds)".into(),
                value: evtrack_core::Rounded(self.duration_us() * 1e-6).to_string(),
                expected: "at most 3600 s".into(),
            });
        }
        pos("background.intensity", self.background.intensity)?;
        unit("background.texture", self.background.texture, 0.9)?;
        pos("background.texture_px", self.background.texture_px)?;
        let s = &self.sensor;
        pos("sensor.contrast_on", s.contrast_on)?;
        pos("sensor.contrast_off", s.contrast_off)?;
        unit("sensor.contrast_sigma", s.contrast_sigma, 0.5)?;
        nonneg("sensor.refractory_us", s.refractory_us)?;
        nonneg("sensor.jitter_us", s.jitter_us)?;
        pos("sensor.edge_blur_px", s.edge_blur_px)?;
        pos("sensor.max_step_us", s.max_step_us)?;
        pos("sensor.max_step_px", s.max_step_px)?;
        let n = &self.noise;
        nonneg("noise.ba_hz", n.ba_hz)?;
        unit("noise.leak_fraction", n.leak_fraction, 1.0)?;
        unit("noise.leak_on_probability", n.leak_on_probability, 1.0)?;
        nonneg("noise.hot_pixel_hz", n.hot_pixel_hz)?;
        if n.hot_pixels as usize > (usize::from(self.width) * usize::from(self.height)) / 2 {
            return bad("noise.hot_pixels".into(), f64::from(n.hot_pixels), "at most half the pixels");
        }
        if let Some(f) = &n.flicker {
            pos("noise.flicker.hz", f.hz)?;
            pos("noise.flicker.contrast", f.contrast)?;
            if f.region[0] > f.region[2] || f.region[1] > f.region[3] {
                return bad(
                    "noise.flicker.region (x0 > x1 or y0 > y1)".into(),
                    f64::from(f.region[0]),
                    "[x0, y0, x1, y1] with x0 <= x1, y0 <= y1",
                );
            }
        }
        if self.objects.len() > 250 {
            return bad("objects (count)".into(), self.objects.len() as f64, "at most 250 objects");
        }
        for (i, o) in self.objects.iter().enumerate() {
            let f = |name: &str| format!("objects[{i}].{name}");
            pos(&f("intensity"), o.intensity)?;
            let (w, h) = o.shape.size();
            pos(&f("shape.width"), w)?;
            pos(&f("shape.height"), h)?;
            if !(o.rotation_deg.is_finite() && o.spin_deg_per_s.is_finite()) {
                return bad(f("rotation_deg / spin_deg_per_s"), o.rotation_deg, "finite numbers");
            }
            if let ShapeSpec::Hand { wiggle_deg, wiggle_hz, .. } = o.shape {
                unit(&f("shape.wiggle_deg"), wiggle_deg.abs(), 45.0)?;
                nonneg(&f("shape.wiggle_hz"), wiggle_hz)?;
            }
            for (j, g) in o.texture.iter().enumerate() {
                unit(&f(&format!("texture[{j}].amplitude")), g.amplitude, 0.9)?;
                pos(&f(&format!("texture[{j}].period_px")), g.period_px)?;
                if !(g.angle_deg.is_finite() && g.phase_deg.is_finite()) {
                    return bad(f(&format!("texture[{j}].angle_deg / phase_deg")), g.angle_deg, "finite numbers");
                }
            }
            let finite2 = |p: &[f64; 2]| p.iter().all(|v| v.is_finite());
            match &o.path {
                PathSpec::Linear { from, to, start_s, end_s } => {
                    if !(finite2(from) && finite2(to) && start_s.is_finite() && end_s.is_finite()) {
                        return bad(f("path (linear)"), f64::NAN, "finite coordinates and times");
                    }
                    if end_s <= start_s {
                        return bad(f("path.end_s"), *end_s, &format!("a time > start_s = {start_s}"));
                    }
                }
                PathSpec::Waypoints { points } => {
                    if points.is_empty() {
                        return bad(f("path.points (count)"), 0.0, "at least one [t_s, x, y] waypoint");
                    }
                    if points.iter().flatten().any(|v| !v.is_finite()) {
                        return bad(f("path.points"), f64::NAN, "finite numbers");
                    }
                    for (k, w) in points.windows(2).enumerate() {
                        if w[1][0] <= w[0][0] {
                            return bad(
                                f(&format!("path.points[{}].t_s", k + 1)),
                                w[1][0],
                                &format!("a time > {}", w[0][0]),
                            );
                        }
                    }
                }
                PathSpec::Sine { center, amplitude, period_s, phase_deg, drift } => {
                    if !(finite2(center) && finite2(amplitude) && finite2(phase_deg) && finite2(drift)) {
                        return bad(f("path (sine)"), f64::NAN, "finite numbers");
                    }
                    for (k, p) in period_s.iter().enumerate() {
                        nonneg(&f(&format!("path.period_s[{k}]")), *p)?;
                    }
                }
            }
        }
        Ok(())
    }
}
