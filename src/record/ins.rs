//! The SPAN (GNSS/INS) records (recording.md §1.5 "INS"): the INS solution (INSPVA, INSPVAS, INSPVAX),
//! its σ (INSSTDEV), the solution at each mark (MARK1PVA, MARK2PVA) and a `foxglove.PoseInFrame` of the
//! INS pose for Foxglove's 3D panel. Angles are the receiver's: roll, pitch, azimuth (true north,
//! clockwise) of the vehicle frame (x right, y forward, z up) set by `SETINSROTATION RBV`.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::{FoxgloveTime, Header, TimeFields};
use crate::geodesy::{Geodetic, ecef_to_enu_rotation, geodetic_to_ecef};

/// The nine σ of an INS solution (INSSTDEV, INSPVAX): position m, velocity m/s, attitude deg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InsSigmas {
    pub latitude_m: f64,
    pub longitude_m: f64,
    pub height_m: f64,
    pub north_velocity_mps: f64,
    pub east_velocity_mps: f64,
    pub up_velocity_mps: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub azimuth_deg: f64,
}

/// The INS position, velocity and attitude shared by `/ins/pva` and `/ins/markpva`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InsSolution {
    /// The receiver's name (`INS_SOLUTION_GOOD`, `UNKNOWN_<n>`).
    pub ins_status: String,
    pub ins_status_code: u32,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Ellipsoidal (WGS84), m.
    pub height_m: f64,
    pub north_velocity_mps: f64,
    pub east_velocity_mps: f64,
    pub up_velocity_mps: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    /// True north, clockwise, degrees.
    pub azimuth_deg: f64,
}

/// `/ins/pva`: every INSPVA, INSPVAS and INSPVAX. The time is the solution's (INSPVA body week and
/// seconds; INSPVAX header). INSPVAX adds the position type, the undulation and the σ; INSPVA(S) leave them
/// `null` (their σ are INSSTDEV's, on `/ins/stdev`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InsPvaRecord {
    #[serde(flatten)]
    pub time: TimeFields,
    pub header: Header,
    #[serde(flatten)]
    pub solution: InsSolution,
    pub position_type: Option<String>,
    pub position_type_code: Option<u32>,
    pub undulation_m: Option<f64>,
    pub sigma: Option<InsSigmas>,
    pub extended_status: Option<u32>,
    pub time_since_update_s: Option<u32>,
}

/// `/ins/stdev`: an INSSTDEV (header time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InsStdDevRecord {
    #[serde(flatten)]
    pub time: TimeFields,
    pub header: Header,
    pub sigma: InsSigmas,
    pub extended_status: u32,
    pub time_since_update_s: u32,
}

/// `/ins/markpva`: MARK1PVA / MARK2PVA, the INS solution at the mark's leading edge. `gps_*` and
/// `log_time` are the body's mark time; `mark_number` is that of the same input's `/camera/mark` within
/// 1 ms, else `null` (as `/gnss/markpos`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkPvaRecord {
    #[serde(flatten)]
    pub time: TimeFields,
    pub header: Header,
    pub mark_input: String,
    pub mark_number: Option<u64>,
    #[serde(flatten)]
    pub solution: InsSolution,
}

/// foxglove.Vector3 / foxglove.Quaternion, by Foxglove's field names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoxgloveVector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoxgloveQuaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoxglovePose {
    pub position: FoxgloveVector3,
    pub orientation: FoxgloveQuaternion,
}

/// `/ins/pose`: foxglove.PoseInFrame of each `/ins/pva` record, in the frame `ecef` (WGS84 ECEF, m):
/// the position is the INS position, the orientation rotates vehicle-frame vectors into ECEF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InsPoseRecord {
    pub timestamp: FoxgloveTime,
    pub frame_id: String,
    pub pose: FoxglovePose,
    #[serde(flatten)]
    pub time: TimeFields,
    pub ins_status: String,
}

/// The frame of `/ins/pose`.
pub(crate) const POSE_FRAME: &str = "ecef";

/// `R_enu^b`, vehicle → local level (ENU) for SPAN's roll, pitch, azimuth: the transpose of the thesis'
/// `R_ll^b = Ry(roll)·Rx(pitch)·Rz(−azimuth)` (eq. 3.24/3.25), whose axes (x right, y forward, z up) and
/// signs are SPAN's (OEM7 manual, "Definition of Reference Frames within SPAN").
pub(crate) fn vehicle_to_enu(roll_deg: f64, pitch_deg: f64, azimuth_deg: f64) -> Matrix3<f64> {
    use packmap_drivers::attitude::angles::{RollPitchYaw, body_rotation};
    let r = body_rotation(RollPitchYaw {
        roll_deg,
        pitch_deg,
        yaw_deg: -azimuth_deg,
    });
    Matrix3::from_fn(|i, j| r[j][i])
}

/// The ECEF pose of an INS solution (position and vehicle → ECEF rotation).
pub(crate) fn pose_in_ecef(s: &InsSolution) -> FoxglovePose {
    let p = geodetic_to_ecef(Geodetic {
        lat_deg: s.latitude_deg,
        lon_deg: s.longitude_deg,
        h_m: s.height_m,
    });
    let enu_to_ecef = ecef_to_enu_rotation(s.latitude_deg, s.longitude_deg).transpose();
    let r = enu_to_ecef * vehicle_to_enu(s.roll_deg, s.pitch_deg, s.azimuth_deg);
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    FoxglovePose {
        position: FoxgloveVector3 {
            x: p.x,
            y: p.y,
            z: p.z,
        },
        orientation: FoxgloveQuaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn solution(roll: f64, pitch: f64, azimuth: f64) -> InsSolution {
        InsSolution {
            ins_status: "INS_SOLUTION_GOOD".into(),
            ins_status_code: 3,
            latitude_deg: 51.15,
            longitude_deg: -114.03,
            height_m: 1080.0,
            north_velocity_mps: 0.0,
            east_velocity_mps: 0.0,
            up_velocity_mps: 0.0,
            roll_deg: roll,
            pitch_deg: pitch,
            azimuth_deg: azimuth,
        }
    }

    #[test]
    fn vehicle_axes_point_where_span_says() {
        // Azimuth 90°: forward (y) points east; pitch 30° lifts it; roll 20° puts the right side (x) down.
        let forward = vehicle_to_enu(0.0, 0.0, 90.0) * Vector3::y();
        assert!((forward - Vector3::x()).norm() < 1e-12, "{forward}");
        let forward = vehicle_to_enu(0.0, 30.0, 0.0) * Vector3::y();
        let want = Vector3::new(0.0, 30f64.to_radians().cos(), 30f64.to_radians().sin());
        assert!((forward - want).norm() < 1e-12, "{forward}");
        let right = vehicle_to_enu(20.0, 0.0, 0.0) * Vector3::x();
        assert!(right.z < -0.34 && right.z > -0.343, "{right}");
    }

    #[test]
    fn ecef_pose_rotates_up_into_the_ellipsoid_normal() {
        let pose = pose_in_ecef(&solution(0.0, 0.0, 0.0));
        let o = pose.orientation;
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(o.w, o.x, o.y, o.z));
        let up = q * Vector3::z();
        let (lat, lon) = (51.15f64.to_radians(), (-114.03f64).to_radians());
        let normal = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
        assert!((up - normal).norm() < 1e-12, "{up} vs {normal}");
        let r =
            (pose.position.x.powi(2) + pose.position.y.powi(2) + pose.position.z.powi(2)).sqrt();
        assert!((r - 6_365_000.0).abs() < 10_000.0, "{r}");
    }
}
