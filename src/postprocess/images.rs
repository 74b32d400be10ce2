//! The images of a survey (postprocess.md §1.3): a directory (every image type `measure` and `pick`
//! read, name-sorted) or a list file in capture order; `photo` is the file stem. EXIF through
//! `kamadak-exif`.

use std::path::{Path, PathBuf};

use exif::{In, Tag, Value};

use super::error::{PostError, Result};
use crate::geodesy::gpstime::{GPS_EPOCH_UNIX_S, days_from_civil};
use crate::project::read::IMAGE_EXTENSIONS;

/// What an image's EXIF gives post-processing.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ExifInfo {
    /// DateTimeOriginal (+ SubSecTimeOriginal), as seconds on a GPS-like scale: the civil time read as
    /// if it were GPS time, minus OffsetTimeOriginal when present. The camera clock offset absorbs the
    /// rest (time zone, leap seconds, clock error).
    pub(crate) camera_time_s: Option<f64>,
    pub(crate) has_subseconds: bool,
    pub(crate) exposure_s: Option<f64>,
    pub(crate) model: Option<String>,
    pub(crate) focal_length_mm: Option<f64>,
}

/// One image in capture order.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Image {
    pub(crate) photo: String,
    pub(crate) file: PathBuf,
    /// The list file and its line, when the images came from a list (for messages).
    pub(crate) listed_at: Option<(PathBuf, u64)>,
}

impl Image {
    /// Where to point a message about this image.
    pub(crate) fn location(&self) -> String {
        match &self.listed_at {
            Some((list, line)) => format!("{}:{line} ({})", list.display(), self.file.display()),
            None => self.file.display().to_string(),
        }
    }
}

/// One list of image types for the whole program: a folder `simulate --images` wrote (PNG) is read
/// here as `measure` and `pick` read it.
fn is_image(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// List the images of `images` (a directory or a list file).
pub(crate) fn list_images(images: &Path) -> Result<Vec<Image>> {
    if images.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(images)
            .map_err(|e| PostError::read(images, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_image(p))
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(PostError::in_file(
                images,
                format!(
                    "no image files in this folder (looked for .{})",
                    IMAGE_EXTENSIONS.join(", .")
                ),
            ));
        }
        let mut out: Vec<Image> = Vec::with_capacity(files.len());
        for file in files {
            let photo = stem(&file);
            // IMG_0001.jpg beside IMG_0001.png would be one photo twice; which one is meant is the
            // user's choice, not ours.
            if let Some(other) = out.iter().find(|o| o.photo == photo) {
                return Err(PostError::in_file(
                    images,
                    format!(
                        "photo {photo:?} has two files, {} and {}; keep one, or list the photos in a file",
                        other.file.display(),
                        file.display()
                    ),
                ));
            }
            out.push(Image {
                photo,
                file,
                listed_at: None,
            });
        }
        return Ok(out);
    }
    let text = crate::input::read_to_string(images).map_err(|e| PostError::read(images, e))?;
    let dir = images.parent().unwrap_or(Path::new("."));
    let mut out: Vec<Image> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let name = line.trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        let file = dir.join(name);
        let photo = stem(&file);
        if out.iter().any(|o| o.photo == photo) {
            return Err(PostError::at_line(
                images,
                i as u64 + 1,
                format!("photo {photo:?} is listed twice"),
            ));
        }
        out.push(Image {
            photo,
            file,
            listed_at: Some((images.to_path_buf(), i as u64 + 1)),
        });
    }
    Ok(out)
}

fn ascii(exif: &exif::Exif, tag: Tag) -> Option<Vec<u8>> {
    match &exif.get_field(tag, In::PRIMARY)?.value {
        Value::Ascii(v) => v.first().cloned(),
        _ => None,
    }
}

fn rational(exif: &exif::Exif, tag: Tag) -> Option<f64> {
    match &exif.get_field(tag, In::PRIMARY)?.value {
        Value::Rational(v) => v.first().map(|r| r.to_f64()).filter(|x| x.is_finite()),
        _ => None,
    }
}

/// Read the EXIF fields of one image: `None` for an image without EXIF (a PNG from `simulate
/// --images`), an error for one that cannot be opened.
pub(crate) fn read_exif(image: &Image) -> Result<Option<ExifInfo>> {
    let file = crate::input::open_regular(&image.file).map_err(|e| PostError::InFile {
        path: image.location(),
        message: format!("cannot open the image: {e}"),
    })?;
    let mut reader = std::io::BufReader::new(file);
    let exif = match exif::Reader::new().read_from_container(&mut reader) {
        Ok(exif) => exif,
        Err(exif::Error::NotFound(_)) => return Ok(None),
        Err(e) => {
            return Err(PostError::InFile {
                path: image.location(),
                message: format!("no readable EXIF: {e}"),
            });
        }
    };
    let mut has_subseconds = false;
    let camera_time_s = ascii(&exif, Tag::DateTimeOriginal).and_then(|raw| {
        let mut dt = exif::DateTime::from_ascii(&raw).ok()?;
        if let Some(sub) = ascii(&exif, Tag::SubSecTimeOriginal) {
            has_subseconds = dt.parse_subsec(&sub).is_ok();
        }
        if let Some(off) = ascii(&exif, Tag::OffsetTimeOriginal) {
            let _ = dt.parse_offset(&off);
        }
        let days = days_from_civil(i32::from(dt.year), u32::from(dt.month), u32::from(dt.day));
        let civil = days * 86_400
            + i64::from(dt.hour) * 3600
            + i64::from(dt.minute) * 60
            + i64::from(dt.second);
        let offset = i64::from(dt.offset.unwrap_or(0)) * 60;
        Some(
            (civil - offset - GPS_EPOCH_UNIX_S) as f64
                + f64::from(dt.nanosecond.unwrap_or(0)) * 1e-9,
        )
    });
    Ok(Some(ExifInfo {
        camera_time_s,
        has_subseconds,
        exposure_s: rational(&exif, Tag::ExposureTime),
        model: ascii(&exif, Tag::Model).map(|m| String::from_utf8_lossy(&m).trim().to_string()),
        focal_length_mm: rational(&exif, Tag::FocalLength),
    }))
}
