//! Properties of the streaming filters on random inputs.

use std::time::Duration;

use evtrack_core::{Event, Resolution};
use evtrack_denoise::{
    BackgroundActivityFilter, EventFilter, HotPixelFilter, HotPixelRule, RefractoryFilter, StcfFilter,
};
use proptest::prelude::*;

const RES: Resolution = Resolution { width: 24, height: 16 };

fn events() -> impl Strategy<Value = Vec<Event>> {
    prop::collection::vec((0i64..400, 0u16..24, 0u16..16, any::<bool>()), 0..3000).prop_map(|v| {
        let mut t = 0i64;
        v.into_iter()
            .map(|(dt, x, y, p)| {
                t += dt / 50; // many equal timestamps, small steps
                Event::new(t, x, y, p)
            })
            .collect()
    })
}

fn filters(window_us: u64, k: usize) -> Vec<(&'static str, Box<dyn EventFilter>)> {
    let w = Duration::from_micros(window_us);
    vec![
        ("baf", Box::new(BackgroundActivityFilter::new(RES, w, false).unwrap())),
        ("baf-self", Box::new(BackgroundActivityFilter::new(RES, w, true).unwrap())),
        ("stcf", Box::new(StcfFilter::new(RES, w, k, false).unwrap())),
        ("refractory", Box::new(RefractoryFilter::new(RES, w).unwrap())),
        (
            "hotpixel",
            Box::new(
                HotPixelFilter::new(RES, HotPixelRule::Calibrate { calibration: w, max_rate_hz: 20_000.0 }).unwrap(),
            ),
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn output_is_an_ordered_subset_and_matches_the_mask(ev in events(), window in 1u64..2000, k in 1usize..9, split in 0usize..3000) {
        for ((name, mut f), (_, mut g)) in filters(window, k).into_iter().zip(filters(window, k)) {
            let mut out = Vec::new();
            f.filter(&ev, &mut out).unwrap();
            prop_assert!(out.len() <= ev.len(), "{}", name);
            // the mask gives the same decisions, and out is exactly the masked input
            let mut mask = Vec::new();
            let cut = split.min(ev.len());
            g.filter_mask(&ev[..cut], &mut mask).unwrap();
            g.filter_mask(&ev[cut..], &mut mask).unwrap();
            prop_assert_eq!(mask.len(), ev.len());
            let masked: Vec<Event> = ev.iter().zip(&mask).filter(|(_, m)| **m).map(|(e, _)| *e).collect();
            prop_assert_eq!(&out, &masked, "{}: filter and filter_mask (in two batches) disagree", name);
            let c = f.counters();
            prop_assert_eq!(c.events_in, ev.len() as u64);
            prop_assert_eq!(c.events_out, out.len() as u64);
            prop_assert_eq!(g.counters(), c);
            // reset forgets everything: same result again
            f.reset();
            let mut again = Vec::new();
            f.filter(&ev, &mut again).unwrap();
            prop_assert_eq!(&again, &out, "{}: reset", name);
        }
    }

    #[test]
    fn output_appends_to_existing_buffer(ev in events(), window in 1u64..2000) {
        for (name, mut f) in filters(window, 2) {
            let mut out = vec![Event::new(-5, 0, 0, true)];
            f.filter(&ev, &mut out).unwrap();
            prop_assert_eq!(out[0], Event::new(-5, 0, 0, true), "{}", name);
            prop_assert!(out.len() <= ev.len() + 1);
        }
    }

    #[test]
    fn baf_keeps_a_dense_walk_except_its_first_event(steps in prop::collection::vec((0u8..8, 0i64..100), 1..2000)) {
        // a walk to an adjacent pixel at every step, each within the window of the previous one
        let (mut x, mut y, mut t) = (12i32, 8i32, 0i64);
        let mut ev = vec![Event::new(0, 12, 8, true)];
        for (dir, dt) in steps {
            let (dx, dy) = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)][dir as usize];
            x = (x + dx).clamp(0, 23);
            y = (y + dy).clamp(0, 15);
            t += dt;
            ev.push(Event::new(t, x as u16, y as u16, true));
        }
        // steps clamped at the border may stay on the same pixel: count only real moves
        let mut f = BackgroundActivityFilter::new(RES, Duration::from_micros(100), true).unwrap();
        let mut out = Vec::new();
        f.filter(&ev, &mut out).unwrap();
        prop_assert_eq!(out.len(), ev.len() - 1);
    }

    #[test]
    fn refractory_keeps_slow_pixels_and_no_hot_pixels_keeps_all(ev in events(), period in 1u64..50) {
        // thin the input so each pixel fires at most once per period: nothing is removed
        let mut last = vec![i64::MIN; RES.pixels()];
        let slow: Vec<Event> = ev.iter().copied().filter(|e| {
            let i = RES.index(e.x, e.y);
            let ok = last[i] == i64::MIN || e.t - last[i] >= period as i64;
            if ok { last[i] = e.t; }
            ok
        }).collect();
        let mut f = RefractoryFilter::new(RES, Duration::from_micros(period)).unwrap();
        let mut out = Vec::new();
        f.filter(&slow, &mut out).unwrap();
        prop_assert_eq!(&out, &slow);
        let mut h = HotPixelFilter::new(RES, HotPixelRule::Given(Vec::new())).unwrap();
        out.clear();
        h.filter(&ev, &mut out).unwrap();
        prop_assert_eq!(&out, &ev);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The background-activity filter (latest-neighbour kernel) decides exactly as the
    /// correlation filter with support 1 (counting kernel).
    #[test]
    fn baf_equals_stcf_with_support_one(ev in events(), window in 1u64..2000, with_self: bool) {
        let w = Duration::from_micros(window);
        let mut a = BackgroundActivityFilter::new(RES, w, with_self).unwrap();
        let mut b = StcfFilter::new(RES, w, 1, with_self).unwrap();
        let (mut ma, mut mb) = (Vec::new(), Vec::new());
        a.filter_mask(&ev, &mut ma).unwrap();
        b.filter_mask(&ev, &mut mb).unwrap();
        prop_assert_eq!(ma, mb);
    }
}
