//! Kneedle, as Python's `kneed.KneeLocator` (version 0.9) computes it with
//! `x = range(n)`, `S`, `curve = "convex"`, `direction = "increasing"`,
//! `interp_method = "polynomial"` (numpy `polyfit`, degree 7 by default) and `online = False`.
//!
//! Steps, in kneed's order:
//! 1. smooth: `Ds_y = polyval(polyfit(x, y, degree), x)` — a least-squares polynomial fit. Here it
//!    is fitted in the discrete Chebyshev (Gram) basis on `[-1, 1]` (well conditioned; the fitted
//!    values are the same least-squares projection numpy computes, to rounding);
//! 2. normalise `x` and `Ds_y` to `[0, 1]`: `(a - min) / (max - min)`;
//! 3. convex + increasing: `y_n <- flip(max(y_n) - y_n)`, `x_n <- flip(1 - x_n)`; difference curve
//!    `d = y_n - x_n`;
//! 4. local maxima of `d`: `d[i] >= d[i-1] and d[i] >= d[i+1]` with the ends clipped (scipy
//!    `argrelextrema(d, greater_equal)`), minima likewise with `<=`;
//! 5. thresholds `T = d[max] - S * |mean(diff(x_n))|`, the mean being `1 / (n - 1)` (kneed sums
//!    the rounded steps; the fit is numpy's to rounding only, so the difference is of no weight);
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
/// `i = 0..n`, at the same abscissae, in reverse order when `reversed` (value `n - 1 - i` at `i`,
/// as kneed flips the fit). Falls back to `y` itself when `n <= degree + 1` (the fit then
/// interpolates) and for a constant `y` (its exact fit).
///
/// The fit is expanded in the discrete Chebyshev (Gram) polynomials of the abscissae, which are
/// orthogonal over exactly these `n` points: with `t = (i - c) / c`, `c = (n - 1) / 2`, the monic
/// `p_0 = 1`, `p_1 = t`, `p_{k+1} = t p_k - b_k p_{k-1}` with
/// `b_k = k^2 (n^2 - k^2) / (4 (4 k^2 - 1) c^2)`. Each coefficient is then one projection,
/// `<y, p_k> / <p_k, p_k>`, and the values are the least-squares projection numpy's `polyfit`
/// computes, to rounding (numpy solves the same problem in the monomial basis by SVD).
///
/// Two facts halve the work. The norms need no sum: for monic orthogonal polynomials
/// `<p_k, p_k> = b_k <p_{k-1}, p_{k-1}>`, so `<p_k, p_k> = n b_1 ... b_k`. And the abscissae are
/// symmetric, `t` at `n - 1 - i` being exactly `-t` at `i` (both are exact differences divided
/// by `c`), where `p_k` takes its own value times `(-1)^k` (the recurrence's rounding is
/// symmetric too): the basis is evaluated at the first half of the points only, a projection
/// takes `y[i] + y[n-1-i]` (even `k`) or `y[i] - y[n-1-i]` (odd `k`), and a pair of fitted
/// values is `E + O` and `E - O`, `E` and `O` the sums of the even and of the odd terms.
pub(crate) fn polyfit_values(y: &[f64], degree: usize, reversed: bool) -> Vec<f64> {
    let n = y.len();
    let degree = degree.min(MAX_TERMS - 1);
    if n <= degree + 1 || y.iter().all(|&v| v == y[0]) {
        // interpolation, or a constant (fitted exactly, so that a flat curve stays flat)
        let mut v = y.to_vec();
        if reversed {
            v.reverse();
        }
        return v;
    }
    // one copy per number of terms, so that every loop has constant bounds (and vectorises)
    match degree + 1 {
        1 => polyfit_terms::<1>(y, reversed),
        2 => polyfit_terms::<2>(y, reversed),
        3 => polyfit_terms::<3>(y, reversed),
        4 => polyfit_terms::<4>(y, reversed),
        5 => polyfit_terms::<5>(y, reversed),
        6 => polyfit_terms::<6>(y, reversed),
        7 => polyfit_terms::<7>(y, reversed),
        8 => polyfit_terms::<8>(y, reversed),
        9 => polyfit_terms::<9>(y, reversed),
        10 => polyfit_terms::<10>(y, reversed),
        11 => polyfit_terms::<11>(y, reversed),
        12 => polyfit_terms::<12>(y, reversed),
        13 => polyfit_terms::<13>(y, reversed),
        14 => polyfit_terms::<14>(y, reversed),
        15 => polyfit_terms::<15>(y, reversed),
        _ => polyfit_terms::<16>(y, reversed),
    }
}

/// Most terms of [`polyfit_values`] (degree 15).
const MAX_TERMS: usize = 16;

/// The Gram recurrence `p_{k+1} = t p_k - b_k p_{k-1}` (`p_0 = 1`, `p_1 = t`) along a block of
/// abscissae: `f(k, j, p_k(t[j]))` for `k = 2..M`, in order of `k`, each `k` over the whole block
/// (a loop over independent values, which vectorises).
#[inline(always)]
fn gram_block<const M: usize, const B: usize>(t: &[f64; B], beta: &[f64; M], mut f: impl FnMut(usize, usize, f64)) {
    let (mut prev, mut cur) = ([1.0f64; B], *t);
    for (k, &b) in beta.iter().enumerate().take(M.saturating_sub(1)).skip(1) {
        for j in 0..B {
            let next = t[j] * cur[j] - b * prev[j];
            prev[j] = cur[j];
            cur[j] = next;
            f(k + 1, j, next);
        }
    }
}

/// [`polyfit_values`] with `M` terms (degree `M - 1`), for `n > M` points.
fn polyfit_terms<const M: usize>(y: &[f64], reversed: bool) -> Vec<f64> {
    let n = y.len();
    let c = (n - 1) as f64 / 2.0;
    let nn = n as f64 * n as f64;
    let mut beta = [0.0f64; M];
    for (k, b) in beta.iter_mut().enumerate().skip(1) {
        let kk = (k * k) as f64;
        *b = kk * (nn - kk) / (4.0 * (4.0 * kk - 1.0)) / (c * c);
    }
    // <p_k, p_k> = n b_1 ... b_k
    let mut norm = [n as f64; M];
    for k in 1..M {
        norm[k] = norm[k - 1] * beta[k];
    }
    // The pairs (i, n - 1 - i), i below `half`, and the middle point of an odd `n` (t = 0, its
    // value counted once) in blocks of B: the recurrence runs along a block, so that each step is
    // a loop over B independent values (vectorised), and every p_k is used as it comes.
    const B: usize = 32;
    let half = n / 2;
    let pairs = half + n % 2;
    // a block's abscissae ((b0 - c) + j is exact, as i - c is)
    const J: [f64; B] = {
        let mut j = [0.0; B];
        let mut i = 0;
        while i < B {
            j[i] = i as f64;
            i += 1;
        }
        j
    };
    let abscissae = |b0: usize, t: &mut [f64; B]| {
        let base = b0 as f64 - c;
        for j in 0..B {
            t[j] = (base + J[j]) / c;
        }
    };
    // and y[i] + y[n-1-i], y[i] - y[n-1-i] (zero past the last pair)
    let fill = |b0: usize, t: &mut [f64; B], s: &mut [f64; B], d: &mut [f64; B]| {
        abscissae(b0, t);
        if b0 + B <= half {
            let (lo, hi) = (&y[b0..b0 + B], &y[n - b0 - B..n - b0]);
            for j in 0..B {
                s[j] = lo[j] + hi[B - 1 - j];
                d[j] = lo[j] - hi[B - 1 - j];
            }
        } else {
            for j in 0..B {
                let i = b0 + j;
                (s[j], d[j]) = if i < half {
                    (y[i] + y[n - 1 - i], y[i] - y[n - 1 - i])
                } else if i < pairs {
                    (y[i], 0.0)
                } else {
                    (0.0, 0.0)
                };
            }
        }
    };
    let (mut t, mut s, mut d) = ([0.0f64; B], [0.0f64; B], [0.0f64; B]);
    // <y, p_k>, one partial sum per lane of the blocks
    let mut dot = [[0.0f64; B]; M];
    for b0 in (0..pairs).step_by(B) {
        fill(b0, &mut t, &mut s, &mut d);
        for j in 0..B {
            dot[0][j] += s[j];
        }
        if M > 1 {
            for j in 0..B {
                dot[1][j] += t[j] * d[j];
            }
        }
        gram_block(&t, &beta, |k, j, p| dot[k][j] += p * if k % 2 == 0 { s[j] } else { d[j] });
    }
    let mut coef = [0.0f64; M];
    for a in 0..M {
        coef[a] = dot[a].iter().sum::<f64>() / norm[a];
    }
    // out[i] = E + O and out[n - 1 - i] = E - O (swapped when reversed), E and O the sums of the
    // even and of the odd terms
    let sign = if reversed { -1.0 } else { 1.0 };
    let mut out = vec![0.0f64; n];
    let (front, back) = out.split_at_mut(n - half);
    for b0 in (0..pairs).step_by(B) {
        abscissae(b0, &mut t);
        let mut e = [coef[0]; B];
        let mut o = [0.0f64; B];
        if M > 1 {
            for j in 0..B {
                o[j] = coef[1] * t[j];
            }
        }
        gram_block(&t, &beta, |k, j, p| {
            let acc = if k % 2 == 0 { &mut e } else { &mut o };
            acc[j] += coef[k] * p;
        });
        if b0 + B <= half {
            let (lo, hi) = (&mut front[b0..b0 + B], &mut back[half - b0 - B..half - b0]);
            for j in 0..B {
                let so = sign * o[j];
                lo[j] = e[j] + so;
                hi[B - 1 - j] = e[j] - so;
            }
            continue;
        }
        for j in 0..B.min(pairs - b0) {
            let i = b0 + j;
            if i < half {
                let so = sign * o[j];
                front[i] = e[j] + so;
                back[half - 1 - i] = e[j] - so;
            } else {
                front[i] = e[j];
            }
        }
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
    let mut d = polyfit_values(y, degree, true);
    // (eight lanes, so that the comparisons vectorise; a NaN compares false and is flagged)
    const W: usize = 8;
    let (mut lo8, mut hi8, mut nan8) = ([f64::INFINITY; W], [f64::NEG_INFINITY; W], [false; W]);
    let chunks = d.chunks_exact(W);
    let rest = chunks.remainder();
    for ch in chunks {
        for j in 0..W {
            let v = ch[j];
            lo8[j] = if v < lo8[j] { v } else { lo8[j] };
            hi8[j] = if v > hi8[j] { v } else { hi8[j] };
            nan8[j] |= v.is_nan();
        }
    }
    let (mut lo, mut hi, mut nan) = (f64::INFINITY, f64::NEG_INFINITY, false);
    for j in 0..W {
        lo = lo.min(lo8[j]);
        hi = hi.max(hi8[j]);
        nan |= nan8[j];
    }
    for &v in rest {
        lo = lo.min(v);
        hi = hi.max(v);
        nan |= v.is_nan();
    }
    let span = hi - lo;
    // kneed's normalisation divides by zero on a flat fit (or gives NaN on a non-finite one)
    if nan || !span.is_finite() || span <= 0.0 {
        return None;
    }
    // x_n[i] = 1 - (n-1-i) / (n-1), with n-1-i = (n-1) - i (exact) counted in floats, W at a time
    let xspan = (n - 1) as f64;
    let mut base = 0.0;
    let mut chunks = d.chunks_exact_mut(W);
    for ch in &mut chunks {
        for (j, v) in ch.iter_mut().enumerate() {
            let x = 1.0 - (xspan - (base + j as f64)) / xspan;
            *v = (1.0 - (*v - lo) / span) - x;
        }
        base += W as f64;
    }
    for (j, v) in chunks.into_remainder().iter_mut().enumerate() {
        *v = (1.0 - (*v - lo) / span) - (1.0 - (xspan - (base + j as f64)) / xspan);
    }
    // d[i] is a maximum (minimum) when at least (at most) both neighbours, the ends clipped
    let extremum = |i: usize| {
        let (p, c, q) = (d[i.saturating_sub(1)], d[i], d[(i + 1).min(n - 1)]);
        ((c >= p) & (c >= q), (c <= p) & (c <= q))
    };
    let first_max = (0..n).position(|i| extremum(i).0)?;
    // |mean(diff(x_n))|: x_n rises from 0 to 1 in n - 1 equal steps
    let step = 1.0 / xspan;
    let mut threshold = 0.0;
    let mut threshold_index = 0usize;
    let mut active = true;
    for i in first_max..n - 1 {
        let (is_max, is_min) = extremum(i);
        if is_max {
            threshold = d[i] - s * step;
            threshold_index = i;
            active = true;
        }
        if is_min {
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
        let f = polyfit_values(&y, 7, false);
        for (a, b) in y.iter().zip(&f) {
            assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {b}");
        }
    }

    /// The fit by plain sums over every point (the basis and the norms summed, no symmetry).
    fn polyfit_plain(y: &[f64], degree: usize) -> Vec<f64> {
        let n = y.len();
        let m = degree + 1;
        let c = (n - 1) as f64 / 2.0;
        let nn = (n * n) as f64;
        let beta: Vec<f64> = (0..m)
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    let kk = (k * k) as f64;
                    kk * (nn - kk) / (4.0 * (4.0 * kk - 1.0)) / (c * c)
                }
            })
            .collect();
        let basis = |i: usize| {
            let t = (i as f64 - c) / c;
            let mut p = vec![1.0, t];
            for k in 1..m - 1 {
                p.push(t * p[k] - beta[k] * p[k - 1]);
            }
            p.truncate(m);
            p
        };
        let (mut dot, mut norm) = (vec![0.0; m], vec![0.0; m]);
        for (i, &v) in y.iter().enumerate() {
            for (a, q) in basis(i).into_iter().enumerate() {
                dot[a] += q * v;
                norm[a] += q * q;
            }
        }
        (0..n).map(|i| basis(i).iter().enumerate().map(|(a, q)| dot[a] / norm[a] * q).sum()).collect()
    }

    #[test]
    fn symmetric_fit_matches_plain_sums_for_every_degree_and_parity() {
        // k-distance-like curves: sorted, runs of equal values, a steep tail
        for n in [9usize, 10, 17, 18, 33, 101, 1000, 1001, 4099] {
            let y: Vec<f64> =
                (0..n).map(|i| ((i * 7 / n) as f64).sqrt() + (i as f64 / n as f64).powi(6) * 9.0).collect();
            for degree in 1..=7.min(n - 2) {
                let want = polyfit_plain(&y, degree);
                let got = polyfit_values(&y, degree, false);
                let mut rev = polyfit_values(&y, degree, true);
                rev.reverse();
                assert_eq!(got, rev, "n {n} degree {degree}: reversed differs");
                for (i, (a, b)) in want.iter().zip(&got).enumerate() {
                    assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "n {n} degree {degree} at {i}: {a} vs {b}");
                }
            }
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
