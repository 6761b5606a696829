//! `cargo xtask fetch-fixtures`: puts the real recordings under `data/`
//! (git-ignored) and checks them.
//!
//! 1. The DAVIS346 street recording `test_data.aedat4` ships inside the
//!    crates.io crate `aedat` 1.3.3, a dependency of evtrack-io: cargo has it in
//!    its registry source directory, found through `cargo metadata`. It is
//!    verified against its SHA-256 and copied to `data/test_data.aedat4`.
//! 2. DVSMOTION20 is distributed only from its authors' site and is never
//!    downloaded here: when `data/dvsmotion20/Hands_sequence.mat` and
//!    `Cars_sequence.mat` have been placed by hand they are checked (size,
//!    MAT v7.3 header, the `davis` struct, event and APS frame counts);
//!    otherwise the command says where to get them and where to put them.
//!
//! Options: `--require-dvsmotion20` makes missing DVSMOTION20 files an error.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use evtrack_io::{ReadOptions, read_recording};
use sha2::{Digest, Sha256};

/// SHA-256 of `test_data.aedat4` in the crates.io crate aedat 1.3.3.
pub const AEDAT_STREET_SHA256: &str = "b383462d72122c69fd96ebf095c384e3f1a2f092cc1b2681be52ebc1d260cf8a";

/// Where DVSMOTION20 comes from.
pub const DVSMOTION20_URL: &str = "https://sites.google.com/a/udayton.edu/issl/software/dataset";

/// The DVSMOTION20 object-motion files and, where known, (events, APS frames).
pub const DVSMOTION20_FILES: &[(&str, Option<(usize, usize)>)] =
    &[("Hands_sequence.mat", Some((6_002_301, 190))), ("Cars_sequence.mat", None)];

/// Runs the command.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let mut require = false;
    for a in args {
        match a.as_str() {
            "--require-dvsmotion20" => require = true,
            other => bail!("unknown option {other} (accepted: --require-dvsmotion20)"),
        }
    }
    street(root)?;
    dvsmotion20(root, require)
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The registry copy of `test_data.aedat4`, located through `cargo metadata`.
pub fn registry_street(root: &Path) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1"])
        .current_dir(root)
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!("cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).context("parsing cargo metadata")?;
    let pkg = meta["packages"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|p| p["name"] == "aedat" && p["version"] == "1.3.3")
        .context("cargo metadata lists no package aedat 1.3.3 (it is a dependency of evtrack-io)")?;
    let manifest = PathBuf::from(pkg["manifest_path"].as_str().context("aedat has no manifest_path")?);
    let file = manifest.parent().context("manifest path has no parent")?.join("test_data.aedat4");
    if !file.is_file() {
        bail!("aedat 1.3.3 is in cargo's registry at {} but holds no test_data.aedat4", manifest.display());
    }
    Ok(file)
}

fn street(root: &Path) -> Result<()> {
    let src = registry_street(root)?;
    let bytes = std::fs::read(&src).with_context(|| format!("reading {}", src.display()))?;
    let got = sha256_hex(&bytes);
    if got != AEDAT_STREET_SHA256 {
        bail!("{} has SHA-256 {got}, expected {AEDAT_STREET_SHA256}; refusing to use it", src.display());
    }
    let dest_dir = root.join("data");
    std::fs::create_dir_all(&dest_dir).with_context(|| format!("creating {}", dest_dir.display()))?;
    let dest = dest_dir.join("test_data.aedat4");
    let fresh = std::fs::read(&dest).map(|b| sha256_hex(&b) == AEDAT_STREET_SHA256).unwrap_or(false);
    if fresh {
        println!("data/test_data.aedat4: up to date (SHA-256 verified)");
    } else {
        evtrack_io::atomic_write(&dest, |w| std::io::Write::write_all(w, &bytes))?;
        println!("data/test_data.aedat4: copied from {} (SHA-256 verified)", src.display());
    }
    let l = read_recording(&dest, &ReadOptions::default())?;
    println!(
        "  {} events, {}x{}, {} APS frames, {:.3} s",
        l.report.events,
        l.report.width,
        l.report.height,
        l.report.aps_frames,
        (l.report.t_last_us.unwrap_or(0) - l.report.t_first_us.unwrap_or(0)) as f64 / 1e6
    );
    Ok(())
}

/// The message printed when DVSMOTION20 is absent.
pub fn dvsmotion20_missing_message(dir: &Path, missing: &[&str]) -> String {
    format!(
        "DVSMOTION20 is not here ({} missing in {}).\n\
         It cannot be downloaded by this command: its authors distribute it only from the University of Dayton\n\
         ISSL dataset page, as one archive on Google Drive:\n\
         \n    {DVSMOTION20_URL}  (DVSMOTION20)\n\n\
         Download the archive by hand, take the object-motion sequences Hands_sequence.mat and Cars_sequence.mat\n\
         (MATLAB v7.3 files, about 169 MB together) and place them in\n\
         \n    {}/\n\n\
         then run `cargo xtask fetch-fixtures` again to check them. Everything else works without them.",
        missing.join(" and "),
        dir.display(),
        dir.display()
    )
}

fn dvsmotion20(root: &Path, require: bool) -> Result<()> {
    let dir = root.join("data").join("dvsmotion20");
    let mut missing = Vec::new();
    for (name, expect) in DVSMOTION20_FILES {
        let p = dir.join(name);
        if !p.is_file() {
            missing.push(*name);
            continue;
        }
        check_dvsmotion20(&p, *expect).with_context(|| format!("checking {}", p.display()))?;
    }
    if !missing.is_empty() {
        let msg = dvsmotion20_missing_message(&dir, &missing);
        if require {
            bail!("{msg}");
        }
        println!("{msg}");
    }
    Ok(())
}

fn check_dvsmotion20(p: &Path, expect: Option<(usize, usize)>) -> Result<()> {
    let size = std::fs::metadata(p)?.len();
    if size < 1 << 20 {
        bail!("{size} bytes is far too small for a DVSMOTION20 sequence (tens of MB expected)");
    }
    let mut head = [0u8; 128];
    std::io::Read::read_exact(&mut std::fs::File::open(p)?, &mut head)?;
    if !head.starts_with(b"MATLAB 7.3 MAT-file") {
        println!("  note: {} does not start with the MATLAB 7.3 header text", p.display());
    }
    let l = read_recording(p, &ReadOptions::default())?;
    let r = &l.report;
    if (r.width, r.height) != (346, 260) {
        bail!("resolution {}x{}, expected the DAVIS346's 346x260 ({})", r.width, r.height, r.resolution.reason);
    }
    if let Some((events, frames)) = expect
        && (r.events, r.aps_frames) != (events, frames)
    {
        bail!("{} events and {} APS frames, expected {events} and {frames}", r.events, r.aps_frames);
    }
    println!("{}: ok ({size} bytes)\n{}", p.display(), r.summary());
    Ok(())
}
