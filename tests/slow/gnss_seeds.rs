//! RTKLIB's fixed solution of the simulated 0.5 m/s walk over many seeds and times of day
//! (docs/postprocess.md §8): each seed draws new noise, ambiguities and satellite clocks, and the
//! start moves by 1 h 59 min per seed so the satellite geometry changes too. Every session must fix
//! ≥ 95 % of its epochs within 2 cm horizontal and 4 cm vertical RMS.

use crate::support;
use crate::support::gnss::{Rover, accuracy, rtklib_available, scenario_text, simulate_and_solve};

const SEEDS: u64 = 12;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "12 simulated sessions through rnx2rtkp: run optimised, cargo test --release --test slow"
)]
fn every_seed_and_geometry_fixes_to_centimetres() {
    if !rtklib_available() {
        return;
    }
    let base = scenario_text();
    let (mut worst_h, mut worst_v, mut worst_rate) = (0.0f64, 0.0f64, 1.0f64);
    for k in 0..SEEDS {
        let text = base
            .replacen("seed = 2001", &format!("seed = {}", 5000 + k), 1)
            .replacen(
                "gps_seconds = 147600.0",
                &format!("gps_seconds = {:.1}", 147_600.0 + 7140.0 * k as f64),
                1,
            );
        assert_ne!(text, base);
        let dir = support::external::temp_dir(&format!("gnss-seed-{k}"));
        simulate_and_solve(dir.path(), &text, Rover::Session, &[]);
        let (fixed, epochs, h, v) = accuracy(&dir.path().join("sim"));
        let rate = fixed as f64 / epochs as f64;
        println!("seed {k}: {fixed}/{epochs} fixed, horizontal {h:.4} m, vertical {v:.4} m");
        assert!(rate >= 0.95, "seed {k}: {fixed}/{epochs} fixed");
        assert!(h <= 0.02 && v <= 0.04, "seed {k}: {h:.4} m, {v:.4} m");
        worst_h = worst_h.max(h);
        worst_v = worst_v.max(v);
        worst_rate = worst_rate.min(rate);
    }
    println!(
        "worst of {SEEDS}: fix rate {worst_rate:.3}, horizontal {worst_h:.4} m, vertical {worst_v:.4} m"
    );
}
