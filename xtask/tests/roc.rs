//! `cargo xtask roc --quick` into a temporary directory: the files' structure
//! and the properties every sweep must have (no expected numbers).

use std::collections::BTreeMap;
use std::path::Path;

use xtask::roc::{Options, SCENES, methods, roc};

struct Row {
    scene: String,
    method: String,
    parameter: f64,
    signal_in: u64,
    noise_in: u64,
    signal_kept: f64,
    noise_kept: f64,
}

fn parse(csv: &str) -> Vec<Row> {
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("scene,method,parameter,signal_in,noise_in,signal_kept,noise_kept"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 7, "row '{l}'");
            Row {
                scene: f[0].to_string(),
                method: f[1].to_string(),
                parameter: f[2].parse().unwrap(),
                signal_in: f[3].parse().unwrap(),
                noise_in: f[4].parse().unwrap(),
                signal_kept: f[5].parse().unwrap(),
                noise_kept: f[6].parse().unwrap(),
            }
        })
        .collect()
}

fn run_into(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    roc(&Options { quick: true, out: dir.to_path_buf() }).unwrap();
    let mut files = BTreeMap::new();
    for name in ["denoise_roc.csv", "denoise_roc.md"] {
        files.insert(name.to_string(), std::fs::read(dir.join(name)).unwrap());
    }
    for s in SCENES {
        let name = format!("figures/denoise_roc_{s}.png");
        files.insert(name.clone(), std::fs::read(dir.join(&name)).unwrap());
    }
    files
}

/// `values` (in sweep order) never decrease.
fn non_decreasing(what: &str, values: &[f64]) {
    for w in values.windows(2) {
        assert!(w[1] >= w[0], "{what} decreases along the sweep: {values:?}");
    }
}

#[test]
fn quick_sweep_has_every_row_valid_fractions_monotone_windows_and_is_deterministic() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let fa = run_into(a.path());
    let fb = run_into(b.path());
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{name} differs between two runs");
    }
    for s in SCENES {
        assert!(fa[&format!("figures/denoise_roc_{s}.png")].starts_with(b"\x89PNG\r\n\x1a\n"));
    }

    let rows = parse(std::str::from_utf8(&fa["denoise_roc.csv"]).unwrap());
    // one row per scene x method x parameter value, in that order
    let expected: Vec<(String, String, f64)> = SCENES
        .iter()
        .flat_map(|s| {
            methods()
                .into_iter()
                .flat_map(move |m| m.values.into_iter().map(move |v| (s.to_string(), m.key.to_string(), v)))
        })
        .collect();
    let got: Vec<(String, String, f64)> =
        rows.iter().map(|r| (r.scene.clone(), r.method.clone(), r.parameter)).collect();
    assert_eq!(got, expected);

    for s in SCENES {
        let of_scene: Vec<&Row> = rows.iter().filter(|r| r.scene == s).collect();
        // the same truth for every method of a scene, with signal and noise present
        let (si, ni) = (of_scene[0].signal_in, of_scene[0].noise_in);
        assert!(si > 0 && ni > 0, "{s}: {si} signal and {ni} noise events");
        for r in &of_scene {
            assert_eq!((r.signal_in, r.noise_in), (si, ni), "{s} {}", r.method);
            for v in [r.signal_kept, r.noise_kept] {
                assert!((0.0..=1.0).contains(&v), "{s} {} {}: fraction {v}", r.method, r.parameter);
            }
        }
        let col = |m: &str, f: fn(&Row) -> f64| -> Vec<f64> {
            of_scene.iter().filter(|r| r.method == m).map(|r| f(r)).collect()
        };
        // a longer correlation window only adds support: both fractions grow with it
        for m in ["baf", "stcf_k2", "stcf_k3", "stcf_k4"] {
            non_decreasing(&format!("{s} {m} signal kept"), &col(m, |r| r.signal_kept));
            non_decreasing(&format!("{s} {m} noise kept"), &col(m, |r| r.noise_kept));
        }
        // more support needed keeps less, at every window
        for (k, k1) in [("baf", "stcf_k2"), ("stcf_k2", "stcf_k3"), ("stcf_k3", "stcf_k4")] {
            for (a, b) in col(k, |r| r.signal_kept).iter().zip(col(k1, |r| r.signal_kept)) {
                assert!(b <= *a, "{s}: {k1} keeps more signal than {k}");
            }
        }
        // a higher hot-pixel rate threshold marks fewer pixels hot
        non_decreasing(&format!("{s} hot_pixel signal kept"), &col("hot_pixel", |r| r.signal_kept));
        non_decreasing(&format!("{s} hot_pixel noise kept"), &col("hot_pixel", |r| r.noise_kept));
        // a larger eps (same MinPts) makes every non-noise point stay non-noise
        non_decreasing(&format!("{s} dbscan_eps_scale signal kept"), &col("dbscan_eps_scale", |r| r.signal_kept));
        non_decreasing(&format!("{s} dbscan_eps_scale noise kept"), &col("dbscan_eps_scale", |r| r.noise_kept));
        // the filters built for background activity separate signal from noise on these scenes
        let best_j = col("stcf_k2", |r| r.signal_kept - r.noise_kept).into_iter().fold(f64::MIN, f64::max);
        assert!(best_j > 0.0, "{s}: stcf_k2 never keeps more signal than noise");
    }

    // the report names every scene and every method of each, with an AUC in [0, 1]
    let md = std::str::from_utf8(&fa["denoise_roc.md"]).unwrap();
    for s in SCENES {
        let part = md.split(&format!("## `{s}`")).nth(1).unwrap_or_else(|| panic!("no section for {s}"));
        for m in methods() {
            let line = part
                .lines()
                .find(|l| l.starts_with(&format!("| `{}` | ", m.key)))
                .unwrap_or_else(|| panic!("{s}: no line for {}", m.key));
            let auc: f64 = line.split('|').nth(2).unwrap().trim().parse().unwrap();
            assert!((0.0..=1.0).contains(&auc), "{s} {}: AUC {auc}", m.key);
        }
    }
}
