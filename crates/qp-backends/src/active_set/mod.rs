//! The `active-set` backend; the method is documented on [`ActiveSetSolver`].

mod constraints;
mod factor;
mod guess;
mod hessian;
mod kernels;

use constraints::{Built, Constraints, Origin};
use factor::{Projection, WorkingSet};
use guess::{GuessCheck, Start, Tolerances};
use hessian::Hessian;
use kernels::axpy;

use crate::problem::{BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus};
use crate::validate::{
    all_finite, check_finite_matrix, check_shape, check_solution, check_vectors,
};

/// Settings of [`ActiveSetSolver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveSetSettings {
    /// Allowed violation of a normalised row (a distance in `x`), relative to `1 + |b|`.
    /// Default `1e-9`.
    pub primal_tol: f64,
    /// Multipliers above `-dual_tol` count as non-negative when a warm-started working set is
    /// checked. Default `1e-12`.
    pub dual_tol: f64,
    /// A new row counts as linearly dependent on the working set when the part of `L^{-1} n`
    /// outside the working set's span is below `dependence_tol` times `|L^{-1} n|`. Default `1e-10`.
    pub dependence_tol: f64,
    /// Cap on working-set changes per solve; reaching it returns [`QpStatus::IterationLimit`].
    /// Default `1000`.
    pub max_iter: u32,
    /// Start each solve from the previous optimal solve's working set. Default `true`.
    pub warm_start: bool,
}

impl Default for ActiveSetSettings {
    fn default() -> Self {
        Self {
            primal_tol: 1e-9,
            dual_tol: 1e-12,
            dependence_tol: 1e-10,
            max_iter: 1000,
            warm_start: true,
        }
    }
}

impl ActiveSetSettings {
    fn check(&self) -> Result<(), QpError> {
        let positive = [
            ("primal_tol", self.primal_tol),
            ("dual_tol", self.dual_tol),
            ("dependence_tol", self.dependence_tol),
        ];
        for (setting, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(QpError::BadSetting {
                    backend: ActiveSetSolver::NAME,
                    setting,
                    value,
                });
            }
        }
        if self.max_iter == 0 {
            return Err(QpError::BadSetting {
                backend: ActiveSetSolver::NAME,
                setting: "max_iter",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// The `active-set` backend: a dense dual active-set method of the Goldfarb-Idnani family for
/// strictly convex QPs (`P` symmetric positive definite).
///
/// # Method
///
/// Every row is normalised into `n' x >= b` with `|n| = 1` (inequalities `c'x <= h` as
/// `-c/|c|`, equalities and bounds alike). The
/// method starts at the unconstrained minimiser `x0 = -P^{-1} q` (for the controller's QP,
/// `q = 0` and `x0 = 0`) with an empty working set, and repeats:
///
/// 1. pick the most violated row `p` (largest `-(n_p' x - b_p)` beyond
///    `primal_tol * (1 + |b_p|)`); if none, `x` is optimal;
/// 2. step along the primal direction `z` (which keeps the working set's rows fixed) and the dual
///    direction `r`, as far as the first of: `p` becomes satisfied (full step, `p` joins the working
///    set) or a working multiplier reaches zero (partial step, that row leaves); repeat 2 until `p`
///    has joined;
/// 3. if `z = 0` and no multiplier blocks, the rows are contradictory: [`QpStatus::Infeasible`].
///
/// Every iterate is the minimiser over its working set with non-negative multipliers, so the
/// returned `x` is always the optimum of a relaxation of the problem, and it is finite.
/// Equalities enter first and never leave. The working set is kept as the thin QR factorisation
/// `L^{-1} N = Q1 R` (`P = L L'`): a row enters by a Gram-Schmidt step against `Q1`, a row leaves
/// by Givens rotations of `R`'s rows and `Q1`'s columns, `O(q n)` per change for `q` active rows
/// (plus `O(n^2)` products with `L^{-1}` when `P` is not diagonal; module `factor`).
///
/// # Warm start
///
/// With [`ActiveSetSettings::warm_start`] (the default) a solve first tries the working set of the
/// previous optimal solve (or the one given to [`QpSolver::warm_start_from`]): one
/// equality-constrained solve over those rows, accepted only if it satisfies the KKT conditions
/// (`V = J0' N`, `(V'V) lambda = b - N'x0`, `x = x0 + J0 V lambda`, with `J0 J0' = P^{-1}`). A control loop whose active set does not change thus needs no dual iteration
/// at all (`iterations = 0`). When the guess fails, the method above runs from `x0`, taking the
/// guessed rows first whenever they are violated; a wrong guess costs time, never accuracy.
///
/// # Repeated solves
///
/// Every solve validates its input, but work on data that did not change is not repeated:
///
/// * a `P` bit-identical to the last validated one skips its finiteness, symmetry and
///   definiteness checks and its factorisation;
/// * a row of `A` or `G` bit-identical to the one normalised before keeps its normalisation (and
///   its finiteness check); only changed rows are checked and normalised again;
/// * a changed row of `G` with `h_i = +inf` (it binds nothing) is checked finite but not
///   normalised until it binds again;
/// * while the same rows and bounds are in the constraint list as before (the same ones infinite
///   or all-zero), the list keeps its ids: changed rows are rewritten in place and every
///   right-hand side is refreshed, and the guess is the previous working set's ids;
/// * the warm-start check keeps its Gram factor for the leading guessed rows whose normals did not
///   change under an unchanged `P` (the guessed rows are ordered least recently changed first),
///   and factors only the rest; while no normal changed at all, an accepted guess is neither
///   re-sorted nor re-validated row by row;
/// * under a diagonal `P`, the check's products with a bound or a row of two non-zero entries (a
///   priority row) take one or two multiplications, and its Gram factor skips the zeros before
///   each row's first non-zero entry (a chain of priority rows has a bidiagonal factor); every
///   term left out is an exact zero, so the numbers are those of the dense loops (up to the sign
///   of a zero);
///
/// Changed data is always checked in full. A test walks through every kind of change (a
/// right-hand side, a row's entries, a bound, a row or bound switched off or on, a row turning
/// all-zero, `P`) and compares each warm solve with a fresh cold one.
///
/// # Statuses and `x`
///
/// * `Optimal`: `x` satisfies every row within `primal_tol * (1 + |b|)` (normalised rows), up
///   to the rounding of `x` itself: when the unconstrained minimiser `x0 = -P^{-1} q` is much
///   larger than the right-hand sides (seen with `|q| ~ 1e8`, `|b| ~ 1`), a row can miss by about
///   `eps * |x0|`, a few times that tolerance, on the cold path as on the warm one.
/// * `Infeasible`: `x` is the last iterate (the optimum over the working set at the moment the
///   contradiction was found), or `-P^{-1} q` when an all-zero row fails.
/// * `IterationLimit` (after `max_iter` working-set changes, the guard against cycling on degenerate
///   data): `x` is the last iterate.
/// * `NumericalTrouble`: a non-finite number appeared; `x` is set to zeros.
#[derive(Debug, Clone)]
pub struct ActiveSetSolver {
    dims: QpDims,
    settings: ActiveSetSettings,
    hessian: Hessian,
    cons: Constraints,
    ws: WorkingSet,
    x0: Vec<f64>,
    /// Whether `x0 = 0` (`q = 0`).
    x0_is_zero: bool,
    x: Vec<f64>,
    tmp: Vec<f64>,
    guess: GuessCheck,
    guess_ids: Vec<usize>,
    /// Per constraint id: a row of the remembered working set.
    preferred: Vec<bool>,
    /// Constraint ids of the working set, in factorisation order (equalities first).
    active: Vec<usize>,
    /// Multipliers of `active`, same order.
    lambda: Vec<f64>,
    n_eq_active: usize,
    is_active: Vec<bool>,
    /// The remembered working set: rows of `G` and bounds active in the previous optimal solve
    /// (or given to [`QpSolver::warm_start_from`]).
    warm_ineq: Vec<bool>,
    warm_box: Vec<BoundState>,
    /// The same working set's inequality and bound constraint ids, valid while the constraint
    /// list has the layout `warm_layout` (`None` after [`QpSolver::warm_start_from`] gave another
    /// working set).
    warm_ids: Vec<usize>,
    warm_layout: Option<u64>,
    /// The constraint list's epoch at which `warm_ids` were in stamp order (they came from an
    /// accepted guess); while it is unchanged, so are the stamps and the order.
    warm_sorted_at: Option<u64>,
    /// The same for `active` in the current solve.
    active_sorted_at: Option<u64>,
    warm_pending: bool,
}

impl ActiveSetSolver {
    /// The settings in use.
    pub fn settings(&self) -> &ActiveSetSettings {
        &self.settings
    }

    fn primal_tol(&self, id: usize) -> f64 {
        self.settings.primal_tol * (1.0 + self.cons.get(id).rhs.abs())
    }

    /// Tries to add constraint `id` as an equality (full step whatever its sign). Returns `false`
    /// and changes nothing when it depends on the working set.
    fn add_forced(&mut self, id: usize) -> bool {
        let Projection { v_norm2, h } = self.ws.project(&self.hessian, self.cons.normal(id));
        let tol = self.settings.dependence_tol;
        if h * h <= tol * tol * v_norm2 {
            return false;
        }
        let t = -self.cons.slack(id, &self.x) / (h * h);
        axpy(t, self.ws.primal_direction(), &mut self.x);
        for (l, r) in self.lambda.iter_mut().zip(self.ws.dual_direction()) {
            *l -= t * r;
        }
        self.ws.push(h);
        self.active.push(id);
        self.lambda.push(t);
        self.is_active[id] = true;
        true
    }

    fn remove_at(&mut self, k: usize) {
        self.ws.remove(k);
        let id = self.active.remove(k);
        self.lambda.remove(k);
        self.is_active[id] = false;
    }

    /// The warm-start fast path (module `guess`): the remembered working set, checked with one
    /// equality-constrained solve. On failure, marks its rows as preferred for the dual method.
    fn try_guess(&mut self) -> bool {
        self.guess_ids.clear();
        self.guess_ids.extend(0..self.cons.n_eq());
        let from_warm_ids = self.warm_layout == Some(self.cons.layout());
        if from_warm_ids {
            self.guess_ids.extend_from_slice(&self.warm_ids);
        } else {
            for i in 0..self.dims.m_ineq {
                if let (true, Some(id)) = (self.warm_ineq[i], self.cons.ineq_id(i)) {
                    self.guess_ids.push(id);
                }
            }
            for i in 0..self.dims.n {
                let id = match self.warm_box[i] {
                    BoundState::Free => None,
                    BoundState::Lower => self.cons.bound_id(i, false),
                    BoundState::Upper => self.cons.bound_id(i, true),
                };
                self.guess_ids.extend(id);
            }
        }
        // Least recently changed normals first (equalities stay in front): the factor of the
        // leading rows that did not change since the last solve is reused (module `guess`).
        let cons = &self.cons;
        if !(from_warm_ids && self.warm_sorted_at == Some(cons.epoch())) {
            sort_by_key_small(&mut self.guess_ids[cons.n_eq()..], |id| cons.stamp(id));
        }
        for &id in &self.guess_ids {
            self.preferred[id] = true;
        }
        let tol = Tolerances {
            dual: self.settings.dual_tol,
        };
        let ok = self.guess.try_solve(
            &self.hessian,
            &self.cons,
            &self.guess_ids,
            self.cons.n_eq(),
            &tol,
            &Start {
                x0: &self.x0,
                x0_is_zero: self.x0_is_zero,
            },
            &mut self.x,
            &mut self.lambda,
        ) && self
            .cons
            .all_hold(&self.x, self.settings.primal_tol, &self.preferred);
        if ok {
            // The guess becomes the working set (both buffers have the same capacity).
            std::mem::swap(&mut self.active, &mut self.guess_ids);
            self.n_eq_active = self.cons.n_eq();
            self.active_sorted_at = Some(self.cons.epoch());
        }
        ok
    }

    /// The most violated inactive inequality, with its slack; rows of a failed warm-start guess
    /// (`preferred`) go first.
    fn most_violated(&self) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        let mut best_preferred: Option<(usize, f64)> = None;
        for id in self.cons.n_eq()..self.cons.len() {
            if self.is_active[id] {
                continue;
            }
            let s = self.cons.slack(id, &self.x);
            if s < -self.primal_tol(id) {
                let slot = if self.preferred[id] {
                    &mut best_preferred
                } else {
                    &mut best
                };
                if slot.is_none_or(|(_, sb)| s < sb) {
                    *slot = Some((id, s));
                }
            }
        }
        best_preferred.or(best)
    }

    /// The dual iterations (steps 1-3 of the module docs).
    fn dual_loop(&mut self, iterations: &mut u32) -> QpStatus {
        let dep_tol2 = self.settings.dependence_tol * self.settings.dependence_tol;
        while let Some((p, _)) = self.most_violated() {
            let mut lam_p = 0.0;
            loop {
                if *iterations >= self.settings.max_iter {
                    return QpStatus::IterationLimit;
                }
                *iterations += 1;
                let Projection { v_norm2, h } = self.ws.project(&self.hessian, self.cons.normal(p));
                let dependent = h * h <= dep_tol2 * v_norm2;
                let s_p = self.cons.slack(p, &self.x);
                let r = self.ws.dual_direction();
                let (mut t1, mut block) = (f64::INFINITY, None);
                for (k, (&rk, &lk)) in r
                    .iter()
                    .zip(&self.lambda)
                    .enumerate()
                    .skip(self.n_eq_active)
                {
                    if rk > 0.0 {
                        let t = lk.max(0.0) / rk;
                        if t < t1 {
                            t1 = t;
                            block = Some(k);
                        }
                    }
                }
                let t2 = if dependent {
                    f64::INFINITY
                } else {
                    (-s_p / (h * h)).max(0.0)
                };
                if t1 == f64::INFINITY && t2 == f64::INFINITY {
                    return QpStatus::Infeasible;
                }
                let t = t1.min(t2);
                for (l, rk) in self.lambda.iter_mut().zip(r) {
                    *l -= t * rk;
                }
                lam_p += t;
                if !dependent {
                    axpy(t, self.ws.primal_direction(), &mut self.x);
                }
                match block {
                    Some(k) if t1 < t2 => {
                        self.lambda[k] = 0.0;
                        self.remove_at(k);
                    }
                    _ => {
                        self.ws.push(h);
                        self.active.push(p);
                        self.lambda.push(lam_p);
                        self.is_active[p] = true;
                        break;
                    }
                }
            }
        }
        QpStatus::Optimal
    }

    /// Runs the method on validated data (rows synchronised); returns the status and the
    /// iteration count.
    fn run(&mut self, qp: &QpRef<'_>) -> (QpStatus, u32) {
        self.x0_is_zero = self
            .hessian
            .unconstrained_minimiser(qp.q, &mut self.tmp, &mut self.x0);
        self.active.clear();
        self.lambda.clear();
        self.n_eq_active = 0;
        self.active_sorted_at = None;
        self.preferred.fill(false);
        if let Built::ZeroRowViolated(_) = self.cons.build(qp, self.settings.primal_tol) {
            self.x.copy_from_slice(&self.x0);
            return (QpStatus::Infeasible, 0);
        }
        if self.warm_pending && self.try_guess() {
            return (QpStatus::Optimal, 0);
        }
        self.x.copy_from_slice(&self.x0);
        self.lambda.clear();
        self.is_active.fill(false);
        self.ws.reset();
        let mut iterations = 0;
        for id in 0..self.cons.n_eq() {
            iterations += 1;
            if self.ws.len() < self.dims.n && self.add_forced(id) {
                self.n_eq_active += 1;
            } else if self.cons.slack(id, &self.x).abs() > self.primal_tol(id) {
                return (QpStatus::Infeasible, iterations);
            }
        }
        (self.dual_loop(&mut iterations), iterations)
    }

    /// Writes `x`, the multipliers (in the problem's own scaling and signs) and the active set.
    fn write_solution(&self, out: &mut QpSolution) {
        out.x.copy_from_slice(&self.x);
        out.y_ineq.fill(0.0);
        out.y_eq.fill(0.0);
        out.z_box.fill(0.0);
        out.active_ineq.fill(false);
        out.active_box.fill(BoundState::Free);
        for (pos, (&id, &lam)) in self.active.iter().zip(&self.lambda).enumerate() {
            let c = self.cons.get(id);
            let lam = if pos < self.n_eq_active {
                lam
            } else {
                lam.max(0.0)
            };
            match c.origin {
                Origin::Eq(i) => out.y_eq[i] = -lam * c.scale,
                Origin::Ineq(i) => {
                    out.y_ineq[i] = lam * c.scale;
                    out.active_ineq[i] = true;
                }
                Origin::Lower(i) => {
                    out.z_box[i] = -lam;
                    out.active_box[i] = BoundState::Lower;
                }
                Origin::Upper(i) => {
                    out.z_box[i] = lam;
                    out.active_box[i] = BoundState::Upper;
                }
            }
        }
    }
}

/// Stable insertion sort by `key`: for the few rows of a working set it beats the general sort's
/// set-up, and it allocates nothing.
fn sort_by_key_small(ids: &mut [usize], key: impl Fn(usize) -> u64) {
    for i in 1..ids.len() {
        let (id, k) = (ids[i], key(ids[i]));
        let mut j = i;
        while j > 0 && key(ids[j - 1]) > k {
            ids[j] = ids[j - 1];
            j -= 1;
        }
        ids[j] = id;
    }
}

impl QpSolver for ActiveSetSolver {
    type Settings = ActiveSetSettings;
    const NAME: &'static str = "active-set";

    fn new(dims: QpDims, settings: ActiveSetSettings) -> Result<Self, QpError> {
        settings.check()?;
        let QpDims { n, m_ineq, m_eq } = dims;
        Ok(Self {
            dims,
            settings,
            hessian: Hessian::new(n),
            cons: Constraints::new(n, m_ineq, m_eq),
            ws: WorkingSet::new(n),
            x0: vec![0.0; n],
            x0_is_zero: true,
            x: vec![0.0; n],
            tmp: vec![0.0; n],
            guess: GuessCheck::new(n),
            guess_ids: Vec::with_capacity(m_eq + m_ineq + 2 * n),
            preferred: vec![false; m_eq + m_ineq + 2 * n],
            active: Vec::with_capacity(m_eq + m_ineq + 2 * n),
            lambda: Vec::with_capacity(n),
            n_eq_active: 0,
            is_active: vec![false; m_eq + m_ineq + 2 * n],
            warm_ineq: vec![false; m_ineq],
            warm_box: vec![BoundState::Free; n],
            warm_ids: Vec::with_capacity(n),
            warm_layout: None,
            warm_sorted_at: None,
            active_sorted_at: None,
            warm_pending: false,
        })
    }

    fn dims(&self) -> QpDims {
        self.dims
    }

    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError> {
        // The checks of `check_problem`, except that matrices bit-identical to the last validated
        // ones are neither checked nor factored or normalised again.
        let n = self.dims.n;
        check_shape(self.dims, qp)?;
        let p = qp.p.as_slice();
        let p_known = self.hessian.holds(p);
        if !p_known {
            check_finite_matrix("P", p, n)?;
        }
        self.cons.sync_rows(qp)?;
        check_vectors(self.dims, qp)?;
        check_solution(self.dims, out)?;
        if !p_known {
            self.hessian.refactor(p, Self::NAME)?;
        }
        let (mut status, iterations) = self.run(qp);
        // Without iterations the multipliers are none, or those of an accepted guess, whose check
        // fails on any non-finite one.
        let finite = all_finite(&self.x) && (iterations == 0 || all_finite(&self.lambda));
        if !finite {
            status = QpStatus::NumericalTrouble;
            self.x.fill(0.0);
            self.active.clear();
            self.lambda.clear();
        }
        self.write_solution(out);
        if status == QpStatus::Optimal && self.settings.warm_start {
            self.warm_ineq.copy_from_slice(&out.active_ineq);
            self.warm_box.copy_from_slice(&out.active_box);
            self.warm_ids.clear();
            self.warm_ids
                .extend_from_slice(&self.active[self.n_eq_active..]);
            self.warm_layout = Some(self.cons.layout());
            self.warm_sorted_at = self.active_sorted_at;
            self.warm_pending = true;
        } else {
            self.warm_pending = false;
        }
        Ok(QpInfo {
            status,
            iterations,
            objective: self
                .hessian
                .diagonal_objective(qp.q, self.x0_is_zero, &out.x)
                .unwrap_or_else(|| qp.objective(&out.x)),
        })
    }

    /// `true` whatever [`ActiveSetSettings::warm_start`] says: that setting decides only whether
    /// a solve remembers its own working set; a guess handed over is always tried first.
    fn supports_warm_start(&self) -> bool {
        true
    }

    fn warm_start_from(&mut self, guess: &QpSolution) {
        if guess.active_ineq.len() == self.dims.m_ineq && guess.active_box.len() == self.dims.n {
            // The active set this solver remembers already (a control loop handing back the
            // solution the last solve wrote): its constraint ids, and their order, stay valid.
            let remembered = self.warm_layout.is_some()
                && guess.active_ineq == self.warm_ineq
                && guess.active_box == self.warm_box;
            if !remembered {
                self.warm_ineq.copy_from_slice(&guess.active_ineq);
                self.warm_box.copy_from_slice(&guess.active_box);
                self.warm_layout = None;
            }
            self.warm_pending = true;
        }
    }

    fn reset_warm_start(&mut self) {
        self.warm_pending = false;
    }

    /// With [`ActiveSetSettings::warm_start`]: an optimal solve remembers its working set.
    fn continues_from_last_solve(&self) -> bool {
        self.settings.warm_start
    }
}
