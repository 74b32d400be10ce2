//! Levenberg–Marquardt trust-region strategy (bundle.md §5.4), as Ceres Solver's LM: the damped system is
//! `(N + μD)δ = −u` with `D = clamp(diag N, 1e-6, 1e32)` and `μ = 1/radius`.

/// Minimum and maximum of the LM diagonal (§5.4).
pub(crate) const MIN_DIAGONAL: f64 = 1e-6;
pub(crate) const MAX_DIAGONAL: f64 = 1e32;

/// `D_ii` for a normal-matrix diagonal entry.
#[inline]
pub(crate) fn damping_diagonal(n_ii: f64) -> f64 {
    n_ii.clamp(MIN_DIAGONAL, MAX_DIAGONAL)
}

/// `D_ii` as Ceres Solver forms it: on the Jacobi-scaled Jacobian (column scale `1/(1 + ‖J_i‖)`), clamped
/// there, and mapped back to the unscaled variables. It differs from [`damping_diagonal`] only for columns
/// with `‖J_i‖ ≲ 1e-3`.
#[inline]
pub(crate) fn scaled_damping_diagonal(n_ii: f64) -> f64 {
    let s = 1.0 + n_ii.max(0.0).sqrt();
    (n_ii / (s * s)).clamp(MIN_DIAGONAL, MAX_DIAGONAL) * s * s
}

/// Which iteration the solver runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    LevenbergMarquardt,
    /// μ = 0: the thesis' own iteration.
    GaussNewton,
}

/// Trust-region radius bookkeeping.
#[derive(Debug, Clone)]
pub(crate) struct TrustRegion {
    radius: f64,
    decrease_factor: f64,
    method: Method,
}

/// The gain ratio above which a step is accepted (§5.4).
pub(crate) const MIN_RELATIVE_DECREASE: f64 = 1e-3;
const MAX_RADIUS: f64 = 1e16;

impl TrustRegion {
    pub(crate) fn new(method: Method) -> Self {
        TrustRegion {
            radius: 1e4,
            decrease_factor: 2.0,
            method,
        }
    }

    /// μ for the next solve.
    pub(crate) fn mu(&self) -> f64 {
        match self.method {
            Method::LevenbergMarquardt => 1.0 / self.radius,
            Method::GaussNewton => 0.0,
        }
    }

    pub(crate) fn radius(&self) -> f64 {
        self.radius
    }

    /// Gain ratio ρ = actual / predicted decrease; whether the step is accepted.
    pub(crate) fn accepts(&self, cost: f64, new_cost: f64, model_decrease: f64) -> bool {
        if !new_cost.is_finite() {
            return false;
        }
        if self.method == Method::GaussNewton {
            return true;
        }
        model_decrease > 0.0 && (cost - new_cost) / model_decrease > MIN_RELATIVE_DECREASE
    }

    /// Grow the region after an accepted step with gain ratio ρ.
    pub(crate) fn step_succeeded(&mut self, rho: f64) {
        let t = 2.0 * rho - 1.0;
        self.radius = (self.radius / (1.0f64 / 3.0).max(1.0 - t * t * t)).min(MAX_RADIUS);
        self.decrease_factor = 2.0;
    }

    /// Shrink the region after a rejected (or failed) step.
    pub(crate) fn step_failed(&mut self) {
        self.radius /= self.decrease_factor;
        self.decrease_factor *= 2.0;
    }

    /// The region has collapsed: no step can make progress.
    pub(crate) fn collapsed(&self) -> bool {
        self.radius < 1e-32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radius_follows_ceres_rules() {
        let mut t = TrustRegion::new(Method::LevenbergMarquardt);
        assert_eq!(t.mu(), 1e-4);
        t.step_succeeded(1.0); // (2ρ−1)³ = 1 → max(1/3, 0): radius ×3
        assert!((t.radius() - 3e4).abs() < 1e-9);
        t.step_failed();
        t.step_failed();
        assert!((t.radius() - 3e4 / 8.0).abs() < 1e-9);
        assert!(t.accepts(10.0, 9.0, 1.0));
        assert!(!t.accepts(10.0, 9.9999, 100.0));
    }
}
