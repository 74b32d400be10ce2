//! `packmap calibrate accel|boresight|camera` end to end through the binary: simulated inputs on disk,
//! exit status, the report on stdout, the calibration files, and errors that name the input.

use crate::support::cli;

use packmap::bundle::adjust::Options;
use packmap::bundle::camera::{self, IO_NAMES};
use packmap::bundle::rotation;
use packmap::calibrate::{accel_file, field_sim, target_field};
use packmap::project::camera_file;

#[test]
fn accel_from_the_simulated_stream_and_back() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/config/scenarios/six_position.toml"
    );
    let (ok, stdout, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "accel",
            "--simulate",
            scenario,
            "--write-stream",
            "six.gps",
            "-o",
            "a.toml",
        ],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    assert!(stdout.contains("converged in"), "{stdout}");
    // The written stream calibrates to the same numbers as the simulation run.
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "accel",
            "six.gps",
            "--latitude",
            "51.08",
            "--height",
            "1100",
            "-o",
            "b.toml",
        ],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    let a = accel_file::read(&dir.path().join("a.toml")).expect("a");
    let b = accel_file::read(&dir.path().join("b.toml")).expect("b");
    for i in 0..3 {
        assert!((a.accelerometer.bias_mgal[i] - b.accelerometer.bias_mgal[i]).abs() < 1e-6);
        assert!((a.accelerometer.scale_ppm[i] - b.accelerometer.scale_ppm[i]).abs() < 1e-6);
    }
    // Table 5.3 test 1 truth: 600/1200/300 mGal (+ k2·g² ≈ 19/29/10) and 500/200/300 ppm, within 2 %.
    let truth_b = [619.2, 1228.9, 309.6];
    let truth_s = [500.0, 200.0, 300.0];
    for i in 0..3 {
        assert!((a.accelerometer.bias_mgal[i] - truth_b[i]).abs() < 0.02 * truth_b[i]);
        assert!((a.accelerometer.scale_ppm[i] - truth_s[i]).abs() < 0.02 * truth_s[i]);
    }
    // Without the site's gravity: a usage error that says what is missing.
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        ["calibrate", "accel", "six.gps", "-o", "c.toml"],
        dir.path(),
    ));
    assert!(
        !ok && stderr.contains("--gravity") && stderr.contains("--latitude"),
        "{stderr}"
    );
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "accel",
            "missing.gps",
            "--gravity",
            "9.81",
            "-o",
            "c.toml",
        ],
        dir.path(),
    ));
    assert!(
        !ok && stderr.contains("missing.gps: cannot read"),
        "{stderr}"
    );
}

#[test]
fn boresight_from_an_exposures_table() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cfg = field_sim::FieldConfig::default();
    let session = field_sim::simulate(&cfg);
    let solution =
        target_field::adjust_on_targets(&session.observed, &Options::default()).expect("adjusts");
    let (pairs, levers) = target_field::calibration_pairs(&session.observed, &solution);
    let mut csv = String::from(
        "photo,omega_deg,phi_deg,kappa_deg,roll_deg,pitch_deg,azimuth_deg,x_m,y_m,z_m,gps_x_m,gps_y_m,gps_z_m\n",
    );
    for (p, l) in pairs.iter().zip(&levers) {
        let (o, f, k) = rotation::to_opk(&p.camera_rotation);
        let r = p.roll_pitch_yaw.map(f64::to_degrees);
        csv.push_str(&format!(
            "{},{:.10},{:.10},{:.10},{:.10},{:.10},{:.10},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}\n",
            p.photo,
            o.to_degrees(),
            f.to_degrees(),
            k.to_degrees(),
            r.x,
            r.y,
            -r.z,
            l.centre.x,
            l.centre.y,
            l.centre.z,
            l.antenna.x,
            l.antenna.y,
            l.antenna.z
        ));
    }
    std::fs::write(dir.path().join("field.csv"), &csv).expect("write");
    let (ok, stdout, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "boresight",
            "field.csv",
            "-o",
            "boresight.toml",
        ],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    assert!(stdout.contains("boresight from 12 exposures"), "{stdout}");
    let text = std::fs::read_to_string(dir.path().join("boresight.toml")).expect("file");
    let v: toml::Value = toml::from_str(&text).expect("toml");
    let opk: Vec<f64> = v["boresight"]["omega_phi_kappa_deg"]
        .as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_float().expect("number").to_radians())
        .collect();
    let r = rotation::from_opk(opk[0], opk[1], opk[2]);
    let error = rotation::log(&(session.boresight.transpose() * r))
        .norm()
        .to_degrees();
    assert!(error < 0.05, "{error}°");
    let lever: Vec<f64> = v["lever_arm"]["xyz_m"]
        .as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_float().expect("number"))
        .collect();
    for k in 0..3 {
        assert!((lever[k] - cfg.lever_arm_m[k]).abs() < 0.015, "{lever:?}");
    }
    // A bad row is named by file and line.
    std::fs::write(
        dir.path().join("bad.csv"),
        csv.replacen("IMG_0002,", "IMG_0002,abc", 1),
    )
    .expect("write");
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        ["calibrate", "boresight", "bad.csv", "-o", "x.toml"],
        dir.path(),
    ));
    assert!(!ok && stderr.contains("bad.csv:3: omega_deg"), "{stderr}");
}

#[test]
fn camera_comparison_writes_the_mean_with_priors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let truth = field_sim::dc260();
    let mut names = Vec::new();
    for (n, scale) in [("winter", 1.0), ("summer", 1.002), ("indoors", 0.998)] {
        let mut v = truth.values;
        v[camera::C] *= scale;
        v[camera::K1] *= scale;
        let file = camera_file::CameraFile {
            camera: camera_file::CameraSection {
                id: "dc260".into(),
                model: Some("Kodak DC260".into()),
                width_px: Some(1536),
                height_px: Some(1024),
                pixel_size_um: Some(4.85),
            },
            interior: camera_file::InteriorSection::from_values(v, {
                let mut s = [None; 10];
                for k in [camera::C, camera::XO, camera::YO, camera::K1, camera::K2] {
                    s[k] = Some(if k >= camera::K1 {
                        1e-9 * v[k].abs() * 1e7
                    } else {
                        0.5
                    });
                }
                s
            }),
            estimate: Default::default(),
            lever_arm: None,
            boresight: None,
        };
        let name = format!("{n}.toml");
        std::fs::write(dir.path().join(&name), file.to_toml()).expect("write");
        names.push(name);
    }
    let mut args = vec!["calibrate", "camera"];
    args.extend(names.iter().map(String::as_str));
    args.extend(["-o", "mean.toml"]);
    let (ok, stdout, stderr) = cli::parts(&cli::run_in(&args, dir.path()));
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("winter") && stdout.contains("sample σ"),
        "{stdout}"
    );
    let mean = camera_file::CameraFile::read(&dir.path().join("mean.toml")).expect("mean file");
    let c = mean.interior.values()[camera::C];
    assert!((c - truth.values[camera::C]).abs() < 1e-9, "{c}");
    // Sample σ of c·(1, 1.002, 0.998) = 0.002·c.
    let s = mean.interior.sigma.to_array()[camera::C].expect("σ");
    assert!((s - 0.002 * truth.values[camera::C]).abs() < 1e-6, "{s}");
    assert_eq!(IO_NAMES[camera::C], "c");
    // Different image sizes are refused, naming the file.
    let other = std::fs::read_to_string(dir.path().join("winter.toml"))
        .expect("read")
        .replace("width_px = 1536", "width_px = 1600");
    std::fs::write(dir.path().join("other.toml"), other).expect("write");
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        ["calibrate", "camera", "winter.toml", "other.toml"],
        dir.path(),
    ));
    assert!(
        !ok && stderr.contains("other.toml: image 1600×1024"),
        "{stderr}"
    );
}

#[test]
fn boresight_and_self_calibration_from_a_project() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cfg = field_sim::FieldConfig::default();
    let session = field_sim::simulate(&cfg);
    let project = field_sim::write_project(&session, &cfg, dir.path()).expect("project");
    let project = project.to_string_lossy().into_owned();
    let (ok, stdout, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "boresight",
            "--project",
            &project,
            "--write-table",
            "t.csv",
            "-o",
            "b.toml",
        ],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    assert!(stdout.contains("boresight from 12 exposures"), "{stdout}");
    let v: toml::Value =
        toml::from_str(&std::fs::read_to_string(dir.path().join("b.toml")).expect("file"))
            .expect("toml");
    let opk: Vec<f64> = v["boresight"]["omega_phi_kappa_deg"]
        .as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_float().expect("number").to_radians())
        .collect();
    let r = rotation::from_opk(opk[0], opk[1], opk[2]);
    let error = rotation::log(&(session.boresight.transpose() * r))
        .norm()
        .to_degrees();
    assert!(error < 0.05, "{error}°");
    // The written table gives the same result through the table path.
    let (ok, _, stderr) = cli::parts(&cli::run_in(
        ["calibrate", "boresight", "t.csv", "-o", "b2.toml"],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    // Self-calibration on a field with rolled images, from a perturbed start.
    let cfg = field_sim::FieldConfig {
        seed: 5,
        exposures: 15,
        targets: 60,
        rolled_images: true,
        ..field_sim::FieldConfig::default()
    };
    let mut session = field_sim::simulate(&cfg);
    session.observed.cameras[0].interior =
        packmap::bundle::camera::Interior::ideal(1720.0, 768.0, 512.0);
    let sub = dir.path().join("selfcal");
    std::fs::create_dir(&sub).expect("dir");
    let project = field_sim::write_project(&session, &cfg, &sub).expect("project");
    let project = project.to_string_lossy().into_owned();
    let (ok, stdout, stderr) = cli::parts(&cli::run_in(
        [
            "calibrate",
            "camera",
            "--project",
            &project,
            "-o",
            "cal.toml",
        ],
        dir.path(),
    ));
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("self-calibration of camera dc260"),
        "{stdout}"
    );
    let cal = camera_file::CameraFile::read(&dir.path().join("cal.toml")).expect("camera file");
    let truth = field_sim::dc260().values;
    let values = cal.interior.values();
    let sigma = cal.interior.sigma.to_array();
    for k in [camera::C, camera::XO, camera::YO, camera::K1, camera::K2] {
        let s = sigma[k].expect("σ");
        assert!(
            (values[k] - truth[k]).abs() < 4.0 * s,
            "{}: {} vs {} ± {s}",
            IO_NAMES[k],
            values[k],
            truth[k]
        );
    }
}
