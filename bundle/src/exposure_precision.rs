//! The precision of each adjusted exposure (bundle.md §8; report.txt's exposures table): its
//! perspective centre and ω φ κ with their σ, propagated from the photo's 6 × 6 cofactor block
//! (position and rotation increments) through the Jacobian of (r_c, ω φ κ) = (p − Rᵀa, opk(R)),
//! taken by central differences.

use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};

use crate::adjust::Solution;
use crate::problem::Network;
use crate::rotation;

/// Perspective centre and ω φ κ [rad] of a photo at `position`, `rot`, lever arm `a`.
fn centre_and_angles(
    position: &Vector3<f64>,
    rot: &nalgebra::Matrix3<f64>,
    a: &Vector3<f64>,
) -> Vector6<f64> {
    let pc = position - rot.transpose() * a;
    let (o, f, k) = rotation::to_opk(rot);
    Vector6::new(pc.x, pc.y, pc.z, o, f, k)
}

/// Photo `i`'s adjusted (r_c, ω φ κ) and their σ (m, rad), or None when it was not adjusted; `scale`
/// is σ̂0² when the covariance is scaled, else 1.
pub fn exposure_precision(
    net: &Network,
    sol: &Solution,
    scale: f64,
    i: usize,
) -> Option<(Vector6<f64>, Vector6<f64>)> {
    let (cp, cr) = (sol.layout.photo_position[i]?, sol.layout.photo_rotation[i]?);
    let ph = &net.photos[i];
    let a = net.cameras[ph.camera].lever_arm;
    let x = centre_and_angles(&ph.position, &ph.rotation, &a);
    let cols = [cp, cp + 1, cp + 2, cr, cr + 1, cr + 2];
    let q = Matrix6::from_fn(|r, c| sol.cofactors.q22[(cols[r], cols[c])] * scale);
    // Central differences: 1e-6 m and 1e-6 rad are far inside the linear range and far above
    // rounding for coordinates of 10⁶ m.
    let h = 1e-6;
    let mut jac = SMatrix::<f64, 6, 6>::zeros();
    for k in 0..6 {
        let step = |s: f64| {
            let mut d = Vector6::zeros();
            d[k] = s;
            let p = ph.position + Vector3::new(d[0], d[1], d[2]);
            let r = rotation::update(&ph.rotation, &Vector3::new(d[3], d[4], d[5]));
            centre_and_angles(&p, &r, &a)
        };
        let mut diff = step(h) - step(-h);
        // ω and κ wrap at ±180°: a difference across the cut is the short way round.
        for a in 3..6 {
            diff[a] = rotation::wrap(diff[a]);
        }
        jac.set_column(k, &(diff / (2.0 * h)));
    }
    let cov = jac * q * jac.transpose();
    let sigma = Vector6::from_fn(|k, _| cov[(k, k)].max(0.0).sqrt());
    Some((x, sigma))
}
