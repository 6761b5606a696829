//! `cargo xtask compare`: methods given as shell commands are scored like Table 1's cells.

use std::time::Duration;

use xtask::compare::{DEFAULT_TIMEOUT_S, Method, compare, markdown, parse_method};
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
    // the halves again with every `frame` set to 0, and quoted by the command itself
    let halves_frame0 =
        "awk -F, 'BEGIN{OFS=\",\"} NR==1{print;next}{$6=($2<43)?1:2; $5=0; print}' \"{events}\" > '{out}'";
    let methods = [method("noise", "cp {events} {out}"), method("halves", halves), method("halves0", halves_frame0)];
    let long = Duration::from_secs(DEFAULT_TIMEOUT_S);
    let rows = compare(&datasets, &methods, dir.path(), long).unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    assert_eq!(names, ["evtrack", "noise", "halves", "halves0"]);
    // labelling everything noise is right exactly on the noise events
    let truth = &datasets[0].runs[0].truth;
    let noise_share = truth.iter().filter(|&&t| t == 0).count() as f64 / truth.len() as f64;
    assert!((rows[1].accuracy - noise_share).abs() < 1e-12, "{} vs {noise_share}", rows[1].accuracy);
    assert_eq!(rows[1].id_switches, Some(0.0));
    // a method's own `frame` column is not read: the id switches are over the APS windows
    assert!(rows[2].id_switches.is_some_and(|n| n > 0.0), "{:?}", rows[2]);
    assert_eq!((rows[3].accuracy, rows[3].id_switches), (rows[2].accuracy, rows[2].id_switches));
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
    let mat = compare(&datasets, &[method("mat", "test -s {mat} && cp {events} {out}")], dir.path(), long).unwrap();
    assert!((mat[1].accuracy - noise_share).abs() < 1e-12);

    // a command that fails, one that drops rows, one that outlasts the timeout (with a child of
    // its own), and a good one after them: rows with the reasons, and the good one scored
    let methods = [
        method("broken", "exit 3; {out}"),
        method("short", "head -n 100 {events} > {out}"),
        method("slow", "sleep 30 & sleep 30; cp {events} {out}"),
        method("noise", "echo chatter; cp {events} {out}"),
        method("nothing", "true {events} {out}"),
    ];
    let t = std::time::Instant::now();
    let rows = compare(&datasets, &methods, dir.path(), Duration::from_secs(1)).unwrap();
    assert!(t.elapsed() < Duration::from_secs(20), "the slow method was not stopped: {:?}", t.elapsed());
    let why = |name: &str| rows.iter().find(|r| r.method == name).unwrap().error.clone().unwrap_or_default();
    assert!(why("broken").contains("method broken failed"), "{}", why("broken"));
    let msg = why("short");
    assert!(msg.contains("short") && msg.contains("99 data rows") && msg.contains("one row per event"), "{msg}");
    assert!(why("slow").contains("timed out after 1 s"), "{}", why("slow"));
    // (the file's error once, not again as its source)
    let msg = why("nothing");
    assert_eq!(msg.matches("No such file or directory").count(), 1, "{msg}");
    assert!(rows.iter().filter(|r| r.error.is_some()).all(|r| r.id_switches.is_none() && r.accuracy.is_nan()));
    let good = rows.iter().find(|r| r.method == "noise").unwrap();
    assert!(good.error.is_none() && (good.accuracy - noise_share).abs() < 1e-12);
    let md = markdown(&rows, &datasets);
    assert!(md.contains("| broken | failed (below) |") && md.contains("slow failed: method slow timed out"), "{md}");
    // (the method's own output went to standard error, not into the table)
    assert!(!md.contains("chatter"));
    // two methods of one name are refused before any is run
    let twice = [method("m", "cp {events} {out}"), method("m", "cp {events} {out}")];
    let e = compare(&datasets, &twice, dir.path(), long).unwrap_err();
    assert!(e.to_string().contains("two methods have this name"), "{e}");
}

#[test]
fn method_arguments_say_what_is_expected() {
    assert_eq!(
        parse_method("mine=python3 m.py {events} {out}").unwrap(),
        method("mine", "python3 m.py {events} {out}")
    );
    for (bad, says) in [
        ("mine", "NAME=COMMAND"),
        ("=cp {events} {out}", "non-empty"),
        ("mine=cp {events} x", "{out}"),
        ("a/b=cp {events} {out}", "letters, digits"),
        ("a\rb=cp {events} {out}", "letters, digits"),
        ("evtrack=cp {events} {out}", "the reference row's"),
    ] {
        let err = parse_method(bad).unwrap_err().to_string();
        assert!(err.contains(says), "{bad}: {err}");
    }
}
