//! `[ins]`: the SPAN (GNSS/INS) set-up used when `receiver.ins = true` (novatel.md §4.6): the INS's own
//! antenna lever arm and vehicle rotation, and the rates of the INS logs.

use serde::{Deserialize, Serialize};

use super::Invalid;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct Ins {
    /// IMU centre → primary antenna phase centre in the IMU body frame, m (`SETINSTRANSLATION ANT1`).
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) antenna_lever_arm_m: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) antenna_lever_arm_sigma_m: [f64; 3],
    /// IMU body → vehicle frame rotation about x, y, z, degrees (`SETINSROTATION RBV`).
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) vehicle_rotation_deg: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) vehicle_rotation_sigma_deg: [f64; 3],
    /// INSPVASB period, s: the trajectory interpolated at each mid-exposure.
    pub(crate) pva_period_s: f64,
    /// INSPVAXB period, s: the solution with its σ.
    pub(crate) pvax_period_s: f64,
    /// INSSTDEVB period, s.
    pub(crate) stdev_period_s: f64,
}

impl Default for Ins {
    fn default() -> Self {
        Ins {
            antenna_lever_arm_m: [0.0; 3],
            antenna_lever_arm_sigma_m: [0.01; 3],
            vehicle_rotation_deg: [0.0; 3],
            vehicle_rotation_sigma_deg: [1.0; 3],
            pva_period_s: 0.05,
            pvax_period_s: 1.0,
            stdev_period_s: 1.0,
        }
    }
}

/// The ONTIME periods an OEM7 receiver accepts for these logs (OEM7 manual, LOG: 0.01 … 0.05 for high
/// rates, then 0.1, 0.2, 0.25, 0.5 and whole seconds); 100 Hz is the fastest SPAN output.
fn valid_period(p: f64) -> bool {
    const FAST: [f64; 7] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5];
    p.is_finite()
        && (FAST.iter().any(|f| (p - f).abs() < 1e-9)
            || ((1.0..=3600.0).contains(&p) && (p - p.round()).abs() < 1e-9))
}

/// An enabled `[ins]`: finite offsets of a backpack's size, σ > 0, periods the receiver offers.
pub(crate) fn check_ins(ins: &Ins) -> Result<(), Invalid> {
    if let Some(v) = ins
        .antenna_lever_arm_m
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= 10.0))
    {
        return Err((
            "ins.antenna_lever_arm_m",
            format!("{v} is outside −10 … 10 m"),
        ));
    }
    if let Some(v) = ins
        .vehicle_rotation_deg
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= 360.0))
    {
        return Err((
            "ins.vehicle_rotation_deg",
            format!("{v} is outside −360 … 360°"),
        ));
    }
    for (key, values) in [
        (
            "ins.antenna_lever_arm_sigma_m",
            ins.antenna_lever_arm_sigma_m,
        ),
        (
            "ins.vehicle_rotation_sigma_deg",
            ins.vehicle_rotation_sigma_deg,
        ),
    ] {
        if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err((key, format!("{v} is not a σ > 0")));
        }
    }
    for (key, p) in [
        ("ins.pva_period_s", ins.pva_period_s),
        ("ins.pvax_period_s", ins.pvax_period_s),
        ("ins.stdev_period_s", ins.stdev_period_s),
    ] {
        if !valid_period(p) {
            return Err((
                key,
                format!(
                    "{p} s is not an ONTIME period: 0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5 or whole seconds 1 … 3600"
                ),
            ));
        }
    }
    Ok(())
}
