//! `evtrack denoise`: noise removal on a recording, writing the kept events and a per-window report.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, bail};
use evtrack_core::{Event, Recording, Resolution, WindowRule, windows};
use evtrack_denoise::{
    BackgroundActivityFilter, CurveKind, DbscanParams, ElbowParams, EpsRule, EventFilter, Fallback, HotPixelFilter,
    HotPixelRule, Keep, MinPts, RefractoryFilter, Space, StcfFilter,
};
use evtrack_io::{OutFormat, atomic_write, write_recording};
use serde_json::{Value, json};

/// Remove noise events from a recording.
///
/// `--method dbscan` (default) runs the paper's step on every window: exact DBSCAN on the
/// window's distinct active pixels (or on its events in (x, y, scaled t) with --space xyt:S),
/// eps from the k-distance elbow (kneed's Kneedle, k = 12, mean curve) or given, MinPts 10 by
/// default; with a given eps and MinPts the result is exactly textbook DBSCAN per window. The
/// streaming filters (baf, stcf, refractory, hotpixel) run over the whole stream; --window then
/// only groups the report. OUT's format follows its extension (.mat, .txt, .csv).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input recording (MAT v5/v7/v7.3 davis struct, AEDAT4, Prophesee RAW EVT 2.0/3.0, text or CSV).
    pub input: PathBuf,
    /// How to read the input (overrides of what the reader detects).
    #[command(flatten)]
    pub read: crate::info::ReadArgs,
    /// Output recording with the kept events (.mat, .txt or .csv).
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// dbscan, baf (background activity), stcf (k-support correlation), refractory or hotpixel.
    #[arg(long, default_value = "dbscan", value_name = "METHOD")]
    pub method: String,
    /// dbscan eps: elbow (reference: mean of the 12 nearest distances), elbow-kth (12th nearest
    /// distance) or a number of pixels.
    #[arg(long, default_value = "elbow", value_name = "elbow|elbow-kth|F")]
    pub eps: String,
    /// dbscan MinPts (the point itself included): a number, or 2d (2 x dimensions). Default 10.
    #[arg(long, value_name = "N|2d")]
    pub min_pts: Option<String>,
    /// dbscan removal: noise-free (drop DBSCAN noise; the paper) or core (keep core points only; the reference code).
    #[arg(long, default_value = "noise-free", value_name = "MODE")]
    pub keep: String,
    /// dbscan points: pixels (distinct active pixels, the reference) or xyt:S (events as
    /// (x, y, S * t) with t in microseconds, S pixels per microsecond).
    #[arg(long, default_value = "pixels", value_name = "pixels|xyt:S")]
    pub space: String,
    /// Raise an elbow eps (on pixels) to the smallest eps at which a full pixel disk holds MinPts
    /// pixels (below it no pixel can be core). The reference code has no such floor.
    #[arg(long)]
    pub eps_floor: bool,
    /// Percentile of the k-distance curve that caps the elbow eps and is the fallback.
    #[arg(long, default_value_t = 90.0, value_name = "P")]
    pub cap_percentile: f64,
    /// Windows: aps, aps-drop-tail, time:US or count:N (default: aps when the recording has APS
    /// timestamps, else time:33000).
    #[arg(long, value_name = "RULE")]
    pub window: Option<String>,
    /// baf/stcf correlation window, microseconds.
    #[arg(long, default_value_t = 2000, value_name = "US")]
    pub dt_us: u64,
    /// stcf: neighbours (of 8, or 9 with --with-self) that must have fired within the window.
    #[arg(long, default_value_t = 2, value_name = "K")]
    pub support: usize,
    /// baf/stcf: the pixel itself counts as a neighbour.
    #[arg(long)]
    pub with_self: bool,
    /// refractory period, microseconds.
    #[arg(long, default_value_t = 1000, value_name = "US")]
    pub period_us: u64,
    /// hotpixel: calibration period at the start of the stream, microseconds.
    #[arg(long, default_value_t = 1_000_000, value_name = "US")]
    pub calibration_us: u64,
    /// hotpixel: a pixel firing faster than this during calibration is hot (events per second).
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    pub max_rate_hz: f64,
    /// Write a JSON report (per window: events in/out, and for dbscan eps, MinPts, knee, fallback).
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
}

/// The largest `--space xyt:S` (pixels per microsecond).
const MAX_XYT_SCALE: f64 = 1e6;

fn dbscan_params(args: &Args) -> anyhow::Result<DbscanParams> {
    let elbow = |curve| {
        EpsRule::Elbow(ElbowParams {
            curve,
            cap_percentile: args.cap_percentile,
            lattice_floor: args.eps_floor,
            ..Default::default()
        })
    };
    let eps = match args.eps.as_str() {
        "elbow" => elbow(CurveKind::MeanOfK),
        "elbow-kth" => elbow(CurveKind::KthNeighbour),
        s => EpsRule::Fixed(
            s.parse().with_context(|| format!("--eps '{s}': expected elbow, elbow-kth or a number of pixels"))?,
        ),
    };
    let min_pts = match args.min_pts.as_deref() {
        None => MinPts::Reference,
        Some("2d") => MinPts::TwiceDims,
        Some(s) => MinPts::Given(s.parse().with_context(|| format!("--min-pts '{s}': expected a count or 2d"))?),
    };
    let keep = match args.keep.as_str() {
        "noise-free" => Keep::NoiseFree,
        "core" => Keep::CoreOnly,
        s => bail!("--keep '{s}': expected noise-free (the paper) or core (the reference code)"),
    };
    let space = match args.space.as_str() {
        "pixels" => Space::Pixels,
        s => match s.strip_prefix("xyt:").map(str::parse::<f64>) {
            // Above this, a long recording's scaled times squared overflow to infinity and the
            // neighbour search never ends; 1e6 pixels per microsecond already means time alone.
            Some(Ok(px_per_us)) if px_per_us > MAX_XYT_SCALE => {
                bail!("--space '{s}': the time scale can be at most {MAX_XYT_SCALE:e} pixels per microsecond")
            }
            Some(Ok(px_per_us)) => Space::EventsXyt { px_per_us },
            _ => bail!("--space '{s}': expected pixels or xyt:S (S pixels per microsecond, e.g. xyt:0.001)"),
        },
    };
    Ok(DbscanParams { eps, min_pts, keep, space })
}

fn filter(args: &Args, res: Resolution) -> anyhow::Result<Box<dyn EventFilter>> {
    let us = Duration::from_micros;
    Ok(match args.method.as_str() {
        "baf" => Box::new(BackgroundActivityFilter::new(res, us(args.dt_us), args.with_self)?),
        "stcf" => Box::new(StcfFilter::new(res, us(args.dt_us), args.support, args.with_self)?),
        "refractory" => Box::new(RefractoryFilter::new(res, us(args.period_us))?),
        "hotpixel" => Box::new(HotPixelFilter::new(
            res,
            HotPixelRule::Calibrate { calibration: us(args.calibration_us), max_rate_hz: args.max_rate_hz },
        )?),
        m => bail!("--method '{m}': expected dbscan, baf, stcf, refractory or hotpixel"),
    })
}

fn fallback_json(f: Option<&Fallback>) -> Value {
    match f {
        None => Value::Null,
        Some(f) => json!(f.as_str()),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    // The output's format and the report's directory are checked before any work.
    let format = OutFormat::from_path(&args.out)?;
    if let Some(path) = &args.report {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            bail!("--report {}: the directory {} does not exist", path.display(), dir.display());
        }
    }
    let rec = crate::info::load_checked(&args.input, &args.read)?.recording;
    let res = rec.resolution();
    let rule: WindowRule = match &args.window {
        Some(s) => s.parse().with_context(|| format!("--window '{s}'"))?,
        None if rec.aps_timestamps().is_empty() => WindowRule::Time { t_a_us: 33_000 },
        None => WindowRule::default(),
    };
    crate::info::check_window_count(&args.input, &rec, &rule)?;
    let wins = windows(&rec, &rule).context("cutting the recording into windows")?;
    let events = rec.events();
    let mut keep = vec![false; events.len()];
    let mut rows = Vec::with_capacity(wins.len());
    let started = std::time::Instant::now();
    if args.method == "dbscan" {
        let raw = dbscan_params(&args)?;
        let params = raw.check().context("invalid DBSCAN parameters")?;
        for w in &wins {
            let ev = &events[w.range.clone()];
            let r = params.denoise_window(ev, res).with_context(|| format!("window {}", w.index))?;
            let floored = r.lattice_floor.is_some();
            for (k, &kept) in keep[w.range.clone()].iter_mut().zip(&r.keep) {
                *k = kept;
            }
            let (core, border, noise) = r.clustering.counts();
            rows.push(json!({
                "window": w.index,
                "t_start_us": w.t_start,
                "t_end_us": w.t_end,
                "events_in": r.events_in,
                "events_out": r.events_out,
                "points": r.n_points(),
                "eps": r.eps,
                "min_pts": r.min_pts,
                "knee": r.elbow.as_ref().and_then(|e| e.knee.as_ref()).map(|k| json!({"index": k.index, "value": k.value})),
                "cap": r.elbow.as_ref().map(|e| e.cap),
                "fallback": fallback_json(r.fallback()),
                "elbow_eps": r.elbow.as_ref().map(|e| e.eps),
                "raised_to_floor": floored,
                "clusters": r.clustering.n_clusters,
                "core": core,
                "border": border,
                "noise": noise,
            }));
        }
    } else {
        let mut f = filter(&args, res)?;
        let mut mask = Vec::with_capacity(events.len());
        f.filter_mask(events, &mut mask).context("filtering the events")?;
        keep = mask;
        for w in &wins {
            let out = keep[w.range.clone()].iter().filter(|&&k| k).count();
            rows.push(json!({
                "window": w.index,
                "t_start_us": w.t_start,
                "t_end_us": w.t_end,
                "events_in": w.len(),
                "events_out": out,
            }));
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let kept: Vec<Event> = events.iter().zip(&keep).filter(|(_, k)| **k).map(|(e, _)| *e).collect();
    let n_out = kept.len();
    let out_rec = Recording::new(res, kept, rec.aps_timestamps().to_vec()).context("building the output recording")?;
    write_recording(&args.out, &out_rec, format)?;
    let in_windows: usize = wins.iter().map(|w| w.len()).sum();
    eprintln!(
        "denoise ({}): kept {n_out} of {} events ({in_windows} in {} windows) in {seconds:.3} s -> {}",
        args.method,
        events.len(),
        wins.len(),
        args.out.display()
    );
    if let Some(path) = &args.report {
        let report = json!({
            "input": args.input.display().to_string(),
            "output": args.out.display().to_string(),
            "method": args.method,
            "window_rule": rule.to_string(),
            "resolution": [res.width, res.height],
            "events_in": events.len(),
            "events_out": n_out,
            "seconds": seconds,
            "windows": rows,
        });
        let text = serde_json::to_string_pretty(&report)?;
        atomic_write(path, |w| w.write_all(text.as_bytes()))
            .with_context(|| format!("writing the report {}", path.display()))?;
    }
    Ok(())
}
