//! The camera file (bundle.md §2.3): one schema, one reader, one writer, one set of defaults and one
//! wording of its errors, for the adjustment, the calibrations, the point picker and the simulator.
//!
//! Defaults: `c`, `xo`, `yo` are required, the other interior parameters are 0 when absent; no σ means
//! no prior; no `[lever_arm]` is a zero lever arm; no `[boresight]` is the nominal mount P_b^c
//! (−90°, 0°, 180°, bundle.md §1). Unknown tables and keys are errors with line and column.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bundle::camera::IO_NAMES;

pub(crate) use crate::bundle::rotation::NOMINAL_BORESIGHT_DEG;

/// A camera file that cannot be used; the message names the file and the key.
/// The largest image side accepted in a camera file, px.
pub(crate) const MAX_IMAGE_SIDE_PX: u32 = 65_535;
/// The smallest image side [px] a camera may have: below it no target can be centred and a
/// distortion refit has no grid (a 1 × 1 px camera was converted without a word).
pub(crate) const MIN_IMAGE_SIDE_PX: u32 = 16;

#[derive(Debug, thiserror::Error)]
pub enum CameraFileError {
    // The I/O error is part of the message and not a `#[source]`, so that `{:#}` at the CLI does not
    // print it twice.
    #[error("{path}: cannot read: {error}")]
    Read { path: String, error: std::io::Error },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

fn invalid(path: &Path, message: impl Into<String>) -> CameraFileError {
    CameraFileError::Invalid {
        path: path.display().to_string(),
        message: message.into(),
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// The `camera` column of exposures.csv.
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_px: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_px: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pixel_size_um: Option<f64>,
}

/// `[interior]` (thesis 2.21) with its `[interior.sigma]` priors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteriorSection {
    pub(crate) c: f64,
    pub(crate) xo: f64,
    pub(crate) yo: f64,
    #[serde(default)]
    pub(crate) k1: f64,
    #[serde(default)]
    pub(crate) k2: f64,
    #[serde(default)]
    pub(crate) k3: f64,
    #[serde(default)]
    pub(crate) p1: f64,
    #[serde(default)]
    pub(crate) p2: f64,
    #[serde(default)]
    pub(crate) b1: f64,
    #[serde(default)]
    pub(crate) b2: f64,
    #[serde(default, skip_serializing_if = "SigmaSection::is_empty")]
    pub sigma: SigmaSection,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SigmaSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) c: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) xo: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) yo: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) k1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) k2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) k3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) p1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) p2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) b1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) b2: Option<f64>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimateSection {
    /// Interior parameters to estimate, by name (`IO_NAMES`).
    #[serde(default)]
    pub(crate) interior: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeverArmSection {
    /// The antenna relative to the perspective centre, camera frame, m.
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) xyz_m: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::config::exact_opt")]
    pub(crate) sigma_m: Option<[f64; 3]>,
    #[serde(default)]
    pub(crate) estimate: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoresightSection {
    /// R_b^c = R_z(κ)R_y(φ)R_x(ω), degrees.
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) omega_phi_kappa_deg: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::config::exact_opt")]
    pub(crate) sigma_deg: Option<[f64; 3]>,
    #[serde(default)]
    pub(crate) estimate: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    pub camera: CameraSection,
    pub interior: InteriorSection,
    #[serde(default, skip_serializing_if = "EstimateSection::is_empty")]
    pub estimate: EstimateSection,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lever_arm: Option<LeverArmSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight: Option<BoresightSection>,
}

impl SigmaSection {
    fn is_empty(&self) -> bool {
        self.to_array().iter().all(Option::is_none)
    }

    /// σ in the order of [`IO_NAMES`].
    pub fn to_array(&self) -> [Option<f64>; 10] {
        [
            self.c, self.xo, self.yo, self.k1, self.k2, self.k3, self.p1, self.p2, self.b1, self.b2,
        ]
    }

    pub(crate) fn from_array(s: [Option<f64>; 10]) -> Self {
        SigmaSection {
            c: s[0],
            xo: s[1],
            yo: s[2],
            k1: s[3],
            k2: s[4],
            k3: s[5],
            p1: s[6],
            p2: s[7],
            b1: s[8],
            b2: s[9],
        }
    }
}

impl EstimateSection {
    fn is_empty(&self) -> bool {
        self.interior.is_empty()
    }
}

impl InteriorSection {
    /// Values in the order of [`IO_NAMES`].
    pub fn values(&self) -> [f64; 10] {
        [
            self.c, self.xo, self.yo, self.k1, self.k2, self.k3, self.p1, self.p2, self.b1, self.b2,
        ]
    }

    pub fn from_values(v: [f64; 10], sigma: [Option<f64>; 10]) -> Self {
        InteriorSection {
            c: v[0],
            xo: v[1],
            yo: v[2],
            k1: v[3],
            k2: v[4],
            k3: v[5],
            p1: v[6],
            p2: v[7],
            b1: v[8],
            b2: v[9],
            sigma: SigmaSection::from_array(sigma),
        }
    }
}

fn finite3(path: &Path, key: &str, v: &[f64; 3], positive: bool) -> Result<(), CameraFileError> {
    match v
        .iter()
        .find(|x| !x.is_finite() || (positive && **x <= 0.0))
    {
        None => Ok(()),
        Some(x) if positive => Err(invalid(path, format!("{key}: {x} is not a σ > 0"))),
        Some(x) => Err(invalid(path, format!("{key}: {x} is not a finite number"))),
    }
}

impl CameraFile {
    /// Parse and check every domain (bundle.md §2.3); `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<CameraFile, CameraFileError> {
        let file: CameraFile =
            toml::from_str(text).map_err(|e| invalid(path, format!("not a camera file: {e}")))?;
        file.validate(path)?;
        Ok(file)
    }

    /// Read and [`parse`](Self::parse) a camera file.
    pub fn read(path: &Path) -> Result<CameraFile, CameraFileError> {
        let text = crate::input::read_to_string(path).map_err(|error| CameraFileError::Read {
            path: path.display().to_string(),
            error,
        })?;
        CameraFile::parse(&text, path)
    }

    /// Read a camera file for its mounting only (post-processing needs the id, the lever arm and the
    /// boresight): the same schema as [`read`](Self::read), with the domains of the lever arm and the
    /// boresight checked and the interior orientation left for the adjustment to check. So the
    /// template `packmap project new` writes before a calibration (c = 0) post-processes.
    pub(crate) fn read_mounting(path: &Path) -> Result<CameraFile, CameraFileError> {
        let text = crate::input::read_to_string(path).map_err(|error| CameraFileError::Read {
            path: path.display().to_string(),
            error,
        })?;
        let file: CameraFile =
            toml::from_str(&text).map_err(|e| invalid(path, format!("not a camera file: {e}")))?;
        file.validate_mounting(path)?;
        Ok(file)
    }

    fn validate(&self, path: &Path) -> Result<(), CameraFileError> {
        // Images of this size are decoded and rendered whole: the side is bounded before any raster
        // is allocated from it.
        let c = &self.camera;
        for (key, v) in [("width_px", c.width_px), ("height_px", c.height_px)] {
            if let Some(v) = v.filter(|v| !(MIN_IMAGE_SIDE_PX..=MAX_IMAGE_SIDE_PX).contains(v)) {
                return Err(invalid(
                    path,
                    format!(
                        "[camera] {key} = {v}: expected {MIN_IMAGE_SIDE_PX} … {MAX_IMAGE_SIDE_PX} px (the largest aerial sensors are about 26,500 px wide)"
                    ),
                ));
            }
        }
        // Sensor pixels are 0.5 … 25 µm, scanned film 5 … 50 µm: outside 0.01 … 1000 µm the value is
        // a unit slip, and 1e300 µm overflows the conversion to mm (an "rms NaN px" refit).
        if let Some(p) = c
            .pixel_size_um
            .filter(|p| !(p.is_finite() && (0.01..=1000.0).contains(p)))
        {
            return Err(invalid(
                path,
                format!(
                    "[camera] pixel_size_um = {}: expected 0.01 … 1000 µm",
                    super::schema::compact(p)
                ),
            ));
        }
        let values = self.interior.values();
        if let Some(k) = (0..10).find(|k| !values[*k].is_finite()) {
            return Err(invalid(
                path,
                format!("[interior] {}: expected a finite number", IO_NAMES[k]),
            ));
        }
        if self.interior.c <= 0.0 {
            return Err(invalid(
                path,
                format!(
                    "[interior] c = {}: expected a positive principal distance in px",
                    self.interior.c
                ),
            ));
        }
        let sigma = self.interior.sigma.to_array();
        if let Some(k) = (0..10).find(|k| sigma[*k].is_some_and(|s| !(s.is_finite() && s > 0.0))) {
            return Err(invalid(
                path,
                format!(
                    "[interior.sigma] {} = {}: expected σ > 0",
                    IO_NAMES[k],
                    sigma[k].unwrap_or_default()
                ),
            ));
        }
        if let Some(k) = self
            .estimate
            .interior
            .iter()
            .find(|k| !IO_NAMES.contains(&k.as_str()))
        {
            return Err(invalid(
                path,
                format!(
                    "[estimate] interior: unknown parameter {k:?} (expected one of {})",
                    IO_NAMES.join(", ")
                ),
            ));
        }
        self.validate_mounting(path)
    }

    /// The domains of the camera's mounting on the backpack: the lever arm and the boresight.
    fn validate_mounting(&self, path: &Path) -> Result<(), CameraFileError> {
        if let Some(l) = &self.lever_arm {
            finite3(path, "[lever_arm] xyz_m", &l.xyz_m, false)?;
            if let Some(s) = &l.sigma_m {
                finite3(path, "[lever_arm] sigma_m", s, true)?;
            }
        }
        if let Some(b) = &self.boresight {
            finite3(
                path,
                "[boresight] omega_phi_kappa_deg",
                &b.omega_phi_kappa_deg,
                false,
            )?;
            if let Some(s) = &b.sigma_deg {
                finite3(path, "[boresight] sigma_deg", s, true)?;
            }
        }
        Ok(())
    }

    /// The file's TOML text (the one writer).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// `[estimate] interior` as flags in the order of [`IO_NAMES`] (names were checked on reading).
    pub(crate) fn estimate_flags(&self) -> [bool; 10] {
        std::array::from_fn(|k| self.estimate.interior.iter().any(|n| n == IO_NAMES[k]))
    }

    /// The lever arm, m (zero without `[lever_arm]`).
    pub(crate) fn lever_arm_m(&self) -> [f64; 3] {
        self.lever_arm.as_ref().map_or([0.0; 3], |l| l.xyz_m)
    }

    /// The boresight (ω, φ, κ), deg ([`NOMINAL_BORESIGHT_DEG`] without `[boresight]`).
    pub(crate) fn boresight_deg(&self) -> [f64; 3] {
        self.boresight
            .as_ref()
            .map_or(NOMINAL_BORESIGHT_DEG, |b| b.omega_phi_kappa_deg)
    }

    /// The image size in px, for callers that need it; the error names the file.
    pub(crate) fn image_size(&self, path: &Path) -> Result<(u32, u32), CameraFileError> {
        match (self.camera.width_px, self.camera.height_px) {
            (Some(w), Some(h)) => Ok((w, h)),
            _ => Err(invalid(
                path,
                "[camera] width_px and height_px: required here (the image format in px)",
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// bundle.md §2.3's example file.
    pub(crate) const DC260: &str = r#"
[camera]
id = "dc260"
model = "Kodak DC260"
width_px = 1536
height_px = 1024
pixel_size_um = 4.85

[interior]
c = 1702.4
xo = 765.2
yo = 509.8
k1 = 3.74e-8
k2 = -2.53e-14
k3 = 0.0
p1 = 0.0
p2 = 0.0
b1 = 0.0
b2 = 0.0

[interior.sigma]
c = 1.2
xo = 1.7
yo = 0.7
k1 = 7.6e-9
k2 = 7.9e-15

[estimate]
interior = []

[lever_arm]
xyz_m = [0.0, 0.45, -0.10]
sigma_m = [0.01, 0.01, 0.01]
estimate = false

[boresight]
omega_phi_kappa_deg = [-90.0, 0.0, 180.0]
sigma_deg = [0.5, 0.5, 1.0]
estimate = false
"#;

    #[test]
    fn spec_example_round_trips() {
        let p = Path::new("dc260.toml");
        let f = CameraFile::parse(DC260, p).expect("parse");
        assert_eq!(f.interior.c, 1702.4);
        assert_eq!(f.interior.sigma.k2, Some(7.9e-15));
        assert_eq!(f.lever_arm_m(), [0.0, 0.45, -0.10]);
        assert_eq!(f.image_size(p).unwrap(), (1536, 1024));
        let again = CameraFile::parse(&f.to_toml(), p).expect("written file parses");
        assert_eq!(again, f);
    }

    #[test]
    fn defaults_are_one_set() {
        let p = Path::new("min.toml");
        let f = CameraFile::parse(
            "[camera]\nid = \"a\"\n[interior]\nc = 1000\nxo = 1\nyo = 2\n",
            p,
        )
        .expect("minimal file");
        assert_eq!(f.interior.values()[3..], [0.0; 7]);
        assert_eq!(f.lever_arm_m(), [0.0; 3]);
        assert_eq!(f.boresight_deg(), NOMINAL_BORESIGHT_DEG);
        assert_eq!(f.estimate_flags(), [false; 10]);
        assert_eq!(
            f.image_size(p).unwrap_err().to_string(),
            "min.toml: [camera] width_px and height_px: required here (the image format in px)"
        );
    }

    #[test]
    fn errors_name_the_file_and_key() {
        let p = Path::new("cam.toml");
        let base = "[camera]\nid = \"a\"\n[interior]\nxo = 1\nyo = 2\n";
        let err = |extra: &str| {
            CameraFile::parse(&format!("{base}{extra}"), p)
                .unwrap_err()
                .to_string()
        };
        assert!(err("c = -1\n").contains("cam.toml: [interior] c = -1: expected a positive"));
        assert!(err("").contains("missing field `c`"));
        assert!(
            err("c = 1\n[interior.sigma]\nk1 = 0.0\n")
                .contains("[interior.sigma] k1 = 0: expected σ > 0")
        );
        assert!(err("c = 1\n[interior.sigma]\nk9 = 1.0\n").contains("unknown field `k9`"));
        assert!(
            err("c = 1\n[estimate]\ninterior = [\"k9\"]\n")
                .contains("[estimate] interior: unknown parameter \"k9\"")
        );
        assert!(
            err("c = 1\n[lever_arm]\nxyz_m = [0, 0, 0]\nsigma_m = [0.01, -1, 0.01]\n")
                .contains("[lever_arm] sigma_m: -1 is not a σ > 0")
        );
        assert!(err("c = 1\n[lens]\n").contains("unknown field `lens`"));
    }
}
