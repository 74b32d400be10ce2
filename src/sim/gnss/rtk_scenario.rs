//! The scenario's `[rtk]` table: what GNSS observations from orbits the simulator writes for
//! RTKLIB, and its domains. Below the survey, so that the scenario can hold it (the session that
//! generates the observations, `session.rs`, needs the survey).

use serde::Deserialize;

fn one() -> f64 {
    1.0
}
fn five() -> f64 {
    5.0
}
fn code_sigma() -> [f64; 2] {
    [0.25, 0.35]
}
fn phase_sigma() -> [f64; 2] {
    [0.002, 0.0025]
}
fn rover_clock() -> f64 {
    35.0
}
fn base_clock() -> f64 {
    -20.0
}

/// One injected cycle slip: `t_s` after the first epoch, on `prn`, by whole cycles on L1 and L2.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SlipSpec {
    pub(crate) t_s: f64,
    pub(crate) prn: u8,
    pub(crate) l1_cycles: i64,
    pub(crate) l2_cycles: i64,
}

/// A gap with no observations at the rover (under a bridge, in a doorway).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutageSpec {
    pub(crate) t_s: f64,
    pub(crate) duration_s: f64,
}

/// `[rtk]`: GNSS observations from orbits for RTKLIB.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RtkScenario {
    /// Observation rate of rover and base, Hz.
    #[serde(default = "one")]
    pub(crate) rate_hz: f64,
    /// The base's marker in the site's ENU frame, m (a few km: a short RTK baseline).
    pub(crate) base_enu_m: [f64; 3],
    /// Antenna reference point above the base marker, m (RINEX `ANTENNA: DELTA H/E/N`).
    pub(crate) base_antenna_height_m: f64,
    /// Tracking mask, deg.
    #[serde(default = "five")]
    pub(crate) mask_deg: f64,
    /// Zenith σ of code L1, L2, m (NovAtel OEM7 L1 C/A ≈ 0.25 m, L2 P(Y) semi-codeless worse).
    #[serde(default = "code_sigma")]
    pub(crate) code_sigma_m: [f64; 2],
    /// Zenith σ of carrier phase L1, L2, m.
    #[serde(default = "phase_sigma")]
    pub(crate) phase_sigma_m: [f64; 2],
    /// Code multipath amplitude at the horizon, m (rover only; the base is on a clear site).
    #[serde(default)]
    pub(crate) multipath_m: f64,
    /// Rover only.
    #[serde(default)]
    pub(crate) cycle_slips: Vec<SlipSpec>,
    /// Rover only.
    #[serde(default)]
    pub(crate) outages: Vec<OutageSpec>,
    /// Receiver clock offsets, ns (steered clocks: constant).
    #[serde(default = "rover_clock")]
    pub(crate) rover_clock_ns: f64,
    #[serde(default = "base_clock")]
    pub(crate) base_clock_ns: f64,
}

impl RtkScenario {
    /// The field and the reason of the first bad value.
    pub(crate) fn check(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: &str| Err((format!("rtk.{f}"), m.to_string()));
        if !(self.rate_hz > 0.0 && self.rate_hz <= 20.0) {
            return bad("rate_hz", "must be in (0, 20] Hz");
        }
        if !(0.0..=10.0).contains(&self.base_antenna_height_m) {
            return bad("base_antenna_height_m", "must be in [0, 10] m");
        }
        if self
            .base_enu_m
            .iter()
            .any(|x| !x.is_finite() || x.abs() > 50_000.0)
        {
            return bad(
                "base_enu_m",
                "each component must be finite and within 50 km",
            );
        }
        if !(0.0..=30.0).contains(&self.mask_deg) {
            return bad("mask_deg", "must be in [0, 30] deg");
        }
        let sigmas = self.code_sigma_m.iter().chain(&self.phase_sigma_m);
        if sigmas
            .chain([&self.multipath_m])
            .any(|s| !(0.0..=100.0).contains(s))
        {
            return bad("code_sigma_m", "σ and multipath must be in [0, 100] m");
        }
        for (i, s) in self.cycle_slips.iter().enumerate() {
            if s.t_s.is_nan() || s.t_s < 0.0 || s.prn == 0 || s.prn > 32 {
                return bad(&format!("cycle_slips[{i}]"), "t_s ≥ 0 and prn in 1..=32");
            }
        }
        for (i, o) in self.outages.iter().enumerate() {
            if o.t_s.is_nan() || o.t_s < 0.0 || o.duration_s.is_nan() || o.duration_s <= 0.0 {
                return bad(&format!("outages[{i}]"), "t_s ≥ 0 and duration_s > 0");
            }
        }
        Ok(())
    }
}
