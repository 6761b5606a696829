//! Events, sensor resolution and recordings.

use thiserror::Error;

/// One DVS event: time in integer microseconds, pixel column `x`, pixel row `y`
/// (both 0-based, origin at the top-left of the sensor), polarity
/// (`true` = ON / brightness increase).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Event {
    /// Timestamp in microseconds.
    pub t: i64,
    /// Column, `0 <= x < width`.
    pub x: u16,
    /// Row, `0 <= y < height`.
    pub y: u16,
    /// Polarity: `true` for ON (positive), `false` for OFF (negative).
    pub p: bool,
}

impl Event {
    /// Builds an event.
    #[inline]
    pub const fn new(t: i64, x: u16, y: u16, p: bool) -> Self {
        Self { t, x, y, p }
    }
}

/// Sensor resolution in pixels. Always explicit: never inferred from the data
/// by the algorithms (readers may infer it, and then say so).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Resolution {
    /// Number of columns.
    pub width: u16,
    /// Number of rows.
    pub height: u16,
}

impl Resolution {
    /// The DAVIS346 sensor: 346 x 260.
    pub const DAVIS346: Resolution = Resolution { width: 346, height: 260 };

    /// The most pixels (4096 x 4096) of a sensor for which per-pixel maps are kept (the streaming
    /// filters', DBSCAN's per-window table, the CLI's): far above the event cameras in use (about
    /// one megapixel), so that a corrupt or mistyped size (65535 x 65535) is an error instead of a
    /// 16 GB allocation that aborts.
    pub const MAX_MAP_PIXELS: usize = 1 << 24;

    /// Builds a resolution.
    pub const fn new(width: u16, height: u16) -> Self {
        Self { width, height }
    }

    /// Number of pixels.
    #[inline]
    pub const fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether `(x, y)` lies on the sensor.
    #[inline]
    pub const fn contains(&self, x: u16, y: u16) -> bool {
        x < self.width && y < self.height
    }

    /// Row-major pixel index of `(x, y)`.
    #[inline]
    pub const fn index(&self, x: u16, y: u16) -> usize {
        y as usize * self.width as usize + x as usize
    }
}

/// Why a set of events is not a valid [`Recording`].
#[derive(Debug, Error, PartialEq, Eq)]
pub enum EventError {
    /// An event lies outside the sensor.
    #[error("event {index} at (x={x}, y={y}) lies outside the {width}x{height} sensor")]
    OutOfSensor {
        /// Index of the event.
        index: usize,
        /// Its column.
        x: u16,
        /// Its row.
        y: u16,
        /// Sensor width.
        width: u16,
        /// Sensor height.
        height: u16,
    },
    /// Timestamps go backwards.
    #[error("timestamps go backwards at event {index}: {prev_us} us then {t_us} us (sort the events first)")]
    Unsorted {
        /// Index of the first event earlier than its predecessor.
        index: usize,
        /// Timestamp of the predecessor.
        prev_us: i64,
        /// Timestamp of the event.
        t_us: i64,
    },
    /// APS frame timestamps go backwards.
    #[error("APS timestamps go backwards at frame {index}: {prev_us} us then {t_us} us")]
    ApsUnsorted {
        /// Index of the frame timestamp.
        index: usize,
        /// Previous timestamp.
        prev_us: i64,
        /// This timestamp.
        t_us: i64,
    },
    /// Zero-sized sensor.
    #[error("sensor resolution {width}x{height} has no pixels")]
    EmptySensor {
        /// Width.
        width: u16,
        /// Height.
        height: u16,
    },
}

/// A validated recording: events sorted by time (ties keep file order), all on
/// the sensor, plus the APS frame timestamps (sorted; may be empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recording {
    resolution: Resolution,
    events: Vec<Event>,
    aps_t: Vec<i64>,
}

impl Recording {
    /// Validates and builds a recording. Fails on events outside the sensor,
    /// timestamps going backwards, or APS timestamps going backwards.
    pub fn new(resolution: Resolution, events: Vec<Event>, aps_t: Vec<i64>) -> Result<Self, EventError> {
        if resolution.pixels() == 0 {
            return Err(EventError::EmptySensor { width: resolution.width, height: resolution.height });
        }
        let mut prev = i64::MIN;
        for (index, e) in events.iter().enumerate() {
            if !resolution.contains(e.x, e.y) {
                return Err(EventError::OutOfSensor {
                    index,
                    x: e.x,
                    y: e.y,
                    width: resolution.width,
                    height: resolution.height,
                });
            }
            if e.t < prev {
                return Err(EventError::Unsorted { index, prev_us: prev, t_us: e.t });
            }
            prev = e.t;
        }
        for (index, w) in aps_t.windows(2).enumerate() {
            if w[1] < w[0] {
                return Err(EventError::ApsUnsorted { index: index + 1, prev_us: w[0], t_us: w[1] });
            }
        }
        Ok(Self { resolution, events, aps_t })
    }

    /// Sensor resolution.
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }

    /// Events, sorted by time.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// APS frame timestamps in microseconds, sorted.
    pub fn aps_timestamps(&self) -> &[i64] {
        &self.aps_t
    }

    /// Time of the first and last event, if any.
    pub fn time_range(&self) -> Option<(i64, i64)> {
        Some((self.events.first()?.t, self.events.last()?.t))
    }

    /// Takes the parts back.
    pub fn into_parts(self) -> (Resolution, Vec<Event>, Vec<i64>) {
        (self.resolution, self.events, self.aps_t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_out_of_sensor_and_unsorted() {
        let r = Resolution::new(4, 3);
        let err = Recording::new(r, vec![Event::new(0, 4, 0, true)], vec![]).unwrap_err();
        assert!(matches!(err, EventError::OutOfSensor { index: 0, x: 4, .. }));
        let err = Recording::new(r, vec![Event::new(5, 0, 0, true), Event::new(4, 0, 0, true)], vec![]).unwrap_err();
        assert_eq!(err, EventError::Unsorted { index: 1, prev_us: 5, t_us: 4 });
        let err = Recording::new(r, vec![], vec![3, 2]).unwrap_err();
        assert!(matches!(err, EventError::ApsUnsorted { index: 1, .. }));
        assert!(Recording::new(Resolution::new(0, 3), vec![], vec![]).is_err());
        let ok = Recording::new(r, vec![Event::new(1, 3, 2, false)], vec![]).unwrap();
        assert_eq!(ok.time_range(), Some((1, 1)));
    }
}
