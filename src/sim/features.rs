//! Untargeted natural features: points of the scene that no one signalised, tracked from
//! photo to photo as COLMAP's feature matching would track them, with image noise. They are written as
//! a COLMAP sparse model (`colmap/`) so that `packmap import colmap` brings them in as tie points,
//! exactly as it would bring in a real COLMAP reconstruction.
//!
//! Only the tracks of that model carry information: its camera is a `PINHOLE` with the scenario's c,
//! x_o, y_o, its poses are the identity and its points the truth in the site's ENU frame, none of
//! which the import reads. Each point's ERROR is the scenario's σ·√(π/2), the mean length of a 2-D
//! error of σ per axis, so the import recovers σ. Optional blunders (gross errors in x) stand for the
//! mismatches a real matcher leaves, for data snooping to find.

use nalgebra::Vector3;

use super::camera;
use super::rng::{self, Rng};
use super::survey::Survey;
use crate::project::colmap::model::{Camera, Image, Model, Point2D, Point3D, TrackElement};

/// The features' COLMAP model, or `None` when the scenario has no `[features]`.
pub(crate) fn model(v: &Survey) -> Option<Model> {
    let f = v.scenario.features.as_ref()?;
    let s = &v.scenario;
    let cam = &s.camera.interior;
    let (width, height) = (f64::from(s.camera.width_px), f64::from(s.camera.height_px));
    let border = s.image.border_px;
    // A stream of its own: the other draws, and so every other file, stay as they were.
    let mut rng = Rng::new(s.scenario.seed, rng::STREAM_FEATURES);
    let mut images: Vec<Image> = v
        .exposures
        .iter()
        .enumerate()
        .map(|(i, e)| Image {
            id: i as u32 + 1,
            qvec: [1.0, 0.0, 0.0, 0.0],
            tvec: [0.0; 3],
            camera: 1,
            name: e.photo.clone(),
            points: Vec::new(),
        })
        .collect();
    let mut points = Vec::new();
    for k in 0..f.count {
        let enu = Vector3::from_fn(|a, _| {
            f.enu_min_m[a] + rng.uniform() * (f.enu_max_m[a] - f.enu_min_m[a])
        });
        let ecef = v.frame.to_ecef(&enu);
        let mut seen = Vec::new();
        for (i, e) in v.exposures.iter().enumerate() {
            let Some((u, w)) = camera::project(
                cam,
                &e.pose.r_ecef_camera,
                &e.pose.antenna_ecef,
                &v.lever_arm,
                &ecef,
            ) else {
                continue;
            };
            if u >= border && w >= border && u <= width - border && w <= height - border {
                seen.push((i, u + rng.gauss(f.sigma_px), w + rng.gauss(f.sigma_px)));
            }
        }
        if seen.len() < 2 {
            continue;
        }
        if points.len() < f.blunders {
            seen[0].1 += f.blunder_px;
        }
        let id = k as u64 + 1;
        let mut track = Vec::new();
        for (i, x, y) in seen {
            track.push(TrackElement {
                image: images[i].id,
                point2d: images[i].points.len() as u32,
            });
            images[i].points.push(Point2D {
                x,
                y,
                point3d: Some(id),
            });
        }
        points.push(Point3D {
            id,
            xyz: [enu.x, enu.y, enu.z],
            rgb: [128, 128, 128],
            error: f.sigma_px * (std::f64::consts::PI / 2.0).sqrt(),
            track,
        });
    }
    Some(Model {
        cameras: vec![Camera {
            id: 1,
            model: "PINHOLE",
            width: u64::from(s.camera.width_px),
            height: u64::from(s.camera.height_px),
            params: vec![cam.c, cam.c, cam.xo, cam.yo],
        }],
        images,
        points,
    })
}

#[cfg(test)]
mod tests {
    use crate::sim::scenario::{DEMO_TOML, Scenario};
    use crate::sim::survey::Survey;

    fn with(features: &str) -> String {
        format!("{DEMO_TOML}\n[features]\n{features}\n")
    }

    #[test]
    fn out_of_domain_features_are_refused_with_the_key() {
        let cases = [
            (
                "count = 0\nenu_min_m = [0.0, 0.0, 0.0]\nenu_max_m = [1.0, 1.0, 1.0]\nsigma_px = 0.5",
                "features.count",
            ),
            (
                "count = 5\nenu_min_m = [0.0, 0.0, 0.0]\nenu_max_m = [1.0, -1.0, 1.0]\nsigma_px = 0.5",
                "features.enu_max_m[1]",
            ),
            (
                "count = 5\nenu_min_m = [0.0, 0.0, 0.0]\nenu_max_m = [1.0, 1.0, 1.0]\nsigma_px = 0.0",
                "features.sigma_px",
            ),
        ];
        for (text, key) in cases {
            let e = Scenario::parse(&with(text), "s.toml")
                .unwrap_err()
                .to_string();
            assert!(e.contains("s.toml") && e.contains(key), "{e}");
        }
    }

    #[test]
    fn features_seen_twice_are_tracked_and_nothing_else_changes() {
        let plain = Survey::generate(&Scenario::demo().unwrap()).unwrap();
        assert!(super::model(&plain).is_none());
        let s = Scenario::parse(
            &with("count = 50\nenu_min_m = [-18.0, 39.0, 0.0]\nenu_max_m = [18.0, 46.0, 12.0]\nsigma_px = 0.5"),
            "s.toml",
        )
        .unwrap();
        let v = Survey::generate(&s).unwrap();
        let m = super::model(&v).expect("a model");
        assert_eq!(m.images.len(), 12);
        assert!(!m.points.is_empty() && m.points.len() <= 50);
        assert!(m.points.iter().all(|p| p.track.len() >= 2));
        m.check("features").expect("a consistent model");
        // Blunders: exactly the first observation of the first tracked points, by exactly the offset.
        let b = Scenario::parse(
            &with("count = 50\nenu_min_m = [-18.0, 39.0, 0.0]\nenu_max_m = [18.0, 46.0, 12.0]\nsigma_px = 0.5\nblunders = 3\nblunder_px = 8.0"),
            "s.toml",
        )
        .unwrap();
        let mb = super::model(&Survey::generate(&b).unwrap()).unwrap();
        let mut moved = Vec::new();
        for (i, im) in m.images.iter().enumerate() {
            for (k, p) in im.points.iter().enumerate() {
                let q = mb.images[i].points[k];
                assert_eq!((p.y, p.point3d), (q.y, q.point3d));
                if q.x != p.x {
                    assert!((q.x - p.x - 8.0).abs() < 1e-9);
                    moved.push((p.point3d, im.id));
                }
            }
        }
        let first = |j: usize| (Some(m.points[j].id), m.points[j].track[0].image);
        assert_eq!(moved.len(), 3);
        for j in 0..3 {
            assert!(moved.contains(&first(j)), "{moved:?}");
        }
        // The targets' measurements are those of the scenario without features, to the bit.
        let bits =
            |v: &Survey| -> Vec<u64> { v.measurements.iter().map(|m| m.u_px.to_bits()).collect() };
        assert_eq!(bits(&v), bits(&plain));
    }
}
