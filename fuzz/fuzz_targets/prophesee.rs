//! Fuzz target: the Prophesee RAW readers (EVT 2.0 and EVT 3.0, and detecting them) must return Ok or a
//! clean error, never panic or hang.
#![no_main]

use std::path::Path;

use evtrack_io::{InFormat, ReadOptions, read_recording_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for format in [None, Some(InFormat::Evt2), Some(InFormat::Evt3)] {
        let opts = ReadOptions { format, ..ReadOptions::default() };
        let _ = read_recording_bytes(data.to_vec(), Path::new("fuzz.raw"), &opts);
    }
});
