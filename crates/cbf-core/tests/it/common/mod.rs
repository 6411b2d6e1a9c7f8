//! Helpers shared by the integration tests: a constant prioritization and small task builders.
#![allow(dead_code)] // each test binary uses a subset.

use cbf_core::{
    AffineOutput, BallSet, CbfTask, ClassK, Controller, ControllerBuilder, FixedTarget,
    StateSelection, Tracking, VelocityResolved,
};
use priority::{InsertionForm, Prioritization, TaskSet};
use qp_backends::QpSolver;
use std::ops::Range;

/// A constant `K` and constant `rho`: the simplest `Prioritization`. Its tasks are named `t1`,
/// `t2`, ... unless [`ConstPriority::named`] says otherwise.
#[derive(Debug, Clone)]
pub struct ConstPriority {
    pub tasks: TaskSet,
    pub k: Vec<f64>,
    pub n_rows: usize,
    pub n_tasks: usize,
    pub rho: Vec<f64>,
    pub form: InsertionForm,
}

impl ConstPriority {
    /// No priority rows, every `rho = 1`.
    pub fn none(n_tasks: usize) -> Self {
        Self {
            tasks: numbered(n_tasks),
            k: Vec::new(),
            n_rows: 0,
            n_tasks,
            rho: vec![1.0; n_tasks],
            form: InsertionForm::Inert,
        }
    }

    /// The chain of docs/method.md#priorities-the-matrix-k for `order` (highest first): rows `delta_i - delta_j / kappa <= 0`.
    pub fn chain(order: &[usize], n_tasks: usize, kappa: f64) -> Self {
        let n_rows = order.len().saturating_sub(1);
        let mut k = vec![0.0; n_rows * n_tasks];
        for (r, pair) in order.windows(2).enumerate() {
            k[r * n_tasks + pair[0]] = 1.0;
            k[r * n_tasks + pair[1]] = -1.0 / kappa;
        }
        Self {
            tasks: numbered(n_tasks),
            k,
            n_rows,
            n_tasks,
            rho: vec![1.0; n_tasks],
            form: InsertionForm::Inert,
        }
    }

    /// The same, with its columns named `names`.
    pub fn named(mut self, names: &[&str]) -> Self {
        assert_eq!(names.len(), self.n_tasks);
        self.tasks = TaskSet::new(names.iter().copied()).unwrap();
        self
    }

    pub fn with_rho(mut self, rho: Vec<f64>, form: InsertionForm) -> Self {
        self.rho = rho;
        self.form = form;
        self
    }

    /// `K`, `rho` and the form of `p` at `t = 0`, as a prioritization with no steady span (so a
    /// controller reads it at every step).
    pub fn read_from(p: &impl Prioritization) -> Self {
        let (n_rows, n_tasks) = (p.n_rows(), p.n_tasks());
        let (mut k, mut rho) = (vec![0.0; n_rows * n_tasks], vec![0.0; n_tasks]);
        p.k_at(0.0, &mut k);
        p.rho_at(0.0, &mut rho);
        Self {
            tasks: p.tasks().clone(),
            k,
            n_rows,
            n_tasks,
            rho,
            form: p.insertion_form(),
        }
    }
}

/// Tasks `t1`, `t2`, ..., `tn`.
pub fn numbered(n: usize) -> TaskSet {
    TaskSet::new((1..=n).map(|i| format!("t{i}"))).unwrap()
}

impl Prioritization for ConstPriority {
    fn tasks(&self) -> &TaskSet {
        &self.tasks
    }
    fn n_rows(&self) -> usize {
        self.n_rows
    }
    fn k_at(&self, _t: f64, k: &mut [f64]) {
        k.copy_from_slice(&self.k);
    }
    fn rho_at(&self, _t: f64, rho: &mut [f64]) {
        rho.copy_from_slice(&self.rho);
    }
    fn insertion_form(&self) -> InsertionForm {
        self.form
    }
}

/// Which output of a prioritization [`NanDuring`] spoils.
#[derive(Debug, Clone, Copy)]
pub enum Spoiled {
    K,
    Rho,
}

/// `inner`, with entry `index` of `K` or `rho` NaN at the times in `during`. With `spans`, it
/// reports the steady spans on either side of `during` (none within it); without, none at all.
pub struct NanDuring {
    pub inner: ConstPriority,
    pub what: Spoiled,
    pub index: usize,
    pub during: Range<f64>,
    pub spans: bool,
}

impl Prioritization for NanDuring {
    fn tasks(&self) -> &TaskSet {
        self.inner.tasks()
    }
    fn n_rows(&self) -> usize {
        self.inner.n_rows()
    }
    fn k_at(&self, t: f64, k: &mut [f64]) {
        self.inner.k_at(t, k);
        if matches!(self.what, Spoiled::K) && self.during.contains(&t) {
            k[self.index] = f64::NAN;
        }
    }
    fn rho_at(&self, t: f64, rho: &mut [f64]) {
        self.inner.rho_at(t, rho);
        if matches!(self.what, Spoiled::Rho) && self.during.contains(&t) {
            rho[self.index] = f64::NAN;
        }
    }
    fn insertion_form(&self) -> InsertionForm {
        self.inner.insertion_form()
    }
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        let Range { start, end } = self.during;
        match t {
            _ if !self.spans => None,
            t if t < start => Some(f64::NEG_INFINITY..start),
            t if t >= end => Some(end..f64::INFINITY),
            _ => None,
        }
    }
}

/// Tracking of a fixed target on selected state entries, soft, linear gamma.
pub fn track(
    indices: &[usize],
    target: &[f64],
    gamma_t: f64,
    alpha: f64,
) -> CbfTask<StateSelection, Tracking<FixedTarget>> {
    CbfTask::soft(
        StateSelection::new(indices),
        Tracking::new(gamma_t, FixedTarget::new(target).unwrap()).unwrap(),
        ClassK::linear(alpha).unwrap(),
    )
}

/// Tracking of `C x + d -> target`, soft, linear gamma.
pub fn track_affine(
    c: &[f64],
    d: &[f64],
    target: &[f64],
    gamma_t: f64,
    alpha: f64,
) -> CbfTask<AffineOutput, Tracking<FixedTarget>> {
    CbfTask::soft(
        AffineOutput::new(c, d).unwrap(),
        Tracking::new(gamma_t, FixedTarget::new(target).unwrap()).unwrap(),
        ClassK::linear(alpha).unwrap(),
    )
}

/// Staying in the disc of `radius` about the origin on state entries 0 and 1 (safety, `h` in
/// units of the state squared, linear gamma of slope `alpha`).
pub fn disc_safety(radius: f64, alpha: f64) -> CbfTask<StateSelection, BallSet> {
    CbfTask::safety(
        StateSelection::new([0, 1]),
        BallSet::new([0.0, 0.0], radius, 1.0).unwrap(),
        ClassK::linear(alpha).unwrap(),
    )
}

/// A single integrator in the plane that must stay in the unit ball (safety) while three soft
/// targets pull it apart (`t1` to (2, 0), `t2` to (-2, 0), `t3` to (0, 2)), warm-started.
pub fn ball_and_three_targets<Q: QpSolver, P: Prioritization>(
    prioritization: P,
    settings: Q::Settings,
) -> Controller<VelocityResolved, Q, P> {
    ball_and_three_targets_warm(prioritization, settings, true)
}

/// [`ball_and_three_targets`] with the warm-start switch `warm_start`.
pub fn ball_and_three_targets_warm<Q: QpSolver, P: Prioritization>(
    prioritization: P,
    settings: Q::Settings,
    warm_start: bool,
) -> Controller<VelocityResolved, Q, P> {
    ControllerBuilder::new(VelocityResolved::new(2))
        .task("ball", disc_safety(1.0, 5.0))
        .task("t1", track(&[0, 1], &[2.0, 0.0], 1.0, 1.0))
        .task("t2", track(&[0, 1], &[-2.0, 0.0], 1.0, 1.0))
        .task("t3", track(&[0, 1], &[0.0, 2.0], 1.0, 1.0))
        .warm_start(warm_start)
        .build::<Q, _>(prioritization, settings)
        .unwrap()
}

/// `a . u` for the row diagnostics checks.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
