//! A minimal datum in the reduced system and its projection onto inner constraints (bundle.md §5.6).
//!
//! A free network's N is singular along G (the similarity directions it cannot see). Holding d reduced
//! unknowns whose rows of G are independent (a photo's six parameters and one coordinate of a second
//! photo, say) removes the defect exactly: the held system gives a particular solution δ_p and a
//! generalised inverse Q_p, both with the memory of the reduced camera system. The inner-constraint
//! solution is their S-transformation (Baarda 1973; thesis 3.47–3.48):
//!
//! - δ = P δ_p and Q = P Q_p Pᵀ with P = I − G(HᵀG)⁻¹Hᵀ, so that Hᵀδ = 0 and HᵀQ = 0;
//! - with K = G(HᵀG)⁻¹ and W = Q_p H, Q = Q_p + U C Uᵀ where U = [K W] and C = [[HᵀW, −I], [−I, 0]],
//!   a rank-2d term added to every block the consumers read (Q11, Q12, Q22).
//!
//! This is the same Q as `(N + HHᵀ)⁻¹ − G(HᵀG)⁻¹(GᵀH)⁻¹Gᵀ` (§7.2) without the n × n matrix.

use nalgebra::DMatrix;

use super::normals::{Cofactors, Normals, Singular, Step};
use super::q22::LowRank;
use super::sparse::SymbolicCache;

/// Inner constraints to project onto: G (the defect directions) and H (the constrained rows), n × d.
#[derive(Debug, Clone, Copy)]
pub struct Projection<'a> {
    pub g: &'a DMatrix<f64>,
    pub h: &'a DMatrix<f64>,
}

impl Projection<'_> {
    /// K = G(HᵀG)⁻¹; `None` when HᵀG is singular (H does not fix the defect).
    fn k(&self) -> Option<DMatrix<f64>> {
        let htg = self.h.transpose() * self.g;
        htg.try_inverse().map(|inv| self.g * inv)
    }
}

fn flatten(step: &Step) -> Vec<f64> {
    step.dp
        .iter()
        .flat_map(|d| [d.x, d.y, d.z])
        .chain(step.d2.iter().copied())
        .collect()
}

fn unflatten(np: usize, d: &[f64]) -> Step {
    Step {
        dp: (0..np)
            .map(|j| nalgebra::Vector3::new(d[3 * j], d[3 * j + 1], d[3 * j + 2]))
            .collect(),
        d2: d[3 * np..].to_vec(),
    }
}

impl Normals {
    /// `(N + μD)δ = −u` with the `held` unknowns removed, then projected onto the inner constraints.
    pub fn solve_gauged(
        &self,
        mu: f64,
        cache: &mut SymbolicCache,
        held: &[usize],
        projection: Option<Projection<'_>>,
    ) -> Result<Step, Singular> {
        let step = self.solve_held(mu, cache, held)?;
        let Some(k) = projection.and_then(|p| p.k().map(|k| (k, p.h))) else {
            return Ok(step);
        };
        let (k, h) = k;
        let d = nalgebra::DVector::from_vec(flatten(&step));
        let d = &d - &k * (h.transpose() * &d);
        Ok(unflatten(self.np(), d.as_slice()))
    }

    /// The cofactors of the held system, projected onto the inner constraints (module doc).
    pub fn cofactors_gauged(
        &self,
        cache: &mut SymbolicCache,
        held: &[usize],
        projection: Option<Projection<'_>>,
    ) -> Result<Cofactors, Singular> {
        let Some((p, k)) = projection.and_then(|p| p.k().map(|k| (p, k))) else {
            return self.cofactors_held(cache, held);
        };
        let w = self.solve_columns_held(cache, held, p.h)?;
        let d = k.ncols();
        let m = p.h.transpose() * &w;
        let mut u = DMatrix::zeros(k.nrows(), 2 * d);
        u.columns_mut(0, d).copy_from(&k);
        u.columns_mut(d, d).copy_from(&w);
        let mut c = DMatrix::zeros(2 * d, 2 * d);
        c.view_mut((0, 0), (d, d)).copy_from(&m);
        for i in 0..d {
            c[(i, d + i)] = -1.0;
            c[(d + i, i)] = -1.0;
        }
        let mut q = self.cofactors_held(cache, held)?;
        q.add_low_rank(self.np(), &u, &c);
        Ok(q)
    }
}

impl Cofactors {
    /// Q += U C Uᵀ on every stored block (U: n × r over all unknowns, points first).
    fn add_low_rank(&mut self, np: usize, u: &DMatrix<f64>, c: &DMatrix<f64>) {
        let r = u.ncols();
        let u2 = u.rows(3 * np, u.nrows() - 3 * np).into_owned();
        let uc = u * c;
        for j in 0..np {
            let uj = u.rows(3 * j, 3);
            let ucj = uc.rows(3 * j, 3);
            let add11 = ucj * uj.transpose();
            self.q11[j] += nalgebra::Matrix3::from_fn(|a, b| add11[(a, b)]);
            let cols = self.q12_cols[j].clone();
            let u2c = DMatrix::from_fn(cols.len(), r, |z, x| u2[(cols[z], x)]);
            self.q12[j] += ucj * u2c.transpose();
        }
        self.add_joint_low_rank(np, u, &u2, c);
        self.q22.add_low_rank(LowRank {
            u: u2,
            c: c.clone(),
        });
    }
}
