//! The GNSS session the scenario's `[rtk]` table (`rtk_scenario.rs`) asks for: the nominal
//! constellation over the survey, the rover's observations along the true antenna track, and a base station's at a
//! surveyed marker a few km away (docs/postprocess.md §8).

use nalgebra::Vector3;

pub(crate) use super::rtk_scenario::RtkScenario;

use super::constellation::nominal_sets;
use super::ephemeris::Ephemeris;
use super::observe::{CycleSlip, Epoch, ErrorModel, Receiver, observe};
use crate::geodesy::{Geodetic, ecef_to_enu_rotation, geodetic_to_ecef};
use crate::sim::survey::Survey;

/// What the simulator hands to the RINEX writers and to the test's truth.
pub(crate) struct RtkSession {
    pub(crate) ephemerides: Vec<Ephemeris>,
    pub(crate) rover: Vec<Epoch>,
    pub(crate) base: Vec<Epoch>,
    pub(crate) base_marker_ecef: Vector3<f64>,
    /// The rover's true antenna position at each of its epochs.
    pub(crate) rover_truth: Vec<(f64, Vector3<f64>)>,
}

/// Observations of rover and base from the first FINESTEERING second to the end of the survey.
pub(crate) fn generate(v: &Survey, rtk: &RtkScenario) -> RtkSession {
    let s = &v.scenario;
    let seed = s.scenario.seed;
    let t0 = (v.fine_from * rtk.rate_hz).ceil() / rtk.rate_hz;
    let n = ((v.end - t0) * rtk.rate_hz).floor().max(0.0) as u64 + 1;
    let ephemerides = nominal_sets(t0, v.end, seed);
    let site = Geodetic {
        lat_deg: s.site.lat_deg,
        lon_deg: s.site.lon_deg,
        h_m: s.site.h_m,
    };
    let enu_to_ecef = ecef_to_enu_rotation(site.lat_deg, site.lon_deg).transpose();
    let base_marker_ecef = geodetic_to_ecef(site) + enu_to_ecef * Vector3::from(rtk.base_enu_m);
    let base_geo = crate::geodesy::ecef_to_geodetic(&base_marker_ecef);
    let up = ecef_to_enu_rotation(base_geo.lat_deg, base_geo.lon_deg).transpose()
        * Vector3::new(0.0, 0.0, rtk.base_antenna_height_m);
    let base_antenna = base_marker_ecef + up;
    let rover_model = ErrorModel {
        code_sigma_m: rtk.code_sigma_m,
        phase_sigma_m: rtk.phase_sigma_m,
        multipath_m: rtk.multipath_m,
        mask_deg: rtk.mask_deg,
        cycle_slips: rtk
            .cycle_slips
            .iter()
            .map(|c| CycleSlip {
                t_s: c.t_s,
                prn: c.prn,
                cycles: [c.l1_cycles, c.l2_cycles],
            })
            .collect(),
        outages: rtk.outages.iter().map(|o| (o.t_s, o.duration_s)).collect(),
    };
    let base_model = ErrorModel {
        multipath_m: 0.0,
        cycle_slips: Vec::new(),
        outages: Vec::new(),
        ..rover_model.clone()
    };
    let rover_rx = Receiver {
        id: 1,
        clock_offset_s: rtk.rover_clock_ns * 1e-9,
    };
    let base_rx = Receiver {
        id: 2,
        clock_offset_s: rtk.base_clock_ns * 1e-9,
    };
    let track = |t: f64| v.pose_at(t).antenna_ecef;
    let rover = observe(
        &ephemerides,
        rover_rx,
        &rover_model,
        seed,
        (t0, rtk.rate_hz, n),
        &track,
    );
    let base = observe(
        &ephemerides,
        base_rx,
        &base_model,
        seed,
        (t0, rtk.rate_hz, n),
        &|_| base_antenna,
    );
    let rover_truth = rover
        .iter()
        .map(|e| (e.time, track(e.time - rover_rx.clock_offset_s)))
        .collect();
    RtkSession {
        ephemerides,
        rover,
        base,
        base_marker_ecef,
        rover_truth,
    }
}

#[cfg(test)]
mod tests {
    use crate::sim::scenario::{Scenario, ScenarioError};

    const RTK: &str = include_str!("../../../config/scenarios/demo-rtk.toml");

    fn refused(from: &str, to: &str) -> (String, String) {
        let text = RTK.replacen(from, to, 1);
        assert_ne!(text, RTK, "{from} not in demo-rtk.toml");
        match Scenario::parse(&text, "demo-rtk.toml") {
            Err(ScenarioError::Invalid { field, message, .. }) => (field, message),
            other => panic!("{to}: {other:?}"),
        }
    }

    #[test]
    fn demo_rtk_parses_and_bad_values_name_their_field() {
        let s = Scenario::parse(RTK, "demo-rtk.toml").expect("demo-rtk parses");
        let rtk = s.rtk.expect("[rtk]");
        assert_eq!(rtk.base_antenna_height_m, 1.5);
        assert_eq!(
            refused("\nrate_hz = 1.0", "\nrate_hz = 0.0"),
            ("rtk.rate_hz".into(), "must be in (0, 20] Hz".into())
        );
        assert_eq!(
            refused("mask_deg = 5.0", "mask_deg = 45.0").0,
            "rtk.mask_deg"
        );
        assert_eq!(
            refused(
                "outages = []",
                "outages = [{ t_s = 10.0, duration_s = 0.0 }]"
            )
            .0,
            "rtk.outages[0]"
        );
        let unknown = RTK.replacen("mask_deg = 5.0", "mask_deg = 5.0\nmaks = 1", 1);
        let err = Scenario::parse(&unknown, "demo-rtk.toml").expect_err("unknown key");
        assert!(err.to_string().contains("maks"), "{err}");
    }
}
