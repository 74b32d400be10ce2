//! The thesis' Table 6.16 as the thesis ran it (issue 31; README "The thesis' tests as the thesis ran
//! them"): the DMC for initial values only, each test's GPS offset and noise from Tables 6.10–6.12.
//! Over 100 seeds each, the thesis' own RMSEs are plausible draws of the two-line scenarios
//! (config/scenarios/thesis-as-run-test{1,2,3}.toml: measured percentiles H 37 / 13 / 59, V 70 / 9 / 55)
//! and are not of the same tests on one street line (thesis-as-run-collinear-test*.toml: V 4 / 1 / 4,
//! the network swinging 1.7–3.5 m about the line). The bounds leave room for the percentiles' own
//! sampling error at 100 seeds (about ±5).

use crate::support;

use std::path::Path;

/// Table 6.16: horizontal and vertical check-point RMSE of Tests 1–3 [m].
const THESIS_RMSE: [(f64, f64); 3] = [(0.17, 0.23), (0.09, 0.04), (0.13, 0.09)];

/// Per cent of 100 seeds whose horizontal and vertical RMSE are at most the thesis' ones, and the
/// pooled vertical RMSE.
fn percentiles(scenario: &str, test: usize) -> (f64, f64, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("config/scenarios/{scenario}{test}.toml"));
    let out = support::cli::command()
        .args([
            "plan",
            "--target",
            "1e9,1e9",
            "--monte-carlo",
            "100",
            "--json",
            "--scenario",
        ])
        .arg(&path)
        .output()
        .expect("run packmap plan");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let mc = &v["monte_carlo"][0];
    assert_eq!(mc["seeds"].as_u64(), Some(100), "{}", mc["failures"]);
    let rows = mc["per_seed"].as_array().expect("per_seed");
    let (th, tv) = THESIS_RMSE[test - 1];
    let pct = |axis: &str, value: f64| {
        let below = rows
            .iter()
            .filter(|r| r[axis][2].as_f64().is_some_and(|x| x <= value))
            .count();
        100.0 * below as f64 / rows.len() as f64
    };
    (
        pct("horizontal", th),
        pct("vertical", tv),
        mc["vertical_rmse_m"].as_f64().expect("v"),
    )
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "600 simulated surveys: cargo test --release --test slow"
)]
fn the_thesis_results_are_plausible_draws_of_two_lines_and_not_of_one() {
    for test in 1..=3 {
        let (h, v, rmse) = percentiles("thesis-as-run-test", test);
        assert!(
            (2.5..=97.5).contains(&h) && (2.5..=97.5).contains(&v),
            "Test {test}: H {h} %, V {v} %"
        );
        assert!(
            rmse < 0.3,
            "Test {test}: two lines, vertical RMSE {rmse:.3} m"
        );
        let (h, v, rmse) = percentiles("thesis-as-run-collinear-test", test);
        assert!(
            v <= 10.0 && h <= 15.0,
            "Test {test} on one line: H {h} %, V {v} %"
        );
        assert!(
            rmse > 1.0,
            "Test {test} on one line: vertical RMSE {rmse:.3} m"
        );
    }
}
