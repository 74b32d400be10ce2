//! Why a solve stopped: one type for the photogrammetric adjustment (`adjust`) and BAL mode (`bal`), as
//! Ceres Solver keeps the termination in its one `Solver::Summary` for every problem (bundle.md §5.5,
//! §9).

/// How the iterations ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Termination {
    /// Converged, with the criterion that stopped it ("function tolerance", "steps below the step
    /// tolerance", …).
    Converged(&'static str),
    /// The iteration limit was reached first.
    NoConvergence,
    /// The solve could not go on (a non-finite cost, a collapsed trust region, a lost worker).
    Failed(String),
}

impl Termination {
    /// The machine-readable name (summary.json, `bal --json`): `converged`, `no_convergence`, `failed`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Termination::Converged(_) => "converged",
            Termination::NoConvergence => "no_convergence",
            Termination::Failed(_) => "failed",
        }
    }

    /// In words, for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            Termination::Converged(_) => "converged",
            Termination::NoConvergence => "did not converge",
            Termination::Failed(_) => "failed",
        }
    }

    pub fn is_converged(&self) -> bool {
        matches!(self, Termination::Converged(_))
    }
}

impl serde::Serialize for Termination {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}
