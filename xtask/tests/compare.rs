//! `cargo xtask compare`: methods given as shell commands are scored like Table 1's cells.

use xtask::compare::{Method, compare, markdown, parse_method};
use xtask::repro;

fn method(name: &str, command: &str) -> Method {
    Method { name: name.into(), command: command.into() }
}

#[test]
fn commands_are_scored_beside_evtrack_and_bad_ones_are_named() {
    let mut datasets = repro::simulated(true).unwrap();
    datasets.retain(|d| d.key == "sim_hands");
    let dir = tempfile::tempdir().unwrap();
    // all noise (the events file as it is) and a split of the sensor into halves
    let halves = "awk -F, 'BEGIN{OFS=\",\"} NR==1{print;next}{$6=($2<43)?1:2; print}' {events} > {out}";
    let methods = [method("noise", "cp {events} {out}"), method("halves", halves)];
    let rows = compare(&datasets, &methods, dir.path()).unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    assert_eq!(names, ["evtrack", "noise", "halves"]);
    // labelling everything noise is right exactly on the noise events
    let truth = &datasets[0].runs[0].truth;
    let noise_share = truth.iter().filter(|&&t| t == 0).count() as f64 / truth.len() as f64;
    assert!((rows[1].accuracy - noise_share).abs() < 1e-12, "{} vs {noise_share}", rows[1].accuracy);
    assert_eq!(rows[1].id_switches, 0);
    // evtrack: the reduced Table 1's hybrid k-means cell after noise removal
    let table = std::fs::read_to_string(xtask::workspace_root().join("docs/results/quick/sim_hands.csv")).unwrap();
    let cell = table
        .lines()
        .find(|l| l.starts_with("sim_hands,Hybrid methodology without noise,kmeans,Accuracy,"))
        .expect("the quick table has the cell");
    let want: f64 = cell.split(',').nth(4).unwrap().parse().unwrap();
    assert!((100.0 * rows[0].accuracy - want).abs() < 0.006, "{} vs {want}", 100.0 * rows[0].accuracy);
    assert!(rows[0].accuracy > rows[2].accuracy && rows[2].accuracy > rows[1].accuracy);
    let md = markdown(&rows, &datasets);
    assert!(md.contains("| halves |") && md.contains("## Simulated `hands` scene"), "{md}");

    // {mat} is the recording as a MAT file, written for the commands that name it
    let mat = compare(&datasets, &[method("mat", "test -s {mat} && cp {events} {out}")], dir.path()).unwrap();
    assert!((mat[1].accuracy - noise_share).abs() < 1e-12);

    // a command that fails, and one that drops rows: errors that name the method and what is wrong
    let err = compare(&datasets, &[method("broken", "exit 3; {out}")], dir.path()).unwrap_err();
    assert!(format!("{err:#}").contains("method broken failed"), "{err:#}");
    let err = compare(&datasets, &[method("short", "head -n 100 {events} > {out}")], dir.path()).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("short") && msg.contains("99 rows") && msg.contains("one row per event"), "{msg}");
}

#[test]
fn method_arguments_say_what_is_expected() {
    assert_eq!(
        parse_method("mine=python3 m.py {events} {out}").unwrap(),
        method("mine", "python3 m.py {events} {out}")
    );
    for (bad, says) in [("mine", "NAME=COMMAND"), ("=cp {events} {out}", "non-empty"), ("mine=cp {events} x", "{out}")]
    {
        let err = parse_method(bad).unwrap_err().to_string();
        assert!(err.contains(says), "{bad}: {err}");
    }
}
