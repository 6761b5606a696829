//! PNG images: writing grayscale frames ([`FrameImage`]) and RGB8 images
//! atomically, and reading any PNG (for hand-drawn masks) as RGB8.
//!
//! Reading converts every PNG colour type to 8-bit RGB: gray `g` becomes
//! `(g, g, g)`; palette images are expanded; 16-bit samples are reduced to
//! their high byte; bit depths below 8 are scaled to 0..=255. Alpha is not
//! blended: a fully transparent pixel (alpha 0) reads as black `(0, 0, 0)`
//! (background), any other alpha keeps the pixel's colour unchanged, so that a
//! mask painted with a semi-transparent brush keeps its exact colours.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Seek, Write};
use std::path::{Path, PathBuf};

use evtrack_core::FrameImage;
use thiserror::Error;

use crate::Staged;
use crate::labels::STREAM_NAME;

/// An 8-bit RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes, row-major, `r, g, b` per pixel.
    pub pixels: Vec<u8>,
}

impl RgbImage {
    /// The colour at `(x, y)`, or `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        Some([self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]])
    }
}

/// Why an image (PNG or GIF) could not be read or written.
#[derive(Debug, Error)]
pub enum ImageError {
    /// The file could not be opened, read or written (including encoder errors).
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file is not a valid image of the expected format.
    #[error("{}: not a valid {format} image: {message}", file.display())]
    Decode {
        /// The file.
        file: PathBuf,
        /// `PNG` or `GIF`.
        format: &'static str,
        /// What the decoder reported.
        message: String,
    },
    /// The pixel buffer does not match the stated size.
    #[error(
        "{}: pixel buffer holds {len} bytes, expected {expected} for a {width}x{height} image with {channels} channel(s)",
        file.display()
    )]
    BufferSize {
        /// The file.
        file: PathBuf,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Channels per pixel.
        channels: u32,
        /// Bytes given.
        len: usize,
        /// Bytes expected.
        expected: usize,
    },
    /// The image size is not supported (zero, or too large for the format).
    #[error("{}: image size {width}x{height} is not supported ({limit})", file.display())]
    Size {
        /// The file.
        file: PathBuf,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// What is accepted.
        limit: &'static str,
    },
}

impl ImageError {
    /// The same error, naming `path` instead of the stream placeholder.
    pub fn with_file(mut self, path: &Path) -> Self {
        let f = match &mut self {
            ImageError::Io { file, .. }
            | ImageError::Decode { file, .. }
            | ImageError::BufferSize { file, .. }
            | ImageError::Size { file, .. } => file,
        };
        *f = path.to_path_buf();
        self
    }
}

pub(crate) fn check_buffer(width: u32, height: u32, channels: u32, len: usize) -> Result<(), ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::Size {
            file: STREAM_NAME.into(),
            width,
            height,
            limit: "width and height must be >= 1",
        });
    }
    let expected = width as usize * height as usize * channels as usize;
    if len != expected {
        return Err(ImageError::BufferSize { file: STREAM_NAME.into(), width, height, channels, len, expected });
    }
    Ok(())
}

fn encode<W: Write>(w: W, width: u32, height: u32, color: png::ColorType, data: &[u8]) -> io::Result<()> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().map_err(io::Error::other)?;
    writer.write_image_data(data).map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)
}

/// Encodes an RGB8 image as PNG into `w`. Errors name [`STREAM_NAME`].
pub fn encode_rgb_png<W: Write>(w: W, width: u32, height: u32, rgb: &[u8]) -> Result<(), ImageError> {
    check_buffer(width, height, 3, rgb.len())?;
    encode(w, width, height, png::ColorType::Rgb, rgb)
        .map_err(|source| ImageError::Io { file: STREAM_NAME.into(), source })
}

/// Writes an RGB8 image (`width * height * 3` bytes, row-major) as PNG, atomically.
pub fn write_rgb_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), ImageError> {
    commit(path, stage_rgb_png(path, width, height, rgb)?)
}

/// [`write_rgb_png`] up to the rename ([`crate::stage_write`]): a set of frames staged first and
/// committed together ([`crate::commit_all`]) appears only once all of them are written.
pub fn stage_rgb_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<Staged, ImageError> {
    check_buffer(width, height, 3, rgb.len()).map_err(|e| e.with_file(path))?;
    crate::stage_write(path, |w| encode(w, width, height, png::ColorType::Rgb, rgb))
        .map_err(|source| ImageError::Io { file: path.to_path_buf(), source })
}

/// Writes an 8-bit grayscale image (`width * height` bytes) as PNG, atomically.
pub fn write_gray_png_raw(path: &Path, width: u32, height: u32, gray: &[u8]) -> Result<(), ImageError> {
    commit(path, stage_gray_png_raw(path, width, height, gray)?)
}

/// [`write_gray_png_raw`] up to the rename (see [`stage_rgb_png`]).
pub fn stage_gray_png_raw(path: &Path, width: u32, height: u32, gray: &[u8]) -> Result<Staged, ImageError> {
    check_buffer(width, height, 1, gray.len()).map_err(|e| e.with_file(path))?;
    crate::stage_write(path, |w| encode(w, width, height, png::ColorType::Grayscale, gray))
        .map_err(|source| ImageError::Io { file: path.to_path_buf(), source })
}

/// Writes a synthetic frame (core's [`FrameImage`]) as a grayscale PNG, atomically.
pub fn write_gray_png(path: &Path, img: &FrameImage) -> Result<(), ImageError> {
    commit(path, stage_gray_png(path, img)?)
}

/// [`write_gray_png`] up to the rename (see [`stage_rgb_png`]).
pub fn stage_gray_png(path: &Path, img: &FrameImage) -> Result<Staged, ImageError> {
    stage_gray_png_raw(path, img.width as u32, img.height as u32, &img.pixels)
}

fn commit(path: &Path, staged: Staged) -> Result<(), ImageError> {
    staged.commit().map_err(|source| ImageError::Io { file: path.to_path_buf(), source })
}

fn decode_error(e: png::DecodingError) -> ImageError {
    match e {
        png::DecodingError::IoError(source) => ImageError::Io { file: STREAM_NAME.into(), source },
        other => ImageError::Decode { file: STREAM_NAME.into(), format: "PNG", message: other.to_string() },
    }
}

/// The largest image [`decode_png_rgb`] decodes, in pixels (8192 x 8192: masks are sensor-sized).
pub const MAX_DECODED_PIXELS: u64 = 1 << 26;

/// Decodes any PNG from a stream to RGB8 (see the module docs for the
/// conversion). Errors name [`STREAM_NAME`].
pub fn decode_png_rgb<R: BufRead + Seek>(r: R) -> Result<RgbImage, ImageError> {
    let mut dec = png::Decoder::new(r);
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(decode_error)?;
    let (w, h) = (reader.info().width, reader.info().height);
    if u64::from(w) * u64::from(h) > MAX_DECODED_PIXELS {
        // Checked before anything is allocated: a 20-byte header can claim 4 billion squared pixels.
        return Err(ImageError::Size {
            file: STREAM_NAME.into(),
            width: w,
            height: h,
            limit: "at most 67108864 pixels (8192x8192) are decoded",
        });
    }
    let size = reader.output_buffer_size().ok_or_else(|| {
        let info = reader.info();
        ImageError::Size {
            file: STREAM_NAME.into(),
            width: info.width,
            height: info.height,
            limit: "the decoded image must fit in memory",
        }
    })?;
    let mut buf = vec![0u8; size];
    let out = reader.next_frame(&mut buf).map_err(decode_error)?;
    let (width, height) = (out.width, out.height);
    let n = width as usize * height as usize;
    let (color, depth) = (out.color_type, out.bit_depth);
    if depth != png::BitDepth::Eight {
        return Err(ImageError::Decode {
            file: STREAM_NAME.into(),
            format: "PNG",
            message: format!("unexpected decoded bit depth {depth:?} after expansion"),
        });
    }
    let mut pixels = Vec::with_capacity(n * 3);
    let line = out.line_size;
    for row in buf.chunks(line).take(height as usize) {
        match color {
            png::ColorType::Grayscale => {
                for &g in &row[..width as usize] {
                    pixels.extend_from_slice(&[g, g, g]);
                }
            }
            png::ColorType::GrayscaleAlpha => {
                for px in row[..width as usize * 2].chunks_exact(2) {
                    let g = if px[1] == 0 { 0 } else { px[0] };
                    pixels.extend_from_slice(&[g, g, g]);
                }
            }
            png::ColorType::Rgb => pixels.extend_from_slice(&row[..width as usize * 3]),
            png::ColorType::Rgba => {
                for px in row[..width as usize * 4].chunks_exact(4) {
                    if px[3] == 0 {
                        pixels.extend_from_slice(&[0, 0, 0]);
                    } else {
                        pixels.extend_from_slice(&px[..3]);
                    }
                }
            }
            png::ColorType::Indexed => {
                return Err(ImageError::Decode {
                    file: STREAM_NAME.into(),
                    format: "PNG",
                    message: "palette was not expanded (missing PLTE chunk?)".into(),
                });
            }
        }
    }
    Ok(RgbImage { width, height, pixels })
}

/// Reads any PNG file as RGB8 (see the module docs for the conversion).
pub fn read_png_rgb(path: &Path) -> Result<RgbImage, ImageError> {
    let file = File::open(path).map_err(|source| ImageError::Io { file: path.to_path_buf(), source })?;
    decode_png_rgb(BufReader::new(file)).map_err(|e| e.with_file(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn encode_raw(width: u32, height: u32, color: png::ColorType, depth: png::BitDepth, data: &[u8]) -> Vec<u8> {
        encode_raw_with(width, height, color, depth, data, |_| {})
    }

    fn encode_raw_with(
        width: u32,
        height: u32,
        color: png::ColorType,
        depth: png::BitDepth,
        data: &[u8],
        f: impl FnOnce(&mut png::Encoder<'_, &mut Vec<u8>>),
    ) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, width, height);
            enc.set_color(color);
            enc.set_depth(depth);
            f(&mut enc);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(data).unwrap();
        }
        out
    }

    #[test]
    fn a_header_claiming_a_huge_image_is_refused_before_allocating() {
        // a valid 1x1 gray PNG whose IHDR then claims 100000 x 100000 pixels (30 GB as RGB)
        let mut png = encode_raw(1, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[7]);
        png[16..24].copy_from_slice(&[0, 1, 0x86, 0xa0, 0, 1, 0x86, 0xa0]);
        let crc = crc32(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode_png_rgb(Cursor::new(png)).unwrap_err().with_file(Path::new("mask.png"));
        assert!(matches!(e, ImageError::Size { width: 100_000, height: 100_000, .. }), "{e}");
        assert!(e.to_string().starts_with("mask.png: image size 100000x100000"), "{e}");
        // the largest accepted size still decodes (a 8192 x 8192 gray image)
        let big = encode_raw(8192, 8192, png::ColorType::Grayscale, png::BitDepth::Eight, &vec![9; 8192 * 8192]);
        assert_eq!(decode_png_rgb(Cursor::new(big)).unwrap().pixels.len(), 8192 * 8192 * 3);
    }

    /// The CRC-32 of PNG chunks (ISO 3309).
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
            }
        }
        !c
    }

    #[test]
    fn rgb_and_gray_round_trip_through_files() {
        let dir = tempfile::tempdir().unwrap();
        let rgb: Vec<u8> = (0..4 * 3 * 3).map(|i| (i * 7) as u8).collect();
        let p = dir.path().join("c.png");
        write_rgb_png(&p, 4, 3, &rgb).unwrap();
        let back = read_png_rgb(&p).unwrap();
        assert_eq!((back.width, back.height), (4, 3));
        assert_eq!(back.pixels, rgb);
        let frame = FrameImage { width: 3, height: 2, pixels: vec![0, 128, 255, 255, 128, 0] };
        let p = dir.path().join("g.png");
        write_gray_png(&p, &frame).unwrap();
        let back = read_png_rgb(&p).unwrap();
        assert_eq!(back.get(1, 0), Some([128, 128, 128]));
        assert_eq!(back.get(2, 0), Some([255, 255, 255]));
        assert_eq!(back.get(3, 0), None);
    }

    #[test]
    fn converts_every_colour_type() {
        use png::{BitDepth, ColorType};
        let ga = encode_raw(2, 1, ColorType::GrayscaleAlpha, BitDepth::Eight, &[10, 255, 20, 0]);
        assert_eq!(decode_png_rgb(Cursor::new(ga)).unwrap().pixels, vec![10, 10, 10, 0, 0, 0]);
        let rgba = encode_raw(2, 1, ColorType::Rgba, BitDepth::Eight, &[1, 2, 3, 128, 4, 5, 6, 0]);
        assert_eq!(decode_png_rgb(Cursor::new(rgba)).unwrap().pixels, vec![1, 2, 3, 0, 0, 0]);
        let g16 = encode_raw(2, 1, ColorType::Grayscale, BitDepth::Sixteen, &[0x12, 0x34, 0xff, 0x00]);
        assert_eq!(decode_png_rgb(Cursor::new(g16)).unwrap().pixels, vec![0x12, 0x12, 0x12, 0xff, 0xff, 0xff]);
        let rgb16 = encode_raw(1, 1, ColorType::Rgb, BitDepth::Sixteen, &[1, 0, 2, 0, 3, 0]);
        assert_eq!(decode_png_rgb(Cursor::new(rgb16)).unwrap().pixels, vec![1, 2, 3]);
        // 1-bit gray: 0b1010_0000 -> white, black, white, black (rest padding).
        let g1 = encode_raw(4, 1, ColorType::Grayscale, BitDepth::One, &[0b1010_0000]);
        assert_eq!(
            decode_png_rgb(Cursor::new(g1)).unwrap().pixels,
            vec![255, 255, 255, 0, 0, 0, 255, 255, 255, 0, 0, 0]
        );
        let pal = encode_raw_with(3, 1, ColorType::Indexed, BitDepth::Eight, &[2, 0, 1], |e| {
            e.set_palette(vec![255, 0, 0, 0, 255, 0, 0, 0, 255]);
        });
        assert_eq!(decode_png_rgb(Cursor::new(pal)).unwrap().pixels, vec![0, 0, 255, 255, 0, 0, 0, 255, 0]);
        let pal4 = encode_raw_with(3, 1, ColorType::Indexed, BitDepth::Four, &[0x10, 0x20], |e| {
            e.set_palette(vec![9, 9, 9, 1, 2, 3, 4, 5, 6]);
            e.set_trns(vec![255, 255, 0]);
        });
        assert_eq!(decode_png_rgb(Cursor::new(pal4)).unwrap().pixels, vec![1, 2, 3, 9, 9, 9, 0, 0, 0]);
    }

    #[test]
    fn errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.png");
        std::fs::write(&p, b"not a png").unwrap();
        let e = read_png_rgb(&p).unwrap_err();
        assert!(matches!(e, ImageError::Decode { .. }), "{e}");
        assert!(e.to_string().contains("bad.png"), "{e}");
        let e = read_png_rgb(&dir.path().join("missing.png")).unwrap_err();
        assert!(matches!(e, ImageError::Io { .. }) && e.to_string().contains("missing.png"), "{e}");
        let e = write_rgb_png(&dir.path().join("o.png"), 2, 2, &[0; 5]).unwrap_err();
        assert!(matches!(e, ImageError::BufferSize { len: 5, expected: 12, .. }), "{e}");
        assert!(e.to_string().contains("o.png"));
        assert!(!dir.path().join("o.png").exists());
        let e = write_rgb_png(&dir.path().join("z.png"), 0, 2, &[]).unwrap_err();
        assert!(matches!(e, ImageError::Size { .. }), "{e}");
    }
}
