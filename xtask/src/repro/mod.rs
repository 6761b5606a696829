//! `cargo xtask repro`: the paper's experiment (Table 1: five clustering
//! algorithms x four scenarios x accuracy, precision, recall, F1), regenerated
//! on every labelled dataset evtrack has, plus tracking metrics beyond the
//! paper, run times and the paper's figures.
//!
//! Datasets:
//! 1. DVSMOTION20 hands, when `data/dvsmotion20/Hands_sequence.mat` and a
//!    labels file `data/dvsmotion20/Hands_gt.csv` (made with `evtrack label`
//!    from hand-drawn masks; the paper's masks are not public) are present;
//! 2. the simulated `hands` scene at DVSMOTION20 size with several seeds
//!    (mean and spread), the `cars` and `crowd` scenes;
//! 3. the real DAVIS346 street recording of the `aedat` crate (unlabelled:
//!    clusters, tracks and run time only).
//!
//! Output under `docs/results/` (see its README.md, written by this command).
//! Everything is deterministic except the run times, which are kept in their
//! own files (`runtimes.*`, `street.md`). The reduced run (`--quick`, used by
//! the freshness test) writes `docs/results/quick/` and is also written by
//! every full run, so a test can regenerate it and compare.

pub mod figures;
pub mod paper;
mod tables;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use evtrack_core::{ObjectState, Recording};
use evtrack_eval::{MetricsReport, TrackingParams, score_labels, score_tracks};
use evtrack_sim::{Scene, simulate};
use evtrack_track::config::parse_algorithm;
use evtrack_track::{Approach, DenoiseChoice, PipelineConfig, run};

pub(crate) use tables::write_text;
pub use tables::{Cell, DatasetResult};

/// What to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Reduced sizes (scenes at 87 x 65, one seed, no figures, no street recording).
    pub quick: bool,
    /// Output directory (`docs/results` or `docs/results/quick`).
    pub out: PathBuf,
    /// Workspace root (for `data/`).
    pub root: PathBuf,
}

/// A labelled recording.
pub struct Labelled {
    /// The recording.
    pub recording: Recording,
    /// True id per event (0 = noise).
    pub truth: Vec<u32>,
    /// True trajectories, when known.
    pub truth_tracks: Option<Vec<ObjectState>>,
}

/// A dataset: one or several labelled recordings (seeds) scored together.
pub struct Dataset {
    /// File stem of its outputs.
    pub key: String,
    /// Title of its table.
    pub title: String,
    /// How it was made.
    pub description: String,
    /// Its recordings (one per seed).
    pub runs: Vec<Labelled>,
}

impl Dataset {
    /// Number of distinct objects in the ground truth (at least 1).
    pub fn objects(&self) -> usize {
        let mut ids: Vec<u32> = self.runs.iter().flat_map(|l| l.truth.iter().copied()).filter(|&l| l != 0).collect();
        ids.sort_unstable();
        ids.dedup();
        ids.len().max(1)
    }
}

/// Seeds of the simulated hands scene in the full run.
pub const HANDS_SEEDS: [u64; 3] = [1, 2, 3];
/// Resolution of every simulated scene in the quick run: the whole scene
/// (all frames, every crossing) scaled down to a quarter of the DAVIS346 side
/// lengths, about 1/16 of the events. `--frames` would keep only the start of
/// each scene, before the crossings.
pub const QUICK_RESOLUTION: (u16, u16) = (87, 65);

/// The simulated datasets.
pub fn simulated(quick: bool) -> Result<Vec<Dataset>> {
    let mut out = Vec::new();
    let hands_seeds: &[u64] = if quick { &HANDS_SEEDS[..1] } else { &HANDS_SEEDS };
    for (name, seeds) in [("hands", hands_seeds), ("cars", &[1u64][..]), ("crowd", &[1u64][..])] {
        let mut scene = Scene::named(name).map_err(|e| anyhow::anyhow!("scene {name}: {e}"))?;
        if quick {
            scene = scene.with_resolution(QUICK_RESOLUTION.0, QUICK_RESOLUTION.1);
        }
        let mut runs = Vec::new();
        for &seed in seeds {
            let sim = simulate(&scene, seed).map_err(|e| anyhow::anyhow!("simulating {name} seed {seed}: {e}"))?;
            runs.push(Labelled { truth: sim.labels, truth_tracks: Some(sim.tracks), recording: sim.recording });
        }
        let r = &runs[0].recording;
        let frames = r.aps_timestamps().len();
        let events: usize = runs.iter().map(|l| l.recording.events().len()).sum::<usize>() / runs.len();
        out.push(Dataset {
            key: format!("sim_{name}"),
            title: format!("Simulated `{name}` scene"),
            // (the reduced scenes' size is in the command; the full ones' is given after it)
            description: if quick {
                format!(
                    "`evtrack simulate --scene {name} --resolution {}x{}`, {frames} APS frames, about {events} events \
                     per recording, seeds {seeds:?}",
                    QUICK_RESOLUTION.0, QUICK_RESOLUTION.1
                )
            } else {
                format!(
                    "`evtrack simulate --scene {name}`, {} x {}, {frames} APS frames, about {events} events per \
                     recording, seeds {seeds:?}",
                    r.resolution().width,
                    r.resolution().height
                )
            },
            runs,
        });
    }
    Ok(out)
}

/// DVSMOTION20 hands with a labels file, when both were placed by hand.
pub fn dvsmotion20(root: &Path) -> Result<Option<Dataset>> {
    let dir = root.join("data").join("dvsmotion20");
    let mat = dir.join("Hands_sequence.mat");
    let gt = dir.join("Hands_gt.csv");
    if !mat.is_file() || !gt.is_file() {
        eprintln!(
            "repro: DVSMOTION20 hands skipped: needs {} (see `cargo xtask fetch-fixtures`) and {} (make it with `evtrack label`)",
            mat.display(),
            gt.display()
        );
        return Ok(None);
    }
    let loaded = evtrack_io::read_recording(&mat, &evtrack_io::ReadOptions::default())
        .with_context(|| format!("reading {}", mat.display()))?;
    let rows = evtrack_io::read_labels(&gt).with_context(|| format!("reading {}", gt.display()))?;
    evtrack_io::check_label_rows(&rows, loaded.recording.events(), &gt)
        .with_context(|| format!("against {}", mat.display()))?;
    Ok(Some(Dataset {
        key: "dvsmotion20_hands".into(),
        title: "DVSMOTION20 hands".into(),
        description: format!("{} with labels {}", mat.display(), gt.display()),
        runs: vec![Labelled {
            truth: rows.iter().map(|r| r.label).collect(),
            truth_tracks: None,
            recording: loaded.recording,
        }],
    }))
}

/// The pipeline configuration of one cell of Table 1, with `k` objects (the
/// paper fixes k = 2 for its two hands; here k is the number of objects of the
/// dataset's ground truth).
pub fn config(algorithm: &str, hybrid: bool, denoised: bool, k: usize) -> Result<PipelineConfig> {
    let mut c = PipelineConfig::default();
    c.tracker.clusters = evtrack_track::config::parse_clusters(&k.to_string())?;
    c.cluster = evtrack_cluster::ClusterParams::new(parse_algorithm(algorithm)?);
    c.tracker.approach = if hybrid { Approach::Hybrid } else { Approach::Regular };
    if !denoised {
        c.denoise = DenoiseChoice::None;
    }
    Ok(c)
}

/// Scores one cell of Table 1 (a scenario and an algorithm) on a dataset.
fn score_cell(ds: &Dataset, si: usize, ai: usize) -> Result<Cell> {
    let (_, hybrid, denoised) = paper::SCENARIOS[si];
    let alg = paper::ALGORITHMS[ai];
    let cfg = config(alg, hybrid, denoised, ds.objects())?;
    let mut reports = Vec::new();
    let mut seconds = 0.0;
    let mut events = 0usize;
    for l in &ds.runs {
        let t0 = Instant::now();
        let out = run(&l.recording, &cfg).with_context(|| format!("{} {alg} scenario {si}", ds.key))?;
        seconds += t0.elapsed().as_secs_f64();
        events += l.recording.events().len();
        let labels = score_labels(&l.truth, &out.labels, &out.frames())?;
        let tracking = match &l.truth_tracks {
            Some(t) => Some(score_tracks(t, &out.tracks(), &TrackingParams::default())?),
            None => None,
        };
        reports.push(MetricsReport::new(&labels, tracking));
    }
    eprintln!(
        "repro: {:<18} {:<32} {:<9} acc {:6.2} %  ({:.2} s)",
        ds.key,
        paper::SCENARIOS[si].0,
        alg,
        100.0 * mean(reports.iter().map(|r| r.accuracy)),
        seconds
    );
    Ok(Cell::from_reports(si, ai, &reports, seconds, events))
}

/// Scores every cell of Table 1 on a dataset. Cells are independent and run
/// on all cores (each cell on one thread); the results do not depend on the
/// number of threads.
pub fn score_dataset(ds: &Dataset) -> Result<DatasetResult> {
    let jobs: Vec<(usize, usize)> =
        (0..paper::SCENARIOS.len()).flat_map(|s| (0..paper::ALGORITHMS.len()).map(move |a| (s, a))).collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(jobs.len()).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut slots: Vec<Option<Result<Cell>>> = (0..jobs.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(si, ai)) = jobs.get(i) else { break };
                        done.push((i, score_cell(ds, si, ai)));
                    }
                    done
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().expect("a repro thread panicked") {
                slots[i] = Some(r);
            }
        }
    });
    let cells = slots.into_iter().map(|c| c.expect("every cell was scored")).collect::<Result<Vec<_>>>()?;
    Ok(DatasetResult { key: ds.key.clone(), title: ds.title.clone(), description: ds.description.clone(), cells })
}

pub(crate) fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = it.collect();
    if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
}

/// Runs the reproduction and writes its files.
pub fn repro(opts: &Options) -> Result<()> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&opts.out).with_context(|| format!("creating {}", opts.out.display()))?;
    let mut datasets = Vec::new();
    if !opts.quick {
        datasets.extend(dvsmotion20(&opts.root)?);
    }
    datasets.extend(simulated(opts.quick)?);
    let mut results = Vec::new();
    for ds in &datasets {
        let r = score_dataset(ds)?;
        tables::write_dataset(&opts.out, &r, !opts.quick)?;
        results.push(r);
    }
    if !opts.quick {
        tables::write_runtimes(&opts.out, &results)?;
        let street = figures::street(&opts.root, &opts.out)?;
        figures::all(&datasets, &results, &opts.out)?;
        tables::write_index(&opts.out, &results, street.as_deref())?;
    }
    eprintln!("repro: wrote {} in {:.1} s", opts.out.display(), t0.elapsed().as_secs_f64());
    Ok(())
}

/// The `[--quick] [--out DIR]` arguments of `cargo xtask repro` and `roc` (`cmd` names the
/// command in errors).
pub fn quick_and_out(cmd: &str, args: &[String]) -> Result<(bool, Option<PathBuf>)> {
    let mut quick = false;
    let mut out = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--out" => out = Some(PathBuf::from(it.next().context("--out needs a directory")?)),
            other => bail!("{cmd}: unknown argument '{other}' (expected --quick, --out DIR)"),
        }
    }
    Ok((quick, out))
}

/// `cargo xtask repro [--quick] [--out DIR]`.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let (quick, out) = quick_and_out("repro", args)?;
    let results = root.join("docs").join("results");
    if quick {
        repro(&Options { quick: true, out: out.unwrap_or(results.join("quick")), root: root.to_path_buf() })
    } else {
        let out = out.unwrap_or(results);
        repro(&Options { quick: false, out: out.clone(), root: root.to_path_buf() })?;
        // The reduced run, compared by the freshness test.
        repro(&Options { quick: true, out: out.join("quick"), root: root.to_path_buf() })
    }
}
