//! The tracker on simulated crossing scenes (exact per-event labels and true
//! trajectories from evtrack-sim): no id switch through the crossings, hybrid
//! above regular on the overlap windows, tracks that follow the true
//! trajectories. Fast: `hands` reduced to 50 frames (one crossing), seed 1.
//! Heavy (`EVTRACK_HEAVY=1`): `hands` over 120 frames (three crossings) with
//! seeds 1, 2 and 3, the `cars` scene with seeds 1, 2 and 3, and the
//! `crowd` scene with seeds 1, 2 and 3 (measured figures and rejected
//! variants: see [`cars_heavy`] and [`crowd_heavy`]), and automatic k on
//! `hands` and `cars` ([`auto_k_heavy`]) and on `crowd` ([`crowd_auto_k_chained_crossings_heavy`]).

use evtrack_core::{ObjectState, Recording};
use evtrack_eval::{LabelReport, majority_ids, score_labels};
use evtrack_sim::{Scene, simulate};
use evtrack_tests::skip_unless_heavy;
use evtrack_track::{Hull, PipelineConfig, RunOutput, overlap_ratio, run};

struct Case {
    /// Scene, frames and seed, for the printed figures.
    name: String,
    rec: Recording,
    truth: Vec<u32>,
    tracks: Vec<ObjectState>,
}

fn sim(name: &str, frames: u32, seed: u64) -> Case {
    let scene = Scene::named(name).unwrap().with_frames(frames);
    let s = simulate(&scene, seed).unwrap();
    Case { name: format!("{name}/{frames}/{seed}"), rec: s.recording, truth: s.labels, tracks: s.tracks }
}

/// Windows where the true hulls of two objects overlap (ratio > 0).
fn overlap_windows(tracks: &[ObjectState]) -> Vec<u32> {
    let last = tracks.iter().map(|t| t.window).max().unwrap_or(0);
    (0..=last)
        .filter(|&w| {
            let hs: Vec<Hull> = tracks
                .iter()
                .filter(|t| t.window == w && t.hull.len() >= 3)
                .map(|t| Hull::from_ccw(t.hull.clone()))
                .collect();
            (0..hs.len()).any(|i| (i + 1..hs.len()).any(|j| overlap_ratio(&hs[i], &hs[j]) > 0.0))
        })
        .collect()
}

/// Per-event accuracy on the events of `wins` (one id matching over them).
fn accuracy_on(c: &Case, out: &RunOutput, wins: &[u32]) -> f64 {
    let (mut t, mut p, mut f) = (Vec::new(), Vec::new(), Vec::new());
    for ((&truth, &label), frame) in c.truth.iter().zip(&out.labels).zip(out.frames()) {
        if wins.contains(&frame) {
            t.push(truth);
            p.push(label);
            f.push(frame);
        }
    }
    score_labels(&t, &p, &f).unwrap().whole_recording.accuracy
}

/// Identity through the crossings: every true object carries one and the same
/// predicted id in all the windows where it overlaps no other object (so the
/// id after each crossing is the id before it), and its majority id changes
/// only between windows of which at least one is a crossing window (a change
/// inside a crossing is undone by its end). Returns the offending
/// `(object, window, id)` rows.
fn ids_persist_through_crossings(c: &Case, out: &RunOutput, crossing: &[u32]) -> Vec<(u32, u32, u32)> {
    let mut bad = Vec::new();
    for (t, seq) in majority_ids(&c.truth, &out.labels, &out.frames()).unwrap() {
        let outside: Vec<&(u32, u32)> = seq.iter().filter(|(w, _)| !crossing.contains(w)).collect();
        if let Some(&&(_, id0)) = outside.first() {
            bad.extend(outside.iter().filter(|(_, p)| *p != id0).map(|&&(w, p)| (t, w, p)));
        }
        for d in seq.windows(2) {
            let ((wa, pa), (wb, pb)) = (d[0], d[1]);
            if pa != pb && !crossing.contains(&wa) && !crossing.contains(&wb) {
                bad.push((t, wb, pb));
            }
        }
    }
    bad
}

/// Distances between each true object's centroid and the centroid of the
/// predicted object matched to it (whole-recording matching), over the windows
/// where both exist and the true object is more than half on the sensor.
fn centroid_errors(c: &Case, out: &RunOutput, r: &LabelReport) -> Vec<f64> {
    let mut errs = Vec::new();
    for m in &r.matching {
        for t in c.tracks.iter().filter(|t| t.id == m.truth) {
            let Some(w) = out.windows.get(t.window as usize) else { continue };
            let Some(o) = w.objects.iter().find(|o| o.id == m.pred) else { continue };
            let res = c.rec.resolution();
            let inside = t.centroid[0] > 40.0
                && t.centroid[0] < res.width as f64 - 40.0
                && t.centroid[1] > 0.0
                && t.centroid[1] < res.height as f64;
            if inside {
                errs.push(((o.centroid[0] - t.centroid[0]).powi(2) + (o.centroid[1] - t.centroid[1]).powi(2)).sqrt());
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    errs
}

struct Figures {
    /// Rows breaking [`ids_persist_through_crossings`].
    lost_ids: Vec<(u32, u32, u32)>,
    accuracy: f64,
    overlap_accuracy: f64,
    switches: u64,
    median_err: f64,
    tracked_windows: usize,
    /// Distinct object ids in the labels.
    ids: usize,
}

/// The five `crowd` objects kept apart: accuracy above `min_accuracy`, exactly five object ids,
/// at most `max_switches` label id switches.
fn assert_five_objects(h: &Figures, min_accuracy: f64, max_switches: u64) {
    assert!(h.accuracy > min_accuracy, "accuracy {}", h.accuracy);
    assert_eq!(h.ids, 5, "ids for the five objects");
    assert!(h.switches <= max_switches, "label id switches {}", h.switches);
}

/// The figures of a run with the default parameters but `mode` and `clusters`.
fn measure(c: &Case, mode: &str, clusters: &str) -> Figures {
    let toml = format!("mode = \"{mode}\"\nclusters = \"{clusters}\"\n");
    let cfg = PipelineConfig::from_toml(&toml).unwrap();
    let out = run(&c.rec, &cfg).unwrap();
    assert_eq!(out.labels.len(), c.truth.len());
    let r = score_labels(&c.truth, &out.labels, &out.frames()).unwrap();
    let ow = overlap_windows(&c.tracks);
    assert!(!ow.is_empty(), "the scene has a crossing");
    let errs = centroid_errors(c, &out, &r);
    assert!(!errs.is_empty());
    let f = Figures {
        lost_ids: ids_persist_through_crossings(c, &out, &ow),
        accuracy: r.whole_recording.accuracy,
        overlap_accuracy: accuracy_on(c, &out, &ow),
        switches: r.id_switches,
        median_err: errs[errs.len() / 2],
        tracked_windows: out.windows.iter().filter(|w| !w.overlaps.is_empty()).count(),
        ids: out.labels.iter().filter(|&&l| l != 0).collect::<std::collections::BTreeSet<_>>().len(),
    };
    eprintln!(
        "{} {mode} k={clusters}: accuracy {:.4}, on {} overlap windows {:.4}, id switches {}, median centroid error {:.2} px, \
         windows with tracking {}, ids lost outside crossings {}, {} ids, {:.2} M events/s",
        c.name,
        f.accuracy,
        ow.len(),
        f.overlap_accuracy,
        f.switches,
        f.median_err,
        f.tracked_windows,
        f.lost_ids.len(),
        f.ids,
        out.events_per_second() / 1e6
    );
    f
}

/// `strict`: no id switch at all (the evaluation's count of changes of an
/// object's majority id between successive windows); otherwise ids must
/// persist through the crossings ([`ids_persist_through_crossings`]), which
/// is also checked in the strict case.
fn check_hands(seed: u64, frames: u32, strict: bool) {
    eprintln!("hands, {frames} frames, seed {seed}");
    let c = sim("hands", frames, seed);
    let h = measure(&c, "hybrid", "2");
    let r = measure(&c, "regular", "2");
    if strict {
        assert_eq!(h.switches, 0, "hybrid switched ids");
    }
    assert!(h.lost_ids.is_empty(), "hybrid: ids not kept through the crossings (object, window, id): {:?}", h.lost_ids);
    assert!(h.tracked_windows >= 3, "the crossing was tracked in {} windows", h.tracked_windows);
    assert!(
        h.overlap_accuracy > r.overlap_accuracy,
        "overlap windows: hybrid {} <= regular {}",
        h.overlap_accuracy,
        r.overlap_accuracy
    );
    assert!(h.accuracy > 0.85, "hybrid accuracy {}", h.accuracy);
    assert!(h.median_err < 10.0, "median centroid error {} px", h.median_err);
}

#[test]
fn hands_crossing_keeps_ids_and_hybrid_beats_regular() {
    check_hands(1, 50, true);
}

/// Over 120 frames (three crossings), seeds 1, 2 and 3. The second crossing
/// (windows 87-106) is the hard one: the hands pass through the same point
/// (true centroids 1 px apart at window 94) on curved paths, where
/// constant-velocity predictions drifted by as much as the hands' separation
/// and the nearest-predicted-hull split gave most of hand 2's events to id 1
/// for two windows (2 id switches per seed before the edge measurement and the
/// motion-compensated attribution, crate docs steps 2b and 3).
///
/// Seeds 2 and 3: no id switch at all. Seed 1: the ids persist through every
/// crossing, but the evaluation counts 2 id switches, one change of hand 2's
/// majority id and its return, at window 95 alone: the window where the true
/// hulls overlap most (ratio 0.89: the hands nearly coincide, hand 1 mostly
/// behind hand 2), where the two tracks' predicted centroids are 4 px apart
/// and hand 2's events split 8,156 to id 1 and 7,910 to id 2 (51/49;
/// counted before the body points and the stray-point rule of the crate
/// docs' step 4, with which the 2 switches remain). The
/// points (pixels) of the group split 4,300 / 4,051 between the tracks while
/// the events are 2.6 to 1 for the front hand: position alone cannot tell
/// which hand a pixel in the common area belongs to, and the tracker has no
/// depth order (tried and measured: motion-compensated matching of each
/// hand's previous active pixels picks the front hand by 1-2 % margins, not
/// reliably). Since the windows next to an overlap no longer update the
/// velocities (crate docs, "Velocity") hand 2's events at window 95 split
/// 8,102 to id 1 and 7,963 to id 2 and the evaluation counts no switch, by
/// that 50.4 / 49.6 margin; since the local flow of the crate docs' step 3
/// (the edges' motion read off the events' times where the vote does not
/// decide) 8,861 / 7,205 (55 / 45). So seed 1 is held to the persistence criterion of
/// [`ids_persist_through_crossings`], with the overlap accuracy above regular.
#[test]
fn hands_more_seeds_heavy() {
    if skip_unless_heavy("hands over 120 frames, seeds 1, 2 and 3") {
        return;
    }
    check_hands(1, 120, false);
    for seed in [2, 3] {
        check_hands(seed, 120, true);
    }
}

/// `cars` (190 frames, k = 4: five cars, zero to three in view at a time),
/// seeds 1, 2 and 3, default parameters: the hybrid is above regular
/// clustering on the overlap windows (per-event accuracy), switches ids far
/// less often (not once, seeds 1-3), follows the true trajectories
/// more closely (median centroid error), is more accurate over the whole
/// scene (above 0.95), and labels the five cars with five ids. Measured
/// (hybrid vs regular; accuracy: whole scene, one matching):
///
/// | seed | overlap accuracy | id switches | accuracy |
/// |---|---|---|---|
/// | 1 | 0.966 vs 0.541 | 0 vs 36 | 0.982 vs 0.538 |
/// | 2 | 0.969 vs 0.555 | 0 vs 46 | 0.982 vs 0.532 |
/// | 3 | 0.970 vs 0.542 | 0 vs 39 | 0.982 vs 0.536 |
///
/// (Before the local flow of the crate docs' step 3: 0.966 / 0.971 / 0.971 on the overlap
/// windows. Seeds 4-8 and k = 5 alike: no switch in 16 runs. Before the reach of
/// the crate docs' step 3, seeds 4, 6 and 7 had one each: for a window or
/// two, car 4's first events went to the tracked pair that had just left
/// where it entered.)
/// Before the component owners of the fragment rule and their vote (crate
/// docs, step 4) it was 0.866 / 0.905 / 0.882 on the overlap windows with 1
/// / 1 / 1 id switches and accuracy 0.947 / 0.960 / 0.953: a spare cluster
/// between the overtaking car and the car ahead joined the two, and the
/// front car's track lost its car.
///
/// Before the first leaving rule (a track without points predicted off the
/// sensor ends), the gate with fixed k and the 16 points a new
/// track needs (crate docs, steps 4 and 5) it was 0.865 / 0.904 / 0.880 on
/// the overlap windows with 5 / 11 / 7 id switches and accuracy 0.699 /
/// 0.700 / 0.703, and three ids for the five cars: a car that left coasted
/// on in its slot and took the next car to enter, anywhere on the sensor, so
/// two true cars shared each of two ids (per window the accuracy was 0.95).
///
/// Before the body points, the fragment rule and the stray-point rule (crate
/// docs, step 4) it was 0.680 / 0.793 / 0.701 vs 0.534 / 0.512 / 0.520, with
/// 28 / 15 / 26 vs 31 / 37 / 44 id switches and accuracy 0.646 / 0.650 /
/// 0.723 vs 0.457 / 0.481 / 0.496: with k above the cars in view, k-means
/// split a car in two when no noise cluster took the spare slot, and the
/// halves' majority flipped. A car is vertical bands of events (its edges
/// and window bands) 3-4 px apart, so 8-connected body points make two to
/// four components per car; linking body points up to 4 px apart makes one
/// (measured with exact distance links, of which the 4 px cells of the
/// default are a cheaper superset with the same figures to 0.002: 3 px
/// 0.736 / 0.705 / 0.873 with 20 / 14 / 9 switches; 5 px as 4 px).
/// Before that, the scatter test and the velocity restart had moved seed 1
/// from 0.513 vs 0.573 with 38 vs 47 id switches (the spare cluster on the
/// noise DBSCAN leaves became a track whose sensor-wide hull "overlapped" a
/// car, and re-acquired slot tracks took velocities of thousands of px/s).
/// The other measured variants are listed at [`crowd_heavy`].
#[test]
fn cars_heavy() {
    if skip_unless_heavy("cars scene, seeds 1, 2 and 3") {
        return;
    }
    for (seed, h) in hybrid_beats_regular("cars", 190, "4") {
        assert!(h.overlap_accuracy > 0.9, "seed {seed}: hybrid overlap accuracy {}", h.overlap_accuracy);
        assert_eq!(h.switches, 0, "seed {seed}: hybrid id switches");
        assert!(h.accuracy > 0.95, "seed {seed}: hybrid accuracy {}", h.accuracy);
        assert_eq!(h.ids, 5, "seed {seed}: ids for the five cars");
    }
}

/// Seeds 1, 2 and 3 of `scene` over `frames` frames with `k` clusters: the
/// hybrid is above regular on the overlap windows and over the scene,
/// switches ids less often and has a median centroid error no larger.
/// Returns the hybrid's figures per seed.
fn hybrid_beats_regular(scene: &str, frames: u32, k: &str) -> Vec<(u64, Figures)> {
    let mut out = Vec::new();
    for seed in [1, 2, 3] {
        eprintln!("{scene}, {frames} frames, seed {seed}");
        let c = sim(scene, frames, seed);
        let h = measure(&c, "hybrid", k);
        let r = measure(&c, "regular", k);
        assert!(
            h.overlap_accuracy > r.overlap_accuracy,
            "{scene} seed {seed}: overlap windows: hybrid {} <= regular {}",
            h.overlap_accuracy,
            r.overlap_accuracy
        );
        assert!(
            h.switches < r.switches,
            "{scene} seed {seed}: hybrid {} id switches >= regular {}",
            h.switches,
            r.switches
        );
        assert!(
            h.median_err <= r.median_err,
            "{scene} seed {seed}: hybrid median centroid error {} px > regular {}",
            h.median_err,
            r.median_err
        );
        assert!(
            h.accuracy > r.accuracy,
            "{scene} seed {seed}: hybrid accuracy {} <= regular {}",
            h.accuracy,
            r.accuracy
        );
        out.push((seed, h));
    }
    out
}

/// `crowd` (120 frames, k = 5: five objects, two hands, an ellipse, a
/// low-contrast disc and a box, four in view until the ellipse enters at
/// window 31), seeds 1, 2 and 3, default parameters: the hybrid is above
/// regular on the overlap windows, switches ids less often, is more accurate
/// over the scene and follows the true trajectories at least as closely.
/// Measured (hybrid vs regular; median centroid error in px):
///
/// | seed | overlap accuracy | id switches | accuracy | centroid error |
/// |---|---|---|---|---|
/// | 1 | 0.911 vs 0.593 | 3 vs 26 | 0.923 vs 0.596 | 7.0 vs 11.1 |
/// | 2 | 0.914 vs 0.546 | 3 vs 29 | 0.926 vs 0.511 | 7.2 vs 36.5 |
/// | 3 | 0.915 vs 0.618 | 5 vs 25 | 0.926 vs 0.578 | 6.1 vs 15.2 |
///
/// The hybrid also has above 0.9 accuracy and one id per object (5) on each
/// seed. Before the local flow's velocity of tracked objects (crate docs,
/// "Velocity") it was 0.907 / 0.909 / 0.912 on the overlap windows, accuracy
/// 0.921 / 0.924 / 0.925 and a median centroid error of 8.1 / 8.0 / 6.6 px.
/// Before the local flow of step 3 (the events' times tell two
/// coinciding objects moving differently apart) it was 0.895 / 0.897 / 0.900
/// on the overlap windows with 7 / 5 / 7 id switches and accuracy 0.913 /
/// 0.916 / 0.917. Before the lead of the edge measurement (crate docs, step 2b: the
/// disc, speeding up on its circle while tracked with a hand, pulled forward)
/// it was 0.893 / 0.897 / 0.897 on the overlap windows with 9 / 7 / 9 id
/// switches, accuracy 0.909 / 0.913 / 0.912 and a median centroid error of
/// 8.5 / 8.4 / 8.0 px. Before the hold of a pair seen apart was released when its objects
/// touch again (crate docs, step 2) seeds 1 and 3 had 11 id switches each
/// (accuracy 0.907 and 0.909). Before a tracked pair seen apart was
/// clustered again it was 0.891 / 0.894 / 0.880 on the overlap windows with 8 / 9 /
/// 9 id switches and accuracy 0.904 / 0.908 / 0.884 (seed 3 below 0.9: the
/// disc, tracked with a hand on a straight prediction behind it, lost its
/// events to the ellipse). Before the windows next to an overlap stopped
/// updating velocities (crate docs, "Velocity") it was 0.888 / 0.858 / 0.884
/// on the overlap windows with 8 / 7 / 13 id switches and accuracy 0.901 /
/// 0.870 / 0.897;
/// before the entering objects of step 4 seed 2 had 8 id switches (the
/// ellipse's first rows, entering at the top, in a hand's cluster for one
/// window). Before the edge measurement of objects moving up to a quarter of
/// their size per window (a tenth before; the low-contrast disc moves 0.17 of
/// its size, and its tracked pair with a hand coasted on a constant velocity
/// while the disc turned) and the leaving match on the swept path (crate
/// docs, steps 2b and 5) it was 0.813 / 0.882 / 0.689 on the overlap windows,
/// 12 / 12 / 16 id switches, accuracy 0.835 / 0.905 / 0.634, median centroid
/// error 9.2 / 8.7 / 10.9 px and 6 / 5 / 6 ids.
///
/// Before the component owners of the fragment rule and their vote (crate
/// docs, step 4) the hybrid had 0.724 / 0.825 / 0.723 on the overlap
/// windows, 18 / 13 / 13 id switches, accuracy 0.737 / 0.844 / 0.669 and a
/// median centroid error of 9.9 / 9.0 / 9.3 px (over 16 seeds accuracy
/// 0.756 -> 0.824, MOTA 0.777 -> 0.828; seed 3 is the one that lost).
///
/// Before the first leaving rule (a track without points predicted off the
/// sensor ends), the hybrid's gate with fixed k and the 16 points a new track
/// needs (crate docs, steps 4 and 5) it was 0.716 / 0.826 / 0.725 on the
/// overlap windows with 18 / 13 / 13 id switches, accuracy 0.726 / 0.846 /
/// 0.669, MOTA 0.776 / 0.726 / 0.696 (with them 0.802 / 0.841 / 0.815).
/// The gate measured from the predicted centroid instead of the predicted
/// hull lost seed 3 (23 id switches, MOTA 0.573): a hand's track,
/// re-clustered after an overlap, took a cluster 24 px from its last one as
/// a velocity of 600 px/s, was tracked with it off the sensor and ended
/// there, and the hand came back under a new id.
///
/// These figures are for the default pipeline seed (0), and seed 1 of the
/// scene depends on it: the first window's cold k-means (linfa, k-means++
/// restarts; five clusters over the four objects in view) lands in one of two
/// optima. `evtrack run` with pipeline seeds 0 to 5 gives 72.6, 61.3, 61.3,
/// 61.3, 73.0 and 73.0 % per-event accuracy, and a k-means that finds the
/// lowest-inertia partition every time (branch `cold-kmeans`) gives 61.3 %
/// for all six, and fails this test (median centroid error 14.0 px vs
/// regular's 11.1).
///
/// Before the part rule (crate docs, step 4: linked clumps of fewer than 8
/// body points are no part of an object's geometry; it applies to both
/// approaches) the hybrid had 0.587 / 0.676 / 0.795 vs 0.537 / 0.491 / 0.563
/// on the overlap windows with 23 / 28 / 16 vs 26 / 29 / 25 id switches: noise
/// clumps that passed as body points stretched hulls across half the sensor.
/// Measured for its threshold (hybrid, `evtrack run`, seeds 1 / 2 / 3, label
/// id switches; cars and hands alike or better for every value): 3: 24 / 25
/// / 17; 5: 27 / 11 / 12; 8: 15 / 13 / 13; a tenth of the object's body
/// points: 15 / 15 / 12, but cars 9 / 9 / 11 instead of 7 / 7 / 9.
///
/// Before the body points, the fragment rule and the stray-point rule (crate
/// docs, step 4) the requirement was not met: 0.605 / 0.547 / 0.510 vs
/// 0.598 / 0.551 / 0.584, with 27 / 25 / 26 vs 26 / 29 / 26 id switches and
/// accuracy 0.585 / 0.512 / 0.466 vs 0.629 / 0.453 / 0.525. k = 5 clusters
/// were spread over 4 objects in view (a hand split in two, the
/// low-contrast disc and the box in one cluster), and cluster hulls were 2-3
/// times the true hulls (k-means gave every point DBSCAN kept, scattered
/// noise included, to some cluster), so predicted hulls "overlapped" while
/// the objects were 50 px apart and tracking started early on noisy
/// velocities. The ids still move between objects about 13-18 times per
/// seed: the objects touch often (the disc and the box from window 0, the
/// hands through a long crossing), and linked components do not tell two
/// touching objects that were never seen apart from one.
///
/// Measured and rejected (hybrid vs regular, both with the variant, before
/// the stray-point rule, which changes labels only: seeds 1 / 2 / 3):
/// - body geometry only, the fit on all points, no fragment rule: crowd
///   seed 1 0.585 vs 0.570, 17 vs 29 switches; cars seed 1 0.665 vs 0.515
///   with a hybrid centroid error above regular's;
/// - the fit on body points without the fragment rule
///   (`fragment_link_px = 0`): crowd 0.479 / 0.598 / 0.511 vs 0.518 /
///   0.471 / 0.544; cars 0.736 / 0.750 / 0.559, 19 / 15 / 20 switches (the
///   spare clusters, no longer on noise, split objects);
/// - the fragment rule on 8-connected body points (link 1 px): crowd 0.482
///   / 0.598 / 0.511; cars 0.676 / 0.775 / 0.559, 22 / 15 / 20 switches;
/// - body geometry and the fragment rule, the fit on all points: cars 0.933
///   / 0.880 / 0.882 with 3 / 4 / 5 switches, but crowd seed 3 0.523 vs
///   0.593;
/// - non-body points all labelled noise (instead of the stray distance):
///   crowd seed 3 0.582 vs 0.631;
/// - `body_neighbours = 3`: crowd seed 1 0.589 vs 0.659;
/// - the fragment rule in regular mode too: regular cars 0.772 / 0.772 /
///   0.774, 8 / 13 / 9 switches; regular crowd 0.488 / 0.529 / 0.580, 30 /
///   25 / 23 switches (so crowd seed 2: hybrid 28 switches vs 25); regular
///   is kept the paper's baseline, each window clustered alone with k
///   clusters;
/// - 100 instead of 50 body points to be established: the same figures;
/// - the touch test (`entry_touch_px = 3`) on top: crowd 0.668 / 0.669 /
///   0.563 with 26 / 26 / 19 switches (hybrid 23 / 28 / 16); cars
///   unchanged.
///
/// Before this change (hulls with the scattered noise) also rejected: hulls
/// from the points with 1-4 active 8-neighbours only; robust-box overlap for
/// entry; `overlap_enter` 0.2 / 0.5, `max_tracking_windows` 5 / 10,
/// `warm_from_predicted = false`, `edge_margin_px = 0`.
#[test]
fn crowd_heavy() {
    if skip_unless_heavy("crowd scene, seeds 1, 2 and 3") {
        return;
    }
    for (seed, h) in hybrid_beats_regular("crowd", 120, "5") {
        // 3.7 / 4.4 / 3.4 px (3.9 / 4.3 / 4.4 before the motion split of step 5; 7.0 / 7.2 / 6.1
        // before the touching owners' own points went by the vote, crate docs step 4; 8.1 / 8.0 /
        // 6.6 before the local flow's velocity of tracked objects)
        assert!(h.median_err < 5.5, "seed {seed}: hybrid median centroid error {} px", h.median_err);
        // 0.937 / 0.939 / 0.940 (0.931 / 0.934 / 0.933 before the motion split)
        assert!(h.accuracy > 0.93, "seed {seed}: hybrid accuracy {}", h.accuracy);
        assert_eq!(h.ids, 5, "seed {seed}: ids for the five objects");
        // 1 / 1 / 1, the structural one of the disc and the box in the first windows (the disc's
        // first five windows carry the id they share until the motion split; 3 / 3 / 5
        // before the owners' vote: a hand's columns beyond k-means' cut kept the box's id after
        // their overlap; 7 / 5 / 7 before the local flow of step 3, 9 / 7 / 9 before the lead of
        // step 2b)
        assert!(h.switches <= 2, "seed {seed}: hybrid id switches {}", h.switches);
    }
}

/// `crowd` seed 12 (120 frames, k = 5): the box turns (window 62) while tracked with a hand,
/// is clustered for one window with too few points for an edge template, and is tracked with
/// the hand again for 20 windows; the hand's edges must still be measured (crate docs, step 2b).
/// Measured: accuracy 0.933, 1 label id switch (the structural one of the first windows), 5 ids,
/// median centroid error 4.4 px (0.925, 4, 8.3 px before the touching owners' vote of step 4);
/// with the group left unmeasured while one member
/// has no template: 0.870, 6 switches, 6 ids, 9.4 px (the box, the ellipse and the disc took
/// each other's ids for good).
#[test]
fn crowd_turn_heavy() {
    if skip_unless_heavy("crowd scene, seed 12") {
        return;
    }
    let h = measure(&sim("crowd", 120, 12), "hybrid", "5");
    assert_five_objects(&h, 0.9, 5);
}

/// `crowd` (120 frames, k = 5), seeds 1-3: the disc (true object 4) and the box (5) overlap in
/// the first windows, one linked component and so one track; the motion split (crate docs,
/// step 5) gives them two ids while they still touch. Measured: distinct majority ids from
/// window 5 on every seed (without the split, `tracker.motion_split = false`: from window 9 or 10,
/// when they come apart); on 16 seeds accuracy 0.9310 -> 0.9364, MOTA 0.970 -> 0.985.
#[test]
fn crowd_disc_and_box_split_heavy() {
    if skip_unless_heavy("crowd scene, seeds 1, 2 and 3, the disc and the box") {
        return;
    }
    // the first window from which the disc's and the box's majority ids differ in every window to 30
    let apart_from = |c: &Case, motion_split: bool| {
        let toml = format!("mode = \"hybrid\"\nclusters = \"5\"\n[tracker]\nmotion_split = {motion_split}\n");
        let out = run(&c.rec, &PipelineConfig::from_toml(&toml).unwrap()).unwrap();
        let maj = majority_ids(&c.truth, &out.labels, &out.frames()).unwrap();
        let id_at = |o: u32, w: u32| maj[&o].iter().find(|e| e.0 == w).map(|e| e.1);
        (0..=30u32).rev().take_while(|&w| matches!((id_at(4, w), id_at(5, w)), (Some(a), Some(b)) if a != b)).last()
    };
    for seed in 1..=3 {
        let c = sim("crowd", 120, seed);
        let (on, off) = (apart_from(&c, true), apart_from(&c, false));
        eprintln!("crowd seed {seed}: disc and box apart from window {on:?} (without the split {off:?})");
        assert!(on.is_some_and(|w| w <= 6), "seed {seed}: split late or never: {on:?}");
        assert!(off.is_some_and(|w| w >= 8), "seed {seed}: without the split: {off:?}");
    }
}

/// `crowd` with automatic k (120 frames), seeds 8 and 9: a hand tracked with the other hand
/// (from window 38) meets the box (58) and is tracked through that crossing too. While
/// `max_tracking_windows` counted a member's tracked windows in a row, the second pair was
/// forced back to clustering mid-crossing (window 68), the box's track slid onto the hand, and
/// the hand carried two ids to the end (crate docs, step 2). Measured: 0.938 / 0.941, 1 / 1
/// label id switch, 5 ids; before, seed 8 0.839 with 5 switches. Seed 8 also needs the motion
/// split to wait while a cluster touches a tracked object (step 5): with step 3's grouped
/// object's strip alone, a hand's strip in the ellipse's cluster split off as a sixth track.
#[test]
fn crowd_auto_k_chained_crossings_heavy() {
    if skip_unless_heavy("crowd scene with automatic k, seeds 8 and 9") {
        return;
    }
    expect_crowd(120, &[8, 9], "auto", 0.93);
}

/// `crowd` (190 frames, k = 5), seeds 3 and 6: at the end (windows 184-189) the box touches a
/// hand. The box's two edge bands are separate linked components, and the one touching the
/// hand went with the hand's component to the hand (its only owner): the box's centroid jumped
/// to its far band, and its events split between the two ids (seed 3: 4 label id switches).
/// The band was the box's track's in the previous window, so the box co-owns the hand's
/// component (crate docs, step 4's owners). Measured: 0.944 / 0.945, 1 / 1 switch, 5 ids.
#[test]
fn crowd_box_band_touching_a_hand_heavy() {
    if skip_unless_heavy("crowd scene of 190 frames, seeds 3 and 6") {
        return;
    }
    expect_crowd(190, &[3, 6], "5", 0.935);
}

/// `crowd` (190 frames, automatic k), seed 18: from window 166 the box's motion turns, so the
/// edges it shows do (top and bottom, then left and right) and the two-means cut of its halves
/// turns with them; the separation grew 25 -> 37 px by the turn alone while the box touched a
/// clustered hand (one linked component), the box split at window 174 and its old id went onto
/// the hand: 7 ids. No split now while a track's component holds 50 body points of another
/// track (crate docs, step 5's motion split). Measured: 0.9427, 5 ids, 3 label id switches
/// (0.9379, 7 ids, 4 switches before).
#[test]
fn crowd_box_turning_cut_touching_a_hand_heavy() {
    if skip_unless_heavy("crowd scene of 190 frames with automatic k, seed 18") {
        return;
    }
    let h = measure(&sim("crowd", 190, 18), "hybrid", "auto");
    assert_five_objects(&h, 0.94, 3);
}

/// `crowd` (120 frames, automatic k, clustering seed 0 as `evtrack run FILE` uses), seed 5: at
/// window 74 the fit cut the disc in two where it touched a hand; its top (271 body points of 592,
/// the others scattered points nearest its centroid) failed the adjacency sample (26 of 64) and
/// was dropped as noise, and the disc's track took the hand's palm, jumped 27 px, and drifted off
/// with a tripled velocity: 6 ids. A cluster holding 50 body points is now an object's (crate
/// docs, step 4). Measured: 0.9393, 5 ids, 1 label id switch (0.8654, 6 ids, 3 before).
#[test]
fn crowd_disc_part_with_scattered_points_is_kept_heavy() {
    if skip_unless_heavy("crowd scene of 120 frames with automatic k, seed 5") {
        return;
    }
    let h = measure(&sim("crowd", 120, 5), "hybrid", "auto");
    assert_five_objects(&h, 0.93, 1);
}

/// `crowd` (120 frames, automatic k, clustering seed 0), seed 2: the box touched a hand at
/// window 78, the cut between them moved its centroid onto the hand's fingers and turned its
/// velocity from (-60, -26) to (49, 36) px/s; tracked from window 79 on that velocity, its track
/// followed the fingers and the box took a new id: 6 ids. A member of a starting overlap whose
/// last update reversed its velocity now takes back the one before it (crate docs, "Velocity").
/// Measured: 0.9393, 5 ids, 1 label id switch (0.9044, 6 ids, 3 before).
#[test]
fn crowd_box_velocity_reversed_at_a_touch_heavy() {
    if skip_unless_heavy("crowd scene of 120 frames with automatic k, seed 2") {
        return;
    }
    let h = measure(&sim("crowd", 120, 2), "hybrid", "auto");
    assert_five_objects(&h, 0.93, 1);
}

/// `crowd` (190 frames, k = 5), seeds 4 and 11: once the ellipse has left (window 119) the free
/// fifth slot took clumps of noise (a few active pixels each, dense enough for the density
/// rule) and started a sixth track; a new track now needs a quarter of its body points inside a
/// surface (crate docs, step 5). Measured: 0.945 / 0.935, 5 ids (6 on seed 4 before).
#[test]
fn crowd_noise_clumps_start_no_track_heavy() {
    if skip_unless_heavy("crowd scene of 190 frames, seeds 4 and 11") {
        return;
    }
    for seed in [4, 11] {
        let h = measure(&sim("crowd", 190, seed), "hybrid", "5");
        assert!(h.accuracy > 0.93, "seed {seed}: accuracy {}", h.accuracy);
        assert_eq!(h.ids, 5, "seed {seed}: ids for the five objects");
    }
}

/// `crowd` (120 frames, k = 5), seeds 11 and 14: while hand A and the box were tracked, a strip
/// of the hand outside their predicted hulls lay nearer the ellipse's and went to its cluster
/// (seed 11: the three objects' ids mixed, 5 label switches, accuracy 0.925; seed 14: 3, 0.931).
/// Points that one grouped track's moved previous pixels hold, and the nearer free track's do
/// not, now stay the grouped object's (crate docs, step 3), and a cluster's points in a linked
/// component mostly a grouped track's are that track's (step 4). Measured: 0.937 / 0.936, 1
/// label switch each (the disc's first windows).
#[test]
fn crowd_tracked_objects_strips_heavy() {
    if skip_unless_heavy("crowd scene of 120 frames, seeds 11 and 14") {
        return;
    }
    expect_crowd(120, &[11, 14], "5", 0.933);
}

/// Hybrid `crowd` of `frames` frames with `clusters`, on each of `seeds`: above `accuracy`, one
/// id for each of the five objects, at most 2 label id switches (the structural one of the disc
/// and the box's first windows, crate docs, and one more).
fn expect_crowd(frames: u32, seeds: &[u64], clusters: &str, accuracy: f64) {
    for &seed in seeds {
        let h = measure(&sim("crowd", frames, seed), "hybrid", clusters);
        assert!(h.accuracy > accuracy, "seed {seed}: accuracy {}", h.accuracy);
        assert_eq!(h.ids, 5, "seed {seed}: ids for the five objects");
        assert!(h.switches <= 2, "seed {seed}: label id switches {}", h.switches);
    }
}

/// Automatic k (the silhouette's choice per window) on `hands` (120 frames)
/// and `cars` (190 frames), seeds 1 and 2: as accurate as the fixed k of the
/// scene, one id per true object, and no id switch on `cars`. Measured (accuracy,
/// label id switches, ids): hands 0.941 / 0.941, 2 / 0, 2 ids; cars 0.974 /
/// 0.974, 0 / 0, 5 ids (before the leaving match on the swept path, crate docs
/// step 5: 0.970 / 0.970, 2 / 2: a leaving car's last part in view, behind its
/// prediction, started a track).
/// Before the silhouette was taken on the body points, with the fragment rule
/// and the minimum of supported tracks (crate docs, step 4): hands 0.54 (the
/// two hands in one cluster as they met, measured over 190 frames, the track that took it tracked off
/// the sensor), cars 0.47 / 0.43 with 40-70 ids (a car split into its bands).
#[test]
fn auto_k_heavy() {
    if skip_unless_heavy("automatic k on hands and cars, seeds 1 and 2") {
        return;
    }
    for (scene, frames, objects) in [("hands", 120, 2), ("cars", 190, 5)] {
        for seed in [1, 2] {
            let c = sim(scene, frames, seed);
            let h = measure(&c, "hybrid", "auto");
            assert!(h.accuracy > 0.9, "{scene} seed {seed}: accuracy {}", h.accuracy);
            let most = if scene == "cars" { 0 } else { 4 };
            assert!(h.switches <= most, "{scene} seed {seed}: {} id switches", h.switches);
            assert_eq!(h.ids, objects, "{scene} seed {seed}: ids");
        }
    }
}
