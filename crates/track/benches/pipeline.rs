//! The whole pipeline (framing, DBSCAN with the elbow eps, k-means, hulls,
//! tracking, per-event labels) on a DVSMOTION20-sized `hands` scene from
//! evtrack-sim (190 APS frames, about 6 M events), default configuration.
//! Throughput is events per second; the `denoise_*` benches time the noise
//! removal's three parts on the same windows (active pixels per second). Run:
//! `cargo bench -p evtrack-track`
//! (for one core: `taskset -c 0 cargo bench -p evtrack-track`).
//!
//! `EVTRACK_BENCH_FRAMES=N` shortens the scene. After the benchmark the peak
//! resident memory of the pipeline alone is printed: the kernel's high-water
//! mark (`VmHWM`) is reset after the simulation (`/proc/self/clear_refs`) and
//! read after one extra run of the pipeline.

use std::sync::LazyLock;

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use evtrack_core::Recording;
use evtrack_sim::{Scene, simulate};
use evtrack_track::{PipelineConfig, run};

fn frames() -> u32 {
    std::env::var("EVTRACK_BENCH_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(190)
}

static REC: LazyLock<Recording> = LazyLock::new(|| {
    let scene = Scene::named("hands").expect("built-in scene").with_frames(frames());
    simulate(&scene, 1).expect("simulation").recording
});

fn vm_hwm_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let rec = &*REC;
    eprintln!("hands scene: {} events, {} APS frames", rec.events().len(), rec.aps_timestamps().len());
    divan::main();
    // Peak memory of one run, after resetting the high-water mark.
    let before = vm_hwm_kib();
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let base = vm_hwm_kib();
    let out = run(rec, &PipelineConfig::default()).expect("pipeline");
    let peak = vm_hwm_kib();
    eprintln!(
        "one run: {} events, {} windows, {:.3} s, {:.2} M events/s, {:.2} ms per window; timings {:?}",
        out.events(),
        out.windows.len(),
        out.timings.total_s,
        out.events_per_second() / 1e6,
        1e3 * out.timings.total_s / out.windows.len() as f64,
        out.timings
    );
    match (reset, base, peak) {
        (true, Some(b), Some(p)) => eprintln!(
            "peak RSS during the run: {:.1} MiB (process with the recording loaded: {:.1} MiB before the run; \
             peak including the simulation: {:.1} MiB)",
            p as f64 / 1024.0,
            b as f64 / 1024.0,
            before.unwrap_or(0) as f64 / 1024.0
        ),
        _ => eprintln!("peak RSS: {:?} KiB (high-water mark could not be reset)", peak),
    }
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn whole_pipeline_default(b: Bencher<'_, '_>) {
    let rec = &*REC;
    let cfg = PipelineConfig::default();
    b.counter(ItemsCount::new(rec.events().len())).bench(|| black_box(run(black_box(rec), &cfg).unwrap()));
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn without_denoise(b: Bencher<'_, '_>) {
    let rec = &*REC;
    let cfg = PipelineConfig::from_toml("[denoise]\nmethod = \"none\"").unwrap();
    b.counter(ItemsCount::new(rec.events().len())).bench(|| black_box(run(black_box(rec), &cfg).unwrap()));
}

/// The scene's windows as the pipeline sees them: each window's distinct active pixels.
static WINDOW_PIXELS: LazyLock<Vec<Vec<[u16; 2]>>> = LazyLock::new(|| {
    let rec = &*REC;
    let ws = evtrack_core::windows(rec, &evtrack_core::WindowRule::Aps { keep_tail: false }).expect("APS windows");
    ws.iter()
        .map(|w| {
            let mut px: Vec<[u16; 2]> = rec.events()[w.range.clone()].iter().map(|e| [e.x, e.y]).collect();
            px.sort_unstable_by_key(|p| (p[1], p[0]));
            px.dedup();
            px
        })
        .collect()
});

fn pixel_count() -> usize {
    WINDOW_PIXELS.iter().map(Vec::len).sum()
}

/// Noise removal's first part on every window of the scene: the 12-NN mean curve
/// (throughput in active pixels per second).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn denoise_curve_all_windows(b: Bencher<'_, '_>) {
    let ep = evtrack_denoise::ElbowParams::default();
    b.counter(ItemsCount::new(pixel_count())).bench(|| {
        for px in WINDOW_PIXELS.iter() {
            black_box(evtrack_denoise::k_distance_curve_pixels(px, ep.k, ep.curve));
        }
    });
}

/// Kneedle (and its retry) on every window's curve.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn denoise_kneedle_all_windows(b: Bencher<'_, '_>) {
    let ep = evtrack_denoise::ElbowParams::default();
    let curves: Vec<Vec<f64>> =
        WINDOW_PIXELS.iter().map(|px| evtrack_denoise::k_distance_curve_pixels(px, ep.k, ep.curve)).collect();
    b.counter(ItemsCount::new(pixel_count())).bench(|| {
        for c in &curves {
            black_box(evtrack_denoise::elbow_eps(c, &ep));
        }
    });
}

/// Exact DBSCAN on every window with the eps the pipeline uses there (elbow, lattice floor).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn denoise_dbscan_all_windows(b: Bencher<'_, '_>) {
    let ep = evtrack_denoise::ElbowParams::default();
    let eps: Vec<f64> = WINDOW_PIXELS
        .iter()
        .map(|px| evtrack_denoise::elbow_eps(&evtrack_denoise::k_distance_curve_pixels(px, ep.k, ep.curve), &ep).eps)
        .map(|e| evtrack_denoise::apply_lattice_floor(e, true, 10).0)
        .collect();
    b.counter(ItemsCount::new(pixel_count())).bench(|| {
        for (px, &e) in WINDOW_PIXELS.iter().zip(&eps) {
            black_box(evtrack_denoise::dbscan_pixels(px, e, 10).unwrap());
        }
    });
}
