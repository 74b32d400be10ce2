//! Distributions for the global test and data snooping (bundle.md §7.1, §7.4), and check-point statistics
//! (§7.5).

use nalgebra::Vector3;

/// ln Γ(x) (Lanczos, g = 7).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.5203681218851,
        -1259.1392167224028,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507343278686905,
        -0.13857109526572012,
        9.984_369_578_019_572e-6,
        1.5056327351493116e-7,
    ];
    if x < 0.5 {
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised lower incomplete gamma P(a, x).
fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        (sum.ln() - x + a * x.ln() - gln).exp()
    } else {
        // Continued fraction for Q (Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        1.0 - ((-x + a * x.ln() - gln).exp() * h)
    }
}

/// χ²(k) cumulative distribution.
pub(crate) fn chi2_cdf(x: f64, k: f64) -> f64 {
    gamma_p(0.5 * k, 0.5 * x)
}

/// χ²(k) quantile by bisection on the CDF.
pub fn chi2_quantile(p: f64, k: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, k + 20.0 * (2.0 * k).sqrt() + 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi2_cdf(mid, k) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Standard normal quantile (two-sided critical value for α is `normal_quantile(1 − α/2)`).
pub(crate) fn normal_quantile(p: f64) -> f64 {
    // Φ(z) = ½ erfc(−z/√2), and erfc from P(½, z²/2).
    let cdf = |z: f64| {
        if z >= 0.0 {
            0.5 + 0.5 * gamma_p(0.5, 0.5 * z * z)
        } else {
            0.5 - 0.5 * gamma_p(0.5, 0.5 * z * z)
        }
    };
    let (mut lo, mut hi) = (-40.0, 40.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The global test `vᵀPv ~ χ²(r)`, two-sided at α (§7.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GlobalTest {
    pub statistic: f64,
    pub lower: f64,
    pub upper: f64,
    pub passed: bool,
}

pub(crate) fn global_test(vtpv: f64, redundancy: f64, alpha: f64) -> GlobalTest {
    let lower = chi2_quantile(0.5 * alpha, redundancy);
    let upper = chi2_quantile(1.0 - 0.5 * alpha, redundancy);
    GlobalTest {
        statistic: vtpv,
        lower,
        upper,
        passed: vtpv >= lower && vtpv <= upper,
    }
}

/// Mean, sample σ (n−1; `None` for n = 1) and RMSE of a sample (Tables 6.7, 6.8, 6.16).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    pub n: usize,
    pub mean: f64,
    pub sigma: Option<f64>,
    pub rmse: f64,
    pub max_abs: f64,
}

pub(crate) fn sample(values: &[f64]) -> Option<Sample> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sigma = (n > 1)
        .then(|| (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    let rmse = (values.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Some(Sample {
        n,
        mean,
        sigma,
        rmse,
        max_abs,
    })
}

/// Check-point statistics from ENU differences (estimate − known) (§7.5).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CheckStatistics {
    pub horizontal: Sample,
    pub vertical: Sample,
    pub east: Sample,
    pub north: Sample,
    pub three_d_rmse: f64,
}

pub fn check_statistics(enu: &[Vector3<f64>]) -> Option<CheckStatistics> {
    let h: Vec<f64> = enu.iter().map(|d| (d.x * d.x + d.y * d.y).sqrt()).collect();
    let u: Vec<f64> = enu.iter().map(|d| d.z).collect();
    let e: Vec<f64> = enu.iter().map(|d| d.x).collect();
    let n: Vec<f64> = enu.iter().map(|d| d.y).collect();
    Some(CheckStatistics {
        horizontal: sample(&h)?,
        vertical: sample(&u)?,
        east: sample(&e)?,
        north: sample(&n)?,
        three_d_rmse: (enu.iter().map(|d| d.norm_squared()).sum::<f64>() / enu.len() as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_tables() {
        assert!((chi2_quantile(0.95, 1.0) - 3.841459).abs() < 1e-5);
        assert!((chi2_quantile(0.025, 10.0) - 3.246973).abs() < 1e-5);
        assert!((chi2_quantile(0.975, 100.0) - 129.5612).abs() < 1e-3);
        assert!((normal_quantile(1.0 - 0.0005) - 3.290527).abs() < 1e-5);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
    }

    #[test]
    fn sample_statistics() {
        let s = sample(&[1.0, 2.0, 3.0]).expect("non-empty");
        assert_eq!(s.mean, 2.0);
        assert_eq!(s.sigma, Some(1.0));
        assert!((s.rmse - (14.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(sample(&[2.0]).expect("one").sigma, None);
    }
}
