//! `packmap calibrate accel` as a pure function: accelerometer samples → static periods → six positions
//! → bias and scale with σ (attitude.md §4.1). Reading records and writing the file are elsewhere
//! ([`super::raw_records`], [`super::accel_file`]).

use super::error::Result;
use super::six_position::{self, Period, PositionMean, SixPositionResult};
use super::static_periods::{AccelSample, StaticOptions, find_static_periods};

/// mGal per m/s² (1 mGal = 1e−5 m/s², the thesis' unit).
pub(crate) const MGAL_PER_M_S2: f64 = 1e5;
/// ppm per unit scale.
pub(crate) const PPM: f64 = 1e6;

/// Settings of the calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelOptions {
    pub(crate) detection: StaticOptions,
    /// A static period further than this from every axis is not used (degrees). The thesis' positions
    /// are "roughly" aligned; 15° keeps the off-axis correction small while tolerating a rough mount.
    pub(crate) max_tilt_deg: f64,
    /// Local gravity, m/s² (normal gravity of the site, see [`super::gravity`]).
    pub(crate) gravity_m_s2: f64,
}

impl AccelOptions {
    pub fn new(gravity_m_s2: f64) -> Self {
        AccelOptions {
            detection: StaticOptions::default(),
            max_tilt_deg: 15.0,
            gravity_m_s2,
        }
    }
}

/// Everything the report and the calibration file need.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelCalibration {
    pub periods: Vec<Period>,
    pub positions: [PositionMean; 6],
    pub result: SixPositionResult,
    pub(crate) gravity_m_s2: f64,
    pub(crate) samples: usize,
}

impl AccelCalibration {
    pub fn bias_mgal(&self) -> [f64; 3] {
        (self.result.estimate.bias * MGAL_PER_M_S2).into()
    }
    pub fn scale_ppm(&self) -> [f64; 3] {
        (self.result.estimate.scale * PPM).into()
    }
    pub fn sigma_bias_mgal(&self) -> [f64; 3] {
        (self.result.sigma_bias() * MGAL_PER_M_S2).into()
    }
    pub fn sigma_scale_ppm(&self) -> [f64; 3] {
        (self.result.sigma_scale() * PPM).into()
    }
    /// Pooled sample σ per axis over all positions, mGal.
    pub(crate) fn noise_mgal(&self) -> [f64; 3] {
        let mut out = [0.0; 3];
        let n: usize = self.positions.iter().map(|p| p.samples).sum();
        for (k, o) in out.iter_mut().enumerate() {
            let ss: f64 = self
                .positions
                .iter()
                .map(|p| p.noise[k].powi(2) * p.samples as f64)
                .sum();
            *o = (ss / n.max(1) as f64).sqrt() * MGAL_PER_M_S2;
        }
        out
    }
}

/// The whole calibration of one record (samples in time order, m/s²).
pub fn calibrate(samples: &[AccelSample], options: &AccelOptions) -> Result<AccelCalibration> {
    let ranges = find_static_periods(samples, &options.detection)?;
    let periods = six_position::classify(samples, &ranges, options.max_tilt_deg);
    let positions = six_position::pool(samples, &periods)?;
    let result = six_position::solve(&positions, options.gravity_m_s2)?;
    Ok(AccelCalibration {
        periods,
        positions,
        result,
        gravity_m_s2: options.gravity_m_s2,
        samples: samples.len(),
    })
}
