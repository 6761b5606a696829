//! The k-distance curves and knees against scikit-learn + Python kneed
//! (fixtures/denoise/kneed_curves.json, written by fixtures/denoise/gen_kneed.py): the mean and
//! k-th curves, and the reference code's curve as written (`CurveKind::ColumnMeans`).

use evtrack_denoise::{CurveKind, k_distance_curve, k_distance_curve_pixels, kneedle_convex_increasing};
use serde_json::Value;

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/denoise/kneed_curves.json");
    let text = std::fs::read_to_string(path).expect("the committed fixture fixtures/denoise/kneed_curves.json");
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn curves_match_sklearn_and_knees_match_kneed() {
    let fx = fixture();
    let k = fx["k"].as_u64().unwrap() as usize;
    let windows = fx["windows"].as_array().unwrap();
    assert!(windows.len() >= 8);
    let mut knees = 0;
    for w in windows {
        let seed = w["seed"].as_u64().unwrap();
        let flat: Vec<u16> = w["pixels"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u16).collect();
        let px: Vec<[u16; 2]> = flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        let pts: Vec<[f64; 2]> = px.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        for (name, kind) in
            [("mean", CurveKind::MeanOfK), ("kth", CurveKind::KthNeighbour), ("columns", CurveKind::ColumnMeans)]
        {
            let want = floats(&w[name]["curve"]);
            let got = k_distance_curve_pixels(&px, k, kind);
            assert_eq!(got, want, "window {seed} {name}: pixel curve differs from sklearn's");
            assert_eq!(k_distance_curve(&pts, k, kind), want, "window {seed} {name}: point curve differs");
            let knee = kneedle_convex_increasing(&want, 1.0, 7);
            match &w[name]["knee"] {
                Value::Null => assert_eq!(knee, None, "window {seed} {name}: kneed found no knee"),
                v => {
                    let knee = knee.unwrap_or_else(|| panic!("window {seed} {name}: kneed found a knee, we none"));
                    assert_eq!(knee.index as u64, v["index"].as_u64().unwrap(), "window {seed} {name}: knee index");
                    assert_eq!(knee.value, v["value"].as_f64().unwrap(), "window {seed} {name}: knee value");
                    knees += 1;
                }
            }
        }
    }
    assert!(knees >= 10, "the fixture should exercise real knees, found {knees}");
}
