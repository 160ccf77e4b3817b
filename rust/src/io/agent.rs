//! Saved local agents: the live [`LocalAgent`] (its DMP with its state, incident edges, per-DoF
//! gains, the coupling of its current outputs and its hold).

use super::dmp::{
    discrete_from, discrete_to, execution_from, execution_to, periodic_from, periodic_to,
};
use super::reader::{relabel, Node};
use crate::agent::{IncidentEdge, LocalAgent};
use crate::dmp::{DiscreteShape, Dmp, PeriodicShape, Shape};
use crate::error::{Error, Result};
use crate::team::Cooperation;
use serde_json::{json, Value};

const KEYS: [&str; 8] = [
    "id",
    "dmp",
    "edges",
    "cooperation",
    "execution",
    "coupling",
    "held",
    "held_steps",
];

fn agent_to<S: Shape>(a: &LocalAgent<S>, dmp_to: impl Fn(&Dmp<S>) -> Value) -> Value {
    let edges: Vec<Value> = a
        .edges()
        .iter()
        .map(|e| json!({"neighbour": e.neighbour, "distance": e.distance, "gain": e.gain}))
        .collect();
    json!({
        "id": a.id(),
        // Rebuilt from parts the agent validated: cannot fail.
        "dmp": a.member().map(|d| dmp_to(&d)).unwrap_or(Value::Null),
        "edges": edges,
        "cooperation": {"kappa": a.kappa(), "eta": a.eta(), "sync": a.sync()},
        "execution": execution_to(a.execution()),
        "coupling": a.coupling(),
        "held": a.is_held(),
        "held_steps": a.held_steps(),
    })
}

fn agent_from<S: Shape>(
    n: &Node,
    version: u64,
    dmp_from: impl Fn(&Node, u64) -> Result<Dmp<S>>,
) -> Result<LocalAgent<S>> {
    let m = n.object(&KEYS)?;
    let id = n.get(m, "id").usize()?;
    let dn = n.get(m, "dmp");
    let dmp = dmp_from(&dn, version)?;
    let execution = execution_from(&n.get(m, "execution"))?;
    if *dmp.execution() != execution {
        return Err(Error::config(
            format!("{}.execution", dn.path),
            "the agent's execution (the DMP runs with it)",
            "other settings",
        ));
    }
    let en = n.get(m, "edges");
    let items = en.array(None)?;
    let mut edges = Vec::with_capacity(items.len());
    for k in 0..items.len() {
        let e = en.at(items, k);
        let em = e.object(&["neighbour", "distance", "gain"])?;
        edges.push(IncidentEdge {
            neighbour: e.get(em, "neighbour").usize()?,
            distance: e.get(em, "distance").positive()?,
            gain: e.get(em, "gain").positive()?,
        });
    }
    let cn = n.get(m, "cooperation");
    let cm = cn.object(&["kappa", "eta", "sync"])?;
    let k = dmp.n_dims();
    let placeholder = Cooperation {
        kappa: 0.0,
        eta: 0.0,
        sync: cn.get(cm, "sync").non_negative()?,
    };
    let mut agent = LocalAgent::new(id, &dmp, &edges, placeholder, execution).map_err(|e| {
        match relabel(&n.path, e) {
            Error::Config {
                field,
                expected,
                got,
            } if field == "sync" => Error::Config {
                field: "cooperation.sync".into(),
                expected,
                got,
            },
            other => other,
        }
    })?;
    let kappa = cn.get(cm, "kappa").each(k, |v| v.non_negative())?;
    let eta = cn.get(cm, "eta").each(k, |v| v.non_negative())?;
    // Validated above: cannot fail.
    agent.set_kappa(&kappa)?;
    agent.set_eta(&eta)?;
    // Outputs, not state: kappa c may exceed MAX_STATE for gains a setter accepts (the next
    // step's divergence check refuses it there), so a file holds what the object held.
    let coupling = n.get(m, "coupling").each(k, |v| v.f64())?;
    let held = n.get(m, "held").bool()?;
    let hn = n.get(m, "held_steps");
    let held_steps = hn.usize()?;
    if held_steps > dmp.step_count() {
        return Err(hn.fail(format!("at most the agent's steps ({})", dmp.step_count())));
    }
    agent.restore_live(
        dmp.state(),
        dmp.clock(),
        dmp.step_count(),
        held,
        held_steps,
        &coupling,
        dmp.extra(),
    );
    Ok(agent)
}

pub(crate) fn discrete_agent_to(a: &LocalAgent<DiscreteShape>) -> Value {
    agent_to(a, discrete_to)
}

pub(crate) fn discrete_agent_from(n: &Node, version: u64) -> Result<LocalAgent<DiscreteShape>> {
    agent_from(n, version, discrete_from)
}

pub(crate) fn periodic_agent_to(a: &LocalAgent<PeriodicShape>) -> Value {
    agent_to(a, periodic_to)
}

pub(crate) fn periodic_agent_from(n: &Node, version: u64) -> Result<LocalAgent<PeriodicShape>> {
    agent_from(n, version, periodic_from)
}
