//! The tracker on simulated crossing scenes (exact per-event labels and true
//! trajectories from evtrack-sim): no id switch through the crossings, hybrid
//! above regular on the overlap windows, tracks that follow the true
//! trajectories. Fast: `hands` reduced to 50 frames (one crossing), seed 1.
//! Heavy (`EVTRACK_HEAVY=1`): more seeds, and the `cars` and `crowd` scenes.

use evtrack_core::{ObjectState, Recording};
use evtrack_eval::{LabelReport, score_labels};
use evtrack_sim::{Scene, simulate};
use evtrack_tests::heavy;
use evtrack_track::{Hull, PipelineConfig, RunOutput, overlap_ratio, run};

struct Case {
    rec: Recording,
    truth: Vec<u32>,
    tracks: Vec<ObjectState>,
}

fn sim(name: &str, frames: u32, seed: u64) -> Case {
    let scene = Scene::named(name).unwrap().with_frames(frames);
    let s = simulate(&scene, seed).unwrap();
    Case { rec: s.recording, truth: s.labels, tracks: s.tracks }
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
    for i in 0..c.truth.len() {
        if wins.contains(&out.frames[i]) {
            t.push(c.truth[i]);
            p.push(out.labels[i]);
            f.push(out.frames[i]);
        }
    }
    score_labels(&t, &p, &f).unwrap().whole_recording.accuracy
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
    accuracy: f64,
    overlap_accuracy: f64,
    switches: u64,
    median_err: f64,
    tracked_windows: usize,
}

fn measure(c: &Case, mode: &str, clusters: &str) -> Figures {
    let cfg = PipelineConfig::from_toml(&format!("mode = \"{mode}\"\nclusters = \"{clusters}\"")).unwrap();
    let out = run(&c.rec, &cfg).unwrap();
    assert_eq!(out.labels.len(), c.truth.len());
    let r = score_labels(&c.truth, &out.labels, &out.frames).unwrap();
    let ow = overlap_windows(&c.tracks);
    assert!(!ow.is_empty(), "the scene has a crossing");
    let errs = centroid_errors(c, &out, &r);
    assert!(!errs.is_empty());
    let f = Figures {
        accuracy: r.whole_recording.accuracy,
        overlap_accuracy: accuracy_on(c, &out, &ow),
        switches: r.id_switches,
        median_err: errs[errs.len() / 2],
        tracked_windows: out.windows.iter().filter(|w| !w.overlaps.is_empty()).count(),
    };
    eprintln!(
        "{mode} k={clusters}: accuracy {:.4}, on {} overlap windows {:.4}, id switches {}, median centroid error {:.2} px, \
         windows with tracking {}, {:.2} M events/s",
        f.accuracy,
        ow.len(),
        f.overlap_accuracy,
        f.switches,
        f.median_err,
        f.tracked_windows,
        out.events_per_second() / 1e6
    );
    f
}

fn check_hands(seed: u64, frames: u32) {
    eprintln!("hands, {frames} frames, seed {seed}");
    let c = sim("hands", frames, seed);
    let h = measure(&c, "hybrid", "2");
    let r = measure(&c, "regular", "2");
    assert_eq!(h.switches, 0, "hybrid switched ids");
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
    check_hands(1, 50);
}

/// Over 120 frames (three crossings), seeds 2 and 3. The second crossing
/// (windows 87-106) is the hard one: the hands pass through the same point
/// (true centroids 1 px apart at window 94) on curved paths, where
/// constant-velocity predictions drifted by as much as the hands' separation
/// and the nearest-predicted-hull split gave most of hand 2's events to id 1
/// for two windows (2 id switches per seed before the edge measurement and the
/// motion-compensated attribution, crate docs steps 2b and 3).
#[test]
fn hands_more_seeds_heavy() {
    if !heavy() {
        eprintln!("SKIPPED: hands over 120 frames, seeds 2 and 3 (set EVTRACK_HEAVY=1)");
        return;
    }
    for seed in [2, 3] {
        check_hands(seed, 120);
    }
}

#[test]
fn cars_and_crowd_heavy() {
    if !heavy() {
        eprintln!("SKIPPED: cars and crowd scenes (set EVTRACK_HEAVY=1)");
        return;
    }
    for (name, frames, k) in [("crowd", 120, "5"), ("cars", 190, "4")] {
        eprintln!("{name}, {frames} frames, seed 1");
        let c = sim(name, frames, 1);
        let h = measure(&c, "hybrid", k);
        let r = measure(&c, "regular", k);
        assert!(h.switches <= r.switches, "{name}: hybrid {} id switches > regular {}", h.switches, r.switches);
    }
}
