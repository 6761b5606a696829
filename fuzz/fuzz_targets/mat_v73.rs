//! Fuzz target: the MatV73 reader must return Ok or a clean error, never panic or hang.
#![no_main]

use std::path::Path;

use evtrack_io::{InFormat, ReadOptions, read_recording_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions { format: Some(InFormat::MatV73), ..ReadOptions::default() };
    let _ = read_recording_bytes(data.to_vec(), Path::new("fuzz.mat"), &opts);
    let sorted = ReadOptions { sort: true, ..opts };
    let _ = read_recording_bytes(data.to_vec(), Path::new("fuzz.mat"), &sorted);
});
