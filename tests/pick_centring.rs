//! Automatic target centring on rendered targets (issue 9): the moment-preserving edges (Tabatabai &
//! Mitchell 1984) and the ellipse fit (Cosandier & Chapman 1992) must find the known centres of blurred,
//! noisy, unevenly exposed targets of 20–60 px diameter to a mean error ≤ 0.05 px and a maximum
//! ≤ 0.2 px, and refuse clearly what they cannot centre.

use packmap::imaging::centring::ellipse::Ellipse;
use packmap::imaging::centring::{Options, Refusal, centre};
use packmap::sim::render::{Degradation, target_image};
use packmap::sim::rng::Rng;

#[test]
fn centres_rendered_targets_to_sub_pixel_accuracy() {
    let mut rng = Rng::new(9, 1);
    let mut errors = Vec::new();
    let mut worst_sigma_ratio: f64 = 0.0;
    for (k, diameter) in [20.0, 25.0, 30.0, 40.0, 50.0, 60.0].into_iter().enumerate() {
        for trial in 0..8 {
            let size = (diameter * 3.0) as usize + 40;
            let half = size as f64 / 2.0;
            // Sub-pixel positions, some obliquity (a seen-at-an-angle target) and any direction.
            let target = Ellipse {
                cx: half + rng.uniform() * 2.0 - 1.0,
                cy: half + rng.uniform() * 2.0 - 1.0,
                a: diameter / 2.0,
                b: diameter / 2.0 * (0.75 + 0.25 * rng.uniform()),
                theta: rng.uniform() * std::f64::consts::PI,
            };
            let degradation = Degradation {
                blur_px: 0.6 + 0.8 * rng.uniform(),
                noise: 0.02,
                seed: (k * 100 + trial) as u64,
                ..Degradation::default()
            };
            let img = target_image(size, size, target, &degradation);
            // A click a few pixels off the centre, as a user makes it.
            let (u, v) = (target.cx + 3.0, target.cy - 2.0);
            let c = centre(&img, u, v, &Options::default())
                .unwrap_or_else(|e| panic!("diameter {diameter}, trial {trial}: refused: {e}"));
            let err = (c.x - target.cx).hypot(c.y - target.cy);
            errors.push(err);
            let sigma = c.sigma_x.hypot(c.sigma_y);
            worst_sigma_ratio = worst_sigma_ratio.max(err / sigma.max(1e-9));
            assert!(sigma > 0.0 && sigma < 0.2, "σ {sigma}");
        }
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().cloned().fold(0.0, f64::max);
    println!(
        "centring on {} targets: mean error {mean:.4} px, max {max:.4} px, max error/σ {worst_sigma_ratio:.2}",
        errors.len()
    );
    assert!(mean <= 0.05, "mean error {mean} px");
    assert!(max <= 0.2, "max error {max} px");
}

#[test]
fn refuses_a_target_cut_by_the_image_edge() {
    let target = Ellipse {
        cx: 6.0,
        cy: 60.0,
        a: 15.0,
        b: 15.0,
        theta: 0.0,
    };
    let img = target_image(120, 120, target, &Degradation::default());
    let err = centre(&img, 8.0, 60.0, &Options::default()).expect_err("a cut target is refused");
    assert_eq!(err, Refusal::CutByImageEdge);
    assert!(err.to_string().contains("cut by the image edge"));
}

#[test]
fn refuses_a_square_and_an_empty_window() {
    // A bright square is no ellipse: the fit's σ0 gives it away.
    let mut img = target_image(
        120,
        120,
        Ellipse {
            cx: 300.0,
            cy: 300.0,
            a: 5.0,
            b: 5.0,
            theta: 0.0,
        },
        &Degradation {
            noise: 0.0,
            ..Degradation::default()
        },
    );
    for j in 45..75 {
        for i in 45..75 {
            img.data[j * 120 + i] = 0.95;
        }
    }
    for j in 35..85 {
        for i in 35..85 {
            if !(45..75).contains(&j) || !(45..75).contains(&i) {
                img.data[j * 120 + i] = 0.05;
            }
        }
    }
    let err = centre(&img, 60.0, 60.0, &Options::default()).expect_err("a square is refused");
    assert!(
        matches!(err, Refusal::PoorFit(..) | Refusal::TooFewEdges { .. }),
        "{err:?}"
    );
    // Clicking outside the image is refused, not clamped.
    let err = centre(&img, -3.0, 60.0, &Options::default()).expect_err("outside");
    assert!(matches!(err, Refusal::OutsideImage { .. }), "{err:?}");
}
