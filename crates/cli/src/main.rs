//! `evtrack`: from an event recording to labelled events, tracks and pictures.
//!
//! Each subcommand lives in its own module; this file only parses arguments,
//! sets up logging and dispatches. Errors are reported with their full cause
//! chain and a non-zero exit code.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    /// Convert a recording between MAT v5/v7/v7.3, AEDAT4 (in), text and CSV (--mat-version 5|7|7.3).
    Convert(convert::Args),
    /// Find and track the moving objects of a recording (the hybrid method); without input, a built-in scene.
    Run(run::Args),
    /// Simulate a scene (hands, cars, crowd or a .toml file): PREFIX.mat, PREFIX_gt.csv (exact labels), PREFIX_tracks.csv.
    Simulate(simulate::Args),
    /// Draw each window as a PNG (synthetic frame, or events coloured by label with hulls and velocities); --gif for an animation.
    Render(render::Args),
    /// Make per-event ground truth (label CSV) from hand-drawn PNG masks, one per window.
    Label(label::Args),
    /// Score predicted labels (and tracks) against ground truth: accuracy, P/R/F1, IoU, MOTA, IDF1.
    Eval(eval::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_env("EVTRACK_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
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
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
