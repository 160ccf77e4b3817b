//! The cooperation weights of eqs (16)-(17) and where the coupling of a step comes from.

use crate::check;
use crate::dmp::Shape;
use crate::error::{Error, Result};

/// Cooperation weights of eqs (16)-(17), the same for every agent and DoF (Table I); per-DoF
/// values can be set with [`crate::team::Team::set_kappa`] and [`crate::team::Team::set_eta`]
/// (or the [`crate::agent::LocalAgent`] setters).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cooperation {
    /// `kappa` (eq 16), dimensionless, >= 0: how strongly the coupling moves the DMP state. Paper:
    /// 10 (discrete), 1 (periodic).
    pub kappa: f64,
    /// `eta` (eq 17), 1/m^2, >= 0: how strongly a formation error slows the phase. Paper: 10
    /// (discrete), 1 (periodic).
    pub eta: f64,
    /// `rho`, rad/(m^2 s), >= 0: phase synchronisation of periodic agents (extension, see the
    /// [`crate::cooperative`] docs); 0 for discrete teams and for the paper's equations.
    pub sync: f64,
}

impl Cooperation {
    /// Table I, discrete movements: kappa = eta = 10.
    pub fn paper_discrete() -> Self {
        Cooperation {
            kappa: 10.0,
            eta: 10.0,
            sync: 0.0,
        }
    }

    /// Table I, periodic movements: kappa = eta = 1.
    pub fn paper_periodic() -> Self {
        Cooperation {
            kappa: 1.0,
            eta: 1.0,
            sync: 0.0,
        }
    }

    /// No cooperation (Table I, "without cooperation").
    pub fn off() -> Self {
        Cooperation {
            kappa: 0.0,
            eta: 0.0,
            sync: 0.0,
        }
    }

    /// Every weight finite and >= 0.
    pub(crate) fn validate(&self) -> Result<()> {
        check::gain("kappa", self.kappa)?;
        check::gain("eta", self.eta)?;
        check::gain("sync", self.sync)?;
        Ok(())
    }

    /// `sync` is 0 unless the DMPs are periodic; `noun` ("team", "agent") names what is built in
    /// the message.
    pub(crate) fn check_sync_for<S: Shape>(&self, noun: &str) -> Result<()> {
        if !S::PERIODIC && self.sync != 0.0 {
            return Err(Error::invalid(
                "sync",
                format!("0 for a discrete {noun} (phase synchronisation is for periodic DMPs)"),
                self.sync,
            ));
        }
        Ok(())
    }
}

/// Where the coupling term of a step comes from (see the [`crate::cooperative`] docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CouplingSource {
    /// From the DMP states.
    Planned,
    /// From measured positions given to the step.
    Measured,
}
