//! The cofactor matrix of the reduced unknowns, `Q22 = S⁻¹` (bundle.md §7.2): "dense up to 3000
//! unknowns, else by block solves".
//!
//! On the sparse path the full inverse is never formed. What the consumers read is on the pattern of S:
//! σ (the diagonal), the 3×3 blocks of a photo or lever arm, the IO correlations (IO columns share every
//! image row of their camera), `AQAᵀ` of a row (pairs of that row's columns) and the point cofactors
//! (pairs of the columns a point touches, the fill of the point elimination). Those entries are computed
//! once by selected inversion on the pattern of the factor (`selinv.rs`), or, should that not apply, by
//! solves with the sparse factor a block of columns at a time; any other entry is solved for on first
//! use and kept.

use std::ops::Index;
use std::sync::{Arc, OnceLock};

use nalgebra::DMatrix;

use super::sparse::{Factor, Pattern};

/// Right sides per block solve: wide enough for faer's dense kernels, small in memory (n × 64).
const BLOCK: usize = 64;

/// `Q22`, dense or on the pattern of S. `q22[(a, b)]` reads either.
#[derive(Debug, Clone)]
pub enum Q22 {
    Dense(DMatrix<f64>),
    Sparse(SparseInverse),
}

impl Q22 {
    pub(crate) fn nrows(&self) -> usize {
        match self {
            Q22::Dense(m) => m.nrows(),
            Q22::Sparse(s) => s.factor.dim(),
        }
    }

    pub fn ncols(&self) -> usize {
        self.nrows()
    }

    /// `S⁻¹ B` for `ncols` column-major columns of length n, in place (dense: by the stored inverse).
    pub(crate) fn apply_in_place(&self, b: &mut [f64], ncols: usize) {
        let n = self.nrows();
        match self {
            Q22::Dense(m) => {
                for col in b.chunks_mut(n).take(ncols) {
                    let x = m * nalgebra::DVector::from_column_slice(col);
                    col.copy_from_slice(x.as_slice());
                }
            }
            Q22::Sparse(s) => s.apply_in_place(b, ncols),
        }
    }

    /// `Q22 += U C Uᵀ` (the projection of a minimal datum onto inner constraints, §5.6).
    pub(crate) fn add_low_rank(&mut self, low_rank: LowRank) {
        match self {
            Q22::Dense(m) => *m += &low_rank.u * &low_rank.c * low_rank.u.transpose(),
            Q22::Sparse(s) => s.add_low_rank(low_rank),
        }
    }
}

/// A symmetric low-rank term `U C Uᵀ` (U: n × r, C: r × r).
#[derive(Debug, Clone)]
pub(crate) struct LowRank {
    pub(crate) u: DMatrix<f64>,
    pub(crate) c: DMatrix<f64>,
}

impl LowRank {
    /// `(U C Uᵀ)[a, b]`.
    fn at(&self, a: usize, b: usize) -> f64 {
        let cu = &self.c * self.u.row(b).transpose();
        (self.u.row(a) * cu)[(0, 0)]
    }

    /// `B += U C Uᵀ B0` for column-major columns of length n (B0 the columns before the solve).
    fn apply(&self, b0: &[f64], b: &mut [f64], ncols: usize) {
        let n = self.u.nrows();
        for (col0, col) in b0.chunks(n).zip(b.chunks_mut(n)).take(ncols) {
            let x = self.u.transpose() * nalgebra::DVector::from_column_slice(col0);
            let y = &self.u * (&self.c * x);
            for (v, d) in col.iter_mut().zip(y.iter()) {
                *v += d;
            }
        }
    }
}

impl Index<(usize, usize)> for Q22 {
    type Output = f64;

    fn index(&self, (a, b): (usize, usize)) -> &f64 {
        match self {
            Q22::Dense(m) => &m[(a, b)],
            Q22::Sparse(s) => s.get(a, b),
        }
    }
}

/// `S⁻¹` on the (symmetric) pattern of S, with the factor for anything else.
#[derive(Debug, Clone)]
pub struct SparseInverse {
    factor: Arc<Factor>,
    /// Both triangles of the pattern, by column, rows sorted.
    col_ptr: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
    /// Whole columns solved on demand for entries off the pattern.
    extra: Vec<OnceLock<Vec<f64>>>,
    /// Reduced unknowns held by a minimal datum: their rows and columns are 0.
    held: Vec<usize>,
    /// A low-rank term added to every entry (inner constraints from a minimal datum).
    low_rank: Option<LowRank>,
}

impl SparseInverse {
    /// The entries of `S⁻¹` on `pattern` (the lower triangle of S's pattern), by block solves.
    ///
    /// The factor is of S with the `held` unknowns' rows and columns replaced by the identity's; their
    /// entries of the inverse are set to 0.
    pub(crate) fn on_pattern(factor: Factor, pattern: &Pattern, held: &[usize]) -> SparseInverse {
        let n = pattern.dim();
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for c in 0..n {
            for &r in pattern.column(c) {
                cols[c].push(r);
                if r != c {
                    cols[r].push(c);
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut rows = Vec::new();
        col_ptr.push(0);
        for mut c in cols {
            c.sort_unstable();
            rows.extend_from_slice(&c);
            col_ptr.push(rows.len());
        }
        let mut values = factor
            .inverse_on(&col_ptr, &rows)
            .unwrap_or_else(|| by_solves(&factor, &col_ptr, &rows));
        for &c in held {
            for p in col_ptr[c]..col_ptr[c + 1] {
                values[p] = 0.0;
            }
        }
        SparseInverse {
            factor: Arc::new(factor),
            col_ptr,
            rows,
            values,
            extra: (0..n).map(|_| OnceLock::new()).collect(),
            held: held.to_vec(),
            low_rank: None,
        }
    }

    fn add_low_rank(&mut self, low_rank: LowRank) {
        for b in 0..self.col_ptr.len() - 1 {
            for p in self.col_ptr[b]..self.col_ptr[b + 1] {
                self.values[p] += low_rank.at(self.rows[p], b);
            }
        }
        self.low_rank = Some(low_rank);
    }

    /// `S⁻¹ B` in place: the held rows are 0 on both sides, then the low-rank term.
    fn apply_in_place(&self, b: &mut [f64], ncols: usize) {
        let n = self.factor.dim();
        let b0 = self.low_rank.as_ref().map(|_| b.to_vec());
        for col in b.chunks_mut(n).take(ncols) {
            for &c in &self.held {
                col[c] = 0.0;
            }
        }
        self.factor.solve_in_place(b, ncols);
        for col in b.chunks_mut(n).take(ncols) {
            for &c in &self.held {
                col[c] = 0.0;
            }
        }
        if let (Some(lr), Some(b0)) = (&self.low_rank, b0) {
            lr.apply(&b0, b, ncols);
        }
    }

    fn get(&self, a: usize, b: usize) -> &f64 {
        let col = &self.rows[self.col_ptr[b]..self.col_ptr[b + 1]];
        if let Ok(i) = col.binary_search(&a) {
            return &self.values[self.col_ptr[b] + i];
        }
        let n = self.factor.dim();
        let full = self.extra[b].get_or_init(|| {
            let mut e = vec![0.0; n];
            e[b] = 1.0;
            self.apply_in_place(&mut e, 1);
            e
        });
        &full[a]
    }
}

/// The entries `(rows[p], c)` of `S⁻¹` by solves with the unit vectors, a block of columns at a time
/// (where selected inversion does not apply).
fn by_solves(factor: &Factor, col_ptr: &[usize], rows: &[usize]) -> Vec<f64> {
    let n = factor.dim();
    let mut values = vec![0.0; rows.len()];
    let mut block = vec![0.0; n * BLOCK];
    for first in (0..n).step_by(BLOCK) {
        let k = BLOCK.min(n - first);
        let b = &mut block[..n * k];
        b.iter_mut().for_each(|x| *x = 0.0);
        for j in 0..k {
            b[j * n + first + j] = 1.0;
        }
        factor.solve_in_place(b, k);
        for j in 0..k {
            let c = first + j;
            for p in col_ptr[c]..col_ptr[c + 1] {
                values[p] = b[j * n + rows[p]];
            }
        }
    }
    values
}
