//! RTKLIB `.pos` solution files (postprocess.md §1.2, recording.md §6.2; RTKLIB `src/solution.c`).
//!
//! Columns are found by label in the last `%` line before the data, never by position; the separator is
//! whatever follows the first position label. Every variant RTKLIB writes is read: llh in degrees or
//! d m s (`-g`), ECEF xyz, ENU baseline (with `% ref pos`), time as GPST or UTC, `week tow` or date
//! (`-t`), optional velocity columns, any separator (`-s`).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::{
    Epoch, Quality, Trajectory, enu_cov, enu_cov_to_ecef, llh_to_ecef, signed_root_to_cov,
};
use crate::geodesy::gpstime::GpsTime;
use crate::geodesy::gpstime::builtin_leap_seconds;
use crate::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic};
use crate::postprocess::error::{PostError, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Variant {
    Llh,
    LlhDms,
    Xyz,
    Enu,
}

impl Variant {
    fn name(self) -> &'static str {
        match self {
            Variant::Llh => "llh",
            Variant::LlhDms => "llh-dms",
            Variant::Xyz => "xyz",
            Variant::Enu => "enu",
        }
    }

    /// The labels of the three position columns and the six σ columns, in the order of the table in
    /// postprocess.md §1.2.
    fn labels(self) -> ([&'static str; 3], [&'static str; 6]) {
        match self {
            Variant::Llh => (
                ["latitude(deg)", "longitude(deg)", "height(m)"],
                [
                    "sdn(m)", "sde(m)", "sdu(m)", "sdne(m)", "sdeu(m)", "sdun(m)",
                ],
            ),
            Variant::LlhDms => (
                ["latitude(d'\")", "longitude(d'\")", "height(m)"],
                [
                    "sdn(m)", "sde(m)", "sdu(m)", "sdne(m)", "sdeu(m)", "sdun(m)",
                ],
            ),
            Variant::Xyz => (
                ["x-ecef(m)", "y-ecef(m)", "z-ecef(m)"],
                [
                    "sdx(m)", "sdy(m)", "sdz(m)", "sdxy(m)", "sdyz(m)", "sdzx(m)",
                ],
            ),
            Variant::Enu => (
                ["e-baseline(m)", "n-baseline(m)", "u-baseline(m)"],
                [
                    "sde(m)", "sdn(m)", "sdu(m)", "sden(m)", "sdnu(m)", "sdue(m)",
                ],
            ),
        }
    }
}

/// A labelled column: where its fields start in a data line and how many it takes.
#[derive(Debug, Clone)]
struct Column {
    label: String,
    start: usize,
}

/// The column line, parsed.
#[derive(Debug)]
struct Layout {
    line: u64,
    separator: Option<char>,
    utc: bool,
    variant: Variant,
    columns: Vec<Column>,
    fields: usize,
    position: [usize; 3],
    quality: usize,
    sigma: Option<[usize; 6]>,
    /// The `ratio` column (RTKLIB's ambiguity validation ratio), when present.
    ratio: Option<usize>,
    velocity: bool,
}

const POSITION_LABELS: [(&str, Variant); 4] = [
    ("latitude(deg)", Variant::Llh),
    ("latitude(d'\")", Variant::LlhDms),
    ("x-ecef(m)", Variant::Xyz),
    ("e-baseline(m)", Variant::Enu),
];

fn split(line: &str, separator: Option<char>) -> Vec<&str> {
    match separator {
        None => line.split_whitespace().collect(),
        Some(sep) => line.split(sep).flat_map(|f| f.split_whitespace()).collect(),
    }
}

fn parse_layout(path: &Path, line_no: u64, text: &str) -> Result<Layout> {
    let body = text.trim_start_matches('%');
    let found = POSITION_LABELS
        .iter()
        .filter_map(|(label, v)| body.find(label).map(|at| (at, *label, *v)))
        .min_by_key(|(at, _, _)| *at);
    let Some((at, label, variant)) = found else {
        return Err(PostError::at_line(
            path,
            line_no,
            format!(
                "the last % line before the data must name the columns (a time label GPST or UTC, then \
                 latitude(deg), latitude(d'\"), x-ecef(m) or e-baseline(m)); found {:?}",
                body.trim()
            ),
        ));
    };
    let after = body[at + label.len()..].trim_start_matches(' ');
    let separator = after
        .chars()
        .next()
        .filter(|c| !c.is_alphanumeric() && !c.is_whitespace() && *c != '(');
    let labels = split(body, separator);
    let mut columns = Vec::with_capacity(labels.len());
    let mut start = 0;
    let mut utc = false;
    for (i, l) in labels.iter().enumerate() {
        let width = if i == 0 {
            match *l {
                "GPST" => 2,
                "UTC" => {
                    utc = true;
                    2
                }
                other => {
                    return Err(PostError::at_line(
                        path,
                        line_no,
                        format!(
                            "time is labelled {other:?}; expected GPST or UTC (JST is not supported)"
                        ),
                    ));
                }
            }
        } else if l.contains("(d'\")") {
            3
        } else {
            1
        };
        columns.push(Column {
            label: (*l).to_string(),
            start,
        });
        start += width;
    }
    let find = |want: &str| -> Result<usize> {
        columns
            .iter()
            .find(|c| c.label == want)
            .map(|c| c.start)
            .ok_or_else(|| {
                PostError::at_line(
                    path,
                    line_no,
                    format!(
                        "no column {want:?} in the column line; found {}",
                        columns
                            .iter()
                            .map(|c| c.label.as_str())
                            .collect::<Vec<_>>()
                            .join(" ")
                    ),
                )
            })
    };
    let (position_labels, sigma_labels) = variant.labels();
    let position = [
        find(position_labels[0])?,
        find(position_labels[1])?,
        find(position_labels[2])?,
    ];
    let quality = find("Q")?;
    let sigma = if columns.iter().any(|c| c.label == sigma_labels[0]) {
        let mut s = [0; 6];
        for (k, l) in sigma_labels.iter().enumerate() {
            s[k] = find(l)?;
        }
        Some(s)
    } else {
        None
    };
    let velocity = columns
        .iter()
        .any(|c| c.label.starts_with('v') && c.label.contains("(m/s)"));
    let ratio = columns.iter().find(|c| c.label == "ratio").map(|c| c.start);
    Ok(Layout {
        line: line_no,
        separator,
        utc,
        variant,
        fields: start,
        columns,
        position,
        quality,
        sigma,
        ratio,
        velocity,
    })
}

/// `% ref pos   : lat lon h` (degrees or d m s) or `x y z` (ECEF), as RTKLIB writes it per format.
fn parse_ref_pos(path: &Path, line_no: u64, text: &str) -> Result<Vector3<f64>> {
    let values: Vec<&str> = text
        .split_once(':')
        .map(|(_, v)| v)
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let numbers: std::result::Result<Vec<f64>, _> =
        values.iter().map(|v| v.parse::<f64>()).collect();
    let bad = || {
        PostError::at_line(
            path,
            line_no,
            format!(
                "`% ref pos` should hold lat lon height, d m s d m s height or x y z; found {values:?}"
            ),
        )
    };
    let numbers = numbers.map_err(|_| bad())?;
    match numbers.len() {
        3 if numbers[0].abs() <= 90.0 && numbers[1].abs() <= 360.0 => {
            Ok(llh_to_ecef(numbers[0], numbers[1], numbers[2]))
        }
        3 => Ok(Vector3::new(numbers[0], numbers[1], numbers[2])),
        7 => {
            let lat = dms(values[0], numbers[0], numbers[1], numbers[2]);
            let lon = dms(values[3], numbers[3], numbers[4], numbers[5]);
            Ok(llh_to_ecef(lat, lon, numbers[6]))
        }
        _ => Err(bad()),
    }
}

/// Degrees from d m s; the sign is read from the degrees text, so that RTKLIB's `-0 30 0.0` is −0.5°.
fn dms(d_text: &str, d: f64, m: f64, s: f64) -> f64 {
    let magnitude = d.abs() + m / 60.0 + s / 3600.0;
    if d_text.starts_with('-') {
        -magnitude
    } else {
        magnitude
    }
}

/// Parse a `.pos` file. `leap_s` is GPS − UTC from the session (postprocess.md §1.1) for UTC-labelled
/// files; without it the built-in table is used and the trajectory carries a warning.
pub fn parse_pos(text: &str, path: &Path, leap_s: Option<i64>) -> Result<Trajectory> {
    let mut last_comment: Option<(u64, &str)> = None;
    let mut ref_pos: Option<Vector3<f64>> = None;
    let mut layout: Option<Layout> = None;
    let mut epochs: Vec<Epoch> = Vec::new();
    let mut with_velocity = 0;
    let mut warnings = Vec::new();
    let mut warned_leap = false;
    // A byte-order mark (an editor on Windows) is not part of the first line, as in the CSV files.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (index, line) in text.lines().enumerate() {
        let line_no = index as u64 + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() {
            continue;
        }
        if trimmed.starts_with('%') {
            if layout.is_some() {
                // A comment after the data started (RTKLIB writes none); ignore it.
                continue;
            }
            if let Some(pos) = header_comment(path, line_no, trimmed)? {
                ref_pos = Some(pos);
            }
            last_comment = Some((line_no, trimmed));
            continue;
        }
        if layout.is_none() {
            layout = Some(data_layout(path, line_no, last_comment, ref_pos.is_some())?);
        }
        let Some(l) = layout.as_ref() else { continue };
        let row = DataLine::new(path, line_no, l, split(trimmed, l.separator))?;
        let t = parse_time(
            path,
            line_no,
            row.fields[0],
            row.fields[1],
            l.utc,
            leap_s,
            &mut warned_leap,
            &mut warnings,
        )?;
        if let Some(prev) = epochs.last()
            && t <= prev.t
        {
            return Err(PostError::at_line(
                path,
                line_no,
                format!(
                    "time does not increase: {t} after {} at line {}",
                    prev.t, prev.line
                ),
            ));
        }
        let q = row.quality()?;
        let (ecef, cov) = row.position(ref_pos)?;
        if l.velocity {
            with_velocity += 1;
        }
        let ratio = l.ratio.map(|i| row.number(i)).transpose()?;
        epochs.push(Epoch {
            t,
            ecef,
            cov,
            quality: Quality::from_q(q),
            ratio,
            line: line_no,
        });
    }
    let Some(l) = layout else {
        return Err(PostError::in_file(
            path,
            "no data lines: not an RTKLIB .pos solution",
        ));
    };
    Ok(Trajectory {
        source: "rtklib",
        variant: format!(
            "{}, {} {}{}",
            l.variant.name(),
            if l.utc { "UTC" } else { "GPST" },
            if !epochs.is_empty() && text_has_date(text, l.separator) {
                "date"
            } else {
                "week/tow"
            },
            l.separator
                .map(|c| format!(", separator {c:?}"))
                .unwrap_or_default()
        ),
        file: path.display().to_string(),
        epochs,
        epochs_with_velocity: with_velocity,
        warnings,
    })
}

/// One `%` line of the header: geodetic heights are refused here, before any data, and the base
/// position of `% ref pos` is returned when the line holds it.
fn header_comment(path: &Path, line_no: u64, trimmed: &str) -> Result<Option<Vector3<f64>>> {
    let lower = trimmed.to_ascii_lowercase();
    if lower.contains("height=") && lower.contains("geodetic") {
        return Err(PostError::at_line(
            path,
            line_no,
            "heights are geodetic (above the geoid); post-processing needs ellipsoidal heights: \
             run RTKLIB with height = ellipsoidal",
        ));
    }
    if lower.contains("ref pos") {
        return Ok(Some(parse_ref_pos(path, line_no, trimmed)?));
    }
    Ok(None)
}

/// The layout of the data, from the last `%` line before the first data line at `line_no`; an ENU
/// baseline without the `% ref pos` line is refused once here rather than at every epoch.
fn data_layout(
    path: &Path,
    line_no: u64,
    last_comment: Option<(u64, &str)>,
    has_ref_pos: bool,
) -> Result<Layout> {
    let Some((header_line, header)) = last_comment else {
        return Err(PostError::at_line(
            path,
            line_no,
            "data before any % header line: the last % line before the data must name the columns",
        ));
    };
    let l = parse_layout(path, header_line, header)?;
    if l.variant == Variant::Enu && !has_ref_pos {
        return Err(PostError::at_line(
            path,
            header_line,
            "e-baseline columns need the base position, but the header has no `% ref pos` line",
        ));
    }
    Ok(l)
}

/// One data line split into the fields the layout names: the per-epoch stages read numbers through
/// it, so a bad field is reported the same way, with its number and column label.
struct DataLine<'a> {
    path: &'a Path,
    line_no: u64,
    layout: &'a Layout,
    fields: Vec<&'a str>,
}

impl<'a> DataLine<'a> {
    /// The line's fields, refused when their count is not the one the column line names.
    fn new(
        path: &'a Path,
        line_no: u64,
        layout: &'a Layout,
        fields: Vec<&'a str>,
    ) -> Result<DataLine<'a>> {
        if fields.len() != layout.fields {
            return Err(PostError::at_line(
                path,
                line_no,
                format!(
                    "expected {} fields (the column line at line {} names {} columns), found {}",
                    layout.fields,
                    layout.line,
                    layout.columns.len(),
                    fields.len()
                ),
            ));
        }
        Ok(DataLine {
            path,
            line_no,
            layout,
            fields,
        })
    }

    fn label_of(&self, i: usize) -> &str {
        self.layout
            .columns
            .iter()
            .rev()
            .find(|c| c.start <= i)
            .map(|c| c.label.as_str())
            .unwrap_or("?")
    }

    fn number(&self, i: usize) -> Result<f64> {
        self.fields[i]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                PostError::at_line(
                    self.path,
                    self.line_no,
                    format!(
                        "field {} ({}): {:?} is not a number",
                        i + 1,
                        self.label_of(i),
                        self.fields[i]
                    ),
                )
            })
    }

    /// The RTKLIB quality code of the `Q` column.
    fn quality(&self) -> Result<u32> {
        let q_text = self.fields[self.layout.quality];
        q_text.parse::<u32>().map_err(|_| {
            PostError::at_line(
                self.path,
                self.line_no,
                format!(
                    "field {} (Q): {q_text:?} is not a quality code 1…6",
                    self.layout.quality + 1
                ),
            )
        })
    }

    /// The six σ columns in the variant's order, the signed-root covariances squared back.
    fn sigma(&self) -> Result<Option<[f64; 6]>> {
        Ok(match self.layout.sigma {
            Some(s) => Some([
                self.number(s[0])?,
                self.number(s[1])?,
                self.number(s[2])?,
                signed_root_to_cov(self.number(s[3])?),
                signed_root_to_cov(self.number(s[4])?),
                signed_root_to_cov(self.number(s[5])?),
            ]),
            None => None,
        })
    }

    /// The antenna position in ECEF and its covariance, for the layout's variant; `ref_pos` is the
    /// base of an ENU baseline.
    fn position(
        &self,
        ref_pos: Option<Vector3<f64>>,
    ) -> Result<(Vector3<f64>, Option<Matrix3<f64>>)> {
        let sigma = self.sigma()?;
        let p = self.layout.position;
        match self.layout.variant {
            Variant::Llh | Variant::LlhDms => self.llh(sigma),
            Variant::Xyz => {
                let x = Vector3::new(self.number(p[0])?, self.number(p[1])?, self.number(p[2])?);
                // σ order sdx sdy sdz sdxy sdyz sdzx.
                let cov = sigma.map(|s| {
                    Matrix3::new(
                        s[0] * s[0],
                        s[3],
                        s[5],
                        s[3],
                        s[1] * s[1],
                        s[4],
                        s[5],
                        s[4],
                        s[2] * s[2],
                    )
                });
                Ok((x, cov))
            }
            Variant::Enu => {
                let base = ref_pos.unwrap_or_else(Vector3::zeros);
                let g = ecef_to_geodetic(&base);
                let r = ecef_to_enu_rotation(g.lat_deg, g.lon_deg);
                let enu = Vector3::new(self.number(p[0])?, self.number(p[1])?, self.number(p[2])?);
                // σ order sde sdn sdu sden sdnu sdue.
                let cov = sigma.map(|s| {
                    enu_cov_to_ecef(
                        g.lat_deg,
                        g.lon_deg,
                        &enu_cov(s[1], s[0], s[2], s[3], s[4], s[5]),
                    )
                });
                Ok((base + r.transpose() * enu, cov))
            }
        }
    }

    /// Latitude and longitude in degrees or d m s, range-checked, with the ENU σ turned to ECEF.
    fn llh(&self, sigma: Option<[f64; 6]>) -> Result<(Vector3<f64>, Option<Matrix3<f64>>)> {
        let p = self.layout.position;
        let (lat, lon, h) = if self.layout.variant == Variant::Llh {
            (self.number(p[0])?, self.number(p[1])?, self.number(p[2])?)
        } else {
            let lat = dms(
                self.fields[p[0]],
                self.number(p[0])?,
                self.number(p[0] + 1)?,
                self.number(p[0] + 2)?,
            );
            let lon = dms(
                self.fields[p[1]],
                self.number(p[1])?,
                self.number(p[1] + 1)?,
                self.number(p[1] + 2)?,
            );
            (lat, lon, self.number(p[2])?)
        };
        if lat.abs() > 90.0 || lon.abs() > 360.0 {
            return Err(PostError::at_line(
                self.path,
                self.line_no,
                format!("latitude {lat} or longitude {lon} is out of range"),
            ));
        }
        // σ order sdn sde sdu sdne sdeu sdun.
        let cov =
            sigma.map(|s| enu_cov_to_ecef(lat, lon, &enu_cov(s[0], s[1], s[2], s[3], s[5], s[4])));
        Ok((llh_to_ecef(lat, lon, h), cov))
    }
}

fn text_has_date(text: &str, separator: Option<char>) -> bool {
    text.lines()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('%'))
        .and_then(|l| split(l, separator).first().map(|f| f.contains('/')))
        .unwrap_or(false)
}

#[allow(clippy::too_many_arguments)]
fn parse_time(
    path: &Path,
    line_no: u64,
    first: &str,
    second: &str,
    utc: bool,
    leap_s: Option<i64>,
    warned: &mut bool,
    warnings: &mut Vec<String>,
) -> Result<GpsTime> {
    let bad = |what: &str| {
        PostError::at_line(path, line_no, format!("time {first:?} {second:?}: {what}"))
    };
    // The leap seconds of a UTC time: from the session, else the table for that date (with a warning).
    let mut leap = |approx: GpsTime| -> i64 {
        if !utc {
            return 0;
        }
        match leap_s {
            Some(l) => l,
            None => {
                let l = builtin_leap_seconds(approx.week(), approx.tow());
                if !*warned {
                    *warned = true;
                    warnings.push(format!(
                        "{}: UTC times shifted to GPST with {l} leap seconds from the built-in table",
                        path.display()
                    ));
                }
                l
            }
        }
    };
    if first.contains('/') {
        let date: Vec<&str> = first.split('/').collect();
        let clock: Vec<&str> = second.split(':').collect();
        if date.len() != 3 || clock.len() != 3 {
            return Err(bad("expected yyyy/mm/dd hh:mm:ss.sss"));
        }
        let (Ok(y), Ok(mo), Ok(d), Ok(h), Ok(mi), Ok(s)) = (
            date[0].parse::<i32>(),
            date[1].parse::<u32>(),
            date[2].parse::<u32>(),
            clock[0].parse::<u32>(),
            clock[1].parse::<u32>(),
            clock[2].parse::<f64>(),
        ) else {
            return Err(bad("expected yyyy/mm/dd hh:mm:ss.sss"));
        };
        let naive = GpsTime::from_utc(y, mo, d, h, mi, s, 0)
            .ok_or_else(|| bad("not a valid date and time"))?;
        let l = leap(naive);
        Ok(GpsTime(naive.0 + l * 1_000_000_000))
    } else {
        let week = first
            .parse::<u32>()
            .map_err(|_| bad("expected a GPS week and seconds of week"))?;
        let tow = second
            .parse::<f64>()
            .ok()
            .filter(|s| (0.0..604_800.5).contains(s))
            .ok_or_else(|| bad("seconds of week must be a number in [0, 604800)"))?;
        let naive = GpsTime::from_week_seconds(week, tow).ok_or_else(|| bad("not a valid time"))?;
        let l = leap(naive);
        Ok(GpsTime(naive.0 + l * 1_000_000_000))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const POS: &str = "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n2421 147602.000   51.079998080 -114.130235273  1102.1120   1  14   0.0500   0.0500   0.0800   0.0000   0.0000   0.0000   0.00  999.9\n2421 147603.000   51.079998149 -114.130235806  1102.0664   1  14   0.0500   0.0500   0.0800   0.0000   0.0000   0.0000   0.00  999.9\n";

    #[test]
    fn a_byte_order_mark_is_not_part_of_the_first_line() {
        let path = Path::new("trajectory.pos");
        let plain = parse_pos(POS, path, Some(18)).expect("plain");
        let marked = parse_pos(&format!("\u{feff}{POS}"), path, Some(18)).expect("with a BOM");
        assert_eq!(plain.epochs.len(), 2);
        assert_eq!(
            format!("{:?}", plain.epochs),
            format!("{:?}", marked.epochs)
        );
    }
}
