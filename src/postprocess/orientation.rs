//! Approximate camera orientation from the compass attitude (postprocess.md §4.8): the boresight and
//! lever arm are not applied to the observations (the bundle applies them rigorously, bundle.md
//! §3.2–3.3); they serve initial values and the report.

use nalgebra::{Matrix3, Vector3};
use packmap_drivers::attitude::angles::{OmegaPhiKappa, RollPitchYaw, body_rotation};
use packmap_drivers::attitude::propagation::{opk_with_covariance, sigmas};
use packmap_drivers::attitude::rotation::{Mat3, omega_phi_kappa};

fn to_na(m: &Mat3) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

fn from_na(m: &Matrix3<f64>) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = m[(r, c)];
        }
    }
    out
}

/// Roll, pitch and true azimuth (declination applied) with σ, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrueAttitude {
    pub(crate) roll_deg: f64,
    pub(crate) pitch_deg: f64,
    pub(crate) azimuth_deg: f64,
    pub(crate) sigma_deg: [f64; 3],
}

/// The camera approximation of one exposure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CameraApproximation {
    pub(crate) opk: OmegaPhiKappa,
    /// σ(ω, φ, κ) by eq. A.16, degrees: "linearised; not normal (thesis 3.3)". `None` at φ = ±90°.
    pub(crate) opk_sigma_deg: Option<[f64; 3]>,
    /// Perspective centre ≈ antenna − R_c^M a, in the mapping frame.
    pub(crate) perspective_centre: Vector3<f64>,
}

/// `R_M^c ≈ R_b^c R_ll^b(φ, θ, −A) R_M^ll` with ω, φ, κ by (3.30) on the principal branch.
///
/// `mapping_to_local_level` is R_M^ll: the ECEF → ENU rotation at the antenna for an ECEF mapping frame,
/// or E_antenna·E_originᵀ for a local-level frame (≈ I near the origin). `antenna_m` is the antenna in
/// the mapping frame, `lever_arm_m` the antenna in the camera frame.
pub(crate) fn approximate_camera(
    attitude: &TrueAttitude,
    boresight: &Mat3,
    mapping_to_local_level: &Matrix3<f64>,
    antenna_m: &Vector3<f64>,
    lever_arm_m: &Vector3<f64>,
) -> CameraApproximation {
    let rpy = RollPitchYaw {
        roll_deg: attitude.roll_deg,
        pitch_deg: attitude.pitch_deg,
        yaw_deg: -attitude.azimuth_deg,
    };
    let sigma_deg = attitude.sigma_deg;
    let r_ll_c = to_na(boresight) * to_na(&body_rotation(rpy));
    let r_m_c = r_ll_c * mapping_to_local_level;
    let (omega, phi, kappa) = omega_phi_kappa(&from_na(&r_m_c));
    let opk = OmegaPhiKappa {
        omega_deg: omega.to_degrees(),
        phi_deg: phi.to_degrees(),
        kappa_deg: kappa.to_degrees(),
    };
    // σ(ω, φ, κ) in the local-level approximation (attitude.md §3.4, eq. A.16); the mapping frame of a
    // small survey is parallel to it to the arc-minute. Yaw = −azimuth, so its variance is the azimuth's.
    let cov = [
        [sigma_deg[0].powi(2), 0.0, 0.0],
        [0.0, sigma_deg[1].powi(2), 0.0],
        [0.0, 0.0, sigma_deg[2].powi(2)],
    ];
    let opk_sigma_deg = opk_with_covariance(rpy, &cov, boresight)
        .ok()
        .map(|(_, c)| sigmas(&c));
    let perspective_centre = antenna_m - r_m_c.transpose() * lever_arm_m;
    CameraApproximation {
        opk,
        opk_sigma_deg,
        perspective_centre,
    }
}

/// R_b^c from the camera file's `boresight.omega_phi_kappa_deg` (bundle.md §2.3: R_z(κ)R_y(φ)R_x(ω)).
pub(crate) fn boresight_matrix(omega_phi_kappa_deg: [f64; 3]) -> Mat3 {
    packmap_drivers::attitude::rotation::mapping_to_camera(
        omega_phi_kappa_deg[0].to_radians(),
        omega_phi_kappa_deg[1].to_radians(),
        omega_phi_kappa_deg[2].to_radians(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use packmap_drivers::attitude::rotation::P_BODY_TO_CAMERA;

    #[test]
    fn attitude_md_table_rows() {
        // attitude.md §2.4: roll 2, pitch 20, yaw 75 (A = 285) → ω, φ, κ = −35.4166, −65.1858, −126.0763.
        let a = TrueAttitude {
            roll_deg: 2.0,
            pitch_deg: 20.0,
            azimuth_deg: 285.0,
            sigma_deg: [1.0, 1.0, 10.0],
        };
        let c = approximate_camera(
            &a,
            &P_BODY_TO_CAMERA,
            &Matrix3::identity(),
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        assert!((c.opk.omega_deg + 35.4166).abs() < 1e-4);
        assert!((c.opk.phi_deg + 65.1858).abs() < 1e-4);
        assert!((c.opk.kappa_deg + 126.0763).abs() < 1e-4);
        // Linear row of §3.4: 17.7°, 5.9°, 19.5°.
        let s = c.opk_sigma_deg.expect("sigma");
        assert!(
            (s[0] - 17.7).abs() < 0.1 && (s[1] - 5.9).abs() < 0.1 && (s[2] - 19.5).abs() < 0.1,
            "{s:?}"
        );
        // The camera file's default boresight [−90, 0, 180] is P.
        let b = boresight_matrix(crate::bundle::rotation::NOMINAL_BORESIGHT_DEG);
        for r in 0..3 {
            for k in 0..3 {
                assert!((b[r][k] - P_BODY_TO_CAMERA[r][k]).abs() < 1e-12);
            }
        }
    }
}
