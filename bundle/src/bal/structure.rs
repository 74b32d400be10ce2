//! What a BAL problem needs to be solvable beyond BAL's own gauge freedom (bundle.md §9).
//! BAL fixes no datum: the seven similarity degrees of freedom of the whole block are left to
//! the damping, as Ceres leaves them. Anything else undetermined is refused before the solve, naming
//! the camera or point, because the damping would hide it: a point in one camera only moves along its
//! ray, a camera with fewer than 5 observations has fewer equations than its 9 parameters, and two
//! groups of cameras that share no point each have a gauge of their own.

/// The least observations of one camera: 2 equations each for its 9 parameters.
const CAMERA_MIN_OBSERVATIONS: usize = 5;

/// Why a BAL problem cannot be adjusted as one block. Camera and point numbers are the file's indices
/// (from 0).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BalStructureError {
    #[error(
        "point {point} is seen by {cameras} camera(s): intersecting a point needs at least 2 cameras (remove the point or observe it from another camera)"
    )]
    Point { point: usize, cameras: usize },
    #[error(
        "camera {camera} has {observations} observation(s): its 9 parameters need at least {CAMERA_MIN_OBSERVATIONS} (2 equations each)"
    )]
    Camera { camera: usize, observations: usize },
    #[error(
        "camera {camera} shares no point, directly or through other cameras, with camera 0: the cameras fall into {groups} groups that are not tied together (the largest has {largest} cameras, camera {camera}'s {size}); adjust each group on its own or add points seen from both"
    )]
    Disconnected {
        camera: usize,
        groups: usize,
        largest: usize,
        size: usize,
    },
}

/// The first structural defect of `p`: points by index, then cameras, then connection.
pub fn check_structure(p: &super::BalProblem) -> Result<(), BalStructureError> {
    let nc = p.cameras.len();
    // Per point, the first camera seen and whether a second one was.
    let mut first: Vec<Option<usize>> = vec![None; p.points.len()];
    let mut second = vec![false; p.points.len()];
    let mut per_camera = vec![0usize; nc];
    let mut groups = Groups::new(nc);
    for o in &p.observations {
        per_camera[o.camera] += 1;
        match first[o.point] {
            None => first[o.point] = Some(o.camera),
            Some(c) if c != o.camera => {
                second[o.point] = true;
                groups.join(c, o.camera);
            }
            Some(_) => {}
        }
    }
    if let Some(point) = second.iter().position(|&s| !s) {
        let cameras = usize::from(first[point].is_some());
        return Err(BalStructureError::Point { point, cameras });
    }
    if let Some(camera) = per_camera.iter().position(|&k| k < CAMERA_MIN_OBSERVATIONS) {
        let observations = per_camera[camera];
        return Err(BalStructureError::Camera {
            camera,
            observations,
        });
    }
    let root = groups.find(0);
    if let Some(camera) = (0..nc).find(|&c| groups.find(c) != root) {
        let mut sizes = vec![0usize; nc];
        for c in 0..nc {
            sizes[groups.find(c)] += 1;
        }
        return Err(BalStructureError::Disconnected {
            camera,
            groups: sizes.iter().filter(|&&s| s > 0).count(),
            largest: sizes.iter().copied().max().unwrap_or(0),
            size: sizes[groups.find(camera)],
        });
    }
    Ok(())
}

/// Union–find of cameras tied by common points (path halving).
struct Groups(Vec<usize>);

impl Groups {
    fn new(n: usize) -> Groups {
        Groups((0..n).collect())
    }

    fn find(&mut self, mut a: usize) -> usize {
        while self.0[a] != a {
            self.0[a] = self.0[self.0[a]];
            a = self.0[a];
        }
        a
    }

    fn join(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        self.0[ra.max(rb)] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bal::{BalObservation, BalProblem};

    /// `nc` cameras; each listed point is seen by the listed cameras.
    fn problem(nc: usize, points: &[&[usize]]) -> BalProblem {
        let observations = points
            .iter()
            .enumerate()
            .flat_map(|(j, cams)| {
                cams.iter().map(move |&c| BalObservation {
                    camera: c,
                    point: j,
                    xy: [0.0, 0.0],
                })
            })
            .collect();
        BalProblem {
            cameras: vec![[0.0; 9]; nc],
            points: vec![[0.0; 3]; points.len()],
            observations,
        }
    }

    #[test]
    fn a_connected_block_passes() {
        let p = problem(
            3,
            &[
                &[0, 1],
                &[1, 2],
                &[0, 2],
                &[0, 1, 2],
                &[0, 1, 2],
                &[0, 1, 2],
            ],
        );
        assert_eq!(check_structure(&p), Ok(()));
    }

    #[test]
    fn refusals_name_the_point_or_camera() {
        let ok: &[usize] = &[0, 1, 2];
        let p = problem(3, &[ok, ok, ok, &[1], ok, ok]);
        assert_eq!(
            check_structure(&p).expect_err("one camera").to_string(),
            "point 3 is seen by 1 camera(s): intersecting a point needs at least 2 cameras (remove the point or observe it from another camera)"
        );
        // Seen twice, but by one camera.
        let p = problem(3, &[ok, &[2, 2], ok, ok, ok, ok]);
        assert_eq!(
            check_structure(&p).expect_err("one camera"),
            BalStructureError::Point {
                point: 1,
                cameras: 1
            }
        );
        let p = problem(3, &[ok, &[], ok, ok, ok, ok]);
        assert!(
            check_structure(&p)
                .expect_err("no camera")
                .to_string()
                .starts_with("point 1 is seen by 0 camera(s)")
        );
        let p = problem(4, &[ok, ok, ok, ok, ok]);
        assert_eq!(
            check_structure(&p)
                .expect_err("camera 3 unseen")
                .to_string(),
            "camera 3 has 0 observation(s): its 9 parameters need at least 5 (2 equations each)"
        );
        let p = problem(
            3,
            &[&[0, 1], &[0, 1], &[0, 1], &[0, 1], &[0, 1, 2], &[0, 1]],
        );
        assert_eq!(
            check_structure(&p)
                .expect_err("camera 2 in one point")
                .to_string(),
            "camera 2 has 1 observation(s): its 9 parameters need at least 5 (2 equations each)"
        );
    }

    #[test]
    fn two_groups_without_a_common_point_are_refused() {
        let a: &[usize] = &[0, 1, 2];
        let b: &[usize] = &[3, 4];
        let p = problem(5, &[a, b, a, b, a, b, a, b, a, b]);
        assert_eq!(
            check_structure(&p).expect_err("two groups").to_string(),
            "camera 3 shares no point, directly or through other cameras, with camera 0: the cameras fall into 2 groups that are not tied together (the largest has 3 cameras, camera 3's 2); adjust each group on its own or add points seen from both"
        );
    }
}
