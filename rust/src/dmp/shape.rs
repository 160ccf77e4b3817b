//! The learned part of a DMP: its forcing term and canonical system.
//!
//! [`Shape`] is what distinguishes a discrete from a periodic DMP; everything else (the
//! transformation system, feedback, coupling hooks, stepping) is shared in [`super::Dmp`].

use super::basis::{GaussianBasis, VonMisesBasis};
use super::canonical;
use super::forcing::ForcingModel;
use super::params::{Formulation, Transformation};

/// Forcing term and phase dynamics of one DMP kind.
pub trait Shape: Clone + Send + Sync + std::fmt::Debug {
    /// True for periodic shapes (phase grows without bound), false for discrete ones.
    const PERIODIC: bool;
    /// Number of DoFs.
    fn n_dims(&self) -> usize;
    /// Number of kernels per DoF.
    fn n_basis(&self) -> usize;
    /// The forcing added to `tau z'` for DoF `k` at its phase (eq 3 with the chosen formulation,
    /// or eq 5). `goal` is that DoF's current goal (Ijspeert and Pastor formulations use it).
    fn forcing(&self, k: usize, phase: f64, goal: f64, tr: &Transformation) -> f64;
    /// [`Shape::forcing`] of every DoF into `out` (all slices of the shape's `n` DoFs), bit for
    /// bit the same values. Shapes override it to evaluate their kernels once for DoFs whose
    /// phases coincide.
    #[inline]
    fn forcing_all(&self, phase: &[f64], goal: &[f64], tr: &Transformation, out: &mut [f64]) {
        forcing_each(self, phase, goal, tr, out);
    }
    /// Phase rate (eq 4 or eq 8) divided by `1 + slowing` (eqs 14, 17).
    fn phase_rate(&self, phase: f64, tau: f64, slowing: f64) -> f64;
    /// Phase at the start of a movement (1 for discrete, 0 for periodic).
    fn initial_phase(&self) -> f64;
    /// Weights, `n_dims x n_basis`, row-major.
    fn weights(&self) -> &[f64];
    /// Mutable weights (same layout).
    fn weights_mut(&mut self) -> &mut [f64];
    /// True when the forcing term is not identically zero: some weight is non-zero, or (a
    /// discrete DMP fitted by LWPR) the forcing comes from a learned model.
    fn has_forcing(&self) -> bool {
        self.weights().iter().any(|&w| w != 0.0)
    }
    /// Called when a movement (re)starts at `start`; discrete formulations remember `x0`.
    fn on_reset(&mut self, _start: &[f64]) {}
}

/// Discrete forcing (eq 3), the canonical system of eq (4), and the formulation.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteShape {
    /// Decay `gamma` of eq (4), dimensionless, > 0. Standard ln(100) = 4.61 (phase 0.01 at
    /// `t = tau`); paper 0.01.
    pub gamma: f64,
    /// Which formulation of the forcing.
    pub formulation: Formulation,
    pub(crate) basis: GaussianBasis,
    pub(crate) weights: Vec<f64>,
    /// Start `x0` of the current movement (used by the Ijspeert and Pastor formulations).
    pub(crate) start: Vec<f64>,
    /// What `F(s)` is: the RBF weights above, or LWPR models.
    pub(crate) model: ForcingModel,
}

impl DiscreteShape {
    /// The kernels.
    pub fn basis(&self) -> &GaussianBasis {
        &self.basis
    }

    /// `F(s)` of DoF `k` (eq 3), before the formulation's scaling: `s sum w psi / sum psi` with
    /// RBF weights, or the LWPR models' prediction (see [`ForcingModel`]).
    #[inline]
    pub fn shape_function(&self, k: usize, s: f64) -> f64 {
        match &self.model {
            ForcingModel::Rbf => {
                let w = self.basis.len();
                s * self
                    .basis
                    .weighted_mean(s, &self.weights[k * w..(k + 1) * w])
            }
            ForcingModel::Lwpr(m) => m.shape_function(k, s),
        }
    }

    /// The forcing of DoF `k` from its shape function value `f = F(s)` (eq 3) in the chosen
    /// formulation.
    #[inline]
    fn formulate(&self, k: usize, f: f64, s: f64, goal: f64, tr: &Transformation) -> f64 {
        match self.formulation {
            Formulation::Paper => f,
            Formulation::Ijspeert2013 => f * (goal - self.start[k]),
            Formulation::Pastor2009 => f - tr.alpha * tr.beta * (goal - self.start[k]) * s,
        }
    }

    /// What represents `F(s)`.
    pub fn forcing_model(&self) -> &ForcingModel {
        &self.model
    }
}

impl Shape for DiscreteShape {
    const PERIODIC: bool = false;
    fn n_dims(&self) -> usize {
        self.start.len()
    }
    fn n_basis(&self) -> usize {
        self.basis.len()
    }
    #[inline]
    fn forcing(&self, k: usize, s: f64, goal: f64, tr: &Transformation) -> f64 {
        self.formulate(k, self.shape_function(k, s), s, goal, tr)
    }
    #[inline]
    fn forcing_all(&self, phase: &[f64], goal: &[f64], tr: &Transformation, out: &mut [f64]) {
        match (&self.model, one_phase(phase)) {
            (ForcingModel::Rbf, Some(s)) => {
                self.basis.weighted_means(s, &self.weights, out);
                for k in 0..out.len() {
                    out[k] = self.formulate(k, s * out[k], s, goal[k], tr);
                }
            }
            _ => forcing_each(self, phase, goal, tr, out),
        }
    }
    #[inline]
    fn phase_rate(&self, s: f64, tau: f64, slowing: f64) -> f64 {
        canonical::discrete_rate(s, self.gamma, tau, slowing)
    }
    fn initial_phase(&self) -> f64 {
        1.0
    }
    fn weights(&self) -> &[f64] {
        &self.weights
    }
    /// Writing the weights selects the RBF model (an LWPR model is dropped).
    fn weights_mut(&mut self) -> &mut [f64] {
        self.model = ForcingModel::Rbf;
        &mut self.weights
    }
    fn has_forcing(&self) -> bool {
        matches!(self.model, ForcingModel::Lwpr(_)) || self.weights.iter().any(|&w| w != 0.0)
    }
    fn on_reset(&mut self, start: &[f64]) {
        self.start.copy_from_slice(start);
    }
}

/// Periodic forcing (eq 5) and the canonical system of eq (8).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicShape {
    pub(crate) basis: VonMisesBasis,
    pub(crate) weights: Vec<f64>,
    /// Amplitude `r` of eq (5) per DoF, dimensionless: 1 reproduces the demonstration, 2 doubles
    /// the oscillation about the baseline `g`.
    pub(crate) amplitude: Vec<f64>,
}

impl PeriodicShape {
    /// The kernels.
    pub fn basis(&self) -> &VonMisesBasis {
        &self.basis
    }
}

impl Shape for PeriodicShape {
    const PERIODIC: bool = true;
    fn n_dims(&self) -> usize {
        self.amplitude.len()
    }
    fn n_basis(&self) -> usize {
        self.basis.len()
    }
    #[inline]
    fn forcing(&self, k: usize, phi: f64, _goal: f64, _tr: &Transformation) -> f64 {
        let w = self.basis.len();
        self.amplitude[k]
            * self
                .basis
                .weighted_mean(phi, &self.weights[k * w..(k + 1) * w])
    }
    #[inline]
    fn forcing_all(&self, phase: &[f64], goal: &[f64], tr: &Transformation, out: &mut [f64]) {
        match one_phase(phase) {
            Some(phi) => {
                self.basis.weighted_means(phi, &self.weights, out);
                for k in 0..out.len() {
                    out[k] *= self.amplitude[k];
                }
            }
            None => forcing_each(self, phase, goal, tr, out),
        }
    }
    #[inline]
    fn phase_rate(&self, _phi: f64, tau: f64, slowing: f64) -> f64 {
        canonical::periodic_rate(tau, slowing)
    }
    fn initial_phase(&self) -> f64 {
        0.0
    }
    fn weights(&self) -> &[f64] {
        &self.weights
    }
    fn weights_mut(&mut self) -> &mut [f64] {
        &mut self.weights
    }
}

/// [`Shape::forcing`] of each DoF at its own phase: what [`Shape::forcing_all`] does when the
/// phases differ.
#[inline]
fn forcing_each<S: Shape>(
    shape: &S,
    phase: &[f64],
    goal: &[f64],
    tr: &Transformation,
    out: &mut [f64],
) {
    for k in 0..out.len() {
        out[k] = shape.forcing(k, phase[k], goal[k], tr);
    }
}

/// The phase all DoFs share (the same bits; a shared phase, or per-DoF phases that have not
/// drifted apart), for which one kernel evaluation serves every DoF; None for a single DoF or
/// phases that differ.
#[inline]
fn one_phase(phase: &[f64]) -> Option<f64> {
    let (&first, rest) = phase.split_first()?;
    (!rest.is_empty() && rest.iter().all(|p| p.to_bits() == first.to_bits())).then_some(first)
}
