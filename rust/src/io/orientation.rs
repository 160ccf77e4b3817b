//! Saved quaternion and pose DMPs (kinds `quaternion_dmp` and `pose_dmp`, since version 2), with
//! their live state, so a loaded DMP steps on with the same bits.

use super::dmp::{
    clock_from, clock_to, discrete_from, discrete_to, forcing_from, lwpr_forcing_to, rows_from,
    rows_to, transformation_from, transformation_to,
};
use super::reader::{relabel, Node};
use crate::dmp::basis::GaussianBasis;
use crate::dmp::Shape;
use crate::dmp::{Feedback, ForcingModel, Formulation, PhaseMode};
use crate::error::Result;
use crate::integrate::Scheme;
use crate::orientation::{
    OrientationDmp, PeriodicQuaternionDmp, PeriodicQuaternionParams, PoseDmp, QuaternionDmp,
    QuaternionParams, NORM_TOLERANCE,
};
use serde_json::{json, Value};

pub(crate) const QUATERNION_KEYS: [&str; 10] = [
    "transformation",
    "gamma",
    "formulation",
    "feedback",
    "substeps",
    "basis",
    "weights",
    "start",
    "goal",
    "state",
];

fn state_to<S: Shape>(d: &OrientationDmp<S>) -> Value {
    json!({
        "q": d.orientation(), "eta": d.eta(), "phase": d.phase(), "extra": d.extra,
        "time": d.time(), "clock": clock_to(d.clock), "steps": d.steps,
    })
}

/// Reads the live state into `d`; a discrete phase must lie in (0, 1], a periodic one within
/// `MAX_STATE`.
fn state_from<S: Shape>(st: &Node, d: &mut OrientationDmp<S>, periodic: bool) -> Result<()> {
    let sm = st.object(&["q", "eta", "phase", "extra", "time", "clock", "steps"])?;
    d.q = quat_from(&st.get(sm, "q"))?;
    d.eta = vec3(&st.get(sm, "eta"))?;
    let ph = st.get(sm, "phase");
    d.s = ph.bounded()?;
    let valid = periodic || (d.s > 0.0 && d.s <= 1.0);
    if !valid {
        return Err(ph.fail("a discrete phase in (0, 1]"));
    }
    let ex = st.get(sm, "extra").each(3, |x| x.f64())?;
    d.extra = [ex[0], ex[1], ex[2]];
    let time = st.get(sm, "time").non_negative()?;
    d.clock = clock_from(&st.get(sm, "clock"), time)?;
    d.steps = st.get(sm, "steps").usize()?;
    Ok(())
}

fn feedback_from(fbn: &Node) -> Result<Feedback> {
    let fm = fbn.object(&["alpha_err", "gamma_err"])?;
    let feedback = Feedback {
        alpha_err: fbn.get(fm, "alpha_err").f64()?,
        gamma_err: fbn.get(fm, "gamma_err").f64()?,
    };
    feedback.validate().map_err(|e| relabel(&fbn.path, e))?;
    Ok(feedback)
}

/// With LWPR forcing ([`crate::dmp::Regression::Lwpr`]) the document also has `"forcing"`:
/// the models as a position DMP saves them (its `"weights"` are then zeros).
pub(crate) fn quaternion_to(d: &QuaternionDmp) -> Value {
    let b = d.shape().basis();
    let fb = d.feedback();
    let mut v = json!({
        "transformation": transformation_to(d.transformation()),
        "gamma": d.shape().gamma,
        "formulation": d.shape().formulation.name(),
        "feedback": {"alpha_err": fb.alpha_err, "gamma_err": fb.gamma_err},
        "substeps": d.substeps(),
        "basis": {"n_basis": b.len(), "s_min": b.s_min(), "overlap": b.overlap()},
        "weights": rows_to(d.weights(), d.n_basis()),
        "start": d.start(),
        "goal": d.goal(),
        "state": state_to(d),
    });
    if let ForcingModel::Lwpr(f) = d.shape().forcing_model() {
        v["forcing"] = lwpr_forcing_to(f);
    }
    v
}

/// A unit quaternion as saved: 4 finite numbers whose norm is within [`NORM_TOLERANCE`] of 1,
/// kept bit for bit (not renormalised: the loaded DMP must step as the saved one would).
pub(crate) fn quat_from(n: &Node) -> Result<[f64; 4]> {
    let v = n.each(4, |x| x.f64())?;
    let q = [v[0], v[1], v[2], v[3]];
    let norm = crate::orientation::norm(&q);
    if (norm - 1.0).abs() <= NORM_TOLERANCE {
        Ok(q)
    } else {
        Err(n.fail(format!(
            "a unit quaternion (w, x, y, z; norm within {NORM_TOLERANCE:e} of 1)"
        )))
    }
}

fn vec3(n: &Node) -> Result<[f64; 3]> {
    let v = n.each(3, |x| x.bounded())?;
    Ok([v[0], v[1], v[2]])
}

pub(crate) fn quaternion_from(n: &Node, _version: u64) -> Result<QuaternionDmp> {
    let m = n.object_with(&QUATERNION_KEYS, &["forcing"])?;
    let transformation = transformation_from(&n.get(m, "transformation"))?;
    let gamma = n.get(m, "gamma").positive()?;
    let formulation =
        Formulation::from_name(n.get(m, "formulation").str()?).map_err(|e| relabel(&n.path, e))?;
    let feedback = feedback_from(&n.get(m, "feedback"))?;
    let bn = n.get(m, "basis");
    let bm = bn.object(&["n_basis", "s_min", "overlap"])?;
    let n_basis = bn.get(bm, "n_basis").usize()?;
    let overlap = bn.get(bm, "overlap").f64()?;
    let params = QuaternionParams {
        n_basis,
        transformation,
        gamma,
        formulation,
        overlap,
        feedback,
        substeps: n.get(m, "substeps").usize()?,
    };
    let mut d = QuaternionDmp::new(&params).map_err(|e| relabel(&n.path, e))?;
    d.shape.basis = GaussianBasis::new(n_basis, bn.get(bm, "s_min").f64()?, overlap)
        .map_err(|e| relabel(&bn.path, e))?;
    d.shape.weights = rows_from(&n.get(m, "weights"), 3, n_basis)?;
    if m.contains_key("forcing") {
        let (weights, model) = forcing_from(&n.get(m, "forcing"), 3, n_basis)?;
        d.shape.weights = weights;
        d.shape.model = model;
    }
    d.start = quat_from(&n.get(m, "start"))?;
    d.goal = quat_from(&n.get(m, "goal"))?;
    state_from(&n.get(m, "state"), &mut d, false)?;
    d.refresh_amplitude();
    d.refresh_outputs();
    Ok(d)
}

pub(crate) fn pose_to(d: &PoseDmp) -> Value {
    json!({
        "position": discrete_to(d.position_dmp()),
        "orientation": quaternion_to(d.orientation_dmp()),
        "substeps": d.substeps(),
    })
}

pub(crate) fn pose_from(n: &Node, version: u64) -> Result<PoseDmp> {
    let m = n.object(&["position", "orientation", "substeps"])?;
    let pn = n.get(m, "position");
    let position = discrete_from(&pn, version)?;
    let exec = position.execution();
    if position.n_dims() != 3
        || exec.phase_mode != PhaseMode::Shared
        || exec.step.scheme != Scheme::SemiImplicitEuler
        || exec.step.substeps != 1
    {
        return Err(pn.fail(
            "the position part of a pose DMP: 3 DoFs, phase_mode 'shared', scheme 'euler', \
             1 substep",
        ));
    }
    let on = n.get(m, "orientation");
    let orientation = quaternion_from(&on, version)?;
    if orientation.phase().to_bits() != position.phase()[0].to_bits() {
        return Err(on.fail("an orientation part on the position part's phase"));
    }
    let sub = n.get(m, "substeps");
    let substeps = sub.usize()?;
    crate::orientation::check_substeps(substeps).map_err(|e| relabel(&n.path, e))?;
    Ok(PoseDmp {
        position,
        orientation,
        substeps,
    })
}

pub(crate) const PERIODIC_QUATERNION_KEYS: [&str; 9] = [
    "transformation",
    "feedback",
    "substeps",
    "basis",
    "weights",
    "amplitude",
    "start",
    "goal",
    "state",
];

pub(crate) fn periodic_quaternion_to(d: &PeriodicQuaternionDmp) -> Value {
    let fb = d.feedback();
    json!({
        "transformation": transformation_to(d.transformation()),
        "feedback": {"alpha_err": fb.alpha_err, "gamma_err": fb.gamma_err},
        "substeps": d.substeps(),
        "basis": {"n_basis": d.n_basis(), "overlap": d.shape().basis().overlap()},
        "weights": rows_to(d.weights(), d.n_basis()),
        "amplitude": d.amplitude(),
        "start": d.start(),
        "goal": d.goal(),
        "state": state_to(d),
    })
}

pub(crate) fn periodic_quaternion_from(n: &Node, _version: u64) -> Result<PeriodicQuaternionDmp> {
    let m = n.object(&PERIODIC_QUATERNION_KEYS)?;
    let tr = transformation_from(&n.get(m, "transformation"))?;
    let bn = n.get(m, "basis");
    let bm = bn.object(&["n_basis", "overlap"])?;
    let n_basis = bn.get(bm, "n_basis").usize()?;
    let params = PeriodicQuaternionParams {
        n_basis,
        alpha: tr.alpha,
        beta: tr.beta,
        omega: 1.0 / tr.tau,
        overlap: bn.get(bm, "overlap").f64()?,
        feedback: feedback_from(&n.get(m, "feedback"))?,
        substeps: n.get(m, "substeps").usize()?,
    };
    let mut d = PeriodicQuaternionDmp::new(&params).map_err(|e| relabel(&n.path, e))?;
    // tau itself, not 1/(1/tau): the loaded DMP must step with the same bits.
    d.tr.tau = tr.tau;
    d.shape.weights = rows_from(&n.get(m, "weights"), 3, n_basis)?;
    d.shape.amplitude = n.get(m, "amplitude").f64s(Some(3))?;
    d.start = quat_from(&n.get(m, "start"))?;
    d.goal = quat_from(&n.get(m, "goal"))?;
    state_from(&n.get(m, "state"), &mut d, true)?;
    d.refresh_amplitude();
    d.refresh_outputs();
    Ok(d)
}
