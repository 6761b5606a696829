//! Tables of the reproduction: Markdown laid out like the paper's Table 1 with
//! the paper's figures beside ours, and CSV of the same.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use evtrack_eval::MetricsReport;

use super::paper::{ALGORITHMS, METRICS, SCENARIOS, TABLE1};

/// Mean and population standard deviation over seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (0 for one seed).
    pub std: f64,
}

impl Stat {
    fn of(v: &[f64]) -> Stat {
        let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Stat { mean: f64::NAN, std: f64::NAN };
        }
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64;
        Stat { mean: m, std: var.sqrt() }
    }
}

/// One cell of Table 1 (a scenario and an algorithm) on one dataset.
#[derive(Debug, Clone)]
pub struct Cell {
    /// Index into [`SCENARIOS`].
    pub scenario: usize,
    /// Index into [`ALGORITHMS`].
    pub algorithm: usize,
    /// Accuracy, precision, recall, F1 (macro), in percent, in [`METRICS`] order.
    pub paper_metrics: [Stat; 4],
    /// Mean per-window accuracy (ids matched per window), percent.
    pub per_window_accuracy: Stat,
    /// Id switches counted from the labels.
    pub id_switches_labels: Stat,
    /// MOTA in percent (when true tracks are known).
    pub mota: Option<Stat>,
    /// IDF1 in percent (when true tracks are known).
    pub idf1: Option<Stat>,
    /// Id switches of the tracks (CLEAR MOT).
    pub id_switches_tracks: Option<Stat>,
    /// Seconds of pipeline time, all seeds together.
    pub seconds: f64,
    /// Events processed, all seeds together.
    pub events: usize,
}

impl Cell {
    /// Aggregates the reports of one cell over seeds.
    pub fn from_reports(scenario: usize, algorithm: usize, r: &[MetricsReport], seconds: f64, events: usize) -> Cell {
        let pct = |f: &dyn Fn(&MetricsReport) -> f64| Stat::of(&r.iter().map(|x| 100.0 * f(x)).collect::<Vec<_>>());
        let tr = |f: &dyn Fn(&evtrack_eval::TrackingMetrics) -> Option<f64>| {
            if r.iter().all(|x| x.tracking.is_some()) {
                Some(Stat::of(&r.iter().filter_map(|x| x.tracking.as_ref().and_then(f)).collect::<Vec<_>>()))
            } else {
                None
            }
        };
        Cell {
            scenario,
            algorithm,
            paper_metrics: [
                pct(&|x| x.accuracy),
                pct(&|x| x.precision_macro),
                pct(&|x| x.recall_macro),
                pct(&|x| x.f1_macro),
            ],
            per_window_accuracy: pct(&|x| x.per_window_accuracy_mean),
            id_switches_labels: Stat::of(&r.iter().map(|x| x.id_switches as f64).collect::<Vec<_>>()),
            mota: tr(&|t| t.mota.map(|v| 100.0 * v)),
            idf1: tr(&|t| t.idf1.map(|v| 100.0 * v)),
            id_switches_tracks: tr(&|t| Some(t.id_switches as f64)),
            seconds,
            events,
        }
    }
}

/// All cells of one dataset.
#[derive(Debug, Clone)]
pub struct DatasetResult {
    /// File stem.
    pub key: String,
    /// Title.
    pub title: String,
    /// How it was made.
    pub description: String,
    /// The 20 cells.
    pub cells: Vec<Cell>,
}

impl DatasetResult {
    /// The cell of a scenario and an algorithm.
    pub fn cell(&self, scenario: usize, algorithm: usize) -> &Cell {
        self.cells.iter().find(|c| c.scenario == scenario && c.algorithm == algorithm).expect("all cells are scored")
    }

    /// The cell with the best accuracy.
    pub fn best(&self) -> &Cell {
        self.cells
            .iter()
            .max_by(|a, b| a.paper_metrics[0].mean.total_cmp(&b.paper_metrics[0].mean))
            .expect("cells exist")
    }
}

fn fmt_stat(s: Stat) -> String {
    if !s.mean.is_finite() {
        "n/a".into()
    } else if s.std > 0.0 {
        format!("{:.2} ± {:.2}", s.mean, s.std)
    } else {
        format!("{:.2}", s.mean)
    }
}

fn fmt_count(s: Stat) -> String {
    if !s.mean.is_finite() {
        "n/a".into()
    } else if s.std > 0.0 {
        format!("{:.1} ± {:.1}", s.mean, s.std)
    } else {
        format!("{:.0}", s.mean)
    }
}

/// Display names of the algorithms.
pub const ALGORITHM_TITLES: [&str; 5] = ["k-means", "BIRCH", "minibatch k-means", "CURE", "GMM"];

/// The deterministic Markdown of a dataset (no run times).
pub fn markdown(r: &DatasetResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {}\n\n{}.\n", r.title, r.description);
    let _ = writeln!(
        s,
        "Per-event scores in percent, ids matched once for the whole recording (Hungarian); precision, recall \
         and F1 are macro averages over the classes (noise included; a predicted id matched to no true object \
         is a class with precision and recall 0). Each cell: ours (paper's Table 1, DVSMOTION20 hands). With \
         several seeds: mean ± standard deviation. The scenarios are the paper's: regular (every window \
         clustered alone) or hybrid (warm starts from the previous centroids, tracking through overlaps), \
         \"with noise\" (no noise removal) or \"without noise\" (after DBSCAN noise removal).\n"
    );
    let _ = write!(s, "| scenario | metric |");
    for a in ALGORITHM_TITLES {
        let _ = write!(s, " {a} |");
    }
    let _ = writeln!(s, "\n|---|---|---|---|---|---|---|");
    for (si, (sname, _, _)) in SCENARIOS.iter().enumerate() {
        for (mi, m) in METRICS.iter().enumerate() {
            let _ = write!(s, "| {} | {m} |", if mi == 0 { sname } else { "" });
            for (ai, paper) in TABLE1[si][mi].iter().enumerate() {
                let c = r.cell(si, ai);
                let _ = write!(s, " {} ({paper:.2}) |", fmt_stat(c.paper_metrics[mi]));
            }
            let _ = writeln!(s);
        }
    }
    let b = r.best();
    let _ = writeln!(
        s,
        "\nBest: {} with {}, accuracy {} % (the paper's best: BIRCH, hybrid without noise, 95.35 %).\n",
        ALGORITHM_TITLES[b.algorithm],
        SCENARIOS[b.scenario].0.to_lowercase(),
        fmt_stat(b.paper_metrics[0])
    );
    let _ = writeln!(
        s,
        "## Beyond the paper\n\nPer-window accuracy: the unweighted mean over windows of the accuracy with ids \
         matched separately in each window (it forgives id swaps, and counts a sparse window as much as a busy \
         one, so it can be below the whole-recording accuracy). \
         Label id switches: changes of the majority predicted id of a true object between windows. MOTA, IDF1 and \
         track id switches: CLEAR MOT / identity metrics of the tracks against the true trajectories (centroid \
         match threshold {} px).\n",
        evtrack_eval::TrackingParams::default().match_threshold_px
    );
    let _ = writeln!(s, "| scenario | algorithm | per-window acc. | label id sw. | MOTA | IDF1 | track id sw. |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (si, (sname, _, _)) in SCENARIOS.iter().enumerate() {
        for (ai, a) in ALGORITHM_TITLES.iter().enumerate() {
            let c = r.cell(si, ai);
            let o = |x: Option<Stat>, f: fn(Stat) -> String| x.map_or("n/a".to_string(), f);
            let _ = writeln!(
                s,
                "| {} | {a} | {} | {} | {} | {} | {} |",
                if ai == 0 { sname } else { "" },
                fmt_stat(c.per_window_accuracy),
                fmt_count(c.id_switches_labels),
                o(c.mota, fmt_stat),
                o(c.idf1, fmt_stat),
                o(c.id_switches_tracks, fmt_count),
            );
        }
    }
    s
}

/// The deterministic CSV of a dataset (no run times).
pub fn csv(r: &DatasetResult) -> String {
    let mut s = String::from("dataset,scenario,algorithm,metric,mean,std,paper\n");
    for c in &r.cells {
        let sc = SCENARIOS[c.scenario].0;
        let al = ALGORITHMS[c.algorithm];
        for (mi, m) in METRICS.iter().enumerate() {
            let st = c.paper_metrics[mi];
            let _ = writeln!(
                s,
                "{},{sc},{al},{m},{:.4},{:.4},{:.2}",
                r.key, st.mean, st.std, TABLE1[c.scenario][mi][c.algorithm]
            );
        }
        let mut extra = vec![
            ("per_window_accuracy", Some(c.per_window_accuracy)),
            ("label_id_switches", Some(c.id_switches_labels)),
        ];
        extra.extend([("MOTA", c.mota), ("IDF1", c.idf1), ("track_id_switches", c.id_switches_tracks)]);
        for (m, st) in extra {
            if let Some(st) = st {
                let _ = writeln!(s, "{},{sc},{al},{m},{:.4},{:.4},", r.key, st.mean, st.std);
            }
        }
    }
    s
}

pub(crate) fn write_text(path: &Path, text: &str) -> Result<()> {
    evtrack_io::atomic_write(path, |w| std::io::Write::write_all(w, text.as_bytes()))?;
    Ok(())
}

/// Writes `KEY.md` and `KEY.csv`.
pub fn write_dataset(dir: &Path, r: &DatasetResult, _full: bool) -> Result<()> {
    write_text(&dir.join(format!("{}.md", r.key)), &markdown(r))?;
    write_text(&dir.join(format!("{}.csv", r.key)), &csv(r))
}

/// Writes `runtimes.md` and `runtimes.csv` (these vary from run to run).
pub fn write_runtimes(dir: &Path, results: &[DatasetResult]) -> Result<()> {
    let mut md = String::from(
        "# Run times\n\nWhole pipeline (framing, noise removal, clustering, tracking, labels), one core, this \
         machine; all seeds of a dataset together. These figures vary from run to run; they are the only \
         files of `cargo xtask repro` that do.\n\n| dataset | scenario | algorithm | seconds | M events/s |\n|---|---|---|---|---|\n",
    );
    let mut csv = String::from("dataset,scenario,algorithm,seconds,events,events_per_second\n");
    for r in results {
        for c in &r.cells {
            let eps = c.events as f64 / c.seconds.max(1e-9);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.2} | {:.1} |",
                r.key,
                SCENARIOS[c.scenario].0,
                ALGORITHM_TITLES[c.algorithm],
                c.seconds,
                eps / 1e6
            );
            let _ = writeln!(
                csv,
                "{},{},{},{:.4},{},{:.0}",
                r.key, SCENARIOS[c.scenario].0, ALGORITHMS[c.algorithm], c.seconds, c.events, eps
            );
        }
    }
    write_text(&dir.join("runtimes.md"), &md)?;
    write_text(&dir.join("runtimes.csv"), &csv)
}

/// Writes `README.md`, the index of the results.
pub fn write_index(dir: &Path, results: &[DatasetResult], street: Option<&str>) -> Result<()> {
    let mut s = String::from(
        "# Results of `cargo xtask repro`\n\nGenerated by `cargo xtask repro` (do not edit by hand). The paper's \
         Table 1 (Ghorab et al., DVSMOTION20 hands) is regenerated on every labelled dataset available here: \
         five clustering algorithms x four scenarios (regular or hybrid, without or with DBSCAN noise removal). \
         DVSMOTION20 itself cannot be downloaded on our machines and its masks were never published: its table \
         appears only when the recording and a labels file have been placed in `data/dvsmotion20/`.\n\n\
         `quick/` holds the reduced run (scenes scaled to 87 x 65, one seed) that `cargo test` regenerates and compares \
         (xtask/tests/results_fresh.rs); the full run is the one in this directory.\n\n## Datasets\n\n",
    );
    for r in results {
        let b = r.best();
        let h = r.cell(3, 0);
        let _ = writeln!(
            s,
            "- [{}]({}.md) ([CSV]({}.csv)): best accuracy {} % ({}, {}); hybrid without noise, k-means: {} %.",
            r.title,
            r.key,
            r.key,
            fmt_stat(b.paper_metrics[0]),
            ALGORITHM_TITLES[b.algorithm],
            SCENARIOS[b.scenario].0.to_lowercase(),
            fmt_stat(h.paper_metrics[0]),
        );
    }
    if let Some(st) = street {
        let _ = writeln!(s, "- [Real DAVIS346 street recording](street.md) (unlabelled): {st}");
    }
    let _ = writeln!(
        s,
        "\n[Run times](runtimes.md) of every cell.\n\n[Denoising ROC sweep](denoise_roc.md) ([CSV](denoise_roc.csv), figures \
         `figures/denoise_roc_<scene>.png`): signal and noise kept by every filter and the DBSCAN step per parameter \
         value, written by `cargo xtask roc`.\n\n## Figures\n"
    );
    for (f, what) in super::figures::FIGURES {
        let _ = writeln!(s, "- `figures/{f}`: {what}");
    }
    write_text(&dir.join("README.md"), &s)
}
