//! The adjustment's results as report.txt, report.html and the result files present them, computed
//! once from the engine's values: per point its covariance (mapping frame and local level), rays,
//! largest intersection angle, image RMS and check-point difference; what was measured; the
//! sessions' GNSS offsets in the local level; the estimated boresights.

use nalgebra::{Matrix3, Vector3};

use crate::bundle::adjust::{Adjustment, Datum, Solution};
use crate::bundle::boresight::BoresightResult;
use crate::bundle::observations::Kind;
use crate::bundle::problem::{Network, Role};
use crate::bundle::stats::{self, CheckStatistics};

/// Per-point results.
#[derive(Debug, Clone)]
pub(crate) struct PointResult {
    pub(crate) index: usize,
    pub(crate) cov: Matrix3<f64>,
    pub(crate) cov_enu: Matrix3<f64>,
    pub(crate) rays: usize,
    pub(crate) max_angle_deg: f64,
    pub(crate) rms_px: f64,
    pub(crate) check: Option<Vector3<f64>>,
}

pub(crate) fn point_results(net: &Network, adj: &Adjustment, scale: f64) -> Vec<PointResult> {
    let sol = &adj.solution;
    // Each point's image rows, in the rows' order, found in one pass (a scan of every row per point
    // was quadratic: 26,000 points × 97,000 rows took seconds).
    let mut rows_of: Vec<Vec<usize>> = vec![Vec::new(); net.points.len()];
    for (i, q) in sol.rows.iter().enumerate() {
        if let Kind::Image(k) = q.kind
            && let Some(list) = rows_of.get_mut(net.image[k].point)
        {
            list.push(i);
        }
    }
    let mut out = Vec::new();
    for (j, q) in sol.point_cofactors() {
        let p = &net.points[j];
        let cov = q * scale;
        let r = net.frame.local_level_to_mapping(&p.position);
        let cov_enu = r.transpose() * cov * r;
        let mut dirs = Vec::new();
        let (mut ss, mut n) = (0.0, 0usize);
        for &i in &rows_of[j] {
            let q = &sol.rows[i];
            if let Kind::Image(k) = q.kind {
                ss += q.v.x * q.v.x + q.v.y * q.v.y;
                n += 1;
                let ph = &net.photos[net.image[k].photo];
                let c = ph.perspective_centre(&net.cameras[ph.camera].lever_arm);
                dirs.push((p.position - c).normalize());
            }
        }
        let mut max_angle = 0.0f64;
        for (a, d1) in dirs.iter().enumerate() {
            for d2 in &dirs[a + 1..] {
                max_angle = max_angle.max(d1.dot(d2).clamp(-1.0, 1.0).acos().to_degrees());
            }
        }
        let check = p
            .known
            .filter(|_| p.role == Role::Check)
            .map(|k| r.transpose() * (p.position - k));
        out.push(PointResult {
            index: j,
            cov,
            cov_enu,
            rays: n,
            max_angle_deg: max_angle,
            rms_px: if n > 0 {
                (ss / (2 * n) as f64).sqrt()
            } else {
                0.0
            },
            check,
        });
    }
    out
}

/// What the adjustment measured, said plainly: with control points, direct georeferencing (the
/// backpack's GNSS and attitude without control) or a free network, with the check points' RMSE
/// predicted by their own σ beside the achieved one.
pub(crate) struct Measured {
    pub(crate) method: &'static str,
    /// What defines the datum, in words (summary.json `datum`).
    pub(crate) datum: String,
    /// "control", "direct georeferencing" or "free network" (summary.json `network`).
    pub(crate) network: &'static str,
    pub(crate) photos: usize,
    pub(crate) control_points: usize,
    /// Active photos with an active GNSS component.
    pub(crate) gnss_exposures: usize,
    pub(crate) check_points: usize,
    /// √mean(σE² + σN²) and √mean(σU²) over the check points.
    pub(crate) predicted_rmse_m: Option<(f64, f64)>,
}

/// The kind of network and the words for its datum. A datum other than `Auto` is named by the
/// engine's own description (`Datum::describe`), so that kinds added to the engine need nothing
/// here; `Auto` takes its datum from the observations, which are named: the control points, the
/// GNSS exposures or both. "direct georeferencing" only when the GNSS exposures define the datum
/// without control (a free network is not called so).
pub(crate) fn datum_and_network(
    datum: Datum,
    control_points: usize,
    gnss_exposures: usize,
) -> (String, &'static str) {
    let network = if control_points > 0 {
        "control"
    } else if datum == Datum::Auto && gnss_exposures > 0 {
        "direct georeferencing"
    } else {
        "free network"
    };
    let words = if datum != Datum::Auto {
        datum.describe().to_string()
    } else {
        match (control_points > 0, gnss_exposures > 0) {
            (true, true) => "control points and gnss exposures".to_string(),
            (true, false) => "control points".to_string(),
            (false, true) => "gnss exposures".to_string(),
            (false, false) => datum.describe().to_string(),
        }
    };
    (words, network)
}

fn measured(net: &Network, points: &[PointResult], datum: Datum) -> Measured {
    let control_points = net
        .points
        .iter()
        .filter(|p| p.active && p.role == Role::Control && (p.prior.is_some() || p.fixed))
        .count();
    let gnss_exposures = net
        .photos
        .iter()
        .filter(|p| p.active && p.gps.as_ref().is_some_and(|g| g.active.iter().any(|&a| a)))
        .count();
    let checks: Vec<&PointResult> = points.iter().filter(|p| p.check.is_some()).collect();
    let n = checks.len() as f64;
    let predicted_rmse_m = (!checks.is_empty()).then(|| {
        let h: f64 = checks
            .iter()
            .map(|p| p.cov_enu[(0, 0)] + p.cov_enu[(1, 1)])
            .sum();
        let v: f64 = checks.iter().map(|p| p.cov_enu[(2, 2)]).sum();
        ((h / n).max(0.0).sqrt(), (v / n).max(0.0).sqrt())
    });
    let (datum, network) = datum_and_network(datum, control_points, gnss_exposures);
    Measured {
        method: match network {
            "control" => "adjustment with control points",
            "direct georeferencing" => "direct georeferencing",
            _ => "free network",
        },
        datum,
        network,
        photos: net.photos.iter().filter(|p| p.active).count(),
        control_points,
        gnss_exposures,
        check_points: checks.len(),
        predicted_rmse_m,
    }
}

pub(crate) fn sd(c: &Matrix3<f64>, k: usize) -> f64 {
    c[(k, k)].max(0.0).sqrt()
}

/// The adjustment's results as the files and the report present them, computed once.
pub(crate) struct Results<'a> {
    /// σ̂0² when the covariance is scaled, else 1.
    pub(crate) scale: f64,
    pub(crate) points: Vec<PointResult>,
    pub(crate) check_stats: Option<CheckStatistics>,
    pub(crate) measured: Measured,
    pub(crate) offsets: Vec<OffsetEnu>,
    pub(crate) boresights: &'a [BoresightResult],
    /// The points in `[project] output_crs`, when the project names one.
    pub(crate) grid: Option<super::grid::GridListing>,
}

impl<'a> Results<'a> {
    /// The results of `adj` on `net` under `datum`, with the covariance scaled by σ̂0² when
    /// `scale_covariance`.
    pub(crate) fn new(
        net: &Network,
        adj: &Adjustment,
        datum: Datum,
        scale_covariance: bool,
        boresights: &'a [BoresightResult],
    ) -> Results<'a> {
        let sol = &adj.solution;
        let scale = if scale_covariance {
            sol.sigma0 * sol.sigma0
        } else {
            1.0
        };
        let points = point_results(net, adj, scale);
        let checks: Vec<Vector3<f64>> = points.iter().filter_map(|p| p.check).collect();
        Results {
            scale,
            check_stats: stats::check_statistics(&checks),
            measured: measured(net, &points, datum),
            offsets: gnss_offsets_enu(net, sol, scale),
            points,
            boresights,
            grid: None,
        }
    }
}

/// A session's GNSS offset in the local level at the mean antenna position.
pub(crate) struct OffsetEnu {
    pub(crate) session: String,
    pub(crate) enu_m: Vector3<f64>,
    pub(crate) sigma_enu_m: Vector3<f64>,
}

fn gnss_offsets_enu(net: &Network, sol: &Solution, scale: f64) -> Vec<OffsetEnu> {
    let active: Vec<_> = net.photos.iter().filter(|p| p.active).collect();
    if active.is_empty() {
        return Vec::new();
    }
    let mean = active.iter().map(|p| p.position).sum::<Vector3<f64>>() / active.len() as f64;
    let to_enu = net.frame.local_level_to_mapping(&mean).transpose();
    net.gnss_offsets
        .iter()
        .zip(&sol.layout.gnss_offset)
        .filter_map(|(o, col)| {
            let k = (*col)?;
            let q = Matrix3::from_fn(|a, b| sol.cofactors.q22[(k + a, k + b)]);
            let c = to_enu * q * to_enu.transpose() * scale;
            let sigma = Vector3::new(c[(0, 0)], c[(1, 1)], c[(2, 2)]).map(f64::sqrt);
            Some(OffsetEnu {
                session: o.id.clone(),
                enu_m: to_enu * o.value,
                sigma_enu_m: sigma,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bundle::datum::InnerRows;

    #[test]
    fn the_network_is_named_by_what_defines_its_datum() {
        let auto = Datum::Auto;
        assert_eq!(
            datum_and_network(auto, 6, 60),
            ("control points and gnss exposures".to_string(), "control")
        );
        assert_eq!(
            datum_and_network(auto, 4, 0),
            ("control points".to_string(), "control")
        );
        assert_eq!(
            datum_and_network(auto, 0, 60),
            ("gnss exposures".to_string(), "direct georeferencing")
        );
        // Inner constraints: the engine's own words, and never direct georeferencing, even with
        // GNSS exposures in the network.
        let inner = Datum::Inner(InnerRows::Points);
        assert_eq!(
            datum_and_network(inner, 0, 60),
            (
                "inner constraints on the points".to_string(),
                "free network"
            )
        );
        assert_eq!(datum_and_network(inner, 0, 0).0, inner.describe());
        assert_eq!(
            datum_and_network(auto, 0, 0),
            ("from the observations".to_string(), "free network")
        );
    }
}
