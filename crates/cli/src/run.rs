//! `evtrack run`: the hybrid method end to end on a recording (or on a
//! built-in simulated scene), writing labels.csv, tracks.csv and summary.json.

use std::io::IsTerminal as _;
use std::path::PathBuf;

use anyhow::{Context, bail};
use evtrack_io::{
    OutFormat, commit_all, stage_labels_while, stage_write, write_labels, write_recording, write_tracks_to,
};
use evtrack_track::{ConfigFile, DenoiseFile, PipelineConfig, RunOutput, run_with_sink};
use serde_json::json;

/// Frames of the built-in scene when no input is given (a few seconds of work).
pub const BUILTIN_FRAMES: u32 = 60;

/// The options of `evtrack run` (its help text is on the subcommand in `main.rs`).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input recording (MAT v5/v7/v7.3 davis struct, AEDAT4, Prophesee RAW EVT 2.0/3.0, text or CSV).
    /// Without it, the built-in `hands` scene is simulated.
    pub input: Option<PathBuf>,
    /// How to read the input (overrides of what the reader detects).
    #[command(flatten)]
    pub read: crate::info::ReadArgs,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR", required_unless_present = "print_config")]
    pub out: Option<PathBuf>,
    /// Print the configuration the run would use (the defaults, then --config, then the options
    /// given) as TOML with every key that applies set (with --denoise none, no DBSCAN keys), and
    /// exit: a starting point for a --config file.
    #[arg(long)]
    pub print_config: bool,
    /// Clustering algorithm: kmeans, minibatch, gmm, birch or cure. Default: kmeans.
    #[arg(long, value_name = "NAME")]
    pub algorithm: Option<String>,
    /// hybrid (warm starts + tracking through overlaps) or regular (each window alone). Default: hybrid.
    #[arg(long, value_name = "MODE")]
    pub mode: Option<String>,
    /// Noise removal: dbscan (paper: drop DBSCAN noise), dbscan-core (reference: keep core points) or none.
    /// Default: dbscan (elbow eps raised to the lattice floor, MinPts 10).
    #[arg(long, value_name = "METHOD")]
    pub denoise: Option<String>,
    /// Number of objects K (at most 64), or auto (silhouette, 1 to 6), or auto:MIN-MAX. Default: 2.
    #[arg(long, value_name = "K|auto")]
    pub clusters: Option<String>,
    /// Windows: aps, aps-drop-tail, time:US or count:N. Default: aps, or time:33000 for a recording
    /// without APS frames.
    #[arg(long, value_name = "RULE")]
    pub window: Option<String>,
    /// Pipeline configuration TOML: every key is optional (--print-config prints them all, with
    /// the values this run would use); options given here override it.
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Seed of every random choice (and of the simulated scene without IN). Default: 0.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Scene simulated without IN: hands, cars, crowd, empty (background noise only) or a scene
    /// file (.toml, as `evtrack simulate --save-scene` writes).
    #[arg(long, value_name = "NAME|FILE.toml", default_value = "hands", conflicts_with = "input")]
    pub scene: String,
    /// Frames of the simulated scene (25 per second in the built-in ones; a scene of more than
    /// 100 M events is refused). Default: 60 for a built-in scene, a scene file's own.
    #[arg(long, value_name = "N", conflicts_with = "input", value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: Option<u32>,
    /// Threads in all: the tracker's thread and N - 1 more, which share the framing and noise
    /// removal of the windows ahead of it (and, with --clusters auto, the candidates' fits);
    /// 1 runs everything on one core. The output is the same for any number. Default: the
    /// cores available (at most 8).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: Option<u16>,
}

/// The default of `--threads`: the cores available to this process, at most 8.
fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// Builds the configuration: defaults, then the file, then the options.
pub fn config_from(args: &Args) -> anyhow::Result<PipelineConfig> {
    let mut cfg = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading the config {}", p.display()))?;
            PipelineConfig::from_toml(&text).with_context(|| format!("in the config {}", p.display()))?
        }
        None => PipelineConfig::default(),
    };
    // each option applied alone, so that an error names it
    let file = ConfigFile::default;
    let options = [
        ("--window", args.window.clone(), ConfigFile { window: args.window.clone(), ..file() }),
        ("--algorithm", args.algorithm.clone(), ConfigFile { algorithm: args.algorithm.clone(), ..file() }),
        ("--mode", args.mode.clone(), ConfigFile { mode: args.mode.clone(), ..file() }),
        ("--clusters", args.clusters.clone(), ConfigFile { clusters: args.clusters.clone(), ..file() }),
        ("--seed", args.seed.map(|s| s.to_string()), ConfigFile { seed: args.seed, ..file() }),
        (
            "--denoise",
            args.denoise.clone(),
            ConfigFile {
                denoise: args.denoise.as_ref().map(|m| DenoiseFile { method: Some(m.clone()), ..Default::default() }),
                ..file()
            },
        ),
    ];
    for (name, value, over) in options {
        if let Some(v) = value {
            cfg.apply(&over).with_context(|| format!("in the option {name} {v}"))?;
        }
    }
    cfg.threads = args.threads.map_or_else(default_threads, usize::from);
    Ok(cfg)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = config_from(&args)?;
    if args.print_config {
        // (the rules that follow the noise removal are left out unless set, so that they still
        // follow it when the file's denoise.method is changed)
        println!(
            "# evtrack run configuration (read by --config; every key optional). Unset, tracker.min_adjacent and \
             tracker.stray_px\n# follow denoise.method: 0.5 and 3.0 after noise removal, 0 (off) with \"none\"."
        );
        print!("{}", cfg.to_toml());
        return Ok(());
    }
    let Some(out_dir) = &args.out else { bail!("--out DIR is needed (the output directory)") };
    if let Some(input) = &args.input {
        for name in ["labels.csv", "tracks.csv", "summary.json"] {
            crate::outputs::refuse_overwriting_inputs("--out", &out_dir.join(name), &[input])?;
        }
    }
    // the output directory is made once the input is known to be good (a bad input leaves no
    // empty directory behind); what cannot become one is refused first
    crate::outputs::refuse_a_non_directory("--out", out_dir)?;
    let make_out = || {
        std::fs::create_dir_all(out_dir).with_context(|| format!("creating the output directory {}", out_dir.display()))
    };

    if args.input.is_none() && args.read.options() != evtrack_io::ReadOptions::default() {
        anyhow::bail!(
            "--time-unit, --coordinate-base, --resolution, --polarity, --input-format and --sort say how to read an \
             input file, and none was given (the built-in scene is simulated)"
        );
    }
    let (rec, truth, input_desc, read_s) = match &args.input {
        Some(p) => {
            let t = std::time::Instant::now();
            let loaded = crate::info::load_checked(p, &args.read)?;
            let read_s = t.elapsed().as_secs_f64();
            if loaded.recording.aps_timestamps().is_empty()
                && matches!(cfg.window, evtrack_core::WindowRule::Aps { .. })
            {
                if let Some(w) = &args.window {
                    bail!(
                        "{}: the recording has no APS frame timestamps, so --window {w} makes no window; give \
                         --window time:US or count:N",
                        p.display()
                    );
                }
                cfg.window = crate::info::default_window(p, &loaded.recording);
            }
            crate::info::check_window_count(p, &loaded.recording, &cfg.window)?;
            make_out()?;
            (loaded.recording, None, p.display().to_string(), Some(read_s))
        }
        None => {
            let (scene, from_file) = crate::simulate::scene_from(&args.scene)?;
            let scene = match (args.frames, from_file) {
                (Some(f), _) => scene.with_frames(f),
                (None, false) => scene.with_frames(BUILTIN_FRAMES),
                (None, true) => scene,
            };
            scene.validate().with_context(|| format!("scene {}", args.scene))?;
            crate::simulate::check_size(&scene)?;
            let sim = evtrack_sim::simulate(&scene, cfg.seed)?;
            make_out()?;
            let what = if from_file { "scene file" } else { "built-in scene" };
            let desc = format!("{what} {} ({} frames, seed {})", args.scene, scene.frames, cfg.seed);
            eprintln!("no input given: simulating the {desc}");
            // (a fixed k other than the number of objects the scene shows scores the k, not the
            // tracker)
            let shown = sim.labels.iter().filter(|&&l| l != 0).collect::<std::collections::HashSet<_>>().len();
            if let evtrack_track::ClusterCount::Fixed(k) = cfg.tracker.clusters
                && k != shown
            {
                eprintln!(
                    "warning: the scene shows {shown} objects in its {} frames and --clusters is {k}: give --clusters \
                     {shown} (or auto) to track them all",
                    scene.frames
                );
            }
            let scene_path = out_dir.join("scene.mat");
            write_recording(&scene_path, &sim.recording, OutFormat::MatV7)
                .with_context(|| format!("writing {}", scene_path.display()))?;
            let truth_path = out_dir.join("truth_labels.csv");
            write_labels(&truth_path, sim.label_rows()).with_context(|| format!("writing {}", truth_path.display()))?;
            (sim.recording, Some(sim.labels), desc, None)
        }
    };

    let n_events = rec.events().len();
    let bar = indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} windows {elapsed_precise} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // labels.csv is written while the run goes on (after every window, the rows of the events
    // whose labels are final); it, tracks.csv and summary.json are staged beside their
    // destinations and appear together at the end: a failure on the way leaves a previous run's
    // set whole
    let labels_path = out_dir.join("labels.csv");
    let staged = stage_labels_while(&labels_path, |sink| -> anyhow::Result<RunOutput> {
        let out = run_with_sink(&rec, &cfg, &mut |p| {
            bar.set_length(p.windows_total as u64);
            bar.set_position(p.windows_done as u64);
            sink.push_runs(p.label_row_runs(&rec, sink.rows_written()))
        })?;
        // (the events after the last window, or all of them without a window)
        // (a write error, if any, is reported by the staging)
        let _ = sink.push_runs(out.label_row_runs(&rec, sink.rows_written()));
        Ok(out)
    });
    bar.finish_and_clear();
    let (out, labels_staged) =
        staged.with_context(|| format!("running the pipeline and writing {}", labels_path.display()))?;
    let tracks_path = out_dir.join("tracks.csv");
    let tracks_staged = stage_write(&tracks_path, |w| write_tracks_to(w, &out.tracks()))
        .with_context(|| format!("writing {}", tracks_path.display()))?;

    let accuracy = match &truth {
        Some(t) => {
            let r = evtrack_eval::score_labels(t, &out.labels, &out.frames())?;
            println!(
                "per-event accuracy {:.2} % (one id matching for the whole run; {:.2} % with per-window matching), \
                 macro F1 {:.3}, id switches {}",
                100.0 * r.whole_recording.accuracy,
                100.0 * r.per_window.accuracy,
                r.whole_recording.f1_macro,
                r.id_switches
            );
            Some(json!({
                "accuracy": r.whole_recording.accuracy,
                "accuracy_per_window_matching": r.per_window.accuracy,
                "f1_macro": r.whole_recording.f1_macro,
                "f1_weighted": r.whole_recording.f1_weighted,
                "precision_macro": r.whole_recording.precision_macro,
                "recall_macro": r.whole_recording.recall_macro,
                "id_switches": r.id_switches,
            }))
        }
        None => None,
    };
    let summary = summary_json(&cfg, &out, n_events, &input_desc, read_s, accuracy);
    let summary_path = out_dir.join("summary.json");
    let summary_staged = crate::outputs::stage_json(&summary_path, &summary)?;
    // (each error names its file)
    commit_all([labels_staged, tracks_staged, summary_staged])?;
    // (without an input, the simulated scene's files too)
    let scene_files = match &args.input {
        None => format!(
            " (and the scene: {}, {})",
            out_dir.join("scene.mat").display(),
            out_dir.join("truth_labels.csv").display()
        ),
        Some(_) => String::new(),
    };
    println!(
        "{} events, {} window{} in {:.3} s ({:.2} M events/s, writing labels.csv included); wrote {}, {}, {}{scene_files}",
        n_events,
        out.windows.len(),
        if out.windows.len() == 1 { "" } else { "s" },
        out.timings.total_s,
        out.events_per_second() / 1e6,
        labels_path.display(),
        tracks_path.display(),
        summary_path.display()
    );
    if out.windows.is_empty() {
        bail!("the recording gave no window (no events?)");
    }
    Ok(())
}

fn summary_json(
    cfg: &PipelineConfig,
    out: &RunOutput,
    n_events: usize,
    input: &str,
    read_s: Option<f64>,
    accuracy: Option<serde_json::Value>,
) -> serde_json::Value {
    let t = &out.timings;
    let per_window: Vec<serde_json::Value> = out
        .windows
        .iter()
        .map(|w| {
            json!({
                "index": w.index,
                "t_start_us": w.t_start_us,
                "t_end_us": w.t_end_us,
                "events": w.events,
                "pixels": w.pixels,
                "points": w.points,
                "events_kept": w.events_kept,
                "eps": w.eps,
                "eps_fallback": w.eps_fallback,
                "objects": w.objects.iter().zip(&w.counts).map(|(o, c)| json!({
                    "id": o.id, "mode": o.mode.as_str(), "points": c,
                })).collect::<Vec<_>>(),
                "overlaps": w.overlaps.iter().map(|p| json!([p.a, p.b, p.ratio])).collect::<Vec<_>>(),
                "ended": w.ended,
            })
        })
        .collect();
    let eps: Vec<Option<f64>> = out.windows.iter().map(|w| w.eps).collect();
    json!({
        "input": input,
        // as run: the scatter test's threshold resolved from the noise removal
        "parameters": PipelineConfig { tracker: cfg.tracker_params(), ..cfg.clone() }.to_file(),
        "threads": cfg.threads,
        "events": n_events,
        "windows": out.windows.len(),
        "seconds": {
            // reading the input file (not in the total; null for the built-in scene)
            "read": read_s,
            "framing": t.framing_s,
            "denoise": t.denoise_s,
            "clustering": t.clustering_s,
            "tracking": t.tracking_s,
            "labels": t.labels_s,
            // writing labels.csv during the run (included in the total)
            "labels_csv": t.sink_s,
            "total": t.total_s,
        },
        "events_per_second": out.events_per_second(),
        "eps": eps,
        "accuracy": accuracy,
        "per_window": per_window,
    })
}
