//! Parameter observations `x̂ = x°; C_x°` (bundle.md §3.4, thesis 3.9–3.10): control points, IO, lever-arm
//! and boresight priors.

use nalgebra::{Matrix3, Vector3};

use super::{Kind, Row};
use crate::params::Layout;
use crate::problem::Network;
use crate::rotation::{log, skew};

/// Control point j: `w = X − X°`.
pub(crate) fn control(net: &Network, layout: &Layout, j: usize) -> Option<Row> {
    let p = &net.points[j];
    let (value, cov) = p.prior.as_ref()?;
    let mut row = Row::with_components(Kind::Control(j), cov, [true; 3], 3)?;
    row.set_misclosure(&(p.position - value));
    match (layout.point[j], layout.reduced_point[j]) {
        (Some(unknown), _) => row.set_point_jacobian(unknown, &Matrix3::identity()),
        (None, Some(c)) => row.add_block(c, &Matrix3::identity(), 3),
        (None, None) => return None,
    }
    Some(row)
}

/// Prior on IO parameter n of camera c.
pub(crate) fn interior(net: &Network, layout: &Layout, c: usize, n: usize) -> Option<Row> {
    let cam = &net.cameras[c];
    let sigma = cam.interior_sigma[n]?;
    let col = layout.interior[c][n]?;
    let cov = Matrix3::new(sigma * sigma, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let mut row = Row::with_components(Kind::InteriorPrior(c, n), &cov, [true, false, false], 1)?;
    row.set_misclosure(&Vector3::new(
        cam.interior.values[n] - cam.interior_prior.values[n],
        0.0,
        0.0,
    ));
    row.add_block(
        col,
        &Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        1,
    );
    Some(row)
}

/// Lever-arm prior of camera c (thesis 3.2.2).
pub(crate) fn lever_arm(net: &Network, layout: &Layout, c: usize) -> Option<Row> {
    let cam = &net.cameras[c];
    let (value, sigma) = cam.lever_arm_prior.as_ref()?;
    let col = layout.lever_arm[c]?;
    let cov = Matrix3::from_diagonal(&sigma.component_mul(sigma));
    let mut row = Row::with_components(Kind::LeverArmPrior(c), &cov, [true; 3], 3)?;
    row.set_misclosure(&(cam.lever_arm - value));
    row.add_block(col, &Matrix3::identity(), 3);
    Some(row)
}

/// Prior of session s's GNSS offset: `b° = 0` with its covariance (the offset is an error, not a
/// quantity of the site, so its expectation is zero).
pub(crate) fn gnss_offset(net: &Network, layout: &Layout, s: usize) -> Option<Row> {
    let off = &net.gnss_offsets[s];
    let col = layout.gnss_offset[s]?;
    let mut row = Row::with_components(
        Kind::GnssOffsetPrior(s),
        &off.prior_covariance,
        [true; 3],
        3,
    )?;
    row.set_misclosure(&off.value);
    row.add_block(col, &Matrix3::identity(), 3);
    Some(row)
}

/// Inverse right Jacobian of SO(3): `∂ log(R₀ᵀ R exp([δ]×)) / ∂δ` at δ = 0.
pub(crate) fn right_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t = phi.norm();
    let k = skew(phi);
    let c = if t < 1e-4 {
        1.0 / 12.0 + t * t / 720.0
    } else {
        1.0 / (t * t) - (1.0 + t.cos()) / (2.0 * t * t.sin())
    };
    Matrix3::identity() + k * 0.5 + k * k * c
}

/// Boresight prior of camera c: `w = vee(log(R°ᵀ R_b^c))`.
pub(crate) fn boresight(net: &Network, layout: &Layout, c: usize) -> Option<Row> {
    let cam = &net.cameras[c];
    let (value, sigma) = cam.boresight_prior.as_ref()?;
    let col = layout.boresight[c]?;
    let cov = Matrix3::from_diagonal(&sigma.component_mul(sigma));
    let mut row = Row::with_components(Kind::BoresightPrior(c), &cov, [true; 3], 3)?;
    let w = log(&(value.transpose() * cam.boresight));
    row.set_misclosure(&w);
    row.add_block(col, &right_jacobian_inverse(&w), 3);
    Some(row)
}
