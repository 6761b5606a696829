//! Kneedle, as Python's `kneed.KneeLocator` (version 0.9) computes it with
//! `x = range(n)`, `S`, `curve = "convex"`, `direction = "increasing"`,
//! `interp_method = "polynomial"` (numpy `polyfit`, degree 7 by default) and `online = False`.
//!
//! Steps, in kneed's order:
//! 1. smooth: `Ds_y = polyval(polyfit(x, y, degree), x)` — a least-squares polynomial fit. Here it
//!    is fitted in the Legendre basis on `[-1, 1]` (well conditioned; the fitted values are the same
//!    least-squares projection numpy computes, to rounding);
//! 2. normalise `x` and `Ds_y` to `[0, 1]`: `(a - min) / (max - min)`;
//! 3. convex + increasing: `y_n <- flip(max(y_n) - y_n)`, `x_n <- flip(1 - x_n)`; difference curve
//!    `d = y_n - x_n`;
//! 4. local maxima of `d`: `d[i] >= d[i-1] and d[i] >= d[i+1]` with the ends clipped (scipy
//!    `argrelextrema(d, greater_equal)`), minima likewise with `<=`;
//! 5. thresholds `T = d[max] - S * |mean(diff(x_n))|` (numpy's pairwise summation for the mean);
//! 6. walk `i` from the first maximum; at a maximum take its threshold and (re)activate detection,
//!    at a minimum set the threshold to 0 and deactivate; the first `i` with detection active and
//!    `d[i + 1] < threshold` gives the knee at index `n - 1 - (index of the last maximum)`.
//!
//! The knee index refers to the original curve; its value is `y[index]` (the unsmoothed curve).

/// numpy's pairwise summation of a contiguous `f64` array (`np.add.reduce`).
pub(crate) fn numpy_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut r = 0.0;
        for &v in a {
            r += v;
        }
        r
    } else if n <= 128 {
        let mut r = [0.0; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += a[i];
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        numpy_sum(&a[..n2]) + numpy_sum(&a[n2..])
    }
}

/// Values of the least-squares polynomial of `degree` fitted to `(i, y[i])`, `i = 0..n`, at the same
/// abscissae. Falls back to `y` itself when `n <= degree` (the fit then interpolates).
pub(crate) fn polyfit_values(y: &[f64], degree: usize) -> Vec<f64> {
    let n = y.len();
    if n <= degree + 1 {
        return y.to_vec();
    }
    let m = degree + 1;
    let half = (n - 1) as f64 / 2.0;
    let mut gram = vec![0.0; m * m];
    let mut rhs = vec![0.0; m];
    let mut basis = vec![0.0; m];
    // P_{k+1} = a_k t P_k - b_k P_{k-1}, a_k = (2k+1)/(k+1), b_k = k/(k+1)
    let ab: Vec<(f64, f64)> =
        (0..m).map(|k| ((2 * k + 1) as f64 / (k + 1) as f64, k as f64 / (k + 1) as f64)).collect();
    let legendre = |t: f64, b: &mut [f64]| {
        b[0] = 1.0;
        if b.len() > 1 {
            b[1] = t;
        }
        for k in 1..b.len() - 1 {
            b[k + 1] = ab[k].0 * t * b[k] - ab[k].1 * b[k - 1];
        }
    };
    for (i, &yi) in y.iter().enumerate() {
        let t = (i as f64 - half) / half;
        legendre(t, &mut basis);
        for a in 0..m {
            rhs[a] += basis[a] * yi;
            for b in 0..=a {
                gram[a * m + b] += basis[a] * basis[b];
            }
        }
    }
    // Cholesky G = L L^T (lower triangle)
    let mut l = vec![0.0; m * m];
    for a in 0..m {
        for b in 0..=a {
            let mut s = gram[a * m + b];
            for c in 0..b {
                s -= l[a * m + c] * l[b * m + c];
            }
            if a == b {
                l[a * m + a] = s.max(f64::MIN_POSITIVE).sqrt();
            } else {
                l[a * m + b] = s / l[b * m + b];
            }
        }
    }
    let mut z = vec![0.0; m];
    for a in 0..m {
        let mut s = rhs[a];
        for c in 0..a {
            s -= l[a * m + c] * z[c];
        }
        z[a] = s / l[a * m + a];
    }
    let mut coef = vec![0.0; m];
    for a in (0..m).rev() {
        let mut s = z[a];
        for c in a + 1..m {
            s -= l[c * m + a] * coef[c];
        }
        coef[a] = s / l[a * m + a];
    }
    (0..n)
        .map(|i| {
            let t = (i as f64 - half) / half;
            legendre(t, &mut basis);
            basis.iter().zip(&coef).map(|(b, c)| b * c).sum()
        })
        .collect()
}

fn normalize(a: &[f64]) -> Vec<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in a {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    a.iter().map(|&v| (v - lo) / (hi - lo)).collect()
}

/// Result of Kneedle on one curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Knee {
    /// Index of the knee in the curve.
    pub index: usize,
    /// `y[index]`.
    pub value: f64,
}

/// Kneedle on `y` (with `x = 0..n`), convex, increasing, polynomial smoothing of `degree`,
/// sensitivity `s`, offline. `None` when kneed finds no knee (also for `n < 2` and flat curves,
/// where kneed's normalisation divides by zero).
pub fn kneedle_convex_increasing(y: &[f64], s: f64, degree: usize) -> Option<Knee> {
    let n = y.len();
    if n < 2 {
        return None;
    }
    let ds = polyfit_values(y, degree);
    let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let xn0 = normalize(&xs);
    let yn0 = normalize(&ds);
    if yn0.iter().any(|v| v.is_nan()) {
        return None;
    }
    let ymax = yn0.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let yn: Vec<f64> = (0..n).map(|i| ymax - yn0[n - 1 - i]).collect();
    let xn: Vec<f64> = (0..n).map(|i| 1.0 - xn0[n - 1 - i]).collect();
    let d: Vec<f64> = (0..n).map(|i| yn[i] - xn[i]).collect();
    let prev = |i: usize| d[i.saturating_sub(1)];
    let next = |i: usize| d[(i + 1).min(n - 1)];
    let is_max: Vec<bool> = (0..n).map(|i| d[i] >= prev(i) && d[i] >= next(i)).collect();
    let is_min: Vec<bool> = (0..n).map(|i| d[i] <= prev(i) && d[i] <= next(i)).collect();
    let first_max = is_max.iter().position(|&m| m)?;
    let diffs: Vec<f64> = xn.windows(2).map(|w| w[1] - w[0]).collect();
    let step = (numpy_sum(&diffs) / diffs.len() as f64).abs();
    let mut threshold = 0.0;
    let mut threshold_index = 0usize;
    let mut active = true;
    for i in first_max..n - 1 {
        if is_max[i] {
            threshold = d[i] - s * step;
            threshold_index = i;
            active = true;
        }
        if is_min[i] {
            threshold = 0.0;
            active = false;
        }
        if active && d[i + 1] < threshold {
            let index = n - 1 - threshold_index;
            return Some(Knee { index, value: y[index] });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyfit_reproduces_a_polynomial() {
        let y: Vec<f64> = (0..500).map(|i| 1.0 + 0.5 * i as f64 + 1e-6 * (i as f64).powi(3)).collect();
        let f = polyfit_values(&y, 7);
        for (a, b) in y.iter().zip(&f) {
            assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn flat_and_tiny_curves_have_no_knee() {
        assert_eq!(kneedle_convex_increasing(&[1.0; 50], 1.0, 7), None);
        assert_eq!(kneedle_convex_increasing(&[1.0], 1.0, 7), None);
    }

    #[test]
    fn finds_the_elbow_of_an_exponential() {
        let y: Vec<f64> = (0..200).map(|i| (i as f64 / 20.0).exp()).collect();
        let k = kneedle_convex_increasing(&y, 1.0, 7).unwrap();
        assert!(k.index > 100 && k.index < 199, "{k:?}");
    }
}
