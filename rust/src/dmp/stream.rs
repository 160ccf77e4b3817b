//! Learning a discrete DMP while its demonstration is recorded: [`DemoStream`].
//!
//! A recording at 1 kHz hands over one sample `(t, y)` at a time (with velocities and
//! accelerations when the sensor gives them, else by online finite differences). Each sample is
//! learned at once by the LWPR models of the forcing term, with no allocation once the receptive
//! fields exist, so learning keeps up with the recording. Two things are unknown until the
//! recording ends, and enter only then ([`DemoStream::finish`]):
//!
//! - the goal `g` (the last sample): the models learn the goal-free part of the target forcing
//!   (`q` of [`super::LwprForcing`]) and the goal enters as a closed-form offset;
//! - the duration: the phase of a sample is `s = exp(-gamma (t - t0) / tau)` with the DMP's tau,
//!   or with `tau = duration` when [`StreamOptions::duration`] announces it (the batch fit's
//!   `tau_from_demo`).
//!
//! Online finite differences are the batch fit's, [`super::learn::gradient`] applied twice
//! (three-point formulas inside, first-order differences at both ends), so a streamed recording
//! learns the same targets as a batch fit of it; a sample is learned two samples late. They
//! amplify noise by `1/dt^2` (docs/learning.md): give filtered `yd`, `ydd` for noisy sensors.

use super::basis::GaussianBasis;
use super::canonical;
use super::discrete::{DiscreteDmp, FitReport};
use super::forcing::{ForcingModel, LwprForcing};
use super::lwpr::{Lwpr, LwprParams};
use super::params::Formulation;
use crate::error::{check, Error, Result};

/// Options of [`DiscreteDmp::begin_stream`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StreamOptions {
    /// The LWPR parameters of every DoF's model.
    pub lwpr: LwprParams,
    /// The recording's expected duration (s): tau is set to it, as a batch fit with
    /// `tau_from_demo` would. `None` keeps the DMP's tau.
    pub duration: Option<f64>,
}

/// A demonstration being learned sample by sample; see the module docs.
#[derive(Debug, Clone)]
pub struct DemoStream {
    n: usize,
    alpha: f64,
    beta: f64,
    tau: f64,
    gamma: f64,
    formulation: Formulation,
    models: Vec<Lwpr>,
    /// Derivatives given with every sample (`Some(true)`), never (`Some(false)`), not yet known.
    given: Option<bool>,
    /// The last three samples (finite-difference mode): times and rows, oldest first.
    t: [f64; 3],
    y: Vec<f64>,
    count: usize,
    t0: f64,
    x0: Vec<f64>,
    v0: Vec<f64>,
    /// The last three velocities (finite-difference mode), their times, how many were computed.
    vel: Vec<f64>,
    vt: [f64; 3],
    n_vel: usize,
    /// Scratch rows for the derivatives of one sample.
    yd: Vec<f64>,
    ydd: Vec<f64>,
    /// Sum of squared errors of the model's prediction before each update.
    sq_err: Vec<f64>,
    learned: usize,
    last_s: f64,
    /// The last [`BACKFILL`] learned inputs `u` and targets `q` (row-major, n per sample), a
    /// ring: a field created by a sample also learns the earlier samples it covers from here.
    hist_u: Vec<f64>,
    hist_q: Vec<f64>,
}

/// Samples a new field can be back-filled with (see `Lwpr::teach_field`): at the kernel-budget
/// defaults ([`LwprParams::for_kernels`]) a field's support reaches `sqrt(50 / D)` of the
/// movement back, 7 % at 50 kernels: 140 samples of a 2 s recording at 1 kHz. Preallocated.
pub const BACKFILL: usize = 512;

impl DiscreteDmp {
    /// Starts learning this DMP's forcing term by LWPR from a demonstration recorded now. The DMP
    /// itself is untouched until [`DemoStream::finish`].
    pub fn begin_stream(&self, opts: &StreamOptions) -> Result<DemoStream> {
        opts.lwpr.validate()?;
        let tau = match opts.duration {
            Some(d) => check::positive("duration", d)?,
            None => self.tr.tau,
        };
        let n = self.n_dims();
        let params = LwprParams {
            norm_in: 1.0,
            ..opts.lwpr
        };
        let models = (0..n)
            .map(|_| Lwpr::new(params, 64))
            .collect::<Result<Vec<_>>>()?;
        Ok(DemoStream {
            n,
            alpha: self.tr.alpha,
            beta: self.tr.beta,
            tau,
            gamma: self.shape.gamma,
            formulation: self.shape.formulation,
            models,
            given: None,
            t: [0.0; 3],
            y: vec![0.0; 3 * n],
            count: 0,
            t0: 0.0,
            x0: vec![0.0; n],
            v0: vec![0.0; n],
            vel: vec![0.0; 3 * n],
            vt: [0.0; 3],
            n_vel: 0,
            yd: vec![0.0; n],
            ydd: vec![0.0; n],
            sq_err: vec![0.0; n],
            learned: 0,
            last_s: 1.0,
            hist_u: vec![0.0; BACKFILL],
            hist_q: vec![0.0; BACKFILL * n],
        })
    }
}

/// Which difference of the kept velocities gives a learned sample's acceleration.
#[derive(Clone, Copy)]
enum Acc {
    /// First sample: `(v1 - v0) / (t1 - t0)`.
    Forward,
    /// Inside: the three-point formula over the three kept velocities (the middle one's sample).
    Middle,
    /// Last sample: `(vL - v(L-1)) / (tL - t(L-1))`.
    Backward,
}

impl DemoStream {
    /// Number of DoFs.
    pub fn n_dims(&self) -> usize {
        self.n
    }

    /// Samples received so far.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The LWPR model of DoF `k` as learned so far (of the goal-free target, see
    /// [`LwprForcing`]).
    pub fn model(&self, k: usize) -> &Lwpr {
        &self.models[k]
    }

    /// Receives one sample: time `t` (s, increasing), position `y` (n), and optionally velocity
    /// and acceleration (both or neither, the same choice for every sample). A refused sample
    /// changes nothing.
    pub fn sample(
        &mut self,
        t: f64,
        y: &[f64],
        yd: Option<&[f64]>,
        ydd: Option<&[f64]>,
    ) -> Result<()> {
        let n = self.n;
        check::finite("t", t)?;
        check::vector("y", y, n)?;
        let given = match (yd, ydd) {
            (Some(v), Some(a)) => {
                check::vector("yd", v, n)?;
                check::vector("ydd", a, n)?;
                true
            }
            (None, None) => false,
            _ => {
                return Err(Error::invalid(
                    "yd",
                    "velocities and accelerations together, or neither",
                    "only one of them",
                ))
            }
        };
        if self.given.is_some_and(|g| g != given) {
            return Err(Error::invalid(
                "yd",
                if given {
                    "no derivatives, like the earlier samples of this stream"
                } else {
                    "velocities and accelerations, like the earlier samples of this stream"
                },
                if given { "derivatives" } else { "none" },
            ));
        }
        let last_t = if self.count == 0 {
            f64::NEG_INFINITY
        } else {
            self.t[(self.count - 1).min(2)]
        };
        if t <= last_t {
            return Err(Error::invalid(
                "t",
                format!("a time after the previous sample's {last_t}"),
                t,
            ));
        }
        if self.count == 0 {
            self.t0 = t;
            self.x0.copy_from_slice(y);
        }
        let s = canonical::discrete_phase_at(t - self.t0, self.gamma, self.tau);
        if s <= 0.0 {
            return Err(Error::invalid(
                "t",
                "a time at which the phase is still above 0 (a recording shorter than about 700 tau / gamma)",
                t,
            ));
        }
        self.given = Some(given);
        if let (Some(v), Some(a)) = (yd, ydd) {
            if self.count == 0 {
                self.v0.copy_from_slice(v);
            }
            self.learn(s, y, v, a)?;
            self.t[(self.count).min(2)] = t;
            self.shift_in(y);
            self.count += 1;
            return Ok(());
        }
        // Finite differences, the batch's `learn::gradient` applied twice, online: the last three
        // positions give the velocity of the middle one (first sample: first-order difference),
        // the last three velocities the acceleration of their middle one, so sample j - 2 is
        // learned when sample j arrives (sample 0 at sample 2, by the first-order difference).
        let slot = self.count.min(2);
        if self.count >= 3 {
            self.t.rotate_left(1);
            self.y.copy_within(n.., 0);
        }
        self.t[slot] = t;
        self.y[slot * n..(slot + 1) * n].copy_from_slice(y);
        self.count += 1;
        let times = self.t;
        let mut v = std::mem::take(&mut self.yd);
        if self.count == 2 {
            for k in 0..n {
                v[k] = (self.y[n + k] - self.y[k]) / (times[1] - times[0]);
            }
            self.v0.copy_from_slice(&v);
            self.push_velocity(times[0], &v);
        } else if self.count >= 3 {
            let (h1, h2) = (times[1] - times[0], times[2] - times[1]);
            for k in 0..n {
                let (a, b, c) = (self.y[k], self.y[n + k], self.y[2 * n + k]);
                v[k] = super::learn::three_point(h1, h2, a, b, c, 1);
            }
            self.push_velocity(times[1], &v);
        }
        self.yd = v;
        match self.count {
            0..=2 => Ok(()),
            3 => self.learn_kept(0, 0, Acc::Forward),
            _ => self.learn_kept(0, 1, Acc::Middle),
        }
    }

    /// Appends a velocity row (and its time) to the ring of the last three.
    fn push_velocity(&mut self, t: f64, v: &[f64]) {
        let n = self.n;
        let slot = self.n_vel.min(2);
        if self.n_vel >= 3 {
            self.vt.rotate_left(1);
            self.vel.copy_within(n.., 0);
        }
        self.vt[slot] = t;
        self.vel[slot * n..(slot + 1) * n].copy_from_slice(v);
        self.n_vel += 1;
    }

    /// Learns the kept position `pos` (0-2, oldest first) with the kept velocity `vs` and an
    /// acceleration from the kept velocities: first-order forward or backward differences at the
    /// ends of the recording, the three-point formula over the three kept ones inside.
    fn learn_kept(&mut self, pos: usize, vs: usize, acc: Acc) -> Result<()> {
        let n = self.n;
        let vt = self.vt;
        let mut a = std::mem::take(&mut self.ydd);
        let vel = std::mem::take(&mut self.vel);
        let y = std::mem::take(&mut self.y);
        let v = |slot: usize, k: usize| vel[slot * n + k];
        for (k, ak) in a.iter_mut().enumerate() {
            *ak = match acc {
                Acc::Forward => (v(vs + 1, k) - v(vs, k)) / (vt[vs + 1] - vt[vs]),
                Acc::Backward => (v(vs, k) - v(vs - 1, k)) / (vt[vs] - vt[vs - 1]),
                Acc::Middle => super::learn::three_point(
                    vt[1] - vt[0],
                    vt[2] - vt[1],
                    v(0, k),
                    v(1, k),
                    v(2, k),
                    1,
                ),
            };
        }
        let s = canonical::discrete_phase_at(vt[vs] - self.t0, self.gamma, self.tau);
        let result = self.learn(
            s,
            &y[pos * n..(pos + 1) * n],
            &vel[vs * n..(vs + 1) * n],
            &a,
        );
        self.ydd = a;
        self.vel = vel;
        self.y = y;
        result
    }

    /// In derivative mode only the last row is kept (for the goal).
    fn shift_in(&mut self, y: &[f64]) {
        let n = self.n;
        self.y[..n].copy_from_slice(y);
    }

    fn learn(&mut self, s: f64, y: &[f64], yd: &[f64], ydd: &[f64]) -> Result<()> {
        let u = -s.ln() / self.gamma;
        let (a, b, tau) = (self.alpha, self.beta, self.tau);
        let n = self.n;
        let slot = self.learned % BACKFILL;
        let kept = self.learned.min(BACKFILL);
        for k in 0..n {
            let q = tau * tau * ydd[k] + a * tau * yd[k] + a * b * (y[k] - self.x0[k]);
            let e = q - self.models[k].predict_mean(u);
            self.sq_err[k] += e * e;
            check::finite("y", q)?;
            check::finite("t", u)?;
            if let Some(i) = self.models[k].update_created(u, q)? {
                for back in 1..=kept {
                    let j = (slot + BACKFILL - back) % BACKFILL;
                    if !self.models[k].teach_field(i, self.hist_u[j], self.hist_q[j * n + k]) {
                        break;
                    }
                }
            }
            self.hist_q[slot * n + k] = q;
        }
        self.hist_u[slot] = u;
        self.learned += 1;
        self.last_s = self.last_s.min(s);
        Ok(())
    }

    /// Ends the recording and gives `dmp` the learned forcing term: start the first sample, goal
    /// the last, tau as at [`DiscreteDmp::begin_stream`], reset there with the first sample's
    /// velocity. `forcing_rms` of the report is the RMS of each sample's forcing error *before* it
    /// was learned (an honest online error, larger than a batch residual); `spread` is 0.
    /// Nothing of `dmp` changes on error.
    pub fn finish(mut self, dmp: &mut DiscreteDmp) -> Result<FitReport> {
        let n = self.n;
        if dmp.n_dims() != n {
            return Err(Error::invalid(
                "dmp",
                format!("a DMP with n_dims = {n} (the stream's)"),
                format!("n_dims = {}", dmp.n_dims()),
            ));
        }
        if self.count < 3 {
            return Err(Error::invalid(
                "stream",
                "at least 3 samples",
                format!("{} samples", self.count),
            ));
        }
        let goal: Vec<f64> = if self.given == Some(true) {
            self.y[..n].to_vec()
        } else {
            // The last two samples are learned now: the last velocity by the backward
            // difference, then the middle of the last three velocities and the last one.
            let mut v = std::mem::take(&mut self.yd);
            for k in 0..n {
                v[k] = (self.y[2 * n + k] - self.y[n + k]) / (self.t[2] - self.t[1]);
            }
            self.push_velocity(self.t[2], &v);
            self.yd = v;
            self.learn_kept(1, 1, Acc::Middle)?;
            self.learn_kept(2, 2, Acc::Backward)?;
            self.y[2 * n..].to_vec()
        };
        let s_end = self.last_s;
        let ab = self.alpha * self.beta;
        let mut gain = vec![1.0; n];
        let mut offset = vec![0.0; n];
        for k in 0..n {
            let amp = goal[k] - self.x0[k];
            match self.formulation {
                Formulation::Paper | Formulation::Pastor2009 => offset[k] = ab * amp,
                Formulation::Ijspeert2013 => {
                    if amp.abs() <= 1e-9 * self.x0[k].abs().max(goal[k].abs()).max(1.0) {
                        return Err(Error::invalid(
                            "stream",
                            format!("goal != start in DoF {k} for formulation 'ijspeert2013' (it scales the forcing by g - x0); use 'paper' or 'pastor2009'"),
                            format!("g - x0 = {amp:e}"),
                        ));
                    }
                    gain[k] = 1.0 / amp;
                    offset[k] = ab;
                }
            }
        }
        let basis = GaussianBasis::new(dmp.n_basis(), s_end, dmp.shape.basis.overlap())?;
        let forcing_rms: Vec<f64> = (0..n)
            .map(|k| (self.sq_err[k] / self.learned as f64).sqrt() * gain[k].abs())
            .collect();
        super::discrete::check_fit(&forcing_rms)?;
        let forcing = LwprForcing::new(
            std::mem::take(&mut self.models),
            gain,
            offset,
            self.formulation,
            self.gamma,
            s_end,
        );
        // On a copy, so that a reset refused at the end (a start beyond MAX_STATE) leaves the DMP
        // as it was.
        let mut trial = dmp.clone();
        trial.tr.alpha = self.alpha;
        trial.tr.beta = self.beta;
        trial.tr.tau = self.tau;
        trial.shape.gamma = self.gamma;
        trial.shape.formulation = self.formulation;
        trial.shape.basis = basis;
        trial.shape.weights.iter_mut().for_each(|w| *w = 0.0);
        trial.shape.model = ForcingModel::Lwpr(forcing);
        let (x0, v0) = (self.x0.clone(), self.v0.clone());
        trial.reset(Some(&x0), Some(&goal), Some(&v0))?;
        *dmp = trial;
        Ok(FitReport {
            n_samples: self.learned,
            forcing_rms,
            spread: vec![0.0; n],
            replay_error: Vec::new(),
        })
    }
}
