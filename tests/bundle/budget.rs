//! The error budget of pre-analysis (`bundle::budget`, bundle.md §7.2): each observation's share
//! `Q AᵀPA Q` of the points' covariance. The shares add up to the adjustment's own cofactors, the joint
//! cofactor's diagonal blocks are those cofactors, and a free network has no budget.

use crate::support;

use packmap::bundle::budget::{BudgetError, variance_budget};
use packmap::bundle::observations::Kind;
use packmap::bundle::{Options, adjust};

#[test]
fn the_shares_add_up_to_the_adjustments_cofactors() {
    let cfg = support::bundle_sim::Config {
        points: 20,
        ..Default::default()
    };
    let mut truth = support::bundle_sim::truth(5, &cfg);
    let mut net = support::bundle_sim::observe(&mut truth, 9, &cfg);
    let options = Options {
        scale_covariance: false,
        snooping: false,
        ..Default::default()
    };
    let adj = adjust(&mut net, &options).expect("adjust");
    let cofactors = adj.solution.point_cofactors();
    let points: Vec<usize> = cofactors.iter().map(|(j, _)| *j).collect();
    assert_eq!(points.len(), 20);
    let budget = variance_budget(&net, &adj.solution, &points).expect("budget");
    assert_eq!(budget.joint.shape(), (60, 60));
    let (mut image, mut gps, mut attitude) = (0.0, 0.0, 0.0);
    for (i, (_, q)) in cofactors.iter().enumerate() {
        let block = budget.joint.fixed_view::<3, 3>(3 * i, 3 * i).into_owned();
        assert!(
            (block - q).norm() <= 1e-9 * q.norm(),
            "point {i}: {block} vs {q}"
        );
        let mut sum = nalgebra::Matrix3::zeros();
        for share in &budget.shares {
            sum += share.points[i];
            let trace = share.points[i].trace();
            match share.kind {
                Kind::Image(_) => image += trace,
                Kind::Gps(_) => gps += trace,
                Kind::Attitude(_) if share.component.is_some() => attitude += trace,
                _ => {}
            }
        }
        assert!(
            (sum - q).norm() <= 1e-9 * q.norm(),
            "point {i}: Σ shares {sum} vs {q}"
        );
    }
    // Each source contributes; none is negative (correlation terms aside).
    assert!(
        image > 0.0 && gps > 0.0 && attitude > 0.0,
        "{image} {gps} {attitude}"
    );
}

#[test]
fn a_free_network_has_no_budget() {
    let cfg = support::bundle_sim::Config::free_network();
    let mut truth = support::bundle_sim::truth(5, &cfg);
    let mut net = support::bundle_sim::observe(&mut truth, 9, &cfg);
    let options = Options {
        datum: packmap::bundle::adjust::Datum::Inner(packmap::bundle::datum::InnerRows::Points),
        scale_covariance: false,
        snooping: false,
        ..Default::default()
    };
    let adj = adjust(&mut net, &options).expect("adjust");
    let points: Vec<usize> = adj
        .solution
        .point_cofactors()
        .iter()
        .map(|(j, _)| *j)
        .collect();
    let err = variance_budget(&net, &adj.solution, &points).expect_err("free");
    assert!(matches!(err, BudgetError::FreeNetwork(_)), "{err}");
}
