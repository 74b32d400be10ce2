//! The picker's and `packmap measure`'s geometric inputs: navigation orientations from an
//! `exposures.csv` (postprocess.md §5.1, through the one exposures reader), adjusted orientations
//! from an `orientations.csv`, and
//! object points from a `control.csv` or an adjustment's `points.csv` (bundle.md §8: `point`, `x`,
//! `y`, `z` in the mapping frame).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::camera_file::NOMINAL_BORESIGHT_DEG;
use super::geometry::Orientation;
use super::read::Project;
use crate::bundle::frames::MappingFrame;
use crate::bundle::rotation::from_opk;
use crate::geodesy::ecef_to_geodetic_rad;

#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} line {line}: {message}")]
    Invalid {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// A row of exposures.csv refused by the one exposures reader (it names the file and line).
    #[error(transparent)]
    Exposures(#[from] super::error::LoadError),
}

/// A CSV file: its header and its records with their line numbers.
pub(crate) type Table = (Vec<String>, Vec<(usize, Vec<String>)>);

/// A CSV file read and parsed by the project's one CSV reader (`csv.rs`: RFC 4180, `#` comments, a
/// BOM dropped, every row as long as the header); its errors name the file and the line.
fn parsed(path: &Path) -> Result<super::csv::Table, InputError> {
    let text = crate::input::read_to_string(path).map_err(|source| InputError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    super::csv::parse(&text).map_err(|e| at_line(path, e))
}

/// A CSV error of `path` as the picker's input error.
fn at_line(path: &Path, e: super::csv::CsvError) -> InputError {
    InputError::Invalid {
        path: path.to_path_buf(),
        line: e.line,
        message: e.message,
    }
}

/// A CSV file with the columns `required`, as its header and its rows.
pub(crate) fn table(path: &Path, required: &[&str]) -> Result<Table, InputError> {
    let t = parsed(path)?;
    if let Some(r) = required.iter().find(|r| !t.header.iter().any(|h| h == *r)) {
        return Err(InputError::Invalid {
            path: path.to_path_buf(),
            line: 1,
            message: format!("expected a column {r:?} (have {})", t.header.join(",")),
        });
    }
    Ok((t.header, t.rows))
}

pub(crate) fn field<'a>(header: &[String], row: &'a [String], name: &str) -> Option<&'a str> {
    header
        .iter()
        .position(|h| h == name)
        .and_then(|k| row.get(k))
        .map(String::as_str)
        .filter(|s| !s.is_empty())
}

pub(crate) fn number(
    path: &Path,
    line: usize,
    name: &str,
    s: Option<&str>,
) -> Result<Option<f64>, InputError> {
    match s {
        None => Ok(None),
        Some(s) => s
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Some)
            .ok_or_else(|| InputError::Invalid {
                path: path.to_path_buf(),
                line,
                message: format!("{name} {s:?}: expected a finite number"),
            }),
    }
}

/// The six numeric fields `names` of a row; `None` when any is blank (an incomplete row is skipped),
/// an error naming the field when one is not a number.
fn six_numbers(
    path: &Path,
    line: usize,
    header: &[String],
    row: &[String],
    names: &[&str],
) -> Result<Option<[f64; 6]>, InputError> {
    let mut v = [0.0; 6];
    let mut complete = true;
    for (k, name) in names.iter().enumerate().take(6) {
        match number(path, line, name, field(header, row, name))? {
            Some(x) => v[k] = x,
            None => complete = false,
        }
    }
    Ok(complete.then_some(v))
}

/// A photo's navigation orientation and its antenna (ECEF).
pub(crate) type Navigated = (Orientation, Vector3<f64>);

/// The navigation orientations of the photos of an `exposures.csv`, read by the one exposures reader
/// (`exposures.rs`: the same columns, forms and checks as `adjust`), with each photo's antenna (ECEF;
/// the project's own coordinates in a `frame = "local"` project). The attitude is the compass' roll,
/// pitch and azimuth through the row's camera's boresight, or the row's ω φ κ (`R_M^c`, bundle.md
/// §8) where it has no compass angles; the centre is `r_c = p − R_E^cᵀ a` (§2.1). A row without a
/// position or an attitude (a photo without a mark, say) has none. Returns the orientations and the
/// mapping frame, which defaults to the local level at the mean antenna (bundle.md §1).
pub(crate) fn read_exposures(
    path: &Path,
    project: &Project,
) -> Result<(Vec<Navigated>, MappingFrame), InputError> {
    let table = parsed(path)?;
    table
        .check_columns(&super::exposures_columns::COLUMNS, &["photo"])
        .map_err(|e| at_line(path, e))?;
    let ids: Vec<String> = project.cameras.iter().map(|c| c.id.clone()).collect();
    let rows = super::exposures::read_exposures(path, &table, &project.schema, &ids)?;
    let with: Vec<Vector3<f64>> = rows.iter().filter_map(|r| r.ecef).collect();
    let mean = (!with.is_empty()).then(|| with.iter().sum::<Vector3<f64>>() / with.len() as f64);
    let frame = project.frame_or(mean);
    let r_em = match &frame {
        MappingFrame::Ecef | MappingFrame::Local => nalgebra::Matrix3::identity(),
        MappingFrame::LocalLevel { lat, lon, .. } => crate::geodesy::ecef_to_enu_rad(*lat, *lon),
    };
    let mut out = Vec::new();
    for r in &rows {
        let Some(antenna) = r.ecef else { continue };
        let camera = project.cameras.get(r.camera);
        let (lever, bore) = camera.map_or(([0.0; 3], NOMINAL_BORESIGHT_DEG), |c| {
            (c.lever_arm, c.boresight_deg)
        });
        let orientation = match (r.rpy, r.opk) {
            // The compass: the same orientation as a lat/lon/h, roll/pitch/azimuth row gives.
            (Some(rpy), _) => {
                let (lat, lon, h) = ecef_to_geodetic_rad(&antenna);
                let [roll, pitch, yaw] = [rpy.x, rpy.y, rpy.z].map(f64::to_degrees);
                Orientation::from_antenna_attitude(
                    &r.id,
                    lat.to_degrees(),
                    lon.to_degrees(),
                    h,
                    [roll, pitch, -yaw],
                    lever,
                    bore,
                )
            }
            (None, Some(o)) => {
                let r_ec = from_opk(o.x, o.y, o.z) * r_em;
                Orientation {
                    photo: r.id.clone(),
                    centre: antenna - r_ec.transpose() * Vector3::from(lever),
                    r_ec,
                }
            }
            (None, None) => continue,
        };
        out.push((orientation, antenna));
    }
    Ok((out, frame))
}

/// Adjusted orientations of an adjustment's `orientations.csv` (bundle.md §8): the perspective centre
/// `pc_x, pc_y, pc_z` and `R_M^c` as `omega_deg, phi_deg, kappa_deg`, in the mapping frame `frame`.
/// In ECEF, `R_E^c = R_M^c R_E^M` with `R_E^M = R_CT^{l_o}` for a local level (bundle.md §1).
pub(crate) fn read_orientations(
    path: &Path,
    frame: &MappingFrame,
) -> Result<Vec<Orientation>, InputError> {
    let cols = [
        "photo",
        "pc_x",
        "pc_y",
        "pc_z",
        "omega_deg",
        "phi_deg",
        "kappa_deg",
    ];
    let (header, rows) = table(path, &cols)?;
    let r_em = match frame {
        MappingFrame::Ecef | MappingFrame::Local => nalgebra::Matrix3::identity(),
        MappingFrame::LocalLevel { lat, lon, .. } => crate::geodesy::ecef_to_enu_rad(*lat, *lon),
    };
    let mut out = Vec::new();
    for (line, row) in rows {
        let Some(photo) = field(&header, &row, "photo") else {
            continue;
        };
        let Some(v) = six_numbers(path, line, &header, &row, &cols[1..])? else {
            continue;
        };
        let [o, p, k] = [v[3], v[4], v[5]].map(f64::to_radians);
        out.push(Orientation {
            photo: photo.to_string(),
            r_ec: crate::bundle::rotation::from_opk(o, p, k) * r_em,
            centre: frame.to_ecef(&Vector3::new(v[0], v[1], v[2])),
        });
    }
    Ok(out)
}

/// Object points (name, ECEF) of a `control.csv` or `points.csv` in the mapping frame `frame`.
pub(crate) fn read_points(
    path: &Path,
    frame: &MappingFrame,
) -> Result<Vec<(String, Vector3<f64>)>, InputError> {
    let (header, rows) = table(path, &["point", "x", "y", "z"])?;
    let mut out = Vec::new();
    for (line, row) in rows {
        let Some(name) = field(&header, &row, "point") else {
            continue;
        };
        let mut x = [0.0; 3];
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            x[k] = number(path, line, c, field(&header, &row, c))?.ok_or_else(|| {
                InputError::Invalid {
                    path: path.to_path_buf(),
                    line,
                    message: format!("{c}: expected a number"),
                }
            })?;
        }
        out.push((name.to_string(), frame.to_ecef(&Vector3::from(x))));
    }
    Ok(out)
}

/// The points of a `control.csv` (name, ECEF, role `control` or `check`), through the one control
/// reader (`control.rs`), in the mapping frame `frame`.
pub(crate) fn read_control(
    path: &Path,
    frame: &MappingFrame,
) -> Result<Vec<(String, Vector3<f64>, String)>, InputError> {
    let table = parsed(path)?;
    Ok(super::control::rows_of(&table)
        .map_err(|e| at_line(path, e))?
        .into_iter()
        .map(|r| (r.point, frame.to_ecef(&r.xyz), r.role.word().to_string()))
        .collect())
}

/// Point roles (`control`, `check`) of a `control.csv`.
pub(crate) fn read_roles(path: &Path) -> Result<Vec<(String, String)>, InputError> {
    // The frame does not matter for the roles.
    Ok(read_control(path, &MappingFrame::Local)?
        .into_iter()
        .map(|(name, _, role)| (name, role))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bundle::camera::Interior;
    use crate::bundle::rotation::to_opk;
    use crate::geodesy::ecef_to_enu_rad;

    #[test]
    fn adjusted_orientations_round_trip_through_the_mapping_frame() {
        let (lat, lon) = (51.08f64.to_radians(), (-114.13f64).to_radians());
        let frame = MappingFrame::LocalLevel {
            lat,
            lon,
            h: 1100.0,
        };
        let truth = Orientation::from_antenna_attitude(
            "IMG_0001",
            51.0801,
            -114.1302,
            1101.7,
            [0.8, 6.0, 21.9],
            [0.0, 0.45, -0.1],
            [-90.4, 0.3, 179.5],
        );
        // As `packmap adjust` writes it: R_M^c as ω φ κ (5 decimals), the centre in the mapping frame.
        let (o, p, k) = to_opk(&(truth.r_ec * ecef_to_enu_rad(lat, lon).transpose()));
        let pc = frame.from_ecef(&truth.centre);
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("orientations.csv");
        std::fs::write(
            &path,
            format!(
                "photo,camera,pc_x,pc_y,pc_z,omega_deg,phi_deg,kappa_deg\nIMG_0001,dc260,{:.4},{:.4},{:.4},{:.5},{:.5},{:.5}\n",
                pc.x,
                pc.y,
                pc.z,
                o.to_degrees(),
                p.to_degrees(),
                k.to_degrees()
            ),
        )
        .expect("write");
        let read = read_orientations(&path, &frame).expect("read");
        assert_eq!(read.len(), 1);
        let io = Interior::ideal(1702.4, 765.2, 509.8);
        let x = truth.centre + truth.r_ec.transpose() * Vector3::new(3.0, -2.0, 40.0);
        let (a, b) = (
            truth.project(&io, &x).expect("a"),
            read[0].project(&io, &x).expect("b"),
        );
        assert!((a - b).amax() < 0.01, "{a:?} {b:?}");
        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, "photo,pc_x\nA,1\n").expect("write");
        let e = read_orientations(&bad, &frame).expect_err("columns");
        assert!(e.to_string().contains("pc_y"), "{e}");
    }
}
