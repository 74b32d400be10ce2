//! The six-position accelerometer calibration scenario (attitude.md §4.2, thesis Table 5.3): a DMC in
//! raw-data mode put on each axis up and down, each position tilted by a random angle of up to
//! `max_tilt_deg`, joined by noisy hand-held transitions; its raw records as a receiver byte stream.
//!
//! Sensor model (attitude.md §4, with §4.2's definition of the second-order term):
//! `f_i = b_i + (1 + s_i)·a_i + k2_i·a_i² + noise`, a the true specific force in m/s², k2 in
//! 1e−6 s²/m. At rest `a = R_ll^b·(0, 0, g)ᵀ` (thesis eq. 3.24 forward model, attitude.md §3.1); the
//! magnetometers read `R_ll^b·m_ll` (§3.2).
//!
//! The records use a table layout (default: attitude.md §2.1's placeholder) encoded by the drivers'
//! table encoder, sent on the compass line back to back at `baud`, chunked as the receiver's
//! pass-through does ([`super::passcom::chunks`]) and wrapped in binary PASSCOMx logs.

use std::borrow::Cow;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Vector3};
use packmap_drivers::attitude::dmc_table::{RecordLayout, Unit};
use packmap_drivers::attitude::dmc_table_encode::{TableEncodeError, encode_table_record};
use packmap_drivers::novatel::enums::TimeStatus;
use packmap_drivers::novatel::logs::pass::PassCom;
use packmap_drivers::novatel::{Body, EncodeError, LongHeader, encode_binary};
use serde::Deserialize;

use super::passcom::{LineByte, char_time, chunks};
use super::receiver::logs::pass_id;
use super::rng::Rng;
use super::survey::{gps_time, week_seconds};
use crate::geodesy::gravity::{STANDARD_GRAVITY, normal_gravity};

/// Random stream ids of this scenario (separate from the survey simulator's).
const STREAM_TILT: u64 = 11;
const STREAM_NOISE: u64 = 12;
const STREAM_MOTION: u64 = 13;

/// The scenario, `[six_position]` of `config/scenarios/six_position.toml`. Defaults: Table 5.3 test 1.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SixPositionScenario {
    pub seed: u64,
    /// Raw record rate, Hz (the thesis read accelerometers at 5 Hz in §6.1.2; up to 150 Hz, Table 5.1).
    pub rate_hz: f64,
    /// N samples per static period (600 for test 1, 1500 for test 2).
    pub samples_per_period: usize,
    /// White noise σ per axis, mGal.
    pub noise_mgal: f64,
    #[serde(deserialize_with = "crate::config::exact")]
    pub bias_mgal: [f64; 3],
    #[serde(deserialize_with = "crate::config::exact")]
    pub scale_ppm: [f64; 3],
    /// k2 in 1e−6 s²/m (attitude.md §4.2).
    #[serde(deserialize_with = "crate::config::exact")]
    pub second_order: [f64; 3],
    pub max_tilt_deg: f64,
    /// Duration of each hand-held turn between positions, s.
    pub transition_s: f64,
    /// σ of the hand's jerks during a turn, m/s².
    pub jitter_m_s2: f64,
    /// Positions in order, from {"+x", "-x", "+y", "-y", "+z", "-z"}; repeats are allowed.
    pub order: Vec<String>,
    /// Site, for normal gravity (attitude.md §4); `gravity_m_s2` overrides it.
    pub latitude_deg: f64,
    pub height_m: f64,
    pub gravity_m_s2: Option<f64>,
    /// Earth field at the site (attitude.md §3.2 test values by default).
    pub field_nt: f64,
    pub inclination_deg: f64,
    pub declination_deg: f64,
    pub mag_noise_nt: f64,
    pub temperature_c: f64,
    /// Start of the record, GPS week and seconds.
    pub gps_week: u32,
    pub gps_seconds: f64,
    /// The receiver port the compass is on, and the compass baud rate.
    pub port: String,
    pub baud: u32,
}

impl Default for SixPositionScenario {
    fn default() -> Self {
        SixPositionScenario {
            seed: 1,
            rate_hz: 10.0,
            samples_per_period: 600,
            noise_mgal: 100.0,
            bias_mgal: [600.0, 1200.0, 300.0],
            scale_ppm: [500.0, 200.0, 300.0],
            second_order: [2.0, 3.0, 1.0],
            max_tilt_deg: 5.0,
            transition_s: 8.0,
            jitter_m_s2: 0.3,
            order: ["+z", "-z", "+x", "-x", "+y", "-y"]
                .map(String::from)
                .to_vec(),
            latitude_deg: 51.08,
            height_m: 1100.0,
            gravity_m_s2: None,
            field_nt: 55_600.0,
            inclination_deg: 73.0,
            declination_deg: 13.36,
            mag_noise_nt: 50.0,
            temperature_c: 23.0,
            gps_week: 2420,
            gps_seconds: 345_600.0,
            port: "COM2".into(),
            baud: 9600,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    six_position: SixPositionScenario,
}

/// Why the scenario cannot be simulated.
#[derive(Debug, thiserror::Error)]
pub enum SixPositionError {
    #[error("{path}: {message}")]
    File { path: String, message: String },
    #[error("six-position scenario: {0}")]
    Invalid(String),
    #[error("six-position scenario: {0}")]
    Record(#[from] TableEncodeError),
    #[error("six-position scenario: {0}")]
    Frame(#[from] EncodeError),
}

impl SixPositionScenario {
    /// Table 5.3 test 2: larger errors, 1000 mGal noise, 1500 samples per period.
    pub fn table_5_3_test_2() -> Self {
        SixPositionScenario {
            samples_per_period: 1500,
            noise_mgal: 1000.0,
            bias_mgal: [8600.0, 11200.0, 20300.0],
            scale_ppm: [1500.0, 3200.0, 1300.0],
            second_order: [22.0, 53.0, 37.0],
            ..SixPositionScenario::default()
        }
    }

    /// Parse a scenario file's text (`[six_position]`); `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SixPositionError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| SixPositionError::File {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        file.six_position.validate()?;
        Ok(file.six_position)
    }

    pub fn load(path: &Path) -> Result<Self, SixPositionError> {
        let text = crate::input::read_to_string(path).map_err(|e| SixPositionError::File {
            path: path.display().to_string(),
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The gravity the sensor feels.
    pub(crate) fn gravity(&self) -> f64 {
        self.gravity_m_s2
            .unwrap_or_else(|| normal_gravity(self.latitude_deg, self.height_m))
    }

    fn validate(&self) -> Result<(), SixPositionError> {
        let bad = |m: String| Err(SixPositionError::Invalid(m));
        if !(self.rate_hz > 0.0 && self.rate_hz.is_finite()) {
            return bad(format!(
                "rate_hz = {}: expected a positive rate",
                self.rate_hz
            ));
        }
        let bytes_per_s = self.rate_hz * 30.0 * char_time(self.baud);
        if bytes_per_s > 1.0 {
            return bad(format!(
                "rate_hz = {} needs {:.0} % of a {} baud line for 30-byte records; expected at most 100 %",
                self.rate_hz,
                bytes_per_s * 100.0,
                self.baud
            ));
        }
        if self.samples_per_period < 10 {
            return bad("samples_per_period: expected at least 10".into());
        }
        if !(0.0..=45.0).contains(&self.max_tilt_deg) {
            return bad("max_tilt_deg: expected 0…45".into());
        }
        if self.transition_s.is_nan() || self.transition_s <= 0.0 {
            return bad("transition_s: expected a positive duration".into());
        }
        for name in &self.order {
            if position_axis(name).is_none() {
                return bad(format!(
                    "order: {name:?} is not a position; expected one of +x, -x, +y, -y, +z, -z"
                ));
            }
        }
        Ok(())
    }
}

/// Axis index and sign of a position name.
fn position_axis(name: &str) -> Option<(usize, f64)> {
    Some(match name {
        "+x" => (0, 1.0),
        "-x" => (0, -1.0),
        "+y" => (1, 1.0),
        "-y" => (1, -1.0),
        "+z" => (2, 1.0),
        "-z" => (2, -1.0),
        _ => return None,
    })
}

/// One simulated record's content.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawSample {
    pub t: f64,
    /// Accelerometer readings with all errors, m/s².
    pub(crate) accel_m_s2: [f64; 3],
    pub(crate) mag_nt: [f64; 3],
    pub(crate) temperature_c: f64,
}

/// The truth of one static period.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthPeriod {
    pub position: String,
    pub t_start: f64,
    pub t_end: f64,
    pub(crate) tilt_deg: f64,
    /// True specific force in the sensor axes, m/s².
    pub specific_force: [f64; 3],
}

#[derive(Debug, Clone, PartialEq)]
pub struct SixPositionData {
    pub scenario: SixPositionScenario,
    pub gravity_m_s2: f64,
    pub samples: Vec<RawSample>,
    pub periods: Vec<TruthPeriod>,
}

/// `R_ll^b` of a position: the axis `sign·e_axis`, tilted by ≤ max_tilt in a random direction, points
/// up; the heading about the vertical is random (it changes only the magnetometers).
fn position_rotation(
    axis: usize,
    sign: f64,
    max_tilt_deg: f64,
    rng: &mut Rng,
) -> (Matrix3<f64>, f64) {
    let tilt = max_tilt_deg.to_radians() * rng.uniform();
    let direction = std::f64::consts::TAU * rng.uniform();
    let heading = std::f64::consts::TAU * rng.uniform();
    let e = Vector3::ith(axis, sign);
    let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
    let u = Vector3::ith(j, direction.cos()) + Vector3::ith(k, direction.sin());
    // The body vector of the local-level up: R·(0, 0, 1) = third column = d.
    let d = e * tilt.cos() + u * tilt.sin();
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let c1a = d.cross(&helper).normalize();
    let c2a = d.cross(&c1a);
    let c1 = c1a * heading.cos() + c2a * heading.sin();
    let c2 = d.cross(&c1);
    (Matrix3::from_columns(&[c1, c2, d]), tilt.to_degrees())
}

/// The simulated record.
pub fn generate(s: &SixPositionScenario) -> Result<SixPositionData, SixPositionError> {
    s.validate()?;
    let g = s.gravity();
    let mut tilt_rng = Rng::new(s.seed, STREAM_TILT);
    let mut noise_rng = Rng::new(s.seed, STREAM_NOISE);
    let mut motion_rng = Rng::new(s.seed, STREAM_MOTION);
    let dt = 1.0 / s.rate_hz;
    let (inc, dec) = (
        s.inclination_deg.to_radians(),
        s.declination_deg.to_radians(),
    );
    let m_ll = Vector3::new(
        s.field_nt * inc.cos() * dec.sin(),
        s.field_nt * inc.cos() * dec.cos(),
        -s.field_nt * inc.sin(),
    );
    let g_ll = Vector3::new(0.0, 0.0, g);
    let noise = s.noise_mgal * 1e-5;
    let t0 = gps_time(s.gps_week, s.gps_seconds);
    let mut samples = Vec::new();
    let mut periods = Vec::new();
    let mut emit = |t: f64, r: &Matrix3<f64>, extra: Vector3<f64>, samples: &mut Vec<RawSample>| {
        let a = r * g_ll + extra;
        let m = r * m_ll;
        let mut accel = [0.0; 3];
        for (i, out) in accel.iter_mut().enumerate() {
            let b = s.bias_mgal[i] * 1e-5;
            let sc = s.scale_ppm[i] * 1e-6;
            let k2 = s.second_order[i] * 1e-6;
            *out = b + (1.0 + sc) * a[i] + k2 * a[i] * a[i] + noise_rng.gauss(noise);
        }
        let mag = std::array::from_fn(|i| m[i] + noise_rng.gauss(s.mag_noise_nt));
        samples.push(RawSample {
            t,
            accel_m_s2: accel,
            mag_nt: mag,
            temperature_c: s.temperature_c,
        });
    };
    let mut t = t0;
    let mut previous: Option<Matrix3<f64>> = None;
    for name in &s.order {
        let Some((axis, sign)) = position_axis(name) else {
            continue;
        };
        let (r, tilt_deg) = position_rotation(axis, sign, s.max_tilt_deg, &mut tilt_rng);
        if let Some(from) = previous {
            // A hand-held turn: smooth-step slerp from the last position, plus jerks.
            let qa = Rotation3::from_matrix_unchecked(from);
            let qb = Rotation3::from_matrix_unchecked(r);
            let steps = (s.transition_s / dt).round().max(1.0) as usize;
            for n in 0..steps {
                let x = (n as f64 + 0.5) / steps as f64;
                let w = x * x * (3.0 - 2.0 * x);
                let q = qa.slerp(&qb, w);
                let jerk = Vector3::from_fn(|_, _| motion_rng.gauss(s.jitter_m_s2));
                emit(t, q.matrix(), jerk, &mut samples);
                t += dt;
            }
        }
        let start = t;
        for _ in 0..s.samples_per_period {
            emit(t, &r, Vector3::zeros(), &mut samples);
            t += dt;
        }
        periods.push(TruthPeriod {
            position: name.clone(),
            t_start: start,
            t_end: t - dt,
            tilt_deg,
            specific_force: (r * g_ll).into(),
        });
        previous = Some(r);
    }
    Ok(SixPositionData {
        scenario: s.clone(),
        gravity_m_s2: g,
        samples,
        periods,
    })
}

/// The value of a layout field for a sample, in the field's unit.
fn field_value(name: &str, unit: Unit, s: &RawSample) -> Result<f64, SixPositionError> {
    let accel = |i: usize| match unit {
        Unit::G => Ok(s.accel_m_s2[i] / STANDARD_GRAVITY),
        Unit::MetresPerSecondSquared => Ok(s.accel_m_s2[i]),
        Unit::MilliGal => Ok(s.accel_m_s2[i] * 1e5),
        _ => Err(()),
    };
    let mag = |i: usize| match unit {
        Unit::NanoTesla => Ok(s.mag_nt[i]),
        Unit::MicroTesla => Ok(s.mag_nt[i] * 1e-3),
        Unit::MilliGauss => Ok(s.mag_nt[i] * 1e-2),
        _ => Err(()),
    };
    let value = match name {
        "ax" => accel(0),
        "ay" => accel(1),
        "az" => accel(2),
        "bx" => mag(0),
        "by" => mag(1),
        "bz" => mag(2),
        "t" if unit == Unit::DegreesCelsius => Ok(s.temperature_c),
        _ => Err(()),
    };
    value.map_err(|()| {
        SixPositionError::Invalid(format!(
            "layout field {name:?} in {}: the simulator fills ax/ay/az (g, m/s2, mGal), bx/by/bz (nT, uT, mG) \
             and t (degC)",
            unit.name()
        ))
    })
}

/// Each sample as a raw record of `layout`, with its time.
pub fn records(
    data: &SixPositionData,
    layout: &RecordLayout,
) -> Result<Vec<(f64, Vec<u8>)>, SixPositionError> {
    data.samples
        .iter()
        .map(|s| {
            let values = layout
                .fields
                .iter()
                .map(|f| field_value(&f.name, f.unit, s))
                .collect::<Result<Vec<f64>, _>>()?;
            Ok((s.t, encode_table_record(layout, &values)?))
        })
        .collect()
}

/// The receiver byte stream: binary PASSCOMx logs (port `scenario.port`) of the records, chunked as the
/// receiver does (80 bytes, CR LF, 0.5 s), tagged with the chunk close time at FINESTEERING.
pub fn stream_bytes(
    data: &SixPositionData,
    layout: &RecordLayout,
) -> Result<Vec<u8>, SixPositionError> {
    let tau = char_time(data.scenario.baud);
    let mut line = Vec::new();
    for (t, record) in records(data, layout)? {
        for (i, &byte) in record.iter().enumerate() {
            line.push(LineByte {
                byte,
                time: t + i as f64 * tau,
            });
        }
    }
    let id = pass_id(&data.scenario.port);
    let mut out = Vec::new();
    for chunk in chunks(&line, 80, 0.5) {
        let (week, seconds) = week_seconds(chunk.tag);
        let header = LongHeader {
            time_status: TimeStatus::FINESTEERING,
            week: week as u16,
            milliseconds: (seconds * 1000.0 + 1e-6).floor() as u32,
            ..LongHeader::new(id)
        };
        let body = Body::PassCom(PassCom {
            data: Cow::Borrowed(&chunk.data),
        });
        out.extend(encode_binary(&header, &body)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periods_and_tilts() {
        let s = SixPositionScenario::default();
        let d = generate(&s).expect("generates");
        assert_eq!(d.periods.len(), 6);
        let turns = (s.transition_s * s.rate_hz).round() as usize;
        assert_eq!(d.samples.len(), 6 * 600 + 5 * turns);
        for p in &d.periods {
            let (axis, sign) = position_axis(&p.position).expect("name");
            let f = Vector3::from(p.specific_force);
            assert!((f.norm() - d.gravity_m_s2).abs() < 1e-9);
            let angle = (sign * f[axis] / f.norm()).acos().to_degrees();
            assert!(
                (angle - p.tilt_deg).abs() < 1e-6 && p.tilt_deg <= 5.0,
                "{p:?}"
            );
        }
        // Same seed, same record.
        assert_eq!(generate(&s).expect("again"), d);
    }

    #[test]
    fn bad_scenarios() {
        let err = SixPositionScenario::parse("[six_position]\norder = [\"up\"]\n", "s.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("\"up\" is not a position"), "{err}");
        let err = SixPositionScenario::parse("[six_position]\nrate = 5\n", "s.toml")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("s.toml:") && err.contains("rate"), "{err}");
        let err = SixPositionScenario::parse("[six_position]\nrate_hz = 50.0\n", "s.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("of a 9600 baud line"), "{err}");
    }
}
