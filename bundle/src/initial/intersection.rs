//! Linear space intersection (bundle.md §6 step 4): minimise `Σ‖(I − D̂D̂ᵀ)(X − C_i)‖²` over the rays of a
//! point, with `D_i = R_c^M(−(x̄+δx), −(ȳ+δy), c)ᵀ` from distortion-corrected coordinates.

use nalgebra::{Matrix3, Vector3};

use crate::problem::Network;

/// Why a point could not be intersected.
#[derive(Debug, Clone, PartialEq)]
pub enum IntersectionFailure {
    TooFewRays(usize),
    BehindCamera,
    WeakAngle(f64),
    Singular,
}

impl std::fmt::Display for IntersectionFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IntersectionFailure::TooFewRays(n) => {
                write!(f, "{n} ray(s) from oriented photos (needs 2)")
            }
            IntersectionFailure::BehindCamera => write!(f, "the rays meet behind a camera"),
            IntersectionFailure::WeakAngle(a) => {
                write!(f, "maximum intersection angle {a:.2}° (< the minimum)")
            }
            IntersectionFailure::Singular => write!(f, "the rays are parallel"),
        }
    }
}

/// The intersection of point j from the active observations in oriented photos (`oriented[i]`), and its
/// maximum intersection angle in degrees.
pub fn intersect(
    net: &Network,
    j: usize,
    oriented: &[bool],
    min_angle_deg: f64,
) -> Result<(Vector3<f64>, f64), IntersectionFailure> {
    let mut rays: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    for o in net
        .image
        .iter()
        .filter(|o| o.point == j && o.active && oriented[o.photo] && net.photos[o.photo].active)
    {
        let ph = &net.photos[o.photo];
        let cam = &net.cameras[ph.camera];
        let io = &cam.interior;
        let (xb, yb) = (o.uv.x - io.values[1], o.uv.y - io.values[2]);
        let d = io.distortion(xb, yb);
        let dir_c = Vector3::new(-(xb + d.x), -(yb + d.y), io.values[0]);
        let dir = (ph.rotation.transpose() * dir_c).normalize();
        rays.push((ph.perspective_centre(&cam.lever_arm), dir));
    }
    if rays.len() < 2 {
        return Err(IntersectionFailure::TooFewRays(rays.len()));
    }
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for (c, d) in &rays {
        let p = Matrix3::identity() - d * d.transpose();
        a += p;
        b += p * c;
    }
    let x = a.cholesky().ok_or(IntersectionFailure::Singular)?.solve(&b);
    if rays.iter().any(|(c, d)| (x - c).dot(d) <= 0.0) {
        return Err(IntersectionFailure::BehindCamera);
    }
    let mut max_angle = 0.0f64;
    for (k, (_, d1)) in rays.iter().enumerate() {
        for (_, d2) in &rays[k + 1..] {
            max_angle = max_angle.max(d1.dot(d2).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    if max_angle < min_angle_deg {
        return Err(IntersectionFailure::WeakAngle(max_angle));
    }
    Ok((x, max_angle))
}
