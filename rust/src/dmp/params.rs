//! Parameters shared by discrete and periodic DMPs.

use crate::error::{check, Error, Result};
use crate::integrate::StepConfig;

/// Checks the sizes of a DMP: `n_dims >= 1`, `1 <= n_basis <= MAX_BASIS`, and the weight matrix
/// `n_dims x n_basis` within [`crate::check::MAX_DENSE_ENTRIES`] (so a mistyped count is an
/// error, not an allocation that aborts the process).
pub(crate) fn check_sizes(n_dims: usize, n_basis: usize) -> Result<()> {
    use super::basis::MAX_BASIS;
    use crate::check::MAX_DENSE_ENTRIES;
    if n_dims == 0 {
        return Err(Error::invalid("n_dims", "an integer >= 1", 0));
    }
    if n_basis == 0 {
        return Err(Error::invalid("n_basis", "an integer >= 1", 0));
    }
    if n_basis > MAX_BASIS {
        return Err(Error::invalid(
            "n_basis",
            format!("an integer <= {MAX_BASIS} (MAX_BASIS)"),
            n_basis,
        ));
    }
    if n_dims.saturating_mul(n_basis) > MAX_DENSE_ENTRIES {
        return Err(Error::invalid(
            "n_dims",
            format!("n_dims * n_basis <= {MAX_DENSE_ENTRIES}"),
            format!("{n_dims} x {n_basis}"),
        ));
    }
    Ok(())
}

/// Which discrete DMP formulation the transformation system uses. All three share
/// `tau z' = alpha (beta (g - x) - z) + forcing`, `tau x' = z` (eqs 1-2); they differ in the forcing.
/// With `F(s) = s sum w psi / sum psi` (eq 3):
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Formulation {
    /// The paper's eq (3): `forcing = F(s)`, no amplitude factor. A new goal shifts the end of the
    /// movement and leaves the learned shape in absolute units; nothing blows up when `g = x0` or
    /// when `g - x0` changes sign. Default, because the cooperative terms (eqs 15-17) and the
    /// equilibria (eq 20) are written for it.
    #[default]
    Paper,
    /// Ijspeert et al. 2013 (Neural Computation 25(2)): `forcing = F(s) (g - x0)`. The shape scales
    /// with the amplitude `g - x0`; it vanishes (and cannot be learned) when `g = x0` and mirrors
    /// when `g - x0` changes sign.
    Ijspeert2013,
    /// Pastor, Hoffmann et al. 2009 (ICRA): `forcing = F(s) - alpha beta (g - x0) s`. The extra term
    /// cancels the jump of the spring when the goal is far from the start, and `g = x0` is fine.
    Pastor2009,
}

impl Formulation {
    /// Parses `"paper"`, `"ijspeert2013"`, `"pastor2009"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Formulation::Paper),
            "ijspeert2013" => Ok(Formulation::Ijspeert2013),
            "pastor2009" => Ok(Formulation::Pastor2009),
            other => Err(Error::invalid(
                "formulation",
                "one of 'paper', 'ijspeert2013', 'pastor2009'",
                format!("'{other}'"),
            )),
        }
    }

    /// Canonical name, the inverse of [`Formulation::from_name`].
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Paper => "paper",
            Formulation::Ijspeert2013 => "ijspeert2013",
            Formulation::Pastor2009 => "pastor2009",
        }
    }
}

/// How many canonical systems a DMP with n DoFs has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum PhaseMode {
    /// One phase per DoF, `s_k`, slowed by that DoF's own error `e_k^2` (eqs 14 and 17 exactly as
    /// the paper writes them, with `s_{i,k}`). Default.
    #[default]
    PerDof,
    /// One phase for all DoFs, slowed by the squared norm `|e|^2` of the whole error vector. The
    /// DoFs then stay in step with each other, as in most single-robot DMP libraries.
    Shared,
}

impl PhaseMode {
    /// Parses `"per_dof"` and `"shared"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "per_dof" => Ok(PhaseMode::PerDof),
            "shared" => Ok(PhaseMode::Shared),
            other => Err(Error::invalid(
                "phase_mode",
                "one of 'per_dof', 'shared'",
                format!("'{other}'"),
            )),
        }
    }

    /// Canonical name.
    pub fn name(self) -> &'static str {
        match self {
            PhaseMode::PerDof => "per_dof",
            PhaseMode::Shared => "shared",
        }
    }
}

/// Tracking feedback of eqs (12)-(14): a measured position `x~` pulls the DMP state and slows the
/// phase while the tracking error is large. Both 0 (off) by default.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Feedback {
    /// `alpha_err` of eq (13): `tau x' = z + alpha_err (x~ - x)`. Dimensionless; 0 = off, typical 1-20.
    pub alpha_err: f64,
    /// `gamma_err` of eq (14): `tau s' = -gamma s / (1 + gamma_err (x~ - x)^2)`. Unit 1/m^2;
    /// 0 = off, typical 1e2-1e4 (a 1 cm error then slows the phase by 2x-2x at 1e4).
    pub gamma_err: f64,
}

impl Feedback {
    /// Both gains finite and >= 0.
    pub fn validate(&self) -> Result<()> {
        check::gain("alpha_err", self.alpha_err)?;
        check::gain("gamma_err", self.gamma_err)?;
        Ok(())
    }
}

/// Gains and timing of the transformation system (eqs 1-2, 6-7, 12-13, 15-16) common to both kinds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transformation {
    /// `alpha` (eq 1): damping of the spring-damper, dimensionless, > 0. Standard 25; paper 5.
    pub alpha: f64,
    /// `beta` (eq 1): stiffness relative to alpha, dimensionless, > 0. Standard alpha/4 (critically
    /// damped); paper 0.01.
    pub beta: f64,
    /// `tau` (s), time constant of `tau z' = ...`, > 0. For a periodic DMP `tau = 1/Omega`.
    pub tau: f64,
}

impl Transformation {
    /// alpha and beta within [`crate::GAIN_RANGE`], tau within [`crate::TIME_CONSTANT_RANGE`].
    pub fn validate(&self) -> Result<()> {
        check::positive_gain("alpha", self.alpha)?;
        check::positive_gain("beta", self.beta)?;
        check::time_constant("tau", self.tau)?;
        Ok(())
    }
}

/// Everything about how a DMP is stepped that is not its learned shape.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Execution {
    /// One phase per DoF or one shared.
    pub phase_mode: PhaseMode,
    /// Tracking feedback gains (eqs 13-14).
    pub feedback: Feedback,
    /// Integration scheme and sub-steps.
    pub step: StepConfig,
}

impl Execution {
    /// Validates the feedback gains and the step configuration.
    pub fn validate(&self) -> Result<()> {
        self.feedback.validate()?;
        self.step.validate()
    }
}
