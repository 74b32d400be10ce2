//! The 60-photo building of `tests/bundle/cold_building.rs` (tie points only, no control, no exterior
//! orientation) oriented from nothing and adjusted with `[datum] kind = "inner"`: the adjusted points
//! and perspective centres match the truth up to a similarity (Helmert fit): rms within 2 cm, the
//! points at least 4 photos see within 15 cm, the centres within 3 cm, σ0 within 5 % of 1.

use crate::support;

use std::collections::HashMap;
use std::time::Instant;

use crate::support::building::{building, helmert, write_project};
use nalgebra::Vector3;
use packmap::bundle::adjust;
use packmap::project::load;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn a_building_from_nothing_adjusts_with_inner_constraints_to_the_truth() {
    let b = building(60, 60, 600);
    let tmp = support::external::temp_dir("cold-building-inner");
    let dir = tmp.path();
    write_project(dir, &b, 0.5, 1);
    let t0 = Instant::now();
    let loaded = load::load(&dir.join("project.toml")).expect("loads");
    let t_init = t0.elapsed();
    assert!(
        loaded.removals.iter().all(|r| r.what.starts_with("point ")),
        "a photo was dropped"
    );
    let truth_points: HashMap<String, Vector3<f64>> = b.points.iter().cloned().collect();
    let truth_centres: HashMap<String, Vector3<f64>> =
        b.photos.iter().map(|(id, c, _)| (id.clone(), *c)).collect();
    // The adjustment with inner constraints: to the truth within 2 cm after the fit.
    eprintln!("initial values in {t_init:.2?}");
    let mut net = loaded.net.clone();
    // No wrong marks here: one adjustment, without data snooping (the dense inner-constraints path
    // takes ~15 s per adjustment of these 2160 unknowns).
    let mut options = loaded.options.clone();
    options.snooping = false;
    let t1 = Instant::now();
    let adj = adjust::adjust(&mut net, &options).expect("adjusts");
    let t_adj = t1.elapsed();
    assert!(adj.solution.termination.is_converged());
    let adjusted: HashMap<String, Vector3<f64>> = net
        .points
        .iter()
        .filter(|p| p.active)
        .map(|p| (p.id.clone(), p.position))
        .collect();
    let (s, _, rms) = helmert(&adjusted, &truth_points);
    // The largest error over the points at least 4 photos see (a 2-ray point's precision is itself
    // decimetres at 15 m and a few degrees).
    let rays = |id: &str| {
        let j = net.points.iter().position(|p| p.id == id).expect("point");
        net.image
            .iter()
            .filter(|o| o.point == j && o.active)
            .count()
    };
    let max = adjusted
        .iter()
        .filter(|(id, _)| rays(id) >= 4)
        .map(|(id, x)| (s.apply(x) - truth_points[id]).norm())
        .fold(0.0, f64::max);
    let centres: HashMap<String, Vector3<f64>> = net
        .photos
        .iter()
        .map(|p| (p.id.clone(), p.position))
        .collect();
    let worst_centre = centres
        .iter()
        .map(|(id, c)| (s.apply(c) - truth_centres[id]).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "adjusted (sigma0 {:.4}, {} rejections) vs truth after a Helmert fit: max {max:.4} m (points of >= 4 rays), rms {rms:.4} m, worst centre {worst_centre:.4} m; adjustment {t_adj:.2?}",
        adj.solution.sigma0,
        adj.rejections.len()
    );
    // 0.5 px at 15–25 m is 4–7 mm per ray: rms 1.2 cm measured, the tail of ~600 points (grazing rays
    // at the building's corners) 8 cm; σ0 at 1 says the minimum is the noise's, not the start's.
    assert!(
        (0.95..1.05).contains(&adj.solution.sigma0),
        "sigma0 {}",
        adj.solution.sigma0
    );
    assert!(max < 0.15 && rms < 0.02, "max {max} m, rms {rms} m");
    assert!(worst_centre < 0.03, "{worst_centre} m");
}
