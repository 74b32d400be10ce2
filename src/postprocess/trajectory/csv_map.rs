//! A generic trajectory CSV through a column map (postprocess.md §1.2 `csv`): GrafNav/Waypoint exports,
//! the thesis' source, are user-defined, so the project says which column holds what.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::{Epoch, Quality, Trajectory, enu_cov, enu_cov_to_ecef, llh_to_ecef};
use crate::geodesy::gpstime::GpsTime;
use crate::geodesy::gpstime::builtin_leap_seconds;
use crate::geodesy::{Geodetic, LocalLevel, ecef_to_geodetic};
use crate::postprocess::error::{PostError, Result};
pub use crate::project::schema_postprocess::CsvMap;
pub(crate) use crate::project::schema_postprocess::{PositionMap, QualityMap, TimeMap};

/// Parse an ISO 8601 UTC time into GPS time with `leap_s`.
pub(crate) fn parse_utc_iso(text: &str, leap_s: i64) -> Option<GpsTime> {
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
    let (delimiter, comment) = separators(path, map)?;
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
    let (names, header_line) = if map.header {
        read_header(path, &mut records)?
    } else {
        (Vec::new(), 1)
    };
    let columns = Columns::find(path, map, &names, header_line)?;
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
        let row = Row {
            record: &record,
            line,
            path,
            names: &names,
        };
        let Some(quality) = row.quality(map.quality.as_ref(), columns.quality)? else {
            dropped += 1;
            continue;
        };
        let t = row.time(&map.time, &columns.time, leap_s, &mut warnings)?;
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
        let ecef = row.ecef(&map.position, columns.position, enu_frame.as_ref())?;
        let cov = row.cov(columns.sigma.as_ref(), &ecef)?;
        epochs.push(Epoch {
            t,
            ecef,
            cov,
            quality,
            ratio: None,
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

/// The delimiter and comment bytes of the map: the csv reader takes single bytes, so a longer
/// setting is refused before any line is read (`"\t"` written out stands for a tab).
fn separators(path: &Path, map: &CsvMap) -> Result<(u8, Option<u8>)> {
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
    Ok((delimiter, comment))
}

/// The header row's column names and its line number (the first record that is no comment), so that
/// a missing mapped column can be reported at the line that lists the columns found.
fn read_header(
    path: &Path,
    records: &mut impl Iterator<Item = csv::Result<csv::StringRecord>>,
) -> Result<(Vec<String>, u64)> {
    match records.next() {
        Some(Ok(r)) => Ok((
            r.iter().map(str::to_string).collect(),
            r.position().map_or(1, |p| p.line()),
        )),
        Some(Err(e)) => Err(csv_error(path, &e)),
        None => Err(PostError::in_file(
            path,
            "empty file: expected a header row",
        )),
    }
}

/// The field index of every mapped column, looked up once before the data: a missing column is one
/// error at the header line, not one per record.
struct Columns {
    time: Vec<usize>,
    position: [usize; 3],
    /// σ north, east, up and the optional covariances ne, nu, eu.
    sigma: Option<([usize; 3], [Option<usize>; 3])>,
    quality: Option<usize>,
}

impl Columns {
    /// Columns by header name, or by 1-based number when the file has no header.
    fn find(path: &Path, map: &CsvMap, names: &[String], header_line: u64) -> Result<Columns> {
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
        let time: Vec<usize> = match &map.time {
            TimeMap::GpsWeekTow { week, tow } => vec![column(week)?, column(tow)?],
            TimeMap::GpsSeconds { col } | TimeMap::UtcIso { col } => vec![column(col)?],
        };
        let position = match &map.position {
            PositionMap::Llh { lat, lon, h } => [column(lat)?, column(lon)?, column(h)?],
            PositionMap::Xyz { x, y, z } => [column(x)?, column(y)?, column(z)?],
            PositionMap::Enu { e, n, u, .. } => [column(e)?, column(n)?, column(u)?],
        };
        let sigma = match &map.sigma {
            Some(s) => {
                let opt = |c: &Option<String>| c.as_deref().map(column).transpose();
                Some((
                    [column(&s.n)?, column(&s.e)?, column(&s.u)?],
                    [opt(&s.cne)?, opt(&s.cnu)?, opt(&s.ceu)?],
                ))
            }
            None => None,
        };
        let quality = map.quality.as_ref().map(|q| column(&q.col)).transpose()?;
        Ok(Columns {
            time,
            position,
            sigma,
            quality,
        })
    }
}

/// One data record and its line: the per-epoch stages read fields and numbers through it, so a
/// short record or a bad number is reported the same way, naming the column and the line.
struct Row<'a> {
    record: &'a csv::StringRecord,
    line: u64,
    path: &'a Path,
    names: &'a [String],
}

impl<'a> Row<'a> {
    fn field(&self, i: usize) -> Result<&'a str> {
        self.record.get(i).ok_or_else(|| {
            PostError::at_line(
                self.path,
                self.line,
                format!(
                    "expected at least {} fields, found {}",
                    i + 1,
                    self.record.len()
                ),
            )
        })
    }

    fn name_of(&self, i: usize) -> String {
        self.names
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("column {}", i + 1))
    }

    fn number(&self, i: usize) -> Result<f64> {
        let f = self.field(i)?;
        f.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                PostError::at_line(
                    self.path,
                    self.line,
                    format!("{}: {f:?} is not a number", self.name_of(i)),
                )
            })
    }

    /// The epoch's quality, `None` when its value is not in `quality.accept` (the caller drops and
    /// counts the epoch); without a quality column every epoch is a fix.
    fn quality(&self, map: Option<&QualityMap>, col: Option<usize>) -> Result<Option<Quality>> {
        match (map, col) {
            (Some(q), Some(c)) => {
                let value = self.field(c)?;
                if !q.accept.iter().any(|a| a == value) {
                    return Ok(None);
                }
                Ok(Some(
                    value
                        .parse::<u32>()
                        .map(Quality::from_q)
                        .unwrap_or(Quality::Fix),
                ))
            }
            _ => Ok(Some(Quality::Fix)),
        }
    }

    /// The epoch's GPS time from the time columns; UTC without the session's leap seconds takes them
    /// from the built-in table and adds one warning for the file.
    fn time(
        &self,
        map: &TimeMap,
        cols: &[usize],
        leap_s: Option<i64>,
        warnings: &mut Vec<String>,
    ) -> Result<GpsTime> {
        let (path, line) = (self.path, self.line);
        match map {
            TimeMap::GpsWeekTow { .. } => {
                let week = self.number(cols[0])?;
                let tow = self.number(cols[1])?;
                if week < 0.0 || week.fract() != 0.0 {
                    return Err(PostError::at_line(
                        path,
                        line,
                        format!("{}: {week} is not a GPS week", self.name_of(cols[0])),
                    ));
                }
                GpsTime::from_week_seconds(week as u32, tow)
            }
            TimeMap::GpsSeconds { .. } => GpsTime::from_seconds(self.number(cols[0])?),
            TimeMap::UtcIso { .. } => {
                let f = self.field(cols[0])?;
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
                        format!("{}: {f:?} is not an ISO 8601 time", self.name_of(cols[0])),
                    )
                })?)
            }
        }
        .ok_or_else(|| PostError::at_line(path, line, "time out of range"))
    }

    /// The antenna position in ECEF from the llh, xyz or ENU columns.
    fn ecef(
        &self,
        map: &PositionMap,
        cols: [usize; 3],
        enu_frame: Option<&LocalLevel>,
    ) -> Result<Vector3<f64>> {
        let p = [
            self.number(cols[0])?,
            self.number(cols[1])?,
            self.number(cols[2])?,
        ];
        Ok(match (map, enu_frame) {
            (PositionMap::Llh { .. }, _) => llh_to_ecef(p[0], p[1], p[2]),
            (PositionMap::Xyz { .. }, _) => Vector3::new(p[0], p[1], p[2]),
            (PositionMap::Enu { .. }, Some(frame)) => {
                frame.to_ecef(&Vector3::new(p[0], p[1], p[2]))
            }
            (PositionMap::Enu { .. }, None) => Vector3::zeros(),
        })
    }

    /// The ECEF covariance at `ecef` from the ENU σ and covariance columns; `None` without a σ map.
    fn cov(
        &self,
        sigma: Option<&([usize; 3], [Option<usize>; 3])>,
        ecef: &Vector3<f64>,
    ) -> Result<Option<Matrix3<f64>>> {
        let Some((s, c)) = sigma else {
            return Ok(None);
        };
        let opt = |i: Option<usize>| {
            i.map(|i| self.number(i))
                .transpose()
                .map(|v| v.unwrap_or(0.0))
        };
        let c_enu = enu_cov(
            self.number(s[0])?,
            self.number(s[1])?,
            self.number(s[2])?,
            opt(c[0])?,
            opt(c[1])?,
            opt(c[2])?,
        );
        let g = ecef_to_geodetic(ecef);
        Ok(Some(enu_cov_to_ecef(g.lat_deg, g.lon_deg, &c_enu)))
    }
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
