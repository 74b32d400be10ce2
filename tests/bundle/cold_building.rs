//! A 60-photo building with tie points only (issue 30, item 2): no control, no exterior orientation.
//! No photo has a known point, so the best pair is oriented relatively (five-point in LO-RANSAC) and
//! every other photo is resected from the points the block has intersected so far. The block is in an
//! arbitrary frame: the test compares its approximations with the truth after a Helmert (7-parameter)
//! fit. `tests/slow/cold_building.rs` adjusts the same block with inner constraints.

use crate::support;

use std::collections::HashMap;
use std::time::Instant;

use crate::support::building::{
    building, helmert, write_project, write_project_with_control, write_project_with_gps,
};
use crate::support::bundle_sim::source_of;
use nalgebra::Vector3;
use packmap::bundle::adjust;
use packmap::project::load;

#[test]
fn a_building_with_tie_points_only_orients_every_photo() {
    let b = building(60, 60, 600);
    let tmp = support::external::temp_dir("cold-building");
    let dir = tmp.path();
    let marks = write_project(dir, &b, 0.5, 1);
    let t0 = Instant::now();
    let loaded = load::load(&dir.join("project.toml")).expect("loads");
    let t_init = t0.elapsed();
    // Every photo orients; the only points dropped are those fewer than two photos see.
    let seen_once = (0..loaded.net.points.len())
        .filter(|&j| loaded.net.image.iter().filter(|o| o.point == j).count() < 2)
        .count();
    let other: Vec<_> = loaded
        .removals
        .iter()
        .filter(|r| {
            !(r.what.starts_with("point ")
                && r.reason.ends_with(" ray(s) from oriented photos (needs 2)"))
        })
        .take(5)
        .collect();
    assert!(other.is_empty(), "{other:?}");
    eprintln!(
        "{seen_once} points seen by one photo, {} dropped",
        loaded.removals.len()
    );
    assert_eq!(loaded.removals.len(), seen_once);
    let mut methods: HashMap<&str, usize> = HashMap::new();
    for (id, _, _) in &b.photos {
        let s = source_of(&loaded, &format!("photo {id}"));
        let m = if s.starts_with("relative orientation with photo") {
            "relative orientation"
        } else if s.starts_with("DLT (")
            || s.starts_with("P3P in LO-RANSAC from")
            || s.starts_with("planar homography in LO-RANSAC from")
        {
            "resection (DLT, or P3P or homography in LO-RANSAC)"
        } else {
            s
        };
        *methods.entry(m).or_default() += 1;
    }
    eprintln!("{marks} marks; methods {methods:?}; initial values in {t_init:.2?}");
    assert_eq!(methods.get("relative orientation"), Some(&2), "{methods:?}");
    assert_eq!(
        methods.get("resection (DLT, or P3P or homography in LO-RANSAC)"),
        Some(&58),
        "{methods:?}"
    );
    assert!(
        loaded
            .sources
            .iter()
            .any(|s| s.what == "network" && s.source.contains("arbitrary frame")),
        "{:?}",
        loaded
            .sources
            .iter()
            .filter(|s| s.what == "network")
            .collect::<Vec<_>>()
    );
    let truth_points: HashMap<String, Vector3<f64>> = b.points.iter().cloned().collect();
    let ours: HashMap<String, Vector3<f64>> = loaded
        .net
        .points
        .iter()
        .filter(|p| p.active)
        .map(|p| (p.id.clone(), p.position))
        .collect();
    // The approximations, up to a similarity: within 0.5 m, rms 10 cm (1 px is 9 mm at 15 m; the
    // growth around the loop drifts, which the adjustment removes).
    let (s, max, rms) = helmert(&ours, &truth_points);
    eprintln!(
        "approximations vs truth after a Helmert fit: scale {:.4}, max {max:.4} m, rms {rms:.4} m",
        s.scale
    );
    assert!(max < 0.5 && rms < 0.1, "max {max} m, rms {rms} m");
}

/// The same kind of block with 4 of its points as control (1 cm), no photo seeing 4 of them: it is
/// oriented relatively, grown, and placed on the control points it intersected (3 here: one is seen
/// by a single photo) by the similarity; its approximations are then in the control's frame, within
/// 0.5 m of the truth without any fit, and the control points keep their coordinates.
#[test]
fn a_relatively_oriented_block_is_placed_on_three_or_more_intersected_control_points() {
    let b = building(61, 40, 300);
    // Four points on different facades, far apart.
    let control: Vec<usize> = [0usize, 75, 150, 225].to_vec();
    let tmp = support::external::temp_dir("cold-building-control");
    let dir = tmp.path();
    write_project_with_control(dir, &b, 0.5, 2, &control);
    let loaded = load::load(&dir.join("project.toml")).expect("loads");
    let placed = loaded
        .sources
        .iter()
        .find(|s| s.what == "network")
        .map(|s| s.source.clone())
        .unwrap_or_default();
    eprintln!("network: {placed}");
    assert!(
        placed.contains("placed on 3 intersected control points by a 7-parameter similarity"),
        "{placed}"
    );
    assert!(loaded.removals.iter().all(|r| r.what.starts_with("point ")));
    let truth: HashMap<String, Vector3<f64>> = b.points.iter().cloned().collect();
    let worst = loaded
        .net
        .points
        .iter()
        .filter(|p| p.active)
        .map(|p| (p.position - truth[&p.id]).norm())
        .fold(0.0, f64::max);
    eprintln!("worst approximation in the control's frame: {worst:.3} m");
    assert!(worst < 0.5, "{worst} m");
    let kept: Vec<_> = control
        .iter()
        .filter_map(|&j| {
            loaded
                .net
                .points
                .iter()
                .find(|p| p.id == b.points[j].0 && p.active)
                .map(|p| (p, j))
        })
        .collect();
    // All four, the one not intersected too: once the block is in the control's frame, its
    // coordinates are an approximation like any control point's.
    assert_eq!(kept.len(), 4);
    for (p, j) in kept {
        assert_eq!(p.position, b.points[j].1, "control keeps its coordinates");
    }
}

/// Photos with a GPS position (5 cm) but no attitude, no control: the relatively oriented block is
/// placed on the photos' GPS positions by the similarity, and the adjustment (datum from the GPS)
/// converges from there to the truth: the points' median error within 1 cm, the worst within 20 cm.
#[test]
fn a_relatively_oriented_block_is_placed_on_the_gps_positions_of_its_photos() {
    let b = building(62, 40, 300);
    let tmp = support::external::temp_dir("cold-building-gps");
    let dir = tmp.path();
    write_project_with_gps(dir, &b, 0.5, 3);
    let loaded = load::load(&dir.join("project.toml")).expect("loads");
    let placed = loaded
        .sources
        .iter()
        .find(|s| s.what == "network")
        .map(|s| s.source.clone())
        .unwrap_or_default();
    eprintln!("network: {placed}");
    assert!(
        placed.contains("placed on 0 intersected control points and 40 GPS positions"),
        "{placed}"
    );
    assert!(loaded.removals.iter().all(|r| r.what.starts_with("point ")));
    let truth: HashMap<String, Vector3<f64>> = b.points.iter().cloned().collect();
    let mut net = loaded.net.clone();
    let adj = adjust::adjust(&mut net, &loaded.options).expect("adjusts");
    assert!(adj.solution.termination.is_converged());
    let mut errors: Vec<f64> = net
        .points
        .iter()
        .filter(|p| p.active)
        .map(|p| (p.position - truth[&p.id]).norm())
        .collect();
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!(
        "adjusted from the GPS-placed block: sigma0 {:.4}, median point error {median:.4} m, worst {:.3} m",
        adj.solution.sigma0,
        errors[errors.len() - 1]
    );
    assert!(median < 0.01, "{median} m");
    assert!(errors[errors.len() - 1] < 0.2, "{errors:?}");
}
