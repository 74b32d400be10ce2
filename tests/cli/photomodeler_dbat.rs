//! The shared aerial network (`dbat-sxb/`, its README): each PhotoModeler export imported by
//! `packmap import photomodeler` with DBAT's control file (weighted 2/2/4 cm, or fixed for f-op0, as
//! DBAT's `prague2016_pm.m` set it up; the camera held at PhotoModeler's values; the marks' σ 1 px of
//! the export) and adjusted by `packmap adjust`, against DBAT's published report of the same export:
//! σ0, every photo's X Y Z ω φ κ against its published σ, and the adjusted control points.
//!
//! The with-orient exports start from their own orientations; the no-orient exports are imported with
//! `--no-orientation`, so that every photo is initialised by `adjust` from the control alone (the
//! planar homography: the control is nearly planar). (Both kinds of export carry PhotoModeler's
//! orientations; the names say whether PhotoModeler's own processing ran its orientation stage.)

use std::collections::HashMap;
use std::path::Path;

use crate::support;

use super::photomodeler_import::photomodeler_angles;

/// One photo of a DBAT report: ω, φ, κ [degrees], X, Y, Z [m], each (value, σ).
type DbatPhoto = [(f64, f64); 6];

struct Dbat {
    sigma0: f64,
    photos: HashMap<String, DbatPhoto>,
    /// "Prior" and "Posterior" control tables: id → x, y, z (3 decimals, PhotoModeler's frame).
    prior: HashMap<String, [f64; 3]>,
    posterior: HashMap<String, [f64; 3]>,
}

fn value(line: &str) -> f64 {
    line.split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number in {line:?}"))
}

fn read_dbat(path: &Path) -> Dbat {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let names = ["Omega:", "Phi:", "Kappa:", "Xc:", "Yc:", "Zc:"];
    let (mut sigma0, mut photos) = (None, HashMap::new());
    let (mut photo, mut param) = (None::<String>, 0usize);
    let (mut prior, mut posterior) = (HashMap::new(), HashMap::new());
    let mut table = 0;
    for line in text.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("Sigma0:") {
            sigma0 = rest.trim().parse().ok();
        } else if line.starts_with("Photo ") && line.contains(": ") && line.ends_with(".jpg") {
            let name = line.rsplit(' ').next().unwrap_or_default();
            let stem = name.trim_end_matches(".jpg").to_string();
            photos.insert(stem.clone(), [(f64::NAN, f64::NAN); 6]);
            photo = Some(stem);
        } else if let Some(k) = names.iter().position(|n| *n == line) {
            param = k;
        } else if let (Some(p), true) = (&photo, line.starts_with("Value:")) {
            photos.get_mut(p).expect("photo")[param].0 = value(line);
        } else if let (Some(p), true) = (&photo, line.starts_with("Deviation:")) {
            photos.get_mut(p).expect("photo")[param].1 = value(line);
        } else if line == "Prior" {
            table = 1;
        } else if line == "Posterior" {
            table = 2;
        } else if line.starts_with("Diff") {
            table = 0;
        } else if table > 0 && !line.starts_with("id,") {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            if f.len() >= 4 {
                let xyz = [1, 2, 3].map(|k| f[k].parse::<f64>().expect("coordinate"));
                let t = if table == 1 {
                    &mut prior
                } else {
                    &mut posterior
                };
                t.insert(f[0].to_string(), xyz);
            }
        }
        if line.starts_with("Quality") {
            photo = None;
        }
    }
    Dbat {
        sigma0: sigma0.expect("Sigma0 in the report"),
        photos,
        prior,
        posterior,
    }
}

fn csv(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.split(','))
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, name: &str) -> f64 {
    row[name]
        .parse()
        .unwrap_or_else(|_| panic!("{name} = {:?}", row[name]))
}

/// What one comparison measured.
struct Compared {
    sigma0: f64,
    dbat_sigma0: f64,
    /// max over photos and parameters of |packmap − DBAT| / DBAT's σ.
    worst_eo: f64,
    worst_control_m: f64,
}

/// Import `stub-kind`, adjust it, and compare with DBAT's report.
fn compare(stub: &str, kind: &str) -> Option<Compared> {
    let export =
        support::external::data_file(&format!("dbat-sxb/pmexports/{stub}-{kind}-pmexport.txt"))?;
    let report = support::external::data_file(&format!(
        "dbat-sxb/dbatexports/{stub}-{kind}-dbatreport.txt"
    ))?;
    let weights = if stub == "f-op0" { "fixed" } else { "weighted" };
    let control = support::external::data_file(&format!("dbat-sxb/ref/ctrlpts-{weights}.txt"))?;
    let dir = support::external::temp_dir("pm_dbat");
    let project = dir.path().join("project");
    let mut args = vec![
        "import".to_string(),
        "photomodeler".into(),
        export.display().to_string(),
        "--control".into(),
        control.display().to_string(),
        "-o".into(),
        project.display().to_string(),
        "--json".into(),
    ];
    if kind == "no-orient" {
        args.push("--no-orientation".into());
    }
    let imported: serde_json::Value =
        serde_json::from_str(&support::cli::ok(&args)).expect("import JSON");
    assert_eq!(imported["photos"], 5);
    assert_eq!(
        imported["drops"].as_array().map(Vec::len),
        Some(0),
        "{imported}"
    );
    // PhotoModeler's frame = the control's + offset (export − file, as DBAT estimates it).
    let offset: Vec<f64> = imported["offset_m"]
        .as_array()
        .expect("offset")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let out = dir.path().join("out");
    support::cli::ok([
        "adjust",
        "--project",
        &project.join("project.toml").display().to_string(),
        "-o",
        &out.display().to_string(),
    ]);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    let dbat = read_dbat(&report);
    assert_eq!(dbat.photos.len(), 5);
    let mut worst_eo: f64 = 0.0;
    for row in csv(&out.join("orientations.csv")) {
        let d = &dbat.photos[&row["photo"]];
        let pm = photomodeler_angles(
            num(&row, "omega_deg"),
            num(&row, "phi_deg"),
            num(&row, "kappa_deg"),
        );
        let ours = [
            pm[0],
            pm[1],
            pm[2],
            num(&row, "pc_x") + offset[0],
            num(&row, "pc_y") + offset[1],
            num(&row, "pc_z") + offset[2],
        ];
        for (k, (o, (v, s))) in ours.iter().zip(d).enumerate() {
            let r = (o - v).abs() / s;
            assert!(
                r.is_finite(),
                "{stub}-{kind} photo {}: parameter {k}",
                row["photo"]
            );
            worst_eo = worst_eo.max(r);
        }
    }
    // The DBAT prior table is the control file shifted by the same offset (to its 3 decimals), and
    // packmap's adjusted control points are DBAT's posterior ones.
    let file: HashMap<String, HashMap<String, String>> = csv(&project.join("control.csv"))
        .into_iter()
        .map(|r| (r["point"].clone(), r))
        .collect();
    assert_eq!(file.len(), 16);
    assert_eq!(dbat.prior.len(), 16);
    for (id, p) in &dbat.prior {
        for (a, c) in ["x", "y", "z"].iter().enumerate() {
            let d = num(&file[id], c) + offset[a] - p[a];
            assert!(d.abs() <= 6e-4, "{stub}-{kind} prior {id} {c}: {d}");
        }
    }
    let mut worst_control_m: f64 = 0.0;
    let adjusted = csv(&out.join("points.csv"));
    let adjusted_control: Vec<_> = adjusted.iter().filter(|r| r["role"] == "control").collect();
    // Fixed control points are no unknowns: points.csv lists the weighted ones.
    assert_eq!(
        adjusted_control.len(),
        if weights == "fixed" { 0 } else { 16 }
    );
    for r in adjusted_control {
        let p = &dbat.posterior[&r["point"]];
        for (a, c) in ["x", "y", "z"].iter().enumerate() {
            worst_control_m = worst_control_m.max((num(r, c) + offset[a] - p[a]).abs());
        }
    }
    Some(Compared {
        sigma0: summary["sigma0"].as_f64().expect("sigma0"),
        dbat_sigma0: dbat.sigma0,
        worst_eo,
        worst_control_m,
    })
}

fn check(stub: &str, kind: &str) {
    let Some(c) = compare(stub, kind) else { return };
    let rel = (c.sigma0 / c.dbat_sigma0 - 1.0).abs();
    eprintln!(
        "{stub}-{kind}: σ0 {:.6} (DBAT {}, {:.2e} relative), max |ΔEO|/σ {:.2e}, max |Δcontrol| {:.1e} m",
        c.sigma0, c.dbat_sigma0, rel, c.worst_eo, c.worst_control_m
    );
    // DBAT prints σ0 to 6 digits: 0.1 % is the bound, the agreement is ~1e-6.
    assert!(
        rel < 1e-3,
        "{stub}-{kind}: σ0 {} vs DBAT {}",
        c.sigma0,
        c.dbat_sigma0
    );
    // Within the published σ (the bound); the same minimum gives ~1e-4 σ, DBAT's print.
    assert!(
        c.worst_eo < 1.0,
        "{stub}-{kind}: max |ΔEO|/σ {}",
        c.worst_eo
    );
    // DBAT's posterior control table has 3 decimals.
    assert!(
        c.worst_control_m <= 6e-4,
        "{stub}-{kind}: control {} m",
        c.worst_control_m
    );
}

#[test]
fn f_op0_fixed_control_matches_dbat() {
    check("f-op0", "with-orient");
    check("f-op0", "no-orient");
}

#[test]
fn w_op0_weighted_control_matches_dbat() {
    check("w-op0", "with-orient");
    check("w-op0", "no-orient");
}

#[test]
fn w_op1_with_a_tie_point_matches_dbat() {
    check("w-op1", "with-orient");
    check("w-op1", "no-orient");
}

#[test]
fn wsmart_with_365_smartpoints_matches_dbat() {
    check("wsmart", "with-orient");
    check("wsmart", "no-orient");
}

/// RMS [px] of the marks of `project` reprojected through its exposures.csv (the export's
/// orientation in packmap's convention), camera.toml and photomodeler_points.csv (PhotoModeler's
/// points), with every mark shifted by `shift` px in x and y.
fn reprojection_rms(project: &Path, shift: f64) -> f64 {
    let camera: toml::Value =
        toml::from_str(&std::fs::read_to_string(project.join("camera.toml")).expect("camera.toml"))
            .expect("TOML");
    let io = |k: &str| camera["interior"][k].as_float().expect("interior value");
    let (c, xo, yo) = (io("c"), io("xo"), io("yo"));
    let photos: HashMap<String, HashMap<String, String>> = csv(&project.join("exposures.csv"))
        .into_iter()
        .map(|r| (r["photo"].clone(), r))
        .collect();
    let points: HashMap<String, HashMap<String, String>> =
        csv(&project.join("photomodeler_points.csv"))
            .into_iter()
            .map(|r| (r["point"].clone(), r))
            .collect();
    let (mut sum, mut n) = (0.0, 0usize);
    for m in csv(&project.join("measurements.csv")) {
        let e = &photos[&m["photo"]];
        let p = &points[&m["point"]];
        let r = super::photomodeler_import::rotation(
            num(e, "omega_deg"),
            num(e, "phi_deg"),
            num(e, "kappa_deg"),
        );
        let d = nalgebra::Vector3::new(
            num(p, "x") - num(e, "x_m"),
            num(p, "y") - num(e, "y_m"),
            num(p, "z") - num(e, "z_m"),
        );
        let q = r * d;
        let (u, v) = (xo - c * q.x / q.z, yo - c * q.y / q.z);
        sum += (u - num(&m, "x_px") - shift).powi(2) + (v - num(&m, "y_px") - shift).powi(2);
        n += 1;
    }
    (sum / n as f64).sqrt()
}

/// The with-orient export's own orientations and points, as imported (angles turned into packmap's
/// convention, marks taken as packmap pixels), reproject its marks at PhotoModeler's residual level:
/// measured 0.994 px RMS per mark on w-op0 and 1.101 px on wsmart (σ of the marks: 1 px); half a pixel either way is worse (1.19 / 1.25 px, 1.33 / 1.29 px), so the pixel origin is
/// the top-left corner in both.
#[test]
fn the_exports_orientation_reprojects_its_marks_at_their_sigma() {
    for (stub, rms_max, count) in [("w-op0", 1.05, 47), ("wsmart", 1.15, 1196)] {
        let Some(export) = support::external::data_file(&format!(
            "dbat-sxb/pmexports/{stub}-with-orient-pmexport.txt"
        )) else {
            return;
        };
        let dir = support::external::temp_dir("pm_reproject");
        let project = dir.path().join("p");
        support::cli::ok([
            "import",
            "photomodeler",
            &export.display().to_string(),
            "-o",
            &project.display().to_string(),
        ]);
        assert_eq!(csv(&project.join("measurements.csv")).len(), count);
        let rms = reprojection_rms(&project, 0.0);
        let (minus, plus) = (
            reprojection_rms(&project, -0.5),
            reprojection_rms(&project, 0.5),
        );
        eprintln!(
            "{stub}: reprojection RMS {rms:.3} px (shifted −0.5: {minus:.3}, +0.5: {plus:.3})"
        );
        assert!(rms < rms_max, "{stub}: {rms} px");
        assert!(
            minus > rms + 0.1 && plus > rms + 0.1,
            "{stub}: {minus} {plus} vs {rms}"
        );
    }
}
