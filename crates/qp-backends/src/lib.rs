//! Dense convex quadratic programs, a solver trait, and interchangeable backends: the QP layer of
//! cbf-stack (Notomista et al., ICRA 2020).
//!
//! # The problem
//!
//! One dense problem type, [`QpRef`], in the qpsolvers convention:
//!
//! ```text
//! minimize 1/2 x'Px + q'x   subject to   G x <= h,   A x = b,   lb <= x <= ub
//! ```
//!
//! Borrowed views in, a caller-owned [`QpSolution`] out (x, multipliers, active set); a
//! [`QpInfo`] says what happened. Outcomes ([`QpStatus::Infeasible`], [`QpStatus::IterationLimit`],
//! ...) are values inside `Ok`; `Err(`[`QpError`]`)` is a broken contract (sizes, NaN or infinite
//! data, `lb > ub`, an asymmetric `P`, a `P` the backend cannot take), naming the field and index.
//! `h_i = +inf` and infinite bounds bind nothing; `h_i = -inf` is an error. Whatever the status,
//! `x` holds finite numbers.
//!
//! The layer knows nothing about robots: no units or frames enter here (the caller's variables
//! keep theirs, e.g. joint velocities in rad/s and dimensionless slacks).
//!
//! # The controller's QP
//!
//! The paper's controller (its eq. 10 with the priority rows `K delta <= 0`, and eq. 12 with
//! `K(t)`) solves, every control step, over `z = (u, delta)`:
//!
//! ```text
//! minimize   |u|^2 + l |delta|^2                    (P = diag(2, .., 2, 2l, .., 2l), q = 0)
//! subject to -a_m . u - delta_m <= -b_m            one row per soft task m
//!            -a_s . u           <= -b_s            one row per safety-critical task s
//!             K(t) delta        <= 0               priorities, e.g. delta_1 - delta_2 / kappa <= 0
//! ```
//!
//! with `a_m = dh_m/dsigma J g` (norms in the hundreds are common) and joint-limit rows that each
//! involve one variable. The backends are built for its traits: a diagonal `P` (detected, no
//! Cholesky), the unconstrained minimiser `z = 0`, rows of very different norms (every row is
//! normalised internally, so scaling a row by 1e-3..1e3 changes neither `x` nor the status),
//! single-variable rows (handled like bounds), degenerate rows (all zero: satisfied iff
//! `h_i >= -tol`, else `Infeasible`; a task on its target gives `0 >= -delta_m`), duplicated and
//! nearly parallel rows, many rows active at once.
//!
//! # Backends
//!
//! * [`ActiveSetSolver`] (feature `active-set`, default): a dual active-set method of the
//!   Goldfarb-Idnani family, dense, for strictly convex problems; warm-started from the previous
//!   solve's active set; allocates nothing after [`QpSolver::new`] (a clone may, during its
//!   first solves: `Vec::clone` keeps no spare capacity). Its type docs give the
//!   method, the statuses and what `x` holds on each.
//! * [`ClarabelSolver`] (feature `clarabel`): Clarabel's interior-point method as an independent
//!   second backend (verbose off, presolve off, infinite and all-zero rows left out).
//!
//! [`available_backends`] lists the compiled-in names (default first); [`Backend::from_name`] and
//! [`AnySolver`] choose one at run time (the CLI's `--backend NAME`); [`DefaultSolver`] is the
//! default backend's type. Features are additive; with neither backend only the trait and the
//! problem types remain.
//!
//! # Linear algebra: faer's storage, plain-loop kernels
//!
//! The active-set backend keeps its factors `L^{-T}` and the triangle `R` in faer `Mat`s, whose
//! columns are contiguous, and the working set's orthonormal basis `Q1` in one column-major
//! buffer (so a Givens rotation borrows two columns by splitting a slice), and runs every kernel
//! (the Cholesky of a dense `P`, products with `L^{-T}` and its transpose, Gram-Schmidt steps,
//! Givens rotations, back substitution, the warm-start Gram solve) as plain loops over those
//! column slices. The loops exploit what a general routine cannot see: unit normals
//! (single-variable rows and bounds cost `O(n)`), a diagonal or triangular `L^{-T}`, and the
//! active block's `q` columns (a row entering costs `O(q n)`, not `O(n^2)`); and they need no
//! scratch stack. Measured on a dense kernel of this size (`kernel/*` in `benches/solve.rs`, an
//! `n x n` matrix times a vector at n = 10), faer's `matmul` is not slower: 101 ns against 99 ns
//! for the plain loop in the run below. The choice rests on the structure above, not on that
//! kernel.
//!
//! # Measured speed
//!
//! The machine (a 2-core VM) changes speed by up to a factor 1.7 from one minute to the next,
//! with no change of code and no other job running, so wall-clock figures come as ranges over
//! repeated runs. The repeatable measure is the instruction count per solve, from
//! `valgrind --tool=callgrind` on `examples/profile_solve.rs` (the bench's two alternating
//! problems; the difference of 11000 and 1000 solves, divided by 10000):
//!
//! | path | instructions / solve | end of 2026-12-13's second session | at its start |
//! |------|------|------|------|
//! | `warm`: right-hand sides change, rows do not | 2 986 | 3 909 | 7 958 |
//! | `moving`: the task rows' entries change too (a moving robot) | 6 108 | 7 870 | (not measured) |
//! | `cold`: warm start off, 4 dual iterations | 9 002 | 13 346 | 15 039 |
//!
//! What made the warm path cheaper: `P` and the rows compared as `u64` words (`memcmp`, also per
//! row); only changed rows normalised again, their finiteness taken from that pass; the
//! constraint list updated in place (right-hand sides, changed rows) instead of rebuilt, its
//! right-hand sides in one pass when every row of `G` is in it; the warm-start check's Gram
//! factor reused for its leading unchanged rows, which come first because the guessed rows are
//! ordered by when their normals last changed (neither re-sorted nor re-validated while no
//! normal changed); the guess taken from the last working set's ids; `x = x0 + X lambda` with
//! `X = J0 V` kept with the factor; `N'x0` skipped when `q = 0`; the guessed rows' slacks taken
//! from the `k x k` system (`(V'V) lambda - (b - N'x0)`) instead of products with `x`.
//!
//! What made the cold path cheaper: the working set kept as the thin QR factorisation
//! `L^{-1} N = Q1 R` (a row enters by a Gram-Schmidt step, `O(q n)`) instead of the classic
//! method's full `J = L^{-T} Q`, whose null-space block took `O(n^2)` Givens rotations per row
//! entering (3.4k instructions per solve here) and a copy of `L^{-T}` per solve; dot products
//! and finiteness passes in pairs, which suit n ~ 10 better than a four-way split.
//!
//! Tried and dropped, for costing more instructions here: Householder reflections instead of
//! Givens rotations; sparse row-wise `J' n`; index-loop and span-limited dot products; inline
//! word loops for the row comparisons; slack lower bounds that skip rows far from their limits
//! (their bookkeeping cost what they saved); contiguous transposed copies of the Gram factor for
//! the back substitution; pairwise `axpy`.
//!
//! `cargo bench -p qp-backends --bench solve --all-features -- --warm-up-time 1 --measurement-time 3`,
//! controller's QP (7 + 3 variables, 12 rows), criterion medians of three runs of the same code
//! between 22:15 and 22:25 UTC on 2026-12-13 (nothing else running; run 2 caught the machine at
//! its fast speed), measured on the code of the table's middle column (3 909 / 7 870 / 13 346
//! instructions), before the changes of the first column:
//!
//! | bench                                | run 1     | run 2     | run 3    | target    |
//! |--------------------------------------|-----------|-----------|----------|-----------|
//! | `controller/active-set-warm`         | 0.553 us  | 0.277 us  | 0.507 us | <= 0.5 us |
//! | `controller/active-set-warm-moving`  | 1.19 us   | 0.501 us  | 1.07 us  |           |
//! | `controller/active-set-cold`         | 1.81 us   | 0.894 us  | 1.68 us  | <= 1.5 us |
//! | `controller/clarabel`                | 124 us    | 62.0 us   | 75.8 us  |           |
//!
//! Active-set / Clarabel in the same run: 1/225, 1/224, 1/149 warm; 1/69, 1/69, 1/45 cold. The
//! ratio moves much less than the absolute figures: with Clarabel at the ~50 us that the
//! project's brief measured here, the warm solve would take about 0.22 to 0.34 us and the cold
//! one 0.72 to 1.1 us. The targets are met at the machine's fast speed and missed by up to 21%
//! at its slow one.
//!
//! # Example
//!
//! ```
//! # #[cfg(feature = "active-set")] {
//! use qp_backends::{ActiveSetSolver, QpDims, QpRef, QpSolution, QpSolver, QpStatus, RowMajor};
//!
//! // minimize x1^2 + x2^2 subject to x1 + x2 >= 2, i.e. -x1 - x2 <= -2.
//! let dims = QpDims { n: 2, m_ineq: 1, m_eq: 0 };
//! let p = [2.0, 0.0, 0.0, 2.0];
//! let g = [-1.0, -1.0];
//! let qp = QpRef {
//!     p: RowMajor::new("P", &p, 2, 2)?,
//!     q: &[0.0, 0.0],
//!     g: RowMajor::new("G", &g, 1, 2)?,
//!     h: &[-2.0],
//!     a: RowMajor::empty(2),
//!     b: &[],
//!     lb: None,
//!     ub: None,
//! };
//! let mut solver = ActiveSetSolver::new(dims, Default::default())?;
//! let mut sol = QpSolution::new(dims);
//! let info = solver.solve(&qp, &mut sol)?;
//! assert_eq!(info.status, QpStatus::Optimal);
//! assert!((sol.x[0] - 1.0).abs() < 1e-12 && (sol.x[1] - 1.0).abs() < 1e-12);
//! assert!((sol.y_ineq[0] - 2.0).abs() < 1e-12); // Px + G'y = 0: 2 - y = 0
//! # }
//! # Ok::<(), qp_backends::QpError>(())
//! ```

mod problem;
mod validate;

#[cfg(feature = "active-set")]
mod active_set;
#[cfg(any(feature = "active-set", feature = "clarabel"))]
mod backend;
#[cfg(feature = "clarabel")]
mod clarabel_backend;

#[cfg(feature = "active-set")]
pub use active_set::{ActiveSetSettings, ActiveSetSolver};
#[cfg(any(feature = "active-set", feature = "clarabel"))]
pub use backend::{available_backends, AnySettings, AnySolver, Backend, DefaultSolver};
#[cfg(feature = "clarabel")]
pub use clarabel_backend::{ClarabelSettings, ClarabelSolver, LOOSE_RHS};
pub use problem::{
    BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus, RowMajor, WarmStart,
};
pub use validate::{check_problem, check_solution, check_symmetric};
