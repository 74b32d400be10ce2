//! A simulated building for the cold-start tests (issue 30): tie points on its four facades with
//! relief (balconies, window recesses), photos on a loop around it looking at it, an ideal camera,
//! written as a project with no control and no exterior orientation (`[datum] kind = "inner"`).

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Matrix3, Vector2, Vector3};
use packmap::bundle::camera::{self, Interior};
use packmap::bundle::initial::similarity;
use std::collections::HashMap;

use super::bundle_sim::{Rng, look_at};

pub const WIDTH: f64 = 1536.0;
pub const HEIGHT: f64 = 1024.0;

/// The camera: the DC260's c and principal point, no distortion.
pub fn interior() -> Interior {
    Interior::ideal(1702.4, 765.2, 509.8)
}

/// The truth: photos (id, perspective centre, `R_M^c`) and points (id, position).
pub struct Building {
    pub photos: Vec<(String, Vector3<f64>, Matrix3<f64>)>,
    pub points: Vec<(String, Vector3<f64>)>,
}

/// A 20 m × 12 m × 8 m building; `points` spread over its facades, each up to 0.5 m proud of its wall;
/// `photos` on an ellipse 22 m × 16 m around it at 1.7 m, aimed at it within ±2 m.
pub fn building(seed: u64, photos: usize, points: usize) -> Building {
    let mut rng = Rng::new(seed);
    let (hx, hy, height) = (10.0, 6.0, 8.0);
    let perimeter = 4.0 * (hx + hy);
    let pts = (0..points)
        .map(|j| {
            let s = rng.range(0.0, perimeter);
            let z = rng.range(0.3, height);
            let relief = rng.range(0.0, 0.5);
            let (x, y) = if s < 2.0 * hx {
                (-hx + s, -hy - relief)
            } else if s < 2.0 * hx + 2.0 * hy {
                (hx + relief, -hy + s - 2.0 * hx)
            } else if s < 4.0 * hx + 2.0 * hy {
                (hx - (s - 2.0 * hx - 2.0 * hy), hy + relief)
            } else {
                (-hx - relief, hy - (s - 4.0 * hx - 2.0 * hy))
            };
            (format!("B{}", j + 1), Vector3::new(x, y, z))
        })
        .collect();
    let phs = (0..photos)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / photos as f64 + rng.range(-0.01, 0.01);
            let c = Vector3::new(22.0 * a.cos(), 16.0 * a.sin(), 1.7 + rng.range(-0.2, 0.2));
            let aim = Vector3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 4.0);
            (format!("IMG_{:03}", i + 1), c, look_at(&c, &aim))
        })
        .collect();
    Building {
        photos: phs,
        points: pts,
    }
}

/// Whether point x faces the camera at c: on a facade whose outward normal points towards it.
fn faces(x: &Vector3<f64>, c: &Vector3<f64>) -> bool {
    let normal = if x.y.abs() - 6.0 > -1e-9 && x.x.abs() <= 10.0 {
        Vector3::new(0.0, x.y.signum(), 0.0)
    } else {
        Vector3::new(x.x.signum(), 0.0, 0.0)
    };
    normal.dot(&(c - x)) > 0.0
}

/// Write the project (σ `sigma_px` noise, seeded) to `dir`; returns the number of marks.
pub fn write_project(dir: &Path, b: &Building, sigma_px: f64, seed: u64) -> usize {
    write_project_with_control(dir, b, sigma_px, seed, &[])
}

/// As [`write_project`], with the points `control` (indices into `b.points`) as control at 1 cm in
/// control.csv and the datum from them (`[datum] kind = "auto"`).
pub fn write_project_with_control(
    dir: &Path,
    b: &Building,
    sigma_px: f64,
    seed: u64,
    control: &[usize],
) -> usize {
    write_project_full(dir, b, sigma_px, seed, control, false)
}

/// As [`write_project`], with each exposure's true position as a GPS observation (x_m, y_m, z_m at
/// 5 cm) but no attitude, and the datum from them (`kind = "auto"`).
pub fn write_project_with_gps(dir: &Path, b: &Building, sigma_px: f64, seed: u64) -> usize {
    write_project_full(dir, b, sigma_px, seed, &[], true)
}

fn write_project_full(
    dir: &Path,
    b: &Building,
    sigma_px: f64,
    seed: u64,
    control: &[usize],
    gps: bool,
) -> usize {
    let mut rng = Rng::new(seed ^ 0xB1D);
    let io = interior();
    let mut ex =
        String::from("photo,camera,x_m,y_m,z_m,se_m,sn_m,su_m,omega_deg,phi_deg,kappa_deg\n");
    let mut m = String::from("photo,point,x_px,y_px\n");
    let mut marks = 0;
    for (id, c, r) in &b.photos {
        if gps {
            let _ = writeln!(ex, "{id},cam,{},{},{},0.05,0.05,0.05,,,", c.x, c.y, c.z);
        } else {
            let _ = writeln!(ex, "{id},cam,,,,,,,,,");
        }
        for (p, x) in &b.points {
            if !faces(x, c) {
                continue;
            }
            let Some(uv) = camera::image_of(&io, &(r * (x - c))) else {
                continue;
            };
            if !(0.0..WIDTH).contains(&uv.x) || !(0.0..HEIGHT).contains(&uv.y) {
                continue;
            }
            let uv = uv + Vector2::new(rng.normal(), rng.normal()) * sigma_px;
            let _ = writeln!(m, "{id},{p},{:.4},{:.4}", uv.x, uv.y);
            marks += 1;
        }
    }
    let v = io.values;
    let (control_input, datum) = if control.is_empty() && gps {
        ("", "")
    } else if control.is_empty() {
        ("", "[datum]\nkind = \"inner\"\n")
    } else {
        let mut c = String::from("point,role,x,y,z,sx,sy,sz\n");
        for &j in control {
            let (id, x) = &b.points[j];
            let _ = writeln!(c, "{id},control,{},{},{},0.01,0.01,0.01", x.x, x.y, x.z);
        }
        std::fs::write(dir.join("control.csv"), c).expect("write");
        ("control = \"control.csv\"\n", "")
    };
    let files = [
        ("exposures.csv", ex),
        ("measurements.csv", m),
        (
            "cam.toml",
            format!(
                "[camera]\nid = \"cam\"\nwidth_px = 1536\nheight_px = 1024\n\n[interior]\nc = {}\nxo = {}\nyo = {}\n\n[lever_arm]\nxyz_m = [0.0, 0.0, 0.0]\n\n[boresight]\nomega_phi_kappa_deg = [-90.0, 0.0, 180.0]\n",
                v[0], v[1], v[2]
            ),
        ),
        (
            "project.toml",
            format!(
                "[project]\nname = \"building\"\nframe = \"local\"\n\n[inputs]\nexposures = \"exposures.csv\"\nmeasurements = \"measurements.csv\"\n{control_input}cameras = [\"cam.toml\"]\n\n[observations]\nimage.sigma_px = {sigma_px}\n\n{datum}"
            ),
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(name), text).expect("write");
    }
    marks
}

/// Helmert fit of `ours` onto `truth` (same ids): the similarity's scale, and the max and RMS of the
/// residuals [m].
pub fn helmert(
    ours: &HashMap<String, Vector3<f64>>,
    truth: &HashMap<String, Vector3<f64>>,
) -> (similarity::Similarity, f64, f64) {
    let ids: Vec<&String> = ours.keys().filter(|id| truth.contains_key(*id)).collect();
    let x: Vec<Vector3<f64>> = ids.iter().map(|id| ours[*id]).collect();
    let y: Vec<Vector3<f64>> = ids.iter().map(|id| truth[*id]).collect();
    let s = similarity::fit(&x, &y, true).expect("a similarity");
    let r: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(a, b)| (s.apply(a) - b).norm())
        .collect();
    let max = r.iter().copied().fold(0.0, f64::max);
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt();
    (s, max, rms)
}
