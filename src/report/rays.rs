//! Per-point ray geometry for the points table: how many rays measured a point, how many
//! the adjustment left out, and the widest angle between two of its rays. A point seen only along
//! nearly parallel rays is fixed in depth by little more than its σ say.

use crate::bundle::problem::Network;

/// One point's rays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RayGeometry {
    /// Image observations the adjustment used.
    pub(crate) rays: usize,
    /// Image observations left out (data snooping, or a dropped photo).
    pub(crate) unused: usize,
    /// The largest angle between two used rays [deg]; 0 with fewer than two.
    pub(crate) max_angle_deg: f64,
}

/// Below this widest intersection angle a point is flagged as weakly intersected.
pub(crate) const WEAK_ANGLE_DEG: f64 = 10.0;

/// The ray geometry of every point of `net`, by point index.
pub(crate) fn geometry(net: &Network) -> Vec<RayGeometry> {
    let mut directions: Vec<Vec<nalgebra::Vector3<f64>>> = vec![Vec::new(); net.points.len()];
    let mut unused = vec![0usize; net.points.len()];
    for o in &net.image {
        let (Some(point), Some(photo)) = (net.points.get(o.point), net.photos.get(o.photo)) else {
            continue;
        };
        if !(o.active && photo.active) {
            unused[o.point] += 1;
            continue;
        }
        let Some(camera) = net.cameras.get(photo.camera) else {
            continue;
        };
        let ray = photo.perspective_centre(&camera.lever_arm) - point.position;
        if let Some(unit) = ray.try_normalize(1e-12) {
            directions[o.point].push(unit);
        }
    }
    directions
        .iter()
        .zip(unused)
        .map(|(d, unused)| RayGeometry {
            rays: d.len(),
            unused,
            max_angle_deg: widest_angle(d).to_degrees(),
        })
        .collect()
}

/// The largest angle between two unit vectors of `d` [rad].
fn widest_angle(d: &[nalgebra::Vector3<f64>]) -> f64 {
    let mut widest = 0.0f64;
    for (i, a) in d.iter().enumerate() {
        for b in &d[i + 1..] {
            // atan2(|a×b|, a·b) keeps its precision at small and at right angles, as acos does not.
            widest = widest.max(a.cross(b).norm().atan2(a.dot(b)));
        }
    }
    widest
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn widest_angle_of_three_rays() {
        let d = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(-1.0, 1.0, 0.0).normalize(),
        ];
        assert!((widest_angle(&d).to_degrees() - 135.0).abs() < 1e-12);
        assert_eq!(widest_angle(&d[..1]), 0.0);
        assert_eq!(widest_angle(&[]), 0.0);
    }
}
