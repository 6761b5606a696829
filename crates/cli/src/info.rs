//! `evtrack info`: what a recording file holds and how it was read (format and
//! version, fields and their classes, event count, resolution, time range,
//! detected time unit, coordinate base and polarity encoding, APS frames).

use std::path::{Path, PathBuf};

use anyhow::Context;
use evtrack_core::{Resolution, WindowRule};
use evtrack_io::{CoordinateBase, InFormat, Loaded, PolarityEncoding, ReadOptions, TimeUnit, read_recording};

/// Show what a recording file holds and how it would be read.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The recording (MAT v5/v7/v7.3 davis struct or x, y, p, t variables; AEDAT4; Prophesee RAW EVT 2.0/3.0;
    /// text `t x y p`; CSV).
    pub file: PathBuf,
    /// Print JSON (keys: format, version, events, width, height, t_first_us, t_last_us, aps_frames,
    /// fields, time_unit, coordinate_base, polarity, resolution, ...).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Reader overrides shared by the subcommands that read recordings.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ReadArgs {
    /// Unit of the file's timestamps, instead of detecting it: s, ms, us or ns.
    #[arg(long, value_name = "UNIT")]
    pub time_unit: Option<TimeUnit>,
    /// Base of the file's pixel coordinates, instead of detecting it: 0 or 1.
    #[arg(long, value_name = "0|1")]
    pub coordinate_base: Option<CoordinateBase>,
    /// Sensor resolution WIDTHxHEIGHT (e.g. 346x260), instead of the file's.
    #[arg(long, value_name = "WxH", value_parser = parse_resolution)]
    pub resolution: Option<Resolution>,
    /// Polarity encoding of the file, instead of detecting it: 0,1 or -1,1 or 1,2.
    #[arg(long, value_name = "ENC", allow_hyphen_values = true)]
    pub polarity: Option<PolarityEncoding>,
    /// Input format, instead of detecting it: mat-v5, mat-v7.3, aedat4, text, evt2 or evt3.
    #[arg(long = "input-format", value_name = "FMT", value_parser = parse_format)]
    pub format: Option<InFormat>,
    /// Sort events stably by time when timestamps go backwards (default: refuse, naming the event).
    #[arg(long)]
    pub sort: bool,
}

impl ReadArgs {
    /// The reader options these arguments give.
    pub fn options(&self) -> ReadOptions {
        ReadOptions {
            format: self.format,
            time_unit: self.time_unit,
            coordinate_base: self.coordinate_base,
            resolution: self.resolution,
            polarity: self.polarity,
            sort: self.sort,
            // (expelliarmus's EVT 3.0 times are for library users comparing with its output)
            ..ReadOptions::default()
        }
    }
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_resolution(s: &str) -> Result<Resolution, String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 346x260"))?;
    let w: u16 = w.trim().parse().map_err(|_| format!("`{s}`: width `{w}` is not a number up to 65535"))?;
    let h: u16 = h.trim().parse().map_err(|_| format!("`{s}`: height `{h}` is not a number up to 65535"))?;
    if w == 0 || h == 0 {
        return Err(format!("`{s}`: the sensor needs at least one pixel"));
    }
    Ok(Resolution::new(w, h))
}

fn parse_format(s: &str) -> Result<InFormat, String> {
    Ok(match s {
        "mat-v5" | "mat-v7" | "v5" | "v7" => InFormat::MatV5,
        "mat-v7.3" | "v7.3" => InFormat::MatV73,
        "aedat4" => InFormat::Aedat4,
        "text" | "txt" | "csv" => InFormat::Text,
        "evt2" => InFormat::Evt2,
        "evt3" => InFormat::Evt3,
        _ => return Err(format!("unknown input format `{s}`: expected mat-v5, mat-v7.3, aedat4, text, evt2 or evt3")),
    })
}

/// Refuses a recording whose sensor is too large for per-pixel maps
/// ([`Resolution::MAX_MAP_PIXELS`], which the filters and DBSCAN enforce too), naming the file,
/// the size and where the size came from.
pub fn check_sensor(path: &Path, l: &Loaded) -> anyhow::Result<()> {
    let r = l.recording.resolution();
    if r.pixels() > Resolution::MAX_MAP_PIXELS {
        anyhow::bail!(
            "{}: the sensor is {}x{} ({} pixels; resolution {}), but per-pixel maps are kept for at most \
             {} pixels (4096x4096); if the size is wrong, rewrite the file with the real one: \
             `evtrack convert --resolution WxH {} OUT`",
            path.display(),
            r.width,
            r.height,
            r.pixels(),
            l.report.resolution.reason,
            Resolution::MAX_MAP_PIXELS,
            path.display()
        );
    }
    Ok(())
}

/// The most windows a `time:US` or `count:N` rule may cut a recording into (empty time windows
/// count: they are kept so that the window index follows time). A run keeps about 5 KB per
/// window and render draws one image each, so `time:1` over a ten-second recording would need
/// 50 GB.
pub const MAX_WINDOWS: i128 = 1_000_000;

/// The windows of a 33 ms accumulation time (the paper's APS frame period, about 30 fps) for a
/// recording without APS frames.
pub const DEFAULT_TIME_WINDOW_US: i64 = 33_000;

/// The window rule when none is given: `aps` (the reference's windows), or for a recording
/// without APS frame timestamps (Prophesee RAW, a DVXplorer's AEDAT4, text) windows of
/// [`DEFAULT_TIME_WINDOW_US`], said on standard error.
pub fn default_window(path: &Path, rec: &evtrack_core::Recording) -> WindowRule {
    if !rec.aps_timestamps().is_empty() {
        return WindowRule::default();
    }
    eprintln!(
        "{}: no APS frame timestamps: windows of {} ms (--window time:{DEFAULT_TIME_WINDOW_US}; give --window to \
         choose)",
        path.display(),
        DEFAULT_TIME_WINDOW_US / 1000
    );
    WindowRule::Time { t_a_us: DEFAULT_TIME_WINDOW_US }
}

/// Refuses a `time:US` or `count:N` rule that cuts `rec` into more than [`MAX_WINDOWS`]
/// windows, before any window is made.
pub fn check_window_count(path: &Path, rec: &evtrack_core::Recording, rule: &WindowRule) -> anyhow::Result<()> {
    match (rule, rec.time_range()) {
        (WindowRule::Time { t_a_us }, Some((first, last))) => {
            let span = i128::from(last) - i128::from(first);
            let n = span / i128::from(*t_a_us) + 1;
            if n > MAX_WINDOWS {
                anyhow::bail!(
                    "{}: --window {rule} cuts its {span} us into {n} windows (empty ones included), more than \
                     {MAX_WINDOWS}; give a longer accumulation time (at least time:{}) or count:N",
                    path.display(),
                    span / MAX_WINDOWS + 1
                );
            }
        }
        (WindowRule::Count { n }, _) => {
            let events = rec.events().len();
            let windows = events.div_ceil(*n) as i128;
            if windows > MAX_WINDOWS {
                anyhow::bail!(
                    "{}: --window {rule} cuts its {events} events into {windows} windows, more than {MAX_WINDOWS}; \
                     give more events per window (at least count:{})",
                    path.display(),
                    events.div_ceil(MAX_WINDOWS as usize)
                );
            }
        }
        _ => {}
    }
    Ok(())
}

/// Reads a recording for a subcommand that keeps per-pixel maps (run, render, label, denoise):
/// [`load`], then [`check_sensor`].
pub fn load_checked(path: &Path, read: &ReadArgs) -> anyhow::Result<Loaded> {
    let loaded = load(path, &read.options())?;
    check_sensor(path, &loaded)?;
    Ok(loaded)
}

/// Reads a recording with a spinner on long reads (shown only on a terminal), and logs the
/// reader's warnings (given options the format does not use or the data contradict).
pub fn load(path: &Path, opts: &ReadOptions) -> anyhow::Result<Loaded> {
    let l = read_with_spinner(path, opts)?;
    for w in &l.report.warnings {
        tracing::warn!("{}: {w}", path.display());
    }
    Ok(l)
}

/// [`load`] without logging the warnings (`evtrack info` prints them with the report).
fn read_with_spinner(path: &Path, opts: &ReadOptions) -> anyhow::Result<Loaded> {
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message(format!("reading {}", path.display()));
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let res = read_recording(path, opts);
    spinner.finish_and_clear();
    let l = res.with_context(|| format!("reading the recording {}", path.display()))?;
    tracing::info!(
        events = l.report.events,
        width = l.report.width,
        height = l.report.height,
        time_unit = %l.report.time_unit.value,
        base = %l.report.coordinate_base.value,
        "read {}",
        path.display()
    );
    Ok(l)
}

/// Runs `evtrack info`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let l = read_with_spinner(&args.file, &args.read.options())?;
    if args.json {
        let mut v = serde_json::to_value(&l.report)?;
        v["file"] = serde_json::Value::String(args.file.display().to_string());
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("file:        {}", args.file.display());
        print!("{}", l.report.summary());
    }
    Ok(())
}
