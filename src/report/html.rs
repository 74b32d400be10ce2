//! The page itself: statistics tables and the four plots of [`super::ReportData`].

use std::fmt::Write as _;

use super::svg::{PLOT_W, Plot, esc, exaggeration_for, extent, role_marker};
use super::{PhotoResult, ReportData};

const CSS: &str = "body{font-family:sans-serif;margin:1.5em;max-width:72em;color:#222}\
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;font-size:.9em}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}\
th{background:#f4f4f4}td.l,th.l{text-align:left}.small{display:inline-block;margin:4px;vertical-align:top}\
.cap{font-size:.85em;color:#555}.bad{color:#b00;font-weight:bold}.good{color:#070}.caution{color:#a60;font-weight:bold}.lead{font-size:1.1em}";

/// The page's closing tags; [`super::append_section`] inserts before them.
pub(crate) const END: &str = "</body></html>\n";

/// √χ²₂(0.95): the 95 % confidence ellipse in two dimensions.
const K95: f64 = 2.447_746_830_680_816;
fn num(v: &serde_json::Value, digits: usize) -> String {
    v.as_f64()
        .map_or_else(|| esc(&v.to_string()), |x| format!("{x:.digits$}"))
}

/// Semi-axes and orientation of the ellipse of a 2×2 covariance.
fn ellipse(c: &nalgebra::Matrix2<f64>) -> (f64, f64, f64) {
    let (a, b, d) = (c[(0, 0)], c[(0, 1)], c[(1, 1)]);
    let mean = (a + d) / 2.0;
    let rad = (((a - d) / 2.0).powi(2) + b * b).sqrt();
    let angle = 0.5 * (2.0 * b).atan2(a - d);
    (
        (mean + rad).max(0.0).sqrt(),
        (mean - rad).max(0.0).sqrt(),
        angle,
    )
}

/// Plan view: points with 95 % error ellipses (exaggerated) and the perspective centres.
fn plan_view(d: &ReportData) -> (String, f64) {
    let xs = d
        .points
        .iter()
        .map(|p| p.enu.x)
        .chain(d.photos.iter().map(|p| p.enu.x));
    let ys = d
        .points
        .iter()
        .map(|p| p.enu.y)
        .chain(d.photos.iter().map(|p| p.enu.y));
    let (x, y) = (extent(xs), extent(ys));
    // As tall as the network's shape asks for at the page's width, within 320–900 px: a walk
    // along a facade is long and narrow, and a fixed height left most of the plot empty.
    let (dx, dy) = ((x.1 - x.0).max(1.0), (y.1 - y.0).max(1.0));
    let height = ((PLOT_W - 78.0) * dy / dx + 56.0).clamp(320.0, 900.0);
    let mut p = Plot::new(PLOT_W, height, x, y, true);
    // The ellipses are millimetres on a plot of tens of metres: scale the largest to ~25 px.
    let largest = d
        .points
        .iter()
        .map(|q| ellipse(&q.cov_en).0 * K95)
        .fold(0.0f64, f64::max);
    let exaggeration = exaggeration_for(largest, p.scale_x());
    let px_per_m = p.scale_x() * exaggeration;
    for q in &d.points {
        let (a, b, angle) = ellipse(&q.cov_en);
        p.ellipse_px(
            q.enu.x,
            q.enu.y,
            a * K95 * px_per_m,
            b * K95 * px_per_m,
            angle,
            "fill:none;stroke:#ff7f0e;stroke-width:1.5",
        );
    }
    let track: Vec<(f64, f64)> = d.photos.iter().map(|ph| (ph.enu.x, ph.enu.y)).collect();
    p.polyline(&track, "stroke:#999;stroke-dasharray:4 3");
    for ph in &d.photos {
        p.circle(ph.enu.x, ph.enu.y, 3.0, "fill:#fff;stroke:#555", &ph.id);
    }
    for q in &d.points {
        let (a, b, _) = ellipse(&q.cov_en);
        let title = format!(
            "point {} ({}): 95 % ellipse {:.1} × {:.1} mm",
            q.id,
            q.role.name(),
            a * K95 * 1e3,
            b * K95 * 1e3
        );
        role_marker(&mut p, q.role, q.enu.x, q.enu.y, &title);
    }
    let labels: Vec<(f64, f64, &str)> = d
        .points
        .iter()
        .map(|q| (q.enu.x, q.enu.y, q.id.as_str()))
        .collect();
    p.labels(&labels, "font-size:11px");
    scale_bar_and_north(&mut p, x, y, d.north_up);
    (
        p.finish(
            d.plan_axes.0,
            d.plan_axes.1,
            "plan view of the network with error ellipses",
        ),
        exaggeration,
    )
}

/// A scale bar of a round length (1, 2 or 5 × 10ᵏ m, about a fifth of the plot's width) and a
/// north arrow, at the left edge half-way up. The plot is east–north, so north is up.
fn scale_bar_and_north(p: &mut Plot, x: (f64, f64), y: (f64, f64), north_up: bool) {
    let width = x.1 - x.0;
    if !(width.is_finite() && width > 0.0 && y.0.is_finite() && y.1.is_finite()) {
        return;
    }
    let raw = width / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let len = [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * mag)
        .find(|v| *v <= raw)
        .unwrap_or(mag);
    let (x0, y0) = (x.0, 0.5 * (y.0 + y.1));
    let bar = "stroke:#000;stroke-width:3";
    p.line(x0, y0, x0 + len, y0, bar);
    let label = if len >= 1.0 {
        format!("{len:.0} m")
    } else {
        format!("{:.0} mm", len * 1e3)
    };
    p.text(x0, y0, 6.0, -8.0, &label, "font-size:11px");
    if !north_up {
        return;
    }
    p.arrow_px(x0, y0, 0.0, -44.0, "stroke:#000;stroke-width:1.5");
    p.text(x0, y0, -4.0, -50.0, "N", "font-size:12px;font-weight:bold");
}

/// One photo's measurements with their residual vectors, exaggerated by `gain`.
fn residual_plot(ph: &PhotoResult, size: (f64, f64), gain: f64) -> String {
    let (w, h) = size;
    let width = 300.0;
    let height = (width - 62.0 - 16.0) * h / w + 14.0 + 42.0;
    // Image y grows downwards: plot −y so the picture is upright on the page.
    let mut p = Plot::new(width, height, (0.0, w), (-h, 0.0), true);
    p.rect(0.0, 0.0, w, -h, "fill:#fafafa;stroke:#aaa", &ph.id);
    for r in &ph.residuals {
        let title = format!(
            "{} point {}: v = ({:.2}, {:.2}) px",
            ph.id, r.point, r.v.0, r.v.1
        );
        p.circle(r.uv.0, -r.uv.1, 2.0, "fill:#1f77b4", &title);
        let s = p.scale_x() * gain;
        p.arrow_px(
            r.uv.0,
            -r.uv.1,
            r.v.0 * s,
            r.v.1 * s,
            "stroke:#d62728;stroke-width:1.2",
        );
    }
    p.finish(
        "x [px]",
        "−y [px]",
        &format!("image residuals of {}", ph.id),
    )
}

/// Check-point errors: east, north, up per point.
fn check_plot(d: &ReportData) -> Option<String> {
    let checks: Vec<(&str, nalgebra::Vector3<f64>)> = d
        .points
        .iter()
        .filter_map(|p| p.check.map(|c| (p.id.as_str(), c)))
        .collect();
    if checks.is_empty() {
        return None;
    }
    let m = checks
        .iter()
        .map(|(_, c)| c.abs().max())
        .fold(0.0f64, f64::max)
        .max(1e-4);
    let n = checks.len() as f64;
    let mut p = Plot::new(PLOT_W, 300.0, (0.0, n), (-m * 1.15, m * 1.15), false);
    p.x_ticks = false;
    p.line(0.0, 0.0, n, 0.0, "stroke:#000");
    let colours = ["#1f77b4", "#ff7f0e", "#2ca02c"];
    let names = ["east", "north", "up"];
    for (i, (id, c)) in checks.iter().enumerate() {
        for k in 0..3 {
            let x0 = i as f64 + 0.15 + 0.23 * k as f64;
            p.rect(
                x0,
                0.0,
                x0 + 0.2,
                c[k],
                &format!("fill:{}", colours[k]),
                &format!("check point {id}: d{} = {:.4} m", names[k], c[k]),
            );
        }
        p.text(i as f64 + 0.5, -m * 1.15, -8.0, -4.0, id, "font-size:11px");
    }
    for (k, name) in names.iter().enumerate() {
        let x = n * (0.02 + 0.1 * k as f64);
        p.rect(
            x,
            m * 1.05,
            x + n * 0.02,
            m * 0.95,
            &format!("fill:{}", colours[k]),
            name,
        );
        p.text(x + n * 0.025, m * 0.95, 2.0, 0.0, name, "font-size:11px");
    }
    Some(p.finish(
        "check point",
        "adjusted − known [m]",
        "check-point errors east, north, up",
    ))
}

/// Compass − adjusted roll, pitch, azimuth over time.
fn attitude_plot(d: &ReportData) -> Option<String> {
    let t0 = d.photos.iter().filter_map(|p| p.time_s).reduce(f64::min);
    let series: Vec<(f64, nalgebra::Vector3<f64>)> = d
        .photos
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let x = match (p.time_s, t0) {
                (Some(t), Some(t0)) => t - t0,
                _ => i as f64 + 1.0,
            };
            p.attitude_diff_deg.map(|a| (x, a))
        })
        .collect();
    if series.is_empty() {
        return None;
    }
    let xr = series
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
            (a.min(*x), b.max(*x))
        });
    let m = series
        .iter()
        .map(|(_, a)| a.abs().max())
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let mut p = Plot::new(PLOT_W, 320.0, xr, (-m * 1.1, m * 1.1), false);
    p.line(xr.0, 0.0, xr.1, 0.0, "stroke:#000");
    let colours = ["#1f77b4", "#ff7f0e", "#2ca02c"];
    let names = ["roll", "pitch", "azimuth"];
    for k in 0..3 {
        let pts: Vec<(f64, f64)> = series.iter().map(|(x, a)| (*x, a[k])).collect();
        p.polyline(&pts, &format!("stroke:{};stroke-width:1.5", colours[k]));
        for (x, y) in &pts {
            p.circle(
                *x,
                *y,
                2.5,
                &format!("fill:{}", colours[k]),
                &format!("{}: {y:.3}°", names[k]),
            );
        }
        let lx = xr.0 + (xr.1 - xr.0) * (0.02 + 0.12 * k as f64);
        p.text(
            lx,
            m * 1.0,
            0.0,
            0.0,
            names[k],
            &format!("font-size:12px;fill:{}", colours[k]),
        );
    }
    let xlabel = if t0.is_some() {
        "time since the first exposure [s]"
    } else {
        "exposure"
    };
    Some(p.finish(
        xlabel,
        "compass − adjusted [deg]",
        "compass versus adjusted attitude over time",
    ))
}

/// A `<details>` section holding a text report verbatim (the tables of report.txt).
pub(crate) fn text_section(title: &str, text: &str) -> String {
    format!(
        "<h2>{}</h2>\n<details><summary>show</summary><pre>{}</pre></details>\n",
        esc(title),
        esc(text)
    )
}

/// What was measured and where, in one sentence: the first thing a reader of the page needs.
fn measured(d: &ReportData) -> String {
    let s = &d.summary;
    let count = |k: &str| s[k].as_u64().unwrap_or(0);
    let plural = |n: u64, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let method = s["method"].as_str().unwrap_or("bundle adjustment");
    let mut first = method.chars();
    let method: String = first
        .next()
        .map(|c| c.to_uppercase().chain(first).collect())
        .unwrap_or_default();
    format!(
        "{method}: {} and {} ({} control, {} check); coordinates in {}.",
        plural(count("photos"), "photo", "photos"),
        plural(count("points"), "point", "points"),
        count("control_points"),
        count("check_points"),
        d.frame_text
    )
}

/// The whole page; `text` is the adjustment's report.txt, appended in full.
pub(crate) fn page(d: &ReportData, text: Option<&str>) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>packmap report — {0}</title>\
         <style>{CSS}</style></head><body>\n<h1>packmap report — {0}</h1>\n",
        esc(&d.name)
    );
    let _ = writeln!(h, "<p class=\"lead\">{}</p>", esc(&measured(d)));
    adjustment_table(&mut h, &d.summary);
    if !d.warnings.is_empty() {
        h.push_str("<h2>Warnings</h2>\n<ul>\n");
        for w in &d.warnings {
            let _ = writeln!(h, "<li>{}</li>", esc(w));
        }
        h.push_str("</ul>\n");
    }

    let (plan, exaggeration) = plan_view(d);
    let _ = writeln!(
        h,
        "<h2>Network in plan view</h2>\n{plan}<p class=\"cap\">Control ▲, check ■, tie ●; open \
         circles: perspective centres along the walk. Ellipses: 95 % horizontal confidence, \
         exaggerated ×{exaggeration}.</p>"
    );
    if let Some((svg, exaggeration)) = super::elevation::elevation_view(d) {
        let _ = writeln!(
            h,
            "<h2>Heights along the walk</h2>\n{svg}<p class=\"cap\">Each point at the distance along \
             the walk of its foot on the perspective-centre track (open circles, dashed); bars: 95 % \
             height confidence, exaggerated ×{exaggeration}. The vertical axis is not to the \
             horizontal scale.</p>"
        );
    }
    super::points_table::html(&mut h, d);
    if let Some(g) = &d.grid {
        super::grid::html(&mut h, g);
    }
    residuals_section(&mut h, d);
    check_section(&mut h, d);
    attitude_section(&mut h, d);
    standardised_section(&mut h, d);
    if let Some(svg) = super::quality_plots::distortion_plot(d) {
        h.push_str("<h2>Radial distortion</h2>\n");
        h.push_str(&svg);
        h.push_str(
            "<p class=\"cap\">δr = r(k1r² + k2r⁴ + k3r⁶) from the principal point to the image \
             corner, per camera (as the thesis' fig. 6.1).</p>\n",
        );
    }
    if let Some(text) = text {
        h.push_str(&text_section("Adjustment report (report.txt)", text));
    }
    h.push_str(END);
    h
}

/// One row of the adjustment table: the key as a header cell, the value as given (already HTML).
fn table_row(h: &mut String, k: &str, v: String) {
    let _ = writeln!(h, "<tr><th class=\"l\">{}</th><td>{v}</td></tr>", esc(k));
}

/// The adjustment's statistics from `summary.json` (`s`): σ̂0, redundancy, the global test, and the
/// check-point RMSE against the thesis' target when there are check points.
fn adjustment_table(h: &mut String, s: &serde_json::Value) {
    h.push_str("<h2>Adjustment</h2>\n<table>\n");
    table_row(h, "σ̂0", num(&s["sigma0"], 4));
    table_row(h, "redundancy", num(&s["redundancy"], 0));
    table_row(h, "iterations", num(&s["iterations"], 0));
    table_row(h, "photos", num(&s["photos"], 0));
    table_row(h, "points", num(&s["points"], 0));
    table_row(
        h,
        "termination",
        esc(s["termination"].as_str().unwrap_or("unknown")),
    );
    table_row(
        h,
        "rejected observations",
        s["rejected_observations"]
            .as_array()
            .map_or(0, Vec::len)
            .to_string(),
    );
    if s["horizontal_rmse_m"].is_number() {
        table_row(h, "check points", num(&s["check_points"], 0));
    }
    h.push_str("</table>\n");
    tests_table(h, s);
}

/// Each test with its result and one line of what it means and what to do, so that a red "failed"
/// beside a green "meets" is explained.
fn tests_table(h: &mut String, s: &serde_json::Value) {
    use super::verdicts::Tone;
    let verdicts = super::verdicts::verdicts(s);
    if verdicts.is_empty() {
        return;
    }
    h.push_str(
        "<h2>Tests</h2>\n<table class=\"tests\"><tr><th class=\"l\">test</th><th class=\"l\">result</th><th class=\"l\">what it means</th></tr>\n",
    );
    for v in verdicts {
        let class = match v.tone {
            Tone::Good => "good",
            Tone::Caution => "caution",
            Tone::Bad => "bad",
        };
        let _ = writeln!(
            h,
            "<tr><th class=\"l\">{}</th><td class=\"l\"><span class=\"{class}\">{}</span></td><td class=\"l\">{}</td></tr>",
            esc(v.test),
            esc(&v.result),
            esc(v.meaning)
        );
    }
    h.push_str("</table>\n");
}

/// One thumbnail per photo with its residual vectors, all drawn with the same exaggeration so that
/// photos can be compared.
fn residuals_section(h: &mut String, d: &ReportData) {
    let gain = {
        let max_v = d
            .photos
            .iter()
            .flat_map(|p| &p.residuals)
            .map(|r| r.v.0.hypot(r.v.1))
            .fold(0.0f64, f64::max);
        // The largest residual drawn about 30 px long on a 300 px wide thumbnail.
        let px_per_px = (300.0 - 78.0) / d.image_size.0;
        if max_v > 0.0 {
            (30.0 / (max_v * px_per_px)).round().max(1.0)
        } else {
            1.0
        }
    };
    let _ = writeln!(
        h,
        "<h2>Image residuals per photo</h2>\n<p class=\"cap\">Measured points (blue) and their \
         residual vectors (red), exaggerated ×{gain}.</p>"
    );
    for ph in &d.photos {
        let rms = if ph.residuals.is_empty() {
            0.0
        } else {
            (ph.residuals
                .iter()
                .map(|r| r.v.0 * r.v.0 + r.v.1 * r.v.1)
                .sum::<f64>()
                / (2 * ph.residuals.len()) as f64)
                .sqrt()
        };
        let _ = writeln!(
            h,
            "<div class=\"small\"><div>{} — {} points, RMS {rms:.2} px</div>{}</div>",
            esc(&ph.id),
            ph.residuals.len(),
            residual_plot(ph, d.image_size, gain)
        );
    }
}

/// The check-point errors as a plot and a table, or a line saying the project has none.
fn check_section(h: &mut String, d: &ReportData) {
    h.push_str("<h2>Check-point errors</h2>\n");
    match check_plot(d) {
        Some(svg) => {
            h.push_str(&svg);
            h.push_str("<table><tr><th class=\"l\">point</th><th>dE [m]</th><th>dN [m]</th><th>dU [m]</th></tr>\n");
            for p in d.points.iter() {
                if let Some(c) = p.check {
                    let _ = writeln!(
                        h,
                        "<tr><td class=\"l\">{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td></tr>",
                        esc(&p.id),
                        c.x,
                        c.y,
                        c.z
                    );
                }
            }
            h.push_str("</table>\n");
        }
        None => h.push_str("<p>No check points in this project.</p>\n"),
    }
}

/// Compass minus adjusted attitude over time, or a line saying there were no attitude observations.
fn attitude_section(h: &mut String, d: &ReportData) {
    h.push_str("<h2>Compass versus adjusted attitude</h2>\n");
    match attitude_plot(d) {
        Some(svg) => {
            h.push_str(&svg);
            h.push_str(
                "<p class=\"cap\">Observed (compass, declination applied) minus adjusted roll, \
                 pitch and azimuth of the body frame at each exposure; a steady offset points at \
                 a boresight error.</p>\n",
            );
        }
        None => h.push_str("<p>No attitude observations in this project.</p>\n"),
    }
}

/// The histogram of Baarda's w against the standard normal, or a line saying there are none.
fn standardised_section(h: &mut String, d: &ReportData) {
    h.push_str("<h2>Standardised residuals</h2>\n");
    match super::quality_plots::w_histogram(d) {
        Some(svg) => {
            h.push_str(&svg);
            let beyond = d.standardised.iter().filter(|w| w.abs() > 4.0).count();
            let _ = writeln!(
                h,
                "<p class=\"cap\">Baarda's w of {} image, GPS, attitude and terrestrial components \
                 (bins of 0.5; {beyond} beyond ±4 are in the outer bins) against the standard normal \
                 density (red); dashed: the data-snooping limit ±3.29.</p>",
                d.standardised.len()
            );
        }
        None => h.push_str("<p>No residuals to show.</p>\n"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_of_a_rotated_covariance() {
        // σ = 2 along 45°, 1 across.
        let r = nalgebra::Rotation2::new(std::f64::consts::FRAC_PI_4).into_inner();
        let c = r * nalgebra::Matrix2::new(4.0, 0.0, 0.0, 1.0) * r.transpose();
        let (a, b, angle) = ellipse(&c);
        assert!((a - 2.0).abs() < 1e-12 && (b - 1.0).abs() < 1e-12);
        assert!((angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }
}
