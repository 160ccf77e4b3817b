//! Eqs (15)-(17) for one agent: the one function that computes an agent's derivative and the
//! one that computes its outputs, for a [`crate::team::Team`] (which loops them over its agents)
//! and a [`crate::agent::LocalAgent`] (which calls them for itself).
//!
//! Given the agent's cooperation term `c` (m, eq 10, however it was obtained), its state and
//! optionally its measured position `x~`, the law is
//!
//! ```text
//! v_k = scale kappa_k c_k      [+ alpha_err (x~_k - x_k)]  [+ b_k]   (eqs 16, 13)
//! q_k = scale eta_k c_k^2      [+ gamma_err (x~_k - x_k)^2]    (eqs 17, 14)
//! tau z_k' = alpha (beta (g_k - x_k) - z_k) + f_k(phase_k)     (eq 15)
//! tau x_k' = z_k + v_k                                         (eq 16)
//! phase_k' = rate(phase_k) / (1 + q_k)  [+ scale rho c . z]    (eq 17, phase synchronisation)
//! ```
//!
//! with `q` combined over the DoFs when they share one phase, plus a pose team's orientation
//! slowing `w` when there is one ([`crate::pose_team`]; absent otherwise). `b` is the team's force coupling and
//! learned feedforward ([`crate::team::Team::set_force_coupling`]), constant over a step and
//! absent unless switched on (then no bit changes). The last three lines are the DMP's
//! own ([`crate::dmp::dmp_derivative`], shared with a lone DMP); this file adds what cooperation
//! puts into them. `scale` is the team's cooperation switch in [0, 1]; a local agent passes 1.0,
//! which leaves every product exact, so a team and its agents compute the same bits.

use crate::dmp::{combine_slowing, dmp_derivative, Execution, PhaseMode, Shape, Transformation};

/// One agent's DMP and weights: everything of eqs (15)-(17) that is the agent's own. Slices have
/// the agent's `n` DoFs.
pub(crate) struct AgentLaw<'a, S: Shape> {
    /// Forcing term and canonical system.
    pub shape: &'a S,
    /// `alpha`, `beta`, `tau` of the transformation system.
    pub tr: &'a Transformation,
    /// Goal `g` (m).
    pub goal: &'a [f64],
    /// `kappa_k` (eq 16), dimensionless.
    pub kappa: &'a [f64],
    /// `eta_k` (eq 17), 1/m^2.
    pub eta: &'a [f64],
    /// The extra offset `b_k` of `v` (m), if any: force coupling and learned feedforward.
    pub bias: Option<&'a [f64]>,
    /// Phase slowing added to every DoF's `q` after the DoFs are combined (dimensionless, >= 0):
    /// a pose team's orientation error ([`crate::pose_team`]); 0 leaves `q` untouched.
    pub load: f64,
}

/// What every agent of a team shares at one instant.
#[derive(Clone, Copy)]
pub(crate) struct Common<'a> {
    /// Phase mode and tracking feedback gains (eqs 13-14).
    pub exec: &'a Execution,
    /// Cooperation switch in [0, 1] (1 for a local agent).
    pub scale: f64,
    /// Phase synchronisation gain `rho` (rad/(m^2 s)) before the switch; 0 for the paper.
    pub sync: f64,
}

/// The extra velocity `v` and the phase slowing `q` of the module docs.
#[inline]
fn inputs<S: Shape>(
    law: &AgentLaw<'_, S>,
    common: &Common<'_>,
    c: &[f64],
    x: &[f64],
    measured: Option<&[f64]>,
    extra: &mut [f64],
    slow: &mut [f64],
) {
    let fb = common.exec.feedback;
    let scale = common.scale;
    for k in 0..x.len() {
        let ck = c[k];
        let mut v = scale * law.kappa[k] * ck;
        let mut q = scale * law.eta[k] * ck * ck;
        if let Some(meas) = measured {
            let e = meas[k] - x[k];
            v += fb.alpha_err * e;
            q += fb.gamma_err * e * e;
        }
        if let Some(b) = law.bias {
            v += b[k];
        }
        extra[k] = v;
        slow[k] = q;
    }
    combine_slowing(common.exec.phase_mode, slow);
    if law.load != 0.0 {
        slow.iter_mut().for_each(|q| *q += law.load);
    }
}

/// Writes one agent's derivative `[dx | dz | dphase]` at its state `[x | z | phase]` for the
/// cooperation term `c` (m) and, in the measured mode, its measured position: eqs (15)-(17) with
/// the feedback of eqs (13)-(14) and the phase synchronisation (module docs). `forcing`, when
/// given, is the forcing at exactly these phases ([`crate::dmp::ForcingCache`]); `extra` and
/// `slow` receive `v` and `q`, which the position derivative reuses. All slices have the agent's
/// `n` DoFs.
#[inline]
pub(crate) fn agent_derivative<S: Shape>(
    law: &AgentLaw<'_, S>,
    common: &Common<'_>,
    c: &[f64],
    measured: Option<&[f64]>,
    [x, z, phase]: [&[f64]; 3],
    forcing: Option<&[f64]>,
    extra: &mut [f64],
    slow: &mut [f64],
    [dx, dz, dphase]: [&mut [f64]; 3],
) {
    inputs(law, common, c, x, measured, extra, slow);
    dmp_derivative(
        law.shape, law.tr, law.goal, x, z, phase, extra, slow, forcing, dx, dz, dphase,
    );
    if S::PERIODIC && common.sync > 0.0 {
        let rho = common.scale * common.sync;
        phase_sync(common.exec.phase_mode, rho, c, z, dphase);
    }
}

/// The position part of [`agent_derivative`], `x_k' = (z_k + v_k) / tau` (eq 16), with the `v`
/// it left in `extra` (which depends on `x` and the measurement alone, so it still holds after
/// the semi-implicit Euler update of `z`).
#[inline]
pub(crate) fn agent_velocity(tr: &Transformation, z: &[f64], extra: &[f64], dx: &mut [f64]) {
    for k in 0..dx.len() {
        dx[k] = (z[k] + extra[k]) / tr.tau;
    }
}

/// Writes one agent's outputs at its state `[x | z | phase]` for the cooperation term `c`: the
/// forcing (for the [`crate::dmp::ForcingCache`]), the commanded velocity `(z_k + v_k) / tau`
/// (m/s, eq 16) and the transformation system's acceleration `z_k' / tau` (m/s^2, eq 15); `v` and
/// `q` are recomputed into `extra` and `slow` on the way. Divisions by `tau` and `tau^2`, where a
/// lone [`crate::dmp::Dmp`] multiplies by `1 / tau`: the two differ in the last bit and each keeps
/// its own. All slices have the agent's `n` DoFs.
#[inline]
pub(crate) fn agent_outputs<S: Shape>(
    law: &AgentLaw<'_, S>,
    common: &Common<'_>,
    c: &[f64],
    measured: Option<&[f64]>,
    [x, z, phase]: [&[f64]; 3],
    extra: &mut [f64],
    slow: &mut [f64],
    forcing: &mut [f64],
    vel: &mut [f64],
    acc: &mut [f64],
) {
    inputs(law, common, c, x, measured, extra, slow);
    outputs_with_extra(
        law.shape,
        law.tr,
        law.goal,
        [x, z, phase],
        extra,
        forcing,
        vel,
        acc,
    );
}

/// The outputs of [`agent_outputs`] for an extra velocity `v` already known (kept in `extra`,
/// e.g. restored from a saved state, where the measurement it came from is gone).
#[inline]
pub(crate) fn outputs_with_extra<S: Shape>(
    shape: &S,
    tr: &Transformation,
    goal: &[f64],
    [x, z, phase]: [&[f64]; 3],
    extra: &[f64],
    forcing: &mut [f64],
    vel: &mut [f64],
    acc: &mut [f64],
) {
    shape.forcing_all(phase, goal, tr, forcing);
    for k in 0..x.len() {
        let f = forcing[k];
        vel[k] = (z[k] + extra[k]) / tr.tau;
        acc[k] = (tr.alpha * (tr.beta * (goal[k] - x[k]) - z[k]) + f) / (tr.tau * tr.tau);
    }
}

/// Adds coopdmp's phase synchronisation (an extension, see the [`crate::cooperative`] docs) to one
/// agent's phase rates: `phi_k' += rho c_k z_k` per DoF, or `rho c . z` on every DoF when the
/// phase is shared; the gradient of the formation potential along the agent's own phase
/// (`dx/dphi = z`).
#[inline]
pub(crate) fn phase_sync(mode: PhaseMode, rho: f64, c: &[f64], z: &[f64], dphase: &mut [f64]) {
    match mode {
        PhaseMode::PerDof => {
            for k in 0..dphase.len() {
                dphase[k] += rho * c[k] * z[k];
            }
        }
        PhaseMode::Shared => {
            let push: f64 = (0..dphase.len()).map(|k| c[k] * z[k]).sum();
            dphase.iter_mut().for_each(|d| *d += rho * push);
        }
    }
}
