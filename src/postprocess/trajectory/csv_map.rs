//! A generic trajectory CSV through a column map (postprocess.md §1.2 `csv`): GrafNav/Waypoint exports,
//! the thesis' source, are user-defined, so the project says which column holds what.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;

use super::{Epoch, Quality, Trajectory, enu_cov, enu_cov_to_ecef, llh_to_ecef};
use crate::geodesy::gpstime::GpsTime;
use crate::geodesy::gpstime::builtin_leap_seconds;
use crate::geodesy::{Geodetic, LocalLevel, ecef_to_geodetic};
use crate::postprocess::error::{PostError, Result};

fn comma() -> String {
    ",".into()
}

fn yes() -> bool {
    true
}

/// `[postprocess.trajectory.csv]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvMap {
    #[serde(default = "comma")]
    pub delimiter: String,
    #[serde(default)]
    pub comment: Option<String>,
    /// Without a header row, columns are named by their 1-based number ("1", "2", …).
    #[serde(default = "yes")]
    pub header: bool,
    pub time: TimeMap,
    pub position: PositionMap,
    #[serde(default)]
    pub sigma: Option<SigmaMap>,
    #[serde(default)]
    pub quality: Option<QualityMap>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeMap {
    GpsWeekTow {
        week: String,
        tow: String,
    },
    /// Seconds since the GPS epoch.
    GpsSeconds {
        col: String,
    },
    /// ISO 8601 UTC (`2026-06-12T08:15:00.5Z`, an offset `+02:00` allowed).
    UtcIso {
        col: String,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub h_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PositionMap {
    Llh {
        lat: String,
        lon: String,
        h: String,
    },
    Xyz {
        x: String,
        y: String,
        z: String,
    },
    Enu {
        e: String,
        n: String,
        u: String,
        origin: Origin,
    },
}

/// σ north/east/up (m) and optional covariances (m², plain values, not signed roots).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SigmaMap {
    pub n: String,
    pub e: String,
    pub u: String,
    #[serde(default)]
    pub cne: Option<String>,
    #[serde(default)]
    pub cnu: Option<String>,
    #[serde(default)]
    pub ceu: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityMap {
    pub col: String,
    pub accept: Vec<String>,
}

/// Parse an ISO 8601 UTC time into GPS time with `leap_s`.
pub fn parse_utc_iso(text: &str, leap_s: i64) -> Option<GpsTime> {
    let text = text.trim();
    let (date, rest) = text.split_once(['T', ' '])?;
    let mut d = date.split('-');
    let (y, mo, da) = (
        d.next()?.parse().ok()?,
        d.next()?.parse().ok()?,
        d.next()?.parse().ok()?,
    );
    let (clock, offset_s) = if let Some(c) = rest.strip_suffix('Z') {
        (c, 0i64)
    } else if let Some(at) = rest.rfind(['+', '-']).filter(|&at| at >= 5) {
        let (c, off) = rest.split_at(at);
        let sign = if off.starts_with('-') { -1 } else { 1 };
        let (h, m) = off[1..].split_once(':').unwrap_or((&off[1..], "0"));
        (
            c,
            sign * (h.parse::<i64>().ok()? * 3600 + m.parse::<i64>().ok()? * 60),
        )
    } else {
        (rest, 0)
    };
    let mut c = clock.split(':');
    let (h, mi, s) = (
        c.next()?.parse().ok()?,
        c.next()?.parse().ok()?,
        c.next()?.parse().ok()?,
    );
    let t = GpsTime::from_utc(y, mo, da, h, mi, s, leap_s)?;
    Some(GpsTime(t.0 - offset_s * 1_000_000_000))
}

/// Read a trajectory CSV. A mapped column that is missing is an error at line 1 listing the columns
/// found (postprocess.md §1.2); epochs whose quality value is not accepted are dropped here.
pub fn parse_csv(text: &str, path: &Path, map: &CsvMap, leap_s: Option<i64>) -> Result<Trajectory> {
    let delimiter = match map.delimiter.as_bytes() {
        [b] => *b,
        _ if map.delimiter == "\\t" => b'\t',
        _ => {
            return Err(PostError::in_file(
                path,
                format!(
                    "[postprocess.trajectory.csv] delimiter {:?} must be one character",
                    map.delimiter
                ),
            ));
        }
    };
    let comment = match map.comment.as_deref().map(str::as_bytes) {
        None | Some([]) => None,
        Some([c]) => Some(*c),
        Some(_) => {
            return Err(PostError::in_file(
                path,
                "[postprocess.trajectory.csv] comment must be one character",
            ));
        }
    };
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    // Comment lines are skipped here rather than by the csv crate, whose line numbers do not count them.
    let is_comment = |r: &csv::StringRecord| {
        comment.is_some_and(|c| r.get(0).is_some_and(|f| f.as_bytes().first() == Some(&c)))
    };
    let mut records = reader
        .records()
        .filter(|r| !r.as_ref().is_ok_and(is_comment));
    let mut names: Vec<String> = Vec::new();
    let mut header_line = 1;
    if map.header {
        match records.next() {
            Some(Ok(r)) => {
                header_line = r.position().map_or(1, |p| p.line());
                names = r.iter().map(str::to_string).collect();
            }
            Some(Err(e)) => return Err(csv_error(path, &e)),
            None => {
                return Err(PostError::in_file(
                    path,
                    "empty file: expected a header row",
                ));
            }
        }
    }
    let index: HashMap<String, usize> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), i))
        .collect();
    let column = |name: &str| -> Result<usize> {
        if !map.header {
            return name
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .map(|n| n - 1)
                .ok_or_else(|| {
                    PostError::at_line(
                        path,
                        1,
                        format!(
                            "without a header, columns are numbered from 1; {name:?} is no number"
                        ),
                    )
                });
        }
        index.get(name).copied().ok_or_else(|| {
            PostError::at_line(
                path,
                header_line,
                format!(
                    "no column {name:?}; the columns found are: {}",
                    names.join(", ")
                ),
            )
        })
    };
    let time_cols: Vec<usize> = match &map.time {
        TimeMap::GpsWeekTow { week, tow } => vec![column(week)?, column(tow)?],
        TimeMap::GpsSeconds { col } | TimeMap::UtcIso { col } => vec![column(col)?],
    };
    let position_cols = match &map.position {
        PositionMap::Llh { lat, lon, h } => [column(lat)?, column(lon)?, column(h)?],
        PositionMap::Xyz { x, y, z } => [column(x)?, column(y)?, column(z)?],
        PositionMap::Enu { e, n, u, .. } => [column(e)?, column(n)?, column(u)?],
    };
    let sigma_cols = match &map.sigma {
        Some(s) => {
            let opt = |c: &Option<String>| c.as_deref().map(column).transpose();
            Some((
                [column(&s.n)?, column(&s.e)?, column(&s.u)?],
                [opt(&s.cne)?, opt(&s.cnu)?, opt(&s.ceu)?],
            ))
        }
        None => None,
    };
    let quality_col = map.quality.as_ref().map(|q| column(&q.col)).transpose()?;
    let enu_frame = match &map.position {
        PositionMap::Enu { origin, .. } => Some(LocalLevel::new(Geodetic {
            lat_deg: origin.lat_deg,
            lon_deg: origin.lon_deg,
            h_m: origin.h_m,
        })),
        _ => None,
    };
    let mut epochs: Vec<Epoch> = Vec::new();
    let mut warnings = Vec::new();
    let mut dropped = 0usize;
    for record in records {
        let record = record.map_err(|e| csv_error(path, &e))?;
        let line = record.position().map_or(0, |p| p.line());
        if record.iter().all(str::is_empty) {
            continue;
        }
        let field = |i: usize| -> Result<&str> {
            record.get(i).ok_or_else(|| {
                PostError::at_line(
                    path,
                    line,
                    format!("expected at least {} fields, found {}", i + 1, record.len()),
                )
            })
        };
        let name_of = |i: usize| {
            names
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("column {}", i + 1))
        };
        let number = |i: usize| -> Result<f64> {
            let f = field(i)?;
            f.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    PostError::at_line(path, line, format!("{}: {f:?} is not a number", name_of(i)))
                })
        };
        let quality = match (&map.quality, quality_col) {
            (Some(q), Some(c)) => {
                let value = field(c)?;
                if !q.accept.iter().any(|a| a == value) {
                    dropped += 1;
                    continue;
                }
                value
                    .parse::<u32>()
                    .map(Quality::from_q)
                    .unwrap_or(Quality::Fix)
            }
            _ => Quality::Fix,
        };
        let t = match &map.time {
            TimeMap::GpsWeekTow { .. } => {
                let week = number(time_cols[0])?;
                let tow = number(time_cols[1])?;
                if week < 0.0 || week.fract() != 0.0 {
                    return Err(PostError::at_line(
                        path,
                        line,
                        format!("{}: {week} is not a GPS week", name_of(time_cols[0])),
                    ));
                }
                GpsTime::from_week_seconds(week as u32, tow)
            }
            TimeMap::GpsSeconds { .. } => GpsTime::from_seconds(number(time_cols[0])?),
            TimeMap::UtcIso { .. } => {
                let f = field(time_cols[0])?;
                let leap = leap_s.unwrap_or_else(|| {
                    let approx = parse_utc_iso(f, 0).unwrap_or(GpsTime(0));
                    let l = builtin_leap_seconds(approx.week(), approx.tow());
                    if warnings.is_empty() {
                        warnings.push(format!(
                            "{}: UTC times shifted with {l} leap seconds from the built-in table",
                            path.display()
                        ));
                    }
                    l
                });
                Some(parse_utc_iso(f, leap).ok_or_else(|| {
                    PostError::at_line(
                        path,
                        line,
                        format!("{}: {f:?} is not an ISO 8601 time", name_of(time_cols[0])),
                    )
                })?)
            }
        }
        .ok_or_else(|| PostError::at_line(path, line, "time out of range"))?;
        if let Some(prev) = epochs.last()
            && t <= prev.t
        {
            return Err(PostError::at_line(
                path,
                line,
                format!(
                    "time does not increase: {t} after {} at line {}",
                    prev.t, prev.line
                ),
            ));
        }
        let p = [
            number(position_cols[0])?,
            number(position_cols[1])?,
            number(position_cols[2])?,
        ];
        let ecef = match (&map.position, &enu_frame) {
            (PositionMap::Llh { .. }, _) => llh_to_ecef(p[0], p[1], p[2]),
            (PositionMap::Xyz { .. }, _) => Vector3::new(p[0], p[1], p[2]),
            (PositionMap::Enu { .. }, Some(frame)) => {
                frame.to_ecef(&Vector3::new(p[0], p[1], p[2]))
            }
            (PositionMap::Enu { .. }, None) => Vector3::zeros(),
        };
        let cov = match &sigma_cols {
            Some((s, c)) => {
                let opt = |i: Option<usize>| i.map(number).transpose().map(|v| v.unwrap_or(0.0));
                let c_enu = enu_cov(
                    number(s[0])?,
                    number(s[1])?,
                    number(s[2])?,
                    opt(c[0])?,
                    opt(c[1])?,
                    opt(c[2])?,
                );
                let g = ecef_to_geodetic(&ecef);
                Some(enu_cov_to_ecef(g.lat_deg, g.lon_deg, &c_enu))
            }
            None => None,
        };
        epochs.push(Epoch {
            t,
            ecef,
            cov,
            quality,
            line,
        });
    }
    if dropped > 0 {
        warnings.push(format!(
            "{}: {dropped} epochs dropped by [postprocess.trajectory.csv] quality.accept",
            path.display()
        ));
    }
    Ok(Trajectory {
        source: "csv",
        variant: format!(
            "csv, {}, {}",
            match map.time {
                TimeMap::GpsWeekTow { .. } => "GPS week/tow",
                TimeMap::GpsSeconds { .. } => "GPS seconds",
                TimeMap::UtcIso { .. } => "UTC ISO 8601",
            },
            match map.position {
                PositionMap::Llh { .. } => "llh",
                PositionMap::Xyz { .. } => "xyz",
                PositionMap::Enu { .. } => "enu",
            }
        ),
        file: path.display().to_string(),
        epochs,
        epochs_with_velocity: 0,
        warnings,
    })
}

fn csv_error(path: &Path, e: &csv::Error) -> PostError {
    match e.position() {
        Some(p) => PostError::at_line(path, p.line(), e.to_string()),
        None => PostError::in_file(path, e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_times() {
        let a = parse_utc_iso("2025-12-25T18:32:07Z", 18).expect("a");
        assert_eq!(a, GpsTime::from_week_seconds(2398, 412_345.0).expect("t"));
        let b = parse_utc_iso("2025-12-25T19:32:07.5+01:00", 18).expect("b");
        assert_eq!(b.seconds_since(a), 0.5);
        assert_eq!(parse_utc_iso("2025-12-25", 18), None);
    }
}
