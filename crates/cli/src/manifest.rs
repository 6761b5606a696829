//! `render.json`, the list of frames `evtrack render` wrote in its output directory, each with
//! its SHA-256: a later render replaces and removes only the frames that are still as render
//! wrote them. A `frame_NNNNN.png` it does not list, or whose bytes changed since (a mask painted
//! over a rendered frame, the masks folder given as `--out` by mistake), stops the render before
//! anything in the directory is touched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use sha2::{Digest, Sha256};

use crate::frames::{file_name_text, frame_entries, frame_name};

/// The manifest's file name in render's output directory.
pub const MANIFEST_NAME: &str = "render.json";

/// What the manifest says: each frame's file name and the hex SHA-256 of its bytes.
#[derive(Debug, Default, PartialEq)]
pub struct Manifest {
    frames: BTreeMap<String, String>,
}

/// The hex SHA-256 of the file at `path`.
fn sha256_of(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

impl Manifest {
    /// The manifest in `dir`; empty when there is none, or when it is not one render wrote
    /// (then no frame in `dir` counts as render's, which is the safe reading).
    pub fn read(dir: &Path) -> Self {
        let parsed = std::fs::read(dir.join(MANIFEST_NAME))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok());
        let frames = parsed
            .as_ref()
            .filter(|v| v["written_by"] == "evtrack render")
            .and_then(|v| v["frames"].as_object())
            .map(|o| o.iter().filter_map(|(k, v)| Some((k.clone(), v.as_str()?.to_string()))).collect())
            .unwrap_or_default();
        Self { frames }
    }

    /// The manifest of frames `0..n` as they are now in `dir`.
    pub fn of_frames(dir: &Path, n: usize) -> anyhow::Result<Self> {
        let mut frames = BTreeMap::new();
        for i in 0..n {
            let name = frame_name(i);
            frames.insert(name.clone(), sha256_of(&dir.join(&name))?);
        }
        Ok(Self { frames })
    }

    /// The regular `frame_NNNNN.png` files of `dir` that this manifest does not list with their
    /// present bytes (links and directories are never overwritten through nor removed).
    pub fn unknown_frames(&self, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
        if !dir.is_dir() {
            return Ok(Vec::new());
        }
        let mut unknown = Vec::new();
        for (_, path) in frame_entries(dir)? {
            if !std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
                continue;
            }
            match self.frames.get(&file_name_text(&path)) {
                Some(hash) if *hash == sha256_of(&path)? => {}
                _ => unknown.push(path),
            }
        }
        Ok(unknown)
    }

    /// Writes the manifest into `dir` (atomically).
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let json = serde_json::json!({
            "written_by": "evtrack render",
            "note": "the frames evtrack render wrote here and the SHA-256 of each; a later render replaces \
                     or removes only frames listed with their present bytes",
            "frames": self.frames,
        });
        let path = dir.join(MANIFEST_NAME);
        evtrack_io::atomic_write(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, &json)?;
            std::io::Write::write_all(w, b"\n")
        })
        .with_context(|| format!("writing {}", path.display()))
    }
}

/// Stops a render whose `--out` holds frames render did not write or that changed since
/// ([`Manifest::unknown_frames`]), naming them.
pub fn refuse_unknown_frames(dir: &Path) -> anyhow::Result<()> {
    let unknown = Manifest::read(dir).unknown_frames(dir)?;
    if unknown.is_empty() {
        return Ok(());
    }
    let listed: Vec<String> = unknown.iter().take(3).map(|p| file_name_text(p)).collect();
    let more = match unknown.len() {
        n if n > 3 => format!(" and {} more", n - 3),
        _ => String::new(),
    };
    anyhow::bail!(
        "--out {}: {}{more} {} not written there by evtrack render, or changed since it wrote {} (masks painted \
         over rendered frames?): render replaces and removes the frame_NNNNN.png files of its --out, so it \
         stops before touching any; choose another --out, or move those files away ({MANIFEST_NAME}, which \
         render leaves in its --out, lists the frames it wrote)",
        dir.display(),
        listed.join(", "),
        if unknown.len() == 1 { "was" } else { "were" },
        if unknown.len() == 1 { "it" } else { "them" },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_frames_listed_with_their_bytes_are_renders() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path();
        // no manifest: every frame is unknown, other files do not count
        for (name, bytes) in [("frame_00000.png", "a"), ("frame_00001.png", "b"), ("notes.txt", "c")] {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
        assert_eq!(Manifest::read(dir).unknown_frames(dir).unwrap().len(), 2);
        let err = refuse_unknown_frames(dir).unwrap_err().to_string();
        assert!(err.contains("frame_00000.png, frame_00001.png were not written there by evtrack render"), "{err}");
        // listed: known; then one changes, one appears
        Manifest::of_frames(dir, 2).unwrap().write(dir).unwrap();
        assert_eq!(Manifest::read(dir), Manifest::of_frames(dir, 2).unwrap());
        refuse_unknown_frames(dir).unwrap();
        std::fs::write(dir.join("frame_00001.png"), "painted").unwrap();
        std::fs::write(dir.join("frame_00002.png"), "new").unwrap();
        let names: Vec<_> =
            Manifest::read(dir).unknown_frames(dir).unwrap().into_iter().map(|p| file_name_text(&p)).collect();
        assert_eq!(names, ["frame_00001.png", "frame_00002.png"]);
        // a file of that name that is not render's manifest lists nothing
        std::fs::write(dir.join(MANIFEST_NAME), r#"{"frames": {"frame_00000.png": "x"}}"#).unwrap();
        assert_eq!(Manifest::read(dir), Manifest::default());
        std::fs::write(dir.join(MANIFEST_NAME), b"\xff not json").unwrap();
        assert_eq!(Manifest::read(dir), Manifest::default());
        // a directory that does not exist yet holds nothing
        refuse_unknown_frames(&dir.join("new")).unwrap();
    }
}
