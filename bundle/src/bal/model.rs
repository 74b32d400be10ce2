//! The BAL camera model, exactly Ceres Solver's `SnavelyReprojectionError` (bundle.md §9), with analytic
//! Jacobians.
//!
//! `P = R(ω)X + t`, `p = −(P_x, P_y)/P_z`, prediction `f(1 + k1‖p‖² + k2‖p‖⁴)p`, residual = prediction −
//! observation. The camera looks down −z, so a point is in front when `P_z < 0`.

/// Residual, Jacobians and the behind-camera flag of one observation.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Linearised {
    pub(crate) r: [f64; 2],
    /// ∂r/∂camera, row-major 2×9 (ω, t, f, k1, k2).
    pub(crate) jc: [f64; 18],
    /// ∂r/∂X, row-major 2×3.
    pub(crate) jp: [f64; 6],
}

impl Linearised {
    /// `W = JcᵀJp` (9×3 row-major), the camera-point block of the normals. Formed where it is used
    /// (54 multiply-adds) rather than stored: 216 bytes per observation was the largest array of a
    /// solve.
    #[inline]
    pub(crate) fn w(&self) -> [f64; 27] {
        std::array::from_fn(|k| {
            let (a, b) = (k / 3, k % 3);
            self.jc[a] * self.jp[b] + self.jc[9 + a] * self.jp[3 + b]
        })
    }
}

#[inline]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `R(ω)X` as Ceres' `AngleAxisRotatePoint` (Rodrigues; `X + ω×X` when θ² ≤ machine ε).
#[inline]
pub(crate) fn rotate(w: &[f64; 3], x: &[f64; 3]) -> [f64; 3] {
    let theta2 = dot(w, w);
    if theta2 > f64::EPSILON {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        let k = [w[0] / theta, w[1] / theta, w[2] / theta];
        let kx = cross(&k, x);
        let t = dot(&k, x) * (1.0 - c);
        [
            x[0] * c + kx[0] * s + k[0] * t,
            x[1] * c + kx[1] * s + k[1] * t,
            x[2] * c + kx[2] * s + k[2] * t,
        ]
    } else {
        let wx = cross(w, x);
        [x[0] + wx[0], x[1] + wx[1], x[2] + wx[2]]
    }
}

/// The residual alone and whether the point is behind the camera (`P_z ≥ 0`).
#[inline]
pub(crate) fn residual(cam: &[f64; 9], x: &[f64; 3], obs: &[f64; 2]) -> ([f64; 2], bool) {
    let rx = rotate(&[cam[0], cam[1], cam[2]], x);
    let p = [rx[0] + cam[3], rx[1] + cam[4], rx[2] + cam[5]];
    let xp = -p[0] / p[2];
    let yp = -p[1] / p[2];
    let r2 = xp * xp + yp * yp;
    let d = 1.0 + r2 * (cam[7] + cam[8] * r2);
    (
        [cam[6] * d * xp - obs[0], cam[6] * d * yp - obs[1]],
        p[2] >= 0.0,
    )
}

/// Residual and analytic Jacobians.
///
/// The rotation derivative is `∂(R(ω)X)/∂ω = −R[X]× J_r(ω)` with the right Jacobian of SO(3),
/// `J_r = I − (1−cosθ)/θ²[ω]× + (θ−sinθ)/θ³[ω]×²`, because `R(ω+δ) ≈ R(ω)exp([J_r δ]×)`.
#[inline]
pub(crate) fn linearise(cam: &[f64; 9], x: &[f64; 3], obs: &[f64; 2]) -> (Linearised, bool) {
    let w = [cam[0], cam[1], cam[2]];
    let theta2 = dot(&w, &w);
    // R (row-major) and d(RX)/dω (row-major 3×3).
    let mut r = [[0.0; 3]; 3];
    let mut jr = [[0.0; 3]; 3];
    let wx = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    let mut wx2 = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            wx2[i][j] = w[i] * w[j] - if i == j { theta2 } else { 0.0 };
        }
    }
    let rx;
    if theta2 > f64::EPSILON {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        let a = s / theta;
        let b = (1.0 - c) / theta2;
        let e = (theta - s) / (theta2 * theta);
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                r[i][j] = id + a * wx[i][j] + b * wx2[i][j];
                jr[i][j] = id - b * wx[i][j] + e * wx2[i][j];
            }
        }
        rx = rotate(&w, x);
    } else {
        // Ceres' branch: R X = X + ω×X, so R = I + [ω]× and J_r = I to the same order.
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                r[i][j] = id + wx[i][j];
                jr[i][j] = id;
            }
        }
        rx = rotate(&w, x);
    }
    // −R[X]× J_r
    let xs = [[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]];
    let mut rxs = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            rxs[i][j] = -(r[i][0] * xs[0][j] + r[i][1] * xs[1][j] + r[i][2] * xs[2][j]);
        }
    }
    let mut dpdw = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            dpdw[i][j] = rxs[i][0] * jr[0][j] + rxs[i][1] * jr[1][j] + rxs[i][2] * jr[2][j];
        }
    }
    let p = [rx[0] + cam[3], rx[1] + cam[4], rx[2] + cam[5]];
    let iz = 1.0 / p[2];
    let xp = -p[0] * iz;
    let yp = -p[1] * iz;
    let r2 = xp * xp + yp * yp;
    let (f, k1, k2) = (cam[6], cam[7], cam[8]);
    let d = 1.0 + r2 * (k1 + k2 * r2);
    let dd = 2.0 * (k1 + 2.0 * k2 * r2); // ∂d/∂p = dd·p
    // ∂pred/∂p (2×2)
    let a00 = f * (d + dd * xp * xp);
    let a01 = f * dd * xp * yp;
    let a11 = f * (d + dd * yp * yp);
    // ∂p/∂P = [[−iz, 0, −xp·iz], [0, −iz, −yp·iz]] since ∂(−Px/Pz)/∂Pz = Px/Pz² = −xp/Pz.
    let dp = [[-iz, 0.0, -xp * iz], [0.0, -iz, -yp * iz]];
    let mut g = [[0.0; 3]; 2]; // ∂pred/∂P
    for k in 0..3 {
        g[0][k] = a00 * dp[0][k] + a01 * dp[1][k];
        g[1][k] = a01 * dp[0][k] + a11 * dp[1][k];
    }
    let mut out = Linearised {
        r: [f * d * xp - obs[0], f * d * yp - obs[1]],
        ..Default::default()
    };
    for row in 0..2 {
        for j in 0..3 {
            out.jc[row * 9 + j] =
                g[row][0] * dpdw[0][j] + g[row][1] * dpdw[1][j] + g[row][2] * dpdw[2][j];
            out.jc[row * 9 + 3 + j] = g[row][j];
            out.jp[row * 3 + j] = g[row][0] * r[0][j] + g[row][1] * r[1][j] + g[row][2] * r[2][j];
        }
        let pr = if row == 0 { xp } else { yp };
        out.jc[row * 9 + 6] = d * pr;
        out.jc[row * 9 + 7] = f * r2 * pr;
        out.jc[row * 9 + 8] = f * r2 * r2 * pr;
    }
    (out, p[2] >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobians_match_central_differences() {
        let cams = [
            [0.1, -0.3, 0.2, 0.5, -0.2, -4.0, 520.0, -1e-1, 2e-2],
            [1e-9, 2e-9, -1e-9, 0.1, 0.2, -3.0, 400.0, 0.05, -0.01],
            [2.0, 0.5, -1.0, 0.3, 0.1, -5.0, 600.0, 0.0, 0.0],
        ];
        let x = [0.3, -0.4, 0.8];
        let obs = [10.0, -20.0];
        for cam in cams {
            let (lin, _) = linearise(&cam, &x, &obs);
            let (r0, _) = residual(&cam, &x, &obs);
            assert!((r0[0] - lin.r[0]).abs() < 1e-12 && (r0[1] - lin.r[1]).abs() < 1e-12);
            for j in 0..9 {
                let h = 1e-6 * cam[j].abs().max(1.0);
                let (mut cp, mut cm) = (cam, cam);
                cp[j] += h;
                cm[j] -= h;
                let (rp, _) = residual(&cp, &x, &obs);
                let (rm, _) = residual(&cm, &x, &obs);
                for row in 0..2 {
                    let num = (rp[row] - rm[row]) / (2.0 * h);
                    let ana = lin.jc[row * 9 + j];
                    assert!(
                        (num - ana).abs() <= 1e-6 * (1.0 + ana.abs()),
                        "cam param {j} row {row}: {num} vs {ana}"
                    );
                }
            }
            for j in 0..3 {
                let h = 1e-6;
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let (rp, _) = residual(&cam, &xp, &obs);
                let (rm, _) = residual(&cam, &xm, &obs);
                for row in 0..2 {
                    let num = (rp[row] - rm[row]) / (2.0 * h);
                    let ana = lin.jp[row * 3 + j];
                    assert!(
                        (num - ana).abs() <= 1e-6 * (1.0 + ana.abs()),
                        "point {j} row {row}: {num} vs {ana}"
                    );
                }
            }
        }
    }
}
