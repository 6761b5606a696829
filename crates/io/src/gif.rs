//! Animated GIF output from RGB8 frames, with a fixed global palette.
//!
//! The palette ([`gif_palette`]) has 256 entries: the 216 colours of the
//! 6x6x6 "web" cube (every channel one of 0, 51, 102, 153, 204, 255), then the
//! 31 grays 8, 16, ..., 248 (so the synthetic frame's mid-gray 128 is exact),
//! then 9 unused black entries. Colours in the palette (all of evtrack-viz's
//! colours are chosen from it) are kept exactly; any other colour is mapped to
//! its nearest palette entry (squared RGB distance, computed on a 32x32x32
//! grid). No dithering, so label colours stay flat. The animation loops forever.
//!
//! The encoded animation is kept in memory and written atomically by
//! [`GifWriter::finish`].

use std::fs::File;
use std::io::{self, BufReader};
use std::path::{Path, PathBuf};

use crate::labels::STREAM_NAME;
use crate::png::{ImageError, RgbImage, check_buffer};

/// The 6 levels of each channel in the colour cube part of the palette.
pub const CUBE_LEVELS: [u8; 6] = [0, 51, 102, 153, 204, 255];

/// The fixed 256-colour palette (see the module docs).
pub fn gif_palette() -> [[u8; 3]; 256] {
    let mut pal = [[0u8; 3]; 256];
    let mut i = 0;
    for r in CUBE_LEVELS {
        for g in CUBE_LEVELS {
            for b in CUBE_LEVELS {
                pal[i] = [r, g, b];
                i += 1;
            }
        }
    }
    for k in 1..=31u8 {
        pal[i] = [k * 8; 3];
        i += 1;
    }
    pal
}

/// Maps RGB colours to palette indices.
struct Quantizer {
    lut: Vec<u8>,
}

impl Quantizer {
    fn new() -> Self {
        let pal = gif_palette();
        let mut lut = vec![0u8; 32 * 32 * 32];
        for (cell, slot) in lut.iter_mut().enumerate() {
            let c = [(cell >> 10) & 31, (cell >> 5) & 31, cell & 31].map(|v| (v * 8 + 4) as i32);
            let mut best = (i32::MAX, 0usize);
            for (k, p) in pal.iter().enumerate().take(216 + 31) {
                let d: i32 = (0..3).map(|j| (p[j] as i32 - c[j]).pow(2)).sum();
                if d < best.0 {
                    best = (d, k);
                }
            }
            *slot = best.1 as u8;
        }
        Self { lut }
    }

    #[inline]
    fn index(&self, [r, g, b]: [u8; 3]) -> u8 {
        if r % 51 == 0 && g % 51 == 0 && b % 51 == 0 {
            return (r / 51) * 36 + (g / 51) * 6 + b / 51;
        }
        if r == g && g == b && r % 8 == 0 && r != 0 {
            return 216 + r / 8 - 1;
        }
        self.lut[((r as usize >> 3) << 10) | ((g as usize >> 3) << 5) | (b as usize >> 3)]
    }
}

fn encode_error(e: gif::EncodingError) -> ImageError {
    let source = match e {
        gif::EncodingError::Io(e) => e,
        other => io::Error::other(other),
    };
    ImageError::Io { file: STREAM_NAME.into(), source }
}

/// Builds an animated GIF frame by frame, then writes it atomically.
pub struct GifWriter {
    path: PathBuf,
    width: u16,
    height: u16,
    delay_cs: u16,
    frames: usize,
    quantizer: Quantizer,
    encoder: gif::Encoder<Vec<u8>>,
}

impl std::fmt::Debug for GifWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("path", &self.path)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("delay_cs", &self.delay_cs)
            .field("frames", &self.frames)
            .finish()
    }
}

impl GifWriter {
    /// Starts an animation of `width x height` frames (each at most 65535),
    /// each shown for `delay_cs` hundredths of a second, to be written to `path`.
    pub fn new(path: &Path, width: u32, height: u32, delay_cs: u16) -> Result<Self, ImageError> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            return Err(ImageError::Size {
                file: path.to_path_buf(),
                width,
                height,
                limit: "GIF frames are at most 65535x65535",
            });
        };
        if w == 0 || h == 0 {
            return Err(ImageError::Size {
                file: path.to_path_buf(),
                width,
                height,
                limit: "width and height must be >= 1",
            });
        }
        let flat: Vec<u8> = gif_palette().iter().flatten().copied().collect();
        let mut encoder = gif::Encoder::new(Vec::new(), w, h, &flat).map_err(|e| encode_error(e).with_file(path))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| encode_error(e).with_file(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            width: w,
            height: h,
            delay_cs,
            frames: 0,
            quantizer: Quantizer::new(),
            encoder,
        })
    }

    /// Appends one RGB8 frame (`width * height * 3` bytes, row-major).
    pub fn add_frame(&mut self, rgb: &[u8]) -> Result<(), ImageError> {
        check_buffer(self.width as u32, self.height as u32, 3, rgb.len()).map_err(|e| e.with_file(&self.path))?;
        let idx: Vec<u8> = rgb.chunks_exact(3).map(|p| self.quantizer.index([p[0], p[1], p[2]])).collect();
        let mut frame = gif::Frame::from_indexed_pixels(self.width, self.height, idx, None);
        frame.delay = self.delay_cs;
        self.encoder.write_frame(&frame).map_err(|e| encode_error(e).with_file(&self.path))?;
        self.frames += 1;
        Ok(())
    }

    /// Number of frames added so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Finishes the animation and writes the file atomically.
    pub fn finish(self) -> Result<(), ImageError> {
        let path = self.path.clone();
        self.finish_staged()?.commit().map_err(|source| ImageError::Io { file: path, source })
    }

    /// [`GifWriter::finish`] up to the rename ([`crate::stage_write`]), to commit the animation
    /// together with other files ([`crate::commit_all`]).
    pub fn finish_staged(self) -> Result<crate::Staged, ImageError> {
        let path = self.path;
        let bytes = self.encoder.into_inner().map_err(|e| encode_error(e).with_file(&path))?;
        crate::stage_write(&path, |w| io::Write::write_all(w, &bytes))
            .map_err(|source| ImageError::Io { file: path.clone(), source })
    }
}

/// Writes an animated GIF of RGB8 frames (each `width * height * 3` bytes).
pub fn write_gif<'a>(
    path: &Path,
    width: u32,
    height: u32,
    frames: impl IntoIterator<Item = &'a [u8]>,
    delay_cs: u16,
) -> Result<(), ImageError> {
    let mut w = GifWriter::new(path, width, height, delay_cs)?;
    for f in frames {
        w.add_frame(f)?;
    }
    w.finish()
}

/// One decoded GIF frame: the full screen after the frame was drawn, and its delay.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GifFrame {
    /// The composed RGB8 screen.
    pub image: RgbImage,
    /// Delay in hundredths of a second.
    pub delay_cs: u16,
}

/// Reads every frame of a GIF file as full-screen RGB8 images (frames are
/// composed onto the screen at their offsets; transparent pixels keep what
/// was there). Used by tests and tools to check written animations.
pub fn read_gif(path: &Path) -> Result<Vec<GifFrame>, ImageError> {
    let file = File::open(path).map_err(|source| ImageError::Io { file: path.to_path_buf(), source })?;
    let bad = |e: gif::DecodingError| match e {
        gif::DecodingError::Io(source) => ImageError::Io { file: path.to_path_buf(), source },
        other => ImageError::Decode { file: path.to_path_buf(), format: "GIF", message: other.to_string() },
    };
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(BufReader::new(file)).map_err(bad)?;
    let (sw, sh) = (dec.width() as usize, dec.height() as usize);
    if (sw as u64) * (sh as u64) > crate::png::MAX_DECODED_PIXELS {
        // checked before allocating: a 13-byte header can claim a 65535 x 65535 screen (12.9 GB)
        return Err(ImageError::Size {
            file: path.to_path_buf(),
            width: sw as u32,
            height: sh as u32,
            limit: "at most 67108864 pixels (8192x8192) are decoded",
        });
    }
    let mut screen = vec![0u8; sw * sh * 3];
    let mut out = Vec::new();
    while let Some(f) = dec.read_next_frame().map_err(bad)? {
        let (fw, fh, left, top) = (f.width as usize, f.height as usize, f.left as usize, f.top as usize);
        for y in 0..fh {
            for x in 0..fw {
                let (sx, sy) = (left + x, top + y);
                let s = &f.buffer[(y * fw + x) * 4..(y * fw + x) * 4 + 4];
                if sx < sw && sy < sh && s[3] != 0 {
                    let d = (sy * sw + sx) * 3;
                    screen[d..d + 3].copy_from_slice(&s[..3]);
                }
            }
        }
        out.push(GifFrame {
            image: RgbImage { width: sw as u32, height: sh as u32, pixels: screen.clone() },
            delay_cs: f.delay,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_colours_are_exact_and_others_nearest() {
        let q = Quantizer::new();
        let pal = gif_palette();
        for (i, c) in pal.iter().enumerate().take(247) {
            assert_eq!(q.index(*c) as usize, i, "{c:?}");
        }
        assert_eq!(pal[q.index([128, 128, 128]) as usize], [128, 128, 128]);
        assert_eq!(pal[q.index([250, 2, 3]) as usize], [255, 0, 0]);
        assert_eq!(pal[q.index([130, 127, 129]) as usize], [128, 128, 128]);
    }

    #[test]
    fn round_trip_frames_and_delay() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.gif");
        let (w, h) = (5u32, 4u32);
        let f0: Vec<u8> = (0..w * h).flat_map(|i| if i % 2 == 0 { [255, 0, 0] } else { [128, 128, 128] }).collect();
        let f1: Vec<u8> = (0..w * h).flat_map(|i| if i < 7 { [0, 51, 255] } else { [255, 255, 255] }).collect();
        write_gif(&p, w, h, [f0.as_slice(), f1.as_slice()], 7).unwrap();
        let frames = read_gif(&p).unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].image.pixels, f0);
        assert_eq!(frames[1].image.pixels, f1);
        assert_eq!(frames[1].delay_cs, 7);
        assert_eq!((frames[0].image.width, frames[0].image.height), (w, h));
    }

    #[test]
    fn a_huge_screen_is_refused_before_allocating() {
        // a small GIF whose header then claims a 65535 x 65535 screen
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("huge.gif");
        write_gif(&p, 2, 2, [[0u8; 12].as_slice()], 5).unwrap();
        let mut b = std::fs::read(&p).unwrap();
        b[6..10].copy_from_slice(&[0xff; 4]);
        std::fs::write(&p, &b).unwrap();
        let e = read_gif(&p).unwrap_err();
        assert!(
            matches!(e, ImageError::Size { width: 65535, height: 65535, .. }) && e.to_string().contains("huge.gif"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.gif");
        let mut g = GifWriter::new(&p, 2, 2, 5).unwrap();
        let e = g.add_frame(&[0; 3]).unwrap_err();
        assert!(matches!(e, ImageError::BufferSize { .. }) && e.to_string().contains("x.gif"), "{e}");
        let e = GifWriter::new(&p, 70000, 2, 5).unwrap_err();
        assert!(matches!(e, ImageError::Size { .. }), "{e}");
        std::fs::write(&p, b"GIF89a garbage").unwrap();
        let e = read_gif(&p).unwrap_err();
        assert!(e.to_string().contains("x.gif"), "{e}");
    }
}
