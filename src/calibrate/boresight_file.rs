//! Files of `packmap calibrate boresight`: the input table of adjusted orientations with compass
//! attitudes, and the calibration file it writes.
//!
//! **Input** (CSV with a header; RFC 4180; column order free, names fixed):
//!
//! | column | content |
//! |---|---|
//! | `photo` | exposure name |
//! | `omega_deg`, `phi_deg`, `kappa_deg` | adjusted `R_M^c = Rz(κ)Ry(φ)Rx(ω)` (bundle.md §1), mapping frame = the local level (ENU) at the target field |
//! | `roll_deg`, `pitch_deg`, `azimuth_deg` | compass attitude of the exposure, azimuth **true** (declination applied; yaw = −azimuth) |
//! | `x_m`, `y_m`, `z_m` | optional: adjusted perspective centre, same frame |
//! | `gps_x_m`, `gps_y_m`, `gps_z_m` | optional: GPS antenna position, same frame — with the centre, gives the lever arm |
//!
//! `R_ll^M` is taken as the identity: within a target field the local level turns by 1.6e−7 rad per metre
//! from the frame's origin (bundle.md §1), far below the compass' resolution.
//!
//! **Output** (TOML): `[boresight]` and `[lever_arm]` in the camera file's form (bundle.md §2.3), ready to
//! replace those tables, plus `[calibration]` with the spread and the per-exposure residuals.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::boresight::{BoresightExposure, BoresightResult, LeverArmExposure, LeverArmResult};
use super::error::{CalibrateError, Result};
use crate::bundle::rotation;

/// The exposures of an input table.
#[derive(Debug, Clone, PartialEq)]
pub struct BoresightInput {
    pub boresight: Vec<BoresightExposure>,
    /// Rows with both the centre and the GPS antenna.
    pub lever_arm: Vec<LeverArmExposure>,
}

const REQUIRED: [&str; 7] = [
    "photo",
    "omega_deg",
    "phi_deg",
    "kappa_deg",
    "roll_deg",
    "pitch_deg",
    "azimuth_deg",
];
const CENTRE: [&str; 3] = ["x_m", "y_m", "z_m"];
const ANTENNA: [&str; 3] = ["gps_x_m", "gps_y_m", "gps_z_m"];

/// Parse an input table's text; `path` names it in errors.
pub fn parse_input(text: &str, path: &Path) -> Result<BoresightInput> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| CalibrateError::at_line(path, 1, format!("cannot read the header: {e}")))?
        .clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    let mut index = Vec::new();
    for name in REQUIRED {
        index.push(column(name).ok_or_else(|| {
            CalibrateError::at_line(
                path,
                1,
                format!("no column {name:?}; expected {}", REQUIRED.join(",")),
            )
        })?);
    }
    let optional = |names: [&str; 3]| -> Result<Option<[usize; 3]>> {
        let found: Vec<Option<usize>> = names.iter().map(|n| column(n)).collect();
        match found.iter().filter(|f| f.is_some()).count() {
            0 => Ok(None),
            3 => Ok(Some([0, 1, 2].map(|k| found[k].unwrap_or(0)))),
            _ => Err(CalibrateError::at_line(
                path,
                1,
                format!("columns {} must come together", names.join(",")),
            )),
        }
    };
    let centre = optional(CENTRE)?;
    let antenna = optional(ANTENNA)?;
    let mut out = BoresightInput {
        boresight: Vec::new(),
        lever_arm: Vec::new(),
    };
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            CalibrateError::at_line(path, line, format!("not a valid CSV row: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let number = |i: usize, name: &str| -> Result<f64> {
            let field = record.get(i).unwrap_or("");
            field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    CalibrateError::at_line(
                        path,
                        line,
                        format!("{name} = {field:?}: expected a finite number"),
                    )
                })
        };
        let photo = record.get(index[0]).unwrap_or("").to_string();
        if photo.is_empty() {
            return Err(CalibrateError::at_line(
                path,
                line,
                "photo: expected a name",
            ));
        }
        let mut v = [0.0; 6];
        for k in 0..6 {
            v[k] = number(index[k + 1], REQUIRED[k + 1])?.to_radians();
        }
        if v[4].to_degrees().abs() > 80.0 {
            return Err(CalibrateError::at_line(
                path,
                line,
                format!(
                    "pitch_deg = {}: beyond ±80° the compass attitude is unreliable (bundle.md §3.3)",
                    v[4].to_degrees()
                ),
            ));
        }
        let camera_rotation = rotation::from_opk(v[0], v[1], v[2]);
        out.boresight.push(BoresightExposure {
            photo: photo.clone(),
            camera_rotation,
            local_level_to_mapping: Matrix3::identity(),
            // yaw = −azimuth (thesis §3.3).
            roll_pitch_yaw: Vector3::new(v[3], v[4], -v[5]),
        });
        let blank = |cols: [usize; 3]| cols.iter().all(|&i| record.get(i).unwrap_or("").is_empty());
        if let (Some(c), Some(a)) = (centre, antenna)
            && !(blank(c) && blank(a))
        {
            let triple = |cols: [usize; 3], names: [&str; 3]| -> Result<Vector3<f64>> {
                Ok(Vector3::new(
                    number(cols[0], names[0])?,
                    number(cols[1], names[1])?,
                    number(cols[2], names[2])?,
                ))
            };
            out.lever_arm.push(LeverArmExposure {
                photo,
                camera_rotation,
                centre: triple(c, CENTRE)?,
                antenna: triple(a, ANTENNA)?,
            });
        }
    }
    Ok(out)
}

/// The table form of exposures (the inverse of [`parse_input`] up to rounding; `R_ll^M` is dropped, as
/// the input form assumes it is the identity).
pub(crate) fn input_to_csv(input: &BoresightInput) -> String {
    let mut out = String::from(
        "photo,omega_deg,phi_deg,kappa_deg,roll_deg,pitch_deg,azimuth_deg,x_m,y_m,z_m,gps_x_m,gps_y_m,gps_z_m\n",
    );
    for b in &input.boresight {
        let (o, f, k) = rotation::to_opk(&(b.camera_rotation * b.local_level_to_mapping));
        let r = b.roll_pitch_yaw.map(f64::to_degrees);
        out.push_str(&format!(
            "{},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}",
            b.photo,
            o.to_degrees(),
            f.to_degrees(),
            k.to_degrees(),
            r.x,
            r.y,
            -r.z
        ));
        match input.lever_arm.iter().find(|l| l.photo == b.photo) {
            Some(l) => out.push_str(&format!(
                ",{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}\n",
                l.centre.x, l.centre.y, l.centre.z, l.antenna.x, l.antenna.y, l.antenna.z
            )),
            None => out.push_str(",,,,,,\n"),
        }
    }
    out
}

pub(crate) fn read_input(path: &Path) -> Result<BoresightInput> {
    let text = crate::input::read_to_string(path).map_err(|e| CalibrateError::read(path, e))?;
    parse_input(&text, path)
}

#[derive(Debug, Serialize)]
struct BoresightTable {
    omega_phi_kappa_deg: [f64; 3],
    sigma_deg: [f64; 3],
    estimate: bool,
}

#[derive(Debug, Serialize)]
struct LeverArmTable {
    xyz_m: [f64; 3],
    sigma_m: [f64; 3],
    estimate: bool,
}

#[derive(Debug, Serialize)]
struct Provenance {
    method: String,
    source: String,
    exposures: usize,
    /// Misalignment from the nominal mount, R_b^c = P_b^c·exp([δ]×), δ about the body axes, degrees.
    misalignment_deg: [f64; 3],
    spread_deg: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    lever_arm_exposures: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lever_arm_spread_m: Option<[f64; 3]>,
    residuals: Vec<Residual>,
}

#[derive(Debug, Serialize)]
struct Residual {
    photo: String,
    /// About body x (right), y (forward), z (up), degrees.
    boresight_deg: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    lever_arm_m: Option<[f64; 3]>,
}

#[derive(Debug, Serialize)]
struct OutputFile {
    boresight: BoresightTable,
    #[serde(skip_serializing_if = "Option::is_none")]
    lever_arm: Option<LeverArmTable>,
    calibration: Provenance,
}

/// The calibration file's text.
pub fn to_toml(b: &BoresightResult, lever: Option<&LeverArmResult>, source: &str) -> String {
    let deg = |v: Vector3<f64>| -> [f64; 3] { v.map(f64::to_degrees).into() };
    let residuals = b
        .residuals
        .iter()
        .map(|(photo, d)| Residual {
            photo: photo.clone(),
            boresight_deg: deg(*d),
            lever_arm_m: lever.and_then(|l| {
                l.residuals
                    .iter()
                    .find(|(p, _)| p == photo)
                    .map(|(_, r)| (*r).into())
            }),
        })
        .collect();
    let file = OutputFile {
        boresight: BoresightTable {
            omega_phi_kappa_deg: b.omega_phi_kappa_deg(),
            sigma_deg: deg(b.sigma),
            estimate: false,
        },
        lever_arm: lever.map(|l| LeverArmTable {
            xyz_m: l.lever_arm.into(),
            sigma_m: l.sigma.into(),
            estimate: false,
        }),
        calibration: Provenance {
            method: "target_field".into(),
            source: source.into(),
            exposures: b.residuals.len(),
            misalignment_deg: b.misalignment_deg().into(),
            spread_deg: deg(b.spread),
            lever_arm_exposures: lever.map(|l| l.residuals.len()),
            lever_arm_spread_m: lever.map(|l| l.spread.into()),
            residuals,
        },
    };
    let body = toml::to_string(&file).unwrap_or_default();
    format!(
        "# packmap boresight and lever-arm calibration (attitude.md §2.4, bundle.md §2.3, §3.2, §3.3)\n\
         # [boresight]: R_b^c = Rz(κ)Ry(φ)Rx(ω); sigma_deg about the body axes of R_b^c·exp([δ]×), σ of the mean.\n\
         # [lever_arm]: the antenna relative to the perspective centre, camera frame (x left, y up, z forward).\n\
         # Both replace the tables of the same name in the camera file.\n\n{body}"
    )
}

pub(crate) fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| CalibrateError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_names_bad_fields() {
        let text = "photo,omega_deg,phi_deg,kappa_deg,roll_deg,pitch_deg,azimuth_deg\n\
                    IMG_1,-90,0,180,0,0,0\n\
                    IMG_2,-90,0,180,0,x,0\n";
        let err = parse_input(text, Path::new("o.csv"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("o.csv:3: pitch_deg = \"x\""), "{err}");
        let ok = parse_input(&text.replace(",x,", ",0,"), Path::new("o.csv")).expect("parses");
        assert_eq!(ok.boresight.len(), 2);
        assert!(ok.lever_arm.is_empty());
        // A level camera looking north with the nominal mount: R_M^c = P_b^c (bundle.md §1 unit test).
        let r = ok.boresight[0].camera_rotation;
        assert!((r - rotation::nominal_mount()).amax() < 1e-12);
        let err = parse_input("photo,omega_deg\nA,1\n", Path::new("o.csv"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("o.csv:1: no column \"phi_deg\""), "{err}");
        let err = parse_input(
            "photo,omega_deg,phi_deg,kappa_deg,roll_deg,pitch_deg,azimuth_deg,x_m\n",
            Path::new("o.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("must come together"), "{err}");
    }
}
