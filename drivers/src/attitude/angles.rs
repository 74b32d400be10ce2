//! Compass angles → thesis rotations → ω, φ, κ, in degrees at the interface (attitude.md §2.4).
//!
//! The DMC reports azimuth (clockwise from magnetic north, of the line of sight), elevation and bank. The
//! thesis uses roll φ, pitch θ and yaw ψ with `R_ll^b = Ry(φ)·Rx(θ)·Rz(ψ)` and azimuth = −yaw (§3.3). The
//! sign of elevation and bank on real hardware is unverified \[U\], so both are configurable.

use super::rotation::{self, Mat3};

/// Signs applied to the device angles (attitude.md §2.4: `A = s_A·A_m + D`, `θ = s_E·E`, `φ = s_B·B`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceSigns {
    pub azimuth: f64,
    pub elevation: f64,
    pub bank: f64,
}

impl Default for DeviceSigns {
    /// All +1, attitude.md §2.4's default until a capture proves otherwise.
    fn default() -> Self {
        DeviceSigns {
            azimuth: 1.0,
            elevation: 1.0,
            bank: 1.0,
        }
    }
}

/// Roll, pitch and yaw of the body frame in degrees (thesis §3.3 convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollPitchYaw {
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
}

/// ω, φ, κ of `R_M^c = Rz(κ)·Ry(φ)·Rx(ω)` in degrees (thesis eq. 2.3/2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OmegaPhiKappa {
    pub omega_deg: f64,
    pub phi_deg: f64,
    pub kappa_deg: f64,
}

/// Device angles (magnetic azimuth, elevation, bank) and the declination D (east positive) → roll, pitch, yaw.
///
/// `A = s_A·A_m + D` is the true azimuth and `ψ = −A` (azimuth = −yaw); yaw is wrapped into (−180°, 180°].
pub fn device_to_roll_pitch_yaw(
    azimuth_magnetic_deg: f64,
    elevation_deg: f64,
    bank_deg: f64,
    declination_deg: f64,
    signs: DeviceSigns,
) -> RollPitchYaw {
    let azimuth = signs.azimuth * azimuth_magnetic_deg + declination_deg;
    RollPitchYaw {
        roll_deg: signs.bank * bank_deg,
        pitch_deg: signs.elevation * elevation_deg,
        yaw_deg: rotation::wrap_pi((-azimuth).to_radians()).to_degrees(),
    }
}

/// `R_ll^b` for roll, pitch, yaw in degrees.
pub fn body_rotation(rpy: RollPitchYaw) -> Mat3 {
    rotation::local_level_to_body(
        rpy.roll_deg.to_radians(),
        rpy.pitch_deg.to_radians(),
        rpy.yaw_deg.to_radians(),
    )
}

/// ω, φ, κ of the camera for a body attitude and a boresight `R_b^c`, with the mapping frame parallel to the
/// local level (thesis §3.3): `R_M^c = R_b^c·R_ll^b` (eq. 3.28).
pub fn omega_phi_kappa_from_roll_pitch_yaw(rpy: RollPitchYaw, boresight: &Mat3) -> OmegaPhiKappa {
    let r = rotation::mul(boresight, &body_rotation(rpy));
    let (omega, phi, kappa) = rotation::omega_phi_kappa(&r);
    OmegaPhiKappa {
        omega_deg: omega.to_degrees(),
        phi_deg: phi.to_degrees(),
        kappa_deg: kappa.to_degrees(),
    }
}

/// Roll, pitch, yaw of the body for camera ω, φ, κ and a boresight: `R_ll^b = (R_b^c)ᵀ·R_M^c`.
pub fn roll_pitch_yaw_from_omega_phi_kappa(opk: OmegaPhiKappa, boresight: &Mat3) -> RollPitchYaw {
    let r_mc = rotation::mapping_to_camera(
        opk.omega_deg.to_radians(),
        opk.phi_deg.to_radians(),
        opk.kappa_deg.to_radians(),
    );
    let r = rotation::mul(&rotation::transpose(boresight), &r_mc);
    let (roll, pitch, yaw) = rotation::roll_pitch_yaw(&r);
    RollPitchYaw {
        roll_deg: roll.to_degrees(),
        pitch_deg: pitch.to_degrees(),
        yaw_deg: yaw.to_degrees(),
    }
}

/// Boresight from one exposure (thesis eq. 3.29 with the factor order corrected, attitude.md §8):
/// `R_b^c = R_ll^c·(R_ll^b)ᵀ`.
pub fn boresight_from(camera_in_local_level: &Mat3, body_in_local_level: &Mat3) -> Mat3 {
    rotation::mul(
        camera_in_local_level,
        &rotation::transpose(body_in_local_level),
    )
}
