//! Rendered photos of a simulated survey: circular targets — a bright disc on a dark square
//! card, or with `Polarity::Dark` a dark disc on a light card — on a facade, with the
//! degradations the thesis describes for its test images (Figure 6.12): blur, noise and uneven
//! exposure. Each pixel is rendered through the bundle.md §2.1 camera model
//! (the *backward* model maps a pixel straight to its ray, so no inversion is needed), so the target
//! centres are known to the precision of the projection and the picker and the centring have test
//! images with a truth.

use std::fmt::Write as _;

use nalgebra::{Matrix3, Vector3};

use super::rng::Rng;
use super::survey::Survey;
use crate::bundle::camera::{Interior, image_of};
use crate::imaging::centring::Polarity;
use crate::imaging::centring::ellipse::Ellipse;
use crate::imaging::raster::Gray;

/// Noise stream of the renderer (the simulator's streams 1–8 are taken, sim::rng).
const STREAM_RENDER: u64 = 9;
/// Where the clutter goes.
const STREAM_CLUTTER: u64 = 10;

/// Subsamples per pixel side where a target is drawn (64 per pixel: area sampling to ~1/64 of a level).
const SUPERSAMPLE: usize = 8;

/// Diameter of the demo's targets (m): 25–30 px at the demo's 40 m with c ≈ 1702 px.
pub const TARGET_DIAMETER_M: f64 = 0.7;

/// Grey levels of the scene before exposure: the light and the dark side of a target.
const LIGHT: f32 = 0.92;
const DARK: f32 = 0.06;

/// The levels (disc, card) of a target of `polarity`.
fn target_levels(polarity: Polarity) -> (f32, f32) {
    match polarity {
        Polarity::Light => (LIGHT, DARK),
        Polarity::Dark => (DARK, LIGHT),
    }
}

/// How a photo is degraded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degradation {
    /// σ of the Gaussian blur (px): focus and motion.
    pub blur_px: f64,
    /// σ of the additive noise, in full-scale units.
    pub noise: f64,
    /// Fall-off of the exposure at the image corners (0 = none; 0.3 = 30 % darker).
    pub vignetting: f64,
    /// Left-to-right change of the exposure (an unevenly lit facade).
    pub gradient: f64,
    pub seed: u64,
    /// The targets' polarity (not a degradation, but drawn with them): light discs by default.
    pub polarity: Polarity,
    /// What else is in the photo.
    pub clutter: Clutter,
}

/// Things in a photo that are not targets: blobs that look like a target's disc (a lamp, a
/// reflection), placed anew in every photo, so that they are in no two photos at one object point;
/// and poles in front of the facade, which hide what is behind them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Clutter {
    /// Light elliptical blobs (5–12 px semi-axis), without a card, per photo.
    pub distractors: usize,
    /// Vertical poles (8–20 px wide, the photo's full height) per photo.
    pub occluders: usize,
}

impl Default for Degradation {
    fn default() -> Self {
        Degradation {
            blur_px: 0.8,
            noise: 0.015,
            vignetting: 0.3,
            gradient: 0.25,
            seed: 2001,
            polarity: Polarity::Light,
            clutter: Clutter::default(),
        }
    }
}

/// A drawn target: the pixel box it may cover and, for a position in the image frame, the scene
/// level there (`None` = not on the target, the background shows).
trait Footprint {
    fn bbox(&self) -> (f64, f64, f64, f64);
    fn level(&self, u: f64, v: f64, polarity: Polarity) -> Option<f32>;
}

/// The facade: a soft, low-contrast pattern so that the background is not flat.
fn background(u: f64, v: f64) -> f32 {
    (0.42 + 0.05 * (u / 37.0).sin() * (v / 53.0).cos() + 0.03 * ((u + 2.0 * v) / 11.0).sin()) as f32
}

/// Renders the footprints on the background, then the poles over them, then blurs, exposes and adds
/// noise.
fn render(
    width: usize,
    height: usize,
    targets: &[&dyn Footprint],
    poles: &[Pole],
    d: &Degradation,
) -> Gray {
    let mut img = Gray::filled(width, height, 0.0);
    for j in 0..height {
        for i in 0..width {
            img.data[j * width + i] = background(i as f64 + 0.5, j as f64 + 0.5);
        }
    }
    let step = 1.0 / SUPERSAMPLE as f64;
    for t in targets {
        let (u0, v0, u1, v1) = t.bbox();
        let i0 = u0.floor().max(0.0) as usize;
        let j0 = v0.floor().max(0.0) as usize;
        let i1 = (u1.ceil().max(0.0) as usize).min(width);
        let j1 = (v1.ceil().max(0.0) as usize).min(height);
        for j in j0..j1 {
            for i in i0..i1 {
                let mut sum = 0.0f32;
                let mut hit = false;
                for sj in 0..SUPERSAMPLE {
                    for si in 0..SUPERSAMPLE {
                        let u = i as f64 + (si as f64 + 0.5) * step;
                        let v = j as f64 + (sj as f64 + 0.5) * step;
                        match t.level(u, v, d.polarity) {
                            Some(l) => {
                                sum += l;
                                hit = true;
                            }
                            None => sum += background(u, v),
                        }
                    }
                }
                if hit {
                    img.data[j * width + i] = sum / (SUPERSAMPLE * SUPERSAMPLE) as f32;
                }
            }
        }
    }
    for pole in poles {
        pole.draw(&mut img);
    }
    let mut img = blur(&img, d.blur_px);
    let mut rng = Rng::new(d.seed, STREAM_RENDER);
    let (cx, cy) = (width as f64 / 2.0, height as f64 / 2.0);
    let rmax2 = cx * cx + cy * cy;
    for j in 0..height {
        for i in 0..width {
            let (u, v) = (i as f64 + 0.5, j as f64 + 0.5);
            let r2 = ((u - cx).powi(2) + (v - cy).powi(2)) / rmax2;
            let gain = (1.0 - d.vignetting * r2)
                * (1.0 - d.gradient / 2.0 + d.gradient * u / width as f64);
            let k = j * width + i;
            img.data[k] = (f64::from(img.data[k]) * gain + rng.gauss(d.noise)) as f32;
        }
    }
    img
}

/// Separable Gaussian blur (σ in px; ≤ 0 leaves the image as it is). Borders repeat the edge pixel.
fn blur(img: &Gray, sigma: f64) -> Gray {
    if sigma <= 0.0 {
        return img.clone();
    }
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f32> = (-radius..=radius)
        .map(|k| (-(k as f64).powi(2) / (2.0 * sigma * sigma)).exp() as f32)
        .collect();
    let norm: f32 = kernel.iter().sum();
    let (w, h) = (img.width as isize, img.height as isize);
    let mut tmp = img.clone();
    for j in 0..h {
        for i in 0..w {
            let mut s = 0.0;
            for (k, wk) in kernel.iter().enumerate() {
                let x = (i + k as isize - radius).clamp(0, w - 1);
                s += wk * img.data[(j * w + x) as usize];
            }
            tmp.data[(j * w + i) as usize] = s / norm;
        }
    }
    let mut out = tmp.clone();
    for j in 0..h {
        for i in 0..w {
            let mut s = 0.0;
            for (k, wk) in kernel.iter().enumerate() {
                let y = (j + k as isize - radius).clamp(0, h - 1);
                s += wk * tmp.data[(y * w + i) as usize];
            }
            out.data[(j * w + i) as usize] = s / norm;
        }
    }
    out
}

/// A target drawn directly in the image plane: an elliptical disc on a card 1.7 times its size.
struct PlaneTarget(Ellipse);

impl Footprint for PlaneTarget {
    fn bbox(&self) -> (f64, f64, f64, f64) {
        let r = 1.7 * self.0.a * std::f64::consts::SQRT_2 + 2.0;
        (self.0.cx - r, self.0.cy - r, self.0.cx + r, self.0.cy + r)
    }

    fn level(&self, u: f64, v: f64, polarity: Polarity) -> Option<f32> {
        let (disc, card) = target_levels(polarity);
        let e = &self.0;
        let (dx, dy) = (u - e.cx, v - e.cy);
        let (c, s) = (e.theta.cos(), e.theta.sin());
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        if (x / e.a).powi(2) + (y / e.b).powi(2) <= 1.0 {
            Some(disc)
        } else if x.abs() <= 1.7 * e.a && y.abs() <= 1.7 * e.b {
            Some(card)
        } else {
            None
        }
    }
}

/// A test image of `width`×`height` px with one elliptical target whose centre is exactly the ellipse's.
pub fn target_image(width: usize, height: usize, target: Ellipse, d: &Degradation) -> Gray {
    render(width, height, &[&PlaneTarget(target)], &[], d)
}

/// A distractor: a light elliptical blob without a card.
struct PlaneBlob(Ellipse);

impl Footprint for PlaneBlob {
    fn bbox(&self) -> (f64, f64, f64, f64) {
        let r = self.0.a + 2.0;
        (self.0.cx - r, self.0.cy - r, self.0.cx + r, self.0.cy + r)
    }

    fn level(&self, u: f64, v: f64, _: Polarity) -> Option<f32> {
        let e = &self.0;
        let (dx, dy) = (u - e.cx, v - e.cy);
        let (c, s) = (e.theta.cos(), e.theta.sin());
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        ((x / e.a).powi(2) + (y / e.b).powi(2) <= 1.0).then_some(LIGHT)
    }
}

/// A pole in front of the facade: a mid-dark vertical band from `u0` to `u1`, over the whole height.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pole {
    u0: f64,
    u1: f64,
}

impl Pole {
    const LEVEL: f32 = 0.25;

    /// Covers the band, each pixel by the share of it inside.
    fn draw(&self, img: &mut Gray) {
        let i0 = self.u0.floor().max(0.0) as usize;
        let i1 = (self.u1.ceil().max(0.0) as usize).min(img.width);
        for i in i0..i1 {
            let cover =
                ((i as f64 + 1.0).min(self.u1) - (i as f64).max(self.u0)).clamp(0.0, 1.0) as f32;
            for j in 0..img.height {
                let k = j * img.width + i;
                img.data[k] = cover * Self::LEVEL + (1.0 - cover) * img.data[k];
            }
        }
    }

    /// Whether it hides part of the box (u0, _, u1, _).
    fn hides(&self, bbox: (f64, f64, f64, f64)) -> bool {
        self.u0 < bbox.2 && self.u1 > bbox.0
    }
}

/// The clutter of one photo: distractors kept two card widths from every target centre (so that they
/// do not spoil a target; the truth stays the targets'), and poles anywhere.
fn clutter(
    c: &Clutter,
    seed: u64,
    width: f64,
    height: f64,
    targets: &[(f64, f64)],
    keep_off_px: f64,
) -> (Vec<PlaneBlob>, Vec<Pole>) {
    let mut rng = Rng::new(seed, STREAM_CLUTTER);
    let mut blobs = Vec::new();
    for _ in 0..c.distractors {
        for _try in 0..50 {
            let (cx, cy) = (rng.uniform() * width, rng.uniform() * height);
            let a = 5.0 + 7.0 * rng.uniform();
            let b = a * (0.6 + 0.4 * rng.uniform());
            let theta = rng.uniform() * std::f64::consts::PI;
            if targets
                .iter()
                .all(|&(u, v)| (u - cx).hypot(v - cy) > keep_off_px + a)
            {
                blobs.push(PlaneBlob(Ellipse {
                    cx,
                    cy,
                    a,
                    b,
                    theta,
                }));
                break;
            }
        }
    }
    let poles = (0..c.occluders)
        .map(|_| {
            let u0 = rng.uniform() * width;
            Pole {
                u0,
                u1: u0 + 8.0 + 12.0 * rng.uniform(),
            }
        })
        .collect();
    (blobs, poles)
}

/// A rendered photo of the survey and its truth.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub image: Gray,
    /// The exact image positions of the target centres inside the frame (`point`, u, v).
    pub centres: Vec<(String, f64, f64)>,
    /// The targets a pole hides in part (`Clutter::occluders`).
    pub occluded: Vec<String>,
}

/// A target on the facade: a disc of radius `radius` m on a square card, in the plane through
/// `centre` (ECEF) with normal `normal`, seen by one camera.
struct SceneTarget<'a> {
    io: &'a Interior,
    r_ec: Matrix3<f64>,
    camera: Vector3<f64>,
    centre: Vector3<f64>,
    normal: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    radius: f64,
    card: f64,
    bbox: (f64, f64, f64, f64),
}

impl Footprint for SceneTarget<'_> {
    fn bbox(&self) -> (f64, f64, f64, f64) {
        self.bbox
    }

    fn level(&self, u: f64, v: f64, polarity: Polarity) -> Option<f32> {
        let (disc, card) = target_levels(polarity);
        let io = &self.io.values;
        let (xb, yb) = (u - io[1], v - io[2]);
        // bundle.md §2.1: the corrected image vector (−(x̄+δx), −(ȳ+δy), c) is the ray in the camera
        // frame.
        let d = self.io.distortion(xb, yb);
        let ray_c = Vector3::new(-(xb + d.x), -(yb + d.y), io[0]);
        let ray = self.r_ec.transpose() * ray_c;
        let denom = self.normal.dot(&ray);
        if denom.abs() < 1e-12 {
            return None;
        }
        let lambda = self.normal.dot(&(self.centre - self.camera)) / denom;
        if lambda <= 0.0 {
            return None;
        }
        let p = self.camera + ray * lambda - self.centre;
        let (s, t) = (self.e1.dot(&p), self.e2.dot(&p));
        if s * s + t * t <= self.radius * self.radius {
            Some(disc)
        } else if s.abs() <= self.card && t.abs() <= self.card {
            Some(card)
        } else {
            None
        }
    }
}

/// The interior orientation of the scenario's camera as the bundle engine holds it.
pub fn interior(s: &super::scenario::Camera) -> Interior {
    Interior {
        values: s.interior.values(),
    }
}

/// The rendered photo of exposure `index` with targets of `diameter_m`, and the exact image positions
/// of the target centres in it (`point`, u, v), those inside the frame only.
pub fn photo(
    survey: &Survey,
    index: usize,
    diameter_m: f64,
    d: &Degradation,
) -> (Gray, Vec<(String, f64, f64)>) {
    let r = rendered(survey, index, diameter_m, d);
    (r.image, r.centres)
}

/// The rendered photo of exposure `index`, with its clutter and what the clutter hides.
pub fn rendered(survey: &Survey, index: usize, diameter_m: f64, d: &Degradation) -> Rendered {
    let cam = &survey.scenario.camera;
    let io = interior(cam);
    let (w, h) = (cam.width_px as usize, cam.height_px as usize);
    let e = &survey.exposures[index];
    let r_ec = e.pose.r_ecef_camera;
    let camera = e.pose.camera_ecef;
    // Each card faces the mean position of the cameras within 60 m of it: the street in front of it.
    // (On the demo's short walk that is every camera; along a long street, the nearby ones, so that a
    // target at the far end is not turned towards the middle of the walk.)
    let facing = |x: &Vector3<f64>| {
        let near: Vec<Vector3<f64>> = survey
            .exposures
            .iter()
            .map(|e| e.pose.camera_ecef)
            .filter(|c| (c - x).norm() <= 60.0)
            .collect();
        if near.is_empty() {
            survey
                .exposures
                .iter()
                .map(|e| e.pose.camera_ecef)
                .sum::<Vector3<f64>>()
                / survey.exposures.len().max(1) as f64
        } else {
            near.iter().sum::<Vector3<f64>>() / near.len() as f64
        }
    };
    let mut targets = Vec::new();
    let mut centres = Vec::new();
    // The drawn target of each point, if it is drawn.
    let mut targets_of_points: Vec<Option<usize>> = Vec::new();
    for p in &survey.points {
        targets_of_points.push(None);
        // Each card faces the street in front of it (`facing`), its edges level and plumb.
        let normal = (facing(&p.ecef) - p.ecef).normalize();
        let up = p.ecef.normalize();
        let e1 = up.cross(&normal).normalize();
        let e2 = normal.cross(&e1);
        let (radius, card) = (diameter_m / 2.0, 0.85 * diameter_m);
        let mut bbox = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        let mut visible = true;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let corner = p.ecef + e1 * (a * card) + e2 * (b * card);
            match image_of(&io, &(r_ec * (corner - camera))) {
                Some(uv) => {
                    bbox = (
                        bbox.0.min(uv.x - 2.0),
                        bbox.1.min(uv.y - 2.0),
                        bbox.2.max(uv.x + 2.0),
                        bbox.3.max(uv.y + 2.0),
                    );
                }
                None => visible = false,
            }
        }
        let off = bbox.2 < 0.0 || bbox.3 < 0.0 || bbox.0 > w as f64 || bbox.1 > h as f64;
        if !visible || off {
            continue;
        }
        if let Some(uv) = image_of(&io, &(r_ec * (p.ecef - camera)))
            && uv.x >= 0.0
            && uv.y >= 0.0
            && uv.x <= w as f64
            && uv.y <= h as f64
        {
            centres.push((p.name.clone(), uv.x, uv.y));
        }
        if let Some(last) = targets_of_points.last_mut() {
            *last = Some(targets.len());
        }
        targets.push(SceneTarget {
            io: &io,
            r_ec,
            camera,
            centre: p.ecef,
            normal,
            e1,
            e2,
            radius,
            card,
            bbox,
        });
    }
    let photo_d = Degradation {
        seed: d.seed.wrapping_add(index as u64),
        ..*d
    };
    let card_px = targets
        .iter()
        .map(|t| (t.bbox.2 - t.bbox.0).max(t.bbox.3 - t.bbox.1))
        .fold(0.0, f64::max);
    let at: Vec<(f64, f64)> = targets
        .iter()
        .map(|t| (0.5 * (t.bbox.0 + t.bbox.2), 0.5 * (t.bbox.1 + t.bbox.3)))
        .collect();
    let (blobs, poles) = clutter(&d.clutter, photo_d.seed, w as f64, h as f64, &at, card_px);
    let occluded = survey
        .points
        .iter()
        .zip(&targets_of_points)
        .filter_map(|(p, t)| {
            let t = (*t)?;
            poles
                .iter()
                .any(|pole| pole.hides(targets[t].bbox))
                .then(|| p.name.clone())
        })
        .collect();
    let mut refs: Vec<&dyn Footprint> = targets.iter().map(|t| t as &dyn Footprint).collect();
    refs.extend(blobs.iter().map(|b| b as &dyn Footprint));
    Rendered {
        image: render(w, h, &refs, &poles, &photo_d),
        centres,
        occluded,
    }
}

/// `images/targets.csv`: the exact image positions of the rendered target centres,
/// `photo,point,x_px,y_px` (bundle.md §8's columns, without σ: this is the truth).
pub(crate) fn targets_csv(rows: &[(String, String, f64, f64)]) -> String {
    let mut out = String::from("photo,point,x_px,y_px\n");
    for (photo, point, u, v) in rows {
        let _ = writeln!(out, "{photo},{point},{u:.4},{v:.4}");
    }
    out
}

/// Renders every photo of the survey into `dir` as `PHOTO.png`, plus `targets.csv` and `occluded.csv`.
/// Returns the number of photos.
pub(crate) fn write_photos(
    survey: &Survey,
    dir: &std::path::Path,
    diameter_m: f64,
    d: &Degradation,
) -> Result<usize, RenderError> {
    std::fs::create_dir_all(dir).map_err(|source| RenderError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut rows = Vec::new();
    let mut occluded = String::from("photo,point\n");
    for (k, e) in survey.exposures.iter().enumerate() {
        let Rendered {
            image: img,
            centres,
            occluded: hidden,
        } = rendered(survey, k, diameter_m, d);
        for point in hidden {
            let _ = writeln!(occluded, "{},{point}", e.photo);
        }
        let path = dir.join(format!("{}.png", e.photo));
        img.to_luma8()
            .save(&path)
            .map_err(|source| RenderError::Encode {
                path: path.clone(),
                source,
            })?;
        rows.extend(
            centres
                .into_iter()
                .map(|(point, u, v)| (e.photo.clone(), point, u, v)),
        );
    }
    let path = dir.join("targets.csv");
    std::fs::write(&path, targets_csv(&rows))
        .map_err(|source| RenderError::Write { path, source })?;
    // The targets a pole hides in part (header only without poles): their centres in targets.csv are
    // the truth, but not all of their disc is in the photo.
    let path = dir.join("occluded.csv");
    std::fs::write(&path, occluded).map_err(|source| RenderError::Write { path, source })?;
    Ok(survey.exposures.len())
}

#[derive(Debug, thiserror::Error)]
pub(crate) enum RenderError {
    #[error("{path}: cannot write: {source}")]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: cannot encode the image: {source}")]
    Encode {
        path: std::path::PathBuf,
        source: image::ImageError,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_target_is_centred_where_asked() {
        let e = Ellipse {
            cx: 50.25,
            cy: 40.75,
            a: 12.0,
            b: 12.0,
            theta: 0.0,
        };
        let d = Degradation {
            noise: 0.0,
            vignetting: 0.0,
            gradient: 0.0,
            ..Degradation::default()
        };
        let img = target_image(100, 80, e, &d);
        // The bright centroid is the disc's centre.
        let (mut s, mut su, mut sv) = (0.0, 0.0, 0.0);
        for j in 0..80 {
            for i in 0..100 {
                let g = f64::from(img.data[j * 100 + i]);
                if g > 0.5 {
                    let w = g - 0.5;
                    s += w;
                    su += w * (i as f64 + 0.5);
                    sv += w * (j as f64 + 0.5);
                }
            }
        }
        assert!((su / s - 50.25).abs() < 0.05 && (sv / s - 40.75).abs() < 0.05);
    }
}
