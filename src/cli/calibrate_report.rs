//! The report of `packmap calibrate camera --project` (cli.md): beside the camera file
//! `OUT`, `OUT.report.txt` and a self-contained `OUT.report.html` with the adjustment's summary, the
//! Table 6.1-style comparison with the project's previous camera file, and the correlations of the
//! estimated parameters.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;

/// What the report holds.
pub(crate) struct CalibrationReport<'a> {
    pub(crate) summary: &'a str,
    pub(crate) comparison: &'a str,
    pub(crate) correlations: &'a [(String, String, f64)],
    pub(crate) warnings: &'a [String],
}

/// `OUT` with `suffix` appended to its file name (`camera.toml` → `camera.toml.report.txt`).
fn beside(output: &Path, suffix: &str) -> PathBuf {
    let mut name = output
        .file_name()
        .map_or_else(|| "camera".into(), |n| n.to_os_string());
    name.push(suffix);
    output.with_file_name(name)
}

fn text(r: &CalibrationReport) -> String {
    let mut t = format!(
        "{}\n\nComparison (thesis Table 6.1)\n{}",
        r.summary, r.comparison
    );
    let _ = writeln!(t, "\nCorrelations of the estimated parameters");
    if r.correlations.is_empty() {
        let _ = writeln!(t, "  none (one parameter estimated)");
    }
    for (a, b, rho) in r.correlations {
        let _ = writeln!(t, "  ρ({a}, {b}) = {rho:+.3}");
    }
    if !r.warnings.is_empty() {
        let _ = writeln!(t, "\nWarnings");
        for w in r.warnings {
            let _ = writeln!(t, "  {w}");
        }
    }
    t
}

/// Write both report files; returns their paths.
pub(crate) fn write(output: &Path, r: &CalibrationReport) -> anyhow::Result<[PathBuf; 2]> {
    let body = text(r);
    let txt = beside(output, ".report.txt");
    std::fs::write(&txt, &body).with_context(|| format!("writing {}", txt.display()))?;
    let title = crate::report::svg::esc(&format!(
        "packmap camera calibration — {}",
        output.display()
    ));
    let page = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\
         <style>body{{font-family:sans-serif;margin:1.5em;color:#222}}pre{{font-size:.9em}}</style>\
         </head><body>\n<h1>{title}</h1>\n<pre>{}</pre>\n</body></html>\n",
        crate::report::svg::esc(&body)
    );
    let html = beside(output, ".report.html");
    std::fs::write(&html, page).with_context(|| format!("writing {}", html.display()))?;
    Ok([txt, html])
}
