//! The assembly plan of the normals (bundle.md §5.1–5.3): everything that depends only on which
//! unknowns each observation row touches, not on the values. That is the reduced columns each point
//! couples to (N12's columns), the pattern of S on the sparse path and, for every row and every point,
//! the position in the values array of each product it adds. One [`Layout`](crate::params::Layout)
//! gives the same rows in every iteration, so a solve builds the plan once and every assembly and
//! every reduction fills by these positions: no pattern rebuilt and compared, no binary search per
//! scalar.

use std::sync::Arc;

use super::sparse::Pattern;
use crate::observations::Row;

/// How N22 and S are stored and factorised: the path a solve took.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Storage {
    Dense,
    Sparse,
}

impl Storage {
    pub fn as_str(self) -> &'static str {
        match self {
            Storage::Dense => "dense",
            Storage::Sparse => "sparse",
        }
    }
}

/// The structure of one set of rows and where each of their products goes.
#[derive(Debug)]
pub(crate) struct Plan {
    pub(crate) np: usize,
    pub(crate) n2: usize,
    pub(crate) storage: Storage,
    /// The rows the plan was made for: point and columns of each (to check that new rows fit).
    row_point: Vec<Option<usize>>,
    row_ptr: Vec<usize>,
    row_cols: Vec<usize>,
    /// Per point, its reduced columns in order of first appearance in the rows.
    pub(crate) n12_cols: Vec<Vec<usize>>,
    /// Per row column (indexed like `row_cols`): its index among its point's `n12_cols`.
    row_n12: Vec<usize>,
    /// Sparse path: the pattern of S (lower triangle).
    pub(crate) pattern: Option<Arc<Pattern>>,
    /// Sparse path, per row: the positions of the pairs (x, y) of its columns with
    /// `cols[y] ≥ cols[x]`, x-major; `row_pos_ptr[i]..row_pos_ptr[i + 1]` for row i.
    row_pos_ptr: Vec<usize>,
    row_pos: Vec<usize>,
    /// Sparse path, per point in order: the positions of the pairs (x, z) of its `n12_cols` with
    /// `cols[z] ≥ cols[x]`, x-major (the order of the elimination in `Normals::reduce`).
    pub(crate) point_pos: Vec<usize>,
}

impl Plan {
    /// The plan of `rows` for `np` unknown points and `n2` reduced unknowns stored as `storage`.
    pub(crate) fn new(rows: &[Row], np: usize, n2: usize, storage: Storage) -> Plan {
        let mut row_ptr = Vec::with_capacity(rows.len() + 1);
        let mut row_cols = Vec::new();
        let mut row_n12 = Vec::new();
        let mut n12_cols: Vec<Vec<usize>> = vec![Vec::new(); np];
        row_ptr.push(0);
        for row in rows {
            row_cols.extend_from_slice(&row.cols);
            row_ptr.push(row_cols.len());
            let Some(j) = row.point else {
                row_n12.extend(std::iter::repeat_n(usize::MAX, row.cols.len()));
                continue;
            };
            for &c in &row.cols {
                let cols = &mut n12_cols[j];
                let at = cols.iter().position(|&e| e == c).unwrap_or_else(|| {
                    cols.push(c);
                    cols.len() - 1
                });
                row_n12.push(at);
            }
        }
        let mut plan = Plan {
            np,
            n2,
            storage,
            row_point: rows.iter().map(|r| r.point).collect(),
            row_ptr,
            row_cols,
            n12_cols,
            row_n12,
            pattern: None,
            row_pos_ptr: Vec::new(),
            row_pos: Vec::new(),
            point_pos: Vec::new(),
        };
        if storage == Storage::Sparse {
            plan.place_sparse(rows);
        }
        plan
    }

    /// The pattern of S (N22's pairs within a row and the elimination's fill, pairs within a point's
    /// columns, §5.2) and the positions of every row's and every point's pairs in it.
    fn place_sparse(&mut self, rows: &[Row]) {
        let sets = rows
            .iter()
            .map(|r| r.cols.as_slice())
            .chain(self.n12_cols.iter().map(Vec::as_slice));
        let pattern = Pattern::new(self.n2, sets);
        let at = |r: usize, c: usize| {
            pattern
                .position(r, c)
                .expect("the pattern holds every pair of columns one row or point couples")
        };
        self.row_pos_ptr.push(0);
        for row in rows {
            for &c in &row.cols {
                for &d in row.cols.iter().filter(|&&d| d >= c) {
                    self.row_pos.push(at(d, c));
                }
            }
            self.row_pos_ptr.push(self.row_pos.len());
        }
        for cols in &self.n12_cols {
            for &c in cols {
                for &d in cols.iter().filter(|&&d| d >= c) {
                    self.point_pos.push(at(d, c));
                }
            }
        }
        self.pattern = Some(Arc::new(pattern));
    }

    /// Whether `rows` have the structure this plan was made for (same points and columns, in order):
    /// a linearisation can drop a row (a ray behind its camera), and then the plan is made anew.
    pub(crate) fn fits(&self, rows: &[Row], np: usize, n2: usize, storage: Storage) -> bool {
        (self.np, self.n2, self.storage) == (np, n2, storage)
            && rows.len() == self.row_point.len()
            && rows.iter().enumerate().all(|(i, r)| {
                r.point == self.row_point[i]
                    && r.cols[..] == self.row_cols[self.row_ptr[i]..self.row_ptr[i + 1]]
            })
    }

    /// Row i's columns' indices among its point's `n12_cols`.
    pub(crate) fn row_n12(&self, i: usize) -> &[usize] {
        &self.row_n12[self.row_ptr[i]..self.row_ptr[i + 1]]
    }

    /// Row i's pair positions (sparse path).
    pub(crate) fn row_pos(&self, i: usize) -> &[usize] {
        &self.row_pos[self.row_pos_ptr[i]..self.row_pos_ptr[i + 1]]
    }
}

/// The plan for `rows`: `previous` when they fit it, else a new one.
pub(crate) fn reuse_or_new(
    previous: Option<Arc<Plan>>,
    rows: &[Row],
    np: usize,
    n2: usize,
    storage: Storage,
) -> Arc<Plan> {
    match previous {
        Some(p) if p.fits(rows, np, n2, storage) => p,
        _ => Arc::new(Plan::new(rows, np, n2, storage)),
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix3;

    use super::*;
    use crate::observations::Kind;

    /// An image-like row of point `point` on the reduced columns `first..first + 3` and `extra`.
    fn row(k: usize, point: Option<usize>, first: usize, extra: usize) -> Row {
        let mut r =
            Row::with_components(Kind::Image(k), &Matrix3::identity(), [true, true, false], 2)
                .expect("positive definite");
        r.point = point;
        r.add_block(first, &Matrix3::identity(), 3);
        r.add_block(extra, &Matrix3::identity(), 1);
        r
    }

    #[test]
    fn positions_are_the_patterns_and_a_changed_structure_makes_a_new_plan() {
        let rows = vec![
            row(0, Some(0), 0, 9),
            row(1, Some(0), 3, 9),
            row(2, None, 6, 9),
        ];
        let plan = reuse_or_new(None, &rows, 1, 10, Storage::Sparse);
        let pattern = plan.pattern.clone().expect("sparse");
        // Row 1: columns 3, 4, 5, 9; the pairs with d ≥ c, x-major.
        let want: Vec<usize> = [(3, 3), (4, 3), (5, 3), (9, 3), (4, 4), (5, 4), (9, 4)]
            .into_iter()
            .chain([(5, 5), (9, 5), (9, 9)])
            .map(|(d, c)| pattern.position(d, c).expect("on the pattern"))
            .collect();
        assert_eq!(plan.row_pos(1), &want[..]);
        // Point 0 couples columns 0-5 and 9 (first appearance order), so (5, 0) is fill.
        assert_eq!(plan.n12_cols[0], vec![0, 1, 2, 9, 3, 4, 5]);
        assert_eq!(plan.row_n12(1), &[4, 5, 6, 3]);
        assert!(pattern.position(5, 0).is_some() && pattern.position(8, 0).is_none());
        assert_eq!(plan.point_pos.len(), 7 * 8 / 2);
        // The same structure keeps the plan; a dropped row or a row of another point does not.
        assert!(Arc::ptr_eq(
            &plan,
            &reuse_or_new(Some(plan.clone()), &rows, 1, 10, Storage::Sparse)
        ));
        let fewer = reuse_or_new(Some(plan.clone()), &rows[..2], 1, 10, Storage::Sparse);
        assert!(!Arc::ptr_eq(&plan, &fewer));
        let mut other = rows.clone();
        other[2].point = Some(0);
        assert!(!plan.fits(&other, 1, 10, Storage::Sparse));
        assert!(!plan.fits(&rows, 1, 10, Storage::Dense));
    }
}
