//! One model of a project: every command that opens a project reads it through the same readers
//! (project.toml's one schema, the one exposures.csv reader), so a project that `adjust` accepts opens
//! in `measure`, the picker and `export colmap` too. Two projects of the same survey: the simulator's
//! geodetic one, whose exposures give the compass' roll, pitch and azimuth, and a close-range style
//! `frame = "local"` one made from its adjustment, whose exposures give x, y, z and ω φ κ.

use crate::support;

use std::path::Path;

/// The photos of the simulated survey: blank, of the camera's size (nothing to detect, so
/// `measure` keeps the earlier rows and only has to open the project).
fn blank_photos(dir: &Path) {
    std::fs::create_dir_all(dir.join("images")).expect("images");
    for k in 1..=12 {
        image::GrayImage::from_pixel(1536, 1024, image::Luma([90]))
            .save(dir.join(format!("images/IMG_{k:04}.png")))
            .expect("png");
    }
}

fn run(args: &[&str]) -> String {
    support::cli::ok(args)
}

fn utf8(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

/// The columns `name` of a CSV text, by header, for every row.
fn columns(text: &str, names: &[&str]) -> Vec<Vec<String>> {
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty());
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let at: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).expect(n))
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            at.iter().map(|&k| f[k].to_string()).collect()
        })
        .collect()
}

/// The `frame = "local"` twin of the adjusted survey in `adjusted`: exposures with the adjusted
/// perspective centres as x, y, z and the adjusted ω φ κ (a camera with no lever arm, so the centre
/// is the position), the adjusted points as control, and the same measurements and photos.
fn local_opk_project(sim: &Path, adjusted: &Path, dir: &Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).expect("dir");
    let orientations =
        std::fs::read_to_string(adjusted.join("orientations.csv")).expect("orientations.csv");
    let mut ex = String::from("photo,x_m,y_m,z_m,se_m,sn_m,su_m,omega_deg,phi_deg,kappa_deg\n");
    for r in columns(
        &orientations,
        &[
            "photo",
            "pc_x",
            "pc_y",
            "pc_z",
            "omega_deg",
            "phi_deg",
            "kappa_deg",
        ],
    ) {
        ex += &format!(
            "{},{},{},{},0.05,0.05,0.05,{},{},{}\n",
            r[0], r[1], r[2], r[3], r[4], r[5], r[6]
        );
    }
    std::fs::write(dir.join("exposures.csv"), ex).expect("exposures");
    let points = std::fs::read_to_string(adjusted.join("points.csv")).expect("points.csv");
    let mut control = String::from("point,role,x,y,z,sx,sy,sz\n");
    for r in columns(&points, &["point", "x", "y", "z"]) {
        control += &format!(
            "{},control,{},{},{},0.01,0.01,0.01\n",
            r[0], r[1], r[2], r[3]
        );
    }
    std::fs::write(dir.join("control.csv"), control).expect("control");
    let camera = std::fs::read_to_string(sim.join("camera.toml")).expect("the simulated camera");
    let mut camera: toml::Table = camera.parse().expect("camera TOML");
    camera.remove("lever_arm");
    camera.remove("boresight");
    std::fs::write(
        dir.join("camera.toml"),
        toml::to_string(&camera).expect("camera"),
    )
    .expect("camera");
    let project = dir.join("project.toml");
    std::fs::write(
        &project,
        format!(
            "[project]\nname = \"local-opk\"\nframe = \"local\"\n\n[inputs]\nexposures = \"exposures.csv\"\nmeasurements = {:?}\ncontrol = \"control.csv\"\ncameras = [\"camera.toml\"]\n\n[postprocess]\nimages = {:?}\n",
            utf8(&sim.join("measurements.csv")),
            utf8(&sim.join("images.txt")),
        ),
    )
    .expect("project");
    project
}

/// Opens `project` with `adjust`, `measure`, the picker and `export colmap`; each must succeed, the
/// picker must have every photo oriented, and its back-projection of the points into the first photo
/// must land within `max_median_px` (median) of their measurements.
fn every_command_opens(project: &Path, scratch: &Path, max_median_px: f64) {
    let p = utf8(project);
    let adjusted = scratch.join("adjusted");
    run(&["adjust", "--project", p, "-o", utf8(&adjusted)]);
    assert!(adjusted.join("points.csv").is_file());
    let measured = scratch.join("measured.csv");
    run(&["measure", "--project", p, "-o", utf8(&measured)]);
    let rows = std::fs::read_to_string(&measured).expect("measured rows");
    assert!(rows.lines().count() > 100, "{rows}");
    let (running, client) = support::pick::serve(project, None);
    let reply = client.get("/api/project").json();
    let images = reply["images"].as_array().expect("images");
    assert_eq!(images.len(), 12, "{reply}");
    for i in images {
        assert_eq!(i["oriented"], true, "{i}");
    }
    // The navigation orientations put the measured points where they were measured.
    let bp = client
        .get(&format!(
            "/api/backprojection?image={}",
            images[0]["name"].as_str().expect("name")
        ))
        .json();
    let residuals: Vec<f64> = bp
        .as_array()
        .expect("backprojection list")
        .iter()
        .filter_map(|b| {
            let r = b["residual"].as_array()?;
            Some(r[0].as_f64()?.hypot(r[1].as_f64()?))
        })
        .collect();
    assert!(residuals.len() >= 5, "{bp}");
    let median = {
        let mut r = residuals.clone();
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    eprintln!(
        "{}: median back-projection residual {median:.2} px",
        project.display()
    );
    assert!(
        median < max_median_px,
        "median back-projection residual {median} px: {bp}"
    );
    running.stop().expect("the picker stops");
    let colmap = scratch.join("colmap");
    run(&["export", "colmap", utf8(&colmap), "--project", p]);
    assert!(colmap.join("images.txt").is_file());
}

#[test]
fn a_geodetic_compass_project_and_a_local_omega_phi_kappa_project_open_in_every_command() {
    let tmp = support::external::temp_dir("one-project-model");
    let sim = tmp.path().join("sim");
    run(&["simulate", "-o", utf8(&sim)]);
    blank_photos(&sim);
    let project = sim.join("project.toml");
    run(&[
        "postprocess",
        "--project",
        utf8(&project),
        "-o",
        utf8(&sim.join("out")),
    ]);
    std::fs::copy(sim.join("out/exposures.csv"), sim.join("exposures.csv")).expect("exposures");
    // The compass' 1° in azimuth is about 30 px at c = 1700 px: the navigation is that far off.
    every_command_opens(&project, &tmp.path().join("geodetic"), 80.0);

    let local = local_opk_project(&sim, &sim.join("out"), &tmp.path().join("local"));
    // The adjusted orientations put the points on their measurements (1 px image noise).
    every_command_opens(&local, &tmp.path().join("local-run"), 3.0);
}
