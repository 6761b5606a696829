//! The built-in scenes. All are defined at the DAVIS346 resolution (346 x 260)
//! at 25 fps; [`Scene::with_resolution`] scales them.

use crate::scene::{Background, Grating, NoiseParams, ObjectSpec, PathSpec, Scene, SensorParams, ShapeSpec};

fn base(name: &str, objects: Vec<ObjectSpec>) -> Scene {
    Scene {
        name: name.to_string(),
        width: 346,
        height: 260,
        fps: 25.0,
        frames: 190,
        background: Background::default(),
        sensor: SensorParams::default(),
        noise: NoiseParams::default(),
        objects,
    }
}

fn grating(amplitude: f64, period_px: f64, angle_deg: f64) -> Grating {
    Grating { amplitude, period_px, angle_deg, phase_deg: 0.0 }
}

fn hand(width: f64, height: f64, thumb_left: bool) -> ShapeSpec {
    ShapeSpec::Hand { width, height, thumb_left, wiggle_deg: 6.0, wiggle_hz: 1.5 }
}

/// `hands`: two hands waving horizontally in antiphase (period 5 s, amplitude
/// 95 px around the centre) with a slower vertical bob; they cross at 1.25 s,
/// 3.75 s and 6.25 s and overlap for about 15 frames each time. Hand 2 is in
/// front. 190 frames at 25 fps (7.6 s), like DVSMOTION20 hands.
pub(crate) fn hands() -> Scene {
    let palm = vec![grating(0.35, 7.0, 90.0), grating(0.25, 10.0, 20.0)];
    base(
        "hands",
        vec![
            ObjectSpec {
                shape: hand(84.0, 116.0, false),
                intensity: 0.9,
                texture: palm.clone(),
                path: PathSpec::Sine {
                    center: [173.0, 140.0],
                    amplitude: [95.0, 16.0],
                    period_s: [5.0, 2.3],
                    phase_deg: [-90.0, 0.0],
                    drift: [0.0, 0.0],
                },
                rotation_deg: 10.0,
                spin_deg_per_s: 0.0,
            },
            ObjectSpec {
                shape: hand(84.0, 116.0, true),
                intensity: 0.95,
                texture: palm,
                path: PathSpec::Sine {
                    center: [173.0, 124.0],
                    amplitude: [95.0, 14.0],
                    period_s: [5.0, 2.9],
                    phase_deg: [90.0, 60.0],
                    drift: [0.0, 0.0],
                },
                rotation_deg: -10.0,
                spin_deg_per_s: 0.0,
            },
        ],
    )
}

fn car(width: f64, height: f64, intensity: f64, path: PathSpec) -> ObjectSpec {
    ObjectSpec {
        shape: ShapeSpec::Box { width, height },
        intensity,
        texture: vec![grating(0.3, 22.0, 0.0)],
        path,
        rotation_deg: 0.0,
        spin_deg_per_s: 0.0,
    }
}

fn lin(from: [f64; 2], to: [f64; 2], start_s: f64, end_s: f64) -> PathSpec {
    PathSpec::Linear { from, to, start_s, end_s }
}

/// `cars`: a road seen from above, four lanes; cars (boxes with window bands)
/// enter on one side and leave on the other. Car 1 (eastbound) and car 2
/// (westbound, adjacent lane) pass each other at about 2.1 s; car 3 overtakes
/// car 1 in the fast lane at about 2.6 s; car 4 (dark, darker than the road)
/// passes car 2's lane late. Lanes are closer than a car's height, so the
/// hulls overlap while passing. 190 frames at 25 fps.
pub(crate) fn cars() -> Scene {
    let mut s = base(
        "cars",
        vec![
            car(60.0, 26.0, 0.8, lin([-50.0, 112.0], [400.0, 112.0], 0.0, 3.8)),
            car(56.0, 24.0, 0.65, lin([400.0, 134.0], [-50.0, 134.0], 0.4, 3.9)),
            car(54.0, 24.0, 0.9, lin([-50.0, 92.0], [400.0, 92.0], 1.4, 3.6)),
            car(62.0, 26.0, 0.08, lin([400.0, 156.0], [-50.0, 156.0], 3.6, 7.2)),
            car(58.0, 25.0, 0.7, lin([-50.0, 116.0], [400.0, 116.0], 4.2, 7.5)),
        ],
    );
    s.background = Background { intensity: 0.3, texture: 0.15, texture_px: 10.0 };
    // Outdoors in daylight: less background activity than the indoor default.
    s.noise.ba_hz = 0.4;
    s
}

/// `crowd`: five objects (two hands, two ellipses, a box) on crossing paths:
/// two diagonals crossing at the centre at 2 s, a vertical pass that enters at
/// the top and leaves at the bottom, a circling ellipse and a wandering box;
/// several crossings and occlusions. 190 frames at 25 fps.
pub(crate) fn crowd() -> Scene {
    base(
        "crowd",
        vec![
            ObjectSpec {
                shape: hand(56.0, 78.0, false),
                intensity: 0.75,
                texture: vec![grating(0.1, 8.0, 90.0)],
                path: PathSpec::Waypoints {
                    points: vec![[0.0, 50.0, 60.0], [2.0, 173.0, 130.0], [4.0, 300.0, 200.0], [7.6, 60.0, 190.0]],
                },
                rotation_deg: 0.0,
                spin_deg_per_s: 0.0,
            },
            ObjectSpec {
                shape: hand(56.0, 78.0, true),
                intensity: 0.7,
                texture: vec![grating(0.1, 8.0, 90.0)],
                path: PathSpec::Waypoints {
                    points: vec![[0.0, 296.0, 60.0], [2.0, 173.0, 130.0], [4.0, 46.0, 200.0], [7.6, 290.0, 80.0]],
                },
                rotation_deg: 0.0,
                spin_deg_per_s: 0.0,
            },
            ObjectSpec {
                shape: ShapeSpec::Ellipse { width: 44.0, height: 30.0 },
                intensity: 0.9,
                texture: vec![grating(0.25, 12.0, 45.0)],
                path: PathSpec::Linear { from: [200.0, -40.0], to: [140.0, 300.0], start_s: 1.0, end_s: 5.0 },
                rotation_deg: 30.0,
                spin_deg_per_s: 20.0,
            },
            ObjectSpec {
                shape: ShapeSpec::Ellipse { width: 36.0, height: 36.0 },
                intensity: 0.06,
                texture: vec![],
                path: PathSpec::Sine {
                    center: [173.0, 130.0],
                    amplitude: [110.0, 80.0],
                    period_s: [3.8, 3.8],
                    phase_deg: [0.0, 90.0],
                    drift: [0.0, 0.0],
                },
                rotation_deg: 0.0,
                spin_deg_per_s: 0.0,
            },
            ObjectSpec {
                shape: ShapeSpec::Box { width: 40.0, height: 28.0 },
                intensity: 0.6,
                texture: vec![grating(0.3, 16.0, 0.0)],
                path: PathSpec::Waypoints {
                    points: vec![[0.0, 173.0, 230.0], [2.5, 250.0, 150.0], [5.0, 110.0, 90.0], [7.6, 240.0, 40.0]],
                },
                rotation_deg: 0.0,
                spin_deg_per_s: -15.0,
            },
        ],
    )
}

/// `empty`: no objects, only sensor noise (for noise-rate checks).
pub(crate) fn empty() -> Scene {
    base("empty", vec![])
}
