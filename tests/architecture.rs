//! Architecture invariants (see ARCHITECTURE.md), checked against
//! `cargo metadata` and the sources.

use std::collections::{BTreeMap, BTreeSet};

use evtrack_tests::{cargo_metadata, workspace_root};

/// Which evtrack crates each evtrack crate may depend on (normal dependencies).
const ALLOWED: &[(&str, &[&str])] = &[
    ("evtrack-core", &[]),
    ("evtrack-io", &["evtrack-core"]),
    ("evtrack-denoise", &["evtrack-core"]),
    ("evtrack-cluster", &["evtrack-core"]),
    ("evtrack-sim", &["evtrack-core"]),
    ("evtrack-eval", &["evtrack-core"]),
    ("evtrack-viz", &["evtrack-core"]),
    ("evtrack-track", &["evtrack-core", "evtrack-denoise", "evtrack-cluster"]),
    (
        "evtrack-cli",
        &[
            "evtrack-core",
            "evtrack-io",
            "evtrack-denoise",
            "evtrack-cluster",
            "evtrack-sim",
            "evtrack-eval",
            "evtrack-track",
            "evtrack-viz",
        ],
    ),
];

/// Packages the light crates must not pull in, even transitively.
const HEAVY: &[&str] = &[
    "clap",
    "tracing-subscriber",
    "hdf5-pure",
    "geo",
    "linfa",
    "linfa-clustering",
    "ndarray",
    "png",
    "flate2",
    "aedat",
];

/// Crates that must not touch the filesystem (only io, cli, xtask and tests do IO).
const NO_IO: &[&str] = &["core", "denoise", "cluster", "sim", "eval", "track", "viz"];

struct Graph {
    /// package name -> normal dependency names (resolved).
    deps: BTreeMap<String, BTreeSet<String>>,
}

fn graph() -> Graph {
    let meta = cargo_metadata();
    let mut id_to_name = BTreeMap::new();
    for p in meta["packages"].as_array().unwrap() {
        id_to_name.insert(p["id"].as_str().unwrap().to_string(), p["name"].as_str().unwrap().to_string());
    }
    let mut deps = BTreeMap::new();
    for n in meta["resolve"]["nodes"].as_array().unwrap() {
        let name = id_to_name[n["id"].as_str().unwrap()].clone();
        let mut set = BTreeSet::new();
        for d in n["deps"].as_array().unwrap() {
            let normal = d["dep_kinds"].as_array().unwrap().iter().any(|k| k["kind"].is_null());
            if normal {
                set.insert(id_to_name[d["pkg"].as_str().unwrap()].clone());
            }
        }
        deps.insert(name, set);
    }
    Graph { deps }
}

impl Graph {
    fn closure(&self, root: &str) -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![root.to_string()];
        while let Some(n) = stack.pop() {
            for d in self.deps.get(&n).into_iter().flatten() {
                if seen.insert(d.clone()) {
                    stack.push(d.clone());
                }
            }
        }
        seen
    }
}

#[test]
fn internal_dependencies_follow_the_layering() {
    let g = graph();
    for (krate, allowed) in ALLOWED {
        let deps = g.deps.get(*krate).unwrap_or_else(|| panic!("{krate} is missing from the workspace"));
        for d in deps.iter().filter(|d| d.starts_with("evtrack-")) {
            assert!(
                allowed.contains(&d.as_str()),
                "{krate} may not depend on {d}: allowed are {allowed:?} (ARCHITECTURE.md)"
            );
        }
    }
}

#[test]
fn denoise_and_core_stay_light() {
    let g = graph();
    for krate in ["evtrack-core", "evtrack-denoise"] {
        let all = g.closure(krate);
        for h in HEAVY {
            assert!(!all.contains(*h), "{krate} pulls in the heavy package {h} (its closure: {all:?})");
        }
        let internal: Vec<_> = all.iter().filter(|d| d.starts_with("evtrack-")).collect();
        assert!(internal.iter().all(|d| *d == "evtrack-core"), "{krate} depends on {internal:?}");
    }
}

#[test]
fn only_io_cli_xtask_and_tests_touch_the_filesystem() {
    let root = workspace_root();
    let needles = ["std::fs", "fs::File", "File::open", "File::create", "read_to_string(", "std::env::var"];
    for c in NO_IO {
        let dir = root.join("crates").join(c).join("src");
        let mut stack = vec![dir];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    let text = std::fs::read_to_string(&p).unwrap();
                    for n in needles {
                        assert!(
                            !text.contains(n),
                            "{} uses `{n}`: crate {c} must do no IO (ARCHITECTURE.md)",
                            p.display()
                        );
                    }
                }
            }
        }
    }
}
