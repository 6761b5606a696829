//! Issue 3's mask test: masks painted from the simulator's true polygons (the
//! `truth` rows of PREFIX_tracks.csv, filled with evtrack-viz's pixel-centre
//! rule, objects painted in id order so a higher id covers a lower one where
//! they overlap) and turned into labels by `evtrack label` reproduce the
//! simulator's own per-event labels, up to the rasterisation of the polygons.
//!
//! The differences are bounded, not zero, for stated reasons. Events fire at
//! the moving, blurred outline, and a truth polygon is the outline at the
//! middle of the window, so edge events sit on or just outside its boundary
//! (and a pixel centre exactly on a right/bottom edge is outside by the fill
//! rule); where two objects overlap, the mask holds only the top one; noise
//! events inside a polygon get the object's id. The bound asserted: every
//! object event that does not get its true id lies within 2 px of its true
//! polygon. Measured (seed 3, 173x130, 16 frames): 91.6 % of object events get
//! their true id, the others all within 1.65 px of their polygon, and 16 % of
//! noise events lie inside a polygon.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use evtrack_io::{read_labels, read_tracks, write_rgb_png};
use evtrack_viz::{Canvas, colors, id_color};

fn evtrack(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_evtrack")).args(args).output().expect("evtrack runs");
    assert!(out.status.success(), "evtrack {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn masks_from_true_polygons_reproduce_simulator_labels() {
    let d = tempfile::tempdir().unwrap();
    let p = |name: &str| d.path().join(name).to_str().unwrap().to_string();
    let prefix = p("hands");
    evtrack(&[
        "simulate",
        "--scene",
        "hands",
        "--seed",
        "3",
        "--frames",
        "16",
        "--resolution",
        "173x130",
        "--mat-version",
        "5",
        "--out",
        &prefix,
    ]);
    let tracks = read_tracks(Path::new(&format!("{prefix}_tracks.csv"))).unwrap();
    let mut by_frame: BTreeMap<u32, Vec<_>> = BTreeMap::new();
    for t in &tracks {
        by_frame.entry(t.window).or_default().push(t);
    }
    let masks = d.path().join("masks");
    std::fs::create_dir_all(&masks).unwrap();
    for (frame, objs) in &mut by_frame {
        objs.sort_by_key(|o| o.id);
        let mut c = Canvas::new(173, 130, colors::BLACK);
        for o in objs.iter() {
            c.fill_polygon(&o.hull, id_color(o.id));
        }
        write_rgb_png(&masks.join(format!("frame_{frame:05}.png")), c.width(), c.height(), c.pixels()).unwrap();
    }
    let out = p("from_masks.csv");
    evtrack(&["label", &format!("{prefix}.mat"), "--masks", masks.to_str().unwrap(), "--out", &out]);
    let gt = read_labels(Path::new(&format!("{prefix}_gt.csv"))).unwrap();
    let got = read_labels(Path::new(&out)).unwrap();
    assert_eq!(gt.len(), got.len());
    let (mut obj, mut obj_ok, mut noise, mut noise_in) = (0usize, 0usize, 0usize, 0usize);
    let mut diag = BTreeMap::new();
    let mut maxd = 0.0f64;
    for (g, m) in gt.iter().zip(&got) {
        assert_eq!((g.t_us, g.x, g.y, g.p, g.frame), (m.t_us, m.x, m.y, m.p, m.frame), "same events and windows");
        if g.label == 0 {
            noise += 1;
            noise_in += (m.label != 0) as usize;
        } else {
            obj += 1;
            obj_ok += (m.label == g.label) as usize;
            if m.label != g.label {
                *diag.entry((g.label, m.label)).or_insert(0usize) += 1;
                let o = by_frame[&g.frame].iter().find(|o| o.id == g.label).unwrap();
                let dist = dist_to_poly(&o.hull, g.x as f64, g.y as f64);
                maxd = maxd.max(dist);
            }
        }
    }
    eprintln!("(true id, mask id) -> events where they differ: {diag:?}; farthest from its true polygon: {maxd:.3} px");
    let obj_rate = obj_ok as f64 / obj as f64;
    let noise_rate = noise_in as f64 / noise.max(1) as f64;
    eprintln!(
        "object events with their true id: {obj_ok}/{obj} = {obj_rate:.4}; noise inside a polygon: {noise_in}/{noise} = {noise_rate:.4}"
    );
    assert!(obj > 10_000, "the scene has object events: {obj}");
    assert!(maxd <= 2.0, "an object event {maxd} px outside its true polygon");
    assert!(obj_rate >= 0.85, "object events labelled with their true id: {obj_rate}");
    assert!(noise_rate <= 0.25, "noise events inside a true polygon: {noise_rate}");
}

fn dist_to_poly(poly: &[[f64; 2]], x: f64, y: f64) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 { (((x - a[0]) * dx + (y - a[1]) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
        let (px, py) = (a[0] + t * dx, a[1] + t * dy);
        best = best.min(((x - px).powi(2) + (y - py).powi(2)).sqrt());
    }
    best
}
