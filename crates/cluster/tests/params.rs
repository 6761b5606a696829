//! One test per parameter and input rule: each returns its own typed error with the offending values.

use evtrack_cluster::{
    Algorithm, ClusterError, ClusterParams, CureSampling, Linkage, MAX_COORDINATE, Point, adjusted_rand_index, fit,
    select_k, silhouette_sampled,
};

fn two_blobs() -> Vec<[f64; 2]> {
    (0..60).map(|i| [if i % 2 == 0 { 20.0 } else { 200.0 } + (i / 2) as f64 * 0.37, 50.0 + (i % 7) as f64]).collect()
}

fn base() -> ClusterParams {
    ClusterParams::new(Algorithm::KMeans)
}

fn rejects(p: ClusterParams, want: ClusterError) {
    assert_eq!(p.check(), Err(want.clone()));
    assert_eq!(fit(&two_blobs(), 2, None, &p, 0), Err(want));
}

#[test]
fn defaults_are_valid_for_every_algorithm() {
    let algos = [
        Algorithm::KMeans,
        Algorithm::MiniBatchKMeans,
        Algorithm::Gmm,
        Algorithm::Birch,
        Algorithm::Cure,
        Algorithm::Agglomerative(Linkage::Single),
        Algorithm::Agglomerative(Linkage::Complete),
        Algorithm::Agglomerative(Linkage::Average),
        Algorithm::Agglomerative(Linkage::Ward),
    ];
    for a in algos {
        let c = fit(&two_blobs(), 2, None, &ClusterParams::new(a), 0).unwrap_or_else(|e| panic!("{}: {e}", a.name()));
        assert_eq!(c.centroids.len(), 2);
    }
}

#[test]
fn kmeans_n_runs_zero() {
    let mut p = base();
    p.kmeans.n_runs = 0;
    rejects(p, ClusterError::KMeansRuns { n_runs: 0 });
}

#[test]
fn kmeans_max_iter_zero() {
    let mut p = base();
    p.kmeans.max_iter = 0;
    rejects(p, ClusterError::MaxIterations { algorithm: "k-means", max_iter: 0 });
}

#[test]
fn kmeans_tolerance_not_positive() {
    for t in [0.0, -1.0, f64::INFINITY] {
        let mut p = base();
        p.kmeans.tolerance = t;
        rejects(p, ClusterError::Tolerance { algorithm: "k-means", tolerance: t });
    }
    let mut p = base();
    p.kmeans.tolerance = f64::NAN;
    assert!(
        matches!(p.check(), Err(ClusterError::Tolerance { algorithm: "k-means", tolerance }) if tolerance.is_nan())
    );
}

#[test]
fn minibatch_batch_size_zero() {
    let mut p = base();
    p.minibatch.batch_size = 0;
    rejects(p, ClusterError::BatchSize { batch_size: 0 });
}

#[test]
fn minibatch_runs_batches_tolerance() {
    let mut p = base();
    p.minibatch.n_runs = 0;
    rejects(p, ClusterError::KMeansRuns { n_runs: 0 });
    let mut p = base();
    p.minibatch.max_batches = 0;
    rejects(p, ClusterError::MaxIterations { algorithm: "minibatch k-means", max_iter: 0 });
    let mut p = base();
    p.minibatch.tolerance = -0.5;
    rejects(p, ClusterError::Tolerance { algorithm: "minibatch k-means", tolerance: -0.5 });
}

#[test]
fn gmm_rules() {
    let mut p = base();
    p.gmm.max_iter = 0;
    rejects(p, ClusterError::MaxIterations { algorithm: "GMM", max_iter: 0 });
    let mut p = base();
    p.gmm.tolerance = 0.0;
    rejects(p, ClusterError::Tolerance { algorithm: "GMM", tolerance: 0.0 });
    let mut p = base();
    p.gmm.reg_covar = -1e-6;
    rejects(p, ClusterError::GmmRegCovar { reg_covar: -1e-6 });
}

#[test]
fn birch_threshold_not_positive() {
    for t in [0.0, -2.0, f64::INFINITY] {
        let mut p = base();
        p.birch.threshold = t;
        rejects(p, ClusterError::BirchThreshold { threshold: t });
    }
}

#[test]
fn birch_branching_factor_below_two() {
    for b in [0, 1] {
        let mut p = base();
        p.birch.branching_factor = b;
        rejects(p, ClusterError::BirchBranchingFactor { branching_factor: b });
    }
}

#[test]
fn cure_representatives_zero() {
    let mut p = base();
    p.cure.representatives = 0;
    rejects(p, ClusterError::CureRepresentatives { c: 0 });
}

#[test]
fn cure_alpha_outside_unit_interval() {
    for a in [-0.1, 1.5] {
        let mut p = base();
        p.cure.alpha = a;
        rejects(p, ClusterError::CureAlpha { alpha: a });
    }
}

#[test]
fn cure_sampling_rules() {
    let mut p = base();
    p.cure.sampling = Some(CureSampling { sample_size: 1, ..Default::default() });
    rejects(p, ClusterError::CureSampleSize { sample_size: 1 });
    let mut p = base();
    p.cure.sampling = Some(CureSampling { partitions: 0, ..Default::default() });
    rejects(p, ClusterError::CurePartitions { partitions: 0 });
    let mut p = base();
    p.cure.sampling = Some(CureSampling { reduction: 1.0, ..Default::default() });
    rejects(p, ClusterError::CureReduction { reduction: 1.0 });
}

#[test]
fn agglomerative_max_points() {
    let mut p = base();
    p.agglomerative.max_points = 0;
    rejects(p, ClusterError::AgglomerativeMaxPoints { max_points: 0 });
    let mut p = ClusterParams::new(Algorithm::Agglomerative(Linkage::Average));
    p.agglomerative.max_points = 10;
    assert_eq!(
        fit(&two_blobs(), 2, None, &p, 0),
        Err(ClusterError::AgglomerativeTooManyPoints { n: 60, max_points: 10 })
    );
}

#[test]
fn k_zero() {
    assert_eq!(fit(&two_blobs(), 0, None, &base(), 0), Err(ClusterError::ZeroK));
}

#[test]
fn k_above_the_number_of_points() {
    assert_eq!(fit(&two_blobs()[..3], 4, None, &base(), 0), Err(ClusterError::KExceedsPoints { k: 4, n: 3 }));
}

#[test]
fn empty_window() {
    assert_eq!(fit(&[], 2, None, &base(), 0), Err(ClusterError::NoPoints));
}

#[test]
fn non_finite_point() {
    let mut pts = two_blobs();
    pts[5] = [1.0, f64::INFINITY];
    assert_eq!(
        fit(&pts, 2, None, &base(), 0),
        Err(ClusterError::NonFinitePoint { index: 5, x: 1.0, y: f64::INFINITY })
    );
    pts[5] = [f64::NAN, 1.0];
    assert!(matches!(fit(&pts, 2, None, &base(), 0), Err(ClusterError::NonFinitePoint { index: 5, .. })));
}

#[test]
fn warm_start_of_the_wrong_length() {
    let w = [[0.0, 0.0]];
    assert_eq!(fit(&two_blobs(), 2, Some(&w), &base(), 0), Err(ClusterError::WarmShape { k: 2, got: 1 }));
}

#[test]
fn non_finite_warm_start() {
    let w = [[0.0, 0.0], [f64::NEG_INFINITY, 3.0]];
    assert_eq!(
        fit(&two_blobs(), 2, Some(&w), &base(), 0),
        Err(ClusterError::NonFiniteWarm { index: 1, x: f64::NEG_INFINITY, y: 3.0 })
    );
}

#[test]
fn warm_start_too_far_out_and_silhouettes_of_bad_points() {
    // (its distances overflowed, the ids were then silently not matched to the warm start)
    let w = [[1e300, 0.0], [0.0, 5.0]];
    for alg in [Algorithm::KMeans, Algorithm::Cure] {
        let e = fit(&two_blobs(), 2, Some(&w), &ClusterParams::new(alg), 0).unwrap_err();
        assert!(matches!(e, ClusterError::WarmTooLarge { index: 0, .. }), "{e}");
    }
    // the silhouette takes the points fit takes
    let e = evtrack_cluster::silhouette_score(&[[f64::NAN, 0.0], [1.0, 1.0], [5.0, 5.0]], &[0, 1, 1]).unwrap_err();
    assert!(matches!(e, ClusterError::NonFinitePoint { index: 0, .. }), "{e}");
    let e = evtrack_cluster::silhouette_score(&[[0.0, 0.0], [1.0, 1e200], [5.0, 5.0]], &[0, 1, 1]).unwrap_err();
    assert!(matches!(e, ClusterError::CoordinateTooLarge { index: 1, .. }), "{e}");
}

#[test]
fn birch_threshold_too_large_for_k() {
    let mut p = ClusterParams::new(Algorithm::Birch);
    p.birch.threshold = 1e4;
    // One leaf subcluster for k = 2: the distinct points become the subclusters, the blobs are found.
    let c = fit(&two_blobs(), 2, None, &p, 0).unwrap();
    let pts = two_blobs();
    assert_eq!(c.diagnostics.summary_size, Some(pts.len()));
    let reference = fit(&pts, 2, None, &base(), 0).unwrap();
    assert_eq!(adjusted_rand_index(&c.labels, &reference.labels).unwrap(), 1.0);
}

#[test]
fn select_k_range_rules() {
    assert_eq!(select_k(&two_blobs(), 1..=3, &base(), 0), Err(ClusterError::KRange { start: 1, end: 3, n: 60 }));
    #[allow(clippy::reversed_empty_ranges)]
    let r = 4..=3;
    assert_eq!(select_k(&two_blobs(), r, &base(), 0), Err(ClusterError::KRange { start: 4, end: 3, n: 60 }));
    assert_eq!(select_k(&two_blobs()[..3], 2..=3, &base(), 0), Err(ClusterError::KRange { start: 2, end: 3, n: 3 }));
    assert_eq!(select_k(&[], 2..=3, &base(), 0), Err(ClusterError::NoPoints));
}

#[test]
fn silhouette_sample_rule() {
    let p = two_blobs();
    let l: Vec<usize> = (0..p.len()).map(|i| i % 2).collect();
    assert_eq!(silhouette_sampled(&p, &l, 0, 1), Err(ClusterError::SilhouetteSample { sample_size: 0 }));
}

#[test]
fn error_messages_name_the_values() {
    let e = ClusterError::KExceedsPoints { k: 4, n: 3 }.to_string();
    assert!(e.contains('4') && e.contains('3'), "{e}");
    let e = ClusterError::BirchThreshold { threshold: -2.0 }.to_string();
    assert!(e.contains("-2") && e.contains("> 0"), "{e}");
}

/// Coordinates so large that squared distances would overflow are refused with an error naming the
/// point (k-means++ once panicked on them: its draw weights summed to infinity).
#[test]
fn coordinates_beyond_the_limit_are_refused() {
    let mut pts: Vec<Point> = (0..50).map(|i| [i as f64, (i % 7) as f64]).collect();
    pts[9] = [2e100, 3.0];
    for alg in [
        Algorithm::KMeans,
        Algorithm::MiniBatchKMeans,
        Algorithm::Gmm,
        Algorithm::Birch,
        Algorithm::Cure,
        Algorithm::Agglomerative(Linkage::Ward),
    ] {
        let e = fit(&pts, 3, None, &ClusterParams::new(alg), 0).unwrap_err();
        assert_eq!(e, ClusterError::CoordinateTooLarge { index: 9, x: 2e100, y: 3.0, limit: MAX_COORDINATE });
        assert!(e.to_string().contains("point 9"), "{e}");
    }
    // the limit itself is accepted, and a fit far out works
    let far: Vec<Point> = (0..50).map(|i| [1e100 - (i as f64) * 1e90, (i % 7) as f64 * 1e90]).collect();
    assert!(fit(&far, 3, None, &ClusterParams::new(Algorithm::KMeans), 0).is_ok());
}
