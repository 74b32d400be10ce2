//! Parameter layout (bundle.md §3, §5.1): which values are unknowns and where they sit.
//!
//! Points are the eliminated set; everything else forms the reduced system, ordered as (3.11): exterior
//! orientation, then camera parameters (IO, lever arm, boresight). Points joined to another unknown point
//! by a terrestrial observation (a distance, an angle, a coordinate difference) cannot be eliminated one
//! by one, so they move into the reduced system after the camera parameters (§3.6; the thesis disabled
//! the reduced normals instead).

use crate::camera::IO_NAMES;
use crate::problem::{Network, Station};

#[derive(Debug, Clone)]
pub struct Layout {
    /// Network point → index among the eliminated unknown points.
    pub(crate) point: Vec<Option<usize>>,
    /// Eliminated unknown point → network point.
    pub unknown_points: Vec<usize>,
    /// Network point → first of its three reduced-system columns, for points that terrestrial
    /// observations join to another unknown point.
    pub reduced_point: Vec<Option<usize>>,
    pub photo_position: Vec<Option<usize>>,
    pub photo_rotation: Vec<Option<usize>>,
    pub interior: Vec<[Option<usize>; 10]>,
    pub lever_arm: Vec<Option<usize>>,
    pub boresight: Vec<Option<usize>>,
    /// First column of each per-session GNSS offset.
    pub gnss_offset: Vec<Option<usize>>,
    /// Size of the reduced system.
    pub n2: usize,
    /// A readable name per reduced unknown ("photo IMG_0042 κ-axis").
    pub names: Vec<String>,
}

impl Layout {
    pub fn new(net: &Network) -> Self {
        let unknown = |j: usize| net.points[j].active && !net.points[j].fixed;
        // Points that share an active terrestrial observation with another unknown point.
        let mut joined = vec![false; net.points.len()];
        for t in net.terrestrial.iter().filter(|t| t.active) {
            let mut points: Vec<usize> = t
                .stations()
                .filter_map(|s| match s {
                    Station::Point(j) if unknown(j) => Some(j),
                    _ => None,
                })
                .collect();
            points.sort_unstable();
            points.dedup();
            if points.len() > 1 {
                for j in points {
                    joined[j] = true;
                }
            }
        }
        let mut point = vec![None; net.points.len()];
        let mut unknown_points = Vec::new();
        for (j, p) in net.points.iter().enumerate() {
            if p.active && !p.fixed && !joined[j] {
                point[j] = Some(unknown_points.len());
                unknown_points.push(j);
            }
        }
        let mut names = Vec::new();
        let next = |names: &mut Vec<String>, labels: &[String]| {
            let at = names.len();
            names.extend(labels.iter().cloned());
            Some(at)
        };
        let mut photo_position = vec![None; net.photos.len()];
        let mut photo_rotation = vec![None; net.photos.len()];
        for (i, ph) in net.photos.iter().enumerate() {
            if ph.active {
                let id = &ph.id;
                photo_position[i] = next(
                    &mut names,
                    &["X", "Y", "Z"].map(|a| format!("photo {id} position {a}")),
                );
                photo_rotation[i] = next(
                    &mut names,
                    &["x", "y", "z"].map(|a| format!("photo {id} rotation about {a}")),
                );
            }
        }
        let mut interior = vec![[None; 10]; net.cameras.len()];
        let mut lever_arm = vec![None; net.cameras.len()];
        let mut boresight = vec![None; net.cameras.len()];
        for (c, cam) in net.cameras.iter().enumerate() {
            for k in 0..10 {
                if cam.estimate_interior[k] {
                    interior[c][k] =
                        next(&mut names, &[format!("camera {} {}", cam.id, IO_NAMES[k])]);
                }
            }
            if cam.estimate_lever_arm {
                lever_arm[c] = next(
                    &mut names,
                    &["x", "y", "z"].map(|a| format!("camera {} lever arm {a}", cam.id)),
                );
            }
            if cam.estimate_boresight {
                boresight[c] = next(
                    &mut names,
                    &["x", "y", "z"].map(|a| format!("camera {} boresight about {a}", cam.id)),
                );
            }
        }
        let gnss_offset = net
            .gnss_offsets
            .iter()
            .map(|o| {
                next(
                    &mut names,
                    &["X", "Y", "Z"].map(|a| format!("GNSS offset of {} {a}", o.id)),
                )
            })
            .collect();
        let mut reduced_point = vec![None; net.points.len()];
        for (j, p) in net.points.iter().enumerate() {
            if joined[j] {
                reduced_point[j] = next(
                    &mut names,
                    &["X", "Y", "Z"].map(|a| format!("point {} {a}", p.id)),
                );
            }
        }
        Layout {
            point,
            unknown_points,
            reduced_point,
            photo_position,
            photo_rotation,
            interior,
            lever_arm,
            boresight,
            gnss_offset,
            n2: names.len(),
            names,
        }
    }

    pub(crate) fn n_unknowns(&self) -> usize {
        3 * self.unknown_points.len() + self.n2
    }

    /// Every unknown point: (network point, where it sits).
    pub fn point_unknowns(&self) -> impl Iterator<Item = (usize, PointUnknown)> + '_ {
        let eliminated = self
            .unknown_points
            .iter()
            .enumerate()
            .map(|(u, &j)| (j, PointUnknown::Eliminated(u)));
        let reduced = self
            .reduced_point
            .iter()
            .enumerate()
            .filter_map(|(j, c)| c.map(|c| (j, PointUnknown::Reduced(c))));
        eliminated.chain(reduced)
    }
}

/// Where an unknown point's three unknowns are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointUnknown {
    /// Index among the eliminated points.
    Eliminated(usize),
    /// First reduced-system column.
    Reduced(usize),
}
