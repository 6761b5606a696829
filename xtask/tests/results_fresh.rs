//! The committed results of `cargo xtask repro` must match the code: the
//! reduced run (`docs/results/quick/`, written by every full run) is
//! regenerated here and compared file by file.

use std::path::Path;

#[test]
fn committed_quick_results_are_up_to_date() {
    let root = xtask::workspace_root();
    let committed = root.join("docs").join("results").join("quick");
    assert!(committed.is_dir(), "{} is missing: run `cargo xtask repro` and commit docs/results/", committed.display());
    let tmp = tempfile::tempdir().unwrap();
    let opts = xtask::repro::Options { quick: true, out: tmp.path().to_path_buf(), root: root.clone() };
    xtask::repro::repro(&opts).unwrap();
    let mut names: Vec<_> =
        std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert!(!names.is_empty(), "the quick run wrote nothing");
    for name in &names {
        let fresh = std::fs::read_to_string(tmp.path().join(name)).unwrap();
        let old = read(&committed.join(name));
        assert!(
            fresh == old,
            "docs/results/quick/{name} is out of date with the code: run `cargo xtask repro` and commit docs/results/\n--- committed\n{old}\n--- fresh\n{fresh}"
        );
    }
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|_| panic!("{} is missing: run `cargo xtask repro`", p.display()))
}
