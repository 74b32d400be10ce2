//! The sparse path of the reduced normals (bundle.md §5.2, §5.3): above 3000 reduced unknowns, N22 and
//! `S = N22 − Σ_j N21,j N11,j⁻¹ N12,j` are kept on their pattern only, and S is factorised by faer's
//! supernodal LLᵀ with AMD ordering.
//!
//! The pattern is known before any value: N22 couples the reduced columns of one observation row, and
//! eliminating point j couples every pair of the columns that point touches. It is the same in every
//! iteration of one solve (the [`Layout`](crate::params::Layout) fixes the columns), so the
//! symbolic analysis (ordering, elimination tree, supernodes) is done once and kept in a
//! [`SymbolicCache`]; only the numeric factorisation is repeated (§5.3 "reusing the symbolic
//! factorisation").

use std::collections::HashSet;
use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltError as PivotError;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{FaerError, SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::selinv::Selected;

/// The lower triangle (row ≥ column) of a symmetric pattern, compressed by columns, rows sorted; the
/// diagonal is always present and so comes first in its column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Pattern {
    /// The pattern in which every pair of columns of one set is coupled, plus the diagonal. Many sets
    /// repeat (all image rows of one photo touch the same columns), so each distinct set is spread once.
    pub(crate) fn new<'a>(n: usize, sets: impl IntoIterator<Item = &'a [usize]>) -> Pattern {
        let mut seen: HashSet<Vec<usize>> = HashSet::new();
        let mut cols: Vec<Vec<usize>> = (0..n).map(|k| vec![k]).collect();
        for set in sets {
            let mut s = set.to_vec();
            s.sort_unstable();
            s.dedup();
            if seen.contains(&s) {
                continue;
            }
            for (x, &c) in s.iter().enumerate() {
                cols[c].extend_from_slice(&s[x + 1..]);
            }
            seen.insert(s);
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for mut c in cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(&c);
            col_ptr.push(row_idx.len());
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }

    /// The scalar pattern of a symmetric matrix of `bs × bs` blocks: block column `cb` holds the
    /// block rows `block_rows[block_ptr[cb]..block_ptr[cb + 1]]` (sorted, the first being `cb`
    /// itself). Within the diagonal block only its lower triangle is stored. Column `bs·cb + q` then
    /// lists, in order: rows `bs·cb + q … bs·cb + bs − 1`, then `bs` rows per off-diagonal block.
    pub(crate) fn from_blocks(bs: usize, block_ptr: &[usize], block_rows: &[usize]) -> Pattern {
        let nb = block_ptr.len().saturating_sub(1);
        let n = nb * bs;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for cb in 0..nb {
            let rows = &block_rows[block_ptr[cb]..block_ptr[cb + 1]];
            for q in 0..bs {
                row_idx.extend(bs * cb + q..bs * cb + bs);
                for &rb in rows.iter().filter(|&&rb| rb != cb) {
                    row_idx.extend(bs * rb..bs * rb + bs);
                }
                col_ptr.push(row_idx.len());
            }
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }

    pub(crate) fn dim(&self) -> usize {
        self.n
    }

    /// Stored entries (lower triangle with the diagonal).
    pub(crate) fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Rows of column `c` (all ≥ c).
    pub(crate) fn column(&self, c: usize) -> &[usize] {
        &self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]]
    }

    /// Position of the diagonal entry `(k, k)`.
    pub(crate) fn diagonal(&self, k: usize) -> usize {
        self.col_ptr[k]
    }

    /// Position of `(r, c)` or `(c, r)` in the values, if the pattern has it.
    pub(crate) fn position(&self, r: usize, c: usize) -> Option<usize> {
        let (r, c) = if r >= c { (r, c) } else { (c, r) };
        self.column(c)
            .binary_search(&r)
            .ok()
            .map(|i| self.col_ptr[c] + i)
    }

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }
}

/// A symmetric matrix on a [`Pattern`] (lower triangle stored).
#[derive(Debug, Clone)]
pub(crate) struct SparseSym {
    pub(crate) pattern: Arc<Pattern>,
    pub(crate) values: Vec<f64>,
}

impl SparseSym {
    pub(crate) fn zeros(pattern: Arc<Pattern>) -> SparseSym {
        let values = vec![0.0; pattern.nnz()];
        SparseSym { pattern, values }
    }

    /// The entry `(r, c)` (0 outside the pattern).
    pub(crate) fn get(&self, r: usize, c: usize) -> f64 {
        self.pattern.position(r, c).map_or(0.0, |p| self.values[p])
    }

    pub(crate) fn diagonal(&self, k: usize) -> f64 {
        self.values[self.pattern.diagonal(k)]
    }

    /// `A[r, c] += v` for a pair the pattern holds (the assembly fills by the positions of its plan).
    ///
    /// # Panics
    /// If the pattern lacks the pair (the tests' matrices are built on their own pattern).
    #[cfg(test)]
    pub(crate) fn add(&mut self, r: usize, c: usize, v: f64) {
        let p = self
            .pattern
            .position(r, c)
            .expect("the pattern holds every pair of columns one row or point couples");
        self.values[p] += v;
    }
}

/// The symbolic analysis of the last pattern factorised, kept across LM iterations (§5.3).
#[derive(Debug, Clone, Default)]
pub struct SymbolicCache {
    entry: Option<(Arc<Pattern>, Arc<SymbolicCholesky<usize>>)>,
    analyses: usize,
}

impl SymbolicCache {
    /// How many symbolic analyses were done (one per distinct pattern).
    pub fn analyses(&self) -> usize {
        self.analyses
    }

    fn get(&mut self, p: &Arc<Pattern>) -> Result<Arc<SymbolicCholesky<usize>>, FaerError> {
        if let Some((q, s)) = &self.entry {
            if Arc::ptr_eq(q, p) || **q == **p {
                return Ok(s.clone());
            }
        }
        // §5.3: AMD ordering and the supernodal factorisation (faer would otherwise pick the simplicial
        // one for very thin patterns).
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let s = Arc::new(factorize_symbolic_cholesky(
            p.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )?);
        self.analyses += 1;
        self.entry = Some((p.clone(), s.clone()));
        Ok(s)
    }
}

/// Why the sparse factorisation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FactorError {
    /// The pivot of this reduced unknown (original numbering) is not positive.
    Pivot(usize),
    /// faer could not allocate or index the factor.
    Resources(FaerError),
}

/// `LLᵀ` of the Jacobi-scaled `D S D`, `D = diag(1/√S_kk)`, and D (the dense path's `factor_scaled`:
/// the r⁴, r⁶ columns reach 1e12–1e18, §2.2).
#[derive(Debug, Clone)]
pub(crate) struct Factor {
    symbolic: Arc<SymbolicCholesky<usize>>,
    l: Vec<f64>,
    scale: Vec<f64>,
}

impl Factor {
    /// Scale and factorise `a` (consumed), reusing the cached symbolic analysis when the pattern is the
    /// cached one.
    pub(crate) fn new(mut a: SparseSym, cache: &mut SymbolicCache) -> Result<Factor, FactorError> {
        let p = a.pattern.clone();
        let n = p.dim();
        let mut scale = vec![1.0; n];
        for (k, s) in scale.iter_mut().enumerate() {
            let d = a.diagonal(k);
            if d.is_nan() || d <= 0.0 {
                return Err(FactorError::Pivot(k));
            }
            *s = 1.0 / d.sqrt();
        }
        for c in 0..n {
            let base = p.col_ptr[c];
            for (i, &r) in p.column(c).iter().enumerate() {
                a.values[base + i] *= scale[r] * scale[c];
            }
        }
        let symbolic = cache.get(&p).map_err(FactorError::Resources)?;
        let mut l = vec![0.0; symbolic.len_val()];
        let mut mem = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let mat = SparseColMatRef::new(p.symbolic(), &a.values);
        let res = symbolic.factorize_numeric_llt(
            &mut l,
            mat,
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(PivotError::NonPositivePivot { index }) = res {
            // faer numbers the pivot in the AMD order: `perm_fwd[i]` is the original column of permuted
            // position i, so the error names the right parameter (§5.3).
            let k = symbolic.perm().map_or(index, |q| q.arrays().0[index]);
            return Err(FactorError::Pivot(k));
        }
        Ok(Factor { symbolic, l, scale })
    }

    pub(crate) fn dim(&self) -> usize {
        self.scale.len()
    }

    /// The entries `(rows[p], c)` of `S⁻¹`, p in `col_ptr[c]..col_ptr[c + 1]` (original numbering), by
    /// selected inversion; `None` if one is off the factor's pattern (never for the pattern of S) or the
    /// factor is not supernodal.
    pub(crate) fn inverse_on(&self, col_ptr: &[usize], rows: &[usize]) -> Option<Vec<f64>> {
        let SymbolicCholeskyRaw::Supernodal(sym) = self.symbolic.raw() else {
            return None;
        };
        let sel = Selected::new(sym, &self.l)?;
        // S⁻¹ = D (DSD)⁻¹ D, and the factor is of the AMD-permuted DSD: `perm_inv[k]` is the place
        // of original column k.
        let inv = self.symbolic.perm().map(|p| p.arrays().1);
        let at = |k: usize| inv.map_or(k, |v| v[k]);
        let mut out = Vec::with_capacity(rows.len());
        for (c, w) in col_ptr.windows(2).enumerate() {
            for &r in &rows[w[0]..w[1]] {
                out.push(sel.get(at(r), at(c))? * self.scale[r] * self.scale[c]);
            }
        }
        Some(out)
    }

    /// Solve `S X = B` in place; `b` holds `ncols` columns of length n, column-major.
    pub(crate) fn solve_in_place(&self, b: &mut [f64], ncols: usize) {
        let n = self.dim();
        if n == 0 || ncols == 0 {
            return;
        }
        assert_eq!(b.len(), n * ncols, "right side must be n × ncols");
        // S⁻¹ = D (DSD)⁻¹ D.
        for col in b.chunks_mut(n) {
            for (x, s) in col.iter_mut().zip(&self.scale) {
                *x *= s;
            }
        }
        {
            let mat = MatMut::from_column_major_slice_mut(&mut *b, n, ncols);
            let mut mem =
                MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(ncols, Par::Seq));
            LltRef::new(&self.symbolic, &self.l).solve_in_place_with_conj(
                Conj::No,
                mat,
                Par::Seq,
                MemStack::new(&mut mem),
            );
        }
        for col in b.chunks_mut(n) {
            for (x, s) in col.iter_mut().zip(&self.scale) {
                *x *= s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A banded SPD test matrix with a dense last column (like camera parameters in a strip): its
    /// pattern, the matrix on it and its entries as a function.
    fn matrix(n: usize) -> (Arc<Pattern>, SparseSym, impl Fn(usize, usize) -> f64) {
        let sets: Vec<Vec<usize>> = (0..n - 3).map(|k| vec![k, k + 1, k + 2, n - 1]).collect();
        let f = move |i: usize, j: usize| {
            let d = i.abs_diff(j);
            if i == j {
                10.0 + i as f64
            } else if d <= 2 || i == n - 1 || j == n - 1 {
                1.0 / (1.0 + (i + j) as f64)
            } else {
                0.0
            }
        };
        let p = Arc::new(Pattern::new(n, sets.iter().map(Vec::as_slice)));
        let mut a = SparseSym::zeros(p.clone());
        for c in 0..n {
            for &r in p.column(c) {
                a.add(r, c, f(r, c));
            }
        }
        (p, a, f)
    }

    #[test]
    fn solves_like_the_dense_factor_and_reuses_the_analysis() {
        let n = 40;
        let (p, a, f) = matrix(n);
        let mut cache = SymbolicCache::default();
        let fac = Factor::new(a.clone(), &mut cache).expect("positive definite");
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| f(i, j) * x[j]).sum())
            .collect();
        fac.solve_in_place(&mut b, 1);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-12, "i {i}: {} vs {}", b[i], x[i]);
        }
        // A second factorisation of the same pattern (a fresh Arc, equal contents) reuses the analysis.
        let again = SparseSym {
            pattern: Arc::new((*p).clone()),
            values: a.values.clone(),
        };
        Factor::new(again, &mut cache).expect("positive definite");
        assert_eq!(cache.analyses(), 1);
    }

    #[test]
    fn selected_inversion_matches_solves_with_unit_vectors() {
        // Long enough for many supernodes and an AMD permutation that is not the identity.
        let n = 300;
        let (p, a, _) = matrix(n);
        let fac = Factor::new(a, &mut SymbolicCache::default()).expect("positive definite");
        let col_ptr: Vec<usize> = (0..=n).map(|c| p.col_ptr[c]).collect();
        let sel = fac
            .inverse_on(&col_ptr, &p.row_idx)
            .expect("on the pattern");
        let mut worst = 0.0f64;
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            fac.solve_in_place(&mut e, 1);
            for (i, &r) in p.column(c).iter().enumerate() {
                let want = e[r];
                worst = worst.max((sel[p.col_ptr[c] + i] - want).abs() / e[c].abs());
            }
        }
        assert!(worst < 1e-12, "worst relative difference {worst:e}");
    }

    #[test]
    fn names_the_failing_pivot_in_the_original_order() {
        // Identity except an indefinite 2×2 coupling of columns 3 and 7.
        let n = 10;
        let p = Arc::new(Pattern::new(n, [&[3usize, 7][..]]));
        let mut a = SparseSym::zeros(p);
        for k in 0..n {
            a.add(k, k, 1.0);
        }
        a.add(7, 3, 2.0);
        let e = Factor::new(a, &mut SymbolicCache::default()).expect_err("indefinite");
        assert!(matches!(e, FactorError::Pivot(3 | 7)), "{e:?}");
    }
}
