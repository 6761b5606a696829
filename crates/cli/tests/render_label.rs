//! End-to-end tests of `evtrack render` and `evtrack label`.
//!
//! The mask test paints known polygons with evtrack-viz's `fill_polygon`
//! (rasterisation rule: a pixel is painted when its centre, the point
//! `(x, y)` in event coordinates, is inside the polygon by
//! `point_in_polygon`'s even-odd rule) and checks that `evtrack label`
//! reproduces, for every event, the label computed directly from the
//! polygons by `point_in_polygon` (the last polygon containing the event wins,
//! as the last one painted covers the others). Under this rule the two agree
//! exactly: the bound on disagreeing events is 0.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use evtrack_core::{Event, LabelRow, ObjectState, Recording, Resolution, TrackMode, WindowRule, windows};
use evtrack_io::{
    OutFormat, read_gif, read_labels, read_png_rgb, write_labels, write_recording, write_rgb_png, write_tracks,
};
use evtrack_viz::{Canvas, colors, id_color, point_in_polygon};

const RES: Resolution = Resolution { width: 60, height: 40 };
const APS: [i64; 3] = [10_000, 20_000, 30_000];

fn evtrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().expect("evtrack runs")
}

fn ok(out: &Output) {
    assert!(out.status.success(), "evtrack failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// A small seeded generator (xorshift64*), enough for test data.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Four windows (three APS timestamps plus the tail), 400 events each, spread over the sensor.
fn recording() -> Recording {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut events = Vec::new();
    for w in 0..4i64 {
        let mut ts: Vec<i64> = (0..400).map(|_| w * 10_000 + rng.below(10_000) as i64).collect();
        ts.sort();
        for t in ts {
            events.push(Event::new(t, rng.below(60) as u16, rng.below(40) as u16, rng.below(2) == 1));
        }
    }
    Recording::new(RES, events, APS.to_vec()).unwrap()
}

/// The polygons painted in window `w`, in painting order, with their colours.
fn polygons(w: usize) -> Vec<(Vec<[f64; 2]>, [u8; 3])> {
    let dx = 6.0 * w as f64;
    let mut out = vec![
        (vec![[3.0 + dx, 4.0], [25.5 + dx, 7.25], [12.0 + dx, 30.7]], id_color(1)),
        (vec![[18.0, 10.0], [40.0, 10.0], [40.0, 26.0], [18.0, 26.0]], id_color(2)),
    ];
    if w == 1 {
        // A colour outside the palette: the first new colour gets id 25.
        out.push((vec![[45.0, 2.0], [58.5, 2.0], [58.5, 38.0], [50.0, 20.0]], [10, 200, 30]));
    }
    out
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write_masks(dir: &Path, windows: &[usize]) {
    std::fs::create_dir_all(dir).unwrap();
    for &w in windows {
        let mut c = Canvas::new(RES.width as u32, RES.height as u32, colors::BLACK);
        for (poly, col) in polygons(w) {
            c.fill_polygon(&poly, col);
        }
        write_rgb_png(&dir.join(format!("frame_{w:05}.png")), c.width(), c.height(), c.pixels()).unwrap();
    }
}

fn write_rec(dir: &Path) -> (PathBuf, Recording) {
    let rec = recording();
    let p = dir.join("rec.mat");
    write_recording(&p, &rec, OutFormat::MatV5).unwrap();
    (p, rec)
}

#[test]
fn masks_from_polygons_reproduce_point_in_polygon_labels() {
    let d = tmp();
    let (rec_path, rec) = write_rec(d.path());
    let masks = d.path().join("masks");
    // Window 3 (the tail) has no mask: its events must be labelled 0.
    write_masks(&masks, &[0, 1, 2]);
    let gt = d.path().join("gt.csv");
    let out = evtrack(&["label", s(&rec_path), "--masks", s(&masks), "--out", s(&gt)]);
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("1 of 4 windows have no mask"), "{stderr}");
    assert!(stderr.contains("#0ac81e") && stderr.contains("id 25"), "{stderr}");

    let rows = read_labels(&gt).unwrap();
    let ws = windows(&rec, &WindowRule::Aps { keep_tail: true }).unwrap();
    assert_eq!(ws.len(), 4);
    assert_eq!(rows.len(), rec.events().len());
    let mut per_label = [0usize; 26];
    for w in &ws {
        for i in w.range.clone() {
            let e = rec.events()[i];
            let mut want = 0;
            if w.index < 3 {
                for (poly, col) in polygons(w.index) {
                    if point_in_polygon(&poly, e.x as f64, e.y as f64) {
                        want = if col == [10, 200, 30] { 25 } else { evtrack_viz::palette_id(col).unwrap() };
                    }
                }
            }
            let r = rows[i];
            assert_eq!((r.t_us, r.x, r.y, r.p), (e.t, e.x, e.y, e.p), "row {i} is not event {i}");
            assert_eq!(r.frame as usize, w.index, "row {i}");
            assert_eq!(r.label, want, "event {i} at ({}, {}) in window {}", e.x, e.y, w.index);
            per_label[want as usize] += 1;
        }
    }
    assert!(per_label[1] > 50 && per_label[2] > 50 && per_label[25] > 10 && per_label[0] > 400, "{per_label:?}");
}

#[test]
fn label_rejects_wrongly_sized_masks_naming_file_and_sizes() {
    let d = tmp();
    let (rec_path, _) = write_rec(d.path());
    let masks = d.path().join("masks");
    std::fs::create_dir_all(&masks).unwrap();
    let c = Canvas::new(120, 80, colors::BLACK);
    write_rgb_png(&masks.join("frame_00001.png"), 120, 80, c.pixels()).unwrap();
    let gt = d.path().join("gt.csv");
    let out = evtrack(&["label", s(&rec_path), "--masks", s(&masks), "--out", s(&gt)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("frame_00001.png") && err.contains("120x80") && err.contains("60x40"), "{err}");
    assert!(!gt.exists(), "no partial output");
}

#[test]
fn render_writes_the_synthetic_frames_and_a_gif() {
    let d = tmp();
    let (rec_path, rec) = write_rec(d.path());
    let out_dir = d.path().join("frames");
    ok(&evtrack(&["render", s(&rec_path), "--out", s(&out_dir), "--gif"]));
    let ws = windows(&rec, &WindowRule::default()).unwrap();
    for w in &ws {
        let img = read_png_rgb(&out_dir.join(format!("frame_{:05}.png", w.index))).unwrap();
        assert_eq!((img.width, img.height), (60, 40));
        let mut want = vec![[128u8; 3]; RES.pixels()];
        for e in &rec.events()[w.range.clone()] {
            want[RES.index(e.x, e.y)] = if e.p { [255; 3] } else { [0; 3] };
        }
        let got: Vec<[u8; 3]> = img.pixels.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        assert_eq!(got, want, "window {}", w.index);
    }
    assert!(!out_dir.join(format!("frame_{:05}.png", ws.len())).exists());
    let gif = read_gif(&out_dir.join("run.gif")).unwrap();
    assert_eq!(gif.len(), ws.len());
    let first = read_png_rgb(&out_dir.join("frame_00000.png")).unwrap();
    assert_eq!(gif[0].image, first, "the GIF's palette holds white, black and gray exactly");

    // time:US windows and --scale.
    let out2 = d.path().join("frames2");
    ok(&evtrack(&["render", s(&rec_path), "--out", s(&out2), "--window", "time:20000", "--scale", "3"]));
    let img = read_png_rgb(&out2.join("frame_00001.png")).unwrap();
    assert_eq!((img.width, img.height), (180, 120));
    assert!(!out2.join("frame_00002.png").exists());

    // A failure part way leaves no frame at all (the set is staged and renamed at the end):
    // here the last window's file name is taken by a directory.
    let out3 = d.path().join("frames3");
    std::fs::create_dir_all(out3.join(format!("frame_{:05}.png", ws.len() - 1))).unwrap();
    let o = evtrack(&["render", s(&rec_path), "--out", s(&out3), "--gif"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("is a directory"), "{err}");
    let left: Vec<String> =
        std::fs::read_dir(&out3).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(left, [format!("frame_{:05}.png", ws.len() - 1)], "only the directory is left");
}

#[test]
fn render_with_labels_and_tracks_draws_ids_hulls_and_mode() {
    let d = tmp();
    let (rec_path, rec) = write_rec(d.path());
    let ws = windows(&rec, &WindowRule::default()).unwrap();
    let mut rows = Vec::new();
    for w in &ws {
        for e in &rec.events()[w.range.clone()] {
            let label = if e.x < 20 {
                1
            } else if e.x > 40 {
                2
            } else {
                0
            };
            rows.push(LabelRow { t_us: e.t, x: e.x, y: e.y, p: e.p, frame: w.index as u32, label });
        }
    }
    let labels = d.path().join("labels.csv");
    write_labels(&labels, &rows).unwrap();
    let tracks: Vec<ObjectState> = (0..4)
        .map(|w| ObjectState {
            window: w,
            id: 1,
            mode: if w == 2 { TrackMode::Tracking } else { TrackMode::Clustering },
            centroid: [10.0, 20.0],
            velocity: [40.0, 0.0],
            hull: vec![[2.0, 2.0], [18.0, 2.0], [18.0, 37.0], [2.0, 37.0]],
        })
        .collect();
    write_tracks(&d.path().join("tracks.csv"), &tracks).unwrap();
    let out_dir = d.path().join("viz");
    let o = evtrack(&["render", s(&rec_path), "--labels", s(&labels), "--out", s(&out_dir), "--gif"]);
    ok(&o);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("far outside"), "{}", String::from_utf8_lossy(&o.stderr));
    // tracks of a larger sensor (640 x 480) are drawn, with a warning
    let far: Vec<ObjectState> = tracks.iter().map(|t| ObjectState { centroid: [544.0, 400.0], ..t.clone() }).collect();
    let far_path = d.path().join("far_tracks.csv");
    write_tracks(&far_path, &far).unwrap();
    let far_dir = d.path().join("far");
    let o = evtrack(&["render", s(&rec_path), "--labels", s(&labels), "--tracks", s(&far_path), "--out", s(&far_dir)]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("4 of its 4 object rows have centroids far outside the 60x40 sensor"), "{err}");
    let img = read_png_rgb(&out_dir.join("frame_00001.png")).unwrap();
    assert_eq!((img.width, img.height), (120, 80), "default scale 2 with labels");
    let count = |c: [u8; 3]| img.pixels.chunks_exact(3).filter(|p| *p == c).count();
    assert!(count(id_color(2)) > 50, "id 2 events drawn");
    assert!(count(colors::RED) > 100, "hull drawn in red");
    // The hull's left edge at sensor x = 2 is at scaled column 2 * 2 + 0.5 -> 5 (rounded), rows 5..=75.
    assert_eq!(img.get(5, 40), Some(colors::RED));
    assert_eq!(img.get(3, 40), Some(colors::BLACK));
    let gif = read_gif(&out_dir.join("run.gif")).unwrap();
    assert_eq!(gif.len(), 4);
    assert_eq!(gif[1].image, img);
    // The caption names the window and its mode: exactly the text evtrack-viz draws.
    for (i, caption) in [(1, "frame 1  clustering"), (2, "frame 2  tracking")] {
        let im = read_png_rgb(&out_dir.join(format!("frame_{i:05}.png"))).unwrap();
        let mut want = Canvas::new(im.width, im.height, colors::GRAY);
        let (bw, bh) = want.text_boxed(2, 2, caption, [colors::WHITE, colors::BLACK], 2);
        for y in 2..2 + bh as i64 {
            for x in 2..2 + bw as i64 {
                assert_eq!(im.get(x as u32, y as u32), want.get(x, y), "frame {i} caption pixel ({x}, {y})");
            }
        }
    }

    // A labels file that does not match the recording is refused with a clear message.
    let mut bad = rows.clone();
    bad[7].x = (bad[7].x + 1) % 60;
    let bad_path = d.path().join("bad.csv");
    write_labels(&bad_path, &bad).unwrap();
    let out = evtrack(&["render", s(&rec_path), "--labels", s(&bad_path), "--out", s(&out_dir)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv: line 9 (counting the header as line 1) is the event"), "{err}");
    let out = evtrack(&["render", s(&rec_path), "--labels", s(&labels), "--window", "count:10", "--out", s(&out_dir)]);
    assert!(!out.status.success(), "--window conflicts with --labels");
}
