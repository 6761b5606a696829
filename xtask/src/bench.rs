//! `cargo xtask bench`: end-to-end and per-stage throughput of the pipeline
//! on the simulated hands scene at DVSMOTION20 size, with peak memory, and the
//! paper's scikit-learn pipeline measured side by side when Python with
//! scikit-learn and kneed is available. Writes `docs/results/bench.md`.
//!
//! The measured run happens in a child process (`xtask bench-child FILE`) so
//! that its peak resident memory (`VmHWM` of `/proc/self/status`) is the
//! pipeline's own: reading the file, running, writing the labels.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use evtrack_io::{OutFormat, ReadOptions, read_recording, write_labels, write_recording};
use evtrack_sim::{Scene, simulate};
use evtrack_track::{PipelineConfig, run};

/// Seed of the benchmark scene.
pub const SEED: u64 = 1;

/// Peak resident set size of this process in bytes (Linux `VmHWM`).
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The child: load FILE, run the default pipeline, write labels, print JSON.
pub fn child(args: &[String]) -> Result<()> {
    let file = PathBuf::from(args.first().context("bench-child needs a recording")?);
    let out = PathBuf::from(args.get(1).context("bench-child needs an output labels path")?);
    let t0 = Instant::now();
    let loaded = read_recording(&file, &ReadOptions::default())?;
    let load_s = t0.elapsed().as_secs_f64();
    let rec = loaded.recording;
    let cfg = PipelineConfig::default();
    // every timed run is the fastest of BEST_OF (the stages are the fastest run's): on a shared
    // host one run can be much slower than the next; the output is the same every time
    let mut t = None;
    let mut o = None;
    for _ in 0..BEST_OF {
        // (the last run's output is dropped first: the peak memory is that of one run)
        drop(o.take());
        let r = run(&rec, &cfg)?;
        if t.is_none_or(|b: evtrack_track::StageTimings| r.timings.total_s < b.total_s) {
            t = Some(r.timings);
        }
        o = Some(r);
    }
    let (o, t) = (o.context("the runs")?, t.context("the runs")?);
    let t1 = Instant::now();
    write_labels(&out, o.label_rows_iter(&rec))?;
    let write_s = t1.elapsed().as_secs_f64();
    // the same rows formatted into nothing: the formatting's share of the write (through
    // `black_box`: into `io::sink()` the compiler drops the copies into the chunk buffer, which
    // halved this figure)
    let t2 = Instant::now();
    evtrack_io::write_labels_to(Opaque, o.label_rows_iter(&rec))?;
    let format_s = t2.elapsed().as_secs_f64();
    let (events, windows) = (rec.events().len(), o.windows.len());
    drop(o);
    // the same run with worker threads preparing the windows (same output)
    let threads = bench_threads();
    let threaded = PipelineConfig { threads, ..cfg.clone() };
    let threaded_s = best_of(|| Ok(run(&rec, &threaded)?.timings.total_s))?;
    // as `evtrack run` does it: labels.csv written during the run (until renamed into place)
    let (streamed_1_s, produced_1_s) = best_streamed(&rec, &cfg, &out)?;
    let (streamed_s, produced_s) = best_streamed(&rec, &threaded, &out)?;
    let j = serde_json::json!({
        "events": events,
        "windows": windows,
        "threads": threads,
        "pipeline_threaded_s": threaded_s,
        "load_s": load_s,
        "framing_s": t.framing_s,
        "denoise_s": t.denoise_s,
        "clustering_s": t.clustering_s,
        "tracking_s": t.tracking_s,
        "labels_s": t.labels_s,
        "pipeline_s": t.total_s,
        "write_labels_s": write_s,
        "format_labels_s": format_s,
        "streamed_1_s": streamed_1_s,
        "streamed_s": streamed_s,
        "produced_1_s": produced_1_s,
        "produced_s": produced_s,
        "peak_rss_bytes": peak_rss_bytes(),
    });
    println!("{j}");
    Ok(())
}

/// Threads of the threaded runs: the cores available, at most 8 (`evtrack run`'s default).
fn bench_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// Runs per timed measurement of the bench child ([`best_of`]).
const BEST_OF: usize = 5;

/// The smallest of [`BEST_OF`] measurements (seconds).
fn best_of(mut f: impl FnMut() -> Result<f64>) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..BEST_OF {
        best = best.min(f()?);
    }
    Ok(best)
}

/// Longest load [`sustained`] puts on a core (seconds).
const SUSTAINED_MAX_S: f64 = 30.0;

/// evtrack's pipeline on `rec` with `cfg` run again and again until `secs` seconds have passed (at
/// least one run, at most [`SUSTAINED_MAX_S`]): the mean of the runs' pipeline seconds, how many
/// runs, and the seconds the load lasted. A core of these machines slows after tens of seconds of full load (see
/// [`anchors_evtrack`]), and each reference run lasts that long: timed right after one, for as
/// long, evtrack runs under the same load, where its fastest short run need not.
fn sustained(rec: &evtrack_core::Recording, cfg: &PipelineConfig, secs: f64) -> Result<(f64, usize, f64)> {
    let secs = if secs.is_finite() { secs.min(SUSTAINED_MAX_S) } else { 0.0 };
    let t0 = Instant::now();
    let (mut total, mut runs) = (0.0, 0usize);
    while runs == 0 || t0.elapsed().as_secs_f64() < secs {
        total += run(rec, cfg)?.timings.total_s;
        runs += 1;
    }
    Ok((total / runs as f64, runs, t0.elapsed().as_secs_f64()))
}

/// A writer that takes every byte and keeps none, opaquely to the optimiser.
struct Opaque;

impl std::io::Write for Opaque {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        Ok(std::hint::black_box(buf).len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Seconds to run `cfg` on `rec` writing `out` (labels.csv) during the run, the file's sync and
/// rename included, as `evtrack run` does; and seconds until the last row was handed to the
/// file's sink (the rest is the disk's: the last writes, the sync, the rename).
fn run_writing_labels(rec: &evtrack_core::Recording, cfg: &PipelineConfig, out: &Path) -> Result<(f64, f64)> {
    let t = Instant::now();
    let mut produced = 0.0;
    evtrack_io::write_labels_while(out, |sink| -> Result<()> {
        let o = evtrack_track::run_with_sink(rec, cfg, &mut |p| {
            sink.push_runs(p.label_row_runs(rec, sink.rows_written()))
        })?;
        let _ = sink.push_runs(o.label_row_runs(rec, sink.rows_written()));
        produced = t.elapsed().as_secs_f64();
        Ok(())
    })?;
    Ok((t.elapsed().as_secs_f64(), produced))
}

/// [`run_writing_labels`]'s fastest of [`BEST_OF`] runs (both figures of that run).
fn best_streamed(rec: &evtrack_core::Recording, cfg: &PipelineConfig, out: &Path) -> Result<(f64, f64)> {
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..BEST_OF {
        let r = run_writing_labels(rec, cfg, out)?;
        if r.0 < best.0 {
            best = r;
        }
    }
    Ok(best)
}

/// The scikit-learn reference on a label file (`--one-core`, `--refit`: see the script): its
/// JSON, or the error text when it failed.
fn reference(script: &Path, labels: &Path, flags: &[&str]) -> Result<std::result::Result<serde_json::Value, String>> {
    let o = Command::new("python3").arg(script).arg(labels).args(flags).output()?;
    if !o.status.success() {
        return Ok(Err(String::from_utf8_lossy(&o.stderr).into_owned()));
    }
    Ok(Ok(serde_json::from_slice(&o.stdout)?))
}

/// The reference's per-stage seconds as text (`elbow 2.84, DBSCAN 4.23, k-means 0.16`; with
/// `--as-written` also its frame image, per-event labels, hulls and file output).
fn stages_text(p: &serde_json::Value) -> String {
    let names = [
        ("image", "image"),
        ("elbow", "elbow"),
        ("dbscan", "DBSCAN"),
        ("kmeans", "k-means"),
        ("labels", "per-event labels"),
        ("hulls", "hulls"),
    ];
    let mut parts: Vec<String> =
        names.iter().filter_map(|(k, name)| p["stages"][k].as_f64().map(|s| format!("{name} {s:.2}"))).collect();
    if let Some(s) = p["file_output_seconds"].as_f64() {
        parts.push(format!("(CSV files {s:.2})"));
    }
    parts.join(", ")
}

/// A reference run's milliseconds per window, without (`false`) or with (`true`) its file
/// output (`--as-written` only; NaN for a run that failed or has none).
fn ref_ms(r: &std::result::Result<serde_json::Value, String>, with_files: bool) -> f64 {
    let Ok(p) = r else { return f64::NAN };
    let w = p["windows"].as_f64().unwrap_or(f64::NAN);
    let s = p["seconds"].as_f64().unwrap_or(f64::NAN)
        + if with_files { p["file_output_seconds"].as_f64().unwrap_or(f64::NAN) } else { 0.0 };
    1000.0 * s / w
}

/// A reference run's seconds (its stages, file output apart; NaN for a run that failed).
fn ref_seconds(r: &std::result::Result<serde_json::Value, String>) -> f64 {
    r.as_ref().ok().and_then(|p| p["seconds"].as_f64()).unwrap_or(f64::NAN)
}

/// A table row of a reference run (`cols` columns after its name), or the line of its failure.
fn failed_row(name: &str, e: &str, cols: usize) -> String {
    format!("| {name} | failed: {} |{}", e.lines().last().unwrap_or(""), " |".repeat(cols - 1))
}

/// evtrack's side of the anchors' case (see [`anchors_case`]): its per-run seconds on one core
/// and with `threads`, and its labels (the reference's windows).
struct AnchorsRun {
    one: f64,
    many: f64,
    /// one core, labels.csv written during the run as `evtrack run` does (synced, renamed)
    one_streamed: f64,
    threads: usize,
    events: usize,
    windows: usize,
    labels: PathBuf,
    /// per window, the eps of evtrack with the reference code's noise removal as written
    /// ([`REFERENCE_AS_WRITTEN`])
    reference_eps: Vec<Option<f64>>,
}

/// The reference code's noise removal as written, as an `evtrack run` configuration: core
/// points kept, its elbow curve ([`evtrack_denoise::CurveKind::ColumnMeans`]), no lattice floor,
/// no cap (with the anchors' 33 ms windows).
pub const REFERENCE_AS_WRITTEN: &str = "window = \"time:33000\"\n[denoise]\nmethod = \"dbscan-core\"\n\
    eps = \"elbow-columns\"\neps_floor = false\ncap_percentile = 100";

/// Times evtrack on the anchors' case (best of [`BEST_OF`] runs, no file written). Called
/// first, before the hands runs and any reference run: on these machines a core slows for a
/// while after tens of seconds of full load (the cars windows at 1.2 ms right after a 20 s busy
/// loop, 0.74 ms before; 1.20-1.29 ms in two bench runs that timed them after the hands child,
/// 0.78 ms by `evtrack run` minutes later), and those run for that long.
fn anchors_evtrack(dir: &Path, threads: usize, rec: &evtrack_core::Recording) -> Result<AnchorsRun> {
    eprintln!("bench: the anchors' case, 33 ms windows of the cars scene");
    let cfg = PipelineConfig::from_toml("window = \"time:33000\"")?;
    let mut out = None;
    let one = best_of(|| {
        let o = run(rec, &cfg)?;
        let s = o.timings.total_s;
        out = Some(o);
        Ok(s)
    })?;
    let out = out.context("the runs")?;
    let many = best_of(|| Ok(run(rec, &PipelineConfig { threads, ..cfg.clone() })?.timings.total_s))?;
    let labels = dir.join("cars_33ms_labels.csv");
    let (one_streamed, _) = best_streamed(rec, &cfg, &labels)?;
    write_labels(&labels, out.label_rows_iter(rec))?;
    let reference_eps =
        run(rec, &PipelineConfig::from_toml(REFERENCE_AS_WRITTEN)?)?.windows.iter().map(|w| w.eps).collect();
    Ok(AnchorsRun {
        one,
        many,
        one_streamed,
        threads,
        events: rec.events().len(),
        windows: out.windows.len(),
        labels,
        reference_eps,
    })
}

/// The built-in scene `name` at its default size, simulated with seed [`SEED`].
fn scene_recording(name: &str) -> Result<evtrack_core::Recording> {
    let scene = Scene::named(name).map_err(|e| anyhow::anyhow!("scene {name}: {e}"))?;
    Ok(simulate(&scene, SEED).map_err(|e| anyhow::anyhow!("simulating {name} seed {SEED}: {e}"))?.recording)
}

/// One core, k = 5 against automatic k on the scenes with more than two objects (`crowd`: five,
/// `cars`: up to five, their default lengths, seed [`SEED`]; `cars` is the anchors' recording;
/// best of [`BEST_OF`] each, no file written): the events per second and where the time goes,
/// the silhouette's choice of k among its candidates (evtrack-cluster's `select_k_on_sample`)
/// being the clustering stage's. Appended to `md`.
fn automatic_k(md: &mut String, cars: &evtrack_core::Recording) -> Result<()> {
    eprintln!("bench: fixed against automatic k (crowd, cars)");
    let _ = writeln!(
        md,
        "## Fixed and automatic k\n\nOne core, default pipeline but for the number of clusters; seed {SEED}, \
         each scene at its default length, every run the fastest of {BEST_OF}. With automatic k every clustered \
         window chooses k by the silhouette over the candidates (fitted and scored on a sample of 2000 body \
         points: about 4 million point distances a window): the clustering stage.\n"
    );
    let _ = writeln!(
        md,
        "| scene | clusters | events | windows | M events/s | ms per window | clustering (s) | noise removal (s) | tracking (s) |\n|---|---|---|---|---|---|---|---|---|"
    );
    let crowd = scene_recording("crowd")?;
    for (name, rec) in [("crowd", &crowd), ("cars", cars)] {
        let n = rec.events().len();
        for clusters in ["5", "auto"] {
            let cfg = PipelineConfig::from_toml(&format!("clusters = \"{clusters}\""))?;
            let mut best = None::<evtrack_track::StageTimings>;
            let mut windows = 0;
            best_of(|| {
                let o = run(rec, &cfg)?;
                windows = o.windows.len();
                let t = o.timings;
                let s = t.total_s;
                if best.as_ref().is_none_or(|b| s < b.total_s) {
                    best = Some(t);
                }
                Ok(s)
            })?;
            let t = best.context("the runs")?;
            let _ = writeln!(
                md,
                "| {name} | {clusters} | {n} | {windows} | {:.1} | {:.3} | {:.3} | {:.3} | {:.3} |",
                n as f64 / t.total_s / 1e6,
                1000.0 * t.total_s / windows.max(1) as f64,
                t.clustering_s,
                t.denoise_s,
                t.tracking_s
            );
        }
    }
    let _ = writeln!(md);
    Ok(())
}

/// evtrack's side of a side-by-side comparison: seconds on one core (`one`), with `threads`
/// (`many`), and on one core writing labels.csv as `evtrack run` does (`one_streamed`); and the
/// number of windows.
struct EvtrackSide {
    one: f64,
    many: f64,
    one_streamed: f64,
    /// one core, [`sustained`] right after the one-core main.py as written: the mean run's
    /// seconds, the runs and the load's seconds
    sustained: (f64, usize, f64),
    threads: u64,
    windows: f64,
    events: f64,
}

impl EvtrackSide {
    fn ms(&self, s: f64) -> f64 {
        1000.0 * s / self.windows
    }
}

/// The two comparisons' paragraph under a side-by-side table: against the paper's main.py as
/// written (`written`) on one core, without and with the file output on both sides; against the
/// three stages done efficiently (`one`, `pooled`: one core and the default thread pools); main.py as
/// written with its default thread pools (`written_pooled`) against evtrack's threads.
fn ratios_text(
    written: &std::result::Result<serde_json::Value, String>,
    written_pooled: &std::result::Result<serde_json::Value, String>,
    one: &std::result::Result<serde_json::Value, String>,
    pooled: &std::result::Result<serde_json::Value, String>,
    e: &EvtrackSide,
) -> String {
    let t = e.threads;
    format!(
        "Against the paper's implementation (main.py's steps as it does them, on one core), evtrack on one core \
         is **{:.0}x** faster per window; with the file output on both sides (main.py's CSV file per frame, \
         left in the page cache; evtrack's labels.csv written during the run, synced to the disk and renamed, \
         {:.3} ms per window) **{:.0}x**; each as it runs by default (main.py with its thread pools, evtrack's \
         {t} threads) **{:.0}x**. \
         Against the paper's method done efficiently (the elbow, DBSCAN and k-means fitted once, then \
         `predict`: the stricter comparison), on one core **{:.0}x**; on the whole machine, each as it runs by \
         default (evtrack's {t} threads, the reference's thread pools), **{:.0}x**; evtrack's {t} threads \
         against the one-core reference, {:.0}x.\n",
        ref_ms(written, false) / e.ms(e.one),
        e.ms(e.one_streamed),
        ref_ms(written, true) / e.ms(e.one_streamed),
        ref_ms(written_pooled, false) / e.ms(e.many),
        ref_ms(one, false) / e.ms(e.one),
        ref_ms(pooled, false) / e.ms(e.many),
        ref_ms(one, false) / e.ms(e.many),
    ) + &sustained_text(written, e)
}

/// The one-core ratio against main.py as written with evtrack under a load as long as the
/// reference's run ([`sustained`]), the fair side-by-side figure on a host whose cores slow under
/// sustained load.
fn sustained_text(written: &std::result::Result<serde_json::Value, String>, e: &EvtrackSide) -> String {
    let (s, runs, secs) = e.sustained;
    format!(
        "Under the same load (evtrack's one-core pipeline run {runs} times over {secs:.0} s right after main.py's \
         one-core run of {:.0} s, for as long, at most {SUSTAINED_MAX_S:.0} s; the mean run, not the fastest): \
         {:.3} ms per window, **{:.0}x** faster than main.py as written on one core ({:.1} M events/s over the \
         load).\n",
        ref_seconds(written),
        e.ms(s),
        ref_ms(written, false) / e.ms(s),
        e.events / s / 1e6,
    )
}

/// The hands scene side by side: the reference script as main.py is written (one core and with its
/// default thread pools), and the three stages done efficiently on one core and with its default
/// thread pools (`runs`, in that order), against evtrack's pipeline (`e`); the ratios (see
/// [`ratios_text`]); and stage for stage on one core (evtrack's framing, noise removal and
/// clustering: the stages the efficient reference times).
fn hands_side_by_side(
    md: &mut String,
    runs: [&std::result::Result<serde_json::Value, String>; 4],
    n: usize,
    e: &EvtrackSide,
    [framing_s, denoise_s, clustering_s]: [f64; 3],
) {
    let _ = writeln!(
        md,
        "## Side by side: the paper's pipeline in scikit-learn + kneed\n\n\
         `xtask/python/reference_pipeline.py` on the same events (file reading excluded), in two forms. \
         `--as-written`: every step the paper's public main.py takes per frame, the way it takes them (the \
         frame image set event by event in a Python loop; the 12-NN elbow with kneed; DBSCAN min_samples 10 \
         keeping core points; its two k-means models, one re-fitted with n_init 10 every frame, one fitted on \
         the first and `predict` after; per-event labels by a mask over the frame's events for every labelled \
         pixel; scipy's convex hulls; a CSV file per frame, timed apart; its OpenCV display left out). Without \
         it: the paper's method done efficiently, the three stages only (the elbow, DBSCAN, k-means fitted \
         once then `predict`). `--one-core`: the process on one CPU, its thread pools of one thread; else as \
         it runs by default (numpy's and scikit-learn's thread pools on every core).\n\n\
         | | seconds | ms per window | M events/s | stages (s) |\n|---|---|---|---|---|"
    );
    let names = [
        "main.py as written, one core",
        "main.py as written, default threads",
        "three stages efficiently, one core",
        "three stages efficiently, default threads",
    ];
    for (name, r) in names.iter().zip(runs) {
        match r {
            Ok(p) => {
                let ps = p["seconds"].as_f64().unwrap_or(f64::NAN);
                let _ = writeln!(
                    md,
                    "| {name} | {ps:.2} | {:.2} | {:.3} | {} |",
                    ref_ms(r, false),
                    n as f64 / ps / 1e6,
                    stages_text(p)
                );
            }
            Err(err) => {
                let _ = writeln!(md, "{}", failed_row(name, err, 4));
            }
        }
    }
    for (name, s) in [("evtrack, one core".to_string(), e.one), (format!("evtrack, {} threads", e.threads), e.many)] {
        let _ = writeln!(md, "| {name} | {s:.3} | {:.3} | {:.1} | |", e.ms(s), n as f64 / s / 1e6);
    }
    let _ = writeln!(md, "\n{}", ratios_text(runs[0], runs[1], runs[2], runs[3], e));
    if let Ok(p) = runs[2] {
        let st = |k: &str| p["stages"][k].as_f64().unwrap_or(f64::NAN);
        let (elbow_dbscan, kmeans) = (st("elbow") + st("dbscan"), st("kmeans"));
        let _ = writeln!(
            md,
            "Stage for stage on one core (the efficient reference times only its elbow, DBSCAN and k-means; \
             evtrack's totals above also hold its hulls, overlaps, tracking and per-event labels): noise removal \
             {elbow_dbscan:.2} s against {denoise_s:.3} s (**{:.0}x**), clustering {kmeans:.2} s against \
             {clustering_s:.3} s ({:.0}x), the three against evtrack's framing, noise removal and clustering \
             ({:.3} s) {:.0}x.\n",
            elbow_dbscan / denoise_s,
            kmeans / clustering_s,
            framing_s + denoise_s + clustering_s,
            (elbow_dbscan + kmeans) / (framing_s + denoise_s + clustering_s),
        );
    }
}

/// The anchors' baseline case side by side: 33 ms windows of about 5k events on a DAVIS346 (the
/// `cars` scene), evtrack ([`anchors_evtrack`]) on one core and with its threads against the
/// reference script on the same windows: as main.py is written (one core, and with its default
/// thread pools), and the three stages efficiently on one core, with its default thread pools,
/// and re-fitting k-means every frame (as the anchors' timing did).
fn anchors_case(md: &mut String, script: &Path, a: &AnchorsRun, rec: &evtrack_core::Recording) -> Result<()> {
    eprintln!("bench: the anchors' case, the scikit-learn reference");
    let AnchorsRun { one, many, one_streamed, threads, events: n, windows: w, ref labels, ref reference_eps } = *a;
    let written = reference(script, labels, &["--one-core", "--as-written"])?;
    let load = sustained(rec, &PipelineConfig::from_toml("window = \"time:33000\"")?, ref_seconds(&written))?;
    let runs = [
        ("main.py as written, one core", written),
        ("main.py as written, default threads", reference(script, labels, &["--as-written"])?),
        ("three stages efficiently, one core", reference(script, labels, &["--one-core"])?),
        ("three stages efficiently, default threads", reference(script, labels, &[])?),
        (
            "three stages, one core, k-means re-fitted every frame",
            reference(script, labels, &["--one-core", "--refit"])?,
        ),
    ];
    let e = EvtrackSide {
        one,
        many,
        one_streamed,
        sustained: load,
        threads: threads as u64,
        windows: w as f64,
        events: n as f64,
    };
    let _ = writeln!(
        md,
        "\n## The anchors' case: 33 ms windows of about 5k events\n\n`../shared/docs/anchors.md` quotes the paper's \
         code at about 79 ms per 33 ms window of about 5k events (elbow 30, DBSCAN 29, k-means with n_init 10 \
         re-fitted every frame 20). The `cars` scene (346 x 260, seed {SEED}) cut into 33 ms windows gives {w} \
         windows of {:.0} events on average. evtrack, default pipeline: **{:.2} ms** per window on one core \
         ({:.1} M events/s), **{:.2} ms** with {threads} threads. The reference script on the same windows:\n\n\
         | reference run | ms per window | stages (s) | evtrack one core is | evtrack with {threads} threads is |\n\
         |---|---|---|---|---|",
        n as f64 / w as f64,
        e.ms(one),
        n as f64 / one / 1e6,
        e.ms(many),
    );
    for (name, r) in &runs {
        match r {
            Ok(p) => {
                let pw = ref_ms(r, false);
                let _ = writeln!(
                    md,
                    "| {name} | {pw:.1} | {} | {:.0}x faster | {:.0}x faster |",
                    stages_text(p),
                    pw / e.ms(one),
                    pw / e.ms(many)
                );
            }
            Err(err) => {
                let _ = writeln!(md, "{}", failed_row(name, err, 4));
            }
        }
    }
    // how the reference's own thread pools changed its k-means, from the efficient runs
    let kmeans = |r: &std::result::Result<serde_json::Value, String>| {
        r.as_ref().ok().and_then(|p| p["stages"]["kmeans"].as_f64())
    };
    let pools = match (kmeans(&runs[2].1), kmeans(&runs[3].1)) {
        (Some(one), Some(pooled)) => format!(
            " With its default thread pools the efficient reference's k-means took {pooled:.2} s against {one:.2} \
             s on one core ({}).",
            if pooled > one { "slower" } else { "faster" }
        ),
        _ => String::new(),
    };
    let _ = writeln!(md, "\n{}{pools}\n", ratios_text(&runs[0].1, &runs[1].1, &runs[2].1, &runs[3].1, &e).trim_end());
    // the same computation: main.py's eps against evtrack's with the reference's settings
    // (the script takes the windows from the labels' frame column, so an empty window would be
    // missing there: then the lists are not compared)
    if let Ok(p) = &runs[0].1
        && let Some(theirs) = p["eps"].as_array()
        && theirs.len() == reference_eps.len()
    {
        let pairs: Vec<(f64, Option<f64>)> =
            theirs.iter().zip(reference_eps).filter_map(|(t, &ours)| Some((t.as_f64()?, ours))).collect();
        let same = pairs.iter().filter(|&&(t, ours)| ours == Some(t)).count();
        let _ = writeln!(
            md,
            "The as-written reference computes what evtrack computes with the reference code's noise removal as \
             written (`dbscan-core`, `eps = \"elbow-columns\"`, no lattice floor, `cap_percentile = 100`): the \
             same eps, to the bit, on {same} of the {} windows where main.py finds a knee ({} windows).\n",
            pairs.len(),
            theirs.len()
        );
    }
    Ok(())
}

/// `cargo xtask bench [--frames N]`: the table goes to `docs/results/bench.md`, or with `--frames`
/// (another scene than the committed benchmark's) to `target/bench/bench.md`.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let mut frames = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--frames" => {
                let v = it.next().context("--frames needs a number")?;
                frames = Some(
                    v.parse::<u32>()
                        .ok()
                        .filter(|&f| f > 0)
                        .with_context(|| format!("--frames '{v}': expected a whole number of frames, at least 1"))?,
                );
            }
            other => bail!("bench: unknown argument '{other}' (expected --frames N)"),
        }
    }
    let dir = root.join("target").join("bench");
    std::fs::create_dir_all(&dir)?;
    let mut scene = Scene::named("hands").map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(f) = frames {
        scene = scene.with_frames(f);
    }
    eprintln!("bench: simulating the hands scene (seed {SEED})");
    let t0 = Instant::now();
    let sim = simulate(&scene, SEED).map_err(|e| anyhow::anyhow!("{e}"))?;
    let sim_s = t0.elapsed().as_secs_f64();
    let mat = dir.join("hands.mat");
    write_recording(&mat, &sim.recording, OutFormat::MatV73)?;
    let gt = dir.join("hands_gt.csv");
    write_labels(&gt, sim.label_rows())?;
    let n = sim.recording.events().len();
    let decoded_bytes = std::mem::size_of_val(sim.recording.events());

    // evtrack's side of the anchors' case first, before the hands runs and any reference run
    // (see anchors_evtrack; the same number of threads as the child's)
    let cars = scene_recording("cars")?;
    let anchors = anchors_evtrack(&dir, bench_threads(), &cars)?;

    eprintln!("bench: running the pipeline on {n} events in a child process");
    let exe = std::env::current_exe()?;
    let out = Command::new(&exe)
        .args(["bench-child", mat.to_str().unwrap(), dir.join("labels.csv").to_str().unwrap()])
        .output()?;
    if !out.status.success() {
        bail!("bench child failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).context("bench child output")?;
    let f = |k: &str| j[k].as_f64().unwrap_or(f64::NAN);
    let windows = f("windows");
    let pipeline_s = f("pipeline_s");
    let peak = f("peak_rss_bytes");

    let mut md = String::new();
    let _ = writeln!(md, "# Benchmark: the whole pipeline on the simulated hands scene\n");
    let _ = writeln!(
        md,
        "Generated by `cargo xtask bench` (figures vary from run to run). Scene `hands`, seed {SEED}, {n} events, \
         {} windows (DVSMOTION20 hands: 6,002,301 events, 190 APS frames); default pipeline (`evtrack run` \
         defaults: APS windows, DBSCAN with elbow eps, hybrid k-means k = 2); one core; every run timed is the \
         fastest of {BEST_OF}. Simulation took {sim_s:.2} s.\n",
        windows as u64
    );
    let _ = writeln!(md, "| stage | seconds | M events/s |\n|---|---|---|");
    for (name, key) in [
        ("read MAT v7.3", "load_s"),
        ("framing (windows, active pixels)", "framing_s"),
        ("noise removal (elbow + DBSCAN)", "denoise_s"),
        ("clustering", "clustering_s"),
        ("hulls, overlaps, tracking", "tracking_s"),
        ("per-event labels", "labels_s"),
        ("pipeline total", "pipeline_s"),
        ("write labels.csv (format, write, sync)", "write_labels_s"),
        ("of which formatting the rows", "format_labels_s"),
    ] {
        let s = f(key);
        let _ = writeln!(md, "| {name} | {s:.3} | {:.1} |", n as f64 / s.max(1e-12) / 1e6);
    }
    let write_s = f("write_labels_s");
    let threaded_s = f("pipeline_threaded_s");
    let format_s = f("format_labels_s");
    let _ = writeln!(
        md,
        "\nPipeline: **{:.1} M events/s**, {:.0} windows/s, {:.3} ms per window. With writing labels.csv: \
         **{:.1} M events/s** ({:.1} M events/s counting the rows' formatting but not the file's write and \
         sync, {:.3} s). With {} threads preparing the windows (`evtrack run`'s default here; same output): \
         {:.3} s, **{:.1} M events/s**, {:.3} ms per window. Peak resident memory of the \
         process (read, both runs, write): **{:.0} MiB**, {:.2}x the decoded events ({:.0} MiB at {} bytes per \
         event).\n",
        n as f64 / pipeline_s / 1e6,
        windows / pipeline_s,
        1000.0 * pipeline_s / windows,
        n as f64 / (pipeline_s + write_s) / 1e6,
        n as f64 / (pipeline_s + format_s) / 1e6,
        write_s - format_s,
        j["threads"].as_u64().unwrap_or(0),
        threaded_s,
        n as f64 / threaded_s / 1e6,
        1000.0 * threaded_s / windows,
        peak / 1048576.0,
        peak / decoded_bytes as f64,
        decoded_bytes as f64 / 1048576.0,
        std::mem::size_of::<evtrack_core::Event>()
    );
    let (streamed_1_s, streamed_s) = (f("streamed_1_s"), f("streamed_s"));
    let (produced_1_s, produced_s) = (f("produced_1_s"), f("produced_s"));
    let _ = writeln!(
        md,
        "As `evtrack run` does it, labels.csv written during the run (rows of every finished window; the \
         file's sync and rename included; the formatted rows are written by direct I/O from two threads of the sink that wait on \
         the disk, or, where the file system refuses direct I/O, the file is synced as it grows by a thread): one core {streamed_1_s:.3} s, **{:.1} M events/s**; {} threads \
         {streamed_s:.3} s, **{:.1} M events/s**. Every row was formatted and handed to the sink by {produced_1_s:.3} s on one \
         core (**{:.1} M events/s**) and by {produced_s:.3} s on {} threads ({:.1} M events/s); the rest is the disk's (the last \
         writes, the sync, the rename).\n",
        n as f64 / streamed_1_s / 1e6,
        j["threads"].as_u64().unwrap_or(0),
        n as f64 / streamed_s / 1e6,
        n as f64 / produced_1_s / 1e6,
        j["threads"].as_u64().unwrap_or(0),
        n as f64 / produced_s / 1e6,
    );
    let _ = writeln!(
        md,
        "Targets (issue 7): at least 12 M events/s (a DAVIS346's peak rate) and at least 100x faster per window \
         than the paper's Python (about 79 ms per 5k-event window on this machine, `../shared/docs/anchors.md`; \
         measured side by side below, as main.py is written and as the three stages done efficiently).\n"
    );

    // The paper's pipeline in scikit-learn, same events.
    let script = root.join("xtask").join("python").join("reference_pipeline.py");
    let py_ok = Command::new("python3")
        .args(["-c", "import sklearn, kneed, numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if py_ok {
        eprintln!("bench: running the scikit-learn reference pipeline (this takes a while)");
        let written = reference(&script, &gt, &["--one-core", "--as-written"])?;
        let load = sustained(&sim.recording, &PipelineConfig::default(), ref_seconds(&written))?;
        let written_pooled = reference(&script, &gt, &["--as-written"])?;
        let one = reference(&script, &gt, &["--one-core"])?;
        let pooled = reference(&script, &gt, &[])?;
        let stages = [f("framing_s"), f("denoise_s"), f("clustering_s")];
        let e = EvtrackSide {
            one: pipeline_s,
            many: threaded_s,
            one_streamed: f("streamed_1_s"),
            sustained: load,
            threads: j["threads"].as_u64().unwrap_or(0),
            windows,
            events: n as f64,
        };
        hands_side_by_side(&mut md, [&written, &written_pooled, &one, &pooled], n, &e, stages);
        anchors_case(&mut md, &script, &anchors, &cars)?;
    } else {
        let msg = "Python with scikit-learn, kneed and numpy is not available: the side-by-side comparison was \
                   skipped (`pip install scikit-learn kneed numpy`, then rerun `cargo xtask bench`).";
        eprintln!("bench: {msg}");
        let _ = writeln!(md, "{msg}");
        let per_window = |s: f64| 1000.0 * s / anchors.windows as f64;
        let _ = writeln!(
            md,
            "\nThe anchors' case (the `cars` scene in 33 ms windows, {} windows): evtrack {:.2} ms per window on one \
             core, {:.2} ms with {} threads.",
            anchors.windows,
            per_window(anchors.one),
            per_window(anchors.many),
            anchors.threads
        );
    }
    // evtrack against evtrack: after the reference, whose runs it would otherwise slow (above)
    md.push('\n');
    automatic_k(&mut md, &cars)?;
    // (a scene of another size is not the committed benchmark's: its table goes under target/)
    let path = match frames {
        None => root.join("docs").join("results").join("bench.md"),
        Some(_) => dir.join("bench.md"),
    };
    std::fs::create_dir_all(path.parent().unwrap())?;
    evtrack_io::atomic_write(&path, |w| std::io::Write::write_all(w, md.as_bytes()))?;
    println!("{md}");
    eprintln!("bench: wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sustained load runs the pipeline once at least (a failed reference run's NaN
    /// seconds included) and for the seconds asked.
    #[test]
    fn sustained_runs_at_least_once_and_for_the_load_asked() {
        let scene = Scene::named("hands").expect("built-in scene").with_frames(3);
        let rec = simulate(&scene, 1).expect("simulation").recording;
        let cfg = PipelineConfig::default();
        for secs in [0.0, f64::NAN, -1.0] {
            let (mean, runs, _) = sustained(&rec, &cfg, secs).unwrap();
            assert_eq!(runs, 1, "{secs}");
            assert!(mean > 0.0 && mean.is_finite(), "{secs}: {mean}");
        }
        let t = Instant::now();
        let (mean, runs, lasted) = sustained(&rec, &cfg, 0.25).unwrap();
        assert!(lasted >= 0.25 && t.elapsed().as_secs_f64() >= lasted, "ran for the load asked");
        assert!(runs >= 1 && mean > 0.0 && mean <= t.elapsed().as_secs_f64());
    }
}
