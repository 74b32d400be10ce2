//! A project as the picker and `packmap measure` open it (bundle.md §8, postprocess.md §1.3): the
//! project file through the one schema (`schema.rs`, so the same keys, defaults and domains as
//! `adjust`), its camera files, and where the photos, measurements, exposures and control are.
//! Paths are relative to the project file.

use std::path::{Path, PathBuf};

use super::schema::ProjectFile;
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
pub(crate) struct CameraFile {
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
    /// The project file as read and validated.
    pub(crate) schema: ProjectFile,
}

fn invalid(path: &Path, message: impl Into<String>) -> ProjectError {
    ProjectError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn read(path: &Path) -> Result<String, ProjectError> {
    crate::input::read_to_string(path).map_err(|source| ProjectError::Read {
        path: path.to_path_buf(),
        source,
    })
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
    /// Read and validate the project file (the one schema, `schema.rs`) and its camera files.
    pub(crate) fn load(file: &Path) -> Result<Project, ProjectError> {
        let text = read(file)?;
        let schema = ProjectFile::parse(&text).map_err(|e| invalid(file, e.to_string()))?;
        let dir = file
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let dir = if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir
        };
        let path_of = |p: &Option<String>| p.as_deref().map(|s| dir.join(s));
        let cameras = schema
            .inputs
            .cameras
            .iter()
            .map(|p| read_camera(&dir.join(p)))
            .collect::<Result<Vec<_>, _>>()?;
        let frame = match schema.project.frame.as_str() {
            "ecef" => Some(MappingFrame::Ecef),
            "local" => Some(MappingFrame::Local),
            // local_level; `validate` refused every other word.
            _ => schema.project.origin.map(|o| MappingFrame::LocalLevel {
                lat: o.lat_deg.to_radians(),
                lon: o.lon_deg.to_radians(),
                h: o.h_m,
            }),
        };
        let images = schema
            .postprocess
            .as_ref()
            .and_then(|pp| pp.images.as_deref())
            .map(|s| dir.join(s));
        Ok(Project {
            file: file.to_path_buf(),
            name: schema.name(file),
            images,
            measurements: path_of(&schema.inputs.measurements),
            exposures: path_of(&schema.inputs.exposures),
            control: path_of(&schema.inputs.control),
            cameras,
            frame,
            image_sigma_px: schema.observations.image.sigma_px,
            dir,
            schema,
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
