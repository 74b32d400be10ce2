//! The report's two quality plots of bundle.md §8: the histogram of standardised residuals (Baarda's
//! w, §7.3) against the standard normal density, and the radial-distortion profile of each camera as the
//! thesis' fig. 6.1 (δr = r(k1r² + k2r⁴ + k3r⁶) from the principal point to the image corner).

use super::ReportData;
use super::svg::Plot;
use crate::bundle::camera::{K1, K2, K3};

/// Histogram bins of width 0.5 on [−4, 4]; values beyond go into the outer bins (and are counted in the
/// caption).
const BIN: f64 = 0.5;
const LIMIT: f64 = 4.0;

/// Bin counts over [−LIMIT, LIMIT], the outer bins holding everything beyond.
pub(crate) fn histogram(w: &[f64]) -> Vec<usize> {
    let n = (2.0 * LIMIT / BIN) as usize;
    let mut bins = vec![0usize; n];
    for &x in w.iter().filter(|x| x.is_finite()) {
        let k = ((x + LIMIT) / BIN).floor().clamp(0.0, (n - 1) as f64) as usize;
        bins[k] += 1;
    }
    bins
}

/// Standardised residuals with the N(0, 1) density scaled to the count (§7.3: w ~ N(0, 1) when the
/// model and the weights are right).
pub(crate) fn w_histogram(d: &ReportData) -> Option<String> {
    if d.standardised.is_empty() {
        return None;
    }
    let bins = histogram(&d.standardised);
    let n = d.standardised.len() as f64;
    let density = |x: f64| n * BIN * (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let top = bins.iter().copied().max().unwrap_or(0) as f64;
    let top = top.max(density(0.0)) * 1.1;
    let mut p = Plot::new(
        super::svg::PLOT_W,
        300.0,
        (-LIMIT, LIMIT),
        (0.0, top),
        false,
    );
    for (k, &count) in bins.iter().enumerate() {
        let x0 = -LIMIT + k as f64 * BIN;
        p.rect(
            x0 + 0.03,
            0.0,
            x0 + BIN - 0.03,
            count as f64,
            "fill:#1f77b4",
            &format!("{count} components with w in [{x0:.1}, {:.1})", x0 + BIN),
        );
    }
    let curve: Vec<(f64, f64)> = (0..=160)
        .map(|i| {
            let x = -LIMIT + i as f64 * 2.0 * LIMIT / 160.0;
            (x, density(x))
        })
        .collect();
    p.polyline(&curve, "stroke:#d62728;stroke-width:1.5;fill:none");
    for x in [-3.29, 3.29] {
        p.line(x, 0.0, x, top, "stroke:#555;stroke-dasharray:4 3");
    }
    Some(p.finish(
        "standardised residual w",
        "components",
        "histogram of standardised residuals",
    ))
}

/// One curve per camera, from the principal point to the farthest image corner.
pub(crate) fn distortion_plot(d: &ReportData) -> Option<String> {
    let curves: Vec<(&str, Vec<(f64, f64)>)> = d
        .cameras
        .iter()
        .filter(|c| [K1, K2, K3].iter().any(|&k| c.interior.values[k] != 0.0))
        .map(|c| {
            let pts = (0..=100)
                .map(|i| {
                    let r = c.r_max_px * i as f64 / 100.0;
                    (r, c.interior.radial_distortion(r))
                })
                .collect();
            (c.id.as_str(), pts)
        })
        .collect();
    if curves.is_empty() {
        return None;
    }
    let r_max = d.cameras.iter().map(|c| c.r_max_px).fold(1.0f64, f64::max);
    let (lo, hi) = curves
        .iter()
        .flat_map(|(_, pts)| pts.iter().map(|p| p.1))
        .fold((0.0f64, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let pad = (hi - lo).max(1e-3) * 0.1;
    let mut p = Plot::new(
        super::svg::PLOT_W,
        300.0,
        (0.0, r_max),
        (lo - pad, hi + pad),
        false,
    );
    p.line(0.0, 0.0, r_max, 0.0, "stroke:#000");
    let colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"];
    for (i, (id, pts)) in curves.iter().enumerate() {
        let colour = colours[i % colours.len()];
        p.polyline(pts, &format!("stroke:{colour};stroke-width:2;fill:none"));
        if let Some(&(r, dr)) = pts.last() {
            p.text(
                r,
                dr,
                -60.0,
                -6.0,
                id,
                &format!("font-size:12px;fill:{colour}"),
            );
        }
    }
    Some(p.finish(
        "radial distance from the principal point [px]",
        "radial distortion δr [px]",
        "radial distortion profile",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_every_value_including_the_tails() {
        let bins = histogram(&[-10.0, -4.0, -0.1, 0.0, 0.2, 3.99, 4.0, 12.0, f64::NAN]);
        assert_eq!(bins.len(), 16);
        assert_eq!(bins.iter().sum::<usize>(), 8, "NaN is not a residual");
        assert_eq!(bins[0], 2, "−10 and −4 in the first bin");
        assert_eq!(bins[7], 1, "−0.1");
        assert_eq!(bins[8], 2, "0 and 0.2");
        assert_eq!(bins[15], 3, "3.99, 4 and 12 in the last bin");
    }

    #[test]
    fn distortion_of_the_dc260_at_its_corner() {
        // Table 6.1: k1 = 3.74e-8, k2 = −2.53e-14; at r = 900 px: 900³·3.74e-8 − 900⁵·2.53e-14 = 12.3 px
        // (fig. 6.1: more than 10 px at the image edge).
        let mut io = crate::bundle::camera::Interior::ideal(1702.4, 765.2, 509.8);
        io.values[K1] = 3.74e-8;
        io.values[K2] = -2.53e-14;
        let dr = io.radial_distortion(900.0);
        assert!((dr - (27.2646 - 14.9395)).abs() < 1e-3, "{dr}");
    }
}
