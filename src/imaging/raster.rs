//! A grey-level raster in the image frame of bundle.md §1: origin at the top-left *corner* of the first
//! pixel, u right, v down, so the centre of pixel (i, j) is (i + 0.5, j + 0.5). Centring and rendering
//! work on it; the viewer's levels are made from the decoded photo.

/// Grey levels in [0, 1], row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Gray {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub data: Vec<f32>,
}

impl Gray {
    /// A raster filled with one level.
    pub(crate) fn filled(width: usize, height: usize, level: f32) -> Self {
        Gray {
            width,
            height,
            data: vec![level; width * height],
        }
    }

    /// From an 8-bit grey image (the luminance of a decoded photo).
    pub(crate) fn from_luma8(img: &image::GrayImage) -> Self {
        Gray {
            width: img.width() as usize,
            height: img.height() as usize,
            data: img.as_raw().iter().map(|&b| f32::from(b) / 255.0).collect(),
        }
    }

    /// To an 8-bit grey image, clamping to [0, 1] and rounding.
    pub fn to_luma8(&self) -> image::GrayImage {
        let bytes = self
            .data
            .iter()
            .map(|&g| (g.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        // The length is width·height by construction, so from_raw cannot fail.
        image::GrayImage::from_raw(self.width as u32, self.height as u32, bytes)
            .unwrap_or_else(|| image::GrayImage::new(self.width as u32, self.height as u32))
    }

    /// The level of pixel (i, j); `None` outside.
    pub(crate) fn pixel(&self, i: isize, j: isize) -> Option<f32> {
        if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
            return None;
        }
        Some(self.data[j as usize * self.width + i as usize])
    }

    /// Bilinear interpolation at the image-frame position (u, v) between pixel centres; `None` where
    /// the four neighbours are not all inside the raster.
    pub(crate) fn bilinear(&self, u: f64, v: f64) -> Option<f64> {
        let (x, y) = (u - 0.5, v - 0.5);
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let (i, j) = (x.floor(), y.floor());
        let (fx, fy) = (x - i, y - j);
        let (i, j) = (i as isize, j as isize);
        let p00 = f64::from(self.pixel(i, j)?);
        let p10 = f64::from(self.pixel(i + 1, j)?);
        let p01 = f64::from(self.pixel(i, j + 1)?);
        let p11 = f64::from(self.pixel(i + 1, j + 1)?);
        Some(
            p00 * (1.0 - fx) * (1.0 - fy)
                + p10 * fx * (1.0 - fy)
                + p01 * (1.0 - fx) * fy
                + p11 * fx * fy,
        )
    }
}

/// The 4-connected neighbours of pixel index `k` in a `w`×`h` row-major grid (region growing in the
/// centring and the detection).
pub(crate) fn neighbours4(k: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (k % w, k / w);
    [
        (x > 0).then(|| k - 1),
        (x + 1 < w).then(|| k + 1),
        (y > 0).then(|| k - w),
        (y + 1 < h).then(|| k + w),
    ]
    .into_iter()
    .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_uses_pixel_centres() {
        let mut g = Gray::filled(3, 2, 0.0);
        g.data[1] = 1.0; // pixel (1, 0), centre (1.5, 0.5)
        assert_eq!(g.bilinear(1.5, 0.5), Some(1.0));
        assert_eq!(g.bilinear(1.0, 0.5), Some(0.5));
        assert_eq!(g.bilinear(0.2, 0.5), None);
    }
}
