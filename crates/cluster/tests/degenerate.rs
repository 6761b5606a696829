//! Degenerate windows: a typed error or a clear result from every algorithm, never a panic or a NaN.

use evtrack_cluster::{Algorithm, ClusterError, ClusterParams, Linkage, fit};

const ALGOS: [Algorithm; 8] = [
    Algorithm::KMeans,
    Algorithm::MiniBatchKMeans,
    Algorithm::Gmm,
    Algorithm::Birch,
    Algorithm::Cure,
    Algorithm::Agglomerative(Linkage::Single),
    Algorithm::Agglomerative(Linkage::Complete),
    Algorithm::Agglomerative(Linkage::Average),
];

#[test]
fn all_points_equal() {
    let pts = vec![[12.0, 34.0]; 50];
    for a in ALGOS {
        let p = ClusterParams::new(a);
        assert_eq!(fit(&pts, 2, None, &p, 0), Err(ClusterError::TooFewDistinctPoints { k: 2, distinct: 1 }), "{a:?}");
        // k = 1 is a clear result: one cluster at the point.
        let c = fit(&pts, 1, None, &p, 0).unwrap_or_else(|e| panic!("{a:?}: {e}"));
        assert_eq!(c.centroids, vec![[12.0, 34.0]], "{a:?}");
        assert!(c.labels.iter().all(|&l| l == 0));
        assert_eq!(c.diagnostics.inertia, 0.0, "{a:?}");
    }
}

#[test]
fn fewer_points_than_k_and_empty_window() {
    for a in ALGOS {
        let p = ClusterParams::new(a);
        assert_eq!(fit(&[[1.0, 2.0]], 2, None, &p, 0), Err(ClusterError::KExceedsPoints { k: 2, n: 1 }));
        assert_eq!(fit(&[], 2, None, &p, 0), Err(ClusterError::NoPoints));
    }
}

#[test]
fn exactly_k_distinct_points() {
    let pts = [[0.0, 0.0], [10.0, 0.0], [0.0, 0.0], [10.0, 0.0], [10.0, 0.0]];
    for a in ALGOS {
        let p = ClusterParams::new(a);
        match fit(&pts, 2, None, &p, 0) {
            Ok(c) => {
                assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()), "{a:?}");
                assert_eq!(c.labels[0], c.labels[2], "{a:?}");
                assert_ne!(c.labels[0], c.labels[1], "{a:?}");
            }
            Err(e) => panic!("{a:?}: {e}"),
        }
    }
}

#[test]
fn warm_centroid_far_from_every_point_gives_an_empty_cluster_not_nan() {
    let pts: Vec<[f64; 2]> = (0..40).map(|i| [i as f64, (i % 3) as f64]).collect();
    let warm = [[10.0, 1.0], [5000.0, 5000.0]];
    for a in [Algorithm::KMeans, Algorithm::MiniBatchKMeans, Algorithm::Birch, Algorithm::Gmm] {
        let c = fit(&pts, 2, Some(&warm), &ClusterParams::new(a), 0).unwrap();
        assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()), "{a:?}");
        assert_eq!(c.diagnostics.empty_clusters, vec![1], "{a:?}");
        assert_eq!(c.centroids[1], [5000.0, 5000.0], "{a:?}: an empty cluster keeps its warm centroid");
        assert!(c.labels.iter().all(|&l| l == 0), "{a:?}");
    }
}

/// Two far, dense blobs and a warm start with a third mean far from every point (the tracker's situation
/// when an object left the scene): GMM returns k finite centroids, the far one listed empty, the blobs fitted.
#[test]
fn gmm_two_dense_blobs_and_a_lost_warm_mean() {
    let mut pts = Vec::new();
    for (cx, cy) in [(10.0, 10.0), (70.0, 50.0)] {
        for i in 0..300 {
            pts.push([cx + (i % 20) as f64 * 0.5, cy + (i / 20) as f64 * 0.5]);
        }
    }
    let warm = [[14.0, 13.0], [74.0, 53.0], [-3000.0, 4000.0]];
    let p = ClusterParams::new(Algorithm::Gmm);
    let c = fit(&pts, 3, Some(&warm), &p, 0).unwrap();
    assert_eq!(c.centroids.len(), 3);
    assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
    assert_eq!(c.diagnostics.empty_clusters, vec![2]);
    assert_eq!(c.centroids[2], warm[2]);
    assert!(c.diagnostics.log_likelihood.is_some_and(f64::is_finite));
    assert!((c.centroids[0][0] - 14.75).abs() < 1e-6 && (c.centroids[1][1] - 53.5).abs() < 1e-6, "{:?}", c.centroids);
    assert!(c.labels[..300].iter().all(|&l| l == 0) && c.labels[300..].iter().all(|&l| l == 1));
    // Warm means that swap the blobs' order: ids follow the warm start, the empty one keeps its id.
    let swapped = [[74.0, 53.0], [-3000.0, 4000.0], [14.0, 13.0]];
    let c = fit(&pts, 3, Some(&swapped), &p, 0).unwrap();
    assert_eq!(c.diagnostics.empty_clusters, vec![1]);
    assert_eq!(c.centroids[1], swapped[1]);
    assert!(c.labels[..300].iter().all(|&l| l == 2) && c.labels[300..].iter().all(|&l| l == 0));
}

/// Every outcome that used to be an error is now a result: BIRCH with a threshold that merges everything,
/// CURE with a sample smaller than k, GMM with reg_covar = 0 on collinear points.
#[test]
fn data_dependent_outcomes_fall_back_to_a_result() {
    let line: Vec<[f64; 2]> = (0..80).map(|i| [(i % 40) as f64 + if i < 40 { 0.0 } else { 200.0 }, 3.0]).collect();
    let mut birch = ClusterParams::new(Algorithm::Birch);
    birch.birch.threshold = 1e5;
    let c = fit(&line, 2, None, &birch, 0).unwrap();
    assert_eq!(c.diagnostics.summary_size, Some(80), "the distinct points are the subclusters");
    assert!(c.labels[..40].iter().all(|&l| l == c.labels[0]) && c.labels[40..].iter().all(|&l| l != c.labels[0]));
    let mut cure = ClusterParams::new(Algorithm::Cure);
    if let Some(s) = cure.cure.sampling.as_mut() {
        s.sample_size = 2;
    }
    let c = fit(&line, 3, None, &cure, 0).unwrap();
    assert_eq!(c.diagnostics.summary_size, Some(80), "exact CURE on all points");
    assert!(c.diagnostics.empty_clusters.is_empty());
    let mut gmm = ClusterParams::new(Algorithm::Gmm);
    gmm.gmm.reg_covar = 0.0;
    let c = fit(&line, 2, None, &gmm, 0).unwrap();
    assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
    assert!(c.labels[..40].iter().all(|&l| l == c.labels[0]) && c.labels[40..].iter().all(|&l| l != c.labels[0]));
}
