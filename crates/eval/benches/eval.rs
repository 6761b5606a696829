//! Per-event scoring throughput (events/s) at DVSMOTION20 sizes (the hands
//! sequence has 6,002,301 events in 190 windows), and tracking metrics on
//! trajectories of many windows.
//!
//! Run: `cargo bench -p evtrack-eval --bench eval`.

use divan::counter::ItemsCount;
use evtrack_core::{ObjectState, TrackMode};
use evtrack_eval::{TrackingParams, score_labels, score_tracks};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    divan::main();
}

/// `n` events in 190 windows: two objects and noise, 10 % of the labels
/// wrong, predicted ids 1/2 swapped in every other window.
fn labels(n: usize) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let window: Vec<u32> = (0..n).map(|i| (i * 190 / n) as u32).collect();
    let truth: Vec<u32> = (0..n).map(|_| rng.gen_range(0..3)).collect();
    let pred = truth
        .iter()
        .zip(&window)
        .map(|(&t, &w)| {
            if rng.gen_bool(0.1) {
                rng.gen_range(0..4)
            } else if t != 0 && w % 2 == 1 {
                3 - t
            } else {
                t
            }
        })
        .collect();
    (truth, pred, window)
}

#[divan::bench(args = [100_000, 1_000_000, 6_002_301], sample_count = 5)]
fn score_labels_events(bencher: divan::Bencher<'_, '_>, n: usize) {
    let (t, p, w) = labels(n);
    bencher.counter(ItemsCount::new(n)).bench(|| score_labels(&t, &p, &w).unwrap());
}

#[divan::bench(args = [1_000, 10_000], sample_count = 10)]
fn score_tracks_windows(bencher: divan::Bencher<'_, '_>, windows: u32) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut truth = Vec::new();
    let mut pred = Vec::new();
    for w in 0..windows {
        for id in 1..=8u32 {
            let c = [id as f64 * 40.0 + w as f64 * 0.01, 100.0];
            let s = |id, centroid| ObjectState {
                window: w,
                id,
                mode: TrackMode::Truth,
                centroid,
                velocity: [0.0; 2],
                hull: vec![],
            };
            truth.push(s(id, c));
            pred.push(s(id + 100 * (w / 500), [c[0] + rng.gen_range(-5.0..5.0), c[1] + rng.gen_range(-5.0..5.0)]));
        }
    }
    let n = truth.len();
    bencher.counter(ItemsCount::new(n)).bench(|| score_tracks(&truth, &pred, &TrackingParams::default()).unwrap());
}
