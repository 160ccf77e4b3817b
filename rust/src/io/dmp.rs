//! Saved discrete and periodic DMPs, with their RBF weights or LWPR models and their state.

use super::lwpr::{lwpr_from, lwpr_to};
use super::reader::{relabel, Node};
use crate::dmp::basis::GaussianBasis;
use crate::dmp::LiveState;
use crate::dmp::{
    DiscreteDmp, DiscreteParams, Dmp, Execution, Feedback, ForcingModel, Formulation, LwprForcing,
    PeriodicDmp, PeriodicParams, PhaseMode, Shape, Transformation,
};
use crate::error::Result;
use crate::integrate::{Clock, Scheme, StepConfig};
use serde_json::{json, Value};

pub(crate) fn execution_to(e: &Execution) -> Value {
    json!({
        "phase_mode": e.phase_mode.name(),
        "feedback": {"alpha_err": e.feedback.alpha_err, "gamma_err": e.feedback.gamma_err},
        "step": {"scheme": e.step.scheme.name(), "substeps": e.step.substeps},
    })
}

pub(crate) fn execution_from(n: &Node) -> Result<Execution> {
    let m = n.object(&["phase_mode", "feedback", "step"])?;
    let phase_mode =
        PhaseMode::from_name(n.get(m, "phase_mode").str()?).map_err(|e| relabel(&n.path, e))?;
    let fb = n.get(m, "feedback");
    let fm = fb.object(&["alpha_err", "gamma_err"])?;
    let feedback = Feedback {
        alpha_err: fb.get(fm, "alpha_err").f64()?,
        gamma_err: fb.get(fm, "gamma_err").f64()?,
    };
    feedback.validate().map_err(|e| relabel(&fb.path, e))?;
    let st = n.get(m, "step");
    let sm = st.object(&["scheme", "substeps"])?;
    let step = StepConfig {
        scheme: Scheme::from_name(st.get(sm, "scheme").str()?).map_err(|e| relabel(&st.path, e))?,
        substeps: st.get(sm, "substeps").usize()?,
    };
    step.validate().map_err(|e| relabel(&st.path, e))?;
    Ok(Execution {
        phase_mode,
        feedback,
        step,
    })
}

fn n_dims_from(n: &Node, m: &serde_json::Map<String, Value>) -> Result<usize> {
    let node = n.get(m, "n_dims");
    match node.usize()? {
        0 => Err(node.fail("an integer >= 1")),
        k => Ok(k),
    }
}

pub(crate) fn transformation_to(t: &Transformation) -> Value {
    json!({"alpha": t.alpha, "beta": t.beta, "tau": t.tau})
}

pub(crate) fn transformation_from(n: &Node) -> Result<Transformation> {
    let m = n.object(&["alpha", "beta", "tau"])?;
    let t = Transformation {
        alpha: n.get(m, "alpha").f64()?,
        beta: n.get(m, "beta").f64()?,
        tau: n.get(m, "tau").f64()?,
    };
    t.validate().map_err(|e| relabel(&n.path, e))?;
    Ok(t)
}

pub(crate) fn rows_to(values: &[f64], cols: usize) -> Value {
    Value::Array(values.chunks(cols.max(1)).map(|r| json!(r)).collect())
}

pub(crate) fn rows_from(n: &Node, rows: usize, cols: usize) -> Result<Vec<f64>> {
    n.rows(rows, cols, |v| v.f64())
}

/// A clock as `{base, count, dt}` (`dt` null before the first tick, when it is NaN).
pub(crate) fn clock_to(c: Clock) -> Value {
    let (base, count, dt) = c.parts();
    json!({"base": base, "count": count, "dt": if dt.is_nan() { Value::Null } else { json!(dt) }})
}

/// A clock whose reading must be `time` (the `time` field beside it), as the object's own ticks
/// could have left it: base finite and >= 0, `dt` null exactly when `count` is 0, else > 0.
pub(crate) fn clock_from(n: &Node, time: f64) -> Result<Clock> {
    let m = n.object(&["base", "count", "dt"])?;
    let base = n.get(m, "base").non_negative()?;
    let count = n.get(m, "count").u64()?;
    let dn = n.get(m, "dt");
    let dt = match (count, dn.value.is_null()) {
        (0, true) => f64::NAN,
        (0, false) => return Err(dn.fail("null (no step since the base)")),
        (_, true) => return Err(dn.fail("the step (s, > 0) counted by count")),
        _ => dn.positive()?,
    };
    let clock = Clock::from_parts(base, count, dt);
    if clock.time().to_bits() != time.to_bits() {
        return Err(n.fail(format!(
            "a clock reading the saved time {time} (base + count dt = {})",
            clock.time()
        )));
    }
    Ok(clock)
}

/// The live state of a DMP (or of an agent in a team, whose DMP it is).
fn state_to<S: Shape>(d: &Dmp<S>) -> Value {
    json!({
        "x": d.position(), "z": d.z(), "phase": d.phase(), "extra": d.extra(),
        "time": d.time(), "clock": clock_to(d.clock()), "steps": d.step_count(),
    })
}

const STATE_KEYS_V1: [&str; 5] = ["x", "z", "phase", "time", "steps"];
const STATE_KEYS: [&str; 7] = ["x", "z", "phase", "extra", "time", "clock", "steps"];

/// A state read from a file: `[x | z | phase]`, clock, steps and the extra velocity term.
pub(crate) struct SavedState {
    pub y: Vec<f64>,
    pub clock: Clock,
    pub steps: usize,
    pub extra: Vec<f64>,
}

impl SavedState {
    pub fn live(&self) -> LiveState<'_> {
        LiveState {
            y: &self.y,
            clock: self.clock,
            steps: self.steps,
            extra: &self.extra,
        }
    }
}

/// Reads a state of `k` DoFs, every value checked as the setters check it (positions, `z` and
/// phases within `MAX_STATE`, discrete phases in (0, 1], time >= 0).
fn state_from<S: Shape>(st: &Node, k: usize, version: u64) -> Result<SavedState> {
    let sm = st.object(if version >= 2 {
        &STATE_KEYS
    } else {
        &STATE_KEYS_V1
    })?;
    let mut y = st.get(sm, "x").each(k, |v| v.bounded())?;
    y.extend(st.get(sm, "z").each(k, |v| v.bounded())?);
    let ph = st.get(sm, "phase");
    let phase = ph.each(k, |v| v.bounded())?;
    if !S::PERIODIC {
        if let Some(i) = phase.iter().position(|&s| !(s > 0.0 && s <= 1.0)) {
            return Err(ph.at(ph.array(None)?, i).fail("a discrete phase in (0, 1]"));
        }
    }
    y.extend(phase);
    let time = st.get(sm, "time").non_negative()?;
    let steps = st.get(sm, "steps").usize()?;
    let (clock, extra) = if version >= 2 {
        let clock = clock_from(&st.get(sm, "clock"), time)?;
        // The extra velocity is an output (kappa c + the feedback term), not state: for gains a
        // setter accepts it may exceed MAX_STATE, and the next step's divergence check is
        // where that is refused. A file holds what the object held.
        (clock, st.get(sm, "extra").each(k, |v| v.f64())?)
    } else {
        (Clock::at(time), vec![0.0; k])
    };
    Ok(SavedState {
        y,
        clock,
        steps,
        extra,
    })
}

/// Sets start, goal and the saved state (the common tail of both kinds).
fn finish_from<S: Shape>(
    n: &Node,
    m: &serde_json::Map<String, Value>,
    d: &mut Dmp<S>,
    version: u64,
) -> Result<()> {
    let k = d.n_dims();
    let start = n.get(m, "start").each(k, |v| v.bounded())?;
    let goal = n.get(m, "goal").each(k, |v| v.bounded())?;
    let state = state_from::<S>(&n.get(m, "state"), k, version)?;
    d.reset(Some(&start), Some(&goal), None)
        .map_err(|e| relabel(&n.path, e))?;
    d.restore_live(state.live());
    Ok(())
}

fn forcing_to(d: &DiscreteDmp) -> Value {
    match d.shape().forcing_model() {
        ForcingModel::Rbf => json!({
            "model": "rbf",
            "weights": rows_to(d.weights(), d.n_basis()),
        }),
        ForcingModel::Lwpr(f) => lwpr_forcing_to(f),
    }
}

/// LWPR forcing models as saved (`"model": "lwpr"`, read by [`forcing_from`]).
pub(crate) fn lwpr_forcing_to(f: &LwprForcing) -> Value {
    let (gain, offset) = f.gain_offset();
    json!({
        "model": "lwpr",
        "gamma": f.gamma,
        "s_end": f.s_end(),
        "gain": gain,
        "offset": offset,
        "offset_decays": f.offset_decays,
        "models": f.models().iter().map(lwpr_to).collect::<Vec<_>>(),
    })
}

/// Reads the forcing model; returns `(weights, model)`.
pub(crate) fn forcing_from(
    n: &Node,
    n_dims: usize,
    n_basis: usize,
) -> Result<(Vec<f64>, ForcingModel)> {
    let kind = n
        .value
        .get("model")
        .ok_or_else(|| n.fail("an object with 'model': 'rbf' or 'lwpr'"))?;
    let kind_node = Node {
        path: super::reader::child(&n.path, "model"),
        value: kind,
    };
    match kind_node.str()? {
        "rbf" => {
            let m = n.object(&["model", "weights"])?;
            let w = rows_from(&n.get(m, "weights"), n_dims, n_basis)?;
            Ok((w, ForcingModel::Rbf))
        }
        "lwpr" => {
            let m = n.object(&[
                "model",
                "gamma",
                "s_end",
                "gain",
                "offset",
                "offset_decays",
                "models",
            ])?;
            let gamma = n.get(m, "gamma").positive()?;
            let s_end_node = n.get(m, "s_end");
            let s_end = s_end_node.positive()?;
            if s_end > 1.0 {
                return Err(s_end_node.fail("a phase in (0, 1]"));
            }
            let gain = n.get(m, "gain").f64s(Some(n_dims))?;
            let offset = n.get(m, "offset").f64s(Some(n_dims))?;
            let decays = n.get(m, "offset_decays").bool()?;
            let ms = n.get(m, "models");
            let items = ms.array(Some(n_dims))?;
            let models = (0..n_dims)
                .map(|k| lwpr_from(&ms.at(items, k)))
                .collect::<Result<Vec<_>>>()?;
            let mut forcing =
                LwprForcing::new(models, gain, offset, Formulation::Paper, gamma, s_end);
            forcing.offset_decays = decays;
            Ok((vec![0.0; n_dims * n_basis], ForcingModel::Lwpr(forcing)))
        }
        _ => Err(kind_node.fail("'rbf' or 'lwpr'")),
    }
}

pub(crate) const DISCRETE_KEYS: [&str; 10] = [
    "n_dims",
    "transformation",
    "gamma",
    "formulation",
    "execution",
    "basis",
    "forcing",
    "start",
    "goal",
    "state",
];

pub(crate) fn discrete_to(d: &DiscreteDmp) -> Value {
    let b = d.shape().basis();
    json!({
        "n_dims": d.n_dims(),
        "transformation": transformation_to(d.transformation()),
        "gamma": d.shape().gamma,
        "formulation": d.shape().formulation.name(),
        "execution": execution_to(d.execution()),
        "basis": {"n_basis": b.len(), "s_min": b.s_min(), "overlap": b.overlap()},
        "forcing": forcing_to(d),
        "start": d.start(),
        "goal": d.goal(),
        "state": state_to(d),
    })
}

pub(crate) fn discrete_from(n: &Node, version: u64) -> Result<DiscreteDmp> {
    let m = n.object(&DISCRETE_KEYS)?;
    let n_dims = n_dims_from(n, m)?;
    let transformation = transformation_from(&n.get(m, "transformation"))?;
    let gamma = n.get(m, "gamma").positive()?;
    let formulation =
        Formulation::from_name(n.get(m, "formulation").str()?).map_err(|e| relabel(&n.path, e))?;
    let execution = execution_from(&n.get(m, "execution"))?;
    let bn = n.get(m, "basis");
    let bm = bn.object(&["n_basis", "s_min", "overlap"])?;
    let n_basis = bn.get(bm, "n_basis").usize()?;
    let overlap = bn.get(bm, "overlap").f64()?;
    let basis = GaussianBasis::new(n_basis, bn.get(bm, "s_min").f64()?, overlap)
        .map_err(|e| relabel(&bn.path, e))?;
    let params = DiscreteParams {
        n_dims,
        n_basis,
        transformation,
        gamma,
        formulation,
        overlap,
        execution,
    };
    let mut dmp = DiscreteDmp::new(&params).map_err(|e| relabel(&n.path, e))?;
    let (weights, model) = forcing_from(&n.get(m, "forcing"), n_dims, n_basis)?;
    dmp.shape.basis = basis;
    dmp.shape.weights = weights;
    dmp.shape.model = model;
    finish_from(n, m, &mut dmp, version)?;
    Ok(dmp)
}

pub(crate) const PERIODIC_KEYS: [&str; 9] = [
    "n_dims",
    "transformation",
    "execution",
    "basis",
    "weights",
    "amplitude",
    "start",
    "goal",
    "state",
];

pub(crate) fn periodic_to(d: &PeriodicDmp) -> Value {
    let b = d.shape().basis();
    json!({
        "n_dims": d.n_dims(),
        "transformation": transformation_to(d.transformation()),
        "execution": execution_to(d.execution()),
        "basis": {"n_basis": b.len(), "overlap": b.overlap()},
        "weights": rows_to(d.weights(), d.n_basis()),
        "amplitude": d.amplitude(),
        "start": d.start(),
        "goal": d.goal(),
        "state": state_to(d),
    })
}

pub(crate) fn periodic_from(n: &Node, version: u64) -> Result<PeriodicDmp> {
    let m = n.object(&PERIODIC_KEYS)?;
    let n_dims = n_dims_from(n, m)?;
    let tr = transformation_from(&n.get(m, "transformation"))?;
    let execution = execution_from(&n.get(m, "execution"))?;
    let bn = n.get(m, "basis");
    let bm = bn.object(&["n_basis", "overlap"])?;
    let params = PeriodicParams {
        n_dims,
        n_basis: bn.get(bm, "n_basis").usize()?,
        alpha: tr.alpha,
        beta: tr.beta,
        omega: 1.0 / tr.tau,
        overlap: bn.get(bm, "overlap").f64()?,
        execution,
    };
    let mut dmp = PeriodicDmp::new(&params).map_err(|e| relabel(&bn.path, e))?;
    // tau itself, not 1/(1/tau): the loaded DMP must step with the same bits.
    dmp.tr.tau = tr.tau;
    dmp.shape.weights = rows_from(&n.get(m, "weights"), n_dims, params.n_basis)?;
    dmp.shape.amplitude = n.get(m, "amplitude").f64s(Some(n_dims))?;
    finish_from(n, m, &mut dmp, version)?;
    Ok(dmp)
}
