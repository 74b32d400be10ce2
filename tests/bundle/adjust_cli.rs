//! `packmap adjust --project FILE -o DIR` end to end on a simulated project (bundle.md §8, §10.8 style
//! accuracy against the simulator's truth), and its input errors.

use crate::support;

use std::fmt::Write as _;
use std::path::Path;

use crate::support::bundle_sim::{Config, observe, truth};
use nalgebra::Vector3;
use packmap::bundle::problem::Role;
use packmap::bundle::rotation;

/// Write a project from the simulator: thesis-like noise (GPS 5–8 cm, DMC 0.5°/0.5°/1°), 40 m range.
pub(crate) fn write_project(dir: &Path) -> Vec<(String, Vector3<f64>)> {
    let cfg = Config {
        control: 6,
        check: 8,
        ..Config::default()
    };
    let mut t = truth(9, &cfg);
    let net = observe(&mut t, 4242, &cfg);
    let mut ex = String::from(support::bundle_sim::EXPOSURES_HEADER);
    for ph in &net.photos {
        ex.push_str(&support::bundle_sim::exposures_row(&net, ph));
    }
    std::fs::write(dir.join("exposures.csv"), ex).expect("write");
    let mut m = String::from("photo,point,x_px,y_px\n");
    for o in &net.image {
        let _ = writeln!(
            m,
            "{},{},{:.4},{:.4}",
            net.photos[o.photo].id, net.points[o.point].id, o.uv.x, o.uv.y
        );
    }
    std::fs::write(dir.join("measurements.csv"), m).expect("write");
    let mut c = String::from("point,role,x,y,z,sx,sy,sz\n");
    let mut checks = Vec::new();
    for (j, p) in net.points.iter().enumerate() {
        match p.role {
            Role::Control => {
                let (x, _) = p.prior.as_ref().expect("prior");
                let _ = writeln!(
                    c,
                    "{},control,{:.4},{:.4},{:.4},0.01,0.01,0.01",
                    p.id, x.x, x.y, x.z
                );
            }
            Role::Check => {
                let x = t.points[j].position;
                let _ = writeln!(c, "{},check,{:.4},{:.4},{:.4},,,", p.id, x.x, x.y, x.z);
                checks.push((p.id.clone(), x));
            }
            Role::Tie => {}
        }
    }
    std::fs::write(dir.join("control.csv"), c).expect("write");
    std::fs::create_dir_all(dir.join("cameras")).expect("dir");
    std::fs::write(
        dir.join("cameras/dc260.toml"),
        support::bundle_sim::camera_toml(&cfg.lever_arm),
    )
    .expect("write");
    let (lat, lon) = (51.08, -114.13);
    std::fs::write(
        dir.join("project.toml"),
        format!(
            "[project]\nname = \"simulated\"\nframe = \"local_level\"\norigin = {{ lat_deg = {lat}, lon_deg = {lon}, h_m = 1100.0 }}\n\n[inputs]\nexposures = \"exposures.csv\"\nmeasurements = \"measurements.csv\"\ncontrol = \"control.csv\"\ncameras = [\"cameras/dc260.toml\"]\n\n[observations]\ngps = {{ use = true, sigma_scale = 1.0, sigma_floor_m = [0.0, 0.0, 0.0] }}\nattitude = {{ use = \"observations\", sigma_scale = 1.0, sigma_floor_deg = [0.0, 0.0, 0.0] }}\n"
        ),
    )
    .expect("write");
    let _ = rotation::nominal_mount();
    checks
}

pub(crate) fn adjust(project: &Path, out: &Path) -> std::process::Output {
    support::cli::command()
        .args(["adjust", "--project"])
        .arg(project)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run packmap")
}

#[test]
fn simulated_project_adjusts_and_meets_the_check_point_floor() {
    let _dir_tmp = support::external::temp_dir("adjust");
    let dir = _dir_tmp.path().to_path_buf();
    let checks = write_project(&dir);
    let out = adjust(&dir.join("project.toml"), &dir.join("out"));
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/summary.json")).expect("summary"),
    )
    .expect("json");
    for key in [
        "sigma0",
        "redundancy",
        "iterations",
        "photos",
        "points",
        "check_points",
        "horizontal_rmse_m",
        "vertical_rmse_m",
        "termination",
        "chi2_test",
        "rejected_observations",
        "dropped_points",
        "dropped_photos",
        "datum",
        "frame",
        "seconds",
    ] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    assert_eq!(summary["termination"], "converged");
    assert_eq!(
        summary["linear_solver"], "dense",
        "a 12-photo network is solved densely (bundle.md §5.3)"
    );
    assert_eq!(summary["photos"], 12);
    assert_eq!(summary["check_points"], checks.len());
    let s0 = summary["sigma0"].as_f64().expect("sigma0");
    assert!((0.85..1.15).contains(&s0), "σ0 = {s0}");
    // Thesis floor (7.1): 0.2 m horizontal, 0.3 m vertical at 30–40 m.
    let h = summary["horizontal_rmse_m"].as_f64().expect("h");
    let v = summary["vertical_rmse_m"].as_f64().expect("v");
    assert!(h <= 0.2 && v <= 0.3, "check RMSE h {h} v {v}");
    // points.csv agrees with the truth for the check points, within 4σ per axis.
    let csv = std::fs::read_to_string(dir.join("out/points.csv")).expect("points.csv");
    for (id, x) in &checks {
        let line = csv
            .lines()
            .find(|l| l.starts_with(&format!("{id},check,")))
            .expect("check point row");
        let f: Vec<f64> = line
            .split(',')
            .skip(2)
            .take(6)
            .map(|s| s.parse().expect("number"))
            .collect();
        for k in 0..3 {
            assert!(
                (f[k] - x[k]).abs() < 4.0 * f[3 + k] + 1e-3,
                "point {id} axis {k}: {} vs {} (σ {})",
                f[k],
                x[k],
                f[3 + k]
            );
        }
    }
    let gj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/points.geojson")).expect("geojson"),
    )
    .expect("json");
    let c = &gj["features"][0]["geometry"]["coordinates"];
    assert!(
        (c[0].as_f64().expect("lon") + 114.13).abs() < 0.01
            && (c[1].as_f64().expect("lat") - 51.08).abs() < 0.01
    );
    let report = std::fs::read_to_string(dir.join("out/report.txt")).expect("report");
    assert!(report.contains("Global test") && report.contains("Check points"));
}

#[test]
fn input_errors_name_file_and_place() {
    let _dir_tmp = support::external::temp_dir("adjust-bad");
    let dir = _dir_tmp.path().to_path_buf();
    write_project(&dir);
    let project = dir.join("project.toml");
    let text = std::fs::read_to_string(&project).expect("read");
    std::fs::write(
        &project,
        text.replace("[inputs]", "[inputs]\nexposure_file = \"x\""),
    )
    .expect("write");
    let out = adjust(&project, &dir.join("out"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("project.toml") && err.contains("line") && err.contains("exposure_file"),
        "{err}"
    );
    // Relative orientations (bundle.md §3.5, optional) are refused with the reason, not ignored.
    std::fs::write(
        &project,
        format!("{text}\n[rigs.pair]\ncameras = [\"a\", \"b\"]\n"),
    )
    .expect("write");
    let out = adjust(&project, &dir.join("out"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("[rigs]") && err.contains("not implemented"),
        "{err}"
    );
    std::fs::write(&project, &text).expect("write");
    let m = dir.join("measurements.csv");
    let mtext = std::fs::read_to_string(&m).expect("read");
    let mut lines: Vec<String> = mtext.lines().map(String::from).collect();
    lines[3] = lines[3].replace('.', ",x");
    std::fs::write(&m, lines.join("\n")).expect("write");
    let out = adjust(&project, &dir.join("out"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("measurements.csv") && err.contains("line 4"),
        "{err}"
    );
}

/// Values outside their domain in the CSV inputs (issue 15: accepted silently before) are refused
/// with the file, the line and the field.
#[test]
fn csv_values_outside_their_domain_are_refused() {
    let tmp = support::external::temp_dir("adjust-domains");
    let dir = tmp.path().to_path_buf();
    write_project(&dir);
    let project = dir.join("project.toml");
    // (file, column, line index, new value or None for a new header, expected message fragment)
    let cases: [(&str, &str, usize, &str, &str); 6] = [
        (
            "exposures.csv",
            "sn_m",
            2,
            "-1",
            "line 3: field sn_m: -1 is negative",
        ),
        (
            "exposures.csv",
            "lat_deg",
            1,
            "95",
            "line 2: lat_deg, lon_deg, h_m = 95",
        ),
        (
            "exposures.csv",
            "s_roll_deg",
            1,
            "-0.5",
            "line 2: field s_roll_deg: -0.5 is negative",
        ),
        (
            "measurements.csv",
            "point",
            3,
            "",
            "line 4: field point: expected a point id",
        ),
        (
            "control.csv",
            "point",
            1,
            "",
            "line 2: field point: expected a point id",
        ),
        (
            "measurements.csv",
            "x_px",
            0,
            "photo",
            "line 1: column \"photo\" appears twice",
        ),
    ];
    for (file, column, line, value, expected) in cases {
        let path = dir.join(file);
        let original = std::fs::read_to_string(&path).expect("read");
        let mut lines: Vec<String> = original.lines().map(String::from).collect();
        let col = lines[0]
            .split(',')
            .position(|c| c == column)
            .unwrap_or_else(|| panic!("{file} has no {column}"));
        let mut fields: Vec<String> = lines[line].split(',').map(String::from).collect();
        fields[col] = value.to_string();
        lines[line] = fields.join(",");
        std::fs::write(&path, lines.join("\n") + "\n").expect("write");
        let out = adjust(&project, &dir.join("out"));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{file} {column}: {err}");
        assert!(
            err.contains(file) && err.contains(expected),
            "{file} {column}: {err}"
        );
        std::fs::write(&path, original).expect("restore");
    }
    // And the restored project still adjusts.
    assert!(adjust(&project, &dir.join("out")).status.success());
}

/// An extreme value that overflows the adjustment (issue 15: one x_px of 1e308 gave `"sigma0": null,
/// "termination": "converged"`) stops it with an error naming where it went non-finite.
#[test]
fn an_overflowing_value_is_an_error_not_converged() {
    let tmp = support::external::temp_dir("adjust-overflow");
    let dir = tmp.path().to_path_buf();
    write_project(&dir);
    // A measurement of 1e308 px is refused where it is read, naming the file, line and field.
    let m = dir.join("measurements.csv");
    let mtext = std::fs::read_to_string(&m).expect("read");
    let mut lines: Vec<String> = mtext.lines().map(String::from).collect();
    let original = lines[3].clone();
    let mut fields: Vec<String> = lines[3].split(',').map(String::from).collect();
    fields[2] = "1e308".into();
    lines[3] = fields.join(",");
    std::fs::write(&m, lines.join("\n") + "\n").expect("write");
    let out = adjust(&dir.join("project.toml"), &dir.join("out"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("measurements.csv: line 4: field x_px: 1e308 is outside ±1e6 px"),
        "{err}"
    );
    lines[3] = original;
    std::fs::write(&m, lines.join("\n") + "\n").expect("write");
    // A finite camera parameter that overflows inside the adjustment: k1 = 1e300 makes the
    // distortion of every image point infinite. The guard names the first non-finite value.
    let camera = dir.join("cameras/dc260.toml");
    let text = std::fs::read_to_string(&camera).expect("camera");
    let k1 = text
        .lines()
        .find(|l| l.starts_with("k1 = "))
        .expect("k1 line")
        .to_string();
    std::fs::write(&camera, text.replace(&k1, "k1 = 1e300")).expect("camera");
    let out = adjust(&dir.join("project.toml"), &dir.join("out"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("the adjustment became non-finite at"), "{err}");
    let summary = std::fs::read_to_string(dir.join("out/summary.json")).unwrap_or_default();
    assert!(!summary.contains("\"converged\""), "{summary}");
}

/// `[inputs] terrestrial`: taped distances and levelled height differences between check points, exact
/// from the truth, join the adjustment (bundle.md §3.6): more redundancy, the table in report.txt, and
/// errors with file and line.
#[test]
fn terrestrial_observations_from_the_project_file() {
    let _dir_tmp = support::external::temp_dir("adjust-terrestrial");
    let dir = _dir_tmp.path().to_path_buf();
    let checks = write_project(&dir);
    let out0 = adjust(&dir.join("project.toml"), &dir.join("out0"));
    assert!(out0.status.success());
    let read_summary = |d: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.join(d).join("summary.json")).expect("summary"),
        )
        .expect("json")
    };
    let without = read_summary("out0");
    let mut t = String::from("kind,station,target,backsight,value,sigma,hi_m,ht_m\n");
    let n = checks.len() - 1;
    for k in 0..n {
        let (a, xa) = &checks[k];
        let (b, xb) = &checks[k + 1];
        let _ = writeln!(t, "slope_distance,{a},{b},,{:.4},0.003,,", (xb - xa).norm());
        let _ = writeln!(t, "height_diff,{a},{b},,{:.4},0.003,,", xb.z - xa.z);
    }
    std::fs::write(dir.join("terrestrial.csv"), &t).expect("write");
    let project = dir.join("project.toml");
    let text = std::fs::read_to_string(&project).expect("read");
    let with_t = text.replace(
        "control = \"control.csv\"\n",
        "control = \"control.csv\"\nterrestrial = \"terrestrial.csv\"\n",
    );
    std::fs::write(&project, &with_t).expect("write");
    let out = adjust(&project, &dir.join("out1"));
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let with = read_summary("out1");
    assert_eq!(
        with["redundancy"].as_i64().expect("r"),
        without["redundancy"].as_i64().expect("r") + 2 * n as i64,
        "each terrestrial observation adds one to the redundancy"
    );
    assert_eq!(with["termination"], "converged");
    assert!(with["chi2_test"]["passed"].as_bool().expect("bool"));
    // Exact distances between check points can only pull them towards the truth.
    let h0 = without["horizontal_rmse_m"].as_f64().expect("h");
    let h1 = with["horizontal_rmse_m"].as_f64().expect("h");
    let v0 = without["vertical_rmse_m"].as_f64().expect("v");
    let v1 = with["vertical_rmse_m"].as_f64().expect("v");
    assert!(v1 < v0, "vertical RMSE {v0} → {v1}");
    assert!(h1 < h0 * 1.05, "horizontal RMSE {h0} → {h1}");
    let report = std::fs::read_to_string(dir.join("out1/report.txt")).expect("report");
    assert!(
        report.contains("Terrestrial observations") && report.contains("terrestrial.csv:2"),
        "{report}"
    );
    assert!(report.contains("terrestrial "), "redundancy group listed");

    // A bad row: the file, the line and the field.
    std::fs::write(
        dir.join("terrestrial.csv"),
        format!("{t}slope_distance,{},nowhere,,1.0,0.003,,\n", checks[0].0),
    )
    .expect("write");
    let out = adjust(&project, &dir.join("out2"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("terrestrial.csv")
            && err.contains(&format!("line {}", 2 * n + 2))
            && err.contains("field target: unknown point"),
        "{err}"
    );
}
