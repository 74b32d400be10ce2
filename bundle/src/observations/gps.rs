//! GPS antenna positions as parameter observations `0 = r_GPS − r̂_GPS` (bundle.md §3.2, thesis 3.19,
//! 3.20). The lever arm enters through the image rows (3.18), so this row observes the antenna directly,
//! plus its session's GNSS offset when one is estimated ([`crate::problem::GnssOffset`]).

use nalgebra::{Matrix3, Vector3};

use super::{Kind, Row};
use crate::params::Layout;
use crate::problem::Network;

/// The row of photo `i`, or `None` without an (active) observation or unknown position.
pub(crate) fn linearise(net: &Network, layout: &Layout, i: usize) -> Option<Row> {
    let photo = &net.photos[i];
    let gps = photo.gps.as_ref()?;
    let col = layout.photo_position[i]?;
    let mut row = Row::with_components(Kind::Gps(i), &gps.covariance, gps.active, 3)?;
    let offset = gps
        .offset
        .map_or(Vector3::zeros(), |s| net.gnss_offsets[s].value);
    row.set_misclosure(&(photo.position + offset - gps.position));
    row.add_block(col, &Matrix3::identity(), 3);
    if let Some(c) = gps.offset.and_then(|s| layout.gnss_offset[s]) {
        row.add_block(c, &Matrix3::identity(), 3);
    }
    Some(row)
}
