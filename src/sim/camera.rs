//! Truth projection for the simulator: the bundle.md §2.1 extended collinearity model, inverted
//! exactly (the model is the *backward* one, so the simulator iterates it to 1e-10 px before adding
//! noise).

use nalgebra::{Matrix3, Vector3};

use crate::project::camera_file::InteriorSection as Camera;

/// Distortion correction (δx, δy) of (2.21) at the centred coordinates (x̄, ȳ).
pub(crate) fn distortion(cam: &Camera, xb: f64, yb: f64) -> (f64, f64) {
    let r2 = xb * xb + yb * yb;
    let radial = r2 * (cam.k1 + r2 * (cam.k2 + r2 * cam.k3));
    let dx = xb * radial
        + cam.p1 * (r2 + 2.0 * xb * xb)
        + 2.0 * cam.p2 * xb * yb
        + cam.b1 * xb
        + cam.b2 * yb;
    let dy = yb * radial + cam.p2 * (r2 + 2.0 * yb * yb) + 2.0 * cam.p1 * xb * yb;
    (dx, dy)
}

/// Where the point `x` (ECEF) appears in the image of a camera with rotation `r_ec` (ECEF → camera),
/// antenna `antenna` (ECEF) and lever arm `lever` (camera frame): `q = R(X − p) + a` (2.22). `None`
/// when the point is behind the camera or the iteration does not converge.
pub(crate) fn project(
    cam: &Camera,
    r_ec: &Matrix3<f64>,
    antenna: &Vector3<f64>,
    lever: &Vector3<f64>,
    x: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let q = r_ec * (x - antenna) + lever;
    if q.z <= 0.0 {
        return None;
    }
    let (ix, iy) = (-cam.c * q.x / q.z, -cam.c * q.y / q.z);
    // Solve x̄ = −δx(x̄, ȳ) − c·q1/q3 (and likewise ȳ) by fixed-point iteration: the distortion's
    // derivative is ≪ 1 inside the frame, so this contracts quickly.
    let (mut xb, mut yb) = (ix, iy);
    for _ in 0..200 {
        let (dx, dy) = distortion(cam, xb, yb);
        let (nx, ny) = (ix - dx, iy - dy);
        let change = (nx - xb).abs().max((ny - yb).abs());
        xb = nx;
        yb = ny;
        if !(xb.is_finite() && yb.is_finite()) {
            return None;
        }
        if change < 1e-10 {
            return Some((cam.xo + xb, cam.yo + yb));
        }
    }
    None
}

/// The forward model itself (2.22), to check the inversion: the predicted (u, v) given measured ones.
pub fn backward_model(
    cam: &Camera,
    r_ec: &Matrix3<f64>,
    antenna: &Vector3<f64>,
    lever: &Vector3<f64>,
    x: &Vector3<f64>,
    measured: (f64, f64),
) -> (f64, f64) {
    let q = r_ec * (x - antenna) + lever;
    let (dx, dy) = distortion(cam, measured.0 - cam.xo, measured.1 - cam.yo);
    (
        cam.xo - dx - cam.c * q.x / q.z,
        cam.yo - dy - cam.c * q.y / q.z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bundle::rotation::nominal_mount;

    fn dc260() -> Camera {
        crate::sim::scenario::Scenario::demo()
            .expect("demo")
            .camera
            .interior
    }

    #[test]
    fn bundle_md_unit_test_geometry() {
        // bundle.md §1: level camera looking north, R_M^c = P_b^c (in ENU), no distortion.
        let mut cam = dc260();
        cam.k1 = 0.0;
        cam.k2 = 0.0;
        let r = nominal_mount();
        let zero = Vector3::zeros();
        let (u, v) = project(&cam, &r, &zero, &zero, &Vector3::new(0.0, 10.0, 0.0)).expect("front");
        assert!((u - cam.xo).abs() < 1e-9 && (v - cam.yo).abs() < 1e-9);
        let (u, _) = project(&cam, &r, &zero, &zero, &Vector3::new(1.0, 10.0, 0.0)).expect("front");
        assert!((u - (cam.xo + 0.1 * cam.c)).abs() < 1e-9);
        let (_, v) = project(&cam, &r, &zero, &zero, &Vector3::new(0.0, 10.0, 1.0)).expect("front");
        assert!((v - (cam.yo - 0.1 * cam.c)).abs() < 1e-9);
        assert!(project(&cam, &r, &zero, &zero, &Vector3::new(0.0, -10.0, 0.0)).is_none());
    }

    #[test]
    fn inversion_satisfies_the_backward_model() {
        let cam = dc260();
        let r = nominal_mount();
        let lever = Vector3::new(0.0, 0.45, -0.1);
        let antenna = Vector3::new(0.0, -0.1, 0.45);
        for x in [
            Vector3::new(15.0, 40.0, 10.0),
            Vector3::new(-14.0, 40.0, -11.0),
            Vector3::new(0.3, 5.0, 0.2),
        ] {
            let uv = project(&cam, &r, &antenna, &lever, &x).expect("visible");
            let back = backward_model(&cam, &r, &antenna, &lever, &x, uv);
            assert!(
                (back.0 - uv.0).abs() < 1e-8 && (back.1 - uv.1).abs() < 1e-8,
                "{uv:?} {back:?}"
            );
        }
    }
}
