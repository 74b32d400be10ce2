//! `packmap postprocess --project FILE -o DIR` as cli.md defines it: a simulated survey goes through
//! post-processing and the adjustment into one directory with every file the contract lists, and
//! `summary.json` holds the keys it promises; `--no-adjust` stops at the exposures.

use crate::support;

use std::path::Path;

fn simulate(dir: &Path) {
    support::cli::ok(["simulate".as_ref(), "-o".as_ref(), dir.as_os_str()]);
}

#[test]
fn postprocess_adjusts_and_reports_in_one_directory() {
    let dir = tempfile::tempdir().expect("tmp");
    let sim = dir.path().join("sim");
    let out = dir.path().join("out");
    simulate(&sim);
    support::cli::ok([
        "postprocess".as_ref(),
        "--quiet".as_ref(),
        "--project".as_ref(),
        sim.join("project.toml").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    for file in [
        "report.html",
        "report.txt",
        "points.geojson",
        "points.csv",
        "exposures.csv",
        "summary.json",
    ] {
        assert!(out.join(file).is_file(), "{file} written");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "sigma0",
        "redundancy",
        "iterations",
        "photos",
        "points",
        "check_points",
        "horizontal_rmse_m",
        "vertical_rmse_m",
    ] {
        assert!(
            !summary[key].is_null(),
            "summary.json lacks {key}: {summary}"
        );
    }
    assert_eq!(summary["photos"], 12);
    assert_eq!(summary["postprocess"]["exposures"], 12);
    let h = summary["horizontal_rmse_m"].as_f64().unwrap();
    let v = summary["vertical_rmse_m"].as_f64().unwrap();
    assert!(h <= 0.2 && v <= 0.3, "check points {h} m / {v} m");
    let report = std::fs::read_to_string(out.join("report.txt")).unwrap();
    assert!(
        report.contains("exposures"),
        "post-processing sections in report.txt"
    );
}

#[test]
fn no_adjust_stops_at_the_exposures() {
    let dir = tempfile::tempdir().expect("tmp");
    let sim = dir.path().join("sim");
    let out = dir.path().join("out");
    simulate(&sim);
    support::cli::ok([
        "postprocess".as_ref(),
        "--quiet".as_ref(),
        "--no-adjust".as_ref(),
        "--project".as_ref(),
        sim.join("project.toml").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert!(out.join("exposures.csv").is_file());
    assert!(!out.join("points.csv").exists(), "no adjustment ran");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["exposures"], 12);
}
