//! Atomic file output: write to a temporary file in the destination's
//! directory, flush and sync it, then rename it over the destination. A
//! failure at any point leaves no partly written destination behind.
//!
//! The sync is `fdatasync` ([`File::sync_data`]): the contents and what is
//! needed to read them back (the size, the blocks) reach the device before the
//! rename, the file's timestamps need not. It is what a crash-safe rename needs,
//! and it skips a journal commit that `fsync` makes: on this project's machines
//! it took 0.13 s instead of 0.17 s for a 136 MB file written as `labels.csv` is.

use std::fs::{self, File};
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The temporary files of this process not yet renamed or removed (see [`remove_pending`]).
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    // the list stays usable after a panic elsewhere: it is only pushed to and removed from
    PENDING.lock().unwrap_or_else(PoisonError::into_inner)
}

fn forget(tmp: &Path) {
    let mut p = pending();
    if let Some(i) = p.iter().rposition(|q| q == tmp) {
        p.swap_remove(i);
    }
}

/// Removes every temporary file this process has staged ([`stage_write`], [`atomic_write`]) and
/// not yet renamed or removed, and returns how many it removed. For a program stopped by a signal
/// (Ctrl-C, `SIGTERM`), which unwinds nothing: its handler calls this before exiting, so that no
/// `.<name>.<pid>.<n>.tmp` is left beside the outputs. A file being written stays incomplete and is
/// removed; one whose rename is under way is either renamed or removed, never half written.
pub fn remove_pending() -> usize {
    let mut p = pending();
    let n = p.iter().filter(|t| fs::remove_file(t).is_ok()).count();
    p.clear();
    n
}

/// Writes `path` atomically: `write` fills a buffered writer on a temporary
/// file beside `path` (`.<name>.<pid>.<n>.tmp`); only if it succeeds is the
/// file synced and renamed to `path`. On error the temporary file is removed
/// and `path` is untouched. The error names the destination.
///
/// An existing `path` that is not a regular file (a directory, a device such as `/dev/stdout`
/// or `/dev/null`, a pipe or a socket, also behind a symbolic link) is refused: the rename
/// would replace it with a plain file.
pub fn atomic_write<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    stage_write(path, write)?.commit()
}

/// [`atomic_write`] up to the rename: the complete, synced temporary file, renamed to its
/// destination by [`Staged::commit`] (and removed if it is dropped uncommitted). Several files
/// staged first and committed together appear together: a failure while writing any of them
/// leaves every destination as it was (a set of outputs is never half old, half new).
pub fn stage_write<F>(path: &Path, write: F) -> io::Result<Staged>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    stage_write_at(path, |_, w| write(w))
}

/// [`stage_write`], `write` also told the temporary file's path (to open it a second time, for
/// direct I/O say).
pub(crate) fn stage_write_at<F>(path: &Path, write: F) -> io::Result<Staged>
where
    F: FnOnce(&Path, &mut BufWriter<File>) -> io::Result<()>,
{
    if let Ok(meta) = fs::metadata(path)
        && !meta.is_file()
    {
        let what = if meta.is_dir() { "a directory" } else { "not a regular file (a device, pipe or socket)" };
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("writing {}: it exists and is {what}; it is not replaced (give a file path)", path.display()),
        ));
    }
    let staged = Staged { tmp: temp_path(path)?, path: path.to_path_buf(), committed: false };
    pending().push(staged.tmp.clone());
    let result = (|| {
        let file = File::create(&staged.tmp)?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        write(&staged.tmp, &mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_data()
    })();
    match result {
        Ok(()) => Ok(staged),
        // (dropping `staged` removes the temporary file)
        Err(e) => Err(io::Error::new(e.kind(), format!("writing {}: {e}", path.display()))),
    }
}

/// A complete file waiting beside its destination ([`stage_write`]).
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl Staged {
    /// The destination.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file to its destination.
    pub fn commit(mut self) -> io::Result<()> {
        fs::rename(&self.tmp, &self.path)
            .map_err(|e| io::Error::new(e.kind(), format!("writing {}: {e}", self.path.display())))?;
        self.committed = true;
        forget(&self.tmp);
        Ok(())
    }
}

/// Commits a set of staged files, in order ([`Staged::commit`]); the first failure stops it
/// (the files not yet renamed are then removed as they drop).
pub fn commit_all(staged: impl IntoIterator<Item = Staged>) -> io::Result<()> {
    staged.into_iter().try_for_each(Staged::commit)
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
            forget(&self.tmp);
        }
    }
}

fn temp_path(path: &Path) -> io::Result<PathBuf> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, format!("{} is not a file path", path.display())))?;
    let n = N.fetch_add(1, Ordering::Relaxed);
    let tmp_name = format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(tmp_name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn staged_files_appear_together_on_commit_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.json"));
        fs::write(&a, b"old a").unwrap();
        fs::write(&b, b"old b").unwrap();
        let names = || {
            let mut v: Vec<String> = fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        };
        // the second file fails: the first is dropped, uncommitted, and both keep the old text
        let first = stage_write(&a, |w| w.write_all(b"new a")).unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"old a", "nothing appears before commit");
        assert!(stage_write(&b, |_| Err(io::Error::other("disk full"))).is_err());
        drop(first);
        assert_eq!((fs::read(&a).unwrap(), fs::read(&b).unwrap()), (b"old a".to_vec(), b"old b".to_vec()));
        assert_eq!(names(), ["a.csv", "b.json"], "no temporary file left");
        // both staged, then committed
        let first = stage_write(&a, |w| w.write_all(b"new a")).unwrap();
        let second = stage_write(&b, |w| w.write_all(b"new b")).unwrap();
        assert_eq!(second.path(), b.as_path());
        commit_all([first, second]).unwrap();
        assert_eq!((fs::read(&a).unwrap(), fs::read(&b).unwrap()), (b"new a".to_vec(), b"new b".to_vec()));
        assert_eq!(names(), ["a.csv", "b.json"]);
    }

    #[test]
    fn writes_whole_file_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        atomic_write(&p, |w| w.write_all(b"hello")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"hello");
        let err = atomic_write(&p, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("out.txt"), "{err}");
        assert_eq!(fs::read(&p).unwrap(), b"hello", "destination untouched");
        let leftovers: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "no temporary file left behind");
    }

    #[cfg(unix)]
    #[test]
    fn refuses_to_replace_what_is_not_a_regular_file() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        // a socket stands for /dev/stdout or /dev/null, which the rename replaced with a file
        let sock = dir.path().join("out.sock");
        let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
        let link = dir.path().join("stdout");
        std::os::unix::fs::symlink(&sock, &link).unwrap();
        for p in [&sock, &link] {
            let err = atomic_write(p, |w| w.write_all(b"x")).unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
            assert!(
                err.to_string().contains("not a regular file") && err.to_string().contains("not replaced"),
                "{err}"
            );
        }
        assert!(fs::metadata(&sock).unwrap().file_type().is_socket(), "the socket is still there");
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link is still there");
        let err = atomic_write(dir.path(), |w| w.write_all(b"x")).unwrap_err();
        assert!(err.to_string().contains("is a directory"), "{err}");
        // a symbolic link to a regular file is written through as before (replaced by the file)
        let target = dir.path().join("t.txt");
        fs::write(&target, b"old").unwrap();
        let to_file = dir.path().join("to_file");
        std::os::unix::fs::symlink(&target, &to_file).unwrap();
        atomic_write(&to_file, |w| w.write_all(b"new")).unwrap();
        assert_eq!(fs::read(&to_file).unwrap(), b"new");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 4, "no temporary file left behind");
    }
}
