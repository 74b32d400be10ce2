//! Selected inversion: the entries of `Z = (LLᵀ)⁻¹` on the pattern of the supernodal factor L only
//! (Takahashi, Fagan and Chen 1973, in the supernodal form of Lin et al. 2011, "SelInv"). The
//! cofactors the engine reports lie on the pattern of S (bundle.md §7.2), which L's pattern contains;
//! forming them by solves with every unit vector costs n solves (a dense n × n amount of work), this
//! costs about Σ (rows of a supernode)² × its width.
//!
//! From `Z L = L⁻ᵀ`, for the columns C of one supernode and its rows R below them (all after C):
//! `Z[R,C] = −Z[R,R] Y` and `Z[C,C] = L_CC⁻ᵀ L_CC⁻¹ − Yᵀ Z[R,C]` with `Y = L_RC L_CC⁻¹`. The rows R of
//! a supernode are pairwise coupled in L (they form a clique of the filled graph), so `Z[R,R]` is
//! already known when the supernodes are taken from the last one back.

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use nalgebra::DMatrix;

/// Z on the layout of L's values: per supernode a column-major `(k + r) × k` block (its k columns;
/// rows: its own k, then its r pattern rows); the `k × k` top is stored whole (both triangles).
pub(crate) struct Selected<'a> {
    sym: &'a SymbolicSupernodalCholesky<usize>,
    /// The supernode of each column.
    super_of: Vec<usize>,
    z: Vec<f64>,
}

impl<'a> Selected<'a> {
    /// Z from the numeric factor `l` of `sym`. `None` if the structure is not as expected (pattern
    /// rows unsorted or a pair missing), so that the caller falls back to solves.
    pub(crate) fn new(sym: &'a SymbolicSupernodalCholesky<usize>, l: &[f64]) -> Option<Self> {
        let ns = sym.n_supernodes();
        let mut super_of = vec![0; sym.nrows()];
        for s in 0..ns {
            let pattern = sym.supernode(s).pattern();
            if !pattern.is_sorted() {
                return None;
            }
            super_of[sym.supernode_begin()[s]..sym.supernode_end()[s]].fill(s);
        }
        let mut sel = Selected {
            sym,
            super_of,
            z: vec![0.0; l.len()],
        };
        for s in (0..ns).rev() {
            sel.supernode(s, l)?;
        }
        Some(sel)
    }

    /// Columns `begin..end`, pattern rows and the start of the values of supernode s.
    fn shape(&self, s: usize) -> (usize, usize, &'a [usize], usize) {
        let sym = self.sym;
        (
            sym.supernode_begin()[s],
            sym.supernode_end()[s],
            sym.supernode(s).pattern(),
            sym.col_ptr_for_val()[s],
        )
    }

    /// Z on the columns of supernode s, from Z on the later ones.
    fn supernode(&mut self, s: usize, l: &[f64]) -> Option<()> {
        let (b, e, pat, base) = self.shape(s);
        let (k, r) = (e - b, pat.len());
        let nr = k + r;
        let ls = &l[base..base + nr * k];
        let top = DMatrix::from_fn(k, k, |i, j| if i >= j { ls[j * nr + i] } else { 0.0 });
        let linv = top.solve_lower_triangular(&DMatrix::identity(k, k))?;
        let y = DMatrix::from_fn(r, k, |i, j| ls[j * nr + k + i]) * &linv;
        let mut zrr = DMatrix::zeros(r, r);
        for col in 0..r {
            for (row, v) in self.column_below(pat, col)?.into_iter().enumerate() {
                zrr[(col + row, col)] = v;
                zrr[(col, col + row)] = v;
            }
        }
        let zrc = -(zrr * &y);
        let zcc = linv.transpose() * &linv - y.transpose() * &zrc;
        let out = &mut self.z[base..base + nr * k];
        for j in 0..k {
            for i in 0..k {
                out[j * nr + i] = zcc[(i, j)];
            }
            for i in 0..r {
                out[j * nr + k + i] = zrc[(i, j)];
            }
        }
        Some(())
    }

    /// Z at `(pat[a], pat[col])` for `a = col..`, read from the supernode of column `pat[col]` (a
    /// walk along both sorted row lists).
    fn column_below(&self, pat: &[usize], col: usize) -> Option<Vec<f64>> {
        let c = pat[col];
        let (tb, te, tpat, tbase) = self.shape(self.super_of[c]);
        let nrt = te - tb + tpat.len();
        let start = tbase + (c - tb) * nrt;
        let mut q = 0;
        let mut out = Vec::with_capacity(pat.len() - col);
        for &g in &pat[col..] {
            let local = if g < te {
                g - tb
            } else {
                while q < tpat.len() && tpat[q] < g {
                    q += 1;
                }
                if tpat.get(q) != Some(&g) {
                    return None;
                }
                te - tb + q
            };
            out.push(self.z[start + local]);
        }
        Some(out)
    }

    /// `Z[i, j]` (permuted numbering) if the pair is on L's pattern.
    pub(crate) fn get(&self, i: usize, j: usize) -> Option<f64> {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let (tb, te, tpat, tbase) = self.shape(self.super_of[j]);
        let nrt = te - tb + tpat.len();
        let local = if i < te {
            i - tb
        } else {
            te - tb + tpat.binary_search(&i).ok()?
        };
        Some(self.z[tbase + (j - tb) * nrt + local])
    }
}
