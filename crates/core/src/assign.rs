//! Optimal one-to-one assignment (Hungarian / Kuhn-Munkres with potentials).

use thiserror::Error;

/// Why an assignment problem was rejected.
#[derive(Debug, Error, PartialEq)]
pub enum AssignError {
    /// The cost slice does not have `rows * cols` entries.
    #[error("cost matrix has {len} entries, expected {rows} x {cols}")]
    Shape {
        /// Entries given.
        len: usize,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// A cost is NaN or infinite.
    #[error("cost at row {row}, column {col} is not finite ({value})")]
    NonFinite {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// The value.
        value: f64,
    },
}

/// Minimum-cost one-to-one assignment of rows to columns for a row-major
/// `rows x cols` cost matrix. Returns, per row, the assigned column; when
/// `rows > cols`, `rows - cols` rows get `None`. O(n^2 m) time.
///
/// ```
/// let cost = [4.0, 1.0, 3.0, 2.0, 0.0, 5.0, 3.0, 2.0, 2.0];
/// let a = evtrack_core::hungarian(&cost, 3, 3).unwrap();
/// assert_eq!(a, vec![Some(1), Some(0), Some(2)]);
/// ```
pub fn hungarian(cost: &[f64], rows: usize, cols: usize) -> Result<Vec<Option<usize>>, AssignError> {
    if cost.len() != rows * cols {
        return Err(AssignError::Shape { len: cost.len(), rows, cols });
    }
    if let Some(i) = cost.iter().position(|c| !c.is_finite()) {
        return Err(AssignError::NonFinite { row: i / cols, col: i % cols, value: cost[i] });
    }
    if rows == 0 || cols == 0 {
        return Ok(vec![None; rows]);
    }
    if rows > cols {
        // Solve the transpose and invert.
        let mut t = vec![0.0; rows * cols];
        for r in 0..rows {
            for c in 0..cols {
                t[c * rows + r] = cost[r * cols + c];
            }
        }
        let tc = solve(&t, cols, rows);
        let mut out = vec![None; rows];
        for (c, r) in tc.into_iter().enumerate() {
            out[r] = Some(c);
        }
        return Ok(out);
    }
    Ok(solve(cost, rows, cols).into_iter().map(Some).collect())
}

/// n <= m. Returns the column of each row.
fn solve(a: &[f64], n: usize, m: usize) -> Vec<usize> {
    let inf = f64::INFINITY;
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut p = vec![0usize; m + 1]; // p[j] = row (1-based) matched to column j
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0usize;
        let mut minv = vec![inf; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0usize;
            for j in 1..=m {
                if !used[j] {
                    let cur = a[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![0usize; n];
    for j in 1..=m {
        if p[j] != 0 {
            out[p[j] - 1] = j - 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(cost: &[f64], rows: usize, cols: usize) -> f64 {
        // Minimum over all injective maps of the smaller side.
        fn rec(cost: &[f64], rows: usize, cols: usize, r: usize, used: &mut Vec<bool>, acc: f64, best: &mut f64) {
            if r == rows {
                *best = best.min(acc);
                return;
            }
            let free = cols - used.iter().filter(|u| **u).count();
            if rows - r > free {
                // this row may stay unassigned only if rows > cols
            }
            for c in 0..cols {
                if !used[c] {
                    used[c] = true;
                    rec(cost, rows, cols, r + 1, used, acc + cost[r * cols + c], best);
                    used[c] = false;
                }
            }
            if rows > cols && (rows - r - 1) >= free {
                rec(cost, rows, cols, r + 1, used, acc, best);
            }
        }
        let mut best = f64::INFINITY;
        rec(cost, rows, cols, 0, &mut vec![false; cols], 0.0, &mut best);
        best
    }

    #[test]
    fn matches_brute_force_on_random_matrices() {
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 10) as f64
        };
        for rows in 1..5 {
            for cols in 1..5 {
                for _ in 0..30 {
                    let cost: Vec<f64> = (0..rows * cols).map(|_| rnd()).collect();
                    let a = hungarian(&cost, rows, cols).unwrap();
                    let total: f64 = a.iter().enumerate().filter_map(|(r, c)| c.map(|c| cost[r * cols + c])).sum();
                    assert_eq!(a.iter().filter(|c| c.is_some()).count(), rows.min(cols));
                    let mut seen: Vec<_> = a.iter().flatten().collect();
                    seen.sort();
                    seen.dedup();
                    assert_eq!(seen.len(), rows.min(cols));
                    assert_eq!(total, brute(&cost, rows, cols), "{rows}x{cols} {cost:?}");
                }
            }
        }
    }

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(hungarian(&[1.0], 2, 1), Err(AssignError::Shape { .. })));
        assert!(matches!(hungarian(&[1.0, f64::NAN], 1, 2), Err(AssignError::NonFinite { row: 0, col: 1, .. })));
        assert_eq!(hungarian(&[], 0, 3).unwrap(), Vec::<Option<usize>>::new());
    }
}
