//! Normal equations, reduced normals and cofactors (bundle.md §5.1–5.3, §7.2).
//!
//! `N = AᵀPA + P°`, `u = AᵀPw + P°w°` (3.4–3.11; the printed right side of (3.11) repeats `AᵀPA`),
//! ordered points first, then the reduced parameters, which gives the arrow structure. N11 is one 3×3
//! block per point; N12 is kept per point over the columns that point touches. N22 and S are dense
//! row-major up to [`DENSE_MAX`] reduced unknowns and on their pattern above (§5.3, `sparse.rs`).

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::cholesky::Cholesky;
use super::lm::damping_diagonal;
use super::plan::Plan;
pub use super::plan::Storage;
use super::q22::{Q22, SparseInverse};
use super::sparse::{Factor, FactorError, SparseSym, SymbolicCache};
use crate::observations::Row;

/// The largest reduced system factorised densely (§5.3: "dense LLT when dim S ≤ 3000").
pub(crate) const DENSE_MAX: usize = 3000;

/// `[solver] linear_solver` (§8): which Cholesky factorises the reduced normals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// Dense up to [`DENSE_MAX`] reduced unknowns, sparse above (§5.3).
    #[default]
    Auto,
    Dense,
    Sparse,
}

impl LinearSolver {
    /// The storage for `n2` reduced unknowns.
    pub(crate) fn storage(self, n2: usize) -> Storage {
        match self {
            LinearSolver::Dense => Storage::Dense,
            LinearSolver::Sparse => Storage::Sparse,
            LinearSolver::Auto if n2 <= DENSE_MAX => Storage::Dense,
            LinearSolver::Auto => Storage::Sparse,
        }
    }
}

/// N22: row-major n2×n2 (full), or its lower triangle on the pattern of S.
#[derive(Debug, Clone)]
pub(crate) enum N22 {
    Dense(Vec<f64>),
    Sparse(SparseSym),
}

/// Assembled normal equations.
#[derive(Debug, Clone)]
pub struct Normals {
    pub(crate) n2: usize,
    pub(crate) v: Vec<Matrix3<f64>>,
    pub(crate) u1: Vec<Vector3<f64>>,
    /// Per point `N12_j` column by column, on the columns `plan.n12_cols[j]`.
    pub(crate) n12: Vec<Vec<Vector3<f64>>>,
    pub(crate) n22: N22,
    pub(crate) u2: Vec<f64>,
    /// The structure the values were placed by (shared by every assembly of one solve).
    pub(crate) plan: Arc<Plan>,
}

/// Which unknown failed to factorise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Singular {
    /// The 3×3 block of an unknown point (§5.2: dropped through §7.6).
    Point(usize),
    /// A reduced-system pivot (§5.3: named in the error).
    Reduced(usize),
    /// The sparse factorisation ran out of memory or index range.
    Resources(faer::sparse::FaerError),
}

impl From<FactorError> for Singular {
    fn from(e: FactorError) -> Self {
        match e {
            FactorError::Pivot(k) => Singular::Reduced(k),
            FactorError::Resources(r) => Singular::Resources(r),
        }
    }
}

/// `N11⁻¹` per point, the factorised reduced matrix and its right side.
type Eliminated = (Vec<Matrix3<f64>>, Reduced, Vec<f64>);

/// The factorised reduced matrix of either path.
enum Reduced {
    Dense(Cholesky, Vec<f64>),
    Sparse(Factor),
}

impl Reduced {
    fn solve_in_place(&self, b: &mut [f64]) {
        match self {
            Reduced::Dense(ch, scale) => {
                for (x, s) in b.iter_mut().zip(scale) {
                    *x *= s;
                }
                ch.solve_in_place(b);
                for (x, s) in b.iter_mut().zip(scale) {
                    *x *= s;
                }
            }
            Reduced::Sparse(f) => f.solve_in_place(b, 1),
        }
    }
}

/// A solution increment.
#[derive(Debug, Clone)]
pub struct Step {
    pub dp: Vec<Vector3<f64>>,
    pub d2: Vec<f64>,
}

/// Dense assembly (tests, BAL-sized systems); see [`assemble_with`].
pub fn assemble(rows: &[Row], np: usize, n2: usize) -> Normals {
    assemble_with(rows, np, n2, Storage::Dense)
}

/// Assemble the normals with N22 stored as `storage` says: the sparse path never holds an n2×n2 array
/// (§5.1 "no full N for large problems", §5.3).
pub fn assemble_with(rows: &[Row], np: usize, n2: usize, storage: Storage) -> Normals {
    assemble_planned(rows, Arc::new(Plan::new(rows, np, n2, storage)))
}

/// Assemble by a [`Plan`] made for these rows' structure: each product is added at its planned place.
pub(crate) fn assemble_planned(rows: &[Row], plan: Arc<Plan>) -> Normals {
    let (np, n2) = (plan.np, plan.n2);
    let mut n = Normals {
        n2,
        v: vec![Matrix3::zeros(); np],
        u1: vec![Vector3::zeros(); np],
        n12: plan
            .n12_cols
            .iter()
            .map(|c| vec![Vector3::zeros(); c.len()])
            .collect(),
        n22: N22::Dense(Vec::new()),
        u2: vec![0.0; n2],
        plan: plan.clone(),
    };
    let mut dense = match plan.storage {
        Storage::Dense => vec![0.0; n2 * n2],
        Storage::Sparse => Vec::new(),
    };
    let mut sparse = plan.pattern.clone().map(SparseSym::zeros);
    // P·a_c of one row, reused from row to row.
    let mut pa: Vec<Vector3<f64>> = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let m = row.m;
        let pw = row.weight * row.w;
        pa.clear();
        pa.extend(row.j2.iter().map(|a| row.weight * a));
        for (x, &c) in row.cols.iter().enumerate() {
            n.u2[c] += (0..m).map(|k| row.j2[x][k] * pw[k]).sum::<f64>();
        }
        if let Some(s) = &mut sparse {
            // Lower triangle, x-major over the pairs with d ≥ c: the order the plan placed them in.
            let mut at = plan.row_pos(i).iter();
            for (x, &c) in row.cols.iter().enumerate() {
                for (y, _) in row.cols.iter().enumerate().filter(|&(_, &d)| d >= c) {
                    if let Some(&p) = at.next() {
                        s.values[p] += (0..m).map(|k| row.j2[x][k] * pa[y][k]).sum::<f64>();
                    }
                }
            }
        } else {
            for (x, &c) in row.cols.iter().enumerate() {
                for (y, &d) in row.cols.iter().enumerate() {
                    dense[c * n2 + d] += (0..m).map(|k| row.j2[x][k] * pa[y][k]).sum::<f64>();
                }
            }
        }
        if let Some(j) = row.point {
            let jpt = row.jp.transpose();
            n.v[j] += jpt * row.weight * row.jp;
            n.u1[j] += jpt * pw;
            for (x, &at) in plan.row_n12(i).iter().enumerate() {
                n.n12[j][at] += jpt * pa[x];
            }
        }
    }
    n.n22 = match sparse {
        Some(s) => N22::Sparse(s),
        None => N22::Dense(dense),
    };
    n
}

fn damp3(v: &Matrix3<f64>, mu: f64) -> Matrix3<f64> {
    let mut d = *v;
    for k in 0..3 {
        d[(k, k)] += mu * damping_diagonal(v[(k, k)]);
    }
    d
}

fn invert_point(v: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let inv = v.cholesky()?.inverse();
    // Condition > 1e12 counts as singular (§5.2); ‖V‖_F‖V⁻¹‖_F bounds the 2-norm condition within √3².
    let cond = v.norm() * inv.norm();
    if !(cond.is_finite() && cond < 1e12) {
        return None;
    }
    Some(inv)
}

impl Normals {
    pub(crate) fn np(&self) -> usize {
        self.v.len()
    }

    pub fn storage(&self) -> Storage {
        match self.n22 {
            N22::Dense(_) => Storage::Dense,
            N22::Sparse(_) => Storage::Sparse,
        }
    }

    /// `N22[a, b]` on either storage.
    pub(crate) fn n22(&self, a: usize, b: usize) -> f64 {
        match &self.n22 {
            N22::Dense(m) => m[a * self.n2 + b],
            N22::Sparse(m) => m.get(a, b),
        }
    }

    /// Eliminate the points (§5.2): `N11,j⁻¹` of the damped blocks, `rhs += N21N11⁻¹u1` (rhs starts at
    /// −u2) and, per point column c, `sub(c, cols, N12_j, N11,j⁻¹N12_j[c])` to subtract that row of
    /// `N21N11⁻¹N12`.
    fn eliminate(
        &self,
        mu: f64,
        rhs: &mut [f64],
        mut sub: impl FnMut(usize, &[usize], &[[f64; 3]], [f64; 3]),
    ) -> Result<Vec<Matrix3<f64>>, Singular> {
        let mut vinv = Vec::with_capacity(self.np());
        for j in 0..self.np() {
            let vi = invert_point(&damp3(&self.v[j], mu)).ok_or(Singular::Point(j))?;
            let cols = &self.plan.n12_cols[j];
            // Plain arrays in the O(cols²) loop: it dominates the reduction.
            let y: Vec<[f64; 3]> = self.n12[j].iter().map(|c| (vi * c).into()).collect();
            let b: Vec<[f64; 3]> = self.n12[j].iter().map(|c| (*c).into()).collect();
            let u1: [f64; 3] = self.u1[j].into();
            for (x, &c) in cols.iter().enumerate() {
                let yx = y[x];
                rhs[c] += yx[0] * u1[0] + yx[1] * u1[1] + yx[2] * u1[2];
                sub(c, cols, &b, yx);
            }
            vinv.push(vi);
        }
        Ok(vinv)
    }

    /// The reduced system `S = N22 − N21N11⁻¹N12` (§5.2), damped by μ (§5.4: D from diag N22), factorised
    /// with Jacobi scaling (§2.2: the r⁴, r⁶ columns reach 1e12–1e18); with `N11⁻¹` and the right side.
    ///
    /// The `held` reduced unknowns (a minimal datum, §5.6) are removed exactly: their rows and columns
    /// of S become those of the identity and their right side 0, so their step is 0 and the others
    /// solve the system without them.
    fn reduce(
        &self,
        mu: f64,
        cache: &mut SymbolicCache,
        held: &[usize],
    ) -> Result<Eliminated, Singular> {
        let n2 = self.n2;
        let mut rhs: Vec<f64> = self.u2.iter().map(|x| -x).collect();
        for &c in held {
            rhs[c] = 0.0;
        }
        match &self.n22 {
            // No reduced unknowns: nothing to factorise (the empty dense factor solves nothing).
            N22::Sparse(_) if n2 == 0 => {
                let vinv = self.eliminate(mu, &mut rhs, |_, _, _, _| {})?;
                let (ch, scale) = factor_scaled(0, Vec::new())?;
                Ok((vinv, Reduced::Dense(ch, scale), rhs))
            }
            N22::Dense(n22) => {
                let mut s = n22.clone();
                for k in 0..n2 {
                    s[k * n2 + k] += mu * damping_diagonal(n22[k * n2 + k]);
                }
                let vinv = self.eliminate(mu, &mut rhs, |c, cols, b, yx| {
                    let row = &mut s[c * n2..(c + 1) * n2];
                    for (bz, &d) in b.iter().zip(cols) {
                        row[d] -= yx[0] * bz[0] + yx[1] * bz[1] + yx[2] * bz[2];
                    }
                })?;
                hold_dense(&mut s, n2, held, &mut rhs);
                let (ch, scale) = factor_scaled(n2, s)?;
                Ok((vinv, Reduced::Dense(ch, scale), rhs))
            }
            N22::Sparse(n22) => {
                let mut s = n22.clone();
                for k in 0..n2 {
                    let at = s.pattern.diagonal(k);
                    s.values[at] += mu * damping_diagonal(n22.values[at]);
                }
                // The plan's point positions run in the order of the elimination: point by point,
                // x-major over the pairs (d, c) with d ≥ c (the pair (c, d) comes with column d).
                let mut at = self.plan.point_pos.iter();
                let vinv = self.eliminate(mu, &mut rhs, |c, cols, b, yx| {
                    for (bz, _) in b.iter().zip(cols).filter(|&(_, &d)| d >= c) {
                        if let Some(&p) = at.next() {
                            s.values[p] -= yx[0] * bz[0] + yx[1] * bz[1] + yx[2] * bz[2];
                        }
                    }
                })?;
                hold_sparse(&mut s, held, &mut rhs);
                Ok((vinv, Reduced::Sparse(Factor::new(s, cache)?), rhs))
            }
        }
    }

    /// `(N + μD)δ = −u` by reduced normals (§5.2), with a fresh symbolic analysis on the sparse path.
    pub fn solve(&self, mu: f64) -> Result<Step, Singular> {
        self.solve_with(mu, &mut SymbolicCache::default())
    }

    /// `(N + μD)δ = −u` by reduced normals, keeping the sparse symbolic analysis in `cache` (§5.3).
    pub fn solve_with(&self, mu: f64, cache: &mut SymbolicCache) -> Result<Step, Singular> {
        self.solve_held(mu, cache, &[])
    }

    /// `(N + μD)δ = −u` with the `held` reduced unknowns removed (their δ is 0).
    pub(crate) fn solve_held(
        &self,
        mu: f64,
        cache: &mut SymbolicCache,
        held: &[usize],
    ) -> Result<Step, Singular> {
        let (vinv, reduced, mut rhs) = self.reduce(mu, cache, held)?;
        reduced.solve_in_place(&mut rhs);
        Ok(self.back_substitute(&vinv, rhs))
    }

    /// `X = N_h⁺ B` for right sides given as full-length columns (points first), where `N_h⁺` is the
    /// inverse of N with the `held` unknowns removed (zero rows and columns there): the generalised
    /// inverse of a minimal datum (§5.6). Memory is that of the reduced system.
    pub(crate) fn solve_columns_held(
        &self,
        cache: &mut SymbolicCache,
        held: &[usize],
        b: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, Singular> {
        let (np, n2) = (self.np(), self.n2);
        let (vinv, reduced, _) = self.reduce(0.0, cache, held)?;
        let mut x = DMatrix::zeros(b.nrows(), b.ncols());
        for col in 0..b.ncols() {
            let b1 =
                |j: usize| Vector3::new(b[(3 * j, col)], b[(3 * j + 1, col)], b[(3 * j + 2, col)]);
            // Reduced right side b2 − N21 N11⁻¹ b1, then δ1 = N11⁻¹(b1 − N12 δ2) (§5.2).
            let mut r: Vec<f64> = (0..n2).map(|a| b[(3 * np + a, col)]).collect();
            for j in 0..np {
                let y = vinv[j] * b1(j);
                for (z, &c) in self.plan.n12_cols[j].iter().enumerate() {
                    r[c] -= self.n12[j][z].dot(&y);
                }
            }
            for &c in held {
                r[c] = 0.0;
            }
            reduced.solve_in_place(&mut r);
            for &c in held {
                r[c] = 0.0;
            }
            for j in 0..np {
                let mut t = b1(j);
                for (z, &c) in self.plan.n12_cols[j].iter().enumerate() {
                    t -= self.n12[j][z] * r[c];
                }
                let xj = vinv[j] * t;
                for k in 0..3 {
                    x[(3 * j + k, col)] = xj[k];
                }
            }
            for (a, v) in r.iter().enumerate() {
                x[(3 * np + a, col)] = *v;
            }
        }
        Ok(x)
    }

    /// `N x` without forming N (points first): the datum's defect test needs `GᵀNG` only.
    pub(crate) fn times(&self, x: &[f64]) -> Vec<f64> {
        let np = self.np();
        let mut y = vec![0.0; x.len()];
        let x2 = &x[3 * np..];
        for j in 0..np {
            let xj = Vector3::new(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
            let mut yj = self.v[j] * xj;
            for (z, &c) in self.plan.n12_cols[j].iter().enumerate() {
                yj += self.n12[j][z] * x2[c];
                y[3 * np + c] += self.n12[j][z].dot(&xj);
            }
            for k in 0..3 {
                y[3 * j + k] += yj[k];
            }
        }
        let n2 = self.n2;
        match &self.n22 {
            N22::Dense(m) => {
                for a in 0..n2 {
                    y[3 * np + a] += (0..n2).map(|b| m[a * n2 + b] * x2[b]).sum::<f64>();
                }
            }
            N22::Sparse(m) => {
                for c in 0..n2 {
                    let at = m.pattern.diagonal(c);
                    for (i, &r) in m.pattern.column(c).iter().enumerate() {
                        let v = m.values[at + i];
                        y[3 * np + r] += v * x2[c];
                        if r != c {
                            y[3 * np + c] += v * x2[r];
                        }
                    }
                }
            }
        }
        y
    }

    /// The diagonal of N (points first).
    pub(crate) fn diagonal(&self) -> Vec<f64> {
        let mut d: Vec<f64> = self
            .v
            .iter()
            .flat_map(|v| [v[(0, 0)], v[(1, 1)], v[(2, 2)]])
            .collect();
        d.extend((0..self.n2).map(|k| self.n22(k, k)));
        d
    }

    /// `δ1 = −N11⁻¹(u1 + N12δ2)` (§5.2).
    fn back_substitute(&self, vinv: &[Matrix3<f64>], d2: Vec<f64>) -> Step {
        let dp = (0..self.np())
            .map(|j| {
                let mut t = -self.u1[j];
                for (x, &c) in self.plan.n12_cols[j].iter().enumerate() {
                    t -= self.n12[j][x] * d2[c];
                }
                vinv[j] * t
            })
            .collect();
        Step { dp, d2 }
    }

    /// The full normal matrix, dense (points first), for the inner-constraint path and tests.
    pub fn dense(&self) -> (DMatrix<f64>, Vec<f64>) {
        let np = self.np();
        let n = 3 * np + self.n2;
        let mut m = DMatrix::zeros(n, n);
        let mut u = vec![0.0; n];
        for j in 0..np {
            m.fixed_view_mut::<3, 3>(3 * j, 3 * j).copy_from(&self.v[j]);
            for k in 0..3 {
                u[3 * j + k] = self.u1[j][k];
            }
            for (x, &c) in self.plan.n12_cols[j].iter().enumerate() {
                for k in 0..3 {
                    m[(3 * j + k, 3 * np + c)] = self.n12[j][x][k];
                    m[(3 * np + c, 3 * j + k)] = self.n12[j][x][k];
                }
            }
        }
        for a in 0..self.n2 {
            u[3 * np + a] = self.u2[a];
            for b in 0..self.n2 {
                m[(3 * np + a, 3 * np + b)] = self.n22(a, b);
            }
        }
        (m, u)
    }

    /// Cofactors on the Schur path (§7.2), with a fresh symbolic analysis on the sparse path.
    pub fn cofactors(&self) -> Result<Cofactors, Singular> {
        self.cofactors_with(&mut SymbolicCache::default())
    }

    /// Cofactors on the Schur path (§7.2): `Q22 = S⁻¹`, `Q12 = −N11⁻¹N12Q22`,
    /// `Q11,j = N11,j⁻¹ + N11,j⁻¹N12,jQ22N21,jN11,j⁻¹`. Q22 is dense on the dense path and on the pattern
    /// of S (block solves) on the sparse one; Q12 is kept on the columns each point touches, all that
    /// `AQAᵀ` reads.
    pub fn cofactors_with(&self, cache: &mut SymbolicCache) -> Result<Cofactors, Singular> {
        self.cofactors_held(cache, &[])
    }

    /// Cofactors with the `held` reduced unknowns removed: their rows and columns of Q are 0 (the
    /// generalised inverse of a minimal datum, §5.6).
    pub(crate) fn cofactors_held(
        &self,
        cache: &mut SymbolicCache,
        held: &[usize],
    ) -> Result<Cofactors, Singular> {
        let n2 = self.n2;
        let (vinv, q22) = if n2 == 0 {
            let vinv = self.eliminate(0.0, &mut [], |_, _, _, _| {})?;
            (vinv, Q22::Dense(DMatrix::zeros(0, 0)))
        } else {
            match self.reduce(0.0, cache, held)? {
                (vinv, Reduced::Dense(ch, scale), _) => {
                    let inv = ch.inverse();
                    let mut q =
                        DMatrix::from_fn(n2, n2, |a, b| inv[a * n2 + b] * scale[a] * scale[b]);
                    for &c in held {
                        q.row_mut(c).fill(0.0);
                        q.column_mut(c).fill(0.0);
                    }
                    (vinv, Q22::Dense(q))
                }
                (vinv, Reduced::Sparse(f), _) => {
                    let N22::Sparse(s) = &self.n22 else {
                        unreachable!("a sparse factor comes from a sparse N22")
                    };
                    let pattern = s.pattern.clone();
                    (
                        vinv,
                        Q22::Sparse(SparseInverse::on_pattern(f, &pattern, held)),
                    )
                }
            }
        };
        let mut q11 = Vec::with_capacity(self.np());
        let mut q12 = Vec::with_capacity(self.np());
        for j in 0..self.np() {
            // T = N11⁻¹ N12_j is non-zero only on the point's columns: (TQ22)[:, d] = Σ_c t_c q22[c, d].
            let cols = &self.plan.n12_cols[j];
            let k = cols.len();
            let t: Vec<[f64; 3]> = self.n12[j].iter().map(|c| (vinv[j] * c).into()).collect();
            let qb: Vec<f64> = (0..k * k)
                .map(|i| q22[(cols[i / k], cols[i % k])])
                .collect();
            let mut tq = DMatrix::zeros(3, k);
            for x in 0..k {
                for z in 0..k {
                    let q = qb[x * k + z];
                    for r in 0..3 {
                        tq[(r, z)] += t[x][r] * q;
                    }
                }
            }
            let mut b = vinv[j];
            for (x, tx) in t.iter().enumerate() {
                for r in 0..3 {
                    for c in 0..3 {
                        b[(r, c)] += tq[(r, x)] * tx[c];
                    }
                }
            }
            q11.push(b);
            q12.push(-tq);
        }
        Ok(Cofactors {
            q22,
            q11,
            q12,
            q12_cols: self.plan.n12_cols.clone(),
            t: Some(t_all(self, &vinv)),
            joint_low_rank: None,
        })
    }
}

/// Remove the `held` unknowns from a dense row-major S (see [`Normals::reduce`]).
fn hold_dense(s: &mut [f64], n2: usize, held: &[usize], rhs: &mut [f64]) {
    for &c in held {
        for k in 0..n2 {
            s[c * n2 + k] = 0.0;
            s[k * n2 + c] = 0.0;
        }
        s[c * n2 + c] = 1.0;
        rhs[c] = 0.0;
    }
}

/// Remove the `held` unknowns from a sparse S (lower triangle on its pattern).
fn hold_sparse(s: &mut SparseSym, held: &[usize], rhs: &mut [f64]) {
    for &c in held {
        for k in 0..s.pattern.dim() {
            if let Some(p) = s.pattern.position(c, k) {
                s.values[p] = 0.0;
            }
        }
        let at = s.pattern.diagonal(c);
        s.values[at] = 1.0;
        rhs[c] = 0.0;
    }
}

/// Cholesky of `D A D` with `D = diag(1/√A_ii)`; returns the factor and D.
fn factor_scaled(n: usize, mut a: Vec<f64>) -> Result<(Cholesky, Vec<f64>), Singular> {
    let mut scale = vec![1.0; n];
    for k in 0..n {
        let d = a[k * n + k];
        if d.is_nan() || d <= 0.0 {
            return Err(Singular::Reduced(k));
        }
        scale[k] = 1.0 / d.sqrt();
    }
    for i in 0..n {
        for j in 0..=i {
            a[i * n + j] *= scale[i] * scale[j];
        }
        for j in i + 1..n {
            a[i * n + j] = 0.0;
        }
    }
    let ch = Cholesky::factor(n, a).map_err(|e| Singular::Reduced(e.index))?;
    Ok((ch, scale))
}

/// `(N11,j⁻¹, N11,j⁻¹N12,j)` per point, kept for the joint point cofactor.
fn t_all(n: &Normals, vinv: &[Matrix3<f64>]) -> PointReduction {
    (0..n.np())
        .map(|j| {
            (
                vinv[j],
                n.plan.n12_cols[j].clone(),
                n.n12[j].iter().map(|c| vinv[j] * c).collect(),
            )
        })
        .collect()
}

type PointReduction = Vec<(Matrix3<f64>, Vec<usize>, Vec<Vector3<f64>>)>;

/// Parameter cofactors needed for reporting and reliability (§7.2, §7.3).
#[derive(Debug, Clone)]
pub struct Cofactors {
    pub q22: Q22,
    pub q11: Vec<Matrix3<f64>>,
    /// `Q12,j` (3 × k) on the k reduced columns point j touches (`q12_cols[j]`): `AQAᵀ` of a row of
    /// point j reads no other column.
    pub(crate) q12: Vec<DMatrix<f64>>,
    pub(crate) q12_cols: Vec<Vec<usize>>,
    t: Option<PointReduction>,
    /// `(A, B, C)`: the joint point cofactor gains `A C Aᵀ − B C Bᵀ` (a projected minimal datum:
    /// `gauge.rs`; B = T U2 undoes the term Q22 already holds).
    joint_low_rank: Option<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)>,
}

impl Cofactors {
    /// `Q12,j` on the reduced columns point j touches, and those columns.
    pub fn q12(&self, j: usize) -> (&[usize], &DMatrix<f64>) {
        (&self.q12_cols[j], &self.q12[j])
    }

    /// The joint cofactor of all unknown points (3np × 3np): `blockdiag(N11⁻¹) + T Q22 Tᵀ` with
    /// `T_j = N11,j⁻¹N12,j` on the Schur path. `Q22 Tᵀ` is formed by solves with S (a block of columns
    /// at a time on the sparse path), never from a full Q22 there.
    pub fn joint_points(&self) -> DMatrix<f64> {
        let mut q = self.joint_points_held();
        if let Some((a, b, c)) = &self.joint_low_rank {
            q += a * c * a.transpose() - b * c * b.transpose();
        }
        q
    }

    fn joint_points_held(&self) -> DMatrix<f64> {
        let t = self.t.as_ref().map_or(&[][..], |t| &t[..]);
        let np = t.len();
        let n2 = self.q22.nrows();
        let mut q = DMatrix::zeros(3 * np, 3 * np);
        for (j, (vinv, _, _)) in t.iter().enumerate() {
            q.fixed_view_mut::<3, 3>(3 * j, 3 * j).copy_from(vinv);
        }
        if n2 == 0 {
            return q;
        }
        // Columns of Tᵀ, 64 at a time: X = Q22 Tᵀ[:, block], then q[:, block] += T X.
        let cols: Vec<(usize, usize)> = (0..np).flat_map(|j| (0..3).map(move |k| (j, k))).collect();
        for (b, chunk) in cols.chunks(64).enumerate() {
            let mut x = vec![0.0; n2 * chunk.len()];
            for (z, &(j, k)) in chunk.iter().enumerate() {
                let (_, cj, tc) = &t[j];
                for (y, &c) in cj.iter().enumerate() {
                    x[z * n2 + c] += tc[y][k];
                }
            }
            self.q22.apply_in_place(&mut x, chunk.len());
            for (i, (_, ci, ti)) in t.iter().enumerate() {
                for z in 0..chunk.len() {
                    let col = &x[z * n2..(z + 1) * n2];
                    for r in 0..3 {
                        let s: f64 = ci.iter().zip(ti).map(|(&c, tv)| tv[r] * col[c]).sum();
                        q[(3 * i + r, 64 * b + z)] += s;
                    }
                }
            }
        }
        q
    }

    /// Record the low-rank term of a projected minimal datum for [`Cofactors::joint_points`]; `u2` is
    /// U's reduced rows, which Q22 has already received.
    pub(crate) fn add_joint_low_rank(
        &mut self,
        np: usize,
        u: &DMatrix<f64>,
        u2: &DMatrix<f64>,
        c: &DMatrix<f64>,
    ) {
        let r = u.ncols();
        let a = u.rows(0, 3 * np).into_owned();
        let mut b = DMatrix::zeros(3 * np, r);
        if let Some(t) = &self.t {
            for (j, (_, cols, tc)) in t.iter().enumerate() {
                for (z, &col) in cols.iter().enumerate() {
                    for x in 0..r {
                        for k in 0..3 {
                            b[(3 * j + k, x)] += tc[z][k] * u2[(col, x)];
                        }
                    }
                }
            }
        }
        self.joint_low_rank = Some((a, b, c.clone()));
    }

    /// `A Q Aᵀ` of one row (upper-left m×m). The row's block of Q22 is read once.
    pub fn aqa(&self, row: &Row) -> Matrix3<f64> {
        let m = row.m;
        let k = row.cols.len();
        let qb: Vec<f64> = (0..k * k)
            .map(|i| self.q22[(row.cols[i / k], row.cols[i % k])])
            .collect();
        // Q12,j's columns of this row's reduced columns (a row's columns are among its point's).
        let q12: Option<(usize, Vec<Vector3<f64>>)> = row.point.map(|j| {
            let cols = &self.q12_cols[j];
            let cs = row
                .cols
                .iter()
                .map(|c| {
                    cols.iter()
                        .position(|e| e == c)
                        .map_or_else(Vector3::zeros, |z| {
                            self.q12[j].fixed_view::<3, 1>(0, z).into_owned()
                        })
                })
                .collect();
            (j, cs)
        });
        let mut out = Matrix3::zeros();
        for a in 0..m {
            for b in 0..m {
                let mut s = 0.0;
                for x in 0..k {
                    for y in 0..k {
                        s += row.j2[x][a] * qb[x * k + y] * row.j2[y][b];
                    }
                }
                if let Some((j, q12)) = &q12 {
                    let jpa = row.jp.row(a);
                    let jpb = row.jp.row(b);
                    s += (jpa * self.q11[*j] * jpb.transpose())[(0, 0)];
                    for (y, q) in q12.iter().enumerate() {
                        s += (jpa * q)[(0, 0)] * row.j2[y][b];
                    }
                    for (x, q) in q12.iter().enumerate() {
                        s += row.j2[x][a] * (jpb * q)[(0, 0)];
                    }
                }
                out[(a, b)] = s;
            }
        }
        out
    }
}
