//! Shared types of evtrack: events, sensor resolution, recordings, windows
//! ("synthetic frames"), the synthetic frame image, per-event label rows,
//! per-window object states, an optimal assignment solver, and for messages the rounding of
//! computed numbers ([`Rounded`]) and the one-line text of an error with its causes
//! ([`error_text`]).
//!
//! Architecture invariant: this crate does no IO and depends on nothing heavy,
//! so that `evtrack-denoise` can be used alone on top of it.
//!
//! ```
//! use evtrack_core::{Event, Resolution, Recording, WindowRule, windows};
//! let events = vec![Event::new(0, 1, 1, true), Event::new(10, 2, 2, false), Event::new(25, 3, 3, true)];
//! let rec = Recording::new(Resolution::new(4, 4), events, vec![12]).unwrap();
//! let w = windows(&rec, &WindowRule::Aps { keep_tail: true }).unwrap();
//! assert_eq!(w.len(), 2);
//! assert_eq!(w[0].range, 0..2);
//! assert_eq!(w[1].range, 2..3);
//! ```

mod assign;
mod error_text;
mod event;
mod frame;
mod objects;
mod rounded;
mod window;

pub use assign::{AssignError, hungarian};
pub use error_text::error_text;
pub use event::{Event, EventError, Recording, Resolution};
pub use frame::{FrameImage, GRAY, render_frame};
pub use objects::{LabelRow, ObjectState, TrackMode};
pub use rounded::Rounded;
pub use window::{Window, WindowError, WindowRule, windows};
