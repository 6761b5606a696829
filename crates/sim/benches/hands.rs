//! Generation speed of the built-in scenes. The `hands` scene at DVSMOTION20
//! size (346 x 260, 190 frames, ~6 M events) must take under 10 s.

use divan::counter::ItemsCount;
use evtrack_sim::{Scene, simulate};

fn main() {
    divan::main();
}

/// Full-size `hands`: one sample, throughput in events per second.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn hands_dvsmotion20(bencher: divan::Bencher<'_, '_>) {
    let scene = Scene::named("hands").unwrap();
    let n = simulate(&scene, 1).unwrap().labels.len();
    bencher.counter(ItemsCount::new(n)).bench(|| simulate(divan::black_box(&scene), 1).unwrap());
}

/// Reduced scenes (1/4 of the linear size, all 190 frames), a few samples.
#[divan::bench(args = ["hands", "cars", "crowd"], sample_count = 5, sample_size = 1)]
fn quarter_size(bencher: divan::Bencher<'_, '_>, name: &str) {
    let scene = Scene::named(name).unwrap().with_resolution(87, 65);
    let n = simulate(&scene, 1).unwrap().labels.len();
    bencher.counter(ItemsCount::new(n)).bench(|| simulate(divan::black_box(&scene), 1).unwrap());
}
