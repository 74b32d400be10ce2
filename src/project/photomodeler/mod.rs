//! `packmap import photomodeler` (cli.md, formats.md §10): a complete project from a PhotoModeler
//! "Bundle Soln" text export — the camera file (converted by `calibrate::photomodeler`, which the CLI
//! calls: this layer may not), exposures.csv with the export's orientation, the marks as
//! measurements.csv, control.csv from the export or from a DBAT control file, PhotoModeler's 3-D
//! points for reference, and a project.toml that `packmap adjust` runs as it is.

pub(crate) mod angles;
pub(crate) mod control_file;
pub(crate) mod export;
mod files;
mod frame;

use std::path::{Path, PathBuf};

pub(crate) use control_file::{ControlPoint, read_control_file};
pub(crate) use export::{Export, ImportError, read_export};
pub(crate) use files::FILES;

use crate::bundle::Interior;

/// What to import and where.
pub(crate) struct ImportRequest<'a> {
    pub(crate) export_path: &'a Path,
    pub(crate) export: &'a Export,
    /// A DBAT control file and its points; `None`: the export's own control block.
    pub(crate) control: Option<(&'a Path, &'a [ControlPoint])>,
    /// The camera, already converted to packmap's interior orientation.
    pub(crate) interior: &'a Interior,
    pub(crate) image_size: (u32, u32),
    /// F_w / N_x [mm].
    pub(crate) pixel_mm: f64,
    pub(crate) out_dir: &'a Path,
    pub(crate) force: bool,
    /// Leave exposures.csv's positions and rotations blank: `adjust` initialises every photo itself.
    pub(crate) without_orientation: bool,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Imported {
    pub(crate) project: PathBuf,
    pub(crate) photos: usize,
    pub(crate) oriented_photos: usize,
    pub(crate) marks: usize,
    pub(crate) control_points: usize,
    pub(crate) fixed_control_points: usize,
    pub(crate) tie_points: usize,
    /// The control file's frame minus the export's (`None` without a control file).
    pub(crate) offset_m: Option<[f64; 3]>,
    /// max − min of the per-point offsets, per axis.
    pub(crate) offset_spread_m: Option<[f64; 3]>,
    pub(crate) sigma_px: f64,
    pub(crate) warnings: Vec<String>,
    /// What `packmap adjust` will drop, from the check load of the written project.
    pub(crate) drops: Vec<String>,
}

/// The image size of the export's photos from their image files: `images/NAME` when `images` is
/// given, else the path as the export writes it (relative to the export's folder), else the name
/// beside the export. Every photo must have the same size (one camera).
pub(crate) fn image_size_from_files(
    export: &Export,
    export_path: &Path,
    images: Option<&Path>,
) -> Result<(u32, u32), ImportError> {
    let here = export_path.parent().unwrap_or(Path::new("."));
    let mut size: Option<((u32, u32), PathBuf)> = None;
    for photo in &export.photos {
        let written = photo.image.replace('\\', "/");
        let name = written.rsplit('/').next().unwrap_or(&written).to_string();
        let candidates: Vec<PathBuf> = match images {
            Some(dir) => vec![dir.join(&name)],
            None => vec![here.join(&written), here.join(&name)],
        };
        let Some(file) = candidates.iter().find(|p| p.is_file()) else {
            return Err(ImportError::At {
                path: export_path.display().to_string(),
                line: photo.line,
                message: format!(
                    "the export's header gives no image size and the image {:?} is not at {}; give --image-size W,H or --images DIR",
                    photo.image,
                    candidates
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
            });
        };
        let dims = image::image_dimensions(file).map_err(|e| ImportError::File {
            path: file.display().to_string(),
            message: format!("cannot read the image size: {e}"),
        })?;
        match &size {
            Some((s, first)) if *s != dims => {
                return Err(ImportError::File {
                    path: file.display().to_string(),
                    message: format!(
                        "{} × {} px, but {} is {} × {} px: one camera needs one image size",
                        dims.0,
                        dims.1,
                        first.display(),
                        s.0,
                        s.1
                    ),
                });
            }
            Some(_) => {}
            None => size = Some((dims, file.clone())),
        }
    }
    size.map(|(s, _)| s).ok_or_else(|| ImportError::File {
        path: export_path.display().to_string(),
        message: "no photo".into(),
    })
}

/// Build, write and check the project (module docs).
pub(crate) fn write_project(req: &ImportRequest<'_>) -> Result<Imported, ImportError> {
    // Everything that can be refused is checked before the directory is made.
    let frame = frame::Frame::of(req)?;
    let mut warnings = frame.warnings.clone();
    warnings.extend(files::camera_warnings(req.export, req.export_path));
    let built = files::build(req, &frame, &mut warnings)?;
    let created = files::prepare_dir(req.out_dir, req.force)?;
    let written = files::write_all(req.out_dir, &built.texts)?;
    let project = req.out_dir.join("project.toml");
    match super::load::load(&project) {
        Ok(loaded) => {
            warnings.extend(loaded.warnings.iter().cloned());
            let drops = loaded
                .removals
                .iter()
                .map(|r| format!("{}: {}", r.what, r.reason))
                .collect();
            Ok(Imported {
                project,
                drops,
                warnings,
                offset_m: frame.offset,
                offset_spread_m: frame.spread,
                ..built.summary
            })
        }
        Err(e) => {
            // Nothing half-made stays behind.
            for f in &written {
                let _ = std::fs::remove_file(f);
            }
            if created {
                let _ = std::fs::remove_dir(req.out_dir);
            }
            Err(ImportError::File {
                path: req.export_path.display().to_string(),
                message: format!("the imported project does not load, so it was not kept: {e}"),
            })
        }
    }
}
