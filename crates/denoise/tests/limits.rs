//! What a user of this crate alone gets at the edges of its input: errors, not aborts or
//! wrong answers.

use std::time::Duration;

use evtrack_denoise::Event;
use evtrack_denoise::{
    BackgroundActivityFilter, DbscanParams, DenoiseError, EpsRule, FilterError, HotPixelFilter, HotPixelRule,
    MAX_MIN_PTS, MinPts, ParamError, PixelNeighbours, RefractoryFilter, Resolution, Space, StcfFilter, denoise_window,
};

#[test]
fn a_sensor_too_large_for_per_pixel_maps_is_an_error_before_any_allocation() {
    // 65535 x 65535: the filters' maps and DBSCAN's pixel table took 17-34 GB (an abort, or the
    // machine's memory)
    let huge = Resolution::new(65535, 65535);
    let ms = Duration::from_millis(1);
    let too_large = |e: FilterError| matches!(e, FilterError::SensorTooLarge { width: 65535, height: 65535 });
    assert!(too_large(BackgroundActivityFilter::new(huge, ms, false).unwrap_err()));
    assert!(too_large(StcfFilter::new(huge, ms, 2, false).unwrap_err()));
    assert!(too_large(RefractoryFilter::new(huge, ms).unwrap_err()));
    let rule = HotPixelRule::Calibrate { calibration: ms, max_rate_hz: 100.0 };
    let e = HotPixelFilter::new(huge, rule).unwrap_err();
    assert!(e.to_string().contains("65535x65535") && e.to_string().contains("4096x4096"), "{e}");
    let events = [Event::new(0, 1, 1, true), Event::new(1, 2, 2, true)];
    let e = denoise_window(&events, huge, &DbscanParams::default()).unwrap_err();
    assert!(matches!(e, DenoiseError::SensorTooLarge { width: 65535, .. }), "{e}");
    // the largest accepted sensor works
    let side = 4096;
    assert_eq!(Resolution::new(side, side).pixels(), Resolution::MAX_MAP_PIXELS);
    RefractoryFilter::new(Resolution::new(side, side), ms).unwrap();
}

#[test]
fn minpts_beyond_any_window_is_refused_by_the_check() {
    let p = DbscanParams { min_pts: MinPts::Given(usize::MAX), ..Default::default() };
    assert_eq!(p.check().unwrap_err(), ParamError::MinPtsTooLarge { min_pts: usize::MAX, max: MAX_MIN_PTS });
    let events = [Event::new(0, 1, 1, true)];
    assert!(denoise_window(&events, Resolution::DAVIS346, &p).is_err());
    DbscanParams { min_pts: MinPts::Given(MAX_MIN_PTS), ..Default::default() }.check().unwrap();
}

#[test]
fn times_at_the_ends_of_i64_are_far_apart_in_xyt() {
    // (t - t0 overflowed: a panic in a debug build, two events a whole range apart kept as one
    // cluster in a release build)
    let events = [Event::new(i64::MIN, 5, 5, true), Event::new(i64::MAX, 5, 5, true)];
    let p = DbscanParams {
        eps: EpsRule::Fixed(2.0),
        min_pts: MinPts::Given(2),
        space: Space::EventsXyt { px_per_us: 1.0 },
        ..Default::default()
    };
    // (a span of 1.8e19 eps in t: more than the grid takes, said so)
    let e = denoise_window(&events, Resolution::DAVIS346, &p).unwrap_err();
    assert!(matches!(e, DenoiseError::Dbscan(evtrack_denoise::DbscanError::ExtentTooLarge { dim: 2, .. })), "{e}");
    // far apart but within what the grid takes: two lone events
    let events = [Event::new(-(1 << 40), 5, 5, true), Event::new(1 << 40, 5, 5, true)];
    let r = denoise_window(&events, Resolution::DAVIS346, &p).unwrap();
    assert_eq!(r.keep, [false, false]);
}

#[test]
fn no_neighbours_asked_for_gives_empty_rows() {
    let nb = PixelNeighbours::new(&[[1, 1], [2, 2]], 0);
    assert!(nb.squared_distances(0).is_empty() && nb.squared_distances(1).is_empty());
}

#[test]
fn coordinates_whose_squares_overflow_are_refused() {
    // (1e300 apart with eps 1.2e300: both were called noise, the squared distance being infinite)
    let e = evtrack_denoise::dbscan(&[[0.0, 0.0], [1e300, 0.0]], 1.2e300, 2).unwrap_err();
    assert!(matches!(e, evtrack_denoise::DbscanError::CoordinateTooLarge { index: 1, dim: 0, .. }), "{e}");
    assert!(e.to_string().contains("1e300"), "{e}");
    // within the limit, far apart and within eps: one cluster
    let c = evtrack_denoise::dbscan(&[[0.0, 0.0], [1e99, 0.0]], 1.2e99, 2).unwrap();
    assert_eq!(c.n_clusters, 1);
}
