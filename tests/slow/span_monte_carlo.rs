//! Monte Carlo of the SPAN attitude chain (issue 33 §6): `config/scenarios/demo-span.toml` over 400
//! seeds, simulated (fake-receiver stream, replayed) and post-processed with `[attitude] source = "ins"`;
//! per axis the RMS of (exposure attitude − truth)/σ over all 4800 exposures lies in [0.9, 1.1], i.e. the
//! σ the receiver reports and post-processing writes are honest — the outage's grown σ included.
//! 400, not the 100 seeds: the INS error is correlated over 60 s and one walk lasts 85 s, so a
//! seed gives only a few independent samples; with 100 seeds the heading RMS of the error process itself
//! is 0.90 for seeds 5000…5099 and 1.02 for 7000…7399 (measured on `sim::ins::InsTrack`).

use std::path::PathBuf;

use packmap::postprocess::pipeline;
use packmap::sim::scenario::Scenario;

fn wrap180(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn span_attitude_sigma_is_honest_over_400_seeds() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/demo-span.toml");
    let text = std::fs::read_to_string(&path).expect("demo-span.toml");
    let mut sums = [0.0f64; 3];
    let mut outage = [0.0f64; 3];
    let (mut n, mut n_outage) = (0usize, 0usize);
    for seed in 0..400u64 {
        let text = text.replacen("seed = 2001", &format!("seed = {}", 7000 + seed), 1);
        let scenario = Scenario::parse(&text, "demo-span (seeded)").expect("scenario");
        let dir = tempfile::tempdir().expect("tmp");
        packmap::sim::output::simulate_to_dir(&scenario, dir.path()).expect("simulate");
        let truth: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("truth.json")).expect("truth"),
        )
        .expect("json");
        let out = dir.path().join("out");
        pipeline::run(&dir.path().join("project.toml"), &out, &mut |_, _, _| {})
            .expect("postprocess");
        let mut r = csv::Reader::from_path(out.join("exposures.csv")).expect("csv");
        for (row, t) in r
            .records()
            .map(|x| x.expect("row"))
            .zip(truth["exposures"].as_array().expect("exposures"))
        {
            let v = |k: usize| -> f64 { row[k].parse().expect("number") };
            let e = [
                v(20) - t["roll_deg"].as_f64().expect("roll"),
                v(21) - t["pitch_deg"].as_f64().expect("pitch"),
                wrap180(v(22) - t["azimuth_deg"].as_f64().expect("azimuth")),
            ];
            let in_outage = row[36].contains("ins_outage");
            for k in 0..3 {
                let z = (e[k] / v(23 + k)).powi(2);
                sums[k] += z;
                if in_outage {
                    outage[k] += z;
                }
            }
            n += 1;
            n_outage += usize::from(in_outage);
        }
    }
    assert_eq!((n, n_outage), (4800, 1600));
    for k in 0..3 {
        let rms = (sums[k] / n as f64).sqrt();
        let rms_outage = (outage[k] / n_outage as f64).sqrt();
        eprintln!("axis {k}: error/σ RMS {rms:.3} (outage exposures {rms_outage:.3})");
        assert!((0.9..=1.1).contains(&rms), "axis {k}: RMS {rms}");
        assert!(
            (0.85..=1.15).contains(&rms_outage),
            "axis {k}: outage RMS {rms_outage}"
        );
    }
}
