//! `cargo xtask fuzz [--seconds N] [--target NAME]`: runs each cargo-fuzz
//! target of `fuzz/` (one per binary reader: mat_v5, mat_v73, aedat4, text, prophesee)
//! for a bounded time, with corpora seeded from `fixtures/mat/` and the
//! aedat crate's street recording.
//!
//! cargo-fuzz needs `cargo install cargo-fuzz` and a nightly toolchain. When
//! either is missing the command says which and how to get it, then runs the
//! stable fallback instead: the seeded mutation test
//! `cargo test -p evtrack-io --release --test fuzz_smoke` with
//! `EVTRACK_FUZZ_SECONDS=N` per reader.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The cargo-fuzz targets in `fuzz/fuzz_targets/`.
pub const TARGETS: &[&str] = &["mat_v5", "mat_v73", "aedat4", "text", "prophesee"];

fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

fn works(cmd: &mut Command) -> bool {
    cmd.output().map(|o| o.status.success()).unwrap_or(false)
}

/// Runs the command.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let mut seconds: u64 = 60;
    let mut only: Option<String> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seconds" => {
                let v = it.next().context("--seconds needs a number")?;
                seconds = v.parse().with_context(|| format!("--seconds {v}: not a whole number of seconds"))?;
            }
            "--target" => only = Some(it.next().context("--target needs a name")?.clone()),
            other => bail!("unknown option {other} (accepted: --seconds N, --target {})", TARGETS.join("|")),
        }
    }
    if let Some(t) = &only
        && !TARGETS.contains(&t.as_str())
    {
        bail!("unknown fuzz target {t}; targets: {}", TARGETS.join(", "));
    }
    // Plain `cargo` (rustup's proxy), not $CARGO, so that `+nightly` is understood.
    let has_nightly = works(Command::new("cargo").args(["+nightly", "--version"]));
    let has_fuzz = works(Command::new("cargo").args(["fuzz", "--version"]));
    if !(has_nightly && has_fuzz) {
        let mut missing = Vec::new();
        if !has_fuzz {
            missing.push("cargo-fuzz (install: `cargo install cargo-fuzz`)");
        }
        if !has_nightly {
            missing.push("a nightly toolchain (install: `rustup toolchain install nightly`)");
        }
        println!(
            "libFuzzer fuzzing needs {}.\nRunning the stable fallback instead: the seeded mutation test (fuzz_smoke) for \
             {seconds} s per reader.",
            missing.join(" and ")
        );
        let status = Command::new(cargo())
            .args(["test", "-p", "evtrack-io", "--release", "--test", "fuzz_smoke", "--", "--nocapture"])
            .env("EVTRACK_FUZZ_SECONDS", seconds.to_string())
            .current_dir(root)
            .status()
            .context("running cargo test")?;
        if !status.success() {
            bail!("the mutation test found a reader panic (see above; the input is saved in the temp directory)");
        }
        return Ok(());
    }
    let fuzz_dir = root.join("fuzz");
    for t in TARGETS.iter().filter(|t| only.as_deref().is_none_or(|o| o == **t)) {
        let corpus = fuzz_dir.join("corpus").join(t);
        seed_corpus(root, t, &corpus)?;
        println!("fuzzing {t} for {seconds} s (corpus {})", corpus.display());
        let status = Command::new("cargo")
            .args(["+nightly", "fuzz", "run", t])
            .arg(&corpus)
            .args(["--", &format!("-max_total_time={seconds}"), "-rss_limit_mb=2048", "-timeout=10"])
            .current_dir(&fuzz_dir)
            .status()
            .context("running cargo fuzz")?;
        if !status.success() {
            bail!("fuzz target {t} found a failure; the reproducer is under fuzz/artifacts/{t}/");
        }
    }
    Ok(())
}

/// Copies the fixture files of a target's format into its corpus directory.
fn seed_corpus(root: &Path, target: &str, corpus: &Path) -> Result<()> {
    std::fs::create_dir_all(corpus).with_context(|| format!("creating {}", corpus.display()))?;
    let fixtures = root.join("fixtures").join("mat");
    let mut seeds: Vec<std::path::PathBuf> = Vec::new();
    match target {
        "mat_v5" => {
            for e in std::fs::read_dir(&fixtures)? {
                let p = e?.path();
                if p.extension().is_some_and(|x| x == "mat") && !p.to_string_lossy().contains("v73") {
                    seeds.push(p);
                }
            }
        }
        "mat_v73" => seeds.push(fixtures.join("davis_v73.mat")),
        "aedat4" => {
            if let Ok(p) = crate::fetch::registry_street(root) {
                // Header and the first packets only: a small seed.
                let b = std::fs::read(&p)?;
                let hlen = u32::from_le_bytes([b[14], b[15], b[16], b[17]]) as usize;
                let mut pos = 18 + hlen;
                while pos + 8 <= b.len() && pos < 40_000 {
                    pos += 8 + u32::from_le_bytes([b[pos + 4], b[pos + 5], b[pos + 6], b[pos + 7]]) as usize;
                }
                std::fs::write(corpus.join("street_head.aedat4"), &b[..pos.min(b.len())])?;
            }
        }
        "prophesee" => {
            // the first 4 kB of each RAW sample of ../shared/data (header and the first words)
            for name in ["expelliarmus_evt2_sample.raw", "expelliarmus_evt3_sample.raw", "faery_evt2_640x480.raw"] {
                if let Ok(b) = std::fs::read(root.join("../shared/data").join(name)) {
                    std::fs::write(corpus.join(name), &b[..b.len().min(4096)])?;
                }
            }
        }
        _ => {
            std::fs::write(corpus.join("rpg.txt"), b"# resolution 8x4\n0.000001 1 2 1\n0.5 3 3 0\n")?;
            std::fs::write(corpus.join("header.csv"), b"t,x,y,p\n10,1,1,1\n20,2,2,0\n")?;
        }
    }
    for s in seeds {
        if let Some(name) = s.file_name() {
            std::fs::copy(&s, corpus.join(name))?;
        }
    }
    Ok(())
}
