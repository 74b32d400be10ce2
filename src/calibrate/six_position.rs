//! The thesis' six-position accelerometer calibration (Ellum 2001 §5.3.3 "IMU Calibration Software",
//! in packmap's reading of attitude.md §4.1 steps 2–4).
//!
//! Model (attitude.md §4): `f_i = b_i + (1 + s_i)·a_i + noise`, a the true specific force. With each
//! axis pointing up (+) and down (−) in turn, and the other two axes' true components estimated from their
//! own corrected readings, the on-axis magnitude is `g_i± = √(g² − â_j² − â_k²)`: that term corrects for
//! the misalignment of the axis with gravity, which the classical form (`g_i± = g`) leaves in the scale.
//! The estimate is a fixed point, iterated from b = s = 0.
//!
//! σ comes from full error propagation (step 4): the Jacobian of (b, s) with respect to all 18 position
//! means (3 axes × 6 positions, off-axis components included, because they enter through â), and each
//! position mean's 3×3 covariance S/N from its own samples. The thesis calls this "full error propagation,
//! including the effect of uncertain misalignment angles"; propagating the on-axis means alone gave
//! σ̂ = 18 against a scatter of 22–27 mGal in attitude.md §4.2's prototype of test 2.

use std::ops::Range;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::error::{CalibrateError, Result};
use super::static_periods::AccelSample;

/// The six positions, by index `2·axis + (0 for up, 1 for down)`.
pub const POSITION_NAMES: [&str; 6] = ["+x", "-x", "+y", "-y", "+z", "-z"];

/// Convergence of the iteration: max |Δb| below 0.01 mGal (attitude.md §4.1 step 3).
pub(crate) const BIAS_TOLERANCE_M_S2: f64 = 1e-7;
/// Iterations allowed before the calibration is refused (§4.1 step 3).
pub const MAX_ITERATIONS: usize = 50;

/// One static period and what it was classified as.
#[derive(Debug, Clone, PartialEq)]
pub struct Period {
    pub samples: Range<usize>,
    pub t_start: f64,
    pub t_end: f64,
    pub(crate) mean: Vector3<f64>,
    /// Index into [`POSITION_NAMES`]; `None` when the period is too far from any axis.
    pub position: Option<usize>,
    /// Angle between the mean reading and its dominant axis, degrees.
    pub(crate) tilt_deg: f64,
}

/// The pooled statistics of one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionMean {
    pub(crate) mean: Vector3<f64>,
    /// Covariance of the mean, `S/N` with S the pooled sample covariance (m/s²)².
    pub(crate) covariance: Matrix3<f64>,
    pub(crate) samples: usize,
    pub periods: usize,
    /// Pooled sample σ per axis, m/s².
    pub(crate) noise: Vector3<f64>,
}

/// Classify each period by its dominant axis and sign (step 2). A period whose mean is more than
/// `max_tilt_deg` from every axis is kept with `position = None` (reported, not used).
pub(crate) fn classify(
    samples: &[AccelSample],
    ranges: &[Range<usize>],
    max_tilt_deg: f64,
) -> Vec<Period> {
    ranges
        .iter()
        .map(|r| {
            let part = &samples[r.clone()];
            let mean = part
                .iter()
                .fold(Vector3::zeros(), |acc, s| acc + Vector3::from(s.f))
                / part.len() as f64;
            let axis = mean.iamax();
            let norm = mean.norm();
            let tilt_deg = if norm > 0.0 {
                (mean[axis].abs() / norm)
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees()
            } else {
                90.0
            };
            let position =
                (tilt_deg <= max_tilt_deg).then_some(2 * axis + usize::from(mean[axis] < 0.0));
            Period {
                samples: r.clone(),
                t_start: part[0].t,
                t_end: part[part.len() - 1].t,
                mean,
                position,
                tilt_deg,
            }
        })
        .collect()
}

/// Pool the periods of each position (step 2: repeated periods are pooled). The covariance is pooled
/// about each period's own mean, so a position revisited at a slightly different tilt does not inflate it.
/// All six positions are required; the error names the missing ones.
pub(crate) fn pool(samples: &[AccelSample], periods: &[Period]) -> Result<[PositionMean; 6]> {
    let mut out: [Option<PositionMean>; 6] = [None; 6];
    for (index, slot) in out.iter_mut().enumerate() {
        let mine: Vec<&Period> = periods
            .iter()
            .filter(|p| p.position == Some(index))
            .collect();
        if mine.is_empty() {
            continue;
        }
        let n: usize = mine.iter().map(|p| p.samples.len()).sum();
        let mean = mine.iter().fold(Vector3::zeros(), |acc, p| {
            acc + p.mean * p.samples.len() as f64
        }) / n as f64;
        let mut scatter = Matrix3::zeros();
        for p in &mine {
            for s in &samples[p.samples.clone()] {
                let d = Vector3::from(s.f) - p.mean;
                scatter += d * d.transpose();
            }
        }
        let dof = (n - mine.len()).max(1) as f64;
        let sample_cov = scatter / dof;
        *slot = Some(PositionMean {
            mean,
            covariance: sample_cov / n as f64,
            samples: n,
            periods: mine.len(),
            noise: sample_cov.diagonal().map(f64::sqrt),
        });
    }
    let missing: Vec<&str> = (0..6)
        .filter(|i| out[*i].is_none())
        .map(|i| POSITION_NAMES[i])
        .collect();
    if !missing.is_empty() {
        let found: Vec<String> = periods
            .iter()
            .map(|p| match p.position {
                Some(i) => format!("{} ({:.0}–{:.0} s)", POSITION_NAMES[i], p.t_start, p.t_end),
                None => format!(
                    "unclassified, {:.1}° off axis ({:.0}–{:.0} s)",
                    p.tilt_deg, p.t_start, p.t_end
                ),
            })
            .collect();
        return Err(CalibrateError::Data(format!(
            "six-position calibration: no static period in {} {} (found {} static periods: {}); \
             expected each axis up and down for at least 10 s",
            if missing.len() == 1 {
                "position"
            } else {
                "positions"
            },
            missing.join(", "),
            periods.len(),
            if found.is_empty() {
                "none".to_string()
            } else {
                found.join("; ")
            }
        )));
    }
    Ok(out.map(|p| {
        p.unwrap_or(PositionMean {
            mean: Vector3::zeros(),
            covariance: Matrix3::zeros(),
            samples: 0,
            periods: 0,
            noise: Vector3::zeros(),
        })
    }))
}

/// Bias (m/s²) and scale (dimensionless) per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasScale {
    pub bias: Vector3<f64>,
    pub scale: Vector3<f64>,
}

/// One update of step 3 from `(b, s)`: `â_j = (f̄_j − b_j)/(1 + s_j)` off axis,
/// `g_i± = √(g² − â_j² − â_k²)`, `1 + s_i = (f̄_i⁺ − f̄_i⁻)/(g_i⁺ + g_i⁻)`, `b_i = f̄_i⁺ − (1 + s_i)·g_i⁺`.
fn update(means: &[Vector3<f64>; 6], g: f64, current: &BiasScale) -> Result<BiasScale> {
    let mut next = *current;
    for i in 0..3 {
        let mut on_axis = [0.0; 2];
        for (side, magnitude) in on_axis.iter_mut().enumerate() {
            let m = &means[2 * i + side];
            let off: f64 = (0..3)
                .filter(|j| *j != i)
                .map(|j| ((m[j] - current.bias[j]) / (1.0 + current.scale[j])).powi(2))
                .sum();
            let left = g * g - off;
            if left.is_nan() || left <= 0.0 {
                return Err(CalibrateError::Data(format!(
                    "six-position calibration: in position {} the off-axis readings ({:.4}, {:.4}, {:.4} m/s²) \
                     exceed g = {g} m/s²; expected the axis within a few degrees of the vertical",
                    POSITION_NAMES[2 * i + side],
                    m[0],
                    m[1],
                    m[2]
                )));
            }
            *magnitude = left.sqrt();
        }
        let up = means[2 * i][i];
        let down = means[2 * i + 1][i];
        let one_plus_s = (up - down) / (on_axis[0] + on_axis[1]);
        next.scale[i] = one_plus_s - 1.0;
        next.bias[i] = up - one_plus_s * on_axis[0];
    }
    Ok(next)
}

/// Iterate step 3 until max |Δb| < `tolerance` (m/s²); the number of iterations is returned.
pub fn iterate(
    means: &[Vector3<f64>; 6],
    g: f64,
    tolerance: f64,
    max_iterations: usize,
) -> Result<(BiasScale, usize)> {
    let mut current = BiasScale {
        bias: Vector3::zeros(),
        scale: Vector3::zeros(),
    };
    for iteration in 1..=max_iterations {
        let next = update(means, g, &current)?;
        let change = (next.bias - current.bias).amax();
        current = next;
        if change < tolerance {
            return Ok((current, iteration));
        }
    }
    Err(CalibrateError::Data(format!(
        "six-position calibration: the biases did not settle to {:.3} mGal within {max_iterations} \
         iterations; expected near-vertical positions and static data",
        tolerance * 1e5
    )))
}

/// The fixed point to rounding, for differentiation: the contraction factor is about tan² of the tilt,
/// so a few more iterations reach it.
fn fixed_point(means: &[Vector3<f64>; 6], g: f64) -> Result<BiasScale> {
    let (mut current, _) = iterate(means, g, 1e-13, 200)?;
    for _ in 0..3 {
        current = update(means, g, &current)?;
    }
    Ok(current)
}

/// The result of the six-position calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct SixPositionResult {
    pub estimate: BiasScale,
    pub iterations: usize,
    /// Covariance of (b_x, b_y, b_z, s_x, s_y, s_z), units (m/s²)² and 1.
    pub(crate) covariance: SMatrix<f64, 6, 6>,
}

impl SixPositionResult {
    pub fn sigma_bias(&self) -> Vector3<f64> {
        Vector3::new(
            self.covariance[(0, 0)].sqrt(),
            self.covariance[(1, 1)].sqrt(),
            self.covariance[(2, 2)].sqrt(),
        )
    }

    pub(crate) fn sigma_scale(&self) -> Vector3<f64> {
        Vector3::new(
            self.covariance[(3, 3)].sqrt(),
            self.covariance[(4, 4)].sqrt(),
            self.covariance[(5, 5)].sqrt(),
        )
    }

    /// The correlation matrix of (b, s).
    pub(crate) fn correlation(&self) -> SMatrix<f64, 6, 6> {
        let d = self.covariance.diagonal().map(f64::sqrt);
        SMatrix::<f64, 6, 6>::from_fn(|r, c| {
            if d[r] > 0.0 && d[c] > 0.0 {
                self.covariance[(r, c)] / (d[r] * d[c])
            } else if r == c {
                1.0
            } else {
                0.0
            }
        })
    }
}

/// Steps 3 and 4: the estimate and its covariance from the six pooled positions.
pub fn solve(positions: &[PositionMean; 6], g: f64) -> Result<SixPositionResult> {
    if !(g.is_finite() && g > 0.0) {
        return Err(CalibrateError::Data(format!(
            "six-position calibration: gravity {g} m/s² is not a positive number"
        )));
    }
    let means = positions.map(|p| p.mean);
    let (estimate, iterations) = iterate(&means, g, BIAS_TOLERANCE_M_S2, MAX_ITERATIONS)?;
    // Jacobian ∂(b, s)/∂(18 means) by central differences on the converged map; h = 0.1 mGal is far
    // above its rounding (≈ 1e−15 m/s²) and far below its curvature scale (g).
    let h = 1e-6;
    let mut jacobian = SMatrix::<f64, 6, 18>::zeros();
    for p in 0..6 {
        for k in 0..3 {
            let mut plus = means;
            let mut minus = means;
            plus[p][k] += h;
            minus[p][k] -= h;
            let a = fixed_point(&plus, g)?;
            let b = fixed_point(&minus, g)?;
            let column = 3 * p + k;
            for axis in 0..3 {
                jacobian[(axis, column)] = (a.bias[axis] - b.bias[axis]) / (2.0 * h);
                jacobian[(3 + axis, column)] = (a.scale[axis] - b.scale[axis]) / (2.0 * h);
            }
        }
    }
    let mut input = SMatrix::<f64, 18, 18>::zeros();
    for (p, position) in positions.iter().enumerate() {
        input
            .fixed_view_mut::<3, 3>(3 * p, 3 * p)
            .copy_from(&position.covariance);
    }
    let covariance = jacobian * input * jacobian.transpose();
    Ok(SixPositionResult {
        estimate,
        iterations,
        covariance,
    })
}

/// The six position means as a flat vector (for tests and reports).
pub fn flatten(positions: &[PositionMean; 6]) -> SVector<f64, 18> {
    SVector::<f64, 18>::from_fn(|r, _| positions[r / 3].mean[r % 3])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact readings of the model f = b + (1 + s)·a for six positions tilted by known angles.
    fn exact_means(truth: &BiasScale, g: f64) -> [Vector3<f64>; 6] {
        let tilts = [
            (3.0f64, 40.0f64),
            (4.5, 200.0),
            (1.0, 100.0),
            (5.0, 300.0),
            (2.0, 10.0),
            (3.5, 250.0),
        ];
        std::array::from_fn(|p| {
            let axis = p / 2;
            let sign = if p % 2 == 0 { 1.0 } else { -1.0 };
            let (tilt, dir) = (tilts[p].0.to_radians(), tilts[p].1.to_radians());
            let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut a = Vector3::zeros();
            a[axis] = sign * g * tilt.cos();
            a[j] = g * tilt.sin() * dir.cos();
            a[k] = g * tilt.sin() * dir.sin();
            a.zip_zip_map(&truth.bias, &truth.scale, |a, b, s| b + (1.0 + s) * a)
        })
    }

    #[test]
    fn recovers_exact_truth_despite_tilt() {
        let g = 9.808;
        let truth = BiasScale {
            bias: Vector3::new(600e-5, 1200e-5, 300e-5),
            scale: Vector3::new(500e-6, 200e-6, 300e-6),
        };
        let means = exact_means(&truth, g);
        let (est, iterations) =
            iterate(&means, g, BIAS_TOLERANCE_M_S2, MAX_ITERATIONS).expect("ok");
        assert!(iterations <= 5, "{iterations}");
        // To well below 0.01 mGal and 0.01 ppm.
        assert!(
            (est.bias - truth.bias).amax() < 1e-8,
            "{:?}",
            est.bias - truth.bias
        );
        assert!(
            (est.scale - truth.scale).amax() < 1e-8,
            "{:?}",
            est.scale - truth.scale
        );
        // Without the misalignment term (g_i± = g) a 5° tilt leaves cos-errors of ~0.4 %: the correction
        // is what makes the recovery exact.
        let up = means[0][0];
        let down = means[1][0];
        let classical_scale = (up - down) / (2.0 * g) - 1.0;
        assert!((classical_scale - truth.scale[0]).abs() > 1e-3);
    }

    #[test]
    fn unreachable_geometry_is_an_error() {
        let mut means = exact_means(
            &BiasScale {
                bias: Vector3::zeros(),
                scale: Vector3::zeros(),
            },
            9.8,
        );
        means[2] = Vector3::new(9.0, 9.0, 9.0);
        let err = iterate(&means, 9.8, BIAS_TOLERANCE_M_S2, MAX_ITERATIONS).unwrap_err();
        assert!(err.to_string().contains("position +y"), "{err}");
    }

    #[test]
    fn missing_position_is_named() {
        let samples: Vec<AccelSample> = (0..40)
            .map(|i| AccelSample {
                t: i as f64,
                f: if i < 20 {
                    [0.0, 0.0, 9.8]
                } else {
                    [0.0, 0.0, -9.8]
                },
            })
            .collect();
        let periods = classify(&samples, &[0..20, 20..40], 15.0);
        let err = pool(&samples, &periods).unwrap_err().to_string();
        assert!(err.contains("+x, -x, +y, -y"), "{err}");
    }
}
