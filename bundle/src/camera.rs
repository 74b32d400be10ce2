//! The extended collinearity model with Brown–Conrady distortion (bundle.md §2.1, thesis 2.20–2.22, 3.1,
//! 3.18) and its analytic Jacobians (§3.1).
//!
//! It is the *backward* model: the correction δ is evaluated at the measured coordinates, so the
//! prediction is `f = (x_o − δx − c·q1/q3, y_o − δy − c·q2/q3)` with `q = R(X − p) + a`.

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};

/// Interior-orientation parameter names, in the order of [`Interior::values`].
pub const IO_NAMES: [&str; 10] = ["c", "xo", "yo", "k1", "k2", "k3", "p1", "p2", "b1", "b2"];
pub const C: usize = 0;
pub const XO: usize = 1;
pub const YO: usize = 2;
pub const K1: usize = 3;
pub const K2: usize = 4;
pub const K3: usize = 5;
pub const P1: usize = 6;
pub const P2: usize = 7;
pub(crate) const B1: usize = 8;
pub(crate) const B2: usize = 9;

/// Interior orientation: c, x_o, y_o [px], k1–k3 [px⁻², px⁻⁴, px⁻⁶], p1, p2 [px⁻¹], b1, b2 (§2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interior {
    pub values: [f64; 10],
}

impl Interior {
    /// A distortion-free camera.
    pub fn ideal(c: f64, xo: f64, yo: f64) -> Self {
        let mut values = [0.0; 10];
        values[C] = c;
        values[XO] = xo;
        values[YO] = yo;
        Interior { values }
    }

    /// `k1r² + k2r⁴ + k3r⁶` at `r² = r2`: the radial term of (2.21), δr = r × this.
    fn radial_factor(&self, r2: f64) -> f64 {
        let v = &self.values;
        r2 * (v[K1] + r2 * (v[K2] + r2 * v[K3]))
    }

    /// The radial distortion δr [px] at `r` px from the principal point (the thesis' fig. 6.1 profile).
    pub fn radial_distortion(&self, r: f64) -> f64 {
        r * self.radial_factor(r * r)
    }

    /// The ideal image direction (right, down) = (−q1/q3, −q2/q3) of the measured pixel (u, v):
    /// (2.22) solved for q/q3 with the correction at the measured pixel. The model other
    /// conventions (COLMAP, PhotoModeler) are refitted to.
    pub fn ideal_direction(&self, u: f64, v: f64) -> (f64, f64) {
        let (xb, yb) = (u - self.values[XO], v - self.values[YO]);
        let d = self.distortion(xb, yb);
        let c = self.values[C];
        ((xb + d.x) / c, (yb + d.y) / c)
    }

    /// The distortion correction `(δx, δy)` (2.21) at reduced coordinates (x̄, ȳ).
    pub fn distortion(&self, xb: f64, yb: f64) -> Vector2<f64> {
        let v = &self.values;
        let r2 = xb * xb + yb * yb;
        let radial = self.radial_factor(r2);
        Vector2::new(
            xb * radial
                + v[P1] * (r2 + 2.0 * xb * xb)
                + 2.0 * v[P2] * xb * yb
                + v[B1] * xb
                + v[B2] * yb,
            yb * radial + v[P2] * (r2 + 2.0 * yb * yb) + 2.0 * v[P1] * xb * yb,
        )
    }

    /// `∂δ/∂(x̄, ȳ)` as `[[∂δx/∂x̄, ∂δx/∂ȳ], [∂δy/∂x̄, ∂δy/∂ȳ]]`.
    fn distortion_gradient(&self, xb: f64, yb: f64) -> [[f64; 2]; 2] {
        let v = &self.values;
        let r2 = xb * xb + yb * yb;
        let (k1, k2, k3, p1, p2) = (v[K1], v[K2], v[K3], v[P1], v[P2]);
        let radial = r2 * (k1 + r2 * (k2 + r2 * k3));
        // d(radial)/dr² · 2 = 2(k1 + 2k2r² + 3k3r⁴)
        let dr = 2.0 * (k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3));
        [
            [
                radial + xb * xb * dr + 6.0 * p1 * xb + 2.0 * p2 * yb + v[B1],
                xb * yb * dr + 2.0 * p1 * yb + 2.0 * p2 * xb + v[B2],
            ],
            [
                xb * yb * dr + 2.0 * p2 * xb + 2.0 * p1 * yb,
                radial + yb * yb * dr + 6.0 * p2 * yb + 2.0 * p1 * xb,
            ],
        ]
    }
}

/// Geometry of one ray: the camera-frame vector `q` and the prediction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projection {
    pub(crate) q: Vector3<f64>,
    pub(crate) predicted: Vector2<f64>,
}

/// Prediction `f` of a measured image point `uv` (2.22). `q3 ≤ 0` (behind the camera) is the caller's
/// to handle (§2.1); the value is still returned.
pub(crate) fn project(
    io: &Interior,
    r: &Matrix3<f64>,
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    x: &Vector3<f64>,
    uv: &Vector2<f64>,
) -> Projection {
    let q = r * (x - p) + a;
    let c = io.values[C];
    let (xb, yb) = (uv.x - io.values[XO], uv.y - io.values[YO]);
    let d = io.distortion(xb, yb);
    Projection {
        q,
        predicted: Vector2::new(
            io.values[XO] - d.x - c * q.x / q.z,
            io.values[YO] - d.y - c * q.y / q.z,
        ),
    }
}

/// Jacobians of the image-point prediction (§3.1).
#[derive(Debug, Clone)]
pub(crate) struct ImageJacobian {
    pub(crate) projection: Projection,
    pub(crate) point: Matrix2x3<f64>,
    pub(crate) position: Matrix2x3<f64>,
    /// With respect to the rotation update `R ← R exp([δ]×)`.
    pub(crate) rotation: Matrix2x3<f64>,
    pub(crate) lever_arm: Matrix2x3<f64>,
    /// Columns in [`IO_NAMES`] order.
    pub(crate) interior: [[f64; 2]; 10],
}

/// The prediction and all its Jacobians.
pub(crate) fn linearise(
    io: &Interior,
    r: &Matrix3<f64>,
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    x: &Vector3<f64>,
    uv: &Vector2<f64>,
) -> ImageJacobian {
    let projection = project(io, r, p, a, x, uv);
    let q = projection.q;
    let c = io.values[C];
    let iz = 1.0 / q.z;
    // ∂f/∂q = −(c/q3)[[1,0,−q1/q3],[0,1,−q2/q3]]
    let dfdq = Matrix2x3::new(1.0, 0.0, -q.x * iz, 0.0, 1.0, -q.y * iz) * (-c * iz);
    let d = x - p;
    let point = dfdq * r;
    let rotation = -(dfdq * r * crate::rotation::skew(&d));
    let (xb, yb) = (uv.x - io.values[XO], uv.y - io.values[YO]);
    let g = io.distortion_gradient(xb, yb);
    let r2 = xb * xb + yb * yb;
    let mut interior = [[0.0; 2]; 10];
    interior[C] = [-q.x * iz, -q.y * iz];
    // x̄ = u − x_o, so ∂(−δ)/∂x_o = +∂δ/∂x̄.
    interior[XO] = [1.0 + g[0][0], g[1][0]];
    interior[YO] = [g[0][1], 1.0 + g[1][1]];
    interior[K1] = [-xb * r2, -yb * r2];
    interior[K2] = [-xb * r2 * r2, -yb * r2 * r2];
    interior[K3] = [-xb * r2 * r2 * r2, -yb * r2 * r2 * r2];
    interior[P1] = [-(r2 + 2.0 * xb * xb), -2.0 * xb * yb];
    interior[P2] = [-2.0 * xb * yb, -(r2 + 2.0 * yb * yb)];
    interior[B1] = [-xb, 0.0];
    interior[B2] = [-yb, 0.0];
    ImageJacobian {
        projection,
        point,
        position: -point,
        rotation,
        lever_arm: dfdq,
        interior,
    }
}

/// Invert the backward model exactly: the measured `uv` whose corrected ray is `q` (the simulator's
/// requirement in §2.1, iterated to 1e-10 px). `None` if the point is behind the camera or the iteration
/// does not settle.
/// Pixels on a regular grid over a `width` × `height` frame, about `step_px` apart, corners and
/// edges included: where one camera model is refitted to another.
pub fn frame_grid(width: u32, height: u32, step_px: f64) -> Vec<(f64, f64)> {
    let (w, h) = (f64::from(width), f64::from(height));
    let (nu, nv) = ((w / step_px).ceil() as usize, (h / step_px).ceil() as usize);
    (0..=nv)
        .flat_map(|j| (0..=nu).map(move |i| (w * i as f64 / nu as f64, h * j as f64 / nv as f64)))
        .collect()
}

pub fn image_of(io: &Interior, q: &Vector3<f64>) -> Option<Vector2<f64>> {
    if q.z <= 0.0 {
        return None;
    }
    let c = io.values[C];
    let ideal = Vector2::new(io.values[XO] - c * q.x / q.z, io.values[YO] - c * q.y / q.z);
    let mut uv = ideal;
    for _ in 0..100 {
        let d = io.distortion(uv.x - io.values[XO], uv.y - io.values[YO]);
        let next = ideal - d;
        if (next - uv).amax() < 1e-10 {
            return Some(next);
        }
        uv = next;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation;

    fn camera() -> Interior {
        Interior {
            values: [
                1702.4, 765.2, 509.8, 3.74e-8, -2.53e-14, 1e-20, 2e-7, -3e-7, 1e-4, -2e-4,
            ],
        }
    }

    #[test]
    fn level_camera_looking_north_projects_as_bundle_md_1() {
        // In the local level at the camera, a level camera looking north has R_M^c = P_b^c.
        let io = Interior::ideal(1000.0, 768.0, 512.0);
        let r = rotation::nominal_mount();
        let z = Vector3::zeros();
        let uv = |x: Vector3<f64>| image_of(&io, &(r * x)).expect("in front");
        let n = uv(Vector3::new(0.0, 10.0, 0.0));
        assert!((n - Vector2::new(768.0, 512.0)).amax() < 1e-9);
        let ne = uv(Vector3::new(1.0, 10.0, 0.0));
        assert!((ne.x - (768.0 + 0.1 * 1000.0)).abs() < 1e-9);
        let nu = uv(Vector3::new(0.0, 10.0, 1.0));
        assert!((nu.y - (512.0 - 0.1 * 1000.0)).abs() < 1e-9);
        let f = project(&io, &r, &z, &z, &Vector3::new(1.0, 10.0, 0.0), &ne);
        assert!((f.predicted - ne).amax() < 1e-9);
    }

    #[test]
    fn inverse_model_round_trips() {
        let io = camera();
        let q = Vector3::new(-3.0, 2.0, 10.0);
        let uv = image_of(&io, &q).expect("converges");
        let f = project(
            &io,
            &Matrix3::identity(),
            &Vector3::zeros(),
            &q,
            &Vector3::zeros(),
            &uv,
        );
        assert!(
            (f.predicted - uv).amax() < 1e-9,
            "{:?} {:?}",
            f.predicted,
            uv
        );
    }

    #[test]
    fn jacobians_match_central_differences() {
        let io = camera();
        let r = rotation::from_opk(0.3, -0.2, 1.1);
        let p = Vector3::new(1.0, -2.0, 0.5);
        let a = Vector3::new(0.02, 0.45, -0.1);
        let x = r.transpose() * Vector3::new(3.0, -2.0, 25.0) + p;
        let uv = Vector2::new(1200.0, 150.0);
        let j = linearise(&io, &r, &p, &a, &x, &uv);
        let f = |io: &Interior,
                 r: &Matrix3<f64>,
                 p: &Vector3<f64>,
                 a: &Vector3<f64>,
                 x: &Vector3<f64>| { project(io, r, p, a, x, &uv).predicted };
        let check = |num: Vector2<f64>, ana: [f64; 2], what: &str| {
            for k in 0..2 {
                let tol = 1e-6 * (1.0 + ana[k].abs()) + 1e-6 * num[k].abs();
                assert!(
                    (num[k] - ana[k]).abs() <= tol,
                    "{what}[{k}]: {} vs {}",
                    num[k],
                    ana[k]
                );
            }
        };
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1e-5;
            check(
                (f(&io, &r, &p, &a, &(x + e)) - f(&io, &r, &p, &a, &(x - e))) / 2e-5,
                [j.point[(0, k)], j.point[(1, k)]],
                "point",
            );
            check(
                (f(&io, &r, &(p + e), &a, &x) - f(&io, &r, &(p - e), &a, &x)) / 2e-5,
                [j.position[(0, k)], j.position[(1, k)]],
                "position",
            );
            check(
                (f(&io, &r, &p, &(a + e), &x) - f(&io, &r, &p, &(a - e), &x)) / 2e-5,
                [j.lever_arm[(0, k)], j.lever_arm[(1, k)]],
                "lever arm",
            );
            let (rp, rm) = (r * rotation::exp(&e), r * rotation::exp(&-e));
            check(
                (f(&io, &rp, &p, &a, &x) - f(&io, &rm, &p, &a, &x)) / 2e-5,
                [j.rotation[(0, k)], j.rotation[(1, k)]],
                "rotation",
            );
        }
        for k in 0..10 {
            let h = 1e-6 * io.values[k].abs().max(1e-12);
            let (mut up, mut dn) = (io, io);
            up.values[k] += h;
            dn.values[k] -= h;
            check(
                (f(&up, &r, &p, &a, &x) - f(&dn, &r, &p, &a, &x)) / (2.0 * h),
                j.interior[k],
                IO_NAMES[k],
            );
        }
    }
}
