//! A comparison of several camera calibrations in the form of the thesis' Table 6.1 (focal length,
//! principal point, distortion, each with σ), with the mean and the sample σ over the calibrations — the
//! values bundle.md §2.3 puts in a camera file's `[interior]` and `[interior.sigma]` priors — and how far
//! apart the calibrations' distortion corrections are at the image corners (the thesis: < 2 px, about
//! 2 cm at 30 m, §6.1.1).

use super::error::{CalibrateError, Result};
use crate::bundle::camera::{IO_NAMES, Interior};

/// One calibration: a name (its file or session) and the interior orientation with σ.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub name: String,
    pub values: [f64; 10],
    pub sigma: [Option<f64>; 10],
}

/// One parameter across calibrations.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterRow {
    pub index: usize,
    pub values: Vec<(f64, Option<f64>)>,
    pub mean: f64,
    /// Sample σ (n − 1) over the calibrations; `None` for a single calibration.
    pub spread: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub(crate) names: Vec<String>,
    pub rows: Vec<ParameterRow>,
    /// Largest |δ_a − δ_b| over the four image corners and all pairs of calibrations, px.
    pub corner_difference_px: f64,
    /// |δ| at the corner farthest from the principal point, per calibration, px.
    pub corner_distortion_px: Vec<f64>,
}

/// Compare calibrations of one camera of `width_px` × `height_px`. A parameter is listed when any
/// calibration estimated it (has a σ) or gives it a non-zero value.
pub fn compare(cals: &[Calibration], width_px: f64, height_px: f64) -> Result<Comparison> {
    if cals.is_empty() {
        return Err(CalibrateError::Data(
            "camera comparison: no calibration given".into(),
        ));
    }
    let n = cals.len() as f64;
    let rows = (0..10)
        .filter(|&k| {
            cals.iter()
                .any(|c| c.sigma[k].is_some() || c.values[k] != 0.0)
        })
        .map(|k| {
            let mean = cals.iter().map(|c| c.values[k]).sum::<f64>() / n;
            let spread = (cals.len() > 1).then(|| {
                (cals
                    .iter()
                    .map(|c| (c.values[k] - mean).powi(2))
                    .sum::<f64>()
                    / (n - 1.0))
                    .sqrt()
            });
            ParameterRow {
                index: k,
                values: cals.iter().map(|c| (c.values[k], c.sigma[k])).collect(),
                mean,
                spread,
            }
        })
        .collect();
    // The distortion correction of each calibration at the same pixels (bundle.md §2.1: evaluated at the
    // measured coordinates, reduced to each calibration's own principal point).
    let corners = [
        (0.0, 0.0),
        (width_px, 0.0),
        (0.0, height_px),
        (width_px, height_px),
    ];
    let deltas: Vec<Vec<nalgebra::Vector2<f64>>> = cals
        .iter()
        .map(|c| {
            let io = Interior { values: c.values };
            corners
                .iter()
                .map(|(u, v)| io.distortion(u - c.values[1], v - c.values[2]))
                .collect()
        })
        .collect();
    let mut corner_difference_px: f64 = 0.0;
    for a in 0..cals.len() {
        for b in a + 1..cals.len() {
            for (da, db) in deltas[a].iter().zip(&deltas[b]) {
                corner_difference_px = corner_difference_px.max((da - db).norm());
            }
        }
    }
    let corner_distortion_px = cals
        .iter()
        .enumerate()
        .map(|(a, c)| {
            let far = (0..corners.len())
                .max_by(|&i, &j| {
                    let d =
                        |k: usize| (corners[k].0 - c.values[1]).hypot(corners[k].1 - c.values[2]);
                    d(i).total_cmp(&d(j))
                })
                .unwrap_or(0);
            deltas[a][far].norm()
        })
        .collect();
    Ok(Comparison {
        names: cals.iter().map(|c| c.name.clone()).collect(),
        rows,
        corner_difference_px,
        corner_distortion_px,
    })
}

/// A number with its σ, in a compact scientific form for the distortion terms.
fn value_text(k: usize, v: f64, s: Option<f64>) -> String {
    let small = k >= 3;
    let f = |x: f64| {
        if small {
            format!("{x:.3e}")
        } else {
            format!("{x:.2}")
        }
    };
    match s {
        Some(s) => format!("{} ± {}", f(v), f(s)),
        None => f(v),
    }
}

/// The Table 6.1-style text: one column per calibration, then the mean and the spread.
pub fn table_text(c: &Comparison) -> String {
    let width = 26;
    let mut s = format!("{:<10}", "parameter");
    for name in &c.names {
        s.push_str(&format!(" {name:>width$}"));
    }
    s.push_str(&format!(" {:>12} {:>12}\n", "mean", "sample σ"));
    for row in &c.rows {
        s.push_str(&format!(
            "{:<10}",
            format!("{} ({})", IO_NAMES[row.index], unit(row.index))
        ));
        for (v, sigma) in &row.values {
            s.push_str(&format!(" {:>width$}", value_text(row.index, *v, *sigma)));
        }
        let f = |x: f64| {
            if row.index >= 3 {
                format!("{x:.3e}")
            } else {
                format!("{x:.2}")
            }
        };
        s.push_str(&format!(
            " {:>12} {:>12}\n",
            f(row.mean),
            row.spread.map_or("–".to_string(), f)
        ));
    }
    s.push_str(&format!(
        "distortion at the farthest corner (px): {}\n\
         largest difference between calibrations at a corner: {:.2} px\n",
        c.corner_distortion_px
            .iter()
            .map(|d| format!("{d:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        c.corner_difference_px
    ));
    s
}

fn unit(k: usize) -> &'static str {
    match k {
        0..=2 => "px",
        3 => "px⁻²",
        4 => "px⁻⁴",
        5 => "px⁻⁶",
        6 | 7 => "px⁻¹",
        _ => "1",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The thesis' Table 6.1 calibrations (bundle.md §2.3 quotes the "Outdoors, winter" one and the
    /// sample σ of the three as priors: c 1.2, xo 1.7, yo 0.7, k1 7.6e−9, k2 7.9e−15).
    fn cal(name: &str, c: f64, xo: f64, yo: f64, k1: f64, k2: f64) -> Calibration {
        let mut values = [0.0; 10];
        values[..5].copy_from_slice(&[c, xo, yo, k1, k2]);
        let mut sigma = [None; 10];
        sigma[..5].copy_from_slice(&[Some(0.5), Some(0.4), Some(0.4), Some(2e-9), Some(2e-15)]);
        Calibration {
            name: name.into(),
            values,
            sigma,
        }
    }

    #[test]
    fn mean_spread_and_corner_difference() {
        let cals = [
            cal("a", 1700.0, 765.0, 510.0, 3.7e-8, -2.5e-14),
            cal("b", 1702.0, 767.0, 509.0, 3.8e-8, -2.6e-14),
            cal("c", 1704.0, 763.0, 511.0, 3.6e-8, -2.4e-14),
        ];
        let cmp = compare(&cals, 1536.0, 1024.0).expect("compares");
        assert_eq!(cmp.rows.len(), 5);
        assert!((cmp.rows[0].mean - 1702.0).abs() < 1e-9);
        assert!((cmp.rows[0].spread.expect("n > 1") - 2.0).abs() < 1e-9);
        // Radial distortion of the DC260 exceeds 10 px at the edge (bundle.md §2.3, fig. 6.1).
        assert!(
            cmp.corner_distortion_px.iter().all(|d| *d > 10.0),
            "{:?}",
            cmp.corner_distortion_px
        );
        assert!(cmp.corner_difference_px > 0.0 && cmp.corner_difference_px < 5.0);
        let text = table_text(&cmp);
        assert!(
            text.contains("c (px)") && text.contains("1702.00"),
            "{text}"
        );
        assert!(compare(&[], 1.0, 1.0).is_err());
    }
}
