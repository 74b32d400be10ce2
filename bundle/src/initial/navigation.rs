//! Exterior orientation from navigation data (bundle.md §6 step 1):
//! `R_M^c = R_b^c R_ll^b(roll, pitch, −A_true)(R_ll^M)ᵀ`, position from the antenna.

use nalgebra::Matrix3;

use crate::rotation::from_roll_pitch_yaw;

/// `R_M^c` from roll, pitch, yaw [rad], the boresight `R_b^c` and `R_ll^M`.
pub fn camera_rotation(
    roll_pitch_yaw: &nalgebra::Vector3<f64>,
    boresight: &Matrix3<f64>,
    local_level_to_mapping: &Matrix3<f64>,
) -> Matrix3<f64> {
    boresight
        * from_roll_pitch_yaw(roll_pitch_yaw.x, roll_pitch_yaw.y, roll_pitch_yaw.z)
        * local_level_to_mapping.transpose()
}
