//! GNSS trajectories in one internal form: GPS time, ECEF position and ECEF covariance (postprocess.md
//! §1.2). Readers: RTKLIB `.pos` ([`pos`]), a CSV through a column map ([`csv_map`]), the session's own
//! BESTPOS ([`receiver`]). MARKPOS is no trajectory (no interpolation) and is handled by the pipeline.

pub mod csv_map;
pub(crate) mod fix;
pub mod pos;
pub(crate) mod receiver;

use nalgebra::{Matrix3, Vector3};

use crate::geodesy::gpstime::GpsTime;
use crate::geodesy::{Geodetic, ecef_to_enu_rotation, ecef_to_geodetic, geodetic_to_ecef};

/// Solution quality, RTKLIB's Q codes (postprocess.md §1.2) with BESTPOS types mapped onto them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quality {
    Fix,
    Float,
    Sbas,
    Dgps,
    Single,
    Ppp,
    Other(u32),
}

impl Quality {
    pub fn from_q(q: u32) -> Quality {
        match q {
            1 => Quality::Fix,
            2 => Quality::Float,
            3 => Quality::Sbas,
            4 => Quality::Dgps,
            5 => Quality::Single,
            6 => Quality::Ppp,
            other => Quality::Other(other),
        }
    }

    pub(crate) fn q(self) -> u32 {
        match self {
            Quality::Fix => 1,
            Quality::Float => 2,
            Quality::Sbas => 3,
            Quality::Dgps => 4,
            Quality::Single => 5,
            Quality::Ppp => 6,
            Quality::Other(q) => q,
        }
    }

    /// The `pos_quality` column of exposures.csv (postprocess.md §5.1).
    pub(crate) fn name(self) -> String {
        match self {
            Quality::Fix => "fix".into(),
            Quality::Float => "float".into(),
            Quality::Sbas => "sbas".into(),
            Quality::Dgps => "dgps".into(),
            Quality::Single => "single".into(),
            Quality::Ppp => "ppp".into(),
            Quality::Other(q) => format!("q{q}"),
        }
    }

    /// The exposure flag a window epoch of this quality raises (postprocess.md §3 "Quality", §5.1).
    pub(crate) fn flag(self) -> Option<&'static str> {
        match self {
            Quality::Float => Some("float"),
            Quality::Dgps => Some("dgps"),
            Quality::Single => Some("single"),
            _ => None,
        }
    }
}

/// One trajectory epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct Epoch {
    pub t: GpsTime,
    pub ecef: Vector3<f64>,
    /// ECEF covariance, m². `None` when the source gives no σ.
    pub cov: Option<Matrix3<f64>>,
    pub quality: Quality,
    /// RTKLIB's ambiguity ratio test value (`ratio` column of a `.pos`); `None` for other sources.
    pub ratio: Option<f64>,
    /// Source line (1-based) for messages; 0 for records from a session.
    pub line: u64,
}

/// A trajectory read from one source.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `rtklib` | `csv` | `bestpos` (the `pos_source` column).
    pub(crate) source: &'static str,
    /// The variant for the report: `llh`, `llh-dms`, `xyz`, `enu`, time system and form.
    pub variant: String,
    /// The file (or session) it came from, for messages.
    pub(crate) file: String,
    /// Sorted by time, strictly increasing.
    pub epochs: Vec<Epoch>,
    /// Epochs whose data lines held velocity columns (kept for the report only).
    pub(crate) epochs_with_velocity: usize,
    /// Things the report should say (e.g. leap seconds from the built-in table).
    pub(crate) warnings: Vec<String>,
}

impl Trajectory {
    /// Keep only epochs whose quality is accepted (postprocess.md §3 "Quality": removed first, which
    /// may open gaps). Returns the number removed.
    pub(crate) fn retain_quality(&mut self, accept: impl Fn(Quality) -> bool) -> usize {
        let before = self.epochs.len();
        self.epochs.retain(|e| accept(e.quality));
        before - self.epochs.len()
    }
}

/// Rotate a local ENU covariance at (lat, lon) into ECEF: `C_ecef = Rᵀ C_enu R`, R = ECEF → ENU.
pub(crate) fn enu_cov_to_ecef(lat_deg: f64, lon_deg: f64, c_enu: &Matrix3<f64>) -> Matrix3<f64> {
    let r = ecef_to_enu_rotation(lat_deg, lon_deg);
    r.transpose() * c_enu * r
}

/// Rotate an ECEF covariance into local ENU at the position.
pub(crate) fn ecef_cov_to_enu(ecef: &Vector3<f64>, c_ecef: &Matrix3<f64>) -> Matrix3<f64> {
    let g = ecef_to_geodetic(ecef);
    let r = ecef_to_enu_rotation(g.lat_deg, g.lon_deg);
    r * c_ecef * r.transpose()
}

/// An ENU covariance from σ north/east/up and the plain covariances (m²).
pub fn enu_cov(sn: f64, se: f64, su: f64, c_ne: f64, c_nu: f64, c_eu: f64) -> Matrix3<f64> {
    Matrix3::new(
        se * se,
        c_ne,
        c_eu,
        c_ne,
        sn * sn,
        c_nu,
        c_eu,
        c_nu,
        su * su,
    )
}

pub(crate) fn llh_to_ecef(lat_deg: f64, lon_deg: f64, h_m: f64) -> Vector3<f64> {
    geodetic_to_ecef(Geodetic {
        lat_deg,
        lon_deg,
        h_m,
    })
}

/// RTKLIB's signed square roots of covariances (postprocess.md §1.2): `cov = sign(v)·v²`.
pub(crate) fn signed_root_to_cov(v: f64) -> f64 {
    v.signum() * v * v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_roots_rebuild_covariances() {
        // postprocess.md §7.6: sdne = −1.6404 → −2.691 m².
        assert!((signed_root_to_cov(-1.6404) + 2.690_912_16).abs() < 1e-9);
        assert_eq!(signed_root_to_cov(0.5), 0.25);
        assert_eq!(signed_root_to_cov(0.0), 0.0);
    }

    #[test]
    fn enu_covariance_round_trips_through_ecef() {
        let c = enu_cov(0.02, 0.01, 0.05, 1e-5, -2e-5, 3e-6);
        let x = llh_to_ecef(51.08, -114.13, 1100.0);
        let g = ecef_to_geodetic(&x);
        let back = ecef_cov_to_enu(&x, &enu_cov_to_ecef(g.lat_deg, g.lon_deg, &c));
        assert!((back - c).abs().max() < 1e-15);
    }
}
