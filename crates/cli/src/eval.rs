//! `evtrack eval`: score predicted labels (and optionally tracks) against ground truth.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use evtrack_eval::{
    DEFAULT_MATCH_THRESHOLD_PX, LabelReport, MetricsReport, TrackingMetrics, TrackingParams, score_label_rows,
    score_tracks,
};

/// Score predicted per-event labels (and tracks) against ground truth.
///
/// Both label files (`t_us,x,y,p,frame,label`) must hold the same events in
/// the same order; windows are taken from the ground truth. Predicted ids are
/// matched to true ids by an optimal one-to-one assignment, once for the whole
/// recording (the headline accuracy; it penalises id swaps) and once per
/// window. Noise (label 0) is a class and is always matched to noise.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Predicted labels CSV (`evtrack track` output).
    #[arg(long, value_name = "CSV")]
    pub pred: PathBuf,
    /// Ground-truth labels CSV (simulator or `evtrack label` output).
    #[arg(long, value_name = "CSV")]
    pub gt: PathBuf,
    /// Predicted tracks CSV (`frame,id,mode,cx,cy,vx,vy,hull`); needs --gt-tracks.
    #[arg(long, value_name = "CSV", requires = "gt_tracks")]
    pub tracks: Option<PathBuf>,
    /// Ground-truth tracks CSV; needs --tracks.
    #[arg(long, value_name = "CSV", requires = "tracks")]
    pub gt_tracks: Option<PathBuf>,
    /// Print the full report as JSON on stdout instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Centroid distance (pixels) up to which a predicted and a true object may be matched in a window.
    #[arg(long, value_name = "PX", default_value_t = DEFAULT_MATCH_THRESHOLD_PX)]
    pub match_threshold: f64,
}

/// Entry point.
pub fn run(args: Args) -> anyhow::Result<()> {
    let pred = evtrack_io::read_labels(&args.pred).with_context(|| "reading the predicted labels (--pred)")?;
    let gt = evtrack_io::read_labels(&args.gt).with_context(|| "reading the ground-truth labels (--gt)")?;
    for (rows, path, what) in [(&pred, &args.pred, "--pred"), (&gt, &args.gt, "--gt")] {
        check_id_count(rows, path, what)?;
    }
    let report = score_label_rows(&gt, &pred).with_context(|| {
        format!("scoring {} (prediction) against {} (ground truth)", args.pred.display(), args.gt.display())
    })?;
    if let Some(i) = pred.iter().zip(&gt).position(|(a, b)| a.frame != b.frame) {
        let n = pred.iter().zip(&gt).filter(|(a, b)| a.frame != b.frame).count();
        tracing::warn!(
            "{n} events have a different window index in {} than in {} (first: event row {}, {} vs {}); \
             the ground truth's windows are used",
            args.pred.display(),
            args.gt.display(),
            i + 1,
            pred[i].frame,
            gt[i].frame
        );
    }

    let tracking = match (&args.tracks, &args.gt_tracks) {
        (Some(p), Some(g)) => {
            let pt = evtrack_io::read_tracks(p).with_context(|| "reading the predicted tracks (--tracks)")?;
            let gtt = evtrack_io::read_tracks(g).with_context(|| "reading the ground-truth tracks (--gt-tracks)")?;
            for (states, path, what) in [(&pt, p, "--tracks"), (&gtt, g, "--gt-tracks")] {
                let ids: std::collections::BTreeSet<u32> = states.iter().map(|o| o.id).collect();
                if ids.len() > MAX_IDS {
                    anyhow::bail!(
                        "{} ({what}): {} distinct object ids, at most {MAX_IDS} are scored (the id matching is cubic \
                         in them)",
                        path.display(),
                        ids.len()
                    );
                }
            }
            let params = TrackingParams { match_threshold_px: args.match_threshold };
            Some(
                score_tracks(&gtt, &pt, &params)
                    .with_context(|| format!("scoring tracks {} against {}", p.display(), g.display()))?,
            )
        }
        _ => None,
    };

    let metrics = MetricsReport::new(&report, tracking);
    if args.json {
        let text = serde_json::to_string_pretty(&metrics).context("serialising the report")?;
        println!("{text}");
    } else {
        print!("{}", table(&report, metrics.tracking.as_ref(), &args));
    }
    Ok(())
}

/// The most distinct labels a file may hold: the scores keep a dense confusion matrix over the
/// ids and match them in cubic time (51,000 distinct ids aborted on a 21 GB allocation).
pub const MAX_IDS: usize = 1000;

fn check_id_count(rows: &[evtrack_core::LabelRow], path: &std::path::Path, what: &str) -> anyhow::Result<()> {
    let ids: std::collections::BTreeSet<u32> = rows.iter().map(|r| r.label).collect();
    if ids.len() > MAX_IDS {
        anyhow::bail!(
            "{} ({what}): {} distinct labels, at most {MAX_IDS} are scored (one object id per tracked object, 0 for \
             noise); is the `label` column an event index?",
            path.display(),
            ids.len()
        );
    }
    Ok(())
}

fn pct(v: f64) -> String {
    format!("{:6.2} %", 100.0 * v)
}

fn opt_pct(v: Option<f64>) -> String {
    v.map_or_else(|| "     n/a".to_string(), pct)
}

/// The human-readable report.
fn table(r: &LabelReport, tracking: Option<&TrackingMetrics>, args: &Args) -> String {
    let g = &r.whole_recording;
    let w = &r.per_window;
    let mut s = String::new();
    let _ = writeln!(s, "predicted:    {}", args.pred.display());
    let _ = writeln!(s, "ground truth: {}", args.gt.display());
    let _ = writeln!(s, "events: {}   windows with events: {}", g.n_events, r.windows.len());
    let _ = writeln!(s);
    let _ = writeln!(s, "{:<24} {:>16} {:>16}", "", "whole recording", "per window");
    let rows: [(&str, f64, f64); 7] = [
        ("accuracy (headline)", g.accuracy, w.accuracy),
        ("precision (macro)", g.precision_macro, w.precision_macro),
        ("recall (macro)", g.recall_macro, w.recall_macro),
        ("F1 (macro)", g.f1_macro, w.f1_macro),
        ("precision (weighted)", g.precision_weighted, w.precision_weighted),
        ("recall (weighted)", g.recall_weighted, w.recall_weighted),
        ("F1 (weighted)", g.f1_weighted, w.f1_weighted),
    ];
    for (name, a, b) in rows {
        let _ = writeln!(s, "{name:<24} {:>16} {:>16}", pct(a), pct(b));
    }
    let _ = writeln!(s, "{:<24} {:>16} {:>16}", "mean IoU", opt_pct(g.mean_iou), opt_pct(w.mean_iou));
    let _ = writeln!(s, "per-window accuracy mean: {}", pct(r.per_window_accuracy_mean).trim());
    let _ = writeln!(s, "id switches (labels):     {}", r.id_switches);
    let pairs: Vec<String> =
        r.matching.iter().map(|p| format!("{} -> {} ({} events)", p.pred, p.truth, p.overlap)).collect();
    let _ = writeln!(
        s,
        "id matching (pred -> truth, whole recording): {}",
        if pairs.is_empty() { "none".to_string() } else { pairs.join(", ") }
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "per class (whole recording; n/a = 0/0, counted as 0 in the macro averages)");
    let _ = writeln!(
        s,
        "{:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "class", "support", "predicted", "TP", "precision", "recall", "F1"
    );
    for c in &g.per_class {
        let _ = writeln!(
            s,
            "{:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
            c.class.to_string(),
            c.support,
            c.predicted,
            c.tp,
            opt_pct(c.precision),
            opt_pct(c.recall),
            pct(c.f1)
        );
    }
    let k = g.confusion.classes.len();
    if k <= 12 {
        let _ = writeln!(s);
        let _ = writeln!(s, "confusion (rows: truth, columns: prediction after whole-recording matching)");
        let _ = write!(s, "{:<22}", "");
        for c in &g.confusion.classes {
            let _ = write!(s, " {:>12}", short(c));
        }
        let _ = writeln!(s);
        for (i, c) in g.confusion.classes.iter().enumerate() {
            let _ = write!(s, "{:<22}", c.to_string());
            for n in &g.confusion.counts[i * k..(i + 1) * k] {
                let _ = write!(s, " {n:>12}");
            }
            let _ = writeln!(s);
        }
    }
    if let Some(t) = tracking {
        let _ = writeln!(s);
        let _ = writeln!(s, "tracking (centroid match threshold {} px)", t.match_threshold_px);
        let f = |v: Option<f64>| v.map_or_else(|| "n/a".to_string(), |v| format!("{v:.4}"));
        let _ = writeln!(
            s,
            "  MOTA {}   MOTP {} px   IDF1 {}   IDP {}   IDR {}",
            f(t.mota),
            f(t.motp_px),
            f(t.idf1),
            f(t.idp),
            f(t.idr)
        );
        let _ = writeln!(
            s,
            "  id switches {}   misses {}   false positives {}   matches {}   true states {}   predicted states {}",
            t.id_switches, t.false_negatives, t.false_positives, t.matches, t.num_truth, t.num_pred
        );
        let _ = writeln!(
            s,
            "  windows {}   true ids {}   predicted ids {}   IDTP {} IDFP {} IDFN {}",
            t.frames, t.num_truth_ids, t.num_pred_ids, t.idtp, t.idfp, t.idfn
        );
    }
    s
}

fn short(c: &evtrack_eval::ClassKey) -> String {
    match c {
        evtrack_eval::ClassKey::Truth(0) => "noise".to_string(),
        evtrack_eval::ClassKey::Truth(g) => g.to_string(),
        evtrack_eval::ClassKey::Unmatched(p) => format!("pred {p}?"),
    }
}
