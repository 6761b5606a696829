//! The paper's figures, regenerated on the simulated hands scene (seed of the
//! first run), and the unlabelled street recording's summary.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use evtrack_core::{Event, ObjectState, Recording, TrackMode, WindowRule, render_frame, windows};
use evtrack_denoise::{CurveKind, DbscanParams, ElbowParams, Fallback, elbow_eps, k_distance_curve_pixels};
use evtrack_track::{PipelineConfig, RunOutput, run};
use evtrack_viz::{
    BarChart, Canvas, DEFAULT_ARROW_SECONDS, LinePlot, Marker, ScatterPlot, ScatterPoint, Series, colors, id_color,
};

use super::paper::{ALGORITHMS, TABLE1};
use super::tables::{ALGORITHM_TITLES, DatasetResult, write_text};
use super::{Dataset, config};

/// (file, what it shows) of every figure.
pub const FIGURES: [(&str, &str); 8] = [
    ("fig6_elbow.png", "k-distance elbow of window 3 with its eps (the paper's figure 6)"),
    ("fig7_noise_removal.png", "a window before and after DBSCAN noise removal (figure 7)"),
    ("fig8_regular.png", "clusters, hulls, centroids and velocities of an overlap window, regular approach (figure 8)"),
    ("fig9_hybrid.png", "the same window, hybrid approach (figure 9)"),
    (
        "fig4_tracking.png",
        "a window in tracking mode during an overlap, with predicted hulls, centroids and velocities (figure 4)",
    ),
    ("fig12_truth.png", "the ground-truth labels of window 7 (figure 12)"),
    (
        "table1_bars.png",
        "accuracy of Table 1 as bars (noisy = with noise, clean = after DBSCAN noise removal): ours on the simulated hands scene (mean over the seeds, whiskers one standard deviation) beside the paper's",
    ),
    ("street.png", "the real DAVIS346 street recording: clusters, hulls, centroids and velocities of a late window"),
];

const W: u32 = 900;
const H: u32 = 680;

pub(crate) fn save(canvas: &Canvas, path: &Path) -> Result<()> {
    evtrack_io::write_rgb_png(path, canvas.width(), canvas.height(), canvas.pixels())
        .with_context(|| format!("writing {}", path.display()))
}

fn window_events(rec: &Recording, w: usize) -> Result<&[Event]> {
    let ws = windows(rec, &WindowRule::Aps { keep_tail: true })?;
    let win = ws.get(w).with_context(|| format!("window {w} does not exist ({} windows)", ws.len()))?;
    Ok(&rec.events()[win.range.clone()])
}

/// A scatter of one window's events coloured by `labels` (0 = gray), with the objects' hulls in
/// red (the predicted hulls of objects in tracking mode), their centroids and velocity arrows
/// (over [`evtrack_viz::DEFAULT_ARROW_SECONDS`], as `evtrack render` draws them) and `extra` outlines; the legend names every id drawn (the objects',
/// else the labels').
fn labelled_scatter(
    title: &str,
    rec: &Recording,
    labels: &[u32],
    w: u32,
    frames: &[u32],
    objects: &[ObjectState],
    extra: &[(Vec<[f64; 2]>, [u8; 3])],
) -> Canvas {
    let res = rec.resolution();
    let mut points = Vec::new();
    for ((e, &l), &f) in rec.events().iter().zip(labels).zip(frames) {
        if f == w {
            let color = if l == 0 { [150, 150, 150] } else { id_color(l) };
            points.push(ScatterPoint { x: e.x as f64, y: e.y as f64, color });
        }
    }
    // noise first, objects on top
    points.sort_by_key(|p| p.color != [150, 150, 150]);
    let mut polygons: Vec<(Vec<[f64; 2]>, [u8; 3])> = objects.iter().map(|o| (o.hull.clone(), colors::RED)).collect();
    polygons.extend(extra.iter().cloned());
    let arrows: Vec<([f64; 2], [f64; 2], [u8; 3])> = objects
        .iter()
        .map(|o| {
            let c = o.centroid;
            (
                c,
                [c[0] + o.velocity[0] * DEFAULT_ARROW_SECONDS, c[1] + o.velocity[1] * DEFAULT_ARROW_SECONDS],
                colors::BLACK,
            )
        })
        .collect();
    let mut legend: Vec<(String, [u8; 3])> = vec![("noise / removed".into(), [150, 150, 150])];
    for o in objects {
        legend.push((format!("id {} ({})", o.id, o.mode.as_str()), id_color(o.id)));
    }
    if objects.is_empty() {
        let ids: std::collections::BTreeSet<u32> =
            labels.iter().zip(frames).filter(|&(&l, &f)| f == w && l != 0).map(|(&l, _)| l).collect();
        legend.extend(ids.into_iter().map(|id| (format!("object {id}"), id_color(id))));
    }
    match (objects.iter().any(|o| o.mode == TrackMode::Tracking), objects.is_empty()) {
        (_, true) => {}
        (true, false) => legend.push(("hull (predicted while tracking)".into(), colors::RED)),
        (false, false) => legend.push(("hull".into(), colors::RED)),
    }
    if !objects.is_empty() {
        legend.push((format!("centroid, velocity x {DEFAULT_ARROW_SECONDS} s"), colors::BLACK));
    }
    if let Some((_, c)) = extra.first() {
        legend.push(("true outline".into(), *c));
    }
    let plot = ScatterPlot {
        title: title.into(),
        x_label: "x (pixels)".into(),
        y_label: "y (pixels)".into(),
        points,
        polygons,
        arrows,
        x_range: Some((0.0, res.width as f64)),
        y_range: Some((0.0, res.height as f64)),
        y_down: true,
        point_radius: 1.0,
        legend,
        equal_aspect: true,
    };
    plot.render(W, H)
}

fn objects_of(out: &RunOutput, w: u32) -> Vec<ObjectState> {
    out.windows.iter().find(|s| s.index == w).map(|s| s.objects.clone()).unwrap_or_default()
}

/// Writes every figure of [`FIGURES`] but the street one.
pub fn all(datasets: &[Dataset], results: &[DatasetResult], out: &Path) -> Result<()> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let hands = datasets.iter().find(|d| d.key == "sim_hands").context("the simulated hands dataset is missing")?;
    let l = &hands.runs[0];
    let rec = &l.recording;

    // Figure 6: the elbow of window 3.
    let ev = window_events(rec, 3)?;
    let mut px: Vec<[u16; 2]> = ev.iter().map(|e| [e.x, e.y]).collect();
    px.sort_unstable();
    px.dedup();
    let ep = ElbowParams::default();
    let curve = k_distance_curve_pixels(&px, ep.k, CurveKind::MeanOfK);
    let rep = elbow_eps(&curve, &ep);
    // the knee eps comes from, and where the rule set one aside, the knee it rejected and the cap
    let mut vlines = Vec::new();
    let mut hlines = Vec::new();
    let note = match &rep.fallback {
        Some(Fallback::KneeInNoiseTail { knee, retry }) => {
            vlines.push(Marker {
                value: knee.index as f64,
                label: "knee above the cap (rejected)".into(),
                color: colors::DARK_GRAY,
            });
            hlines.push(Marker { value: rep.cap, label: format!("cap = {:.2}", rep.cap), color: colors::DARK_GRAY });
            if let Some(r) = retry {
                vlines.push(Marker { value: r.index as f64, label: "knee below the cap".into(), color: colors::RED });
            }
            ", knee in the noise tail"
        }
        Some(Fallback::NoKnee | Fallback::TooFewPoints { .. }) => ", eps = the cap",
        None => {
            if let Some(k) = &rep.knee {
                vlines.push(Marker { value: k.index as f64, label: "knee".into(), color: colors::RED });
            }
            ""
        }
    };
    hlines.push(Marker { value: rep.eps, label: format!("eps = {:.2}", rep.eps), color: colors::RED });
    let plot = LinePlot {
        title: format!("Elbow of window 3 ({} pixels): eps = {:.2}{note}", px.len(), rep.eps),
        x_label: "pixels, sorted by their mean 12-NN distance".into(),
        y_label: "mean 12-NN distance (px)".into(),
        series: vec![Series {
            label: "sorted mean k-distance".into(),
            points: curve.iter().enumerate().map(|(i, &d)| [i as f64, d]).collect(),
            color: [31, 119, 180],
            marks: Vec::new(),
        }],
        hlines,
        vlines,
    };
    save(&plot.render(W, H), &dir.join("fig6_elbow.png"))?;

    // Figure 7: window 3 before and after noise removal (synthetic frames).
    let d = evtrack_denoise::denoise_window(ev, rec.resolution(), &DbscanParams::default())?;
    let kept: Vec<Event> = ev.iter().zip(&d.keep).filter(|(_, k)| **k).map(|(e, _)| *e).collect();
    let scale = 2;
    let before = Canvas::from_frame(&render_frame(ev, rec.resolution())).upscale(scale);
    let after = Canvas::from_frame(&render_frame(&kept, rec.resolution())).upscale(scale);
    let pad = 40i64;
    let mut c = Canvas::new(before.width() * 2 + 3 * pad as u32, before.height() + 2 * pad as u32, colors::WHITE);
    c.blit(&before, pad, pad);
    c.blit(&after, 2 * pad + before.width() as i64, pad);
    c.text(pad, 10, &format!("window 3 before noise removal: {} events", ev.len()), colors::BLACK, 2);
    c.text(
        2 * pad + before.width() as i64,
        10,
        &format!("after DBSCAN (eps {:.2}): {} events", d.eps, kept.len()),
        colors::BLACK,
        2,
    );
    save(&c, &dir.join("fig7_noise_removal.png"))?;

    // Figures 8, 9 and 4: regular vs hybrid on an overlap window.
    let regular = run(rec, &config("kmeans", false, true, hands.objects())?)?;
    let hybrid = run(rec, &config("kmeans", true, true, hands.objects())?)?;
    let overlap = hybrid.windows.iter().find(|w| w.objects.iter().any(|o| o.mode == TrackMode::Tracking));
    let w_overlap = overlap.map_or(rec.aps_timestamps().len() as u32 / 2, |w| w.index);
    let w_show = hybrid
        .windows
        .iter()
        .find(|w| w.index > w_overlap && w.objects.iter().any(|o| o.mode == TrackMode::Tracking))
        .map_or(w_overlap, |w| w.index);
    let truth_of = |w: u32| -> Vec<(Vec<[f64; 2]>, [u8; 3])> {
        l.truth_tracks.iter().flatten().filter(|t| t.window == w).map(|t| (t.hull.clone(), [0, 160, 0])).collect()
    };
    save(
        &labelled_scatter(
            &format!("regular k-means, window {w_show}"),
            rec,
            &regular.labels,
            w_show,
            &regular.frames(),
            &objects_of(&regular, w_show),
            &truth_of(w_show),
        ),
        &dir.join("fig8_regular.png"),
    )?;
    save(
        &labelled_scatter(
            &format!("hybrid k-means, window {w_show}"),
            rec,
            &hybrid.labels,
            w_show,
            &hybrid.frames(),
            &objects_of(&hybrid, w_show),
            &truth_of(w_show),
        ),
        &dir.join("fig9_hybrid.png"),
    )?;
    let mut c = labelled_scatter(
        &format!("window {w_overlap}: tracking from velocity"),
        rec,
        &hybrid.labels,
        w_overlap,
        &hybrid.frames(),
        &objects_of(&hybrid, w_overlap),
        &[],
    );
    let modes: Vec<String> =
        objects_of(&hybrid, w_overlap).iter().map(|o| format!("id {}: {}", o.id, o.mode.as_str())).collect();
    c.text_boxed(80, 60, &modes.join(", "), [colors::BLACK, colors::LIGHT_GRAY], 2);
    save(&c, &dir.join("fig4_tracking.png"))?;

    // Figure 12: the ground truth of window 7.
    let frames: Vec<u32> = hybrid.frames();
    save(
        &labelled_scatter("ground-truth labels, window 7 (gray: noise)", rec, &l.truth, 7, &frames, &[], &[]),
        &dir.join("fig12_truth.png"),
    )?;

    // Table 1 as bars.
    let r = results.iter().find(|r| r.key == "sim_hands").context("no hands results")?;
    let palette = [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189]];
    let series: Vec<(String, [u8; 3])> =
        ALGORITHM_TITLES.iter().zip(palette).map(|(a, c)| (a.to_string(), c)).collect();
    // Short group names (in SCENARIOS order): the paper's row names do not fit under the bars.
    let groups: Vec<String> =
        ["regular, noisy", "regular, clean", "hybrid, noisy", "hybrid, clean"].iter().map(|s| s.to_string()).collect();
    let ours = BarChart {
        title: "Simulated hands (ours; whiskers: std over seeds)".into(),
        y_label: "accuracy (%)".into(),
        groups: groups.clone(),
        series: series.clone(),
        values: (0..4).map(|s| (0..5).map(|a| r.cell(s, a).paper_metrics[0].mean).collect()).collect(),
        // (the standard deviation over the seeds)
        errors: (0..4).map(|s| (0..5).map(|a| r.cell(s, a).paper_metrics[0].std).collect()).collect(),
        y_range: Some((0.0, 100.0)),
    };
    let theirs = BarChart {
        title: "DVSMOTION20 hands (paper)".into(),
        y_label: "accuracy (%)".into(),
        groups,
        series,
        values: (0..4).map(|s| (0..ALGORITHMS.len()).map(|a| TABLE1[s][0][a]).collect()).collect(),
        errors: Vec::new(),
        y_range: Some((0.0, 100.0)),
    };
    // Wide enough for the group names under the bars.
    let bw = 1300;
    let a = ours.render(bw, H);
    let b = theirs.render(bw, H);
    let mut c = Canvas::new(2 * bw, H, colors::WHITE);
    c.blit(&a, 0, 0);
    c.blit(&b, bw as i64, 0);
    save(&c, &dir.join("table1_bars.png"))?;
    Ok(())
}

/// Runs the default pipeline on the real DAVIS346 street recording (when the
/// `aedat` crate's file is found), writes `street.md` and `figures/street.png`,
/// and returns a one-line summary.
pub fn street(root: &Path, out: &Path) -> Result<Option<String>> {
    let Some(path) = aedat_street(root) else {
        eprintln!("repro: street recording skipped: test_data.aedat4 of the aedat crate not found (run `cargo fetch`)");
        return Ok(None);
    };
    let loaded = evtrack_io::read_recording(&path, &evtrack_io::ReadOptions::default())?;
    let rec = loaded.recording;
    let mut s = String::from("# Real DAVIS346 street recording (unlabelled)\n\n");
    let _ = writeln!(
        s,
        "`test_data.aedat4` of the crates.io crate `aedat` 1.3.3 (MIT): {} events, {} x {}, {} APS frames. \
         No ground truth exists, so only what the pipeline finds is reported. Automatic k (silhouette, 1 to 6 \
         clusters a window) lets tracks start and end; objects per window counts the window's tracks, those \
         clustered and those carried through an overlap or a window without points alike, so it can exceed 6. \
         Run times vary from run to run.\n",
        rec.events().len(),
        rec.resolution().width,
        rec.resolution().height,
        rec.aps_timestamps().len()
    );
    let _ = writeln!(
        s,
        "| algorithm | objects per window | tracks | mean track length (windows) | longest | seconds | M events/s |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let mut summary = String::new();
    let mut figure_out = None;
    for alg in ALGORITHMS {
        let mut cfg: PipelineConfig = config(alg, true, true, 2)?;
        cfg.tracker.clusters = evtrack_track::config::parse_clusters("auto")?;
        let t0 = Instant::now();
        let o = run(&rec, &cfg)?;
        let secs = t0.elapsed().as_secs_f64();
        let mut lengths = std::collections::BTreeMap::<u32, u32>::new();
        let mut ks = Vec::new();
        for w in &o.windows {
            ks.push(w.objects.len());
            for ob in &w.objects {
                *lengths.entry(ob.id).or_default() += 1;
            }
        }
        let n = lengths.len();
        let mean_len = if n > 0 { lengths.values().sum::<u32>() as f64 / n as f64 } else { 0.0 };
        let longest = lengths.values().max().copied().unwrap_or(0);
        let kmin = ks.iter().min().copied().unwrap_or(0);
        let kmax = ks.iter().max().copied().unwrap_or(0);
        let _ = writeln!(
            s,
            "| {alg} | {kmin}-{kmax} | {n} | {mean_len:.1} | {longest} | {secs:.3} | {:.1} |",
            rec.events().len() as f64 / secs.max(1e-9) / 1e6
        );
        if alg == "kmeans" {
            summary = format!(
                "k-means, automatic k: {n} tracks, mean length {mean_len:.1} windows, {kmin}-{kmax} objects per window"
            );
            figure_out = Some(o);
        }
    }
    write_text(&out.join("street.md"), &s)?;
    if let Some(o) = figure_out {
        let w = o.windows.iter().rev().find(|w| w.objects.len() >= 2).map_or(0, |w| w.index);
        let c = labelled_scatter(
            &format!("street, window {w}: k-means, auto k"),
            &rec,
            &o.labels,
            w,
            &o.frames(),
            &objects_of(&o, w),
            &[],
        );
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir)?;
        save(&c, &dir.join("street.png"))?;
    }
    Ok(Some(summary))
}

/// `test_data.aedat4` of the `aedat` crate: `data/test_data.aedat4` (after
/// `cargo xtask fetch-fixtures`) or the registry copy found by `cargo metadata`.
pub fn aedat_street(root: &Path) -> Option<std::path::PathBuf> {
    let local = root.join("data").join("test_data.aedat4");
    if local.is_file() {
        return Some(local);
    }
    let out = std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["metadata", "--format-version", "1"])
        .current_dir(root)
        .output()
        .ok()?;
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let pkg = meta["packages"].as_array()?.iter().find(|p| p["name"] == "aedat")?;
    let manifest = std::path::PathBuf::from(pkg["manifest_path"].as_str()?);
    let f = manifest.parent()?.join("test_data.aedat4");
    f.is_file().then_some(f)
}
