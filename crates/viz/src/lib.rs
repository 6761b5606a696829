//! Pure raster drawing for evtrack: an RGB8 [`Canvas`] with pixels, lines,
//! polygons (outlined and filled), circles, arrows and text in an embedded
//! 5x7 font; a distinct colour per object id ([`id_color`]); nearest-neighbour
//! upscaling; and the charts of the paper's figures ([`LinePlot`],
//! [`ScatterPlot`], [`BarChart`]).
//!
//! Architecture invariant: no IO. Images are returned as RGB8 buffers; the
//! CLI writes them with evtrack-io (PNG, GIF).
//!
//! ```
//! use evtrack_viz::{Canvas, colors, id_color};
//! let mut c = Canvas::new(40, 20, colors::BLACK);
//! c.fill_polygon(&[[2.0, 2.0], [12.0, 2.0], [12.0, 12.0], [2.0, 12.0]], id_color(1));
//! c.text(14, 2, "id 1", colors::WHITE, 1);
//! assert_eq!(c.get(2, 2), Some(id_color(1)));
//! assert_eq!(c.get(12, 12), Some(colors::BLACK)); // right/bottom edges are outside
//! ```

mod canvas;
pub mod charts;
pub mod colors;
pub mod font;
mod geom;

pub use canvas::{Canvas, Rgb};

/// Velocity arrows show an object's displacement over this many seconds: `evtrack render`'s
/// default (`--arrow-seconds`) and the repro's figures.
pub const DEFAULT_ARROW_SECONDS: f64 = 0.25;
pub use charts::{BarChart, LinePlot, Marker, PlotArea, ScatterPlot, ScatterPoint, Series};
pub use colors::{ID_PALETTE, id_color, palette_id};
pub use geom::point_in_polygon;
