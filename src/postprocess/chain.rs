//! Post-processing followed by the adjustment (cli.md `packmap postprocess`): one output directory with
//! `exposures.csv`, `report.txt` (post-processing sections, then the adjustment's), `report.html`,
//! `points.csv`, `points.geojson` and `summary.json` (the adjustment's summary, with the
//! post-processing summary under `postprocess`). `packmap postprocess` and `packmap demo` both run it.

use std::path::Path;

use anyhow::{Context, bail};

use crate::bundle::adjust::Termination;

/// Runs post-processing into `dir/postprocess/` (its own report and summary stay there), copies
/// `exposures.csv` to `dir`, adjusts the project with it into `dir`, and merges the reports.
pub fn run_with_adjustment(
    project: &Path,
    dir: &Path,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> anyhow::Result<serde_json::Value> {
    let post_dir = dir.join("postprocess");
    let run = super::pipeline::run(project, &post_dir, progress).context("post-processing")?;
    let post_summary = super::report::summary(&run);
    std::fs::copy(post_dir.join("exposures.csv"), dir.join("exposures.csv"))
        .context("post-processing: copying exposures.csv")?;

    let exposures = dir.join("exposures.csv");
    let (_, adj, mut summary) = crate::project::adjust_project(project, Some(&exposures), dir)
        .context("bundle adjustment")?;
    if adj.solution.termination == Termination::NoConvergence {
        bail!(
            "bundle adjustment: no convergence after {} iterations",
            adj.solution.iterations.len()
        );
    }

    // One report for the whole chain: the post-processing sections (postprocess.md §5.2) before the
    // adjustment's (bundle.md §8).
    let adjust_text = std::fs::read_to_string(dir.join("report.txt")).unwrap_or_default();
    let post_text = super::report::text(&run);
    crate::report::append_section(
        &dir.join("report.html"),
        "Post-processing report",
        &post_text,
    )
    .context("report: adding the post-processing sections to report.html")?;
    std::fs::write(
        dir.join("report.txt"),
        format!("{post_text}\n\n{adjust_text}"),
    )
    .with_context(|| format!("writing {}", dir.join("report.txt").display()))?;
    summary["postprocess"] = post_summary;
    write_summary(dir, &summary)?;
    Ok(summary)
}

pub fn write_summary(dir: &Path, summary: &serde_json::Value) -> anyhow::Result<()> {
    let path = dir.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(summary)? + "\n")
        .with_context(|| format!("writing {}", path.display()))
}
