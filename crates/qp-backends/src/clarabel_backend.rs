//! The `clarabel` backend; documented on [`ClarabelSolver`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::problem::{BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus};
use crate::validate::{check_problem, check_solution, check_symmetric};

/// Settings of [`ClarabelSolver`] (Clarabel's own names and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClarabelSettings {
    /// Iteration cap. Default `200`.
    pub max_iter: u32,
    /// Absolute duality-gap tolerance. Default `1e-8`.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance. Default `1e-8`.
    pub tol_gap_rel: f64,
    /// Feasibility tolerance. Default `1e-8`.
    pub tol_feas: f64,
    /// A row counts as active in [`QpSolution::active_ineq`] when its slack is below this
    /// (normalised rows: a distance in `x`) relative to `1 + |rhs|`. Default `1e-6`.
    pub active_tol: f64,
}

impl Default for ClarabelSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            active_tol: 1e-6,
        }
    }
}

/// Normalised inequality rows with a right-hand side above this are left out (see the module docs).
pub const LOOSE_RHS: f64 = 1e6;

/// Where a row handed to Clarabel comes from.
#[derive(Debug, Clone, Copy)]
enum Origin {
    Eq(usize),
    Ineq(usize),
    Lower(usize),
    Upper(usize),
}

/// The `clarabel` backend: Clarabel's interior-point method as a second, independent solver.
///
/// The problem is handed over as `min 1/2 x'Px + q'x` s.t. `[A; G; bounds] x + s = [b; h; ...]`,
/// `s` in `{0}^{m_eq} x R_+^{...}`, with:
///
/// * every row normalised to unit norm (as the active-set backend does), so that rows of norm
///   1e-3 next to rows of norm 1e3 are equally well conditioned;
/// * rows that bind nothing left out (`h_i = +inf`, infinite bounds, all-zero rows that hold);
///   an all-zero row that fails gives [`QpStatus::Infeasible`] without calling Clarabel. Infinite
///   right-hand sides never reach Clarabel, which avoids its wrong `DualInfeasible` verdicts on
///   infinite bounds with presolve off;
/// * inequality rows and bounds looser than [`LOOSE_RHS`] after normalisation left out too: they
///   bind only where `|x| > 1e6`, and Clarabel stalls (`AlmostSolved`, reported as
///   `NumericalTrouble`) when such rows sit next to a solution of size `1e-4`: the joint-limit
///   bounds of the controller near a joint's mid-range, where the gradient of `h` vanishes, reach
///   `1e8` to `1e17`. With `1e12` here, 29,998 of the 30,001 steps of `cbf run --backend clarabel`
///   failed; with `1e6`, none (measured on the default scenario). The active-set backend needs
///   no such cut-off;
/// * presolve off (there is nothing left for it to remove) and verbose output off.
///
/// Clarabel builds its own sparse matrices, so this backend allocates on every solve.
///
/// Statuses: `Solved` is [`QpStatus::Optimal`]; `PrimalInfeasible` / `AlmostPrimalInfeasible` are
/// [`QpStatus::Infeasible`]; `DualInfeasible` / `AlmostDualInfeasible` are [`QpStatus::Unbounded`]
/// (possible only when `P` is singular); `MaxIterations` / `MaxTime` are
/// [`QpStatus::IterationLimit`]; everything else (including `AlmostSolved`, reduced accuracy) is
/// [`QpStatus::NumericalTrouble`]. Whatever the status, `x` is Clarabel's last iterate when finite,
/// zeros otherwise.
#[derive(Debug, Clone)]
pub struct ClarabelSolver {
    dims: QpDims,
    settings: ClarabelSettings,
}

impl ClarabelSolver {
    /// The settings in use.
    pub fn settings(&self) -> &ClarabelSettings {
        &self.settings
    }

    fn clarabel_settings(&self) -> DefaultSettings<f64> {
        DefaultSettings {
            max_iter: self.settings.max_iter,
            tol_gap_abs: self.settings.tol_gap_abs,
            tol_gap_rel: self.settings.tol_gap_rel,
            tol_feas: self.settings.tol_feas,
            verbose: false,
            presolve_enable: false,
            ..DefaultSettings::default()
        }
    }
}

/// The rows given to Clarabel: normalised dense rows, right-hand sides, scales and origins.
struct Rows {
    n: usize,
    data: Vec<f64>,
    rhs: Vec<f64>,
    scale: Vec<f64>,
    origin: Vec<Origin>,
}

impl Rows {
    /// Pushes `row / |row|`; returns `false` (and pushes nothing) for an all-zero row.
    fn push(&mut self, row: &[f64], rhs: f64, origin: Origin) -> bool {
        let max_abs = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if max_abs < f64::MIN_POSITIVE {
            return false;
        }
        let norm = max_abs
            * row
                .iter()
                .map(|v| (v / max_abs) * (v / max_abs))
                .sum::<f64>()
                .sqrt();
        self.data.extend(row.iter().map(|v| v / norm));
        self.rhs.push(rhs / norm);
        self.scale.push(1.0 / norm);
        self.origin.push(origin);
        true
    }

    /// Removes the last row again.
    fn pop(&mut self) {
        self.data.truncate(self.data.len() - self.n);
        self.rhs.pop();
        self.scale.pop();
        self.origin.pop();
    }

    fn push_unit(&mut self, index: usize, sign: f64, rhs: f64, origin: Origin) {
        if rhs > LOOSE_RHS {
            return;
        }
        self.data
            .extend((0..self.n).map(|j| if j == index { sign } else { 0.0 }));
        self.rhs.push(rhs);
        self.scale.push(1.0);
        self.origin.push(origin);
    }

    fn len(&self) -> usize {
        self.rhs.len()
    }

    /// The rows as a CSC matrix (explicit zeros dropped).
    fn to_csc(&self) -> CscMatrix<f64> {
        let (m, n) = (self.len(), self.n);
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for j in 0..n {
            for i in 0..m {
                let v = self.data[i * n + j];
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(m, n, colptr, rowval, nzval)
    }
}

/// The upper triangle of `P` as a CSC matrix.
fn upper_csc(qp: &QpRef<'_>) -> CscMatrix<f64> {
    let n = qp.p.nrows();
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for i in 0..=j {
            let v = qp.p.get(i, j);
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// Builds the rows; `Err(())` when an all-zero row fails (the problem is infeasible as written).
fn build_rows(qp: &QpRef<'_>, tol: f64) -> Result<(Rows, usize), ()> {
    let n = qp.p.nrows();
    let mut rows = Rows {
        n,
        data: Vec::new(),
        rhs: Vec::new(),
        scale: Vec::new(),
        origin: Vec::new(),
    };
    for i in 0..qp.a.nrows() {
        if !rows.push(qp.a.row(i), qp.b[i], Origin::Eq(i)) && qp.b[i].abs() > tol {
            return Err(());
        }
    }
    let m_eq = rows.len();
    for i in 0..qp.g.nrows() {
        if qp.h[i] == f64::INFINITY {
            continue;
        }
        if !rows.push(qp.g.row(i), qp.h[i], Origin::Ineq(i)) {
            if qp.h[i] < -tol {
                return Err(());
            }
        } else if rows.rhs.last().is_some_and(|&r| r > LOOSE_RHS) {
            rows.pop();
        }
    }
    for i in 0..n {
        if let Some(ub) = qp.ub.filter(|ub| ub[i] < f64::INFINITY) {
            rows.push_unit(i, 1.0, ub[i], Origin::Upper(i));
        }
        if let Some(lb) = qp.lb.filter(|lb| lb[i] > f64::NEG_INFINITY) {
            rows.push_unit(i, -1.0, -lb[i], Origin::Lower(i));
        }
    }
    Ok((rows, m_eq))
}

fn map_status(status: SolverStatus) -> QpStatus {
    match status {
        SolverStatus::Solved => QpStatus::Optimal,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            QpStatus::Infeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => QpStatus::Unbounded,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::IterationLimit,
        _ => QpStatus::NumericalTrouble,
    }
}

fn clear(out: &mut QpSolution) {
    out.x.fill(0.0);
    out.y_ineq.fill(0.0);
    out.y_eq.fill(0.0);
    out.z_box.fill(0.0);
    out.active_ineq.fill(false);
    out.active_box.fill(BoundState::Free);
}

impl QpSolver for ClarabelSolver {
    type Settings = ClarabelSettings;
    const NAME: &'static str = "clarabel";

    fn new(dims: QpDims, settings: ClarabelSettings) -> Result<Self, QpError> {
        let tols = [
            ("tol_gap_abs", settings.tol_gap_abs),
            ("tol_gap_rel", settings.tol_gap_rel),
            ("tol_feas", settings.tol_feas),
            ("active_tol", settings.active_tol),
        ];
        for (setting, value) in tols {
            if !(value.is_finite() && value > 0.0) {
                return Err(QpError::BadSetting {
                    backend: Self::NAME,
                    setting,
                    value,
                });
            }
        }
        if settings.max_iter == 0 {
            return Err(QpError::BadSetting {
                backend: Self::NAME,
                setting: "max_iter",
                value: 0.0,
            });
        }
        Ok(Self { dims, settings })
    }

    fn dims(&self) -> QpDims {
        self.dims
    }

    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError> {
        check_problem(self.dims, qp)?;
        check_solution(self.dims, out)?;
        check_symmetric(qp.p.as_slice(), self.dims.n)?;
        clear(out);
        let Ok((rows, m_eq)) = build_rows(qp, self.settings.tol_feas) else {
            return Ok(QpInfo {
                status: QpStatus::Infeasible,
                iterations: 0,
                objective: qp.objective(&out.x),
            });
        };
        let mut cones = Vec::with_capacity(2);
        if m_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(m_eq));
        }
        if rows.len() > m_eq {
            cones.push(SupportedConeT::NonnegativeConeT(rows.len() - m_eq));
        }
        let Ok(mut solver) = DefaultSolver::new(
            &upper_csc(qp),
            qp.q,
            &rows.to_csc(),
            &rows.rhs,
            &cones,
            self.clarabel_settings(),
        ) else {
            // Sizes and settings are checked above, so Clarabel has nothing left to refuse.
            return Ok(QpInfo {
                status: QpStatus::NumericalTrouble,
                iterations: 0,
                objective: 0.0,
            });
        };
        solver.solve();
        let sol = &solver.solution;
        let mut status = map_status(sol.status);
        if sol
            .x
            .iter()
            .chain(&sol.z)
            .chain(&sol.s)
            .any(|v| !v.is_finite())
        {
            status = if status == QpStatus::Optimal {
                QpStatus::NumericalTrouble
            } else {
                status
            };
            return Ok(QpInfo {
                status,
                iterations: sol.iterations,
                objective: 0.0,
            });
        }
        out.x.copy_from_slice(&sol.x);
        for (r, origin) in rows.origin.iter().enumerate() {
            let (z, s) = (sol.z[r], sol.s[r]);
            let y = z * rows.scale[r];
            let active = s <= self.settings.active_tol * (1.0 + rows.rhs[r].abs());
            match *origin {
                Origin::Eq(i) => out.y_eq[i] = y,
                Origin::Ineq(i) => {
                    out.y_ineq[i] = y;
                    out.active_ineq[i] = active;
                }
                Origin::Upper(i) => {
                    out.z_box[i] += z;
                    if active {
                        out.active_box[i] = BoundState::Upper;
                    }
                }
                Origin::Lower(i) => {
                    out.z_box[i] -= z;
                    if active {
                        out.active_box[i] = BoundState::Lower;
                    }
                }
            }
        }
        Ok(QpInfo {
            status,
            iterations: sol.iterations,
            objective: qp.objective(&out.x),
        })
    }
}
