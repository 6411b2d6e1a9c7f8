//! Prioritization of soft tasks through linear constraints `K(t) delta <= 0` on their slacks.
//!
//! (Crate documentation to be completed: stacks, schedules, transitions.)

/// How a task's CBF row uses its insertion gain `rho(t)` (MATH.md section 6; paper Prop. 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InsertionForm {
    /// The paper's form: `a . u + delta >= rho * b`. At `rho = 0` the row still resists any
    /// decrease of `h` (it costs slack), so it is *not* inert before insertion.
    Paper,
    /// No effect at all before insertion, still continuous: `rho * (a . u) + delta >= rho * b`,
    /// which reads `delta >= 0` at `rho = 0`.
    #[default]
    Inert,
}

/// How a priority change moves `K` (MATH.md section 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TransitionMethod {
    /// `K` changes at once: the discontinuous baseline.
    Jump,
    /// The naive blend `(1 - s) K_before + s K_after`.
    Linear,
    /// Each pairwise row turns through the directions where it binds nothing (well-formed at every t).
    #[default]
    Rotate,
}

/// The prioritization the controller reads at every step: `K(t)` and `rho(t)` as pure functions of t.
///
/// Tasks are the controller's *soft* tasks, indexed `0..n_tasks()`; `K` has a constant number of
/// rows `n_rows()` and is written row-major (`n_rows x n_tasks`) as the constraint `K delta <= 0`.
/// Implementations must not allocate in `k_at` / `rho_at`.
pub trait Prioritization {
    /// Number of soft tasks (columns of `K`).
    fn n_tasks(&self) -> usize;
    /// Number of rows of `K` (constant over time).
    fn n_rows(&self) -> usize;
    /// Writes `K(t)` row-major into `k` (length `n_rows * n_tasks`).
    fn k_at(&self, t: f64, k: &mut [f64]);
    /// Writes `rho_m(t)` in `[0, 1]` for every task into `rho` (length `n_tasks`).
    fn rho_at(&self, t: f64, rho: &mut [f64]);
    /// How rows use `rho`.
    fn insertion_form(&self) -> InsertionForm;
}
