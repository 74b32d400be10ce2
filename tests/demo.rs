//! `packmap demo -o DIR` end to end (issue 8): the binary runs the embedded scenario through the fake
//! receiver, the daemon, post-processing and the adjustment; its summary.json meets the thesis'
//! check-point target (0.2 m horizontal, 0.3 m vertical) and report.html carries its plots. The
//! binary itself waits on conditions (status.json, the fake's tee); this test only waits for it to
//! exit.

mod support;

use std::process::Command;
use std::time::Instant;

#[test]
fn demo_meets_the_thesis_target_and_writes_a_report_with_plots() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("demo");
    let start = Instant::now();
    let run = Command::new(env!("CARGO_BIN_EXE_packmap"))
        .args(["demo", "-o"])
        .arg(&out)
        .env_remove("NOTIFY_SOCKET")
        .output()
        .expect("run packmap demo");
    let took = start.elapsed();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "packmap demo failed ({}):\n{stdout}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("report.html"), "{stdout}");
    assert!(stdout.contains("RMSE"), "{stdout}");
    // The fake receiver's pseudo-terminal is gone, and so is its link (issue 18).
    assert!(
        std::fs::symlink_metadata(out.join("novatel")).is_err(),
        "packmap demo left its novatel link behind"
    );
    // The project was made by `project new` from the recorded session.
    let project = std::fs::read_to_string(out.join("project.toml")).expect("project.toml");
    assert!(project.contains("packmap project new"), "{project}");
    assert!(project.contains("state/sessions/"), "{project}");

    for f in [
        "report.html",
        "report.txt",
        "points.geojson",
        "points.csv",
        "exposures.csv",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} written");
    }

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let h = summary["horizontal_rmse_m"]
        .as_f64()
        .expect("horizontal RMSE");
    let v = summary["vertical_rmse_m"].as_f64().expect("vertical RMSE");
    assert!(h <= 0.2, "horizontal RMSE {h} m > 0.2 m");
    assert!(v <= 0.3, "vertical RMSE {v} m > 0.3 m");
    assert!(summary["check_points"].as_u64().unwrap() > 0);
    assert_eq!(summary["photos"], 12, "all 12 exposures adjusted");
    let s0 = summary["sigma0"].as_f64().unwrap();
    assert!(s0 > 0.5 && s0 < 2.0, "σ0 = {s0}");
    for k in ["redundancy", "iterations", "points"] {
        assert!(summary[k].is_number(), "{k} in summary.json");
    }
    // Recorded through the daemon: the session directory under the demo's state dir.
    let session = summary["demo"]["session"].as_str().expect("the session");
    assert!(session.contains("state/sessions/"), "{session}");
    assert!(
        std::fs::read_dir(session)
            .unwrap()
            .flatten()
            .any(|e| e.path().extension().is_some_and(|x| x == "mcap")),
        "finished segments in {session}"
    );

    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // One plan view, one residual plot per photo, check points, attitude.
    assert!(
        html.matches("<svg").count() >= 3 + 12,
        "{} plots",
        html.matches("<svg").count()
    );
    for aria in [
        "plan view of the network with error ellipses",
        "image residuals of IMG_0001",
        "check-point errors east, north, up",
        "compass versus adjusted attitude over time",
        "histogram of standardised residuals",
        "radial distortion profile",
    ] {
        assert!(html.contains(aria), "report.html lacks the plot {aria:?}");
    }
    assert!(html.contains("<ellipse"), "error ellipses drawn");
    // A scale bar of a round length and a north arrow (issue 18).
    assert!(
        html.contains(">5 m</text>"),
        "a 5 m scale bar on the ~35 m wide plan"
    );
    assert!(html.contains(">N</text>"), "a north arrow");
    // The points table holds every point with the σ, rays and check differences of points.csv
    // (issue 18), to its 4 decimals.
    let points_csv = std::fs::read_to_string(out.join("points.csv")).unwrap();
    let table = &html[html.find("<h2>Points</h2>").expect("a points table")..];
    let table = &table[..table.find("</table>").expect("the table ends")];
    let rows: Vec<&str> = points_csv.lines().skip(1).collect();
    assert_eq!(table.matches("<tr><td class=\"l\">").count(), rows.len());
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        // point, role, x, y, z, σE, σN, σU, rays, dE, dN, dU
        let cells: Vec<&str> = [0, 1, 2, 3, 4, 8, 9, 10, 11, 14, 15, 16]
            .iter()
            .map(|&k| f[k])
            .collect();
        let html_row = cells[2..].iter().fold(
            format!(
                "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td>",
                cells[0], cells[1]
            ),
            |acc, c| format!("{acc}<td>{c}</td>"),
        );
        assert!(
            table.contains(&html_row),
            "{html_row} not in the points table"
        );
    }
    // The plan view is drawn in the project's own (local-level) coordinates, as points.csv gives
    // them, and its axes say so (issue 18: they were shifted by the centroid).
    assert!(
        html.contains("x, east [m]") && html.contains("y, north [m]"),
        "plan view axes"
    );
    // Self-contained: nothing fetched from elsewhere.
    for external in ["<script", "<link", "src=\"http", "href=\"http", "@import"] {
        assert!(
            !html.contains(external),
            "report.html contains {external:?}"
        );
    }

    let geojson: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("points.geojson")).unwrap()).unwrap();
    assert_eq!(geojson["type"], "FeatureCollection");
    assert!(!geojson["features"].as_array().unwrap().is_empty());

    report_renders_in_chromium(&out.join("report.html"), dir.path());

    // Speed is a benchmark figure, not a test condition (shared CI machines are slow): report it only.
    println!("packmap demo took {took:?}");
}

/// The report as a surveyor opens it: headless Chromium renders it (no network: the page needs none),
/// the rendered DOM still holds the plots, the screenshot is kept for CI, and the console is clean.
fn report_renders_in_chromium(report: &std::path::Path, scratch: &std::path::Path) {
    let chromium = std::path::Path::new("/usr/bin/chromium");
    if !chromium.exists() {
        support::external::missing(
            "the browser check: /usr/bin/chromium not installed (apt-get install chromium)",
        );
        return;
    }
    let artifacts = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/ci-artifacts");
    std::fs::create_dir_all(&artifacts).unwrap();
    let screenshot = artifacts.join("demo-report.png");
    let _ = std::fs::remove_file(&screenshot);
    let url = format!("file://{}", report.display());
    let common = |profile: &str| {
        let mut cmd = Command::new(chromium);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-quic",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,2400",
        ])
        .arg(format!(
            "--user-data-dir={}",
            scratch.join(profile).display()
        ));
        cmd
    };
    let dom = common("chromium-dom")
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("run chromium --dump-dom");
    assert!(
        dom.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&dom.stderr)
    );
    let rendered = String::from_utf8_lossy(&dom.stdout);
    assert!(
        rendered.matches("<svg").count() >= 15,
        "plots missing from the rendered page"
    );
    assert!(
        rendered.contains("<ellipse"),
        "error ellipses missing from the rendered page"
    );
    let console: Vec<String> = String::from_utf8_lossy(&dom.stderr)
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .map(str::to_string)
        .collect();
    assert!(
        console.is_empty(),
        "the page logged to the console: {console:?}"
    );

    let shot = common("chromium-shot")
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg(&url)
        .output()
        .expect("run chromium --screenshot");
    assert!(
        shot.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&shot.stderr)
    );
    let png = std::fs::read(&screenshot).expect("the screenshot was written");
    assert!(png.starts_with(b"\x89PNG"), "a PNG screenshot");
    assert!(
        png.len() > 20_000,
        "a screenshot of a drawn page, not a blank one ({} bytes)",
        png.len()
    );
}
