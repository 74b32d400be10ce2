//! `packmap plan --scenario FILE [--json]` (cli.md): pre-analysis for survey planning. The check-point
//! σ a survey of this geometry and these sensor σ will have, from the same adjustment's covariance
//! before any residual is seen: the cofactor matrix is used unscaled (σ̂0 is not applied) and data
//! snooping is off, so the prediction depends on the design and the a-priori weights alone.
//!
//! The design is evaluated at one survey simulated from the scenario (its stated σ are what a crew's
//! files would carry). The noise of that one survey moves the linearisation point by centimetres at
//! 40 m, which changes the predicted σ by far less than a per cent.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::sim::scenario::Scenario;

/// Predict the check-point accuracy of a planned survey.
///
/// Example: `packmap plan --scenario config/scenarios/thesis-test3.toml`
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// A simulation scenario (`packmap simulate --scenario`): geometry, sensors and their σ.
    #[arg(long)]
    pub(crate) scenario: PathBuf,
    /// Print one JSON object (for scripts) instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
}

/// One check point's predicted σ (E, N, U) [m].
struct Predicted {
    point: String,
    sigma_enu: [f64; 3],
}

pub fn run(args: PlanArgs) -> anyhow::Result<()> {
    let scenario = Scenario::load(&args.scenario)?;
    let work = tempfile::tempdir().context("a temporary directory for the planned survey")?;
    let (points, summary) = predict(&scenario, work.path())?;
    if points.is_empty() {
        bail!(
            "{}: the scenario has no check points (role = \"check\"): nothing to predict",
            args.scenario.display()
        );
    }
    // The adjustment's own √mean(σE² + σN²) and √mean(σU²) over the check points.
    let rmse = |key: &str| {
        summary[key]
            .as_f64()
            .with_context(|| format!("the adjustment's summary has no {key}"))
    };
    let (h, v) = (
        rmse("predicted_horizontal_rmse_m")?,
        rmse("predicted_vertical_rmse_m")?,
    );
    if args.json {
        let list: Vec<_> = points
            .iter()
            .map(|p| {
                serde_json::json!({"point": p.point, "se_m": p.sigma_enu[0],
                    "sn_m": p.sigma_enu[1], "su_m": p.sigma_enu[2]})
            })
            .collect();
        let out = serde_json::json!({
            "check_points": points.len(),
            "predicted_horizontal_rmse_m": h,
            "predicted_vertical_rmse_m": v,
            "points": list,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let mut t = String::new();
    let _ = writeln!(
        t,
        "pre-analysis of {} ({} images, {} check points): σ from the design and the sensor σ alone",
        args.scenario.display(),
        scenario.stations.len(),
        points.len()
    );
    let _ = writeln!(t, "  point        σE [m]  σN [m]  σU [m]  σH [m]");
    for p in &points {
        let [e, nn, u] = p.sigma_enu;
        let _ = writeln!(
            t,
            "  {:10} {e:7.3} {nn:7.3} {u:7.3} {:7.3}",
            p.point,
            (e * e + nn * nn).sqrt()
        );
    }
    let _ = writeln!(
        t,
        "expected check-point RMSE: horizontal {h:.3} m, vertical {v:.3} m (thesis target 0.2 m / 0.3 m)"
    );
    print!("{t}");
    Ok(())
}

/// Simulate the scenario into `work`, adjust it with the unscaled cofactors; the check points' σ from
/// points.csv and the adjustment's summary.
fn predict(
    scenario: &Scenario,
    work: &Path,
) -> anyhow::Result<(Vec<Predicted>, serde_json::Value)> {
    let sim = work.join("sim");
    crate::sim::output::simulate_to_dir(scenario, &sim).context("simulating the scenario")?;
    let project = sim.join("project.toml");
    let mut text = crate::input::read_to_string(&project)
        .with_context(|| format!("reading {}", project.display()))?;
    text.push_str("\n[quality]\nscale_covariance = false\nsnooping = false\n");
    std::fs::write(&project, text).with_context(|| format!("writing {}", project.display()))?;
    let out = work.join("out");
    let summary =
        crate::postprocess::chain::run_with_adjustment(&project, &out, false, &mut |_, _, _| {})
            .context("adjusting the planned survey")?;
    let points = out.join("points.csv");
    let mut reader =
        csv::Reader::from_path(&points).with_context(|| format!("reading {}", points.display()))?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{}: no column {name}", points.display()))
    };
    let (point, role, se, sn, su) = (
        col("point")?,
        col("role")?,
        col("se")?,
        col("sn")?,
        col("su")?,
    );
    let mut predicted = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: row {}", points.display(), i + 2))?;
        if &record[role] != "check" {
            continue;
        }
        let num = |c: usize| -> anyhow::Result<f64> {
            record[c]
                .parse::<f64>()
                .with_context(|| format!("{}: row {}: {:?}", points.display(), i + 2, &record[c]))
        };
        predicted.push(Predicted {
            point: record[point].to_string(),
            sigma_enu: [num(se)?, num(sn)?, num(su)?],
        });
    }
    Ok((predicted, summary))
}
