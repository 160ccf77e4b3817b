//! Discrete (point-to-point) DMPs: eqs (1)-(4), with the feedback of eqs (12)-(14).

use super::basis::{GaussianBasis, DEFAULT_OVERLAP};
use super::canonical;
use super::forcing::{ForcingModel, LwprForcing};
use super::learn::{self, Demo, Design, Regression};
use super::lwpr::{Lwpr, LwprParams};
use super::params::{Execution, Formulation, Transformation};
use super::primitive::Dmp;
use super::shape::DiscreteShape;
use crate::error::{check, Error, Result};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A discrete DMP over n DoFs (one canonical system per DoF, or one shared).
pub type DiscreteDmp = Dmp<DiscreteShape>;

/// Everything needed to build a [`DiscreteDmp`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiscreteParams {
    /// Number of DoFs n (>= 1).
    pub n_dims: usize,
    /// Kernels per DoF W (>= 1). Typical 20-100.
    pub n_basis: usize,
    /// `alpha`, `beta`, `tau` of eq (1).
    pub transformation: Transformation,
    /// `gamma` of eq (4), dimensionless, > 0.
    pub gamma: f64,
    /// The forcing formulation (default: the paper's eq 3).
    pub formulation: Formulation,
    /// Overlap of neighbouring kernels, in (0, 1).
    pub overlap: f64,
    /// Phase mode, feedback, integration.
    pub execution: Execution,
}

impl Default for DiscreteParams {
    /// The usual defaults of the DMP literature: alpha = 25, beta = alpha / 4 (critically damped),
    /// gamma = ln(100) so the phase is 0.01 at `t = tau`, tau = 1 s, 50 kernels, 1 DoF.
    fn default() -> Self {
        DiscreteParams {
            n_dims: 1,
            n_basis: 50,
            transformation: Transformation {
                alpha: 25.0,
                beta: 6.25,
                tau: 1.0,
            },
            gamma: 100f64.ln(),
            formulation: Formulation::Paper,
            overlap: DEFAULT_OVERLAP,
            execution: Execution::default(),
        }
    }
}

impl DiscreteParams {
    /// Table I of the paper (discrete column): alpha = 5, beta = 0.01, gamma = 0.01, and
    /// "tau = 20 1/s" read as the rate `1/tau`, i.e. `tau = 0.05 s` in `tau z' = ...`. The phase then
    /// decays as `exp(-0.2 t)` and the slow pole of the transformation system is about 0.2 1/s.
    pub fn paper(n_dims: usize, n_basis: usize) -> Self {
        DiscreteParams {
            n_dims,
            n_basis,
            transformation: Transformation {
                alpha: 5.0,
                beta: 0.01,
                tau: 1.0 / 20.0,
            },
            gamma: 0.01,
            formulation: Formulation::Paper,
            ..DiscreteParams::default()
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        super::params::check_sizes(self.n_dims, self.n_basis)?;
        self.transformation.validate()?;
        check::decay("gamma", self.gamma)?;
        self.execution.validate()
    }
}

/// Options of [`DiscreteDmp::fit`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitOptions {
    /// The regression.
    pub regression: Regression,
    /// Set tau to the first demonstration's duration before fitting (so the phase reaches
    /// `exp(-gamma)` at its end); otherwise keep the DMP's tau.
    pub tau_from_demo: bool,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Samples used (all demonstrations).
    pub n_samples: usize,
    /// RMS of the target forcing minus the fitted forcing, per DoF.
    pub forcing_rms: Vec<f64>,
    /// Spread between demonstrations: per DoF, the RMS over time of the standard deviation across
    /// the time-normalised demonstrations (0 for a single demonstration), m.
    pub spread: Vec<f64>,
    /// Per demonstration, how well the fitted DMP reproduces it: the RMS over the samples of the
    /// position error of an open-loop replay from the demonstration's own start (and initial
    /// velocity) to its own goal, divided by its largest per-axis range (dimensionless; 0.01 =
    /// 1 % of the range). The replay runs on a copy with RK4 steps of at most 5 ms (RK4's error
    /// there is below 1e-6 of the range at alpha = 25, tau >= 0.5 s), so the number measures the
    /// fit, not the user's integrator. Above [`POOR_FIT`] the fit is poor (more
    /// kernels, or a smoother demonstration, are needed); Python warns. Empty for a streamed
    /// demonstration (its samples are not kept) and for periodic DMPs.
    pub replay_error: Vec<f64>,
}

/// The replay error (relative RMS, see [`FitReport::replay_error`]) above which a fit counts as
/// poor: 5 % of the range. The hard set of `tests/demos_hard.py` (sharp turns, cusps, noise) is
/// reproduced with 50 kernels to at most 3 %, movement_primitives' worst demonstration there is
/// 6.2 %; 5 % is where a replayed stroke visibly departs from its demonstration.
pub const POOR_FIT: f64 = 0.05;

impl DiscreteDmp {
    /// A DMP with zero weights (it moves as a plain spring-damper) at start = goal = 0.
    pub fn new(params: &DiscreteParams) -> Result<Self> {
        params.validate()?;
        let s_min = canonical::discrete_phase_at(
            params.transformation.tau,
            params.gamma,
            params.transformation.tau,
        );
        let basis = GaussianBasis::new(params.n_basis, s_min, params.overlap)?;
        let n = params.n_dims;
        let shape = DiscreteShape {
            gamma: params.gamma,
            formulation: params.formulation,
            basis,
            weights: vec![0.0; n * params.n_basis],
            start: vec![0.0; n],
            model: ForcingModel::Rbf,
        };
        let zeros = vec![0.0; n];
        Dmp::from_parts(
            params.transformation,
            params.execution,
            shape,
            &zeros,
            &zeros,
        )
    }

    /// The parameters this DMP would be rebuilt from.
    pub fn params(&self) -> DiscreteParams {
        DiscreteParams {
            n_dims: self.n_dims(),
            n_basis: self.n_basis(),
            transformation: self.tr,
            gamma: self.shape.gamma,
            formulation: self.shape.formulation,
            overlap: self.shape.basis.overlap(),
            execution: self.exec,
        }
    }

    /// The nominal duration (s) of the learned movement: the time the unslowed phase takes to
    /// reach the last kernel centre (the end of the demonstration, scaled by the current tau).
    pub fn duration(&self) -> f64 {
        canonical::discrete_time_of(self.shape.basis.s_min(), self.shape.gamma, self.tr.tau)
    }

    /// Learns the forcing term from one or several demonstrations of the same movement.
    ///
    /// With [`Regression::Ridge`] or [`Regression::Lwr`] it learns the RBF weights; with
    /// [`Regression::Lwpr`] one LWPR model per DoF replaces them (the weights are then zero and
    /// unused, see [`ForcingModel`]), learned in one pass over the samples in time order, demo
    /// after demo; its `norm_in` is set to the demonstration's length in canonical time.
    ///
    /// Every demonstration is time-normalised to the first one's duration. Its start and end are
    /// its own `x0` and `g` in the target forcing, so the demonstrations may start and end in
    /// different places; the DMP's start and goal become their means, and the state is reset
    /// there with the mean initial velocity.
    ///
    /// A fit that fails leaves the DMP exactly as it was (it runs on a copy).
    pub fn fit(&mut self, demos: &[Demo], opts: &FitOptions) -> Result<FitReport> {
        self.fit_counted(demos, opts, &AtomicUsize::new(0))
    }

    /// [`Self::fit`], counting in `learned` the demonstrations learned so far, for a caller on
    /// another thread to report progress: with [`Regression::Lwpr`] one is added after each
    /// demonstration's pass (the pass over the samples is demo after demo), with the one-solve
    /// regressions all of them at once after the solve. The result is the same bits as `fit`'s.
    pub fn fit_counted(
        &mut self,
        demos: &[Demo],
        opts: &FitOptions,
        learned: &AtomicUsize,
    ) -> Result<FitReport> {
        let mut trial = self.clone();
        let report = trial.fit_in_place(demos, opts, learned)?;
        *self = trial;
        Ok(report)
    }

    fn fit_in_place(
        &mut self,
        demos: &[Demo],
        opts: &FitOptions,
        learned: &AtomicUsize,
    ) -> Result<FitReport> {
        let n = self.n_dims();
        let w = self.n_basis();
        check_demos(demos, n, w)?;
        let t_ref = demos[0].duration();
        if opts.tau_from_demo {
            self.tr.tau = t_ref;
        }
        let tau = self.tr.tau;
        let gamma = self.shape.gamma;
        let s_min = canonical::discrete_phase_at(t_ref, gamma, tau);
        if !(s_min > 0.0 && s_min < 1.0) {
            return Err(Error::invalid(
                "tau",
                "a time constant for which the phase stays above 0 over the demonstration",
                format!("phase {s_min:e} at the end of a {t_ref} s demonstration with tau = {tau}"),
            ));
        }
        self.shape.basis = GaussianBasis::new(w, s_min, self.shape.basis.overlap())?;
        let rows: usize = demos.iter().map(Demo::len).sum();
        let mut design = Design {
            features: vec![0.0; rows * w],
            kernels: vec![0.0; rows * w],
            scale: vec![0.0; rows],
            width: w,
        };
        let mut targets = vec![0.0; rows * n];
        let (alpha, beta) = (self.tr.alpha, self.tr.beta);
        let mut row = 0;
        for (j, d) in demos.iter().enumerate() {
            let ratio = t_ref / d.duration();
            let last = d.len() - 1;
            for i in 0..d.len() {
                let t = (d.t[i] - d.t[0]) * ratio;
                let s = canonical::discrete_phase_at(t, gamma, tau);
                design.scale[row] = s;
                let feat = &mut design.features[row * w..(row + 1) * w];
                self.shape.basis.activations(s, feat);
                feat.iter_mut().for_each(|f| *f *= s);
                for b in 0..w {
                    design.kernels[row * w + b] = self.shape.basis.kernel(b, s);
                }
                for k in 0..n {
                    let (x0, g) = (d.at(0, k), d.at(last, k));
                    let y = d.at(i, k);
                    let yd = d.yd[i * n + k] / ratio;
                    let ydd = d.ydd[i * n + k] / (ratio * ratio);
                    let f = tau * tau * ydd - alpha * (beta * (g - y) - tau * yd);
                    targets[row * n + k] = match self.shape.formulation {
                        Formulation::Paper => f,
                        Formulation::Pastor2009 => f + alpha * beta * (g - x0) * s,
                        Formulation::Ijspeert2013 => {
                            let amp = g - x0;
                            let range = demo_range(d, k).max(f64::MIN_POSITIVE);
                            if amp.abs() <= 1e-9 * range.max(1.0) {
                                return Err(Error::invalid(
                                    format!("demos[{j}]"),
                                    format!("goal != start in DoF {k} for formulation 'ijspeert2013' (it scales the forcing by g - x0); use 'paper' or 'pastor2009'"),
                                    format!("g - x0 = {amp:e}"),
                                ));
                            }
                            f / amp
                        }
                    };
                }
                row += 1;
            }
        }
        let forcing_rms = match opts.regression {
            Regression::Lwpr(p) => {
                let lengths: Vec<usize> = demos.iter().map(Demo::len).collect();
                let forcing = fit_lwpr(
                    &design.scale,
                    &targets,
                    &lengths,
                    n,
                    p,
                    (self.shape.formulation, gamma, s_min),
                    learned,
                )?;
                let rms = lwpr_rms(&forcing, &design.scale, &targets, n);
                self.shape.weights.iter_mut().for_each(|w| *w = 0.0);
                self.shape.model = ForcingModel::Lwpr(forcing);
                rms
            }
            regression => {
                let weights = learn::solve(&design, &targets, n, regression)?;
                learned.fetch_add(demos.len(), Ordering::Relaxed);
                self.shape.weights = weights;
                self.shape.model = ForcingModel::Rbf;
                residual_rms(&design, &targets, &self.shape.weights, n)
            }
        };
        check_fit(&forcing_rms)?;
        let mean_of = |f: &dyn Fn(&Demo, usize) -> f64, k: usize| {
            demos.iter().map(|d| f(d, k)).sum::<f64>() / demos.len() as f64
        };
        let start: Vec<f64> = (0..n).map(|k| mean_of(&|d, k| d.at(0, k), k)).collect();
        let goal: Vec<f64> = (0..n)
            .map(|k| mean_of(&|d, k| d.at(d.len() - 1, k), k))
            .collect();
        let v0: Vec<f64> = (0..n)
            .map(|k| mean_of(&|d, k| d.yd[k] * d.duration() / t_ref, k))
            .collect();
        self.reset(Some(&start), Some(&goal), Some(&v0))?;
        let replay_error = demos
            .iter()
            .map(|d| replay_error(self, d, t_ref))
            .collect::<Result<Vec<f64>>>()?;
        self.reset(Some(&start), Some(&goal), Some(&v0))?;
        Ok(FitReport {
            n_samples: rows,
            forcing_rms,
            spread: spread(demos, n),
            replay_error,
        })
    }
}

/// The relative RMS replay error of `demo` (time-normalised to `t_ref`) by `dmp`, on a copy:
/// see [`FitReport::replay_error`].
fn replay_error(dmp: &DiscreteDmp, demo: &Demo, t_ref: f64) -> Result<f64> {
    use crate::integrate::{Scheme, StepConfig};
    const MAX_STEP: f64 = 5e-3;
    let n = demo.n_dims;
    let ratio = t_ref / demo.duration();
    let mut copy = dmp.clone();
    copy.set_execution(Execution {
        feedback: Default::default(),
        step: StepConfig {
            scheme: Scheme::Rk4,
            substeps: 1,
        },
        ..dmp.exec
    })?;
    let last = demo.len() - 1;
    let start: Vec<f64> = (0..n).map(|k| demo.at(0, k)).collect();
    let goal: Vec<f64> = (0..n).map(|k| demo.at(last, k)).collect();
    let v0: Vec<f64> = (0..n).map(|k| demo.yd[k] / ratio).collect();
    copy.reset(Some(&start), Some(&goal), Some(&v0))?;
    let mut sq = 0.0;
    for i in 1..demo.len() {
        let dt = (demo.t[i] - demo.t[i - 1]) * ratio;
        let m = (dt / MAX_STEP).ceil().max(1.0);
        for _ in 0..m as usize {
            copy.step(dt / m, None)?;
        }
        let x = copy.position();
        sq += (0..n).map(|k| (x[k] - demo.at(i, k)).powi(2)).sum::<f64>();
    }
    let range = (0..n)
        .map(|k| demo_range(demo, k))
        .fold(0.0_f64, f64::max)
        .max(f64::MIN_POSITIVE);
    Ok((sq / demo.len() as f64).sqrt() / range)
}

/// Root-mean-square residual per DoF of `forcing`'s shape function against the targets (`rows x
/// n`, row-major) at the phases of their rows.
pub(crate) fn lwpr_rms(
    forcing: &LwprForcing,
    phases: &[f64],
    targets: &[f64],
    n: usize,
) -> Vec<f64> {
    let rows = phases.len();
    (0..n)
        .map(|k| {
            let se: f64 = (0..rows)
                .map(|r| {
                    let e = targets[r * n + k] - forcing.shape_function(k, phases[r]);
                    e * e
                })
                .sum();
            (se / rows as f64).sqrt()
        })
        .collect()
}

/// One LWPR model per DoF learning the target `F*` over the canonical time `u = -ln(s)/gamma`,
/// in one pass over the samples: demonstration after demonstration (`lengths` rows each, adding
/// one to `learned` after each), every DoF's model taking the sample in turn. The models share
/// nothing, so each sees its samples in the same order as a pass per DoF would.
pub(crate) fn fit_lwpr(
    phases: &[f64],
    targets: &[f64],
    lengths: &[usize],
    n: usize,
    params: LwprParams,
    (formulation, gamma, s_end): (Formulation, f64, f64),
    learned: &AtomicUsize,
) -> Result<LwprForcing> {
    let u_end = -s_end.ln() / gamma;
    let params = LwprParams {
        norm_in: u_end,
        ..params
    };
    let inputs: Vec<f64> = phases.iter().map(|&s| -s.ln() / gamma).collect();
    check::all_finite("demos", &inputs)?;
    let mut models = (0..n)
        .map(|_| Lwpr::new(params, 64))
        .collect::<Result<Vec<Lwpr>>>()?;
    let mut r = 0;
    for &len in lengths {
        for _ in 0..len {
            let u = inputs[r];
            for (k, model) in models.iter_mut().enumerate() {
                let y = check::finite("demos", targets[r * n + k])?;
                if let Some(i) = model.update_created(u, y)? {
                    // Back-fill: the new field also learns the earlier samples it covers, nearest
                    // first, so its line is fitted on both sides of its centre (Lwpr::teach_field).
                    for q in (0..r).rev() {
                        if !model.teach_field(i, inputs[q], targets[q * n + k]) {
                            break;
                        }
                    }
                }
            }
            r += 1;
        }
        learned.fetch_add(1, Ordering::Relaxed);
    }
    Ok(LwprForcing::new(
        models,
        vec![1.0; n],
        vec![0.0; n],
        formulation,
        gamma,
        s_end,
    ))
}

/// A fit whose residual is not finite learned nothing usable: LWPR parameters that overflow its
/// recursive least squares (a forgetting factor near 0), or demonstrations so large that the
/// squared forcing overflows. An error rather than a DMP that diverges at its first step.
///
/// Regression: `fit(regression='lwpr', lwpr={'init_lambda': 1e-300})` returned a report with
/// `forcing_rms = [nan]` and a DMP whose first step was NaN.
pub(crate) fn check_fit(forcing_rms: &[f64]) -> Result<()> {
    match forcing_rms.iter().position(|r| !r.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::invalid(
            "demos",
            "a demonstration (and LWPR parameters) whose fit is finite",
            format!("forcing rms {} in DoF {k}", forcing_rms[k]),
        )),
    }
}

pub(crate) fn check_demos(demos: &[Demo], n: usize, w: usize) -> Result<()> {
    if demos.is_empty() {
        return Err(Error::invalid(
            "demos",
            "at least one demonstration",
            "none",
        ));
    }
    for (j, d) in demos.iter().enumerate() {
        if d.n_dims != n {
            return Err(Error::invalid(
                format!("demos[{j}].y"),
                format!("{n} columns (n_dims)"),
                format!("{} columns", d.n_dims),
            ));
        }
    }
    let rows: usize = demos.iter().map(Demo::len).sum();
    // The regression's design holds rows x W features twice; keep it a bounded allocation.
    if rows.saturating_mul(w) > crate::check::MAX_DENSE_ENTRIES {
        return Err(Error::invalid(
            "demos",
            format!(
                "at most {} samples in all x n_basis",
                crate::check::MAX_DENSE_ENTRIES
            ),
            format!("{rows} samples x {w} kernels"),
        ));
    }
    if rows < w {
        return Err(Error::invalid(
            "demos",
            format!("at least n_basis = {w} samples"),
            format!("{rows} samples"),
        ));
    }
    Ok(())
}

fn demo_range(d: &Demo, k: usize) -> f64 {
    let col = (0..d.len()).map(|i| d.at(i, k));
    let (lo, hi) = col.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    hi - lo
}

pub(crate) fn residual_rms(
    design: &Design,
    targets: &[f64],
    weights: &[f64],
    n: usize,
) -> Vec<f64> {
    let w = design.width;
    let rows = design.scale.len();
    (0..n)
        .map(|k| {
            let wk = &weights[k * w..(k + 1) * w];
            let sq: f64 = (0..rows)
                .map(|r| {
                    let fit: f64 = design.features[r * w..(r + 1) * w]
                        .iter()
                        .zip(wk)
                        .map(|(a, b)| a * b)
                        .sum();
                    let e = targets[r * n + k] - fit;
                    e * e
                })
                .sum();
            (sq / rows as f64).sqrt()
        })
        .collect()
}

/// RMS over normalised time of the across-demo standard deviation, per DoF, sampled at 200 points
/// by linear interpolation.
pub(crate) fn spread(demos: &[Demo], n: usize) -> Vec<f64> {
    if demos.len() < 2 {
        return vec![0.0; n];
    }
    const POINTS: usize = 200;
    let interp = |d: &Demo, u: f64, k: usize| {
        let t = d.t[0] + u * d.duration();
        let i = d.t.partition_point(|&ti| ti <= t).clamp(1, d.len() - 1);
        let (ta, tb) = (d.t[i - 1], d.t[i]);
        let a = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        (1.0 - a) * d.at(i - 1, k) + a * d.at(i, k)
    };
    (0..n)
        .map(|k| {
            let mut acc = 0.0;
            for p in 0..POINTS {
                let u = p as f64 / (POINTS - 1) as f64;
                let vals: Vec<f64> = demos.iter().map(|d| interp(d, u, k)).collect();
                let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                let var = vals.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>()
                    / (vals.len() - 1) as f64;
                acc += var;
            }
            (acc / POINTS as f64).sqrt()
        })
        .collect()
}

impl DiscreteShape {
    /// Start `x0` of the current movement.
    pub fn start(&self) -> &[f64] {
        &self.start
    }
}
