//! `packmap calibrate camera` against simulated truth: self-calibration on a target field with the bundle
//! engine recovers the DC260's interior orientation within its σ, and three such calibrations compared
//! as in the thesis' Table 6.1 agree with each other and the truth.

use packmap::bundle::adjust::Options;
use packmap::bundle::camera::{C, IO_NAMES, Interior, K1, K2, XO, YO};
use packmap::calibrate::camera_compare::{self, Calibration};
use packmap::calibrate::field_sim::{self, FieldConfig, dc260};
use packmap::calibrate::target_field::{self, SelfCalibration};

const ESTIMATE: [usize; 5] = [C, XO, YO, K1, K2];

fn session_config(seed: u64) -> FieldConfig {
    FieldConfig {
        seed,
        exposures: 15,
        targets: 60,
        rolled_images: true,
        ..FieldConfig::default()
    }
}

fn self_calibrate(seed: u64) -> SelfCalibration {
    let cfg = session_config(seed);
    let mut session = field_sim::simulate(&cfg);
    // Start from the indicated principal point and no distortion, 1 % off in c (bundle.md §2.2).
    session.observed.cameras[0].interior = Interior::ideal(1702.4 * 1.01, 768.0, 512.0);
    target_field::self_calibrate(&session.observed, 0, &ESTIMATE, &Options::default())
        .expect("self-calibrates")
}

#[test]
fn self_calibration_recovers_the_interior_orientation() {
    let truth = dc260();
    let cal = self_calibrate(7);
    eprintln!(
        "σ0 {:.3}, redundancy {}, {} photos, {} image points",
        cal.sigma0, cal.redundancy, cal.photos, cal.image_points
    );
    assert_eq!(cal.photos, 15);
    // σ0 near 1: the image σ of the simulation is the weight's.
    assert!((0.85..1.15).contains(&cal.sigma0), "σ0 {}", cal.sigma0);
    for &k in &ESTIMATE {
        let s = cal.sigma[k].expect("estimated");
        let e = cal.values[k] - truth.values[k];
        eprintln!(
            "{}: {:.6e} ± {:.2e} (truth {:.6e})",
            IO_NAMES[k], cal.values[k], s, truth.values[k]
        );
        assert!(e.abs() < 4.0 * s, "{}: error {e:e} vs σ {s:e}", IO_NAMES[k]);
    }
    // A target field with 0.3 px targets pins c and the principal point to a fraction of a pixel.
    assert!(cal.sigma[C].expect("c") < 1.0 && cal.sigma[XO].expect("xo") < 1.0);
    // Constants stay constants.
    assert!(cal.sigma[packmap::bundle::camera::P1].is_none());
}

#[test]
fn three_calibrations_compared_as_table_6_1() {
    let cals: Vec<Calibration> = [11, 12, 13]
        .iter()
        .map(|&seed| {
            let c = self_calibrate(seed);
            Calibration {
                name: format!("session {seed}"),
                values: c.values,
                sigma: c.sigma,
            }
        })
        .collect();
    let cmp = camera_compare::compare(&cals, 1536.0, 1024.0).expect("compares");
    eprint!("{}", camera_compare::table_text(&cmp));
    let truth = dc260();
    assert_eq!(
        cmp.rows.iter().map(|r| r.index).collect::<Vec<_>>(),
        ESTIMATE.to_vec()
    );
    for row in &cmp.rows {
        // The mean of three is within 4 σ/√3 of the truth (σ the calibrations' mean reported σ).
        let mean_sigma = row.values.iter().map(|(_, s)| s.expect("σ")).sum::<f64>() / 3.0;
        let e = row.mean - truth.values[row.index];
        assert!(
            e.abs() < 4.0 * mean_sigma / 3f64.sqrt(),
            "{}: {e:e} vs {mean_sigma:e}",
            IO_NAMES[row.index]
        );
        // The spread between calibrations is of the order of their σ (sample σ of three values).
        let spread = row.spread.expect("three");
        assert!(
            spread < 4.0 * mean_sigma,
            "{}: spread {spread:e} vs σ {mean_sigma:e}",
            IO_NAMES[row.index]
        );
    }
    // Radial distortion above 10 px at the corner, calibrations within 2 px of each other there
    // (thesis §6.1.1, bundle.md §2.3).
    assert!(
        cmp.corner_distortion_px.iter().all(|d| *d > 10.0),
        "{:?}",
        cmp.corner_distortion_px
    );
    assert!(
        cmp.corner_difference_px < 2.0,
        "{}",
        cmp.corner_difference_px
    );
}
