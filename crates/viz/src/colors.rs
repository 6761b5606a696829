//! Named colours and the object-id palette.
//!
//! Every colour here has channels in {0, 51, 102, 153, 204, 255} or is a gray
//! multiple of 8, so it is reproduced exactly by evtrack-io's fixed GIF palette.

use crate::Rgb;

/// Black.
pub const BLACK: Rgb = [0, 0, 0];
/// White.
pub const WHITE: Rgb = [255, 255, 255];
/// The synthetic frame's mid-gray (core's `GRAY`, 128).
pub const GRAY: Rgb = [128, 128, 128];
/// Light gray (grid lines).
pub const LIGHT_GRAY: Rgb = [216, 216, 216];
/// Dark gray (axes text).
pub const DARK_GRAY: Rgb = [64, 64, 64];
/// Red (hulls in the paper's figures).
pub const RED: Rgb = [255, 0, 0];
/// The colour of label 0 (noise / background) in label images.
pub const NOISE: Rgb = [128, 128, 128];

/// Colours of object ids 1, 2, ...: distinct, saturated, none of them red,
/// white, black or gray. Entry `i - 1` is the colour of id `i`.
pub const ID_PALETTE: [Rgb; 24] = [
    [0, 102, 255],   // 1 blue
    [255, 153, 0],   // 2 orange
    [0, 204, 0],     // 3 green
    [204, 0, 204],   // 4 magenta
    [0, 204, 204],   // 5 cyan
    [255, 255, 0],   // 6 yellow
    [153, 102, 51],  // 7 brown
    [102, 0, 204],   // 8 purple
    [153, 204, 0],   // 9 lime
    [255, 102, 153], // 10 pink
    [0, 102, 102],   // 11 teal
    [102, 153, 255], // 12 sky
    [204, 153, 102], // 13 tan
    [0, 51, 153],    // 14 navy
    [102, 102, 0],   // 15 olive
    [255, 204, 153], // 16 peach
    [153, 0, 51],    // 17 maroon
    [51, 255, 153],  // 18 mint
    [204, 102, 255], // 19 lavender
    [255, 102, 0],   // 20 vermilion
    [0, 153, 51],    // 21 dark green
    [153, 153, 255], // 22 periwinkle
    [204, 204, 51],  // 23 mustard
    [51, 153, 204],  // 24 steel blue
];

/// The colour of object id `id`: [`NOISE`] gray for 0, `ID_PALETTE[id - 1]`
/// for `1..=24`, and for larger ids the palette again (id 25 looks like id 1):
/// only the first 24 ids are guaranteed distinct.
pub fn id_color(id: u32) -> Rgb {
    if id == 0 { NOISE } else { ID_PALETTE[((id - 1) % ID_PALETTE.len() as u32) as usize] }
}

/// The id whose palette colour is exactly `c` (`1..=24`), if any.
pub fn palette_id(c: Rgb) -> Option<u32> {
    ID_PALETTE.iter().position(|p| *p == c).map(|i| i as u32 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_is_distinct_and_avoids_reserved_colours() {
        for (i, a) in ID_PALETTE.iter().enumerate() {
            assert!(a[0] != a[1] || a[1] != a[2], "{a:?} is gray");
            assert_ne!(*a, RED);
            for b in &ID_PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
            assert!(a.iter().all(|v| v % 51 == 0), "{a:?} not in the GIF cube");
            assert_eq!(palette_id(*a), Some(i as u32 + 1));
        }
        assert_eq!(id_color(0), NOISE);
        assert_eq!(id_color(25), id_color(1));
        assert_eq!(palette_id(RED), None);
    }
}
