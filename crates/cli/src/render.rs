//! `evtrack render`: one PNG per window, optionally an animated GIF.
//!
//! Without `--labels`, each window is the paper's synthetic frame: a pixel
//! whose last event in the window was ON is white, OFF black, no event
//! mid-gray (128). With `--labels` (a `t_us,x,y,p,frame,label` file holding
//! one row per event of the recording, in order), the windows are the file's
//! `frame` values and the events are drawn on black, coloured by id (label 0
//! gray, ids by evtrack-viz's palette). A tracks file (`--tracks`, or by
//! default `tracks.csv` beside the labels, or `PREFIX_tracks.csv` beside
//! `PREFIX_gt.csv`) adds each object's hull in red, its centroid, a velocity
//! arrow, its id, and the window's mode (`tracking` when any object of the
//! window is tracked through an overlap, otherwise `clustering`, or `truth`).
//!
//! The files are written as one set: each is staged beside its destination and
//! all are renamed once every one is complete, so an error part way leaves the
//! output directory as it was. Then the outputs of an earlier render there that
//! this one does not rewrite (frames past its last, a `run.gif` it does not make)
//! are removed, and counted on stderr; no other file of the directory is touched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use evtrack_core::{Event, ObjectState, Resolution, TrackMode, WindowRule, render_frame, windows};
use evtrack_io::{GifWriter, check_track_windows, commit_all, read_labels, read_tracks, stage_gray_png, stage_rgb_png};
use evtrack_viz::{Canvas, colors, id_color};

use crate::frames::{GIF_NAME, file_name_text, frame_entries, frame_name};
use crate::manifest::Manifest;

/// Draw each window of a recording as a PNG (the synthetic frame, or events
/// coloured by label with hulls, centroids and velocities), optionally an
/// animated GIF of the whole run.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input recording (MAT v5/v7/v7.3 davis struct, AEDAT4, Prophesee RAW EVT 2.0/3.0, text or CSV).
    pub input: PathBuf,
    /// How to read the input (overrides of what the reader detects).
    #[command(flatten)]
    pub read: crate::info::ReadArgs,
    /// Output directory (created if needed): frame_00000.png, ... , run.gif and render.json (the
    /// frames written, each with its SHA-256). Frames and a run.gif of an earlier render there
    /// that this run does not rewrite are removed; a frame_NNNNN.png that render did not write
    /// there, or that changed since (a painted mask), stops the render before anything is touched.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// How to cut the recording into windows: aps, aps-drop-tail, time:US or
    /// count:N (default aps). Not allowed with --labels, whose `frame` column
    /// gives the windows.
    #[arg(long, value_name = "RULE", conflicts_with = "labels")]
    pub window: Option<WindowRule>,
    /// Per-event labels CSV (`t_us,x,y,p,frame,label`, one row per event of IN, in order).
    #[arg(long, value_name = "CSV")]
    pub labels: Option<PathBuf>,
    /// Tracks CSV (`frame,id,mode,cx,cy,vx,vy,hull`). Default with --labels:
    /// tracks.csv beside the labels file (or PREFIX_tracks.csv beside PREFIX_gt.csv) if it exists.
    #[arg(long, value_name = "CSV")]
    pub tracks: Option<PathBuf>,
    /// Do not look for a tracks file beside the labels.
    #[arg(long, conflicts_with = "tracks")]
    pub no_tracks: bool,
    /// Integer upscale factor (nearest neighbour), 1..=16. Default: 1 for
    /// plain synthetic frames (sensor-sized, as masks must be), 2 with labels or tracks.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=16))]
    pub scale: Option<u32>,
    /// Also write an animated GIF of all windows, DIR/run.gif.
    #[arg(long)]
    pub gif: bool,
    /// GIF frame delay in hundredths of a second.
    #[arg(long, value_name = "CS", default_value_t = 4)]
    pub gif_delay: u16,
    /// Velocity arrows show the displacement over this many seconds (0 hides them).
    #[arg(long, value_name = "S", default_value_t = evtrack_viz::DEFAULT_ARROW_SECONDS, value_parser = parse_arrow_seconds)]
    pub arrow_seconds: f64,
}

/// A finite, non-negative number of seconds (NaN would silently draw no arrow).
fn parse_arrow_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{s}`: expected a finite number of seconds >= 0")),
    }
}

/// The largest image drawn, in pixels (16384 x 16384: a 1280 x 720 sensor at scale 16 fits).
const MAX_IMAGE_PIXELS: u64 = 1 << 28;

/// The tracks file to use: the explicit one, or one beside the labels file.
fn tracks_path(args: &Args) -> Option<PathBuf> {
    if let Some(t) = &args.tracks {
        return Some(t.clone());
    }
    if args.no_tracks {
        return None;
    }
    let labels = args.labels.as_ref()?;
    let dir = labels.parent().unwrap_or(Path::new(""));
    let mut candidates = vec![dir.join("tracks.csv")];
    if let Some(prefix) = labels.file_name().and_then(|n| n.to_str()).and_then(|n| n.strip_suffix("_gt.csv")) {
        candidates.insert(0, dir.join(format!("{prefix}_tracks.csv")));
    }
    candidates.into_iter().find(|p| p.is_file())
}

/// One window to draw: its events, with their labels when known.
struct Frame<'a> {
    index: usize,
    events: Vec<&'a Event>,
    labels: Option<Vec<u32>>,
}

/// Maps a pixel coordinate of the sensor to the centre of its upscaled block.
fn scaled(p: [f64; 2], s: u32) -> [f64; 2] {
    let s = s as f64;
    [p[0] * s + (s - 1.0) / 2.0, p[1] * s + (s - 1.0) / 2.0]
}

/// Draws hulls, centroids, arrows, ids and the mode of a window's objects.
fn draw_objects(c: &mut Canvas, objects: &[&ObjectState], scale: u32, arrow_seconds: f64) {
    let t = (scale / 2).max(1);
    for o in objects {
        let hull: Vec<[f64; 2]> = o.hull.iter().map(|&p| scaled(p, scale)).collect();
        c.polygon(&hull, colors::RED, scale.div_ceil(2));
    }
    let text_scale = scale.max(1);
    for o in objects {
        let cen = scaled(o.centroid, scale);
        let tip = [
            cen[0] + o.velocity[0] * arrow_seconds * scale as f64,
            cen[1] + o.velocity[1] * arrow_seconds * scale as f64,
        ];
        // Black under-strokes keep the white arrow and marker visible on any colour.
        c.arrow(cen, tip, colors::BLACK, t + 2, 3.0 * scale as f64);
        c.arrow(cen, tip, colors::WHITE, t, 3.0 * scale as f64);
        let r = scale as f64;
        c.disc(cen[0], cen[1], 2.0 * r + 1.5, colors::BLACK);
        c.disc(cen[0], cen[1], 2.0 * r + 0.5, colors::WHITE);
        c.disc(cen[0], cen[1], r, id_color(o.id));
        let label = format!("{}", o.id);
        let r = 2.0 * r + 3.0;
        // (the id on the side the arrow does not point to, so that it never covers the arrow)
        let (lw, lh) = evtrack_viz::font::text_size(&label, text_scale);
        let (lw, lh) = (f64::from(lw + 2 * text_scale), f64::from(lh + 2 * text_scale));
        let x = if o.velocity[0] > 0.0 { cen[0] - r - lw } else { cen[0] + r };
        let y = if o.velocity[1] < 0.0 { cen[1] + r } else { cen[1] - r - lh };
        c.text_boxed(x.round() as i64, y.round() as i64, &label, [id_color(o.id), colors::BLACK], text_scale);
    }
}

/// The window's mode as written on the image: the objects' mode when they share one, else
/// `tracking 2, 5` (the ids tracking through an overlap; the others are clustered).
fn window_mode(objects: &[&ObjectState]) -> Option<String> {
    let first = objects.first()?.mode;
    if objects.iter().all(|o| o.mode == first) {
        return Some(first.as_str().to_string());
    }
    let tracking: Vec<String> =
        objects.iter().filter(|o| o.mode == TrackMode::Tracking).map(|o| o.id.to_string()).collect();
    Some(if tracking.is_empty() {
        TrackMode::Clustering.as_str().to_string()
    } else {
        format!("tracking {}", tracking.join(", "))
    })
}

/// Runs `evtrack render`.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::outputs::refuse_a_non_directory("--out", &args.out)?;
    crate::manifest::refuse_unknown_frames(&args.out)?;
    let rec = crate::info::load_checked(&args.input, &args.read)?.recording;
    let res = rec.resolution();
    let events = rec.events();
    let label_rows = match &args.labels {
        Some(p) => {
            let rows = read_labels(p)?;
            evtrack_io::check_label_rows(&rows, events, p)
                .with_context(|| format!("against the recording {}", args.input.display()))?;
            // Windows are consecutive time ranges and the rows are in recording order, so the
            // frame never goes back; a row that does is corrupt (and could ask for a million
            // empty frames).
            if let Some(i) = (1..rows.len()).find(|&i| rows[i].frame < rows[i - 1].frame) {
                bail!(
                    "{} line {}: frame {} after frame {} on line {}: the `frame` column never decreases (one row \
                     per event in recording order, windows in time order)",
                    p.display(),
                    i + 2,
                    rows[i].frame,
                    rows[i - 1].frame,
                    i + 1
                );
            }
            Some(rows)
        }
        None => None,
    };
    let tracks = match tracks_path(&args) {
        Some(p) => {
            let t = read_tracks(&p)?;
            tracing::info!(file = %p.display(), rows = t.len(), "drawing tracks");
            warn_far_off_sensor(&p, &t, res);
            t
        }
        None => Vec::new(),
    };
    let mut by_window: BTreeMap<u32, Vec<&ObjectState>> = BTreeMap::new();
    for o in &tracks {
        by_window.entry(o.window).or_default().push(o);
    }

    let frames: Vec<Frame<'_>> = match &label_rows {
        Some(rows) => {
            let max_frame = rows.iter().map(|r| r.frame).max().map_or(0, |m| m as usize);
            if max_frame > events.len() + 1_000_000 {
                bail!(
                    "{}: frame index {max_frame} is far beyond the {} events (at most events + 1000000 windows are drawn)",
                    args.labels.as_ref().map_or(String::new(), |p| p.display().to_string()),
                    events.len()
                );
            }
            let n = if rows.is_empty() { 0 } else { max_frame + 1 };
            let mut frames: Vec<Frame<'_>> =
                (0..n).map(|index| Frame { index, events: Vec::new(), labels: Some(Vec::new()) }).collect();
            for (e, r) in events.iter().zip(rows) {
                let f = &mut frames[r.frame as usize];
                f.events.push(e);
                if let Some(l) = f.labels.as_mut() {
                    l.push(r.label);
                }
            }
            frames
        }
        None => {
            let rule = args.window.clone().unwrap_or_default();
            crate::info::check_window_count(&args.input, &rec, &rule)?;
            let ws = windows(&rec, &rule).with_context(|| format!("cutting {} into windows", args.input.display()))?;
            ws.iter()
                .map(|w| Frame { index: w.index, events: events[w.range.clone()].iter().collect(), labels: None })
                .collect()
        }
    };
    if frames.is_empty() {
        bail!("{} has no events: nothing to render", args.input.display());
    }
    if let Some(p) = tracks_path(&args) {
        let of = match &args.labels {
            Some(l) => format!("the `frame` column of {} (for {})", l.display(), args.input.display()),
            None => format!("{} with window rule {}", args.input.display(), args.window.clone().unwrap_or_default()),
        };
        check_track_windows(&tracks, &p, frames.len(), &of)?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating the output directory {}", args.out.display()))?;
    let scale = args.scale.unwrap_or(if label_rows.is_some() || !tracks.is_empty() { 2 } else { 1 });
    let (w, h) = (res.width as u32 * scale, res.height as u32 * scale);
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        bail!(
            "--scale {scale} makes {w}x{h} images of the {}x{} sensor of {}, more than {MAX_IMAGE_PIXELS} pixels; \
             give a smaller --scale",
            res.width,
            res.height,
            args.input.display()
        );
    }
    let gif_path = args.out.join(GIF_NAME);
    let mut gif = if args.gif { Some(GifWriter::new(&gif_path, w, h, args.gif_delay)?) } else { None };
    // Every file is staged and all are renamed at the end: a failure part way (a full disk, say)
    // leaves no half-rendered set of frames behind, and a rerun's frames appear all at once.
    let mut staged = Vec::with_capacity(frames.len() + 1);
    for f in &frames {
        let path = args.out.join(frame_name(f.index));
        let objects = by_window.get(&(f.index as u32)).map_or(&[][..], |v| v.as_slice());
        if f.labels.is_none() && objects.is_empty() {
            // The paper's synthetic frame, nothing drawn over it (masks are painted over these).
            let owned: Vec<Event> = f.events.iter().map(|e| **e).collect();
            let frame = render_frame(&owned, res);
            let c = Canvas::from_frame(&frame).upscale(scale);
            if scale == 1 {
                staged.push(stage_gray_png(&path, &frame)?);
            } else {
                staged.push(stage_rgb_png(&path, c.width(), c.height(), c.pixels())?);
            }
            if let Some(g) = gif.as_mut() {
                g.add_frame(c.pixels())?;
            }
            continue;
        }
        let mut c = match &f.labels {
            None => {
                let owned: Vec<Event> = f.events.iter().map(|e| **e).collect();
                Canvas::from_frame(&render_frame(&owned, res))
            }
            Some(labels) => {
                let mut c = Canvas::new(res.width as u32, res.height as u32, colors::BLACK);
                // Noise first, so that objects stay visible where both fired.
                for pass_noise in [true, false] {
                    for (e, &l) in f.events.iter().zip(labels) {
                        if (l == 0) == pass_noise {
                            c.set(e.x as i64, e.y as i64, id_color(l));
                        }
                    }
                }
                c
            }
        }
        .upscale(scale);
        if !objects.is_empty() {
            draw_objects(&mut c, objects, scale, args.arrow_seconds);
        }
        let ts = scale.max(1);
        let mut caption = format!("frame {}", f.index);
        if let Some(mode) = window_mode(objects) {
            caption.push_str(&format!("  {mode}"));
        }
        c.text_boxed(2, 2, &caption, [colors::WHITE, colors::BLACK], ts);
        staged.push(stage_rgb_png(&path, c.width(), c.height(), c.pixels())?);
        if let Some(g) = gif.as_mut() {
            g.add_frame(c.pixels())?;
        }
    }
    let n = frames.len();
    let animated = gif.is_some();
    if let Some(g) = gif {
        staged.push(g.finish_staged()?);
    }
    let stale = earlier_outputs(&args.out, n, animated)?;
    commit_all(staged)?;
    if animated {
        eprintln!("wrote {n} frames to {} and {}", args.out.display(), gif_path.display());
    } else {
        eprintln!("wrote {n} frames to {}", args.out.display());
    }
    remove_earlier_outputs(&args.out, &stale)?;
    Manifest::of_frames(&args.out, n)?.write(&args.out)
}

/// Warns when tracks lie far off the sensor (centroids more than half the sensor's size outside
/// it: an object tracked through the sensor's edge is predicted a little outside, never that
/// far), which is what the tracks of another recording (another sensor) look like.
fn warn_far_off_sensor(path: &Path, tracks: &[ObjectState], res: Resolution) {
    let (w, h) = (f64::from(res.width), f64::from(res.height));
    let far = |o: &&ObjectState| {
        let [x, y] = o.centroid;
        x < -0.5 * w || x > 1.5 * w || y < -0.5 * h || y > 1.5 * h
    };
    let off: Vec<&ObjectState> = tracks.iter().filter(far).collect();
    if let Some(first) = off.first() {
        eprintln!(
            "warning: {}: {} of its {} object rows have centroids far outside the {}x{} sensor (first: id {} in \
             window {} at ({:.1}, {:.1})): the tracks of another recording?",
            path.display(),
            off.len(),
            tracks.len(),
            res.width,
            res.height,
            first.id,
            first.window,
            first.centroid[0],
            first.centroid[1]
        );
    }
}

/// The files of an earlier render in `dir` that this one (`frames` frames `0..frames`, and
/// `run.gif` when `gif`) does not rewrite: frames past the last, and a GIF this run does not
/// make. Only regular files named as render names its outputs ([`frame_name`], [`GIF_NAME`]);
/// nothing else in the directory is touched.
fn earlier_outputs(dir: &Path, frames: usize, gif: bool) -> anyhow::Result<Vec<PathBuf>> {
    let regular = |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file());
    let mut stale: Vec<PathBuf> =
        frame_entries(dir)?.into_iter().filter(|(i, p)| *i >= frames && regular(p)).map(|(_, p)| p).collect();
    let gif_path = dir.join(GIF_NAME);
    if !gif && regular(&gif_path) {
        stale.push(gif_path);
    }
    Ok(stale)
}

/// Removes `stale` ([`earlier_outputs`]) once the new frames are in place, and says what went:
/// frames of an earlier render left beside the new ones read as part of this one.
fn remove_earlier_outputs(dir: &Path, stale: &[PathBuf]) -> anyhow::Result<()> {
    if stale.is_empty() {
        return Ok(());
    }
    for p in stale {
        std::fs::remove_file(p).with_context(|| format!("removing {}, left by an earlier render", p.display()))?;
    }
    let name = |p: &PathBuf| file_name_text(p);
    let (gifs, frames): (Vec<&PathBuf>, Vec<&PathBuf>) = stale.iter().partition(|p| name(p) == GIF_NAME);
    let mut what = Vec::new();
    match frames.as_slice() {
        [] => {}
        [one] => what.push(format!("1 frame ({})", name(one))),
        [first, .., last] => what.push(format!("{} frames ({} .. {})", frames.len(), name(first), name(last))),
    }
    if !gifs.is_empty() {
        what.push(GIF_NAME.to_string());
    }
    eprintln!(
        "removed {} of an earlier render from {}, which this run does not rewrite",
        what.join(" and "),
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_caption_names_the_tracking_ids_of_a_mixed_window() {
        let o =
            |id, mode| ObjectState { window: 0, id, mode, centroid: [0.0; 2], velocity: [0.0; 2], hull: Vec::new() };
        let (a, b, c) = (o(1, TrackMode::Clustering), o(2, TrackMode::Tracking), o(5, TrackMode::Tracking));
        assert_eq!(window_mode(&[]), None);
        assert_eq!(window_mode(&[&a]).as_deref(), Some("clustering"));
        assert_eq!(window_mode(&[&b, &c]).as_deref(), Some("tracking"));
        assert_eq!(window_mode(&[&a, &b, &c]).as_deref(), Some("tracking 2, 5"));
    }
}
