//! A downstream-style use of evtrack-denoise alone (with evtrack-core's event types): denoise a
//! synthetic recording window by window with the paper's DBSCAN step, then run a streaming
//! background-activity filter over the same events, and print what each kept.
//!
//! `cargo run -p evtrack-denoise --example standalone`

use std::time::Duration;

use evtrack_core::{Event, Resolution};
use evtrack_denoise::{BackgroundActivityFilter, DbscanParams, EventFilter, Keep, denoise_window};

/// A tiny deterministic generator (no dependency needed for an example).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let res = Resolution::DAVIS346;
    let mut rng = Lcg(42);
    // 10 windows of 33 ms: a 30 x 30 object moving right, plus uniform background activity
    let mut events = Vec::new();
    for w in 0..10i64 {
        for i in 0..6000i64 {
            let t = w * 33_000 + i * 33_000 / 6000;
            let (x, y) = if rng.below(100) < 8 {
                (rng.below(346) as u16, rng.below(260) as u16)
            } else {
                ((40 + 20 * w as u64 + rng.below(30)) as u16, (100 + rng.below(30)) as u16)
            };
            events.push(Event::new(t, x, y, rng.below(2) == 0));
        }
    }

    // the paper's step: elbow eps per window, MinPts 10, drop DBSCAN noise
    let params = DbscanParams::default().check()?;
    let reference = DbscanParams { keep: Keep::CoreOnly, ..DbscanParams::default() }.check()?;
    for (w, window) in events.chunks(6000).enumerate() {
        let paper = params.denoise_window(window, res)?;
        let core = reference.denoise_window(window, res)?;
        println!(
            "window {w}: {} pixels, eps {:.3} ({}), kept {} of {} events (core only: {})",
            paper.n_points(),
            paper.eps,
            paper.fallback().map_or("knee", |f| f.as_str()),
            paper.events_out,
            paper.events_in,
            core.events_out,
        );
    }
    // one-shot form, with unchecked parameters
    let first = denoise_window(&events[..6000], res, &DbscanParams::default())?;
    assert_eq!(first.keep.len(), 6000);

    // streaming: a background-activity filter over the whole stream, in batches
    let mut baf = BackgroundActivityFilter::new(res, Duration::from_millis(2), false)?;
    let mut out = Vec::new();
    for batch in events.chunks(1000) {
        baf.filter(batch, &mut out)?;
    }
    let c = baf.counters();
    println!("background-activity filter: kept {} of {} events", c.events_out, c.events_in);
    Ok(())
}
