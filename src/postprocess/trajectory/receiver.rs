//! The session's own real-time solution, `/gnss/bestpos`, as a trajectory (postprocess.md §1.2
//! `receiver`).

use nalgebra::Matrix3;

use super::{Epoch, Quality, Trajectory, enu_cov_to_ecef, llh_to_ecef};
use crate::geodesy::gpstime::GpsTime;
use crate::postprocess::error::{PostError, Result};
use crate::record::BestPos;

/// The default `accept_types`: the RTK integer and float solutions (postprocess.md §1.2).
pub(crate) const DEFAULT_ACCEPT_TYPES: [&str; 6] = [
    "NARROW_INT",
    "WIDE_INT",
    "L1_INT",
    "NARROW_FLOAT",
    "L1_FLOAT",
    "IONOFREE_FLOAT",
];

/// BESTPOS position types mapped onto RTKLIB's quality classes.
pub(crate) fn quality_of(position_type: &str) -> Quality {
    match position_type {
        t if t.ends_with("_INT") || t == "RTK_DIRECT_INS" => Quality::Fix,
        t if t.ends_with("_FLOAT") => Quality::Float,
        "WAAS" => Quality::Sbas,
        "PSRDIFF" | "INS_PSRDIFF" => Quality::Dgps,
        t if t.starts_with("PPP") => Quality::Ppp,
        _ => Quality::Single,
    }
}

/// BESTPOS records (GPS-sorted) → trajectory: h = height_msl + undulation, WGS84 only, SOL_COMPUTED
/// only, position types in `accept_types`.
pub(crate) fn from_bestpos(
    records: &[BestPos],
    accept_types: &[String],
    session: &str,
) -> Result<Trajectory> {
    let mut epochs: Vec<Epoch> = Vec::new();
    let mut skipped = 0usize;
    for (i, b) in records.iter().enumerate() {
        let (Some(week), Some(seconds)) = (b.time.gps_week, b.time.gps_seconds) else {
            skipped += 1;
            continue;
        };
        if b.solution_status != "SOL_COMPUTED" || !accept_types.contains(&b.position_type) {
            skipped += 1;
            continue;
        }
        if b.datum_id != 61 {
            return Err(PostError::InFile {
                path: session.to_string(),
                message: format!(
                    "/gnss/bestpos record {i}: datum {} is not WGS84 (61)",
                    b.datum_id
                ),
            });
        }
        let Some(t) = GpsTime::from_week_seconds(week, seconds) else {
            skipped += 1;
            continue;
        };
        if epochs.last().is_some_and(|e| e.t >= t) {
            // A repeated epoch (two ports, a reconnect): keep the first.
            continue;
        }
        let h = b.height_msl_m + b.undulation_m;
        let c_enu = Matrix3::from_diagonal(&nalgebra::Vector3::new(
            b.longitude_sigma_m.powi(2),
            b.latitude_sigma_m.powi(2),
            b.height_sigma_m.powi(2),
        ));
        epochs.push(Epoch {
            t,
            ecef: llh_to_ecef(b.latitude_deg, b.longitude_deg, h),
            cov: Some(enu_cov_to_ecef(b.latitude_deg, b.longitude_deg, &c_enu)),
            quality: quality_of(&b.position_type),
            ratio: None,
            line: 0,
        });
    }
    let mut warnings = Vec::new();
    if skipped > 0 {
        warnings.push(format!(
            "{session}: {skipped} BESTPOS records skipped (not SOL_COMPUTED, type not in accept_types, or untimed)"
        ));
    }
    Ok(Trajectory {
        source: "bestpos",
        variant: "BESTPOS (real time)".into(),
        file: session.to_string(),
        epochs,
        epochs_with_velocity: 0,
        warnings,
    })
}
