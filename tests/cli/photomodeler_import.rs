//! `packmap import photomodeler` on a synthetic export (no shared data needed): three photos of eight
//! control points, marked exactly by PhotoModeler's own collinearity (camera frame z backward, angles
//! κ φ ω, photo space in mm with y up). The import and `packmap adjust` must give back the true
//! orientations; and every malformed export is refused with the file, line, field and value.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use crate::support;

/// Passive elementary rotations (bundle.md §1), as PhotoModeler builds `R_z(κ) R_y(φ) R_x(ω)`.
pub(crate) fn rotation(omega: f64, phi: f64, kappa: f64) -> Matrix3<f64> {
    let (so, co) = omega.to_radians().sin_cos();
    let (sp, cp) = phi.to_radians().sin_cos();
    let (sk, ck) = kappa.to_radians().sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, co, so, 0.0, -so, co);
    let ry = Matrix3::new(cp, 0.0, -sp, 0.0, 1.0, 0.0, sp, 0.0, cp);
    let rz = Matrix3::new(ck, sk, 0.0, -sk, ck, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// (ω, φ, κ) [degrees] of `R_z(κ) R_y(φ) R_x(ω)` (bundle.md §1, (3.30)).
pub(crate) fn angles(r: &Matrix3<f64>) -> [f64; 3] {
    [
        (-r[(2, 1)]).atan2(r[(2, 2)]).to_degrees(),
        r[(2, 0)].asin().to_degrees(),
        (-r[(1, 0)]).atan2(r[(0, 0)]).to_degrees(),
    ]
}

/// packmap's (ω, φ, κ) of orientations.csv → PhotoModeler's (ω, φ, κ): its camera frame is
/// packmap's turned 180° about y.
pub(crate) fn photomodeler_angles(omega: f64, phi: f64, kappa: f64) -> [f64; 3] {
    let turn = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0));
    angles(&(turn * rotation(omega, phi, kappa)))
}

/// f, X_p, Y_p, F_w, F_h [mm] of the synthetic camera; 6000 × 4000 px of 6 µm.
const CAMERA: [f64; 5] = [50.0, 18.1, 11.9, 36.0, 24.0];
const SIZE: (u32, u32) = (6000, 4000);

/// The true photos: X, Y, Z [m], κ, φ, ω [degrees] (the export's order).
const PHOTOS: [[f64; 6]; 3] = [
    [-60.0, 5.0, 400.0, 12.0, 1.5, -2.0],
    [0.0, -4.0, 405.0, 9.0, -1.0, 1.0],
    [62.0, 3.0, 398.0, 15.0, 0.5, 2.5],
];

fn points() -> Vec<(u32, Vector3<f64>)> {
    (0..8)
        .map(|k| {
            let k = f64::from(k);
            let p = Vector3::new(
                -90.0 + 26.0 * k,
                55.0 * (1.7 * k).sin(),
                12.0 * (0.9 * k).cos(),
            );
            (100 + k as u32, p)
        })
        .collect()
}

/// PhotoModeler's mark [px] of `p` on photo `eo` (no distortion).
fn mark(eo: &[f64; 6], p: &Vector3<f64>) -> (f64, f64) {
    let r = rotation(eo[5], eo[4], eo[3]);
    let d = r * (p - Vector3::new(eo[0], eo[1], eo[2]));
    let [f, xp, yp, fw, fh] = CAMERA;
    let (x, y) = (-f * d.x / d.z, -f * d.y / d.z);
    (
        (x + xp) * f64::from(SIZE.0) / fw,
        (yp - y) * f64::from(SIZE.1) / fh,
    )
}

/// The whole export text, CR LF as PhotoModeler writes it.
pub(crate) fn synthetic_export() -> String {
    let [f, xp, yp, fw, fh] = CAMERA;
    let cam = format!("{f} {xp} {yp} {fw} {fh} 0 0 0 0 0");
    let cam_sigma = "0 0.05 0.05 0.5 0.5 0.001 0.0001 0.0001 0.001 0.001";
    let mut s = format!(
        "Bundle Soln\n 0.000500 20 {} {}\n 1 0.1 10 100 100 100 20 20 20\n{cam}\n{cam_sigma}\n",
        SIZE.0, SIZE.1
    );
    for (k, eo) in PHOTOS.iter().enumerate() {
        s += &format!("   {k} images/P{k}.jpg\n   {k} {}\n", join(eo));
        s += &format!("   {k} 0.5 0.5 0.1 0.01 0.01 0.01\n\n   {k} {cam}\n   {k} {cam_sigma}\n");
    }
    s += "\n";
    for _ in 0..2 {
        for (id, p) in points() {
            s += &format!("  {id} {} {} {} 0.01 0.01 0.02\n", p.x, p.y, p.z);
        }
        s += "\n";
    }
    for (k, eo) in PHOTOS.iter().enumerate() {
        for (id, p) in points() {
            let (u, v) = mark(eo, &p);
            s += &format!("   {k} {id} {u} {v} 1.00000 1.00000\n");
        }
    }
    s += "\n   1 2 100 101\n\n   0 1\n";
    s.replace('\n', "\r\n")
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn write_export(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("export.txt");
    std::fs::write(&p, text).expect("write the export");
    p
}

/// Import (with or without the export's orientation) and adjust: the adjusted orientations are the
/// true ones, and exposures.csv holds the truth where the export has it.
#[test]
fn a_synthetic_export_imports_and_adjusts_to_the_true_orientations() {
    let dir = support::external::temp_dir("pm_import");
    let export = write_export(dir.path(), &synthetic_export());
    for without in [false, true] {
        let project = dir.path().join(if without { "blank" } else { "oriented" });
        let mut args = vec![
            "import".into(),
            "photomodeler".into(),
            export.display().to_string(),
            "-o".into(),
            project.display().to_string(),
        ];
        if without {
            args.push("--no-orientation".into());
        }
        support::cli::ok(&args);
        let exposures = csv_rows(&project.join("exposures.csv"));
        assert_eq!(exposures.len(), 4, "{exposures:?}");
        let out = project.join("out");
        support::cli::ok([
            "adjust",
            "--project",
            &project.join("project.toml").display().to_string(),
            "-o",
            &out.display().to_string(),
        ]);
        let rows = csv_rows(&out.join("orientations.csv"));
        let h = &rows[0];
        let col = |r: &Vec<String>, n: &str| -> f64 { r[column(h, n)].parse().expect("a number") };
        assert_eq!(rows.len(), 4);
        for (k, eo) in PHOTOS.iter().enumerate() {
            let r = rows
                .iter()
                .find(|r| r[0] == format!("P{k}"))
                .unwrap_or_else(|| panic!("photo P{k} in {rows:?}"));
            for (a, name) in ["pc_x", "pc_y", "pc_z"].iter().enumerate() {
                let d = col(r, name) - eo[a];
                assert!(d.abs() < 1e-4, "P{k} {name}: {d} m off");
            }
            let pm =
                photomodeler_angles(col(r, "omega_deg"), col(r, "phi_deg"), col(r, "kappa_deg"));
            for (got, want) in pm.iter().zip([eo[5], eo[4], eo[3]]) {
                assert!((got - want).abs() < 1e-6, "P{k}: {pm:?} vs κ φ ω {eo:?}");
            }
            if !without {
                // The export's orientation itself is in exposures.csv, in packmap's convention.
                let e = &exposures[k + 1];
                let eh = &exposures[0];
                let v = |n: &str| -> f64 { e[column(eh, n)].parse().expect("a number") };
                let back = photomodeler_angles(v("omega_deg"), v("phi_deg"), v("kappa_deg"));
                assert!((back[2] - eo[3]).abs() < 1e-9 && (v("x_m") - eo[0]).abs() < 1e-12);
            } else {
                assert!(
                    exposures[k + 1][3..].iter().all(String::is_empty),
                    "{exposures:?}"
                );
            }
        }
    }
}

/// A case: the export text, and the message after the export's path.
fn refused(text: &str, message: &str) {
    let dir = support::external::temp_dir("pm_bad");
    let export = write_export(dir.path(), text);
    let out = dir.path().join("project");
    let run = support::cli::run([
        "import",
        "photomodeler",
        &export.display().to_string(),
        "-o",
        &out.display().to_string(),
    ]);
    let text = support::cli::text(&run);
    assert!(!run.status.success(), "accepted: {text}");
    let want = format!("packmap: {}: {message}", export.display());
    assert!(text.contains(&want), "expected {want:?} in:\n{text}");
    assert!(!out.exists(), "{} was made", out.display());
}

/// The synthetic export with one line replaced (1-based, `\r\n` kept).
fn with_line(n: usize, line: &str) -> String {
    let text = synthetic_export();
    let mut lines: Vec<&str> = text.split("\r\n").collect();
    lines[n - 1] = line;
    lines.join("\r\n")
}

#[test]
fn malformed_exports_are_refused_naming_file_line_field_and_value() {
    let full = synthetic_export();
    let lines: Vec<&str> = full.split("\r\n").collect();
    // Truncated inside the second photo block (after its position line, line 13).
    refused(
        &lines[..13].join("\r\n"),
        "truncated: the file ends after line 13 (expected the σ of the photo's X Y Z κ φ ω next)",
    );
    // Truncated in the object points, and after them: no marks at all.
    let marks_start = lines
        .iter()
        .position(|l| l.contains(" 0 100 "))
        .expect("marks");
    let last_point = marks_start - 1;
    refused(
        &lines[..last_point].join("\r\n"),
        &format!(
            "truncated: the file ends after line {last_point} (expected the object points or the blank line after them next)"
        ),
    );
    refused(
        &format!("{}\r\n\r\n", lines[..last_point].join("\r\n")),
        &format!("truncated: the file ends after line {marks_start} (expected the marks next)"),
    );
    refused(
        &with_line(2, " 0.0005 20 6000"),
        "line 2: expected 2 fields (tolerance, iteration limit) or 4 (and the image width, height in px), found 3",
    );
    refused(
        &with_line(2, " 0.0005 20 6000 4000000"),
        "line 2: field height: expected an image size in px from 16 to 65535, found \"4000000\"",
    );
    let feature = lines
        .iter()
        .position(|l| l.trim() == "1 2 100 101")
        .expect("feature")
        + 1;
    refused(
        &with_line(feature, "   1 3 100 101"),
        &format!("line {feature}: field count: 3, but the feature lists 2 point ids"),
    );
    let first_mark = marks_start + 1;
    refused(
        &with_line(first_mark, "   0 100 nan 1.0 1.00000 1.00000"),
        &format!("line {first_mark}: field x: expected a finite number, found \"nan\""),
    );
    refused(
        &with_line(first_mark, "   0 100 12.5 inf 1.00000 1.00000"),
        &format!("line {first_mark}: field y: expected a finite number, found \"inf\""),
    );
    refused(
        &with_line(first_mark, "   7 100 12.5 30.0 1.00000 1.00000"),
        &format!(
            "line {first_mark}: field photo: 7 is no photo of the export (it has photos 0 to 2)"
        ),
    );
    refused(
        &with_line(first_mark, "   0 100 12.5"),
        &format!("line {first_mark}: expected 6 fields (photo point x y sx sy) of a mark, found 3"),
    );
    refused(
        &with_line(12, "   2 images/P1.jpg"),
        "line 12: field photo: 2 in the block of photo 1 (photos are numbered 0, 1, 2, … in order)",
    );
    refused(
        &with_line(7, "   0 -60 5 NaN 12 1.5 -2"),
        "line 7: field z: expected a finite number, found \"NaN\"",
    );
}

#[test]
fn the_output_directory_and_the_inputs_are_protected() {
    let dir = support::external::temp_dir("pm_out");
    let export = write_export(dir.path(), &synthetic_export());
    let out = dir.path().join("project");
    std::fs::create_dir(&out).expect("mkdir");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    let args = |force: bool| {
        let mut a = vec![
            "import".to_string(),
            "photomodeler".into(),
            export.display().to_string(),
            "-o".into(),
            out.display().to_string(),
        ];
        if force {
            a.push("--force".into());
        }
        a
    };
    let run = support::cli::run(args(false));
    let text = support::cli::text(&run);
    assert!(!run.status.success(), "{text}");
    assert!(
        text.contains(&format!(
            "packmap: {}: exists and is not empty; packmap import photomodeler writes a project only into a new or empty directory (--force replaces the project's files there)",
            out.display()
        )),
        "{text}"
    );
    assert!(!out.join("project.toml").exists());
    support::cli::ok(args(true));
    assert!(out.join("project.toml").is_file());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).expect("kept"),
        "mine"
    );
    // An export inside the output directory under a name the import writes is never replaced.
    let inside = out.join("measurements.csv");
    std::fs::copy(&export, &inside).expect("copy");
    let before = std::fs::read(&inside).expect("read");
    let run = support::cli::run([
        "import",
        "photomodeler",
        &inside.display().to_string(),
        "-o",
        &out.display().to_string(),
        "--force",
    ]);
    let text = support::cli::text(&run);
    assert!(!run.status.success(), "{text}");
    assert!(
        text.contains(&format!(
            "packmap: {}: the output is the input {}; writing it would destroy the input. Give -o another path",
            inside.display(),
            inside.display()
        )),
        "{text}"
    );
    assert_eq!(std::fs::read(&inside).expect("read"), before);
}

/// Without a size in the export's header: `--image-size`, else the image files, else an error that
/// says where it looked.
#[test]
fn the_image_size_comes_from_the_header_the_option_or_the_image_files() {
    let dir = support::external::temp_dir("pm_size");
    let export = write_export(dir.path(), &with_line(2, " 0.000500 20"));
    let import = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "import".to_string(),
            "photomodeler".into(),
            export.display().to_string(),
            "-o".into(),
            dir.path().join(out).display().to_string(),
            "--json".into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        support::cli::run(a)
    };
    let run = import("none", &[]);
    let text = support::cli::text(&run);
    assert!(!run.status.success(), "{text}");
    let images = dir.path().join("images");
    assert!(
        text.contains(&format!(
            "packmap: {}: line 6: the export's header gives no image size and the image \"images/P0.jpg\" is not at {} or {}; give --image-size W,H or --images DIR",
            export.display(),
            images.join("P0.jpg").display(),
            dir.path().join("P0.jpg").display()
        )),
        "{text}"
    );
    let json = |run: &std::process::Output| -> serde_json::Value {
        assert!(run.status.success(), "{}", support::cli::text(run));
        serde_json::from_slice(&run.stdout).expect("JSON")
    };
    let j = json(&import("option", &["--image-size", "6000,4000"]));
    assert_eq!(
        (j["image_size"][0].as_u64(), j["image_size"][1].as_u64()),
        (Some(6000), Some(4000))
    );
    assert_eq!(j["image_size_from"], "--image-size");
    assert_eq!(j["pixel_mm"].as_f64(), Some(0.006));
    // Image files (small ones: 60 µm pixels over the same 36 × 24 mm format).
    std::fs::create_dir(&images).expect("mkdir");
    for k in 0..3 {
        image::GrayImage::new(600, 400)
            .save(images.join(format!("P{k}.jpg")))
            .expect("write a JPEG");
    }
    let j = json(&import("files", &[]));
    assert_eq!(j["image_size_from"], "the image files");
    assert_eq!(j["image_size"][0].as_u64(), Some(600));
    let camera = std::fs::read_to_string(dir.path().join("files/camera.toml")).expect("camera");
    assert!(
        camera.contains("width_px = 600\nheight_px = 400\npixel_size_um = 60.0"),
        "{camera}"
    );
    // c = f / s: 50 mm over 0.06 mm pixels.
    assert!(camera.contains("c = 833.33"), "{camera}");
}

/// With a control file in another frame (the synthetic points shifted by a national grid's false
/// origin, σ 1 cm): the project is in that frame, the offset is the shift, the orientations come out
/// shifted; a control file missing one of the export's control points is refused by name.
#[test]
fn a_control_file_puts_the_project_in_its_frame() {
    let dir = support::external::temp_dir("pm_ctrl");
    let export = write_export(dir.path(), &synthetic_export());
    let shift = [999_779.5, 112_260.25, 139.75];
    let mut ctrl = String::from("# Id, Name, X, Y, Z, sigmaX, sigmaY, sigmaZ\r\n");
    for (id, p) in points() {
        ctrl += &format!(
            "{id}, T{id}, {}, {}, {}, 0.01, 0.01, 0.01\r\n",
            p.x + shift[0],
            p.y + shift[1],
            p.z + shift[2]
        );
    }
    let control = dir.path().join("ctrlpts.txt");
    std::fs::write(&control, &ctrl).expect("write");
    let project = dir.path().join("grid");
    let j: serde_json::Value = serde_json::from_str(&support::cli::ok([
        "import",
        "photomodeler",
        &export.display().to_string(),
        "--control",
        &control.display().to_string(),
        "-o",
        &project.display().to_string(),
        "--json",
    ]))
    .expect("JSON");
    for a in 0..3 {
        let o = j["offset_m"][a].as_f64().expect("offset");
        assert!((o + shift[a]).abs() < 1e-9, "{j}");
        assert!(
            j["offset_spread_m"][a].as_f64().expect("spread") < 1e-9,
            "{j}"
        );
    }
    assert_eq!(
        (j["control_points"].as_u64(), j["tie_points"].as_u64()),
        (Some(8), Some(0))
    );
    let out = project.join("out");
    support::cli::ok([
        "adjust",
        "--project",
        &project.join("project.toml").display().to_string(),
        "-o",
        &out.display().to_string(),
    ]);
    let rows = csv_rows(&out.join("orientations.csv"));
    let h = rows[0].clone();
    for (k, eo) in PHOTOS.iter().enumerate() {
        let r = rows
            .iter()
            .find(|r| r[0] == format!("P{k}"))
            .expect("photo");
        for (a, name) in ["pc_x", "pc_y", "pc_z"].iter().enumerate() {
            let v: f64 = r[column(&h, name)].parse().expect("number");
            assert!((v - eo[a] - shift[a]).abs() < 1e-4, "P{k} {name} {v}");
        }
    }
    // One control point of the export missing from the file.
    let short: String = ctrl
        .lines()
        .filter(|l| !l.starts_with("103,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&control, short).expect("write");
    let run = support::cli::run([
        "import",
        "photomodeler",
        &export.display().to_string(),
        "--control",
        &control.display().to_string(),
        "-o",
        &dir.path().join("short").display().to_string(),
    ]);
    let text = support::cli::text(&run);
    assert!(!run.status.success(), "{text}");
    let line = synthetic_export()
        .split("\r\n")
        .position(|l| l.trim_start().starts_with("103 "))
        .expect("point 103")
        + 1;
    assert!(
        text.contains(&format!(
            "packmap: {}: no point 103, a control point of the export {} (line {line}); the file's ids must be the export's point ids",
            control.display(),
            export.display()
        )),
        "{text}"
    );
    assert!(
        !dir.path().join("short").exists(),
        "a refused import made its directory"
    );
}
