//! `packmap demo -o DIR` end to end (issue 8): the binary runs the embedded scenario through the fake
//! receiver, the daemon, post-processing and the adjustment; its summary.json meets the thesis'
//! check-point target (0.2 m horizontal, 0.3 m vertical) and report.html carries its plots. The
//! binary itself waits on conditions (status.json, the fake's tee); this test only waits for it to
//! exit.

use crate::support;

use std::process::Command;
use std::time::Instant;

#[test]
fn demo_meets_the_thesis_target_and_writes_a_report_with_plots() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("demo");
    let start = Instant::now();
    let run = support::cli::command()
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
    // (issue 18), to 4 decimals in metres (the demo's σ are decimetres).
    let points_csv = std::fs::read_to_string(out.join("points.csv")).unwrap();
    let table = &html[html.find("<h2>Points</h2>").expect("a points table")..];
    let table = &table[..table.find("</table>").expect("the table ends")];
    let rows: Vec<&str> = points_csv.lines().skip(1).collect();
    assert_eq!(table.matches("<tr><td class=\"l\">").count(), rows.len());
    let mut horizontal_errors = Vec::new();
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        // point, role, x, y, z, σE, σN, σU, rays, then (after the widest angle) dE, dN, dU.
        // points.csv carries every digit; the table shows the demo's σ of decimetres in m to 4.
        let cell = |k: usize| match f[k].parse::<f64>() {
            Ok(v) if k != 11 => format!("<td>{v:.4}</td>"),
            _ => format!("<td>{}</td>", f[k]),
        };
        let head = [2, 3, 4, 8, 9, 10, 11].iter().map(|&k| cell(k)).fold(
            format!(
                "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td>",
                f[0], f[1]
            ),
            |acc, c| acc + &c,
        );
        let at = table
            .find(&head)
            .unwrap_or_else(|| panic!("{head} not in the points table"));
        let html_row = &table[at..at + table[at..].find("</tr>").unwrap()];
        let checks: String = [14, 15, 16].iter().map(|&k| cell(k)).collect();
        assert!(html_row.contains(&checks), "{checks} not in {html_row}");
        let (de, dn): (f64, f64) = (f[14].parse().unwrap(), f[15].parse().unwrap());
        horizontal_errors.push((f[0].to_string(), de.hypot(dn)));
    }
    // Check points come worst first (issue 18).
    let worst = horizontal_errors
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let first_row = &table[table.find("<tr><td class=\"l\">").unwrap()..];
    assert!(
        first_row.starts_with(&format!("<tr><td class=\"l\">{}</td>", worst.0)),
        "the worst check point {worst:?} does not come first"
    );
    // Every verdict carries its meaning (issue 18: a red "failed" stood unexplained).
    let tests = &html[html.find("<h2>Tests</h2>").expect("a tests table")..];
    let tests = &tests[..tests.find("</table>").unwrap()];
    for test in [
        "global test",
        "check points, horizontal",
        "check points, vertical",
        "data snooping",
    ] {
        assert!(tests.contains(test), "the tests table lacks {test:?}");
    }
    assert!(tests.contains("what it means"), "{tests}");
    for verdict in [
        "global test:",
        "check points, horizontal:",
        "data snooping:",
    ] {
        assert!(
            stdout.contains(verdict),
            "the terminal lacks the verdict {verdict:?}: {stdout}"
        );
    }
    assert!(
        html.contains("elevation view along the walk with height error bars"),
        "an elevation view"
    );
    // No Rust debug formatting in either report (issue 18: "σ Some([0.523, 0.539, 1.106])").
    let text = std::fs::read_to_string(out.join("report.txt")).unwrap();
    for (name, page) in [
        ("report.txt", text.as_str()),
        ("report.html", html.as_str()),
    ] {
        if let Some(leak) = debug_text(page) {
            panic!("{name} holds Rust debug text: {leak:?}");
        }
    }
    // The plan view is drawn in the project's own (local-level) coordinates, as points.csv gives
    // them, and its axes say so (issue 18: they were shifted by the centroid).
    assert!(
        html.contains("x, east [m]") && html.contains("y, north [m]"),
        "plan view axes"
    );
    // Self-contained: nothing fetched from elsewhere.
    // Its one script (the points table's sorting) is inline.
    assert_eq!(html.matches("<script").count(), 1, "one inline script");
    for external in [
        "<script src",
        "<link",
        "src=\"http",
        "href=\"http",
        "@import",
    ] {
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

/// The first Rust debug rendering in `page`: `Some(`, a map (`{"fix": 91}`), a bare `None`, or a bracketed list of three
/// numbers such as `[0.523, 0.539, 1.106]` outside a TOML value (`key = [1, 2]`, the project
/// file the report carries).
fn debug_text(page: &str) -> Option<String> {
    if let Some(at) = page.find("Some(").or_else(|| page.find("{\"")) {
        return Some(page[at..].chars().take(40).collect());
    }
    let none = page.match_indices("None").find(|(at, _)| {
        let before = page[..*at].chars().next_back();
        let after = page[at + 4..].chars().next();
        !before.is_some_and(char::is_alphanumeric) && !after.is_some_and(char::is_alphanumeric)
    });
    if let Some((at, _)) = none {
        return Some(page[at..].chars().take(40).collect());
    }
    page.match_indices('[').find_map(|(at, _)| {
        if page[..at].ends_with("= ") {
            return None;
        }
        let inner = &page[at + 1..at + 1 + page[at + 1..].find(']')?];
        let numbers = inner.split(", ").collect::<Vec<_>>();
        (numbers.len() > 2 && numbers.iter().all(|n| n.trim().parse::<f64>().is_ok()))
            .then(|| format!("[{inner}]"))
    })
}

/// The DOM after Chromium has loaded `page` (written to `scratch.html`, its profile in `scratch`)
/// and run its scripts, in a 1400 px wide window.
fn dump_dom_with(chromium: &std::path::Path, page: &str, scratch: &std::path::Path) -> String {
    let copy = scratch.with_extension("html");
    std::fs::write(&copy, page).unwrap();
    let dom = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--window-size=1400,2400",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", scratch.display()))
        .arg(format!("file://{}", copy.display()))
        .output()
        .expect("run chromium --dump-dom");
    String::from_utf8_lossy(&dom.stdout).into_owned()
}

/// The order of the points table's first column after the page's own script has sorted it by a
/// click on header `column` (once: ascending), as Chromium renders it.
fn sorted_point_ids(
    chromium: &std::path::Path,
    report: &std::path::Path,
    scratch: &std::path::Path,
    column: usize,
) -> Vec<String> {
    let page = std::fs::read_to_string(report).unwrap();
    let click = format!(
        "<script>document.querySelectorAll('table.sortable th')[{column}].click();</script></body>"
    );
    let dom = dump_dom_with(
        chromium,
        &page.replace("</body>", &click),
        &scratch.join(format!("sorted-{column}")),
    );
    let table = &dom[dom.find("<h2>Points</h2>").expect("the points table")..];
    let table = &table[..table.find("</table>").unwrap()];
    table
        .split("<tr><td class=\"l\">")
        .skip(1)
        .map(|r| r[..r.find("</td>").unwrap()].to_string())
        .collect()
}

/// For every pair of point labels in one of the first two plots (plan and elevation view), the
/// clear space between their boxes as Chromium renders the text [px] (negative: they overlap),
/// with the two labels.
fn label_gaps(
    chromium: &std::path::Path,
    report: &std::path::Path,
    scratch: &std::path::Path,
) -> Vec<(f64, String, String)> {
    let page = std::fs::read_to_string(report).unwrap();
    let script = "<script>const out = [];\
        document.querySelectorAll('svg').forEach((svg, k) => { if (k > 1) return;\
        svg.querySelectorAll('text[style*=\"font-size:11px\"]').forEach(t => {\
        const b = t.getBoundingClientRect();\
        out.push([k, t.textContent, b.left, b.top, b.right, b.bottom]); }); });\
        const pre = document.createElement('pre'); pre.id = 'label-boxes';\
        pre.textContent = JSON.stringify(out); document.body.appendChild(pre);</script></body>";
    let dom = dump_dom_with(
        chromium,
        &page.replace("</body>", script),
        &scratch.join("label-boxes"),
    );
    let open = "<pre id=\"label-boxes\">";
    let start = dom.find(open).expect("the label boxes") + open.len();
    let json = dom[start..start + dom[start..].find("</pre>").unwrap()].replace("&quot;", "\"");
    let boxes: Vec<(u32, String, f64, f64, f64, f64)> =
        serde_json::from_str(&json).expect("label boxes JSON");
    let mut gaps = Vec::new();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.0 != b.0 {
                continue;
            }
            let gx = (b.2 - a.4).max(a.2 - b.4);
            let gy = (b.3 - a.5).max(a.3 - b.5);
            gaps.push((gx.max(gy), a.1.clone(), b.1.clone()));
        }
    }
    gaps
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
    assert!(
        rendered.contains("<table class=\"sortable\">"),
        "the points table is missing from the rendered page"
    );
    // The page opens with what was measured and where (issue 31).
    assert!(
        rendered.contains(
            "<p class=\"lead\">Direct georeferencing: 12 photos and 13 points (0 control, 13 check); \
             coordinates in a local level frame (east, north, up) with its origin at "
        ),
        "the opening line is missing"
    );
    // The labels of the plan and elevation views, as Chromium lays the text out: no two touch.
    let gaps = label_gaps(chromium, report, scratch);
    assert!(gaps.len() > 20, "labels measured: {}", gaps.len());
    let (gap, a, b) =
        gaps.iter()
            .cloned()
            .fold((f64::INFINITY, String::new(), String::new()), |m, g| {
                if g.0 < m.0 { g } else { m }
            });
    println!("closest labels: {a} and {b}, {gap:.2} px apart");
    assert!(
        gap >= 2.0,
        "labels {a} and {b} are {gap:.2} px apart (at least 2 px)"
    );
    // A click on "point" sorts the ids as a person reads them; one on σU [m] by value.
    let ids = sorted_point_ids(chromium, report, scratch, 0);
    let expected: Vec<String> = (1..=13).map(|i| i.to_string()).collect();
    assert_eq!(ids, expected, "sorted by point id");
    let by_su = sorted_point_ids(chromium, report, scratch, 7);
    let su = |id: &str| -> f64 {
        let table = &rendered[rendered.find("<h2>Points</h2>").unwrap()..];
        let row = &table[table
            .find(&format!("<tr><td class=\"l\">{id}</td>"))
            .unwrap()..];
        let cells: Vec<&str> = row.split("<td>").skip(1).collect();
        // x, y, up, σE, σN, σU: the sixth numeric cell.
        cells[5][..cells[5].find('<').unwrap()].parse().unwrap()
    };
    assert_eq!(by_su.len(), 13);
    assert!(
        by_su.windows(2).all(|w| su(&w[0]) <= su(&w[1])),
        "sorted by σU: {by_su:?}"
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
