//! Conflicts between soft tasks, and the slack weight that eases off where two of them turn
//! against each other.
//!
//! # The mechanism
//!
//! Two soft rows `a_1 . u + delta_1 >= b_1`, `a_2 . u + delta_2 >= b_2` whose `u`-parts turn
//! nearly antiparallel, `a_2 = -c a_1 + e` with `c > 0` and `|e|` small, can both be met only
//! through the small part `e` of `u` off their common direction: `|u| ~ (b_2 + c b_1) / |e|`.
//! With a dear slack (`l` large in `|u|_W^2 + l |delta|^2`) the QP pays that rather than relax,
//! so the solution `u*(x)` is continuous but nearly discontinuous across the configurations where
//! the rows align; a sampled loop slides along them and the command flips sign every step
//! ("chattering"). Conflicting tracking tasks that come to rest end exactly there: at rest their
//! rows balance, that is, they are antiparallel. This is the algorithmic singularity of
//! task-priority control (Nakamura and Hanafusa 1986; Chiaverini 1997), and `1 / l` plays the
//! part of the damping factor `lambda^2` of damped least squares.
//!
//! # The cure
//!
//! As with damping that only grows near a singularity (Nakamura and Hanafusa's singularity-robust
//! inverse with a variable damping factor; Chiaverini's damping that acts on the lower-priority
//! task only, so that the higher one stays exact), the controller lowers the slack weight of
//! the *lower* task of a conflict, only while the conflict lasts. For a soft row `r` of task
//! `i` with unit `u`-part `n_r`, the conflict measure is `rho_i (1 - d_r^2)`:
//!
//! ```text
//! d_r^2 = min over mu >= 0 of |n_r + sum_j mu_j n_j|^2 + sum_j w_j mu_j^2,   w_j = w_0 + (1 - e_j) / e_j
//! ```
//!
//! over the rows `j` of the soft tasks not below `i`: how nearly they can cancel row `r` (for
//! one other row, `1 - d^2 = cos^2 / (1 + w)` if the two are antiparallel, 0 if not). The
//! degree `e_j = rho_j (1 - a_ij)` fades a task that is not, or only partly, inserted, and a
//! task that `K` puts below `i` (`a_ij` in `[0, 1]` read from the rows of `K`, see
//! `priority_degrees`): tasks on one level, or half-way through a swap, weigh each other fully;
//! a task fully below weighs nothing in the measure of the task above it. The ridge `w_0 =
//! 1e-3` keeps the projection unique (so continuous in the rows). With `c_i` the largest
//! measure of task `i`'s rows, its slack weight becomes `l f_i`, `f_i` following
//!
//! ```text
//! f(1 - c_i),    f(s) = floor^(1 - s / onset) for s < onset,  1 for s >= onset
//! ```
//!
//! with `|d ln f_i / dt| <= rate` (a weight that swings by a factor of 10,000 within a few
//! steps would make the command swing as fast), and `floor` divided by `A_i`, how much the
//! tasks below `i` make its slack dearer (`ChainGains`: relaxing `i` forces them to relax by
//! `kappa` times as much, so a mid-stack task needs a floor `1 + kappa^2` times lower for the
//! same effect). The QP's slack variables are the scaled
//! `sigma_i = sqrt(f_i) delta_i`, so its cost is `|u|_W^2 + l |sigma|^2` and `P` never changes;
//! `K` acts on `sigma`, the slacks the cost weighs equally: the same matrix, so the same
//! well-formedness, and a lower task that relaxes by `delta_j` lets the one above it relax by
//! `sqrt(f_j) delta_j / kappa` only, which keeps the higher task of a conflict accurate. The
//! target of `f_i` is continuous in `rho`, `K` and the directions of the rows (not where a row
//! vanishes, as a tracking task's does on its target: its direction is then undefined), and
//! `f_i` follows it Lipschitz in time, so the QP's solution stays continuous in time; the
//! safety rows stay hard and `K` is untouched, so the QP stays feasible. Two soft rows take a
//! closed form; more take projected Gauss-Seidel sweeps, eight from zero, then two from the
//! row's coefficients of its last measure (fewer once no coefficient moves by more than `1e-6`):
//! the projection is unique (the ridge), so a continuous function of the rows, and successive
//! measures converge to it; the bounded rate of `f_i` keeps the command continuous whatever the
//! measure's accuracy.
//!
//! `floor = 1` turns the rule off.

use crate::error::{check_finite, ConfigError};

/// The conflict damping of the slack weights (the crate docs' *Conflicts and chattering*):
/// the weight of soft task `i` is `l f_i`, with `f_i` following `f(1 - c_i)`, `c_i` in `[0, 1]`
/// the task's conflict measure against the tasks not below it, `f(s) = floor^(1 - s / onset)`
/// below `onset` and 1 above, and `ln f_i` moving at most `rate` per second of the steps' time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConflictDamping {
    floor: f64,
    onset: f64,
    rate: f64,
}

impl ConflictDamping {
    /// The floor of [`ConflictDamping::recommended`]: a slack at most 10,000 times cheaper, for
    /// a task with nothing below it (the floor is divided by how much the tasks below make a
    /// task's slack dearer, `1 + kappa^2` for one level below at rest).
    pub const RECOMMENDED_FLOOR: f64 = 1e-4;
    /// The onset of [`ConflictDamping::recommended`]: any conflict lowers the weight.
    pub const RECOMMENDED_ONSET: f64 = 1.0;
    /// The rate of [`ConflictDamping::recommended`], 1/s: the whole way from `l` to `floor l`
    /// of a bottom task (`ln 1e-4 = -9.2`) takes at least 0.18 s.
    pub const RECOMMENDED_RATE: f64 = 50.0;

    /// The rule with `floor` (the smallest factor on `l`, in `(0, 1]`), `onset` (the value
    /// of `s = 1 - c` below which the weight is lowered, in `(0, 1]`; for two rows `s` is
    /// about `1 - cos^2` of their angle when they are antiparallel) and `rate` (the largest
    /// `|d ln f / dt|`, 1/s, in `(0, inf]`; infinite: `f` follows the conflict at once).
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`] or [`ConfigError::OutOfRange`] naming `conflict floor`,
    /// `conflict onset` or `conflict rate`.
    pub fn new(floor: f64, onset: f64, rate: f64) -> Result<Self, ConfigError> {
        for (what, value) in [("conflict floor", floor), ("conflict onset", onset)] {
            check_finite(what, &[value])?;
            if !(value > 0.0 && value <= 1.0) {
                return Err(ConfigError::OutOfRange {
                    what,
                    value,
                    range: "(0, 1]",
                });
            }
        }
        if rate.is_nan() || rate <= 0.0 {
            return Err(ConfigError::OutOfRange {
                what: "conflict rate",
                value: rate,
                range: "(0, inf]",
            });
        }
        Ok(Self { floor, onset, rate })
    }

    /// `floor = 1e-4`, `onset = 1`, `rate = 50 /s`: the best of the measured candidates
    /// (docs/benchmarks.md#conflicts-chattering-and-the-conflict-damping), and the builder's default.
    pub const fn recommended() -> Self {
        Self {
            floor: Self::RECOMMENDED_FLOOR,
            onset: Self::RECOMMENDED_ONSET,
            rate: Self::RECOMMENDED_RATE,
        }
    }

    /// No damping: every slack keeps the weight `l` (the paper's QP).
    pub const fn off() -> Self {
        Self {
            floor: 1.0,
            onset: 1.0,
            rate: f64::INFINITY,
        }
    }

    /// Whether the rule changes nothing (`floor = 1`).
    pub fn is_off(&self) -> bool {
        self.floor >= 1.0
    }

    /// The smallest factor on `l`.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// The `s = 1 - c` below which the weight is lowered.
    pub fn onset(&self) -> f64 {
        self.onset
    }

    /// The largest `|d ln f / dt|`, 1/s.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The factor `f(s)` on `l` for `s = 1 - c` in `[0, 1]`: 1 for `s >= onset`,
    /// `floor^(1 - s / onset)` below (log-linear: continuous, `floor` at `s = 0`).
    #[inline]
    pub fn factor(&self, s: f64) -> f64 {
        if s >= self.onset {
            1.0
        } else {
            self.floor.powf(1.0 - s.max(0.0) / self.onset)
        }
    }

    /// The factor after `elapsed` seconds from `previous` towards `target` (both factors in
    /// `(0, 1]`), `ln f` moving at most `rate * elapsed`.
    #[inline]
    pub fn follow(&self, previous: f64, target: f64, elapsed: f64) -> f64 {
        let step = self.rate * elapsed.max(0.0);
        if step.is_nan() || step == f64::INFINITY {
            return target;
        }
        let ratio = step.exp();
        target.clamp(previous / ratio, (previous * ratio).min(1.0))
    }
}

/// The conflict one soft task is in at the last step ([`crate::TaskReport::conflict`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conflict<'a> {
    /// The soft task not below this one whose row does the most to cancel this task's.
    pub with: &'a str,
    /// `cos theta` between the two rows' `u`-parts (`-1`: exactly antiparallel).
    pub cos: f64,
    /// The task's conflict measure `c_i` in `[0, 1]` against the tasks not below it.
    pub measure: f64,
}

/// A soft row the conflict pass looks at.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SoftRow {
    /// The row in the controller's row buffers.
    pub(crate) row: usize,
    /// Its slack.
    pub(crate) slack: usize,
}

/// Up to this many soft rows, every row is measured at every step.
pub(crate) const ROWS_EVERY_STEP: usize = 4;
/// With more soft rows, rows measured again per step, in turn (see [`ConflictState::update`]).
pub(crate) const ROWS_PER_STEP: usize = 1;
/// The most sweeps of projected Gauss-Seidel in one cone projection from zero.
const SWEEPS: usize = 8;
/// The most sweeps from the coefficients of the row's last measure.
const WARM_SWEEPS: usize = 2;
/// A projection stops at the sweep whose largest change of a coefficient is at most this (the
/// coefficients multiply unit rows, so this is an accuracy of the measure of about the same
/// size).
const PGS_TOL: f64 = 1e-6;
/// The ridge `w_0` on every cone coefficient: keeps the projection unique and continuous even
/// when the other rows are themselves dependent.
const RIDGE: f64 = 1e-3;

/// Per slack, the conflict measure and the main partner: written by [`ConflictState::update`].
#[derive(Debug, Clone)]
pub(crate) struct ConflictState {
    /// `c_i` per slack.
    pub(crate) measure: Vec<f64>,
    /// `cos theta` between the slack's row and its main partner's (0 when none).
    pub(crate) cos: Vec<f64>,
    /// The main partner's slack per slack.
    pub(crate) with: Vec<Option<usize>>,
    /// The Gram matrix of the current row's candidates' unit `u`-parts (scratch, `c x c` of
    /// `R x R`).
    gram: Vec<f64>,
    /// Whether each soft row has a direction (scratch).
    live: Vec<bool>,
    /// `1 / |a_k|` per soft row (scratch).
    inv_norm: Vec<f64>,
    /// Per soft row `r`, the cone coefficients `mu` of its last measure (`R x R`, row `r`
    /// holding `r`'s), the start of its next projection.
    warm: Vec<f64>,
    /// Whether `warm` holds coefficients of a measure since the last reset.
    warm_valid: bool,
    /// Per candidate of the projection under way (scratch): `g + N mu`, the coefficients `mu`,
    /// the cosines `g` with the current row, `1 / (1 + w_j)` and the ridge `w_j`.
    lin: Vec<f64>,
    mu: Vec<f64>,
    g_r: Vec<f64>,
    inv_diag: Vec<f64>,
    ridge: Vec<f64>,
    /// The rows that may enter the cone of the current row (scratch).
    cand: Vec<usize>,
    /// Per soft row: its last measure `rho_i (1 - d_r^2)`, main partner's slack and cosine.
    row_measure: Vec<f64>,
    row_with: Vec<Option<usize>>,
    row_cos: Vec<f64>,
    /// Which of the interleaved groups of rows the next step refreshes.
    phase: usize,
    /// Whether every row's stored measure is from a refresh since the last reset.
    primed: bool,
}

impl ConflictState {
    /// No conflict anywhere.
    pub(crate) fn clear(&mut self) {
        self.measure.fill(0.0);
        self.cos.fill(0.0);
        self.with.fill(None);
        self.primed = false;
        self.warm_valid = false;
    }

    pub(crate) fn new(n_soft: usize, n_soft_rows: usize) -> Self {
        Self {
            measure: vec![0.0; n_soft],
            cos: vec![0.0; n_soft],
            with: vec![None; n_soft],
            gram: vec![0.0; n_soft_rows * n_soft_rows],
            live: vec![false; n_soft_rows],
            inv_norm: vec![0.0; n_soft_rows],
            warm: vec![0.0; n_soft_rows * n_soft_rows],
            warm_valid: false,
            lin: vec![0.0; n_soft_rows],
            mu: vec![0.0; n_soft_rows],
            g_r: vec![0.0; n_soft_rows],
            inv_diag: vec![0.0; n_soft_rows],
            ridge: vec![0.0; n_soft_rows],
            cand: Vec::with_capacity(n_soft_rows),
            row_measure: vec![0.0; n_soft_rows],
            row_with: vec![None; n_soft_rows],
            row_cos: vec![0.0; n_soft_rows],
            phase: 0,
            primed: false,
        }
    }

    /// For every soft row `r` (unit `u`-part `n_r`), the squared distance `d_r^2` from `-n_r` to
    /// the cone spanned by the other soft tasks' rows, each coefficient `mu_j >= 0` paying the
    /// ridge `w_j mu_j^2`, `w_j = w_0 + (1 - rho_j) / rho_j` (a task that is not inserted is
    /// not in the cone):
    ///
    /// ```text
    /// d_r^2 = min over mu >= 0 of |n_r + sum_j mu_j n_j|^2 + sum_j w_j mu_j^2      (in [0, 1])
    /// ```
    ///
    /// `d_r^2 = 0` when the other rows can cancel `n_r` (the rows are positively dependent: no
    /// `u` makes all of them grow, and the QP meets them only through a huge `u`). For one other
    /// row it is `1 - cos^2` if the rows are antiparallel (`cos < 0`), 1 if not. The task's
    /// measure is `c_i = max over its rows of rho_i (1 - d_r^2)`.
    ///
    /// With `every_row` false and more than [`ROWS_EVERY_STEP`] soft rows, only one of
    /// `ceil(R / ROWS_PER_STEP)` interleaved groups of rows (`r = phase, phase + stride, ..`) is
    /// measured again, in turn, and the others keep their last measure: each row's is then at
    /// most `stride - 1` steps old (15 for 16 rows), and a step's cost stays even. The factors
    /// follow their targets at a bounded rate ([`ConflictDamping::follow`]: at the recommended
    /// 50 /s, 184 ms from `f = 1` to the floor), so a target held for a few steps still gives
    /// factors Lipschitz in time, and one up to 15 ms old delays their response by less than a
    /// tenth of its length.
    ///
    /// A measured row costs the cosines among its candidates only (the part of the Gram matrix
    /// its projection reads), and its projection starts from its last coefficients.
    pub(crate) fn update(
        &mut self,
        rows: &[SoftRow],
        a: &[f64],
        n_u: usize,
        rho: &[f64],
        above: &[f64],
        every_row: bool,
    ) {
        self.measure.fill(0.0);
        self.cos.fill(0.0);
        self.with.fill(None);
        let n = rows.len();
        let n_soft = rho.len();
        let row = |r: usize| &a[r * n_u..(r + 1) * n_u];
        if let [r0, r1] = rows {
            if r0.slack != r1.slack {
                self.update_pair(*r0, *r1, row(r0.row), row(r1.row), rho, above);
                return;
            }
        }
        // A row takes part only if its task is inserted (rho > 0) and it has a direction; with
        // the live rows all of one task there is no conflict to measure.
        let mut first_live_task = None;
        let mut two_tasks = false;
        for k in 0..n {
            let norm2 = dot(row(rows[k].row), row(rows[k].row));
            let live = rho[rows[k].slack] > 0.0 && norm2 > f64::MIN_POSITIVE;
            self.live[k] = live;
            self.inv_norm[k] = norm2;
            if live {
                let slack = rows[k].slack;
                two_tasks |= first_live_task.is_some_and(|first| first != slack);
                first_live_task.get_or_insert(slack);
            }
        }
        if !two_tasks {
            self.primed = false;
            self.warm_valid = false;
            return;
        }
        // 1 / |a_k| per live row, so that an angle costs a dot product and two products.
        for (inv_norm, &live) in self.inv_norm[..n].iter_mut().zip(&self.live) {
            *inv_norm = if live { 1.0 / inv_norm.sqrt() } else { 0.0 };
        }
        let stride = if every_row || !self.primed || n <= ROWS_EVERY_STEP {
            1
        } else {
            n.div_ceil(ROWS_PER_STEP)
        };
        let phase = if stride == 1 { 0 } else { self.phase % stride };
        self.phase = (phase + 1) % stride.max(1);
        self.primed = true;
        // The cosine of rows k and l (both live), into the Gram matrix of unit rows.
        let cosine = |k: usize, l: usize, inv_norm: &[f64]| {
            let g = dot(row(rows[k].row), row(rows[l].row));
            (g * inv_norm[k] * inv_norm[l]).clamp(-1.0, 1.0)
        };
        for r in (phase..n).step_by(stride) {
            let own = rows[r].slack;
            (self.row_measure[r], self.row_with[r], self.row_cos[r]) = (0.0, None, 0.0);
            if !self.live[r] {
                self.warm[r * n..(r + 1) * n].fill(0.0);
                continue;
            }
            // The live rows of the tasks not below this one (the candidates, `c` of them), each
            // with its ridge and its cosine `g` with row r. If none is at an obtuse angle (every
            // g_j >= 0), mu = 0 is optimal (every term of the objective is >= 0 for mu >= 0):
            // measure 0. The projection works on compact copies indexed by candidate.
            self.cand.clear();
            let mut obtuse = false;
            for (j, rj) in rows.iter().enumerate() {
                let degree = rho[rj.slack].min(1.0) * (1.0 - above[own * n_soft + rj.slack]);
                if rj.slack != own && self.live[j] && degree > 0.0 {
                    let ci = self.cand.len();
                    self.cand.push(j);
                    self.ridge[ci] = ridge(degree);
                    self.inv_diag[ci] = 1.0 / (1.0 + self.ridge[ci]);
                    let g = cosine(r, j, &self.inv_norm);
                    self.g_r[ci] = g;
                    obtuse |= g < 0.0;
                }
            }
            let warm_row = &mut self.warm[r * n..(r + 1) * n];
            if !obtuse {
                warm_row.fill(0.0);
                continue;
            }
            let c = self.cand.len();
            // The Gram matrix N among the candidates (`c x c`, unit diagonal), the only part the
            // projection reads (rows of one task need their angle too: both may be in the cone
            // of another task's row).
            let gram = &mut self.gram[..c * c];
            for (ci, &j) in self.cand.iter().enumerate() {
                gram[ci * c + ci] = 1.0;
                for (cl, &l) in self.cand.iter().enumerate().skip(ci + 1) {
                    let cos = cosine(j, l, &self.inv_norm);
                    gram[ci * c + cl] = cos;
                    gram[cl * c + ci] = cos;
                }
            }
            // Projected Gauss-Seidel on mu' (N + W) mu + 2 mu' g from the row's coefficients of
            // its last measure (zero for rows no longer candidates), keeping `lin = g + N mu` up
            // to date: a coordinate that does not move costs O(1), one that moves one axpy.
            if !self.warm_valid {
                warm_row.fill(0.0);
            }
            let (mu, lin) = (&mut self.mu[..c], &mut self.lin[..c]);
            for (m, &j) in mu.iter_mut().zip(&self.cand) {
                *m = warm_row[j];
            }
            lin.copy_from_slice(&self.g_r[..c]);
            for (ci, &start) in mu.iter().enumerate() {
                if start > 0.0 {
                    axpy(start, &gram[ci * c..(ci + 1) * c], lin);
                }
            }
            // From the last coefficients a few sweeps follow the projection as the rows move
            // (each measure goes on converging from the last); from zero, the full count.
            let warm = mu.iter().any(|&m| m != 0.0);
            let sweeps = if warm { WARM_SWEEPS } else { SWEEPS };
            for _ in 0..sweeps {
                let mut largest_move = 0.0_f64;
                for ci in 0..c {
                    let old = mu[ci];
                    // The gradient without mu_j's own term: g_j + sum_{k != j} N_jk mu_k.
                    let grad = lin[ci] - old;
                    let new = (-grad * self.inv_diag[ci]).max(0.0);
                    if new != old {
                        mu[ci] = new;
                        let step = new - old;
                        largest_move = largest_move.max(step.abs());
                        axpy(step, &gram[ci * c..(ci + 1) * c], lin);
                    }
                }
                // Converged (or a fixed point: the next sweeps would change nothing).
                if largest_move <= PGS_TOL || c == 1 {
                    break;
                }
            }
            // Back into the row's coefficients; rows that left the candidates keep none.
            warm_row.fill(0.0);
            for (&m, &j) in mu.iter().zip(&self.cand) {
                warm_row[j] = m;
            }
            // The objective |n_r + N mu|^2 + mu' W mu - 1 = mu' lin + g' mu + mu' W mu.
            let mut value = 0.0;
            for ci in 0..c {
                let m = mu[ci];
                value += m * (lin[ci] + self.g_r[ci] + self.ridge[ci] * m);
            }
            self.row_measure[r] = rho[own].clamp(0.0, 1.0) * (-value).clamp(0.0, 1.0);
            // The main partner: the row with the largest coefficient.
            let (mut best, mut best_mu) = (None, 0.0);
            for (ci, &m) in mu.iter().enumerate() {
                if m > best_mu {
                    (best, best_mu) = (Some(ci), m);
                }
            }
            if let Some(ci) = best {
                self.row_with[r] = Some(rows[self.cand[ci]].slack);
                self.row_cos[r] = self.g_r[ci];
            }
        }
        self.warm_valid = true;
        // Each task: its strongest row (the first of equal ones, in row order).
        for (k, row) in rows.iter().enumerate() {
            let own = row.slack;
            if self.row_measure[k] > self.measure[own] {
                self.measure[own] = self.row_measure[k];
                if let Some(with) = self.row_with[k] {
                    self.with[own] = Some(with);
                    self.cos[own] = self.row_cos[k];
                }
            }
        }
    }
}

impl ConflictState {
    /// [`ConflictState::update`] for exactly two soft rows of different tasks, in closed form:
    /// with one candidate the cone projection gives `1 - d_0^2 = cos^2 / (1 + w_1)` for an
    /// obtuse angle (0 otherwise), and likewise for row 1.
    fn update_pair(
        &mut self,
        r0: SoftRow,
        r1: SoftRow,
        a0: &[f64],
        a1: &[f64],
        rho: &[f64],
        above: &[f64],
    ) {
        let n_soft = rho.len();
        let (rho0, rho1) = (rho[r0.slack].min(1.0), rho[r1.slack].min(1.0));
        // How far each is inserted and not below the other: the cone of row 0 holds row 1 with
        // this degree, and the other way round.
        let d10 = rho1 * (1.0 - above[r0.slack * n_soft + r1.slack]);
        let d01 = rho0 * (1.0 - above[r1.slack * n_soft + r0.slack]);
        if !(rho0 > 0.0 && rho1 > 0.0 && (d10 > 0.0 || d01 > 0.0)) {
            return;
        }
        let (n0, n1, g) = dot3(a0, a1);
        let denom = n0 * n1;
        if !(n0 > f64::MIN_POSITIVE && n1 > f64::MIN_POSITIVE && g < 0.0 && denom.is_finite()) {
            return;
        }
        let cos2 = (g * g / denom).min(1.0);
        let cos = -cos2.sqrt();
        for (own, other, rho_own, degree) in [(r0, r1, rho0, d10), (r1, r0, rho1, d01)] {
            if degree > 0.0 {
                self.measure[own.slack] = rho_own * (cos2 / (1.0 + ridge(degree))).min(1.0);
                self.cos[own.slack] = cos;
                self.with[own.slack] = Some(other.slack);
            }
        }
    }
}

/// The ridge `w = w_0 + (1 - e) / e` of a row of a task that takes part by degree `e` in `(0,
/// 1]` (its insertion gain times how far `K` leaves it not below the task measured): `w_0` for
/// a task fully inserted and above or level, growing without bound as either fades, which takes
/// the row out of the cone.
#[inline]
fn ridge(degree: f64) -> f64 {
    RIDGE + (1.0 - degree) / degree
}

/// How far each soft task is above each other in `K` (`n_k x n_soft`, row-major), into `above`
/// (`n_soft x n_soft`, `above[i * n_soft + j]` the degree of "`i` above `j`", in `[0, 1]`).
///
/// A row `sum_r K_ri delta_i <= 0` bounds the slack of every task with `K_ri > 0` by those of
/// the others in the row: it puts `i` above `j` (`K_rj != 0`) by `min(1, 2 K_ri / (K_ri +
/// |K_rj|))`: 1 for `delta_i <= delta_j / kappa` or any stricter ratio, falling to 0 as the row
/// turns through `K_ri = 0` (a rotating pair passes through `[-1, -1]`, which binds nothing).
/// Relations compose along chains (a chain stack has rows between neighbouring levels only):
/// the result is the closure under products, the largest product of degrees along any path.
/// It is a continuous function of `K` wherever the rows keep their support.
pub(crate) fn priority_degrees(k: &[f64], n_soft: usize, above: &mut [f64]) {
    above.fill(0.0);
    if n_soft == 0 {
        return;
    }
    for row in k.chunks_exact(n_soft) {
        for (i, &ki) in row.iter().enumerate() {
            if ki <= 0.0 {
                continue;
            }
            for (j, &kj) in row.iter().enumerate() {
                if j != i && kj != 0.0 {
                    let d = (2.0 * ki / (ki + kj.abs())).min(1.0);
                    let e = &mut above[i * n_soft + j];
                    *e = e.max(d);
                }
            }
        }
    }
    // Max-product closure (Floyd-Warshall): degrees are <= 1, so simple paths suffice.
    for m in 0..n_soft {
        for i in 0..n_soft {
            let d_im = above[i * n_soft + m];
            if i == m || d_im == 0.0 {
                continue;
            }
            for j in 0..n_soft {
                if j != i && j != m {
                    let via = d_im * above[m * n_soft + j];
                    let e = &mut above[i * n_soft + j];
                    *e = e.max(via);
                }
            }
        }
    }
}

/// How much dearer the slack of each soft task is made by the tasks below it: relaxing task `i`
/// by `sigma_i` forces every task `j` that a row of `K` puts below it to relax by `r_ij sigma_i`,
/// `r_ij = K_ri / |K_rj|` (`kappa` at rest), and so on down the stack, so the cost of `sigma_i`
/// is `l A_i sigma_i^2` with `A_i = 1 + sum_j r_ij^2 A_j`. The ratios are capped at `1e3` (a row
/// whose lower entry passes through 0) and `A` at `1e12`.
///
/// The links `(i, j, r_ij^2)` of `K` are gathered once per call (a pairwise row has one), then
/// the fixed point is found by passes over them (a chain of `L` levels settles after `L`
/// passes): `O(rows n + L links)`, not `O(L rows n^2)`.
#[derive(Debug, Clone)]
pub(crate) struct ChainGains {
    /// `A` of the pass under way.
    next: Vec<f64>,
    /// `(i, j, r_ij^2)` per link of `K` (capacity fixed at construction: no allocation).
    links: Vec<(usize, usize, f64)>,
}

impl ChainGains {
    /// Scratch for `n_soft` slacks and `K` of `n_k` rows: room for `n_soft` links per row (a
    /// pairwise row has one; a denser `K` beyond it takes the passes over its rows instead).
    pub(crate) fn new(n_soft: usize, n_k: usize) -> Self {
        Self {
            next: vec![1.0; n_soft],
            links: Vec::with_capacity(n_k * n_soft),
        }
    }

    /// `ln A_i` of `K` (`n_k x n_soft`, row-major) into `ln_gain` (`n_soft`).
    pub(crate) fn compute(&mut self, k: &[f64], n_soft: usize, ln_gain: &mut [f64]) {
        // A_i in ln_gain first, its logarithm at the end.
        let gain = ln_gain;
        gain.fill(1.0);
        if n_soft == 0 {
            return;
        }
        let ratio2 = |ki: f64, kj: f64| {
            let r = (ki / (-kj).max(ki * 1e-3)).min(1e3);
            r * r
        };
        self.links.clear();
        let mut gathered = true;
        'rows: for row in k.chunks_exact(n_soft) {
            for (i, &ki) in row.iter().enumerate() {
                if ki <= 0.0 {
                    continue;
                }
                for (j, &kj) in row.iter().enumerate() {
                    if j != i && kj < 0.0 {
                        if self.links.len() == self.links.capacity() {
                            gathered = false;
                            break 'rows;
                        }
                        self.links.push((i, j, ratio2(ki, kj)));
                    }
                }
            }
        }
        for _ in 0..n_soft {
            self.next.fill(1.0);
            if gathered {
                for &(i, j, r2) in &self.links {
                    self.next[i] += r2 * gain[j];
                }
            } else {
                for row in k.chunks_exact(n_soft) {
                    for (i, &ki) in row.iter().enumerate().filter(|(_, &ki)| ki > 0.0) {
                        for (j, &kj) in row.iter().enumerate() {
                            if j != i && kj < 0.0 {
                                self.next[i] += ratio2(ki, kj) * gain[j];
                            }
                        }
                    }
                }
            }
            let mut changed = false;
            for (g, &s) in gain.iter_mut().zip(self.next.iter()) {
                let next = s.min(1e12);
                changed |= next != *g;
                *g = next;
            }
            // A fixed point: the remaining passes would write the same values.
            if !changed {
                break;
            }
        }
        for g in gain.iter_mut() {
            *g = g.ln();
        }
    }
}

/// `(|x|^2, |y|^2, x . y)` in one pass.
#[inline]
fn dot3(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for (&a, &b) in x.iter().zip(y) {
        xx += a * a;
        yy += b * b;
        xy += a * b;
    }
    (xx, yy, xy)
}

#[inline]
/// `y += alpha * x`.
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No task above another (the measure then looks at all the other rows).
    const ALL: [f64; 9] = [0.0; 9];

    #[test]
    fn factor_is_continuous_and_bounded() {
        let d = ConflictDamping::new(0.01, 0.25, 2.0).unwrap();
        // ln f moves at most 2 per second, both ways, and never above 1.
        assert!((d.follow(1.0, 0.01, 0.5) - (-1.0_f64).exp()).abs() < 1e-15);
        assert!((d.follow(0.01, 1.0, 0.5) - 0.01 * 1.0_f64.exp()).abs() < 1e-15);
        assert_eq!(d.follow(0.5, 0.6, 10.0), 0.6);
        assert_eq!(d.follow(0.9, 1.0, 1.0), 1.0);
        assert_eq!(d.follow(0.5, 0.01, 0.0), 0.5);
        let instant = ConflictDamping::new(0.01, 0.25, f64::INFINITY).unwrap();
        assert_eq!(instant.follow(1.0, 0.01, 1e-3), 0.01);
        assert_eq!(d.factor(1.0), 1.0);
        assert_eq!(d.factor(0.25), 1.0);
        assert!((d.factor(0.25 - 1e-12) - 1.0).abs() < 1e-9);
        assert_eq!(d.factor(0.0), 0.01);
        assert!((d.factor(0.125) - 0.1).abs() < 1e-12);
        assert!(ConflictDamping::off().is_off());
        assert_eq!(ConflictDamping::off().factor(0.0), 1.0);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        for (f, o, r, what) in [
            (0.0, 1.0, 1.0, "conflict floor"),
            (1.5, 1.0, 1.0, "conflict floor"),
            (f64::NAN, 1.0, 1.0, "conflict floor"),
            (0.1, 0.0, 1.0, "conflict onset"),
            (0.1, f64::INFINITY, 1.0, "conflict onset"),
            (0.1, 1.0, 0.0, "conflict rate"),
            (0.1, 1.0, f64::NAN, "conflict rate"),
        ] {
            let err = ConflictDamping::new(f, o, r).unwrap_err();
            assert!(err.to_string().contains(what), "{err}");
        }
    }

    #[test]
    fn antiparallel_rows_of_different_tasks_conflict_parallel_ones_do_not() {
        let rows = [
            SoftRow { row: 0, slack: 0 },
            SoftRow { row: 1, slack: 1 },
            SoftRow { row: 2, slack: 2 },
        ];
        // Row 1 is -2 x row 0 tilted by a small angle; row 2 is parallel to row 0.
        let a = [1.0, 0.0, -2.0, 0.2, 3.0, 0.0];
        let mut st = ConflictState::new(3, 3);
        st.update(&rows, &a, 2, &[1.0, 1.0, 1.0], &ALL, true);
        let cos = -2.0 / (4.04_f64).sqrt();
        // One antiparallel partner: 1 - d^2 = cos^2 / (1 + w_0).
        assert!((st.cos[0] - cos).abs() < 1e-15);
        assert!((st.measure[0] - cos * cos / (1.0 + RIDGE)).abs() < 1e-12);
        assert_eq!(st.with, [Some(1), Some(0), Some(1)]);
        // Rows 0 and 2 are parallel: each conflicts with row 1 only, by the same amount.
        assert!((st.measure[2] - st.measure[0]).abs() < 1e-12);
        // Half-inserted task 1: its own measure halves, the others see it through w = 1.
        st.update(&rows, &a, 2, &[1.0, 0.5, 1.0], &ALL, true);
        assert!((st.measure[0] - cos * cos / (2.0 + RIDGE)).abs() < 1e-12);
        assert!(st.measure[1] <= 0.5 + 1e-12 && st.measure[1] > 0.49);
        // Not inserted at all: no conflict for anyone with it.
        st.update(&rows, &a, 2, &[1.0, 0.0, 1.0], &ALL, true);
        assert_eq!(st.measure, [0.0, 0.0, 0.0]);
        // A vanishing row: no conflict, no NaN.
        let a0 = [0.0, 0.0, -2.0, 0.2, 3.0, 0.0];
        st.update(&rows, &a0, 2, &[1.0, 1.0, 1.0], &ALL, true);
        assert_eq!(st.measure[0], 0.0);
        assert!(st.measure[1] > 0.98);
    }

    /// The closed form for two rows agrees with the general cone projection (the same two rows
    /// with a third, not inserted, row that takes the general path), with the two tasks on one
    /// level and with task 0 above task 1.
    #[test]
    fn the_pair_shortcut_matches_the_general_projection() {
        let two = [SoftRow { row: 0, slack: 0 }, SoftRow { row: 1, slack: 1 }];
        let three = [two[0], two[1], SoftRow { row: 2, slack: 2 }];
        let one_sided_2 = [0.0, 1.0, 0.0, 0.0];
        let one_sided_3 = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for (a, rho) in [
            ([1.0, 0.2, -0.7, -2.0, 0.1, 0.3, 0.5, 0.5, 0.5], [1.0, 0.7]),
            ([0.3, -1.0, 0.0, 0.1, 2.0, -0.4, 0.0, 1.0, 0.0], [0.2, 1.0]),
            ([1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 1.0, 1.0, 1.0], [1.0, 1.0]),
        ] {
            for (above_2, above_3) in [(&ALL[..4], &ALL[..]), (&one_sided_2, &one_sided_3)] {
                let mut fast = ConflictState::new(2, 2);
                fast.update(&two, &a[..6], 3, &rho, above_2, true);
                let mut general = ConflictState::new(3, 3);
                general.update(&three, &a, 3, &[rho[0], rho[1], 0.0], above_3, true);
                for s in 0..2 {
                    assert!(
                        (fast.measure[s] - general.measure[s]).abs() < 1e-14,
                        "{a:?}"
                    );
                    assert!((fast.cos[s] - general.cos[s]).abs() < 1e-14);
                    assert_eq!(fast.with[s], general.with[s]);
                }
                if above_2[1] == 1.0 {
                    // Task 0 is above task 1, not the other way: only task 1 is in conflict.
                    assert_eq!(fast.measure[0], 0.0);
                    assert_eq!(fast.with[0], None);
                }
            }
        }
    }

    /// The degrees read from K: a chain of three levels at rest, the closure through the middle
    /// level, a pair half-way through a rotation and a row that binds nothing.
    #[test]
    fn priority_degrees_follow_the_rows_of_k() {
        let kappa = 30.0;
        // Chain 0 > 1 > 2: rows between neighbours only.
        let k = [1.0, -1.0 / kappa, 0.0, 0.0, 1.0, -1.0 / kappa];
        let mut above = [0.0; 9];
        priority_degrees(&k, 3, &mut above);
        assert_eq!(above, [0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        // One pair, on the rotating path from [1, -1/kappa] through [-1, -1]: the degree falls
        // continuously from 1 to 0 as the first entry goes through 0, and stays 0 beyond.
        let mut above = [0.0; 4];
        let mut last = 1.0;
        for step in 0..=100 {
            let k0 = 1.0 - 2.0 * f64::from(step) / 100.0;
            priority_degrees(&[k0, -1.0], 2, &mut above);
            let d = above[1];
            assert!((0.0..=1.0).contains(&d) && d <= last + 1e-15, "{k0}: {d}");
            assert!((d - last).abs() < 0.05, "jump at {k0}: {last} -> {d}");
            assert_eq!(above[2], 0.0);
            last = d;
        }
        assert_eq!(last, 0.0);
        // The naive blend's midpoint, both forced hard: each is above the other.
        priority_degrees(&[0.5, 0.5], 2, &mut above);
        assert_eq!(above, [0.0, 1.0, 1.0, 0.0]);
    }

    /// The chain gains: a chain of three levels at rest costs `1 + kappa^2 (1 + kappa^2)` for
    /// the top slack, `1 + kappa^2` for the middle one and 1 for the bottom one; a pair half-way
    /// through a rotation (first entry 0) binds nothing and costs nothing more. The passes over
    /// the rows (no room for the links) give the same values.
    #[test]
    fn chain_gains_follow_the_rows_of_k() {
        let kappa: f64 = 30.0;
        let k = [1.0, -1.0 / kappa, 0.0, 0.0, 1.0, -1.0 / kappa];
        let k2 = kappa * kappa;
        for room in [2, 0] {
            let mut ln_gain = [0.0; 3];
            ChainGains::new(3, room).compute(&k, 3, &mut ln_gain);
            for (got, want) in ln_gain.iter().zip([1.0 + k2 * (1.0 + k2), 1.0 + k2, 1.0]) {
                assert!((got - want.ln()).abs() < 1e-12, "{room}: {ln_gain:?}");
            }
        }
        let mut ln_gain = [0.0; 2];
        ChainGains::new(2, 1).compute(&[0.0, -1.0], 2, &mut ln_gain);
        assert_eq!(ln_gain, [0.0, 0.0]);
    }

    /// Three rows 120 degrees apart in a plane: no pair is antiparallel (cos = -1/2), but
    /// together they cancel, and each one's measure is close to 1.
    #[test]
    fn three_rows_that_cancel_together_conflict() {
        let rows = [
            SoftRow { row: 0, slack: 0 },
            SoftRow { row: 1, slack: 1 },
            SoftRow { row: 2, slack: 2 },
        ];
        let (c, s) = (-0.5, 0.75_f64.sqrt());
        let a = [1.0, 0.0, 0.0, c, s, 0.0, c, -s, 0.0];
        let mut st = ConflictState::new(3, 3);
        st.update(&rows, &a, 3, &[1.0, 1.0, 1.0], &ALL, true);
        for &m in &st.measure {
            assert!(m > 0.99, "{:?}", st.measure);
        }
        // Tilt the third out of the plane: the cancellation is partial.
        let a = [1.0, 0.0, 0.0, c, s, 0.0, c, -s, 1.0];
        st.update(&rows, &a, 3, &[1.0, 1.0, 1.0], &ALL, true);
        assert!(
            st.measure[0] < 0.9 && st.measure[0] > 0.25,
            "{:?}",
            st.measure
        );
    }
}
