//! Image point rows (bundle.md §3.1): the extended collinearity of §2.1, weight 1/σ².

use nalgebra::{Matrix3, Vector3};

use super::{Kind, Row};
use crate::camera;
use crate::params::Layout;
use crate::problem::Network;

/// Outcome of linearising one image observation.
pub(crate) enum ImageRow {
    Row(Box<Row>),
    /// `q3 ≤ 0`: the ray is dropped through §7.6.
    BehindCamera,
    /// Photo or point inactive (dropped) or the observation itself rejected.
    Inactive,
}

pub(crate) fn linearise(net: &Network, layout: &Layout, k: usize) -> ImageRow {
    let obs = &net.image[k];
    let (photo, point) = (&net.photos[obs.photo], &net.points[obs.point]);
    if !obs.active || !photo.active || !point.active {
        return ImageRow::Inactive;
    }
    let cam = &net.cameras[photo.camera];
    let j = camera::linearise(
        &cam.interior,
        &photo.rotation,
        &photo.position,
        &cam.lever_arm,
        &point.position,
        &obs.uv,
    );
    if j.projection.q.z <= 0.0 {
        return ImageRow::BehindCamera;
    }
    let var = obs.sigma * obs.sigma;
    let cov = Matrix3::new(var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, 1.0);
    let Some(mut row) = Row::with_components(Kind::Image(k), &cov, [true, true, false], 2) else {
        return ImageRow::Inactive;
    };
    let w = j.projection.predicted - obs.uv;
    row.set_misclosure(&Vector3::new(w.x, w.y, 0.0));
    let pad = |m: &nalgebra::Matrix2x3<f64>| {
        let mut b = Matrix3::zeros();
        b.fixed_view_mut::<2, 3>(0, 0).copy_from(m);
        b
    };
    if let Some(p) = layout.point[obs.point] {
        row.set_point_jacobian(p, &pad(&j.point));
    }
    if let Some(c) = layout.reduced_point[obs.point] {
        row.add_block(c, &pad(&j.point), 3);
    }
    if let Some(c) = layout.photo_position[obs.photo] {
        row.add_block(c, &pad(&j.position), 3);
    }
    if let Some(c) = layout.photo_rotation[obs.photo] {
        row.add_block(c, &pad(&j.rotation), 3);
    }
    if let Some(c) = layout.lever_arm[photo.camera] {
        row.add_block(c, &pad(&j.lever_arm), 3);
    }
    for (n, col) in layout.interior[photo.camera].iter().enumerate() {
        if let Some(c) = col {
            let b = Matrix3::new(
                j.interior[n][0],
                0.0,
                0.0,
                j.interior[n][1],
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
            );
            row.add_block(*c, &b, 1);
        }
    }
    ImageRow::Row(Box::new(row))
}
