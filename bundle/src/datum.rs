//! Datum by inner constraints (bundle.md §5.6, thesis 3.6, 3.47–3.48).
//!
//! G is the similarity null space (translation, rotation, scale) of the network, one row per unknown.
//! Rows: points `[I | −[X]× | X]`; exposure positions `[I | −[p]× | r_c]`; exposure rotations `[0 | −I | 0]`;
//! estimated lever arms `[0 | 0 | a]`; IO and boresight 0. Coordinates are centred on the point centroid
//! (which leaves span(G) unchanged).
//!
//! Deviation, with the reason: with an *estimated* lever arm the position rows take `p` in the scale column
//! instead of `r_c`. Scaling the object by (1+s) about the centroid keeps every image ray only if
//! `q = R(X − p) + a` scales as a whole; with `a` estimated (row `a`) that needs `p` to scale like a point,
//! with `a` fixed it needs `r_c` to (derivation: `X' − p' = (1+s)(X − p) + sRᵀa`). The test `N G = 0`
//! checks both cases.

use nalgebra::{DMatrix, Vector3};

use crate::params::Layout;
use crate::problem::Network;
use crate::rotation::skew;

/// Which rows of G form H (§5.6 `inner.rows`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InnerRows {
    /// Classical minimum trace over the points.
    Points,
    /// Points and exposure positions.
    PointsAndPositions,
    /// H = G: the pseudo-inverse solution.
    All,
}

/// The full similarity basis G (n_unknowns × 7), points first (unnormalised columns).
pub fn similarity_basis(net: &Network, layout: &Layout) -> DMatrix<f64> {
    let np = layout.unknown_points.len();
    let n = layout.n_unknowns();
    let mut g = DMatrix::zeros(n, 7);
    let all_points: Vec<usize> = layout.point_unknowns().map(|(j, _)| j).collect();
    let centroid = if all_points.is_empty() {
        Vector3::zeros()
    } else {
        all_points
            .iter()
            .map(|&j| net.points[j].position)
            .sum::<Vector3<f64>>()
            / all_points.len() as f64
    };
    let put = |g: &mut DMatrix<f64>, row: usize, x: &Vector3<f64>, scale: &Vector3<f64>| {
        for k in 0..3 {
            g[(row + k, k)] = 1.0;
        }
        let s = -skew(x);
        g.view_mut((row, 3), (3, 3)).copy_from(&s);
        for k in 0..3 {
            g[(row + k, 6)] = scale[k];
        }
    };
    for (u, &j) in layout.unknown_points.iter().enumerate() {
        let x = net.points[j].position - centroid;
        put(&mut g, 3 * u, &x, &x);
    }
    let off = 3 * np;
    // Points in the reduced system (joined by terrestrial observations, §3.6) have point rows too.
    for (j, c) in layout.reduced_point.iter().enumerate() {
        if let Some(c) = c {
            let x = net.points[j].position - centroid;
            put(&mut g, off + c, &x, &x);
        }
    }
    for (i, ph) in net.photos.iter().enumerate() {
        let cam = &net.cameras[ph.camera];
        if let Some(c) = layout.photo_position[i] {
            let p = ph.position - centroid;
            let s = if layout.lever_arm[ph.camera].is_some() {
                p
            } else {
                ph.perspective_centre(&cam.lever_arm) - centroid
            };
            put(&mut g, off + c, &p, &s);
        }
        if let Some(c) = layout.photo_rotation[i] {
            for k in 0..3 {
                g[(off + c + k, 3 + k)] = -1.0;
            }
        }
    }
    // A GNSS offset is a difference vector: it rotates and scales with the network, never translates.
    for (s, b) in net.gnss_offsets.iter().enumerate() {
        if let Some(col) = layout.gnss_offset[s] {
            g.view_mut((off + col, 3), (3, 3))
                .copy_from(&(-skew(&b.value)));
            for k in 0..3 {
                g[(off + col + k, 6)] = b.value[k];
            }
        }
    }
    for (c, cam) in net.cameras.iter().enumerate() {
        if let Some(col) = layout.lever_arm[c] {
            for k in 0..3 {
                g[(off + col + k, 6)] = cam.lever_arm[k];
            }
        }
    }
    g
}

/// Inner-constraint matrices: G restricted to the datum defect and H (its chosen rows), both n × d.
#[derive(Debug, Clone)]
pub struct InnerConstraints {
    pub g: DMatrix<f64>,
    pub h: DMatrix<f64>,
    /// Eigenvalues of the normalised `GᵀNG` ("datum strength", §5.6), ascending.
    pub strength: Vec<f64>,
}

/// Choose the defect directions (`components = "auto"`: eigenvalue of the Jacobi-normalised `GᵀNG` below
/// `1e-10`) and form H. `n` is the full normal matrix (points first).
pub fn inner_constraints(
    net: &Network,
    layout: &Layout,
    n: &DMatrix<f64>,
    rows: InnerRows,
) -> Option<InnerConstraints> {
    let g_full = similarity_basis(net, layout);
    let dim = n.nrows();
    // Jacobi normalisation: Ñ = D N D with D = diag(1/√N_ii); the null space of Ñ is D⁻¹·null(N).
    let d: Vec<f64> = (0..dim)
        .map(|k| {
            if n[(k, k)] > 0.0 {
                1.0 / n[(k, k)].sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let gt = DMatrix::from_fn(dim, 7, |r, c| g_full[(r, c)] / d[r]);
    let qr = gt.clone().qr();
    let q = qr.q();
    let nt = DMatrix::from_fn(dim, dim, |a, b| n[(a, b)] * d[a] * d[b]);
    let e = (q.transpose() * &nt * &q).symmetric_eigen();
    let mut order: Vec<usize> = (0..7).collect();
    order.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
    let strength: Vec<f64> = order.iter().map(|&k| e.eigenvalues[k]).collect();
    let chosen: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&k| e.eigenvalues[k] < 1e-10)
        .collect();
    if chosen.is_empty() {
        return None;
    }
    // Defect directions in the scaled basis, mapped back: G = D·(Q V).
    let qv = &q * DMatrix::from_fn(7, chosen.len(), |r, c| e.eigenvectors[(r, chosen[c])]);
    let g = DMatrix::from_fn(dim, chosen.len(), |r, c| qv[(r, c)] * d[r]);
    let np3 = 3 * layout.unknown_points.len();
    let mut keep = vec![false; dim];
    for (k, flag) in keep.iter_mut().enumerate() {
        *flag = k < np3 || rows == InnerRows::All;
    }
    for c in layout.reduced_point.iter().flatten() {
        for k in 0..3 {
            keep[np3 + c + k] = true;
        }
    }
    if rows == InnerRows::PointsAndPositions {
        for c in layout.photo_position.iter().flatten() {
            for k in 0..3 {
                keep[np3 + c + k] = true;
            }
        }
    }
    // H is scaled to the size of N for a well-conditioned N + HHᵀ; the solution does not depend on it.
    let mean_diag = (0..dim).map(|k| n[(k, k)]).sum::<f64>() / dim as f64;
    let mut h = DMatrix::from_fn(
        dim,
        chosen.len(),
        |r, c| if keep[r] { g[(r, c)] } else { 0.0 },
    );
    let hn = h.norm().max(1e-300);
    h *= (mean_diag.max(1e-300)).sqrt() / hn * (chosen.len() as f64).sqrt();
    Some(InnerConstraints { g, h, strength })
}
