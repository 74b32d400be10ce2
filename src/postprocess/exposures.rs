//! `exposures.csv` (postprocess.md §5.1): one row per photo, the antenna position and the compass
//! attitude at mid-exposure with covariances. A blank σ means the value is only an initial
//! approximation. RFC 4180 through the `csv` crate.

use std::path::Path;

use super::error::{PostError, Result};
use crate::geodesy::gpstime::{GpsTime, tow_9};
use crate::project::exposures_columns::COLUMNS;

/// The antenna position of a row.
#[derive(Debug, Clone, PartialEq)]
pub struct RowPosition {
    pub(crate) lat_deg: f64,
    pub(crate) lon_deg: f64,
    pub(crate) h_m: f64,
    /// σ north/east/up and the plain covariances ne, nu, eu; `None` = initial value only.
    pub(crate) sigma: Option<([f64; 3], [f64; 3])>,
    pub(crate) mapping: [f64; 3],
    pub(crate) source: String,
    pub(crate) quality: String,
}

/// The attitude of a row.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RowAttitude {
    pub(crate) roll_deg: f64,
    pub(crate) pitch_deg: f64,
    pub(crate) azimuth_deg: f64,
    pub(crate) sigma_deg: Option<[f64; 3]>,
    pub(crate) correlation: Option<[f64; 3]>,
    /// `true` (declination applied) or `magnetic`.
    pub(crate) azimuth_true: bool,
    pub(crate) declination_deg: f64,
    pub(crate) s_declination_deg: f64,
    pub(crate) samples: usize,
    pub(crate) omega_phi_kappa_deg: Option<[f64; 3]>,
}

/// One row of `exposures.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExposureRow {
    pub photo: String,
    pub(crate) image: String,
    pub(crate) camera: String,
    pub mark: Option<u64>,
    pub time: Option<GpsTime>,
    pub position: Option<RowPosition>,
    /// Samples even when the angles are blank (`no_attitude`).
    pub(crate) attitude: Option<RowAttitude>,
    pub(crate) att_samples: usize,
    pub flags: Vec<&'static str>,
}

fn num(v: f64) -> String {
    // `{:e}` is the shortest text that round-trips, in exponent form for the tiny covariances.
    format!("{v:e}")
}

fn fixed(v: f64, decimals: usize) -> String {
    format!("{v:.decimals$}")
}

impl ExposureRow {
    pub(crate) fn fields(&self) -> Vec<String> {
        let mut f: Vec<String> = Vec::with_capacity(COLUMNS.len());
        f.push(self.photo.clone());
        f.push(self.image.clone());
        f.push(self.camera.clone());
        f.push(self.mark.map(|m| m.to_string()).unwrap_or_default());
        match self.time {
            Some(t) => {
                f.push(t.week().to_string());
                f.push(tow_9(t));
            }
            None => f.extend([String::new(), String::new()]),
        }
        match &self.position {
            Some(p) => {
                f.push(fixed(p.lat_deg, 11));
                f.push(fixed(p.lon_deg, 11));
                f.push(fixed(p.h_m, 5));
                match p.sigma {
                    Some((s, c)) => {
                        f.extend(s.iter().map(|v| fixed(*v, 6)));
                        f.extend(c.iter().map(|v| num(*v)));
                    }
                    None => f.extend(std::iter::repeat_n(String::new(), 6)),
                }
                f.extend(p.mapping.iter().map(|v| fixed(*v, 5)));
                f.push(p.source.clone());
                f.push(p.quality.clone());
            }
            None => f.extend(std::iter::repeat_n(String::new(), 14)),
        }
        match &self.attitude {
            Some(a) => {
                f.push(fixed(a.roll_deg, 6));
                f.push(fixed(a.pitch_deg, 6));
                f.push(fixed(a.azimuth_deg, 6));
                match a.sigma_deg {
                    Some(s) => f.extend(s.iter().map(|v| fixed(*v, 6))),
                    None => f.extend(std::iter::repeat_n(String::new(), 3)),
                }
                match a.correlation {
                    Some(r) => f.extend(r.iter().map(|v| fixed(*v, 4))),
                    None => f.extend(std::iter::repeat_n(String::new(), 3)),
                }
                f.push(if a.azimuth_true { "true" } else { "magnetic" }.into());
                f.push(fixed(a.declination_deg, 4));
                f.push(fixed(a.s_declination_deg, 4));
                f.push(a.samples.to_string());
                match a.omega_phi_kappa_deg {
                    Some(o) => f.extend(o.iter().map(|v| fixed(*v, 6))),
                    None => f.extend(std::iter::repeat_n(String::new(), 3)),
                }
            }
            None => {
                f.extend(std::iter::repeat_n(String::new(), 12));
                f.push(self.att_samples.to_string());
                f.extend(std::iter::repeat_n(String::new(), 3));
            }
        }
        f.push(self.flags.join("|"));
        f
    }
}

/// Write `exposures.csv`.
pub(crate) fn write_exposures(path: &Path, rows: &[ExposureRow]) -> Result<()> {
    let mut w = csv::Writer::from_path(path)
        .map_err(|e| PostError::in_file(path, format!("cannot write: {e}")))?;
    let io = |e: csv::Error| PostError::in_file(path, format!("cannot write: {e}"));
    w.write_record(COLUMNS).map_err(io)?;
    for row in rows {
        w.write_record(row.fields()).map_err(io)?;
    }
    w.flush().map_err(|e| PostError::write(path, e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_no_mark_row_has_blank_time_position_and_attitude() {
        let row = ExposureRow {
            photo: "IMG_0001".into(),
            image: "images/IMG_0001.JPG".into(),
            camera: "dc260".into(),
            mark: None,
            time: None,
            position: None,
            attitude: None,
            att_samples: 0,
            flags: vec!["no_mark"],
        };
        let f = row.fields();
        assert_eq!(f.len(), COLUMNS.len());
        assert_eq!(f[0], "IMG_0001");
        assert!(f[3..32].iter().all(String::is_empty));
        assert_eq!(f[32], "0");
        assert_eq!(f[36], "no_mark");
    }
}
