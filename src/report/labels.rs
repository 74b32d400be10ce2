//! Label placement for the plan and elevation views, so that the labels of close points (1/2, 6/7,
//! 8/9, 11/12 in the demo) do not overlap. Greedy: each label takes the first of a ring of
//! positions around its marker, ring after ring outwards, whose box hits no label already placed
//! and no marker. A label away from the first ring gets a leader line back to its marker.

/// A label's placement, in pixels from its marker: the text's start (`dx`, `dy`, baseline-left)
/// and whether a leader line should join it to the marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub(crate) dx: f64,
    pub(crate) dy: f64,
    pub(crate) leader: bool,
}

/// Approximate box of a sans-serif label: width per character and height at 11 px.
const CHAR_W_PX: f64 = 6.6;
const TEXT_H_PX: f64 = 11.0;
/// The clear space kept between two labels [px]: boxes that merely do not overlap still read as one
/// word ("12" for the labels 1 and 2 side by side).
const LABEL_GAP_PX: f64 = 4.0;
/// Half size of the box a marker keeps clear.
const MARKER_PX: f64 = 5.0;
// The first ring clears the marker box diagonally (8 cos 45° > MARKER_PX).
const RINGS_PX: [f64; 6] = [8.0, 16.0, 26.0, 38.0, 52.0, 68.0];

/// The width a label of `text` takes [px], as the placement counts it.
pub(crate) fn text_width_px(text: &str) -> f64 {
    CHAR_W_PX * text.chars().count() as f64
}

#[derive(Debug, Clone, Copy)]
struct Box2 {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Box2 {
    fn hits(&self, o: &Box2) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// The box grown by `gap` on every side.
    fn padded(&self, gap: f64) -> Box2 {
        Box2 {
            x0: self.x0 - gap,
            y0: self.y0 - gap,
            x1: self.x1 + gap,
            y1: self.y1 + gap,
        }
    }
}

/// The label box for a text of `w` × TEXT_H_PX px placed in direction (ux, uy) at distance `r`
/// from the marker at (x, y): the box extends away from the marker on both axes.
fn candidate(x: f64, y: f64, w: f64, r: f64, (ux, uy): (f64, f64)) -> (Box2, Placement) {
    let (cx, cy) = (x + r * ux, y + r * uy);
    let x0 = if ux > 0.3 {
        cx
    } else if ux < -0.3 {
        cx - w
    } else {
        cx - w / 2.0
    };
    let y1 = if uy > 0.3 {
        cy + TEXT_H_PX
    } else if uy < -0.3 {
        cy
    } else {
        cy + TEXT_H_PX / 2.0
    };
    let b = Box2 {
        x0,
        y0: y1 - TEXT_H_PX,
        x1: x0 + w,
        y1,
    };
    (
        b,
        Placement {
            dx: x0 - x,
            // A baseline a little above the box's bottom (descenders).
            dy: y1 - 1.5 - y,
            leader: r > RINGS_PX[0],
        },
    )
}

/// Above this many markers a label with no free place is left out instead of drawn over others:
/// a plan of thousands of points cannot show every name, and labels piled on labels read as ink.
/// Up to it every label is drawn (small networks keep their look).
pub(crate) const DRAW_EVERY_LABEL_MAX: usize = 200;

/// Place one label per marker (pixel positions `anchors`, texts `texts`), inside `bounds`
/// (x0, y0, x1, y1) where possible. Labels are placed in the given order. `None`: the label has no
/// free place and there are more than [`DRAW_EVERY_LABEL_MAX`] markers, so it is not drawn; there a
/// label is tried on the first ring only (next to its marker, no leader line).
///
/// The boxes placed and the markers are kept in a uniform grid of [`CELL_PX`] cells, so that a
/// candidate is tested against the boxes near it only: near-linear in the number of labels instead of
/// quadratic (26,321 points took 6 s), with the same choices as testing every box.
pub(crate) fn place(
    anchors: &[(f64, f64)],
    texts: &[&str],
    bounds: (f64, f64, f64, f64),
) -> Vec<Option<Placement>> {
    let mut markers = BoxGrid::default();
    for &(x, y) in anchors {
        markers.insert(Box2 {
            x0: x - MARKER_PX,
            y0: y - MARKER_PX,
            x1: x + MARKER_PX,
            y1: y + MARKER_PX,
        });
    }
    // Upper right first (where the labels stood before), then round the clock.
    let directions: Vec<(f64, f64)> = [45.0f64, 0.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
        .iter()
        .map(|deg| {
            let a = deg.to_radians();
            (a.cos(), -a.sin())
        })
        .collect();
    let inside =
        |b: &Box2| b.x0 >= bounds.0 && b.y0 >= bounds.1 && b.x1 <= bounds.2 && b.y1 <= bounds.3;
    let draw_all = anchors.len() <= DRAW_EVERY_LABEL_MAX;
    let mut placed = BoxGrid::default();
    let mut out = Vec::new();
    for (&(x, y), text) in anchors.iter().zip(texts) {
        let w = text_width_px(text);
        let first = candidate(x, y, w, RINGS_PX[0], directions[0]);
        // On a crowded plot only the first ring: a label far out on a leader line among thousands
        // reads as clutter, and the outer rings' candidates were 5/6 of the placement's time.
        let rings = if draw_all {
            &RINGS_PX[..]
        } else {
            &RINGS_PX[..1]
        };
        let free = rings
            .iter()
            .flat_map(|&r| directions.iter().map(move |&u| (r, u)))
            .map(|(r, u)| candidate(x, y, w, r, u))
            .find(|(b, _)| inside(b) && !placed.hits(b) && !markers.hits(b));
        let choice = match free {
            Some(c) => Some(c),
            None if draw_all => Some(first),
            None => None,
        };
        if let Some((b, p)) = choice {
            placed.insert(b.padded(LABEL_GAP_PX));
            out.push(Some(p));
        } else {
            out.push(None);
        }
    }
    out
}

/// Side of a [`BoxGrid`] cell [px]: about a label's size, so that a box spans a few cells.
const CELL_PX: f64 = 24.0;

/// Boxes bucketed by the grid cells they overlap.
#[derive(Default)]
struct BoxGrid {
    boxes: Vec<Box2>,
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl BoxGrid {
    fn cell_range(b: &Box2) -> (std::ops::RangeInclusive<i64>, std::ops::RangeInclusive<i64>) {
        let c = |v: f64| (v / CELL_PX).floor() as i64;
        (c(b.x0)..=c(b.x1), c(b.y0)..=c(b.y1))
    }

    fn insert(&mut self, b: Box2) {
        let k = self.boxes.len();
        self.boxes.push(b);
        let (xs, ys) = Self::cell_range(&b);
        for i in xs {
            for j in ys.clone() {
                self.cells.entry((i, j)).or_default().push(k);
            }
        }
    }

    /// Whether `b` overlaps any box of the grid.
    fn hits(&self, b: &Box2) -> bool {
        let (xs, ys) = Self::cell_range(b);
        xs.into_iter().any(|i| {
            ys.clone().any(|j| {
                self.cells
                    .get(&(i, j))
                    .is_some_and(|ks| ks.iter().any(|&k| self.boxes[k].hits(b)))
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(anchors: &[(f64, f64)], texts: &[&str], p: &[Placement]) -> Vec<Box2> {
        anchors
            .iter()
            .zip(texts)
            .zip(p)
            .map(|((&(x, y), t), p)| {
                let x0 = x + p.dx;
                let y1 = y + p.dy + 1.5;
                Box2 {
                    x0,
                    y0: y1 - TEXT_H_PX,
                    x1: x0 + CHAR_W_PX * t.chars().count() as f64,
                    y1,
                }
            })
            .collect()
    }

    #[test]
    fn close_markers_get_labels_that_do_not_overlap() {
        // Twelve markers 4 px apart in a 4 × 3 cluster, as close points on a plan of tens of
        // metres: more labels than the first ring has room for.
        let anchors: Vec<(f64, f64)> = (0..12)
            .map(|i| (300.0 + 4.0 * (i % 4) as f64, 200.0 + 4.0 * (i / 4) as f64))
            .collect();
        let texts = [
            "1", "2", "3", "4", "5", "6", "7", "8", "10", "11", "12", "13",
        ];
        let p: Vec<Placement> = place(&anchors, &texts, (0.0, 0.0, 760.0, 520.0))
            .into_iter()
            .flatten()
            .collect();
        assert_eq!(p.len(), 12, "a small plot draws every label");
        let b = boxes(&anchors, &texts, &p);
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                assert!(!b[i].hits(&b[j]), "labels {i} and {j} overlap: {p:?}");
            }
        }
        // Nor does any label cover a marker; those moved off the first ring have leader lines.
        for (i, lb) in b.iter().enumerate() {
            for &(x, y) in &anchors {
                let m = Box2 {
                    x0: x - MARKER_PX,
                    y0: y - MARKER_PX,
                    x1: x + MARKER_PX,
                    y1: y + MARKER_PX,
                };
                assert!(!lb.hits(&m), "label {i} covers the marker at {x}: {p:?}");
            }
        }
        assert!(
            p.iter().any(|q| q.leader),
            "the outer rings have leader lines: {p:?}"
        );
    }

    /// The placement of every box tested against every box, as before the grid (O(n²)).
    fn place_brute_force(
        anchors: &[(f64, f64)],
        texts: &[&str],
        bounds: (f64, f64, f64, f64),
    ) -> Vec<Placement> {
        let markers: Vec<Box2> = anchors
            .iter()
            .map(|&(x, y)| Box2 {
                x0: x - MARKER_PX,
                y0: y - MARKER_PX,
                x1: x + MARKER_PX,
                y1: y + MARKER_PX,
            })
            .collect();
        let directions: Vec<(f64, f64)> = [45.0f64, 0.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
            .iter()
            .map(|deg| (deg.to_radians().cos(), -deg.to_radians().sin()))
            .collect();
        let inside =
            |b: &Box2| b.x0 >= bounds.0 && b.y0 >= bounds.1 && b.x1 <= bounds.2 && b.y1 <= bounds.3;
        let mut placed: Vec<Box2> = Vec::new();
        let mut out = Vec::new();
        for (&(x, y), text) in anchors.iter().zip(texts) {
            let w = text_width_px(text);
            let first = candidate(x, y, w, RINGS_PX[0], directions[0]);
            let choice = RINGS_PX
                .iter()
                .flat_map(|&r| directions.iter().map(move |&u| (r, u)))
                .map(|(r, u)| candidate(x, y, w, r, u))
                .find(|(b, _)| {
                    inside(b)
                        && !placed.iter().any(|p| p.hits(b))
                        && !markers.iter().any(|m| m.hits(b))
                })
                .unwrap_or(first);
            placed.push(choice.0.padded(LABEL_GAP_PX));
            out.push(choice.1);
        }
        out
    }

    /// Seeded pseudo-random anchors (SplitMix64), clustered so that many labels compete.
    fn random_anchors(n: usize, seed: u64) -> Vec<(f64, f64)> {
        let mut s = seed;
        let mut next = move || {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| (60.0 + 640.0 * next(), 40.0 + 200.0 * next() * next()))
            .collect()
    }

    #[test]
    fn the_grid_chooses_as_testing_every_box() {
        // Up to DRAW_EVERY_LABEL_MAX markers the placement is the brute-force one, label for label.
        for seed in 0..20 {
            let anchors = random_anchors(DRAW_EVERY_LABEL_MAX, seed);
            let names: Vec<String> = (0..anchors.len())
                .map(|i| format!("{}", i * 7 + 1))
                .collect();
            let texts: Vec<&str> = names.iter().map(String::as_str).collect();
            let bounds = (50.0, 20.0, 740.0, 500.0);
            let grid: Vec<Placement> = place(&anchors, &texts, bounds)
                .into_iter()
                .flatten()
                .collect();
            assert_eq!(
                grid,
                place_brute_force(&anchors, &texts, bounds),
                "seed {seed}"
            );
        }
    }

    #[test]
    fn a_crowded_plot_leaves_out_the_labels_that_have_no_room() {
        // 5000 markers on a 640 × 200 px band: far more labels than room; those drawn never overlap
        // one another.
        let anchors = random_anchors(5000, 7);
        let names: Vec<String> = (0..anchors.len()).map(|i| format!("{}", i + 1)).collect();
        let texts: Vec<&str> = names.iter().map(String::as_str).collect();
        let p = place(&anchors, &texts, (50.0, 20.0, 740.0, 500.0));
        let drawn: Vec<usize> = (0..p.len()).filter(|&i| p[i].is_some()).collect();
        // Markers (10 px boxes) cover most of the band: a few labels find room, most do not.
        assert!(
            !drawn.is_empty() && drawn.len() < anchors.len() / 10,
            "{} drawn",
            drawn.len()
        );
        assert!(
            p.iter().flatten().all(|q| !q.leader),
            "a crowded plot's labels sit next to their markers"
        );
        let kept: Vec<(f64, f64)> = drawn.iter().map(|&i| anchors[i]).collect();
        let kept_texts: Vec<&str> = drawn.iter().map(|&i| texts[i]).collect();
        let kept_p: Vec<Placement> = drawn.iter().filter_map(|&i| p[i]).collect();
        let b = boxes(&kept, &kept_texts, &kept_p);
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                assert!(
                    !b[i].hits(&b[j]),
                    "labels {} and {} overlap",
                    drawn[i],
                    drawn[j]
                );
            }
            // And none covers a marker: every drawn label can be read.
            for &(x, y) in &anchors {
                let m = Box2 {
                    x0: x - MARKER_PX,
                    y0: y - MARKER_PX,
                    x1: x + MARKER_PX,
                    y1: y + MARKER_PX,
                };
                assert!(
                    !b[i].hits(&m),
                    "label {} covers the marker at ({x}, {y})",
                    drawn[i]
                );
            }
        }
    }

    #[test]
    fn a_lone_marker_keeps_the_upper_right() {
        let p = place(&[(100.0, 100.0)], &["7"], (0.0, 0.0, 760.0, 520.0));
        let p = p[0].expect("a lone label has room");
        assert!(p.dx > 0.0 && p.dy < 0.0 && !p.leader);
    }
}
