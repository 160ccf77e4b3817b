//! Periodic (rhythmic) DMPs: eqs (5)-(8), with the feedback of eqs (12)-(14) applied to the phase
//! `phi` in the same way.

use super::basis::{VonMisesBasis, DEFAULT_OVERLAP};
use super::discrete::{check_demos, residual_rms, spread, FitReport};
use super::learn::{self, Demo, Design, Regression};
use super::params::{Execution, Transformation};
use super::primitive::Dmp;
use super::shape::PeriodicShape;
use crate::error::{check, Result};

/// A periodic DMP over n DoFs.
pub type PeriodicDmp = Dmp<PeriodicShape>;

/// Everything needed to build a [`PeriodicDmp`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicParams {
    /// Number of DoFs n (>= 1).
    pub n_dims: usize,
    /// Kernels per DoF over one period (>= 1). Typical 20-50.
    pub n_basis: usize,
    /// `alpha` (eq 6), dimensionless, > 0. Standard 25; paper 5.
    pub alpha: f64,
    /// `beta` (eq 6), dimensionless, > 0. Standard alpha / 4; paper 0.01.
    pub beta: f64,
    /// `Omega` (rad/s) of eqs (6)-(8), > 0; the period is `2 pi / Omega`. Paper 1 rad/s.
    pub omega: f64,
    /// Overlap of neighbouring von Mises kernels, in (0, 1).
    pub overlap: f64,
    /// Phase mode, feedback, integration.
    pub execution: Execution,
}

impl Default for PeriodicParams {
    /// alpha = 25, beta = alpha / 4, Omega = 2 pi rad/s (1 Hz), 25 kernels, 1 DoF.
    fn default() -> Self {
        PeriodicParams {
            n_dims: 1,
            n_basis: 25,
            alpha: 25.0,
            beta: 6.25,
            omega: 2.0 * std::f64::consts::PI,
            overlap: DEFAULT_OVERLAP,
            execution: Execution::default(),
        }
    }
}

impl PeriodicParams {
    /// Table I of the paper (periodic column): alpha = 5, beta = 0.01, Omega = 1 rad/s ("Omega = 1
    /// s" in the table; as a frequency it can only mean 1 rad/s, a period of 6.3 s, close to the
    /// "one cycle (about 8 s)" of the experiment).
    pub fn paper(n_dims: usize, n_basis: usize) -> Self {
        PeriodicParams {
            n_dims,
            n_basis,
            alpha: 5.0,
            beta: 0.01,
            omega: 1.0,
            ..PeriodicParams::default()
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        super::params::check_sizes(self.n_dims, self.n_basis)?;
        self.transformation().validate()?;
        self.execution.validate()
    }

    fn transformation(&self) -> Transformation {
        Transformation {
            alpha: self.alpha,
            beta: self.beta,
            tau: 1.0 / self.omega,
        }
    }
}

/// Options of [`PeriodicDmp::fit`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeriodicFitOptions {
    /// The regression.
    pub regression: Regression,
    /// The demonstration's frequency Omega (rad/s); estimated from the first demonstration when
    /// `None` (which then needs about 1.5 cycles or more).
    pub omega: Option<f64>,
}

impl PeriodicDmp {
    /// A periodic DMP with zero weights, baseline 0, amplitude 1.
    pub fn new(params: &PeriodicParams) -> Result<Self> {
        check::rate("omega", params.omega)?;
        params.validate()?;
        let n = params.n_dims;
        let shape = PeriodicShape {
            basis: VonMisesBasis::new(params.n_basis, params.overlap)?,
            weights: vec![0.0; n * params.n_basis],
            amplitude: vec![1.0; n],
        };
        let zeros = vec![0.0; n];
        Dmp::from_parts(
            params.transformation(),
            params.execution,
            shape,
            &zeros,
            &zeros,
        )
    }

    /// The parameters this DMP would be rebuilt from.
    pub fn params(&self) -> PeriodicParams {
        PeriodicParams {
            n_dims: self.n_dims(),
            n_basis: self.n_basis(),
            alpha: self.tr.alpha,
            beta: self.tr.beta,
            omega: self.omega(),
            overlap: self.shape.basis.overlap(),
            execution: self.exec,
        }
    }

    /// Frequency Omega = 1 / tau (rad/s).
    pub fn omega(&self) -> f64 {
        1.0 / self.tr.tau
    }

    /// Sets Omega (rad/s, > 0): the same oscillation at another speed.
    pub fn set_omega(&mut self, omega: f64) -> Result<()> {
        check::rate("omega", omega)?;
        self.set_tau(1.0 / omega)
    }

    /// Amplitude `r` per DoF (eq 5).
    pub fn amplitude(&self) -> &[f64] {
        &self.shape.amplitude
    }

    /// Sets the amplitude `r` per DoF (finite; 1 reproduces the demonstration).
    pub fn set_amplitude(&mut self, r: &[f64]) -> Result<()> {
        check::vector("amplitude", r, self.n_dims())?;
        self.shape.amplitude.copy_from_slice(r);
        self.refresh_outputs();
        Ok(())
    }

    /// The period `2 pi / Omega` (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.tr.tau
    }

    /// Learns the weights from one or several periodic demonstrations (each starting at the same
    /// point of the cycle, one or more cycles long). The baseline `g` becomes the mean of the
    /// demonstrations, the amplitude 1, and the state is reset to the first sample of the first
    /// demonstration with its velocity at phase 0.
    ///
    /// A fit that fails leaves the DMP exactly as it was (it runs on a copy).
    pub fn fit(&mut self, demos: &[Demo], opts: &PeriodicFitOptions) -> Result<FitReport> {
        let mut trial = self.clone();
        let report = trial.fit_in_place(demos, opts)?;
        *self = trial;
        Ok(report)
    }

    fn fit_in_place(&mut self, demos: &[Demo], opts: &PeriodicFitOptions) -> Result<FitReport> {
        let n = self.n_dims();
        let w = self.n_basis();
        check_demos(demos, n, w)?;
        let omega = match opts.omega {
            Some(o) => check::rate("omega", o)?,
            None => learn::estimate_frequency(&demos[0])?,
        };
        self.tr.tau = 1.0 / omega;
        let tau = self.tr.tau;
        let rows: usize = demos.iter().map(Demo::len).sum();
        let goal: Vec<f64> = (0..n)
            .map(|k| {
                demos
                    .iter()
                    .map(|d| (0..d.len()).map(|i| d.at(i, k)).sum::<f64>())
                    .sum::<f64>()
                    / rows as f64
            })
            .collect();
        let mut design = Design {
            features: vec![0.0; rows * w],
            kernels: vec![0.0; rows * w],
            scale: vec![1.0; rows],
            width: w,
        };
        let mut targets = vec![0.0; rows * n];
        let (alpha, beta) = (self.tr.alpha, self.tr.beta);
        let mut row = 0;
        for d in demos {
            for i in 0..d.len() {
                let phi = omega * (d.t[i] - d.t[0]);
                let feat = &mut design.features[row * w..(row + 1) * w];
                self.shape.basis.activations(phi, feat);
                for b in 0..w {
                    design.kernels[row * w + b] = self.shape.basis.kernel(b, phi);
                }
                for k in 0..n {
                    let y = d.at(i, k);
                    let yd = d.yd[i * n + k];
                    let ydd = d.ydd[i * n + k];
                    targets[row * n + k] =
                        tau * tau * ydd - alpha * (beta * (goal[k] - y) - tau * yd);
                }
                row += 1;
            }
        }
        self.shape.weights = learn::solve(&design, &targets, n, opts.regression)?;
        self.shape.amplitude.iter_mut().for_each(|r| *r = 1.0);
        let forcing_rms = residual_rms(&design, &targets, &self.shape.weights, n);
        super::discrete::check_fit(&forcing_rms)?;
        let d0 = &demos[0];
        let start: Vec<f64> = (0..n).map(|k| d0.at(0, k)).collect();
        let v0: Vec<f64> = d0.yd[..n].to_vec();
        self.reset(Some(&start), Some(&goal), Some(&v0))?;
        Ok(FitReport {
            n_samples: rows,
            forcing_rms,
            spread: spread(demos, n),
            replay_error: Vec::new(),
        })
    }
}
