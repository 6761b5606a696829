//! The synthetic frame image of a window (paper, Fig. 1/2).

use crate::{Event, Resolution};

/// Mid-gray value of pixels without events.
pub const GRAY: u8 = 128;

/// An 8-bit grayscale image, row-major, sensor-sized.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameImage {
    /// Width in pixels.
    pub width: u16,
    /// Height in pixels.
    pub height: u16,
    /// `width * height` bytes, row-major.
    pub pixels: Vec<u8>,
}

/// Renders a window's events: pixels whose last event in the window was ON are
/// white (255), OFF black (0), pixels without events mid-gray ([`GRAY`]).
/// Events outside `res` are ignored.
pub fn render_frame(events: &[Event], res: Resolution) -> FrameImage {
    let mut pixels = vec![GRAY; res.pixels()];
    for e in events {
        if res.contains(e.x, e.y) {
            pixels[res.index(e.x, e.y)] = if e.p { 255 } else { 0 };
        }
    }
    FrameImage { width: res.width, height: res.height, pixels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_black_gray() {
        let img = render_frame(&[Event::new(0, 0, 0, true), Event::new(1, 1, 0, false)], Resolution::new(3, 1));
        assert_eq!(img.pixels, vec![255, 0, GRAY]);
    }
}
