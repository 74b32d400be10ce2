//! Dense Cholesky `A = LLᵀ` of the reduced normals (bundle.md §5.3), row-major, lower triangle.
//!
//! The factorisation skips the leading zeros of each row ("envelope" or skyline form): a row's first
//! non-zero column bounds the fill of L, so nothing outside the profile is touched. Camera blocks ordered
//! along a trajectory make the reduced camera system of a strip or BAL sequence strongly banded, and the
//! profile form turns that into speed without giving up the dense storage that small systems want.

/// A factorised symmetric positive definite matrix.
#[derive(Debug, Clone)]
pub struct Cholesky {
    n: usize,
    /// Row-major `n×n`; only the lower triangle (within each row's envelope) is meaningful.
    l: Vec<f64>,
    first: Vec<usize>,
}

/// The pivot that failed: its index and the value under the square root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NotPositiveDefinite {
    pub(crate) index: usize,
    pub(crate) pivot: f64,
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four independent accumulators let the compiler vectorise the loop.
    let mut s = [0.0f64; 4];
    let chunks = a.len() / 4;
    for c in 0..chunks {
        let i = 4 * c;
        s[0] += a[i] * b[i];
        s[1] += a[i + 1] * b[i + 1];
        s[2] += a[i + 2] * b[i + 2];
        s[3] += a[i + 3] * b[i + 3];
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for i in 4 * chunks..a.len() {
        t += a[i] * b[i];
    }
    t
}

impl Cholesky {
    /// Factorise the symmetric matrix whose lower triangle is in `a` (row-major `n×n`; the upper triangle
    /// is ignored). `a` is consumed and becomes L.
    pub(crate) fn factor(n: usize, mut a: Vec<f64>) -> Result<Self, NotPositiveDefinite> {
        assert_eq!(a.len(), n * n, "matrix storage must be n×n");
        let mut first = vec![0usize; n];
        for (i, f) in first.iter_mut().enumerate() {
            let row = &a[i * n..i * n + i + 1];
            *f = row.iter().position(|&x| x != 0.0).unwrap_or(i);
        }
        for i in 0..n {
            let fi = first[i];
            for j in fi..=i {
                let k0 = fi.max(first[j]);
                let (head, tail) = a.split_at_mut(i * n);
                let row_i = &tail[..n];
                let s = if j < i {
                    let row_j = &head[j * n..j * n + n];
                    row_i[j] - dot(&row_i[k0..j], &row_j[k0..j])
                } else {
                    row_i[i] - dot(&row_i[k0..i], &row_i[k0..i])
                };
                if j < i {
                    let ljj = head[j * n + j];
                    tail[j] = s / ljj;
                } else {
                    if !s.is_finite() || s <= 0.0 {
                        return Err(NotPositiveDefinite { index: i, pivot: s });
                    }
                    tail[i] = s.sqrt();
                }
            }
        }
        Ok(Cholesky { n, l: a, first })
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Solve `A x = b` in place.
    pub(crate) fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let f = self.first[i];
            let s = b[i] - dot(&self.l[i * n + f..i * n + i], &b[f..i]);
            b[i] = s / self.l[i * n + i];
        }
        for i in (0..n).rev() {
            b[i] /= self.l[i * n + i];
            let bi = b[i];
            let f = self.first[i];
            for k in f..i {
                b[k] -= self.l[i * n + k] * bi;
            }
        }
    }

    /// `A⁻¹`, dense row-major (used once, for the covariance at the end: §7.2).
    pub(crate) fn inverse(&self) -> Vec<f64> {
        let n = self.n;
        let mut inv = vec![0.0; n * n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            col.iter_mut().for_each(|x| *x = 0.0);
            col[j] = 1.0;
            self.solve_in_place(&mut col);
            for i in 0..n {
                inv[i * n + j] = col[i];
            }
        }
        inv
    }

    /// `log det A`.
    pub fn log_det(&self) -> f64 {
        (0..self.n).map(|i| 2.0 * self.l[i * self.n + i].ln()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_banded_and_dense_systems() {
        let n = 37;
        for band in [2usize, 9, 37] {
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    if i.abs_diff(j) < band {
                        a[i * n + j] =
                            1.0 / (1.0 + (i + j) as f64) + if i == j { n as f64 } else { 0.0 };
                    }
                }
            }
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let ch = Cholesky::factor(n, a.clone()).expect("positive definite");
            ch.solve_in_place(&mut b);
            for i in 0..n {
                assert!((b[i] - x[i]).abs() < 1e-12, "band {band} i {i}");
            }
            let inv = ch.inverse();
            for i in 0..n {
                for j in 0..n {
                    let p: f64 = (0..n).map(|k| a[i * n + k] * inv[k * n + j]).sum();
                    assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn reports_the_failing_pivot() {
        let a = vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        let e = Cholesky::factor(3, a).expect_err("indefinite");
        assert_eq!(e.index, 2);
    }
}
