//! QP helpers on the qp-backends active-set solver: the feasibility judge for arbitrary `K`
//! and the controller's slack QP (paper eq. (12), (13)) for soft task rows.

use priority::{InsertionForm, Prioritization};
use qp_backends::{ActiveSetSolver, QpDims, QpRef, QpSolution, QpSolver, QpStatus, RowMajor};

/// Independent judge for any `K`: `min |d|^2 s.t. K d <= 0, d >= 1` is feasible iff some `d > 0`
/// has `K d <= 0` (scale a solution until its smallest entry is 1). Feasibility is read from the
/// solver's status, and the returned point is checked (rows to 1e-7, bounds to 1e-9).
pub fn qp_judge(k: &[f64], n_rows: usize, n: usize) -> bool {
    let dims = QpDims {
        n,
        m_ineq: n_rows,
        m_eq: 0,
    };
    let mut solver = ActiveSetSolver::new(dims, Default::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    let p: Vec<f64> = (0..n * n)
        .map(|i| if i % (n + 1) == 0 { 2.0 } else { 0.0 })
        .collect();
    let (q, h, lb) = (vec![0.0; n], vec![0.0; n_rows], vec![1.0; n]);
    let qp = QpRef {
        p: RowMajor::new("P", &p, n, n).unwrap(),
        q: &q,
        g: RowMajor::new("G", k, n_rows, n).unwrap(),
        h: &h,
        a: RowMajor::empty(n),
        b: &[],
        lb: Some(&lb),
        ub: None,
    };
    let info = solver.solve(&qp, &mut sol).unwrap();
    if info.status != QpStatus::Optimal {
        return false;
    }
    let d = &sol.x;
    let rows_ok = (0..n_rows).all(|r| (0..n).map(|c| k[r * n + c] * d[c]).sum::<f64>() <= 1e-7);
    rows_ok && d.iter().all(|&v| v >= 1.0 - 1e-9)
}

/// Soft task rows `a_m . u + delta_m >= b_m` for `n_soft` tasks and `u` in `R^n_u`.
#[derive(Debug, Clone)]
pub struct TaskData {
    pub n_u: usize,
    /// Row-major `n_soft x n_u`.
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    /// Slack weight `l > 0`.
    pub l: f64,
}

/// The controller's QP over `x = (u, delta)`: `min |u|^2 + l |delta|^2` s.t. the task rows (with
/// `rho` as the insertion form says) and `K(t) delta <= 0`. Buffers are sized once.
pub struct SlackQp<'a> {
    data: &'a TaskData,
    n_soft: usize,
    n_k: usize,
    solver: ActiveSetSolver,
    sol: QpSolution,
    p: Vec<f64>,
    g: Vec<f64>,
    h: Vec<f64>,
    k: Vec<f64>,
    rho: Vec<f64>,
}

impl<'a> SlackQp<'a> {
    pub fn new(data: &'a TaskData, n_k: usize) -> Self {
        let n_soft = data.b.len();
        let n = data.n_u + n_soft;
        let dims = QpDims {
            n,
            m_ineq: n_soft + n_k,
            m_eq: 0,
        };
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            p[i * n + i] = if i < data.n_u { 2.0 } else { 2.0 * data.l };
        }
        Self {
            data,
            n_soft,
            n_k,
            solver: ActiveSetSolver::new(dims, Default::default()).unwrap(),
            sol: QpSolution::new(dims),
            p,
            g: vec![0.0; (n_soft + n_k) * n],
            h: vec![0.0; n_soft + n_k],
            k: vec![0.0; n_k * n_soft],
            rho: vec![0.0; n_soft],
        }
    }

    /// Solves at time `t` with `K(t)`, `rho(t)` from `prio`; returns `u`.
    pub fn solve_at(&mut self, prio: &impl Prioritization, t: f64) -> Vec<f64> {
        prio.k_at(t, &mut self.k);
        prio.rho_at(t, &mut self.rho);
        let form = prio.insertion_form();
        let k = self.k.clone();
        let rho = self.rho.clone();
        self.solve_with(&k, &rho, form)
    }

    /// Solves with a given `K` (`n_k x n_soft`) and `rho`; returns `u`.
    pub fn solve_with(&mut self, k: &[f64], rho: &[f64], form: InsertionForm) -> Vec<f64> {
        let (n_u, n_soft) = (self.data.n_u, self.n_soft);
        let n = n_u + n_soft;
        self.g.fill(0.0);
        for (m, &rho_m) in rho.iter().enumerate() {
            let gain = match form {
                InsertionForm::Paper => 1.0,
                InsertionForm::Inert => rho_m,
            };
            for c in 0..n_u {
                self.g[m * n + c] = -gain * self.data.a[m * n_u + c];
            }
            self.g[m * n + n_u + m] = -1.0;
            self.h[m] = -rho_m * self.data.b[m];
        }
        for r in 0..self.n_k {
            let row = n_soft + r;
            self.g[row * n + n_u..(row + 1) * n].copy_from_slice(&k[r * n_soft..(r + 1) * n_soft]);
            self.h[row] = 0.0;
        }
        let q = vec![0.0; n];
        let qp = QpRef {
            p: RowMajor::new("P", &self.p, n, n).unwrap(),
            q: &q,
            g: RowMajor::new("G", &self.g, n_soft + self.n_k, n).unwrap(),
            h: &self.h,
            a: RowMajor::empty(n),
            b: &[],
            lb: None,
            ub: None,
        };
        let info = self.solver.solve(&qp, &mut self.sol).unwrap();
        assert_eq!(info.status, QpStatus::Optimal, "slack QP must be solvable");
        self.sol.x[..n_u].to_vec()
    }
}
