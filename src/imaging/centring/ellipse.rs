//! Least-squares fit of an ellipse to sub-pixel edge points, after Cosandier & Chapman (1992, "High
//! precision target location for industrial metrology", SPIE 1820): the centre of the fitted ellipse is
//! the target's image position, and the fit's covariance its precision. The residual of a point is its
//! radial distance from the ellipse seen from the ellipse's centre, which matches how the edge points
//! were found (along rays from the centre).

use nalgebra::{SMatrix, SVector};

/// An ellipse: centre, semi-axes a ≥ b (px) and the direction of a (rad from +u towards +v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    pub cx: f64,
    pub cy: f64,
    pub a: f64,
    pub b: f64,
    pub theta: f64,
}

impl Ellipse {
    /// Distance from the centre to the ellipse in direction `phi`.
    pub(crate) fn radius_at(&self, phi: f64) -> f64 {
        let t = phi - self.theta;
        let (bc, as_) = (self.b * t.cos(), self.a * t.sin());
        self.a * self.b / (bc * bc + as_ * as_).sqrt()
    }

    fn from_params(p: &SVector<f64, 5>) -> Self {
        Ellipse {
            cx: p[0],
            cy: p[1],
            a: p[2],
            b: p[3],
            theta: p[4],
        }
    }

    fn params(&self) -> SVector<f64, 5> {
        SVector::<f64, 5>::new(self.cx, self.cy, self.a, self.b, self.theta)
    }
}

/// A fitted ellipse with its precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fit {
    pub(crate) ellipse: Ellipse,
    /// a-posteriori σ of one edge point (px).
    pub(crate) sigma0: f64,
    /// Covariance of the centre (px²): [[σu², σuv], [σuv, σv²]].
    pub(crate) centre_cov: [[f64; 2]; 2],
    pub(crate) points: usize,
}

fn residuals(e: &Ellipse, pts: &[(f64, f64)]) -> Vec<f64> {
    pts.iter()
        .map(|&(x, y)| {
            let (dx, dy) = (x - e.cx, y - e.cy);
            dx.hypot(dy) - e.radius_at(dy.atan2(dx))
        })
        .collect()
}

/// Gauss–Newton from `start` (numerical Jacobian; five parameters, so cost is no concern). `None` if
/// there are too few points or the normals are singular (points on a line, say).
pub(crate) fn fit(start: Ellipse, pts: &[(f64, f64)]) -> Option<Fit> {
    if pts.len() < 8 {
        return None;
    }
    let mut p = start.params();
    let mut jtj = SMatrix::<f64, 5, 5>::zeros();
    for _ in 0..20 {
        let e = Ellipse::from_params(&p);
        let r0 = residuals(&e, pts);
        let mut jac = vec![[0.0; 5]; pts.len()];
        for k in 0..5 {
            let h = 1e-6 * (1.0 + p[k].abs());
            let (mut up, mut dn) = (p, p);
            up[k] += h;
            dn[k] -= h;
            let ru = residuals(&Ellipse::from_params(&up), pts);
            let rd = residuals(&Ellipse::from_params(&dn), pts);
            for (row, (u, d)) in jac.iter_mut().zip(ru.iter().zip(&rd)) {
                row[k] = (u - d) / (2.0 * h);
            }
        }
        jtj = SMatrix::zeros();
        let mut jtr = SVector::<f64, 5>::zeros();
        for (row, r) in jac.iter().zip(&r0) {
            let j = SVector::<f64, 5>::from_row_slice(row);
            jtj += j * j.transpose();
            jtr += j * *r;
        }
        // A circle leaves θ undetermined (its column is zero): a tiny ridge keeps the normals
        // positive definite without moving the other parameters.
        let ridge = 1e-10 * jtj.trace() + 1e-30;
        for k in 0..5 {
            jtj[(k, k)] += ridge;
        }
        let step = jtj.cholesky()?.solve(&(-jtr));
        p += step;
        if !(p.iter().all(|v| v.is_finite()) && p[2] > 0.0 && p[3] > 0.0) {
            return None;
        }
        if step.amax() < 1e-9 {
            break;
        }
    }
    let mut e = Ellipse::from_params(&p);
    if e.b > e.a {
        std::mem::swap(&mut e.a, &mut e.b);
        e.theta += std::f64::consts::FRAC_PI_2;
    }
    e.theta = e.theta.rem_euclid(std::f64::consts::PI);
    let r = residuals(&e, pts);
    let dof = pts.len() as f64 - 5.0;
    let sigma0 = (r.iter().map(|v| v * v).sum::<f64>() / dof).sqrt();
    let q = jtj.try_inverse()?;
    let s2 = sigma0 * sigma0;
    Some(Fit {
        ellipse: e,
        sigma0,
        centre_cov: [
            [s2 * q[(0, 0)], s2 * q[(0, 1)]],
            [s2 * q[(1, 0)], s2 * q[(1, 1)]],
        ],
        points: pts.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_ellipse() {
        let truth = Ellipse {
            cx: 40.3,
            cy: 22.7,
            a: 12.0,
            b: 7.5,
            theta: 0.4,
        };
        let pts: Vec<(f64, f64)> = (0..60)
            .map(|k| {
                let phi = f64::from(k) * std::f64::consts::TAU / 60.0;
                let r = truth.radius_at(phi);
                (truth.cx + r * phi.cos(), truth.cy + r * phi.sin())
            })
            .collect();
        let start = Ellipse {
            cx: 41.0,
            cy: 22.0,
            a: 10.0,
            b: 9.0,
            theta: 0.0,
        };
        let f = fit(start, &pts).expect("fit");
        assert!((f.ellipse.cx - truth.cx).abs() < 1e-7 && (f.ellipse.cy - truth.cy).abs() < 1e-7);
        assert!((f.ellipse.a - 12.0).abs() < 1e-7 && (f.ellipse.b - 7.5).abs() < 1e-7);
        assert!((f.ellipse.theta - 0.4).abs() < 1e-7);
        assert!(f.sigma0 < 1e-6);
    }

    #[test]
    fn too_few_points_no_fit() {
        let start = Ellipse {
            cx: 0.0,
            cy: 0.0,
            a: 1.0,
            b: 1.0,
            theta: 0.0,
        };
        assert!(fit(start, &[(1.0, 0.0), (0.0, 1.0)]).is_none());
    }
}
