//! Known points (control, check, earlier-measured) found in one photo by back-projection.
//!
//! The navigation predicts where each known point must appear, within an ellipse of a few tens of
//! pixels (a 1° compass azimuth error is 30 px at c = 1700 px). That error is nearly the same shift for
//! every point of the photo, because it is one attitude error; so the points are identified jointly:
//! the shift on which most predictions land on a detection wins (a consensus, as RANSAC's), the
//! photo's attitude is refined on those points, and each known point is then taken only if one
//! detection, and no second one, lies within a few pixels of its refined prediction.

use nalgebra::{Vector2, Vector3};

use super::detect::Detection;
use super::geometry::refine_attitude;
use super::inputs::{KnownPoint, Photo};
use crate::project::geometry::Orientation;

/// What the known points gave in one photo.
#[derive(Debug, Clone)]
pub(crate) struct Identified {
    /// (known point, detection).
    pub(crate) matches: Vec<(usize, usize)>,
    /// Known points predicted in the photo with more than one detection in reach.
    pub(crate) ambiguous: Vec<(usize, Vec<usize>)>,
    /// The attitude refined on the matches, or the navigation's when nothing matched.
    pub(crate) orientation: Orientation,
    pub(crate) refined: bool,
    /// RMS of the matches' residuals after the refinement (px).
    pub(crate) rms_px: f64,
    /// How far from a prediction a detection may be in this photo (px): a few pixels after a
    /// refinement, the navigation's 4σ without one.
    pub(crate) gate_px: f64,
}

/// The σ (px) of a prediction at `depth_m` from the navigation's attitude and position σ.
pub(crate) fn navigation_sigma_px(photo: &Photo, depth_m: f64) -> f64 {
    let c = photo.interior.values[0];
    c * photo.sigma_attitude_rad + c * photo.sigma_position_m / depth_m.max(1.0)
}

/// The nearest and the second-nearest detection to `p`, with their distances.
fn nearest_two(dets: &[Detection], p: &Vector2<f64>) -> (Option<(usize, f64)>, Option<f64>) {
    let (mut first, mut second): (Option<(usize, f64)>, Option<f64>) = (None, None);
    for (k, d) in dets.iter().enumerate() {
        let r = (d.uv() - p).norm();
        match first {
            Some((_, r1)) if r >= r1 => {
                if second.is_none_or(|r2| r < r2) {
                    second = Some(r);
                }
            }
            _ => {
                second = first.map(|(_, r1)| r1);
                first = Some((k, r));
            }
        }
    }
    (first, second)
}

/// A predicted known point: its index, image position and depth.
struct Prediction {
    known: usize,
    uv: Vector2<f64>,
    depth: f64,
}

fn predictions(o: &Orientation, photo: &Photo, known: &[KnownPoint]) -> Vec<Prediction> {
    let (w, h) = (f64::from(photo.width), f64::from(photo.height));
    known
        .iter()
        .enumerate()
        .filter_map(|(k, p)| {
            // A cheap look first (in front, and the distortion-free image within the frame widened by
            // half): the projection inverts the distortion iteratively, and a long walk has many
            // points that a photo does not see.
            let q = o.r_ec * (p.x - o.centre);
            let c = photo.interior.values[0];
            if q.z <= 0.0 || (c * q.x / q.z).abs() > 0.75 * w || (c * q.y / q.z).abs() > 0.75 * h {
                return None;
            }
            let uv = o.project(&photo.interior, &p.x)?;
            let inside = uv.x >= 0.0 && uv.y >= 0.0 && uv.x <= w && uv.y <= h;
            inside.then(|| Prediction {
                known: k,
                uv,
                depth: (o.r_ec * (p.x - o.centre)).z,
            })
        })
        .collect()
}

/// The shift of the predictions that puts most of them on a detection within `reach` px, and those
/// (known, detection) pairs; ties go to the smaller sum of distances.
fn consensus(
    preds: &[Prediction],
    dets: &[Detection],
    gates: &[f64],
    reach: f64,
) -> Vec<(usize, usize)> {
    let mut best: (usize, f64, Vec<(usize, usize)>) = (0, f64::MAX, Vec::new());
    for (p, gate) in preds.iter().zip(gates) {
        for d in dets {
            let t = d.uv() - p.uv;
            if t.norm() > *gate {
                continue;
            }
            let mut pairs = Vec::new();
            let mut cost = 0.0;
            for q in preds {
                if let (Some((k, r)), _) = nearest_two(dets, &(q.uv + t))
                    && r <= reach
                {
                    pairs.push((q.known, k));
                    cost += r;
                }
            }
            if pairs.len() > best.0 || (pairs.len() == best.0 && cost < best.1) {
                best = (pairs.len(), cost, pairs);
            }
        }
    }
    best.2
}

/// The smallest distance between two detections (px); infinite for fewer than two.
fn spacing(dets: &[Detection]) -> f64 {
    let mut s = f64::INFINITY;
    for (a, da) in dets.iter().enumerate() {
        for db in &dets[a + 1..] {
            s = s.min((da.uv() - db.uv()).norm());
        }
    }
    s
}

/// Identifies the known points in one photo from its navigation orientation `nav`.
pub(crate) fn identify(
    photo: &Photo,
    nav: &Orientation,
    dets: &[Detection],
    known: &[KnownPoint],
) -> Identified {
    let preds = predictions(nav, photo, known);
    let gates: Vec<f64> = preds
        .iter()
        .map(|p| 4.0 * navigation_sigma_px(photo, p.depth))
        .collect();
    let unrefined = Identified {
        matches: Vec::new(),
        ambiguous: Vec::new(),
        orientation: nav.clone(),
        refined: false,
        rms_px: 0.0,
        gate_px: 4.0 * navigation_sigma_px(photo, 30.0),
    };
    if preds.is_empty() || dets.is_empty() {
        return unrefined;
    }
    // After the common shift, a point still moves by the attitude error times its distance from the
    // image centre (a roll error turns the image); reach covers 3σ of that, and stays below half the
    // distance between two detections, so that a shift cannot land a point on its neighbour.
    let half_diagonal = 0.5 * f64::from(photo.width).hypot(f64::from(photo.height));
    let reach = (3.0 * photo.sigma_attitude_rad * half_diagonal)
        .max(6.0)
        .min(0.45 * spacing(dets));
    let pairs = consensus(&preds, dets, &gates, reach);
    // One prediction alone is taken only if it is the photo's only one and one detection is in reach.
    let alone = preds.len() == 1
        && dets
            .iter()
            .filter(|d| (d.uv() - preds[0].uv).norm() <= gates[0])
            .count()
            == 1;
    if pairs.len() < 2 && !alone {
        return unrefined;
    }
    let fit = |pairs: &[(usize, usize)]| {
        let pts: Vec<(Vector3<f64>, Vector2<f64>)> = pairs
            .iter()
            .map(|&(k, d)| (known[k].x, dets[d].uv()))
            .collect();
        refine_attitude(nav, &photo.interior, &pts)
    };
    let Some((refined, rms)) = fit(&pairs) else {
        return unrefined;
    };
    let gate = (4.0 * rms + 1.0).max(3.0);
    let (matches, ambiguous) = assign(&predictions(&refined, photo, known), dets, gate);
    let Some((orientation, rms_px)) = fit(&matches) else {
        return unrefined;
    };
    Identified {
        matches,
        ambiguous,
        orientation,
        refined: true,
        rms_px,
        gate_px: (4.0 * rms_px + 1.0).max(3.0),
    }
}

/// Each prediction takes the one detection within `gate`, if no second one is within twice it and no
/// other prediction takes the same detection.
type Assignment = (Vec<(usize, usize)>, Vec<(usize, Vec<usize>)>);

fn assign(preds: &[Prediction], dets: &[Detection], gate: f64) -> Assignment {
    let mut matches = Vec::new();
    let mut ambiguous = Vec::new();
    for p in preds {
        match nearest_two(dets, &p.uv) {
            (Some((d, r)), second) if r <= gate => {
                if second.is_some_and(|r2| r2 <= 2.0 * gate) {
                    let near: Vec<usize> = (0..dets.len())
                        .filter(|&k| (dets[k].uv() - p.uv).norm() <= 2.0 * gate)
                        .collect();
                    ambiguous.push((p.known, near));
                } else {
                    matches.push((p.known, d));
                }
            }
            _ => {}
        }
    }
    let mut taken: Vec<(usize, usize)> = Vec::new();
    for &(k, d) in &matches {
        if matches.iter().filter(|(_, e)| *e == d).count() > 1 {
            ambiguous.push((k, vec![d]));
        } else {
            taken.push((k, d));
        }
    }
    (taken, ambiguous)
}
