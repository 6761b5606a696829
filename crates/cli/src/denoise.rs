//! `evtrack denoise`: noise removal on a recording, writing the kept events and a per-window report.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, bail};
use evtrack_core::{Event, Recording, Resolution, Rounded, WindowRule, windows};
use evtrack_denoise::{
    BackgroundActivityFilter, CurveKind, DbscanParams, ElbowParams, EpsRule, EventFilter, Fallback, HotPixelFilter,
    HotPixelRule, Keep, MinPts, RefractoryFilter, Space, StcfFilter,
};
use evtrack_io::{OutFormat, commit_all, stage_recording};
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
    /// The noise removal.
    #[arg(long, value_enum, default_value_t = Method::Dbscan, value_name = "METHOD")]
    pub method: Method,
    /// dbscan eps: elbow (mean of the 12 nearest distances, as the paper describes the reference),
    /// elbow-kth (12th nearest distance), elbow-columns (the reference code's curve as written:
    /// each neighbour column sorted on its own, the 12th dropped, averaged rank by rank) or a
    /// number of pixels. Default: elbow.
    #[arg(long, value_name = "elbow|elbow-kth|elbow-columns|F")]
    pub eps: Option<String>,
    /// dbscan MinPts (the point itself included): a number, or 2d (2 x dimensions). Default: 10.
    #[arg(long, value_name = "N|2d")]
    pub min_pts: Option<String>,
    /// dbscan removal: noise-free (drop DBSCAN noise; the paper) or core (keep core points only;
    /// the reference code). Default: noise-free.
    #[arg(long, value_name = "MODE")]
    pub keep: Option<String>,
    /// dbscan points: pixels (distinct active pixels, the reference) or xyt:S (events as
    /// (x, y, S * t) with t in microseconds, S pixels per microsecond). Default: pixels.
    #[arg(long, value_name = "pixels|xyt:S")]
    pub space: Option<String>,
    /// dbscan: raise an elbow eps (on pixels) to the smallest eps at which a full pixel disk holds
    /// MinPts pixels (below it no pixel can be core). The default, as in `evtrack run`.
    #[arg(long, overrides_with = "no_eps_floor")]
    pub eps_floor: bool,
    /// dbscan: no eps floor, as the reference code (on dense windows the elbow lands near 1.5
    /// px, and with MinPts 10 every pixel of such a window is removed).
    #[arg(long, overrides_with = "eps_floor")]
    pub no_eps_floor: bool,
    /// dbscan: percentile of the k-distance curve that caps the elbow eps and is the fallback.
    /// Default: 90.
    #[arg(long, value_name = "P")]
    pub cap_percentile: Option<f64>,
    /// Windows: aps, aps-drop-tail, time:US or count:N (default: aps when the recording has APS
    /// timestamps, else time:33000).
    #[arg(long, value_name = "RULE")]
    pub window: Option<String>,
    /// baf/stcf: correlation window, microseconds. Default: 2000.
    #[arg(long, value_name = "US", value_parser = parse_micros)]
    pub dt_us: Option<u64>,
    /// stcf: neighbours (of 8, or 9 with --with-self) that must have fired within the window.
    /// Default: 2.
    #[arg(long, value_name = "K")]
    pub support: Option<usize>,
    /// baf/stcf: the pixel itself counts as a neighbour.
    #[arg(long)]
    pub with_self: bool,
    /// refractory: period, microseconds. Default: 1000.
    #[arg(long, value_name = "US", value_parser = parse_micros)]
    pub period_us: Option<u64>,
    /// hotpixel: calibration period at the start of the stream, microseconds. Default: 1000000.
    #[arg(long, value_name = "US", value_parser = parse_micros)]
    pub calibration_us: Option<u64>,
    /// hotpixel: a pixel firing faster than this during calibration is hot (events per second).
    /// Default: 1000.
    #[arg(long, value_name = "HZ", value_parser = parse_rate_hz, allow_hyphen_values = true)]
    pub max_rate_hz: Option<f64>,
    /// Write a JSON report (per window: events in/out, and for dbscan eps, MinPts, knee, fallback).
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
}

/// The largest `--space xyt:S` (pixels per microsecond).
const MAX_XYT_SCALE: f64 = 1e6;

/// `denoise --method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// DBSCAN per window, eps from the k-distance elbow or given (the paper).
    Dbscan,
    /// Background activity: an event needs a neighbour that fired within --dt-us.
    Baf,
    /// Spatio-temporal correlation: an event needs --support neighbours within --dt-us.
    Stcf,
    /// Refractory: drops an event closer than --period-us to its pixel's previous one.
    Refractory,
    /// Hot pixels: drops the pixels that fire faster than --max-rate-hz during calibration.
    Hotpixel,
}

impl Method {
    /// The name given to `--method`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Dbscan => "dbscan",
            Method::Baf => "baf",
            Method::Stcf => "stcf",
            Method::Refractory => "refractory",
            Method::Hotpixel => "hotpixel",
        }
    }
}

/// Parses a duration option (`--dt-us`, `--period-us`, `--calibration-us`): whole microseconds,
/// at least 1 (the filters' resolution). Clap's error names the option.
fn parse_micros(s: &str) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(us) if us >= 1 => Ok(us),
        _ => Err("expected a whole number of microseconds, at least 1".into()),
    }
}

/// Parses `--max-rate-hz`: a finite number of events per second, at least 0.
fn parse_rate_hz(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(hz) if hz.is_finite() && hz >= 0.0 => Ok(hz),
        _ => Err("expected a finite number of events per second, at least 0".into()),
    }
}

/// `--dt-us` when not given.
const DEFAULT_DT_US: u64 = 2000;
/// `--support` when not given.
const DEFAULT_SUPPORT: usize = 2;
/// `--period-us` when not given.
const DEFAULT_PERIOD_US: u64 = 1000;
/// `--calibration-us` when not given.
const DEFAULT_CALIBRATION_US: u64 = 1_000_000;
/// `--max-rate-hz` when not given.
const DEFAULT_MAX_RATE_HZ: f64 = 1000.0;

/// Refuses an option given for a method that does not use it (it was silently ignored), naming
/// the option and the methods it applies to.
fn refuse_unused_options(args: &Args) -> anyhow::Result<()> {
    use Method::*;
    let options: [(&str, bool, &[Method]); 13] = [
        ("--eps", args.eps.is_some(), &[Dbscan]),
        ("--min-pts", args.min_pts.is_some(), &[Dbscan]),
        ("--keep", args.keep.is_some(), &[Dbscan]),
        ("--space", args.space.is_some(), &[Dbscan]),
        ("--eps-floor", args.eps_floor, &[Dbscan]),
        ("--no-eps-floor", args.no_eps_floor, &[Dbscan]),
        ("--cap-percentile", args.cap_percentile.is_some(), &[Dbscan]),
        ("--dt-us", args.dt_us.is_some(), &[Baf, Stcf]),
        ("--with-self", args.with_self, &[Baf, Stcf]),
        ("--support", args.support.is_some(), &[Stcf]),
        ("--period-us", args.period_us.is_some(), &[Refractory]),
        ("--calibration-us", args.calibration_us.is_some(), &[Hotpixel]),
        ("--max-rate-hz", args.max_rate_hz.is_some(), &[Hotpixel]),
    ];
    for (name, given, methods) in options {
        if given && !methods.contains(&args.method) {
            let names: Vec<&str> = methods.iter().map(|m| m.as_str()).collect();
            let (which, instead) = match names.as_slice() {
                [one] => (format!("--method {one} only"), format!("--method {one}")),
                many => (format!("--method {}", many.join(" and ")), "one of them".to_string()),
            };
            bail!(
                "{name} applies to {which}, not to --method {}: leave it out, or use {instead}",
                args.method.as_str()
            );
        }
    }
    Ok(())
}

fn dbscan_params(args: &Args) -> anyhow::Result<DbscanParams> {
    let elbow = |curve| {
        EpsRule::Elbow(ElbowParams {
            curve,
            cap_percentile: args.cap_percentile.unwrap_or(ElbowParams::default().cap_percentile),
            lattice_floor: !args.no_eps_floor,
            ..Default::default()
        })
    };
    let s = args.eps.as_deref().unwrap_or("elbow");
    let eps =
        match CurveKind::from_elbow_name(s) {
            Some(curve) => elbow(curve),
            None => EpsRule::Fixed(s.parse().with_context(|| {
                format!("--eps '{s}': expected elbow, elbow-kth, elbow-columns or a number of pixels")
            })?),
        };
    let min_pts = match args.min_pts.as_deref() {
        None => MinPts::Reference,
        Some("2d") => MinPts::TwiceDims,
        Some(s) => MinPts::Given(s.parse().with_context(|| format!("--min-pts '{s}': expected a count or 2d"))?),
    };
    let keep = match args.keep.as_deref().unwrap_or("noise-free") {
        "noise-free" => Keep::NoiseFree,
        "core" => Keep::CoreOnly,
        s => bail!("--keep '{s}': expected noise-free (the paper) or core (the reference code)"),
    };
    let space = match args.space.as_deref().unwrap_or("pixels") {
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
    let dt = us(args.dt_us.unwrap_or(DEFAULT_DT_US));
    Ok(match args.method {
        Method::Baf => Box::new(BackgroundActivityFilter::new(res, dt, args.with_self)?),
        Method::Stcf => {
            let k = args.support.unwrap_or(DEFAULT_SUPPORT);
            let with_self = if args.with_self { " --with-self" } else { "" };
            Box::new(StcfFilter::new(res, dt, k, args.with_self).with_context(|| format!("--support {k}{with_self}"))?)
        }
        Method::Refractory => Box::new(RefractoryFilter::new(res, us(args.period_us.unwrap_or(DEFAULT_PERIOD_US)))?),
        Method::Hotpixel => Box::new(HotPixelFilter::new(
            res,
            HotPixelRule::Calibrate {
                calibration: us(args.calibration_us.unwrap_or(DEFAULT_CALIBRATION_US)),
                max_rate_hz: args.max_rate_hz.unwrap_or(DEFAULT_MAX_RATE_HZ),
            },
        )?),
        Method::Dbscan => bail!("--method dbscan is not a streaming filter"),
    })
}

/// Refuses a hot-pixel calibration period longer than the recording: the filter passes every
/// event before `first + calibration` (it is learning the rates) and judges only the events from
/// there on, so none would ever be filtered.
fn check_calibration(args: &Args, rec: &Recording) -> anyhow::Result<()> {
    let calibration_us = args.calibration_us.unwrap_or(DEFAULT_CALIBRATION_US);
    let Some((first, last)) = rec.time_range() else { return Ok(()) };
    let span_us = i128::from(last) - i128::from(first);
    if i128::from(calibration_us) > span_us {
        let given = if args.calibration_us.is_some() { "" } else { ", the default" };
        bail!(
            "{}: the recording lasts {span_us} us ({} s) from its first event to its last, less than the hot-pixel \
             calibration period (--calibration-us {calibration_us}{given}): every event would fall in the calibration \
             and pass, none would be filtered; give a shorter --calibration-us (at most {span_us})",
            args.input.display(),
            Rounded(span_us as f64 * 1e-6),
        );
    }
    Ok(())
}

/// Which options make `args.method` keep more events.
fn relax_hint(args: &Args) -> String {
    let dt = args.dt_us.unwrap_or(DEFAULT_DT_US);
    match args.method {
        Method::Dbscan => {
            let keep = if args.keep.as_deref() == Some("core") { ", or --keep noise-free" } else { "" };
            let min_pts = args.min_pts.as_deref().map(|m| format!(" (it is {m})")).unwrap_or_default();
            format!("relax it with a lower --min-pts{min_pts} or a larger --eps{keep}")
        }
        Method::Baf => format!("relax it with a longer --dt-us (it is {dt})"),
        Method::Stcf => format!(
            "relax it with a lower --support (it is {}) or a longer --dt-us (it is {dt})",
            args.support.unwrap_or(DEFAULT_SUPPORT)
        ),
        Method::Refractory => "relax it with a shorter --period-us".into(),
        Method::Hotpixel => "relax it with a higher --max-rate-hz".into(),
    }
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
    refuse_unused_options(&args)?;
    crate::outputs::refuse_directory("--out", &args.out)?;
    let format = OutFormat::from_path(&args.out)?;
    crate::outputs::refuse_overwriting_inputs("--out", &args.out, &[&args.input])?;
    if let Some(path) = &args.report {
        crate::outputs::refuse_overwriting_inputs("--report", path, &[&args.input])?;
        crate::outputs::refuse_directory("--report", path)?;
        crate::outputs::refuse_same_output(("--out", &args.out), ("--report", path))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            bail!("--report {}: the directory {} does not exist", path.display(), dir.display());
        }
    }
    // the DBSCAN parameters are checked before the recording is read
    let dbscan = match args.method {
        Method::Dbscan => Some(dbscan_params(&args)?.check().context("invalid DBSCAN parameters")?),
        _ => None,
    };
    let rec = crate::info::load_checked(&args.input, &args.read)?.recording;
    let res = rec.resolution();
    let rule: WindowRule = match &args.window {
        Some(s) => s.parse().with_context(|| format!("--window '{s}'"))?,
        None => crate::info::default_window(&args.input, &rec),
    };
    crate::info::check_window_count(&args.input, &rec, &rule)?;
    if args.method == Method::Hotpixel {
        check_calibration(&args, &rec)?;
    }
    let wins = windows(&rec, &rule).context("cutting the recording into windows")?;
    let events = rec.events();
    let mut keep = vec![false; events.len()];
    let mut rows = Vec::with_capacity(wins.len());
    let started = std::time::Instant::now();
    if let Some(params) = &dbscan {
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
    if n_out == 0 {
        // (a recording without events, which no command reads)
        bail!(
            "{}: --method {} removed every event (kept 0 of {}), nothing written; {}",
            args.input.display(),
            args.method.as_str(),
            events.len(),
            relax_hint(&args)
        );
    }
    let out_rec = Recording::new(res, kept, rec.aps_timestamps().to_vec()).context("building the output recording")?;
    // the recording and the report are staged beside their destinations and appear together (a
    // failure on the way, such as a report in a directory that cannot be written, leaves neither)
    let mut staged = vec![stage_recording(&args.out, &out_rec, format)?];
    if let Some(path) = &args.report {
        let report = json!({
            "input": args.input.display().to_string(),
            "output": args.out.display().to_string(),
            "method": args.method.as_str(),
            "window_rule": rule.to_string(),
            "resolution": [res.width, res.height],
            "events_in": events.len(),
            "events_out": n_out,
            "seconds": seconds,
            "windows": rows,
        });
        staged.push(crate::outputs::stage_json(path, &report)?);
    }
    // (each error names its file)
    commit_all(staged)?;
    let in_windows: usize = wins.iter().map(|w| w.len()).sum();
    eprintln!(
        "denoise ({}): kept {n_out} of {} events ({in_windows} in {} windows) in {seconds:.3} s -> {}",
        args.method.as_str(),
        events.len(),
        wins.len(),
        args.out.display()
    );
    Ok(())
}
