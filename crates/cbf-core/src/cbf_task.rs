//! [`CbfTask`]: an output `sigma = k(x)`, a barrier `h(sigma, t)`, a class-K function and a
//! criticality, composed into a [`Task`] with `dh/dx = dh/dsigma * J`.

use crate::barrier::Barrier;
use crate::class_k::ClassK;
use crate::error::{ConfigError, EvalError, SetTargetError};
use crate::output::Output;
use crate::system::ControlAffine;
use crate::task::{Criticality, Task, TaskRowsMut};

/// A task made of data plus code: output, barrier, `gamma`, criticality.
#[derive(Debug, Clone)]
pub struct CbfTask<O, B> {
    output: O,
    barrier: B,
    gamma: ClassK,
    criticality: Criticality,
    sigma: Vec<f64>,
    jacobian: Vec<f64>,
    dh_dsigma: Vec<f64>,
}

impl<O, B: Barrier> CbfTask<O, B> {
    /// Composes a task. The output's dimension is checked against the barrier's when the
    /// controller is configured (`Task::setup`).
    pub fn new(output: O, barrier: B, gamma: ClassK, criticality: Criticality) -> Self {
        Self {
            output,
            barrier,
            gamma,
            criticality,
            sigma: Vec::new(),
            jacobian: Vec::new(),
            dh_dsigma: Vec::new(),
        }
    }

    /// A soft (relaxable, prioritised) task.
    pub fn soft(output: O, barrier: B, gamma: ClassK) -> Self {
        Self::new(output, barrier, gamma, Criticality::Soft)
    }

    /// A safety-critical task (never relaxed).
    pub fn safety(output: O, barrier: B, gamma: ClassK) -> Self {
        Self::new(output, barrier, gamma, Criticality::Safety)
    }

    /// The barrier.
    pub fn barrier(&self) -> &B {
        &self.barrier
    }

    /// The output map.
    pub fn output(&self) -> &O {
        &self.output
    }
}

impl<S, O, B> Task<S> for CbfTask<O, B>
where
    S: ControlAffine + ?Sized,
    O: Output<S> + Send,
    B: Barrier + Send,
{
    fn n_rows(&self) -> usize {
        self.barrier.n_rows()
    }
    fn criticality(&self) -> Criticality {
        self.criticality
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &S) -> Result<(), ConfigError> {
        self.output.setup(system)?;
        let dim = self.output.dim();
        if dim != self.barrier.sigma_dim() {
            return Err(ConfigError::Dimension {
                what: "output dimension vs barrier's sigma dimension",
                expected: self.barrier.sigma_dim(),
                got: dim,
            });
        }
        self.sigma = vec![0.0; dim];
        self.jacobian = vec![0.0; dim * system.state_dim()];
        self.dh_dsigma = vec![0.0; self.barrier.n_rows() * dim];
        Ok(())
    }
    fn evaluate(
        &mut self,
        system: &S,
        x: &[f64],
        t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        self.output
            .evaluate(system, x, &mut self.sigma, &mut self.jacobian)?;
        self.barrier
            .evaluate(&self.sigma, t, rows.h, &mut self.dh_dsigma, rows.dh_dt)?;
        let (dim, n_x) = (self.sigma.len(), x.len());
        for (dh_row, dsig_row) in rows
            .dh_dx
            .chunks_exact_mut(n_x)
            .zip(self.dh_dsigma.chunks_exact(dim))
        {
            self.output.pull_back(&self.jacobian, dsig_row, dh_row);
        }
        Ok(())
    }
    fn set_target(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), SetTargetError> {
        self.barrier.set_target(position, velocity)
    }
}
