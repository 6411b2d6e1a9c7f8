//! `cbf bench`: a quick look at the control step's speed on this machine (the criterion benches
//! are the reference). The default scenario is run once per backend; its trace gives the whole
//! step and the solve alone, and the kinematics (forward kinematics of the Panda plus the 6 x 7
//! tip Jacobian) are timed again at every configuration of the run.

use crate::scenario::default_scenario;
use crate::simulate::{run_scenario, NoObserver, RunError, RunOptions};
use crate::summary::{percentiles, StepTime};
use nalgebra::Matrix6xX;
use robot_kin::{KinematicsCache, SerialChain};
use serde::Serialize;
use std::time::Instant;

/// Timings of one backend, microseconds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackendTimes {
    /// Backend name.
    pub backend: String,
    /// Steps measured.
    pub steps: usize,
    /// Whole control step: kinematics, assembly and solve.
    pub step_us: StepTime,
    /// The QP solve alone.
    pub solve_us: StepTime,
    /// Forward kinematics and the tip Jacobian alone.
    pub kinematics_us: StepTime,
}

/// Runs the default scenario with `backend` and times it.
///
/// # Errors
/// The run's errors (an unknown backend is [`RunError::Scenario`]).
pub fn bench_backend(backend: &str) -> Result<BackendTimes, RunError> {
    let scenario = default_scenario().load()?;
    let options = RunOptions {
        backend: Some(backend.to_owned()),
        timing: true,
        ..RunOptions::default()
    };
    let output = run_scenario(&scenario, &options, &mut NoObserver)?;
    let trace = &output.trace;
    let steps = trace.len();
    let mut step: Vec<f64> = (0..steps).map(|k| trace.step_us(k)).collect();
    let mut solve: Vec<f64> = (0..steps).map(|k| trace.solve_us(k)).collect();
    let chain = SerialChain::panda();
    let mut cache = KinematicsCache::new(&chain);
    let mut jacobian = Matrix6xX::zeros(chain.dof());
    let mut kinematics = Vec::with_capacity(steps);
    for k in 0..steps {
        let start = Instant::now();
        let ok = chain
            .forward(trace.q(k), &mut cache)
            .and_then(|()| cache.tip_jacobian(&mut jacobian));
        kinematics.push(start.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box((ok.is_ok(), &jacobian));
    }
    Ok(BackendTimes {
        backend: output.summary.backend.clone(),
        steps,
        step_us: percentiles(&mut step),
        solve_us: percentiles(&mut solve),
        kinematics_us: percentiles(&mut kinematics),
    })
}
