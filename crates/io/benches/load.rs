//! Loading a DVSMOTION20-sized recording (6,002,301 events, the hands
//! sequence) from MAT v7.3, as written by evtrack's writer (uncompressed and
//! deflate), and from MAT v7 (compressed Level 5) for comparison.
//!
//! Run: `cargo bench -p evtrack-io --bench load`. Besides divan's timings, the
//! bench prints the peak heap in use during one load (a counting global
//! allocator) against the 16 bytes per event of the decoded recording.
//! `EVTRACK_BENCH_EVENTS=N` changes the size.
//!
//! Measured on the 2-core build machine (December 2026, other builds running
//! beside it, so times vary by up to 2x between runs), 6,002,301 events,
//! decoded size 96.0 MB (16 bytes/event):
//!
//! | file (writer) | size | median load | peak heap |
//! |---|---|---|---|
//! | v7.3, contiguous (`OutFormat::MatV73`) | 192 MB | 0.37 s | 174 MB = 1.81x |
//! | v7.3, deflate + shuffle (`MatV73Deflate`) | 22.9 MB | 1.03 s | 174 MB = 1.81x |
//! | v7, compressed Level 5 (`MatV7`) | 26.0 MB | 0.56 s | 352 MB = 3.67x |
//!
//! Before v7.3 datasets were read straight from the file (hdf5-pure's
//! `read_f64` for every array) the same files took 1.25 s and 2.7 s, at 1.81x
//! and 2.27x.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use evtrack_core::{Event, Recording, Resolution};
use evtrack_io::{OutFormat, ReadOptions, read_recording, write_recording};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The system allocator, counting bytes in use and their peak.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size > layout.size() {
                let now = IN_USE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                IN_USE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn events() -> usize {
    std::env::var("EVTRACK_BENCH_EVENTS").ok().and_then(|v| v.parse().ok()).unwrap_or(6_002_301)
}

/// A seeded DAVIS346 recording with absolute DV-style timestamps (about 21 s) and 190 APS frames.
fn recording(n: usize) -> Recording {
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let mut t = 1_600_000_000_000_000i64;
    let evs: Vec<Event> = (0..n)
        .map(|_| {
            t += rng.gen_range(0..8);
            Event::new(t, rng.gen_range(0..346), rng.gen_range(0..260), rng.gen_bool(0.5))
        })
        .collect();
    let first = evs.first().map_or(0, |e| e.t);
    let aps = (0..190).map(|k| first + k * 40_000).collect();
    Recording::new(Resolution::DAVIS346, evs, aps).unwrap()
}

struct Files {
    _dir: tempfile::TempDir,
    v73: PathBuf,
    v73_deflate: PathBuf,
    v7: PathBuf,
    n: usize,
}

fn files() -> &'static Files {
    static F: OnceLock<Files> = OnceLock::new();
    F.get_or_init(|| {
        let n = events();
        let rec = recording(n);
        let dir = tempfile::tempdir().unwrap();
        let v73 = dir.path().join("hands_like_v73.mat");
        let v73_deflate = dir.path().join("hands_like_v73_deflate.mat");
        let v7 = dir.path().join("hands_like_v7.mat");
        write_recording(&v73, &rec, OutFormat::MatV73).unwrap();
        // (deflated as MATLAB's own files are, also at this length, where `MatV73Deflate` leaves
        // compression out for libhdf5's sake: the reader is what is measured)
        let deflated = evtrack_io::mat::V73Options { deflate: Some(4), deflate_any_length: true };
        let file = std::io::BufWriter::new(std::fs::File::create(&v73_deflate).unwrap());
        evtrack_io::mat::write_v73(file, &[("davis".into(), evtrack_io::davis_struct(&rec))], &deflated).unwrap();
        write_recording(&v7, &rec, OutFormat::MatV7).unwrap();
        for p in [&v73, &v73_deflate, &v7] {
            let size = std::fs::metadata(p).unwrap().len();
            eprintln!("{}: {} bytes", p.file_name().unwrap().to_string_lossy(), size);
        }
        drop(rec);
        for p in [&v73, &v73_deflate, &v7] {
            peak_of(p, n);
        }
        Files { _dir: dir, v73, v73_deflate, v7, n }
    })
}

/// Loads once and prints the peak heap in use during the load.
fn peak_of(path: &Path, n: usize) {
    let before = IN_USE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let start = std::time::Instant::now();
    let loaded = read_recording(path, &ReadOptions::default()).unwrap();
    let secs = start.elapsed().as_secs_f64();
    let peak = PEAK.load(Ordering::Relaxed) - before;
    assert_eq!(loaded.recording.events().len(), n);
    let decoded = 16 * n;
    eprintln!(
        "{}: one load {secs:.3} s, peak heap {:.1} MB = {:.2} x the decoded events ({:.1} MB)",
        path.file_name().unwrap().to_string_lossy(),
        peak as f64 / 1e6,
        peak as f64 / decoded as f64,
        decoded as f64 / 1e6
    );
}

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5)]
fn load_v73(b: divan::Bencher<'_, '_>) {
    let f = files();
    b.counter(divan::counter::ItemsCount::new(f.n)).bench(|| read_recording(&f.v73, &ReadOptions::default()).unwrap());
}

#[divan::bench(sample_count = 5)]
fn load_v73_deflate(b: divan::Bencher<'_, '_>) {
    let f = files();
    b.counter(divan::counter::ItemsCount::new(f.n))
        .bench(|| read_recording(&f.v73_deflate, &ReadOptions::default()).unwrap());
}

#[divan::bench(sample_count = 5)]
fn load_v7(b: divan::Bencher<'_, '_>) {
    let f = files();
    b.counter(divan::counter::ItemsCount::new(f.n)).bench(|| read_recording(&f.v7, &ReadOptions::default()).unwrap());
}
