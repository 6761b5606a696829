//! Checks on the paths a command writes, made before any work, and the staging of JSON outputs.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use evtrack_io::{Staged, stage_write};

/// Refuses an output path that names one of the command's inputs, by whatever path (`a.csv`,
/// `./a.csv`, a symbolic link to it): the output's rename would replace the input. An output that
/// does not exist yet cannot be an input, so only existing paths are compared (canonicalized).
/// `what` names the output as the user gave it (`--out`, `--report`, `OUTPUT`).
pub fn refuse_overwriting_inputs(what: &str, output: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    let Ok(out) = output.canonicalize() else { return Ok(()) };
    for input in inputs {
        if input.canonicalize().is_ok_and(|i| i == out) {
            bail!(
                "{what} {}: this is the input {}, which the output would replace; give another output path",
                output.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Refuses an output file path that names an existing directory, before any work (the write
/// would fail only at the end). `what` names the output as the user gave it (`--report`).
pub fn refuse_directory(what: &str, output: &Path) -> anyhow::Result<()> {
    if output.is_dir() {
        bail!("{what} {}: this is a directory; give the path of a file (in it, say)", output.display());
    }
    Ok(())
}

/// The file `path` names once written: its directory's canonical path and its name (`None` when the
/// directory does not exist or the path has no file name). Two outputs with the same identity would
/// be the same file.
fn identity(path: &Path) -> Option<PathBuf> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // a symbolic link is followed (both outputs would be written through it)
    let full = dir.canonicalize().ok()?.join(path.file_name()?);
    Some(full.canonicalize().unwrap_or(full))
}

/// Refuses two outputs of one command that are the same file, by whatever path (`r.csv`,
/// `./r.csv`): the second rename would replace the first output. `a` and `b` name the
/// outputs as the user gave them (`--out`, `--report`).
pub fn refuse_same_output(a: (&str, &Path), b: (&str, &Path)) -> anyhow::Result<()> {
    if let (Some(x), Some(y)) = (identity(a.1), identity(b.1))
        && x == y
    {
        bail!("{} {} and {} {} are the same file; give two different paths", a.0, a.1.display(), b.0, b.1.display());
    }
    Ok(())
}

/// Stages `v` as pretty-printed JSON (with a final newline) beside `path`, to appear there with the
/// command's other outputs ([`evtrack_io::commit_all`]); the error names the file.
pub fn stage_json(path: &Path, v: &serde_json::Value) -> anyhow::Result<Staged> {
    stage_write(path, |w| {
        serde_json::to_writer_pretty(&mut *w, v).map_err(std::io::Error::other)?;
        std::io::Write::write_all(w, b"\n")
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// Refuses an output directory that exists and is not a directory (a file, say), before any work:
/// creating it fails with a bare "File exists". `what` names the option (`--out`); a directory
/// that does not exist yet is fine (the command creates it).
pub fn refuse_a_non_directory(what: &str, dir: &Path) -> anyhow::Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => {
            let is = if m.is_file() { "a file" } else { "a device, pipe or socket" };
            bail!(
                "{what} {}: it is {is}, not a directory; give a directory (it is created if it does not exist)",
                dir.display()
            )
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::{refuse_a_non_directory, refuse_directory, refuse_overwriting_inputs, refuse_same_output};

    #[test]
    fn a_directory_or_two_outputs_in_one_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = refuse_directory("--report", dir.path()).unwrap_err().to_string();
        assert!(e.contains("--report") && e.contains("is a directory"), "{e}");
        refuse_directory("--report", &dir.path().join("r.json")).unwrap();
        let a = dir.path().join("r.csv");
        let b = dir.path().join(".").join("r.csv");
        let e = refuse_same_output(("--out", &a), ("--report", &b)).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("--report") && e.contains("the same file"), "{e}");
        refuse_same_output(("--out", &a), ("--report", &dir.path().join("r.json"))).unwrap();
        // a directory that does not exist: the write itself reports it
        let gone = dir.path().join("gone").join("r.csv");
        refuse_same_output(("--out", &gone), ("--report", &gone)).unwrap();
    }

    #[test]
    fn an_output_directory_that_is_a_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("afile");
        std::fs::write(&file, "").unwrap();
        let e = refuse_a_non_directory("--out", &file).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("afile: it is a file, not a directory"), "{e}");
        refuse_a_non_directory("--out", dir.path()).unwrap();
        refuse_a_non_directory("--out", &dir.path().join("new")).unwrap();
    }

    #[test]
    fn an_input_under_any_path_is_refused_and_other_paths_pass() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("rec.csv");
        std::fs::write(&input, "t,x,y,p\n").unwrap();
        let dotted = dir.path().join(".").join("rec.csv");
        let e = refuse_overwriting_inputs("--out", &dotted, &[&input]).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("rec.csv") && e.contains("the input"), "{e}");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(refuse_overwriting_inputs("OUTPUT", &link, &[&input]).is_err());
        }
        // another existing file, and a path that does not exist yet
        let other = dir.path().join("other.csv");
        std::fs::write(&other, "").unwrap();
        refuse_overwriting_inputs("--out", &other, &[&input]).unwrap();
        refuse_overwriting_inputs("--out", &dir.path().join("new.csv"), &[&input]).unwrap();
    }
}
