//! The fast DBSCAN against a naive O(n^2) DBSCAN that follows scikit-learn's expansion order,
//! on many seeded random inputs, including integer lattices where many distances equal eps.

use evtrack_denoise::{Clustering, Keep, NOISE, PointKind, dbscan, dbscan_pixels};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// scikit-learn's `dbscan_inner`: scan points in index order; from each unlabelled core point,
/// expand a new cluster depth-first; a border point keeps the first cluster that reaches it.
fn naive<const D: usize>(pts: &[[f64; D]], eps: f64, min_pts: usize) -> Clustering {
    let n = pts.len();
    let dist = |a: &[f64; D], b: &[f64; D]| {
        let mut s = 0.0;
        for k in 0..D {
            s += (a[k] - b[k]) * (a[k] - b[k]);
        }
        s.sqrt()
    };
    let nb: Vec<Vec<usize>> = (0..n).map(|i| (0..n).filter(|&j| dist(&pts[i], &pts[j]) <= eps).collect()).collect();
    let core: Vec<bool> = nb.iter().map(|v| v.len() >= min_pts).collect();
    let mut labels = vec![NOISE; n];
    let mut next = 0u32;
    for start in 0..n {
        if labels[start] != NOISE || !core[start] {
            continue;
        }
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            if labels[i] != NOISE {
                continue;
            }
            labels[i] = next;
            if core[i] {
                stack.extend(nb[i].iter().copied().filter(|&j| labels[j] == NOISE));
            }
        }
        next += 1;
    }
    Clustering { labels, core, n_clusters: next as usize }
}

/// Also checks the weaker, order-free rules: a border point's cluster is one of its core
/// neighbours' clusters.
fn check<const D: usize>(pts: &[[f64; D]], eps: f64, min_pts: usize, what: &str) {
    let fast = dbscan(pts, eps, min_pts).unwrap();
    let slow = naive(pts, eps, min_pts);
    assert_eq!(fast.core, slow.core, "{what}: core flags");
    assert_eq!(fast.n_clusters, slow.n_clusters, "{what}: cluster count");
    assert_eq!(fast.labels, slow.labels, "{what}: labels");
    for i in 0..pts.len() {
        if fast.kind(i) == PointKind::Border {
            let l = fast.labels[i];
            assert!(
                (0..pts.len()).any(|j| {
                    let d: f64 = (0..D).map(|k| (pts[i][k] - pts[j][k]).powi(2)).sum::<f64>().sqrt();
                    fast.core[j] && fast.labels[j] == l && d <= eps
                }),
                "{what}: border point {i} joined a cluster none of whose core points reaches it"
            );
        }
    }
}

/// DBSCAN on pixels with a given eps and MinPts, keeping by `keep`.
fn fixed(eps: f64, min_pts: usize, keep: Keep) -> evtrack_denoise::DbscanParams {
    evtrack_denoise::DbscanParams {
        eps: evtrack_denoise::EpsRule::Fixed(eps),
        min_pts: evtrack_denoise::MinPts::Given(min_pts),
        space: evtrack_denoise::Space::Pixels,
        keep,
    }
}

/// The keep decisions alone ([`evtrack_denoise::ValidDbscanParams::keep_pixels`] and
/// `keep_neighbours`, which never form the clusters) against the naive clustering `want` of the
/// same pixels: with [`Keep::NoiseFree`] every pixel not labelled noise, with [`Keep::CoreOnly`]
/// the core ones; with and without the 12-NN hints (MinPts above 12 leaves the core test to
/// counting).
fn check_keep(px: &[[u16; 2]], eps: f64, min_pts: usize, want: &Clustering, what: &str) {
    let nb = evtrack_denoise::PixelNeighbours::new(px, 12.min(px.len()));
    for keep in [Keep::NoiseFree, Keep::CoreOnly] {
        let params = fixed(eps, min_pts, keep);
        let expected: Vec<bool> = match keep {
            Keep::NoiseFree => want.labels.iter().map(|&l| l != NOISE).collect(),
            Keep::CoreOnly => want.core.clone(),
        };
        let v = params.check().unwrap();
        assert_eq!(v.keep_pixels(px).unwrap().keep, expected, "{what}: keep_pixels, {keep:?}");
        assert_eq!(v.keep_neighbours(&nb).unwrap().keep, expected, "{what}: keep_neighbours, {keep:?}");
        assert_eq!(v.denoise_pixels(px).unwrap().keep, expected, "{what}: denoise_pixels, {keep:?}");
    }
}

/// The pipeline's paths against the naive clustering `want`: DBSCAN with the core test read off
/// the pixels' 12 nearest distances, and the keep decisions ([`check_keep`]).
fn check_hinted(px: &[[u16; 2]], eps: f64, min_pts: usize, want: &Clustering, what: &str) {
    let params = fixed(eps, min_pts, Keep::default());
    let nb = evtrack_denoise::PixelNeighbours::new(px, 12);
    let hinted = params.check().unwrap().denoise_neighbours(&nb).unwrap();
    assert_eq!(&hinted.clustering, want, "{what} with the k-NN hints");
    check_keep(px, eps, min_pts, want, what);
}

fn blobs<const D: usize>(rng: &mut ChaCha8Rng, n: usize, extent: f64) -> Vec<[f64; D]> {
    let centres: Vec<[f64; D]> =
        (0..rng.gen_range(1..5)).map(|_| std::array::from_fn(|_| rng.gen_range(0.0..extent))).collect();
    (0..n)
        .map(|_| {
            if rng.gen_bool(0.3) {
                std::array::from_fn(|_| rng.gen_range(0.0..extent))
            } else {
                let c = centres[rng.gen_range(0..centres.len())];
                std::array::from_fn(|k| c[k] + rng.gen_range(-1.0..1.0) * extent * 0.08)
            }
        })
        .collect()
}

#[test]
fn matches_naive_on_random_real_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for case in 0..150 {
        let n = rng.gen_range(1..400);
        let min_pts = rng.gen_range(1..12);
        let eps = rng.gen_range(0.5..8.0);
        let pts: Vec<[f64; 2]> = blobs(&mut rng, n, 100.0);
        check(&pts, eps, min_pts, &format!("2-D case {case}"));
        let pts: Vec<[f64; 3]> = blobs(&mut rng, n, 60.0);
        check(&pts, eps, min_pts, &format!("3-D case {case}"));
    }
}

#[test]
fn matches_naive_on_integer_lattices_with_ties_at_eps() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for case in 0..200 {
        let w = rng.gen_range(5..60u16);
        let h = rng.gen_range(5..40u16);
        let density = rng.gen_range(0.05..0.7);
        let mut px = Vec::new();
        for y in 0..h {
            for x in 0..w {
                if rng.gen_bool(density) {
                    px.push([x, y]);
                }
            }
        }
        // eps exactly the distance of some integer offset: many pairs at exactly eps
        let d2 = [1u32, 2, 4, 5, 8, 9, 10, 13, 16, 25, 50, 65][rng.gen_range(0..12)];
        let eps = if rng.gen_bool(0.5) { (d2 as f64).sqrt() } else { rng.gen_range(1..5) as f64 };
        let min_pts = rng.gen_range(1..14);
        let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        check(&pts, eps, min_pts, &format!("lattice case {case} (eps {eps}, min_pts {min_pts})"));
        assert_eq!(dbscan_pixels(&px, eps, min_pts).unwrap(), dbscan(&pts, eps, min_pts).unwrap());
        assert_eq!(dbscan_pixels(&px, eps, min_pts).unwrap(), naive(&pts, eps, min_pts), "lattice path, case {case}");
        // shuffled order: still identical to the naive one in that order, on both paths
        let mut shuffled = px.clone();
        for i in (1..shuffled.len()).rev() {
            shuffled.swap(i, rng.gen_range(0..=i));
        }
        let spts: Vec<[f64; 2]> = shuffled.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        check(&spts, eps, min_pts, &format!("shuffled lattice case {case}"));
        let want = naive(&spts, eps, min_pts);
        assert_eq!(dbscan_pixels(&shuffled, eps, min_pts).unwrap(), want, "shuffled lattice path, case {case}");
        check_keep(&shuffled, eps, min_pts, &want, &format!("shuffled lattice case {case}"));
    }
}

/// Wide, dense windows: runs of adjacent core pixels longer than a 64-column word, joined as a
/// whole to the rows above (spans read across several words), next to sparse pixels.
#[test]
fn matches_naive_on_wide_dense_runs() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for case in 0..12 {
        let w = rng.gen_range(70..220u16);
        let h = rng.gen_range(6..20u16);
        let mut px = Vec::new();
        for y in 0..h {
            // a dense band in the middle rows, sparse elsewhere, with gaps of 1 to 3 pixels
            let dense = y > 1 && y + 2 < h;
            for x in 0..w {
                let p = if dense { if x % 97 < 3 { 0.0 } else { 0.95 } } else { 0.08 };
                if rng.gen_bool(p) {
                    px.push([x, y]);
                }
            }
        }
        let eps = [1.0, 1.5, 2.0, 3.0, 5.0f64.sqrt() * 2.0, 6.5][case % 6];
        let min_pts = [3, 10, 12][case % 3];
        let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        let want = naive(&pts, eps, min_pts);
        assert_eq!(
            dbscan_pixels(&px, eps, min_pts).unwrap(),
            want,
            "wide case {case} (w {w}, eps {eps}, min_pts {min_pts})"
        );
        check_hinted(&px, eps, min_pts, &want, &format!("wide case {case}"));
    }
}

#[test]
fn matches_naive_with_duplicates_and_degenerate_eps() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for case in 0..60 {
        let n = rng.gen_range(1..200);
        let pts: Vec<[f64; 2]> = (0..n).map(|_| [rng.gen_range(0..8) as f64, rng.gen_range(0..8) as f64]).collect();
        let px: Vec<[u16; 2]> = pts.iter().map(|p| [p[0] as u16, p[1] as u16]).collect();
        for eps in [0.0, 1.0, 2f64.sqrt(), 3.0] {
            let min_pts = rng.gen_range(1..6);
            let what = format!("duplicates case {case} eps {eps}");
            check(&pts, eps, min_pts, &what);
            if eps > 0.0 {
                // (the lattice path declines duplicates: the decisions come from the clustering)
                check_keep(&px, eps, min_pts, &naive(&pts, eps, min_pts), &what);
            }
        }
    }
}

/// Sparse noise around dense blobs with a large eps (the time windows' 8-12 px): most non-core
/// pixels lie some pixels beyond every core pixel's reach, many just within or just beyond it,
/// across the cells in which the border search counts the core pixels near a pixel.
#[test]
fn matches_naive_on_sparse_noise_around_blobs_with_large_eps() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..10 {
        let (w, h) = (rng.gen_range(60..160u16), rng.gen_range(40..120u16));
        let mut seen = std::collections::HashSet::new();
        let mut px = Vec::new();
        let mut add = |p: [u16; 2], px: &mut Vec<[u16; 2]>| {
            if seen.insert(p) {
                px.push(p);
            }
        };
        for _ in 0..rng.gen_range(1..4) {
            let (cx, cy, r) = (rng.gen_range(0..w), rng.gen_range(0..h), rng.gen_range(2..7u16));
            for y in cy.saturating_sub(r)..(cy + r).min(h) {
                for x in cx.saturating_sub(r)..(cx + r).min(w) {
                    if rng.gen_bool(0.8) {
                        add([x, y], &mut px);
                    }
                }
            }
        }
        let noise = w as usize * h as usize / rng.gen_range(60..200);
        for _ in 0..noise {
            add([rng.gen_range(0..w), rng.gen_range(0..h)], &mut px);
        }
        let eps = [8.0, 9.5, 11.0, 12.0f64.sqrt() * 3.0, 12.5][case % 5];
        let min_pts = [10, 12][case % 2];
        let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        let want = naive(&pts, eps, min_pts);
        let what = format!("sparse case {case} ({w} x {h}, {} pixels, eps {eps}, min_pts {min_pts})", px.len());
        assert!(want.labels.contains(&NOISE), "{what}: some noise");
        assert_eq!(dbscan_pixels(&px, eps, min_pts).unwrap(), want, "{what}");
        check_hinted(&px, eps, min_pts, &want, &what);
    }
}
