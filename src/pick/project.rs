//! What the picker needs from a project file (bundle.md §8, postprocess.md §1.3): where the photos,
//! measurements, exposures, control and cameras are, the mapping frame, and the default image σ.
//! Paths are relative to the project file. The bundle engine validates the adjustment's own tables;
//! this reader takes only these keys and ignores the rest.

use std::path::{Path, PathBuf};

use crate::bundle::camera::Interior;
use crate::bundle::frames::MappingFrame;
use crate::geodesy::geodetic_to_ecef_rad;

#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

/// What the picker uses of a camera file (bundle.md §2.3), read by `project::camera_file`.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFile {
    pub(crate) id: String,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub interior: Interior,
    /// The antenna in the camera frame (m), `[lever_arm] xyz_m`.
    pub(crate) lever_arm: [f64; 3],
    /// R_b^c as (ω, φ, κ) degrees, `[boresight] omega_phi_kappa_deg`.
    pub(crate) boresight_deg: [f64; 3],
}

/// The project as the picker sees it.
#[derive(Debug, Clone)]
pub(crate) struct Project {
    pub(crate) file: PathBuf,
    pub(crate) dir: PathBuf,
    pub(crate) name: String,
    /// `[postprocess] images`: a directory or a list file.
    pub(crate) images: Option<PathBuf>,
    pub(crate) measurements: Option<PathBuf>,
    pub(crate) exposures: Option<PathBuf>,
    pub(crate) control: Option<PathBuf>,
    pub(crate) cameras: Vec<CameraFile>,
    /// `None` = local level at the mean antenna position (bundle.md §1), resolved once exposures are
    /// read.
    pub(crate) frame: Option<MappingFrame>,
    pub(crate) image_sigma_px: f64,
}

fn invalid(path: &Path, message: impl Into<String>) -> ProjectError {
    ProjectError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn read(path: &Path) -> Result<String, ProjectError> {
    std::fs::read_to_string(path).map_err(|source| ProjectError::Read {
        path: path.to_path_buf(),
        source,
    })
}

fn num(v: &toml::Value, path: &Path, key: &str) -> Result<f64, ProjectError> {
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .ok_or_else(|| invalid(path, format!("{key}: expected a number")))
}

/// Reads a camera file (bundle.md §2.3) through the one camera-file reader; the picker needs the
/// image size.
pub(crate) fn read_camera(path: &Path) -> Result<CameraFile, ProjectError> {
    use crate::project::camera_file::{self, CameraFileError};
    let f = camera_file::CameraFile::read(path).map_err(|e| match e {
        CameraFileError::Read { error, .. } => ProjectError::Read {
            path: path.to_path_buf(),
            source: error,
        },
        CameraFileError::Invalid { message, .. } => invalid(path, message),
    })?;
    let (width, height) = f
        .image_size(path)
        .map_err(|e| invalid(path, e.to_string()))?;
    Ok(CameraFile {
        id: f.camera.id.clone(),
        width,
        height,
        interior: Interior {
            values: f.interior.values(),
        },
        lever_arm: f.lever_arm_m(),
        boresight_deg: f.boresight_deg(),
    })
}

impl Project {
    pub(crate) fn load(file: &Path) -> Result<Project, ProjectError> {
        let text = read(file)?;
        let doc: toml::Value = toml::from_str(&text).map_err(|e| invalid(file, e.to_string()))?;
        let dir = file
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let dir = if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir
        };
        let path_of = |table: &str, key: &str| -> Result<Option<PathBuf>, ProjectError> {
            match doc.get(table).and_then(|t| t.get(key)) {
                None => Ok(None),
                Some(v) => v
                    .as_str()
                    .map(|s| Some(dir.join(s)))
                    .ok_or_else(|| invalid(file, format!("{table}.{key}: expected a path string"))),
            }
        };
        let mut cameras = Vec::new();
        if let Some(list) = doc.get("inputs").and_then(|t| t.get("cameras")) {
            let list = list
                .as_array()
                .ok_or_else(|| invalid(file, "inputs.cameras: expected an array of paths"))?;
            for c in list {
                let p = c
                    .as_str()
                    .ok_or_else(|| invalid(file, "inputs.cameras: expected path strings"))?;
                cameras.push(read_camera(&dir.join(p))?);
            }
        }
        let project = doc.get("project");
        let frame = match project
            .and_then(|p| p.get("frame"))
            .and_then(|f| f.as_str())
        {
            Some("ecef") => Some(MappingFrame::Ecef),
            Some("local") => Some(MappingFrame::Local),
            None | Some("local_level") => match project.and_then(|p| p.get("origin")) {
                Some(o) => {
                    let g = |k: &str| -> Result<f64, ProjectError> {
                        o.get(k)
                            .ok_or_else(|| invalid(file, format!("project.origin.{k}: required")))
                            .and_then(|v| num(v, file, &format!("project.origin.{k}")))
                    };
                    Some(MappingFrame::LocalLevel {
                        lat: g("lat_deg")?.to_radians(),
                        lon: g("lon_deg")?.to_radians(),
                        h: g("h_m")?,
                    })
                }
                None => None,
            },
            Some(other) => {
                return Err(invalid(
                    file,
                    format!(
                        "project.frame {other:?}: expected \"local_level\", \"ecef\" or \"local\""
                    ),
                ));
            }
        };
        let image_sigma_px = match doc
            .get("observations")
            .and_then(|o| o.get("image"))
            .and_then(|i| i.get("sigma_px"))
        {
            Some(v) => num(v, file, "observations.image.sigma_px")?,
            None => 1.0,
        };
        Ok(Project {
            file: file.to_path_buf(),
            name: project
                .and_then(|p| p.get("name"))
                .and_then(|n| n.as_str())
                .unwrap_or("project")
                .to_string(),
            images: path_of("postprocess", "images")?,
            measurements: path_of("inputs", "measurements")?,
            exposures: path_of("inputs", "exposures")?,
            control: path_of("inputs", "control")?,
            cameras,
            frame,
            image_sigma_px,
            dir,
        })
    }

    /// The database beside the project file: `NAME.pick.sqlite` for `NAME.toml`.
    pub(crate) fn database_path(&self) -> PathBuf {
        let stem = self
            .file
            .file_stem()
            .map_or_else(|| "project".into(), |s| s.to_string_lossy().into_owned());
        self.dir.join(format!("{stem}.pick.sqlite"))
    }

    /// The mapping frame, defaulting to the local level at `mean_antenna` (ECEF) when the project names
    /// no origin (bundle.md §1).
    pub(crate) fn frame_or(&self, mean_antenna: Option<nalgebra::Vector3<f64>>) -> MappingFrame {
        if let Some(f) = &self.frame {
            return f.clone();
        }
        let x = mean_antenna.unwrap_or_else(|| geodetic_to_ecef_rad(0.0, 0.0, 0.0));
        let (lat, lon, h) = crate::geodesy::ecef_to_geodetic_rad(&x);
        MappingFrame::LocalLevel { lat, lon, h }
    }
}

/// Image files: the extensions the viewer decodes.
pub(crate) const IMAGE_EXTENSIONS: [&str; 5] = ["jpg", "jpeg", "png", "tif", "tiff"];

fn is_image(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// The photos of a project: `source` is a directory (its images, name-sorted) or a list file (one
/// name or path per line, in capture order, postprocess.md §1.3). A listed name without a file is
/// looked for with each image extension, beside the list and in an `images/` folder beside it (where
/// `packmap simulate --images` renders). Returns (photo id = stem, path); missing files are errors.
pub(crate) fn image_files(source: &Path) -> Result<Vec<(String, PathBuf)>, ProjectError> {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    if source.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(source)
            .map_err(|e| ProjectError::Read {
                path: source.to_path_buf(),
                source: e,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && is_image(p))
            .collect();
        files.sort();
        return Ok(files.into_iter().map(|p| (stem(&p), p)).collect());
    }
    let text = read(source)?;
    let base = source.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let name = line.trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        let direct = base.join(name);
        let found = if direct.is_file() && is_image(&direct) {
            Some(direct)
        } else {
            [base.to_path_buf(), base.join("images")]
                .iter()
                .flat_map(|d| {
                    IMAGE_EXTENSIONS
                        .iter()
                        .map(move |e| d.join(format!("{name}.{e}")))
                })
                .find(|p| p.is_file())
        };
        let path = found.ok_or_else(|| {
            invalid(
                source,
                format!(
                    "line {}: no image file for {name:?} (looked for {name}.jpg/.png/.tif beside the list and in images/)",
                    k + 1
                ),
            )
        })?;
        out.push((stem(&path), path));
    }
    Ok(out)
}
