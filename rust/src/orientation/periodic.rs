//! [`PeriodicQuaternionDmp`]: a rhythmic DMP of an orientation (Abu-Dakka, Saveriano, Peternel,
//! "Periodic DMPs for realizing rhythmic movements in Cartesian space", arXiv 2110.10510): the
//! transformation system of [`super::QuaternionDmp`] with the periodic forcing of eq (5)
//! (von Mises kernels, amplitude `r` per rotation component) on the phase `phi' = Omega / (1 +
//! gamma_err |e|^2)` (eqs 8, 14). The goal `g` is the orientation the oscillation is centred on.

use super::dmp::{check_substeps, OrientationDmp};
use super::learn::{
    check_sizes, mean_quat, same_hemisphere, OrientationDemo, OrientationFitReport,
};
use super::logexp::error;
use crate::dmp::basis::{VonMisesBasis, DEFAULT_OVERLAP};
use crate::dmp::learn::{self, Demo, Design};
use crate::dmp::{Feedback, PeriodicFitOptions, PeriodicShape, Transformation};
use crate::error::{check, Result};

/// A periodic DMP of an orientation.
pub type PeriodicQuaternionDmp = OrientationDmp<PeriodicShape>;

/// Everything needed to build a [`PeriodicQuaternionDmp`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicQuaternionParams {
    /// von Mises kernels per rotation component over one period (>= 1). Typical 20-50.
    pub n_basis: usize,
    /// `alpha` (eq 6), dimensionless, > 0. Standard 25.
    pub alpha: f64,
    /// `beta` (eq 6), dimensionless, > 0. Standard alpha / 4.
    pub beta: f64,
    /// `Omega` (rad/s) of eq (8), > 0; `tau = 1 / Omega`.
    pub omega: f64,
    /// Overlap of neighbouring kernels, in (0, 1).
    pub overlap: f64,
    /// Feedback on the orientation error (as [`super::QuaternionParams::feedback`]).
    pub feedback: Feedback,
    /// Sub-steps per step.
    pub substeps: usize,
}

impl Default for PeriodicQuaternionParams {
    /// alpha = 25, beta = 6.25, Omega = 2 pi rad/s, 25 kernels, no feedback, one sub-step.
    fn default() -> Self {
        PeriodicQuaternionParams {
            n_basis: 25,
            alpha: 25.0,
            beta: 6.25,
            omega: 2.0 * std::f64::consts::PI,
            overlap: DEFAULT_OVERLAP,
            feedback: Feedback::default(),
            substeps: 1,
        }
    }
}

impl PeriodicQuaternionDmp {
    /// Zero weights, amplitude 1, at rest at the identity.
    pub fn new(params: &PeriodicQuaternionParams) -> Result<Self> {
        check::rate("omega", params.omega)?;
        check_substeps(params.substeps)?;
        let tr = Transformation {
            alpha: params.alpha,
            beta: params.beta,
            tau: 1.0 / params.omega,
        };
        tr.validate()?;
        params.feedback.validate()?;
        let shape = PeriodicShape {
            basis: VonMisesBasis::new(params.n_basis, params.overlap)?,
            weights: vec![0.0; 3 * params.n_basis],
            amplitude: vec![1.0; 3],
        };
        Ok(OrientationDmp::from_shape(
            tr,
            params.feedback,
            params.substeps,
            shape,
        ))
    }

    /// The parameters this DMP would be rebuilt from.
    pub fn params(&self) -> PeriodicQuaternionParams {
        PeriodicQuaternionParams {
            n_basis: self.n_basis(),
            alpha: self.tr.alpha,
            beta: self.tr.beta,
            omega: self.omega(),
            overlap: self.shape.basis.overlap(),
            feedback: self.feedback,
            substeps: self.substeps,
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

    /// The period `2 pi / Omega` (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.tr.tau
    }

    /// Amplitude `r` per rotation component (eq 5), 1 = as demonstrated.
    pub fn amplitude(&self) -> &[f64] {
        &self.shape.amplitude
    }

    /// Sets the amplitude `r` (3 finite values).
    pub fn set_amplitude(&mut self, r: &[f64]) -> Result<()> {
        check::vector("amplitude", r, 3)?;
        self.shape.amplitude.copy_from_slice(r);
        self.refresh_outputs();
        Ok(())
    }

    /// Learns the weights from one or several periodic orientation demonstrations (each
    /// starting at the same point of the cycle), as [`crate::dmp::PeriodicDmp::fit`] does for
    /// positions: Omega given or estimated from the rotation vectors `2 log(q conj g)` of the
    /// first demonstration, the goal `g` the (chordal) mean of every sample, the amplitude 1,
    /// the state reset to the first sample with its angular velocity. `replay_error` is left
    /// empty (as for periodic position DMPs). A fit that fails leaves the DMP as it was.
    pub fn fit(
        &mut self,
        demos: &[OrientationDemo],
        opts: &PeriodicFitOptions,
    ) -> Result<OrientationFitReport> {
        let mut trial = self.clone();
        let report = trial.fit_in_place(demos, opts)?;
        *self = trial;
        Ok(report)
    }

    fn fit_in_place(
        &mut self,
        demos: &[OrientationDemo],
        opts: &PeriodicFitOptions,
    ) -> Result<OrientationFitReport> {
        if matches!(opts.regression, crate::dmp::Regression::Lwpr(_)) {
            return Err(crate::Error::invalid(
                "regression",
                "'ridge' or 'lwr' for a periodic DMP",
                "'lwpr'",
            ));
        }
        let w = self.n_basis();
        let rows = check_sizes(demos, w)?;
        let demos = same_hemisphere(demos);
        let all: Vec<_> = demos.iter().flat_map(|d| d.q.iter().copied()).collect();
        let goal = mean_quat(&all);
        let omega = match opts.omega {
            Some(o) => check::rate("omega", o)?,
            None => {
                let d0 = &demos[0];
                let r: Vec<f64> = d0.q.iter().flat_map(|q| error(q, &goal)).collect();
                learn::estimate_frequency(&Demo::new("demos[0]", &d0.t, &r, 3, None, None)?)?
            }
        };
        self.tr.tau = 1.0 / omega;
        let tau = self.tr.tau;
        let mut design = Design {
            features: vec![0.0; rows * w],
            kernels: vec![0.0; rows * w],
            scale: vec![1.0; rows],
            width: w,
        };
        let mut targets = vec![0.0; rows * 3];
        let (alpha, beta) = (self.tr.alpha, self.tr.beta);
        let mut row = 0;
        for d in &demos {
            for i in 0..d.len() {
                let phi = omega * (d.t[i] - d.t[0]);
                let feat = &mut design.features[row * w..(row + 1) * w];
                self.shape.basis.activations(phi, feat);
                for b in 0..w {
                    design.kernels[row * w + b] = self.shape.basis.kernel(b, phi);
                }
                let eg = error(&goal, &d.q[i]);
                for k in 0..3 {
                    let (om, dom) = (d.omega[3 * i + k], d.domega[3 * i + k]);
                    targets[row * 3 + k] = tau * tau * dom - alpha * (beta * eg[k] - tau * om);
                }
                row += 1;
            }
        }
        let weights = learn::solve(&design, &targets, 3, opts.regression)?;
        let forcing_rms = crate::dmp::residual_rms(&design, &targets, &weights, 3);
        crate::dmp::check_fit(&forcing_rms)?;
        self.shape.weights = weights;
        self.shape.amplitude.iter_mut().for_each(|r| *r = 1.0);
        let d0 = &demos[0];
        self.set_start_goal_exact(d0.q[0], goal);
        self.reset(None, None, Some(&d0.omega[..3]))?;
        Ok(OrientationFitReport {
            n_samples: rows,
            forcing_rms,
            replay_error: Vec::new(),
            flips: demos.iter().map(|d| d.flips).collect(),
        })
    }
}
