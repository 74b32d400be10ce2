//! New points: detections that are no known point, matched across photos through the orientations.
//!
//! For two photos that may overlap, a detection in one and one in the other are a candidate pair when
//! their rays meet (each reprojects within its photo's gate, which is the epipolar band: a detection
//! off the epipolar line by more than the gate cannot meet the other ray there), in front of both
//! cameras and at a usable intersection angle. Each candidate's intersection is then looked for in
//! every other photo: the detections within the gate of its reprojection join it. A track is kept
//! when it is consistent in three or more photos, strongest first, each detection in one track only.
//! A two-photo track passes only a weaker, stated check: each of its detections has exactly one
//! candidate in the other photo, and its point is predicted in no third photo (where its absence would
//! speak against it). Two rays have one redundant coordinate, so that check cannot tell a target from
//! two blobs that happen to lie on each other's epipolar line (on rendered photos with four
//! distractors per photo one such pair appeared among eleven neighbouring photo pairs): two-photo
//! tracks are written only when asked (`TrackOptions::two_photo`), and otherwise listed for a person.

use nalgebra::{Vector2, Vector3};

use super::geometry::{angle, intersect};
use crate::bundle::camera::Interior;
use crate::project::geometry::Orientation;

/// One photo as the matching sees it.
#[derive(Debug, Clone)]
pub(crate) struct View {
    pub(crate) orientation: Orientation,
    pub(crate) interior: Interior,
    pub(crate) width: f64,
    pub(crate) height: f64,
    /// How far (px) a detection may be from a predicted position in this photo.
    pub(crate) gate_px: f64,
    /// The detections not yet taken by a known point: their image positions.
    pub(crate) free: Vec<Option<Vector2<f64>>>,
}

impl View {
    fn ray(&self, uv: Vector2<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (
            self.orientation.centre,
            self.orientation.ray(&self.interior, uv),
        )
    }

    /// Where `x` appears, if inside the frame.
    fn predict(&self, x: &Vector3<f64>) -> Option<Vector2<f64>> {
        self.orientation
            .project(&self.interior, x)
            .filter(|p| p.x >= 0.0 && p.y >= 0.0 && p.x <= self.width && p.y <= self.height)
    }

    /// The free detection nearest `p` within the gate, and how many free detections are within it.
    fn nearest_free(&self, p: &Vector2<f64>) -> (Option<(usize, f64)>, usize) {
        let mut best: Option<(usize, f64)> = None;
        let mut within = 0;
        for (k, d) in self.free.iter().enumerate() {
            let Some(d) = d else { continue };
            let r = (d - p).norm();
            if r <= self.gate_px {
                within += 1;
                if best.is_none_or(|(_, b)| r < b) {
                    best = Some((k, r));
                }
            }
        }
        (best, within)
    }
}

/// Limits of the matching.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackOptions {
    /// Photos farther apart than this are not matched with each other (m).
    pub(crate) max_baseline_m: f64,
    /// Points farther from a camera than this are not accepted (m).
    pub(crate) max_range_m: f64,
    /// The smallest intersection angle of the widest pair of rays (deg).
    pub(crate) min_angle_deg: f64,
    /// Keep the two-photo tracks that pass the weaker check (else they are only listed).
    pub(crate) two_photo: bool,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            max_baseline_m: 100.0,
            max_range_m: 300.0,
            min_angle_deg: 1.0,
            two_photo: false,
        }
    }
}

/// A matched point: (photo, detection) members and its intersection (ECEF).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Track {
    pub(crate) members: Vec<(usize, usize)>,
    pub(crate) x: Vector3<f64>,
    /// Two photos only, kept under the weaker check.
    pub(crate) weak: bool,
    /// Largest reprojection residual of a member, in units of its photo's gate.
    pub(crate) worst_share: f64,
}

/// What the matching gave.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Matching {
    pub(crate) tracks: Vec<Track>,
    /// Hypotheses as well supported as a kept track that share a detection with it: neither is kept,
    /// and a person should look (photo, detection) of both.
    pub(crate) ambiguous: Vec<Vec<(usize, usize)>>,
    /// Photo pairs that were compared.
    pub(crate) pairs: usize,
    /// Two-photo tracks that passed the weaker check but were not kept (`two_photo` off).
    pub(crate) two_photo_candidates: Vec<Track>,
}

/// A hypothesis: its members and their summed residual share.
#[derive(Debug, Clone)]
struct Hypothesis {
    members: Vec<(usize, usize)>,
    x: Vector3<f64>,
    cost: f64,
}

/// The pairs of photos that may see the same points: centres within the baseline, and the point on
/// one photo's optical axis at 10, 30 or 100 m inside the other's frame (widened by half). Photos of
/// a long walk pair with their neighbours only, so the work grows with the overlapping pairs.
fn overlapping(views: &[View], opt: &TrackOptions) -> Vec<(usize, usize)> {
    let axis = |v: &View| v.orientation.r_ec.transpose() * Vector3::new(0.0, 0.0, 1.0);
    let sees = |from: &View, to: &View| {
        [10.0, 30.0, 100.0].iter().any(|d| {
            let x = from.orientation.centre + axis(from) * *d;
            to.orientation.project(&to.interior, &x).is_some_and(|p| {
                let (mw, mh) = (0.5 * to.width, 0.5 * to.height);
                p.x >= -mw && p.y >= -mh && p.x <= to.width + mw && p.y <= to.height + mh
            })
        })
    };
    let mut pairs = Vec::new();
    for a in 0..views.len() {
        for b in a + 1..views.len() {
            let (va, vb) = (&views[a], &views[b]);
            if va.free.is_empty() || vb.free.is_empty() {
                continue;
            }
            if (va.orientation.centre - vb.orientation.centre).norm() <= opt.max_baseline_m
                && (sees(va, vb) || sees(vb, va))
            {
                pairs.push((a, b));
            }
        }
    }
    pairs
}

/// The members of the point `x` in every view of `around` (besides those given), with the residual
/// shares; `x` re-intersected from all of them.
fn grow(
    views: &[View],
    around: &[usize],
    mut members: Vec<(usize, usize)>,
    x: Vector3<f64>,
) -> Option<Hypothesis> {
    for &c in around {
        if members.iter().any(|(p, _)| *p == c) {
            continue;
        }
        if let Some(p) = views[c].predict(&x)
            && let (Some((k, _)), _) = views[c].nearest_free(&p)
        {
            members.push((c, k));
        }
    }
    let rays: Vec<_> = members
        .iter()
        .filter_map(|&(p, k)| views[p].free[k].map(|uv| views[p].ray(uv)))
        .collect();
    let x = intersect(&rays)?;
    let mut cost = 0.0;
    for &(p, k) in &members {
        let uv = views[p].free[k]?;
        let share = (views[p].predict(&x)? - uv).norm() / views[p].gate_px;
        if share > 1.0 {
            return None;
        }
        cost += share;
    }
    Some(Hypothesis { members, x, cost })
}

/// The candidate pairs of views `a` and `b`: hypotheses grown over the views that overlap `a`.
fn pair_hypotheses(
    views: &[View],
    a: usize,
    b: usize,
    around: &[usize],
    opt: &TrackOptions,
) -> Vec<Hypothesis> {
    let (va, vb) = (&views[a], &views[b]);
    let mut out = Vec::new();
    for (i, ui) in va.free.iter().enumerate() {
        let Some(ui) = ui else { continue };
        let ra = va.ray(*ui);
        for (j, uj) in vb.free.iter().enumerate() {
            let Some(uj) = uj else { continue };
            let rb = vb.ray(*uj);
            if angle(&ra.1, &rb.1) < opt.min_angle_deg.to_radians() {
                continue;
            }
            let Some(x) = intersect(&[ra, rb]) else {
                continue;
            };
            if (x - ra.0).norm() > opt.max_range_m || (x - rb.0).norm() > opt.max_range_m {
                continue;
            }
            let close = |v: &View, uv: &Vector2<f64>| {
                v.predict(&x).is_some_and(|p| (p - uv).norm() <= v.gate_px)
            };
            if !(close(va, ui) && close(vb, uj)) {
                continue;
            }
            if let Some(h) = grow(views, around, vec![(a, i), (b, j)], x) {
                out.push(h);
            }
        }
    }
    out
}

/// Matches the free detections of `views` into tracks.
pub(crate) fn match_views(views: &[View], opt: &TrackOptions) -> Matching {
    let pairs = overlapping(views, opt);
    let mut neighbours: Vec<Vec<usize>> = vec![vec![]; views.len()];
    for &(a, b) in &pairs {
        neighbours[a].push(b);
        neighbours[b].push(a);
    }
    let mut hyps = Vec::new();
    for &(a, b) in &pairs {
        hyps.extend(pair_hypotheses(views, a, b, &neighbours[a], opt));
    }
    // Most photos first, then the smallest residuals.
    hyps.sort_by(|p, q| {
        q.members
            .len()
            .cmp(&p.members.len())
            .then(p.cost.total_cmp(&q.cost))
    });
    // Which kept track each detection belongs to, so that a collision is found without a search.
    let mut owner: Vec<Vec<Option<usize>>> =
        views.iter().map(|v| vec![None; v.free.len()]).collect();
    let mut matching = Matching {
        pairs: pairs.len(),
        ..Matching::default()
    };
    let mut accepted: Vec<Hypothesis> = Vec::new();
    let mut ambiguous: std::collections::BTreeSet<usize> = std::collections::BTreeSet::new();
    for h in &hyps {
        if h.members.len() < 3 {
            break;
        }
        let owners: std::collections::BTreeSet<usize> =
            h.members.iter().filter_map(|&(p, k)| owner[p][k]).collect();
        if !owners.is_empty() {
            // As well supported as a kept track it shares a detection with, and taking another
            // detection than that track in one of its photos: the two are ambiguous. (Another
            // hypothesis of the same point differs at most in which photos it reached.)
            // The first kept track (in the order they were kept) that the hypothesis rivals.
            if let Some(&t) = owners.iter().find(|&&t| {
                let kept = &accepted[t];
                kept.members.len() == h.members.len()
                    && h.members
                        .iter()
                        .any(|&(p, k)| kept.members.iter().any(|&(q, j)| q == p && j != k))
            }) && ambiguous.insert(t)
            {
                let kept = &accepted[t];
                let mut both = kept.members.clone();
                both.extend(h.members.iter().filter(|m| !kept.members.contains(m)));
                matching.ambiguous.push(both);
            }
            continue;
        }
        for &(p, k) in &h.members {
            owner[p][k] = Some(accepted.len());
        }
        accepted.push(h.clone());
    }
    // Tracks named ambiguous are not kept.
    for (k, t) in accepted.iter().enumerate() {
        if !ambiguous.contains(&k) {
            matching.tracks.push(track(views, t, false));
        }
    }
    let used: Vec<Vec<bool>> = owner
        .iter()
        .map(|o| o.iter().map(Option::is_some).collect())
        .collect();
    weak_pairs(views, &hyps, &used, &neighbours, &mut matching);
    if !opt.two_photo {
        let (weak, strong): (Vec<Track>, Vec<Track>) =
            matching.tracks.drain(..).partition(|t| t.weak);
        matching.tracks = strong;
        matching.two_photo_candidates = weak;
    }
    matching
}

fn track(views: &[View], h: &Hypothesis, weak: bool) -> Track {
    let worst_share = h
        .members
        .iter()
        .filter_map(|&(p, k)| {
            let uv = views[p].free[k]?;
            Some((views[p].predict(&h.x)? - uv).norm() / views[p].gate_px)
        })
        .fold(0.0, f64::max);
    Track {
        members: h.members.clone(),
        x: h.x,
        weak,
        worst_share,
    }
}

/// Two-photo tracks under the weaker check (module doc).
fn weak_pairs(
    views: &[View],
    hyps: &[Hypothesis],
    used: &[Vec<bool>],
    neighbours: &[Vec<usize>],
    matching: &mut Matching,
) {
    let twos: Vec<&Hypothesis> = hyps
        .iter()
        .filter(|h| h.members.len() == 2 && h.members.iter().all(|&(p, k)| !used[p][k]))
        .collect();
    // How many two-photo candidates each detection has in each other photo.
    let mut partners: std::collections::HashMap<((usize, usize), usize), usize> =
        std::collections::HashMap::new();
    for h in &twos {
        let (a, b) = (h.members[0], h.members[1]);
        *partners.entry((a, b.0)).or_default() += 1;
        *partners.entry((b, a.0)).or_default() += 1;
    }
    for h in &twos {
        let (a, b) = (h.members[0], h.members[1]);
        let unique = partners.get(&(a, b.0)) == Some(&1) && partners.get(&(b, a.0)) == Some(&1);
        let elsewhere = neighbours[a.0]
            .iter()
            .chain(&neighbours[b.0])
            .filter(|&&c| c != a.0 && c != b.0)
            .any(|&c| views[c].predict(&h.x).is_some());
        if unique && !elsewhere {
            matching.tracks.push(track(views, h, true));
        }
    }
}
