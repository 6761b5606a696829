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
            // GMM on two exact points per component: the covariance is reg_covar only, still finite.
            Err(e) => panic!("{a:?}: {e}"),
        }
    }
}

#[test]
fn warm_centroid_far_from_every_point_gives_an_empty_cluster_not_nan() {
    let pts: Vec<[f64; 2]> = (0..40).map(|i| [i as f64, (i % 3) as f64]).collect();
    let warm = [[10.0, 1.0], [5000.0, 5000.0]];
    for a in [Algorithm::KMeans, Algorithm::MiniBatchKMeans, Algorithm::Birch] {
        let c = fit(&pts, 2, Some(&warm), &ClusterParams::new(a), 0).unwrap();
        assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()), "{a:?}");
        assert_eq!(c.diagnostics.empty_clusters, vec![1], "{a:?}");
        assert_eq!(c.centroids[1], [5000.0, 5000.0], "{a:?}: an empty cluster keeps its warm centroid");
    }
    // GMM cannot keep an empty component: a typed error.
    let e = fit(&pts, 2, Some(&warm), &ClusterParams::new(Algorithm::Gmm), 0).unwrap_err();
    assert!(matches!(e, ClusterError::GmmEmptyComponent { component: 1, .. }), "{e}");
}
