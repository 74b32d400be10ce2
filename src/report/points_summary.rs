//! report.txt's points of a large network: above [`FULL_LISTING_MAX_POINTS`] points the
//! report gives the counts, the distributions (quantiles) of σ, rays, intersection angle and image
//! RMS, and the worst points by σ and by image residual, and says that every point is in points.csv.
//! A 26,321-point network's full listing made report.txt 5.4 MB that nobody reads line by line.

use std::fmt::Write as _;

use super::precision::LengthFormat;
use super::results::{PointResult, sd};
use crate::bundle::problem::{Network, Role};

/// Up to this many points report.txt lists every point (small networks keep their full listing).
pub(crate) const FULL_LISTING_MAX_POINTS: usize = 200;

/// How many of the worst points each ranking shows.
pub(crate) const WORST_SHOWN: usize = 10;

/// The quantiles of the distributions table.
const QUANTILES: [(f64, &str); 7] = [
    (0.0, "min"),
    (0.05, "5 %"),
    (0.25, "25 %"),
    (0.5, "median"),
    (0.75, "75 %"),
    (0.95, "95 %"),
    (1.0, "max"),
];

/// The `p` quantile of `sorted` (ascending, not empty) by the nearest rank (Hyndman & Fan 1996,
/// definition 1): the smallest value with at least a fraction `p` of the values at or below it, so
/// that every figure is a value of the data.
pub(crate) fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

/// The largest of a point's σE, σN, σU [m]: the ranking "by σ".
pub(crate) fn largest_sigma(p: &PointResult) -> f64 {
    (0..3).map(|k| sd(&p.cov_enu, k)).fold(0.0, f64::max)
}

/// The indices (into `points`) of the `count` largest `key`, largest first; ties by the points'
/// order, so the ranking is the same on every run.
pub(crate) fn worst(
    points: &[PointResult],
    key: impl Fn(&PointResult) -> f64,
    count: usize,
) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| key(&points[b]).total_cmp(&key(&points[a])).then(a.cmp(&b)));
    order.truncate(count);
    order
}

/// One row of the points table, as the full listing writes it.
pub(crate) fn point_row(r: &mut String, net: &Network, f: &LengthFormat, p: &PointResult) {
    let pt = &net.points[p.index];
    let _ = writeln!(
        r,
        "  {:10} {:8} {} {} {} {} {} {} {:5} {:6.1} {:7.3}",
        pt.id,
        pt.role.name(),
        f.cell(pt.position.x, 14),
        f.cell(pt.position.y, 14),
        f.cell(pt.position.z, 14),
        f.cell(sd(&p.cov_enu, 0), 9),
        f.cell(sd(&p.cov_enu, 1), 9),
        f.cell(sd(&p.cov_enu, 2), 9),
        p.rays,
        p.max_angle_deg,
        p.rms_px
    );
}

/// The points table's column heading.
pub(crate) fn heading() -> String {
    format!(
        "  point        role     {:>14} {:>14} {:>14} {:>9} {:>9} {:>9}  rays  angle  rms_px",
        "x", "y", "z", "se", "sn", "su"
    )
}

/// A value of a point, for a distribution or a ranking.
type Column = fn(&PointResult) -> f64;

/// The summary of a large network's points.
pub(crate) fn render(r: &mut String, net: &Network, points: &[PointResult], f: &LengthFormat) {
    let count = |role: Role| {
        points
            .iter()
            .filter(|p| net.points[p.index].role == role)
            .count()
    };
    let _ = writeln!(
        r,
        "\nPoints: {} adjusted ({} control, {} check, {} tie); more than {FULL_LISTING_MAX_POINTS}, so \
         summarised here: every point, with its coordinates and σ, is in points.csv",
        points.len(),
        count(Role::Control),
        count(Role::Check),
        count(Role::Tie)
    );
    if points.is_empty() {
        return;
    }
    let unit = f.unit();
    let columns: [(String, Column); 6] = [
        (format!("se [{unit}]"), |p| sd(&p.cov_enu, 0)),
        (format!("sn [{unit}]"), |p| sd(&p.cov_enu, 1)),
        (format!("su [{unit}]"), |p| sd(&p.cov_enu, 2)),
        ("rays".to_string(), |p| p.rays as f64),
        ("angle [°]".to_string(), |p| p.max_angle_deg),
        ("rms_px".to_string(), |p| p.rms_px),
    ];
    let _ = write!(r, "  Distributions (nearest-rank quantiles) {:>8}", "");
    for (_, name) in QUANTILES {
        let _ = write!(r, " {name:>9}");
    }
    r.push('\n');
    for (k, (name, value)) in columns.iter().enumerate() {
        let mut v: Vec<f64> = points.iter().map(value).collect();
        v.sort_by(f64::total_cmp);
        let _ = write!(r, "  {name:46}");
        for (q, _) in QUANTILES {
            let x = nearest_rank(&v, q);
            let cell = match k {
                0..=2 => f.cell(x, 9),
                3 => format!("{x:9.0}"),
                4 => format!("{x:9.1}"),
                _ => format!("{x:9.3}"),
            };
            let _ = write!(r, " {cell}");
        }
        r.push('\n');
    }
    let _ = writeln!(r, "  Rays per point:{}", rays_histogram(points));
    let rankings: [(&str, Column); 2] = [
        ("largest σ (of se, sn, su)", largest_sigma),
        ("largest image RMS", |p| p.rms_px),
    ];
    for (what, key) in rankings {
        let shown = WORST_SHOWN.min(points.len());
        let _ = writeln!(r, "\n  The {shown} points of {what} [{unit}]");
        let _ = writeln!(r, "{}", heading());
        for i in worst(points, key, shown) {
            point_row(r, net, f, &points[i]);
        }
    }
}

/// "2: 120, 3: 4000, …": how many points have each number of rays (up to 9; "≥ 10" beyond).
fn rays_histogram(points: &[PointResult]) -> String {
    let mut counts = [0usize; 11];
    for p in points {
        counts[p.rays.min(10)] += 1;
    }
    let mut s = String::new();
    for (n, &c) in counts.iter().enumerate().filter(|(_, c)| **c > 0) {
        let label = if n == 10 {
            "≥ 10".to_string()
        } else {
            n.to_string()
        };
        let _ = write!(s, " {label}: {c}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles_are_values_of_the_data() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(nearest_rank(&v, 0.0), 1.0);
        assert_eq!(nearest_rank(&v, 0.05), 1.0);
        assert_eq!(nearest_rank(&v, 0.25), 3.0);
        assert_eq!(nearest_rank(&v, 0.5), 5.0);
        assert_eq!(nearest_rank(&v, 0.95), 10.0);
        assert_eq!(nearest_rank(&v, 1.0), 10.0);
        assert_eq!(nearest_rank(&[4.0], 0.5), 4.0);
    }
}
