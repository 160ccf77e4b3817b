//! Saved team configurations: one DMP per agent, the formation, the cooperation weights and the
//! execution settings, from which [`TeamConfig::build`] makes a [`Team`].

use super::dmp::{
    discrete_from, discrete_to, execution_from, execution_to, periodic_from, periodic_to,
};
use super::formation::{formation_from, formation_to};
use super::reader::{relabel, Node};
use crate::dmp::{DiscreteShape, Dmp, Execution, PeriodicShape, Shape};
use crate::error::Result;
use crate::formation::Formation;
use crate::team::{Cooperation, Team};
use serde_json::{json, Value};

/// Everything a [`Team`] is built from. A team's run-time changes (per-DoF `kappa`/`eta`, the
/// cooperation switch, its state) are not part of it: a saved configuration rebuilds the team as
/// [`Team::new`] made it.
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

pub(crate) const KEYS: [&str; 4] = ["dmps", "formation", "cooperation", "execution"];

fn cooperation_to(c: &Cooperation) -> Value {
    json!({"kappa": c.kappa, "eta": c.eta, "sync": c.sync})
}

fn cooperation_from(n: &Node) -> Result<Cooperation> {
    let m = n.object(&["kappa", "eta", "sync"])?;
    let gain = |k: &str| {
        let node = n.get(m, k);
        let v = node.f64()?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(node.fail("a number >= 0"))
        }
    };
    Ok(Cooperation {
        kappa: gain("kappa")?,
        eta: gain("eta")?,
        sync: gain("sync")?,
    })
}

fn team_to<S: Shape>(c: &TeamConfig<S>, dmp_to: impl Fn(&Dmp<S>) -> Value) -> Value {
    json!({
        "dmps": c.dmps.iter().map(dmp_to).collect::<Vec<_>>(),
        "formation": formation_to(&c.formation),
        "cooperation": cooperation_to(&c.cooperation),
        "execution": execution_to(&c.execution),
    })
}

/// Reads the parts and builds the team once, so a configuration that loads is one that runs
/// (wrong DMP count, dimension mismatch, negative gains are reported here, not at first use).
fn team_from<S: Shape>(
    n: &Node,
    dmp_from: impl Fn(&Node) -> Result<Dmp<S>>,
) -> Result<TeamConfig<S>> {
    let m = n.object(&KEYS)?;
    let dn = n.get(m, "dmps");
    let items = dn.array(None)?;
    let dmps = (0..items.len())
        .map(|i| dmp_from(&dn.at(items, i)))
        .collect::<Result<Vec<_>>>()?;
    let config = TeamConfig {
        dmps,
        formation: formation_from(&n.get(m, "formation"))?,
        cooperation: cooperation_from(&n.get(m, "cooperation"))?,
        execution: execution_from(&n.get(m, "execution"))?,
    };
    config.build().map_err(|e| {
        let e = relabel(&n.path, e);
        match e {
            // Team::new names the cooperation weights by their own names.
            crate::Error::Config {
                field,
                expected,
                got,
            } if ["kappa", "eta", "sync"].contains(&field.as_str()) => crate::Error::Config {
                field: format!("cooperation.{field}"),
                expected,
                got,
            },
            other => other,
        }
    })?;
    Ok(config)
}

pub(crate) fn discrete_team_to(c: &TeamConfig<DiscreteShape>) -> Value {
    team_to(c, discrete_to)
}

pub(crate) fn discrete_team_from(n: &Node) -> Result<TeamConfig<DiscreteShape>> {
    team_from(n, discrete_from)
}

pub(crate) fn periodic_team_to(c: &TeamConfig<PeriodicShape>) -> Value {
    team_to(c, periodic_to)
}

pub(crate) fn periodic_team_from(n: &Node) -> Result<TeamConfig<PeriodicShape>> {
    team_from(n, periodic_from)
}
