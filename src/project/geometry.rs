//! Geometry aids of the picker, once exterior orientations exist: the epipolar line of an
//! image point in another photo, and the back-projection of object points. Both go through the bundle
//! engine's camera model (bundle.md §2.1, `bundle::camera`), distortion included, so an epipolar line
//! is a slightly curved polyline and a back-projected point lands where `packmap adjust` predicts it.

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::bundle::camera::{Interior, image_of};
use crate::bundle::rotation::{from_opk, from_roll_pitch_yaw};
use crate::geodesy::{ecef_to_enu_rad, geodetic_to_ecef_rad};

/// The exterior orientation of one photo in ECEF.
#[derive(Debug, Clone, PartialEq)]
pub struct Orientation {
    pub photo: String,
    /// ECEF → camera frame (bundle.md §1).
    pub r_ec: Matrix3<f64>,
    /// The perspective centre (ECEF, m).
    pub centre: Vector3<f64>,
}

impl Orientation {
    /// From an antenna position and a compass attitude (an `exposures.csv` row), the lever arm and
    /// the boresight: `R_E^c = R_b^c R_ll^b R_CT^{l}` with yaw = −azimuth, the local level taken at the
    /// antenna (bundle.md §1, §3.3), and the centre `r_c = p − R_E^cᵀ a` from `q = R(X − p) + a` (§2.1).
    pub fn from_antenna_attitude(
        photo: &str,
        lat_deg: f64,
        lon_deg: f64,
        h_m: f64,
        roll_pitch_azimuth_deg: [f64; 3],
        lever_arm: [f64; 3],
        boresight_deg: [f64; 3],
    ) -> Self {
        let [roll, pitch, az] = roll_pitch_azimuth_deg.map(f64::to_radians);
        let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
        let [bo, bp, bk] = boresight_deg.map(f64::to_radians);
        let r_ec = from_opk(bo, bp, bk)
            * from_roll_pitch_yaw(roll, pitch, -az)
            * ecef_to_enu_rad(lat, lon);
        let antenna = geodetic_to_ecef_rad(lat, lon, h_m);
        Orientation {
            photo: photo.to_string(),
            centre: antenna - r_ec.transpose() * Vector3::from(lever_arm),
            r_ec,
        }
    }

    /// The ray direction (ECEF, unit) of the measured image point `uv`: the corrected image vector
    /// `(−(x̄ + δx), −(ȳ + δy), c)` of bundle.md §2.1, rotated out of the camera frame.
    pub(crate) fn ray(&self, io: &Interior, uv: Vector2<f64>) -> Vector3<f64> {
        let v = &io.values;
        let (xb, yb) = (uv.x - v[1], uv.y - v[2]);
        let d = io.distortion(xb, yb);
        (self.r_ec.transpose() * Vector3::new(-(xb + d.x), -(yb + d.y), v[0])).normalize()
    }

    /// Where the object point `x` (ECEF) appears in this photo; `None` behind the camera.
    pub fn project(&self, io: &Interior, x: &Vector3<f64>) -> Option<Vector2<f64>> {
        image_of(io, &(self.r_ec * (x - self.centre)))
    }
}

/// The epipolar curve in photo `b` of the point `uv` measured in photo `a`: the images of the points of
/// `a`'s ray from `near_m` to infinity, as polylines (split where the curve leaves the `width`×`height`
/// frame, with a margin) with vertices at most about `step_px` apart.
#[allow(clippy::too_many_arguments)]
pub fn epipolar(
    a: &Orientation,
    io_a: &Interior,
    uv: Vector2<f64>,
    b: &Orientation,
    io_b: &Interior,
    width: f64,
    height: f64,
    near_m: f64,
    step_px: f64,
) -> Vec<Vec<[f64; 2]>> {
    let dir = a.ray(io_a, uv);
    let margin = 0.1 * width.max(height);
    let inside = |p: &Vector2<f64>| {
        p.x >= -margin && p.y >= -margin && p.x <= width + margin && p.y <= height + margin
    };
    // The image of the ray point at depth e^s. Coarse samples equally spaced in log-depth, each
    // interval bisected until its image is shorter than `step_px` (the image of a ray is a projective
    // function of the depth, so steps in log-depth shrink the image steps evenly far away).
    let at = |s: f64| {
        b.project(io_b, &(a.centre + dir * s.exp()))
            .filter(|p| inside(p))
    };
    let (s0, s1) = (near_m.max(1e-3).ln(), 1e7_f64.ln());
    const COARSE: usize = 256;
    const MAX_DEPTH: u32 = 16;
    let mut samples: Vec<(f64, Option<Vector2<f64>>)> = (0..=COARSE)
        .map(|k| {
            let s = s0 + (s1 - s0) * k as f64 / COARSE as f64;
            (s, at(s))
        })
        .collect();
    // The vanishing point closes the far end: the image of the ray's direction itself.
    samples.push((
        f64::INFINITY,
        image_of(io_b, &(b.r_ec * dir)).filter(|p| inside(p)),
    ));
    let mut lines: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    let mut flush = |current: &mut Vec<[f64; 2]>| {
        if current.len() >= 2 {
            lines.push(std::mem::take(current));
        } else {
            current.clear();
        }
    };
    for pair in samples.windows(2) {
        let ((sa, pa), (sb, pb)) = (pair[0], pair[1]);
        match (pa, pb) {
            (Some(pa), Some(pb)) => {
                if current.is_empty() {
                    current.push([pa.x, pa.y]);
                }
                let mut stack = vec![(sa, pa, sb, pb, 0u32)];
                // Depth-first, left half first, so the vertices come out in order.
                while let Some((sa, pa, sb, pb, depth)) = stack.pop() {
                    let split = (pb - pa).norm() > step_px && depth < MAX_DEPTH && sb.is_finite();
                    let mid = if split { at(0.5 * (sa + sb)) } else { None };
                    match mid {
                        Some(pm) => {
                            let sm = 0.5 * (sa + sb);
                            stack.push((sm, pm, sb, pb, depth + 1));
                            stack.push((sa, pa, sm, pm, depth + 1));
                        }
                        None => current.push([pb.x, pb.y]),
                    }
                }
            }
            _ => flush(&mut current),
        }
    }
    flush(&mut current);
    lines
}

/// Distance from `p` to a polyline.
pub fn distance_to_polyline(p: [f64; 2], line: &[[f64; 2]]) -> f64 {
    let mut best = f64::INFINITY;
    for w in line.windows(2) {
        let (a, b) = (Vector2::from(w[0]), Vector2::from(w[1]));
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 {
            ((Vector2::from(p) - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((a + ab * t - Vector2::from(p)).norm());
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_mount_level_camera_looks_north() {
        // bundle.md §1: a level camera looking north has R_M^c = P_b^c in the local level, so a point
        // 10 m north projects to the principal point.
        let io = Interior::ideal(1000.0, 768.0, 512.0);
        let o = Orientation::from_antenna_attitude(
            "A",
            51.08,
            -114.13,
            1100.0,
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            crate::bundle::rotation::NOMINAL_BORESIGHT_DEG,
        );
        let enu = ecef_to_enu_rad(51.08f64.to_radians(), (-114.13f64).to_radians());
        let north = o.centre + enu.transpose() * Vector3::new(0.0, 10.0, 0.0);
        let uv = o.project(&io, &north).expect("in front");
        assert!((uv - Vector2::new(768.0, 512.0)).amax() < 1e-6, "{uv:?}");
        let ray = o.ray(&io, Vector2::new(768.0, 512.0));
        assert!((ray - (north - o.centre).normalize()).amax() < 1e-9);
    }
}
