//! `evtrack label`: ground truth from hand-drawn masks (the paper's section 4.5).
//!
//! One mask per window, `DIR/frame_00000.png`, `frame_00001.png`, ... (the
//! names `evtrack render` gives the synthetic frames, so a mask can be painted
//! over its frame in any image editor), sensor-sized, any PNG colour type.
//! Every event of window `i` gets the id of the mask colour at its pixel; a
//! window without a mask file gets label 0 for all its events (with a
//! warning; a directory holding none of the masks is an error; a mask for a
//! window the recording does not have is named in a warning and not used). Events after
//! the last window (only with `aps-drop-tail`) get label 0 and frame index =
//! number of windows.
//!
//! # Colour-to-id rule (deterministic across files)
//!
//! For a pixel colour `(r, g, b)` (fully transparent pixels read as black):
//! 1. gray (`max - min <= tolerance`, so black, white and every gray
//!    including the synthetic frame's 128) means background, id 0;
//! 2. a colour listed in `--colors FILE` gets the id given there (0 allowed);
//! 3. a colour of evtrack-viz's id palette gets that palette's id: palette
//!    colour `i` (the colour `evtrack render --labels` draws id `i` in,
//!    `ID_PALETTE[i - 1]`) means id `i`, for `i` in 1..=24;
//!    with `--tolerance T > 0`, rules 2 and 3 also accept the nearest listed
//!    colour within `T` on every channel (for brushes that blend edges);
//! 4. any other colour gets a new id, in order of first appearance: mask files
//!    in window order, pixels row by row; new ids start above 24 and above
//!    every id of the `--colors` file. The same colour means the same id in
//!    every file. The table of new colours is printed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use evtrack_core::{LabelRow, WindowRule, windows};
use evtrack_io::{read_png_rgb, write_labels};
use evtrack_viz::{ID_PALETTE, Rgb};

use crate::frames::{file_name_text, frame_entries, frame_name};

/// The options of `evtrack label` (its help text is on the subcommand in `main.rs`).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input recording (MAT v5/v7/v7.3 davis struct, AEDAT4, Prophesee RAW EVT 2.0/3.0, text or CSV).
    pub input: PathBuf,
    /// How to read the input (overrides of what the reader detects).
    #[command(flatten)]
    pub read: crate::info::ReadArgs,
    /// Directory of masks frame_00000.png, frame_00001.png, ... (one per window).
    #[arg(long, value_name = "DIR")]
    pub masks: PathBuf,
    /// Output label CSV (`t_us,x,y,p,frame,label`): a name ending in .csv, not one of the inputs.
    #[arg(long, value_name = "CSV")]
    pub out: PathBuf,
    /// How to cut the recording into windows: aps, aps-drop-tail, time:US or count:N.
    #[arg(long, value_name = "RULE", default_value = "aps")]
    pub window: WindowRule,
    /// Colour-to-id map: one `COLOR ID` per line, COLOR as #rrggbb, rrggbb or
    /// r,g,b; empty lines and lines starting with // are ignored.
    #[arg(long, value_name = "FILE")]
    pub colors: Option<PathBuf>,
    /// Per-channel tolerance for gray and for matching listed/palette colours (0 = exact).
    #[arg(long, value_name = "T", default_value_t = 0)]
    pub tolerance: u8,
}

/// Parses a colour map file's text (see [`Args::colors`]).
pub(crate) fn parse_color_map(text: &str, file: &Path) -> anyhow::Result<Vec<(Rgb, u32)>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with("//") {
            continue;
        }
        let bad = |what: &str| {
            anyhow::anyhow!(
                "{} line {}: {what} in `{line}`; expected `COLOR ID` with COLOR as #rrggbb, rrggbb or r,g,b and ID an integer",
                file.display(),
                i + 1
            )
        };
        let mut parts = line.split_whitespace();
        let (Some(color), Some(id), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err(bad("not two fields"));
        };
        let rgb = parse_color(color).ok_or_else(|| bad("bad colour"))?;
        let id: u32 = id.parse().map_err(|_| bad("bad id"))?;
        if let Some((_, prev)) = out.iter().find(|(c, _)| *c == rgb)
            && *prev != id
        {
            return Err(bad(&format!("colour listed twice with ids {prev} and {id}")));
        }
        out.push((rgb, id));
    }
    Ok(out)
}

fn parse_color(s: &str) -> Option<Rgb> {
    if s.contains(',') {
        let v: Vec<u8> = s.split(',').map(|c| c.trim().parse().ok()).collect::<Option<_>>()?;
        return (v.len() == 3).then(|| [v[0], v[1], v[2]]);
    }
    let hex = s.strip_prefix('#').unwrap_or(s);
    if hex.len() != 6 || !hex.is_ascii() {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// The colour-to-id rule (see the module docs), with its state of new colours.
#[derive(Debug)]
pub(crate) struct ColorRule {
    listed: Vec<(Rgb, u32)>,
    tolerance: u8,
    cache: HashMap<Rgb, u32>,
    next_id: u32,
    /// New colours in order of first appearance: (colour, id, mask file).
    pub(crate) new_colors: Vec<(Rgb, u32, PathBuf)>,
}

impl ColorRule {
    pub(crate) fn new(map: Vec<(Rgb, u32)>, tolerance: u8) -> Self {
        let max_listed = map.iter().map(|(_, id)| *id).max().unwrap_or(0);
        let next_id = max_listed.max(ID_PALETTE.len() as u32) + 1;
        let mut listed = map;
        for (i, c) in ID_PALETTE.iter().enumerate() {
            if !listed.iter().any(|(l, _)| l == c) {
                listed.push((*c, i as u32 + 1));
            }
        }
        Self { listed, tolerance, cache: HashMap::new(), next_id, new_colors: Vec::new() }
    }

    fn classify(&mut self, c: Rgb, file: &Path) -> u32 {
        if let Some(&id) = self.cache.get(&c) {
            return id;
        }
        let t = self.tolerance as i32;
        let (mx, mn) = (c.iter().max().copied().unwrap_or(0), c.iter().min().copied().unwrap_or(0));
        let id = if (mx - mn) as i32 <= t {
            0
        } else if let Some((_, id)) = self.listed.iter().find(|(l, _)| *l == c) {
            *id
        } else if let Some((_, id)) = self
            .listed
            .iter()
            .map(|(l, id)| ((0..3).map(|k| (l[k] as i32 - c[k] as i32).abs()).max().unwrap_or(0), *id))
            .filter(|(d, _)| *d <= t)
            .min_by_key(|(d, _)| *d)
        {
            id
        } else {
            let id = self.next_id;
            self.next_id += 1;
            self.new_colors.push((c, id, file.to_path_buf()));
            id
        };
        self.cache.insert(c, id);
        id
    }

    /// The id of every pixel of a mask, row-major.
    pub(crate) fn ids(&mut self, mask: &evtrack_io::RgbImage, file: &Path) -> Vec<u32> {
        mask.pixels.chunks_exact(3).map(|p| self.classify([p[0], p[1], p[2]], file)).collect()
    }
}

/// The file names of the first 10 of `paths`, comma-separated.
fn shown_names(paths: &[&Path]) -> String {
    let names: Vec<String> = paths.iter().take(10).map(|p| file_name_text(p)).collect();
    names.join(", ")
}

/// Runs `evtrack label`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !args.masks.is_dir() {
        bail!("the masks directory {} does not exist or is not a directory", args.masks.display());
    }
    // every mask of the directory, whatever windows the recording turns out to have
    let masks: Vec<(usize, PathBuf)> = frame_entries(&args.masks)?.into_iter().filter(|(_, p)| p.is_file()).collect();
    let mut inputs: Vec<&Path> = vec![&args.input];
    inputs.extend(args.colors.as_deref());
    inputs.extend(masks.iter().map(|(_, p)| p.as_path()));
    crate::outputs::refuse_overwriting_inputs("--out", &args.out, &inputs)?;
    if !args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) {
        bail!(
            "--out {}: the output is a label CSV (`t_us,x,y,p,frame,label`); give a file name ending in .csv",
            args.out.display()
        );
    }
    let map = match &args.colors {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading the colour map {}", p.display()))?;
            parse_color_map(&text, p)?
        }
        None => Vec::new(),
    };
    let rec = crate::info::load_checked(&args.input, &args.read)?.recording;
    let res = rec.resolution();
    crate::info::check_window_count(&args.input, &rec, &args.window)?;
    let ws = windows(&rec, &args.window).with_context(|| format!("cutting {} into windows", args.input.display()))?;
    let extra: Vec<&Path> = masks.iter().filter(|(i, _)| *i >= ws.len()).map(|(_, p)| p.as_path()).collect();
    if !extra.is_empty() {
        eprintln!(
            "warning: {} mask(s) in {} are for no window and are not used: {}{}; {} has {} windows with rule {} \
             (masks frame_00000.png .. {}): masks of another window rule?",
            extra.len(),
            args.masks.display(),
            shown_names(&extra),
            if extra.len() > 10 { ", ..." } else { "" },
            args.input.display(),
            ws.len(),
            args.window,
            frame_name(ws.len().saturating_sub(1))
        );
    }
    let events = rec.events();
    let tail_frame = ws.len() as u32;
    let mut rows: Vec<LabelRow> =
        events.iter().map(|e| LabelRow { t_us: e.t, x: e.x, y: e.y, p: e.p, frame: tail_frame, label: 0 }).collect();
    let mut rule = ColorRule::new(map, args.tolerance);
    let (mut found, mut missing) = (0usize, Vec::new());
    for w in &ws {
        for r in &mut rows[w.range.clone()] {
            r.frame = w.index as u32;
        }
        let path = args.masks.join(frame_name(w.index));
        if !path.is_file() {
            missing.push(w.index);
            continue;
        }
        let mask = read_png_rgb(&path)?;
        if (mask.width, mask.height) != (res.width as u32, res.height as u32) {
            bail!(
                "mask {} is {}x{} but the sensor is {}x{}: masks must be sensor-sized \
                 (paint over frames made by `evtrack render` without --scale)",
                path.display(),
                mask.width,
                mask.height,
                res.width,
                res.height
            );
        }
        found += 1;
        let ids = rule.ids(&mask, &path);
        for r in &mut rows[w.range.clone()] {
            r.label = ids[res.index(r.x, r.y)];
        }
    }
    if found == 0 {
        bail!(
            "{} holds none of the {} masks frame_00000.png .. frame_{:05}.png (one per window of {}, rule {}): \
             nothing to label",
            args.masks.display(),
            ws.len(),
            ws.len().saturating_sub(1),
            args.input.display(),
            args.window
        );
    }
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|&i| frame_name(i)).collect();
        eprintln!(
            "warning: {} of {} windows have no mask in {} (their events get label 0): {}{}",
            missing.len(),
            ws.len(),
            args.masks.display(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        );
    }
    let tail = rows.iter().filter(|r| r.frame == tail_frame).count();
    if tail > 0 {
        eprintln!("warning: {tail} events after the last window get frame {tail_frame} and label 0");
    }
    for (c, id, file) in &rule.new_colors {
        eprintln!(
            "colour #{:02x}{:02x}{:02x} (first in {}) is not in the palette: id {id}",
            c[0],
            c[1],
            c[2],
            file.display()
        );
    }
    if rule.new_colors.len() > 24 {
        eprintln!(
            "warning: {} colours outside the palette: an anti-aliased brush? Paint with flat colours or use --tolerance",
            rule.new_colors.len()
        );
    }
    if rows.iter().all(|r| r.label == 0) {
        eprintln!(
            "warning: no event lies on an object's colour in the masks of {}: every event gets label 0 (gray, black \
             and white are background; paint objects in other colours, see --help)",
            args.masks.display()
        );
    }
    write_labels(&args.out, &rows)?;
    let mut counts: std::collections::BTreeMap<u32, usize> = Default::default();
    for r in &rows {
        *counts.entry(r.label).or_default() += 1;
    }
    let summary: Vec<String> = counts.iter().map(|(id, n)| format!("{id}: {n}")).collect();
    eprintln!(
        "labelled {} events in {} windows ({found} masks) -> {}; events per id: {}",
        rows.len(),
        ws.len(),
        args.out.display(),
        summary.join(", ")
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_rule_is_deterministic_and_documented() {
        let mut rule = ColorRule::new(vec![([10, 200, 30], 7), ([0, 102, 255], 40)], 0);
        let f = Path::new("m.png");
        assert_eq!(rule.classify([0, 0, 0], f), 0);
        assert_eq!(rule.classify([255, 255, 255], f), 0);
        assert_eq!(rule.classify([128, 128, 128], f), 0);
        assert_eq!(rule.classify([10, 200, 30], f), 7, "listed colour");
        assert_eq!(rule.classify([0, 102, 255], f), 40, "the map overrides the palette");
        assert_eq!(rule.classify(ID_PALETTE[1], f), 2, "palette colour 2 means id 2");
        assert_eq!(rule.classify([1, 2, 250], f), 41, "new colours start above the palette and the map");
        assert_eq!(rule.classify([250, 2, 1], f), 42);
        assert_eq!(rule.classify([1, 2, 250], f), 41, "same colour, same id");
        assert_eq!(rule.new_colors.len(), 2);
        let mut tol = ColorRule::new(vec![], 6);
        assert_eq!(tol.classify([130, 125, 128], f), 0, "near-gray is background");
        assert_eq!(tol.classify([4, 100, 250], f), 1, "near palette colour 1");
        assert_eq!(tol.classify([4, 100, 240], f), 25, "too far from every palette colour");
    }

    #[test]
    fn colour_map_file() {
        let p = Path::new("colors.txt");
        let m = parse_color_map("// hands\n#ff0000 1\n00ff00 2\n\n0,0,255 3\n", p).unwrap();
        assert_eq!(m, vec![([255, 0, 0], 1), ([0, 255, 0], 2), ([0, 0, 255], 3)]);
        let e = parse_color_map("#ff00 1\n", p).unwrap_err().to_string();
        assert!(e.contains("colors.txt line 1") && e.contains("bad colour"), "{e}");
        let e = parse_color_map("#ff0000 1\n#ff0000 2\n", p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("twice"), "{e}");
        assert!(parse_color_map("#ff0000 x\n", p).is_err());
        assert!(parse_color_map("#ff0000\n", p).is_err());
    }
}
