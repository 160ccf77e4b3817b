//! Learning a [`QuaternionDmp`] from demonstrated orientations.
//!
//! A demonstration is times `t` and unit quaternions `q(t)` (or rotation matrices). Its signs are
//! made continuous first ([`make_continuous`]): a recording may hold `q` or `-q` for the same
//! rotation, and a flip would look like a rotation by 2 pi in one sample. The angular velocity
//! comes from finite differences of the log map: at sample `i`, the neighbours in the local
//! coordinates `r_j = 2 log(q_j conj(q_i))` (rad; `q_j = exp(r_j / 2) q_i`, so `r'(t_i) =
//! omega(t_i)`, world frame) are differenced with the three-point formula of
//! [`crate::dmp::learn::gradient`] (second order inside, first order at the ends), and the
//! angular acceleration is the [`crate::dmp::learn::gradient`] of `omega`. The target forcing
//! is the transformation system solved for it (Ude et al. 2014, eq 21):
//!
//! ```text
//! forcing*(t) = tau^2 omega' - alpha (beta 2 log(g conj q) - tau omega)
//! ```
//!
//! and the weights solve the regression of the position DMPs ([`crate::dmp::Regression`]:
//! ridge or LWR) on the same kernels.

use super::dmp::QuaternionDmp;
use super::logexp::{angle_between, error};
use super::matrix::quat_from_matrix;
use super::quaternion::{closest, make_continuous, renormalise, unit, Quat};
use crate::dmp::basis::GaussianBasis;
use crate::dmp::discrete;
use crate::dmp::learn::{self, three_point, Design};
use crate::dmp::{canonical, FitOptions, ForcingModel, Formulation, Regression};
use crate::error::{check, Error, Result};
use std::sync::atomic::AtomicUsize;

/// One orientation demonstration: times (s, strictly increasing), unit quaternions made
/// sign-continuous, and the angular velocity and acceleration found from them.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationDemo {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Orientations (w x y z), continuous in sign.
    pub q: Vec<Quat>,
    /// Angular velocity (rad/s, world frame), `T x 3` row-major.
    pub omega: Vec<f64>,
    /// Angular acceleration (rad/s^2), `T x 3` row-major.
    pub domega: Vec<f64>,
    /// How many samples were flipped to `-q` for continuity.
    pub flips: usize,
}

impl OrientationDemo {
    /// From times and `T x 4` quaternions (w x y z, row-major). Each must be a unit quaternion
    /// within [`super::NORM_TOLERANCE`] (then normalised). `name` prefixes errors (`"demos[1]"`).
    pub fn from_quaternions(name: &str, t: &[f64], q: &[f64]) -> Result<Self> {
        check_times(name, t)?;
        if q.len() != 4 * t.len() {
            return Err(Error::invalid(
                format!("{name}.q"),
                format!("shape ({}, 4)", t.len()),
                format!("{} values", q.len()),
            ));
        }
        let qs = q
            .chunks(4)
            .enumerate()
            .map(|(i, c)| unit(&format!("{name}.q[{i}]"), c))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self::from_unit(t, qs))
    }

    /// From times and `T x 3 x 3` rotation matrices (row-major each, see
    /// [`super::quat_from_matrix`]).
    pub fn from_matrices(name: &str, t: &[f64], m: &[f64]) -> Result<Self> {
        check_times(name, t)?;
        if m.len() != 9 * t.len() {
            return Err(Error::invalid(
                format!("{name}.q"),
                format!("shape ({}, 3, 3)", t.len()),
                format!("{} values", m.len()),
            ));
        }
        let qs = m
            .chunks(9)
            .enumerate()
            .map(|(i, c)| quat_from_matrix(&format!("{name}.q[{i}]"), c))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self::from_unit(t, qs))
    }

    fn from_unit(t: &[f64], mut q: Vec<Quat>) -> Self {
        let flips = make_continuous(&mut q);
        let len = t.len();
        let mut omega = vec![0.0; 3 * len];
        for i in 0..len {
            for k in 0..3 {
                omega[3 * i + k] = if i == 0 {
                    error(&q[1], &q[0])[k] / (t[1] - t[0])
                } else if i == len - 1 {
                    error(&q[i], &q[i - 1])[k] / (t[i] - t[i - 1])
                } else {
                    let (h1, h2) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                    let a = error(&q[i - 1], &q[i])[k];
                    let c = error(&q[i + 1], &q[i])[k];
                    three_point(h1, h2, a, 0.0, c, 1)
                };
            }
        }
        let domega = learn::gradient(t, &omega, 3);
        OrientationDemo {
            t: t.to_vec(),
            q,
            omega,
            domega,
            flips,
        }
    }

    /// Number of samples T.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false (a demonstration has at least 3 samples).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    fn last(&self) -> Quat {
        self.q[self.q.len() - 1]
    }
}

fn check_times(name: &str, t: &[f64]) -> Result<()> {
    if t.len() < 3 {
        return Err(Error::invalid(
            format!("{name}.t"),
            "at least 3 samples",
            format!("{} samples", t.len()),
        ));
    }
    check::all_finite(&format!("{name}.t"), t)?;
    if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::invalid(
            format!("{name}.t"),
            "strictly increasing times",
            format!("t[{}] = {} after t[{}] = {}", i + 1, t[i + 1], i, t[i]),
        ));
    }
    Ok(())
}

/// What an orientation fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationFitReport {
    /// Samples used (all demonstrations).
    pub n_samples: usize,
    /// RMS of the target minus the fitted forcing, per rotation component (rad).
    pub forcing_rms: Vec<f64>,
    /// Per demonstration, the RMS over its samples of the rotation angle (rad) between it and an
    /// open-loop replay from its own start (and initial angular velocity) to its own goal, on a
    /// copy with steps of at most 0.1 ms (the first-order step's own error is then below 1e-4
    /// rad for a turn of 1.6 rad in 1.5 s, so the number measures the fit).
    pub replay_error: Vec<f64>,
    /// Per demonstration, the samples flipped to `-q` for sign continuity.
    pub flips: Vec<usize>,
}

/// The mean of unit quaternions near each other: the normalised sum after flipping each to the
/// first's hemisphere (the chordal mean).
pub(crate) fn mean_quat(qs: &[Quat]) -> Quat {
    let mut acc = [0.0; 4];
    for q in qs {
        let q = closest(q, &qs[0]);
        (0..4).for_each(|k| acc[k] += q[k]);
    }
    renormalise(&acc)
}

impl QuaternionDmp {
    /// Learns the forcing term from one or several demonstrations of the same movement, as
    /// [`crate::dmp::DiscreteDmp::fit`] does for positions: every demonstration is
    /// time-normalised to the first one's duration (tau becomes it with
    /// `opts.tau_from_demo`), its own first and last orientations are its `q0` and `g`, and the
    /// DMP's start and goal become their (chordal) means; the state is reset there with the
    /// mean initial angular velocity. Ridge or LWR learn the RBF weights; with
    /// [`Regression::Lwpr`] one LWPR model per rotation component replaces them, learned in one
    /// pass over the samples in time order, demo after demo, as for the position DMPs
    /// ([`crate::dmp::DiscreteDmp::fit`]; the weights are then zero and unused). A fit that
    /// fails leaves the DMP as it was.
    pub fn fit(
        &mut self,
        demos: &[OrientationDemo],
        opts: &FitOptions,
    ) -> Result<OrientationFitReport> {
        let mut trial = self.clone();
        let report = trial.fit_in_place(demos, opts)?;
        *self = trial;
        Ok(report)
    }

    fn fit_in_place(
        &mut self,
        demos: &[OrientationDemo],
        opts: &FitOptions,
    ) -> Result<OrientationFitReport> {
        let w = self.n_basis();
        let rows = check_sizes(demos, w)?;
        let demos = same_hemisphere(demos);
        let t_ref = demos[0].duration();
        if opts.tau_from_demo {
            self.tr.tau = t_ref;
        }
        let (tau, gamma) = (self.tr.tau, self.shape.gamma);
        let s_min = canonical::discrete_phase_at(t_ref, gamma, tau);
        if !(s_min > 0.0 && s_min < 1.0) {
            return Err(Error::invalid(
                "tau",
                "a time constant for which the phase stays above 0 over the demonstration",
                format!("phase {s_min:e} at the end of a {t_ref} s demonstration with tau = {tau}"),
            ));
        }
        self.shape.basis = GaussianBasis::new(w, s_min, self.shape.basis.overlap())?;
        let mut design = Design {
            features: vec![0.0; rows * w],
            kernels: vec![0.0; rows * w],
            scale: vec![0.0; rows],
            width: w,
        };
        let mut targets = vec![0.0; rows * 3];
        let (alpha, beta) = (self.tr.alpha, self.tr.beta);
        let mut row = 0;
        for (j, d) in demos.iter().enumerate() {
            let ratio = t_ref / d.duration();
            let (q0, g) = (d.q[0], d.last());
            let amp = error(&g, &q0);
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
                let eg = error(&g, &d.q[i]);
                for k in 0..3 {
                    let om = d.omega[3 * i + k] / ratio;
                    let dom = d.domega[3 * i + k] / (ratio * ratio);
                    let f = tau * tau * dom - alpha * (beta * eg[k] - tau * om);
                    targets[row * 3 + k] = match self.shape.formulation {
                        Formulation::Paper => f,
                        Formulation::Pastor2009 => f + alpha * beta * amp[k] * s,
                        Formulation::Ijspeert2013 => {
                            if amp[k].abs() <= 1e-9 {
                                return Err(Error::invalid(
                                    format!("demos[{j}]"),
                                    format!("a rotation from start to goal with a component about axis {k} for formulation 'ijspeert2013' (it scales the forcing by 2 log(g conj q0)); use 'paper' or 'pastor2009'"),
                                    format!("2 log(g conj q0)[{k}] = {:e}", amp[k]),
                                ));
                            }
                            f / amp[k]
                        }
                    };
                }
                row += 1;
            }
        }
        let forcing_rms = match opts.regression {
            Regression::Lwpr(p) => {
                let lengths: Vec<usize> = demos.iter().map(OrientationDemo::len).collect();
                let forcing = discrete::fit_lwpr(
                    &design.scale,
                    &targets,
                    &lengths,
                    3,
                    p,
                    (self.shape.formulation, gamma, s_min),
                    &AtomicUsize::new(0),
                )?;
                let rms = discrete::lwpr_rms(&forcing, &design.scale, &targets, 3);
                self.shape.weights.iter_mut().for_each(|w| *w = 0.0);
                self.shape.model = ForcingModel::Lwpr(forcing);
                rms
            }
            regression => {
                let weights = learn::solve(&design, &targets, 3, regression)?;
                let rms = crate::dmp::residual_rms(&design, &targets, &weights, 3);
                self.shape.weights = weights;
                self.shape.model = ForcingModel::Rbf;
                rms
            }
        };
        crate::dmp::check_fit(&forcing_rms)?;
        let starts: Vec<Quat> = demos.iter().map(|d| d.q[0]).collect();
        let goals: Vec<Quat> = demos.iter().map(OrientationDemo::last).collect();
        let mut v0 = [0.0; 3];
        for d in &demos {
            (0..3).for_each(|k| v0[k] += d.omega[k] * d.duration() / t_ref / demos.len() as f64);
        }
        let (start, goal) = (mean_quat(&starts), mean_quat(&goals));
        self.set_start_goal_exact(start, goal);
        self.reset(None, None, Some(&v0))?;
        let replay_error = demos
            .iter()
            .map(|d| replay_error(self, d, t_ref))
            .collect::<Result<Vec<f64>>>()?;
        Ok(OrientationFitReport {
            n_samples: rows,
            forcing_rms,
            replay_error,
            flips: demos.iter().map(|d| d.flips).collect(),
        })
    }
}

impl<S: crate::dmp::Shape> super::dmp::OrientationDmp<S> {
    /// Start and goal exactly as given (no hemisphere choice): a fit's own.
    pub(crate) fn set_start_goal_exact(&mut self, start: Quat, goal: Quat) {
        self.start = start;
        self.goal = goal;
    }
}

/// The demonstrations flipped, each as a whole, so that it starts in the first one's
/// hemisphere (their means are taken there).
pub(crate) fn same_hemisphere(demos: &[OrientationDemo]) -> Vec<OrientationDemo> {
    let first = demos[0].q[0];
    demos
        .iter()
        .map(|d| {
            let mut d = d.clone();
            if closest(&d.q[0], &first) != d.q[0] {
                d.q.iter_mut().for_each(|q| *q = q.map(|v| -v));
            }
            d
        })
        .collect()
}

/// At least one demonstration, at least `w` samples in all, a design within the size bound;
/// returns the number of samples.
pub(crate) fn check_sizes(demos: &[OrientationDemo], w: usize) -> Result<usize> {
    if demos.is_empty() {
        return Err(Error::invalid(
            "demos",
            "at least one demonstration",
            "none",
        ));
    }
    let rows: usize = demos.iter().map(OrientationDemo::len).sum();
    if rows < w {
        return Err(Error::invalid(
            "demos",
            format!("at least n_basis = {w} samples"),
            format!("{rows} samples"),
        ));
    }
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
    Ok(rows)
}

/// RMS rotation angle (rad) of an open-loop replay of `demo` by a copy of `dmp`.
fn replay_error(dmp: &QuaternionDmp, demo: &OrientationDemo, t_ref: f64) -> Result<f64> {
    const MAX_STEP: f64 = 1e-4;
    let ratio = t_ref / demo.duration();
    let mut copy = dmp.clone();
    copy.feedback = Default::default();
    copy.substeps = 1;
    copy.set_start_goal_exact(demo.q[0], demo.last());
    let v0 = [
        demo.omega[0] / ratio,
        demo.omega[1] / ratio,
        demo.omega[2] / ratio,
    ];
    copy.reset(None, None, Some(&v0))?;
    let mut sq = 0.0;
    for i in 1..demo.len() {
        let dt = (demo.t[i] - demo.t[i - 1]) * ratio;
        let m = (dt / MAX_STEP).ceil().max(1.0);
        for _ in 0..m as usize {
            copy.step(dt / m, None)?;
        }
        sq += angle_between(copy.orientation(), &demo.q[i]).powi(2);
    }
    Ok((sq / demo.len() as f64).sqrt())
}
