//! The assembly plan of the normals (bundle.md §5.1–5.3): everything that depends only on which
//! unknowns each observation row touches, not on the values. That is the reduced columns each point
//! couples to (N12's columns), the pattern of S on the sparse path and, for every row and every point,
//! the position in the values array of each product it adds. One [`Layout`](crate::bundle::params::Layout)
//! gives the same rows in every iteration, so a solve builds the plan once and every assembly and
//! every reduction fills by these positions: no pattern rebuilt and compared, no binary search per
//! scalar (issue 14).

use std::sync::Arc;

use super::normals::Storage;
use super::sparse::Pattern;
use crate::bundle::observations::Row;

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
