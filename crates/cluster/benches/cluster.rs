//! Per-window clustering cost on the benchmark window (fixtures/cluster/bench_window.json: ~5.3k distinct
//! active pixels of two hands, k = 2), the same points that fixtures/cluster/time_reference.py times with
//! scikit-learn and pyclustering. Run: `cargo bench -p evtrack-cluster`.

use std::sync::LazyLock;

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use evtrack_cluster::{Algorithm, ClusterParams, Linkage, ValidParams, fit, select_k_on, silhouette_score};

fn main() {
    divan::main();
}

static POINTS: LazyLock<Vec<[f64; 2]>> = LazyLock::new(|| {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/cluster/bench_window.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("bench_window.json")).unwrap();
    serde_json::from_value(v["points"].clone()).unwrap()
});

const K: usize = 2;

fn valid(a: Algorithm) -> ValidParams {
    ClusterParams::new(a).check().unwrap()
}

/// The previous frame's centroids: a converged cold k-means, shifted by 2 px (objects moved a little).
fn warm() -> Vec<[f64; 2]> {
    let c = fit(&POINTS, K, None, &ClusterParams::new(Algorithm::KMeans), 0).unwrap();
    c.centroids.iter().map(|m| [m[0] + 2.0, m[1] - 1.5]).collect()
}

fn run(b: Bencher<'_, '_>, a: Algorithm, warm_start: bool) {
    let p = valid(a);
    let w = warm();
    let pts = &*POINTS;
    b.counter(ItemsCount::new(pts.len())).bench(|| {
        let w = if warm_start { Some(&w[..]) } else { None };
        black_box(p.fit(black_box(pts), K, w, 0).unwrap())
    });
}

/// The default warm k-means (the native Lloyd steps).
#[divan::bench]
fn kmeans_warm(b: Bencher<'_, '_>) {
    run(b, Algorithm::KMeans, true);
}

/// The same through linfa-clustering's `KMeans` from precomputed centroids.
#[divan::bench]
fn kmeans_warm_linfa(b: Bencher<'_, '_>) {
    let mut p = ClusterParams::new(Algorithm::KMeans);
    p.kmeans.backend = evtrack_cluster::KMeansBackend::Linfa;
    let p = p.check().unwrap();
    let w = warm();
    let pts = &*POINTS;
    b.counter(ItemsCount::new(pts.len())).bench(|| black_box(p.fit(black_box(pts), K, Some(&w), 0).unwrap()));
}

/// The default cold k-means: k-means++ with 10 runs, linfa's algorithm written out natively.
#[divan::bench]
fn kmeans_cold_kpp_10_runs(b: Bencher<'_, '_>) {
    run(b, Algorithm::KMeans, false);
}

/// The same through linfa-clustering's `KMeans` (bit-identical centroids).
#[divan::bench]
fn kmeans_cold_kpp_10_runs_linfa(b: Bencher<'_, '_>) {
    let mut p = ClusterParams::new(Algorithm::KMeans);
    p.kmeans.backend = evtrack_cluster::KMeansBackend::Linfa;
    let p = p.check().unwrap();
    let pts = &*POINTS;
    b.counter(ItemsCount::new(pts.len())).bench(|| black_box(p.fit(black_box(pts), K, None, 0).unwrap()));
}

#[divan::bench]
fn minibatch_warm(b: Bencher<'_, '_>) {
    run(b, Algorithm::MiniBatchKMeans, true);
}

#[divan::bench]
fn minibatch_cold(b: Bencher<'_, '_>) {
    run(b, Algorithm::MiniBatchKMeans, false);
}

#[divan::bench]
fn gmm_warm(b: Bencher<'_, '_>) {
    run(b, Algorithm::Gmm, true);
}

#[divan::bench]
fn gmm_cold(b: Bencher<'_, '_>) {
    run(b, Algorithm::Gmm, false);
}

#[divan::bench]
fn birch_cold(b: Bencher<'_, '_>) {
    run(b, Algorithm::Birch, false);
}

#[divan::bench]
fn birch_warm(b: Bencher<'_, '_>) {
    run(b, Algorithm::Birch, true);
}

#[divan::bench]
fn cure_sampled(b: Bencher<'_, '_>) {
    run(b, Algorithm::Cure, false);
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn cure_exact(b: Bencher<'_, '_>) {
    let mut p = ClusterParams::new(Algorithm::Cure);
    p.cure.sampling = None;
    let p = p.check().unwrap();
    let pts = &*POINTS;
    b.counter(ItemsCount::new(pts.len())).bench(|| black_box(p.fit(black_box(pts), K, None, 0).unwrap()));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn agglomerative_average(b: Bencher<'_, '_>) {
    run(b, Algorithm::Agglomerative(Linkage::Average), false);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn silhouette_exact(b: Bencher<'_, '_>) {
    let pts = &*POINTS;
    let labels = fit(pts, K, None, &ClusterParams::new(Algorithm::KMeans), 0).unwrap().labels;
    b.counter(ItemsCount::new(pts.len())).bench(|| black_box(silhouette_score(pts, &labels).unwrap()));
}

/// `--clusters auto`'s choice on the window: k-means fitted cold for k = 2..=6 (10 runs each) and
/// each scored by the silhouette of a 2000-point sample, on one thread and on two.
#[divan::bench(args = [1, 2], sample_count = 10, sample_size = 1)]
fn select_k_2_to_6(b: Bencher<'_, '_>, threads: usize) {
    let p = ClusterParams::new(Algorithm::KMeans);
    let pts = &*POINTS;
    b.counter(ItemsCount::new(pts.len()))
        .bench(|| black_box(select_k_on(black_box(pts), 2..=6, &p, 0, threads).unwrap()));
}
