//! DBAT's control point file (`loadcpt.m`; `ref/ctrlpts-weighted.txt` of the sxb data): `#` comment
//! lines, then `ID, NAME, X, Y, Z[, σX, σY, σZ]` separated by commas, coordinates and σ in metres.
//! Five fields (`ctrlpts-fixed.txt`) make a fixed point (σ 0); σ are all 0 or all > 0.

use std::path::Path;

use super::export::ImportError;

/// One control point of the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ControlPoint {
    pub(crate) line: usize,
    /// The integer id, as the export's point ids are written.
    pub(crate) id: String,
    pub(crate) name: String,
    pub(crate) xyz: [f64; 3],
    /// σX, σY, σZ [m]; all 0 for a fixed point.
    pub(crate) sigma: [f64; 3],
}

/// Read and check the control file at `path`.
pub(crate) fn read_control_file(path: &Path) -> Result<Vec<ControlPoint>, ImportError> {
    let text = crate::input::read_to_string(path).map_err(|error| ImportError::Read {
        path: path.display().to_string(),
        error,
    })?;
    parse_control_file(&text, path)
}

const FIELDS: [&str; 8] = ["id", "name", "x", "y", "z", "sx", "sy", "sz"];

/// Parse a control file's text; `path` names it in errors.
pub(crate) fn parse_control_file(
    text: &str,
    path: &Path,
) -> Result<Vec<ControlPoint>, ImportError> {
    let at = |line: usize, message: String| ImportError::At {
        path: path.display().to_string(),
        line,
        message,
    };
    let mut out: Vec<ControlPoint> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let t = raw.trim().trim_start_matches('\u{feff}');
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = t.split(',').map(str::trim).collect();
        if fields.len() != 5 && fields.len() != 8 {
            return Err(at(
                line,
                format!(
                    "expected 5 fields (id, name, x, y, z: a fixed point) or 8 (and sx, sy, sz), found {}",
                    fields.len()
                ),
            ));
        }
        let id = fields[0].parse::<u64>().map_err(|_| {
            at(
                line,
                format!(
                    "field id: expected a non-negative integer (the export's point id), found {:?}",
                    fields[0]
                ),
            )
        })?;
        let mut v = [0.0; 6];
        for (slot, (f, name)) in v.iter_mut().zip(fields[2..].iter().zip(&FIELDS[2..])) {
            *slot = match f.parse::<f64>() {
                Ok(x) if x.is_finite() && x.abs() <= 1e8 => x,
                _ => {
                    return Err(at(
                        line,
                        format!(
                            "field {name}: expected a finite number within ±1e8 m, found {f:?}"
                        ),
                    ));
                }
            };
        }
        let sigma = [v[3], v[4], v[5]];
        let all_zero = sigma.iter().all(|s| *s == 0.0);
        let all_positive = sigma.iter().all(|s| *s > 0.0);
        if !all_zero && !all_positive {
            return Err(at(
                line,
                format!(
                    "fields sx, sy, sz = {}, {}, {}: expected all > 0 (a prior) or all 0 (fixed)",
                    sigma[0], sigma[1], sigma[2]
                ),
            ));
        }
        let id = id.to_string();
        if let Some(before) = seen.insert(id.clone(), line) {
            return Err(at(
                line,
                format!("field id: {id} is listed twice (also line {before})"),
            ));
        }
        out.push(ControlPoint {
            line,
            id,
            name: fields[1].to_string(),
            xyz: [v[0], v[1], v[2]],
            sigma,
        });
    }
    if out.is_empty() {
        return Err(ImportError::File {
            path: path.display().to_string(),
            message:
                "no control point in the file (expected lines ID, NAME, X, Y, Z[, SX, SY, SZ])"
                    .into(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_and_fixed_points_are_read_and_bad_lines_named() {
        let p = Path::new("ctrl.txt");
        let text = "# Id, Name, X, Y, Z, sigmaX, sigmaY, sigmaZ\n317, B2.16, 999604.580, 112344.443, 139.453, 0.02, 0.02, 0.04\n375, B3.05,   999619.041, 112370.818, 138.97\n";
        let pts = parse_control_file(text, p).expect("valid");
        assert_eq!(pts.len(), 2);
        assert_eq!((pts[0].id.as_str(), pts[0].name.as_str()), ("317", "B2.16"));
        assert_eq!(pts[0].sigma, [0.02, 0.02, 0.04]);
        assert_eq!(
            (pts[1].xyz[2], pts[1].sigma, pts[1].line),
            (138.97, [0.0; 3], 3)
        );
        let err = |t: &str| parse_control_file(t, p).expect_err(t).to_string();
        assert_eq!(
            err("1, A, 1, 2, nan\n"),
            "ctrl.txt: line 1: field z: expected a finite number within ±1e8 m, found \"nan\""
        );
        assert_eq!(
            err("1, A, 1, 2, 3, 0.02, 0, 0.04\n"),
            "ctrl.txt: line 1: fields sx, sy, sz = 0.02, 0, 0.04: expected all > 0 (a prior) or all 0 (fixed)"
        );
        assert_eq!(
            err("1, A, 1, 2, 3\n1, B, 1, 2, 3\n"),
            "ctrl.txt: line 2: field id: 1 is listed twice (also line 1)"
        );
        assert_eq!(
            err("B2, A, 1, 2, 3\n"),
            "ctrl.txt: line 1: field id: expected a non-negative integer (the export's point id), found \"B2\""
        );
        assert_eq!(
            err("1, A, 1, 2\n"),
            "ctrl.txt: line 1: expected 5 fields (id, name, x, y, z: a fixed point) or 8 (and sx, sy, sz), found 4"
        );
    }
}
