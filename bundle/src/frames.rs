//! Mapping frames (bundle.md §1 "Mapping frames"): ECEF or a local level, and the rotation from an
//! exposure's local level to the mapping frame. The ellipsoid itself is `crate::geodesy`.

use nalgebra::{Matrix3, Vector3};

use crate::geodesy::{LocalLevel, ecef_to_enu_rad, ecef_to_geodetic_rad};

/// The mapping frame of a project.
#[derive(Debug, Clone, PartialEq)]
pub enum MappingFrame {
    Ecef,
    /// ENU at the origin `(φ, λ, h)`: `x_M = R_CT^{l_o}(X − X_o)`.
    LocalLevel {
        lat: f64,
        lon: f64,
        h: f64,
    },
    /// A Cartesian frame of the project's own, in metres, with no geodetic position (a lab wall, a
    /// close-range object). Its "local level" is the frame itself: roll, pitch, azimuth,
    /// GPS and output CRSs need a geodetic frame, and the project loader refuses them here.
    Local,
}

impl MappingFrame {
    /// Whether the frame has a geodetic position (ECEF or a local level), so that latitudes,
    /// GPS, compass azimuths and output CRSs mean something in it.
    pub fn is_geodetic(&self) -> bool {
        *self != MappingFrame::Local
    }

    /// ECEF → mapping frame.
    pub fn from_ecef(&self, x: &Vector3<f64>) -> Vector3<f64> {
        match self {
            MappingFrame::Ecef | MappingFrame::Local => *x,
            MappingFrame::LocalLevel { lat, lon, h } => {
                LocalLevel::at_rad(*lat, *lon, *h).to_enu(x)
            }
        }
    }

    /// Mapping frame → ECEF; in a [`MappingFrame::Local`] frame, which has no ECEF, the frame's own
    /// coordinates (every consumer then works in one Cartesian frame, as the plan view and the
    /// picker's geometry do; none of it is geodetic, which the loader ensures).
    pub fn to_ecef(&self, x: &Vector3<f64>) -> Vector3<f64> {
        match self {
            MappingFrame::Ecef | MappingFrame::Local => *x,
            MappingFrame::LocalLevel { lat, lon, h } => {
                LocalLevel::at_rad(*lat, *lon, *h).to_ecef(x)
            }
        }
    }

    /// `R_ll^M` for a local level at mapping-frame position `x` (§1): `(R_CT^{l_i})ᵀ` in ECEF,
    /// `R_CT^{l_o}(R_CT^{l_i})ᵀ` in a local level.
    pub fn local_level_to_mapping(&self, x: &Vector3<f64>) -> Matrix3<f64> {
        if *self == MappingFrame::Local {
            return Matrix3::identity();
        }
        let (lat, lon, _) = ecef_to_geodetic_rad(&self.to_ecef(x));
        let r_i = ecef_to_enu_rad(lat, lon);
        match self {
            MappingFrame::Ecef => r_i.transpose(),
            MappingFrame::LocalLevel { lat, lon, .. } => {
                ecef_to_enu_rad(*lat, *lon) * r_i.transpose()
            }
            MappingFrame::Local => Matrix3::identity(),
        }
    }
}
