//! How the dropper checks are decided (screened or plain, the same results: every formulation
//! takes the mode, [`crate::catenary::CatenaryState::set_check_mode`]), and what only the modal
//! formulation has: the checks' counts and the time per part of a step (for `contactline bench`),
//! reached through [`super::as_modal_mut`].

/// How each step decides which droppers have gone slack.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CheckMode {
    /// Every check computes the dropper's elongation with the f64 `dot` (the plain check, the
    /// reference for the screened one).
    Full,
    /// Every check is first decided from a proven bound, the exact elongation only where that
    /// cannot decide. The modal formulations: an f32 elongation with its error bound
    /// ([`super::screen`]), and after a solve the last interval plus a bound of how far the
    /// solved loads can have moved it. fe-components: each dropper's flexibilities to the step's
    /// loads within their Cauchy–Schwarz bounds ([`crate::catenary::fe::active_set::PatternBound`]).
    /// The finite elements compute every check (their patterns are two unknowns). The same
    /// decisions as [`CheckMode::Full`], so the same bits.
    #[default]
    Screened,
}

impl CheckMode {
    pub fn name(self) -> &'static str {
        match self {
            CheckMode::Full => "full",
            CheckMode::Screened => "screened",
        }
    }
}

impl std::str::FromStr for CheckMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "full" => Ok(CheckMode::Full),
            "screened" => Ok(CheckMode::Screened),
            _ => Err(format!("unknown dropper check `{s}` (known: full, screened)")),
        }
    }
}

/// Counts of the dropper checks since the catenary was made (diagnostics and tests).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckCounts {
    /// Checks of a dropper's tension (one per dropper and solve iteration that looks at it).
    pub checks: u64,
    /// Of those, decided with the f64 dot (all of them under [`CheckMode::Full`]).
    pub exact: u64,
    /// Screened intervals refined with their own row's error bound.
    pub refined: u64,
    /// Droppers found slack (each becomes an unknown load of its step).
    pub slack: u64,
    /// Rows of the half-precision screening table dotted with the free motion (a pass over all
    /// rows counts every dropper).
    pub rows: u64,
}

/// Time spent per part of the step, s (only when switched on with
/// [`super::Catenary::set_profiling`]; for `contactline bench`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepProfile {
    pub steps: u64,
    /// Loads at the start of the step and the free modal update.
    pub free_s: f64,
    /// The dropper checks (screening, bounds and f64 confirmations).
    pub check_s: f64,
    /// The contact unknowns, the slack droppers' unknowns, the implicit solves and the commit.
    pub solve_s: f64,
}
