//! `remove_pending`: what a signal handler calls to leave no temporary file behind. In a test
//! binary of its own, since it removes the temporary files of the whole process.

use std::io::Write;

use evtrack_io::{remove_pending, stage_write};

#[test]
fn remove_pending_removes_the_staged_files_and_forgets_the_settled_ones() {
    let dir = tempfile::tempdir().unwrap();
    let names = || {
        let mut v: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    // committed and dropped files are no longer pending
    stage_write(&dir.path().join("done.csv"), |w| w.write_all(b"done")).unwrap().commit().unwrap();
    drop(stage_write(&dir.path().join("dropped.csv"), |w| w.write_all(b"x")).unwrap());
    assert_eq!(remove_pending(), 0);
    // two staged files, not committed: both temporary files go, the committed file stays
    let a = stage_write(&dir.path().join("a.csv"), |w| w.write_all(b"a")).unwrap();
    let b = stage_write(&dir.path().join("b.csv"), |w| w.write_all(b"b")).unwrap();
    assert_eq!(names().len(), 3);
    assert_eq!(remove_pending(), 2);
    assert_eq!(names(), ["done.csv"]);
    // a later commit fails, naming its file, and writes nothing
    let e = a.commit().unwrap_err();
    assert!(e.to_string().contains("a.csv"), "{e}");
    drop(b);
    assert_eq!(names(), ["done.csv"]);
    assert_eq!(remove_pending(), 0);
}
