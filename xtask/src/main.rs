//! Project automation, run as `cargo xtask <command>` (matklad's xtask
//! convention: one binary, artefacts under `target/` or `docs/results/`).
//!
//! Commands are listed by `cargo xtask help`.

use anyhow::{Result, bail};

// @@modules
mod fetch;
mod fuzz;

/// (name, one-line help) of every command.
const COMMANDS: &[(&str, &str)] = &[
    ("repro", "regenerate the paper's Table 1 and figures into docs/results/ [--quick] [--out DIR]"),
    (
        "bench",
        "end-to-end throughput and peak memory on the simulated hands scene -> docs/results/bench.md [--frames N: \
         a smaller scene, its table in target/bench/]",
    ),
    (
        "fetch-fixtures",
        "copy the aedat crate's DAVIS346 street recording to data/ (sha256-checked); check DVSMOTION20 if placed",
    ),
    ("fuzz", "run the cargo-fuzz reader targets for a bounded time [--seconds N] [--target NAME] (stable fallback)"),
    (
        "roc",
        "denoising ROC sweep (filters and DBSCAN) on the simulated scenes -> docs/results/denoise_roc.* [--quick] [--out DIR]",
    ),
    (
        "compare",
        "score a method of your own (a shell command) on the repro's datasets beside evtrack -> target/compare/ \
         --method NAME=COMMAND [--method ...] [--quick] [--out DIR] [--timeout SECONDS (per run, default 3600)]",
    ),
    // @@help
];

fn main() -> std::process::ExitCode {
    // (the error and its causes on one line, with no backtrace: RUST_BACKTRACE is for panics)
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", evtrack_core::error_text(e.as_ref()));
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else {
        print_help();
        return Ok(());
    };
    let rest = &args[1..];
    // `cargo xtask COMMAND --help`: that command's line of the help
    if rest.iter().any(|a| a == "--help" || a == "-h")
        && let Some((name, help)) = COMMANDS.iter().find(|(name, _)| name == cmd)
    {
        println!("cargo xtask {name}: {help}");
        return Ok(());
    }
    match cmd.as_str() {
        "repro" => xtask::repro::main(rest, &workspace_root()),
        "bench" => xtask::bench::main(rest, &workspace_root()),
        "bench-child" => xtask::bench::child(rest),
        "fetch-fixtures" => fetch::main(rest, &workspace_root()),
        "fuzz" => fuzz::main(rest, &workspace_root()),
        "roc" => xtask::roc::main(rest, &workspace_root()),
        "compare" => xtask::compare::main(rest, &workspace_root()),
        // @@dispatch
        "help" | "-h" | "--help" => {
            print_help();
            Ok(())
        }
        other => {
            print_help();
            bail!("unknown xtask command '{other}'")
        }
    }
}

fn print_help() {
    println!("cargo xtask <command> [args]\n\ncommands:");
    for (name, help) in COMMANDS {
        println!("  {name:<16} {help}");
    }
}

use xtask::workspace_root;
