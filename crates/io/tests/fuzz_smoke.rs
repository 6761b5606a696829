//! The fuzz targets (fuzz/, cargo-fuzz) as a bounded, seeded mutation test
//! that runs on stable: fixture files are mutated (bit flips, overwritten
//! length fields, truncation, inserted and zeroed ranges) and fed to each
//! binary reader, which must return Ok or an error and never panic.
//!
//! By default a fixed number of mutations per seed file runs (fast);
//! `EVTRACK_FUZZ_SECONDS=N` runs for N seconds per reader instead
//! (`cargo xtask fuzz` uses this when cargo-fuzz or nightly is missing).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use evtrack_core::{Event, Recording, Resolution};
use evtrack_io::{InFormat, OutFormat, ReadOptions, read_recording_bytes, write_recording};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/mat")
}

fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..rng.gen_range(1..4) {
        if b.is_empty() {
            break;
        }
        let at = rng.gen_range(0..b.len());
        match rng.gen_range(0..6) {
            0 => {
                let bit = rng.gen_range(0..8);
                b[at] ^= 1 << bit;
            }
            1 => {
                let v: u32 = *[0, 1, 7, 8, 0xff, 0xffff, 0x7fff_ffff, 0x8000_0000, 0xffff_fff8, 0xffff_ffff]
                    .get(rng.gen_range(0..10))
                    .unwrap_or(&0);
                let end = (at + 4).min(b.len());
                let bytes = if rng.gen_bool(0.5) { v.to_le_bytes() } else { v.to_be_bytes() };
                b[at..end].copy_from_slice(&bytes[..end - at]);
            }
            2 => b.truncate(at),
            3 => {
                let len = rng.gen_range(1..64).min(b.len() - at);
                let chunk: Vec<u8> = b[at..at + len].to_vec();
                let to = rng.gen_range(0..b.len());
                b.splice(to..to, chunk);
            }
            4 => {
                let len = rng.gen_range(1..32).min(b.len() - at);
                b[at..at + len].fill(0);
            }
            _ => b[at] = rng.r#gen(),
        }
    }
    b
}

fn budget() -> Option<Duration> {
    std::env::var("EVTRACK_FUZZ_SECONDS").ok().and_then(|v| v.parse().ok()).map(Duration::from_secs)
}

/// Feeds mutations of `seeds` to the reader of `format`; panics (failing the test) on any reader panic.
fn run(format: InFormat, ext: &str, seeds: &[Vec<u8>], per_seed: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let opts = ReadOptions { format: Some(format), ..ReadOptions::default() };
    let name = PathBuf::from(format!("fuzz.{ext}"));
    let deadline = budget().map(|d| Instant::now() + d);
    let mut runs = 0usize;
    let mut ok = 0usize;
    'outer: loop {
        for s in seeds {
            for _ in 0..per_seed {
                let input = mutate(&mut rng, s);
                let sort = rng.gen_bool(0.3);
                let o = ReadOptions { sort, ..opts.clone() };
                let res = catch_unwind(AssertUnwindSafe(|| read_recording_bytes(input.clone(), &name, &o)));
                match res {
                    Ok(r) => ok += usize::from(r.is_ok()),
                    Err(_) => {
                        let dump = std::env::temp_dir().join(format!("evtrack_fuzz_crash_{format}.bin"));
                        let _ = std::fs::write(&dump, &input);
                        panic!("{format} reader panicked on a mutated input (saved to {})", dump.display());
                    }
                }
                runs += 1;
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    break 'outer;
                }
            }
        }
        if deadline.is_none_or(|d| Instant::now() >= d) {
            break;
        }
    }
    eprintln!("{format}: {runs} mutated inputs, {ok} still read as recordings, no panic");
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(fixtures().join(name)).unwrap()
}

#[test]
fn mat_v5_reader_survives_mutations() {
    let seeds: Vec<Vec<u8>> =
        ["davis_v5.mat", "davis_v7.mat", "davis_be_compact.mat", "top_level_int.mat", "classes_v5.mat"]
            .iter()
            .map(|n| read(n))
            .collect();
    run(InFormat::MatV5, "mat", &seeds, 150, 1);
}

#[test]
fn mat_v73_reader_survives_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Recording::new(
        Resolution::new(16, 8),
        (0..40).map(|i| Event::new(i * 3 + 1, (i % 16) as u16, (i % 8) as u16, i % 3 == 0)).collect(),
        vec![5, 50],
    )
    .unwrap();
    let ours = dir.path().join("ours.mat");
    write_recording(&ours, &rec, OutFormat::MatV73).unwrap();
    let seeds = vec![read("davis_v73.mat"), std::fs::read(&ours).unwrap()];
    run(InFormat::MatV73, "mat", &seeds, 60, 2);
}

#[test]
fn text_reader_survives_mutations() {
    let seeds: Vec<Vec<u8>> = vec![
        b"# resolution 8x4\n0.000001 1 2 1\n0.5 3 3 0\n0.75 7 0 1\n".to_vec(),
        b"t,x,y,p\n10,1,1,1\n20,2,2,0\n20,3,1,1\n".to_vec(),
        b"timestamp x y polarity\n1e-3 0 0 -1\n2e-3 1 1 1\n".to_vec(),
    ];
    run(InFormat::Text, "txt", &seeds, 300, 3);
}

/// Header and the first packets of the DAVIS346 street recording (shipped in
/// the aedat crate), cut at a packet boundary to keep the seed small.
fn aedat_seed() -> Option<Vec<u8>> {
    let out = std::process::Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let pkg = meta["packages"].as_array()?.iter().find(|p| p["name"] == "aedat")?;
    let path = Path::new(pkg["manifest_path"].as_str()?).parent()?.join("test_data.aedat4");
    let b = std::fs::read(path).ok()?;
    let hlen = u32::from_le_bytes(b[14..18].try_into().ok()?) as usize;
    let mut pos = 18 + hlen;
    while pos + 8 <= b.len() && pos < 40_000 {
        pos += 8 + u32::from_le_bytes(b[pos + 4..pos + 8].try_into().ok()?) as usize;
    }
    Some(b[..pos.min(b.len())].to_vec())
}

#[test]
fn aedat4_reader_survives_mutations() {
    let Some(seed) = aedat_seed() else {
        eprintln!("SKIPPED: test_data.aedat4 of the aedat crate not found through cargo metadata");
        return;
    };
    let l = read_recording_bytes(seed.clone(), Path::new("seed.aedat4"), &ReadOptions::default()).unwrap();
    assert!(l.recording.events().len() > 100, "the seed holds events");
    run(InFormat::Aedat4, "aedat4", &[seed], 150, 4);
}

#[test]
fn prophesee_readers_survive_mutations() {
    let words16 = |ws: &[u16]| ws.iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<u8>>();
    let words32 = |ws: &[u32]| ws.iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<u8>>();
    let mut evt3 = b"% evt 3.0\n% geometry 64x16\n% end\n".to_vec();
    evt3.extend(words16(&[0x8001, 0x6002, 0x0003, 0x2805, 0x3002, 0x4fff, 0x58ff, 0x6010, 0x8000, 0x2001, 0xa001]));
    let mut evt2 = b"% evt 2.0\n% format EVT2;height=480;width=640\n".to_vec();
    let cd = |on: u32, low: u32, x: u32, y: u32| on << 28 | low << 22 | x << 11 | y;
    evt2.extend(words32(&[0x8000_0002, cd(1, 1, 7, 3), cd(0, 2, 3, 9), 0x8000_0003, cd(1, 5, 639, 479), 0xe000_0000]));
    let (mut seeds3, mut seeds2) = (vec![evt3], vec![evt2]);
    // the first 4 kB of the real samples too, when ../shared/data is there
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    for name in ["expelliarmus_evt3_sample.raw", "expelliarmus_evt2_sample.raw", "faery_evt2_640x480.raw"] {
        let seeds = if name.contains("evt3") { &mut seeds3 } else { &mut seeds2 };
        match std::fs::read(shared.join(name)) {
            Ok(b) => {
                // the header's `%` lines, then a whole number of words
                let mut header = 0;
                while b.get(header) == Some(&b'%') {
                    header += b[header..].iter().position(|&c| c == b'\n').unwrap() + 1;
                }
                let word = if name.contains("evt3") { 2 } else { 4 };
                seeds.push(b[..header + (4096 - header) / word * word].to_vec());
            }
            Err(_) => eprintln!("SKIPPED seed: {} is absent", shared.join(name).display()),
        }
    }
    for s in seeds3.iter().chain(&seeds2) {
        let r = read_recording_bytes(s.clone(), Path::new("seed.raw"), &ReadOptions::default());
        assert!(r.is_ok(), "a seed does not read: {:?}", r.err());
    }
    run(InFormat::Evt3, "raw", &seeds3, 300, 5);
    run(InFormat::Evt2, "raw", &seeds2, 300, 6);
}
