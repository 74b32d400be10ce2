//! COLMAP's binary model: `cameras.bin`, `images.bin`, `points3D.bin`, little-endian (colmap/colmap
//! `src/base/reconstruction.cc`, `ReadCamerasBinary` and the image and point equivalents, 3.8;
//! `scripts/python/read_write_model.py`):
//! - cameras: u64 count; per camera i32 id, i32 model id, u64 width, u64 height, f64 params[n];
//! - images: u64 count; per image i32 id, f64 qvec[4], f64 tvec[3], i32 camera id, the name as bytes
//!   ending in NUL, u64 2-D point count, per 2-D point f64 x, f64 y, i64 3-D point id (−1 none);
//! - points: u64 count; per point u64 id, f64 xyz[3], u8 rgb[3], f64 error, u64 track length, per
//!   element i32 image id, i32 2-D point index.
//!
//! The ids COLMAP declares unsigned (`camera_t`, `image_t`, `point2D_t` are uint32) are read as such.

use std::path::Path;

use super::model::{Camera, Image, Model, ModelError, Point2D, Point3D, TrackElement, model_by_id};

/// Reads the binary model in `dir`.
pub(crate) fn read(dir: &Path) -> Result<Model, ModelError> {
    let bytes = |name: &str| {
        let path = dir.join(name);
        crate::input::read(&path)
            .map(|b| (b, path.clone()))
            .map_err(|error| ModelError::Io {
                path: path.display().to_string(),
                error,
            })
    };
    let (b, p) = bytes("cameras.bin")?;
    let cameras = read_cameras(&mut Cursor::new(&b, &p))?;
    let (b, p) = bytes("images.bin")?;
    let images = read_images(&mut Cursor::new(&b, &p))?;
    let (b, p) = bytes("points3D.bin")?;
    let points = read_points(&mut Cursor::new(&b, &p))?;
    let model = Model {
        cameras,
        images,
        points,
    };
    model.check(&dir.display().to_string())?;
    Ok(model)
}

/// A position in one file, for reading fixed-size little-endian fields with errors that say where.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
    /// What is being read ("image 3"), for errors.
    item: String,
}

impl<'a> Cursor<'a> {
    fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Cursor {
            bytes,
            at: 0,
            path,
            item: String::from("header"),
        }
    }

    fn error(&self, message: String) -> ModelError {
        ModelError::Invalid {
            path: self.path.display().to_string(),
            at: format!("byte {}, {}", self.at, self.item),
            message,
        }
    }

    fn take<const N: usize>(&mut self, field: &str) -> Result<[u8; N], ModelError> {
        let end = self.at + N;
        let Some(slice) = self.bytes.get(self.at..end) else {
            return Err(self.error(format!(
                "{field}: the file ends ({} bytes) before its {N} bytes",
                self.bytes.len()
            )));
        };
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        self.at = end;
        Ok(out)
    }

    fn u64(&mut self, field: &str) -> Result<u64, ModelError> {
        Ok(u64::from_le_bytes(self.take(field)?))
    }
    fn i64(&mut self, field: &str) -> Result<i64, ModelError> {
        Ok(i64::from_le_bytes(self.take(field)?))
    }
    fn u32(&mut self, field: &str) -> Result<u32, ModelError> {
        Ok(u32::from_le_bytes(self.take(field)?))
    }
    fn i32(&mut self, field: &str) -> Result<i32, ModelError> {
        Ok(i32::from_le_bytes(self.take(field)?))
    }
    fn f64(&mut self, field: &str) -> Result<f64, ModelError> {
        let v = f64::from_le_bytes(self.take(field)?);
        if !v.is_finite() {
            return Err(self.error(format!("{field}: {v}, expected a finite number")));
        }
        Ok(v)
    }

    /// A count of records of at least `min_size` bytes each, refused when the file cannot hold them
    /// (a corrupt count would otherwise reserve terabytes).
    fn count(&mut self, field: &str, min_size: usize) -> Result<usize, ModelError> {
        let n = self.u64(field)?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(min_size as u64) > left {
            return Err(self.error(format!(
                "{field} = {n}, but only {left} bytes follow (≥ {min_size} per record)"
            )));
        }
        Ok(n as usize)
    }

    fn name(&mut self) -> Result<String, ModelError> {
        let rest = &self.bytes[self.at..];
        let Some(len) = rest.iter().position(|b| *b == 0) else {
            return Err(self.error("NAME: no terminating NUL before the end of the file".into()));
        };
        let name = std::str::from_utf8(&rest[..len])
            .map_err(|_| self.error("NAME: not UTF-8".into()))?
            .to_string();
        self.at += len + 1;
        Ok(name)
    }

    fn finish(&self) -> Result<(), ModelError> {
        if self.at != self.bytes.len() {
            return Err(self.error(format!(
                "{} bytes after the last record",
                self.bytes.len() - self.at
            )));
        }
        Ok(())
    }
}

fn read_cameras(c: &mut Cursor) -> Result<Vec<Camera>, ModelError> {
    let n = c.count("number of cameras", 24)?;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        c.item = format!("camera record {k}");
        let id = c.u32("CAMERA_ID")?;
        c.item = format!("camera {id}");
        let model_id = c.i32("MODEL_ID")?;
        let Some((model, np)) = model_by_id(model_id) else {
            return Err(c.error(format!(
                "MODEL_ID {model_id}: expected 0…10 ({})",
                super::model::model_names()
            )));
        };
        let width = c.u64("WIDTH")?;
        let height = c.u64("HEIGHT")?;
        let params = (0..np)
            .map(|j| c.f64(&format!("PARAMS[{j}]")))
            .collect::<Result<_, _>>()?;
        out.push(Camera {
            id,
            model,
            width,
            height,
            params,
        });
    }
    c.finish()?;
    Ok(out)
}

fn read_images(c: &mut Cursor) -> Result<Vec<Image>, ModelError> {
    let n = c.count("number of images", 73)?;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        c.item = format!("image record {k}");
        let id = c.u32("IMAGE_ID")?;
        c.item = format!("image {id}");
        let mut qvec = [0.0; 4];
        for (j, f) in ["QW", "QX", "QY", "QZ"].iter().enumerate() {
            qvec[j] = c.f64(f)?;
        }
        let mut tvec = [0.0; 3];
        for (j, f) in ["TX", "TY", "TZ"].iter().enumerate() {
            tvec[j] = c.f64(f)?;
        }
        let camera = c.u32("CAMERA_ID")?;
        let name = c.name()?;
        let np = c.count("number of 2-D points", 24)?;
        let mut points = Vec::with_capacity(np);
        for _ in 0..np {
            let x = c.f64("X")?;
            let y = c.f64("Y")?;
            let pid = c.i64("POINT3D_ID")?;
            if pid < -1 {
                return Err(c.error(format!("POINT3D_ID {pid}: expected a point id or -1")));
            }
            points.push(Point2D {
                x,
                y,
                point3d: u64::try_from(pid).ok(),
            });
        }
        out.push(Image {
            id,
            qvec,
            tvec,
            camera,
            name,
            points,
        });
    }
    c.finish()?;
    Ok(out)
}

fn read_points(c: &mut Cursor) -> Result<Vec<Point3D>, ModelError> {
    let n = c.count("number of points", 51)?;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        c.item = format!("point record {k}");
        let id = c.u64("POINT3D_ID")?;
        c.item = format!("point {id}");
        let xyz = [c.f64("X")?, c.f64("Y")?, c.f64("Z")?];
        let rgb: [u8; 3] = c.take("RGB")?;
        let error = c.f64("ERROR")?;
        let len = c.count("track length", 8)?;
        let mut track = Vec::with_capacity(len);
        for _ in 0..len {
            track.push(TrackElement {
                image: c.u32("IMAGE_ID")?,
                point2d: c.u32("POINT2D_IDX")?,
            });
        }
        out.push(Point3D {
            id,
            xyz,
            rgb,
            error,
            track,
        });
    }
    c.finish()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model in COLMAP's binary layout (the module doc), written here for the reader's tests.
    fn to_binary(m: &Model) -> [(&'static str, Vec<u8>); 3] {
        let mut c = (m.cameras.len() as u64).to_le_bytes().to_vec();
        for cam in &m.cameras {
            c.extend(cam.id.to_le_bytes());
            let id = super::super::model::model_by_name(cam.model).unwrap().1;
            c.extend(id.to_le_bytes());
            c.extend(cam.width.to_le_bytes());
            c.extend(cam.height.to_le_bytes());
            cam.params.iter().for_each(|p| c.extend(p.to_le_bytes()));
        }
        let mut i = (m.images.len() as u64).to_le_bytes().to_vec();
        for im in &m.images {
            i.extend(im.id.to_le_bytes());
            im.qvec
                .iter()
                .chain(&im.tvec)
                .for_each(|v| i.extend(v.to_le_bytes()));
            i.extend(im.camera.to_le_bytes());
            i.extend(im.name.as_bytes());
            i.push(0);
            i.extend((im.points.len() as u64).to_le_bytes());
            for p in &im.points {
                i.extend(p.x.to_le_bytes());
                i.extend(p.y.to_le_bytes());
                i.extend(p.point3d.map_or(-1, |v| v as i64).to_le_bytes());
            }
        }
        let mut p = (m.points.len() as u64).to_le_bytes().to_vec();
        for pt in &m.points {
            p.extend(pt.id.to_le_bytes());
            pt.xyz.iter().for_each(|v| p.extend(v.to_le_bytes()));
            p.extend(pt.rgb);
            p.extend(pt.error.to_le_bytes());
            p.extend((pt.track.len() as u64).to_le_bytes());
            for t in &pt.track {
                p.extend(t.image.to_le_bytes());
                p.extend(t.point2d.to_le_bytes());
            }
        }
        [("cameras.bin", c), ("images.bin", i), ("points3D.bin", p)]
    }

    #[test]
    fn binary_reads_what_the_layout_says() {
        let dir = tempfile::tempdir().unwrap();
        let m = super::super::text::tests::sample();
        for (name, bytes) in to_binary(&m) {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        assert_eq!(read(dir.path()).unwrap(), m);
    }

    #[test]
    fn truncated_and_corrupt_files_say_where() {
        let m = super::super::text::tests::sample();
        let dir = tempfile::tempdir().unwrap();
        let files = to_binary(&m);
        for (name, bytes) in &files {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        let images = &files[1].1;
        std::fs::write(dir.path().join("images.bin"), &images[..images.len() - 3]).unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("images.bin") && e.contains("image 2") && e.contains("bytes follow"),
            "{e}"
        );
        let mut huge = images.clone();
        huge[..8].copy_from_slice(&u64::MAX.to_le_bytes());
        std::fs::write(dir.path().join("images.bin"), &huge).unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("number of images") && e.contains("bytes follow"),
            "{e}"
        );
        let mut model = files[0].1.clone();
        model[12..16].copy_from_slice(&42i32.to_le_bytes());
        std::fs::write(dir.path().join("images.bin"), images).unwrap();
        std::fs::write(dir.path().join("cameras.bin"), &model).unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("cameras.bin") && e.contains("MODEL_ID 42: expected 0…10"),
            "{e}"
        );
    }
}
