//! The imported project's files, as text, and the output directory's rules: an existing non-empty
//! directory is refused unless `--force`, which replaces only the files named in [`FILES`].

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::export::{Export, ImportError};
use super::frame::Frame;
use super::{ImportRequest, Imported, angles};
use crate::project::camera_file::{CameraFile, CameraSection, EstimateSection, InteriorSection};
use crate::project::csv::to_text;

/// Every file the import writes into the output directory.
pub(crate) const FILES: [&str; 6] = [
    "project.toml",
    "camera.toml",
    "exposures.csv",
    "measurements.csv",
    "control.csv",
    "photomodeler_points.csv",
];

/// The camera file's `id` (the `camera` column of exposures.csv).
const CAMERA_ID: &str = "photomodeler";

pub(super) struct Built {
    pub(super) texts: Vec<(&'static str, String)>,
    pub(super) summary: Imported,
}

/// Create the directory, or accept an existing one that is empty (or any, with `force`). True when
/// it was created here.
pub(super) fn prepare_dir(dir: &Path, force: bool) -> Result<bool, ImportError> {
    let fail = |message: String| ImportError::File {
        path: dir.display().to_string(),
        message,
    };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(fail(
                "exists and is not a directory; give -o a directory".into(),
            ));
        }
        let empty = std::fs::read_dir(dir)
            .map_err(|e| fail(format!("cannot read: {e}")))?
            .next()
            .is_none();
        if !empty && !force {
            return Err(fail(
                "exists and is not empty; packmap import photomodeler writes a project only into a new or empty directory (--force replaces the project's files there)".into(),
            ));
        }
        return Ok(false);
    }
    std::fs::create_dir_all(dir).map_err(|e| fail(format!("cannot create: {e}")))?;
    Ok(true)
}

/// Write the texts; the paths written, for clean-up.
pub(super) fn write_all(
    dir: &Path,
    texts: &[(&'static str, String)],
) -> Result<Vec<PathBuf>, ImportError> {
    let mut written = Vec::new();
    for (name, text) in texts {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| ImportError::File {
            path: path.display().to_string(),
            message: format!("cannot write: {e}"),
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Photos whose own camera line differs from the default camera by more than the line's printed
/// precision (1e-3 mm): the import uses the default camera for every photo, as DBAT does.
pub(super) fn camera_warnings(export: &Export, path: &Path) -> Vec<String> {
    export
        .photos
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            p.inner
                .iter()
                .zip(&export.camera)
                .any(|(a, b)| (a - b).abs() > 1.5e-3 * b.abs().max(1.0))
        })
        .map(|(k, p)| {
            format!(
                "{}: line {}: photo {k} has a camera of its own ({:?}); the default camera of line 4 is used for every photo",
                path.display(),
                p.line,
                p.inner
            )
        })
        .collect()
}

/// The photo id of each photo: its image's file name without the extension, unique.
fn photo_ids(export: &Export, path: &Path) -> Result<Vec<String>, ImportError> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut ids = Vec::with_capacity(export.photos.len());
    for p in &export.photos {
        let written = p.image.replace('\\', "/");
        let name = written.rsplit('/').next().unwrap_or(&written);
        let id = match name.rsplit_once('.') {
            Some((stem, _)) if !stem.is_empty() => stem.to_string(),
            _ => name.to_string(),
        };
        if let Some(before) = seen.insert(id.clone(), p.line) {
            return Err(ImportError::At {
                path: path.display().to_string(),
                line: p.line,
                message: format!(
                    "field image: {:?} has the name {id:?} of the photo of line {before}; photo ids must be unique",
                    p.image
                ),
            });
        }
        ids.push(id);
    }
    Ok(ids)
}

fn num(v: f64) -> String {
    format!("{v}")
}

/// The σ of one mark [px]: the larger of σx, σy; `None` when PhotoModeler gives none (σ 0, as for
/// SmartPoints).
fn mark_sigma(s: [f64; 2]) -> Option<f64> {
    let m = s[0].max(s[1]);
    (m > 0.0).then_some(m)
}

/// The project's image σ: the most common σ of the marks (DBAT uses the export's σ, 1 px in the sxb
/// exports), 1 px when no mark has one (DBAT's fallback).
fn default_sigma(export: &Export) -> f64 {
    let mut counts: Vec<(f64, usize)> = Vec::new();
    for s in export.marks.iter().filter_map(|m| mark_sigma(m.sigma_px)) {
        match counts.iter_mut().find(|(v, _)| *v == s) {
            Some((_, n)) => *n += 1,
            None => counts.push((s, 1)),
        }
    }
    counts
        .iter()
        .max_by_key(|(_, n)| *n)
        .map_or(1.0, |(v, _)| *v)
        .clamp(1e-6, 1000.0)
}

pub(super) fn build(
    req: &ImportRequest<'_>,
    frame: &Frame,
    warnings: &mut Vec<String>,
) -> Result<Built, ImportError> {
    let export = req.export;
    let ids = photo_ids(export, req.export_path)?;
    let exposures = exposures_csv(req, frame, &ids);
    let sigma_px = default_sigma(export);
    let known: HashSet<&str> = export
        .points
        .iter()
        .chain(&export.control)
        .map(|p| p.id.as_str())
        .collect();
    let mut rows = Vec::new();
    let mut left_out = Vec::new();
    for m in &export.marks {
        if !known.contains(m.point.as_str()) {
            left_out.push(m.line.to_string());
            continue;
        }
        let sigma = mark_sigma(m.sigma_px).filter(|s| *s != sigma_px);
        rows.push(vec![
            ids[m.photo].clone(),
            m.point.clone(),
            num(m.xy_px[0]),
            num(m.xy_px[1]),
            sigma.map(num).unwrap_or_default(),
            "photomodeler".into(),
        ]);
    }
    if !left_out.is_empty() {
        let more = if left_out.len() > 10 { ", …" } else { "" };
        warnings.push(format!(
            "{}: {} mark(s) of points that are neither control nor object points of the export were left out (as DBAT does), lines {}{more}",
            req.export_path.display(),
            left_out.len(),
            left_out[..left_out.len().min(10)].join(", ")
        ));
    }
    let marks = rows.len();
    let measurements = to_text("photo,point,x_px,y_px,sigma_px,source", rows);
    let control = to_text(
        "point,role,x,y,z,sx,sy,sz",
        frame.control.iter().map(|c| {
            let mut r = vec![c.id.clone(), "control".into()];
            r.extend(c.xyz.iter().map(|v| num(*v)));
            r.extend(c.sigma.iter().map(|v| num(*v)));
            r
        }),
    );
    let control_ids: HashSet<&str> = frame.control.iter().map(|c| c.id.as_str()).collect();
    let points = to_text(
        "point,x,y,z,sx,sy,sz",
        export.points.iter().map(|p| {
            let mut r = vec![p.id.clone()];
            r.extend(frame.project(p.xyz).iter().map(|v| num(*v)));
            r.extend(p.sigma.iter().map(|v| num(*v)));
            r
        }),
    );
    let summary = Imported {
        project: req.out_dir.join("project.toml"),
        photos: export.photos.len(),
        oriented_photos: if req.without_orientation {
            0
        } else {
            export.photos.len()
        },
        marks,
        control_points: frame.control.len(),
        fixed_control_points: frame.control.iter().filter(|c| c.sigma == [0.0; 3]).count(),
        tie_points: export
            .points
            .iter()
            .filter(|p| !control_ids.contains(p.id.as_str()))
            .count(),
        offset_m: None,
        offset_spread_m: None,
        sigma_px,
        warnings: Vec::new(),
        drops: Vec::new(),
    };
    let texts = vec![
        ("project.toml", project_toml(req, sigma_px)),
        ("camera.toml", camera_toml(req)),
        ("exposures.csv", exposures),
        ("measurements.csv", measurements),
        ("control.csv", control),
        ("photomodeler_points.csv", points),
    ];
    Ok(Built { texts, summary })
}

/// exposures.csv: the perspective centre (no lever arm, so the "antenna" is the centre) and packmap's
/// ω φ κ, as approximations (no σ): `adjust` estimates every photo freely, as DBAT does.
fn exposures_csv(req: &ImportRequest<'_>, frame: &Frame, ids: &[String]) -> String {
    let rows = req.export.photos.iter().zip(ids).map(|(p, id)| {
        let mut r = vec![id.clone(), CAMERA_ID.into(), p.image.clone()];
        if req.without_orientation {
            r.extend(std::iter::repeat_n(String::new(), 6));
        } else {
            let [x, y, z, kappa, phi, omega] = p.outer;
            r.extend(frame.project([x, y, z]).iter().map(|v| num(*v)));
            r.extend(
                angles::packmap_opk_deg(kappa, phi, omega)
                    .iter()
                    .map(|v| num(*v)),
            );
        }
        r
    });
    to_text(
        "photo,camera,image,x_m,y_m,z_m,omega_deg,phi_deg,kappa_deg",
        rows,
    )
}

fn camera_toml(req: &ImportRequest<'_>) -> String {
    let file = CameraFile {
        camera: CameraSection {
            id: CAMERA_ID.into(),
            model: Some(format!(
                "PhotoModeler camera of {}",
                req.export_path
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            )),
            width_px: Some(req.image_size.0),
            height_px: Some(req.image_size.1),
            pixel_size_um: Some(req.pixel_mm * 1000.0),
        },
        interior: InteriorSection::from_values(req.interior.values, [None; 10]),
        estimate: EstimateSection::default(),
        lever_arm: None,
        boresight: None,
    };
    format!(
        "# PhotoModeler's default camera, converted by packmap import photomodeler (held fixed, as DBAT does)\n{}",
        file.to_toml()
    )
}

fn project_toml(req: &ImportRequest<'_>, sigma_px: f64) -> String {
    let name = req.export_path.file_stem().map_or_else(
        || "photomodeler".into(),
        |n| n.to_string_lossy().into_owned(),
    );
    let frame = match req.control {
        Some((path, _)) => format!(
            "the frame of the control file {} (its grid, metres); the export's coordinates are shifted into it",
            path.display()
        ),
        None => "the export's own frame (metres)".into(),
    };
    format!(
        "# Imported by packmap import photomodeler from {export} (\"{title}\").\n\
         # Frame: {frame}.\n\
         # photomodeler_points.csv holds PhotoModeler's adjusted 3-D points in this frame, for comparison;\n\
         # adjust does not read it (it intersects the tie points from the oriented photos).\n\
         [project]\n\
         name = {name:?}\n\
         frame = \"local\"\n\
         \n\
         [inputs]\n\
         exposures = \"exposures.csv\"\n\
         measurements = \"measurements.csv\"\n\
         control = \"control.csv\"\n\
         cameras = [\"camera.toml\"]\n\
         \n\
         [observations]\n\
         image.sigma_px = {sigma_px:?}   # the export's σ of its marks\n\
         \n\
         [quality]\n\
         # PhotoModeler and DBAT reject no observation; set true to screen the marks.\n\
         snooping = false\n",
        export = req.export_path.display(),
        title = req.export.title.replace('"', "'"),
    )
}
