//! `evtrack simulate`: a synthetic recording with exact per-event ground truth.
//!
//! Writes `PREFIX.mat` (the `davis` struct, DVSMOTION20 layout), `PREFIX_gt.csv`
//! (`t_us,x,y,p,frame,label`, one row per event in file order, frame by the
//! paper's APS rule with the tail kept) and `PREFIX_tracks.csv` (the objects'
//! true states per window, mode `truth`).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use evtrack_core::Rounded;
use evtrack_io::{OutFormat, stage_recording};
use evtrack_sim::{Scene, simulate};

/// Arguments of `evtrack simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in scene (hands, cars, crowd, empty) or a scene file (.toml).
    #[arg(long, default_value = "hands")]
    scene: String,
    /// Random seed: the same scene and seed give the same files.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output prefix: writes PREFIX.mat, PREFIX_gt.csv and PREFIX_tracks.csv.
    #[arg(long)]
    out: PathBuf,
    /// Background activity (shot + leak noise) in Hz per pixel.
    #[arg(long)]
    noise_hz: Option<f64>,
    /// Number of APS frames (the duration is frames / fps; paths keep their timing; a scene of more than
    /// 100 M events is refused).
    #[arg(long)]
    frames: Option<u32>,
    /// APS frame rate in frames per second.
    #[arg(long)]
    fps: Option<f64>,
    /// Sensor size WIDTHxHEIGHT; the scene is scaled to it (e.g. 173x130).
    #[arg(long)]
    resolution: Option<String>,
    /// Number of hot pixels.
    #[arg(long)]
    hot_pixels: Option<u32>,
    /// MAT file version: 5, 7, 7.3 (HDF5, as DVSMOTION20) or 7.3-deflate (uncompressed, with a
    /// warning, for 65,536 to 16,777,215 events: see `evtrack convert --help`).
    #[arg(long, default_value = "7.3")]
    mat_version: String,
    /// Also write the resolved scene as PREFIX_scene.toml (to reproduce or edit it).
    #[arg(long)]
    save_scene: bool,
}

fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_os_string();
    s.push(suffix);
    PathBuf::from(s)
}

fn parse_resolution(text: &str) -> anyhow::Result<(u16, u16)> {
    let parse = || -> Option<(u16, u16)> {
        let (w, h) = text.split_once(['x', 'X'])?;
        Some((w.trim().parse().ok()?, h.trim().parse().ok()?))
    };
    match parse() {
        Some((w, h)) if w > 0 && h > 0 => Ok((w, h)),
        _ => bail!("--resolution {text:?}: expected WIDTHxHEIGHT with both in 1..=65535, e.g. 346x260"),
    }
}

/// A built-in scene by name, or a scene file (a name ending `.toml`, or any existing file), and
/// whether it came from a file.
pub fn scene_from(spec: &str) -> anyhow::Result<(Scene, bool)> {
    if spec.ends_with(".toml") || Path::new(spec).is_file() {
        let text = std::fs::read_to_string(spec).with_context(|| format!("reading scene file {spec}"))?;
        return Ok((Scene::from_toml(&text).with_context(|| format!("scene file {spec}"))?, true));
    }
    Ok((Scene::named(spec)?, false))
}

/// Loads a built-in scene or a TOML file and applies the overrides.
fn load_scene(args: &Args) -> anyhow::Result<Scene> {
    let (mut scene, _) = scene_from(&args.scene)?;
    if let Some(res) = &args.resolution {
        let (w, h) = parse_resolution(res)?;
        scene = scene.with_resolution(w, h);
    }
    if let Some(f) = args.frames {
        scene = scene.with_frames(f);
    }
    if let Some(f) = args.fps {
        scene = scene.with_fps(f);
    }
    if let Some(hz) = args.noise_hz {
        scene = scene.with_noise_hz(hz);
    }
    if let Some(n) = args.hot_pixels {
        scene = scene.with_hot_pixels(n);
    }
    scene.validate().map_err(|e| hot_pixels_in_option_words(e, args, &scene))?;
    check_size(&scene)?;
    Ok(scene)
}

/// The scene's check refusing its hot pixels (more than half the sensor), in the words of the
/// option that asked for them: `--hot-pixels`, or a `--resolution` too small for the scene's own
/// hot pixels (the check names `noise.hot_pixels`, a field the user never set). Other errors, and
/// a scene file's own sizes, keep the check's words, which name the fields.
fn hot_pixels_in_option_words(e: evtrack_sim::SimError, args: &Args, scene: &Scene) -> anyhow::Error {
    let evtrack_sim::SimError::InvalidParameter { field, .. } = &e else { return e.into() };
    if field != "noise.hot_pixels" {
        return e.into();
    }
    let (w, h) = (scene.width, scene.height);
    let max = usize::from(w) * usize::from(h) / 2;
    let hot = scene.noise.hot_pixels as usize;
    match (args.hot_pixels, &args.resolution) {
        (Some(n), _) => anyhow::anyhow!("--hot-pixels {n}: at most half the sensor's pixels, {max} on {w}x{h}"),
        (None, Some(res)) => anyhow::anyhow!(
            "--resolution {res}: too small for scene {}, whose {hot} hot pixels need a sensor of at least {} pixels \
             (hot pixels are at most half of them); give a larger --resolution, or --hot-pixels {max}{}",
            scene.name,
            2 * hot,
            if max > 0 { " or fewer" } else { "" }
        ),
        (None, None) => e.into(),
    }
}

/// Why a scene made no events (a recording that no command reads), for [`run`]'s error.
fn why_no_events(scene: &Scene) -> String {
    let noise = scene.expected_noise_events();
    if scene.objects.is_empty() && noise == 0.0 && scene.noise.flicker.is_none() {
        return "it has no objects and no noise (no background activity, no hot pixels); give --noise-hz or \
                --hot-pixels, or a scene with objects"
            .into();
    }
    let objects = if scene.objects.is_empty() {
        "it has no objects".to_string()
    } else {
        format!("its {} objects fired no pixel", scene.objects.len())
    };
    format!(
        "its {} frames at {} fps last {} s, shorter than one event at the scene's rates (its noise is expected to \
         make {} events in that time, and {objects}); give more --frames or a lower --fps",
        scene.frames,
        scene.fps,
        Rounded(scene.duration_us() * 1e-6),
        Rounded(noise)
    )
}

/// Refuses a sensor too large for per-pixel maps before anything is simulated (it aborted on a
/// failed allocation). A noise rate whose events would not fit in memory the simulator refuses
/// itself (`SimError::TooMuchNoise`, which [`run`] words with this command's options).
pub fn check_size(scene: &Scene) -> anyhow::Result<()> {
    let pixels = usize::from(scene.width) * usize::from(scene.height);
    if pixels > evtrack_core::Resolution::MAX_MAP_PIXELS {
        bail!(
            "scene {}: the sensor is {}x{} ({pixels} pixels), but per-pixel maps are kept for at most {} pixels \
             (4096x4096); give a smaller --resolution",
            scene.name,
            scene.width,
            scene.height,
            evtrack_core::Resolution::MAX_MAP_PIXELS
        );
    }
    Ok(())
}

/// Runs `evtrack simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = OutFormat::mat_version(&args.mat_version).map_err(anyhow::Error::msg)?;
    let scene = load_scene(&args)?;
    // PREFIX names files: a directory (or a path ending in `/`) would give the hidden DIR/.mat.
    let ends_in_separator = args.out.as_os_str().to_string_lossy().ends_with(std::path::is_separator);
    if args.out.is_dir() || ends_in_separator || args.out.file_name().is_none() {
        bail!(
            "--out {}: expected a file prefix such as {} (writes PREFIX.mat, PREFIX_gt.csv, PREFIX_tracks.csv), \
             not a directory",
            args.out.display(),
            Path::new(&args.out).join(&scene.name).display()
        );
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        if dir.exists() {
            bail!("--out {}: {} is a file, not a directory", args.out.display(), dir.display());
        }
        bail!("output directory {} does not exist (from --out {})", dir.display(), args.out.display());
    }
    let started = std::time::Instant::now();
    let sim = simulate(&scene, args.seed).map_err(|e| match e {
        evtrack_sim::SimError::TooMuchNoise { .. } => {
            anyhow::anyhow!("simulating scene {}: {e} (lower --noise-hz, --hot-pixels or --frames)", scene.name)
        }
        e => anyhow::Error::new(e).context(format!("simulating scene {}", scene.name)),
    })?;
    tracing::info!(elapsed_ms = started.elapsed().as_millis() as u64, events = sim.labels.len(), "simulated");
    if sim.labels.is_empty() {
        bail!("scene {} made no events, nothing written: {}", scene.name, why_no_events(&scene));
    }
    let mat = with_suffix(&args.out, ".mat");
    let gt = with_suffix(&args.out, "_gt.csv");
    let tracks = with_suffix(&args.out, "_tracks.csv");
    // the files are staged beside their destinations and appear together (a failure on the way
    // leaves none of them new)
    let mut staged = vec![stage_recording(&mat, &sim.recording, format)?];
    staged.push(
        evtrack_io::stage_write(&gt, |w| evtrack_io::write_labels_to(w, sim.label_rows()))
            .with_context(|| format!("writing {}", gt.display()))?,
    );
    staged.push(
        evtrack_io::stage_write(&tracks, |w| evtrack_io::write_tracks_to(w, &sim.tracks))
            .with_context(|| format!("writing {}", tracks.display()))?,
    );
    if args.save_scene {
        let path = with_suffix(&args.out, "_scene.toml");
        let text = scene.to_toml()?;
        staged.push(
            evtrack_io::stage_write(&path, |w| w.write_all(text.as_bytes()))
                .with_context(|| format!("writing {}", path.display()))?,
        );
    }
    // (each error names its file)
    evtrack_io::commit_all(staged)?;
    let n = sim.labels.len();
    let noise = sim.stats.noise_events();
    println!(
        "scene {} ({}x{}, {} frames at {} fps, seed {}): {} events, {} signal, {} noise ({:.1} %), {} objects; wrote {}, {}, {}",
        scene.name,
        scene.width,
        scene.height,
        scene.frames,
        scene.fps,
        args.seed,
        n,
        sim.stats.signal_events,
        noise,
        if n > 0 { 100.0 * noise as f64 / n as f64 } else { 0.0 },
        scene.objects.len(),
        mat.display(),
        gt.display(),
        tracks.display()
    );
    Ok(())
}
