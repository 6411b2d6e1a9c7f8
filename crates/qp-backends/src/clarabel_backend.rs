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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
/// * presolve off (there is nothing left for it to remove), structural zeros kept (Clarabel
///   refuses data updates otherwise) and verbose output off.
///
/// # Repeated solves: one Clarabel solver, updated in place
///
/// The Clarabel solver (its problem data, its KKT system's symbolic factorisation) is built by
/// the first solve and kept. A later solve hands Clarabel only the new numbers (`P`'s and the
/// rows' nonzero values, `q`, the right-hand sides) through its data updaters, and Clarabel then
/// runs from its own default starting point, as a fresh solver would. The equilibration (row and
/// column scaling) computed at the build is reapplied to the new data rather than computed
/// again, so the iterates differ a little from a fresh solver's and may stop an iteration
/// earlier or later; the answers agree within Clarabel's tolerances (`tests/it/adversarial.rs`
/// compares them along random sequences of changes). That holds while the problem keeps the
/// structure the solver was built with:
///
/// * the same rows are handed over, in the same order (the same rows and bounds infinite,
///   all-zero or looser than [`LOOSE_RHS`] as at the build);
/// * every nonzero entry lies in the built sparsity pattern. The pattern is the set of entries of
///   `P`'s upper triangle and of the rows of `A` and `G` that have been nonzero in any solve so
///   far, the ones zero today passed as explicit zeros, so that an entry switching between zero
///   and nonzero costs one rebuild, not one per switch.
///
/// A solve that breaks either builds the solver again (with the pattern grown to hold the new
/// entries); [`ClarabelSolver::solver_builds`] counts the builds. A solve updated in place that
/// ends without an answer (`AlmostSolved` and the other statuses read as
/// [`QpStatus::NumericalTrouble`]) is solved once more by a solver built for its data: the
/// equilibration of an older build, reapplied to rows that have since grown or shrunk by orders
/// of magnitude (a task's rows scaled by its `rho(t)` during an insertion), can stall Clarabel on
/// a QP that a fresh solver solves (one step of 10,001 of six conflicting tasks inserted at
/// once, `docs/method.md`, *Deep stacks*). In the controller's loop, the
/// steps that build are the first, those where an entry of `G` is nonzero for the first time
/// (a soft task's rows get their first nonzero entries in `u` when its `rho(t)` leaves 0, at its
/// insertion), and those where the set of rows changes: a joint-limit bound crossing
/// [`LOOSE_RHS`] or changing side (its coefficient changing sign), a row switched off, a task's
/// rows all zero. Over the 30,001 steps of the default scenario (`cbf run`, either backend in
/// the loop) that made 12 builds: the first, 2 for new entries (at 1 ms and at 10.001 s, the
/// two insertions), 9 for changes of the joint-limit bounds.
///
/// # Allocation
///
/// This backend does not keep the trait's no-allocation promise in full. A solve that updates
/// the data in place makes one heap allocation, inside Clarabel: its solve clears the table of
/// its sub-timers and re-creates a nested one (404 bytes on the controller's QP); the rest of
/// the solve reuses its buffers. A solve that builds the solver allocates Clarabel's matrices,
/// factorisation and workspaces: 130 allocations, 21 kB, on the controller's QP (counted with a
/// counting allocator), where every solve took 141 allocations and 23 kB when each one built its
/// own solver. `tests/it/alloc.rs` checks at most one allocation per solve updated in place. A clone
/// shares no Clarabel solver: its first solve builds one.
///
/// Statuses: `Solved` is [`QpStatus::Optimal`]; `PrimalInfeasible` / `AlmostPrimalInfeasible` are
/// [`QpStatus::Infeasible`]; `DualInfeasible` / `AlmostDualInfeasible` are [`QpStatus::Unbounded`]
/// (possible only when `P` is singular); `MaxIterations` / `MaxTime` are
/// [`QpStatus::IterationLimit`]; everything else (including `AlmostSolved`, reduced accuracy) is
/// [`QpStatus::NumericalTrouble`]. Whatever the status, `x` is Clarabel's last iterate when finite,
/// zeros otherwise.
///
/// No warm start: the [`QpSolver`] warm-start methods keep their defaults
/// (`supports_warm_start() == false`), since an interior-point method starts from its own point.
pub struct ClarabelSolver {
    dims: QpDims,
    settings: ClarabelSettings,
    /// This solve's rows (buffers reused from solve to solve).
    rows: Rows,
    /// Per entry of `P` (row-major, upper triangle used), `G` and `A` (row-major): whether it has
    /// been nonzero in some solve, i.e. is in the sparsity pattern handed to Clarabel.
    p_seen: Vec<bool>,
    g_seen: Vec<bool>,
    a_seen: Vec<bool>,
    /// `q`, `P`'s and the rows' nonzero values in the built pattern's order (update buffers).
    q: Vec<f64>,
    p_values: Vec<f64>,
    a_values: Vec<f64>,
    /// Boxed: Clarabel's solver is large, and [`crate::AnySolver`] is as large as its largest
    /// variant.
    built: Option<Box<Built>>,
    builds: u64,
}

/// A Clarabel solver and the structure it was built for.
struct Built {
    solver: DefaultSolver<f64>,
    /// The rows handed over, in order.
    origin: Vec<Origin>,
    /// The sparsity patterns (CSC column pointers and row indices) of `P`'s upper triangle and
    /// of the rows.
    p_pattern: Pattern,
    a_pattern: Pattern,
    /// `P`'s values last handed over, in `p_pattern`'s order (an unchanged `P` is not updated).
    p_values: Vec<f64>,
}

/// A CSC sparsity pattern.
struct Pattern {
    colptr: Vec<usize>,
    rowval: Vec<usize>,
}

impl Pattern {
    /// The pattern of the `nrows x ncols` matrix whose entry `(i, j)` is present where
    /// `present(i, j)`.
    fn new(nrows: usize, ncols: usize, present: impl Fn(usize, usize) -> bool) -> Self {
        let mut colptr = Vec::with_capacity(ncols + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for j in 0..ncols {
            rowval.extend((0..nrows).filter(|&i| present(i, j)));
            colptr.push(rowval.len());
        }
        Self { colptr, rowval }
    }

    /// Writes `value(i, j)` for every entry of the pattern into `out`, in CSC order.
    fn gather(&self, out: &mut [f64], value: impl Fn(usize, usize) -> f64) {
        for (j, span) in self.colptr.windows(2).enumerate() {
            let (rows, out) = (&self.rowval[span[0]..span[1]], &mut out[span[0]..span[1]]);
            for (o, &i) in out.iter_mut().zip(rows) {
                *o = value(i, j);
            }
        }
    }

    fn nnz(&self) -> usize {
        self.rowval.len()
    }

    /// A CSC matrix of this pattern with the values `nzval`.
    fn matrix(&self, nrows: usize, ncols: usize, nzval: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(
            nrows,
            ncols,
            self.colptr.clone(),
            self.rowval.clone(),
            nzval.to_vec(),
        )
    }
}

impl ClarabelSolver {
    /// The settings in use.
    pub fn settings(&self) -> &ClarabelSettings {
        &self.settings
    }

    /// How many solves so far built a new Clarabel solver (the first one, and those whose rows
    /// or sparsity pattern differed from the last build's); every other solve updated the data
    /// in place and allocated nothing.
    pub fn solver_builds(&self) -> u64 {
        self.builds
    }

    fn clarabel_settings(&self) -> DefaultSettings<f64> {
        DefaultSettings {
            max_iter: self.settings.max_iter,
            tol_gap_abs: self.settings.tol_gap_abs,
            tol_gap_rel: self.settings.tol_gap_rel,
            tol_feas: self.settings.tol_feas,
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            ..DefaultSettings::default()
        }
    }

    /// Adds this solve's nonzero entries (of `P`'s upper triangle and of the rows handed over)
    /// to the pattern; returns whether it grew.
    fn note_pattern(&mut self, qp: &QpRef<'_>) -> bool {
        let n = self.dims.n;
        let mut grew = false;
        let mut note = |seen: &mut bool, v: f64| {
            if v != 0.0 && !*seen {
                *seen = true;
                grew = true;
            }
        };
        for i in 0..n {
            for j in i..n {
                note(&mut self.p_seen[i * n + j], qp.p.get(i, j));
            }
        }
        for (r, origin) in self.rows.origin.iter().enumerate() {
            let seen = match *origin {
                Origin::Eq(i) => &mut self.a_seen[i * n..(i + 1) * n],
                Origin::Ineq(i) => &mut self.g_seen[i * n..(i + 1) * n],
                // A bound's row is the unit row: always the same single entry.
                Origin::Lower(_) | Origin::Upper(_) => continue,
            };
            for (seen, &v) in seen.iter_mut().zip(&self.rows.data[r * n..(r + 1) * n]) {
                note(seen, v);
            }
        }
        grew
    }

    /// Whether entry `(r, j)` of the rows handed over is in the pattern.
    fn row_entry_present(&self, r: usize, j: usize) -> bool {
        let n = self.dims.n;
        match self.rows.origin[r] {
            Origin::Eq(i) => self.a_seen[i * n + j],
            Origin::Ineq(i) => self.g_seen[i * n + j],
            Origin::Lower(i) | Origin::Upper(i) => i == j,
        }
    }

    /// Hands this solve's numbers to the built solver, when it has this solve's structure.
    /// Returns `false` (and changes nothing) when it has not, or when Clarabel refuses.
    fn update_in_place(&mut self, qp: &QpRef<'_>) -> bool {
        let Some(built) = self.built.as_mut() else {
            return false;
        };
        if built.origin != self.rows.origin {
            return false;
        }
        let n = self.dims.n;
        let rows = &self.rows;
        built
            .a_pattern
            .gather(&mut self.a_values, |i, j| rows.data[i * n + j]);
        built
            .p_pattern
            .gather(&mut self.p_values, |i, j| qp.p.get(i, j));
        self.q.copy_from_slice(qp.q);
        let solver = &mut built.solver;
        let p_changed = built.p_values != self.p_values;
        let updated = (!p_changed || solver.update_P(&self.p_values).is_ok())
            && solver.update_q(&self.q).is_ok()
            && solver.update_A(&self.a_values).is_ok()
            && solver.update_b(&self.rows.rhs).is_ok();
        if !updated {
            // Some data may have reached the solver: build afresh.
            self.built = None;
            return false;
        }
        if p_changed {
            built.p_values.copy_from_slice(&self.p_values);
        }
        true
    }

    /// Builds a Clarabel solver for this solve's rows and the current pattern; leaves none when
    /// Clarabel refuses the data (not expected: sizes and settings are checked before).
    fn build(&mut self, qp: &QpRef<'_>, m_eq: usize) {
        self.built = None;
        self.builds += 1;
        let n = self.dims.n;
        let m = self.rows.len();
        let p_pattern = Pattern::new(n, n, |i, j| i <= j && self.p_seen[i * n + j]);
        let a_pattern = Pattern::new(m, n, |r, j| self.row_entry_present(r, j));
        self.p_values.resize(p_pattern.nnz(), 0.0);
        self.a_values.resize(a_pattern.nnz(), 0.0);
        p_pattern.gather(&mut self.p_values, |i, j| qp.p.get(i, j));
        let data = &self.rows.data;
        a_pattern.gather(&mut self.a_values, |i, j| data[i * n + j]);
        let mut cones = Vec::with_capacity(2);
        if m_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(m_eq));
        }
        if m > m_eq {
            cones.push(SupportedConeT::NonnegativeConeT(m - m_eq));
        }
        let Ok(solver) = DefaultSolver::new(
            &p_pattern.matrix(n, n, &self.p_values),
            qp.q,
            &a_pattern.matrix(m, n, &self.a_values),
            &self.rows.rhs,
            &cones,
            self.clarabel_settings(),
        ) else {
            return;
        };
        self.built = Some(Box::new(Built {
            solver,
            origin: self.rows.origin.clone(),
            p_values: self.p_values.clone(),
            p_pattern,
            a_pattern,
        }));
    }
}

impl Clone for ClarabelSolver {
    /// A solver with the same settings and pattern, without a built Clarabel solver (Clarabel's
    /// solver cannot be cloned): the clone's first solve builds one.
    fn clone(&self) -> Self {
        Self {
            dims: self.dims,
            settings: self.settings,
            rows: self.rows.clone(),
            p_seen: self.p_seen.clone(),
            g_seen: self.g_seen.clone(),
            a_seen: self.a_seen.clone(),
            q: self.q.clone(),
            p_values: self.p_values.clone(),
            a_values: self.a_values.clone(),
            built: None,
            builds: self.builds,
        }
    }
}

impl std::fmt::Debug for ClarabelSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("dims", &self.dims)
            .field("settings", &self.settings)
            .field("built", &self.built.is_some())
            .field("solver_builds", &self.builds)
            .finish_non_exhaustive()
    }
}

/// The rows given to Clarabel: normalised dense rows, right-hand sides, scales and origins.
#[derive(Debug, Clone)]
struct Rows {
    n: usize,
    data: Vec<f64>,
    rhs: Vec<f64>,
    scale: Vec<f64>,
    origin: Vec<Origin>,
}

impl Rows {
    /// Empty buffers with room for `max_rows` rows of length `n`.
    fn with_capacity(n: usize, max_rows: usize) -> Self {
        Self {
            n,
            data: Vec::with_capacity(max_rows * n),
            rhs: Vec::with_capacity(max_rows),
            scale: Vec::with_capacity(max_rows),
            origin: Vec::with_capacity(max_rows),
        }
    }

    fn clear(&mut self) {
        self.data.clear();
        self.rhs.clear();
        self.scale.clear();
        self.origin.clear();
    }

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
}

/// Fills `rows` with the rows of `qp` handed to Clarabel; returns the number of equality rows,
/// or `Err(())` when an all-zero row fails (the problem is infeasible as written).
fn build_rows(qp: &QpRef<'_>, tol: f64, rows: &mut Rows) -> Result<usize, ()> {
    let n = qp.p.nrows();
    rows.clear();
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
    Ok(m_eq)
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
        let QpDims { n, m_ineq, m_eq } = dims;
        Ok(Self {
            dims,
            settings,
            rows: Rows::with_capacity(n, m_eq + m_ineq + 2 * n),
            p_seen: vec![false; n * n],
            g_seen: vec![false; m_ineq * n],
            a_seen: vec![false; m_eq * n],
            q: vec![0.0; n],
            p_values: Vec::new(),
            a_values: Vec::new(),
            built: None,
            builds: 0,
        })
    }

    fn dims(&self) -> QpDims {
        self.dims
    }

    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError> {
        check_problem(self.dims, qp)?;
        check_solution(self.dims, out)?;
        check_symmetric(qp.p.as_slice(), self.dims.n)?;
        clear(out);
        let Ok(m_eq) = build_rows(qp, self.settings.tol_feas, &mut self.rows) else {
            return Ok(QpInfo {
                status: QpStatus::Infeasible,
                iterations: 0,
                objective: qp.objective(&out.x),
            });
        };
        let grew = self.note_pattern(qp);
        let fresh = grew || !self.update_in_place(qp);
        if fresh {
            self.build(qp, m_eq);
        }
        if let Some(solver) = self.built.as_mut().map(|b| &mut b.solver) {
            solver.solve();
        }
        let stalled = |b: &Option<Box<Built>>| {
            b.as_ref()
                .is_some_and(|b| map_status(b.solver.solution.status) == QpStatus::NumericalTrouble)
        };
        if !fresh && stalled(&self.built) {
            // The equilibration of the build, reapplied to data that moved far from it, can
            // stall Clarabel where a solver built for this data does not: once, from scratch.
            self.build(qp, m_eq);
            if let Some(solver) = self.built.as_mut().map(|b| &mut b.solver) {
                solver.solve();
            }
        }
        let Some(solver) = self.built.as_mut().map(|b| &mut b.solver) else {
            // Sizes and settings are checked above, so Clarabel has nothing left to refuse.
            return Ok(QpInfo {
                status: QpStatus::NumericalTrouble,
                iterations: 0,
                objective: 0.0,
            });
        };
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
        let rows = &self.rows;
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
