//! control.csv (bundle.md §3.4, §7.5): the one reader of its rows, `point,role,x,y,z[,sx,sy,sz]` in
//! the mapping frame, with every domain checked once. `adjust` makes its control and check points of
//! them, and the picker and `packmap measure` their known points.

use nalgebra::Vector3;

use super::csv::{CsvError, Table, number};

/// The largest |coordinate| of control.csv, m (ECEF is 6.4e6 m from the centre).
const COORDINATE_LIMIT_M: f64 = 1e8;

/// What a point of control.csv is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ControlRole {
    /// Known: it takes part in the datum (a prior, fixed, or an approximation).
    Control,
    /// Adjusted as a tie point and compared with its coordinates afterwards.
    Check,
}

impl ControlRole {
    /// The word of the `role` column.
    pub(crate) fn word(self) -> &'static str {
        match self {
            ControlRole::Control => "control",
            ControlRole::Check => "check",
        }
    }
}

/// One row of control.csv, checked.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ControlRow {
    pub(crate) line: usize,
    pub(crate) point: String,
    pub(crate) role: ControlRole,
    /// In the mapping frame, m.
    pub(crate) xyz: Vector3<f64>,
    /// `sx, sy, sz`, m: all blank (`None`: an approximation), all 0 (fixed) or all > 0 (a prior).
    pub(crate) sigma_m: Option<[f64; 3]>,
}

/// The rows of a control table: a point id, a role of control or check, three coordinates within
/// ±1e8 m, σ all blank, all 0 or all > 0, and no point twice.
pub(crate) fn rows_of(t: &Table) -> Result<Vec<ControlRow>, CsvError> {
    t.check_columns(
        &["point", "role", "x", "y", "z", "sx", "sy", "sz"],
        &["point", "role", "x", "y", "z"],
    )?;
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::with_capacity(t.rows.len());
    for row in &t.rows {
        let line = row.0;
        let fail = |message: String| CsvError { line, message };
        let num = |n: &str| number(row, t.col(n), n);
        let point = row.1[t.col("point").unwrap_or(0)].clone();
        if point.is_empty() {
            return Err(fail(
                "field point: expected a point id, found a blank".into(),
            ));
        }
        let req = |n: &str| -> Result<f64, CsvError> {
            num(n)?.ok_or_else(|| fail(format!("field {n}: expected a coordinate, found a blank")))
        };
        let xyz = Vector3::new(req("x")?, req("y")?, req("z")?);
        // ECEF coordinates reach 6.4e6 m; anything beyond 1e8 m is a typo or a unit error.
        if let Some((n, v)) = ["x", "y", "z"]
            .into_iter()
            .zip(xyz.iter())
            .find(|(_, v)| v.abs() > COORDINATE_LIMIT_M)
        {
            return Err(fail(format!("field {n}: {v:e} is outside ±1e8 m")));
        }
        let role = match row.1[t.col("role").unwrap_or(1)].as_str() {
            "control" => ControlRole::Control,
            "check" => ControlRole::Check,
            other => {
                return Err(fail(format!(
                    "field role: expected control or check, found {other:?}"
                )));
            }
        };
        let sigma_m = match [num("sx")?, num("sy")?, num("sz")?] {
            [None, None, None] => None,
            [Some(a), Some(b), Some(c)] if [a, b, c] == [0.0; 3] => Some([0.0; 3]),
            [Some(a), Some(b), Some(c)] if a > 0.0 && b > 0.0 && c > 0.0 => Some([a, b, c]),
            _ if role == ControlRole::Check => None,
            _ => {
                return Err(fail(
                    "sx, sy, sz: expected all blank (approximation), all 0 (fixed) or all > 0"
                        .into(),
                ));
            }
        };
        if !seen.insert(point.clone()) {
            return Err(fail(format!("point {point} appears twice")));
        }
        out.push(ControlRow {
            line,
            point,
            role,
            xyz,
            sigma_m,
        });
    }
    Ok(out)
}
