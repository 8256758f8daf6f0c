//! The errors of a design problem: a bad variable, a bound the scenario refuses, a bad option.

use rrr3_sim::SimError;

/// What went wrong in setting up or running a design search. Each names what was wrong: the
/// variable (`manipulator.platform_side_m`), the bound, the task, the option.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A design variable as given: its name and what is wrong with it.
    #[error("vary `{name}`: {why}")]
    Vary {
        /// The variable as given (`manipulator.base_centre_m[0]`).
        name: String,
        /// What is wrong.
        why: String,
    },
    /// A bound of a variable that the scenario parser refuses (the other variables at their
    /// baseline values).
    #[error("vary `{name}`: the bound {bound}")]
    Bound {
        /// The variable.
        name: String,
        /// The bound refused.
        bound: f64,
        /// Why.
        #[source]
        source: Box<DesignError>,
    },
    /// A scenario the layers refuse, with what it was.
    #[error("{context}")]
    Scenario {
        /// Which scenario (`task circle: the design's manipulator`).
        context: String,
        /// The scenario's error.
        #[source]
        source: SimError,
    },
    /// An option out of range: its name and why.
    #[error("{option}: {why}")]
    Option {
        /// The option (`budget`, `max_extent_m`, `tasks`).
        option: &'static str,
        /// What is wrong.
        why: String,
    },
}

impl DesignError {
    /// A scenario error with what the scenario was.
    pub fn scenario(context: impl Into<String>, source: SimError) -> Self {
        Self::Scenario {
            context: context.into(),
            source,
        }
    }
}
