//! The smallest change of a design that meets the target. Changes are tried in order of the effort
//! they cost a crew: more photos on the same walk, a second line of stations, a closer walk, then
//! surveyed control points (a survey crew), and the first that meets the target is recommended.
//! Control points are added to the design's own prediction (`control.rs`); the walk changes are
//! designs of their own, predicted anew.

use super::PlanError;
use super::control::{best_control, worst};
use super::design::Design;
use super::predict::Prediction;
use super::vary::Vary;
use crate::sim::scenario::Scenario;

/// One change tried.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub change: String,
    pub photos: usize,
    pub check_points: usize,
    pub horizontal_m: f64,
    pub vertical_m: f64,
    pub meets: bool,
    /// The changed survey, for a Monte Carlo to confirm.
    pub scenario: Scenario,
}

/// The σ of a control point a crew surveys [m] (the thesis' target field: about 1 cm).
pub const CONTROL_SIGMA_M: f64 = 0.01;

/// A change of a design file: its description and the keys it sets.
type Change = (String, Vec<(&'static str, String)>);

/// The walk changes of a design file.
fn walk_changes(design: &Design, photos: usize) -> Vec<Change> {
    let more = |f: f64| ((photos as f64) * f).ceil() as usize;
    let d = design.object.distance_m;
    let mut out = vec![
        (
            format!("{} photos instead of {photos} on the same walk", more(1.5)),
            vec![("walk.photos", more(1.5).to_string())],
        ),
        (
            format!("{} photos instead of {photos} on the same walk", more(2.0)),
            vec![("walk.photos", more(2.0).to_string())],
        ),
    ];
    if design.walk.shape != "two_lines" && design.walk.shape != "stations" {
        out.push((
            format!(
                "a second line of {photos} photos {:.0} m closer to the object",
                design.walk.line_separation_m
            ),
            vec![
                ("walk.shape", "two_lines".into()),
                ("walk.photos", (2 * photos).to_string()),
            ],
        ));
    }
    for f in [0.75, 0.5] {
        let to = d * f;
        if to - design.object.depth_m / 2.0 > 2.0 {
            out.push((
                format!("the walk {to:.0} m from the object instead of {d:.0} m"),
                vec![("object.distance_m", format!("{to:?}"))],
            ));
        }
    }
    out
}

/// Try the changes in order; return all tried and the index of the first that meets the target.
pub fn recommend(
    design: Option<(&Design, &str, &str)>,
    base: (&Scenario, &Prediction),
    target: (f64, f64),
    predict: &mut dyn FnMut(&Scenario) -> Result<Prediction, PlanError>,
) -> Result<(Vec<Candidate>, Option<usize>), PlanError> {
    let (scenario, base) = base;
    let mut tried = Vec::new();
    let candidate = |change: String, p: &Prediction, s: &Scenario| Candidate {
        scenario: s.clone(),
        change,
        photos: p.photos,
        check_points: p.points.len(),
        horizontal_m: p.horizontal_m,
        vertical_m: p.vertical_m,
        meets: worst((p.horizontal_m, p.vertical_m), target) <= 1.0,
    };
    if let Some((design, text, origin)) = design {
        let mut walk: Vec<(String, Prediction, Scenario)> = Vec::new();
        for (change, keys) in walk_changes(design, base.photos) {
            let mut changed = text.to_string();
            for (key, value) in keys {
                let vary = Vary {
                    key: key.into(),
                    values: vec![value.clone()],
                };
                changed = vary.apply(&changed, &value, origin)?;
            }
            let s = Design::parse(&changed, origin)?.scenario(origin)?;
            walk.push((change, predict(&s)?, s));
        }
        // The control points first after the cheaper walk changes: in effort order, after the
        // second line and the first approach (index 3), before the walk at half the distance.
        let split = walk.len().min(4);
        let rest = walk.split_off(split);
        tried.extend(walk.iter().map(|(c, p, s)| candidate(c.clone(), p, s)));
        tried.extend(control_candidates(scenario, base, target));
        tried.extend(rest.iter().map(|(c, p, s)| candidate(c.clone(), p, s)));
    } else {
        tried.extend(control_candidates(scenario, base, target));
    }
    let first = tried.iter().position(|c| c.meets);
    Ok((tried, first))
}

/// One and two control points, each at the best place.
fn control_candidates(
    scenario: &Scenario,
    base: &Prediction,
    target: (f64, f64),
) -> Vec<Candidate> {
    [1, 2]
        .into_iter()
        .filter_map(|count| {
            let (set, (h, v)) = best_control(base, count, CONTROL_SIGMA_M, target)?;
            let names: Vec<String> = set
                .iter()
                .map(|&i| {
                    let p = &base.points[i];
                    let [e, n, u] = p.enu_m;
                    format!("{} (E {e:.1}, N {n:.1}, U {u:.1} m)", p.point)
                })
                .collect();
            let mut changed = scenario.clone();
            for p in changed.points.iter_mut() {
                if set.iter().any(|&i| base.points[i].point == p.name) {
                    p.role = "control".into();
                    p.sigma_m = [CONTROL_SIGMA_M; 3];
                }
            }
            let noun = if count == 1 {
                "control point"
            } else {
                "control points"
            };
            Some(Candidate {
                change: format!(
                    "{count} surveyed {noun} (σ {CONTROL_SIGMA_M} m): target {}",
                    names.join(" and ")
                ),
                photos: base.photos,
                check_points: base.points.len() - count,
                horizontal_m: h,
                vertical_m: v,
                meets: worst((h, v), target) <= 1.0,
                scenario: changed,
            })
        })
        .collect()
}
