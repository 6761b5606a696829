//! `cargo xtask compare`: a method of one's own on the datasets of `cargo xtask repro`, scored
//! the same way and set beside evtrack's default pipeline.
//!
//! A method is a shell command (run with `sh -c`) with two placeholders:
//! - `{events}`: a CSV with the label file's header `t_us,x,y,p,frame,label`, one row per event
//!   of the recording in time order, `frame` the APS window of the event (the paper's windows)
//!   and `label` 0;
//! - `{out}`: where the method writes the same rows, in the same order, with its labels (0 for
//!   noise, any other whole number for an object; the ids need not match the truth's, they are
//!   matched as in Table 1; at most [`evtrack_eval::MAX_IDS`] distinct). `t_us`, `x`, `y`
//!   and `p` must be those of `{events}`; `frame` is not read: the id switches are counted
//!   over the recording's APS windows (the `frame` of `{events}`) for every method alike.
//!
//! A placeholder stands for a path already quoted for `sh` (`'/path/to/file'`); a placeholder
//! the command quotes itself (`"{events}"`, `'{out}'`) is taken as the bare placeholder.
//!
//! `{mat}` is also offered: the same recording as a MAT v7.3 file with the DVSMOTION20 `davis`
//! struct, for methods that read those. Its layout is DVSMOTION20's, not the CSV's: see the
//! README's section on comparing a method for the conversion.
//!
//! Every dataset of the reproduction (the simulated scenes with their seeds, DVSMOTION20 hands
//! when placed in `data/`) is written once under the output directory, every method is run on
//! every recording, and `compare.md` and `compare.json` there hold, per dataset, the per-event
//! accuracy, the macro precision, recall and F1, the label id switches and the seconds of each
//! method and of evtrack (hybrid k-means after DBSCAN, k from the truth, as Table 1's cell).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use evtrack_core::{LabelRow, Recording, WindowRule, windows};
use evtrack_eval::{LabelReport, score_labels};
use evtrack_io::{OutFormat, read_labels, write_labels, write_recording};
use evtrack_track::run;

use crate::repro::{self, Dataset};

/// One method: a name and its command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// Name shown in the tables.
    pub name: String,
    /// Shell command with `{events}`, `{out}` and `{mat}` placeholders.
    pub command: String,
}

/// One method's figures on one dataset (means over its recordings).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// Dataset key (as in `docs/results`).
    pub dataset: String,
    /// Method name (`evtrack` for the reference row).
    pub method: String,
    /// Per-event accuracy, whole-recording id matching.
    pub accuracy: f64,
    /// Macro-averaged precision.
    pub precision_macro: f64,
    /// Macro-averaged recall.
    pub recall_macro: f64,
    /// Macro-averaged F1.
    pub f1_macro: f64,
    /// Label id switches, the mean over the recordings (as the tables of `docs/results` give
    /// them); `None` when the method failed.
    pub id_switches: Option<f64>,
    /// Seconds, summed over the recordings (for a command: the whole process).
    pub seconds: f64,
    /// Why the method has no figures here (it failed, timed out or wrote bad labels on one of
    /// the dataset's recordings); the figures are then NaN.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Parses `NAME=COMMAND`.
pub fn parse_method(s: &str) -> Result<Method> {
    let Some((name, command)) = s.split_once('=') else {
        bail!("--method expects NAME=COMMAND (for example mine='python3 my.py {{events}} {{out}}'), got '{s}'");
    };
    let (name, command) = (name.trim(), command.trim());
    // (the name goes into file names and the table: letters, digits, '.', '_', '-')
    if name.is_empty() || !name.bytes().all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b)) {
        bail!("--method: the name before '=' must be non-empty letters, digits, '.', '_' or '-' (got {name:?})");
    }
    if name == EVTRACK {
        bail!("--method {name}: the name '{EVTRACK}' is the reference row's; give your method another");
    }
    if !command.contains("{out}") {
        bail!("--method {name}: the command must write its labels to {{out}} (got '{command}')");
    }
    Ok(Method { name: name.to_string(), command: command.to_string() })
}

/// The reference row's method name.
const EVTRACK: &str = "evtrack";

/// How long one run of a method may take, unless `--timeout` says otherwise (seconds).
pub const DEFAULT_TIMEOUT_S: u64 = 3600;

/// Each event's APS window (events after the last APS frame are in the last window): the
/// `frame` of `{events}` and the windows every method's id switches are counted over.
pub fn aps_frames(rec: &Recording) -> Result<Vec<u32>> {
    let wins = windows(rec, &WindowRule::Aps { keep_tail: true }).context("cutting the recording into APS windows")?;
    let mut frame = vec![0u32; rec.events().len()];
    for w in &wins {
        frame[w.range.clone()].fill(w.index as u32);
    }
    Ok(frame)
}

/// The rows of the `{events}` file of `rec`: label 0, frame = `frames`, its APS windows
/// ([`aps_frames`]).
pub fn event_rows<'a>(rec: &'a Recording, frames: &'a [u32]) -> impl Iterator<Item = LabelRow> + 'a {
    rec.events().iter().zip(frames).map(|(e, &f)| LabelRow { t_us: e.t, x: e.x, y: e.y, p: e.p, frame: f, label: 0 })
}

fn row(dataset: &str, method: &str, reports: &[LabelReport], seconds: f64) -> Row {
    let m = |f: fn(&LabelReport) -> f64| repro::mean(reports.iter().map(f));
    Row {
        error: None,
        dataset: dataset.to_string(),
        method: method.to_string(),
        accuracy: m(|r| r.whole_recording.accuracy),
        precision_macro: m(|r| r.whole_recording.precision_macro),
        recall_macro: m(|r| r.whole_recording.recall_macro),
        f1_macro: m(|r| r.whole_recording.f1_macro),
        id_switches: Some(repro::mean(reports.iter().map(|r| r.id_switches as f64))),
        seconds,
    }
}

/// A failed method's row: no figures, and why.
fn failed_row(dataset: &str, method: &str, error: String) -> Row {
    Row {
        dataset: dataset.to_string(),
        method: method.to_string(),
        accuracy: f64::NAN,
        precision_macro: f64::NAN,
        recall_macro: f64::NAN,
        f1_macro: f64::NAN,
        id_switches: None,
        seconds: f64::NAN,
        error: Some(error),
    }
}

/// `command` with each placeholder of `values` replaced, in one pass: a value that holds a
/// placeholder's text is not replaced again. The values are quoted for `sh` already, so a
/// placeholder in quotes of the command's own (`"{out}"`, `'{out}'`) is replaced with its quotes.
fn fill(command: &str, values: &[(&str, String)]) -> String {
    let mut out = String::with_capacity(command.len());
    let mut rest = command;
    'scan: while !rest.is_empty() {
        for (key, value) in values {
            for q in ["\"", "'"] {
                if let Some(after) =
                    rest.strip_prefix(q).and_then(|r| r.strip_prefix(key)).and_then(|r| r.strip_prefix(q))
                {
                    out.push_str(value);
                    rest = after;
                    continue 'scan;
                }
            }
            if let Some(after) = rest.strip_prefix(key) {
                out.push_str(value);
                rest = after;
                continue 'scan;
            }
        }
        let c = rest.chars().next().unwrap_or_default();
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// Runs `cmd` with `sh -c` in a process group of its own, its standard output sent to ours'
/// standard error (the table goes to standard output), and kills the group after `timeout`.
/// Returns the seconds it took, or why it failed.
fn run_method(cmd: &str, timeout: std::time::Duration) -> std::result::Result<f64, String> {
    use std::os::unix::process::CommandExt as _;
    let t = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(cmd)
        .stdout(std::io::stderr())
        .process_group(0)
        .spawn()
        .map_err(|e| format!("starting sh: {e}"))?;
    loop {
        match child.try_wait() {
            Ok(Some(status)) if status.success() => return Ok(t.elapsed().as_secs_f64()),
            Ok(Some(status)) => return Err(format!("failed ({status})")),
            Ok(None) if t.elapsed() > timeout => {
                // the whole group: sh and what it started
                let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("timed out after {} s (--timeout) and was killed", timeout.as_secs()));
            }
            // (short waits first: a quick method's seconds are not rounded up to a poll's 20 ms)
            Ok(None) => std::thread::sleep(
                (t.elapsed() / 8).clamp(std::time::Duration::from_micros(200), std::time::Duration::from_millis(20)),
            ),
            Err(e) => return Err(format!("waiting for it: {e}")),
        }
    }
}

/// Runs `methods` and evtrack's default on `datasets`, writing inputs and outputs under `dir`.
/// A method that fails on a recording (its command fails or outlasts `timeout`, or its labels are
/// not the recording's) gets a row with the reason and no figures; the others go on.
pub fn compare(datasets: &[Dataset], methods: &[Method], dir: &Path, timeout: std::time::Duration) -> Result<Vec<Row>> {
    if let Some(m) = methods.iter().enumerate().find_map(|(i, m)| methods[..i].iter().find(|o| o.name == m.name)) {
        bail!("--method {}: two methods have this name; give each its own", m.name);
    }
    let mut rows = Vec::new();
    for ds in datasets {
        // evtrack: Table 1's hybrid k-means cell after DBSCAN
        let cfg = repro::config("kmeans", true, true, ds.objects())?;
        let (mut reports, mut seconds) = (Vec::new(), 0.0);
        // every row's id switches over the recordings' APS windows (evtrack's windows here)
        let frames: Vec<Vec<u32>> = ds.runs.iter().map(|l| aps_frames(&l.recording)).collect::<Result<_>>()?;
        for (l, frames) in ds.runs.iter().zip(&frames) {
            let t = Instant::now();
            let out = run(&l.recording, &cfg).with_context(|| format!("evtrack on {}", ds.key))?;
            seconds += t.elapsed().as_secs_f64();
            reports.push(score_labels(&l.truth, &out.labels, frames)?);
        }
        rows.push(row(&ds.key, "evtrack", &reports, seconds));
        // the recordings as files, once (before the methods: a file no method reads is not written)
        let mut inputs = Vec::new();
        for (i, (l, frames)) in ds.runs.iter().zip(&frames).enumerate() {
            let stem = dir.join(format!("{}_{}", ds.key, i + 1));
            let (events, mat) = (stem.with_extension("events.csv"), stem.with_extension("mat"));
            // (each form only when some command reads it)
            if methods.iter().any(|m| m.command.contains("{events}")) {
                write_labels(&events, event_rows(&l.recording, frames))?;
            }
            if methods.iter().any(|m| m.command.contains("{mat}")) {
                write_recording(&mat, &l.recording, OutFormat::MatV73)?;
            }
            inputs.push((stem, events, mat));
        }
        for m in methods {
            let (mut reports, mut seconds) = (Vec::new(), 0.0);
            let mut failure = None;
            for ((l, frames), (stem, events, mat)) in ds.runs.iter().zip(&frames).zip(&inputs) {
                let out = PathBuf::from(format!("{}.{}.labels.csv", stem.display(), m.name));
                let _ = std::fs::remove_file(&out);
                let cmd = fill(
                    &m.command,
                    &[("{events}", shell_quote(events)), ("{mat}", shell_quote(mat)), ("{out}", shell_quote(&out))],
                );
                eprintln!("compare: {} on {}: {cmd}", m.name, stem.display());
                let scored = run_method(&cmd, timeout)
                    .map_err(|why| anyhow::anyhow!("method {} {why} on {}: {cmd}", m.name, stem.display()))
                    .and_then(|s| {
                        seconds += s;
                        let pred = read_labels(&out).with_context(|| format!("method {}'s output", m.name))?;
                        evtrack_io::check_label_rows(&pred, l.recording.events(), &out)
                            .with_context(|| format!("method {}'s output", m.name))?;
                        let labels: Vec<u32> = pred.iter().map(|r| r.label).collect();
                        score_labels(&l.truth, &labels, frames).with_context(|| format!("scoring method {}", m.name))
                    });
                match scored {
                    Ok(r) => reports.push(r),
                    Err(e) => {
                        let why = evtrack_core::error_text(e.as_ref());
                        eprintln!("compare: {why}");
                        failure = Some(why);
                        break;
                    }
                }
            }
            rows.push(match failure {
                None => row(&ds.key, &m.name, &reports, seconds),
                Some(why) => failed_row(&ds.key, &m.name, why),
            });
        }
    }
    Ok(rows)
}

/// `path` in single quotes for `sh`.
fn shell_quote(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

/// The Markdown table of `rows`.
pub fn markdown(rows: &[Row], datasets: &[Dataset]) -> String {
    let mut md = String::from(
        "# Methods compared on the datasets of `cargo xtask repro`\n\nWritten by `cargo xtask compare`. Per-event scores \
         in percent, ids matched once for the whole recording (Hungarian), precision, recall and F1 macro-averaged over \
         the classes (noise included; a predicted id matched to no true object is a class of its own, with precision \
         and recall 0, as scikit-learn's macro average over the union of the labels), as in Table 1; id switches \
         (changes of a true object's majority predicted id from one APS window to the next) and the scores are \
         means over a dataset's recordings, seconds summed. \
         `evtrack`: hybrid k-means after DBSCAN noise removal, k from the truth. Its seconds are its pipeline's, in \
         process, on the recording in memory; a method's are its whole process (start-up, reading `{events}` or \
         `{mat}`, writing `{out}`).\n",
    );
    for ds in datasets {
        let _ = writeln!(md, "\n## {}\n\n{}.\n", ds.title, ds.description);
        let _ = writeln!(
            md,
            "| method | accuracy | precision | recall | F1 | id switches | seconds |\n|---|---|---|---|---|---|---|"
        );
        for r in rows.iter().filter(|r| r.dataset == ds.key) {
            if r.error.is_some() {
                let _ = writeln!(md, "| {} | failed (below) | | | | | |", r.method);
                continue;
            }
            let _ = writeln!(
                md,
                "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {:.2} |",
                r.method,
                100.0 * r.accuracy,
                100.0 * r.precision_macro,
                100.0 * r.recall_macro,
                100.0 * r.f1_macro,
                r.id_switches.unwrap_or(f64::NAN),
                r.seconds
            );
        }
        for r in rows.iter().filter(|r| r.dataset == ds.key) {
            if let Some(e) = &r.error {
                let _ = writeln!(md, "\n{} failed: {}", r.method, e.replace('\n', " "));
            }
        }
    }
    md
}

/// `cargo xtask compare --method NAME=COMMAND [--method ...] [--quick] [--out DIR]`.
pub fn main(args: &[String], root: &Path) -> Result<()> {
    let (mut methods, mut quick, mut out) = (Vec::new(), false, None);
    let mut timeout_s = DEFAULT_TIMEOUT_S;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--method" => methods.push(parse_method(it.next().context("--method needs NAME=COMMAND")?)?),
            "--quick" => quick = true,
            "--out" => out = Some(PathBuf::from(it.next().context("--out needs a directory")?)),
            "--timeout" => {
                let v = it.next().context("--timeout needs a number of seconds")?;
                timeout_s = v.parse().ok().filter(|&s| s > 0).with_context(|| {
                    format!("--timeout '{v}': expected a whole number of seconds, at least 1 (per run of a method)")
                })?;
            }
            other => bail!(
                "compare: unknown argument '{other}' (expected --method NAME=COMMAND, --quick, --out DIR, --timeout \
                 SECONDS)"
            ),
        }
    }
    if methods.is_empty() {
        bail!("compare: give at least one --method NAME=COMMAND (see `cargo xtask help`)");
    }
    let dir = out.unwrap_or_else(|| root.join("target").join("compare"));
    if dir.exists() && !dir.is_dir() {
        bail!("--out {}: it is a file, not a directory; give a directory (it is created if needed)", dir.display());
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut datasets = Vec::new();
    if !quick {
        datasets.extend(repro::dvsmotion20(root)?);
    }
    datasets.extend(repro::simulated(quick)?);
    let rows = compare(&datasets, &methods, &dir, std::time::Duration::from_secs(timeout_s))?;
    let md = markdown(&rows, &datasets);
    evtrack_io::atomic_write(&dir.join("compare.md"), |w| std::io::Write::write_all(w, md.as_bytes()))?;
    let json = serde_json::to_vec_pretty(&rows)?;
    evtrack_io::atomic_write(&dir.join("compare.json"), |w| std::io::Write::write_all(w, &json))?;
    println!("{md}");
    eprintln!("compare: wrote {} and compare.json", dir.join("compare.md").display());
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    if failed > 0 {
        bail!("{failed} method row(s) failed (the reasons are in compare.md); the others were scored");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fill;

    #[test]
    fn placeholders_are_filled_in_one_pass() {
        let values = [("{events}", "'/d/pl{out}'".to_string()), ("{out}", "'/d/o.csv'".to_string())];
        // a path holding a placeholder's text is not filled again
        assert_eq!(fill("cp {events} {out}", &values), "cp '/d/pl{out}' '/d/o.csv'");
        assert_eq!(fill("é{out}{out}x", &values), "é'/d/o.csv''/d/o.csv'x");
        assert_eq!(fill("no placeholder", &values), "no placeholder");
        // the command's own quotes around a placeholder give way to the value's
        assert_eq!(fill("cp \"{events}\" '{out}'", &values), "cp '/d/pl{out}' '/d/o.csv'");
        // quotes around more than the placeholder are the command's
        assert_eq!(fill("echo \"in {out}\"", &values), "echo \"in '/d/o.csv'\"");
    }
}
