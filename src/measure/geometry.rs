//! The geometry of the automatic measurement: rays of measured image points, their least-squares
//! intersection, and the attitude of a photo refined on points it sees (a resection of the rotation
//! alone: the antenna position from GPS is far better than the compass' attitude, which is what moves a
//! whole photo's predictions by tens of pixels).

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::bundle::camera::Interior;
use crate::project::geometry::Orientation;

/// A ray: its origin (the perspective centre) and unit direction, ECEF.
pub(crate) type Ray = (Vector3<f64>, Vector3<f64>);

/// The point nearest to all `rays` (centre, unit direction) in the least-squares sense:
/// `Σ (I − d dᵀ) X = Σ (I − d dᵀ) c`. `None` when the rays are (nearly) parallel, so that the point is
/// not determined, or when it lies behind a camera.
pub(crate) fn intersect(rays: &[Ray]) -> Option<Vector3<f64>> {
    if rays.len() < 2 {
        return None;
    }
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for (c, d) in rays {
        let p = Matrix3::identity() - d * d.transpose();
        a += p;
        b += p * c;
    }
    // The smallest eigenvalue of A is the spread of the ray directions: ~ sin²(angle) / 2 for two rays.
    let eig = a.symmetric_eigen();
    if eig.eigenvalues.min() < 1e-6 * rays.len() as f64 {
        return None;
    }
    let x = a.lu().solve(&b)?;
    rays.iter().all(|(c, d)| d.dot(&(x - c)) > 0.0).then_some(x)
}

/// The intersection angle of two rays (rad).
pub(crate) fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

/// `o` turned by the small rotation `delta` (rad, about the camera axes): `R' = exp(δ) R`.
fn turned(o: &Orientation, delta: &Vector3<f64>) -> Orientation {
    Orientation {
        photo: o.photo.clone(),
        r_ec: crate::bundle::rotation::exp(delta) * o.r_ec,
        centre: o.centre,
    }
}

/// The image residuals (measured − predicted) of `points` (ECEF, measured image position); `None`
/// when a point is behind the camera.
fn residuals(
    o: &Orientation,
    io: &Interior,
    points: &[(Vector3<f64>, Vector2<f64>)],
) -> Option<Vec<Vector2<f64>>> {
    points
        .iter()
        .map(|(x, uv)| o.project(io, x).map(|p| uv - p))
        .collect()
}

/// The root mean square of residual lengths (px).
pub(crate) fn rms(v: &[Vector2<f64>]) -> f64 {
    (v.iter().map(|r| r.norm_squared()).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// The attitude of `o` refined by Gauss–Newton on the image positions of known `points`, the
/// perspective centre held: three rotation angles from two or more points, the two that shift the
/// image (about the camera's x and y axes) from one. Returns the refined orientation and the RMS of
/// the residuals after it; `None` if it does not converge or turns a point behind the camera.
pub(crate) fn refine_attitude(
    o: &Orientation,
    io: &Interior,
    points: &[(Vector3<f64>, Vector2<f64>)],
) -> Option<(Orientation, f64)> {
    if points.is_empty() {
        return None;
    }
    let unknowns = if points.len() >= 2 { 3 } else { 2 };
    let mut current = o.clone();
    const H: f64 = 1e-7;
    for _ in 0..10 {
        let v = residuals(&current, io, points)?;
        // Numerical Jacobian of the predictions with respect to the rotation angles.
        let mut n = Matrix3::zeros();
        let mut g = Vector3::zeros();
        let mut columns = Vec::with_capacity(unknowns);
        for k in 0..unknowns {
            let mut d = Vector3::zeros();
            d[k] = H;
            let moved = residuals(&turned(&current, &d), io, points)?;
            // ∂(predicted)/∂δ_k = −∂v/∂δ_k.
            columns.push(
                v.iter()
                    .zip(&moved)
                    .map(|(a, b)| (a - b) / H)
                    .collect::<Vec<_>>(),
            );
        }
        for r in 0..unknowns {
            for c in 0..unknowns {
                n[(r, c)] = columns[r]
                    .iter()
                    .zip(&columns[c])
                    .map(|(a, b)| a.dot(b))
                    .sum();
            }
            g[r] = columns[r].iter().zip(&v).map(|(a, b)| a.dot(b)).sum();
        }
        if unknowns == 2 {
            n[(2, 2)] = 1.0;
            g[2] = 0.0;
        }
        let step = n.lu().solve(&g)?;
        current = turned(&current, &step);
        if step.norm() < 1e-10 {
            break;
        }
    }
    let v = residuals(&current, io, points)?;
    Some((current, rms(&v)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bundle::rotation::from_opk;

    fn camera() -> (Orientation, Interior) {
        let io = Interior {
            values: {
                let mut v = [0.0; 10];
                v[0] = 1700.0;
                v[1] = 768.0;
                v[2] = 512.0;
                v
            },
        };
        let o = Orientation {
            photo: "P".into(),
            r_ec: from_opk(0.1, -0.05, 0.3),
            centre: Vector3::new(10.0, -5.0, 2.0),
        };
        (o, io)
    }

    #[test]
    fn two_rays_meet_at_their_point() {
        let x = Vector3::new(3.0, 40.0, 5.0);
        let c1 = Vector3::new(0.0, 0.0, 0.0);
        let c2 = Vector3::new(8.0, 1.0, 0.5);
        let rays = [(c1, (x - c1).normalize()), (c2, (x - c2).normalize())];
        let got = intersect(&rays).expect("determined");
        assert!((got - x).norm() < 1e-9, "{got}");
        // Parallel rays determine nothing.
        let d = Vector3::new(0.0, 1.0, 0.0);
        assert_eq!(intersect(&[(c1, d), (c2, d)]), None);
    }

    #[test]
    fn the_attitude_is_recovered_from_points() {
        let (truth, io) = camera();
        let points: Vec<(Vector3<f64>, Vector2<f64>)> = [
            Vector3::new(1.0, 0.5, 40.0),
            Vector3::new(-6.0, 3.0, 42.0),
            Vector3::new(5.0, -4.0, 38.0),
        ]
        .iter()
        .map(|q| {
            let x = truth.r_ec.transpose() * q + truth.centre;
            (x, truth.project(&io, &x).expect("in front"))
        })
        .collect();
        // A compass 1.5° off in one axis and 0.8° in another.
        let off = turned(&truth, &Vector3::new(0.026, -0.014, 0.01));
        let (fixed, rms) = refine_attitude(&off, &io, &points).expect("converges");
        assert!(rms < 1e-6, "{rms}");
        let e = crate::bundle::rotation::error(&truth.r_ec, &fixed.r_ec);
        assert!(e.norm() < 1e-9, "{e}");
    }
}
