//! Benchmarks: DBSCAN (points/s), the whole elbow + DBSCAN step on a window, and each streaming
//! filter (events/s) at 346 x 260.

use std::collections::HashSet;
use std::time::Duration;

use divan::Bencher;
use divan::counter::ItemsCount;
use evtrack_core::{Event, Resolution};
use evtrack_denoise::{
    BackgroundActivityFilter, DbscanParams, ElbowParams, EpsRule, EventFilter, HotPixelFilter, HotPixelRule, MinPts,
    RefractoryFilter, StcfFilter, dbscan, dbscan_pixels, denoise_window, elbow_eps, k_distance_curve_pixels,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    divan::main();
}

/// Distinct integer points: Gaussian-ish blobs (sum of uniforms) plus 20 % uniform noise.
fn lattice_blobs(seed: u64, n: usize, w: u16, h: u16, blobs: usize, sigma: f64) -> Vec<[u16; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centres: Vec<(f64, f64)> =
        (0..blobs).map(|_| (rng.gen_range(0.0..w as f64), rng.gen_range(0.0..h as f64))).collect();
    let mut set = HashSet::new();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let (x, y) = if rng.gen_bool(0.2) {
            (rng.gen_range(0.0..w as f64), rng.gen_range(0.0..h as f64))
        } else {
            let c = centres[rng.gen_range(0..blobs)];
            let g = |r: &mut ChaCha8Rng| (0..4).map(|_| r.gen_range(-1.0..1.0)).sum::<f64>() * sigma;
            (c.0 + g(&mut rng), c.1 + g(&mut rng))
        };
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            continue;
        }
        let p = [x as u16, y as u16];
        if set.insert(p) {
            out.push(p);
        }
    }
    out
}

/// 100k distinct pixels on a 4000 x 4000 lattice: the lattice fast path.
#[divan::bench]
fn dbscan_100k_pixels_large_lattice(b: Bencher<'_, '_>) {
    let px = lattice_blobs(1, 100_000, 4000, 4000, 60, 40.0);
    b.counter(ItemsCount::new(px.len())).bench_local(|| dbscan_pixels(&px, 3.0, 10).unwrap());
}

/// The same points as `f64`: the general grid.
#[divan::bench]
fn dbscan_100k_points_large_lattice_general(b: Bencher<'_, '_>) {
    let px = lattice_blobs(1, 100_000, 4000, 4000, 60, 40.0);
    let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
    b.counter(ItemsCount::new(pts.len())).bench_local(|| dbscan(&pts, 3.0, 10).unwrap());
}

#[divan::bench]
fn dbscan_100k_points_real_blobs(b: Bencher<'_, '_>) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let centres: Vec<(f64, f64)> = (0..50).map(|_| (rng.gen_range(0.0..1000.0), rng.gen_range(0.0..1000.0))).collect();
    let pts: Vec<[f64; 2]> = (0..100_000)
        .map(|_| {
            if rng.gen_bool(0.2) {
                [rng.gen_range(0.0..1000.0), rng.gen_range(0.0..1000.0)]
            } else {
                let c = centres[rng.gen_range(0..50)];
                [c.0 + rng.gen_range(-10.0..10.0), c.1 + rng.gen_range(-10.0..10.0)]
            }
        })
        .collect();
    b.counter(ItemsCount::new(pts.len())).bench_local(|| dbscan(&pts, 1.0, 10).unwrap());
}

#[divan::bench]
fn dbscan_50k_active_pixels_346x260(b: Bencher<'_, '_>) {
    let px = lattice_blobs(3, 50_000, 346, 260, 8, 25.0);
    b.counter(ItemsCount::new(px.len())).bench_local(|| dbscan_pixels(&px, 2.0, 10).unwrap());
}

/// The same pixels, the decisions alone (DBSCAN's noise or not, no clusters formed).
#[divan::bench]
fn keep_50k_active_pixels_346x260(b: Bencher<'_, '_>) {
    let px = lattice_blobs(3, 50_000, 346, 260, 8, 25.0);
    let params =
        DbscanParams { eps: EpsRule::Fixed(2.0), min_pts: MinPts::Given(10), ..Default::default() }.check().unwrap();
    b.counter(ItemsCount::new(px.len())).bench_local(|| params.keep_pixels(&px).unwrap());
}

fn window_events(seed: u64, pixels: usize) -> Vec<Event> {
    let px = lattice_blobs(seed, pixels, 346, 260, 2, 12.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ev: Vec<Event> =
        px.iter().map(|p| Event::new(rng.gen_range(0..33_000), p[0], p[1], rng.gen_bool(0.5))).collect();
    ev.sort_by_key(|e| e.t);
    ev
}

/// The paper's step on one ~5k-pixel window: 12-NN mean curve, kneed, DBSCAN, keep mask.
#[divan::bench]
fn elbow_and_dbscan_5k_pixel_window(b: Bencher<'_, '_>) {
    let ev = window_events(4, 5_000);
    let params = DbscanParams::default().check().unwrap();
    b.counter(ItemsCount::new(ev.len())).bench_local(|| params.denoise_window(&ev, Resolution::DAVIS346).unwrap());
}

/// The window's distinct active pixels, row-major (as `denoise_window` builds them).
fn window_pixels(seed: u64, pixels: usize) -> Vec<[u16; 2]> {
    let mut px: Vec<[u16; 2]> = window_events(seed, pixels).iter().map(|e| [e.x, e.y]).collect();
    px.sort_unstable_by_key(|p| (p[1], p[0]));
    px.dedup();
    px
}

/// The step's first part alone: the 12-NN mean curve of a ~5k-pixel window.
#[divan::bench]
fn k_distance_curve_5k_pixel_window(b: Bencher<'_, '_>) {
    let px = window_pixels(4, 5_000);
    let k = ElbowParams::default();
    b.counter(ItemsCount::new(px.len())).bench_local(|| k_distance_curve_pixels(&px, k.k, k.curve));
}

/// The step's second part alone: Kneedle (and its retry) on that curve.
#[divan::bench]
fn elbow_eps_5k_pixel_window(b: Bencher<'_, '_>) {
    let px = window_pixels(4, 5_000);
    let k = ElbowParams::default();
    let curve = k_distance_curve_pixels(&px, k.k, k.curve);
    b.counter(ItemsCount::new(curve.len())).bench_local(|| elbow_eps(&curve, &k));
}

#[divan::bench]
fn elbow_and_dbscan_5k_pixel_window_unchecked_params(b: Bencher<'_, '_>) {
    let ev = window_events(5, 5_000);
    b.counter(ItemsCount::new(ev.len()))
        .bench_local(|| denoise_window(&ev, Resolution::DAVIS346, &DbscanParams::default()).unwrap());
}

/// 4 M time-sorted events at 346 x 260 over 1 s: 70 % from moving blobs, 30 % uniform noise.
fn stream(n: usize) -> Vec<Event> {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut ev = Vec::with_capacity(n);
    for i in 0..n {
        let t = (i as i64) * 1_000_000 / n as i64;
        let (x, y) = if rng.gen_bool(0.3) {
            (rng.gen_range(0..346u16), rng.gen_range(0..260u16))
        } else {
            let phase = t as f64 * 1e-6;
            let k = rng.gen_range(0..3) as f64;
            let cx = 173.0 + 120.0 * (phase * 2.0 + k * 2.1).sin();
            let cy = 130.0 + 90.0 * (phase * 3.0 + k).cos();
            let x = (cx + rng.gen_range(-8.0..8.0)).clamp(0.0, 345.0) as u16;
            let y = (cy + rng.gen_range(-8.0..8.0)).clamp(0.0, 259.0) as u16;
            (x, y)
        };
        ev.push(Event::new(t, x, y, rng.gen_bool(0.5)));
    }
    ev
}

const N_STREAM: usize = 4_000_000;

fn bench_filter<F: EventFilter>(b: Bencher<'_, '_>, make: impl Fn() -> F) {
    let ev = stream(N_STREAM);
    let mut out = Vec::with_capacity(ev.len());
    b.counter(ItemsCount::new(ev.len())).with_inputs(&make).bench_local_values(|mut f| {
        out.clear();
        f.filter(&ev, &mut out).unwrap();
        out.len()
    });
}

#[divan::bench]
fn filter_background_activity(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    bench_filter(b, || BackgroundActivityFilter::new(res, Duration::from_millis(2), false).unwrap());
}

#[divan::bench]
fn filter_stcf_k3(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    bench_filter(b, || StcfFilter::new(res, Duration::from_millis(2), 3, false).unwrap());
}

#[divan::bench]
fn filter_refractory(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    bench_filter(b, || RefractoryFilter::new(res, Duration::from_micros(500)).unwrap());
}

#[divan::bench]
fn filter_hot_pixel(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    let rule = HotPixelRule::Calibrate { calibration: Duration::from_millis(100), max_rate_hz: 2000.0 };
    bench_filter(b, || HotPixelFilter::new(res, rule.clone()).unwrap());
}

#[divan::bench]
fn filter_background_activity_mask(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    let ev = stream(N_STREAM);
    let mut mask = Vec::with_capacity(ev.len());
    b.counter(ItemsCount::new(ev.len()))
        .with_inputs(|| BackgroundActivityFilter::new(res, Duration::from_millis(2), false).unwrap())
        .bench_local_values(|mut f| {
            mask.clear();
            f.filter_mask(&ev, &mut mask).unwrap();
            mask.len()
        });
}

#[divan::bench]
fn filter_stcf_k3_mask(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    let ev = stream(N_STREAM);
    let mut mask = Vec::with_capacity(ev.len());
    b.counter(ItemsCount::new(ev.len()))
        .with_inputs(|| StcfFilter::new(res, Duration::from_millis(2), 3, false).unwrap())
        .bench_local_values(|mut f| {
            mask.clear();
            f.filter_mask(&ev, &mut mask).unwrap();
            mask.len()
        });
}

/// A window longer than 2^29 us (about 9 minutes) keeps 64-bit times: the slower fallback.
#[divan::bench]
fn filter_background_activity_window_10_min(b: Bencher<'_, '_>) {
    let res = Resolution::DAVIS346;
    bench_filter(b, || BackgroundActivityFilter::new(res, Duration::from_secs(600), false).unwrap());
}
