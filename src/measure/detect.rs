//! Detection: every target-like blob of a photo, light-on-dark and dark-on-light, centred by the
//! picker's own centring (`imaging::centring`: moment-preserving edges and an ellipse fit).
//!
//! A pixel is a candidate when it stands out from its neighbourhood — its level differs from the mean
//! of a square window around it by more than a contrast threshold — so uneven exposure (vignetting, a
//! facade lit from one side) moves the threshold with the light. Candidate pixels are grouped into
//! 4-connected regions; a region of a size and shape a target can have seeds the centring at its
//! centroid, and what the centring refuses (a ring, a stripe, a cut target) is counted by reason.

use std::collections::BTreeMap;

use crate::imaging::centring::{self, Centre, Polarity};
use crate::imaging::raster::Gray;

/// Limits of the detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DetectOptions {
    /// The largest target diameter looked for (px); the background window is twice as wide.
    pub(crate) max_diameter_px: f64,
    /// The smallest step between a target pixel and its neighbourhood's mean (share of full scale).
    pub(crate) min_step: f64,
    /// Which polarities are looked for.
    pub(crate) polarities: [Option<Polarity>; 2],
}

impl Default for DetectOptions {
    fn default() -> Self {
        DetectOptions {
            max_diameter_px: 60.0,
            min_step: 0.12,
            polarities: [Some(Polarity::Light), Some(Polarity::Dark)],
        }
    }
}

/// One centred target in one photo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Detection {
    pub(crate) centre: Centre,
    /// In [0, 1]: the axis ratio times how far the edge fit's σ0 is below the centring's limit. A
    /// round, cleanly edged disc scores near 1.
    pub(crate) quality: f64,
}

impl Detection {
    pub(crate) fn uv(&self) -> nalgebra::Vector2<f64> {
        nalgebra::Vector2::new(self.centre.x, self.centre.y)
    }

    /// The larger of the centre's two σ (px).
    pub(crate) fn sigma_px(&self) -> f64 {
        self.centre.sigma_x.max(self.centre.sigma_y)
    }
}

/// What a photo gave.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PhotoDetections {
    pub(crate) detections: Vec<Detection>,
    /// Blobs the centring refused, by reason (its message without the numbers).
    pub(crate) refused: BTreeMap<String, usize>,
}

/// Summed-area table of the levels, for window means in constant time.
struct Integral {
    w: usize,
    sums: Vec<f64>,
}

impl Integral {
    fn new(img: &Gray) -> Self {
        let (w, h) = (img.width, img.height);
        let mut sums = vec![0.0; (w + 1) * (h + 1)];
        for j in 0..h {
            let mut row = 0.0;
            for i in 0..w {
                row += f64::from(img.data[j * w + i]);
                sums[(j + 1) * (w + 1) + i + 1] = sums[j * (w + 1) + i + 1] + row;
            }
        }
        Integral { w, sums }
    }

    /// Mean over pixels [i0, i1) × [j0, j1).
    fn mean(&self, i0: usize, j0: usize, i1: usize, j1: usize) -> f64 {
        let s = |i: usize, j: usize| self.sums[j * (self.w + 1) + i];
        let n = ((i1 - i0) * (j1 - j0)).max(1) as f64;
        (s(i1, j1) - s(i0, j1) - s(i1, j0) + s(i0, j0)) / n
    }
}

/// The candidate mask of one polarity: pixels brighter (light) or darker (dark) than their window's
/// mean by `min_step`.
fn candidates(img: &Gray, sat: &Integral, half: usize, min_step: f64, p: Polarity) -> Vec<bool> {
    let (w, h) = (img.width, img.height);
    let mut mask = vec![false; w * h];
    for j in 0..h {
        for i in 0..w {
            mask[j * w + i] = stands_out(img, sat, half, min_step, p, i, j);
        }
    }
    mask
}

/// Whether pixel (i, j) differs from its window's mean by `min_step` in the polarity's direction.
fn stands_out(
    img: &Gray,
    sat: &Integral,
    half: usize,
    min_step: f64,
    p: Polarity,
    i: usize,
    j: usize,
) -> bool {
    let (w, h) = (img.width, img.height);
    let (j0, j1) = (j.saturating_sub(half), (j + half + 1).min(h));
    let (i0, i1) = (i.saturating_sub(half), (i + half + 1).min(w));
    let step = f64::from(img.data[j * w + i]) - sat.mean(i0, j0, i1, j1);
    match p {
        Polarity::Light => step > min_step,
        Polarity::Dark => -step > min_step,
    }
}

/// A 4-connected region of the mask: its centroid, pixel count and bounding box.
struct Region {
    cx: f64,
    cy: f64,
    area: usize,
    bbox: (usize, usize, usize, usize),
}

/// The regions of `mask` (flood fill with an explicit stack: no recursion depth to overflow).
fn regions(mask: &mut [bool], w: usize, h: usize, max_area: usize) -> Vec<Region> {
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !mask[start] {
            continue;
        }
        mask[start] = false;
        stack.push(start);
        let (mut n, mut su, mut sv) = (0usize, 0.0, 0.0);
        let mut bbox = (usize::MAX, usize::MAX, 0, 0);
        while let Some(k) = stack.pop() {
            let (i, j) = (k % w, k / w);
            n += 1;
            su += i as f64 + 0.5;
            sv += j as f64 + 0.5;
            bbox = (bbox.0.min(i), bbox.1.min(j), bbox.2.max(i), bbox.3.max(j));
            for q in crate::imaging::raster::neighbours4(k, w, h) {
                if mask[q] {
                    mask[q] = false;
                    stack.push(q);
                }
            }
        }
        // A region far larger than a target (sky, a lit wall) is not a candidate; its size is kept
        // out of the per-region work below.
        if n <= max_area {
            out.push(Region {
                cx: su / n as f64,
                cy: sv / n as f64,
                area: n,
                bbox,
            });
        }
    }
    out
}

/// Whether a region has the size and shape of a target's disc: at least a 3 px radius, no wider than
/// the largest diameter, filling most of its bounding box (an ellipse fills π/4 of it; a ring or a
/// stripe far less) and not longer than 4:1.
fn target_like(r: &Region, max_diameter_px: f64) -> bool {
    let (bw, bh) = (
        (r.bbox.2 - r.bbox.0 + 1) as f64,
        (r.bbox.3 - r.bbox.1 + 1) as f64,
    );
    let fill = r.area as f64 / (bw * bh);
    r.area as f64 >= std::f64::consts::PI * 9.0
        && bw.max(bh) <= max_diameter_px
        && fill >= 0.55
        && bw / bh <= 4.0
        && bh / bw <= 4.0
}

/// The refusal's reason without its numbers, to count refusals by kind.
fn reason(e: &centring::Refusal) -> String {
    let text = e.to_string();
    let cut = text.find(['(', ':']).unwrap_or(text.len());
    text[..cut].trim().to_string()
}

/// Detects and centres the targets of one photo.
pub(crate) fn detect(img: &Gray, opt: &DetectOptions) -> PhotoDetections {
    let (w, h) = (img.width, img.height);
    let sat = Integral::new(img);
    let half = opt.max_diameter_px.ceil() as usize;
    let max_area = (opt.max_diameter_px * opt.max_diameter_px) as usize;
    let mut out = PhotoDetections::default();
    for polarity in opt.polarities.into_iter().flatten() {
        let mut mask = candidates(img, &sat, half, opt.min_step, polarity);
        let centring_options = centring::Options {
            search_radius_px: (0.75 * opt.max_diameter_px).max(20.0),
            ..centring::Options::for_polarity(polarity)
        };
        for r in regions(&mut mask, w, h, max_area) {
            // A ring (the card around a disc of the other polarity) has its centroid in its hole.
            let (ci, cj) = (r.cx as usize, r.cy as usize);
            let solid = stands_out(img, &sat, half, opt.min_step, polarity, ci, cj);
            if !solid || !target_like(&r, opt.max_diameter_px) {
                continue;
            }
            match centring::centre(img, r.cx, r.cy, &centring_options) {
                Ok(c) => push_unique(&mut out.detections, c, centring_options.max_sigma0_px),
                Err(e) => *out.refused.entry(reason(&e)).or_default() += 1,
            }
        }
    }
    out.detections.sort_by(|a, b| {
        (a.centre.y, a.centre.x)
            .partial_cmp(&(b.centre.y, b.centre.x))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// Adds a centre unless one within 2 px is there already (two regions of one target, or a target found
/// in both polarities); of two, the better fit stays.
fn push_unique(list: &mut Vec<Detection>, c: Centre, max_sigma0_px: f64) {
    let quality =
        ((c.semi_minor_px / c.semi_major_px) * (1.0 - c.sigma0_px / max_sigma0_px)).clamp(0.0, 1.0);
    let d = Detection { centre: c, quality };
    match list
        .iter_mut()
        .find(|o| (o.centre.x - c.x).hypot(o.centre.y - c.y) < 2.0)
    {
        Some(o) if o.quality < quality => *o = d,
        Some(_) => {}
        None => list.push(d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::centring::ellipse::Ellipse;
    use crate::sim::render::{Degradation, target_image};

    #[test]
    fn finds_one_target_of_each_polarity_where_it_is() {
        for polarity in [Polarity::Light, Polarity::Dark] {
            let e = Ellipse {
                cx: 120.3,
                cy: 80.6,
                a: 11.0,
                b: 9.0,
                theta: 0.4,
            };
            let d = Degradation {
                polarity,
                ..Degradation::default()
            };
            let img = target_image(240, 160, e, &d);
            let found = detect(&img, &DetectOptions::default());
            assert_eq!(found.detections.len(), 1, "{polarity:?}: {found:?}");
            let c = found.detections[0].centre;
            assert!((c.x - 120.3).hypot(c.y - 80.6) < 0.1, "{polarity:?}: {c:?}");
            assert_eq!(c.polarity, polarity);
            assert!(found.detections[0].quality > 0.5);
        }
    }

    #[test]
    fn a_plain_facade_has_no_target() {
        let d = Degradation::default();
        let img = target_image(
            240,
            160,
            Ellipse {
                cx: -500.0,
                cy: -500.0,
                a: 5.0,
                b: 5.0,
                theta: 0.0,
            },
            &d,
        );
        assert!(
            detect(&img, &DetectOptions::default())
                .detections
                .is_empty()
        );
    }
}
