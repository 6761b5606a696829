//! `evtrack eval`: score predicted labels (and optionally tracks) against ground truth.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use evtrack_eval::{
    DEFAULT_MATCH_THRESHOLD_PX, EvalError, LabelReport, MetricsReport, TrackingMetrics, TrackingParams,
    score_label_rows, score_tracks,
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
    /// Predicted labels CSV (`evtrack run` output: DIR/labels.csv).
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
    /// Centroid distance (pixels, a finite number > 0) up to which a predicted and a true object may
    /// be matched in a window.
    #[arg(long, value_name = "PX", default_value_t = DEFAULT_MATCH_THRESHOLD_PX, value_parser = parse_match_threshold)]
    pub match_threshold: f64,
}

/// A match threshold [`TrackingParams::check`] accepts, checked with or without tracks to score
/// (`nan` was accepted when there were none).
fn parse_match_threshold(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}`: expected a finite number of pixels > 0"))?;
    TrackingParams { match_threshold_px: v }.check().map_err(|e| e.to_string())?;
    Ok(v)
}

/// Entry point.
pub fn run(args: Args) -> anyhow::Result<()> {
    let pred = evtrack_io::read_labels(&args.pred).with_context(|| "reading the predicted labels (--pred)")?;
    let gt = evtrack_io::read_labels(&args.gt).with_context(|| "reading the ground-truth labels (--gt)")?;
    let report = score_label_rows(&gt, &pred).map_err(|e| label_files_error(e, &args))?;
    if let Some(i) = pred.iter().zip(&gt).position(|(a, b)| a.frame != b.frame) {
        let n = pred.iter().zip(&gt).filter(|(a, b)| a.frame != b.frame).count();
        tracing::warn!(
            "{n} events have a different window index in {} than in {} (first on line {}, counting the header as \
             line 1: frame {} vs {}); the ground truth's windows are used",
            args.pred.display(),
            args.gt.display(),
            i + 2,
            pred[i].frame,
            gt[i].frame
        );
    }

    let tracking = match (&args.tracks, &args.gt_tracks) {
        (Some(p), Some(g)) => {
            let pt = evtrack_io::read_tracks(p).with_context(|| "reading the predicted tracks (--tracks)")?;
            let gtt = evtrack_io::read_tracks(g).with_context(|| "reading the ground-truth tracks (--gt-tracks)")?;
            // the labels' windows: 0 to the last `frame` of the ground truth (gt is not empty: it was scored)
            let windows = gt.iter().map(|r| r.frame as usize + 1).max().unwrap_or(0);
            let of = format!("the `frame` column of {} (--gt)", args.gt.display());
            for (states, path) in [(&pt, p), (&gtt, g)] {
                evtrack_io::check_track_windows(states, path, windows, &of)?;
            }
            let params = TrackingParams { match_threshold_px: args.match_threshold };
            Some(score_tracks(&gtt, &pt, &params).map_err(|e| match e {
                // (the library's limit, said of the file)
                EvalError::TooManyIds { which, ids, max } => {
                    let (path, what) = if which == "predicted tracks" { (p, "--tracks") } else { (g, "--gt-tracks") };
                    anyhow::anyhow!(
                        "{} ({what}): {ids} distinct object ids, at most {max} are scored (the id matching is cubic \
                         in them)",
                        path.display()
                    )
                }
                e => anyhow::Error::new(e).context(format!("scoring tracks {} against {}", p.display(), g.display())),
            })?)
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

/// A failure to score the label files, in words that name them: the library's errors about the
/// two files' rows know no file. Lines are counted with the header as line 1, as in every error
/// about a CSV file (`evtrack render`'s among them).
fn label_files_error(e: EvalError, args: &Args) -> anyhow::Error {
    let (p, g) = (args.pred.display(), args.gt.display());
    let ev = |(t, x, y, on): (i64, u16, u16, bool)| format!("t_us={t} x={x} y={y} p={}", u8::from(on));
    match e {
        EvalError::TooManyIds { which, ids, max } => {
            let file = if which == "predicted labels" { format!("{p} (--pred)") } else { format!("{g} (--gt)") };
            anyhow::anyhow!(
                "{file}: {ids} distinct labels, at most {max} are scored (one object id per tracked object, 0 for \
                 noise); is the `label` column an event index?"
            )
        }
        EvalError::LengthMismatch { expected, found, .. } => anyhow::anyhow!(
            "{p} (--pred) has {found} data rows but {g} (--gt) has {expected}: a label file holds one row per event \
             of the recording, so every event needs one row in both, in the same order"
        ),
        EvalError::EventMismatch { row, truth, pred } => anyhow::anyhow!(
            "{p} (--pred) line {} (counting the header as line 1) is the event {}, but line {} of {g} (--gt) is {}: \
             both label files must hold the recording's events, one row per event, in the same order",
            row + 1,
            ev(pred),
            row + 1,
            ev(truth)
        ),
        other => anyhow::Error::new(other).context(format!("scoring {p} (prediction) against {g} (ground truth)")),
    }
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
