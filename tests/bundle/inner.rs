//! Inner constraints = pseudo-inverse on a free network (bundle.md §10.4, §5.6, §7.2).

use crate::support::bundle_sim::{Config, Rng, observe, truth};
use nalgebra::{DMatrix, DVector, Vector3};
use packmap::bundle::adjust::{self, Datum, Options};
use packmap::bundle::datum::{self, InnerRows};
use packmap::bundle::params::Layout;
use packmap::bundle::rotation;
use packmap::bundle::solver::normals;

/// A free network: image observations only, approximations near the truth.
fn free_network(seed: u64) -> packmap::bundle::problem::Network {
    let cfg = Config::free_network();
    let mut t = truth(21, &cfg);
    let mut net = observe(&mut t, seed, &cfg);
    let mut rng = Rng::new(seed + 99);
    for (i, ph) in net.photos.iter_mut().enumerate() {
        ph.position = t.photos[i].position + rng.normal3(&Vector3::repeat(0.05));
        ph.rotation = t.photos[i].rotation * rotation::exp(&rng.normal3(&Vector3::repeat(0.002)));
    }
    for (j, p) in net.points.iter_mut().enumerate() {
        p.position = t.points[j].position + rng.normal3(&Vector3::repeat(0.05));
        p.active = true;
    }
    net
}

fn pseudo_inverse(n: &DMatrix<f64>, defect: usize) -> DMatrix<f64> {
    let e = n.clone().symmetric_eigen();
    let mut order: Vec<usize> = (0..n.nrows()).collect();
    order.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
    let mut p = DMatrix::zeros(n.nrows(), n.ncols());
    for &k in &order[defect..] {
        let v = e.eigenvectors.column(k);
        p += v * v.transpose() / e.eigenvalues[k];
    }
    p
}

#[test]
fn similarity_basis_spans_the_null_space() {
    let net = free_network(1);
    let layout = Layout::new(&net);
    let rows = adjust::linearise_all(&net, &layout);
    let n = normals::assemble(&rows, layout.unknown_points.len(), layout.n2)
        .dense()
        .0;
    let g = datum::similarity_basis(&net, &layout);
    let ng = &n * &g;
    for c in 0..7 {
        let rel = ng.column(c).norm() / (n.norm() * g.column(c).norm());
        assert!(rel < 1e-12, "column {c}: ‖NG‖ relative {rel:e}");
    }
}

#[test]
fn inner_constraints_equal_the_pseudo_inverse() {
    let net = free_network(2);
    let layout = Layout::new(&net);
    let rows = adjust::linearise_all(&net, &layout);
    let nm = normals::assemble(&rows, layout.unknown_points.len(), layout.n2);
    let (n, u) = nm.dense();
    let u = DVector::from_vec(u);
    // H = G: δ from (3.48) equals −N⁺u and Q equals N⁺ (§10.4).
    let ic = datum::inner_constraints(&net, &layout, &n, InnerRows::All)
        .expect("a free network has a defect");
    assert_eq!(ic.g.ncols(), 7, "strength {:?}", ic.strength);
    let step = nm.solve_inner(0.0, &ic.h, &ic.g).expect("solves");
    let delta = DVector::from_iterator(
        n.nrows(),
        step.dp
            .iter()
            .flat_map(|d| [d.x, d.y, d.z])
            .chain(step.d2.iter().copied()),
    );
    let npinv = pseudo_inverse(&n, 7);
    let reference = -(&npinv * &u);
    let rel = (&delta - &reference).norm() / reference.norm();
    assert!(rel < 1e-9, "δ differs from −N⁺u by {rel:e} (relative)");
    let (_, q) = nm.cofactors_inner(&ic.h, &ic.g).expect("cofactors");
    let rel_q = (&q - &npinv).norm() / npinv.norm();
    assert!(rel_q < 1e-9, "Q differs from N⁺ by {rel_q:e} (relative)");

    // H on the point rows: Hᵀδ = 0, same Nδ = −u, and minimum trace over the points.
    let ip = datum::inner_constraints(&net, &layout, &n, InnerRows::Points).expect("defect");
    let sp = nm.solve_inner(0.0, &ip.h, &ip.g).expect("solves");
    let dp = DVector::from_iterator(
        n.nrows(),
        sp.dp
            .iter()
            .flat_map(|d| [d.x, d.y, d.z])
            .chain(sp.d2.iter().copied()),
    );
    let htd = ip.h.transpose() * &dp;
    assert!(htd.norm() < 1e-9 * ip.h.norm() * dp.norm(), "Hᵀδ = {htd:?}");
    let resid = (&n * &dp + &u).norm() / u.norm();
    assert!(resid < 1e-8, "Nδ + u relative {resid:e}");
    let (_, qp) = nm.cofactors_inner(&ip.h, &ip.g).expect("cofactors");
    let np3 = 3 * layout.unknown_points.len();
    let trace = |m: &DMatrix<f64>| (0..np3).map(|k| m[(k, k)]).sum::<f64>();
    assert!(
        trace(&qp) <= trace(&npinv) * (1.0 + 1e-9),
        "points trace {} > pseudo-inverse {}",
        trace(&qp),
        trace(&npinv)
    );
    // A minimal-constraint gauge (another generalised inverse) has a larger point trace.
    let mut fixed = n.clone();
    let first_photo = np3;
    for k in first_photo..first_photo + 6 {
        fixed[(k, k)] += 1e12;
    }
    let far = layout.photo_position[net.photos.len() - 1].expect("photo") + np3;
    fixed[(far, far)] += 1e12;
    let qm = fixed.try_inverse().expect("minimal constraints");
    assert!(
        trace(&qp) <= trace(&qm),
        "inner trace {} > minimal-constraint trace {}",
        trace(&qp),
        trace(&qm)
    );
}

#[test]
fn free_network_adjusts_with_inner_constraints() {
    let mut net = free_network(3);
    let opt = Options {
        datum: Datum::Inner(InnerRows::Points),
        snooping: false,
        ..Options::default()
    };
    let sol = adjust::solve(&mut net, &opt, |_, _| {}).expect("adjusts");
    assert_eq!(sol.termination, adjust::Termination::Converged);
    assert_eq!(sol.defect, 7);
    // r = n − u + d, and σ0 consistent with the 1 px noise.
    assert_eq!(
        sol.redundancy,
        sol.observations as i64 - sol.unknowns as i64 + 7
    );
    assert!(sol.global_test.passed, "{:?}", sol.global_test);
    // Redundancy numbers add up to r (§7.3).
    let sum: f64 = sol
        .rows
        .iter()
        .map(|q| (0..q.m).map(|a| q.redundancy[a]).sum::<f64>())
        .sum();
    assert!(
        (sum - sol.redundancy as f64).abs() < 1e-6 * sol.redundancy as f64,
        "Σr_i = {sum}, r = {}",
        sol.redundancy
    );
}
