//! The names of the per-window images: `frame_00000.png`, `frame_00001.png`, ... (what
//! `evtrack render` writes and `evtrack label` reads as masks) and render's `run.gif`. One place
//! for the pattern, so that the files a command writes, reads and removes are the same.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// The name of render's animated GIF in its output directory.
pub const GIF_NAME: &str = "run.gif";

/// The file name of the image of window `index`: `frame_00007.png` (six digits and more from
/// window 100000 on).
pub fn frame_name(index: usize) -> String {
    format!("frame_{index:05}.png")
}

/// The window whose image [`frame_name`] names `name`, exactly: `frame_00007.png` is window 7;
/// `frame_7.png`, `frame_000007.png`, `frame_00007.PNG` and `frame_00007.png~` are no window's.
pub fn frame_index(name: &str) -> Option<usize> {
    let digits = name.strip_prefix("frame_")?.strip_suffix(".png")?;
    if !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let index: usize = digits.parse().ok()?;
    (frame_name(index) == name).then_some(index)
}

/// The file name of `path` as text, for messages (empty when it has none).
pub fn file_name_text(path: &Path) -> String {
    path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// The entries of `dir` named by [`frame_name`], whatever they are (files, links, directories),
/// with their windows, in window order.
pub fn frame_entries(dir: &Path) -> anyhow::Result<Vec<(usize, PathBuf)>> {
    let read = || format!("listing the directory {}", dir.display());
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(read)? {
        let entry = entry.with_context(read)?;
        if let Some(index) = entry.file_name().to_str().and_then(frame_index) {
            out.push((index, entry.path()));
        }
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_exact_names_are_frames() {
        for i in [0, 7, 99_999, 100_000, 1_234_567] {
            assert_eq!(frame_index(&frame_name(i)), Some(i));
        }
        assert_eq!(frame_name(7), "frame_00007.png");
        for name in [
            "frame_7.png",
            "frame_000007.png",
            "frame_00007.PNG",
            "frame_00007.png~",
            "frame_-0007.png",
            "frame_+0007.png",
            "frame_0000a.png",
            "frame_.png",
            ".frame_00007.png.1.0.tmp",
            "run.gif",
        ] {
            assert_eq!(frame_index(name), None, "{name}");
        }
        let d = tempfile::tempdir().unwrap();
        for name in ["frame_00002.png", "frame_00000.png", "frame_2.png", "notes.txt"] {
            std::fs::write(d.path().join(name), b"").unwrap();
        }
        std::fs::create_dir(d.path().join("frame_00001.png")).unwrap();
        let got: Vec<usize> = frame_entries(d.path()).unwrap().into_iter().map(|(i, _)| i).collect();
        assert_eq!(got, [0, 1, 2]);
    }
}
