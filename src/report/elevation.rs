//! Elevation view along the walk, so that heights are seen as the plan view shows positions: each
//! point is drawn at its chainage — the distance along the perspective-centre track to the point's
//! foot on it — and its height, with a 95 % bar of its σ up, exaggerated as the plan view's
//! ellipses are.

use super::ReportData;
use super::svg::{K95_1D, PLOT_W, Plot, exaggeration_for, extent, role_marker};

/// Chainage [m] of the foot of (x, y) on the polyline `track`, and the offset from it [m].
pub(crate) fn chainage(track: &[(f64, f64)], (x, y): (f64, f64)) -> (f64, f64) {
    let mut best = (0.0, f64::INFINITY);
    let mut start = 0.0;
    for seg in track.windows(2) {
        let ((ax, ay), (bx, by)) = (seg[0], seg[1]);
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((x - ax) * dx + (y - ay) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (fx, fy) = (ax + t * dx, ay + t * dy);
        let off = (x - fx).hypot(y - fy);
        if off < best.1 {
            best = (start + t * len2.sqrt(), off);
        }
        start += len2.sqrt();
    }
    best
}

/// The elevation view and its bar exaggeration, or None without a walk (fewer than two
/// perspective centres apart).
pub(crate) fn elevation_view(d: &ReportData) -> Option<(String, f64)> {
    let track: Vec<(f64, f64)> = d.photos.iter().map(|p| (p.enu.x, p.enu.y)).collect();
    // The photos' own chainage is the distance walked (a loop passes near its start again).
    let along: Vec<f64> = std::iter::once(0.0)
        .chain(track.windows(2).scan(0.0, |s, w| {
            *s += (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            Some(*s)
        }))
        .collect();
    let length = along.last().copied().unwrap_or(0.0);
    if track.len() < 2 || length.is_nan() || length <= 0.0 || d.points.is_empty() {
        return None;
    }
    let points: Vec<(f64, f64)> = d
        .points
        .iter()
        .map(|q| chainage(&track, (q.enu.x, q.enu.y)))
        .collect();
    let xr = extent(points.iter().map(|p| p.0).chain(along.iter().copied()));
    let zr = extent(
        d.points
            .iter()
            .map(|q| q.enu.z)
            .chain(d.photos.iter().map(|p| p.enu.z)),
    );
    let mut p = Plot::new(PLOT_W, 340.0, xr, zr, false);
    let largest = d.points.iter().map(|q| q.su_m * K95_1D).fold(0.0, f64::max);
    let exaggeration = exaggeration_for(largest, p.scale_y());
    let walk: Vec<(f64, f64)> = along
        .iter()
        .zip(&d.photos)
        .map(|(s, ph)| (*s, ph.enu.z))
        .collect();
    p.polyline(&walk, "stroke:#999;stroke-dasharray:4 3");
    for ((s, z), ph) in walk.iter().zip(&d.photos) {
        p.circle(*s, *z, 3.0, "fill:#fff;stroke:#555", &ph.id);
    }
    for (q, &(s, off)) in d.points.iter().zip(&points) {
        let half = q.su_m * K95_1D * exaggeration;
        p.line(
            s,
            q.enu.z - half,
            s,
            q.enu.z + half,
            "stroke:#ff7f0e;stroke-width:2",
        );
        let title = format!(
            "point {} ({}): height {:.3} m, σ up {:.1} mm, {:.1} m from the walk",
            q.id,
            q.role.name(),
            q.enu.z,
            q.su_m * 1e3,
            off
        );
        role_marker(&mut p, q.role, s, q.enu.z, &title);
    }
    let labels: Vec<(f64, f64, &str)> = d
        .points
        .iter()
        .zip(&points)
        .map(|(q, &(s, _))| (s, q.enu.z, q.id.as_str()))
        .collect();
    p.labels(&labels, "font-size:11px");
    let svg = p.finish(
        "distance along the walk [m]",
        d.plan_axes.2,
        "elevation view along the walk with height error bars",
    );
    Some((svg, exaggeration))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chainage_is_the_distance_to_the_foot_along_the_track() {
        // An L-shaped walk: 10 m east, then 5 m north.
        let track = [(0.0, 0.0), (10.0, 0.0), (10.0, 5.0)];
        let (s, off) = chainage(&track, (4.0, 2.0));
        assert!((s - 4.0).abs() < 1e-12 && (off - 2.0).abs() < 1e-12);
        let (s, off) = chainage(&track, (13.0, 3.0));
        assert!((s - 13.0).abs() < 1e-12 && (off - 3.0).abs() < 1e-12);
        // Behind the start: the foot is the start itself.
        let (s, off) = chainage(&track, (-3.0, -4.0));
        assert!(s.abs() < 1e-12 && (off - 5.0).abs() < 1e-12);
    }
}
