//! The dense problem type (qpsolvers convention), its solution, status and errors.

use thiserror::Error;

/// Sizes of a QP: `n` variables, `m_ineq` rows of `G x <= h`, `m_eq` rows of `A x = b`.
/// Box bounds `lb <= x <= ub` are always available (one pair per variable).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QpDims {
    /// Number of variables.
    pub n: usize,
    /// Number of inequality rows in `G x <= h`.
    pub m_ineq: usize,
    /// Number of equality rows in `A x = b`.
    pub m_eq: usize,
}

/// A borrowed dense matrix stored row-major: entry `(i, j)` is `data[i * ncols + j]`.
#[derive(Debug, Clone, Copy)]
pub struct RowMajor<'a> {
    data: &'a [f64],
    nrows: usize,
    ncols: usize,
}

impl<'a> RowMajor<'a> {
    /// Views `data` as an `nrows x ncols` row-major matrix.
    ///
    /// # Errors
    /// [`QpError::Dimension`] when `data.len() != nrows * ncols`; `what` names the matrix.
    pub fn new(
        what: &'static str,
        data: &'a [f64],
        nrows: usize,
        ncols: usize,
    ) -> Result<Self, QpError> {
        let expected = nrows.checked_mul(ncols).ok_or(QpError::Dimension {
            what,
            expected: usize::MAX,
            got: data.len(),
        })?;
        if data.len() != expected {
            return Err(QpError::Dimension {
                what,
                expected,
                got: data.len(),
            });
        }
        Ok(Self { data, nrows, ncols })
    }

    /// An empty `0 x ncols` matrix (no rows).
    pub fn empty(ncols: usize) -> Self {
        Self {
            data: &[],
            nrows: 0,
            ncols,
        }
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// The whole storage, row-major.
    pub fn as_slice(&self) -> &'a [f64] {
        self.data
    }

    /// Row `i` as a slice of length `ncols`. Panics if `i >= nrows` (an internal indexing bug, not user input).
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.ncols..(i + 1) * self.ncols]
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.ncols + j]
    }
}

/// A borrowed convex QP in the qpsolvers convention:
///
/// ```text
/// minimize 1/2 x'Px + q'x   subject to   G x <= h,   A x = b,   lb <= x <= ub
/// ```
///
/// `P` is `n x n` symmetric, `G` is `m_ineq x n`, `A` is `m_eq x n`. Missing bounds are `None`;
/// an infinite entry of `lb` / `ub` means that side is unbounded.
#[derive(Debug, Clone, Copy)]
pub struct QpRef<'a> {
    /// Hessian `P` (`n x n`, symmetric).
    pub p: RowMajor<'a>,
    /// Linear cost `q` (length `n`).
    pub q: &'a [f64],
    /// Inequality matrix `G` (`m_ineq x n`).
    pub g: RowMajor<'a>,
    /// Inequality right-hand side `h` (length `m_ineq`).
    pub h: &'a [f64],
    /// Equality matrix `A` (`m_eq x n`).
    pub a: RowMajor<'a>,
    /// Equality right-hand side `b` (length `m_eq`).
    pub b: &'a [f64],
    /// Lower bounds (length `n`), `-inf` entries unbounded.
    pub lb: Option<&'a [f64]>,
    /// Upper bounds (length `n`), `+inf` entries unbounded.
    pub ub: Option<&'a [f64]>,
}

impl QpRef<'_> {
    /// The dimensions this problem's matrices have (`P`'s rows, `G`'s rows, `A`'s rows).
    pub fn dims(&self) -> QpDims {
        QpDims {
            n: self.p.nrows(),
            m_ineq: self.g.nrows(),
            m_eq: self.a.nrows(),
        }
    }

    /// The cost `1/2 x'Px + q'x` at `x` (length `n`).
    pub fn objective(&self, x: &[f64]) -> f64 {
        let mut total = 0.0;
        for (i, &xi) in x.iter().enumerate() {
            let px: f64 = self.p.row(i).iter().zip(x).map(|(pij, xj)| pij * xj).sum();
            total += xi * (0.5 * px + self.q[i]);
        }
        total
    }
}

/// What a solver found. An outcome, not an error: every value comes back inside `Ok(QpInfo)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum QpStatus {
    /// A KKT point within the backend's tolerances; `x` is the minimiser.
    Optimal,
    /// The constraints admit no point (for example contradictory hard rows).
    Infeasible,
    /// The cost is unbounded below on the feasible set (possible only with a singular `P`,
    /// which the active-set backend refuses).
    Unbounded,
    /// The iteration cap was reached before optimality.
    IterationLimit,
    /// The backend lost accuracy (ill-conditioning) before reaching a verdict.
    NumericalTrouble,
}

impl QpStatus {
    /// The status word of the CLI's JSON output (`optimal`, `infeasible`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            QpStatus::Optimal => "optimal",
            QpStatus::Infeasible => "infeasible",
            QpStatus::Unbounded => "unbounded",
            QpStatus::IterationLimit => "iteration_limit",
            QpStatus::NumericalTrouble => "numerical_trouble",
        }
    }
}

impl std::fmt::Display for QpStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Summary of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpInfo {
    /// The outcome.
    pub status: QpStatus,
    /// Iterations the backend took (active-set changes, or interior-point iterations).
    pub iterations: u32,
    /// `1/2 x'Px + q'x` at the returned `x` (NaN-free; meaningful when `Optimal`).
    pub objective: f64,
}

/// A broken contract: the data cannot be taken by the backend. Never an outcome of a well-posed solve.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum QpError {
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected {expected} entries, got {got}")]
    Dimension {
        /// Which piece of data (`"P"`, `"G"`, `"h"`, ...).
        what: &'static str,
        /// The size required by the problem dimensions.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A matrix entry is NaN or infinite.
    #[error("{what}[{row}][{col}] is not finite ({value})")]
    NonFiniteMatrix {
        /// Which matrix.
        what: &'static str,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A vector entry is NaN, or infinite where only finite values are allowed.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFiniteVector {
        /// Which vector.
        what: &'static str,
        /// Index (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// `P` is not symmetric.
    #[error("P is not symmetric: P[{row}][{col}] = {upper} but P[{col}][{row}] = {lower}")]
    NotSymmetric {
        /// Row of the upper-triangle entry.
        row: usize,
        /// Column of the upper-triangle entry.
        col: usize,
        /// `P[row][col]`.
        upper: f64,
        /// `P[col][row]`.
        lower: f64,
    },
    /// `P` is not positive definite, which this backend requires.
    #[error("P is not positive definite (Cholesky pivot {pivot} is {value}); the {backend} backend needs a strictly convex problem")]
    NotPositiveDefinite {
        /// The backend that refused it.
        backend: &'static str,
        /// Index of the failing pivot.
        pivot: usize,
        /// The pivot's value.
        value: f64,
    },
    /// `lb[index] > ub[index]`.
    #[error("lb[{index}] = {lower} is greater than ub[{index}] = {upper}")]
    InvertedBounds {
        /// Variable index.
        index: usize,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// The problem has a different shape from the one the solver was set up for.
    #[error("problem dimensions {got:?} differ from the solver's {expected:?}")]
    DimsMismatch {
        /// Dimensions at setup.
        expected: QpDims,
        /// Dimensions of the problem passed to `solve`.
        got: QpDims,
    },
    /// A backend setting is out of its range.
    #[error("{backend} setting {setting} = {value} is out of range (tolerances must be finite and > 0, iteration caps > 0)")]
    BadSetting {
        /// The backend whose settings were refused.
        backend: &'static str,
        /// The setting's field name.
        setting: &'static str,
        /// The value given.
        value: f64,
    },
    /// No backend of that name was compiled in.
    #[error("unknown QP backend '{name}' (compiled in: {})", available.join(", "))]
    UnknownBackend {
        /// The name asked for.
        name: String,
        /// The names that exist in this build.
        available: &'static [&'static str],
    },
}

/// Caller-owned solution buffers; sized once by [`QpSolution::new`], filled by `solve`.
///
/// Multipliers follow the Lagrangian `L = 1/2 x'Px + q'x + y_ineq'(Gx - h) + y_eq'(Ax - b) + z_box'x`
/// (qpsolvers convention): at a KKT point `Px + q + G'y_ineq + A'y_eq + z_box = 0`, `y_ineq >= 0`,
/// `z_box[i] > 0` only where the upper bound is active, `z_box[i] < 0` only where the lower one is.
#[derive(Debug, Clone, PartialEq)]
pub struct QpSolution {
    /// Primal solution (length `n`).
    pub x: Vec<f64>,
    /// Multipliers of `G x <= h` (length `m_ineq`), `>= 0`.
    pub y_ineq: Vec<f64>,
    /// Multipliers of `A x = b` (length `m_eq`).
    pub y_eq: Vec<f64>,
    /// Multipliers of the box bounds (length `n`), signed as above.
    pub z_box: Vec<f64>,
    /// Which inequality rows are in the final active set (length `m_ineq`).
    pub active_ineq: Vec<bool>,
    /// Which bound is active per variable (length `n`).
    pub active_box: Vec<BoundState>,
}

/// Activity of one variable's box bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundState {
    /// Neither bound active.
    #[default]
    Free,
    /// `x_i = lb_i` is in the active set.
    Lower,
    /// `x_i = ub_i` is in the active set.
    Upper,
}

impl QpSolution {
    /// Zeroed buffers for problems of size `dims` (allocates; do it once at setup).
    pub fn new(dims: QpDims) -> Self {
        Self {
            x: vec![0.0; dims.n],
            y_ineq: vec![0.0; dims.m_ineq],
            y_eq: vec![0.0; dims.m_eq],
            z_box: vec![0.0; dims.n],
            active_ineq: vec![false; dims.m_ineq],
            active_box: vec![BoundState::Free; dims.n],
        }
    }
}

/// A QP backend.
///
/// # Allocation
///
/// [`QpSolver::new`] sets the backend up for its [`QpDims`]; what `solve` may allocate after
/// that is each backend's own promise, stated on its type (`ActiveSetSolver`, `ClarabelSolver`)
/// and in the crate docs. The active-set backend allocates nothing. The Clarabel backend
/// allocates in full only on the solves that build a new Clarabel solver (the first one, and
/// those whose set of rows or sparsity pattern differs from the last build's); the others make
/// one small allocation inside Clarabel.
///
/// # Warm starts
///
/// The four provided methods are the warm-start capability. Their defaults describe a backend
/// without one (an interior-point method starts every solve afresh): `supports_warm_start` is
/// `false` and the two calls do nothing, so a caller may make them on any backend. A controller
/// reads [`QpSolver::supports_warm_start`] and [`QpSolver::continues_from_last_solve`] once, when
/// it is built, and then calls, before each solve, [`QpSolver::warm_start_from`] (hand back the
/// last solution), [`QpSolver::reset_warm_start`] (start cold), or nothing; the calls are static
/// (the caller is generic over the backend), so a backend without warm starts costs nothing.
pub trait QpSolver: Sized {
    /// Backend-specific settings (tolerances, iteration cap, ...).
    type Settings: Default + Clone;
    /// The backend's name as the CLI spells it (`"active-set"`, `"clarabel"`).
    const NAME: &'static str;
    /// Sets the solver up for problems of size `dims`.
    ///
    /// # Errors
    /// Settings the backend cannot use.
    fn new(dims: QpDims, settings: Self::Settings) -> Result<Self, QpError>;
    /// The dimensions this solver was set up for.
    fn dims(&self) -> QpDims;
    /// Solves `qp`, writing into `out` (which must be sized for `dims`).
    ///
    /// # Errors
    /// A broken contract (wrong sizes, non-finite data, a Hessian the backend cannot take).
    /// Infeasibility and iteration limits are *statuses* in `Ok(QpInfo)`; whatever the status,
    /// `out.x` holds finite numbers.
    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError>;

    /// Whether a guess handed over by [`QpSolver::warm_start_from`] can change what the next
    /// solve does: `true` for a backend that starts from a given active set. The answer must not
    /// change over the solver's life (a controller reads it once). Default `false`.
    fn supports_warm_start(&self) -> bool {
        false
    }

    /// Use the active set recorded in `guess` (its `active_ineq` and `active_box`) as the
    /// starting working set of the next solve. A guess sized for other dimensions is ignored.
    /// Default: nothing.
    fn warm_start_from(&mut self, guess: &QpSolution) {
        let _ = guess;
    }

    /// Forget any remembered working set: the next solve starts cold. Default: nothing.
    fn reset_warm_start(&mut self) {}

    /// Whether the next solve after one that returned [`QpStatus::Optimal`] starts from that
    /// solve's own active set without being handed its solution back through
    /// [`QpSolver::warm_start_from`]: a control loop that would hand back exactly that solution
    /// may then skip the call. The answer must not change over the solver's life (a controller
    /// reads it once). The default, `false`, is always correct.
    fn continues_from_last_solve(&self) -> bool {
        false
    }
}
