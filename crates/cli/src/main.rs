//! `evtrack`: from an event recording to labelled events, tracks and pictures.
//!
//! Each subcommand lives in its own module; this file only parses arguments,
//! sets up logging and dispatches. Errors are reported with their full cause
//! chain and a non-zero exit code.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod frames;
mod manifest;
mod outputs;
// @@modules (one line per subcommand module)
mod convert;
mod denoise;
mod eval;
mod info;
mod label;
mod render;
mod run;
mod simulate;

/// Find and track moving objects in event-camera recordings.
#[derive(Debug, Parser)]
#[command(name = "evtrack", version, about, long_about = None)]
struct Cli {
    /// More log output (-v info, -vv debug, -vvv trace). Logs go to stderr.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    // @@variants (one variant per subcommand)
    /// Remove noise events (DBSCAN with elbow eps per window, or a streaming filter: baf, stcf, refractory, hotpixel).
    Denoise(denoise::Args),
    /// Show what a recording holds: format, fields and classes, events, resolution, time range, detected unit/base/polarity (--json).
    Info(info::Args),
    /// Convert a recording between MAT v5/v7/v7.3, AEDAT4 and Prophesee RAW EVT 2.0/3.0 (in), text and CSV (--mat-version 5|7|7.3).
    Convert(convert::Args),
    /// Find and track the moving objects of a recording (the hybrid method); without input, a built-in scene.
    ///
    /// Writes DIR/labels.csv (one row per input event, in input order: t_us,x,y,p,frame,label;
    /// label 0 = noise or removed, else the object id, the same through the run), DIR/tracks.csv
    /// (per window and object: id, mode, centroid, velocity, hull) and DIR/summary.json
    /// (parameters, per-stage seconds, events per second, per-window eps). Without IN, simulates a
    /// scene (--scene, default the built-in hands scene, 60 frames), also writes DIR/scene.mat and
    /// DIR/truth_labels.csv (the scene's exact labels) and prints the per-event accuracy.
    ///
    /// Ids (hybrid, or --clusters auto): an object keeps its id through overlaps; one that leaves
    /// the view ends its track; a cluster that enters, or lies more than 60 px (tracker.gate_px)
    /// from the track it would be matched to (its predicted and last-seen hull), is a new object
    /// with a new id (ids are never reused). With a fixed --clusters K at most K objects at once:
    /// the track missing longest gives its place up after 2 windows without points, until then
    /// the new object's events are labelled 0. With --clusters auto a track ends after 5 windows
    /// without points (tracker.max_missed); with tracker.confirm_windows = 2 in the --config file
    /// a new object gets its id only in its second window in a row (its first is labelled 0), so
    /// clumps seen for one window take no id (a new object whose hull touches a tracked
    /// object's predicted hull always waits for its second window). Two objects that touch when first seen share one
    /// id until they move apart steadily for 5 windows; then one of them gets a new id
    /// (hybrid, tracker.motion_split; with a fixed K only while fewer than K objects are
    /// tracked). The rules: the evtrack-track crate docs.
    ///
    /// Defaults: k-means, hybrid, DBSCAN noise removal with the elbow eps, 2 clusters, APS windows
    /// (33 ms windows for a recording without APS frames); --print-config prints every setting.
    /// Options override the --config file, which overrides the defaults.
    Run(run::Args),
    /// Simulate a scene (hands, cars, crowd or a .toml file): PREFIX.mat, PREFIX_gt.csv (exact labels), PREFIX_tracks.csv.
    Simulate(simulate::Args),
    /// Draw each window as a PNG (synthetic frame, or events coloured by label with hulls and velocities); --gif for an animation.
    Render(render::Args),
    /// Make per-event ground truth (label CSV) from hand-drawn PNG masks, one per window.
    ///
    /// The masks: DIR/frame_00000.png, frame_00001.png, ... (the names `evtrack render` gives the
    /// synthetic frames, so that a mask can be painted over a copy of its frame), sensor-sized,
    /// any PNG colour type, each object painted in a colour of its own. Every event of a window
    /// gets the id of its mask's colour at its pixel:
    ///
    /// 1. gray, black and white (within --tolerance of gray) are background, id 0;
    ///
    /// 2. a colour listed in --colors FILE gets the id given there;
    ///
    /// 3. evtrack's palette colour i (the colour `evtrack render --labels` draws id i in) is
    ///    id i, for i in 1..=24;
    ///
    /// 4. any other colour gets a new id (25, 26, ... and above every id of --colors), in
    ///    order of first appearance (files in window order, pixels row by row); the same colour
    ///    is the same id in every file, and the table of new colours is printed.
    ///
    /// A window without a mask gets label 0 for its events (with a warning).
    Label(label::Args),
    /// Score predicted labels (and tracks) against ground truth: accuracy, P/R/F1, IoU, MOTA, IDF1.
    Eval(eval::Args),
}

/// On Ctrl-C (`SIGINT`), `SIGTERM` or `SIGHUP`, removes the temporary files of the outputs being
/// written (`evtrack_io::remove_pending`) and exits with 128 + the signal's number, as a shell
/// reports a killed program. Outputs already renamed into place are complete and stay; none is left
/// half written, and no `.<name>.<pid>.<n>.tmp` is left beside them.
fn remove_unfinished_outputs_on_signal() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        Ok(s) => s,
        Err(e) => {
            tracing::warn!("no signal handler ({e}): an interrupted run may leave temporary files");
            return;
        }
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let n = evtrack_io::remove_pending();
            eprintln!("interrupted (signal {sig}): removed {n} unfinished output file(s)");
            std::process::exit(128 + sig);
        }
    });
}

fn main() -> ExitCode {
    // (`--eps -1` is a value to refuse with the option's own message, not an unknown flag `-1`)
    let command = <Cli as clap::CommandFactory>::command().mut_subcommands(|c| c.allow_negative_numbers(true));
    let cli = match <Cli as clap::FromArgMatches>::from_arg_matches(&command.get_matches()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_env("EVTRACK_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    // (colours only on a terminal, and never with NO_COLOR set: a log file or a pipe gets plain text)
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr()) && std::env::var_os("NO_COLOR").is_none();
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).with_ansi(ansi).init();
    remove_unfinished_outputs_on_signal();
    let result: anyhow::Result<()> = match cli.command {
        // @@dispatch (one arm per subcommand)
        Command::Denoise(a) => denoise::run(a),
        Command::Info(a) => info::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Run(a) => run::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Render(a) => render::run(a),
        Command::Label(a) => label::run(a),
        Command::Eval(a) => eval::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", evtrack_core::error_text(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}
