//! The native cold k-means (the default backend's k-means++ restarts) is linfa-clustering's
//! `KMeans::fit`, bit for bit: linfa is the oracle. Every case fits the same points cold with
//! both backends and compares the centroids' bits, the labels and the diagnostics.
//!
//! The point sets are what the pipeline clusters: integer pixel coordinates (so distances tie
//! often, which exercises the first-of-equals rules), blobs of different sizes with uniform
//! noise, duplicates, and sets barely larger than k.

use evtrack_cluster::{Algorithm, ClusterParams, KMeansBackend, Point, fit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn params(backend: KMeansBackend) -> ClusterParams {
    let mut p = ClusterParams::new(Algorithm::KMeans);
    p.kmeans.backend = backend;
    p
}

/// `blobs` pixel blobs (radius 3 to 25 px) at random centres of a 346 x 260 sensor, plus
/// `noise` uniform pixels; pixel coordinates as `f64`, duplicates kept.
fn pixel_set(rng: &mut ChaCha8Rng, blobs: usize, per_blob: usize, noise: usize) -> Vec<Point> {
    let mut pts = Vec::new();
    for _ in 0..blobs {
        let (cx, cy) = (rng.gen_range(20.0..326.0f64), rng.gen_range(20.0..240.0f64));
        let r = rng.gen_range(3.0..25.0f64);
        for _ in 0..per_blob {
            let (a, d) = (rng.gen_range(0.0..std::f64::consts::TAU), r * rng.gen_range(0.0..1.0f64).sqrt());
            pts.push([(cx + d * a.cos()).round().clamp(0.0, 345.0), (cy + d * a.sin()).round().clamp(0.0, 259.0)]);
        }
    }
    for _ in 0..noise {
        pts.push([rng.gen_range(0..346) as f64, rng.gen_range(0..260) as f64]);
    }
    pts
}

fn assert_same(points: &[Point], k: usize, seed: u64, case: &str) {
    let native = fit(points, k, None, &params(KMeansBackend::Native), seed).unwrap();
    let linfa = fit(points, k, None, &params(KMeansBackend::Linfa), seed).unwrap();
    let bits = |c: &[Point]| c.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
    assert_eq!(
        bits(&native.centroids),
        bits(&linfa.centroids),
        "{case}: centroids (n {}, k {k}, seed {seed})",
        points.len()
    );
    assert_eq!(native.labels, linfa.labels, "{case}: labels");
    assert_eq!(native.diagnostics, linfa.diagnostics, "{case}: diagnostics");
}

#[test]
fn cold_fit_is_linfas_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261221);
    for round in 0..24 {
        let blobs = 1 + round % 5;
        let per_blob = [40, 300, 1500][round % 3];
        let noise = [0, 30, 400][round / 3 % 3];
        let pts = pixel_set(&mut rng, blobs, per_blob, noise);
        for k in 1..=6 {
            for seed in [0, 1, 7] {
                assert_same(&pts, k, seed, &format!("round {round}"));
            }
        }
    }
}

/// Points off the pixel grid, and pixels far from the origin: the other cases' points are small
/// whole numbers, whose sums come out exact whatever the order of the additions.
#[test]
fn cold_fit_is_linfas_on_fractional_and_far_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261224);
    for round in 0..6 {
        let mut pts = pixel_set(&mut rng, 1 + round % 4, 400, 100);
        let shift = [0.25, 1e-9, 0.1][round % 3];
        for (i, p) in pts.iter_mut().enumerate() {
            p[0] += shift * (i % 5) as f64;
            if round % 2 == 1 {
                p[1] = p[1] * 1e7 + 3e9;
            }
        }
        for k in [2, 3, 5] {
            for seed in [0, 3] {
                assert_same(&pts, k, seed, &format!("fractional round {round}"));
            }
        }
    }
}

#[test]
fn cold_fit_matches_linfa_on_small_and_degenerate_sets() {
    // exactly k distinct points, heavy duplicates, a line, two points far apart
    let line: Vec<Point> = (0..50).map(|i| [i as f64, 10.0]).collect();
    let dup: Vec<Point> =
        (0..200).map(|i| if i % 3 == 0 { [5.0, 5.0] } else { [80.0, 40.0 + (i % 2) as f64] }).collect();
    let three: Vec<Point> = vec![[0.0, 0.0], [100.0, 0.0], [0.0, 100.0]];
    let far: Vec<Point> = vec![[0.0, 0.0], [345.0, 259.0], [1.0, 0.0], [344.0, 259.0]];
    for (name, pts, ks) in
        [("line", &line, 1..=6), ("duplicates", &dup, 1..=3), ("three", &three, 1..=3), ("far", &far, 1..=4)]
    {
        for k in ks {
            for seed in 0..4 {
                assert_same(pts, k, seed, name);
            }
        }
    }
}

/// The tolerance and the iteration cap stop the native runs where they stop linfa's.
#[test]
fn cold_fit_matches_linfa_with_other_stops() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pts = pixel_set(&mut rng, 4, 500, 200);
    for (tol, iters, runs) in [(1e-9, 300, 10), (5.0, 300, 3), (0.5, 1, 10), (0.5, 2, 1), (1e-4, 7, 4)] {
        let mut n = params(KMeansBackend::Native);
        let mut l = params(KMeansBackend::Linfa);
        for p in [&mut n, &mut l] {
            p.kmeans.tolerance = tol;
            p.kmeans.max_iter = iters;
            p.kmeans.n_runs = runs;
        }
        for k in [2, 3, 5] {
            let a = fit(&pts, k, None, &n, 11).unwrap();
            let b = fit(&pts, k, None, &l, 11).unwrap();
            let bits = |c: &[Point]| c.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            assert_eq!(bits(&a.centroids), bits(&b.centroids), "tol {tol}, iters {iters}, runs {runs}, k {k}");
            assert_eq!(a.labels, b.labels);
        }
    }
}
