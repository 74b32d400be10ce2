//! SPAN logs → the INS records of `record/ins.rs` (recording.md §1.5 "INS").

use packmap_drivers::novatel::logs::inspva::InsPva;
use packmap_drivers::novatel::logs::inspvax::InsPvax;
use packmap_drivers::novatel::logs::insstdev::{InsSigma, InsStdDev};

use crate::record::ins::{self, InsSigmas, InsSolution};
use crate::record::{
    FoxgloveTime, Header, InsPoseRecord, InsPvaRecord, InsStdDevRecord, TimeFields,
};

pub(super) fn sigmas(s: &InsSigma) -> InsSigmas {
    InsSigmas {
        latitude_m: f64::from(s.latitude_m),
        longitude_m: f64::from(s.longitude_m),
        height_m: f64::from(s.height_m),
        north_velocity_mps: f64::from(s.north_velocity_mps),
        east_velocity_mps: f64::from(s.east_velocity_mps),
        up_velocity_mps: f64::from(s.up_velocity_mps),
        roll_deg: f64::from(s.roll_deg),
        pitch_deg: f64::from(s.pitch_deg),
        azimuth_deg: f64::from(s.azimuth_deg),
    }
}

pub(super) fn solution_of_pva(p: &InsPva) -> InsSolution {
    InsSolution {
        ins_status: p.status.to_string(),
        ins_status_code: p.status.0,
        latitude_deg: p.latitude_deg,
        longitude_deg: p.longitude_deg,
        height_m: p.height_m,
        north_velocity_mps: p.north_velocity_mps,
        east_velocity_mps: p.east_velocity_mps,
        up_velocity_mps: p.up_velocity_mps,
        roll_deg: p.roll_deg,
        pitch_deg: p.pitch_deg,
        azimuth_deg: p.azimuth_deg,
    }
}

/// INSPVA / INSPVAS: `time` must already be the body time.
pub(super) fn pva_record(time: TimeFields, header: Header, p: &InsPva) -> InsPvaRecord {
    InsPvaRecord {
        time,
        header,
        solution: solution_of_pva(p),
        position_type: None,
        position_type_code: None,
        undulation_m: None,
        sigma: None,
        extended_status: None,
        time_since_update_s: None,
    }
}

/// INSPVAX: header time; the height written is ellipsoidal (MSL + undulation), as INSPVA's.
pub(super) fn pvax_record(time: TimeFields, header: Header, x: &InsPvax) -> InsPvaRecord {
    InsPvaRecord {
        time,
        header,
        solution: InsSolution {
            ins_status: x.status.to_string(),
            ins_status_code: x.status.0,
            latitude_deg: x.latitude_deg,
            longitude_deg: x.longitude_deg,
            height_m: x.ellipsoidal_height_m(),
            north_velocity_mps: x.north_velocity_mps,
            east_velocity_mps: x.east_velocity_mps,
            up_velocity_mps: x.up_velocity_mps,
            roll_deg: x.roll_deg,
            pitch_deg: x.pitch_deg,
            azimuth_deg: x.azimuth_deg,
        },
        position_type: Some(x.position_type.to_string()),
        position_type_code: Some(x.position_type.0),
        undulation_m: Some(f64::from(x.undulation_m)),
        sigma: Some(sigmas(&x.sigma)),
        extended_status: Some(x.extended_status),
        time_since_update_s: Some(u32::from(x.time_since_update_s)),
    }
}

pub(super) fn stdev_record(time: TimeFields, header: Header, s: &InsStdDev) -> InsStdDevRecord {
    InsStdDevRecord {
        time,
        header,
        sigma: sigmas(&s.sigma),
        extended_status: s.extended_status,
        time_since_update_s: u32::from(s.time_since_update_s),
    }
}

/// The Foxglove pose of a `/ins/pva` record, stamped with its `log_time`.
pub(super) fn pose_record(pva: &InsPvaRecord, log_time_ns: u64) -> InsPoseRecord {
    InsPoseRecord {
        timestamp: FoxgloveTime::from_unix_ns(log_time_ns),
        frame_id: ins::POSE_FRAME.to_string(),
        pose: ins::pose_in_ecef(&pva.solution),
        time: pva.time.clone(),
        ins_status: pva.solution.ins_status.clone(),
    }
}
