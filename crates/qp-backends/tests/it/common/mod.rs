//! Shared test support: an owned problem type, a KKT checker computed from the original data
//! (independent of any solver's internal scaling), and builders for the controller's QP.
#![allow(dead_code)] // each test binary uses its own subset of these helpers.
#![allow(clippy::needless_range_loop)] // index loops mirror the formulas.

use qp_backends::{QpDims, QpInfo, QpRef, QpSolution, QpSolver, QpStatus, RowMajor};

/// An owned dense QP (qpsolvers convention), row-major matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub n: usize,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub g: Vec<f64>,
    pub h: Vec<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub lb: Option<Vec<f64>>,
    pub ub: Option<Vec<f64>>,
}

impl Problem {
    /// `min 1/2 x'Px + q'x` with no constraints.
    pub fn new(p: Vec<f64>, q: Vec<f64>) -> Self {
        let n = q.len();
        assert_eq!(p.len(), n * n);
        Self {
            n,
            p,
            q,
            g: vec![],
            h: vec![],
            a: vec![],
            b: vec![],
            lb: None,
            ub: None,
        }
    }

    /// Diagonal `P`.
    pub fn diagonal(diag: &[f64], q: Vec<f64>) -> Self {
        let n = diag.len();
        let mut p = vec![0.0; n * n];
        for (i, &d) in diag.iter().enumerate() {
            p[i * n + i] = d;
        }
        Self::new(p, q)
    }

    /// Adds the row `g . x <= h`.
    pub fn leq(mut self, g: &[f64], h: f64) -> Self {
        assert_eq!(g.len(), self.n);
        self.g.extend_from_slice(g);
        self.h.push(h);
        self
    }

    /// Adds the row `g . x >= h` (as `-g . x <= -h`).
    pub fn geq(self, g: &[f64], h: f64) -> Self {
        let neg: Vec<f64> = g.iter().map(|v| -v).collect();
        self.leq(&neg, -h)
    }

    /// Adds the row `a . x = b`.
    pub fn eq(mut self, a: &[f64], b: f64) -> Self {
        assert_eq!(a.len(), self.n);
        self.a.extend_from_slice(a);
        self.b.push(b);
        self
    }

    /// Sets box bounds.
    pub fn bounds(mut self, lb: Vec<f64>, ub: Vec<f64>) -> Self {
        self.lb = Some(lb);
        self.ub = Some(ub);
        self
    }

    pub fn m_ineq(&self) -> usize {
        self.h.len()
    }

    pub fn m_eq(&self) -> usize {
        self.b.len()
    }

    pub fn dims(&self) -> QpDims {
        QpDims {
            n: self.n,
            m_ineq: self.m_ineq(),
            m_eq: self.m_eq(),
        }
    }

    pub fn as_ref(&self) -> QpRef<'_> {
        let n = self.n;
        QpRef {
            p: RowMajor::new("P", &self.p, n, n).unwrap(),
            q: &self.q,
            g: RowMajor::new("G", &self.g, self.m_ineq(), n).unwrap(),
            h: &self.h,
            a: RowMajor::new("A", &self.a, self.m_eq(), n).unwrap(),
            b: &self.b,
            lb: self.lb.as_deref(),
            ub: self.ub.as_deref(),
        }
    }

    /// The same problem with inequality row `i` and equality row `i` multiplied by
    /// `factors[i % len]` (the feasible set and the minimiser do not change).
    pub fn rows_scaled(&self, factors: &[f64]) -> Self {
        let mut s = self.clone();
        let n = self.n;
        for i in 0..self.m_ineq() {
            let f = factors[i % factors.len()];
            s.g[i * n..(i + 1) * n].iter_mut().for_each(|v| *v *= f);
            s.h[i] *= f;
        }
        for i in 0..self.m_eq() {
            let f = factors[(i + 3) % factors.len()];
            s.a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v *= f);
            s.b[i] *= f;
        }
        s
    }

    /// Solves with a fresh solver of type `S`.
    pub fn solve_with<S: QpSolver>(&self, settings: S::Settings) -> (QpInfo, QpSolution) {
        let mut solver = S::new(self.dims(), settings).unwrap();
        let mut sol = QpSolution::new(self.dims());
        let info = solver.solve(&self.as_ref(), &mut sol).unwrap();
        (info, sol)
    }
}

/// KKT residuals of `sol` for `prob`, each in absolute terms (see the fields).
#[derive(Debug, Clone, Copy)]
pub struct Kkt {
    /// `|Px + q + G'y + A'y_eq + z_box|_inf`.
    pub stationarity: f64,
    /// Largest violation of `Gx <= h`, `|Ax - b|`, `lb <= x <= ub`.
    pub primal: f64,
    /// Largest `|multiplier * slack|` over rows and bounds.
    pub complementarity: f64,
    /// Largest wrong-signed multiplier part (`-y_ineq`, `z_box` on an infinite bound side).
    pub dual_sign: f64,
    /// Scale of the data: `1 + max(|Px|, |q|, |G'y|, |A'y|, |z|)`, for relative tolerances.
    pub scale: f64,
}

pub fn kkt(prob: &Problem, sol: &QpSolution) -> Kkt {
    let n = prob.n;
    let x = &sol.x;
    let mut grad = prob.q.clone();
    let mut scale = 1.0_f64;
    for i in 0..n {
        let px: f64 = (0..n).map(|j| prob.p[i * n + j] * x[j]).sum();
        grad[i] += px;
        scale = scale.max(px.abs()).max(prob.q[i].abs());
    }
    let mut primal = 0.0_f64;
    let mut complementarity = 0.0_f64;
    let mut dual_sign = 0.0_f64;
    for r in 0..prob.m_ineq() {
        let row = &prob.g[r * n..(r + 1) * n];
        let gx: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
        let y = sol.y_ineq[r];
        for (gi, &rv) in grad.iter_mut().zip(row) {
            *gi += rv * y;
            scale = scale.max((rv * y).abs());
        }
        if prob.h[r].is_finite() {
            primal = primal.max(gx - prob.h[r]);
            complementarity = complementarity.max((y * (prob.h[r] - gx)).abs());
        } else {
            complementarity = complementarity.max(y.abs());
        }
        dual_sign = dual_sign.max(-y);
    }
    for r in 0..prob.m_eq() {
        let row = &prob.a[r * n..(r + 1) * n];
        let ax: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
        primal = primal.max((ax - prob.b[r]).abs());
        for (gi, &rv) in grad.iter_mut().zip(row) {
            *gi += rv * sol.y_eq[r];
            scale = scale.max((rv * sol.y_eq[r]).abs());
        }
    }
    for i in 0..n {
        let z = sol.z_box[i];
        grad[i] += z;
        scale = scale.max(z.abs());
        let lb = prob.lb.as_ref().map_or(f64::NEG_INFINITY, |l| l[i]);
        let ub = prob.ub.as_ref().map_or(f64::INFINITY, |u| u[i]);
        if lb.is_finite() {
            primal = primal.max(lb - x[i]);
        }
        if ub.is_finite() {
            primal = primal.max(x[i] - ub);
        }
        if z > 0.0 {
            if ub.is_finite() {
                complementarity = complementarity.max(z * (ub - x[i]).abs());
            } else {
                dual_sign = dual_sign.max(z);
            }
        } else if z < 0.0 {
            if lb.is_finite() {
                complementarity = complementarity.max(-z * (x[i] - lb).abs());
            } else {
                dual_sign = dual_sign.max(-z);
            }
        }
    }
    let stationarity = grad.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
    Kkt {
        stationarity,
        primal,
        complementarity,
        dual_sign,
        scale,
    }
}

/// Asserts a KKT point: stationarity within `1e-7 * scale`, primal feasibility within
/// `1e-7 * (1 + max |h|, |b|, bounds)`, complementarity within `1e-6 * scale`, dual sign within
/// `1e-9 * scale` (the active-set backend returns exact signs; Clarabel's interior iterates are
/// strictly positive).
pub fn assert_kkt(name: &str, prob: &Problem, sol: &QpSolution) {
    let k = kkt(prob, sol);
    let rhs_scale = prob
        .h
        .iter()
        .chain(&prob.b)
        .chain(prob.lb.iter().flatten())
        .chain(prob.ub.iter().flatten())
        .filter(|v| v.is_finite())
        .fold(1.0_f64, |m, v| m.max(v.abs()));
    assert!(
        k.stationarity <= 1e-7 * k.scale,
        "{name}: stationarity {k:?}"
    );
    assert!(k.primal <= 1e-7 * rhs_scale, "{name}: primal {k:?}");
    assert!(
        k.complementarity <= 1e-6 * k.scale * rhs_scale,
        "{name}: complementarity {k:?}"
    );
    assert!(k.dual_sign <= 1e-9 * k.scale, "{name}: dual sign {k:?}");
    assert!(sol.x.iter().all(|v| v.is_finite()), "{name}: non-finite x");
}

/// Parameters of the controller's QP: z = (u in R^n_u, delta in R^n_d), cost |u|^2 + l |delta|^2.
pub struct Controller {
    pub n_u: usize,
    pub n_d: usize,
    pub l: f64,
}

impl Controller {
    pub fn n(&self) -> usize {
        self.n_u + self.n_d
    }

    /// `P = diag(2, .., 2, 2l, .., 2l)`, `q = 0`.
    pub fn base(&self) -> Problem {
        let mut diag = vec![2.0; self.n_u];
        diag.extend(std::iter::repeat_n(2.0 * self.l, self.n_d));
        Problem::diagonal(&diag, vec![0.0; self.n()])
    }

    /// The soft task row `a . u + delta_m >= b`, written `-a . u - delta_m <= -b`.
    pub fn task_row(&self, a: &[f64], m: usize, b: f64) -> (Vec<f64>, f64) {
        let mut row: Vec<f64> = a.iter().map(|v| -v).collect();
        row.extend((0..self.n_d).map(|k| if k == m { -1.0 } else { 0.0 }));
        (row, -b)
    }

    /// The priority row `delta_i - delta_j / kappa <= 0`.
    pub fn priority_row(&self, i: usize, j: usize, kappa: f64) -> Vec<f64> {
        let mut row = vec![0.0; self.n()];
        row[self.n_u + i] = 1.0;
        row[self.n_u + j] = -1.0 / kappa;
        row
    }

    /// The single-variable joint-limit row `a_i u_i >= b_i` (`-a_i u_i <= -b_i`).
    pub fn joint_row(&self, i: usize, a: f64, b: f64) -> (Vec<f64>, f64) {
        let mut row = vec![0.0; self.n()];
        row[i] = -a;
        (row, -b)
    }
}

/// The benchmark's controller problem: 7 joint-limit rows, 3 task rows with norms in the hundreds
/// that conflict (so slacks are needed), 2 priority rows. `shift` perturbs the task data a little,
/// as one control step to the next does.
pub fn controller_problem(shift: f64) -> Problem {
    controller_problem_moved(shift, 0.0)
}

/// [`controller_problem`] with the task rows' entries also changed by the relative amount `turn`
/// (entry `j` scaled by `1 + turn * (j + 1)`): the next control step of a moving robot, whose task
/// Jacobians change a little along with the right-hand sides.
pub fn controller_problem_moved(shift: f64, turn: f64) -> Problem {
    let c = Controller {
        n_u: 7,
        n_d: 3,
        l: 10.0,
    };
    let mut p = c.base();
    for i in 0..7 {
        // 0.5 * (q_max - q)(q - q_min) style row: a = gamma * (q_max + q_min - 2q), b = -alpha h.
        let (row, h) = c.joint_row(i, 0.3 - 0.1 * i as f64, -2.0 - 0.2 * i as f64);
        p = p.leq(&row, h);
    }
    let a1 = [120.0, -80.0, 35.0, 200.0, -15.0, 60.0, 5.0];
    let a2 = [-110.0, 90.0, -30.0, -190.0, 20.0, -55.0, -4.0];
    let a3 = [10.0, 250.0, 40.0, -30.0, 80.0, 15.0, -60.0];
    for (m, (a, b)) in [
        (a1, 50.0 + shift),
        (a2, 45.0 - shift),
        (a3, 30.0 + 0.5 * shift),
    ]
    .into_iter()
    .enumerate()
    {
        let a: Vec<f64> = a
            .iter()
            .enumerate()
            .map(|(j, v)| v * (1.0 + turn * (j + 1) as f64))
            .collect();
        let (row, h) = c.task_row(&a, m, b);
        p = p.leq(&row, h);
    }
    p = p.leq(&c.priority_row(0, 1, 10.0), 0.0);
    p.leq(&c.priority_row(1, 2, 10.0), 0.0)
}

/// Whether two solutions agree: `|x1 - x2|_inf <= tol * (1 + |x|_inf)`.
pub fn same_x(x1: &[f64], x2: &[f64], tol: f64) -> bool {
    let scale = 1.0 + x1.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    x1.iter().zip(x2).all(|(a, b)| (a - b).abs() <= tol * scale)
}

/// Checks a status against the expectation and, for optimal ones, the KKT conditions.
pub fn check_outcome(
    name: &str,
    prob: &Problem,
    info: &QpInfo,
    sol: &QpSolution,
    expected: QpStatus,
) {
    assert_eq!(info.status, expected, "{name}: status");
    assert!(
        sol.x.iter().all(|v| v.is_finite()),
        "{name}: x must stay finite"
    );
    assert!(
        info.objective.is_finite(),
        "{name}: objective must be finite"
    );
    if expected == QpStatus::Optimal {
        assert_kkt(name, prob, sol);
    }
}

/// Agreement of two backends' answers, measured the way an objective tolerance controls it: for the
/// minimiser `x*` of a strictly convex QP and any feasible `x`, `f(x) - f(x*) >= 1/2 |x - x*|_P^2`,
/// so an interior-point answer within `eps` of the optimal cost is within `sqrt(2 eps)` in the
/// `P`-norm (but not necessarily in the Euclidean one when `P` has small eigenvalues).
/// Returns `1/2 (x1 - x2)' P (x1 - x2)`.
pub fn half_p_dist2(prob: &Problem, x1: &[f64], x2: &[f64]) -> f64 {
    let n = prob.n;
    let d: Vec<f64> = x1.iter().zip(x2).map(|(a, b)| a - b).collect();
    let mut total = 0.0;
    for i in 0..n {
        let pd: f64 = (0..n).map(|j| prob.p[i * n + j] * d[j]).sum();
        total += 0.5 * d[i] * pd;
    }
    total
}

/// Asserts that two backends agree: objectives within `1e-6 (1 + |f|)` and
/// `1/2 |x1 - x2|_P^2 <= 1e-7 (1 + |f|)` (see [`half_p_dist2`]).
pub fn assert_agree(name: &str, prob: &Problem, (f1, x1): (f64, &[f64]), (f2, x2): (f64, &[f64])) {
    let scale = 1.0 + f1.abs();
    assert!(
        (f1 - f2).abs() <= 1e-6 * scale,
        "{name}: objectives {f1} vs {f2}"
    );
    let dist = half_p_dist2(prob, x1, x2);
    assert!(
        dist <= 1e-7 * scale,
        "{name}: 1/2 |dx|_P^2 = {dist}: {x1:?} vs {x2:?}"
    );
}
