//! Behaviour of the simulator: determinism, labels against geometry, noise
//! statistics, hot pixels, objects leaving the view, overlaps, truth tracks,
//! TOML scenes and errors. Reduced resolutions keep these fast; the full-size
//! `hands` check runs with EVTRACK_HEAVY=1.

use std::collections::HashMap;

use evtrack_core::{WindowRule, windows};
use evtrack_sim::{
    Background, Flicker, ObjectSpec, PathSpec, Scene, ShapeSpec, SimError, Simulation, signed_area, simulate,
};

/// A quarter-size (87 x 65) version of a named scene.
fn small(name: &str) -> Scene {
    Scene::named(name).unwrap().with_resolution(87, 65)
}

/// Middle of window `i`'s nominal span in microseconds (the time of the truth).
fn nominal_mid_us(scene: &Scene, sim: &Simulation, i: usize) -> f64 {
    let aps = sim.recording.aps_timestamps();
    let t0 = if i == 0 { 0.0 } else { aps[i - 1] as f64 };
    let t1 = if i < aps.len() { aps[i] as f64 } else { scene.duration_us() };
    (t0 + t1) / 2.0
}

fn heavy() -> bool {
    std::env::var("EVTRACK_HEAVY").is_ok_and(|v| v == "1")
}

#[test]
fn same_seed_same_output_different_seed_different_output() {
    let scene = small("hands").with_frames(40);
    let a = simulate(&scene, 11).unwrap();
    let b = simulate(&scene, 11).unwrap();
    assert!(a == b, "same seed, different output");
    assert!(a.labels.len() > 1000, "too few events: {}", a.labels.len());
    let c = simulate(&scene, 12).unwrap();
    assert_ne!(a.recording.events(), c.recording.events());
    // The geometry is the same for every seed: so are the true tracks.
    assert!(a.tracks == c.tracks, "the true tracks depend on the seed");
}

/// Every labelled event lies within `tol` pixels of its object's region
/// (`signed distance <= tol`), and for untextured objects within `tol` of the
/// outline (`|signed distance| <= tol`), at the event's own timestamp.
fn check_labels_against_geometry(scene: &Scene, sim: &Simulation, tol: f64) {
    let mut worst = vec![f64::NEG_INFINITY; scene.objects.len() + 1];
    for (e, &l) in sim.recording.events().iter().zip(&sim.labels) {
        if l == 0 {
            continue;
        }
        let shape = scene.shape_at(l, e.t as f64).unwrap();
        let sd = shape.signed_distance(f64::from(e.x), f64::from(e.y));
        let untextured = scene.objects[l as usize - 1].texture.is_empty();
        let d = if untextured { sd.abs() } else { sd };
        assert!(d <= tol, "event {e:?} labelled {l} is {sd:.2} px from the outline (tolerance {tol})");
        worst[l as usize] = worst[l as usize].max(d);
    }
    assert!(worst.iter().skip(1).all(|w| w.is_finite()), "an object produced no events: {worst:?}");
}

#[test]
fn labels_agree_with_geometry_in_named_scenes() {
    for name in ["hands", "cars", "crowd"] {
        let scene = small(name);
        let sim = simulate(&scene, 3).unwrap();
        // blur/2 + one step of motion + jitter motion + pixel discretisation.
        check_labels_against_geometry(&scene, &sim, 2.0);
    }
}

#[test]
fn untextured_objects_fire_only_at_their_moving_edges() {
    let toml = r#"
        name = "edges"
        width = 120
        height = 80
        frames = 25
        background = { intensity = 0.25, texture = 0.3, texture_px = 6.0 }
        [[objects]]
        shape = { kind = "ellipse", width = 30.0, height = 20.0 }
        intensity = 0.8
        path = { kind = "linear", from = [-20.0, 40.0], to = [140.0, 40.0], end_s = 1.0 }
        spin_deg_per_s = 90.0
        [[objects]]
        shape = { kind = "box", width = 24.0, height = 30.0 }
        intensity = 0.05
        path = { kind = "linear", from = [140.0, 45.0], to = [-20.0, 35.0], end_s = 1.0 }
    "#;
    let scene = Scene::from_toml(toml).unwrap();
    let sim = simulate(&scene, 5).unwrap();
    check_labels_against_geometry(&scene, &sim, 1.5);
}

#[test]
fn polarity_follows_the_sign_of_the_change() {
    // A bright box moving right on a uniform dark background: ON ahead of its
    // centre (leading edge, dark -> bright), OFF behind (trailing edge).
    let toml = r#"
        name = "polarity"
        width = 100
        height = 40
        frames = 10
        background = { intensity = 0.2, texture = 0.0 }
        noise = { ba_hz = 0.0, hot_pixels = 0 }
        [[objects]]
        shape = { kind = "box", width = 20.0, height = 16.0 }
        intensity = 0.8
        path = { kind = "linear", from = [20.0, 20.0], to = [80.0, 20.0], end_s = 0.4 }
    "#;
    let scene = Scene::from_toml(toml).unwrap();
    let sim = simulate(&scene, 1).unwrap();
    let (mut lead, mut trail) = ((0, 0), (0, 0));
    for e in sim.recording.events() {
        let cx = scene.shape_at(1, e.t as f64).unwrap().origin[0];
        let side = if f64::from(e.x) > cx { &mut lead } else { &mut trail };
        if e.p {
            side.0 += 1;
        } else {
            side.1 += 1;
        }
    }
    assert!(lead.0 > 500 && lead.1 == 0, "leading edge (on, off) = {lead:?}");
    assert!(trail.1 > 500 && trail.0 == 0, "trailing edge (on, off) = {trail:?}");
    // log(0.8 / 0.2) / 0.2 ~ 6.9 crossings per pixel per edge passage.
    let per_pixel = lead.0 as f64 / (60.0 * 16.0);
    assert!((5.0..=8.0).contains(&per_pixel), "ON events per swept pixel: {per_pixel}");
    assert!(sim.labels.iter().all(|&l| l == 1));
}

#[test]
fn background_noise_rate_matches_the_requested_rate() {
    let hz = 5.0;
    let scene =
        Scene::named("empty").unwrap().with_resolution(100, 80).with_frames(100).with_noise_hz(hz).with_hot_pixels(0);
    let sim = simulate(&scene, 9).unwrap();
    let n = sim.labels.len() as f64;
    let expected = hz * 100.0 * 80.0 * scene.duration_us() * 1e-6;
    let sigma = expected.sqrt();
    assert!((n - expected).abs() < 5.0 * sigma, "{n} events, expected {expected} +- {sigma}");
    assert!(sim.labels.iter().all(|&l| l == 0));
    // ON fraction: leak (30 %) is 90 % ON, shot noise 50 %.
    let on = sim.recording.events().iter().filter(|e| e.p).count() as f64;
    let p = 0.3 * 0.9 + 0.7 * 0.5;
    let s = (n * p * (1.0 - p)).sqrt();
    assert!((on - n * p).abs() < 5.0 * s, "{on} ON events of {n}, expected {}", n * p);
    // Independent Poisson pixels: the variance of the per-pixel count equals its mean.
    let mut counts = vec![0f64; 100 * 80];
    for e in sim.recording.events() {
        counts[usize::from(e.y) * 100 + usize::from(e.x)] += 1.0;
    }
    let mean = counts.iter().sum::<f64>() / counts.len() as f64;
    let var = counts.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (counts.len() - 1) as f64;
    assert!((var / mean - 1.0).abs() < 0.1, "per-pixel variance {var} vs mean {mean}");
    // Zero noise gives zero events.
    let quiet = simulate(&scene.clone().with_noise_hz(0.0), 9).unwrap();
    assert!(quiet.labels.is_empty());
}

#[test]
fn hot_pixels_stand_out() {
    let scene =
        Scene::named("empty").unwrap().with_resolution(60, 40).with_frames(50).with_noise_hz(1.0).with_hot_pixels(4);
    let sim = simulate(&scene, 2).unwrap();
    assert_eq!(sim.stats.hot_pixels.len(), 4);
    let mut counts: HashMap<(u16, u16), u64> = HashMap::new();
    for e in sim.recording.events() {
        *counts.entry((e.x, e.y)).or_default() += 1;
    }
    let mut by_count: Vec<_> = counts.into_iter().collect();
    by_count.sort_by_key(|&(_, c)| std::cmp::Reverse(c));
    let mut top: Vec<_> = by_count[..4].iter().map(|&(p, _)| p).collect();
    top.sort();
    let mut hot = sim.stats.hot_pixels.clone();
    hot.sort();
    assert_eq!(top, hot);
    // A hot pixel fires >= 150 Hz for 2 s; an ordinary pixel about 2 times.
    assert!(by_count[3].1 > 200, "weakest hot pixel: {:?}", by_count[3]);
    assert!(by_count[4].1 < 20, "strongest normal pixel: {:?}", by_count[4]);
}

#[test]
fn flicker_region_fires_at_its_frequency() {
    let f = Flicker { region: [10, 10, 19, 14], hz: 100.0, contrast: 0.6 };
    let scene =
        Scene::named("empty").unwrap().with_resolution(40, 30).with_frames(5).without_noise().with_flicker(Some(f));
    let sim = simulate(&scene, 4).unwrap();
    assert!(sim.recording.events().iter().all(|e| (10..=19).contains(&e.x) && (10..=14).contains(&e.y)));
    // 0.2 s at 100 Hz = 20 periods, 50 pixels, ~3 ON and ~3 OFF events each.
    let n = sim.labels.len();
    assert!((4000..=8000).contains(&n), "{n} flicker events");
    assert_eq!(sim.stats.flicker_events as usize, n);
    let off = Flicker { region: [50, 10, 60, 14], hz: 100.0, contrast: 0.6 };
    let none = simulate(&scene.with_flicker(Some(off)), 4).unwrap();
    assert!(none.labels.is_empty(), "a flicker region off the sensor fired");
}

/// Separating-axis test for two convex polygons.
fn convex_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    if a.len() < 3 || b.len() < 3 {
        return false;
    }
    for poly in [a, b] {
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let n = [q[1] - p[1], p[0] - q[0]];
            let proj = |s: &[[f64; 2]]| {
                s.iter()
                    .map(|v| v[0] * n[0] + v[1] * n[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |m, d| (m.0.min(d), m.1.max(d)))
            };
            let (ra, rb) = (proj(a), proj(b));
            if ra.1 < rb.0 || rb.1 < ra.0 {
                return false;
            }
        }
    }
    true
}

/// Longest run of consecutive windows in which some pair of true hulls overlaps, and number of runs.
fn overlap_runs(sim: &Simulation) -> (usize, usize) {
    let last = sim.tracks.iter().map(|s| s.window).max().unwrap_or(0);
    let (mut best, mut runs, mut cur) = (0, 0, 0);
    for w in 0..=last {
        let st: Vec<_> = sim.tracks.iter().filter(|s| s.window == w).collect();
        let any = (0..st.len()).any(|i| (i + 1..st.len()).any(|j| convex_overlap(&st[i].hull, &st[j].hull)));
        if any {
            cur += 1;
            if cur == 1 {
                runs += 1;
            }
            best = best.max(cur);
        } else {
            cur = 0;
        }
    }
    (best, runs)
}

#[test]
fn objects_overlap_for_several_frames_in_named_scenes() {
    for (name, min_len, min_runs) in [("hands", 8, 3), ("cars", 4, 2), ("crowd", 4, 3)] {
        let sim = simulate(&small(name).without_noise(), 1).unwrap();
        let (len, runs) = overlap_runs(&sim);
        assert!(len >= min_len && runs >= min_runs, "{name}: longest overlap {len} windows, {runs} overlap episodes");
    }
}

#[test]
fn objects_leaving_the_view_stop_producing_events_and_tracks() {
    let scene = small("cars");
    let sim = simulate(&scene, 6).unwrap();
    let (w, h) = (f64::from(scene.width), f64::from(scene.height));
    let wins = windows(&sim.recording, &WindowRule::Aps { keep_tail: true }).unwrap();
    for (id, o) in scene.objects.iter().enumerate().map(|(i, o)| (i as u32 + 1, o)) {
        let PathSpec::Linear { start_s, end_s, .. } = o.path else { panic!("cars move linearly") };
        // Events only while the car is on (or within 2 px of) the sensor.
        for (e, &l) in sim.recording.events().iter().zip(&sim.labels) {
            if l == id {
                let b = scene.shape_at(id, e.t as f64).unwrap().bbox();
                assert!(b[2] > -2.0 && b[0] < w + 1.0 && b[3] > -2.0 && b[1] < h + 1.0, "car {id} off-sensor at {e:?}");
            }
        }
        // Tracks exist exactly in the windows where it is visible at mid-window.
        let present: Vec<u32> = sim.tracks.iter().filter(|s| s.id == id).map(|s| s.window).collect();
        assert!(!present.is_empty(), "car {id} never visible");
        for win in &wins {
            let tm = nominal_mid_us(&scene, &sim, win.index);
            let b = scene.shape_at(id, tm).unwrap().bbox();
            let fully_out = b[2] < -1.0 || b[0] > w || b[3] < -1.0 || b[1] > h;
            let fully_in = b[0] > 1.0 && b[2] < w - 2.0;
            let here = present.contains(&(win.index as u32));
            if fully_out {
                assert!(!here, "car {id} has a track in window {} while off the sensor", win.index);
            }
            if fully_in {
                assert!(here, "car {id} has no track in window {} while on the sensor", win.index);
            }
        }
        // Every car enters after the start or leaves before the end: it is absent somewhere.
        assert!(present.len() < wins.len(), "car {id} (path {start_s}..{end_s} s) visible in every window");
    }
    assert!(sim.recording.events().iter().all(|e| e.x < scene.width && e.y < scene.height));
}

#[test]
fn truth_tracks_are_consistent() {
    let scene = small("crowd");
    let sim = simulate(&scene, 8).unwrap();
    let wins = windows(&sim.recording, &WindowRule::Aps { keep_tail: true }).unwrap();
    assert_eq!(wins.len(), scene.frames as usize + 1);
    let (w, h) = (f64::from(scene.width - 1), f64::from(scene.height - 1));
    let mut prev = (0, 0);
    for s in &sim.tracks {
        assert!((s.window, s.id) > prev || prev == (0, 0), "tracks not sorted by window, id");
        prev = (s.window, s.id);
        assert!((s.window as usize) < wins.len());
        assert_eq!(s.mode, evtrack_core::TrackMode::Truth);
        assert!(s.hull.len() >= 3 && signed_area(&s.hull) > 0.0, "hull not counter-clockwise: {:?}", s.hull);
        assert!(s.hull.iter().all(|p| (0.0..=w).contains(&p[0]) && (0.0..=h).contains(&p[1])));
        let (x0, x1) = s.hull.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, p| (m.0.min(p[0]), m.1.max(p[0])));
        assert!(s.centroid[0] >= x0 - 1e-9 && s.centroid[0] <= x1 + 1e-9);
        let tm = nominal_mid_us(&scene, &sim, s.window as usize) * 1e-6;
        let v = scene.objects[s.id as usize - 1].path.velocity(tm);
        assert!((v[0] - s.velocity[0]).abs() < 1e-9 && (v[1] - s.velocity[1]).abs() < 1e-9);
    }
    // The mean position of an object's events in a window is near its true centroid
    // when it is alone and fully visible.
    let rows = sim.label_rows();
    let mut sums: HashMap<(u32, u32), (f64, f64, f64)> = HashMap::new();
    for r in &rows {
        if r.label > 0 {
            let e = sums.entry((r.frame, r.label)).or_default();
            e.0 += f64::from(r.x);
            e.1 += f64::from(r.y);
            e.2 += 1.0;
        }
    }
    let mut close = 0;
    let mut total = 0;
    for s in &sim.tracks {
        if let Some(&(sx, sy, n)) = sums.get(&(s.window, s.id))
            && n > 200.0
        {
            total += 1;
            if (sx / n - s.centroid[0]).hypot(sy / n - s.centroid[1]) < 6.0 {
                close += 1;
            }
        }
    }
    assert!(total > 50 && close * 10 >= total * 7, "{close} of {total} event means within 6 px of the true centroid");
}

#[test]
fn label_rows_use_the_aps_windows() {
    let scene = small("hands").with_frames(12);
    let sim = simulate(&scene, 1).unwrap();
    let rows = sim.label_rows();
    let aps = sim.recording.aps_timestamps();
    assert_eq!(aps.len(), 12);
    for (r, (e, &l)) in rows.iter().zip(sim.recording.events().iter().zip(&sim.labels)) {
        assert_eq!((r.t_us, r.x, r.y, r.p, r.label), (e.t, e.x, e.y, e.p, l));
        let frame = aps.partition_point(|&a| a <= e.t) as u32;
        assert_eq!(r.frame, frame);
    }
    assert!(rows.iter().any(|r| r.frame == 12), "the tail window is kept");
    assert_eq!(aps[0], 20_000);
    assert_eq!(aps[1], 60_000);
}

#[test]
fn example_toml_parses_and_runs() {
    let text = include_str!("../../../fixtures/scenes/example.toml");
    let scene = Scene::from_toml(text).unwrap();
    assert_eq!((scene.width, scene.height, scene.frames, scene.objects.len()), (173, 130, 40, 3));
    assert!(matches!(scene.objects[0].shape, ShapeSpec::Hand { .. }));
    let sim = simulate(&scene, 1).unwrap();
    for id in 0..=3u32 {
        assert!(sim.labels.contains(&id), "no event with label {id}");
    }
    assert!(sim.stats.flicker_events > 0 && sim.stats.hot_pixel_events > 0);
    check_labels_against_geometry(&scene, &sim, 2.0);
    // Named scenes round-trip through TOML.
    for name in Scene::NAMES {
        let s = Scene::named(name).unwrap();
        assert_eq!(Scene::from_toml(&s.to_toml().unwrap()).unwrap(), s);
    }
}

#[test]
fn errors_name_the_offending_input() {
    let e = Scene::named("boats").unwrap_err();
    assert!(matches!(&e, SimError::UnknownScene { name, .. } if name == "boats"));
    assert!(e.to_string().contains("hands, cars, crowd"));
    let e = Scene::from_toml("name = \"x\"\nwidht = 3\n").unwrap_err();
    assert!(matches!(e, SimError::Toml { .. }) && e.to_string().contains("widht"), "{e}");
    let e = simulate(&Scene::named("hands").unwrap().with_frames(0), 1).unwrap_err();
    assert!(matches!(&e, SimError::InvalidParameter { field, .. } if field == "frames"), "{e}");
    let e = simulate(&Scene::named("hands").unwrap().with_noise_hz(-1.0), 1).unwrap_err();
    assert!(matches!(&e, SimError::InvalidParameter { field, .. } if field == "noise.ba_hz"), "{e}");
    let bad_path = r#"
        name = "bad"
        [[objects]]
        shape = { kind = "box", width = 5.0, height = 5.0 }
        path = { kind = "waypoints", points = [[1.0, 0.0, 0.0], [0.5, 1.0, 1.0]] }
    "#;
    let e = Scene::from_toml(bad_path).unwrap_err();
    assert!(matches!(&e, SimError::InvalidParameter { field, .. } if field == "objects[0].path.points[1].t_s"), "{e}");
    let e = Scene::from_toml("name = \"x\"\n[[objects]]\nshape = { kind = \"star\" }\npath = { kind = \"linear\", from = [0.0, 0.0], to = [1.0, 1.0], end_s = 1.0 }\n").unwrap_err();
    assert!(e.to_string().contains("star"), "{e}");
}

#[test]
fn resolution_scales_the_scene() {
    let a =
        simulate(&Scene::named("hands").unwrap().with_resolution(87, 65).with_frames(50).without_noise(), 1).unwrap();
    let b =
        simulate(&Scene::named("hands").unwrap().with_resolution(173, 130).with_frames(50).without_noise(), 1).unwrap();
    let ratio = b.labels.len() as f64 / a.labels.len() as f64;
    assert!((2.5..=6.0).contains(&ratio), "doubling the size multiplied the events by {ratio}");
    let sa = Scene::named("hands").unwrap().with_resolution(173, 130);
    let p = sa.objects[0].path.position(0.0);
    assert!((p[0] - 78.0 / 2.0).abs() < 1.0, "{p:?}");
}

#[test]
fn custom_objects_build_from_code() {
    let mut scene = Scene::named("empty").unwrap().with_resolution(50, 40).with_frames(10).without_noise();
    scene.background = Background { intensity: 0.3, texture: 0.0, texture_px: 5.0 };
    scene.objects.push(ObjectSpec {
        shape: ShapeSpec::Ellipse { width: 10.0, height: 10.0 },
        intensity: 0.9,
        texture: vec![],
        path: PathSpec::Waypoints { points: vec![[0.0, 10.0, 20.0], [0.4, 40.0, 20.0]] },
        rotation_deg: 0.0,
        spin_deg_per_s: 0.0,
    });
    let sim = simulate(&scene, 1).unwrap();
    assert!(sim.labels.len() > 100 && sim.labels.iter().all(|&l| l == 1));
    assert_eq!(sim.stats.signal_events as usize, sim.labels.len());
}

#[test]
fn hands_full_size_matches_dvsmotion20() {
    if !heavy() {
        println!("SKIPPED: full-size hands (set EVTRACK_HEAVY=1)");
        return;
    }
    let scene = Scene::named("hands").unwrap();
    let sim = simulate(&scene, 1).unwrap();
    let n = sim.labels.len();
    let noise = sim.labels.iter().filter(|&&l| l == 0).count();
    println!(
        "hands 346x260: {n} events, {noise} noise ({:.1} %), stats {:?}",
        100.0 * noise as f64 / n as f64,
        sim.stats
    );
    assert_eq!(sim.recording.aps_timestamps().len(), 190);
    assert!((5_400_000..=6_600_000).contains(&n), "{n} events, DVSMOTION20 hands has 6,002,301");
    let frac = noise as f64 / n as f64;
    assert!((0.10..=0.30).contains(&frac), "noise fraction {frac}");
    let (len, runs) = overlap_runs(&sim);
    assert!(len >= 8 && runs >= 3, "overlap {len} windows, {runs} episodes");
}
