//! The imported project's frame and its control points.
//!
//! With a control file the project is in the file's frame (a projected grid, metres): PhotoModeler's
//! frame is that frame shifted, so every export coordinate (photo positions, points) has the shift
//! subtracted. The shift is estimated as DBAT's `prague2016_pm.m` does: the mean over the control points
//! of export − file. The per-point shifts spread by a few times the control's σ (PhotoModeler's
//! adjusted control against the file's prior; 0.06 m on w-op0); a spread over 1 mm + 3 × (mean σ of
//! both), per axis, means the frames differ by more than a shift, and is warned about. (DBAT warns
//! above 1 mm + 1 × that sum, which w-op0's own data exceeds.)
//!
//! Without a control file the project stays in the export's frame and its control block is the
//! control, with PhotoModeler's σ as priors (a negative σ, PhotoModeler's mark of a fixed point, and
//! σ 0 make a fixed point).

use std::collections::HashMap;

use super::export::{ImportError, PmPoint};
use super::{ControlPoint, ImportRequest};

/// A control point of the project: id, coordinates in the project's frame, σ (all 0: fixed).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ControlOut {
    pub(super) id: String,
    pub(super) xyz: [f64; 3],
    pub(super) sigma: [f64; 3],
}

pub(super) struct Frame {
    /// Export − control file (DBAT's mean offset); project = export − offset.
    pub(super) offset: Option<[f64; 3]>,
    pub(super) spread: Option<[f64; 3]>,
    pub(super) control: Vec<ControlOut>,
    pub(super) warnings: Vec<String>,
}

impl Frame {
    pub(super) fn of(req: &ImportRequest<'_>) -> Result<Frame, ImportError> {
        match req.control {
            None => Ok(Frame {
                offset: None,
                spread: None,
                control: from_export(req)?,
                warnings: Vec::new(),
            }),
            Some((path, points)) => from_file(req, path, points),
        }
    }

    /// An export coordinate in the project's frame.
    pub(super) fn project(&self, xyz: [f64; 3]) -> [f64; 3] {
        let o = self.offset.unwrap_or([0.0; 3]);
        [xyz[0] - o[0], xyz[1] - o[1], xyz[2] - o[2]]
    }
}

fn from_export(req: &ImportRequest<'_>) -> Result<Vec<ControlOut>, ImportError> {
    req.export
        .control
        .iter()
        .map(|p| {
            let fixed = p.sigma.iter().all(|s| *s <= 0.0);
            if !fixed && !p.sigma.iter().all(|s| *s > 0.0) {
                return Err(ImportError::At {
                    path: req.export_path.display().to_string(),
                    line: p.line,
                    message: format!(
                        "control point {}: σ {}, {}, {}: expected all > 0 (a prior) or all ≤ 0 (fixed)",
                        p.id, p.sigma[0], p.sigma[1], p.sigma[2]
                    ),
                });
            }
            Ok(ControlOut {
                id: p.id.clone(),
                xyz: p.xyz,
                sigma: if fixed { [0.0; 3] } else { p.sigma },
            })
        })
        .collect()
}

fn from_file(
    req: &ImportRequest<'_>,
    path: &std::path::Path,
    file: &[ControlPoint],
) -> Result<Frame, ImportError> {
    let by_id: HashMap<&str, &ControlPoint> = file.iter().map(|c| (c.id.as_str(), c)).collect();
    // Every control point PhotoModeler used must be in the file (DBAT refuses the same).
    if let Some(p) = req
        .export
        .control
        .iter()
        .find(|p| !by_id.contains_key(p.id.as_str()))
    {
        return Err(ImportError::File {
            path: path.display().to_string(),
            message: format!(
                "no point {}, a control point of the export {} (line {}); the file's ids must be the export's point ids",
                p.id,
                req.export_path.display(),
                p.line
            ),
        });
    }
    // The shift from the export's control points; an export without any (PhotoModeler ran without
    // control) is tied to the file by its object points of the file's ids.
    let tie = if req.export.control.is_empty() {
        &req.export.points
    } else {
        &req.export.control
    };
    let pairs: Vec<(&PmPoint, &ControlPoint)> = tie
        .iter()
        .filter_map(|p| by_id.get(p.id.as_str()).map(|c| (p, *c)))
        .collect();
    if pairs.is_empty() {
        return Err(ImportError::File {
            path: path.display().to_string(),
            message: format!(
                "no point of the file is a point of the export {}, so its frame cannot be tied to the file's",
                req.export_path.display()
            ),
        });
    }
    let n = pairs.len() as f64;
    let mut offset = [0.0; 3];
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let (mut post, mut prior) = ([0.0; 3], [0.0; 3]);
    for (p, c) in &pairs {
        for a in 0..3 {
            let d = p.xyz[a] - c.xyz[a];
            offset[a] += d / n;
            lo[a] = lo[a].min(d);
            hi[a] = hi[a].max(d);
            post[a] += p.sigma[a].max(0.0) / n;
            prior[a] += c.sigma[a] / n;
        }
    }
    let spread = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let mut warnings = Vec::new();
    let bound: [f64; 3] = std::array::from_fn(|a| 1e-3 + 3.0 * (post[a] + prior[a]));
    if (0..3).any(|a| spread[a] > bound[a]) {
        warnings.push(format!(
            "{}: the export's control differs from the file's by more than a shift: the per-point offsets spread by {:.4}, {:.4}, {:.4} m (allowed {:.4}, {:.4}, {:.4} m)",
            path.display(),
            spread[0],
            spread[1],
            spread[2],
            bound[0],
            bound[1],
            bound[2]
        ));
    }
    let marked: std::collections::HashSet<&str> =
        req.export.points.iter().map(|p| p.id.as_str()).collect();
    let unused: Vec<&str> = file
        .iter()
        .filter(|c| !marked.contains(c.id.as_str()))
        .map(|c| c.id.as_str())
        .collect();
    if !unused.is_empty() {
        warnings.push(format!(
            "{}: {} point(s) are no point of the export, left out: {}",
            path.display(),
            unused.len(),
            unused.join(", ")
        ));
    }
    let control = file
        .iter()
        .filter(|c| marked.contains(c.id.as_str()))
        .map(|c| ControlOut {
            id: c.id.clone(),
            xyz: c.xyz,
            sigma: c.sigma,
        })
        .collect();
    Ok(Frame {
        offset: Some(offset),
        spread: Some(spread),
        control,
        warnings,
    })
}
