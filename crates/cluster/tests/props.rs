//! Property tests: labels in range, k-means centroids are the means of their members, a warm start from
//! converged centroids is a fixed point, and warm ids follow the warm centroids.

use evtrack_cluster::{Algorithm, ClusterParams, Linkage, fit, select_k};
use proptest::prelude::*;

/// Blobs of points on a 346 x 260 frame: `centres` blob centres, a few dozen points each.
fn window() -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec(((10.0..336.0f64), (10.0..250.0f64), 5usize..60, 1.0..25.0f64), 1..5).prop_flat_map(|blobs| {
        let parts: Vec<_> = blobs
            .into_iter()
            .map(|(cx, cy, n, s)| {
                prop::collection::vec(((-s..s), (-s..s)).prop_map(move |(dx, dy)| [cx + dx, cy + dy]), n)
            })
            .collect();
        parts.prop_map(|v| v.concat())
    })
}

const ALGOS: [Algorithm; 6] = [
    Algorithm::KMeans,
    Algorithm::MiniBatchKMeans,
    Algorithm::Gmm,
    Algorithm::Birch,
    Algorithm::Cure,
    Algorithm::Agglomerative(Linkage::Average),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn labels_in_range_and_centroids_finite(pts in window(), k in 1usize..5, seed in 0u64..1000, a in 0usize..6) {
        prop_assume!(k <= pts.len());
        let p = ClusterParams::new(ALGOS[a]);
        match fit(&pts, k, None, &p, seed) {
            Ok(c) => {
                prop_assert_eq!(c.labels.len(), pts.len());
                prop_assert!(c.labels.iter().all(|&l| l < k));
                prop_assert_eq!(c.centroids.len(), k);
                prop_assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
                prop_assert!(c.diagnostics.inertia.is_finite());
            }
            // Validated inputs (k <= n, enough distinct points) always give a result.
            Err(e) => prop_assert!(
                matches!(e, evtrack_cluster::ClusterError::TooFewDistinctPoints { .. }),
                "{}", e
            ),
        }
    }

    /// Warm starts anywhere (also far off the sensor, as after a lost object) never fail on the data:
    /// k finite centroids, empty ids exactly the ids without points.
    #[test]
    fn warm_starts_anywhere_give_a_result(
        pts in window(),
        warm in prop::collection::vec(((-3000.0..3000.0f64), (-3000.0..3000.0f64)), 1..5),
        a in prop::sample::select(vec![Algorithm::Gmm, Algorithm::KMeans, Algorithm::MiniBatchKMeans, Algorithm::Birch]),
    ) {
        let k = warm.len();
        prop_assume!(k <= pts.len());
        let warm: Vec<[f64; 2]> = warm.into_iter().map(|(x, y)| [x, y]).collect();
        let c = fit(&pts, k, Some(&warm), &ClusterParams::new(a), 0).map_err(|e| TestCaseError::fail(format!("{a:?}: {e}")))?;
        prop_assert_eq!(c.centroids.len(), k);
        prop_assert!(c.centroids.iter().all(|m| m[0].is_finite() && m[1].is_finite()));
        prop_assert!(c.diagnostics.inertia.is_finite());
        let empty: Vec<usize> = (0..k).filter(|j| !c.labels.contains(j)).collect();
        prop_assert_eq!(&c.diagnostics.empty_clusters, &empty);
    }

    #[test]
    fn kmeans_centroids_are_member_means_and_labels_nearest(pts in window(), k in 1usize..5, seed in 0u64..1000) {
        prop_assume!(k <= pts.len());
        let c = fit(&pts, k, None, &ClusterParams::new(Algorithm::KMeans), seed).unwrap();
        for j in 0..k {
            let mem: Vec<_> = pts.iter().zip(&c.labels).filter(|(_, l)| **l == j).map(|(p, _)| *p).collect();
            if mem.is_empty() { continue; }
            let mx = mem.iter().map(|p| p[0]).sum::<f64>() / mem.len() as f64;
            let my = mem.iter().map(|p| p[1]).sum::<f64>() / mem.len() as f64;
            prop_assert!((mx - c.centroids[j][0]).abs() < 1e-9 && (my - c.centroids[j][1]).abs() < 1e-9);
        }
        for (p, &l) in pts.iter().zip(&c.labels) {
            let d = |m: &[f64; 2]| (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2);
            let dl = d(&c.centroids[l]);
            prop_assert!(c.centroids.iter().all(|m| dl <= d(m) + 1e-9));
        }
    }

    #[test]
    fn warm_start_from_converged_centroids_is_a_fixed_point(pts in window(), k in 1usize..5, seed in 0u64..1000) {
        prop_assume!(k <= pts.len());
        let p = ClusterParams::new(Algorithm::KMeans);
        let c = fit(&pts, k, None, &p, seed).unwrap();
        let again = fit(&pts, k, Some(&c.centroids), &p, seed + 1).unwrap();
        prop_assert_eq!(&again.labels, &c.labels);
        for (a, b) in again.centroids.iter().zip(&c.centroids) {
            prop_assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
        }
        prop_assert!(!again.diagnostics.reordered);
    }

    #[test]
    fn warm_ids_follow_the_warm_centroids(pts in window(), seed in 0u64..1000, a in 0usize..6) {
        prop_assume!(pts.len() >= 2);
        let p = ClusterParams::new(ALGOS[a]);
        let Ok(c) = fit(&pts, 2, None, &p, seed) else { return Ok(()) };
        // Previous frame's centroids, given in swapped order: the ids must follow them.
        let warm = [c.centroids[1], c.centroids[0]];
        let Ok(w) = fit(&pts, 2, Some(&warm), &p, seed) else { return Ok(()) };
        let cost = |m: &[[f64; 2]]| {
            (0..2).map(|i| (warm[i][0] - m[i][0]).powi(2) + (warm[i][1] - m[i][1]).powi(2)).sum::<f64>()
        };
        let swapped = [w.centroids[1], w.centroids[0]];
        prop_assert!(cost(&w.centroids) <= cost(&swapped) + 1e-9);
    }
}

#[test]
fn select_k_finds_three_separated_blobs() {
    let mut pts = Vec::new();
    for (cx, cy) in [(50.0, 50.0), (250.0, 60.0), (150.0, 200.0)] {
        for i in 0..40 {
            pts.push([cx + (i % 8) as f64 * 1.5, cy + (i / 8) as f64 * 1.5]);
        }
    }
    for a in [Algorithm::KMeans, Algorithm::Birch, Algorithm::Cure, Algorithm::Gmm] {
        let s = select_k(&pts, 2..=6, &ClusterParams::new(a), 0).unwrap();
        assert_eq!(s.best_k, 3, "{a:?}: {:?}", s.scores);
        assert_eq!(s.scores.len(), 5);
        assert!(!s.sampled);
    }
}

#[test]
fn select_k_on_a_large_window_uses_a_sample() {
    let mut pts = Vec::new();
    for (cx, cy) in [(80.0, 120.0), (260.0, 120.0)] {
        for i in 0..1500 {
            pts.push([cx + (i % 40) as f64 * 0.7, cy + (i / 40) as f64 * 0.7]);
        }
    }
    let s = select_k(&pts, 2..=4, &ClusterParams::new(Algorithm::KMeans), 3).unwrap();
    assert!(s.sampled);
    assert_eq!(s.best_k, 2, "{:?}", s.scores);
    let exact = evtrack_cluster::silhouette_score(
        &pts,
        &fit(&pts, 2, None, &ClusterParams::new(Algorithm::KMeans), 3).unwrap().labels,
    )
    .unwrap();
    assert!((s.scores[0].silhouette - exact).abs() < 0.02, "sampled {} vs exact {exact}", s.scores[0].silhouette);
}
