//! Cascading invalidation (bundle.md §7.6, thesis 5.3.1): points with too few rays and photos with too
//! few points are dropped, to a fixed point, each removal with its reason and cause — reported, not silent.

use crate::camera;
use crate::problem::{Network, Station};

/// One removal and why.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Removal {
    pub what: String,
    pub reason: String,
}

impl Removal {
    /// A photo or a point: measured work that the result no longer contains.
    pub fn loses_work(&self) -> bool {
        self.what.starts_with("photo") || self.what.starts_with("point")
    }
}

/// Removals for an error message: the count first, then one per line (a list of hundreds stays
/// readable).
pub fn removal_lines(removals: &[Removal]) -> String {
    let mut out = format!(
        "{} dropped:",
        match removals.len() {
            1 => "1 item".to_string(),
            n => format!("{n} items"),
        }
    );
    for r in removals {
        out.push_str(&format!("\n  {}: {}", r.what, r.reason));
    }
    out
}

/// Limits of §7.6.
#[derive(Debug, Clone, Copy)]
pub struct CascadeLimits {
    pub min_rays: usize,
    pub min_points_per_photo: usize,
}

impl Default for CascadeLimits {
    fn default() -> Self {
        CascadeLimits {
            min_rays: 2,
            min_points_per_photo: 3,
        }
    }
}

/// Whether image observation k is a valid ray now (active, both ends active, in front of the camera).
pub(crate) fn valid_ray(net: &Network, k: usize) -> bool {
    let o = &net.image[k];
    let (ph, pt) = (&net.photos[o.photo], &net.points[o.point]);
    if !(o.active && ph.active && pt.active) {
        return false;
    }
    let cam = &net.cameras[ph.camera];
    camera::project(
        &cam.interior,
        &ph.rotation,
        &ph.position,
        &cam.lever_arm,
        &pt.position,
        &o.uv,
    )
    .q
    .z > 0.0
}

/// Run the cascade to a fixed point; `cause` is appended to the first removals' reasons.
pub(crate) fn run(net: &mut Network, limits: CascadeLimits, cause: &str) -> Vec<Removal> {
    let mut removals = Vec::new();
    // Rays behind their camera are dropped first (§2.1).
    for k in 0..net.image.len() {
        let o = &net.image[k];
        if o.active
            && net.photos[o.photo].active
            && net.points[o.point].active
            && !valid_ray(net, k)
        {
            let (p, q) = (
                net.photos[o.photo].id.clone(),
                net.points[o.point].id.clone(),
            );
            net.image[k].active = false;
            removals.push(Removal {
                what: format!("ray {q} in photo {p}"),
                reason: "behind the camera".into(),
            });
        }
    }
    let mut last_cause = cause.to_string();
    loop {
        let mut rays = vec![0usize; net.points.len()];
        let mut per_photo = vec![0usize; net.photos.len()];
        for (k, o) in net.image.iter().enumerate() {
            if o.active && net.photos[o.photo].active && net.points[o.point].active {
                let _ = k;
                rays[o.point] += 1;
                per_photo[o.photo] += 1;
            }
        }
        let mut changed = Vec::new();
        for (j, p) in net.points.iter_mut().enumerate() {
            // Control points carry their own coordinate observation and survive with fewer rays.
            let needs = if p.prior.is_some() || p.fixed {
                0
            } else {
                limits.min_rays
            };
            if p.active && rays[j] < needs {
                p.active = false;
                let why = format!(
                    "{} valid ray{} (< {}){}",
                    rays[j],
                    if rays[j] == 1 { "" } else { "s" },
                    needs,
                    suffix(&last_cause)
                );
                changed.push(format!("point {}", p.id));
                removals.push(Removal {
                    what: format!("point {}", p.id),
                    reason: why,
                });
            }
        }
        for (i, ph) in net.photos.iter_mut().enumerate() {
            let navigated = ph.gps.is_some() && ph.attitude.is_some();
            let ok =
                per_photo[i] >= limits.min_points_per_photo || (navigated && per_photo[i] >= 1);
            if ph.active && !ok {
                ph.active = false;
                let why = format!(
                    "{} valid points (< {}){}",
                    per_photo[i],
                    limits.min_points_per_photo,
                    suffix(&last_cause)
                );
                changed.push(format!("photo {}", ph.id));
                removals.push(Removal {
                    what: format!("photo {}", ph.id),
                    reason: why,
                });
            }
        }
        if changed.is_empty() {
            break;
        }
        last_cause = format!("{} was dropped", changed.join(", "));
    }
    // A terrestrial observation to a dropped point or photo goes with it.
    for t in net.terrestrial.iter_mut().filter(|t| t.active) {
        let gone = t.stations().find(|s| match *s {
            Station::Point(j) => !net.points[j].active,
            Station::Photo(i) => !net.photos[i].active,
        });
        if let Some(s) = gone {
            t.active = false;
            let name = match s {
                Station::Point(j) => format!("point {}", net.points[j].id),
                Station::Photo(i) => format!("photo {}", net.photos[i].id),
            };
            removals.push(Removal {
                what: format!("terrestrial observation {}", t.origin),
                reason: format!("{name} was dropped"),
            });
        }
    }
    removals
}

fn suffix(cause: &str) -> String {
    if cause.is_empty() {
        String::new()
    } else {
        format!(" after {cause}")
    }
}

#[cfg(test)]
mod removal_tests {
    use super::*;

    #[test]
    fn a_long_list_is_one_item_per_line_with_the_count_first() {
        let removals: Vec<Removal> = (0..3)
            .map(|k| Removal {
                what: format!("photo IMG_{k}"),
                reason: "2 points, resection needs 3 and an attitude".into(),
            })
            .collect();
        let text = removal_lines(&removals);
        assert_eq!(text.lines().count(), 4);
        assert!(
            text.starts_with("3 items dropped:\n  photo IMG_0: 2 points"),
            "{text}"
        );
    }
}
