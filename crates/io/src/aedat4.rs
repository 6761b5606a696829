//! AEDAT 4.0 (iniVation DV) reader: events and APS frame timestamps.
//!
//! Container: the magic `#!AER-DAT4.0\r\n`, a little-endian `u32` length and
//! an `IOHE` flatbuffer (compression, the position of the file data table, an
//! XML description of the streams with their type identifiers and sizes),
//! then packets: `u32` stream id, `u32` byte count, and the (LZ4 or zstd
//! compressed) size-prefixed flatbuffer of an `EVTS`, `FRME`, `IMUS` or `TRIG`
//! packet. The flatbuffer schemas and generated accessors come from the
//! `aedat` crate; the container is walked here so that every length is checked
//! against the file, every flatbuffer is verified before use, and
//! decompression is bounded (the `aedat` decoder trusts its input).

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

use aedat::base::ioheader_generated::{Compression, size_prefixed_root_as_ioheader};
use evtrack_core::{Event, Recording, Resolution};

use crate::IoError;
use crate::convert::{
    CoordinateBase, Decision, FieldReport, InFormat, Origin, PolarityEncoding, ReadOptions, ReadReport, SensorSize,
    TimeUnit, check_order, finish,
};

/// The AEDAT 4.0 magic.
pub const AEDAT4_MAGIC: &[u8] = b"#!AER-DAT4.0\r\n";

const FORMAT: &str = "AEDAT4";

/// Largest decompressed packet accepted (DV writes packets of well under a megabyte).
const MAX_PACKET: u64 = 1 << 28;

#[derive(Debug, Clone)]
struct StreamInfo {
    kind: String,
    width: u16,
    height: u16,
}

fn malformed(file: &Path, offset: u64, reason: impl std::fmt::Display) -> IoError {
    IoError::Malformed { file: file.to_path_buf(), format: FORMAT, offset, reason: reason.to_string() }
}

fn attr<'a>(node: roxmltree::Node<'a, '_>, key: &str) -> Option<&'a str> {
    node.children().find(|c| c.has_tag_name("attr") && c.attribute("key") == Some(key)).and_then(|c| c.text())
}

fn parse_streams(file: &Path, xml: &str) -> Result<HashMap<u32, StreamInfo>, IoError> {
    let doc =
        roxmltree::Document::parse(xml).map_err(|e| malformed(file, 18, format!("stream description XML: {e}")))?;
    let mut out = HashMap::new();
    let Some(info) = doc.descendants().find(|n| n.has_tag_name("node") && n.attribute("name") == Some("outInfo"))
    else {
        return Err(malformed(file, 18, "the stream description has no `outInfo` node"));
    };
    for s in info.children().filter(|n| n.has_tag_name("node")) {
        let Some(id) = s.attribute("name").and_then(|n| n.parse::<u32>().ok()) else { continue };
        let kind = attr(s, "typeIdentifier").unwrap_or("").to_string();
        let (mut width, mut height) = (0, 0);
        if let Some(i) = s.children().find(|c| c.has_tag_name("node") && c.attribute("name") == Some("info")) {
            width = attr(i, "sizeX").and_then(|v| v.trim().parse().ok()).unwrap_or(0);
            height = attr(i, "sizeY").and_then(|v| v.trim().parse().ok()).unwrap_or(0);
        }
        out.insert(id, StreamInfo { kind, width, height });
    }
    Ok(out)
}

fn decompress(file: &Path, compression: Compression, raw: &[u8], offset: u64) -> Result<Vec<u8>, IoError> {
    let mut out = Vec::new();
    let res = match compression {
        Compression::None => return Ok(raw.to_vec()),
        Compression::Lz4 | Compression::Lz4High => {
            lz4::Decoder::new(raw).and_then(|d| d.take(MAX_PACKET + 1).read_to_end(&mut out))
        }
        Compression::Zstd | Compression::ZstdHigh => {
            zstd::stream::read::Decoder::new(raw).and_then(|d| d.take(MAX_PACKET + 1).read_to_end(&mut out))
        }
        other => return Err(malformed(file, 18, format!("unknown compression {}", other.0))),
    };
    res.map_err(|e| malformed(file, offset, format!("packet decompression: {e}")))?;
    if out.len() as u64 > MAX_PACKET {
        return Err(IoError::AbsurdSize {
            file: file.to_path_buf(),
            what: format!("decompressed packet at byte {offset}"),
            size: out.len() as u64,
            limit: MAX_PACKET,
        });
    }
    Ok(out)
}

/// Reads an AEDAT4 file held in memory.
pub(crate) fn read_aedat4(bytes: &[u8], file: &Path, opts: &ReadOptions) -> Result<(Recording, ReadReport), IoError> {
    if !bytes.starts_with(AEDAT4_MAGIC) {
        return Err(IoError::UnknownFormat { file: file.to_path_buf(), reason: "no `#!AER-DAT4.0` magic".into() });
    }
    let mut pos = AEDAT4_MAGIC.len();
    let trunc = |what: &str, offset: usize, needed: u64, available: usize| IoError::Truncated {
        file: file.to_path_buf(),
        what: what.into(),
        offset: offset as u64,
        needed,
        available: available as u64,
    };
    if bytes.len() < pos + 4 {
        return Err(trunc("header length", pos, 4, bytes.len() - pos));
    }
    let hlen = u32::from_le_bytes([bytes[pos], bytes[pos + 1], bytes[pos + 2], bytes[pos + 3]]) as u64;
    pos += 4;
    if hlen > (bytes.len() - pos) as u64 {
        return Err(trunc("IOHE header", pos, hlen, bytes.len() - pos));
    }
    // The length is the flatbuffer's size prefix: verify the buffer with it, so that
    // alignment is checked relative to where the writer aligned it.
    let hbuf = &bytes[pos - 4..pos + hlen as usize];
    let header =
        size_prefixed_root_as_ioheader(hbuf).map_err(|e| malformed(file, pos as u64, format!("IOHE header: {e}")))?;
    let compression = header.compression();
    let data_end = header.file_data_position();
    let description =
        header.description().ok_or_else(|| malformed(file, pos as u64, "the header has no description"))?;
    let streams = parse_streams(file, description)?;
    pos += hlen as usize;
    let end =
        if data_end > pos as i64 && (data_end as u64) <= bytes.len() as u64 { data_end as usize } else { bytes.len() };

    let mut ids: Vec<&u32> = streams.keys().collect();
    ids.sort();
    let Some(&ev_id) = ids.iter().copied().find(|id| streams[id].kind == "EVTS") else {
        return Err(IoError::MissingField {
            file: file.to_path_buf(),
            field: "an event stream (EVTS)".into(),
            present: ids.iter().map(|id| format!("stream {id} ({})", streams[id].kind)).collect(),
        });
    };
    let frame_id = ids.iter().copied().find(|id| streams[id].kind == "FRME").copied();
    let notes: Vec<String> = ids
        .iter()
        .filter(|&&&id| id != ev_id && Some(id) != frame_id)
        .map(|id| format!("stream {id} ({}) not read", streams[id].kind))
        .collect();

    let mut events: Vec<Event> = Vec::new();
    let mut raw_xy: Vec<(i16, i16)> = Vec::new();
    let mut aps = Vec::new();
    let mut packets = 0usize;
    while pos < end {
        if end - pos < 8 {
            return Err(trunc("packet header", pos, 8, end - pos));
        }
        let id = u32::from_le_bytes([bytes[pos], bytes[pos + 1], bytes[pos + 2], bytes[pos + 3]]);
        let len = u32::from_le_bytes([bytes[pos + 4], bytes[pos + 5], bytes[pos + 6], bytes[pos + 7]]) as u64;
        let start = pos + 8;
        if len > (end - start) as u64 {
            return Err(trunc(&format!("packet of stream {id}"), pos, len, end - start));
        }
        let raw = &bytes[start..start + len as usize];
        let packet_at = pos as u64;
        pos = start + len as usize;
        if id != ev_id && Some(id) != frame_id {
            continue;
        }
        let buf = decompress(file, compression, raw, packet_at)?;
        packets += 1;
        if id == ev_id {
            let p = aedat::events_generated::size_prefixed_root_as_event_packet(&buf)
                .map_err(|e| malformed(file, packet_at, format!("event packet: {e}")))?;
            if let Some(el) = p.elements() {
                events.reserve(el.len());
                raw_xy.reserve(el.len());
                for e in el {
                    raw_xy.push((e.x(), e.y()));
                    events.push(Event::new(e.t(), e.x().max(0) as u16, e.y().max(0) as u16, e.on()));
                }
            }
        } else {
            let f = aedat::frame_generated::size_prefixed_root_as_frame(&buf)
                .map_err(|e| malformed(file, packet_at, format!("frame packet: {e}")))?;
            aps.push(f.t());
        }
    }
    tracing::debug!(packets, events = events.len(), frames = aps.len(), "AEDAT4 packets decoded");
    if events.is_empty() {
        return Err(IoError::Empty { file: file.to_path_buf() });
    }
    let info = &streams[&ev_id];
    let (res, origin, reason) = match opts.resolution {
        Some(r) => (r, Origin::Override, format!("given as {}x{}", r.width, r.height)),
        None if info.width > 0 && info.height > 0 => (
            Resolution::new(info.width, info.height),
            Origin::Format,
            format!("sizeX/sizeY of event stream {ev_id} in the file header"),
        ),
        None => {
            return Err(IoError::Ambiguous {
                file: file.to_path_buf(),
                what: "sensor resolution".into(),
                reason: format!("event stream {ev_id} declares no sizeX/sizeY"),
                hint: "give it (option resolution; `--resolution WxH`)".into(),
            });
        }
    };
    let warnings = crate::evt::ignored_overrides(opts, "AEDAT4", "int64 us, 0-based, a polarity flag");
    for (i, (e, &(rx, ry))) in events.iter().zip(&raw_xy).enumerate() {
        if rx < 0 || ry < 0 || !res.contains(e.x, e.y) {
            return Err(IoError::OutOfSensor {
                line: None,
                file: file.to_path_buf(),
                index: i,
                x: i64::from(rx),
                y: i64::from(ry),
                width: res.width,
                height: res.height,
                detail: format!("resolution {reason}; AEDAT4 coordinates are 0-based"),
            });
        }
    }
    drop(raw_xy);
    let comp = match compression {
        Compression::None => "uncompressed",
        Compression::Lz4 => "LZ4",
        Compression::Lz4High => "LZ4 high",
        Compression::Zstd => "zstd",
        Compression::ZstdHigh => "zstd high",
        _ => "unknown compression",
    };
    let layout = match frame_id {
        Some(f) => format!("event stream {ev_id} (EVTS), frame stream {f} (FRME)"),
        None => format!("event stream {ev_id} (EVTS), no frame stream"),
    };
    let mut report = ReadReport::new(InFormat::Aedat4, format!("AEDAT 4.0, {comp} packets"), None, layout);
    let n = events.len();
    report.fields = vec![
        FieldReport { name: "events.t".into(), class: "int64".into(), stored: "int64".into(), count: n },
        FieldReport { name: "events.x".into(), class: "int16".into(), stored: "int16".into(), count: n },
        FieldReport { name: "events.y".into(), class: "int16".into(), stored: "int16".into(), count: n },
        FieldReport { name: "events.on".into(), class: "bool".into(), stored: "bool".into(), count: n },
    ];
    if frame_id.is_some() {
        report.fields.push(FieldReport {
            name: "frames.t".into(),
            class: "int64".into(),
            stored: "int64".into(),
            count: aps.len(),
        });
    }
    report.time_unit = Decision {
        value: TimeUnit::Microseconds,
        origin: Origin::Format,
        reason: "AEDAT4 stores int64 microseconds".into(),
    };
    report.coordinate_base = Decision {
        value: CoordinateBase::Zero,
        origin: Origin::Format,
        reason: "AEDAT4 coordinates are 0-based".into(),
    };
    report.polarity = Decision {
        value: PolarityEncoding::Bool,
        origin: Origin::Format,
        reason: "AEDAT4 stores a boolean `on` flag".into(),
    };
    report.resolution = Decision { value: SensorSize { width: res.width, height: res.height }, origin, reason };
    report.notes = notes;
    report.warnings = warnings;
    check_order(file, &mut events, opts.sort, &mut report)?;
    if let Some(i) = (1..aps.len()).find(|&i| aps[i] < aps[i - 1]) {
        if !opts.sort {
            return Err(IoError::BadValue {
                line: None,
                file: file.to_path_buf(),
                field: "frames.t".into(),
                index: i,
                value: format!("{} us after {} us", aps[i], aps[i - 1]),
                expected: "non-decreasing APS frame timestamps (pass --sort to sort them)".into(),
            });
        }
        aps.sort_unstable();
        report.notes.push(format!("APS timestamps went backwards at frame {i}; sorted"));
    }
    let rec = finish(file, res, events, aps, &mut report)?;
    Ok((rec, report))
}
