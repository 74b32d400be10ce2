//! Result files of `packmap adjust` (bundle.md §8): summary.json, points.csv, points.geojson,
//! orientations.csv, residuals.csv (per image measurement, for the picker) and report.txt.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::boresight_result::{self, BoresightResult};
use super::load::Loaded;
use crate::bundle::adjust::{Adjustment, Datum, describe};
use crate::bundle::camera::IO_NAMES;
use crate::bundle::observations::Kind;
use crate::bundle::problem::{Network, Role};
use crate::bundle::rotation;
use crate::bundle::stats::{self, CheckStatistics};
use crate::geodesy::ecef_to_geodetic_rad;

/// Per-point results.
#[derive(Debug, Clone)]
struct PointResult {
    index: usize,
    cov: Matrix3<f64>,
    cov_enu: Matrix3<f64>,
    rays: usize,
    max_angle_deg: f64,
    rms_px: f64,
    check: Option<Vector3<f64>>,
}

fn point_results(net: &Network, adj: &Adjustment, scale: f64) -> Vec<PointResult> {
    let sol = &adj.solution;
    let mut out = Vec::new();
    for (j, q) in sol.point_cofactors() {
        let p = &net.points[j];
        let cov = q * scale;
        let r = net.frame.local_level_to_mapping(&p.position);
        let cov_enu = r.transpose() * cov * r;
        let mut dirs = Vec::new();
        let (mut ss, mut n) = (0.0, 0usize);
        for q in &sol.rows {
            if let Kind::Image(k) = q.kind
                && net.image[k].point == j
            {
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

/// What the adjustment measured, said plainly: direct georeferencing when no control point
/// is observed, with the check points' RMSE predicted by their own σ beside the achieved one.
pub(crate) struct Measured {
    pub(crate) method: &'static str,
    pub(crate) photos: usize,
    pub(crate) control_points: usize,
    pub(crate) check_points: usize,
    /// √mean(σE² + σN²) and √mean(σU²) over the check points.
    pub(crate) predicted_rmse_m: Option<(f64, f64)>,
}

fn measured(net: &Network, points: &[PointResult]) -> Measured {
    let control_points = net
        .points
        .iter()
        .filter(|p| p.active && p.role == Role::Control && p.prior.is_some())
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
    Measured {
        method: if control_points == 0 {
            "direct georeferencing"
        } else {
            "adjustment with control points"
        },
        photos: net.photos.iter().filter(|p| p.active).count(),
        control_points,
        check_points: checks.len(),
        predicted_rmse_m,
    }
}

fn sd(c: &Matrix3<f64>, k: usize) -> f64 {
    c[(k, k)].max(0.0).sqrt()
}

/// The adjustment's results as the files and the report present them, computed once.
struct Results<'a> {
    /// σ̂0² when the covariance is scaled, else 1.
    scale: f64,
    points: Vec<PointResult>,
    check_stats: Option<CheckStatistics>,
    measured: Measured,
    offsets: Vec<OffsetEnu>,
    boresights: &'a [BoresightResult],
    /// The points in `[project] output_crs`, when the project names one.
    grid: Option<crate::report::grid::GridListing>,
}

fn results<'a>(
    loaded: &Loaded,
    net: &Network,
    adj: &Adjustment,
    boresights: &'a [BoresightResult],
) -> Results<'a> {
    let sol = &adj.solution;
    let scale = if loaded.options.scale_covariance {
        sol.sigma0 * sol.sigma0
    } else {
        1.0
    };
    let points = point_results(net, adj, scale);
    let checks: Vec<Vector3<f64>> = points.iter().filter_map(|p| p.check).collect();
    Results {
        scale,
        check_stats: stats::check_statistics(&checks),
        measured: measured(net, &points),
        offsets: gnss_offsets_enu(net, sol, scale),
        points,
        boresights,
        grid: None,
    }
}

/// Write all outputs into `dir`; returns the summary JSON.
pub(crate) fn write(
    dir: &Path,
    loaded: &Loaded,
    net: &Network,
    adj: &Adjustment,
    boresights: &[BoresightResult],
    seconds: f64,
) -> std::io::Result<serde_json::Value> {
    std::fs::create_dir_all(dir)?;
    let mut res = results(loaded, net, adj, boresights);
    // Validated when the project was loaded; PROJ refusing it now is an I/O-time failure.
    res.grid = match &loaded.output_crs {
        Some(code) => {
            let points = res.points.iter().map(|p| (p.index, &p.cov_enu));
            Some(super::grid::listing(code, net, points).map_err(std::io::Error::other)?)
        }
        None => None,
    };
    std::fs::write(dir.join("points.csv"), points_csv(net, &res))?;
    std::fs::write(
        dir.join("residuals.csv"),
        super::residuals_csv::residuals_csv(net, &adj.solution),
    )?;
    // GeoJSON is WGS84: a frame = "local" project has no geodetic position to give it.
    if net.frame.is_geodetic() {
        std::fs::write(
            dir.join("points.geojson"),
            serde_json::to_string_pretty(&points_geojson(net, &res))?,
        )?;
    }
    std::fs::write(
        dir.join("orientations.csv"),
        orientations_csv(net, &adj.solution, res.scale),
    )?;
    let mut summary = summary_json(loaded, net, adj, &res, seconds);
    if let Some(g) = &res.grid {
        summary["output_crs"] = super::grid::summary(g);
    }
    std::fs::write(
        dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    let report_text = report(loaded, net, adj, &res, seconds);
    std::fs::write(dir.join("report.txt"), &report_text)?;
    let inputs = crate::report::ReportInputs {
        name: &loaded.name,
        exposure_times: &loaded.exposure_times,
        scale_covariance: loaded.options.scale_covariance,
        report_text: &report_text,
        warnings: &loaded.warnings,
        grid: res.grid.as_ref(),
    };
    crate::report::write_html(dir, &inputs, net, adj, &summary)?;
    Ok(summary)
}

/// `points.csv` (bundle.md §8), with the grid columns of `[project] output_crs` after them.
fn points_csv(net: &Network, res: &Results) -> String {
    const HEADER: &str =
        "point,role,x,y,z,sx,sy,sz,se,sn,su,rays,max_angle_deg,rms_px,check_dx,check_dy,check_dz";
    let header = match &res.grid {
        Some(_) => format!("{HEADER},{}", super::grid::CSV_COLUMNS),
        None => HEADER.to_string(),
    };
    let grid_rows = res.grid.as_ref().map(|g| &g.rows);
    let rows = res.points.iter().enumerate().map(|(i, p)| {
        let pt = &net.points[p.index];
        let role = match pt.role {
            Role::Tie => "tie",
            Role::Control => "control",
            Role::Check => "check",
        };
        // Every digit (the shortest string that reads back to the same double): a close-range
        // project's σ of 0.04 mm must survive the file.
        let every_digit = |v: f64| format!("{v}");
        let check: [String; 3] = match p.check {
            Some(d) => [every_digit(d.x), every_digit(d.y), every_digit(d.z)],
            None => Default::default(),
        };
        let mut row = vec![
            pt.id.clone(),
            role.to_string(),
            every_digit(pt.position.x),
            every_digit(pt.position.y),
            every_digit(pt.position.z),
            every_digit(sd(&p.cov, 0)),
            every_digit(sd(&p.cov, 1)),
            every_digit(sd(&p.cov, 2)),
            every_digit(sd(&p.cov_enu, 0)),
            every_digit(sd(&p.cov_enu, 1)),
            every_digit(sd(&p.cov_enu, 2)),
            p.rays.to_string(),
            format!("{}", p.max_angle_deg),
            format!("{}", p.rms_px),
        ];
        row.extend(check);
        if let Some(g) = grid_rows.and_then(|rows| rows.get(i)) {
            row.extend(super::grid::csv_cells(g));
        }
        row
    });
    super::csv::to_text(&header, rows)
}

/// `points.geojson` (RFC 7946: WGS84 lon, lat, h), with the grid coordinates of `[project]
/// output_crs` as properties.
fn points_geojson(net: &Network, res: &Results) -> serde_json::Value {
    let features: Vec<serde_json::Value> = res
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let pt = &net.points[p.index];
            let (lat, lon, h) = ecef_to_geodetic_rad(&net.frame.to_ecef(&pt.position));
            let mut properties = serde_json::json!({"point": pt.id, "role": pt.role.name(), "sigma_e_m": sd(&p.cov_enu, 0), "sigma_n_m": sd(&p.cov_enu, 1), "sigma_u_m": sd(&p.cov_enu, 2), "rays": p.rays});
            if let Some(g) = &res.grid
                && let Some(row) = g.rows.get(i)
                && let Some(map) = properties.as_object_mut()
                && let serde_json::Value::Object(extra) = super::grid::geojson_properties(&g.code, row)
            {
                map.extend(extra);
            }
            serde_json::json!({
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [lon.to_degrees(), lat.to_degrees(), h]},
                "properties": properties,
            })
        })
        .collect();
    serde_json::json!({"type": "FeatureCollection", "features": features})
}

/// `orientations.csv`: the adjusted exterior orientations.
fn orientations_csv(net: &Network, sol: &crate::bundle::adjust::Solution, scale: f64) -> String {
    const HEADER: &str = "photo,camera,x,y,z,sx,sy,sz,pc_x,pc_y,pc_z,omega_deg,phi_deg,kappa_deg,roll_deg,pitch_deg,azimuth_deg";
    let rows = net.photos.iter().enumerate().filter_map(|(i, ph)| {
        let c = sol.layout.photo_position[i]?;
        let cam = &net.cameras[ph.camera];
        let pc = ph.perspective_centre(&cam.lever_arm);
        let (o, f, k) = rotation::to_opk(&ph.rotation);
        let r_ll_m = net.frame.local_level_to_mapping(&ph.position);
        let rpy = rotation::to_roll_pitch_yaw(&(cam.boresight.transpose() * ph.rotation * r_ll_m));
        let s = |k: usize| (sol.cofactors.q22[(c + k, c + k)] * scale).max(0.0).sqrt();
        // Every digit, as points.csv.
        let every_digit = |v: f64| format!("{v}");
        Some(vec![
            ph.id.clone(),
            cam.id.clone(),
            every_digit(ph.position.x),
            every_digit(ph.position.y),
            every_digit(ph.position.z),
            every_digit(s(0)),
            every_digit(s(1)),
            every_digit(s(2)),
            every_digit(pc.x),
            every_digit(pc.y),
            every_digit(pc.z),
            every_digit(o.to_degrees()),
            every_digit(f.to_degrees()),
            every_digit(k.to_degrees()),
            every_digit(rpy.x.to_degrees()),
            every_digit(rpy.y.to_degrees()),
            every_digit((-rpy.z).to_degrees().rem_euclid(360.0)),
        ])
    });
    super::csv::to_text(HEADER, rows)
}

/// `summary.json` (cli.md, bundle.md §8).
fn summary_json(
    loaded: &Loaded,
    net: &Network,
    adj: &Adjustment,
    res: &Results,
    seconds: f64,
) -> serde_json::Value {
    let sol = &adj.solution;
    let dropped: Vec<_> = loaded
        .removals
        .iter()
        .chain(&adj.removals)
        .filter(|r| r.loses_work())
        .collect();
    let dropped_points = dropped
        .iter()
        .filter(|r| r.what.starts_with("point"))
        .count();
    let dropped_photos = dropped.len() - dropped_points;
    let dropped_list: Vec<_> = dropped
        .iter()
        .map(|r| serde_json::json!({"what": r.what, "reason": r.reason}))
        .collect();
    let datum = match loaded.options.datum {
        Datum::Auto => "auto".to_string(),
        Datum::Inner(rows) => {
            format!("inner ({rows:?}, {} constraints)", sol.defect).to_lowercase()
        }
    };
    let mut summary = serde_json::json!({
        "project": loaded.name,
        "sigma0": sol.sigma0,
        "redundancy": sol.redundancy,
        "iterations": sol.iterations.len(),
        "photos": net.photos.iter().filter(|p| p.active).count(),
        "points": sol.layout.point_unknowns().count(),
        "termination": sol.termination,
        "chi2_test": sol.global_test,
        "rejected_observations": adj.rejections,
        "dropped_points": dropped_points,
        "dropped_photos": dropped_photos,
        "dropped": dropped_list,
        "datum": datum,
        "linear_solver": sol.linear_solver.as_str(),
        "frame": loaded.frame_name,
        "seconds": seconds,
    });
    let offsets: Vec<_> = res
        .offsets
        .iter()
        .map(|o| {
            let (v, s) = (o.enu_m, o.sigma_enu_m);
            serde_json::json!({"session": o.session, "enu_m": [v.x, v.y, v.z], "sigma_enu_m": [s.x, s.y, s.z]})
        })
        .collect();
    if !offsets.is_empty() {
        summary["gnss_offsets"] = serde_json::json!(offsets);
    }
    if !res.boresights.is_empty() {
        summary["boresights"] = serde_json::json!(res.boresights);
    }
    let m = &res.measured;
    summary["method"] = serde_json::json!(m.method);
    summary["control_points"] = serde_json::json!(m.control_points);
    if let Some((h, v)) = m.predicted_rmse_m {
        summary["predicted_horizontal_rmse_m"] = serde_json::json!(h);
        summary["predicted_vertical_rmse_m"] = serde_json::json!(v);
    }
    if let Some(cs) = &res.check_stats {
        summary["check_points"] = serde_json::json!(cs.horizontal.n);
        summary["horizontal_rmse_m"] = serde_json::json!(cs.horizontal.rmse);
        summary["vertical_rmse_m"] = serde_json::json!(cs.vertical.rmse);
        summary["check_statistics"] = serde_json::to_value(cs).unwrap_or_default();
    } else {
        summary["check_points"] = serde_json::json!(0);
    }
    summary
}

/// A session's GNSS offset in the local level at the mean antenna position.
struct OffsetEnu {
    session: String,
    enu_m: Vector3<f64>,
    sigma_enu_m: Vector3<f64>,
}

fn gnss_offsets_enu(
    net: &Network,
    sol: &crate::bundle::adjust::Solution,
    scale: f64,
) -> Vec<OffsetEnu> {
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

fn report(loaded: &Loaded, net: &Network, adj: &Adjustment, res: &Results, seconds: f64) -> String {
    let sol = &adj.solution;
    let mut r = String::new();
    let _ = writeln!(r, "packmap adjust — {}\n", loaded.name);
    report_measured(&mut r, res);
    report_inputs(&mut r, loaded, adj);
    report_statistics(&mut r, net, sol, seconds);
    report_cameras(&mut r, net, sol, res);
    report_attitude_means(&mut r, net, sol);
    report_points(&mut r, net, &res.points);
    super::photo_table::report_photos(&mut r, net, sol, res.scale);
    if let Some(g) = &res.grid {
        r.push_str(&crate::report::grid::text(g));
    }
    terrestrial_table(&mut r, net, sol);
    report_quality(&mut r, loaded, net, adj, res.check_stats.as_ref());
    r
}

/// What was measured, first: the method, the counts and the predicted beside the achieved RMSE.
fn report_measured(r: &mut String, res: &Results) {
    let m = &res.measured;
    let _ = writeln!(
        r,
        "Measured: {}, {} images, {} control points, {} check points",
        m.method, m.photos, m.control_points, m.check_points
    );
    if let (Some((ph, pv)), Some(cs)) = (m.predicted_rmse_m, res.check_stats.as_ref()) {
        let _ = writeln!(
            r,
            "  check-point RMSE horizontal {:.3} m (predicted by σ {ph:.3} m), vertical {:.3} m (predicted {pv:.3} m)\n",
            cs.horizontal.rmse, cs.vertical.rmse
        );
    } else {
        let _ = writeln!(r);
    }
}

/// Inputs, frame and datum, the cleaning cascade and the source of each approximation.
fn report_inputs(r: &mut String, loaded: &Loaded, adj: &Adjustment) {
    let sol = &adj.solution;
    let _ = writeln!(r, "Inputs");
    for (f, h) in &loaded.inputs {
        let _ = writeln!(r, "  {f}  {h}");
    }
    let _ = writeln!(
        r,
        "\nFrame {}; datum {}; {} observation components, {} unknowns, {} datum constraints",
        loaded.frame_name,
        loaded.options.datum.describe(),
        sol.observations,
        sol.unknowns,
        sol.defect
    );
    if let Some(ic) = &sol.inner {
        let _ = writeln!(
            r,
            "Datum strength (eigenvalues of the normalised GᵀNG): {}",
            ic.strength
                .iter()
                .map(|v| format!("{v:.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    let _ = writeln!(r, "\nCleaning cascade and initialisation failures");
    if loaded.removals.is_empty() && adj.removals.is_empty() {
        let _ = writeln!(r, "  none");
    }
    for rm in loaded.removals.iter().chain(&adj.removals) {
        let _ = writeln!(r, "  {} dropped: {}", rm.what, rm.reason);
    }
    let _ = writeln!(r, "\nApproximations");
    for s in &loaded.sources {
        let _ = writeln!(r, "  {}: {}", s.what, s.source);
    }
}

/// Iterations, termination, σ̂0, the global test and the redundancy per group.
fn report_statistics(
    r: &mut String,
    net: &Network,
    sol: &crate::bundle::adjust::Solution,
    seconds: f64,
) {
    let _ = writeln!(
        r,
        "\nIterations (final adjustment)\n  it        vᵀPv      σ̂0        step          μ  accepted"
    );
    for (k, it) in sol.iterations.iter().enumerate() {
        let s0 = if sol.redundancy > 0 {
            (it.vtpv / sol.redundancy as f64).sqrt()
        } else {
            f64::NAN
        };
        let _ = writeln!(
            r,
            "  {:2} {:11.4} {:8.4} {:11.3e} {:10.2e}  {}",
            k + 1,
            it.vtpv,
            s0,
            it.step,
            it.mu,
            it.accepted
        );
    }
    let g = &sol.global_test;
    let _ = writeln!(
        r,
        "\nTermination: {} after {} iterations, {:.3} s",
        sol.termination.describe(),
        sol.iterations.len(),
        seconds
    );
    let _ = writeln!(
        r,
        "σ̂0 = {:.4}, redundancy r = {}",
        sol.sigma0, sol.redundancy
    );
    let _ = writeln!(
        r,
        "Global test vᵀPv = {:.3} {} [{:.3}, {:.3}]: {}",
        g.statistic,
        if g.passed { "in" } else { "outside" },
        g.lower,
        g.upper,
        if g.passed {
            "passes"
        } else if g.statistic < g.lower {
            "fails low: the residuals are smaller than the σ expect (the σ may be too large)"
        } else {
            "fails high: the residuals are larger than the σ expect (a blunder, or σ too small)"
        }
    );
    // Per group, vᵀPv/Σr_i estimates that group's variance factor: a value far from 1 says which
    // a-priori σ is off (a simple variance-component check; Förstner's estimator is this to first order).
    let mut groups: std::collections::BTreeMap<String, (f64, usize, f64)> = Default::default();
    for q in &sol.rows {
        let e = groups.entry(group_name(net, q.kind)).or_default();
        e.0 += (0..q.m).map(|a| q.redundancy[a]).sum::<f64>();
        e.1 += q.m;
        e.2 += q.vtpv;
    }
    let _ = writeln!(r, "Redundancy per group:");
    for (g, (rs, n, vpv)) in &groups {
        let factor = if *rs > 0.5 {
            format!(", σ̂0 of the group {:.3}", (vpv / rs).sqrt())
        } else {
            String::new()
        };
        let _ = writeln!(
            r,
            "  {g:10} {n:6} components, Σr_i = {rs:.2}, vᵀPv = {vpv:.2}{factor}"
        );
    }
}

/// The redundancy group of an observation (bundle.md §7.1): image points by their source when
/// measurements.csv names one (`image (colmap)` for imported tie points), so that each source's σ̂0 can
/// be judged on its own.
fn group_name(net: &Network, kind: Kind) -> String {
    match kind {
        Kind::Image(k) => match &net.image[k].source {
            Some(s) => format!("image ({s})"),
            None => "image".to_string(),
        },
        other => other.group().to_string(),
    }
}

/// Per camera IO, lever arm and boresight; then each session's GNSS offset.
fn report_cameras(
    r: &mut String,
    net: &Network,
    sol: &crate::bundle::adjust::Solution,
    res: &Results,
) {
    let scale = res.scale;
    for (c, cam) in net.cameras.iter().enumerate() {
        let _ = writeln!(r, "\nCamera {}", cam.id);
        for n in 0..10 {
            let s = sol.layout.interior[c][n].map(|k| (sol.cofactors.q22[(k, k)] * scale).sqrt());
            let _ = writeln!(
                r,
                "  {:3} = {:14.6e}{}",
                IO_NAMES[n],
                cam.interior.values[n],
                s.map_or(" (fixed)".to_string(), |s| format!(" ± {s:.3e}"))
            );
        }
        let la = sol.layout.lever_arm[c].map(|k| {
            Vector3::new(
                sol.cofactors.q22[(k, k)],
                sol.cofactors.q22[(k + 1, k + 1)],
                sol.cofactors.q22[(k + 2, k + 2)],
            )
            .map(|v| (v * scale).sqrt())
        });
        let _ = writeln!(
            r,
            "  lever arm [m] {:.4} {:.4} {:.4}{}",
            cam.lever_arm.x,
            cam.lever_arm.y,
            cam.lever_arm.z,
            la.map_or(" (fixed)".into(), |s| format!(
                " ± {:.4} {:.4} {:.4}",
                s.x, s.y, s.z
            ))
        );
        let (o, f, k) = rotation::to_opk(&cam.boresight);
        let _ = writeln!(
            r,
            "  boresight ω φ κ [deg] {:.4} {:.4} {:.4}{}",
            o.to_degrees(),
            f.to_degrees(),
            k.to_degrees(),
            if cam.estimate_boresight {
                " (estimated)"
            } else {
                " (fixed)"
            }
        );
        for b in res.boresights.iter().filter(|b| b.camera == cam.id) {
            for line in boresight_result::report_lines(b).0 {
                let _ = writeln!(r, "{line}");
            }
        }
    }
    for o in &res.offsets {
        let (v, s) = (o.enu_m, o.sigma_enu_m);
        let _ = writeln!(
            r,
            "\nGNSS offset of the {} (E N U) [m] {:+.4} {:+.4} {:+.4} ± {:.4} {:.4} {:.4}",
            o.session, v.x, v.y, v.z, s.x, s.y, s.z
        );
    }
}

/// The advice of a significant attitude-residual mean about `angle` (0 roll, 1 pitch, 2 yaw): loosen
/// the boresight about that body axis only (roll is about y, pitch about x, yaw about z). Loosening the
/// tilts as well lets the network swing about the line of stations.
fn boresight_advice(net: &Network, angle: usize) -> String {
    let axis = [1, 0, 2][angle];
    let Some(cam) = net.cameras.first() else {
        return String::new();
    };
    let mut sigma = cam
        .boresight_prior
        .as_ref()
        .map_or([0.5, 0.5, 1.0], |(_, s)| {
            [s.x, s.y, s.z].map(f64::to_degrees)
        });
    sigma[axis] = 20.0;
    format!(
        "  WARNING: possible boresight change (|z| > 3): the compass–camera rotation differs from \
         the calibration. Re-estimate it about body {} only, in project.toml: [cameras.{}] \
         boresight = {{ estimate = true, sigma_deg = [{:.1}, {:.1}, {:.1}] }}; or calibrate it again",
        ["x", "y", "z"][axis],
        cam.id,
        sigma[0],
        sigma[1],
        sigma[2]
    )
}

fn report_attitude_means(r: &mut String, net: &Network, sol: &crate::bundle::adjust::Solution) {
    // Attitude residual means (§3.3): a mean beyond 3 standard errors suggests a boresight change.
    let att: Vec<_> = sol
        .rows
        .iter()
        .filter(|q| matches!(q.kind, Kind::Attitude(_)))
        .collect();
    if !att.is_empty() {
        let _ = writeln!(r, "\nAttitude residual means");
        for (a, name) in ["roll", "pitch", "yaw"].iter().enumerate() {
            let vals: Vec<(f64, f64)> = att
                .iter()
                .filter_map(|q| {
                    (0..q.m)
                        .find(|&k| q.components[k] == a)
                        .map(|k| (q.v[k], q.sigma[k]))
                })
                .collect();
            if vals.is_empty() {
                continue;
            }
            let mean = vals.iter().map(|v| v.0).sum::<f64>() / vals.len() as f64;
            let se = (vals.iter().map(|v| v.1 * v.1).sum::<f64>()).sqrt() / vals.len() as f64;
            // z = mean / its standard error is N(0, 1) when the compass–camera rotation is the
            // calibrated one; |z| > 3 (α ≈ 0.3 %) is the test of bundle.md §3.3.
            let z = mean / se;
            let warn = if z.abs() > 3.0 {
                boresight_advice(net, a)
            } else {
                String::new()
            };
            let _ = writeln!(
                r,
                "  {name:5} {:+.3}° ± {:.3}° (n = {}, z = {z:+.1}){warn}",
                mean.to_degrees(),
                se.to_degrees(),
                vals.len()
            );
        }
    }
}

fn report_points(r: &mut String, net: &Network, points: &[PointResult]) {
    // m or mm, with the digits the smallest σ needs.
    let f = crate::report::precision::LengthFormat::for_sigmas(
        points
            .iter()
            .flat_map(|p| (0..3).map(|k| sd(&p.cov_enu, k)).collect::<Vec<_>>()),
    );
    let _ = writeln!(
        r,
        "\nPoints [{}]\n  point        role     {:>14} {:>14} {:>14} {:>9} {:>9} {:>9}  rays  angle  rms_px",
        f.unit(),
        "x",
        "y",
        "z",
        "se",
        "sn",
        "su"
    );
    for p in points {
        let pt = &net.points[p.index];
        let _ = writeln!(
            r,
            "  {:10} {:8} {} {} {} {} {} {} {:5} {:6.1} {:7.3}",
            pt.id,
            pt.role.name(),
            f.cell(pt.position.x, 14),
            f.cell(pt.position.y, 14),
            f.cell(pt.position.z, 14),
            f.cell(sd(&p.cov_enu, 0), 9),
            f.cell(sd(&p.cov_enu, 1), 9),
            f.cell(sd(&p.cov_enu, 2), 9),
            p.rays,
            p.max_angle_deg,
            p.rms_px
        );
    }
}

/// Data snooping, uncontrolled observations, check points and warnings.
fn report_quality(
    r: &mut String,
    loaded: &Loaded,
    net: &Network,
    adj: &Adjustment,
    checks: Option<&CheckStatistics>,
) {
    let sol = &adj.solution;
    let _ = writeln!(
        r,
        "\nData snooping (|w| > critical at α0 = {})",
        loaded.options.alpha0
    );
    if adj.rejections.is_empty() {
        let _ = writeln!(r, "  no rejection");
    }
    for rj in &adj.rejections {
        let _ = writeln!(
            r,
            "  rejected {} component {}: w = {:.2}, v = {:.4}, MDB = {:.4}, r_i = {:.3}",
            rj.observation, rj.component, rj.w, rj.v, rj.mdb, rj.redundancy
        );
    }
    let uncontrolled: Vec<String> = sol
        .rows
        .iter()
        .filter(|q| (0..q.m).any(|a| q.redundancy[a] < 0.1))
        .map(|q| describe(net, q.kind))
        .collect();
    if !uncontrolled.is_empty() {
        let _ = writeln!(
            r,
            "Uncontrolled observations (r_i < 0.1): {}",
            uncontrolled.join("; ")
        );
    }
    if let Some(c) = checks {
        let f = |s: &stats::Sample| {
            format!(
                "mean {:+.4} σ {} RMSE {:.4} max {:.4}",
                s.mean,
                s.sigma.map_or("–".into(), |v| format!("{v:.4}")),
                s.rmse,
                s.max_abs
            )
        };
        let _ = writeln!(
            r,
            "\nCheck points ({})\n  horizontal {}\n  vertical   {}\n  east       {}\n  north      {}\n  3-D RMSE {:.4} m",
            c.horizontal.n,
            f(&c.horizontal),
            f(&c.vertical),
            f(&c.east),
            f(&c.north),
            c.three_d_rmse
        );
    }
    if !loaded.warnings.is_empty() || !adj.warnings.is_empty() {
        let _ = writeln!(r, "\nWarnings");
        for w in loaded.warnings.iter().chain(&adj.warnings) {
            let _ = writeln!(r, "  {w}");
        }
    }
}

/// The terrestrial observations (§3.6) with residuals, w and redundancy numbers: metres, or degrees
/// with residuals in arc seconds.
fn terrestrial_table(r: &mut String, net: &Network, sol: &crate::bundle::adjust::Solution) {
    let rows: Vec<_> = sol
        .rows
        .iter()
        .filter_map(|q| match q.kind {
            Kind::Terrestrial(k) => Some((&net.terrestrial[k], q)),
            _ => None,
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        r,
        "\nTerrestrial observations\n  origin                 kind              observed      residual     sigma      w    r_i"
    );
    for (t, q) in rows {
        let (value, v, s, unit) = if t.kind.is_angle() {
            (
                t.value.to_degrees(),
                q.v[0].to_degrees() * 3600.0,
                q.sigma[0].to_degrees() * 3600.0,
                "″",
            )
        } else {
            (t.value, q.v[0], q.sigma[0], "m")
        };
        let _ = writeln!(
            r,
            "  {:22} {:16} {:12.5} {:+11.4}{unit} {:9.4}{unit} {:+6.2} {:6.3}",
            t.origin,
            super::terrestrial::kind_name(t.kind),
            value,
            v,
            s,
            q.w[0],
            q.redundancy[0]
        );
    }
}
