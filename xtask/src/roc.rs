//! `cargo xtask roc`: how much signal and how much noise each denoising method
//! keeps on the simulated scenes (known noise: label 0), per parameter value
//! (an ROC sweep).
//!
//! For each scene (`hands`, `cars`, `crowd`, seed [`SEED`]) and each method of
//! [`methods`] (the four streaming filters of `evtrack-denoise` and the paper's
//! DBSCAN step), every parameter value of the method's sweep is run over the
//! whole recording (the streaming filters: one pass over the time-sorted
//! stream; DBSCAN: per APS window, as the pipeline does) and scored against the
//! truth labels. Writes, into `docs/results/` (or `--out DIR`):
//!
//! - `denoise_roc.csv`: `scene,method,parameter,signal_in,noise_in,signal_kept,noise_kept`,
//!   one row per scene x method x parameter value, the kept columns as
//!   fractions of `signal_in` and `noise_in`;
//! - `denoise_roc.md`: per scene and method the area under the ROC curve
//!   ([`evtrack_eval::roc_auc`]) and the best operating point by Youden's J
//!   (signal kept - noise kept);
//! - `figures/denoise_roc_<scene>.png`: noise kept (x) against signal kept (y),
//!   one line per method, its measured points dotted.
//!
//! Deterministic: the scenes are seeded and nothing is timed, so two runs write
//! byte-identical files. `--quick` scales the scenes to
//! [`crate::repro::QUICK_RESOLUTION`] (all frames) and finishes in seconds; it
//! writes to `target/roc-quick/` unless `--out` is given.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use evtrack_core::{Event, Recording, WindowRule, windows};
use evtrack_denoise::{
    BackgroundActivityFilter, DbscanParams, EpsRule, EventFilter, FilterError, HotPixelFilter, HotPixelRule, Keep,
    MinPts, RefractoryFilter, StcfFilter, roc_sweep,
};
use evtrack_eval::{RocPoint, denoise_rates, roc_auc};
use evtrack_sim::{Scene, simulate};
use evtrack_viz::{LinePlot, Series, colors};

/// Seed of every simulated scene (the first seed of `cargo xtask repro`).
pub const SEED: u64 = 1;
/// The scenes swept.
pub const SCENES: [&str; 3] = ["hands", "cars", "crowd"];
/// Correlation windows of the background-activity and correlation filters, milliseconds
/// (log-spaced, factor 2).
pub const WINDOWS_MS: [f64; 10] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0];
/// Refractory periods, milliseconds (log-spaced, factor 2).
pub const PERIODS_MS: [f64; 10] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0];
/// Hot-pixel rate thresholds, events per second.
pub const HOT_RATES_HZ: [f64; 8] = [5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0];
/// Calibration period of the hot-pixel filter (the CLI's default), at the start of the recording.
pub const HOT_CALIBRATION: Duration = Duration::from_secs(1);
/// MinPts values of the DBSCAN sweep (eps from the elbow, as the paper).
pub const MIN_PTS: [f64; 9] = [2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 30.0];
/// Factors applied to each window's elbow eps (MinPts 10).
pub const EPS_SCALES: [f64; 8] = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0];

/// A denoising method and its sweep.
#[derive(Debug, Clone)]
pub struct Method {
    /// Key in the CSV's `method` column.
    pub key: &'static str,
    /// What it is and which setting is fixed.
    pub what: &'static str,
    /// What the `parameter` column holds, with its unit.
    pub parameter: &'static str,
    /// The values swept, in order.
    pub values: Vec<f64>,
}

/// Every method, in CSV order.
pub fn methods() -> Vec<Method> {
    let stcf = |key, what| Method { key, what, parameter: "window (ms)", values: WINDOWS_MS.to_vec() };
    vec![
        Method {
            key: "baf",
            what: "background-activity filter: one of the 8 neighbours fired within the window (= STCF k = 1)",
            parameter: "window (ms)",
            values: WINDOWS_MS.to_vec(),
        },
        stcf("stcf_k2", "spatio-temporal correlation filter, 2 of the 8 neighbours within the window"),
        stcf("stcf_k3", "spatio-temporal correlation filter, 3 of the 8 neighbours within the window"),
        stcf("stcf_k4", "spatio-temporal correlation filter, 4 of the 8 neighbours within the window"),
        Method {
            key: "refractory",
            what: "refractory filter: at most one event per pixel per period",
            parameter: "period (ms)",
            values: PERIODS_MS.to_vec(),
        },
        Method {
            key: "hot_pixel",
            what: "hot-pixel filter, calibrated on the first 1 s (all of it passes): pixels faster than the rate dropped",
            parameter: "max rate (Hz)",
            values: HOT_RATES_HZ.to_vec(),
        },
        Method {
            key: "dbscan_min_pts",
            what: "the paper's DBSCAN step per APS window: elbow eps (k = 12, kneed), noise dropped; MinPts swept",
            parameter: "MinPts",
            values: MIN_PTS.to_vec(),
        },
        Method {
            key: "dbscan_eps_scale",
            what: "the paper's DBSCAN step per APS window, MinPts 10, noise dropped; eps = factor x the window's elbow eps",
            parameter: "eps factor",
            values: EPS_SCALES.to_vec(),
        },
    ]
}

/// One row of `denoise_roc.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Scene name.
    pub scene: String,
    /// Method key ([`Method::key`]).
    pub method: &'static str,
    /// Parameter value.
    pub parameter: f64,
    /// Signal events in the recording.
    pub signal_in: usize,
    /// Noise events in the recording.
    pub noise_in: usize,
    /// Fraction of the signal events kept.
    pub signal_kept: f64,
    /// Fraction of the noise events kept.
    pub noise_kept: f64,
}

/// What to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenes scaled to [`crate::repro::QUICK_RESOLUTION`].
    pub quick: bool,
    /// Output directory.
    pub out: PathBuf,
}

/// A simulated scene with its truth.
struct SceneRun {
    name: &'static str,
    recording: Recording,
    is_signal: Vec<bool>,
}

fn scene_run(name: &'static str, quick: bool) -> Result<SceneRun> {
    let mut scene = Scene::named(name).map_err(|e| anyhow::anyhow!("scene {name}: {e}"))?;
    if quick {
        scene = scene.with_resolution(crate::repro::QUICK_RESOLUTION.0, crate::repro::QUICK_RESOLUTION.1);
    }
    let sim = simulate(&scene, SEED).map_err(|e| anyhow::anyhow!("simulating {name} seed {SEED}: {e}"))?;
    Ok(SceneRun { name, is_signal: sim.labels.iter().map(|&l| l != 0).collect(), recording: sim.recording })
}

fn duration_ms(ms: f64) -> Duration {
    Duration::from_micros((ms * 1000.0).round() as u64)
}

/// The streaming filter of `method` at parameter `v`.
fn build_filter(method: &str, v: f64, res: evtrack_core::Resolution) -> Result<Box<dyn EventFilter>, FilterError> {
    Ok(match method {
        "baf" => Box::new(BackgroundActivityFilter::new(res, duration_ms(v), false)?),
        "stcf_k2" => Box::new(StcfFilter::new(res, duration_ms(v), 2, false)?),
        "stcf_k3" => Box::new(StcfFilter::new(res, duration_ms(v), 3, false)?),
        "stcf_k4" => Box::new(StcfFilter::new(res, duration_ms(v), 4, false)?),
        "refractory" => Box::new(RefractoryFilter::new(res, duration_ms(v))?),
        "hot_pixel" => Box::new(HotPixelFilter::new(
            res,
            HotPixelRule::Calibrate { calibration: HOT_CALIBRATION, max_rate_hz: v },
        )?),
        other => unreachable!("not a streaming filter: {other}"),
    })
}

/// Kept mask of the DBSCAN step over every APS window of `rec`, for each value of `m`'s sweep.
fn dbscan_masks(rec: &Recording, m: &Method) -> Result<Vec<Vec<bool>>> {
    let ws = windows(rec, &WindowRule::Aps { keep_tail: true })?;
    let ev = rec.events();
    let mut masks = vec![Vec::with_capacity(ev.len()); m.values.len()];
    for w in &ws {
        let win: &[Event] = &ev[w.range.clone()];
        if win.is_empty() {
            continue;
        }
        let elbow_eps = if m.key == "dbscan_eps_scale" {
            evtrack_denoise::denoise_window(win, rec.resolution(), &DbscanParams::default())
                .with_context(|| format!("window {}: elbow eps", w.index))?
                .eps
        } else {
            f64::NAN
        };
        for (mask, &v) in masks.iter_mut().zip(&m.values) {
            let params = match m.key {
                "dbscan_min_pts" => DbscanParams {
                    min_pts: MinPts::Given(v as usize),
                    keep: Keep::NoiseFree,
                    ..DbscanParams::default()
                },
                "dbscan_eps_scale" => DbscanParams {
                    eps: EpsRule::Fixed(v * elbow_eps),
                    min_pts: MinPts::Reference,
                    keep: Keep::NoiseFree,
                    ..DbscanParams::default()
                },
                other => unreachable!("not a DBSCAN sweep: {other}"),
            };
            let r = evtrack_denoise::denoise_window(win, rec.resolution(), &params)
                .with_context(|| format!("window {}: {} = {v}", w.index, m.key))?;
            mask.extend_from_slice(&r.keep);
        }
    }
    Ok(masks)
}

/// The rows of one scene, in [`methods`] order then sweep order.
fn sweep_scene(s: &SceneRun) -> Result<Vec<Row>> {
    let ev = s.recording.events();
    let res = s.recording.resolution();
    let mut rows = Vec::new();
    for m in methods() {
        let t0 = Instant::now();
        let points: Vec<(f64, usize, usize, f64, f64)> = if m.key.starts_with("dbscan") {
            let mut v = Vec::new();
            for (mask, &p) in dbscan_masks(&s.recording, &m)?.iter().zip(&m.values) {
                let r = denoise_rates(&s.is_signal, mask)?;
                v.push((p, r.signal as usize, r.noise as usize, r.tpr.unwrap_or(f64::NAN), r.fpr.unwrap_or(f64::NAN)));
            }
            v
        } else {
            roc_sweep(ev, &s.is_signal, &m.values, |&v| build_filter(m.key, v, res))
                .with_context(|| format!("scene {}: {}", s.name, m.key))?
                .into_iter()
                .map(|p| (p.param, p.signal_in, p.noise_in, p.signal_kept, p.noise_kept))
                .collect()
        };
        eprintln!("roc: {:<6} {:<17} {} values in {:.2} s", s.name, m.key, m.values.len(), t0.elapsed().as_secs_f64());
        for (parameter, signal_in, noise_in, signal_kept, noise_kept) in points {
            rows.push(Row {
                scene: s.name.to_string(),
                method: m.key,
                parameter,
                signal_in,
                noise_in,
                signal_kept,
                noise_kept,
            });
        }
    }
    Ok(rows)
}

/// Shortest decimal form of a parameter value (`0.25`, `2`, `128`).
fn fmt_param(v: f64) -> String {
    format!("{v}")
}

/// The CSV text of `rows`.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from("scene,method,parameter,signal_in,noise_in,signal_kept,noise_kept\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.6},{:.6}",
            r.scene,
            r.method,
            fmt_param(r.parameter),
            r.signal_in,
            r.noise_in,
            r.signal_kept,
            r.noise_kept
        );
    }
    s
}

/// Summary of one method's sweep on one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Area under the ROC curve through the sweep's points and (0, 0), (1, 1).
    pub auc: f64,
    /// The row with the largest Youden's J (signal kept - noise kept); the first in sweep order on ties.
    pub best: Row,
}

/// AUC and best operating point of `rows` (one method, one scene, sweep order).
pub fn summarize(rows: &[Row]) -> Result<Summary> {
    let Some(first) = rows.first() else { bail!("an empty sweep has no summary") };
    let pts: Vec<RocPoint> = rows.iter().map(|r| RocPoint { fpr: r.noise_kept, tpr: r.signal_kept }).collect();
    let auc = roc_auc(&pts).with_context(|| format!("{} on {}", first.method, first.scene))?;
    let j = |r: &Row| r.signal_kept - r.noise_kept;
    let mut best = first;
    for r in rows {
        if j(r) > j(best) {
            best = r;
        }
    }
    Ok(Summary { auc, best: best.clone() })
}

fn rows_of(rows: &[Row], scene: &str, method: &str) -> Vec<Row> {
    rows.iter().filter(|r| r.scene == scene && r.method == method).cloned().collect()
}

fn pct(v: f64) -> String {
    format!("{:.2}", 100.0 * v)
}

/// The Markdown report of `rows`.
pub fn markdown(rows: &[Row], quick: bool, scene_info: &[(String, String)]) -> Result<String> {
    let mut s = String::from("# Denoising ROC sweep\n\nGenerated by `cargo xtask roc");
    if quick {
        s.push_str(" --quick");
    }
    let _ = write!(
        s,
        "` (do not edit by hand; the numbers are in [denoise_roc.csv](denoise_roc.csv)). Every method of \
         `evtrack-denoise` is run over each simulated scene (seed {SEED}) at every value of its parameter sweep, \
         and scored against the simulator's labels (label 0 = noise: background activity, hot pixels).\n\n\
         ## How to read it\n\n\
         - **signal kept** is the fraction of the object events that survive (the true-positive rate), **noise kept** \
         the fraction of the noise events that survive (the false-positive rate). A perfect denoiser keeps 100 % of the \
         signal and 0 % of the noise; keeping everything is (100 %, 100 %).\n\
         - **AUC** is the area under the ROC curve through the sweep's operating points and the two ends (0, 0) \
         (drop everything) and (1, 1) (keep everything), by the trapezoid rule without a convex hull \
         (`evtrack_eval::roc_auc`): 1 is perfect, 0.5 is chance. It summarises the whole sweep, so it depends on the \
         range swept; a method whose points all sit at one end scores close to the chance line in between.\n\
         - **best J** is the operating point with the largest Youden's J = signal kept - noise kept (the first in sweep \
         order on ties): the setting that best separates signal from noise when both errors cost the same. When \
         losing signal costs more, pick a point with a larger window (or smaller MinPts) from the CSV.\n\
         - The streaming filters run over the whole time-sorted stream in one pass; the DBSCAN rows run the paper's step \
         per APS window (`evtrack_core::windows`, tail kept). The hot-pixel filter passes everything during its 1 s \
         calibration, which bounds its noise removal from below.\n\
         - The refractory and hot-pixel filters are not background-activity filters: they thin bursts (a pixel firing \
         faster than once per period; pixels firing faster than the rate), and here most of the noise is isolated \
         background activity (the few hot pixels are a small part of it). Their points sit near (1, 1), so their AUC \
         mostly measures the straight line to (0, 0) and is not comparable with the others'; read their points instead.\n\
         - Figures: `figures/denoise_roc_<scene>.png`, noise kept on x, signal kept on y, one line per method through \
         its sorted operating points (dots) and the two ends (0, 0) and (1, 1) (no dot: not measured, the \
         curve's closure).\n\n## Methods\n\n| method | what | parameter | values |\n|---|---|---|---|\n"
    );
    for m in methods() {
        let vals: Vec<String> = m.values.iter().map(|&v| fmt_param(v)).collect();
        let _ = writeln!(s, "| `{}` | {} | {} | {} |", m.key, m.what, m.parameter, vals.join(", "));
    }
    for (scene, info) in scene_info {
        let _ = write!(
            s,
            "\n## `{scene}`\n\n{info}\n\n| method | AUC | best J: parameter | signal kept (%) | noise kept (%) | J |\n|---|---|---|---|---|---|\n"
        );
        for m in methods() {
            let rs = rows_of(rows, scene, m.key);
            let sm = summarize(&rs)?;
            let b = &sm.best;
            let _ = writeln!(
                s,
                "| `{}` | {:.4} | {} = {} | {} | {} | {:.4} |",
                m.key,
                sm.auc,
                m.parameter,
                fmt_param(b.parameter),
                pct(b.signal_kept),
                pct(b.noise_kept),
                b.signal_kept - b.noise_kept
            );
        }
    }
    Ok(s)
}

const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// The ROC figure of one scene.
fn figure(rows: &[Row], scene: &str, title: &str) -> LinePlot {
    let mut series = vec![Series {
        label: "chance".into(),
        points: vec![[0.0, 0.0], [1.0, 1.0]],
        color: colors::LIGHT_GRAY,
        marks: Vec::new(),
    }];
    for (m, color) in methods().iter().zip(PALETTE) {
        // the measured points are marked; (0, 0) (remove every event) and (1, 1) (keep every
        // event) close the curve unmarked
        let marks: Vec<[f64; 2]> = rows_of(rows, scene, m.key).iter().map(|r| [r.noise_kept, r.signal_kept]).collect();
        let mut pts = marks.clone();
        pts.push([0.0, 0.0]);
        pts.push([1.0, 1.0]);
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        series.push(Series { label: m.key.to_string(), points: pts, color, marks });
    }
    LinePlot {
        title: title.to_string(),
        x_label: "noise kept (fraction of noise events)".into(),
        y_label: "signal kept (fraction)".into(),
        series,
        hlines: Vec::new(),
        vlines: Vec::new(),
    }
}

/// Runs the sweep and writes its files into `opts.out`.
pub fn roc(opts: &Options) -> Result<()> {
    let t0 = Instant::now();
    let fig_dir = opts.out.join("figures");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let mut rows = Vec::new();
    let mut info = Vec::new();
    for name in SCENES {
        let s = scene_run(name, opts.quick)?;
        let r = s.recording.resolution();
        let noise = s.is_signal.iter().filter(|&&v| !v).count();
        let n = s.is_signal.len();
        info.push((
            name.to_string(),
            format!(
                "`evtrack simulate --scene {name} --seed {SEED}`{}: {} x {}, {} APS frames, {n} events, {noise} of them noise ({:.2} %).",
                if opts.quick {
                    format!(" --resolution {}x{}", crate::repro::QUICK_RESOLUTION.0, crate::repro::QUICK_RESOLUTION.1)
                } else {
                    String::new()
                },
                r.width,
                r.height,
                s.recording.aps_timestamps().len(),
                100.0 * noise as f64 / n.max(1) as f64
            ),
        ));
        rows.extend(sweep_scene(&s)?);
    }
    crate::repro::write_text(&opts.out.join("denoise_roc.csv"), &csv(&rows))?;
    crate::repro::write_text(&opts.out.join("denoise_roc.md"), &markdown(&rows, opts.quick, &info)?)?;
    for name in SCENES {
        let plot = figure(&rows, name, &format!("denoising ROC: {name}, seed {SEED}"));
        crate::repro::figures::save(&plot.render(1100, 700), &fig_dir.join(format!("denoise_roc_{name}.png")))?;
    }
    eprintln!("roc: wrote {} in {:.1} s", opts.out.display(), t0.elapsed().as_secs_f64());
    Ok(())
}

/// `cargo xtask roc [--quick] [--out DIR]`.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let (quick, out) = crate::repro::quick_and_out("roc", args)?;
    let out = out.unwrap_or_else(|| {
        if quick { root.join("target").join("roc-quick") } else { root.join("docs").join("results") }
    });
    roc(&Options { quick, out })
}
