//! The event generator: per-pixel log-intensity change detection on a fine
//! time grid, plus noise, then sorting and ground truth.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use evtrack_core::{Event, ObjectState, Recording, Resolution, TrackMode, WindowRule, windows};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::shape::{Part, clip_to_rect, convex_hull};
use crate::{MAX_EVENTS, Scene, SimError, SimStats, Simulation};

/// Rows per band: bands are simulated independently (pixels do not interact),
/// each from its own random stream, so the output does not depend on threads.
const BAND_ROWS: usize = 8;

/// RNG stream ids (ChaCha8 `set_stream`): bands use `0..`, these are reserved.
const STREAM_BACKGROUND: u64 = u64::MAX;
const STREAM_NOISE: u64 = u64::MAX - 1;
const STREAM_HOT: u64 = u64::MAX - 2;
const STREAM_FLICKER: u64 = u64::MAX - 3;

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Standard normal sample (Box-Muller, one of the pair).
fn normal(r: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - r.r#gen::<f64>();
    let u2: f64 = r.r#gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Exponential sample with the given mean.
fn exponential(r: &mut ChaCha8Rng, mean: f64) -> f64 {
    -mean * (1.0 - r.r#gen::<f64>()).ln()
}

/// A part ready for fast evaluation.
#[derive(Clone, Copy)]
struct FastPart {
    cx: f32,
    cy: f32,
    c: f32,
    s: f32,
    ellipse: bool,
    /// Ellipse: 1/a^2, 1/b^2, min(a, b); rectangle: hw, hh, unused.
    p0: f32,
    p1: f32,
    p2: f32,
    /// Bounding box expanded by half the edge blur.
    bx0: f32,
    by0: f32,
    bx1: f32,
    by1: f32,
    /// Pixel bbox `[x0, y0, x1, y1]` (inclusive) clipped to the sensor; empty when x0 > x1 or y0 > y1.
    ibox: [i32; 4],
}

/// One object at one time step.
#[derive(Clone)]
struct Posed {
    parts: Vec<FastPart>,
    ox: f32,
    oy: f32,
    c: f32,
    s: f32,
    /// Pixel bbox (inclusive) of the blurred shape, clipped to the sensor; empty when x0 > x1.
    px0: i32,
    py0: i32,
    px1: i32,
    py1: i32,
}

struct ObjLook {
    intensity: f32,
    /// (amplitude, kx, ky, phase) with k in radians per pixel in the object frame.
    gratings: Vec<(f32, f32, f32, f32)>,
}

fn pose(scene: &Scene, i: usize, t_s: f64, half_blur: f64) -> Posed {
    let o = &scene.objects[i];
    let sh = o.shape_at(t_s);
    let mut parts = Vec::with_capacity(sh.parts.len());
    let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in &sh.parts {
        let b = p.bbox();
        let (bx0, by0, bx1, by1) = (b[0] - half_blur, b[1] - half_blur, b[2] + half_blur, b[3] + half_blur);
        x0 = x0.min(bx0);
        y0 = y0.min(by0);
        x1 = x1.max(bx1);
        y1 = y1.max(by1);
        let fp = match *p {
            Part::Ellipse { center, semi_axes: [a, b], angle } => {
                let (s, c) = angle.sin_cos();
                FastPart {
                    cx: center[0] as f32,
                    cy: center[1] as f32,
                    c: c as f32,
                    s: s as f32,
                    ellipse: true,
                    p0: (1.0 / (a * a)) as f32,
                    p1: (1.0 / (b * b)) as f32,
                    p2: a.min(b) as f32,
                    bx0: bx0 as f32,
                    by0: by0 as f32,
                    bx1: bx1 as f32,
                    by1: by1 as f32,
                    ibox: box_px(bx0, by0, bx1, by1, scene),
                }
            }
            Part::Rect { center, half_size: [hw, hh], angle } => {
                let (s, c) = angle.sin_cos();
                FastPart {
                    cx: center[0] as f32,
                    cy: center[1] as f32,
                    c: c as f32,
                    s: s as f32,
                    ellipse: false,
                    p0: hw as f32,
                    p1: hh as f32,
                    p2: 0.0,
                    bx0: bx0 as f32,
                    by0: by0 as f32,
                    bx1: bx1 as f32,
                    by1: by1 as f32,
                    ibox: box_px(bx0, by0, bx1, by1, scene),
                }
            }
        };
        parts.push(fp);
    }
    let [px0, py0, px1, py1] = box_px(x0, y0, x1, y1, scene);
    let (s, c) = sh.angle.sin_cos();
    Posed { parts, ox: sh.origin[0] as f32, oy: sh.origin[1] as f32, c: c as f32, s: s as f32, px0, py0, px1, py1 }
}

/// The pixels (inclusive, clipped to the sensor) whose centres lie in a box;
/// empty (x0 > x1 or y0 > y1) when none do.
fn box_px(x0: f64, y0: f64, x1: f64, y1: f64, scene: &Scene) -> [i32; 4] {
    let (w, h) = (i32::from(scene.width), i32::from(scene.height));
    let clampi = |v: f64, hi: i32| (v.clamp(-1.0, f64::from(hi))) as i32;
    [
        clampi(x0.ceil(), w).max(0),
        clampi(y0.ceil(), h).max(0),
        clampi(x1.floor(), w).min(w - 1),
        clampi(y1.floor(), h).min(h - 1),
    ]
}

/// Union of two pixel boxes `[x0, y0, x1, y1]` (either may be empty).
fn union_box(a: [i32; 4], b: [i32; 4]) -> Option<[i32; 4]> {
    let ea = a[0] > a[2] || a[1] > a[3];
    let eb = b[0] > b[2] || b[1] > b[3];
    match (ea, eb) {
        (true, true) => None,
        (false, true) => Some(a),
        (true, false) => Some(b),
        (false, false) => Some([a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])]),
    }
}

/// `sin(x)` to about 1e-3 absolute: range reduction to `[-pi, pi]` and a
/// parabola with one correction step (texture only, where this is plenty).
#[inline]
fn fast_sin(x: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let q = x * (1.0 / TAU) + 0.5;
    let k = q as i32 - i32::from(q < 0.0 && q != (q as i32) as f32);
    let x = x - TAU * k as f32;
    let y = (4.0 / PI) * x - (4.0 / (PI * PI)) * x * x.abs();
    0.225 * (y * y.abs() - y) + y
}

/// Smooth coverage from a signed distance: 1 inside, 0 outside, a smoothstep
/// over `[-blur/2, blur/2]`.
#[inline]
fn coverage(sd: f32, inv_blur: f32) -> f32 {
    let t = (0.5 - sd * inv_blur).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[inline]
fn object_sd(p: &Posed, x: f32, y: f32, half_blur: f32) -> f32 {
    let mut best = f32::INFINITY;
    for q in &p.parts {
        if x < q.bx0 || x > q.bx1 || y < q.by0 || y > q.by1 {
            continue;
        }
        let (dx, dy) = (x - q.cx, y - q.cy);
        let u = dx * q.c + dy * q.s;
        let v = -dx * q.s + dy * q.c;
        let d = if q.ellipse { ellipse_sd32(u, v, q.p0, q.p1, q.p2) } else { rect_sd32(u, v, q.p0, q.p1) };
        if d < best {
            best = d;
            if best <= -half_blur {
                break;
            }
        }
    }
    best
}

/// Renders one pixel: log intensity and the frontmost covering object (index + 1, 0 none).
#[inline]
#[allow(clippy::too_many_arguments)]
fn render(
    posed: &[Posed],
    looks: &[ObjLook],
    x: i32,
    y: i32,
    bg: f32,
    ln_bg: f32,
    half_blur: f32,
    inv_blur: f32,
) -> (f32, u8) {
    let (xf, yf) = (x as f32, y as f32);
    let mut intensity = 0.0f32;
    let mut transmit = 1.0f32;
    let mut owner = 0u8;
    for (i, p) in posed.iter().enumerate().rev() {
        if x < p.px0 || x > p.px1 || y < p.py0 || y > p.py1 {
            continue;
        }
        let sd = object_sd(p, xf, yf, half_blur);
        if sd >= half_blur {
            continue;
        }
        let a = coverage(sd, inv_blur);
        if owner == 0 {
            owner = (i + 1) as u8;
        }
        let look = &looks[i];
        let mut obj = look.intensity;
        if !look.gratings.is_empty() {
            let (dx, dy) = (xf - p.ox, yf - p.oy);
            let u = dx * p.c + dy * p.s;
            let v = -dx * p.s + dy * p.c;
            let mut m = 1.0f32;
            for &(amp, kx, ky, ph) in &look.gratings {
                m += amp * fast_sin(kx * u + ky * v + ph);
            }
            obj *= m.max(0.02);
        }
        intensity += transmit * a * obj;
        transmit *= 1.0 - a;
        if transmit <= 1e-6 {
            break;
        }
    }
    if owner == 0 {
        return (ln_bg, 0);
    }
    intensity += transmit * bg;
    (fast_ln(intensity + 1e-4), owner)
}

/// Natural log of a positive normal `f32` to about 1e-5 absolute (exponent
/// from the bits, a degree-7 series of `ln((1 + z) / (1 - z))` for the mantissa).
#[inline]
fn fast_ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000); // in [1, 2)
    if m > std::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let z = (m - 1.0) / (m + 1.0); // |z| <= 0.172
    let z2 = z * z;
    let series = 2.0 * z * (1.0 + z2 * (1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (1.0 / 7.0))));
    e as f32 * std::f32::consts::LN_2 + series
}

/// `f32` version of [`crate::shape`]'s ellipse distance (same formula).
#[inline]
fn ellipse_sd32(u: f32, v: f32, ia2: f32, ib2: f32, min_axis: f32) -> f32 {
    let f2 = u * u * ia2 + v * v * ib2;
    if f2 < 0.25 {
        return -(1.0 - f2.sqrt()) * min_axis;
    }
    let f = f2.sqrt();
    let (gx, gy) = (u * ia2, v * ib2);
    (f - 1.0) * f / (gx * gx + gy * gy).sqrt()
}

/// `f32` version of the exact rectangle distance.
#[inline]
fn rect_sd32(u: f32, v: f32, hw: f32, hh: f32) -> f32 {
    let qx = u.abs() - hw;
    let qy = v.abs() - hh;
    let ox = qx.max(0.0);
    let oy = qy.max(0.0);
    (ox * ox + oy * oy).sqrt() + qx.max(qy).min(0.0)
}

/// Smooth value-noise background in [-1, 1], row-major.
fn background_texture(scene: &Scene, seed: u64) -> Vec<f64> {
    let (w, h) = (usize::from(scene.width), usize::from(scene.height));
    let cell = scene.background.texture_px;
    let gw = (w as f64 / cell).ceil() as usize + 2;
    let gh = (h as f64 / cell).ceil() as usize + 2;
    let mut r = rng(seed, STREAM_BACKGROUND);
    let grid: Vec<f64> = (0..gw * gh).map(|_| r.gen_range(-1.0..1.0)).collect();
    let fine: Vec<f64> = (0..(2 * gw) * (2 * gh)).map(|_| r.gen_range(-1.0..1.0)).collect();
    let sample = |g: &[f64], gw: usize, x: f64, y: f64| {
        let (ix, iy) = (x.floor() as usize, y.floor() as usize);
        let (fx, fy) = (x - x.floor(), y - y.floor());
        let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
        let at = |i: usize, j: usize| g[j * gw + i];
        let top = at(ix, iy) * (1.0 - sx) + at(ix + 1, iy) * sx;
        let bot = at(ix, iy + 1) * (1.0 - sx) + at(ix + 1, iy + 1) * sx;
        top * (1.0 - sy) + bot * sy
    };
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (xf, yf) = (x as f64 / cell, y as f64 / cell);
            let v = 0.7 * sample(&grid, gw, xf, yf) + 0.3 * sample(&fine, 2 * gw, 2.0 * xf, 2.0 * yf);
            out.push(v.clamp(-1.0, 1.0));
        }
    }
    out
}

/// Shared read-only inputs of the band workers.
struct Ctx<'a> {
    scene: &'a Scene,
    seed: u64,
    poses: &'a [Vec<Posed>],
    looks: &'a [ObjLook],
    bg: &'a [f64],
    dt_us: f64,
    duration_us: f64,
    half_blur: f32,
    inv_blur: f32,
    /// Events made so far by all bands, and the most allowed ([`crate::MAX_EVENTS`]).
    made: &'a AtomicUsize,
    limit: usize,
}

/// One event before sorting: time, pixel, polarity, label.
#[derive(Clone, Copy)]
struct Raw {
    t: i64,
    x: u16,
    y: u16,
    p: bool,
    label: u32,
}

#[derive(Default)]
struct BandOut {
    events: Vec<Raw>,
    refractory_dropped: u64,
}

fn simulate_band(ctx: &Ctx<'_>, band: usize) -> BandOut {
    let sc = ctx.scene;
    let w = usize::from(sc.width);
    let y0 = band * BAND_ROWS;
    let y1 = (y0 + BAND_ROWS).min(usize::from(sc.height));
    let n = (y1 - y0) * w;
    let mut r = rng(ctx.seed, band as u64);
    let sp = &sc.sensor;
    let thr = |r: &mut ChaCha8Rng, mean: f64| (mean * (1.0 + sp.contrast_sigma * normal(r))).max(0.2 * mean) as f32;
    let mut c_on = vec![0f32; n];
    let mut c_off = vec![0f32; n];
    for k in 0..n {
        c_on[k] = thr(&mut r, sp.contrast_on);
        c_off[k] = thr(&mut r, sp.contrast_off);
    }
    let bg_lin: Vec<f32> =
        (0..n).map(|k| (sc.background.intensity * (1.0 + sc.background.texture * ctx.bg[y0 * w + k])) as f32).collect();
    let ln_bg: Vec<f32> = bg_lin.iter().map(|&b| fast_ln(b + 1e-4)).collect();
    let mut l_cur = vec![0f32; n];
    let mut owner = vec![0u8; n];
    let p0 = &ctx.poses[0];
    for y in y0..y1 {
        for x in 0..w {
            let k = (y - y0) * w + x;
            let (l, o) = render(p0, ctx.looks, x as i32, y as i32, bg_lin[k], ln_bg[k], ctx.half_blur, ctx.inv_blur);
            l_cur[k] = l;
            owner[k] = o;
        }
    }
    let mut l_ref = l_cur.clone();
    let mut last_t = vec![f64::NEG_INFINITY; n];
    let mut stamp = vec![0u32; n];
    let mut out = BandOut::default();
    let refr = sp.refractory_us;
    let jit = sp.jitter_us;
    let last = ctx.duration_us - 1.0;
    let mut counted = 0;
    for step in 1..ctx.poses.len() {
        // a scene past the event budget stops every band (the caller reports it)
        let made = ctx.made.fetch_add(out.events.len() - counted, Ordering::Relaxed) + out.events.len() - counted;
        counted = out.events.len();
        if made > ctx.limit {
            return out;
        }
        let (prev, cur) = (&ctx.poses[step - 1], &ctx.poses[step]);
        let t0 = (step - 1) as f64 * ctx.dt_us;
        let dt = (step as f64 * ctx.dt_us).min(ctx.duration_us) - t0;
        // Re-render every pixel that one of the parts covers (with its blur) at
        // the start or the end of the step; elsewhere nothing changes.
        for (pa, pb) in prev.iter().zip(cur).flat_map(|(a, b)| a.parts.iter().zip(&b.parts)) {
            let Some([bx0, by0, bx1, by1]) = union_box(pa.ibox, pb.ibox) else { continue };
            let by0 = by0.max(y0 as i32);
            let by1 = by1.min(y1 as i32 - 1);
            if by0 > by1 {
                continue;
            }
            for y in by0..=by1 {
                let row = (y as usize - y0) * w;
                for x in bx0..=bx1 {
                    let k = row + x as usize;
                    if stamp[k] == step as u32 {
                        continue;
                    }
                    stamp[k] = step as u32;
                    let (ln, on) = render(cur, ctx.looks, x, y, bg_lin[k], ln_bg[k], ctx.half_blur, ctx.inv_blur);
                    let lo = l_cur[k];
                    let label = u32::from(owner[k].max(on));
                    l_cur[k] = ln;
                    owner[k] = on;
                    let d = ln - l_ref[k];
                    let (c, pol) = if d >= c_on[k] {
                        (c_on[k], true)
                    } else if d <= -c_off[k] {
                        (-c_off[k], false)
                    } else {
                        continue;
                    };
                    let count = (d / c).floor() as i32;
                    let span = ln - lo;
                    for j in 1..=count {
                        let level = l_ref[k] + j as f32 * c;
                        let tau = if span.abs() > 1e-12 { f64::from((level - lo) / span).clamp(0.0, 1.0) } else { 1.0 };
                        let mut t = t0 + tau * dt;
                        if jit > 0.0 {
                            t += jit * normal(&mut r);
                        }
                        let t = t.clamp(0.0, last);
                        if t - last_t[k] < refr {
                            out.refractory_dropped += 1;
                            continue;
                        }
                        last_t[k] = t;
                        out.events.push(Raw { t: t.round() as i64, x: x as u16, y: y as u16, p: pol, label });
                    }
                    l_ref[k] += count as f32 * c;
                }
            }
        }
    }
    out
}

/// Background activity, hot pixels and flicker (label 0).
/// Stops once it holds more than `room` events (the caller then reports the scene as too large).
fn noise_events(scene: &Scene, seed: u64, stats: &mut SimStats, room: usize) -> Vec<Raw> {
    let (w, h) = (u32::from(scene.width), u32::from(scene.height));
    let pixels = f64::from(w) * f64::from(h);
    let dur = scene.duration_us();
    let nz = &scene.noise;
    let mut out = Vec::new();
    // Background activity: a Poisson process over all pixels at ba_hz * pixels,
    // each event on a uniformly random pixel (= independent Poisson per pixel).
    if nz.ba_hz > 0.0 {
        let mut r = rng(seed, STREAM_NOISE);
        let mean_gap = 1e6 / (nz.ba_hz * pixels);
        let mut t = exponential(&mut r, mean_gap);
        while t < dur && out.len() <= room {
            let k = r.gen_range(0..w * h);
            let leak = r.r#gen::<f64>() < nz.leak_fraction;
            let p_on = if leak { nz.leak_on_probability } else { 0.5 };
            let p = r.r#gen::<f64>() < p_on;
            out.push(Raw { t: t as i64, x: (k % w) as u16, y: (k / w) as u16, p, label: 0 });
            stats.background_events += 1;
            t += exponential(&mut r, mean_gap);
        }
    }
    if nz.hot_pixels > 0 && nz.hot_pixel_hz > 0.0 {
        let mut r = rng(seed, STREAM_HOT);
        let mut taken = vec![false; (w * h) as usize];
        let mut chosen: Vec<u32> = Vec::with_capacity(nz.hot_pixels as usize);
        while chosen.len() < nz.hot_pixels as usize {
            let k = r.gen_range(0..w * h);
            if !taken[k as usize] {
                taken[k as usize] = true;
                chosen.push(k);
            }
        }
        for k in chosen {
            let (x, y) = ((k % w) as u16, (k / w) as u16);
            stats.hot_pixels.push((x, y));
            let rate = nz.hot_pixel_hz * r.gen_range(0.5..1.5);
            let mean_gap = 1e6 / rate;
            let mut t = exponential(&mut r, mean_gap);
            while t < dur && out.len() <= room {
                out.push(Raw { t: t as i64, x, y, p: r.r#gen::<bool>(), label: 0 });
                stats.hot_pixel_events += 1;
                t += exponential(&mut r, mean_gap);
            }
        }
    }
    if let Some(f) = nz.flicker.as_ref().filter(|f| u32::from(f.region[0]) < w && u32::from(f.region[1]) < h) {
        let mut r = rng(seed, STREAM_FLICKER);
        let (x0, y0) = (u32::from(f.region[0]).min(w - 1), u32::from(f.region[1]).min(h - 1));
        let (x1, y1) = (u32::from(f.region[2]).min(w - 1), u32::from(f.region[3]).min(h - 1));
        let half = 0.5e6 / f.hz;
        let sp = &scene.sensor;
        let mut edge = 0u64;
        loop {
            let te = half * edge as f64;
            if te >= dur || out.len() > room {
                break;
            }
            let on = edge.is_multiple_of(2);
            let c = if on { sp.contrast_on } else { sp.contrast_off };
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let cp = c * (1.0 + sp.contrast_sigma * normal(&mut r)).max(0.2);
                    let count = (f.contrast / cp).floor() as u32;
                    for j in 0..count {
                        let t = te
                            + (f64::from(j) + 0.5) * (half * 0.2 / f64::from(count.max(1)))
                            + sp.jitter_us * normal(&mut r).abs();
                        if t < dur {
                            out.push(Raw { t: t as i64, x: x as u16, y: y as u16, p: on, label: 0 });
                            stats.flicker_events += 1;
                        }
                    }
                }
            }
            edge += 1;
        }
    }
    out
}

/// Runs the simulation. See [`crate::simulate`].
pub(crate) fn run(scene: &Scene, seed: u64) -> Result<Simulation, SimError> {
    run_limited(scene, seed, MAX_EVENTS)
}

/// [`run`] with at most `limit` events.
fn run_limited(scene: &Scene, seed: u64, limit: usize) -> Result<Simulation, SimError> {
    scene.validate()?;
    let duration_us = scene.duration_us();
    let duration_s = duration_us * 1e-6;
    let too_many = || SimError::TooManyEvents { limit, duration_s };
    // noise expected over the budget: no need to make it to know
    let expected = scene.expected_noise_events();
    if expected > limit as f64 {
        return Err(SimError::TooMuchNoise { expected, limit, duration_s });
    }
    let sp = &scene.sensor;
    let vmax = scene.objects.iter().map(|o| o.max_edge_speed(duration_s)).fold(0.0, f64::max);
    let dt_us = if vmax > 0.0 { (sp.max_step_px / vmax * 1e6).min(sp.max_step_us) } else { sp.max_step_us }.max(20.0);
    let steps = (duration_us / dt_us).ceil() as usize;
    let half_blur = sp.edge_blur_px / 2.0;
    let poses: Vec<Vec<Posed>> = (0..=steps)
        .map(|k| {
            let t_s = (k as f64 * dt_us).min(duration_us) * 1e-6;
            (0..scene.objects.len()).map(|i| pose(scene, i, t_s, half_blur)).collect()
        })
        .collect();
    let looks: Vec<ObjLook> = scene
        .objects
        .iter()
        .map(|o| ObjLook {
            intensity: o.intensity as f32,
            gratings: o
                .texture
                .iter()
                .map(|g| {
                    let k = std::f64::consts::TAU / g.period_px;
                    let a = g.angle_deg.to_radians();
                    (g.amplitude as f32, (k * a.cos()) as f32, (k * a.sin()) as f32, g.phase_deg.to_radians() as f32)
                })
                .collect(),
        })
        .collect();
    let bg = background_texture(scene, seed);
    let made = AtomicUsize::new(0);
    let ctx = Ctx {
        made: &made,
        limit,
        scene,
        seed,
        poses: &poses,
        looks: &looks,
        bg: &bg,
        dt_us,
        duration_us,
        half_blur: half_blur as f32,
        inv_blur: (1.0 / sp.edge_blur_px) as f32,
    };
    let bands = usize::from(scene.height).div_ceil(BAND_ROWS);
    let results: Vec<Mutex<BandOut>> = (0..bands).map(|_| Mutex::new(BandOut::default())).collect();
    let next = AtomicUsize::new(0);
    let workers = if scene.objects.is_empty() { 1 } else { 2 };
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let b = next.fetch_add(1, Ordering::Relaxed);
                    if b >= bands {
                        break;
                    }
                    let out = simulate_band(&ctx, b);
                    if let Ok(mut slot) = results[b].lock() {
                        *slot = out;
                    }
                }
            });
        }
    });
    let mut stats = SimStats { step_us: dt_us, duration_us: duration_us as i64, ..SimStats::default() };
    let mut raw: Vec<Raw> = Vec::new();
    for m in results {
        let b = m.into_inner().unwrap_or_default();
        stats.refractory_dropped += b.refractory_dropped;
        stats.signal_events += b.events.len() as u64;
        raw.extend(b.events);
    }
    if raw.len() > limit {
        return Err(too_many());
    }
    let noise = noise_events(scene, seed, &mut stats, limit - raw.len());
    if raw.len() + noise.len() > limit {
        return Err(too_many());
    }
    raw.extend(noise);
    raw.sort_by_key(|e| e.t);
    let labels: Vec<u32> = raw.iter().map(|e| e.label).collect();
    let events: Vec<Event> = raw.iter().map(|e| Event::new(e.t, e.x, e.y, e.p)).collect();
    drop(raw);
    let res = Resolution::new(scene.width, scene.height);
    let recording = Recording::new(res, events, scene.aps_timestamps())?;
    let tracks = truth_tracks(scene, &recording);
    Ok(Simulation { recording, labels, tracks, stats })
}

/// True object states per APS window (keep tail): at the window's middle time,
/// every object with at least one pixel of visible area.
pub(crate) fn truth_tracks(scene: &Scene, rec: &Recording) -> Vec<ObjectState> {
    let Ok(wins) = windows(rec, &WindowRule::Aps { keep_tail: true }) else { return Vec::new() };
    let (w, h) = (i32::from(scene.width), i32::from(scene.height));
    let blur = scene.sensor.edge_blur_px;
    let mut out = Vec::new();
    let aps = rec.aps_timestamps();
    let duration = scene.duration_us();
    for win in &wins {
        // The window's nominal span on the frame grid (not the events' times,
        // so the truth does not depend on the seed).
        let i = win.index;
        let t_start = if i == 0 { 0.0 } else { aps[i - 1] as f64 };
        let t_end = if i < aps.len() { aps[i] as f64 } else { duration };
        let tm_s = (t_start + t_end) * 0.5e-6;
        for (i, o) in scene.objects.iter().enumerate() {
            let shape = o.shape_at(tm_s);
            let posed = pose(scene, i, tm_s, blur / 2.0);
            let (mut area, mut sx, mut sy) = (0.0, 0.0, 0.0);
            for y in posed.py0..=posed.py1 {
                for x in posed.px0..=posed.px1 {
                    let (xf, yf) = (f64::from(x), f64::from(y));
                    let a = f64::from(coverage(
                        object_sd(&posed, xf as f32, yf as f32, (blur / 2.0) as f32),
                        (1.0 / blur) as f32,
                    ));
                    area += a;
                    sx += a * xf;
                    sy += a * yf;
                }
            }
            if area < 1.0 {
                continue;
            }
            let (xm, ym) = (f64::from(w - 1), f64::from(h - 1));
            let hull: Vec<[f64; 2]> = clip_to_rect(&convex_hull(shape.outline_points()), 0.0, 0.0, xm, ym)
                .into_iter()
                .map(|p| [p[0].clamp(0.0, xm), p[1].clamp(0.0, ym)])
                .collect();
            if hull.len() < 3 {
                continue;
            }
            out.push(ObjectState {
                window: win.index as u32,
                id: (i + 1) as u32,
                mode: TrackMode::Truth,
                centroid: [sx / area, sy / area],
                velocity: o.path.velocity(tm_s),
                hull,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_event_budget_stops_a_scene_early() {
        let scene = Scene::named("hands").unwrap().with_frames(10);
        let made = run(&scene, 1).unwrap().recording.events().len();
        // the bands stop (signal alone is over the limit), or the noise does
        for limit in [made / 4, made - 10] {
            let e = run_limited(&scene, 1, limit).err();
            assert!(matches!(e, Some(SimError::TooManyEvents { limit: l, .. }) if l == limit), "{limit}: {e:?}");
        }
        assert_eq!(run_limited(&scene, 1, made).unwrap().recording.events().len(), made);
        // noise expected over the budget is refused before any is made
        let mut noisy = Scene::named("empty").unwrap().with_frames(90_000);
        noisy.noise.ba_hz = 50.0;
        let e = run(&noisy, 1).unwrap_err();
        assert!(matches!(e, SimError::TooMuchNoise { limit: MAX_EVENTS, .. }), "{e}");
        assert!(e.to_string().contains("noise events in its 3600 s, more than the 100000000"), "{e}");
        // durations read as written: 5 frames at 25 fps said 0.19999999999999998 s
        let e = run(&Scene::named("hands").unwrap().with_frames(5).with_noise_hz(1e12), 1).unwrap_err();
        assert!(e.to_string().contains("noise events in its 0.2 s,"), "{e}");
        let e = run_limited(&scene.clone().with_frames(7).with_fps(30.0), 1, 10).unwrap_err();
        assert!(e.to_string().contains("events in its 0.233333 s,"), "{e}");
        let e = Scene::named("hands").unwrap().with_frames(100_000).with_fps(27.0).validate().unwrap_err();
        assert!(e.to_string().contains("frames / fps (seconds) = 3703.7 is invalid"), "{e}");
    }

    #[test]
    fn fast_math_is_accurate_enough() {
        for k in 0..2000 {
            let x = 1e-4_f32 * 1.01f32.powi(k);
            assert!((fast_ln(x) - x.ln()).abs() < 2e-5, "ln({x})");
        }
        for k in -2000..2000 {
            let x = k as f32 * 0.37;
            assert!((fast_sin(x) - x.sin()).abs() < 2e-3, "sin({x}): {} vs {}", fast_sin(x), x.sin());
        }
    }
}
