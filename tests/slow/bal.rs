//! `packmap bal` on the shared BAL problems (bundle.md §9 acceptance; cli.md JSON contract).
//!
//! Data: `$PACKMAP_DATA/bal/` (default `../shared/data` relative to the workspace root). When the files are
//! absent the tests print that they skip and pass (and fail under `PACKMAP_REQUIRE_DATA=1`).

use crate::support;

use std::path::PathBuf;

fn data(name: &str) -> Option<PathBuf> {
    support::external::data_file(&format!("bal/{name}"))
}

fn run_json(path: &PathBuf) -> serde_json::Value {
    run_json_with(path, &[])
}

fn run_json_with(path: &PathBuf, extra: &[&str]) -> serde_json::Value {
    let out = support::cli::command()
        .arg("bal")
        .arg(path)
        .arg("--json")
        .args(extra)
        .output()
        .expect("run packmap");
    assert!(
        out.status.success(),
        "packmap bal failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn problem_49_7776_initial_and_final_cost() {
    let Some(path) = data("problem-49-7776-pre.txt") else {
        return;
    };
    let v = run_json(&path);
    assert_eq!(v["cameras"], 49);
    assert_eq!(v["points"], 7776);
    assert_eq!(v["observations"], 31843);
    let initial = v["initial_cost"].as_f64().expect("initial_cost");
    assert!(
        ((initial - 8.50912460680840e5) / 8.50912460680840e5).abs() < 1e-10,
        "initial cost {initial}"
    );
    let final_cost = v["final_cost"].as_f64().expect("final_cost");
    assert!(final_cost <= 1.3345e4, "final cost {final_cost}");
    assert_eq!(v["termination"], "converged");
    assert_eq!(v["behind_camera_initial"], 31);
    // Ceres prints 8.57e6 for the initial gradient max norm (bundle.md §9).
    let g = v["initial_gradient_max_norm"].as_f64().expect("gradient");
    assert!((g - 8.568e6).abs() < 1e3, "gradient max norm {g}");
    for key in [
        "iterations",
        "seconds",
        "linear_solver",
        "threads",
        "behind_camera_final",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
}

/// The sparse reduced camera system (issue 14) reaches the dense one's minimum on Ladybug, in the
/// same iterations; `auto` chooses it for 49 cameras.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn sparse_and_dense_schur_reach_the_same_minimum() {
    let Some(path) = data("problem-49-7776-pre.txt") else {
        return;
    };
    let dense = run_json_with(&path, &["--linear-solver", "dense_schur"]);
    let sparse = run_json_with(&path, &["--linear-solver", "sparse_schur"]);
    assert_eq!(dense["linear_solver"], "dense_schur");
    assert_eq!(sparse["linear_solver"], "sparse_schur");
    let (d, s) = (
        dense["final_cost"].as_f64().unwrap(),
        sparse["final_cost"].as_f64().unwrap(),
    );
    assert!(((d - s) / d).abs() < 1e-8, "dense {d}, sparse {s}");
    assert_eq!(dense["iterations"], sparse["iterations"]);
    assert_eq!(sparse["termination"], "converged");
    assert_eq!(run_json(&path)["linear_solver"], "sparse_schur");
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn problem_49_7776_gradient_norms_check_the_jacobian() {
    let Some(path) = data("problem-49-7776-pre.txt") else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("read");
    let p = packmap::bundle::bal::parse(&text).expect("parse");
    let (max, two) = packmap::bundle::bal::gradient_norms(&p).expect("one thread cannot fail");
    // ‖g‖₂ = 2.39615629e7 (6 digits reproduced by finite differences), ‖g‖∞ = 8.568e6 (§9).
    assert!(
        ((two - 2.39615629e7) / 2.39615629e7).abs() < 1e-6,
        "‖g‖₂ = {two}"
    );
    assert!(((max - 8.568e6) / 8.568e6).abs() < 1e-3, "‖g‖∞ = {max}");
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn dubrovnik_3_7_cost_and_convergence() {
    let Some(path) = data("dubrovnik-3-7-pre.txt") else {
        return;
    };
    let v = run_json(&path);
    let initial = v["initial_cost"].as_f64().expect("initial_cost");
    assert!(
        ((initial - 2.764219984422159e3) / 2.764219984422159e3).abs() < 1e-10,
        "initial cost {initial}"
    );
    let final_cost = v["final_cost"].as_f64().expect("final_cost");
    assert!(final_cost < 1e-6 * initial, "final cost {final_cost}");
    assert_eq!(v["termination"], "converged");
}

/// `packmap bal PATH` exits 1 with nothing on stdout (nothing solved); its stderr.
fn refused(path: &std::path::Path) -> String {
    let out = support::cli::command()
        .arg("bal")
        .arg(path)
        .output()
        .expect("run packmap");
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "nothing solved");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn malformed_file_names_line_and_token() {
    let dir = std::env::temp_dir().join(format!("packmap-bal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("bad.txt");
    std::fs::write(&path, "1 1 1\n0 0 1.0 2.0\n0 0 0 0 0 -5 x 0 0\n1 2 3\n").expect("write");
    let err = refused(&path);
    assert!(
        err.contains("bad.txt") && err.contains("line 3") && err.contains("camera 0 f"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A problem of two camera groups that share no point is refused before the solve, naming the first
/// camera not tied to camera 0 (issue 14, item 4); so is a point seen from one camera only.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn disconnected_and_underdetermined_problems_are_refused_by_name() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Cameras 0-1 see points 0-4, cameras 2-3 points 5-9.
    let mut text = String::from("4 10 20\n");
    for j in 0..10 {
        let first = if j < 5 { 0 } else { 2 };
        for c in first..first + 2 {
            text.push_str(&format!("{c} {j} {}.5 -{}.25\n", 10 * c + j, j));
        }
    }
    for c in 0..4 {
        text.push_str(&format!("0 0 0 {c} 0 -10 500 0 0\n"));
    }
    for j in 0..10 {
        text.push_str(&format!("{j} 0.5 1\n"));
    }
    let run = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        refused(&path)
    };
    let err = run("two.txt", &text);
    assert!(
        err.contains("two.txt: cannot be adjusted: camera 2 shares no point, directly or through other cameras, with camera 0: the cameras fall into 2 groups that are not tied together (the largest has 2 cameras, camera 2's 2); adjust each group on its own or add points seen from both"),
        "{err}"
    );
    // Point 7 observed by camera 3 only (its camera-2 observation now names point 0).
    let one = text.replacen("2 7 27.5 -7.25", "2 0 27.5 -7.25", 1);
    assert_ne!(one, text);
    let err = run("one.txt", &one);
    assert!(
        err.contains("one.txt: cannot be adjusted: point 7 is seen by 1 camera(s): intersecting a point needs at least 2 cameras"),
        "{err}"
    );
}

/// More threads than cores are clamped to the cores with a note (issue 15): the solve runs, with
/// the same result. Zero threads are refused before the file is read.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn more_threads_than_cores_are_clamped_with_a_note() {
    let Some(path) = data("dubrovnik-3-7-pre.txt") else {
        return;
    };
    let out = support::cli::command()
        .arg("bal")
        .arg(&path)
        .args(["--json", "--threads", "100000"])
        .output()
        .expect("run packmap");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("note: --threads 100000: this machine has"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert_eq!(v["threads"].as_u64(), Some(cores as u64), "{v}");
    assert_eq!(v["termination"], "converged");
    let zero = support::cli::command()
        .args(["bal", "no-such-problem.txt", "--threads", "0"])
        .output()
        .expect("run packmap");
    assert_eq!(zero.status.code(), Some(1));
    let err = String::from_utf8_lossy(&zero.stderr);
    assert!(err.contains("--threads 0: allowed is 1 to"), "{err}");
}
