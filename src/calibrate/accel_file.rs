//! The accelerometer calibration file that `packmap calibrate accel` writes and post-processing reads
//! (attitude.md §4, postprocess.md §1.4 and §4 step 2).
//!
//! ```toml
//! # f = (f_raw − b)/(1 + s), f_raw in m/s² (readings in g × 9.80665)
//! [accelerometer]
//! bias_mgal = [598.4, 1205.2, 303.5]
//! scale_ppm = [498.6, 197.4, 296.5]
//!
//! [calibration]                    # how it was obtained; optional for readers
//! method = "six_position"
//! source = "six_position.gps"
//! gravity_m_s2 = 9.8082676
//! unit_g_m_s2 = 9.80665
//! iterations = 3
//! sigma_bias_mgal = [5.1, 4.7, 3.1]
//! sigma_scale_ppm = [5.2, 4.8, 3.1]
//! noise_mgal = [100.2, 99.8, 100.4]
//! samples = [600, 600, 600, 600, 600, 600]   # +x −x +y −y +z −z
//! static_periods = 6
//! correlation = [[...6...], ...]             # of (bx, by, bz, sx, sy, sz)
//! ```
//!
//! `[accelerometer]` holds exactly the keys of the project file's `[attitude.accelerometer]`, so the table
//! can be copied there unchanged, or the file read with [`read`]. Unknown keys are errors.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::accel::AccelCalibration;
use super::error::{CalibrateError, Result};
use crate::geodesy::gravity::STANDARD_GRAVITY;

/// The correction post-processing applies: `f = (f_raw − b)/(1 + s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelCorrection {
    #[serde(deserialize_with = "crate::config::exact")]
    pub bias_mgal: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub scale_ppm: [f64; 3],
}

/// How the correction was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AccelProvenance {
    pub(crate) method: String,
    pub(crate) source: String,
    pub(crate) gravity_m_s2: f64,
    pub(crate) unit_g_m_s2: f64,
    pub(crate) iterations: usize,
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) sigma_bias_mgal: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) sigma_scale_ppm: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) noise_mgal: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub(crate) samples: [usize; 6],
    pub(crate) static_periods: usize,
    pub(crate) correlation: Vec<[f64; 6]>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelFile {
    pub accelerometer: AccelCorrection,
    #[serde(default)]
    pub(crate) calibration: Option<AccelProvenance>,
}

impl AccelFile {
    /// The file for a calibration of `source`.
    pub fn from_calibration(c: &AccelCalibration, source: &str) -> Self {
        let corr = c.result.correlation();
        AccelFile {
            accelerometer: AccelCorrection {
                bias_mgal: c.bias_mgal(),
                scale_ppm: c.scale_ppm(),
            },
            calibration: Some(AccelProvenance {
                method: "six_position".into(),
                source: source.into(),
                gravity_m_s2: c.gravity_m_s2,
                unit_g_m_s2: STANDARD_GRAVITY,
                iterations: c.result.iterations,
                sigma_bias_mgal: c.sigma_bias_mgal(),
                sigma_scale_ppm: c.sigma_scale_ppm(),
                noise_mgal: c.noise_mgal(),
                samples: c.positions.map(|p| p.samples),
                static_periods: c.periods.len(),
                correlation: (0..6)
                    .map(|r| std::array::from_fn(|k| corr[(r, k)]))
                    .collect(),
            }),
        }
    }

    /// The file's text, with a comment that states the correction.
    pub(crate) fn to_toml(&self) -> String {
        let body = toml::to_string(self).unwrap_or_default();
        format!(
            "# packmap accelerometer calibration (attitude.md §4; `packmap calibrate accel`)\n\
             # Correction: f = (f_raw − b)/(1 + s), f_raw in m/s² (readings in g × {STANDARD_GRAVITY}).\n\
             # Copy [accelerometer] into the project's [attitude.accelerometer].\n\n{body}"
        )
    }

    /// Parse a file's text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file: AccelFile = toml::from_str(text).map_err(|e| {
            CalibrateError::in_file(path, format!("not an accelerometer calibration file: {e}"))
        })?;
        let a = &file.accelerometer;
        for (name, values) in [("bias_mgal", a.bias_mgal), ("scale_ppm", a.scale_ppm)] {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(CalibrateError::in_file(
                    path,
                    format!("[accelerometer] {name}: expected three finite numbers"),
                ));
            }
        }
        if a.scale_ppm.iter().any(|s| *s <= -1e6) {
            return Err(CalibrateError::in_file(
                path,
                "[accelerometer] scale_ppm: expected values above −1e6 (1 + s > 0)",
            ));
        }
        Ok(file)
    }
}

/// Read a calibration file.
pub fn read(path: &Path) -> Result<AccelFile> {
    let text = crate::input::read_to_string(path).map_err(|e| CalibrateError::read(path, e))?;
    AccelFile::parse(&text, path)
}

/// Write a calibration file.
pub fn write(path: &Path, file: &AccelFile) -> Result<()> {
    std::fs::write(path, file.to_toml()).map_err(|e| CalibrateError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let file = AccelFile {
            accelerometer: AccelCorrection {
                bias_mgal: [598.4, 1205.2, 303.5],
                scale_ppm: [498.6, 197.4, 296.5],
            },
            calibration: None,
        };
        let p = Path::new("cal.toml");
        let back = AccelFile::parse(&file.to_toml(), p).expect("parses");
        assert_eq!(back, file);
        let err = AccelFile::parse(
            "[accelerometer]\nbias_mgal = [1, 2]\nscale_ppm = [0, 0, 0]\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.starts_with("cal.toml:") && err.contains("line 2"),
            "{err}"
        );
        let err = AccelFile::parse(
            "[accelerometer]\nbias_mgal = [1, 2, 3]\nscale_ppm = [0, 0, 0]\nextra = 1\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("extra"), "{err}");
    }
}
