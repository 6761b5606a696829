//! Per-event label rows and per-window object states, shared by the simulator
//! (ground truth), the tracker (predictions) and the evaluator.

/// One row of a label file (`t_us,x,y,p,frame,label`): an event, the window it
/// belongs to and its object id (0 = noise / background / removed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LabelRow {
    /// Timestamp in microseconds.
    pub t_us: i64,
    /// Column.
    pub x: u16,
    /// Row.
    pub y: u16,
    /// Polarity (`true` = ON).
    pub p: bool,
    /// Window index.
    pub frame: u32,
    /// Object id, 0 for noise or background.
    pub label: u32,
}

/// How an object's state in a window was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrackMode {
    /// From clustering the window's points.
    Clustering,
    /// Predicted from velocity while the object overlaps another.
    Tracking,
    /// Ground truth from the simulator.
    Truth,
}

impl TrackMode {
    /// The lowercase name used in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            TrackMode::Clustering => "clustering",
            TrackMode::Tracking => "tracking",
            TrackMode::Truth => "truth",
        }
    }

    /// Parses the lowercase name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "clustering" => Some(TrackMode::Clustering),
            "tracking" => Some(TrackMode::Tracking),
            "truth" => Some(TrackMode::Truth),
            _ => None,
        }
    }
}

/// An object's state in one window: one row of a tracks file.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectState {
    /// Window index.
    pub window: u32,
    /// Persistent object id (>= 1).
    pub id: u32,
    /// How the state was obtained.
    pub mode: TrackMode,
    /// Centroid `(x, y)` in pixels.
    pub centroid: [f64; 2],
    /// Velocity `(vx, vy)` in pixels per second.
    pub velocity: [f64; 2],
    /// Bounding polygon (convex hull), counter-clockwise, not closed; may hold
    /// fewer than three vertices for degenerate objects.
    pub hull: Vec<[f64; 2]>,
}
