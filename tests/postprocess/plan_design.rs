//! `packmap plan --design` (cli.md, issue 31): a crew's short design file predicted, its error budget,
//! `--vary`, the recommendation and a short Monte-Carlo check. The long Monte Carlo that holds the
//! predictions to 10 % is tests/slow/plan_monte_carlo.rs.

use crate::support;

use std::path::{Path, PathBuf};

fn design_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("config/designs/street-40m.toml")
}

fn plan_json(args: &[&str]) -> serde_json::Value {
    let out = support::cli::command()
        .arg("plan")
        .args(args)
        .arg("--json")
        .output()
        .expect("run packmap plan");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
}

/// The budget's shares are the covariance split by source (bundle::budget): they add up to the
/// predicted variance exactly, and each is between 0 and all of it.
#[test]
fn the_budget_adds_up_to_the_prediction_and_a_recommendation_meets_the_target() {
    let design = design_file();
    let v = plan_json(&["--design", design.to_str().expect("utf-8")]);
    assert_eq!(v["input_kind"], "design");
    assert_eq!(
        (v["photos"].as_u64(), v["check_points"].as_u64()),
        (Some(5), Some(14))
    );
    let (h, u) = (
        num(&v, "predicted_horizontal_rmse_m"),
        num(&v, "predicted_vertical_rmse_m"),
    );
    let budget = v["budget"].as_array().expect("budget");
    let sum = |key: &str| budget.iter().map(|b| num(b, key)).sum::<f64>();
    assert!(
        (sum("horizontal_m2") - h * h).abs() < 1e-9 * h * h,
        "{} vs {}",
        sum("horizontal_m2"),
        h * h
    );
    assert!((sum("vertical_m2") - u * u).abs() < 1e-9 * u * u);
    for b in budget
        .iter()
        .filter(|b| b["source"] != "compass correlations")
    {
        for key in ["horizontal_share", "vertical_share"] {
            let s = num(b, key);
            assert!((-1e-12..=1.0 + 1e-12).contains(&s), "{b}");
        }
    }
    // The straight walk past the field at 40 m: images and GNSS decide the horizontal, the compass'
    // pitch the vertical.
    let share = |name: &str, key: &str| {
        budget
            .iter()
            .find(|b| b["source"] == name)
            .map_or(0.0, |b| num(b, key))
    };
    assert!(share("image", "horizontal_share") > 0.3, "{budget:?}");
    assert!(share("compass pitch", "vertical_share") > 0.5, "{budget:?}");
    assert_eq!(v["target"]["horizontal_m"].as_f64(), Some(0.2));
    assert_eq!(v["meets_target"], false);
    assert!(h > 0.2, "the 5-photo straight walk misses 0.2 m: {h}");
    let candidates = v["candidates"].as_array().expect("candidates");
    assert_eq!(candidates.len(), 7, "{candidates:?}");
    let r = &v["recommendation"];
    assert_eq!(r["meets_target"], true, "{r}");
    assert!(num(r, "predicted_horizontal_rmse_m") <= 0.2);
    // The first candidate that meets the target, in the order of effort.
    let first = candidates
        .iter()
        .find(|c| c["meets_target"] == true)
        .expect("one meets");
    assert_eq!(first["change"], r["change"]);
}

#[test]
fn vary_gives_a_design_per_value_and_the_first_is_the_file_itself() {
    let design = design_file();
    let v = plan_json(&[
        "--design",
        design.to_str().expect("utf-8"),
        "--vary",
        "walk.photos=5,15",
    ]);
    let rows = v["vary"]["designs"].as_array().expect("designs");
    assert_eq!(v["vary"]["key"], "walk.photos");
    assert_eq!(rows.len(), 2);
    assert_eq!(
        (rows[0]["photos"].as_u64(), rows[1]["photos"].as_u64()),
        (Some(5), Some(15))
    );
    let h0 = num(&rows[0], "predicted_horizontal_rmse_m");
    assert!((h0 - num(&v, "predicted_horizontal_rmse_m")).abs() < 1e-9);
    assert!(
        num(&rows[1], "predicted_horizontal_rmse_m") < 0.9 * h0,
        "{rows:?}"
    );
}

/// Six seeds of a design with two control points, where each point's error is mostly its own (the
/// datum's common error is small): the pooled RMSE agrees with the prediction within 35 %, which a
/// prediction off by half fails. The 10 % check over 100 seeds is tests/slow/plan_monte_carlo.rs.
#[test]
fn a_short_monte_carlo_agrees_with_the_prediction() {
    let dir = tempfile::tempdir().expect("tmp");
    let text = std::fs::read_to_string(design_file()).expect("design");
    let text = text.replace("points = 14 ", "points = 14\ncontrol = [\"8\", \"11\"] ");
    assert!(
        text.contains("control = [\"8\""),
        "the design's points line changed"
    );
    let path = dir.path().join("control.toml");
    std::fs::write(&path, text).expect("write");
    let v = plan_json(&[
        "--design",
        path.to_str().expect("utf-8"),
        "--monte-carlo",
        "6",
    ]);
    assert_eq!(v["check_points"].as_u64(), Some(12));
    let mc = &v["monte_carlo"][0];
    assert_eq!(
        (mc["seeds"].as_u64(), mc["failed"].as_u64()),
        (Some(6), Some(0)),
        "{mc}"
    );
    for axis in ["horizontal", "vertical"] {
        let predicted = num(mc, &format!("predicted_{axis}_rmse_m"));
        let measured = num(mc, &format!("{axis}_rmse_m"));
        assert!(
            (measured / predicted - 1.0).abs() < 0.35,
            "{axis}: Monte Carlo {measured:.3} m, predicted {predicted:.3} m"
        );
    }
}

#[test]
fn bad_plan_arguments_say_what_is_allowed() {
    let design = design_file();
    let d = design.to_str().expect("utf-8");
    for (args, want) in [
        (
            vec!["--design", d, "--vary", "walk.photos"],
            "expected key=a,b,c",
        ),
        (vec!["--design", d, "--target", "0.2"], "expected H,V"),
        (
            vec!["--design", d, "--vary", "walk.shape=circle"],
            "walk.shape",
        ),
        (
            vec!["--design", d, "--monte-carlo", "0"],
            "expected 1 … 10000",
        ),
    ] {
        let out = support::cli::command()
            .arg("plan")
            .args(&args)
            .output()
            .expect("run");
        let (ok, _, err) = support::cli::parts(&out);
        assert!(!ok && err.contains(want), "{args:?}: {err}");
    }
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("typo.toml");
    std::fs::write(&path, "[object]\ndistanse_m = 40\n").expect("write");
    let out = support::cli::command()
        .arg("plan")
        .arg("--design")
        .arg(&path)
        .output()
        .expect("run");
    let (ok, _, err) = support::cli::parts(&out);
    assert!(
        !ok && err.contains("typo.toml") && err.contains("distanse_m"),
        "{err}"
    );
}

/// Listed stations: no photo count to change, and a change that leaves a station without a target in
/// view is reported as failing, not fatal.
#[test]
fn a_change_the_design_cannot_take_is_reported_and_the_others_stand() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("stations.toml");
    std::fs::write(
        &path,
        "[object]\ndistance_m = 30\nwidth_m = 20\ndepth_m = 4\nheight_m = 10\npoints = 10\n\n[walk]\nshape = \"stations\"\nstations = [[-10.0, 0.0, 1.7], [0.0, 3.0, 1.7], [10.0, 0.0, 1.7], [0.0, 10.0, 1.7]]\n\n[gnss]\nquality = \"rtk\"\n",
    )
    .expect("write");
    let v = plan_json(&[
        "--design",
        path.to_str().expect("utf-8"),
        "--target",
        "0.1,0.1",
    ]);
    let candidates = v["candidates"].as_array().expect("candidates");
    let changes: Vec<&str> = candidates
        .iter()
        .filter_map(|c| c["change"].as_str())
        .collect();
    assert_eq!(changes.len(), 4, "{changes:?}");
    assert!(
        changes.iter().all(|c| !c.contains("photos instead")),
        "{changes:?}"
    );
    let failed: Vec<_> = candidates
        .iter()
        .filter(|c| c["error"].is_string())
        .collect();
    assert_eq!(failed.len(), 1, "{candidates:?}");
    assert!(
        failed[0]["change"]
            .as_str()
            .is_some_and(|c| c.contains("15 m")),
        "{failed:?}"
    );
    assert!(
        failed[0]["error"]
            .as_str()
            .is_some_and(|e| e.contains("no point is visible"))
    );
    assert!(
        v["recommendation"]["meets_target"] == true,
        "{}",
        v["recommendation"]
    );
}
