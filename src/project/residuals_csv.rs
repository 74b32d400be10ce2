//! `residuals.csv` of `packmap adjust`: one row per image measurement of the network with its residual
//! and Baarda's w, so that a measurement tool (the picker) can show each measurement's fit without
//! re-running the adjustment. `v = adjusted − measured` in pixels (the engine's `f(x̂) − l`, §5.1),
//! in the distortion-corrected image frame the engine adjusts in (bundle.md §2.1): near the edge of a
//! strongly distorted image it differs from the raw-pixel distance between the mark and the
//! back-projected point by the distortion's change of scale (about 2 % at the demo camera's corners),
//! and it is the `v` that `w = v / √q_vv` (σ0 = 1, §7.3) belongs to. A measurement the adjustment did not use (rejected by data
//! snooping or dropped by the cascade; report.txt says which and why) has `status = excluded` and
//! blank residual cells.

use crate::bundle::adjust::Solution;
use crate::bundle::observations::Kind;
use crate::bundle::problem::Network;

/// The header of `residuals.csv`.
pub(crate) const HEADER: &str = "photo,point,x_px,y_px,vx_px,vy_px,v_px,wx,wy,rx,ry,status";

/// The text of `residuals.csv` for the solution `sol` of `net`.
pub(crate) fn residuals_csv(net: &Network, sol: &Solution) -> String {
    let mut by_observation = vec![None; net.image.len()];
    for q in &sol.rows {
        if let Kind::Image(k) = q.kind
            && let Some(slot) = by_observation.get_mut(k)
        {
            *slot = Some(q);
        }
    }
    let rows = net.image.iter().zip(&by_observation).map(|(obs, quality)| {
        let mut row = vec![
            net.photos[obs.photo].id.clone(),
            net.points[obs.point].id.clone(),
            format!("{:.4}", obs.uv.x),
            format!("{:.4}", obs.uv.y),
        ];
        match quality {
            Some(q) if q.m == 2 => {
                row.extend([
                    format!("{:.4}", q.v.x),
                    format!("{:.4}", q.v.y),
                    format!("{:.4}", q.v.x.hypot(q.v.y)),
                    format!("{:.3}", q.w.x),
                    format!("{:.3}", q.w.y),
                    format!("{:.3}", q.redundancy.x),
                    format!("{:.3}", q.redundancy.y),
                    "used".to_string(),
                ]);
            }
            _ => {
                row.extend(std::iter::repeat_n(String::new(), 7));
                row.push("excluded".to_string());
            }
        }
        row
    });
    super::csv::to_text(HEADER, rows)
}
