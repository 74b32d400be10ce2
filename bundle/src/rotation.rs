//! Rotation matrices and their updates (bundle.md §1 "Rotations", §4).
//!
//! Every rotation in the adjustment is a matrix updated as `R ← R·exp([δ]×)` (§4): the thesis' small-angle
//! update `R·(I + [δ]×)` left the matrices non-orthogonal and cost 1–2 cm of check-point accuracy
//! (thesis 6.3.3). Angles are only derived from the matrix, for input, output and approximations.

use nalgebra::{Matrix3, Vector3};

/// `[v]×`, so that `[v]× w = v × w`.
pub(crate) fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Passive elementary rotation about x (thesis A.1).
pub(crate) fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// Passive elementary rotation about y (thesis A.2).
pub(crate) fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

/// Passive elementary rotation about z (thesis A.3).
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `R_M^c = R_z(κ) R_y(φ) R_x(ω)` (thesis 2.3, 2.4), radians.
pub fn from_opk(omega: f64, phi: f64, kappa: f64) -> Matrix3<f64> {
    rot_z(kappa) * rot_y(phi) * rot_x(omega)
}

/// (ω, φ, κ) from `R_z(κ)R_y(φ)R_x(ω)` by (3.30), principal branch; gimbal lock per bundle.md §1.
pub fn to_opk(r: &Matrix3<f64>) -> (f64, f64, f64) {
    let r31 = r[(2, 0)];
    if r31.abs() > 1.0 - 1e-12 {
        let phi = if r31 > 0.0 {
            std::f64::consts::FRAC_PI_2
        } else {
            -std::f64::consts::FRAC_PI_2
        };
        return (0.0, phi, r[(0, 1)].atan2(r[(1, 1)]));
    }
    let omega = (-r[(2, 1)]).atan2(r[(2, 2)]);
    let phi = r31.asin();
    let kappa = (-r[(1, 0)]).atan2(r[(0, 0)]);
    (omega, phi, kappa)
}

/// `R_ll^b = R_y(φ) R_x(θ) R_z(ψ)` (thesis 3.24, 3.25): roll φ, pitch θ, yaw ψ = −azimuth.
pub fn from_roll_pitch_yaw(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rot_y(roll) * rot_x(pitch) * rot_z(yaw)
}

/// (roll, pitch, yaw) from `R_ll^b` by (3.32).
pub fn to_roll_pitch_yaw(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        (-r[(0, 2)]).atan2(r[(2, 2)]),
        r[(1, 2)].clamp(-1.0, 1.0).asin(),
        (-r[(1, 0)]).atan2(r[(1, 1)]),
    )
}

/// The nominal boresight `P_b^c` as (ω, φ, κ) degrees (bundle.md §1): camera "aligned" with the
/// body, [`nominal_mount`]. The camera file's boresight without `[boresight]`.
pub const NOMINAL_BORESIGHT_DEG: [f64; 3] = [-90.0, 0.0, 180.0];

/// Nominal camera mount `P_b^c` (3.26) = `R_z(180°)R_x(−90°)`.
pub fn nominal_mount() -> Matrix3<f64> {
    Matrix3::new(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0)
}

/// Rodrigues' `exp([δ]×)`, with the Taylor series below θ = 1e-4 (§4).
pub fn exp(delta: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = delta.norm_squared();
    let k = skew(delta);
    let (a, b) = if theta2 < 1e-8 {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        let theta = theta2.sqrt();
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    Matrix3::identity() + k * a + k * k * b
}

/// `vee(log(R))`, the rotation vector of R (used for rotation errors and rig discrepancies, §3.5, §4).
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin = 0.5 * w.norm();
    let theta = sin.atan2(cos);
    if theta < 1e-6 {
        return w * 0.5;
    }
    if std::f64::consts::PI - theta < 1e-6 {
        // Near π the antisymmetric part vanishes: take the axis from R + I.
        let b = (r + Matrix3::identity()) * 0.5;
        let mut best = 0;
        for i in 1..3 {
            if b[(i, i)] > b[(best, best)] {
                best = i;
            }
        }
        let mut axis: Vector3<f64> = b.column(best).into();
        axis /= axis.norm();
        return axis * theta;
    }
    w * (theta / (2.0 * sin))
}

/// `R ← R·exp([δ]×)` followed by one step of `R(3I − RᵀR)/2`, which only removes rounding (O(1e-16));
/// the exponential itself keeps R orthogonal, so nothing of the correction is undone (§4).
pub fn update(r: &Matrix3<f64>, delta: &Vector3<f64>) -> Matrix3<f64> {
    let n = r * exp(delta);
    n * (Matrix3::identity() * 3.0 - n.transpose() * n) * 0.5
}

/// `max|RᵀR − I|` and `|det R − 1|`, the §4 orthogonality measures.
pub fn orthogonality_error(r: &Matrix3<f64>) -> (f64, f64) {
    let e = r.transpose() * r - Matrix3::identity();
    (e.amax(), (r.determinant() - 1.0).abs())
}

/// Rotation error `vee(log(R_trueᵀ R̂))` in the tangent space of the update (§4).
pub fn error(truth: &Matrix3<f64>, estimate: &Matrix3<f64>) -> Vector3<f64> {
    log(&(truth.transpose() * estimate))
}

/// Wrap an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_mount_is_opk_minus90_0_180() {
        let p = from_opk((-90f64).to_radians(), 0.0, 180f64.to_radians());
        assert!((p - nominal_mount()).amax() < 1e-15);
        let (o, f, k) = to_opk(&nominal_mount());
        assert!((o.to_degrees() + 90.0).abs() < 1e-12);
        assert!(f.abs() < 1e-12);
        assert!((wrap(k - std::f64::consts::PI)).abs() < 1e-12);
        assert!((nominal_mount().determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn exp_log_round_trip_and_orthogonality() {
        for v in [
            Vector3::new(0.1, -0.2, 0.3),
            Vector3::new(1e-7, 2e-7, -3e-7),
            Vector3::new(2.0, -1.0, 0.5),
            Vector3::new(0.0, 3.1, 0.0),
        ] {
            let r = exp(&v);
            let (o, d) = orthogonality_error(&r);
            assert!(o < 1e-14 && d < 1e-14);
            assert!((log(&r) - v).amax() < 1e-9, "{v:?} {:?}", log(&r));
        }
    }

    #[test]
    fn angle_extractions_invert_constructions() {
        let (o, f, k) = (0.3, -0.7, 2.5);
        let (o2, f2, k2) = to_opk(&from_opk(o, f, k));
        assert!((o - o2).abs() < 1e-12 && (f - f2).abs() < 1e-12 && (k - k2).abs() < 1e-12);
        let rpy = to_roll_pitch_yaw(&from_roll_pitch_yaw(0.1, 0.2, -1.3));
        assert!((rpy - Vector3::new(0.1, 0.2, -1.3)).amax() < 1e-12);
    }

    #[test]
    fn small_angle_update_loses_orthogonality_exp_does_not() {
        // §4's failure mode: R ← R(I + [δ]×) leaves an orthogonality error ≈ ‖δ‖².
        let r = from_opk(0.3, 0.2, 0.1);
        let d = Vector3::new(0.01, -0.02, 0.015);
        let naive = r * (Matrix3::identity() + skew(&d));
        let (e_naive, _) = orthogonality_error(&naive);
        assert!(e_naive > 0.3 * d.norm_squared());
        let (e_exp, det) = orthogonality_error(&update(&r, &d));
        assert!(e_exp < 1e-15 && det < 1e-15);
    }
}
