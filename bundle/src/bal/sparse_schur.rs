//! The reduced camera system of a BAL problem on its block pattern (bundle.md §5.2–5.3):
//! `S = U − Σ_j W_j V_j⁻¹ W_jᵀ` couples two cameras only when they see a common point, so it is
//! kept as 9×9 blocks of those camera pairs alone and factorised by faer's supernodal LLᵀ (AMD
//! order). The pattern and its symbolic analysis are made once per problem; every LM step only
//! refills the values. Memory is O(non-zero blocks): no 9n × 9n buffer anywhere, which is what
//! made the dense path grow as n² in memory and n³ in time.

use std::sync::{Arc, Mutex};

use super::model::Linearised;
use super::workers::{WorkerFailure, Workers};
use crate::solver::lm::scaled_damping_diagonal;
use crate::solver::sparse::{Factor, Pattern, SparseSym, SymbolicCache};

/// Block size: the 9 BAL camera parameters.
const B: usize = 9;
const BB: usize = B * B;

/// The camera-pair blocks of S and the symbolic analysis of their scalar pattern.
pub(crate) struct CameraBlocks {
    nc: usize,
    /// Block column `cb` holds the cameras `rows[ptr[cb]..ptr[cb + 1]]` (sorted, ≥ cb, cb first).
    ptr: Vec<usize>,
    rows: Vec<usize>,
    pattern: Arc<Pattern>,
    cache: Mutex<SymbolicCache>,
}

/// The blocks of one LM step's elimination (see [`CameraBlocks::solve`]).
pub(crate) struct Elimination<'a> {
    /// Camera of each observation, in the point-major order of the elimination.
    pub(crate) camera_of: &'a [usize],
    /// Observations of point j: `point_start[j]..point_start[j + 1]`.
    pub(crate) point_start: &'a [usize],
    /// Per observation its Jacobians (for `W = JcᵀJp`); per point the damped `V⁻¹` and `Σ Jpᵀr`.
    pub(crate) lin: &'a [Linearised],
    pub(crate) vinv: &'a [[f64; 9]],
    pub(crate) gp: &'a [[f64; 3]],
    /// Per camera `U = Σ JcᵀJc` and `Σ Jcᵀr`.
    pub(crate) u: &'a [[f64; 81]],
    pub(crate) gc: &'a [[f64; 9]],
    pub(crate) mu: f64,
}

impl CameraBlocks {
    /// The pattern of S: every pair of cameras that observe one point, plus the diagonal.
    pub(crate) fn new(nc: usize, camera_of: &[usize], point_start: &[usize]) -> CameraBlocks {
        let mut below: Vec<Vec<usize>> = (0..nc).map(|c| vec![c]).collect();
        let mut cams: Vec<usize> = Vec::new();
        for j in 0..point_start.len().saturating_sub(1) {
            cams.clear();
            cams.extend_from_slice(&camera_of[point_start[j]..point_start[j + 1]]);
            cams.sort_unstable();
            cams.dedup();
            for (x, &cb) in cams.iter().enumerate() {
                below[cb].extend_from_slice(&cams[x + 1..]);
            }
        }
        let mut ptr = Vec::with_capacity(nc + 1);
        let mut rows = Vec::new();
        ptr.push(0);
        for mut b in below {
            b.sort_unstable();
            b.dedup();
            rows.extend_from_slice(&b);
            ptr.push(rows.len());
        }
        let pattern = Arc::new(Pattern::from_blocks(B, &ptr, &rows));
        CameraBlocks {
            nc,
            ptr,
            rows,
            pattern,
            cache: Mutex::new(SymbolicCache::default()),
        }
    }

    /// Non-zero 9×9 blocks in the lower triangle of S (the diagonal included).
    pub(crate) fn blocks(&self) -> usize {
        self.rows.len()
    }

    /// Index of block (ca, cb), ca ≥ cb, in the block arrays.
    fn index(&self, ca: usize, cb: usize) -> Option<usize> {
        let rows = &self.rows[self.ptr[cb]..self.ptr[cb + 1]];
        rows.binary_search(&ca).ok().map(|i| self.ptr[cb] + i)
    }

    /// Form S and its right side on the blocks, factorise, and return δc (9 per camera).
    /// `Ok(None)`: S is not positive definite (the step is rejected and μ raised).
    pub(crate) fn solve(
        &self,
        e: &Elimination<'_>,
        workers: Workers,
    ) -> Result<Option<Vec<f64>>, WorkerFailure> {
        let np = e.point_start.len().saturating_sub(1);
        let chunk = np.div_ceil(workers.threads.max(1));
        let mut parts = workers
            .map(|k| self.eliminate(e, (k * chunk).min(np)..((k + 1) * chunk).min(np)))?
            .into_iter();
        let Some((mut blocks, mut rhs)) = parts.next() else {
            return Ok(None);
        };
        for (b2, r2) in parts {
            blocks.iter_mut().zip(&b2).for_each(|(a, b)| *a += b);
            rhs.iter_mut().zip(&r2).for_each(|(a, b)| *a += b);
        }
        for c in 0..self.nc {
            let Some(d) = self.index(c, c) else {
                return Ok(None);
            };
            let block = &mut blocks[d * BB..(d + 1) * BB];
            let u = &e.u[c];
            for (x, v) in block.iter_mut().zip(u) {
                *x += v;
            }
            for r in 0..B {
                block[r * B + r] += e.mu * scaled_damping_diagonal(u[r * (B + 1)]);
                rhs[c * B + r] -= e.gc[c][r];
            }
        }
        let values = self.scatter(&blocks);
        let matrix = SparseSym {
            pattern: self.pattern.clone(),
            values,
        };
        let factor = {
            let mut cache = self
                .cache
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            Factor::new(matrix, &mut cache)
        };
        let Ok(factor) = factor else {
            return Ok(None);
        };
        factor.solve_in_place(&mut rhs, 1);
        Ok(Some(rhs))
    }

    /// `−Σ_j W_j V_j⁻¹ W_jᵀ` and `Σ_j W_j V_j⁻¹ g_j` of the points in `range`, on the blocks.
    fn eliminate(
        &self,
        e: &Elimination<'_>,
        range: std::ops::Range<usize>,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut blocks = vec![0.0; self.blocks() * BB];
        let mut rhs = vec![0.0; self.nc * B];
        let mut y: Vec<[f64; 27]> = Vec::new();
        let mut ws: Vec<[f64; 27]> = Vec::new();
        for j in range {
            let (a0, a1) = (e.point_start[j], e.point_start[j + 1]);
            let vi = &e.vinv[j];
            let g = &e.gp[j];
            y.clear();
            ws.clear();
            ws.extend(e.lin[a0..a1].iter().map(Linearised::w));
            for a in a0..a1 {
                let w = &ws[a - a0];
                let ya: [f64; 27] = std::array::from_fn(|k| {
                    let (r, c) = (k / 3, k % 3);
                    w[r * 3] * vi[c] + w[r * 3 + 1] * vi[3 + c] + w[r * 3 + 2] * vi[6 + c]
                });
                let ca = e.camera_of[a];
                for r in 0..B {
                    rhs[ca * B + r] +=
                        ya[r * 3] * g[0] + ya[r * 3 + 1] * g[1] + ya[r * 3 + 2] * g[2];
                }
                y.push(ya);
            }
            for a in a0..a1 {
                let ca = e.camera_of[a];
                let ya = &y[a - a0];
                for b in a0..=a {
                    let cb = e.camera_of[b];
                    // Observations are sorted by camera within a point, so ca ≥ cb.
                    let Some(id) = self.index(ca, cb) else {
                        continue;
                    };
                    let block = &mut blocks[id * BB..(id + 1) * BB];
                    subtract_product(block, ya, &ws[b - a0]);
                    if ca == cb && a != b {
                        // Two observations of one point in one camera: the transposed pair too.
                        subtract_product(block, &y[b - a0], &ws[a - a0]);
                    }
                }
            }
        }
        (blocks, rhs)
    }

    /// The block values in the order of the scalar pattern ([`Pattern::from_blocks`]).
    fn scatter(&self, blocks: &[f64]) -> Vec<f64> {
        let mut values = Vec::with_capacity(self.pattern.nnz());
        for cb in 0..self.nc {
            let ids = self.ptr[cb]..self.ptr[cb + 1];
            for q in 0..B {
                for id in ids.clone() {
                    let block = &blocks[id * BB..(id + 1) * BB];
                    let first = if self.rows[id] == cb { q } else { 0 };
                    values.extend((first..B).map(|r| block[r * B + q]));
                }
            }
        }
        values
    }
}

/// `block −= y wᵀ` for 9×3 `y` and `w` (row-major): block (r, c) −= Σ_t y[r, t] w[c, t].
#[inline]
fn subtract_product(block: &mut [f64], y: &[f64; 27], w: &[f64; 27]) {
    for r in 0..B {
        let (y0, y1, y2) = (y[r * 3], y[r * 3 + 1], y[r * 3 + 2]);
        let row = &mut block[r * B..r * B + B];
        for (c, x) in row.iter_mut().enumerate() {
            *x -= y0 * w[c * 3] + y1 * w[c * 3 + 1] + y2 * w[c * 3 + 2];
        }
    }
}
