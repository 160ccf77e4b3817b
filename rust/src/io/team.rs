//! Saved teams: the live [`Team`], rebuilt from the object as it stands (each agent's DMP with
//! its state, per-DoF gains, the cooperation switch, the coupling of the current outputs), never
//! from a copy of what it was built from.

use super::dmp::{
    discrete_from, discrete_to, execution_from, execution_to, periodic_from, periodic_to, rows_to,
};
use super::formation::{formation_from, formation_to};
use super::reader::{relabel, Node};
use crate::dmp::{DiscreteShape, Dmp, Execution, PeriodicShape, Shape};
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::team::{Cooperation, Team};
use serde_json::{json, Value};

/// What a [`Team`] is built from: [`TeamConfig::build`] is [`Team::new`] on these parts. It is
/// not what is saved: `coopdmp::io::to_json(&team)` saves the live team (see the module docs).
#[derive(Debug, Clone)]
pub struct TeamConfig<S: Shape> {
    /// One learned DMP per agent, all with the formation's `n_dims`.
    pub dmps: Vec<Dmp<S>>,
    /// The neighbour graph.
    pub formation: Formation,
    /// `kappa`, `eta`, `sync` of eqs (16)-(17).
    pub cooperation: Cooperation,
    /// Phase mode, feedback and integration of the team.
    pub execution: Execution,
}

impl<S: Shape> TeamConfig<S> {
    /// The team, exactly as [`Team::new`] builds it from these parts.
    pub fn build(&self) -> Result<Team<S>> {
        Team::new(
            &self.dmps,
            self.formation.clone(),
            self.cooperation,
            self.execution,
        )
    }
}

pub(crate) const KEYS: [&str; 5] = ["dmps", "formation", "cooperation", "execution", "coupling"];
const KEYS_V1: [&str; 4] = ["dmps", "formation", "cooperation", "execution"];

/// The cooperation switch `{scale, target, rate}` (`rate` null for a switch at once).
pub(crate) fn switch_to((scale, target, rate): (f64, f64, f64)) -> Value {
    let rate = if rate.is_finite() {
        json!(rate)
    } else {
        Value::Null
    };
    json!({"scale": scale, "target": target, "rate": rate})
}

/// The switch as [`Team::set_cooperation`] and the steps can leave it: scale in [0, 1], target
/// 0 or 1, rate > 0 (1/s) or null.
fn switch_from(n: &Node) -> Result<(f64, f64, f64)> {
    let m = n.object(&["scale", "target", "rate"])?;
    let sn = n.get(m, "scale");
    let scale = sn.non_negative()?;
    if scale > 1.0 {
        return Err(sn.fail("a cooperation scale in [0, 1]"));
    }
    let tn = n.get(m, "target");
    let target = tn.f64()?;
    if target != 0.0 && target != 1.0 {
        return Err(tn.fail("0 (off) or 1 (on)"));
    }
    let rn = n.get(m, "rate");
    let rate = if rn.value.is_null() {
        f64::INFINITY
    } else {
        rn.positive()?
    };
    Ok((scale, target, rate))
}

/// A team's live state, agent `i`'s DMP as `dmps[i]`.
fn team_to<S: Shape>(t: &Team<S>, dmp_to: impl Fn(&Dmp<S>) -> Value) -> Value {
    let n = t.n_dims();
    let dmps: Vec<Value> = (0..t.n_agents())
        .map(|i| match t.member(i) {
            Ok(d) => dmp_to(&d),
            // A member is rebuilt from parts the team validated; it cannot fail.
            Err(_) => Value::Null,
        })
        .collect();
    let mut cooperation = json!({
        "kappa": rows_to(t.kappa(), n),
        "eta": rows_to(t.eta(), n),
        "sync": t.sync(),
        "switch": switch_to(t.switch()),
    });
    // Written only where the force coupling is used, so files without it stay as they were.
    if t.force_gain() != 0.0 || !t.feedforward().is_empty() {
        cooperation["force"] = json!({
            "gain": t.force_gain(),
            "forces": rows_to(t.forces(), n),
            "feedforward": rows_to(t.feedforward(), t.forces().len().max(1)),
        });
    }
    json!({
        "dmps": dmps,
        "formation": formation_to(t.formation()),
        "cooperation": cooperation,
        "execution": execution_to(t.execution()),
        "coupling": rows_to(t.coupling(), n),
    })
}

/// The force coupling of a saved team (`cooperation.force`): gain, held forces, feedforward.
fn force_from<S: Shape>(n: &Node, team: &mut Team<S>) -> Result<()> {
    let m = n.object(&["gain", "forces", "feedforward"])?;
    let (na, nd) = (team.n_agents(), team.n_dims());
    let gain = gain(&n.get(m, "gain"))?;
    let forces = n.get(m, "forces").rows(na, nd, |v| v.bounded())?;
    let fn_ = n.get(m, "feedforward");
    let rows = fn_.array(None)?.len();
    let feedforward = fn_.rows(rows, na * nd, |v| v.bounded())?;
    team.set_force_coupling(gain)
        .and_then(|_| team.set_forces(&forces))
        .and_then(|_| team.set_feedforward(&feedforward))
        .map_err(|e| relabel(&n.path, e))
}

/// Team::new names the cooperation weights by their own names: report them where they sit.
fn in_cooperation(path: &str, e: Error) -> Error {
    match relabel(path, e) {
        Error::Config {
            field,
            expected,
            got,
        } if ["kappa", "eta", "sync"].contains(&field.as_str()) => Error::Config {
            field: format!("cooperation.{field}"),
            expected,
            got,
        },
        other => other,
    }
}

/// Clocks equal bit for bit (a clock before its first tick holds a NaN step).
pub(crate) fn same_clock(a: crate::integrate::Clock, b: crate::integrate::Clock) -> bool {
    let (p, q) = (a.parts(), b.parts());
    p.0.to_bits() == q.0.to_bits() && p.1 == q.1 && p.2.to_bits() == q.2.to_bits()
}

fn gain(n: &Node) -> Result<f64> {
    n.non_negative()
}

/// Version 1: scalar weights, and the team as [`Team::new`] builds it from its DMPs.
fn team_from_v1<S: Shape>(
    n: &Node,
    dmp_from: impl Fn(&Node, u64) -> Result<Dmp<S>>,
) -> Result<Team<S>> {
    let m = n.object(&KEYS_V1)?;
    let dn = n.get(m, "dmps");
    let items = dn.array(None)?;
    let dmps = (0..items.len())
        .map(|i| dmp_from(&dn.at(items, i), 1))
        .collect::<Result<Vec<_>>>()?;
    let cn = n.get(m, "cooperation");
    let cm = cn.object(&["kappa", "eta", "sync"])?;
    let cooperation = Cooperation {
        kappa: gain(&cn.get(cm, "kappa"))?,
        eta: gain(&cn.get(cm, "eta"))?,
        sync: gain(&cn.get(cm, "sync"))?,
    };
    let config = TeamConfig {
        dmps,
        formation: formation_from(&n.get(m, "formation"))?,
        cooperation,
        execution: execution_from(&n.get(m, "execution"))?,
    };
    config.build().map_err(|e| in_cooperation(&n.path, e))
}

/// Reads the members, builds the team once (a file that loads is one that runs: wrong DMP count,
/// dimension mismatch, sync for a discrete team are reported here) and puts its live state back.
fn team_from<S: Shape>(
    n: &Node,
    version: u64,
    dmp_from: impl Fn(&Node, u64) -> Result<Dmp<S>>,
) -> Result<Team<S>> {
    if version < 2 {
        return team_from_v1(n, dmp_from);
    }
    let m = n.object(&KEYS)?;
    let dn = n.get(m, "dmps");
    let items = dn.array(None)?;
    let dmps = (0..items.len())
        .map(|i| dmp_from(&dn.at(items, i), version))
        .collect::<Result<Vec<_>>>()?;
    let formation = formation_from(&n.get(m, "formation"))?;
    let execution = execution_from(&n.get(m, "execution"))?;
    let cn = n.get(m, "cooperation");
    let cm = cn.object_with(&["kappa", "eta", "sync", "switch"], &["force"])?;
    let sync = gain(&cn.get(cm, "sync"))?;
    let placeholder = Cooperation {
        kappa: 0.0,
        eta: 0.0,
        sync,
    };
    let mut team = Team::new(&dmps, formation, placeholder, execution)
        .map_err(|e| in_cooperation(&n.path, e))?;
    let (na, nd) = (team.n_agents(), team.n_dims());
    let kappa = cn.get(cm, "kappa").rows(na, nd, gain)?;
    let eta = cn.get(cm, "eta").rows(na, nd, gain)?;
    let switch = switch_from(&cn.get(cm, "switch"))?;
    // Outputs, not state: kappa c may exceed MAX_STATE for gains a setter accepts (the next
    // step's divergence check refuses it there), so a file holds what the object held.
    let coupling = n.get(m, "coupling").rows(na, nd, |v| v.f64())?;
    // One clock and one execution for the whole team: every member must carry the team's.
    let Some(first) = dmps.first() else {
        return Err(dn.fail("at least one DMP (one per agent)"));
    };
    let (clock, steps) = (first.clock(), first.step_count());
    for (i, d) in dmps.iter().enumerate() {
        let at = dn.at(items, i);
        if !same_clock(d.clock(), clock) || d.step_count() != steps {
            return Err(Error::config(
                format!("{}.state", at.path),
                "the clock and step count of dmps[0] (one clock per team)",
                format!("time {} after {} steps", d.time(), d.step_count()),
            ));
        }
        if *d.execution() != execution {
            return Err(Error::config(
                format!("{}.execution", at.path),
                "the team's execution (members run with it)",
                "other settings",
            ));
        }
    }
    team.set_kappa(&kappa)
        .map_err(|e| in_cooperation(&n.path, e))?;
    team.set_eta(&eta).map_err(|e| in_cooperation(&n.path, e))?;
    let len = na * nd;
    let mut y = vec![0.0; 3 * len];
    let mut extra = vec![0.0; len];
    for (i, d) in dmps.iter().enumerate() {
        let state = d.state();
        for block in 0..3 {
            y[block * len + i * nd..block * len + (i + 1) * nd]
                .copy_from_slice(&state[block * nd..(block + 1) * nd]);
        }
        extra[i * nd..(i + 1) * nd].copy_from_slice(d.extra());
    }
    if cm.contains_key("force") {
        force_from(&cn.get(cm, "force"), &mut team)?;
    }
    team.restore_live(switch, &y, clock, steps, &coupling, &extra);
    Ok(team)
}

pub(crate) fn discrete_team_to(t: &Team<DiscreteShape>) -> Value {
    team_to(t, discrete_to)
}

pub(crate) fn discrete_team_from(n: &Node, version: u64) -> Result<Team<DiscreteShape>> {
    team_from(n, version, discrete_from)
}

pub(crate) fn periodic_team_to(t: &Team<PeriodicShape>) -> Value {
    team_to(t, periodic_to)
}

pub(crate) fn periodic_team_from(n: &Node, version: u64) -> Result<Team<PeriodicShape>> {
    team_from(n, version, periodic_from)
}
