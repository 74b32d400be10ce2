//! The approximate target: the bright connected region at the click, found by an Otsu threshold in a
//! window around it. Its centroid and second moments seed the edge search (the thesis' picker also
//! starts from a rough blob before the sub-pixel edges). A dark target is found the same way in the
//! inverted window.

use super::Polarity;
use crate::imaging::raster::Gray;

/// The rough target: centroid, the semi-axes and direction from the second moments, its area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Blob {
    pub(crate) cx: f64,
    pub(crate) cy: f64,
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) theta: f64,
    pub(crate) area: usize,
    /// The region reaches the image border: part of the target is outside the photo.
    pub(crate) touches_image_edge: bool,
    /// The region reaches the search window's border: it is not a compact target near the click.
    pub(crate) touches_window_edge: bool,
    /// Mean levels above and below the threshold in the window.
    pub(crate) bright: f64,
    pub(crate) dark: f64,
}

/// Otsu's threshold over a 256-bin histogram of levels in [0, 1].
fn otsu(levels: &[f32]) -> f32 {
    let mut hist = [0usize; 256];
    for &g in levels {
        hist[(g.clamp(0.0, 1.0) * 255.0).round() as usize] += 1;
    }
    let total = levels.len() as f64;
    let sum: f64 = hist
        .iter()
        .enumerate()
        .map(|(k, &n)| k as f64 * n as f64)
        .sum();
    let (mut w0, mut sum0, mut best, mut best_k) = (0.0, 0.0, -1.0, 127usize);
    for (k, &n) in hist.iter().enumerate() {
        w0 += n as f64;
        sum0 += k as f64 * n as f64;
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let (m0, m1) = (sum0 / w0, (sum - sum0) / w1);
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if between > best {
            best = between;
            best_k = k;
        }
    }
    (best_k as f32 + 0.5) / 255.0
}

/// The target region nearest the click `(u, v)` inside a square window of half-size `half` px: bright
/// for a light target, dark for a dark one (levels are inverted, so `bright` and `dark` below are of
/// the inverted levels and their difference is the contrast either way).
/// `None` if the window is off the image, has no contrast or holds no bright region within `half` of
/// the click.
///
/// A target card on a facade gives three levels (dark card, mid background, bright disc), and Otsu's
/// single split may put the background with the disc. So when the region found reaches the window's
/// border, the bright class is split again (multi-level Otsu, one level at a time), up to three times.
pub(crate) fn find(img: &Gray, u: f64, v: f64, half: f64, polarity: Polarity) -> Option<Blob> {
    let i0 = ((u - half).floor().max(0.0)) as usize;
    let j0 = ((v - half).floor().max(0.0)) as usize;
    let i1 = ((u + half).ceil().min(img.width as f64)) as usize;
    let j1 = ((v + half).ceil().min(img.height as f64)) as usize;
    if i1 <= i0 + 2 || j1 <= j0 + 2 {
        return None;
    }
    let w = Window {
        i0,
        j0,
        w: i1 - i0,
        h: j1 - j0,
    };
    let mut levels = Vec::with_capacity(w.w * w.h);
    for j in j0..j1 {
        levels.extend_from_slice(&img.data[j * img.width + i0..j * img.width + i1]);
    }
    if polarity == Polarity::Dark {
        for g in &mut levels {
            *g = 1.0 - *g;
        }
    }
    let mut t = otsu(&levels);
    let mut last = None;
    for _ in 0..3 {
        let blob = regions(img, &w, &levels, t, u, v, half);
        match blob {
            Some(b) if b.touches_image_edge || !b.touches_window_edge => return Some(b),
            Some(b) => last = Some(b),
            None => return last,
        }
        let upper: Vec<f32> = levels.iter().copied().filter(|&g| g > t).collect();
        if upper.len() < 16 {
            break;
        }
        t = otsu(&upper);
    }
    last
}

struct Window {
    i0: usize,
    j0: usize,
    w: usize,
    h: usize,
}

/// The 4-connected region above `t` whose centroid is nearest the click (one under the click first).
fn regions(
    img: &Gray,
    win: &Window,
    levels: &[f32],
    t: f32,
    u: f64,
    v: f64,
    half: f64,
) -> Option<Blob> {
    let (i0, j0, w, h) = (win.i0, win.j0, win.w, win.h);
    let above: Vec<bool> = levels.iter().map(|&g| g > t).collect();
    let (n_hi, n_lo) = above.iter().fold(
        (0usize, 0usize),
        |(a, b), &x| if x { (a + 1, b) } else { (a, b + 1) },
    );
    if n_hi == 0 || n_lo == 0 {
        return None;
    }
    let mean = |want: bool, n: usize| {
        levels
            .iter()
            .zip(&above)
            .filter(|(_, a)| **a == want)
            .map(|(g, _)| f64::from(*g))
            .sum::<f64>()
            / n as f64
    };
    let (bright, dark) = (mean(true, n_hi), mean(false, n_lo));
    let mut label = vec![0u32; w * h];
    let mut best: Option<(f64, Blob)> = None;
    let mut next = 0u32;
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !above[start] || label[start] != 0 {
            continue;
        }
        next += 1;
        label[start] = next;
        stack.push(start);
        let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0usize, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut edge_img, mut edge_win) = (false, false);
        while let Some(k) = stack.pop() {
            let (x, y) = (k % w, k / w);
            let (pu, pv) = ((i0 + x) as f64 + 0.5, (j0 + y) as f64 + 0.5);
            n += 1;
            sx += pu;
            sy += pv;
            sxx += pu * pu;
            syy += pv * pv;
            sxy += pu * pv;
            let (gi, gj) = (i0 + x, j0 + y);
            if gi == 0 || gj == 0 || gi + 1 == img.width || gj + 1 == img.height {
                edge_img = true;
            }
            // A window border that is the image border counts as the image's, not the window's.
            if (x == 0 && i0 > 0)
                || (y == 0 && j0 > 0)
                || (x + 1 == w && i0 + w < img.width)
                || (y + 1 == h && j0 + h < img.height)
            {
                edge_win = true;
            }
            for q in crate::imaging::raster::neighbours4(k, w, h) {
                if above[q] && label[q] == 0 {
                    label[q] = next;
                    stack.push(q);
                }
            }
        }
        let nf = n as f64;
        let (cx, cy) = (sx / nf, sy / nf);
        let dist = (cx - u).hypot(cy - v);
        if dist > half {
            continue;
        }
        // Second central moments; for a uniform ellipse the variance along an axis is (semi-axis)²/4.
        let (vxx, vyy, vxy) = (
            sxx / nf - cx * cx + 1.0 / 12.0,
            syy / nf - cy * cy + 1.0 / 12.0,
            sxy / nf - cx * cy,
        );
        let tr = vxx + vyy;
        let disc = ((vxx - vyy) * (vxx - vyy) / 4.0 + vxy * vxy).sqrt();
        let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(1e-6));
        let blob = Blob {
            cx,
            cy,
            a: 2.0 * l1.sqrt(),
            b: 2.0 * l2.sqrt(),
            theta: 0.5 * (2.0 * vxy).atan2(vxx - vyy),
            area: n,
            touches_image_edge: edge_img,
            touches_window_edge: edge_win,
            bright,
            dark,
        };
        // Prefer the region under the click, then the nearest.
        let under = (u - cx).abs() <= blob.a && (v - cy).abs() <= blob.a;
        let score = if under { dist - 1e6 } else { dist };
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            best = Some((score, blob));
        }
    }
    best.map(|(_, b)| b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_disc_and_its_size() {
        let mut g = Gray::filled(60, 50, 0.1);
        for j in 0..50 {
            for i in 0..60 {
                let (x, y) = (i as f64 + 0.5 - 30.0, j as f64 + 0.5 - 25.0);
                if x * x + y * y < 100.0 {
                    g.data[j * 60 + i] = 0.9;
                }
            }
        }
        let b = find(&g, 27.0, 23.0, 20.0, Polarity::Light).expect("blob");
        assert!(
            (b.cx - 30.0).abs() < 0.1 && (b.cy - 25.0).abs() < 0.1,
            "{b:?}"
        );
        assert!(
            (b.a - 10.0).abs() < 0.5 && (b.b - 10.0).abs() < 0.5,
            "{b:?}"
        );
        assert!(!b.touches_image_edge && !b.touches_window_edge);
        // The same disc dark on light is found in the inverted window, not as the surround.
        for l in &mut g.data {
            *l = 1.0 - *l;
        }
        let d = find(&g, 27.0, 23.0, 20.0, Polarity::Dark).expect("dark blob");
        assert_eq!((d.cx, d.cy, d.a, d.b), (b.cx, b.cy, b.a, b.b));
    }
}
