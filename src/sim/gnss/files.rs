//! The GNSS files `packmap simulate` writes for a scenario with `[rtk]` (cli.md "Files",
//! docs/postprocess.md §8): `gnss/rover.obs`, `gnss/base.obs`, `gnss/nav.rnx` and the truth
//! `gnss/rover_truth.csv`.

use std::fmt::Write;

use super::rinex_obs::ObsHeader;
use super::session::{RtkScenario, RtkSession};
use super::{rinex_nav, rinex_obs};

pub(crate) const DIR: &str = "gnss";
pub(crate) const ROVER: &str = "rover.obs";
pub(crate) const BASE: &str = "base.obs";
pub(crate) const NAV: &str = "nav.rnx";
pub(crate) const TRUTH: &str = "rover_truth.csv";

/// (file name, text) of every GNSS file.
pub(crate) fn texts(
    session: &RtkSession,
    rtk: &RtkScenario,
    leap_seconds: i64,
) -> Vec<(&'static str, String)> {
    let program = format!("packmap {}", env!("CARGO_PKG_VERSION"));
    let interval = 1.0 / rtk.rate_hz;
    let rover_approx = session
        .rover_truth
        .first()
        .map_or(session.base_marker_ecef, |t| t.1);
    let rover = ObsHeader {
        marker: "ROVER".into(),
        receiver_type: "NOVATEL OEM7 (SIM)".into(),
        antenna_type: "NONE".into(),
        approx_ecef: rover_approx,
        antenna_delta_hen: [0.0; 3],
        interval_s: interval,
        leap_seconds,
    };
    let base = ObsHeader {
        marker: "BASE".into(),
        approx_ecef: session.base_marker_ecef,
        antenna_delta_hen: [rtk.base_antenna_height_m, 0.0, 0.0],
        ..rover.clone()
    };
    let mut truth = String::from("gps_week,gps_tow_s,x_m,y_m,z_m\n");
    for (t, p) in &session.rover_truth {
        let (w, s) = crate::sim::survey::week_seconds(*t);
        let _ = writeln!(truth, "{w},{s:.3},{:.4},{:.4},{:.4}", p.x, p.y, p.z);
    }
    vec![
        (ROVER, rinex_obs::write(&rover, &session.rover, &program)),
        (BASE, rinex_obs::write(&base, &session.base, &program)),
        (
            NAV,
            rinex_nav::write(&session.ephemerides, leap_seconds, &program),
        ),
        (TRUTH, truth),
    ]
}
