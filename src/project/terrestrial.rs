//! `terrestrial.csv` (bundle.md §3.6, §8): `kind,station,target,backsight,value,sigma,hi_m,ht_m`.
//!
//! Distances and heights in metres, angles in degrees (σ in the value's unit). Stations and targets name
//! points (from control.csv or measurements.csv) or `photo:<name>`, that exposure's perspective centre.

use std::collections::HashMap;

use nalgebra::Matrix3;

use super::csv::{CsvError, Table, number};
use crate::bundle::problem::{Station, TerrestrialKind, TerrestrialObservation};

pub(crate) const COLUMNS: [&str; 8] = [
    "kind",
    "station",
    "target",
    "backsight",
    "value",
    "sigma",
    "hi_m",
    "ht_m",
];

const KINDS: [(&str, TerrestrialKind); 11] = TerrestrialKind::NAMES;

/// Read the observations; `file` names the file in `origin` ("terrestrial.csv:4"). Unknown references
/// are errors, or warnings with the row dropped when `drop_unknown` (`quality.drop_unknown_references`).
fn at_line(line: usize, message: String) -> CsvError {
    CsvError { line, message }
}

/// `R_ll^M` is left as the identity: it is set at the station's approximation after initialisation.
pub(crate) fn read(
    table: &Table,
    file: &str,
    photos: &HashMap<String, usize>,
    points: &HashMap<String, usize>,
    drop_unknown: bool,
    warnings: &mut Vec<String>,
) -> Result<Vec<TerrestrialObservation>, CsvError> {
    table.check_columns(&COLUMNS, &["kind", "station", "value", "sigma"])?;
    let mut out = Vec::new();
    'rows: for row in &table.rows {
        let line = row.0;
        let text = |name: &str| table.col(name).map_or("", |c| row.1[c].as_str());
        let kind_name = text("kind");
        let Some(&(_, kind)) = KINDS.iter().find(|(n, _)| *n == kind_name) else {
            let names: Vec<&str> = KINDS.iter().map(|(n, _)| *n).collect();
            return Err(at_line(
                line,
                format!(
                    "field kind: expected one of {}, found {kind_name:?}",
                    names.join(", ")
                ),
            ));
        };
        let mut stations = [None; 3];
        for (slot, name) in ["station", "target", "backsight"].iter().enumerate() {
            let field = text(name);
            if field.is_empty() {
                continue;
            }
            let found = match field.strip_prefix("photo:") {
                Some(p) => photos.get(p).map(|&i| Station::Photo(i)),
                None => points.get(field).map(|&j| Station::Point(j)),
            };
            match found {
                Some(s) => stations[slot] = Some(s),
                None => {
                    let msg = at_line(
                        line,
                        format!(
                            "field {name}: unknown {} {field:?}",
                            if field.starts_with("photo:") {
                                "photo"
                            } else {
                                "point (not in control.csv or measurements.csv)"
                            }
                        ),
                    );
                    if drop_unknown {
                        warnings.push(format!("{file}: {msg}; dropped"));
                        continue 'rows;
                    }
                    return Err(msg);
                }
            }
        }
        let [Some(station), target, backsight] = stations else {
            return Err(at_line(
                line,
                "field station: expected a point or photo:<name>, found a blank".to_string(),
            ));
        };
        let needs_target = kind != TerrestrialKind::Height;
        if needs_target != target.is_some() {
            return Err(at_line(
                line,
                format!(
                    "field target: {kind_name} {}",
                    if needs_target {
                        "needs a target"
                    } else {
                        "takes no target (the height is the station's)"
                    }
                ),
            ));
        }
        if (kind == TerrestrialKind::HzAngle) != backsight.is_some() {
            return Err(at_line(
                line,
                format!(
                    "field backsight: {}",
                    if kind == TerrestrialKind::HzAngle {
                        "hz_angle needs a backsight"
                    } else {
                        "only hz_angle takes a backsight"
                    }
                ),
            ));
        }
        if target == Some(station) {
            return Err(at_line(
                line,
                "field target: the target is the station".to_string(),
            ));
        }
        let required = |name: &str| {
            number(row, table.col(name), name)?.ok_or_else(|| {
                at_line(
                    line,
                    format!("field {name}: expected a number, found a blank"),
                )
            })
        };
        let mut value = required("value")?;
        let mut sigma = required("sigma")?;
        if sigma <= 0.0 {
            return Err(at_line(
                line,
                format!("field sigma: expected σ > 0, found {sigma}"),
            ));
        }
        if kind.is_angle() {
            value = value.to_radians();
            sigma = sigma.to_radians();
        }
        let hi = number(row, table.col("hi_m"), "hi_m")?.unwrap_or(0.0);
        let ht = number(row, table.col("ht_m"), "ht_m")?.unwrap_or(0.0);
        if kind == TerrestrialKind::Height && (hi != 0.0 || ht != 0.0) {
            return Err(at_line(
                line,
                "fields hi_m, ht_m: a height observation is of the station mark itself; leave them blank".to_string(),
            ));
        }
        out.push(TerrestrialObservation {
            kind,
            station,
            target,
            backsight,
            value,
            sigma,
            hi,
            ht,
            local_level_to_mapping: Matrix3::identity(),
            origin: format!("{file}:{line}"),
            active: true,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::read;
    use crate::bundle::problem::{Station, TerrestrialKind};
    use crate::project::csv::parse;

    fn names() -> (HashMap<String, usize>, HashMap<String, usize>) {
        let photos = HashMap::from([("IMG_1".to_string(), 0)]);
        let points = HashMap::from([
            ("1".to_string(), 0),
            ("2".to_string(), 1),
            ("3".to_string(), 2),
        ]);
        (photos, points)
    }

    #[test]
    fn reads_every_kind_with_units() {
        let (photos, points) = names();
        let t = parse(
            "kind,station,target,backsight,value,sigma,hi_m,ht_m\n\
             slope_distance,1,2,,12.5,0.005,1.5,1.3\n\
             hz_angle,1,2,3,90,0.002,,\n\
             height,3,,,1101.2,0.01,,\n\
             coord_diff_u,photo:IMG_1,2,,0,0.01,,\n",
        )
        .expect("csv");
        let mut warnings = Vec::new();
        let obs = read(&t, "t.csv", &photos, &points, false, &mut warnings).expect("valid");
        assert_eq!(obs.len(), 4);
        assert_eq!(obs[0].kind, TerrestrialKind::SlopeDistance);
        assert_eq!((obs[0].hi, obs[0].ht), (1.5, 1.3));
        assert!((obs[1].value - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(obs[1].backsight, Some(Station::Point(2)));
        assert_eq!(obs[2].target, None);
        assert_eq!(obs[3].station, Station::Photo(0));
        assert_eq!(obs[3].origin, "t.csv:5");
    }

    #[test]
    fn errors_name_line_and_field() {
        let (photos, points) = names();
        let cases = [
            (
                "tape,1,2,,1,0.1,,",
                "line 2: field kind: expected one of slope_distance",
            ),
            (
                "slope_distance,1,9,,1,0.1,,",
                "line 2: field target: unknown point",
            ),
            (
                "slope_distance,1,photo:X,,1,0.1,,",
                "line 2: field target: unknown photo",
            ),
            ("slope_distance,1,,,1,0.1,,", "needs a target"),
            ("hz_angle,1,2,,1,0.1,,", "hz_angle needs a backsight"),
            ("azimuth,1,2,3,1,0.1,,", "only hz_angle takes a backsight"),
            ("height,1,2,,1,0.1,,", "takes no target"),
            ("height,1,,,1,0.1,1.5,", "leave them blank"),
            (
                "slope_distance,1,2,,1,0,,",
                "line 2: field sigma: expected σ > 0",
            ),
            (
                "slope_distance,1,2,,x,0.1,,",
                "line 2: field value: expected a number",
            ),
            ("slope_distance,1,1,,1,0.1,,", "the target is the station"),
        ];
        for (row, expected) in cases {
            let t = parse(&format!(
                "kind,station,target,backsight,value,sigma,hi_m,ht_m\n{row}\n"
            ))
            .expect("csv");
            let e = read(&t, "t.csv", &photos, &points, false, &mut Vec::new()).expect_err(row);
            assert!(e.to_string().contains(expected), "{row}: {e}");
        }
        let t = parse(
            "kind,station,target,backsight,value,sigma,hi_m,ht_m\nslope_distance,1,9,,1,0.1,,\n",
        )
        .expect("csv");
        let mut warnings = Vec::new();
        let obs = read(&t, "t.csv", &photos, &points, true, &mut warnings).expect("dropped");
        assert!(
            obs.is_empty() && warnings[0].contains("dropped"),
            "{warnings:?}"
        );
    }
}
