//! report.txt and summary.json of a network too large to list point by point (issue 30, item 4):
//! `packmap adjust` on a simulated facade (tests/support/facade_project.rs) of 400 points gives the
//! counts, the quantiles and the worst points by σ and by image residual, all checked against the
//! points.csv of the same run; 150 points keep the full listing. summary.json names the datum and
//! the kind of network.

use std::path::Path;

use crate::support;
use crate::support::facade_project;

/// One points.csv row: id, role, σE σN σU [m], rays, widest angle [°], image RMS [px].
struct Row {
    id: String,
    role: String,
    s_enu: [f64; 3],
    rays: f64,
    angle: f64,
    rms_px: f64,
}

fn points_csv(out: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(out.join("points.csv")).expect("points.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (se, sn, su) = (col("se"), col("sn"), col("su"));
    let (rays, angle, rms) = (col("rays"), col("max_angle_deg"), col("rms_px"));
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |k: usize| c[k].parse::<f64>().expect("a number");
            Row {
                id: c[0].to_string(),
                role: c[1].to_string(),
                s_enu: [f(se), f(sn), f(su)],
                rays: f(rays),
                angle: f(angle),
                rms_px: f(rms),
            }
        })
        .collect()
}

fn adjust(dir: &Path) -> (String, serde_json::Value, Vec<Row>) {
    let out = dir.join("out");
    let run = support::cli::command()
        .args(["adjust", "--project"])
        .arg(dir.join("project.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run packmap");
    assert!(
        run.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report = std::fs::read_to_string(out.join("report.txt")).expect("report.txt");
    let summary = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("summary.json is JSON");
    (report, summary, points_csv(&out))
}

/// The p quantile by the nearest rank, as the report defines it.
fn nearest_rank(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

/// The ids of the report's ranking that follows the line containing `title`.
fn ranking(report: &str, title: &str) -> Vec<String> {
    let lines: Vec<&str> = report.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.contains(title))
        .unwrap_or_else(|| panic!("no '{title}' in the report"));
    lines[at + 2..]
        .iter()
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().next().unwrap_or_default().to_string())
        .collect()
}

/// The ids of the `n` rows of largest `key`, largest first (ties by the file's order).
fn worst_ids(rows: &[Row], key: impl Fn(&Row) -> f64, n: usize) -> Vec<String> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| key(&rows[b]).total_cmp(&key(&rows[a])).then(a.cmp(&b)));
    order.iter().take(n).map(|&i| rows[i].id.clone()).collect()
}

#[test]
fn a_large_network_is_summarised_and_every_point_is_in_points_csv() {
    let tmp = support::external::temp_dir("large-report");
    let dir = tmp.path();
    let written = facade_project::write(dir, 20, 400, 5).expect("write the project");
    let (report, summary, rows) = adjust(dir);
    assert_eq!(rows.len(), 400, "every point in points.csv");
    let role = |r: &str| rows.iter().filter(|p| p.role == r).count();
    assert_eq!(
        (role("control"), role("check"), role("tie")),
        (facade_project::CONTROL, facade_project::CHECK, 386)
    );
    assert!(
        report.contains(
            "Points: 400 adjusted (6 control, 8 check, 386 tie); more than 200, so summarised \
             here: every point, with its coordinates and σ, is in points.csv"
        ),
        "{report}"
    );
    // The worst points, exactly, in order.
    let by_sigma = worst_ids(&rows, |p| p.s_enu.iter().copied().fold(0.0, f64::max), 10);
    assert_eq!(ranking(&report, "points of largest σ"), by_sigma);
    let by_rms = worst_ids(&rows, |p| p.rms_px, 10);
    assert_eq!(ranking(&report, "points of largest image RMS"), by_rms);
    // The quantiles, to the digits printed.
    let mm = report.contains("se [mm]");
    let to_unit = if mm { 1e3 } else { 1.0 };
    type Column = fn(&Row) -> f64;
    let columns: [(&str, Column, f64); 6] = [
        ("se [", |p| p.s_enu[0], to_unit),
        ("sn [", |p| p.s_enu[1], to_unit),
        ("su [", |p| p.s_enu[2], to_unit),
        ("rays ", |p| p.rays, 1.0),
        ("angle [°]", |p| p.angle, 1.0),
        ("rms_px ", |p| p.rms_px, 1.0),
    ];
    for (name, value, unit) in columns {
        let line = report
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no quantile row {name}"));
        let cells: Vec<&str> = line.split_whitespace().rev().take(7).collect();
        let values: Vec<f64> = rows.iter().map(|p| value(p) * unit).collect();
        for (cell, p) in cells
            .iter()
            .rev()
            .zip([0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0])
        {
            let printed: f64 = cell.parse().expect("a number");
            let decimals = cell.split('.').nth(1).map_or(0, str::len) as i32;
            let expected = nearest_rank(values.clone(), p);
            assert!(
                (printed - expected).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12,
                "{name} quantile {p}: printed {printed}, points.csv gives {expected}"
            );
        }
    }
    // No point listed beyond the two rankings: report.txt stays small.
    let listed = report
        .lines()
        .filter(|l| {
            rows.iter()
                .any(|p| l.starts_with(&format!("  {:10} ", p.id)))
        })
        .count();
    assert_eq!(listed, 20, "only the two rankings list points");
    assert_eq!(summary["points"], 400);
    assert_eq!(summary["datum"], "control points and gnss exposures");
    assert_eq!(summary["network"], "control");
    assert_eq!(summary["gnss_exposures"], 20);
    assert!(written.measurements > 2 * 400);
}

#[test]
fn a_small_network_keeps_the_full_listing_and_gnss_alone_is_direct_georeferencing() {
    let tmp = support::external::temp_dir("small-report");
    let dir = tmp.path();
    facade_project::write(dir, 12, 150, 6).expect("write the project");
    // Without the control points (the check points stay): the GNSS exposures are the datum.
    let control = std::fs::read_to_string(dir.join("control.csv")).expect("control.csv");
    let checks: String = control
        .lines()
        .filter(|l| !l.contains(",control,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("control.csv"), checks).expect("write control.csv");
    let (report, summary, rows) = adjust(dir);
    assert_eq!(rows.len(), 150);
    assert!(report.contains("\nPoints ["), "{report}");
    for p in &rows {
        assert!(
            report.contains(&format!("\n  {:10} {:8} ", p.id, p.role)),
            "point {} listed",
            p.id
        );
    }
    assert!(
        !report.contains("points.csv"),
        "no summary below 200 points"
    );
    assert_eq!(summary["datum"], "gnss exposures");
    assert_eq!(summary["network"], "direct georeferencing");
    assert_eq!(summary["method"], "direct georeferencing");
    assert_eq!(summary["control_points"], 0);
}
