//! `packmap measure` on rendered photos (issue 19, item 4): `simulate --images` draws the demo's
//! survey with blur, noise, uneven exposure, poles that hide part of some targets and blobs that are
//! no target, and writes the exact target centres (images/targets.csv) and the hidden ones
//! (images/occluded.csv). Then `postprocess` (for the exposures), `measure`, and `adjust`, with no
//! manual step. Three surveys, each with its own seed: one with every target a known check point,
//! one with half of them unknown, one with dark targets and no point known at all.
//!
//! Asserted against the truth:
//! - recall: at least 99 % of the target images whose disc is whole in the photo (not hidden, not cut
//!   by the frame), of targets visible in two or more photos;
//! - no wrong correspondence: every automatic row is within 1 px of the true centre of the point it
//!   names (a known point), or of one true point for all rows of a new point, which no other new point
//!   names;
//! - centring RMS ≤ 0.05 px against the truth, over the whole targets;
//! - the check-point RMSE of `adjust` on the measured rows within 5 % (and 2 mm) of the same
//!   adjustment on the true image coordinates with noise of the same size.

use crate::support;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

/// (photo, point) → (x, y) of a CSV with those columns.
fn table(path: &Path) -> Vec<(String, String, f64, f64, Option<String>)> {
    let text = std::fs::read_to_string(path).expect("read csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |n: &str| col(n).map_or(0.0, |k| f[k].parse().expect("number"));
            (
                f[col("photo").expect("photo")].to_string(),
                f[col("point").expect("point")].to_string(),
                num("x_px"),
                num("y_px"),
                col("source").map(|k| f[k].to_string()),
            )
        })
        .collect()
}

struct Case {
    name: &'static str,
    scenario_seed: u64,
    /// Known points left in control.csv (`None` = all).
    keep_known: Option<usize>,
    flags: &'static [&'static str],
}

/// Image σ of the rows used for the truth adjustment's noise: a tiny deterministic generator (the
/// test needs noise of a given size, not a particular stream).
fn noise(k: usize, sigma: f64) -> f64 {
    let mut x = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    let mut u = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let (a, b) = (u().max(1e-12), u());
    sigma * (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

fn run_case(case: &Case) {
    let tmp = support::external::temp_dir(&format!("measure-{}", case.name));
    let dir = tmp.path().join("survey");
    let scenario = tmp.path().join("scenario.toml");
    let demo = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/demo.toml"),
    )
    .expect("demo scenario");
    std::fs::write(
        &scenario,
        demo.replacen("seed = 2001", &format!("seed = {}", case.scenario_seed), 1),
    )
    .expect("write scenario");
    let d = dir.to_str().expect("utf-8");
    let mut args = vec![
        "simulate",
        "--scenario",
        scenario.to_str().expect("utf-8"),
        "--images",
        "-o",
        d,
    ];
    args.extend(case.flags);
    support::cli::ok(&args);
    let project = dir.join("project.toml");
    let p = project.to_str().expect("utf-8");
    let out = dir.join("out");
    support::cli::ok([
        "postprocess",
        "--project",
        p,
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    // The simulated measurements stand in for clicks; the automatic measurement starts without them.
    std::fs::remove_file(dir.join("measurements.csv")).expect("remove");
    let control = std::fs::read_to_string(dir.join("control.csv")).expect("control");
    if let Some(n) = case.keep_known {
        let kept: Vec<&str> = control.lines().take(1 + n).collect();
        std::fs::write(dir.join("control.csv"), kept.join("\n") + "\n").expect("control");
    }
    let known: BTreeSet<String> = control
        .lines()
        .skip(1)
        .take(case.keep_known.unwrap_or(usize::MAX))
        .map(|l| l.split(',').next().expect("id").to_string())
        .collect();
    let summary: serde_json::Value = serde_json::from_str(&support::cli::ok([
        "measure",
        "--project",
        p,
        "--from",
        out.to_str().expect("utf-8"),
        "--json",
    ]))
    .expect("json");
    let truth = table(&dir.join("images/targets.csv"));
    let occluded: BTreeSet<(String, String)> = table_pairs(&dir.join("images/occluded.csv"));
    let measured = table(&dir.join("measurements.csv"));
    check_case(case, &truth, &occluded, &measured, &known, &summary);
    if !known.is_empty() {
        compare_adjustments(&dir, p, &out, &truth, &measured);
    }
}

fn table_pairs(path: &Path) -> BTreeSet<(String, String)> {
    std::fs::read_to_string(path)
        .expect("occluded.csv")
        .lines()
        .skip(1)
        .filter_map(|l| l.split_once(','))
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

type Rows = [(String, String, f64, f64, Option<String>)];

fn check_case(
    case: &Case,
    truth: &Rows,
    occluded: &BTreeSet<(String, String)>,
    measured: &Rows,
    known: &BTreeSet<String>,
    summary: &serde_json::Value,
) {
    let name = case.name;
    // The disc and card are whole in the photo: 30 px from the frame (the card's half-width is 20 px
    // at the demo's 40 m), and not hidden by a pole.
    let whole = |r: &(String, String, f64, f64, Option<String>)| {
        r.2 > 30.0
            && r.3 > 30.0
            && r.2 < 1536.0 - 30.0
            && r.3 < 1024.0 - 30.0
            && !occluded.contains(&(r.0.clone(), r.1.clone()))
    };
    let mut photos_of: BTreeMap<&str, usize> = BTreeMap::new();
    for r in truth {
        *photos_of.entry(&r.1).or_default() += 1;
    }
    let expected: Vec<_> = truth
        .iter()
        .filter(|r| whole(r) && photos_of[r.1.as_str()] >= 2)
        .collect();
    // Each automatic row is assigned to the true target whose centre it is within 1 px of.
    let mut identity: HashMap<String, BTreeSet<String>> = HashMap::new();
    let mut errors = Vec::new();
    let mut found: BTreeSet<(String, String)> = BTreeSet::new();
    for m in measured {
        assert_eq!(
            m.4.as_deref(),
            Some("auto"),
            "{name}: every row is automatic"
        );
        let nearest = truth
            .iter()
            .filter(|t| t.0 == m.0)
            .map(|t| ((t.2 - m.2).hypot(t.3 - m.3), t))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((e, t)) = nearest.filter(|(e, _)| *e < 1.0) else {
            panic!(
                "{name}: {} point {} at ({:.1}, {:.1}) is on no target",
                m.0, m.1, m.2, m.3
            );
        };
        if known.contains(&m.1) {
            assert_eq!(
                m.1, t.1,
                "{name}: {} identified as {} is target {}",
                m.0, m.1, t.1
            );
        }
        identity.entry(m.1.clone()).or_default().insert(t.1.clone());
        found.insert((t.0.clone(), t.1.clone()));
        if whole(t) {
            errors.push(e);
        }
    }
    let mut seen_targets = BTreeSet::new();
    for (point, targets) in &identity {
        assert_eq!(
            targets.len(),
            1,
            "{name}: point {point} is the targets {targets:?}"
        );
        let t = targets.iter().next().expect("one");
        assert!(
            seen_targets.insert(t.clone()),
            "{name}: target {t} has two names"
        );
    }
    let recalled = expected
        .iter()
        .filter(|r| found.contains(&(r.0.clone(), r.1.clone())))
        .count();
    let recall = recalled as f64 / expected.len() as f64;
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    println!(
        "{name}: recall {recalled}/{} = {:.4}, {} rows, {} new points, centring RMS {rms:.4} px (max {:.4}), \
         {} distractor/unmatched detections, {} rejected, {:.2} s detect",
        expected.len(),
        recall,
        measured.len(),
        summary["new_points"],
        errors.iter().copied().fold(0.0, f64::max),
        summary["unmatched_detections"],
        summary["rejected"].as_array().map_or(0, Vec::len),
        summary["seconds_detect"].as_f64().unwrap_or(0.0),
    );
    assert!(recall >= 0.99, "{name}: recall {recall}");
    assert!(rms <= 0.05, "{name}: centring RMS {rms} px");
}

/// `adjust` on the measured rows and on the truth with noise of the measured size, same pairs.
fn compare_adjustments(dir: &Path, project: &str, out: &Path, truth: &Rows, measured: &Rows) {
    let by_pair: HashMap<(&str, &str), (f64, f64)> = truth
        .iter()
        .map(|t| ((t.0.as_str(), t.1.as_str()), (t.2, t.3)))
        .collect();
    // The measured rows' error size, per axis, over the known points (whose names are the truth's).
    let errs: Vec<f64> = measured
        .iter()
        .filter_map(|m| {
            let t = by_pair.get(&(m.0.as_str(), m.1.as_str()))?;
            Some([m.2 - t.0, m.3 - t.1])
        })
        .flatten()
        .collect();
    let sigma = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    let mut text = String::from("photo,point,x_px,y_px,sigma_px\n");
    for (k, m) in measured.iter().enumerate() {
        // A new point's rows get the truth of the target they lie on.
        let t = truth
            .iter()
            .filter(|t| t.0 == m.0)
            .min_by(|a, b| {
                (a.2 - m.2)
                    .hypot(a.3 - m.3)
                    .total_cmp(&(b.2 - m.2).hypot(b.3 - m.3))
            })
            .expect("a target");
        text += &format!(
            "{},{},{},{},0.1\n",
            m.0,
            m.1,
            t.2 + noise(2 * k, sigma),
            t.3 + noise(2 * k + 1, sigma)
        );
    }
    std::fs::write(dir.join("truth-measurements.csv"), text).expect("write");
    let toml = std::fs::read_to_string(project).expect("project");
    let truth_project = dir.join("project-truth.toml");
    std::fs::write(
        &truth_project,
        toml.replacen(
            "measurements = \"measurements.csv\"",
            "measurements = \"truth-measurements.csv\"",
            1,
        ),
    )
    .expect("write");
    let rmse = |project: &str, o: &str| -> (f64, f64) {
        let o = dir.join(o);
        support::cli::ok([
            "adjust",
            "--project",
            project,
            "--from",
            out.to_str().expect("utf-8"),
            "-o",
            o.to_str().expect("utf-8"),
        ]);
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(o.join("summary.json")).expect("summary"),
        )
        .expect("json");
        (
            s["horizontal_rmse_m"].as_f64().expect("H"),
            s["vertical_rmse_m"].as_f64().expect("V"),
        )
    };
    let auto = rmse(project, "adjusted");
    let exact = rmse(truth_project.to_str().expect("utf-8"), "adjusted-truth");
    println!(
        "check points: measured H {:.4} V {:.4} m; truth + {sigma:.3} px noise H {:.4} V {:.4} m",
        auto.0, auto.1, exact.0, exact.1
    );
    for (a, b, what) in [
        (auto.0, exact.0, "horizontal"),
        (auto.1, exact.1, "vertical"),
    ] {
        assert!(
            (a - b).abs() <= (0.05 * b).max(0.002),
            "{what} RMSE {a} m from the measured rows, {b} m from the truth"
        );
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn every_target_known_with_distractors_and_a_pole() {
    run_case(&Case {
        name: "known",
        scenario_seed: 2001,
        keep_known: None,
        flags: &["--distractors", "4", "--occluders", "1"],
    });
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn half_the_targets_new_under_heavier_blur_and_noise() {
    run_case(&Case {
        name: "half-new",
        scenario_seed: 7,
        keep_known: Some(6),
        flags: &[
            "--distractors",
            "4",
            "--occluders",
            "1",
            "--blur-px",
            "1.4",
            "--noise",
            "0.03",
        ],
    });
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn dark_targets_and_nothing_known() {
    run_case(&Case {
        name: "dark-unknown",
        scenario_seed: 4242,
        keep_known: Some(0),
        flags: &["--dark-targets", "--distractors", "3"],
    });
}
