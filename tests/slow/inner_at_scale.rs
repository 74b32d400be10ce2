//! Inner constraints on a large free network (bundle.md §5.6): 60 photos and 26,000 tie points, no
//! control and no navigation, the size of a real close-range building network. The full normal
//! matrix would hold 78,000² values (49 GB); the inner constraints are a minimal datum in the reduced
//! camera system, projected, so the adjustment runs in the memory of that system. The result is
//! checked against the simulator's truth up to the similarity the datum leaves free.

use crate::support::bundle_sim::{Config, Rng, look_at, observe, truth};
use nalgebra::{Matrix3, Vector3};
use packmap::bundle::adjust::{self, Datum, Options};
use packmap::bundle::datum::InnerRows;
use packmap::bundle::rotation;

/// Peak resident memory of this process [MB] (Linux `VmHWM`), for the log.
fn peak_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow unoptimised: run optimised by .ci/run, cargo test --release --test slow"
)]
fn inner_constraints_on_26000_points_stay_in_the_reduced_system() {
    let cfg = Config {
        photos: 60,
        points: 26_000,
        ..Config::free_network()
    };
    // A facade 120 m long at 15 m, photographed every 2 m: each point is seen by about seven photos,
    // as in a real building network (every photo seeing every point would make the reduced system's
    // fill, not its memory, the subject).
    let mut t = truth(31, &cfg);
    let mut rng = Rng::new(11);
    for (i, ph) in t.photos.iter_mut().enumerate() {
        let x = -59.0 + 2.0 * i as f64;
        let centre = Vector3::new(x, rng.range(-0.5, 0.5), 1.7);
        let target = Vector3::new(x + rng.range(-1.0, 1.0), 15.0, 5.0);
        ph.rotation = look_at(&centre, &target);
        ph.position = centre;
    }
    for p in t.points.iter_mut() {
        p.position = Vector3::new(
            rng.range(-52.0, 52.0),
            rng.range(14.0, 16.0),
            rng.range(1.0, 9.0),
        );
    }
    let mut net = observe(&mut t, 7, &cfg);
    for (i, ph) in net.photos.iter_mut().enumerate() {
        ph.position = t.photos[i].position + rng.normal3(&Vector3::repeat(0.05));
        ph.rotation = t.photos[i].rotation * rotation::exp(&rng.normal3(&Vector3::repeat(0.002)));
    }
    for (j, p) in net.points.iter_mut().enumerate() {
        p.position = t.points[j].position + rng.normal3(&Vector3::repeat(0.05));
        p.active = true;
    }
    let opt = Options {
        datum: Datum::Inner(InnerRows::Points),
        snooping: false,
        ..Options::default()
    };
    let sol = adjust::solve(&mut net, &opt, |_, _| {}).expect("adjusts");
    let unknowns = 3 * sol.layout.unknown_points.len() + sol.layout.n2;
    eprintln!(
        "inner constraints: {} points, {} photos, {unknowns} unknowns, {} iterations, σ0 {:.4}, peak {:.0} MB",
        sol.layout.unknown_points.len(),
        net.photos.len(),
        sol.iterations.len(),
        sol.sigma0,
        peak_mb().unwrap_or(f64::NAN)
    );
    assert!(unknowns > 78_000, "{unknowns} unknowns");
    assert!(sol.termination.is_converged());
    assert_eq!(sol.defect, 7);
    assert!(sol.global_test.passed, "{:?}", sol.global_test);
    // Hᵀx = 0 for the point corrections relative to the truth means the centroid and the mean
    // rotation of the adjusted points match the approximations'; compare with the truth after a
    // similarity (Umeyama 1991) instead: shape to within the points' σ.
    let adjusted: Vec<Vector3<f64>> = sol
        .layout
        .unknown_points
        .iter()
        .map(|&j| net.points[j].position)
        .collect();
    let truth_points: Vec<Vector3<f64>> = sol
        .layout
        .unknown_points
        .iter()
        .map(|&j| t.points[j].position)
        .collect();
    let n = adjusted.len() as f64;
    let ca = adjusted.iter().sum::<Vector3<f64>>() / n;
    let ct = truth_points.iter().sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    let mut var_a = 0.0;
    for (a, b) in adjusted.iter().zip(&truth_points) {
        cov += (b - ct) * (a - ca).transpose();
        var_a += (a - ca).norm_squared();
    }
    let svd = cov.svd(true, true);
    let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v"));
    let mut s = Matrix3::identity();
    if (u * vt).determinant() < 0.0 {
        s[(2, 2)] = -1.0;
    }
    let r = u * s * vt;
    let scale = (svd.singular_values.component_mul(&s.diagonal())).sum() / var_a;
    let mut nees = 0.0;
    for (k, (a, b)) in adjusted.iter().zip(&truth_points).enumerate() {
        let e = scale * r * (a - ca) + ct - b;
        let q = sol.cofactors.q11[k] * sol.sigma0 * sol.sigma0 * scale * scale;
        nees += e.dot(&(q.try_inverse().expect("regular") * e));
    }
    // Per point the normalised error is about χ²(3); its mean over 26,000 points is near 3 (the
    // similarity fit takes 7 of 78,000 degrees of freedom).
    let mean = nees / n;
    assert!(
        (2.7..3.3).contains(&mean),
        "mean NEES {mean:.3}, expected about 3"
    );
}
