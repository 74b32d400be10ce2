//! `[project] output_crs`: the adjusted points in a map grid. PROJ (through
//! [`crate::geodesy::crs`]) gives easting and northing and, at each point, the grid convergence γ
//! and the point scale factor k; the local-level (east, north) covariance becomes the grid one by
//! `J C Jᵀ` with `J = k R(γ)`, so σE, σN and ρEN are grid metres. Heights stay WGS 84 ellipsoidal.

use nalgebra::{Matrix3, Vector3};

use crate::bundle::problem::Network;
use crate::geodesy::crs::{CrsError, ProjectedCrs, grid_covariance};
use crate::geodesy::{Geodetic, ecef_to_geodetic};
use crate::report::grid::{GridListing, GridRow, GridValues, SIGMA_NOTE};

/// A transformation less accurate than this [m] is worth a warning: it exceeds a backpack survey's σ.
const ACCURACY_WARNING_M: f64 = 0.05;

/// Why a point has no grid values (it is listed without them, with a warning).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum GridPointError {
    #[error(transparent)]
    Crs(#[from] CrsError),
    #[error("{crs}: a grid value is not a finite number")]
    NotFinite { crs: String },
}

/// The grid values of one point from its position and local-level covariance; `Err` if PROJ fails
/// there or a value is not a finite number (nothing non-finite is written).
fn values(
    crs: &ProjectedCrs,
    g: Geodetic,
    cov_enu: &Matrix3<f64>,
) -> Result<GridValues, GridPointError> {
    let p = crs.project(g)?;
    let cov_en = cov_enu.fixed_view::<2, 2>(0, 0).into_owned();
    let c = grid_covariance(&cov_en, p.convergence_rad, p.scale);
    let (se, sn) = (c[(0, 0)].max(0.0).sqrt(), c[(1, 1)].max(0.0).sqrt());
    let rho = if se > 0.0 && sn > 0.0 {
        (c[(0, 1)] / (se * sn)).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let v = GridValues {
        easting_m: p.easting_m,
        northing_m: p.northing_m,
        h_m: g.h_m,
        sigma_e_m: se,
        sigma_n_m: sn,
        rho_en: rho,
        sigma_h_m: cov_enu[(2, 2)].max(0.0).sqrt(),
        convergence_deg: p.convergence_rad.to_degrees(),
        scale: p.scale,
    };
    if v.numbers().iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(GridPointError::NotFinite {
            crs: crs.code().to_string(),
        })
    }
}

/// The listing of `points` (network index, local-level ENU covariance [m²]) in the CRS `code`, with
/// γ, k and PROJ's transformation at the points' centroid and the warnings a surveyor needs.
pub(crate) fn listing<'a>(
    code: &str,
    net: &Network,
    points: impl Iterator<Item = (usize, &'a Matrix3<f64>)>,
) -> Result<GridListing, CrsError> {
    let crs = ProjectedCrs::new(code)?;
    let mut rows = Vec::new();
    let mut warnings = Vec::new();
    let mut ecef_sum = Vector3::zeros();
    for (j, cov_enu) in points {
        let pt = &net.points[j];
        let ecef = net.frame.to_ecef(&pt.position);
        ecef_sum += ecef;
        let values = values(&crs, ecef_to_geodetic(&ecef), cov_enu)
            .map_err(|e| warnings.push(format!("point {}: {e}", pt.id)))
            .ok();
        rows.push(GridRow {
            point: pt.id.clone(),
            role: pt.role.name().to_string(),
            values,
        });
    }
    let mut listing = GridListing {
        code: crs.code().to_string(),
        name: crs.name().to_string(),
        proj_release: ProjectedCrs::proj_release(),
        transformation: None,
        centroid: None,
        rows,
        warnings,
    };
    if !listing.rows.is_empty() {
        let centroid = ecef_to_geodetic(&(ecef_sum / listing.rows.len() as f64));
        describe_centroid(&crs, centroid, &mut listing);
    }
    Ok(listing)
}

/// γ, k and the transformation at the centroid, with warnings for a centroid outside the CRS's area
/// of use and for a transformation coarser than the survey.
fn describe_centroid(crs: &ProjectedCrs, centroid: Geodetic, listing: &mut GridListing) {
    if let Ok(p) = crs.project(centroid) {
        listing.centroid = Some((p.convergence_rad.to_degrees(), p.scale));
    }
    if !crs.area_contains(centroid) {
        listing.warnings.push(format!(
            "the points' centroid ({:.5}°, {:.5}°) lies outside the area of use of {} ({}): check \
             the code (the UTM zone?)",
            centroid.lat_deg,
            centroid.lon_deg,
            crs.code(),
            crs.name()
        ));
    }
    let Some(op) = crs.operation(centroid) else {
        return;
    };
    let accuracy = op.accuracy_m.map_or("accuracy unknown".to_string(), |a| {
        format!("accuracy {a} m")
    });
    listing.transformation = Some(format!("{} ({accuracy})", op.name));
    if op.ballpark {
        listing.warnings.push(format!(
            "PROJ has only a ballpark transformation from WGS 84 to {} here: datum differences \
             are ignored and the grid coordinates may be off by up to about 100 m; install the \
             PROJ grid files of its datum so that PROJ can use a proper one",
            crs.name()
        ));
    } else if let Some(a) = op.accuracy_m.filter(|a| *a > ACCURACY_WARNING_M) {
        listing.warnings.push(format!(
            "PROJ's transformation from WGS 84 ({}) is accurate to {a} m, more than the points' σ: \
             the grid coordinates carry that error besides their σ (PROJ may use a better one \
             where the datum's grid files are installed)",
            op.name
        ));
    }
}

/// `summary.json`'s `output_crs`.
pub(crate) fn summary(g: &GridListing) -> serde_json::Value {
    let mut s = serde_json::json!({
        "code": g.code,
        "name": g.name,
        "proj": g.proj_release,
        "transformation": g.transformation,
        "heights": "WGS 84 ellipsoidal",
        "sigma": SIGMA_NOTE,
        "warnings": g.warnings,
    });
    if let Some((gamma, k)) = g.centroid {
        s["centroid_convergence_deg"] = serde_json::json!(gamma);
        s["centroid_scale_factor"] = serde_json::json!(k);
    }
    s
}

/// The columns points.csv adds, in order.
pub(crate) const CSV_COLUMNS: &str = "grid_easting_m,grid_northing_m,ellipsoidal_h_m,grid_se_m,\
     grid_sn_m,grid_rho_en,grid_convergence_deg,grid_scale_factor";

/// Those columns of one row (empty where the point was not transformed).
pub(crate) fn csv_cells(row: &GridRow) -> Vec<String> {
    match row.values {
        Some(v) => vec![
            format!("{:.4}", v.easting_m),
            format!("{:.4}", v.northing_m),
            format!("{:.4}", v.h_m),
            format!("{:.4}", v.sigma_e_m),
            format!("{:.4}", v.sigma_n_m),
            format!("{:.4}", v.rho_en),
            format!("{:.6}", v.convergence_deg),
            format!("{:.8}", v.scale),
        ],
        None => vec![String::new(); 8],
    }
}

/// The GeoJSON properties of one row (the geometry stays WGS 84, RFC 7946).
pub(crate) fn geojson_properties(code: &str, row: &GridRow) -> serde_json::Value {
    match row.values {
        Some(v) => serde_json::json!({
            "grid_crs": code,
            "grid_easting_m": v.easting_m,
            "grid_northing_m": v.northing_m,
            "ellipsoidal_h_m": v.h_m,
            "grid_sigma_e_m": v.sigma_e_m,
            "grid_sigma_n_m": v.sigma_n_m,
            "grid_rho_en": v.rho_en,
            "grid_convergence_deg": v.convergence_deg,
            "grid_scale_factor": v.scale,
        }),
        None => serde_json::json!({"grid_crs": code}),
    }
}
