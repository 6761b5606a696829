//! `evtrack convert IN OUT`: between the supported recording formats. MAT
//! output holds the `davis` struct (DVSMOTION20 layout: double columns,
//! 1-based x and y, p in {0,1}, t in seconds, `davis.size = [height width]`).

use std::path::PathBuf;

use anyhow::{Context, bail};
use evtrack_io::{OutFormat, write_recording};

use crate::info::{ReadArgs, load};

/// Convert a recording: MAT v5/v7/v7.3, AEDAT4, text or CSV in; MAT v5/v7/v7.3, text or CSV out.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input recording.
    pub input: PathBuf,
    /// Output file: .mat (MAT v7, compressed Level 5, unless --mat-version), .txt (`t x y p`, t in
    /// seconds) or .csv (`t,x,y,p` header).
    pub output: PathBuf,
    /// MAT version to write: 5 (uncompressed Level 5), 7 (compressed Level 5), 7.3 (HDF5,
    /// uncompressed, loadable by every MATLAB) or 7.3-deflate (HDF5 with deflate, MATLAB R2021b+;
    /// recordings of 65,536 to 16,777,215 events are written uncompressed, with a warning: libhdf5
    /// 2.0 cannot open the compressed form the HDF5 writer makes of them).
    #[arg(long, value_name = "VERSION", value_parser = OutFormat::mat_version)]
    pub mat_version: Option<OutFormat>,
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Runs `evtrack convert`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = match (args.mat_version, OutFormat::from_path(&args.output)) {
        // The extension asks for text: a MAT file named .csv would be a surprise.
        (Some(f), Ok(ext @ (OutFormat::Text | OutFormat::Csv))) => bail!(
            "{}: --mat-version asks for {}, but the extension asks for {}; name the output .mat, or drop \
             --mat-version",
            args.output.display(),
            f.name(),
            ext.name()
        ),
        (Some(f), _) => f,
        (None, ext) => ext?,
    };
    crate::outputs::refuse_overwriting_inputs("OUTPUT", &args.output, &[&args.input])?;
    let l = load(&args.input, &args.read.options())?;
    if let Some(s) = &l.report.sorted {
        tracing::warn!(
            index = s.first_backwards_index,
            "timestamps went backwards at event {} ({} us after {} us); events sorted as asked",
            s.first_backwards_index,
            s.t_us,
            s.prev_us
        );
    }
    write_recording(&args.output, &l.recording, format)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    // (text and CSV have no place for APS frame timestamps: the writer drops them, and says so)
    // (MAT files keep the APS frames' timestamps, not their pixels)
    let aps = match (l.report.aps_frames, format) {
        (0, _) => "no APS frames".to_string(),
        (n, OutFormat::Text | OutFormat::Csv) => format!("{n} APS frame timestamps dropped"),
        (n, _) => format!("{n} APS frame timestamps (not the frames' pixels)"),
    };
    // (CSV has only its header: the sensor size is inferred from the events when read back)
    let size = match format {
        OutFormat::Csv => format!(
            "{}x{} (not kept in CSV: give --resolution {}x{} when reading it, or write text, which keeps it)",
            l.report.width, l.report.height, l.report.width, l.report.height
        ),
        _ => format!("{}x{}", l.report.width, l.report.height),
    };
    println!(
        "{} -> {}: {} events, {size}, {aps}, written as {}",
        args.input.display(),
        args.output.display(),
        l.report.events,
        format.name()
    );
    // what the reader found in the file and did not read (IMU and trigger packets, ...)
    for note in l.report.notes.iter().filter(|n| n.contains("not read")) {
        eprintln!("{}: {note}; not written", args.input.display());
    }
    Ok(())
}
