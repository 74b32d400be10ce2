//! An adjustment's results as the picker shows them: per measurement its image residual
//! (`residuals.csv` of `packmap adjust`) and per point its σ east, north, up (`points.csv`), read from
//! the adjustment's output directory (`packmap pick --adjusted DIR`, DIR being `adjust -o DIR`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::project::navigation::{InputError, field, number, table};

/// One measurement's fit in the adjustment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Residual {
    /// The position the adjustment used (px); a measurement moved since then no longer matches it.
    pub(crate) x_px: f64,
    pub(crate) y_px: f64,
    /// adjusted − measured (px); `None` for a measurement the adjustment excluded.
    pub(crate) vx_px: Option<f64>,
    pub(crate) vy_px: Option<f64>,
    pub(crate) v_px: Option<f64>,
    /// Baarda's w (σ0 = 1) of the component with the larger |w|.
    pub(crate) w: Option<f64>,
    /// `used` or `excluded` (rejected by data snooping or dropped; report.txt says why).
    pub(crate) status: String,
}

/// One point's precision in the adjustment (m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct PointSigma {
    pub(crate) se_m: f64,
    pub(crate) sn_m: f64,
    pub(crate) su_m: f64,
    pub(crate) rays: Option<f64>,
}

/// The results of one adjustment.
#[derive(Debug, Clone, Default)]
pub(crate) struct Adjusted {
    pub(crate) dir: PathBuf,
    /// σ̂0 of `summary.json`, when it has one.
    pub(crate) sigma0: Option<f64>,
    /// By (photo, point).
    pub(crate) residuals: HashMap<(String, String), Residual>,
    /// By point.
    pub(crate) points: HashMap<String, PointSigma>,
}

#[derive(Debug, thiserror::Error)]
pub enum AdjustedError {
    #[error(
        "{dir}: not a packmap adjust output directory: {missing} is missing (it is written by `packmap adjust --project FILE -o {dir}`)"
    )]
    Missing { dir: PathBuf, missing: &'static str },
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("{path}: {message}")]
    Summary { path: PathBuf, message: String },
}

fn invalid(path: &Path, line: usize, message: String) -> InputError {
    InputError::Invalid {
        path: path.to_path_buf(),
        line,
        message,
    }
}

fn read_residuals(path: &Path) -> Result<HashMap<(String, String), Residual>, InputError> {
    let (header, rows) = table(
        path,
        &["photo", "point", "x_px", "y_px", "vx_px", "vy_px", "status"],
    )?;
    let mut out = HashMap::new();
    for (line, row) in rows {
        let text = |name| field(&header, &row, name);
        let num = |name| number(path, line, name, text(name));
        let (Some(photo), Some(point)) = (text("photo"), text("point")) else {
            return Err(invalid(
                path,
                line,
                "photo and point: expected names".into(),
            ));
        };
        let status = text("status").unwrap_or_default().to_string();
        if status != "used" && status != "excluded" {
            return Err(invalid(
                path,
                line,
                format!("status {status:?}: expected used or excluded"),
            ));
        }
        let required = |name| {
            num(name)?.ok_or_else(|| invalid(path, line, format!("{name}: expected a number")))
        };
        let (x_px, y_px) = (required("x_px")?, required("y_px")?);
        let (vx_px, vy_px) = (num("vx_px")?, num("vy_px")?);
        let (wx, wy) = (num("wx")?, num("wy")?);
        let w = match (wx, wy) {
            (Some(a), Some(b)) => Some(if a.abs() >= b.abs() { a } else { b }),
            (a, b) => a.or(b),
        };
        let residual = Residual {
            x_px,
            y_px,
            v_px: vx_px.zip(vy_px).map(|(a, b)| a.hypot(b)),
            vx_px,
            vy_px,
            w,
            status,
        };
        out.insert((photo.to_string(), point.to_string()), residual);
    }
    Ok(out)
}

fn read_point_sigmas(path: &Path) -> Result<HashMap<String, PointSigma>, InputError> {
    let (header, rows) = table(path, &["point", "se", "sn", "su"])?;
    let mut out = HashMap::new();
    for (line, row) in rows {
        let Some(point) = field(&header, &row, "point") else {
            return Err(invalid(path, line, "point: expected a name".into()));
        };
        let num = |name| {
            number(path, line, name, field(&header, &row, name))?
                .ok_or_else(|| invalid(path, line, format!("{name}: expected a number")))
        };
        let sigma = PointSigma {
            se_m: num("se")?,
            sn_m: num("sn")?,
            su_m: num("su")?,
            rays: number(path, line, "rays", field(&header, &row, "rays"))?,
        };
        out.insert(point.to_string(), sigma);
    }
    Ok(out)
}

fn read_sigma0(path: &Path) -> Result<Option<f64>, AdjustedError> {
    if !path.is_file() {
        return Ok(None);
    }
    let bad = |message: String| AdjustedError::Summary {
        path: path.to_path_buf(),
        message,
    };
    let text = crate::input::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    Ok(v.get("sigma0").and_then(serde_json::Value::as_f64))
}

impl Adjusted {
    /// Reads `residuals.csv`, `points.csv` and (if there) `summary.json` of an adjustment in `dir`.
    pub(crate) fn read(dir: &Path) -> Result<Adjusted, AdjustedError> {
        let file = |name: &'static str| {
            let p = dir.join(name);
            if p.is_file() {
                Ok(p)
            } else {
                Err(AdjustedError::Missing {
                    dir: dir.to_path_buf(),
                    missing: name,
                })
            }
        };
        Ok(Adjusted {
            dir: dir.to_path_buf(),
            residuals: read_residuals(&file("residuals.csv")?)?,
            points: read_point_sigmas(&file("points.csv")?)?,
            sigma0: read_sigma0(&dir.join("summary.json"))?,
        })
    }

    /// The residuals of one photo's measurements and the σ of their points.
    pub(crate) fn of_photo(&self, photo: &str) -> serde_json::Value {
        let mut residuals = serde_json::Map::new();
        let mut points = serde_json::Map::new();
        for ((p, point), r) in &self.residuals {
            if p != photo {
                continue;
            }
            residuals.insert(point.clone(), serde_json::json!(r));
            if let Some(s) = self.points.get(point) {
                points.insert(point.clone(), serde_json::json!(s));
            }
        }
        serde_json::json!({
            "source": self.dir.display().to_string(),
            "sigma0": self.sigma0,
            "residuals": residuals,
            "points": points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_residuals_sigmas_and_sigma0() {
        let dir = tempfile::tempdir().expect("tmp");
        std::fs::write(
            dir.path().join("residuals.csv"),
            "photo,point,x_px,y_px,vx_px,vy_px,v_px,wx,wy,rx,ry,status\n\
             IMG_1,7,100.5,200.25,0.3,-0.4,0.5,1.2,-2.5,0.6,0.7,used\n\
             IMG_1,8,10,20,,,,,,,,excluded\n",
        )
        .expect("write");
        std::fs::write(
            dir.path().join("points.csv"),
            "point,role,x,y,z,sx,sy,sz,se,sn,su,rays,max_angle_deg,rms_px\n7,tie,1,2,3,0.1,0.2,0.3,0.011,0.022,0.033,4,12.5,0.4\n",
        )
        .expect("write");
        std::fs::write(dir.path().join("summary.json"), "{\"sigma0\": 0.93}").expect("write");
        let a = Adjusted::read(dir.path()).expect("read");
        assert_eq!(a.sigma0, Some(0.93));
        let r = &a.residuals[&("IMG_1".to_string(), "7".to_string())];
        assert_eq!((r.vx_px, r.vy_px, r.w), (Some(0.3), Some(-0.4), Some(-2.5)));
        assert!((r.v_px.unwrap_or(0.0) - 0.5).abs() < 1e-12);
        let ex = &a.residuals[&("IMG_1".to_string(), "8".to_string())];
        assert_eq!((ex.status.as_str(), ex.v_px), ("excluded", None));
        assert_eq!(
            a.points["7"],
            PointSigma {
                se_m: 0.011,
                sn_m: 0.022,
                su_m: 0.033,
                rays: Some(4.0)
            }
        );
        let page = a.of_photo("IMG_1");
        assert_eq!(page["points"]["7"]["su_m"], serde_json::json!(0.033));
        assert_eq!(page["residuals"]["8"]["status"], "excluded");
    }

    #[test]
    fn bad_rows_are_refused_naming_the_line_field_and_value() {
        let dir = tempfile::tempdir().expect("tmp");
        let residuals = dir.path().join("residuals.csv");
        std::fs::write(
            &residuals,
            "photo,point,x_px,y_px,vx_px,vy_px,status\nIMG_1,7,1,2,0.1,0.2,used\nIMG_1,8,1,2,,,maybe\n",
        )
        .expect("write");
        std::fs::write(
            dir.path().join("points.csv"),
            "point,se,sn,su\n7,0.1,0.2,x\n",
        )
        .expect("write");
        let text = Adjusted::read(dir.path())
            .expect_err("bad status")
            .to_string();
        assert!(
            text.contains("residuals.csv line 3: status \"maybe\": expected used or excluded"),
            "{text}"
        );
        std::fs::write(&residuals, "photo,point,x_px,y_px,vx_px,vy_px,status\n").expect("write");
        let text = Adjusted::read(dir.path()).expect_err("bad σ").to_string();
        assert!(
            text.contains("points.csv line 2: su \"x\": expected a finite number"),
            "{text}"
        );
    }

    #[test]
    fn a_directory_without_residuals_is_refused_naming_the_file() {
        let dir = tempfile::tempdir().expect("tmp");
        let e = Adjusted::read(dir.path()).expect_err("empty dir");
        let text = e.to_string();
        assert!(text.contains("residuals.csv is missing"), "{text}");
        assert!(text.contains("packmap adjust --project FILE -o"), "{text}");
    }
}
