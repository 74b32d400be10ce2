//! Pre-analysis: each observation's share of the adjusted points' covariance (the error budget of
//! survey planning).
//!
//! The least-squares estimate is `x̂ = −Q Aᵀ P w` with `Q = N⁻¹ = (Σ_r A_rᵀ P_r A_r)⁻¹`, so the noise
//! of row r with covariance `C_r = P_r⁻¹` reaches the unknowns through the gain `G_r = Q A_rᵀ P_r`
//! and adds `G_r C_r G_rᵀ = Q A_rᵀ P_r A_r Q` to their covariance. Summed over the rows that is
//! `Q N Q = Q`: the shares add up exactly to the cofactor matrix the adjustment reports, and each is
//! the covariance the points would have if that row alone were noisy while the weights stay those of
//! the whole design (Förstner & Wrobel 2016, *Photogrammetric Computer Vision*, §4.6.2, the
//! "sensitivity" of an estimate to groups of observations; Mikhail 1976, §6.6, propagation through
//! the estimator). Within a row, component c's own variance gives `g_c C_cc g_cᵀ`; what the
//! correlations between a row's components add is returned apart (`component = None`).

use nalgebra::{DMatrix, Matrix3};

use crate::adjust::{Solution, linearise_all};
use crate::observations::Kind;
use crate::params::PointUnknown;
use crate::problem::Network;

/// What one observation component (or a row's correlations) adds to the points' covariance.
#[derive(Debug, Clone)]
pub struct Share {
    pub kind: Kind,
    /// The row's component (0, 1, 2 in the observation's own order: GPS E N U or X Y Z, attitude
    /// roll pitch yaw, image x y); `None`: the terms of the correlations between its components.
    pub component: Option<usize>,
    /// Per requested point (in the order asked), the added unscaled cofactor [m²].
    pub points: Vec<Matrix3<f64>>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BudgetError {
    #[error(
        "the network's datum is not defined by its observations (defect {0}): a free network's covariance depends on its gauge, so it has no budget"
    )]
    FreeNetwork(usize),
    #[error("point {0} is no unknown point of the adjustment")]
    NotUnknown(String),
    #[error(
        "the normal matrix is not positive definite: the design does not determine every unknown"
    )]
    Singular,
}

/// The joint cofactor of the requested points and each observation component's share of it.
#[derive(Debug, Clone)]
pub struct Budget {
    /// 3k × 3k, the points in the order asked, X Y Z each [m²]: what a control point added later
    /// updates (a rank-3 correction, no new adjustment).
    pub joint: DMatrix<f64>,
    pub shares: Vec<Share>,
}

/// The joint cofactor of the network points `points` (their indices in `net.points`) and the share of
/// every observation component in it, at the adjusted `net` of `solution`.
pub fn variance_budget(
    net: &Network,
    solution: &Solution,
    points: &[usize],
) -> Result<Budget, BudgetError> {
    if solution.defect > 0 || !solution.held.is_empty() || solution.inner.is_some() {
        return Err(BudgetError::FreeNetwork(solution.defect));
    }
    let layout = &solution.layout;
    let np = layout.unknown_points.len();
    let n = 3 * np + layout.n2;
    let rows = linearise_all(net, layout);
    // Each row as (dense columns, its m × columns Jacobian).
    let blocks: Vec<(Vec<usize>, DMatrix<f64>)> = rows
        .iter()
        .map(|r| {
            let mut idx = Vec::new();
            let mut cols: Vec<Vec<f64>> = Vec::new();
            if let Some(u) = r.point {
                for k in 0..3 {
                    idx.push(3 * u + k);
                    cols.push((0..r.m).map(|a| r.jp[(a, k)]).collect());
                }
            }
            for (x, &c) in r.cols.iter().enumerate() {
                idx.push(3 * np + c);
                cols.push((0..r.m).map(|a| r.j2[x][a]).collect());
            }
            let j = DMatrix::from_fn(r.m, idx.len(), |a, b| cols[b][a]);
            (idx, j)
        })
        .collect();
    let mut normal = DMatrix::<f64>::zeros(n, n);
    for (r, (idx, j)) in rows.iter().zip(&blocks) {
        let p = r.weight.view((0, 0), (r.m, r.m)).into_owned();
        let local = j.transpose() * &p * j;
        for (a, &ia) in idx.iter().enumerate() {
            for (b, &ib) in idx.iter().enumerate() {
                normal[(ia, ib)] += local[(a, b)];
            }
        }
    }
    let q = normal.cholesky().ok_or(BudgetError::Singular)?.inverse();
    // The dense rows of each requested point's three unknowns.
    let at: Vec<usize> = points
        .iter()
        .map(|&j| {
            layout
                .point_unknowns()
                .find(|(p, _)| *p == j)
                .map(|(_, at)| match at {
                    PointUnknown::Eliminated(u) => 3 * u,
                    PointUnknown::Reduced(c) => 3 * np + c,
                })
                .ok_or_else(|| BudgetError::NotUnknown(net.points[j].id.clone()))
        })
        .collect::<Result<_, _>>()?;
    let joint = DMatrix::from_fn(3 * at.len(), 3 * at.len(), |a, b| {
        q[(at[a / 3] + a % 3, at[b / 3] + b % 3)]
    });
    let mut shares = Vec::new();
    for (r, (idx, j)) in rows.iter().zip(&blocks) {
        let m = r.m;
        let p = r.weight.view((0, 0), (m, m)).into_owned();
        let c = r.cov.view((0, 0), (m, m)).into_owned();
        let correlated = (0..m).any(|a| (0..m).any(|b| a != b && c[(a, b)] != 0.0));
        let mut own: Vec<Vec<Matrix3<f64>>> = vec![Vec::with_capacity(at.len()); m];
        let mut cross = Vec::with_capacity(at.len());
        for &first in &at {
            let qp = DMatrix::from_fn(3, idx.len(), |a, b| q[(first + a, idx[b])]);
            let gain = qp * j.transpose() * &p;
            let whole = &gain * &c * gain.transpose();
            let mut rest = Matrix3::from_fn(|a, b| whole[(a, b)]);
            for (k, list) in own.iter_mut().enumerate() {
                let g = gain.column(k);
                let part = Matrix3::from_fn(|a, b| g[a] * c[(k, k)] * g[b]);
                rest -= part;
                list.push(part);
            }
            cross.push(rest);
        }
        for (k, list) in own.into_iter().enumerate() {
            shares.push(Share {
                kind: r.kind,
                component: Some(r.components[k]),
                points: list,
            });
        }
        if correlated {
            shares.push(Share {
                kind: r.kind,
                component: None,
                points: cross,
            });
        }
    }
    Ok(Budget { joint, shares })
}
