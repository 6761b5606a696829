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
#[inline]
pub(crate) fn numpy_sum(a: &[f64]) -> f64 {
    if a.len() <= 128 { numpy_sum_block(a) } else { numpy_sum_pairwise(a) }
}

/// numpy's unrolled sum of at most 128 values: eight accumulators, then the rest one by one.
#[inline(always)]
fn numpy_sum_block(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut r = 0.0;
        for &v in a {
            r += v;
        }
        return r;
    }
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
}

/// numpy's pairwise split of more than 128 values (halves rounded down to a multiple of 8).
fn numpy_sum_pairwise(a: &[f64]) -> f64 {
    let n = a.len();
    let mut n2 = n / 2;
    n2 -= n2 % 8;
    numpy_sum(&a[..n2]) + numpy_sum(&a[n2..])
}

/// Values of the least-squares polynomial of `degree` (at most 15) fitted to `(i, y[i])`,
/// `i = 0..n`, at the same abscissae. Falls back to `y` itself when `n <= degree + 1` (the fit then
/// interpolates) and for a constant `y` (its exact fit).
///
/// The fit is expanded in the discrete Chebyshev (Gram) polynomials of the abscissae, which are
/// orthogonal over exactly these `n` points: with `t = (i - c) / c`, `c = (n - 1) / 2`, the monic
/// `p_0 = 1`, `p_1 = t`, `p_{k+1} = t p_k - b_k p_{k-1}` with
/// `b_k = k^2 (n^2 - k^2) / (4 (4 k^2 - 1) c^2)`. Each coefficient is then one projection,
/// `<y, p_k> / <p_k, p_k>`, and the values are the least-squares projection numpy's `polyfit`
/// computes, to rounding (numpy solves the same problem in the monomial basis by SVD).
pub(crate) fn polyfit_values(y: &[f64], degree: usize) -> Vec<f64> {
    let n = y.len();
    let degree = degree.min(MAX_TERMS - 1);
    if n <= degree + 1 || y.iter().all(|&v| v == y[0]) {
        // interpolation, or a constant (fitted exactly, so that a flat curve stays flat)
        return y.to_vec();
    }
    // one copy per number of terms, so that every per-point loop has constant bounds and the
    // compiler keeps the basis and the sums in registers
    match degree + 1 {
        1 => polyfit_terms::<1>(y),
        2 => polyfit_terms::<2>(y),
        3 => polyfit_terms::<3>(y),
        4 => polyfit_terms::<4>(y),
        5 => polyfit_terms::<5>(y),
        6 => polyfit_terms::<6>(y),
        7 => polyfit_terms::<7>(y),
        8 => polyfit_terms::<8>(y),
        9 => polyfit_terms::<9>(y),
        10 => polyfit_terms::<10>(y),
        11 => polyfit_terms::<11>(y),
        12 => polyfit_terms::<12>(y),
        13 => polyfit_terms::<13>(y),
        14 => polyfit_terms::<14>(y),
        15 => polyfit_terms::<15>(y),
        _ => polyfit_terms::<16>(y),
    }
}

/// Most terms of [`polyfit_values`] (degree 15).
const MAX_TERMS: usize = 16;

/// [`polyfit_values`] with `M` terms (degree `M - 1`), for `n > M` points.
fn polyfit_terms<const M: usize>(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let c = (n - 1) as f64 / 2.0;
    let nn = n as f64 * n as f64;
    let mut beta = [0.0f64; M];
    for (k, b) in beta.iter_mut().enumerate().skip(1) {
        let kk = (k * k) as f64;
        *b = kk * (nn - kk) / (4.0 * (4.0 * kk - 1.0)) / (c * c);
    }
    // p_0 .. p_{M-1} at `t`
    #[inline(always)]
    fn basis<const M: usize, const W: usize>(t: [f64; W], beta: &[f64; M]) -> [[f64; W]; M] {
        let mut p = [[0.0f64; W]; M];
        p[0] = [1.0; W];
        if M > 1 {
            p[1] = t;
        }
        for k in 1..M.saturating_sub(1) {
            for j in 0..W {
                p[k + 1][j] = t[j] * p[k][j] - beta[k] * p[k - 1][j];
            }
        }
        p
    }
    // four points at a time (independent lanes the compiler can vectorise), then the rest
    const L: usize = 4;
    let lanes_t = |i0: usize| -> [f64; L] {
        let mut t = [0.0f64; L];
        for (j, tj) in t.iter_mut().enumerate() {
            *tj = ((i0 + j) as f64 - c) / c;
        }
        t
    };
    let mut dot = [[0.0f64; L]; M];
    let mut norm = [[0.0f64; L]; M];
    let full = n / L * L;
    for i0 in (0..full).step_by(L) {
        let p = basis::<M, L>(lanes_t(i0), &beta);
        for a in 0..M {
            for j in 0..L {
                dot[a][j] += p[a][j] * y[i0 + j];
                norm[a][j] += p[a][j] * p[a][j];
            }
        }
    }
    let mut dsum = [0.0f64; M];
    let mut nsum = [0.0f64; M];
    for a in 0..M {
        dsum[a] = (dot[a][0] + dot[a][1]) + (dot[a][2] + dot[a][3]);
        nsum[a] = (norm[a][0] + norm[a][1]) + (norm[a][2] + norm[a][3]);
    }
    for (i, &yi) in y.iter().enumerate().skip(full) {
        let q = basis::<M, 1>([(i as f64 - c) / c], &beta);
        for a in 0..M {
            dsum[a] += q[a][0] * yi;
            nsum[a] += q[a][0] * q[a][0];
        }
    }
    let mut coef = [0.0f64; M];
    for a in 0..M {
        coef[a] = dsum[a] / nsum[a];
    }
    let mut out = vec![0.0f64; n];
    for (i0, o) in out[..full].chunks_exact_mut(L).enumerate() {
        let p = basis::<M, L>(lanes_t(i0 * L), &beta);
        let mut v = [0.0f64; L];
        for a in 0..M {
            for j in 0..L {
                v[j] += coef[a] * p[a][j];
            }
        }
        o.copy_from_slice(&v);
    }
    for (i, o) in out.iter_mut().enumerate().skip(full) {
        let q = basis::<M, 1>([(i as f64 - c) / c], &beta);
        let mut v = 0.0;
        for a in 0..M {
            v += coef[a] * q[a][0];
        }
        *o = v;
    }
    out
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
    // the difference curve, built in place of the fitted values: d[i] = y_n[i] - x_n[i] with the
    // normalised fit y_n0[j] = (ds[j] - min) / (max - min) flipped (y_n[i] = max(y_n0) -
    // y_n0[n-1-i], where max(y_n0) = (max - min) / (max - min) = 1 exactly: the division by a
    // positive span is monotonic) and x_n[i] = 1 - (n-1-i) / (n-1); each normalised value is
    // divided once, as numpy's array division does
    let mut d = polyfit_values(y, degree);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut nan = false;
    for &v in &d {
        lo = lo.min(v);
        hi = hi.max(v);
        nan |= v.is_nan();
    }
    let span = hi - lo;
    // kneed's normalisation divides by zero on a flat fit (or gives NaN on a non-finite one)
    if nan || !span.is_finite() || span <= 0.0 {
        return None;
    }
    let xspan = (n - 1) as f64;
    let xn: Vec<f64> = (0..n).map(|i| 1.0 - (n - 1 - i) as f64 / xspan).collect();
    d.reverse();
    for (v, &x) in d.iter_mut().zip(&xn) {
        *v = (1.0 - (*v - lo) / span) - x;
    }
    let prev = |i: usize| d[i.saturating_sub(1)];
    let next = |i: usize| d[(i + 1).min(n - 1)];
    let is_max = |i: usize| (d[i] >= prev(i)) & (d[i] >= next(i));
    let is_min = |i: usize| (d[i] <= prev(i)) & (d[i] <= next(i));
    let first_max = (0..n).position(is_max)?;
    let diffs: Vec<f64> = xn.windows(2).map(|w| w[1] - w[0]).collect();
    let step = (numpy_sum(&diffs) / diffs.len() as f64).abs();
    let mut threshold = 0.0;
    let mut threshold_index = 0usize;
    let mut active = true;
    for i in first_max..n - 1 {
        if is_max(i) {
            threshold = d[i] - s * step;
            threshold_index = i;
            active = true;
        }
        if is_min(i) {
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
