//! The scenarios built into the program, as TOML files under `crates/sim/scenarios/`.

use super::{Scenario, ScenarioError};
use std::path::PathBuf;

/// A scenario shipped inside the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmbeddedScenario {
    /// Name for `cbf run --scenario-name NAME`.
    pub name: &'static str,
    /// One line for `cbf run --list`.
    pub summary: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

impl EmbeddedScenario {
    /// How error messages name this scenario's "file".
    pub fn origin(&self) -> String {
        format!("embedded:{}", self.name)
    }

    /// Parses and checks it.
    ///
    /// # Errors
    /// Only if the shipped file is broken (the tests parse every embedded scenario).
    pub fn load(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(self.toml, &self.origin(), PathBuf::from("."), self.name)
    }
}

/// The scenario `cbf run` runs without arguments ([`DEFAULT_SCENARIO`], first in [`EMBEDDED`]).
pub fn default_scenario() -> &'static EmbeddedScenario {
    &EMBEDDED[0]
}

/// Name of the scenario `cbf run` runs without arguments.
pub const DEFAULT_SCENARIO: &str = "paper-fig3";

/// Every embedded scenario, the default first.
pub const EMBEDDED: &[EmbeddedScenario] = &[
    EmbeddedScenario {
        name: "paper-fig3",
        summary: "the paper's Section IV experiment: visual task at 0 s, position task inserted at 10 s, swapped at 20 s",
        toml: include_str!("../../scenarios/paper-fig3.toml"),
    },
    EmbeddedScenario {
        name: "conflict",
        summary: "two position tasks that cannot both be met: the higher one met, the lower one relaxed, then swapped",
        toml: include_str!("../../scenarios/conflict.toml"),
    },
    EmbeddedScenario {
        name: "panda-fov",
        summary: "the paper's experiment with a field-of-view barrier: after the swap the point stays within 40 deg of the optical axis",
        toml: include_str!("../../scenarios/panda-fov.toml"),
    },
    EmbeddedScenario {
        name: "panda-pose",
        summary: "the flange carried to a pose past an obstacle ball, with collision, self-collision and velocity limits on",
        toml: include_str!("../../scenarios/panda-pose.toml"),
    },
];

/// The embedded scenario called `name`.
pub fn embedded(name: &str) -> Option<&'static EmbeddedScenario> {
    EMBEDDED.iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_scenario_parses_and_the_default_comes_first() {
        assert_eq!(default_scenario().name, DEFAULT_SCENARIO);
        for s in EMBEDDED {
            let scenario = s.load().unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert_eq!(scenario.name, s.name);
        }
    }
}
