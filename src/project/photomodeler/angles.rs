//! PhotoModeler's exterior orientation angles ↔ packmap's ω φ κ (bundle.md §1).
//!
//! The export writes a photo's rotation as κ, φ, ω in degrees (DBAT's `prob2dbatstruct.m` reads them
//! in that order). They build `R_pm = R_z(κ) R_y(φ) R_x(ω)` with the same passive elementary matrices as
//! packmap's, mapping object-space vectors into PhotoModeler's camera frame: x right, y up, z *backward*
//! (the camera looks along −z; x_mm = −f·d_x/d_z, y_mm = −f·d_y/d_z, photo space y up). packmap's camera
//! frame is x left, y up, z forward, i.e. PhotoModeler's turned 180° about y: `R_M^c = R_y(180°) R_pm`,
//! and back the same way (R_y(180°) is its own inverse). A nadir photo with PhotoModeler's (κ, φ, ω) =
//! (κ, 0, 0) is packmap's (ω, φ, κ) = (180°, 0, 180° − κ).
//!
//! Checked on the sxb exports: with this convention the export's own orientations and points reproject
//! its marks to an RMS of 0.99 px (w-op0, σ 1 px) and 1.10 px (wsmart, 1196 marks); any other order or
//! sign of the angles gives more than 130 px.

use nalgebra::Matrix3;

use crate::bundle::rotation::{from_opk, to_opk};

/// R_y(180°): PhotoModeler's camera frame (z backward) ↔ packmap's (z forward).
fn turn() -> Matrix3<f64> {
    Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, 1.0, -1.0))
}

/// PhotoModeler (κ, φ, ω) [degrees] → packmap (ω, φ, κ) [degrees].
pub(crate) fn packmap_opk_deg(kappa: f64, phi: f64, omega: f64) -> [f64; 3] {
    let r_pm = from_opk(omega.to_radians(), phi.to_radians(), kappa.to_radians());
    let (o, p, k) = to_opk(&(turn() * r_pm));
    [o.to_degrees(), p.to_degrees(), k.to_degrees()]
}

/// packmap (ω, φ, κ) [degrees] → PhotoModeler's (ω, φ, κ) [degrees] (its file order is κ, φ, ω).
#[cfg(test)]
fn photomodeler_opk_deg(omega: f64, phi: f64, kappa: f64) -> [f64; 3] {
    let r = from_opk(omega.to_radians(), phi.to_radians(), kappa.to_radians());
    let (o, p, k) = to_opk(&(turn() * r));
    [o.to_degrees(), p.to_degrees(), k.to_degrees()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// PhotoModeler's collinearity (its camera frame, z backward) and packmap's (`image_of`) put an
    /// object point on the same pixel.
    #[test]
    fn both_conventions_project_a_point_to_the_same_pixel() {
        let (kappa, phi, omega) = (-89.916_f64, -0.416_f64, 0.787_f64);
        let centre = Vector3::new(-118.54, 109.251, 1776.741);
        let point = Vector3::new(-174.92, 83.83, -0.39);
        let (f_mm, s, xp, yp) = (123.9392, 0.006, 26.577, 38.811);
        let r_pm = from_opk(omega.to_radians(), phi.to_radians(), kappa.to_radians());
        let d = r_pm * (point - centre);
        let (x, y) = (-f_mm * d.x / d.z, -f_mm * d.y / d.z);
        let (u_pm, v_pm) = ((x + xp) / s, (yp - y) / s);
        let [o, p, k] = packmap_opk_deg(kappa, phi, omega);
        let r = from_opk(o.to_radians(), p.to_radians(), k.to_radians());
        let io = crate::bundle::Interior::ideal(f_mm / s, xp / s, yp / s);
        let uv = crate::bundle::camera::image_of(&io, &(r * (point - centre))).expect("in front");
        assert!(
            (uv.x - u_pm).abs() < 1e-6 && (uv.y - v_pm).abs() < 1e-6,
            "{uv:?} vs ({u_pm}, {v_pm})"
        );
        // A nadir photo: ω 180°, κ 180° − κ_pm.
        assert!(
            (o.abs() - 180.0).abs() < 1.0 && p.abs() < 1.0,
            "{o} {p} {k}"
        );
        let back = photomodeler_opk_deg(o, p, k);
        for (a, b) in back.iter().zip([omega, phi, kappa]) {
            assert!((a - b).abs() < 1e-9, "{back:?}");
        }
    }
}
