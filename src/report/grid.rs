//! The grid coordinates of `[project] output_crs` as report.txt and report.html list them: the CRS
//! by PROJ's name, the transformation PROJ chose, γ and k at the points' centroid, and per point the
//! easting, northing and ellipsoidal height with their σ. The project computes them; this renders.

use std::fmt::Write as _;

use super::svg::esc;

/// What the σ of the grid columns are, said once for the text, the page and summary.json.
pub(crate) const SIGMA_NOTE: &str = "σE, σN, ρEN in grid metres: the local-level (east, north) \
     covariance rotated by the grid convergence γ and scaled by the point scale factor k at each \
     point; h is the WGS 84 ellipsoidal height, its σ the local-level σU";

/// The grid coordinates of one adjusted point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridValues {
    pub(crate) easting_m: f64,
    pub(crate) northing_m: f64,
    pub(crate) h_m: f64,
    pub(crate) sigma_e_m: f64,
    pub(crate) sigma_n_m: f64,
    /// Correlation of easting and northing (0 where a σ is 0).
    pub(crate) rho_en: f64,
    pub(crate) sigma_h_m: f64,
    pub(crate) convergence_deg: f64,
    pub(crate) scale: f64,
}

impl GridValues {
    /// Every value, to check that all are finite numbers before anything is written.
    pub(crate) fn numbers(&self) -> [f64; 9] {
        [
            self.easting_m,
            self.northing_m,
            self.h_m,
            self.sigma_e_m,
            self.sigma_n_m,
            self.rho_en,
            self.sigma_h_m,
            self.convergence_deg,
            self.scale,
        ]
    }
}

/// One point of the listing; `values` is `None` where PROJ could not transform it (a warning says
/// why).
#[derive(Debug, Clone)]
pub(crate) struct GridRow {
    pub(crate) point: String,
    pub(crate) role: String,
    pub(crate) values: Option<GridValues>,
}

/// The listing of every adjusted point in the output CRS.
#[derive(Debug, Clone)]
pub(crate) struct GridListing {
    pub(crate) code: String,
    /// PROJ's name of the CRS.
    pub(crate) name: String,
    pub(crate) proj_release: String,
    /// The operation from WGS 84 PROJ chose at the centroid, e.g. "Inverse of OSGB36 to WGS 84 (6)
    /// + British National Grid (accuracy 2 m)".
    pub(crate) transformation: Option<String>,
    /// γ [deg] and k at the points' centroid.
    pub(crate) centroid: Option<(f64, f64)>,
    pub(crate) rows: Vec<GridRow>,
    pub(crate) warnings: Vec<String>,
}

/// γ and k in words: "γ = +1.6091° (grid north east of true north), k = 1.00046466 (+464.7 ppm)".
pub(crate) fn convergence_and_scale(gamma_deg: f64, k: f64) -> String {
    let side = if gamma_deg >= 0.0 { "east" } else { "west" };
    format!(
        "grid convergence γ = {gamma_deg:+.4}° (grid north {side} of true north), point scale factor \
         k = {k:.8} ({:+.1} ppm)",
        (k - 1.0) * 1e6
    )
}

/// The heading lines shared by the text and the page.
fn heading_lines(g: &GridListing) -> Vec<String> {
    let mut lines = vec![format!("{}, {} (PROJ {})", g.code, g.name, g.proj_release)];
    if let Some(t) = &g.transformation {
        lines.push(format!("from WGS 84 by {t}"));
    }
    if let Some((gamma, k)) = g.centroid {
        lines.push(format!(
            "at the points' centroid: {}",
            convergence_and_scale(gamma, k)
        ));
    }
    lines.push(SIGMA_NOTE.to_string());
    lines
}

/// The report.txt section.
pub(crate) fn text(g: &GridListing) -> String {
    let mut r = String::from("\nGrid coordinates\n");
    for line in heading_lines(g) {
        let _ = writeln!(r, "  {line}");
    }
    let _ = writeln!(
        r,
        "  point      role          easting [m]    northing [m]      h [m]      σE      σN     ρEN      σh"
    );
    for row in &g.rows {
        let _ = match row.values {
            Some(v) => writeln!(
                r,
                "  {:10} {:8} {:15.4} {:15.4} {:10.4} {:7.4} {:7.4} {:+7.3} {:7.4}",
                row.point,
                row.role,
                v.easting_m,
                v.northing_m,
                v.h_m,
                v.sigma_e_m,
                v.sigma_n_m,
                v.rho_en,
                v.sigma_h_m
            ),
            None => writeln!(r, "  {:10} {:8} (not transformed)", row.point, row.role),
        };
    }
    for w in &g.warnings {
        let _ = writeln!(r, "  WARNING: {w}");
    }
    r
}

/// The report.html section.
pub(crate) fn html(h: &mut String, g: &GridListing) {
    let _ = writeln!(h, "<h2>Grid coordinates ({})</h2>", esc(&g.code));
    for line in heading_lines(g) {
        let _ = writeln!(h, "<p class=\"cap\">{}</p>", esc(&line));
    }
    for w in &g.warnings {
        let _ = writeln!(h, "<p class=\"bad\">{}</p>", esc(w));
    }
    h.push_str(
        "<table><tr><th class=\"l\">point</th><th class=\"l\">role</th><th>easting [m]</th>\
         <th>northing [m]</th><th>h [m]</th><th>σE [m]</th><th>σN [m]</th><th>ρEN</th>\
         <th>σh [m]</th></tr>\n",
    );
    for row in &g.rows {
        let cells = match row.values {
            Some(v) => format!(
                "<td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:+.3}</td><td>{:.4}</td>",
                v.easting_m, v.northing_m, v.h_m, v.sigma_e_m, v.sigma_n_m, v.rho_en, v.sigma_h_m
            ),
            None => "<td colspan=\"7\" class=\"l\">not transformed</td>".to_string(),
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td>{cells}</tr>",
            esc(&row.point),
            esc(&row.role)
        );
    }
    h.push_str("</table>\n");
}
