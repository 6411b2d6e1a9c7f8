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
//!   second backend (verbose off, presolve off, infinite and all-zero rows left out). It builds
//!   its Clarabel solver once and hands later solves' numbers to it in place while the rows and
//!   the sparsity pattern stay those of the build; a solve whose rows or pattern changed builds
//!   again. Allocation: a solve updated in place makes one small allocation inside Clarabel (its
//!   timers), a solve that builds allocates Clarabel's matrices and workspaces. Its type docs say
//!   which solves build.
//!
//! # Warm starts: one capability, asked of the backend
//!
//! Whether a backend can start from a given active set is part of [`QpSolver`]:
//! [`QpSolver::supports_warm_start`] (`true` for the active-set backend, `false` for Clarabel,
//! per variant for [`AnySolver`]), [`QpSolver::warm_start_from`], [`QpSolver::reset_warm_start`]
//! and [`QpSolver::continues_from_last_solve`], with defaults that describe a backend without
//! warm starts. A caller never compares backend names: cbf-core's controller has one switch,
//! `ControllerBuilder::warm_start` (on by default), and warm-starts when it is on and the
//! backend says it supports it, read once when the controller is built.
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
//! `n x n` matrix times a vector at n = 10), faer's `matmul` is hardly slower: 90.6 ns against 78.6 ns
//! for the plain loop (criterion medians, one run at 00:52 UTC on 2026-12-14). The choice rests
//! on the structure above, not on that kernel.
//!
//! # Measured speed
//!
//! The machine (a 2-core VM) changes speed by up to a factor 2 from one minute to the next, with
//! no change of code and no other job running, so wall-clock figures come as ranges over
//! repeated runs. The repeatable measure is the instruction count per solve, from
//! `valgrind --tool=callgrind` on `examples/profile_solve.rs` (the bench's two alternating
//! problems; the difference of 11000 and 1000 solves, divided by 10000):
//!
//! | path | instructions / solve |
//! |------|------|
//! | `warm`: right-hand sides change, rows do not | 3,076 |
//! | `moving`: the task rows' entries change too (a moving robot) | 6,132 |
//! | `cold`: warm start off, 4 dual iterations | 9,001 |
//!
//! `cargo bench -p qp-backends --bench solve --all-features -- --warm-up-time 1 --measurement-time 3`,
//! the controller's QP (7 + 3 variables, 5 rows, 7 bounds), criterion medians, nothing else
//! running: eight runs between 00:34 and 00:49 UTC on 2026-12-14, of the code just before the
//! guessed rows were checked on `x` again (2,986 / 6,108 / 9,002 instructions), and five runs of
//! this code between 01:17 and 01:25 UTC, all with the machine at its slow speed (Clarabel's
//! median 106 to 139 us there, 69 to 129 us in the eight):
//!
//! | bench | eight runs | five runs, this code | target |
//! |---|---|---|---|
//! | `controller/active-set-warm` | 0.231 to 0.420 us | 0.293 to 0.483 us | <= 0.5 us |
//! | `controller/active-set-warm-moving` | 0.394 to 0.928 us | 0.555 to 1.02 us | |
//! | `controller/active-set-cold` | 0.615 to 1.26 us | 1.21 to 1.37 us | <= 1.5 us |
//! | `controller/clarabel` | 69.3 to 129 us | 106 to 139 us | |
//!
//! Both targets hold in all thirteen runs. Active-set / Clarabel within each run: 1/216 to 1/444
//! warm, 1/84 to 1/122 cold.
//!
//! What makes the warm path cheap: `P` and the rows compared bit for bit (`memcmp`); only
//! changed rows normalised again, their finiteness taken from that pass; the constraint list
//! updated in place (right-hand sides, changed rows) instead of rebuilt; the guess taken from the
//! last working set's constraint ids; the warm-start check's Gram factor reused for its leading
//! unchanged rows, which come first because the guessed rows are ordered by when their normals
//! last changed; `x = x0 + X lambda` with `X = J0 V` kept with the factor. Every row, the
//! guessed ones included, is still checked on the computed `x`: the guessed rows' slacks taken
//! from the `k x k` system, `(V'V) lambda - (b - N'x0)`, were cheaper but missed the rounding of
//! forming `x` and accepted answers that broke rows by up to 1e5 times the tolerance on
//! ill-conditioned working sets (`tests/it/adversarial.rs`).
//!
//! What makes the cold path cheap: the working set is kept as the thin QR factorisation
//! `L^{-1} N = Q1 R` (a row enters by one Gram-Schmidt step, `O(q n)`), not as the classic
//! method's full `J = L^{-T} Q`, whose null-space block needs `O(n^2)` Givens rotations per row
//! entering and a copy of `L^{-T}` per solve. Dot products and finiteness passes run in pairs
//! with two accumulators, which suits `n ~ 10` better than a four-way split.
//!
//! Tried and dropped for costing more instructions here:
//! Householder reflections instead of Givens rotations; sparse row-wise `J' n`; index-loop and
//! span-limited dot products; inline word loops for the row comparisons; slack lower bounds that
//! skip rows far from their limits; transposed copies of the Gram factor for the back
//! substitution; pairwise `axpy`. Built for `x86-64-v3` (AVX2) instead of baseline x86-64, the
//! same code took 4% fewer instructions warm and 10% fewer cold (measured before the cuts
//! above); the build stays at the baseline so that it runs on any x86-64 machine.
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
    BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus, RowMajor,
};
pub use validate::{check_problem, check_solution, check_symmetric};
