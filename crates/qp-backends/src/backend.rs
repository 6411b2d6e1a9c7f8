//! Choosing a backend at run time: [`Backend`], [`available_backends`], [`AnySolver`].

#[cfg(feature = "active-set")]
use crate::active_set::{ActiveSetSettings, ActiveSetSolver};
#[cfg(feature = "clarabel")]
use crate::clarabel_backend::{ClarabelSettings, ClarabelSolver};
use crate::problem::{QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver};

/// The backends compiled into this build, default first (`"active-set"`, `"clarabel"`).
pub fn available_backends() -> &'static [&'static str] {
    &[
        #[cfg(feature = "active-set")]
        "active-set",
        #[cfg(feature = "clarabel")]
        "clarabel",
    ]
}

/// A compiled-in backend, chosen by name at run time (the CLI's `--backend NAME`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Backend {
    /// [`ActiveSetSolver`], the dual active-set method written here.
    #[cfg(feature = "active-set")]
    ActiveSet,
    /// [`ClarabelSolver`], Clarabel's interior-point method.
    #[cfg(feature = "clarabel")]
    Clarabel,
}

impl Backend {
    /// The default backend: `active-set` when compiled in, else `clarabel`.
    pub const DEFAULT: Backend = {
        #[cfg(feature = "active-set")]
        {
            Backend::ActiveSet
        }
        #[cfg(not(feature = "active-set"))]
        {
            Backend::Clarabel
        }
    };

    /// The backend's name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            #[cfg(feature = "active-set")]
            Backend::ActiveSet => ActiveSetSolver::NAME,
            #[cfg(feature = "clarabel")]
            Backend::Clarabel => ClarabelSolver::NAME,
        }
    }

    /// The compiled-in backend called `name`.
    ///
    /// # Errors
    /// [`QpError::UnknownBackend`] listing the names that exist in this build.
    pub fn from_name(name: &str) -> Result<Backend, QpError> {
        match name {
            #[cfg(feature = "active-set")]
            ActiveSetSolver::NAME => Ok(Backend::ActiveSet),
            #[cfg(feature = "clarabel")]
            ClarabelSolver::NAME => Ok(Backend::Clarabel),
            _ => Err(QpError::UnknownBackend {
                name: name.to_owned(),
                available: available_backends(),
            }),
        }
    }
}

impl Default for Backend {
    fn default() -> Self {
        Backend::DEFAULT
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Settings of [`AnySolver`]: which backend, and the settings of each compiled-in backend.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnySettings {
    /// The backend to run.
    pub backend: Backend,
    /// Used when `backend` is [`Backend::ActiveSet`].
    #[cfg(feature = "active-set")]
    pub active_set: ActiveSetSettings,
    /// Used when `backend` is [`Backend::Clarabel`].
    #[cfg(feature = "clarabel")]
    pub clarabel: ClarabelSettings,
}

impl AnySettings {
    /// Default settings for `backend`.
    pub fn for_backend(backend: Backend) -> Self {
        Self {
            backend,
            ..Self::default()
        }
    }
}

/// A solver whose backend is chosen at run time; dispatches every call to it.
#[derive(Debug, Clone)]
#[non_exhaustive]
// Created once per controller; boxing the large variant would only add an indirection per solve.
#[allow(clippy::large_enum_variant)]
pub enum AnySolver {
    /// The active-set backend.
    #[cfg(feature = "active-set")]
    ActiveSet(ActiveSetSolver),
    /// The Clarabel backend.
    #[cfg(feature = "clarabel")]
    Clarabel(ClarabelSolver),
}

impl AnySolver {
    /// Which backend this is.
    pub fn backend(&self) -> Backend {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(_) => Backend::ActiveSet,
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(_) => Backend::Clarabel,
        }
    }
}

impl QpSolver for AnySolver {
    type Settings = AnySettings;
    /// `"any"`: the chosen backend's name is [`AnySolver::backend`]`.name()`.
    const NAME: &'static str = "any";

    fn new(dims: QpDims, settings: AnySettings) -> Result<Self, QpError> {
        Ok(match settings.backend {
            #[cfg(feature = "active-set")]
            Backend::ActiveSet => {
                AnySolver::ActiveSet(ActiveSetSolver::new(dims, settings.active_set)?)
            }
            #[cfg(feature = "clarabel")]
            Backend::Clarabel => AnySolver::Clarabel(ClarabelSolver::new(dims, settings.clarabel)?),
        })
    }

    fn dims(&self) -> QpDims {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.dims(),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.dims(),
        }
    }

    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError> {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.solve(qp, out),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.solve(qp, out),
        }
    }

    /// Per variant: `true` for the active-set backend, `false` for Clarabel (an interior-point
    /// method has no use for a guessed active set).
    fn supports_warm_start(&self) -> bool {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.supports_warm_start(),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.supports_warm_start(),
        }
    }

    fn warm_start_from(&mut self, guess: &QpSolution) {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.warm_start_from(guess),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.warm_start_from(guess),
        }
    }

    fn reset_warm_start(&mut self) {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.reset_warm_start(),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.reset_warm_start(),
        }
    }

    fn continues_from_last_solve(&self) -> bool {
        match self {
            #[cfg(feature = "active-set")]
            AnySolver::ActiveSet(s) => s.continues_from_last_solve(),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.continues_from_last_solve(),
        }
    }
}

/// The default backend's solver type: [`ActiveSetSolver`] when compiled in, else [`ClarabelSolver`].
#[cfg(feature = "active-set")]
pub type DefaultSolver = ActiveSetSolver;
/// The default backend's solver type: [`ActiveSetSolver`] when compiled in, else [`ClarabelSolver`].
#[cfg(all(feature = "clarabel", not(feature = "active-set")))]
pub type DefaultSolver = ClarabelSolver;
