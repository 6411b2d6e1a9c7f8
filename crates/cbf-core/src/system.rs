//! Control-affine systems `x' = f(x) + g(x) u` (docs/method.md#system-and-tasks).

use crate::error::EvalError;

/// How the controller may use the system's `f` and `g`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// `f` and `g` are general: the controller asks for them every step and forms
    /// `a = dh/dx g`, `b = -(dh/dt + dh/dx f + gamma(h))`.
    General,
    /// Velocity-resolved (kinematic): `x = q`, `u = q'`, `f = 0`, `g = I`. The controller never
    /// calls `drift` / `input_matrix` and uses `a = dh/dx` directly (no multiplication by `I`).
    Kinematic,
}

/// A control-affine system `x' = f(x) + g(x) u`, with an optional per-step cache.
///
/// The controller calls [`ControlAffine::prepare`] once per step, before any task reads the system,
/// so expensive shared quantities (forward kinematics, Jacobians) are computed once and read by
/// every task. Implementations must not allocate in `prepare`, `drift` or `input_matrix`.
pub trait ControlAffine {
    /// Dimension `n_x` of the state.
    fn state_dim(&self) -> usize;
    /// Dimension `n_u` of the input.
    fn input_dim(&self) -> usize;
    /// Whether `f = 0, g = I` (see [`Structure`]). Default [`Structure::General`].
    fn structure(&self) -> Structure {
        Structure::General
    }
    /// Fills any per-step cache for state `x` (length `n_x`, finite). Default: nothing to do.
    ///
    /// # Errors
    /// The state cannot be evaluated (for example kinematics that produce non-finite numbers).
    fn prepare(&mut self, x: &[f64]) -> Result<(), EvalError> {
        let _ = x;
        Ok(())
    }
    /// Writes the drift `f(x)` (length `n_x`). Not called for [`Structure::Kinematic`] systems.
    fn drift(&self, x: &[f64], f: &mut [f64]);
    /// Writes the input matrix `g(x)`, row-major `n_x x n_u`. Not called for
    /// [`Structure::Kinematic`] systems.
    fn input_matrix(&self, x: &[f64], g: &mut [f64]);
    /// The input applied when a step's QP fails (see `Controller::step`). Default: `u = 0`, which for
    /// the kinematic system means "stand still".
    fn fallback_input(&self, x: &[f64], u: &mut [f64]) {
        let _ = x;
        u.fill(0.0);
    }
}

/// The velocity-resolved manipulator: `x = q` (rad or m per joint), `u = q'`, `f = 0`, `g = I`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VelocityResolved {
    n: usize,
}

impl VelocityResolved {
    /// A kinematic system with `n` joints (state and input dimension `n`).
    pub fn new(n: usize) -> Self {
        Self { n }
    }
}

impl ControlAffine for VelocityResolved {
    fn state_dim(&self) -> usize {
        self.n
    }
    fn input_dim(&self) -> usize {
        self.n
    }
    fn structure(&self) -> Structure {
        Structure::Kinematic
    }
    fn drift(&self, _x: &[f64], f: &mut [f64]) {
        f.fill(0.0);
    }
    fn input_matrix(&self, _x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for i in 0..self.n {
            g[i * self.n + i] = 1.0;
        }
    }
}
