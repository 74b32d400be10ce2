//! The points table of report.html: every adjusted point with its coordinates (the
//! project's and, where `[project] output_crs` is set, the grid's), σ, rays, the widest intersection
//! angle, the check differences and flags. Check points come first, the worst first, so a reader
//! sees at once which points to look at; a header click sorts by any column (SORT_SCRIPT).

use std::cmp::Ordering;
use std::fmt::Write as _;

use super::rays::WEAK_ANGLE_DEG;
use super::svg::esc;
use super::{PlanPoint, ReportData};
use crate::bundle::problem::Role;

/// Sorts a `table.sortable` by the clicked column: numerically where both cells are numbers, else
/// as text with digit runs compared as numbers (2 before 10). The only script of the page; without
/// it the table reads the same, in its written order.
const SORT_SCRIPT: &str = "<script>\
document.querySelectorAll('table.sortable th').forEach(function(th){th.style.cursor='pointer';\
th.title='sort by this column';th.addEventListener('click',function(){\
var num=function(s){return s===''?NaN:Number(s);},t=th.closest('table'),i=Array.prototype.indexOf.call(th.parentNode.children,th),\
rows=Array.prototype.slice.call(t.querySelectorAll('tr')).slice(1),\
dir=th.dataset.dir==='asc'?-1:1;th.dataset.dir=dir===1?'asc':'desc';\
var key=function(r){return r.children[i]?r.children[i].textContent.trim():'';};\
rows.sort(function(a,b){var x=key(a),y=key(b),p=num(x),q=num(y);\
if(!isNaN(p)&&!isNaN(q))return dir*(p-q);\
return dir*x.localeCompare(y,undefined,{numeric:true});});\
rows.forEach(function(r){t.appendChild(r);});});});</script>\n";

/// Natural order of point ids: digit runs compare as numbers ("2" < "10").
pub(crate) fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut x, mut y) = (a.chars().peekable(), b.chars().peekable());
    loop {
        match (x.peek().copied(), y.peek().copied()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(c), Some(d)) if c.is_ascii_digit() && d.is_ascii_digit() => {
                let run = |it: &mut std::iter::Peekable<std::str::Chars>| {
                    let mut s = String::new();
                    while let Some(c) = it.peek().copied().filter(char::is_ascii_digit) {
                        s.push(c);
                        it.next();
                    }
                    s
                };
                let (m, n) = (run(&mut x), run(&mut y));
                let (m, n) = (m.trim_start_matches('0'), n.trim_start_matches('0'));
                let order = m.len().cmp(&n.len()).then_with(|| m.cmp(n));
                if order != Ordering::Equal {
                    return order;
                }
            }
            (Some(c), Some(d)) => {
                if c != d {
                    return c.cmp(&d);
                }
                x.next();
                y.next();
            }
        }
    }
}

/// Check points by horizontal error, largest first; then control and tie points by id.
fn order(points: &[PlanPoint]) -> Vec<&PlanPoint> {
    let mut sorted: Vec<&PlanPoint> = points.iter().collect();
    let rank = |p: &PlanPoint| match p.role {
        Role::Check => 0,
        Role::Control => 1,
        Role::Tie => 2,
    };
    let horizontal = |p: &PlanPoint| p.check.map_or(0.0, |c| c.x.hypot(c.y));
    sorted.sort_by(|a, b| {
        rank(a)
            .cmp(&rank(b))
            .then_with(|| horizontal(b).total_cmp(&horizontal(a)))
            .then_with(|| natural_cmp(&a.id, &b.id))
    });
    sorted
}

/// What a reader should know about a point beyond its numbers.
pub(crate) fn flags(p: &PlanPoint) -> Vec<String> {
    let g = &p.geometry;
    let mut flags = Vec::new();
    if g.unused > 0 {
        flags.push(format!(
            "{} ray{} left out",
            g.unused,
            if g.unused == 1 { "" } else { "s" }
        ));
    }
    if g.rays == 2 {
        flags.push("only 2 rays: a blunder cannot be found".into());
    }
    if g.rays >= 2 && g.max_angle_deg < WEAK_ANGLE_DEG {
        flags.push(format!("weak intersection (< {WEAK_ANGLE_DEG:.0}°)"));
    }
    flags
}

/// The `<h2>Points</h2>` section.
pub(crate) fn html(h: &mut String, d: &ReportData) {
    if d.points.is_empty() {
        return;
    }
    // Lengths in m or mm with the digits the smallest σ needs (`precision`).
    let f = super::precision::LengthFormat::for_sigmas(d.points.iter().flat_map(|p| {
        [
            p.cov_en[(0, 0)].max(0.0).sqrt(),
            p.cov_en[(1, 1)].max(0.0).sqrt(),
            p.su_m,
        ]
    }));
    let u = f.unit();
    let unit = format!("[{u}]");
    let (x, y) = (
        d.plan_axes.0.replace("[m]", &unit),
        d.plan_axes.1.replace("[m]", &unit),
    );
    let grid = d.grid.as_ref().map(|g| {
        let values: std::collections::HashMap<&str, _> = g
            .rows
            .iter()
            .map(|r| (r.point.as_str(), r.values))
            .collect();
        (g.code.as_str(), values)
    });
    let grid_heads = grid.as_ref().map_or_else(String::new, |(code, _)| {
        format!(
            "<th>{0} easting [{u}]</th><th>{0} northing [{u}]</th>",
            esc(code)
        )
    });
    let _ = writeln!(
        h,
        "<h2>Points</h2>\n<table class=\"sortable\"><tr><th class=\"l\">point</th><th class=\"l\">role</th><th>{}</th><th>{}</th><th>up [{u}]</th>{grid_heads}<th>σE [{u}]</th><th>σN [{u}]</th><th>σU [{u}]</th><th>rays</th><th>widest angle [°]</th><th>dE [{u}]</th><th>dN [{u}]</th><th>dU [{u}]</th><th>|dH| [{u}]</th><th class=\"l\">flags</th></tr>",
        esc(&x),
        esc(&y)
    );
    for p in order(&d.points) {
        let se = p.cov_en[(0, 0)].max(0.0).sqrt();
        let sn = p.cov_en[(1, 1)].max(0.0).sqrt();
        let grid_cells = grid.as_ref().map_or_else(String::new, |(_, values)| {
            match values.get(p.id.as_str()).copied().flatten() {
                Some(v) => format!(
                    "<td>{}</td><td>{}</td>",
                    f.value(v.easting_m),
                    f.value(v.northing_m)
                ),
                None => "<td></td><td></td>".into(),
            }
        });
        let check = p.check.map_or_else(
            || "<td></td><td></td><td></td><td></td>".to_string(),
            |c| {
                format!(
                    "<td>{}</td><td>{}</td><td>{}</td><td>{}</td>",
                    f.value(c.x),
                    f.value(c.y),
                    f.value(c.z),
                    f.value(c.x.hypot(c.y))
                )
            },
        );
        let flags = flags(p).join("; ");
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td>{grid_cells}<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1}</td>{check}<td class=\"l\">{}</td></tr>",
            esc(&p.id),
            p.role.name(),
            f.value(p.enu.x),
            f.value(p.enu.y),
            f.value(p.enu.z),
            f.value(se),
            f.value(sn),
            f.value(p.su_m),
            p.geometry.rays,
            p.geometry.max_angle_deg,
            esc(&flags)
        );
    }
    h.push_str(
        "</table>\n<p class=\"cap\">Check points first, the largest horizontal error first; click \
         a column's header to sort by it. σ from the adjustment (a posteriori when the project \
         scales by σ̂0²); d = adjusted − known, for check points only; widest angle: the largest \
         angle between two rays of the point. The values of points.csv, which carries every digit.</p>\n",
    );
    h.push_str(SORT_SCRIPT);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_sort_naturally() {
        let mut ids = vec!["10", "2", "1", "b2", "b10", "a", "007", "12"];
        ids.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(ids, ["1", "2", "007", "10", "12", "a", "b2", "b10"]);
    }
}
